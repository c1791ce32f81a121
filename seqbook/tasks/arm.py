"""Trajectories of the PUMA 560 arm: the demonstrations of the sequence-memory chapters.

Araújo & Barreto (2002, Sec. III) store and recall trajectories of a PUMA 560 as sequences of
sensory states ``s = [p; θ; τ]``: end-effector position (3), joint angles (6) and joint torques
(6), 15 numbers per state. This module makes such trajectories:

- ``joint_trajectory``: minimum-jerk interpolation through joint-space via-points;
- ``cartesian_trajectory``: minimum-jerk interpolation of the hand position through Cartesian
  via-points with a constant hand orientation, solved by inverse kinematics step by step
  (each step seeded from the previous solution; a step that does not converge raises);
- ``lissajous_figure_eight``: a closed figure-eight of the hand in a horizontal plane.

Each returns an ``ArmTrajectory``; ``.states()`` gives the ``(n, 15)`` array of states.

Torques
-------
``torque="quasi-static"`` (the default for the sequence-memory experiments) stores the gravity
load at each posture, ``τ = g(q)``: the torque that holds the arm still there. A posture that
repeats (the crossing of the figure-eight) then gives a repeated 15-D state, as the paper's
crossing neuron needs (its Fig. 8). ``torque="dynamic"`` stores the full inverse dynamics
``τ = M(q) q̈ + c(q, q̇) + g(q) + friction(q̇)`` (recursive Newton–Euler with the toolbox's motor
inertia and friction); the two passes through the crossing then differ in velocity, so in τ,
and the crossing is no longer a repeated state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seqbook.robots.puma560 import PUMA560, Puma560, check_joints, qn
from seqbook.tasks.minjerk import MinJerkSpline

__all__ = [
    "ArmTrajectory",
    "TORQUE_MODES",
    "cartesian_trajectory",
    "follow_path",
    "joint_trajectory",
    "lissajous_crossing_steps",
    "lissajous_figure_eight",
]

TORQUE_MODES = ("quasi-static", "dynamic")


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
    """

    t: np.ndarray
    p: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    torque: str

    @property
    def n(self) -> int:
        """Number of states."""
        return self.t.shape[0]

    def states(self) -> np.ndarray:
        """The sensory states of Araújo & Barreto (2002): ``s = [p; θ; τ]``, shape (n, 15)."""
        return np.concatenate([self.p, self.q, self.tau], axis=1)


def _check_torque(torque: str) -> str:
    if torque not in TORQUE_MODES:
        raise ValueError(f"torque must be one of {TORQUE_MODES}, got {torque!r}")
    return torque


def _check_n_states(n_states) -> int:
    if isinstance(n_states, bool) or not isinstance(n_states, (int, np.integer)) or n_states < 2:
        raise ValueError(f"n_states must be an integer >= 2, got {n_states!r}")
    return int(n_states)


def _model(model: Puma560 | None) -> Puma560:
    if model is None:
        return PUMA560
    if not isinstance(model, Puma560):
        raise TypeError(f"model must be a Puma560, got {type(model).__name__}")
    return model


def _torques(model: Puma560, q, qd, qdd, torque: str) -> np.ndarray:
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
    torque = _check_torque(torque)
    n_states = _check_n_states(n_states)
    via_q = check_joints(via_q, "via_q")
    if via_q.ndim != 2 or via_q.shape[0] < 2:
        raise ValueError(f"via_q must have shape (m, 6) with m >= 2, got {via_q.shape}")
    t, q, qd, qdd = MinJerkSpline(via_q, times=times, duration=duration).sample(n_states)
    check_joints(q, "joint_trajectory state")
    p = model.fkine(q)[:, :3, 3]
    return ArmTrajectory(t, p, q, qd, qdd, _torques(model, q, qd, qdd, torque), torque)


