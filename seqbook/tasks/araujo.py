"""The PUMA 560 data of Araújo & Barreto (2002, Sec. III): the paper's choices on ``tasks.arm``.

The paper generated its trajectories with Corke's MATLAB toolbox but gives no via-points, plane
or amplitudes. This module only fixes those choices (ours, in metres, world frame, the base on
the floor, wrist centre); the machinery (minimum-jerk paths, inverse kinematics along a path,
torques, the state container ``ArmTrajectory``) is that of ``seqbook.tasks.arm``.

*Three open trajectories* of 10 states each that end in the same state, ``OPEN_TARGET`` =
(0.55, −0.15, 0.45): each is a Cartesian minimum-jerk path (rest to rest,
``arm.cartesian_trajectory``) through three points, sampled at 10 equal times::

    1: (0.40, −0.50, 0.85) → (0.50, −0.40, 0.60) → target
    2: (0.70,  0.10, 0.85) → (0.62,  0.05, 0.65) → target
    3: (0.35,  0.25, 0.55) → (0.45,  0.10, 0.40) → target

Each is solved backward from one posture at the target, so the three final states are
identical to the last bit (the paper's shared state, stored by one neuron).

*A closed figure-eight* (``arm.lissajous_figure_eight`` with ``plane="yz"``): the 1:2 Lissajous
curve in the vertical plane x = 0.55 in front of the arm,

    y = −0.15 + A sin φ,   z = 0.68 + B sin 2φ,   A = 0.25 m, B = 0.12 m,

sampled at ``n`` equal steps of φ over one period starting at the tip of a lobe (φ0 = π/2, away
from the crossing) and closed by repeating the first state. With ``n − 1`` divisible by 4 (25,
49, 97 states) the crossing (φ = π and 2π) is sampled twice: one repeated state.

The hand keeps one orientation, ``HAND_R`` (that of the toolbox's nominal posture ``qn``, tool
pointing forward), so every state has a unique inverse-kinematics solution on the branch of
``qn``. Torques (``arm.TORQUE_MODES``): ``"quasi-static"`` (the default, the gravity load at the
posture) makes the crossing a repeated 15-D state; with ``"dynamic"`` (full inverse dynamics
with the toolbox's rotor inertia and friction, at the trajectory's analytic joint velocities
and accelerations) the two passes through the crossing differ in velocity, hence in torque,
and no state repeats.

A state is ``s = [p; θ; τ]`` (``ArmTrajectory.states()``, layout ``arm.P_SLICE``,
``arm.Q_SLICE``, ``arm.TAU_SLICE``): wrist-centre position (3, m), joint angles (6, rad), joint
torques (6, N m).

Examples
--------
>>> from seqbook.tasks import araujo
>>> fig8 = araujo.figure_eight()
>>> fig8.states().shape
(49, 15)
>>> araujo.repeated_states(fig8.states())  # the crossing: state 12 comes back as state 36
[(12, 36)]
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from seqbook.robots import puma560 as pm
from seqbook.tasks import arm
from seqbook.tasks.arm import ArmTrajectory

__all__ = [
    "FIG8_A",
    "FIG8_B",
    "FIG8_CENTER",
    "FIG8_PHASE0",
    "FIG8_PLANE",
    "HAND_R",
    "OPEN_TARGET",
    "OPEN_VIA",
    "figure_eight",
    "open_trajectories",
    "repeated_states",
]

OPEN_TARGET = np.array([0.55, -0.15, 0.45])
OPEN_VIA = (
    np.array([[0.40, -0.50, 0.85], [0.50, -0.40, 0.60], OPEN_TARGET]),
    np.array([[0.70, 0.10, 0.85], [0.62, 0.05, 0.65], OPEN_TARGET]),
    np.array([[0.35, 0.25, 0.55], [0.45, 0.10, 0.40], OPEN_TARGET]),
)
FIG8_CENTER = np.array([0.55, -0.15, 0.68])
FIG8_A, FIG8_B = 0.25, 0.12
FIG8_PHASE0 = np.pi / 2
#: the figure-eight's plane: A sin φ along y, B sin 2φ along z (vertical, facing the arm)
FIG8_PLANE = "yz"
#: orientation of the hand (the toolbox's nominal posture qn: tool pointing along +x)
HAND_R = pm.fkine(pm.qn)[:3, :3]


def open_trajectories(
    n_states: int = 10, torque: str = "quasi-static", duration: float = 2.0
) -> list[ArmTrajectory]:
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
    list of ArmTrajectory
        Named "open 1" to "open 3"; their last states are identical.
    """
    arm.check_torque(torque)
    # one posture at the shared target; every path is solved backward from it, on its branch
    q_end = arm.ik_path(OPEN_TARGET[None], R=HAND_R)[0]
    return [
        replace(
            arm.cartesian_trajectory(
                via,
                n_states,
                R=HAND_R,
                q0=q_end,
                backward=True,
                duration=duration,
                torque=torque,
            ),
            name=f"open {j + 1}",
        )
        for j, via in enumerate(OPEN_VIA)
    ]


def figure_eight(
    n_states: int = 49, torque: str = "quasi-static", period: float = 4.0
) -> ArmTrajectory:
    """The closed figure-eight of ``n_states`` states (the paper: 49; also 25 and 97).

    Parameters
    ----------
    n_states : int
        Number of states including the repeated first one (>= 5); with ``n_states − 1``
        divisible by 4 the crossing is sampled on both passes.
    torque : {"quasi-static", "dynamic"}
    period : float
        Time of one lap [s] (only matters for dynamic torques).

    Returns
    -------
    ArmTrajectory
        ``closed=True``: the last state repeats the first.
    """
    traj = arm.lissajous_figure_eight(
        n_states,
        FIG8_CENTER,
        FIG8_A,
        FIG8_B,
        plane=FIG8_PLANE,
        phase=FIG8_PHASE0,
        duration=period,
        R=HAND_R,
        torque=torque,
    )
    return replace(traj, name=f"figure-eight ({n_states} states)")


def repeated_states(states: np.ndarray, tol: float = 1e-9) -> list[tuple[int, int]]:
    """Pairs ``(i, j)``, ``i < j``, of equal states (within ``tol``, max-norm), excluding the
    closing repeat of the first state by the last one.

    Parameters
    ----------
    states : array_like, shape (n, d)
    tol : float

    Returns
    -------
    list of (int, int)
    """
    s = np.asarray(states)
    n = len(s)
    closed = n > 1 and np.max(np.abs(s[-1] - s[0])) <= tol
    body = s[:-1] if closed else s
    dist = np.max(np.abs(body[:, None] - body[None]), axis=2)
    i, j = np.nonzero(np.triu(dist <= tol, k=1))
    return list(zip(i.tolist(), j.tolist()))
