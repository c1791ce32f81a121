"""Tests for seqbook.tasks.arm: PUMA 560 trajectories and their 15-D states."""

import numpy as np
import pytest

from seqbook.robots import puma560 as P
from seqbook.tasks import arm


def test_joint_trajectory_through_via_points():
    via = np.stack([P.qn, P.qn + [0.3, -0.2, 0.4, 0.5, -0.3, 1.0], P.qr])
    tr = arm.joint_trajectory(via, 41, duration=2.0)
    assert tr.q.shape == (41, 6) and tr.p.shape == (41, 3) and tr.tau.shape == (41, 6)
    assert tr.states().shape == (41, 15)
    np.testing.assert_allclose(tr.q[[0, 20, 40]], via, atol=1e-10)
    np.testing.assert_allclose(tr.qd[[0, -1]], 0.0, atol=1e-10)
    np.testing.assert_allclose(tr.qdd[[0, -1]], 0.0, atol=1e-9)
    np.testing.assert_allclose(tr.p, P.fkine(tr.q)[:, :3, 3], atol=1e-12)
    np.testing.assert_allclose(tr.tau, P.gravload(tr.q), atol=1e-12)
    S = tr.states()
    np.testing.assert_allclose(S[:, :3], tr.p)
    np.testing.assert_allclose(S[:, 3:9], tr.q)
    np.testing.assert_allclose(S[:, 9:], tr.tau)
    dyn = arm.joint_trajectory(via, 41, duration=2.0, torque="dynamic")
    np.testing.assert_allclose(dyn.tau, P.rne(dyn.q, dyn.qd, dyn.qdd), atol=1e-12)
    assert np.abs(dyn.tau - tr.tau).max() > 1.0


def test_joint_trajectory_limits_reported():
    bad = np.stack([P.qn, P.qn])
    bad[1, 4] = np.deg2rad(110)
    with pytest.raises(ValueError, match="joint 5"):
        arm.joint_trajectory(bad, 10)
    # via-points inside the limits, but the spline overshoots joint 5 beyond 100 deg
    lim = np.deg2rad(99.9)
    via = np.tile(P.qn, (3, 1))
    via[:, 4] = [0.0, lim, 0.0]
    with pytest.raises(ValueError, match="joint 5"):
        arm.joint_trajectory(via, 50, times=[0.0, 0.1, 1.0])
    with pytest.raises(ValueError, match="torque"):
        arm.joint_trajectory(np.stack([P.qn, P.qr]), 10, torque="static")


def test_cartesian_trajectory_follows_the_path():
    p0 = P.fkine(P.qn)[:3, 3]
    via = p0 + np.array([[0.0, 0.0, 0.0], [0.1, 0.1, 0.05], [0.0, 0.2, -0.1]])
    tr = arm.cartesian_trajectory(via, 31, duration=1.5)
    np.testing.assert_allclose(tr.p[[0, 15, 30]], via, atol=1e-10)
    R = P.fkine(tr.q)[:, :3, :3]
    np.testing.assert_allclose(R, np.broadcast_to(P.fkine(P.qn)[:3, :3], R.shape), atol=1e-10)
    # joint velocities and accelerations reproduce the Cartesian ones through J and J̇
    J = P.jacobian(tr.q)
    v = (J @ tr.qd[..., None])[..., 0]
    a = (J @ tr.qdd[..., None])[..., 0] + P.jacobian_dot_qd(tr.q, tr.qd)
    spline_p = np.gradient(tr.p, tr.t, axis=0)
    np.testing.assert_allclose(v[1:-1, :3], spline_p[1:-1], atol=5e-3)
    np.testing.assert_allclose(v[:, 3:], 0.0, atol=1e-9)
    np.testing.assert_allclose(a[:, 3:], 0.0, atol=1e-8)
    np.testing.assert_allclose(v[[0, -1]], 0.0, atol=1e-9)
    # joint velocity agrees with finite differences of the IK solutions
    qd_fd = np.gradient(tr.q, tr.t, axis=0)
    np.testing.assert_allclose(tr.qd[2:-2], qd_fd[2:-2], atol=2e-2)
    # continuous: each step is seeded from the previous one, no branch jumps
    assert np.abs(np.diff(tr.q, axis=0)).max() < 0.1


