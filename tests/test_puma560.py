"""Tests for seqbook.robots.puma560 against the toolbox's reference values and identities."""

import numpy as np
import pytest

from seqbook.robots import puma560 as P

R_QN = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


def _random_q(rng, n):
    lo, hi = P.QLIM[:, 0], P.QLIM[:, 1]
    return lo + (hi - lo) * rng.random((n, 6))


def test_fkine_reference_values_with_pedestal():
    # the toolbox's reference values imply d1 = 0.67183 (z = 0.67183 + 0.4318 at qz)
    T = P.fkine(P.qz)
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-4)
    np.testing.assert_allclose(T[:3, 3], [0.4521, -0.15005, 1.10363], atol=1e-4)
    T = P.fkine(P.qn)
    np.testing.assert_allclose(T[:3, :3], R_QN, atol=1e-4)
    np.testing.assert_allclose(T[:3, 3], [0.596303, -0.15005, 0.657476], atol=1e-4)
    np.testing.assert_allclose(T[3], [0, 0, 0, 1], atol=0)


def test_no_pedestal_model_is_shifted_by_d1():
    m0 = P.Puma560(pedestal=False)
    q = _random_q(np.random.default_rng(1), 20)
    diff = P.fkine(q)[..., :3, 3] - m0.fkine(q)[..., :3, 3]
    np.testing.assert_allclose(diff, np.broadcast_to([0, 0, P.PEDESTAL], diff.shape), atol=1e-12)
    np.testing.assert_allclose(P.fkine(q)[..., :3, :3], m0.fkine(q)[..., :3, :3], atol=1e-12)


