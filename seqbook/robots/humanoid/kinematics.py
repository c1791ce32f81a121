"""Forward and inverse kinematics of both hands, head gaze, and the body's drawing segments.

Examples
--------
>>> import numpy as np
>>> from seqbook.robots.humanoid import HOME, fk_hands, ik_hands
>>> hands = fk_hands(HOME)  # left and right hand centre [m]
>>> hands.shape
(2, 3)
>>> bool(np.allclose(hands[0, 1], -hands[1, 1]))  # the arms mirror each other
True
>>> res = ik_hands(hands + [0.02, 0.0, 0.03])
>>> bool(res.converged), res.q.shape
(True, (8,))
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seqbook.robots.humanoid.body import (
    _SIDE,
    ARM_LIMITS,
    FOREARM,
    HEAD,
    HEAD_LIMITS,
    HIP_HALF_WIDTH,
    HIP_Z,
    HOME,
    IK_REST,
    NECK,
    SHOULDER,
    UPPER_ARM,
)
from seqbook.robots.humanoid.joints import _as_float, check_arm_joints

__all__ = [
    "IKResult",
    "arm_points",
    "fk_hands",
    "gaze",
    "hand_jacobian",
    "ik_hands",
    "look_at",
    "segments",
]


def _rot(axis: int, a: np.ndarray) -> np.ndarray:
    """Rotation matrices about a coordinate axis (0 x, 1 y, 2 z) by angles a, shape (..., 3, 3)."""
    c, s = np.cos(a), np.sin(a)
    R = np.zeros(a.shape + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R[..., axis, axis] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


def _arm_frames(q: np.ndarray):
    """Shoulder rotations and points of both arms.

    Returns R1, R2, R3, R4 of shape (..., 2, 3, 3) (after pitch, roll, yaw, elbow) and the
    points S, E, H of shape (..., 2, 3) (shoulder, elbow, hand).
    """
    qa = q.reshape(q.shape[:-1] + (2, 4))
    p, r, w, e = qa[..., 0], qa[..., 1], qa[..., 2], qa[..., 3]
    R1 = _rot(1, -p)  # pitch about -y: positive swings forward
    R2 = R1 @ _rot(0, _SIDE * r)  # roll about x (mirrored for the right arm)
    R3 = R2 @ _rot(2, _SIDE * w)  # yaw about the upper-arm axis
    R4 = R3 @ _rot(1, -e)  # elbow flexion about -y of the upper-arm frame
    S = np.broadcast_to(SHOULDER, q.shape[:-1] + (2, 3))
    E = S - UPPER_ARM * R3[..., :, 2]
    H = E - FOREARM * R4[..., :, 2]
    return R1, R2, R3, R4, S, E, H


def arm_points(q) -> np.ndarray:
    """Shoulder, elbow and hand of both arms.

    Parameters
    ----------
    q : array_like, shape (..., 8)
        Arm joint angles [rad].

    Returns
    -------
    ndarray, shape (..., 2, 3, 3)
        ``[..., arm, point, xyz]`` with arm 0 left, 1 right and point 0 shoulder, 1 elbow,
        2 hand [m].
    """
    q = _as_float(q, "q", 8)
    *_, S, E, H = _arm_frames(q)
    return np.stack([S, E, H], axis=-2)


def fk_hands(q) -> np.ndarray:
    """Forward kinematics of both hands.

    Parameters
    ----------
    q : array_like, shape (..., 8)
        Arm joint angles [rad].

    Returns
    -------
    ndarray, shape (..., 2, 3)
        Centre of the left (index 0) and right (index 1) hand [m].
    """
    q = _as_float(q, "q", 8)
    return _arm_frames(q)[-1]


def hand_jacobian(q) -> np.ndarray:
    """Jacobian of each hand position with respect to its arm's four joints.

    Parameters
    ----------
    q : array_like, shape (..., 8)

    Returns
    -------
    ndarray, shape (..., 2, 3, 4)
        ``J[..., arm, xyz, joint]`` = d hand / d q [m/rad] (joints pitch, roll, yaw, elbow).
    """
    q = _as_float(q, "q", 8)
    R1, R2, R3, _, S, E, H = _arm_frames(q)
    side = _SIDE[:, None]
    axes = np.stack(
        [
            -np.broadcast_to(np.array([0.0, 1.0, 0.0]), R1.shape[:-1]),  # pitch: -y
            side * R1[..., :, 0],  # roll: +-x after pitch
            side * R2[..., :, 2],  # yaw: +-z after roll
            -R3[..., :, 1],  # elbow: -y after yaw
        ],
        axis=-1,
    )  # (..., 2, 3, 4)
    lever = np.stack([H - S, H - S, H - S, H - E], axis=-1)  # (..., 2, 3, 4)
    # revolute joint: d p / d q_i = axis_i x (p - joint_i)
    return np.cross(axes, lever, axis=-2)


@dataclass(frozen=True)
class IKResult:
    """Result of ``ik_hands``.

    Attributes
    ----------
    q : ndarray, shape (..., 8)
        Arm joints [rad], inside ``ARM_LIMITS``.
    error : ndarray, shape (..., 2)
        Remaining distance of each hand from its target [m].
    converged : ndarray of bool, shape (...)
        Both hands within ``tol`` of their targets.
    iterations : int
        Iterations run (the loop stops when every configuration has converged).
    """

    q: np.ndarray
    error: np.ndarray
    converged: np.ndarray
    iterations: int


def ik_hands(
    targets,
    q0=None,
    *,
    damping: float = 0.02,
    max_iter: int = 100,
    tol: float = 1e-3,
    max_step: float = 0.3,
    rest=None,
    rest_gain: float = 0.05,
) -> IKResult:
    """Inverse kinematics of both hand positions by damped least squares, batched.

    Each iteration, per arm: ``dq = Jᵀ (J Jᵀ + λ² I)⁻¹ e + (I − J⁺J) k (q_rest − q)`` with
    ``e`` the hand position error, ``λ = damping``, then ``dq`` is limited to ``max_step`` rad
    per joint and ``q`` is projected onto ``ARM_LIMITS``. The null-space term pulls the one
    redundant degree of freedom of each arm towards ``rest`` (default ``IK_REST``), which keeps the
    solutions of neighbouring targets close to each other.

    Parameters
    ----------
    targets : array_like, shape (..., 2, 3)
        Desired left and right hand centres [m].
    q0 : array_like, shape (..., 8) or (8,), optional
        Initial guess inside the limits (default ``HOME``).
    damping, max_iter, tol, max_step : float, int, float, float
        λ [m], iteration cap, convergence tolerance on each hand [m], step cap [rad].
    rest : array_like, shape (8,) or (..., 8), optional
        Posture for the null-space pull (default ``IK_REST``).
    rest_gain : float
        Gain ``k`` of the null-space pull per iteration.

    Returns
    -------
    IKResult
    """
    targets = _as_float(targets, "targets", 3)
    if targets.ndim < 2 or targets.shape[-2] != 2:
        raise ValueError(f"targets must have shape (..., 2, 3), got shape {targets.shape}")
    if not np.isfinite(targets).all():
        raise ValueError("targets contains NaN or inf")
    batch = targets.shape[:-2]
    q = np.broadcast_to(check_arm_joints(HOME if q0 is None else q0, "q0"), batch + (8,)).copy()
    rest = np.broadcast_to(
        check_arm_joints(IK_REST if rest is None else rest, "rest"), batch + (8,)
    ).reshape(batch + (2, 4))
    for name, v in (("damping", damping), ("tol", tol), ("max_step", max_step)):
        if not v > 0:
            raise ValueError(f"{name} must be > 0, got {v}")
    lo, hi = ARM_LIMITS[:, 0], ARM_LIMITS[:, 1]
    eye3 = np.eye(3)
    it = 0
    err = np.linalg.norm(targets - fk_hands(q), axis=-1)
    while it < max_iter and not (err < tol).all():
        H = fk_hands(q)
        e = targets - H  # (..., 2, 3)
        J = hand_jacobian(q)  # (..., 2, 3, 4)
        Jt = np.swapaxes(J, -1, -2)
        A = J @ Jt + damping**2 * eye3
        Jpinv = Jt @ np.linalg.inv(A)  # (..., 2, 4, 3)
        dq = (Jpinv @ e[..., None])[..., 0]
        qa = q.reshape(batch + (2, 4))
        N = np.eye(4) - Jpinv @ J
        dq = dq + (N @ (rest_gain * (rest - qa))[..., None])[..., 0]
        dq = np.clip(dq, -max_step, max_step).reshape(batch + (8,))
        q = np.clip(q + dq, lo, hi)
        it += 1
        err = np.linalg.norm(targets - fk_hands(q), axis=-1)
    return IKResult(q=q, error=err, converged=(err < tol).all(axis=-1), iterations=it)


def look_at(points) -> np.ndarray:
    """Head angles that point the camera at ``points``, projected onto ``HEAD_LIMITS``.

    Parameters
    ----------
    points : array_like, shape (..., 3)
        Targets in the world frame [m].

    Returns
    -------
    ndarray, shape (..., 2)
        ``(pan, tilt)`` [rad]: ``pan = atan2(dy, dx)``, ``tilt = atan2(−dz, √(dx² + dy²))``
        with ``d = point − HEAD``, limited to the head's range.
    """
    d = _as_float(points, "points", 3) - HEAD
    pan = np.arctan2(d[..., 1], d[..., 0])
    tilt = np.arctan2(-d[..., 2], np.hypot(d[..., 0], d[..., 1]))
    out = np.stack([pan, tilt], axis=-1)
    return np.clip(out, HEAD_LIMITS[:, 0], HEAD_LIMITS[:, 1])


def gaze(head) -> np.ndarray:
    """Unit viewing direction for head angles, shape (..., 2) → (..., 3)."""
    head = _as_float(head, "head", 2)
    pan, tilt = head[..., 0], head[..., 1]
    return np.stack(
        [np.cos(tilt) * np.cos(pan), np.cos(tilt) * np.sin(pan), -np.sin(tilt)], axis=-1
    )


def segments(q) -> np.ndarray:
    """Line segments of the body for drawing (cylinders of radius ``SEGMENT_RADII``).

    Parameters
    ----------
    q : array_like, shape (..., 10)
        Head and arm joints [rad] (order ``JOINT_NAMES``), e.g. ``unscale_joints(sense)``.

    Returns
    -------
    ndarray, shape (..., 12, 2, 3)
        Start and end point of each segment of ``SEGMENT_NAMES`` [m].
    """
    q = _as_float(q, "q", 10)
    if not np.isfinite(q).all():
        raise ValueError("q contains NaN or inf")
    batch = q.shape[:-1]
    pts = arm_points(q[..., 2:])  # (..., 2, 3, 3)
    g = gaze(q[..., :2])
    hip = np.array([0.0, 0.0, HIP_Z])
    hl = np.array([0.0, HIP_HALF_WIDTH, HIP_Z])
    hr = np.array([0.0, -HIP_HALF_WIDTH, HIP_Z])

    def fixed(a, b):
        return np.broadcast_to(np.stack([a, b]), batch + (2, 3))

    seg = [
        fixed(hip, NECK),
        fixed(SHOULDER[1], SHOULDER[0]),
        fixed(hr, hl),
        fixed(hl, hl * np.array([1.0, 1.0, 0.0])),
        fixed(hr, hr * np.array([1.0, 1.0, 0.0])),
        fixed(NECK, HEAD - np.array([0.0, 0.0, 0.02])),
        np.stack([HEAD - 0.025 * g, HEAD + 0.03 * g], axis=-2),
        np.stack([HEAD + 0.03 * g, HEAD + 0.07 * g], axis=-2),
        pts[..., 0, 0:2, :],
        pts[..., 0, 1:3, :],
        pts[..., 1, 0:2, :],
        pts[..., 1, 1:3, :],
    ]
    return np.stack(seg, axis=-3)
