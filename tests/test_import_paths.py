"""Old import paths keep working after the robots/tasks modules moved or split."""

from __future__ import annotations

import importlib

import pytest

# every module-level name of seqbook/robots/humanoid.py before it became a package
HUMANOID = (
    "ARM_JOINT_NAMES ARM_LIMITS DEFAULT_OBJECT_XY EVENTS FOREARM HEAD HEAD_LIMITS HIP_HALF_WIDTH "
    "HIP_Z HOME HumanoidWorld IKResult IK_REST JOINT_LIMITS JOINT_NAMES NECK SEGMENT_NAMES "
    "SEGMENT_RADII SHOULDER UPPER_ARM WorldParams _ONE_ARM_LIMITS _SIDE _arm_frames _as_float "
    "_check_in_limits _rot arm_points check_arm_joints check_joints count_alternations "
    "count_cycles count_onsets fk_hands gaze hand_jacobian ik_hands look_at scale_joints "
    "segments unscale_joints"
).split()
# the public names (and the constants and helpers tests use) of seqbook/tasks/tutor.py before
# the primitives moved to seqbook/tasks/primitives.py
TUTOR = (
    "BALL_WAIT Context Demos EDGE_CLEAR HOVER_UP Maker PRE_GAP PRIMITIVES Primitive SQUEEZE "
    "Segment TASKS demonstrate demonstrations primitive run_joint_targets _weights _as_primitives"
).split()


@pytest.mark.parametrize(
    "module, names",
    [
        ("seqbook.robots.humanoid", HUMANOID),
        ("seqbook.tasks.tutor", TUTOR),
        ("seqbook.robots.mobile_objects", ["tutor", "run_objects", "ObjectsWorld"]),
    ],
)
def test_old_names_import(module, names):
    m = importlib.import_module(module)
    missing = [n for n in names if not hasattr(m, n)]
    assert not missing, f"{module} lost {missing}"
    assert set(getattr(m, "__all__", ())) <= set(dir(m)) | {"tutor"}


def test_the_humanoid_package_reexports_the_same_objects():
    import seqbook.robots.humanoid as H
    from seqbook.robots.humanoid import events, kinematics, world

    assert H.HumanoidWorld is world.HumanoidWorld and H.fk_hands is kinematics.fk_hands
    assert H.EVENTS is events.EVENTS


def test_robots_do_not_import_tasks_at_load():
    import json
    import subprocess
    import sys

    code = (
        "import json, sys, seqbook.robots.mobile_objects, seqbook.robots.humanoid, "
        "seqbook.robots.controllers, seqbook.robots.mobile_batch, seqbook.robots.puma560; "
        "print(json.dumps(sorted(m for m in sys.modules if m.startswith('seqbook.') and "
        "m.split('.')[1] not in ('robots', '_checks', 'config', '_source'))))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = json.loads(out.stdout)
    assert not [
        m for m in loaded if m.startswith(("seqbook.tasks", "seqbook.loop", "seqbook.nn"))
    ], loaded