def test_cartesian_unreachable_is_reported():
    p0 = P.fkine(P.qn)[:3, 3]
    via = np.stack([p0, p0 + [1.5, 0.0, 0.0]])
    with pytest.raises(ValueError, match="inverse kinematics failed at state"):
        arm.cartesian_trajectory(via, 20)
    with pytest.raises(ValueError, match="NaN"):
        arm.cartesian_trajectory(np.stack([p0, [np.nan, 0, 0]]), 20)


def test_figure_eight_geometry_and_closure():
    n = 49
    c = np.array([0.55, -0.15, 0.6])
    tr = arm.lissajous_figure_eight(n, centre=c, A=0.12, B=0.08)
    assert tr.states().shape == (n, 15)
    np.testing.assert_array_equal(tr.states()[-1], tr.states()[0])
    np.testing.assert_allclose(tr.p[:, 2], c[2], atol=1e-10)
    np.testing.assert_allclose(tr.p[:, 0].max() - tr.p[:, 0].min(), 0.24, atol=1e-10)
    np.testing.assert_allclose(tr.p[:, 1].max() - tr.p[:, 1].min(), 0.16, atol=2e-3)
    # y = B sin 2φ, x − c = A sin φ: on the curve y² = 4 (B/A)² (x − c)² (1 − (x − c)²/A²)
    dx, dy = tr.p[:, 0] - c[0], tr.p[:, 1] - c[1]
    np.testing.assert_allclose(
        dy**2, 4 * (0.08 / 0.12) ** 2 * dx**2 * (1 - dx**2 / 0.12**2), atol=1e-10
    )
    # the crossing is passed twice, not at the start
    k = arm.lissajous_crossing_steps(n)
    np.testing.assert_array_equal(k, [12, 36])
    np.testing.assert_allclose(tr.p[k], np.stack([c, c]), atol=1e-10)
    assert np.linalg.norm(tr.p[0] - c) > 0.1
    # quasi-static: the crossing is a repeated 15-D state, nothing else repeats
    S = tr.states()[:-1]
    d = np.linalg.norm(S[:, None] - S[None], axis=-1) + np.eye(n - 1)
    close = np.argwhere(d < 1e-8)
    np.testing.assert_array_equal(close, [[12, 36], [36, 12]])
    assert np.abs(S[12] - S[36]).max() < 1e-9


def test_figure_eight_dynamic_torques_break_the_repeat():
    tr = arm.lissajous_figure_eight(25, torque="dynamic")
    k = arm.lissajous_crossing_steps(25)
    np.testing.assert_allclose(tr.q[k[0]], tr.q[k[1]], atol=1e-9)  # same posture ...
    assert np.abs(tr.qd[k[0]] - tr.qd[k[1]]).max() > 0.1  # ... passed in other directions
    assert np.abs(tr.tau[k[0]] - tr.tau[k[1]]).max() > 0.1  # so another torque
    np.testing.assert_allclose(tr.tau, P.rne(tr.q, tr.qd, tr.qdd), atol=1e-12)
    # q̈ matches finite differences of q̇ along the periodic path (finely sampled)
    tr = arm.lissajous_figure_eight(193, torque="dynamic")
    qdd_fd = (np.roll(tr.qd[:-1], -1, axis=0) - np.roll(tr.qd[:-1], 1, axis=0)) / (2 * tr.t[1])
    scale = np.abs(tr.qdd).max()
    assert np.abs(qdd_fd - tr.qdd[:-1]).max() < 0.01 * scale


def test_figure_eight_bad_input():
    with pytest.raises(ValueError, match="phase"):
        arm.lissajous_figure_eight(49, phase=0.0)
    with pytest.raises(ValueError, match="A"):
        arm.lissajous_figure_eight(49, A=-0.1)
    with pytest.raises(ValueError, match="n_states"):
        arm.lissajous_figure_eight(3)
    with pytest.raises(ValueError, match="inverse kinematics failed"):
        arm.lissajous_figure_eight(25, centre=[1.2, 0.0, 0.6])
    with pytest.raises(ValueError, match="centre"):
        arm.lissajous_figure_eight(25, centre=[0.5, 0.0])


