"""The humanoid's body: joint names and limits, link lengths, postures, drawing segments.

See :mod:`seqbook.robots.humanoid` for the frames, units and the table of joint limits.

Examples
--------
>>> from seqbook.robots.humanoid import ARM_LIMITS, HOME, JOINT_NAMES
>>> JOINT_NAMES[:3]
('head_pan', 'head_tilt', 'l_sh_pitch')
>>> bool(((HOME >= ARM_LIMITS[:, 0]) & (HOME <= ARM_LIMITS[:, 1])).all())
True
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "ARM_JOINT_NAMES",
    "ARM_LIMITS",
    "FOREARM",
    "HEAD",
    "HEAD_LIMITS",
    "HIP_HALF_WIDTH",
    "HIP_Z",
    "HOME",
    "IK_REST",
    "JOINT_LIMITS",
    "JOINT_NAMES",
    "NECK",
    "SEGMENT_NAMES",
    "SEGMENT_RADII",
    "SHOULDER",
    "UPPER_ARM",
]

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
