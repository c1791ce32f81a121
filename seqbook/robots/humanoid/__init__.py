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
* a hand passes into a free box (only a grasp moves it), unless ``WorldParams(push_box=True)``:
  then a hand pressing into a free box resting on the table slides it over the table until the
  surfaces touch, and pressed from both sides the box sits midway (chapter 05's world);
* a free ball rolls on the table: the hands push it (an inelastic contact: along the contact
  normal the ball takes at least the hand's speed), rolling friction decelerates it by
  ``mu_roll g``, the table rim reflects it with restitution ``rim_restitution``;
* events each step: which hand touches the object, hand-hand contact (a clap), grasp and
  release onsets, landing, and crossings of the centre line ``y = 0`` by the object
  (with a 1 cm hysteresis); onsets are counted in ``state["n_<event>"]``.

Everything is batched over ``B`` independent worlds (one robot and one object each), contains
no randomness and is deterministic.

Modules
-------
``body`` (names, limits, lengths, postures), ``joints`` (checks and scaling),
``kinematics`` (forward/inverse kinematics, gaze, drawing segments), ``events`` (event names and
counting helpers), ``world`` (``HumanoidWorld``). Everything is importable from
``seqbook.robots.humanoid`` itself, as it was when this package was one module.

Examples
--------
>>> from seqbook.robots import humanoid as H
>>> w = H.HumanoidWorld(2, obj="ball")
>>> w.sense().shape, H.fk_hands(H.HOME).shape
((2, 10), (2, 3))
"""

# ruff: noqa: F401  (re-exports: every name the one-module version had stays importable)
from __future__ import annotations

from seqbook.robots.humanoid.body import (
    _ONE_ARM_LIMITS,
    _SIDE,
    ARM_JOINT_NAMES,
    ARM_LIMITS,
    FOREARM,
    HEAD,
    HEAD_LIMITS,
    HIP_HALF_WIDTH,
    HIP_Z,
    HOME,
    IK_REST,
    JOINT_LIMITS,
    JOINT_NAMES,
    NECK,
    SEGMENT_NAMES,
    SEGMENT_RADII,
    SHOULDER,
    UPPER_ARM,
)
from seqbook.robots.humanoid.events import (
    EVENTS,
    count_alternations,
    count_cycles,
    count_onsets,
)
from seqbook.robots.humanoid.joints import (
    _as_float,
    _check_in_limits,
    check_arm_joints,
    check_joints,
    scale_joints,
    unscale_joints,
)
from seqbook.robots.humanoid.kinematics import (
    IKResult,
    _arm_frames,
    _rot,
    arm_points,
    fk_hands,
    gaze,
    hand_jacobian,
    ik_hands,
    look_at,
    segments,
)
from seqbook.robots.humanoid.world import DEFAULT_OBJECT_XY, HumanoidWorld, WorldParams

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
