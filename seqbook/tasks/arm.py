"""Trajectories of the PUMA 560 arm: the demonstrations of the sequence-memory chapters.

Araújo & Barreto (2002, Sec. III) store and recall trajectories of a PUMA 560 as sequences of
sensory states ``s = [p; θ; τ]``: end-effector position (3), joint angles (6) and joint torques
(6), 15 numbers per state. This module makes such trajectories:

- ``joint_trajectory``: minimum-jerk interpolation through joint-space via-points;
- ``cartesian_trajectory``: minimum-jerk interpolation of the hand position through Cartesian
  via-points with a constant hand orientation, solved by inverse kinematics step by step
  (each step seeded from the previous solution; a step that does not converge raises);
- ``follow_path``: the joints along any sampled Cartesian path (position, velocity and
  acceleration of the hand), by ``ik_path`` and the Jacobian;
- ``lissajous_figure_eight``: a closed figure-eight of the hand, a 1:2 Lissajous curve in a
  plane spanned by two world axes (``plane="xy"`` horizontal, ``"yz"`` vertical, facing the arm).

Each returns an ``ArmTrajectory``; ``.states()`` gives the ``(n, 15)`` array of states, laid
out as ``P_SLICE``, ``Q_SLICE``, ``TAU_SLICE``. ``ik_path`` is the one routine that solves the
inverse kinematics along a path of hand positions (seeded step by step, forward or backward).

Torques
-------
``torque="quasi-static"`` (the default for the sequence-memory experiments) stores the gravity
load at each posture, ``τ = g(q)``: the torque that holds the arm still there. A posture that
repeats (the crossing of the figure-eight) then gives a repeated 15-D state, as the paper's
crossing neuron needs (its Fig. 8). ``torque="dynamic"`` stores the full inverse dynamics
``τ = M(q) q̈ + c(q, q̇) + g(q) + friction(q̇)`` (recursive Newton–Euler with the toolbox's motor
inertia and friction), with the analytic joint velocities and accelerations of the trajectory
(for a closed curve they are periodic by construction); the two passes through the crossing
then differ in velocity, so in τ, and the crossing is no longer a repeated state.

Examples
--------
>>> import numpy as np
>>> from seqbook.tasks import arm
>>> via = np.array([[0.0, -0.5, 0.3, 0.0, 0.2, 0.0], [0.3, -0.3, 0.2, 0.0, 0.4, 0.1]])
>>> tr = arm.joint_trajectory(via, 5)
>>> tr.states().shape  # 5 states of [p (3), q (6), tau (6)]
(5, 15)
>>> bool(np.allclose(tr.states()[-1, arm.Q_SLICE], via[-1]))
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seqbook._checks import check_int
from seqbook.robots.puma560 import PUMA560, Puma560, check_joints, qn
from seqbook.tasks.minjerk import MinJerkSpline

__all__ = [
    "ArmTrajectory",
    "P_SLICE",
    "Q_SLICE",
    "TAU_SLICE",
    "TORQUE_MODES",
    "cartesian_trajectory",
    "check_torque",
    "follow_path",
    "ik_path",
    "joint_trajectory",
    "lissajous_crossing_steps",
    "lissajous_figure_eight",
]

TORQUE_MODES = ("quasi-static", "dynamic")
#: where p (3), θ (6) and τ (6) sit in a 15-D state ``s = [p; θ; τ]``
P_SLICE, Q_SLICE, TAU_SLICE = slice(0, 3), slice(3, 9), slice(9, 15)


@dataclass(frozen=True)
class ArmTrajectory:
    """A sampled arm trajectory.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Times [s].
    p : ndarray, shape (n, 3)
        End-effector (wrist-centre) positions [m], world frame, from the forward kinematics
        of ``q``.
    q, qd, qdd : ndarray, shape (n, 6)
        Joint angles [rad], velocities [rad/s], accelerations [rad/s²].
    tau : ndarray, shape (n, 6)
        Joint torques [N m] (see ``torque``).
    torque : str
        ``"quasi-static"`` (gravity load) or ``"dynamic"`` (inverse dynamics).
    closed : bool
        True when the last state repeats the first (a closed curve; the repeat is exact).
    name : str
        A label for tables and legends.
    """

    t: np.ndarray
    p: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    torque: str
    closed: bool = False
    name: str = ""

    @property
    def n(self) -> int:
        """Number of states."""
        return self.t.shape[0]

    def states(self) -> np.ndarray:
        """The sensory states of Araújo & Barreto (2002): ``s = [p; θ; τ]``, shape (n, 15).

        Columns ``P_SLICE`` hold ``p``, ``Q_SLICE`` hold ``θ`` and ``TAU_SLICE`` hold ``τ``.
        """
        return np.concatenate([self.p, self.q, self.tau], axis=1)


def check_torque(torque: str) -> str:
    """Return ``torque`` if it is one of ``TORQUE_MODES``, else raise ``ValueError``."""
    if torque not in TORQUE_MODES:
        raise ValueError(f"torque must be one of {TORQUE_MODES}, got {torque!r}")
    return torque


def _check_n_states(n_states) -> int:
    return check_int("n_states", n_states, minimum=2)


def _model(model: Puma560 | None) -> Puma560:
    if model is None:
        return PUMA560
    if not isinstance(model, Puma560):
        raise TypeError(f"model must be a Puma560, got {type(model).__name__}")
    return model


def _torques(model: Puma560, q, qd, qdd, *, torque: str) -> np.ndarray:
    """Joint torques along a trajectory: gravity only (quasi-static) or the full RNE."""
    if torque == "quasi-static":
        return model.gravload(q)
    return model.rne(q, qd, qdd)


def joint_trajectory(
    via_q,
    n_states: int,
    *,
    duration: float = 2.0,
    times=None,
    torque: str = "quasi-static",
    model: Puma560 | None = None,
) -> ArmTrajectory:
    """Minimum-jerk joint-space trajectory through via-postures, rest to rest.

    Parameters
    ----------
    via_q : array_like, shape (m, 6)
        Via-postures [rad], m >= 2, each inside ``QLIM``.
    n_states : int
        Number of states, uniform in time, both ends included.
    duration : float
        Total time [s] (via-points equally spaced in time unless ``times`` is given).
    times : array_like, shape (m,), optional
        Passage times of the via-postures.
    torque : {"quasi-static", "dynamic"}
        Gravity load at each posture, or full inverse dynamics (see the module docstring).
    model : Puma560, optional
        Default ``PUMA560``.

    Returns
    -------
    ArmTrajectory

    Raises
    ------
    ValueError
        A via-posture outside the limits, or a sample outside them (the spline can overshoot
        between via-points); the message names the joint and the state index.
    """
    model = _model(model)
    torque = check_torque(torque)
    n_states = _check_n_states(n_states)
    via_q = check_joints(via_q, "via_q")
    if via_q.ndim != 2 or via_q.shape[0] < 2:
        raise ValueError(f"via_q must have shape (m, 6) with m >= 2, got {via_q.shape}")
    t, q, qd, qdd = MinJerkSpline(via_q, times=times, duration=duration).sample(n_states)
    check_joints(q, "joint_trajectory state")
    p = model.fkine(q)[:, :3, 3]
    return ArmTrajectory(t, p, q, qd, qdd, _torques(model, q, qd, qdd, torque=torque), torque)


def _hand_pose(model: Puma560, R, q0) -> tuple[np.ndarray, np.ndarray]:
    """The checked seed ``q0`` (default ``qn``) and orientation ``R`` (default: that at q0)."""
    q0 = check_joints(qn if q0 is None else q0, "q0")
    if q0.shape != (6,):
        raise ValueError(f"q0 must be one posture of shape (6,), got {q0.shape}")
    if R is None:
        R = model.fkine(q0)[:3, :3]
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3):
        raise ValueError(f"R must be a 3x3 rotation matrix, got shape {R.shape}")
    return q0, R


def ik_path(
    p,
    *,
    R=None,
    q0=None,
    backward: bool = False,
    model: Puma560 | None = None,
    tol: float = 1e-12,
    max_iter: int = 200,
) -> np.ndarray:
    """Joint angles that put the hand at each point of a path, with one fixed orientation.

    Full-pose inverse kinematics (``Puma560.ik``: position ``p[k]``, orientation ``R``) is
    solved point by point, each seeded from the solution of its neighbour, so the arm stays
    on one branch of the inverse kinematics. ``backward=True`` solves from the last point to
    the first, ``q0`` seeding the last one: paths that end at the same point, solved backward
    from the same posture, then end in the same posture to the last bit.

    Parameters
    ----------
    p : array_like, shape (n, 3)
        Wrist-centre positions [m], world frame, n >= 1.
    R : array_like, shape (3, 3), optional
        Hand orientation; default the orientation at ``q0``.
    q0 : array_like, shape (6,), optional
        Seed of the first solve (of the last point when ``backward``), checked against the
        limits; default ``qn``.
    backward : bool
        Solve from the end of the path to its start.
    model : Puma560, optional
        Default ``PUMA560``.
    tol, max_iter
        Passed to ``Puma560.ik``.

    Returns
    -------
    q : ndarray, shape (n, 6)
        Joint angles [rad]; ``fkine(q[k])`` is at ``p[k]`` within ``tol``.

    Raises
    ------
    ValueError
        Bad shapes or NaN; a point whose inverse kinematics does not converge (the message
        names the state, the target and the residual).
    """
    model = _model(model)
    p = np.asarray(p, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < 1:
        raise ValueError(f"p must have shape (n, 3) with n >= 1, got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("p contains NaN or inf")
    q_prev, R = _hand_pose(model, R, q0)
    n = p.shape[0]
    T = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    T[:, :3, :3] = R
    T[:, :3, 3] = p
    q = np.empty((n, 6))
    order = range(n - 1, -1, -1) if backward else range(n)
    for k in order:  # the one loop over the path: each point seeded from its neighbour
        res = model.ik(T[k], q_prev, tol=tol, max_iter=max_iter)
        if not res.converged:
            raise ValueError(
                f"inverse kinematics failed at state {k} of {n}: target p = {p[k]} m "
                f"(residual {float(res.residual):.3g} > tol {tol:g}); the path leaves the "
                "reachable workspace for this hand orientation or crosses a joint limit"
            )
        q[k] = q_prev = res.q
    return q


def follow_path(
    t,
    p,
    pd,
    pdd,
    *,
    R=None,
    q0=None,
    backward: bool = False,
    torque: str = "quasi-static",
    model: Puma560 | None = None,
    tol: float = 1e-12,
    max_iter: int = 200,
) -> ArmTrajectory:
    """Joint trajectory that moves the hand along a sampled Cartesian path, orientation fixed.

    The joint angles come from ``ik_path`` (state by state, each seeded from its neighbour).
    Joint velocities and accelerations follow from the Jacobian: ``q̇ = J⁻¹ [ṗ; 0]`` and
    ``q̈ = J⁻¹ ([p̈; 0] − J̇ q̇)`` (the hand does not rotate).

    Parameters
    ----------
    t : array_like, shape (n,)
        Times [s].
    p, pd, pdd : array_like, shape (n, 3)
        Hand position [m], velocity [m/s] and acceleration [m/s²], world frame.
    R, q0, backward, tol, max_iter
        As in ``ik_path`` (default orientation: the one at ``q0 = qn``).
    torque : {"quasi-static", "dynamic"}
    model : Puma560, optional

    Returns
    -------
    ArmTrajectory

    Raises
    ------
    ValueError
        Bad shapes or NaN; a step whose inverse kinematics does not converge (see
        ``ik_path``); a singular Jacobian on the path.
    """
    model = _model(model)
    torque = check_torque(torque)
    t = np.asarray(t, dtype=float)
    n = t.shape[0] if t.ndim == 1 else -1
    arrays = {}
    for name, x in (("p", p), ("pd", pd), ("pdd", pdd)):
        x = np.asarray(x, dtype=float)
        if x.shape != (n, 3):
            raise ValueError(f"{name} must have shape (n, 3) with n = len(t) = {n}, got {x.shape}")
        if not np.all(np.isfinite(x)):
            raise ValueError(f"{name} contains NaN or inf")
        arrays[name] = x
    p, pd, pdd = arrays["p"], arrays["pd"], arrays["pdd"]
    q = ik_path(p, R=R, q0=q0, backward=backward, model=model, tol=tol, max_iter=max_iter)
    J = model.jacobian(q)
    cond = np.linalg.cond(J)
    if np.any(cond > 1e8):
        k = int(np.argmax(cond))
        raise ValueError(f"the Jacobian is singular at state {k} (condition number {cond[k]:.3g})")
    xd = np.concatenate([pd, np.zeros((n, 3))], axis=1)
    qd = np.linalg.solve(J, xd[..., None])[..., 0]
    xdd = np.concatenate([pdd, np.zeros((n, 3))], axis=1)
    qdd = np.linalg.solve(J, (xdd - model.jacobian_dot_qd(q, qd))[..., None])[..., 0]
    p_fk = model.fkine(q)[:, :3, 3]
    return ArmTrajectory(t, p_fk, q, qd, qdd, _torques(model, q, qd, qdd, torque=torque), torque)


def cartesian_trajectory(
    via_p,
    n_states: int,
    *,
    R=None,
    q0=None,
    backward: bool = False,
    duration: float = 2.0,
    times=None,
    torque: str = "quasi-static",
    model: Puma560 | None = None,
    tol: float = 1e-12,
    max_iter: int = 200,
) -> ArmTrajectory:
    """Minimum-jerk Cartesian trajectory of the hand through via-points, orientation fixed.

    The hand position follows the minimum-jerk spline through ``via_p`` (rest to rest,
    ``seqbook.tasks.minjerk``); the joints follow by inverse kinematics (see ``follow_path``).

    Parameters
    ----------
    via_p : array_like, shape (m, 3)
        Via-positions of the wrist centre [m], world frame, m >= 2.
    n_states : int
        Number of states, uniform in time, both ends included.
    R, q0, backward, torque, model, tol, max_iter
        As in ``follow_path`` (default orientation: the hand orientation at ``q0 = qn``).
    duration, times
        As in ``joint_trajectory``.

    Returns
    -------
    ArmTrajectory
    """
    via_p = np.asarray(via_p, dtype=float)
    if via_p.ndim != 2 or via_p.shape[1] != 3 or via_p.shape[0] < 2:
        raise ValueError(f"via_p must have shape (m, 3) with m >= 2, got {via_p.shape}")
    n_states = _check_n_states(n_states)
    t, p, pd, pdd = MinJerkSpline(via_p, times=times, duration=duration).sample(n_states)
    return follow_path(
        t,
        p,
        pd,
        pdd,
        R=R,
        q0=q0,
        backward=backward,
        torque=torque,
        model=model,
        tol=tol,
        max_iter=max_iter,
    )


def _check_plane(plane) -> tuple[int, int]:
    axes = {"x": 0, "y": 1, "z": 2}
    if not (isinstance(plane, str) and len(plane) == 2 and set(plane) <= set(axes)) or (
        plane[0] == plane[1]
    ):
        raise ValueError(
            f"plane must name two different world axes, e.g. 'xy' or 'yz', got {plane!r}"
        )
    return axes[plane[0]], axes[plane[1]]


def lissajous_crossing_steps(n_states: int, phase: float = np.pi / 2) -> np.ndarray:
    """Indices of the states of ``lissajous_figure_eight`` that lie on the crossing point.

    The crossing of ``u = c_u + A sin φ, v = c_v + B sin 2φ`` is at ``φ ≡ 0 (mod π)``
    (whatever the plane); it is sampled only when the phase grid hits it (with the default
    phase π/2: when ``n_states − 1`` is a multiple of 4, e.g. 25, 49, 97). The closing state
    (equal to the first) is not counted.

    Returns
    -------
    ndarray of int
    """
    n_states = _check_n_states(n_states)
    k = np.arange(n_states - 1)
    phi = phase + 2.0 * np.pi * k / (n_states - 1)
    return k[np.abs(np.sin(phi)) < 1e-9]


def lissajous_figure_eight(
    n_states: int = 49,
    centre=None,
    A: float = 0.15,
    B: float = 0.1,
    *,
    plane: str = "xy",
    phase: float = np.pi / 2,
    duration: float = 4.0,
    R=None,
    q0=None,
    torque: str = "quasi-static",
    model: Puma560 | None = None,
    tol: float = 1e-12,
    max_iter: int = 200,
) -> ArmTrajectory:
    """A closed figure-eight of the hand: a 1:2 Lissajous curve in a plane of two world axes.

    With ``plane = "uv"`` (two of x, y, z): ``u = c_u + A sin φ``, ``v = c_v + B sin 2φ`` and
    the third coordinate stays at the centre's, with ``φ = phase + ω t`` and
    ``ω = 2π / duration``, sampled at ``n_states`` equally spaced times over one period.
    ``"xy"`` (the default) is a horizontal eight at the height of the centre, ``"yz"`` a
    vertical one facing the arm (the lobes side by side along y). The curve is closed: the
    last state equals the first (copied exactly). The hand orientation is constant, so a
    posture, and with quasi-static torques the whole 15-D state, repeats where the path
    crosses itself (``φ = 0`` and ``π``).

    Araújo & Barreto (2002, Sec. III) use a 49-state figure-eight of a PUMA 560 but do not
    give its parametrisation; a Lissajous curve is our choice (``seqbook.tasks.araujo`` fixes
    the plane, centre and amplitudes used there). The default phase π/2 starts at the tip of
    a lobe, a quarter period away from the crossing, as a trajectory must not start at its
    repeated state.

    Parameters
    ----------
    n_states : int
        Number of states including the closing one (the paper uses 25, 49 and 97).
    centre : array_like, shape (3,), optional
        Crossing point [m], world frame; default the wrist-centre position at ``qn``
        (0.596, −0.150, 0.657 m with the pedestal).
    A, B : float
        Half-widths [m] along the first and the second axis of ``plane``.
    plane : str
        Two different letters of ``"xyz"``: the axis of ``A sin φ``, then that of ``B sin 2φ``.
    phase : float
        Start phase [rad]; must not be a multiple of π (the crossing).
    duration : float
        Period [s].
    R, q0, torque, model, tol, max_iter
        As in ``follow_path``.

    Returns
    -------
    ArmTrajectory
        ``n_states`` states, ``closed=True``; ``lissajous_crossing_steps(n_states, phase)``
        gives the indices of the two crossing passes when the sampling hits them.

    Raises
    ------
    ValueError
        Bad parameters; the path is not reachable (inverse kinematics fails) or the closing
        posture differs from the first one (the arm changed branch).
    """
    model = _model(model)
    torque = check_torque(torque)
    n_states = _check_n_states(n_states)
    if n_states < 5:
        raise ValueError(f"n_states must be >= 5 for a figure-eight, got {n_states}")
    iu, iv = _check_plane(plane)
    for name, v in (("A", A), ("B", B), ("duration", duration)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive finite number, got {v}")
    if not np.isfinite(phase) or abs(np.sin(phase)) < 1e-6:
        raise ValueError(
            f"phase must not be a multiple of π (the start would be the crossing), got {phase}"
        )
    if centre is None:
        centre = model.fkine(qn)[:3, 3]
    c = np.asarray(centre, dtype=float)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise ValueError(f"centre must be a finite point of shape (3,), got {centre!r}")
    w = 2.0 * np.pi / duration
    k = np.arange(n_states)
    t = duration * k / (n_states - 1)
    phi = phase + 2.0 * np.pi * k / (n_states - 1)
    s1, c1, s2, c2 = np.sin(phi), np.cos(phi), np.sin(2 * phi), np.cos(2 * phi)
    p = np.broadcast_to(c, (n_states, 3)).copy()
    pd = np.zeros((n_states, 3))
    pdd = np.zeros((n_states, 3))
    p[:, iu] += A * s1
    p[:, iv] += B * s2
    pd[:, iu], pd[:, iv] = w * (A * c1), w * (2.0 * B * c2)
    pdd[:, iu], pdd[:, iv] = -(w**2) * (A * s1), -(w**2) * (4.0 * B * s2)
    traj = follow_path(
        t, p, pd, pdd, R=R, q0=q0, torque=torque, model=model, tol=tol, max_iter=max_iter
    )
    gap = np.abs(traj.q[-1] - traj.q[0]).max()
    if gap > 1e-6:
        raise ValueError(
            f"the closing posture differs from the first by {gap:.3g} rad: the arm changed "
            "inverse-kinematics branch on the way round; move the centre or shrink A, B"
        )
    fields = {}
    for name in ("p", "q", "qd", "qdd", "tau"):
        x = getattr(traj, name).copy()
        x[-1] = x[0]  # closed: the last state is the first one
        fields[name] = x
    return ArmTrajectory(t=t, torque=traj.torque, closed=True, **fields)
