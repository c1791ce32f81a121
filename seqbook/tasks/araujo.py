"""PUMA 560 trajectories for the sequence-memory experiments of Araújo & Barreto (2002, Sec. III).

The paper generated its trajectories with Corke's MATLAB toolbox but gives no via-points; the
ones below are our choice (all in metres, world frame, the base on the floor, wrist centre):

*Three open trajectories* of 10 states each that end in the same state, ``OPEN_TARGET`` =
(0.55, −0.15, 0.45): each is a Cartesian minimum-jerk path (rest to rest, ``minjerk_via``)
through three points, sampled at 10 equal times::

    1: (0.40, −0.50, 0.85) → (0.50, −0.40, 0.60) → target
    2: (0.70,  0.10, 0.85) → (0.62,  0.05, 0.65) → target
    3: (0.35,  0.25, 0.55) → (0.45,  0.10, 0.40) → target

*A closed figure-eight*: the 1:2 Lissajous curve in the vertical plane x = 0.55 in front of the
arm,

    y = −0.15 + A sin φ,   z = 0.68 + B sin 2φ,   A = 0.25 m, B = 0.12 m,

sampled at ``n`` equal steps of φ starting at the tip of a lobe (φ0 = π/2, away from the
crossing) and closed by repeating the first state. With ``n − 1`` divisible by 4 (25, 49, 97
states) the crossing (φ = π and 2π) is sampled twice: one repeated state.

The hand keeps one orientation (that of the toolbox's nominal posture ``qn``, tool pointing
forward), so every state has a unique inverse-kinematics solution on the branch of ``qn``.
The joint angles come from full-pose damped-least-squares IK, solved along the path (each
point seeded with its neighbour's solution); the torques either from the gravity load at the
posture (``torque="quasi-static"``, the default) or from the full inverse dynamics (RNE) with
joint velocities and accelerations by finite differences, no friction (``torque="dynamic"``). Quasi-static
torques make the crossing a repeated 15-D state (the same posture has the same torque); with
dynamic torques the two passes through the crossing differ in velocity, hence in torque, and no
state repeats.

A state is ``s = [p; θ; τ]``: wrist-centre position (3, m), joint angles (6, rad), joint torques
(6, N m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seqbook.robots import puma560 as pm
from seqbook.tasks.minjerk import minjerk_via

OPEN_TARGET = np.array([0.55, -0.15, 0.45])
OPEN_VIA = (
    np.array([[0.40, -0.50, 0.85], [0.50, -0.40, 0.60], OPEN_TARGET]),
    np.array([[0.70, 0.10, 0.85], [0.62, 0.05, 0.65], OPEN_TARGET]),
    np.array([[0.35, 0.25, 0.55], [0.45, 0.10, 0.40], OPEN_TARGET]),
)
FIG8_CENTER = np.array([0.55, -0.15, 0.68])
FIG8_A, FIG8_B = 0.25, 0.12
FIG8_PHASE0 = np.pi / 2
TORQUES = ("quasi-static", "dynamic")
#: orientation of the hand (the toolbox's nominal posture qn: tool pointing along +x)
HAND_R = pm.fkine(pm.qn)[:3, :3]
P_SLICE, Q_SLICE, TAU_SLICE = slice(0, 3), slice(3, 9), slice(9, 15)


@dataclass
class ArmSequence:
    """A sampled PUMA 560 trajectory.

    Attributes
    ----------
    states : ndarray, shape (n, 15)
        ``[p; θ; τ]`` per step.
    t : ndarray, shape (n,)
        Times [s].
    closed : bool
        True when the last state repeats the first.
    name : str
    ik_residual : ndarray, shape (n,)
        Residual of the IK solve per state (position m and rotation rad, combined).
    """

    states: np.ndarray
    t: np.ndarray
    closed: bool
    name: str
    ik_residual: np.ndarray

    @property
    def p(self) -> np.ndarray:
        """Wrist-centre positions, shape (n, 3) [m]."""
        return self.states[:, P_SLICE]

    @property
    def q(self) -> np.ndarray:
        """Joint angles, shape (n, 6) [rad]."""
        return self.states[:, Q_SLICE]

    @property
    def tau(self) -> np.ndarray:
        """Joint torques, shape (n, 6) [N m]."""
        return self.states[:, TAU_SLICE]


def _check_torque(torque: str) -> None:
    if torque not in TORQUES:
        raise ValueError(f"torque must be one of {TORQUES}, got {torque!r}")


def solve_path(p: np.ndarray, q_seed: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Joint angles along a path of wrist positions with the fixed hand orientation ``HAND_R``.

    Solved point by point (one loop over the path), each seeded with the previous solution so
    the arm stays on one IK branch.

    Parameters
    ----------
    p : ndarray, shape (n, 3)
    q_seed : ndarray, shape (6,), optional
        Seed of the first point (default ``qn``).

    Returns
    -------
    q : ndarray, shape (n, 6)
    residual : ndarray, shape (n,)

    Raises
    ------
    ValueError
        If a point is not reachable with that orientation (IK does not converge).
    """
    p = np.asarray(p, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"p must have shape (n, 3), got {p.shape}")
    T = np.tile(np.eye(4), (len(p), 1, 1))
    T[:, :3, :3] = HAND_R
    T[:, :3, 3] = p
    q = np.empty((len(p), 6))
    res = np.empty(len(p))
    seed = pm.qn if q_seed is None else q_seed
    for k in range(len(p)):
        sol = pm.ik(T[k], seed, tol=1e-12, max_iter=500)
        if not sol.converged:
            raise ValueError(
                f"p[{k}] = {p[k].tolist()} is not reachable with the hand orientation of qn "
                f"(IK residual {float(sol.residual):.3g})"
            )
        q[k], res[k] = sol.q, sol.residual
        seed = sol.q
    return q, res


