"""Reference outputs of the robots and tutors, stored before the [house] refactoring.

``compute()`` runs a few tutor demonstrations, humanoid rollouts with events, objects-scene
episodes, maze runs and Puma 560 kinematics/dynamics, and returns them as one flat dict of
arrays. ``tests/data/robot_reference.npz`` holds what this gave before the refactoring (saved
with ``seqbook.io``, never pickle); ``test_reference_outputs.py`` checks the refactored code
reproduces every array bit for bit. Regenerate only on purpose:
``python tests/_reference_outputs.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

PATH = Path(__file__).with_name("data") / "robot_reference.npz"

# (task, n, seed, kwargs)
TUTOR_CASES = (
    ("lift", 3, 1, {}),
    ("move_left", 2, 2, {"object_xy": [[0.16, 0.06], [0.18, -0.05]]}),
    ("alternate_touch_8x", 2, 3, {}),
    ("ball_roll", 2, 4, {"obj": "ball"}),
    ("ball_lift_drop", 1, 5, {"obj": "ball"}),
    ("put_left", 2, 6, {"gain": 0.5}),
    ("clap_3x", 1, 7, {"timing": 0.0, "noise": 0.0}),
    ("lift_3x", 1, 8, {}),
)


def _flatten(prefix: str, d, out: dict) -> None:
    for k, v in d.items():
        key = f"{prefix}.{k}"
        if isinstance(v, dict):
            _flatten(key, v, out)
        elif v is None:
            continue
        else:
            out[key] = np.asarray(v)


def _demos_dict(d) -> dict:
    fields = ("sense", "targets", "ball", "obj_pos", "hands", "held", "events", "labels",
              "mask", "lengths", "object_xy", "cart", "ik_error", "final")  # fmt: skip
    return {f: getattr(d, f) for f in fields}


def compute() -> dict[str, np.ndarray]:
    from seqbook.config import rng
    from seqbook.robots import humanoid as H
    from seqbook.robots import puma560 as P
    from seqbook.robots.controllers import random_navigators
    from seqbook.robots.mobile import make_maze, run_maze
    from seqbook.robots.mobile_batch import BatchMaze
    from seqbook.robots.mobile_objects import ObjectsScene, run_objects, tutor
    from seqbook.tasks import tutor as T

    out: dict[str, np.ndarray] = {}
    for task, n, seed, kw in TUTOR_CASES:
        d = T.demonstrations(task, n, rng(seed), **kw)
        _flatten(f"demos.{task}", _demos_dict(d), out)
    d1 = T.demonstrate("move_right", rng(9))
    _flatten("demonstrate.move_right", _demos_dict(d1), out)
    # humanoid rollouts: replay of lift targets, ball pushed, gain < 1
    d = T.demonstrations("lift", 2, rng(10))
    r = T.run_joint_targets(d.targets, object_xy=d.object_xy, gain=0.7)
    _flatten("replay.lift", r, out)
    w = H.HumanoidWorld(2, obj="ball", object_xy=[[0.2, 0.0], [0.2, 0.2]], head_gain=0.5)
    w.obj_vel[:, :2] = [[0.0, 0.3], [0.05, 1.0]]
    pos, ev = [], []
    for _ in range(25):
        e = w.step(H.HOME)
        pos.append(w.obj_pos.copy())
        ev.append(np.stack([e[k] for k in (*H.EVENTS, "held")]))
    out["ball.pos"], out["ball.events"] = np.array(pos), np.array(ev)
    _flatten("ball.final", w.state(), out)
    g = rng(11)
    q = g.uniform(-1, 1, (4, 8)) * 0.5 + H.IK_REST
    q = np.clip(q, H.ARM_LIMITS[:, 0], H.ARM_LIMITS[:, 1])
    out["hum.fk"], out["hum.jac"] = H.fk_hands(q), H.hand_jacobian(q)
    out["hum.ik"] = H.ik_hands(H.fk_hands(q) + 0.01, H.IK_REST).q
    out["hum.segments"] = H.segments(np.concatenate([np.zeros((4, 2)), q], axis=1))
    # Puma 560
    g = rng(12)
    q, qd, qdd = (g.uniform(-1, 1, (5, 6)) for _ in range(3))
    out["puma.fkine"], out["puma.jacobian"] = P.fkine(q), P.jacobian(q)
    out["puma.rne"], out["puma.inertia"] = P.rne(q, qd, qdd), P.inertia(q)
    out["puma.coriolis"], out["puma.gravload"] = P.coriolis(q, qd), P.gravload(q)
    # objects scene
    sc = ObjectsScene()
    for b, t in (("point", "left"), ("push", "centre"), ("hit", "right")):
        ep = run_objects(tutor(b, t, sc), 160, sc)
        ev = ep.pop("events")
        _flatten(f"objects.{b}_{t}", ep, out)
        for k in ("pointed_seconds", "displacement", "body_contact", "strike_rate"):
            out[f"objects.{b}_{t}.events.{k}"] = np.asarray(ev[k])
    # maze: pymunk and the numpy twin, CTRNN navigators
    maze = make_maze()
    poses = np.tile(maze.home, (4, 1))
    ctrl = random_navigators(4, rng(13))
    _flatten("maze.pymunk", run_maze(ctrl, 150, poses, maze), out)
    ctrl = random_navigators(4, rng(13))
    _flatten("maze.twin", BatchMaze(maze).run(ctrl, 150, poses), out)
    return out


if __name__ == "__main__":
    from seqbook import io

    PATH.parent.mkdir(exist_ok=True)
    io.save(PATH, compute(), meta={"what": "robot/tutor reference outputs before [house]"})
    print(PATH)