def follow_path(
    t,
    p,
    pd,
    pdd,
    *,
    R=None,
    q0=None,
    torque: str = "quasi-static",
    model: Puma560 | None = None,
    tol: float = 1e-12,
    max_iter: int = 200,
) -> ArmTrajectory:
    """Joint trajectory that moves the hand along a sampled Cartesian path, orientation fixed.

    Inverse kinematics (full pose, position ``p[k]`` and orientation ``R``) is solved state
    by state, each seeded from the previous solution (the first from ``q0``), so the arm stays
    on one branch of the inverse kinematics. Joint velocities and accelerations follow from
    the Jacobian: ``q̇ = J⁻¹ [ṗ; 0]`` and ``q̈ = J⁻¹ ([p̈; 0] − J̇ q̇)`` (the hand does not
    rotate).

    Parameters
    ----------
    t : array_like, shape (n,)
        Times [s].
    p, pd, pdd : array_like, shape (n, 3)
        Hand position [m], velocity [m/s] and acceleration [m/s²], world frame.
    R : array_like, shape (3, 3), optional
        Hand orientation; default the orientation at ``q0``.
    q0 : array_like, shape (6,), optional
        Seed of the first inverse kinematics (checked against the limits); default ``qn``.
    torque : {"quasi-static", "dynamic"}
    model : Puma560, optional
    tol, max_iter
        Passed to ``Puma560.ik``.

    Returns
    -------
    ArmTrajectory

    Raises
    ------
    ValueError
        Bad shapes or NaN; a step whose inverse kinematics does not converge (the message
        names the step, the target and the residual); a singular Jacobian on the path.
    """
    model = _model(model)
    torque = _check_torque(torque)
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
    q_prev = check_joints(qn if q0 is None else q0, "q0")
    if R is None:
        R = model.fkine(q_prev)[:3, :3]
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3):
        raise ValueError(f"R must be a 3x3 rotation matrix, got shape {R.shape}")
    T = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
    T[:, :3, :3] = R
    T[:, :3, 3] = p
    q = np.empty((n, 6))
    for k in range(n):  # the one loop over time: each step seeded from the previous one
        res = model.ik(T[k], q_prev, tol=tol, max_iter=max_iter)
        if not res.converged:
            raise ValueError(
                f"inverse kinematics failed at state {k} of {n}: target p = {p[k]} m "
                f"(residual {float(res.residual):.3g} > tol {tol:g}); the path leaves the "
                "reachable workspace for this hand orientation or crosses a joint limit"
            )
        q[k] = q_prev = res.q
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
    return ArmTrajectory(t, p_fk, q, qd, qdd, _torques(model, q, qd, qdd, torque), torque)


def cartesian_trajectory(
    via_p,
    n_states: int,
    *,
    R=None,
    q0=None,
    duration: float = 2.0,
    times=None,
    torque: str = "quasi-static",
    model: Puma560 | None = None,
    tol: float = 1e-12,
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
    R, q0, torque, model, tol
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
    return follow_path(t, p, pd, pdd, R=R, q0=q0, torque=torque, model=model, tol=tol)


def lissajous_crossing_steps(n_states: int, phase: float = np.pi / 2) -> np.ndarray:
    """Indices of the states of ``lissajous_figure_eight`` that lie on the crossing point.

    The crossing of ``x = c + A sin φ, y = B sin 2φ`` is at ``φ ≡ 0 (mod π)``; it is sampled
    only when the phase grid hits it (with the default phase π/2: when ``n_states − 1`` is a
    multiple of 4, e.g. 25, 49, 97). The closing state (equal to the first) is not counted.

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
    phase: float = np.pi / 2,
    duration: float = 4.0,
    R=None,
    q0=None,
    torque: str = "quasi-static",
    model: Puma560 | None = None,
    tol: float = 1e-12,
) -> ArmTrajectory:
    """A closed figure-eight of the hand: a 1:2 Lissajous curve in a horizontal plane.

    ``x = c_x + A sin φ``, ``y = c_y + B sin 2φ``, ``z = c_z``, with ``φ = phase + ω t`` and
    ``ω = 2π / duration``, sampled at ``n_states`` equally spaced times over one period. The
    curve is closed: the last state equals the first (copied exactly). The hand orientation
    is constant, so a posture, and with quasi-static torques the whole 15-D state, repeats
    where the path crosses itself (``φ = 0`` and ``π``).

    Araújo & Barreto (2002, Sec. III) use a 49-state figure-eight of a PUMA 560 but do not
    give its parametrisation; this Lissajous curve is our choice. The default phase π/2
    starts at the tip of a lobe, a quarter period away from the crossing, as a trajectory
    must not start at its repeated state.

    Parameters
    ----------
    n_states : int
        Number of states including the closing one (the paper uses 25, 49 and 97).
    centre : array_like, shape (3,), optional
        Crossing point [m], world frame; default the wrist-centre position at ``qn``
        (0.596, −0.150, 0.657 m with the pedestal).
    A, B : float
        Half-widths [m] along x and y.
    phase : float
        Start phase [rad]; must not be a multiple of π (the crossing).
    duration : float
        Period [s].
    R, q0, torque, model, tol
        As in ``follow_path``.

    Returns
    -------
    ArmTrajectory
        ``n_states`` states; ``lissajous_crossing_steps(n_states, phase)`` gives the indices
        of the two crossing passes when the sampling hits them.

    Raises
    ------
    ValueError
        Bad parameters; the path is not reachable (inverse kinematics fails) or the closing
        posture differs from the first one (the arm changed branch).
    """
    model = _model(model)
    n_states = _check_n_states(n_states)
    if n_states < 5:
        raise ValueError(f"n_states must be >= 5 for a figure-eight, got {n_states}")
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
    zero = np.zeros(n_states)
    p = c + np.stack([A * s1, B * s2, zero], axis=1)
    pd = w * np.stack([A * c1, 2.0 * B * c2, zero], axis=1)
    pdd = -(w**2) * np.stack([A * s1, 4.0 * B * s2, zero], axis=1)
    traj = follow_path(t, p, pd, pdd, R=R, q0=q0, torque=torque, model=model, tol=tol)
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
    return ArmTrajectory(t=t, torque=traj.torque, **fields)