def torques(q: np.ndarray, t: np.ndarray, torque: str, periodic: bool) -> np.ndarray:
    """Joint torques along a joint path, shape (n, 6).

    ``"quasi-static"``: the gravity load at each posture. ``"dynamic"``: rigid-body inverse
    dynamics (RNE with the rotor inertias, without friction, whose Coulomb part would jump with
    the sign of each joint velocity) with velocities and accelerations by central differences in
    time (wrapping round when ``periodic``).
    """
    _check_torque(torque)
    if torque == "quasi-static":
        return pm.gravload(q)
    if periodic:
        # drop the repeated last state, difference on the cycle, then close it again
        c, dt = q[:-1], t[1] - t[0]
        qd = (np.roll(c, -1, axis=0) - np.roll(c, 1, axis=0)) / (2 * dt)
        qdd = (np.roll(c, -1, axis=0) - 2 * c + np.roll(c, 1, axis=0)) / dt**2
        tau = pm.rne(c, qd, qdd, friction=False)
        return np.vstack([tau, tau[:1]])
    qd = np.gradient(q, t, axis=0)
    qdd = np.gradient(qd, t, axis=0)
    return pm.rne(q, qd, qdd, friction=False)


def _states(p_path, t, torque, closed, name, q_seed=None) -> ArmSequence:
    q, res = solve_path(p_path, q_seed)
    if closed:
        q[-1], res[-1] = q[0], res[0]  # the same state closes the cycle
    p = pm.fkine(q)[:, :3, 3]
    tau = torques(q, t, torque, periodic=closed)
    return ArmSequence(np.hstack([p, q, tau]), t, closed, name, res)


def open_trajectories(
    n_states: int = 10, torque: str = "quasi-static", duration: float = 2.0
) -> list[ArmSequence]:
    """The three open trajectories that share their final state (see the module docstring).

    Parameters
    ----------
    n_states : int
        States per trajectory (the paper: 10), both ends included.
    torque : {"quasi-static", "dynamic"}
    duration : float
        Duration of each movement [s] (only matters for dynamic torques).

    Returns
    -------
    list of ArmSequence
        Their last states are identical.
    """
    _check_torque(torque)
    if isinstance(n_states, bool) or not isinstance(n_states, (int, np.integer)) or n_states < 2:
        raise ValueError(f"n_states must be an integer >= 2, got {n_states!r}")
    # solve the shared final state once and every path backwards from it, on its branch
    q_end, _ = solve_path(OPEN_TARGET[None])
    out = []
    for j, via in enumerate(OPEN_VIA):
        path = minjerk_via(via, int(n_states), duration=duration)
        seq = _states(path.x[::-1], path.t, "quasi-static", False, f"open {j + 1}", q_end[0])
        states = seq.states[::-1].copy()
        if torque == "dynamic":
            states[:, TAU_SLICE] = torques(states[:, Q_SLICE], path.t, torque, periodic=False)
        out.append(ArmSequence(states, path.t, False, f"open {j + 1}", seq.ik_residual[::-1]))
    return out


def figure_eight_positions(n_states: int) -> np.ndarray:
    """The figure-eight's wrist positions, shape (n_states, 3), closed (last = first)."""
    if isinstance(n_states, bool) or not isinstance(n_states, (int, np.integer)) or n_states < 5:
        raise ValueError(f"n_states must be an integer >= 5, got {n_states!r}")
    phi = FIG8_PHASE0 + 2 * np.pi * np.arange(n_states) / (n_states - 1)
    p = np.empty((n_states, 3))
    p[:, 0] = FIG8_CENTER[0]
    p[:, 1] = FIG8_CENTER[1] + FIG8_A * np.sin(phi)
    p[:, 2] = FIG8_CENTER[2] + FIG8_B * np.sin(2 * phi)
    p[-1] = p[0]
    return p


def figure_eight(
    n_states: int = 49, torque: str = "quasi-static", period: float = 4.0
) -> ArmSequence:
    """The closed figure-eight of ``n_states`` states (the paper: 49; also 25 and 97).

    Parameters
    ----------
    n_states : int
        Number of states including the repeated first one; with ``n_states - 1`` divisible by 4
        the crossing is sampled on both passes.
    torque : {"quasi-static", "dynamic"}
    period : float
        Time of one lap [s] (only matters for dynamic torques).
    """
    p = figure_eight_positions(n_states)
    t = np.linspace(0.0, period, n_states)
    return _states(p, t, torque, True, f"figure-eight ({n_states} states)")


def repeated_states(states: np.ndarray, tol: float = 1e-9) -> list[tuple[int, int]]:
    """Pairs ``(i, j)``, ``i < j``, of equal states (within ``tol``, max-norm), excluding the
    closing repeat of the first state by the last one."""
    s = np.asarray(states)
    n = len(s)
    closed = n > 1 and np.max(np.abs(s[-1] - s[0])) <= tol
    body = s[:-1] if closed else s
    dist = np.max(np.abs(body[:, None] - body[None]), axis=2)
    i, j = np.nonzero(np.triu(dist <= tol, k=1))
    return list(zip(i.tolist(), j.tolist()))