def test_link_frames_shape_and_rotations():
    q = _random_q(np.random.default_rng(2), 5).reshape(5, 1, 6)
    T = P.link_frames(q)
    assert T.shape == (5, 1, 7, 4, 4)
    np.testing.assert_allclose(T[..., 0, :, :], np.broadcast_to(np.eye(4), (5, 1, 4, 4)))
    R = T[..., :3, :3]
    np.testing.assert_allclose(
        R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    np.testing.assert_allclose(T[..., 6, :, :], P.fkine(q), atol=0)


def test_segments_contract():
    rng = np.random.default_rng(3)
    q = _random_q(rng, 7)
    S = P.segments(q)
    assert S.shape == (7, len(P.SEGMENT_RADII), 2, 3)
    assert len(P.SEGMENT_NAMES) == len(P.SEGMENT_RADII)
    assert np.all(P.SEGMENT_RADII > 0)
    lengths = np.linalg.norm(S[..., 1, :] - S[..., 0, :], axis=-1)
    expected = [P.PEDESTAL, 0.15005, 0.4318, 0.0203, 0.4318, P.HAND_LENGTH]
    np.testing.assert_allclose(lengths, np.broadcast_to(expected, lengths.shape), atol=1e-12)
    # a connected chain from the floor to the wrist centre, then the hand
    np.testing.assert_allclose(S[:, 1:, 0], S[:, :-1, 1], atol=1e-12)
    np.testing.assert_allclose(S[:, 0, 0], np.zeros((7, 3)), atol=1e-12)
    np.testing.assert_allclose(S[:, 5, 0], P.fkine(q)[:, :3, 3], atol=1e-12)


def test_bad_joint_vectors():
    with pytest.raises(ValueError, match="shape"):
        P.fkine(np.zeros(5))
    with pytest.raises(ValueError, match="joint 2"):
        P.fkine([0, np.nan, 0, 0, 0, 0])
    q = P.qz.copy()
    q[2] = np.deg2rad(60)
    with pytest.raises(ValueError, match=r"joint 3 = 60 deg .*\[-225, 45\]"):
        P.check_joints(q)
    with pytest.raises(TypeError):
        P.Puma560(pedestal="yes")
    for pose in (P.qz, P.qr, P.qs, P.qn):
        P.check_joints(pose)


def test_gravity_load_reference_qn():
    np.testing.assert_allclose(P.gravload(P.qn), [0, 31.6399, 6.0351, 0, 0.0283, 0], atol=1e-4)
    # d1 does not change any torque
    np.testing.assert_allclose(
        P.Puma560(pedestal=False).gravload(P.qn), P.gravload(P.qn), atol=1e-12
    )


def test_inverse_dynamics_reference_qn_with_friction():
    one = np.ones(6)
    tau = P.rne(P.qn, one, one)
    np.testing.assert_allclose(
        tau, [32.4952, 60.867, 17.7436, 1.45452, 1.29911, 0.713781], atol=1e-4
    )
    # the friction part is G² B q̇ + |G| Tc⁺ at q̇ = 1
    fr = P.rne(P.qn, one, one) - P.rne(P.qn, one, one, friction=False)
    np.testing.assert_allclose(
        fr, P.PUMA560.G**2 * P.PUMA560.B + np.abs(P.PUMA560.G) * P.PUMA560.Tc[:, 0]
    )
    np.testing.assert_allclose(
        P.friction(-one),
        P.PUMA560.G**2 * P.PUMA560.B * -1 + np.abs(P.PUMA560.G) * P.PUMA560.Tc[:, 1],
    )
    np.testing.assert_allclose(P.friction(np.zeros(6)), 0.0)


def test_jacobian_matches_finite_differences():
    rng = np.random.default_rng(4)
    q = _random_q(rng, 6)
    J = P.jacobian(q)
    h = 1e-6
    for j in range(6):
        dq = np.zeros(6)
        dq[j] = h
        Tp, Tm = P.fkine(q + dq), P.fkine(q - dq)
        dp = (Tp[:, :3, 3] - Tm[:, :3, 3]) / (2 * h)
        # angular velocity from dR/dq Rᵀ = [ω]x
        dR = (Tp[:, :3, :3] - Tm[:, :3, :3]) / (2 * h)
        W = dR @ np.swapaxes(P.fkine(q)[:, :3, :3], 1, 2)
        w = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
        np.testing.assert_allclose(J[:, :3, j], dp, atol=1e-8)
        np.testing.assert_allclose(J[:, 3:, j], w, atol=1e-8)


def test_jacobian_dot_qd_matches_finite_differences():
    rng = np.random.default_rng(5)
    q = _random_q(rng, 5)
    qd = rng.normal(size=(5, 6))
    h = 1e-6
    Jdot = (P.jacobian(q + h * qd) - P.jacobian(q - h * qd)) / (2 * h)
    expected = (Jdot @ qd[..., None])[..., 0]
    np.testing.assert_allclose(P.jacobian_dot_qd(q, qd), expected, atol=1e-6)


def test_inertia_symmetric_positive_definite():
    q = _random_q(np.random.default_rng(6), 50)
    for motor in (True, False):
        M = P.inertia(q, motor=motor)
        assert M.shape == (50, 6, 6)
        np.testing.assert_allclose(M, np.swapaxes(M, 1, 2), atol=1e-12)
        assert np.linalg.eigvalsh(M).min() > 0
    # reflected motor inertia sits on the diagonal only
    D = P.inertia(q) - P.inertia(q, motor=False)
    np.testing.assert_allclose(
        D, np.broadcast_to(np.diag(P.PUMA560.G**2 * P.PUMA560.Jm), D.shape), atol=1e-12
    )


def test_rne_equals_matrix_form():
    rng = np.random.default_rng(7)
    q = _random_q(rng, 30)
    qd, qdd = rng.normal(size=(2, 30, 6))
    tau = P.rne(q, qd, qdd)
    M = P.inertia(q)
    matrix_form = (M @ qdd[..., None])[..., 0] + P.coriolis(q, qd) + P.gravload(q) + P.friction(qd)
    np.testing.assert_allclose(tau, matrix_form, atol=1e-10)
    # kinetic energy: c(q, q̇)·q̇ = ½ q̇ᵀ Ṁ q̇ (Ṁ − 2C is skew), checked by finite differences
    h = 1e-6
    Mdot = (P.inertia(q + h * qd, motor=False) - P.inertia(q - h * qd, motor=False)) / (2 * h)
    lhs = np.einsum("ni,ni->n", P.coriolis(q, qd), qd)
    rhs = 0.5 * np.einsum("ni,nij,nj->n", qd, Mdot, qd)
    np.testing.assert_allclose(lhs, rhs, atol=1e-6)


def test_gravity_load_is_gradient_of_potential_energy():
    # τ_g = ∂U/∂q with U = −Σ m_i gᵀ c_i (centres of mass in the world frame)
    q = _random_q(np.random.default_rng(8), 4)
    m = P.PUMA560

    def U(qq):
        T = m.link_frames(qq)[..., 1:, :, :]
        c = (T[..., :3, :3] @ m.r[..., None])[..., 0] + T[..., :3, 3]
        return -np.einsum("i,...ij,j->...", m.m, c, m.gravity)

    h = 1e-6
    grad = np.stack([(U(q + h * e) - U(q - h * e)) / (2 * h) for e in np.eye(6)], axis=-1)
    np.testing.assert_allclose(m.gravload(q), grad, atol=1e-6)


def test_batch_equals_single():
    rng = np.random.default_rng(9)
    q = _random_q(rng, 12).reshape(3, 4, 6)
    qd, qdd = rng.normal(size=(2, 3, 4, 6))
    funcs = [
        (P.fkine, (q,)),
        (P.link_frames, (q,)),
        (P.segments, (q,)),
        (P.jacobian, (q,)),
        (P.jacobian_dot_qd, (q, qd)),
        (P.rne, (q, qd, qdd)),
        (P.gravload, (q,)),
        (P.inertia, (q,)),
        (P.coriolis, (q, qd)),
    ]
    for f, args in funcs:
        batch = f(*args)
        for a in range(3):
            for b in range(4):
                single = f(*(x[a, b] for x in args))
                np.testing.assert_allclose(batch[a, b], single, atol=1e-12, err_msg=f.__name__)
    # broadcasting a single q against many q̇
    np.testing.assert_allclose(P.rne(P.qn, qd, qdd)[1, 2], P.rne(P.qn, qd[1, 2], qdd[1, 2]))


def test_ik_round_trip_full_pose():
    rng = np.random.default_rng(10)
    q = _random_q(rng, 100)
    T = P.fkine(q)
    # seeded near the answer: always solved; away from the elbow and wrist singularities
    # (well-conditioned Jacobian) the same configuration comes back
    seed = np.clip(q + 0.05 * rng.normal(size=q.shape), P.QLIM[:, 0], P.QLIM[:, 1])
    r = P.ik(T, seed)
    assert r.converged.all()
    np.testing.assert_allclose(P.fkine(r.q), T, atol=1e-9)
    regular = np.linalg.cond(P.jacobian(q)) < 30
    assert regular.sum() > 50
    np.testing.assert_allclose(r.q[regular], q[regular], atol=1e-7)
    # from the nominal pose with random restarts: DLS is local, so a few poses near the
    # joint limits may be missed, but every reported solution is exact and inside the limits
    r = P.ik(T, restarts=10, rng=np.random.default_rng(0))
    assert r.converged.mean() >= 0.95
    Tq = P.fkine(r.q[r.converged])
    np.testing.assert_allclose(Tq, T[r.converged], atol=1e-9)
    np.testing.assert_array_equal(r.residual <= 1e-10, r.converged)
    P.check_joints(r.q)


def test_ik_round_trip_position_only():
    rng = np.random.default_rng(11)
    q = _random_q(rng, 100)
    p = P.fkine(q)[:, :3, 3]
    r = P.ik_position(p, restarts=5, rng=np.random.default_rng(1))
    assert r.converged.mean() >= 0.98
    np.testing.assert_allclose(P.fkine(r.q)[r.converged, :3, 3], p[r.converged], atol=1e-9)
    assert r.q.shape == (100, 6) and r.residual.shape == (100,)


def test_ik_unreachable_target_is_reported():
    far = np.array([[2.0, 0.0, 0.7], [0.0, 0.0, 3.0]])
    r = P.ik_position(far, restarts=3, rng=np.random.default_rng(2))
    assert not r.converged.any()
    # the residual is at least the distance beyond the reach of the arm (~0.92 m from the shoulder)
    assert np.all(r.residual > 0.9)
    T = P.fkine(P.qn).copy()
    T[:3, 3] = [1.5, 0.0, 0.7]
    r = P.ik(T)
    assert not r.converged and r.residual > 0.4
    P.check_joints(r.q)


def test_ik_bad_input():
    with pytest.raises(ValueError, match="NaN"):
        P.ik_position([np.nan, 0.0, 0.5])
    T = P.fkine(P.qn).copy()
    T[0, 3] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        P.ik(T)
    with pytest.raises(ValueError, match="shape"):
        P.ik(np.eye(3))
    T = P.fkine(P.qn).copy()
    T[:3, :3] *= 2
    with pytest.raises(ValueError, match="rotation"):
        P.ik(T)
    bad_seed = P.qn.copy()
    bad_seed[4] = np.deg2rad(120)
    with pytest.raises(ValueError, match=r"q0: joint 5 = 120 deg"):
        P.ik(P.fkine(P.qn), q0=bad_seed)
    with pytest.raises(TypeError, match="rng"):
        P.ik(P.fkine(P.qn), restarts=2)


def test_ik_batch_equals_single():
    rng = np.random.default_rng(12)
    q = _random_q(rng, 6).reshape(2, 3, 6)
    T = P.fkine(q)
    seed = np.clip(q + 0.1 * rng.normal(size=q.shape), P.QLIM[:, 0], P.QLIM[:, 1])
    batch = P.ik(T, seed)
    assert batch.q.shape == (2, 3, 6) and batch.converged.shape == (2, 3)
    for a in range(2):
        for b in range(3):
            single = P.ik(T[a, b], seed[a, b])
            np.testing.assert_allclose(batch.q[a, b], single.q, atol=1e-12)
            assert batch.converged[a, b] == single.converged
