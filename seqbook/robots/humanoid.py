"""A small humanoid at a table, in numpy: kinematics, inverse kinematics and an object world.

The robot is modelled after the ~50 cm Sony humanoid of Tani, Nishimoto & Paine (2008, §4-5)
and Tani (2014, §III): a fixed torso, a head with pan and tilt whose camera keeps the object
in view (the two head angles are the robot's "vision"), and two arms of four joints each
(shoulder pitch, shoulder roll, shoulder yaw, elbow), no fingers. The papers give neither link
lengths nor limits; the numbers below are textbook choices for a robot of that size.

Frames and units
----------------
World frame: origin on the floor under the torso, ``x`` forward (towards the table), ``y`` to
the robot's left, ``z`` up; metres, radians, seconds. Joint order everywhere::

    0 head_pan   1 head_tilt
    2 l_sh_pitch 3 l_sh_roll 4 l_sh_yaw 5 l_elbow
    6 r_sh_pitch 7 r_sh_roll 8 r_sh_yaw 9 r_elbow

With all arm joints at 0 an arm hangs straight down. Positive shoulder pitch swings the arm
forward, positive roll lifts it sideways away from the body, positive yaw turns the upper arm
about its own axis (the forearm of a bent elbow swings inwards), positive elbow flexes the
forearm forward. The right arm is the mirror image of the left one (the same joint values give
mirrored postures). Positive head pan looks to the left, positive head tilt looks down.

Body (metres): shoulders at ``(0, ±0.075, 0.36)``, upper arm 0.12, forearm with hand 0.14
(reach 0.26), head pivot at ``(0, 0, 0.43)``, hip at ``z = 0.20`` on legs to the floor.

=========== ============== ========================================
joint        limits [rad]    meaning of the lower / upper limit
=========== ============== ========================================
head pan     [-1.0, 1.0]     right / left
head tilt    [-0.2, 1.3]     slightly up / down
sh. pitch    [-1.0, 2.6]     arm back / arm forward and up
sh. roll     [-0.6, 1.5]     across the chest / out to the side
sh. yaw      [-1.5, 1.5]     about the upper-arm axis
elbow        [0.0, 2.4]      straight / flexed
=========== ============== ========================================

The world (``HumanoidWorld``)
-----------------------------
A table in front of the robot (top at ``z = 0.22``, ``x`` in [0.08, 0.40], ``y`` in
[-0.25, 0.25]) carries one object, either a box (5 × 8 × 6 cm, long side across) or a ball
(radius 3 cm); its position on the table is a parameter. The hands are spheres of radius
1.5 cm at the forearm tips. Rules, applied once per control step of ``dt = 0.1`` s:

* joints follow a position controller ``q ← q + gain (target − q)`` (gain 1: exact; the
  developmental tutoring of Tani et al. 2008 §5 uses 0.5);
* the head turns towards the object, ``head ← head + head_gain (look_at(object) − head)``;
* grasp: when the left hand touches the object's left side (+y) and the right hand its right
  side (−y) at once, the object is held and moves rigidly with the mid-point of the hands;
  it is released when the hands part or slip off the sides (a looser tolerance than the grasp,
  so a held object is not dropped by jitter);
* a released object falls under gravity onto the table (or the floor, off the table) and stays
  where it lands; a held object cannot be pushed into the table;
* a free ball rolls on the table: the hands push it (an inelastic contact: along the contact
  normal the ball takes at least the hand's speed), rolling friction decelerates it by
  ``mu_roll g``, the table rim reflects it with restitution ``rim_restitution``;
* events each step: which hand touches the object, hand-hand contact (a clap), grasp and
  release onsets, landing, and crossings of the centre line ``y = 0`` by the object
  (with a 1 cm hysteresis); onsets are counted in ``state["n_<event>"]``.

Everything is batched over ``B`` independent worlds (one robot and one object each), contains
no randomness and is deterministic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "ARM_JOINT_NAMES",
    "ARM_LIMITS",
    "DEFAULT_OBJECT_XY",
    "EVENTS",
    "HEAD_LIMITS",
    "HOME",
    "HumanoidWorld",
    "IKResult",
    "IK_REST",
    "JOINT_LIMITS",
    "JOINT_NAMES",
    "SEGMENT_NAMES",
    "SEGMENT_RADII",
    "WorldParams",
    "arm_points",
    "check_arm_joints",
    "check_joints",
    "count_alternations",
    "count_cycles",
    "count_onsets",
    "fk_hands",
    "gaze",
    "hand_jacobian",
    "ik_hands",
    "look_at",
    "scale_joints",
    "segments",
    "unscale_joints",
]

# ---------------------------------------------------------------------------------------------
# body
# ---------------------------------------------------------------------------------------------
JOINT_NAMES = (
    "head_pan",
    "head_tilt",
    "l_sh_pitch",
    "l_sh_roll",
    "l_sh_yaw",
    "l_elbow",
    "r_sh_pitch",
    "r_sh_roll",
    "r_sh_yaw",
    "r_elbow",
)
ARM_JOINT_NAMES = JOINT_NAMES[2:]

HEAD_LIMITS = np.array([[-1.0, 1.0], [-0.2, 1.3]])
_ONE_ARM_LIMITS = np.array([[-1.0, 2.6], [-0.6, 1.5], [-1.5, 1.5], [0.0, 2.4]])
ARM_LIMITS = np.vstack([_ONE_ARM_LIMITS, _ONE_ARM_LIMITS])  # (8, 2)
JOINT_LIMITS = np.vstack([HEAD_LIMITS, ARM_LIMITS])  # (10, 2) [rad]

UPPER_ARM = 0.12  # m
FOREARM = 0.14  # m, elbow to the centre of the hand
SHOULDER = np.array([[0.0, 0.075, 0.36], [0.0, -0.075, 0.36]])  # (2, 3) left, right
NECK = np.array([0.0, 0.0, 0.38])
HEAD = np.array([0.0, 0.0, 0.43])  # pivot of pan and tilt; the camera sits here
HIP_Z = 0.20
HIP_HALF_WIDTH = 0.04
_SIDE = np.array([1.0, -1.0])  # mirror sign of roll and yaw for the left / right arm

# Home: arms hanging, elbows slightly bent, hands in front of the table edge below its top.
HOME = np.array([0.0, 0.12, 0.0, 0.35, 0.0, 0.12, 0.0, 0.35])  # (8,) arm joints [rad]
# Posture towards which the inverse kinematics resolves each arm's redundant degree of
# freedom: hands in front of the chest, elbows down and slightly out (a working posture).
IK_REST = np.array([0.3, 0.1, -0.15, 1.4, 0.3, 0.1, -0.15, 1.4])

SEGMENT_NAMES = (
    "torso",
    "shoulders",
    "hips",
    "l_leg",
    "r_leg",
    "neck",
    "head",
    "gaze",
    "l_upper_arm",
    "l_forearm",
    "r_upper_arm",
    "r_forearm",
)
SEGMENT_RADII = np.array(
    [0.05, 0.022, 0.03, 0.025, 0.025, 0.015, 0.04, 0.008, 0.018, 0.015, 0.018, 0.015]
)


# ---------------------------------------------------------------------------------------------
# input checks
# ---------------------------------------------------------------------------------------------
def _as_float(x, name: str, last: int | None = None) -> np.ndarray:
    """Float array with finite entries and (optionally) last dimension ``last``."""
    try:
        x = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a numeric array, got {type(x).__name__}") from None
    if last is not None and (x.ndim == 0 or x.shape[-1] != last):
        raise ValueError(f"{name} must have shape (..., {last}), got shape {x.shape}")
    return x


def _check_in_limits(x, limits: np.ndarray, names, name: str, tol: float) -> np.ndarray:
    """Check shape (..., n), finiteness and limits; errors name the joint and its limit."""
    n = len(names)
    x = _as_float(x, name, n)
    bad = ~np.isfinite(x)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(
            f"{name}: joint {names[idx[-1]]!r} is {x[idx]} (NaN or inf) at index {idx}; "
            f"expected a finite angle in [{limits[idx[-1], 0]}, {limits[idx[-1], 1]}] rad"
        )
    out = (x < limits[:, 0] - tol) | (x > limits[:, 1] + tol)
    if out.any():
        idx = tuple(int(i) for i in np.argwhere(out)[0])
        j = idx[-1]
        raise ValueError(
            f"{name}: joint {names[j]!r} = {x[idx]:.6g} rad at index {idx} is outside its "
            f"limit [{limits[j, 0]}, {limits[j, 1]}] rad"
        )
    return x


def check_arm_joints(q, name: str = "q", tol: float = 1e-9) -> np.ndarray:
    """Check arm joint vectors: shape (..., 8), finite, inside ``ARM_LIMITS``.

    Parameters
    ----------
    q : array_like, shape (..., 8)
        Arm joint angles [rad] in the order of ``ARM_JOINT_NAMES``.
    name : str
        Argument name for the error message.
    tol : float
        Tolerance [rad] for round-off beyond a limit.

    Returns
    -------
    ndarray, shape (..., 8)

    Raises
    ------
    ValueError
        Wrong length, NaN/inf, or outside a limit; the message names the joint and its limit.
    """
    return _check_in_limits(q, ARM_LIMITS, ARM_JOINT_NAMES, name, tol)


def check_joints(q, name: str = "q", tol: float = 1e-9) -> np.ndarray:
    """Like ``check_arm_joints`` for head and arm joints, shape (..., 10), ``JOINT_LIMITS``."""
    return _check_in_limits(q, JOINT_LIMITS, JOINT_NAMES, name, tol)


# ---------------------------------------------------------------------------------------------
# scaling for sigmoid units
# ---------------------------------------------------------------------------------------------
def scale_joints(q) -> np.ndarray:
    """Map joint angles to [0, 1]: ``s = (q − lo) / (hi − lo)`` with ``JOINT_LIMITS``.

    Parameters
    ----------
    q : array_like, shape (..., 10)
        Head and arm angles [rad] (order ``JOINT_NAMES``).

    Returns
    -------
    ndarray, shape (..., 10)
        Values in [0, 1] for angles inside the limits (the lower limit maps to 0).
    """
    q = _as_float(q, "q", len(JOINT_NAMES))
    lo, hi = JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1]
    return (q - lo) / (hi - lo)


def unscale_joints(s) -> np.ndarray:
    """Inverse of ``scale_joints``: ``q = lo + s (hi − lo)``, shape (..., 10) → (..., 10)."""
    s = _as_float(s, "s", len(JOINT_NAMES))
    lo, hi = JOINT_LIMITS[:, 0], JOINT_LIMITS[:, 1]
    return lo + s * (hi - lo)


# ---------------------------------------------------------------------------------------------
# kinematics
# ---------------------------------------------------------------------------------------------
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


# ---------------------------------------------------------------------------------------------
# counting helpers for judging tasks
# ---------------------------------------------------------------------------------------------
def count_onsets(flags, axis: int = 0) -> np.ndarray:
    """Number of False→True transitions of a boolean series along ``axis`` (a True at the
    first step counts as an onset)."""
    f = np.asarray(flags, dtype=bool)
    f = np.moveaxis(f, axis, 0)
    prev = np.concatenate([np.zeros_like(f[:1]), f[:-1]], axis=0)
    return (f & ~prev).sum(axis=0)


def count_cycles(x, low: float, high: float, axis: int = 0) -> np.ndarray:
    """Count up-down cycles of a signal with hysteresis.

    A cycle is a rise above ``high`` followed by a fall below ``low`` (a Schmitt trigger; the
    signal starts in the low state).

    Parameters
    ----------
    x : array_like, shape (T, ...)
        Signal along ``axis`` (e.g. the object height over time).
    low, high : float
        Thresholds, ``low < high``.

    Returns
    -------
    ndarray of int, shape (...)
    """
    if not low < high:
        raise ValueError(f"count_cycles needs low < high, got low={low}, high={high}")
    x = np.moveaxis(np.asarray(x, dtype=float), axis, 0)
    up = np.zeros(x.shape[1:], dtype=bool)
    n = np.zeros(x.shape[1:], dtype=int)
    for xt in x:
        rise = ~up & (xt > high)
        fall = up & (xt < low)
        n += fall
        up = (up | rise) & ~fall
    return n


def count_alternations(onset_left, onset_right, axis: int = 0) -> np.ndarray:
    """Length of the alternating touch sequence L, R, L, ... (or R, L, ...).

    Counts touch onsets whose hand differs from the previous onset's hand (the first onset
    counts too); two onsets of the same hand in a row add nothing for the second one.

    Parameters
    ----------
    onset_left, onset_right : array_like of bool, shape (T, ...)
        Touch onsets of each hand over time (e.g. ``HumanoidWorld.step`` events).

    Returns
    -------
    ndarray of int, shape (...)
    """
    L = np.moveaxis(np.asarray(onset_left, dtype=bool), axis, 0)
    R = np.moveaxis(np.asarray(onset_right, dtype=bool), axis, 0)
    last = np.zeros(L.shape[1:], dtype=int)  # 0 none, 1 left, 2 right
    n = np.zeros(L.shape[1:], dtype=int)
    for lt, rt in zip(L, R, strict=True):
        for hand, on in ((1, lt), (2, rt)):
            new = on & (last != hand)
            n += new
            last = np.where(on, hand, last)
    return n


# ---------------------------------------------------------------------------------------------
# the world
# ---------------------------------------------------------------------------------------------
DEFAULT_OBJECT_XY = np.array([0.16, 0.0])


@dataclass(frozen=True)
class WorldParams:
    """Geometry and physics of the table world (metres, seconds, radians).

    Attributes
    ----------
    table_z : float
        Height of the table top.
    table_x, table_y : tuple of float
        Extent of the table top.
    box_size : tuple of float
        Box edge lengths along x, y, z; the hands grasp it at its ±y faces.
    ball_radius, hand_radius : float
    touch_tol : float
        A hand touches the object when their surfaces are closer than this.
    grasp_tol, release_tol : float
        Surface gap allowed for grasping and (larger, hysteresis) for keeping hold.
    clap_tol : float
        Hand surfaces closer than this count as a clap.
    gravity, mu_roll, rim_restitution : float
        Gravity [m/s²], rolling friction (deceleration ``mu_roll · gravity``), rim bounce.
    dt : float
        Duration of one control step [s].
    n_sub : int
        Physics sub-steps per control step (grasp checks, ball contacts and rolling).
    cross_band : float
        Half-width of the band around ``y = 0`` that a crossing of the centre line must clear.
    """

    table_z: float = 0.22
    table_x: tuple = (0.08, 0.40)
    table_y: tuple = (-0.25, 0.25)
    table_thickness: float = 0.02
    box_size: tuple = (0.05, 0.08, 0.06)
    ball_radius: float = 0.03
    hand_radius: float = 0.015
    touch_tol: float = 0.005
    grasp_tol: float = 0.006
    release_tol: float = 0.02
    clap_tol: float = 0.005
    gravity: float = 9.81
    mu_roll: float = 0.03
    rim_restitution: float = 0.3
    dt: float = 0.1
    n_sub: int = 10
    cross_band: float = 0.01


EVENTS = ("touch_left", "touch_right", "clap", "grasp", "release", "land", "cross")


class HumanoidWorld:
    """``B`` copies of the humanoid at its table with one object each (box or ball).

    Parameters
    ----------
    batch : int
        Number of independent worlds ``B``.
    obj : {"box", "ball"}
        The object on the table.
    object_xy : array_like, shape (2,) or (B, 2), optional
        Object position on the table [m] (default ``DEFAULT_OBJECT_XY``).
    q0 : array_like, shape (8,) or (B, 8), optional
        Initial arm joints (default ``HOME``).
    gain : float
        Position-controller gain in (0, 1]: ``q ← q + gain (target − q)``.
    head_gain : float
        Head tracking gain in (0, 1].
    params : WorldParams
        Geometry and physics.

    Attributes
    ----------
    q : ndarray, shape (B, 8)
        Arm joints [rad].
    head : ndarray, shape (B, 2)
        Head pan and tilt [rad].
    obj_pos, obj_vel : ndarray, shape (B, 3)
        Object centre [m] and velocity [m/s].
    held : ndarray of bool, shape (B,)
    hands : ndarray, shape (B, 2, 3)
        Hand centres [m].
    t : int
        Steps taken.
    """

    def __init__(
        self,
        batch: int = 1,
        obj: str = "box",
        object_xy=None,
        q0=None,
        gain: float = 1.0,
        head_gain: float = 1.0,
        params: WorldParams | None = None,
    ):
        if isinstance(batch, bool) or not isinstance(batch, (int, np.integer)) or batch < 1:
            raise ValueError(f"batch must be a positive integer, got {batch!r}")
        if obj not in ("box", "ball"):
            raise ValueError(f"obj must be 'box' or 'ball', got {obj!r}")
        for name, v in (("gain", gain), ("head_gain", head_gain)):
            if not (isinstance(v, (int, float, np.floating)) and 0.0 < v <= 1.0):
                raise ValueError(f"{name} must be a number in (0, 1], got {v!r}")
        self.B = int(batch)
        self.obj = obj
        self.gain = float(gain)
        self.head_gain = float(head_gain)
        self.p = WorldParams() if params is None else params
        self.reset(object_xy=object_xy, q0=q0)

    # ----------------------------------------------------------------------------------------
    @property
    def half_extent(self) -> np.ndarray:
        """Half sizes of the object along x, y, z [m], shape (3,)."""
        if self.obj == "box":
            return 0.5 * np.asarray(self.p.box_size, dtype=float)
        return np.full(3, self.p.ball_radius)

    def on_table(self, xy) -> np.ndarray:
        """Whether points ``xy`` (..., 2) lie over the table top, shape (...)."""
        xy = np.asarray(xy, dtype=float)
        (x0, x1), (y0, y1) = self.p.table_x, self.p.table_y
        return (xy[..., 0] >= x0) & (xy[..., 0] <= x1) & (xy[..., 1] >= y0) & (xy[..., 1] <= y1)

    def rest_z(self, xy) -> np.ndarray:
        """Height of the object centre when it rests at ``xy`` (table or floor), shape (...)."""
        hz = self.half_extent[2]
        return np.where(self.on_table(xy), self.p.table_z + hz, hz)

    def reset(self, object_xy=None, q0=None) -> None:
        """Put the arms at ``q0`` and the object at rest at ``object_xy`` (see the class)."""
        B = self.B
        xy = DEFAULT_OBJECT_XY if object_xy is None else object_xy
        xy = _as_float(xy, "object_xy", 2)
        if xy.ndim > 2 or (xy.ndim == 2 and xy.shape[0] not in (1, B)):
            raise ValueError(f"object_xy must have shape (2,) or ({B}, 2), got {xy.shape}")
        xy = np.broadcast_to(xy, (B, 2)).copy()
        if not np.isfinite(xy).all():
            raise ValueError("object_xy contains NaN or inf")
        h = self.half_extent
        (x0, x1), (y0, y1) = self.p.table_x, self.p.table_y
        inside = (
            (xy[:, 0] - h[0] >= x0)
            & (xy[:, 0] + h[0] <= x1)
            & (xy[:, 1] - h[1] >= y0)
            & (xy[:, 1] + h[1] <= y1)
        )
        if not inside.all():
            b = int(np.argmin(inside))
            raise ValueError(
                f"object_xy[{b}] = {xy[b].tolist()} puts the {self.obj} off the table "
                f"(x in {self.p.table_x}, y in {self.p.table_y} for its centre minus/plus "
                f"its half size {h[:2].tolist()})"
            )
        q = check_arm_joints(HOME if q0 is None else q0, "q0")
        if q.ndim > 2 or (q.ndim == 2 and q.shape[0] not in (1, B)):
            raise ValueError(f"q0 must have shape (8,) or ({B}, 8), got {q.shape}")
        self.q = np.broadcast_to(q, (B, 8)).copy()
        self.hands = fk_hands(self.q)
        self.obj_pos = np.concatenate([xy, self.rest_z(xy)[:, None]], axis=1)
        self.obj_vel = np.zeros((B, 3))
        self.held = np.zeros(B, dtype=bool)
        self.grip_offset = np.zeros((B, 3))
        self.head = look_at(self.obj_pos)
        self.side = np.sign(np.where(np.abs(xy[:, 1]) > self.p.cross_band, xy[:, 1], 0.0))
        self.counts = {f"n_{e}": np.zeros(B, dtype=int) for e in EVENTS}
        self.last = {e: np.zeros(B, dtype=bool) for e in EVENTS}
        self.t = 0

    # ----------------------------------------------------------------------------------------
    def joints(self) -> np.ndarray:
        """Head and arm joints [rad], shape (B, 10) (order ``JOINT_NAMES``)."""
        return np.concatenate([self.head, self.q], axis=1)

    def sense(self) -> np.ndarray:
        """The 10 sensations of the papers, scaled to [0, 1]: 2 head angles (vision) and
        8 arm joints (proprioception); ``unscale_joints`` inverts it. Shape (B, 10)."""
        return scale_joints(self.joints())

    def ball_scale(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lo, hi)`` of shape (3,) mapping the ball position to [0, 1] in ``sense_ball``:
        the table's x and y range, and z from the table top to 0.15 m above it."""
        lo = np.array([self.p.table_x[0], self.p.table_y[0], self.p.table_z])
        hi = np.array([self.p.table_x[1], self.p.table_y[1], self.p.table_z + 0.15])
        return lo, hi

    def sense_ball(self) -> np.ndarray:
        """Object (ball) position scaled by ``ball_scale`` to [0, 1] over the table, (B, 3)."""
        lo, hi = self.ball_scale()
        return (self.obj_pos - lo) / (hi - lo)

    def state(self) -> dict:
        """Copy of the world state as plain arrays (a dict of ndarrays)."""
        out = {
            "q": self.q.copy(),
            "head": self.head.copy(),
            "hands": self.hands.copy(),
            "obj_pos": self.obj_pos.copy(),
            "obj_vel": self.obj_vel.copy(),
            "held": self.held.copy(),
            "t": np.array(self.t),
        }
        out.update({k: v.copy() for k, v in self.counts.items()})
        out.update({k: v.copy() for k, v in self.last.items()})
        return out

    # ----------------------------------------------------------------------------------------
    def _touching(self, hands: np.ndarray, tol: float) -> np.ndarray:
        """Whether each hand's surface is within ``tol`` of the object's, shape (B, 2)."""
        rel = hands - self.obj_pos[:, None, :]
        if self.obj == "box":
            h = self.half_extent
            outside = np.maximum(np.abs(rel) - h, 0.0)
            dist = np.linalg.norm(outside, axis=-1)
        else:
            dist = np.linalg.norm(rel, axis=-1) - self.p.ball_radius
        return dist <= self.p.hand_radius + tol

    def _grip_ok(self, hands: np.ndarray, tol: float, squeeze: float) -> np.ndarray:
        """Left hand on the +y side and right hand on the -y side of the object, each with a
        surface gap in [-squeeze, tol], shape (B,)."""
        rel = hands - self.obj_pos[:, None, :]
        r = self.p.hand_radius
        if self.obj == "box":
            h = self.half_extent
            face = h[1] + r
            gap = _SIDE * rel[..., 1] - face  # (B, 2) signed gap to the own side face
            in_face = (np.abs(rel[..., 0]) <= h[0] + tol) & (np.abs(rel[..., 2]) <= h[2] + tol)
            ok = (gap <= tol) & (gap >= -squeeze) & in_face
        else:
            d = np.linalg.norm(rel, axis=-1)
            gap = d - self.p.ball_radius - r
            sideways = _SIDE * rel[..., 1] >= 0.7 * d
            ok = (gap <= tol) & (gap >= -squeeze) & sideways
        return ok.all(axis=-1)

    def step(self, target_joints) -> dict:
        """Advance every world by one control step.

        Parameters
        ----------
        target_joints : array_like, shape (B, 8) or (8,)
            Desired arm joints [rad], inside ``ARM_LIMITS``.

        Returns
        -------
        dict of ndarray of bool, shape (B,)
            This step's events: ``touch_left``, ``touch_right``, ``clap`` (contacts now),
            ``held`` (object held after the step), ``grasp``, ``release``, ``land``,
            ``cross`` (onsets during the step).

        Raises
        ------
        ValueError
            Wrong shape, NaN, or a target outside a joint limit (the message names the joint).
        """
        target = check_arm_joints(target_joints, "target_joints")
        if target.ndim > 2 or (target.ndim == 2 and target.shape[0] not in (1, self.B)):
            raise ValueError(
                f"target_joints must have shape (8,) or ({self.B}, 8), got {target.shape}"
            )
        p = self.p
        B = self.B
        # position controller (Tani et al. 2008 §5: the robot moves at a fraction of the gain)
        self.q = self.q + self.gain * (target - self.q)
        hands_old = self.hands
        hands_new = fk_hands(self.q)
        hand_vel = (hands_new - hands_old) / p.dt  # (B, 2, 3)
        grasp = np.zeros(B, dtype=bool)
        release = np.zeros(B, dtype=bool)
        land = np.zeros(B, dtype=bool)
        h = self.half_extent
        r_sum = p.ball_radius + p.hand_radius
        sub_dt = p.dt / p.n_sub
        for k in range(1, p.n_sub + 1):
            hands = hands_old + (k / p.n_sub) * (hands_new - hands_old)
            # grasp and release
            keep = self.held & self._grip_ok(hands, p.release_tol, p.hand_radius)
            release |= self.held & ~keep
            new = ~self.held & self._grip_ok(hands, p.grasp_tol, 0.5 * p.hand_radius)
            grasp |= new
            mid = hands.mean(axis=1)
            self.grip_offset = np.where(new[:, None], self.obj_pos - mid, self.grip_offset)
            self.held = keep | new
            # held: the object moves with the hands, resting on the table at most
            held_pos = mid + self.grip_offset
            held_pos[:, 2] = np.maximum(held_pos[:, 2], self.rest_z(held_pos[:, :2]))
            vel_held = (held_pos - self.obj_pos) / sub_dt
            # free: fall, or (ball) roll on the table
            pos = self.obj_pos.copy()
            vel = self.obj_vel.copy()
            rest = self.rest_z(pos[:, :2])
            airborne = pos[:, 2] > rest + 1e-9
            vel[:, 2] = np.where(airborne, vel[:, 2] - p.gravity * sub_dt, 0.0)
            if self.obj == "ball":
                rolling = ~airborne & self.on_table(pos[:, :2])
                # hands push the ball (inelastic contact along the horizontal normal)
                for a in range(2):
                    d = pos - hands[:, a]
                    dist = np.linalg.norm(d, axis=-1)
                    dxy = np.linalg.norm(d[:, :2], axis=-1)
                    contact = rolling & (dist < r_sum) & (dxy > 1e-9)
                    n = d[:, :2] / np.maximum(dxy, 1e-12)[:, None]
                    need = np.sqrt(np.maximum(r_sum**2 - d[:, 2] ** 2, 0.0))
                    pos[:, :2] = np.where(
                        contact[:, None], hands[:, a, :2] + n * need[:, None], pos[:, :2]
                    )
                    vn_hand = (hand_vel[:, a, :2] * n).sum(-1)
                    vn_ball = (vel[:, :2] * n).sum(-1)
                    dv = np.where(contact & (vn_ball < vn_hand), vn_hand - vn_ball, 0.0)
                    vel[:, :2] += dv[:, None] * n
                # rolling friction: |v| decreases by mu g dt, never reverses
                speed = np.linalg.norm(vel[:, :2], axis=-1)
                dec = np.where(rolling, p.mu_roll * p.gravity * sub_dt, 0.0)
                fac = np.where(speed > dec, 1.0 - dec / np.maximum(speed, 1e-12), 0.0)
                vel[:, :2] *= np.where(rolling, fac, 1.0)[:, None]
                pos[:, :2] += vel[:, :2] * sub_dt
                # the table rim
                for ax, (lo_, hi_) in ((0, p.table_x), (1, p.table_y)):
                    lo_b, hi_b = lo_ + h[ax], hi_ - h[ax]
                    over = rolling & ((pos[:, ax] < lo_b) | (pos[:, ax] > hi_b))
                    pos[:, ax] = np.where(over, np.clip(pos[:, ax], lo_b, hi_b), pos[:, ax])
                    vel[:, ax] = np.where(over, -p.rim_restitution * vel[:, ax], vel[:, ax])
            pos[:, 2] = pos[:, 2] + vel[:, 2] * sub_dt
            rest = self.rest_z(pos[:, :2])
            landed = airborne & (pos[:, 2] <= rest)
            land |= landed & ~self.held
            pos[:, 2] = np.maximum(pos[:, 2], rest)
            vel[:, 2] = np.where(pos[:, 2] <= rest, 0.0, vel[:, 2])
            self.obj_pos = np.where(self.held[:, None], held_pos, pos)
            self.obj_vel = np.where(self.held[:, None], vel_held, vel)
        if self.obj == "box":
            # a box is not rolling: once released and landed it stays put
            on = self.obj_pos[:, 2] <= self.rest_z(self.obj_pos[:, :2]) + 1e-9
            self.obj_vel = np.where((~self.held & on)[:, None], 0.0, self.obj_vel)
        self.hands = hands_new
        # head tracking: the camera turns towards the object
        self.head = self.head + self.head_gain * (look_at(self.obj_pos) - self.head)
        # contacts and crossings
        touch = self._touching(hands_new, p.touch_tol)
        hand_gap = np.linalg.norm(hands_new[:, 0] - hands_new[:, 1], axis=-1)
        clap = hand_gap <= 2 * p.hand_radius + p.clap_tol
        y = self.obj_pos[:, 1]
        side_now = np.where(y > p.cross_band, 1.0, np.where(y < -p.cross_band, -1.0, 0.0))
        cross = (side_now != 0) & (self.side != 0) & (side_now != self.side)
        self.side = np.where(side_now != 0, side_now, self.side)
        now = {
            "touch_left": touch[:, 0],
            "touch_right": touch[:, 1],
            "clap": clap,
            "grasp": grasp,
            "release": release,
            "land": land,
            "cross": cross,
        }
        for e in ("touch_left", "touch_right", "clap"):
            self.counts[f"n_{e}"] += now[e] & ~self.last[e]
        for e in ("grasp", "release", "land", "cross"):
            self.counts[f"n_{e}"] += now[e]
        self.last = {e: v.copy() for e, v in now.items()}
        self.t += 1
        out = dict(now)
        out["held"] = self.held.copy()
        return out