def test_figure_eight_in_a_vertical_plane():
    c = np.array([0.55, -0.15, 0.68])
    tr = arm.lissajous_figure_eight(25, centre=c, A=0.2, B=0.1, plane="yz", q0=P.qn)
    assert tr.closed
    np.testing.assert_allclose(tr.p[:, 0], c[0], atol=1e-10)
    dy, dz = tr.p[:, 1] - c[1], tr.p[:, 2] - c[2]
    np.testing.assert_allclose(dy.max() - dy.min(), 0.4, atol=1e-10)
    np.testing.assert_allclose(
        dz**2, 4 * (0.1 / 0.2) ** 2 * dy**2 * (1 - dy**2 / 0.2**2), atol=1e-10
    )
    np.testing.assert_allclose(tr.p[0], c + [0.0, 0.2, 0.0], atol=1e-10)  # tip of a lobe
    k = arm.lissajous_crossing_steps(25)
    np.testing.assert_allclose(tr.p[k], np.stack([c, c]), atol=1e-10)
    # the swapped plane "zy" puts the A sin φ swing on z
    tz = arm.lissajous_figure_eight(25, centre=c, A=0.1, B=0.05, plane="zy")
    np.testing.assert_allclose(tz.p[:, 0], c[0], atol=1e-10)
    np.testing.assert_allclose(tz.p[:, 2].max() - tz.p[:, 2].min(), 0.2, atol=1e-10)
    for bad in ("xx", "xw", "x", "xyz", 3):
        with pytest.raises(ValueError, match="plane"):
            arm.lissajous_figure_eight(25, plane=bad)


def test_ik_path_backward_shares_the_final_posture():
    p0 = P.fkine(P.qn)[:3, 3]
    end = p0 + [0.0, 0.0, -0.15]
    R = P.fkine(P.qn)[:3, :3]
    q_end = arm.ik_path(end[None], R=R)[0]
    np.testing.assert_allclose(P.fkine(q_end)[:3, 3], end, atol=1e-12)
    # two paths into the same end point, solved backward from the same posture
    a = arm.cartesian_trajectory([p0 + [0.1, -0.1, 0.1], p0, end], 12, R=R, q0=q_end, backward=True)
    b = arm.cartesian_trajectory(
        [p0 + [-0.1, 0.15, 0.0], p0 + [0.0, 0.1, -0.1], end], 9, R=R, q0=q_end, backward=True
    )
    np.testing.assert_array_equal(a.q[-1], q_end)
    np.testing.assert_array_equal(a.states()[-1], b.states()[-1])
    # the same path solved forward lands on the same postures (one IK branch)
    f = arm.cartesian_trajectory([p0 + [0.1, -0.1, 0.1], p0, end], 12, R=R, q0=P.qn)
    np.testing.assert_allclose(f.q, a.q, atol=1e-9)
    # ik_path alone: positions and orientation reached, errors name the argument
    q = arm.ik_path(a.p, R=R)
    np.testing.assert_allclose(P.fkine(q)[:, :3, 3], a.p, atol=1e-11)
    with pytest.raises(ValueError, match="p must have shape"):
        arm.ik_path(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="R must be"):
        arm.ik_path(a.p, R=np.eye(2))
    with pytest.raises(ValueError, match="q0"):
        arm.ik_path(a.p, q0=np.zeros(5))


def test_state_layout_and_torque_modes():
    tr = arm.lissajous_figure_eight(9)
    S = tr.states()
    np.testing.assert_array_equal(S[:, arm.P_SLICE], tr.p)
    np.testing.assert_array_equal(S[:, arm.Q_SLICE], tr.q)
    np.testing.assert_array_equal(S[:, arm.TAU_SLICE], tr.tau)
    assert arm.check_torque("dynamic") == "dynamic"
    with pytest.raises(ValueError, match="torque must be one of"):
        arm.check_torque("static")
