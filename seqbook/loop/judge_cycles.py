"""Judging the tasks of Tani, Nishimoto & Paine (2008, experiment 2) from the world's record.

The three tasks are judged as the tutor was instructed (§4.2): task 1 (``touch_both``) — both
hands grasp the object, let it go and the arms return home, the object never lifted; task 2
(``lift_3x``) — grasp, **three up–down cycles counted from the object's height**, the object
**never dropped**, released on the table, home; task 3 (``alternate_touch_8x``) — **eight
touches that alternate** left, right, left, ... (counted from the world's touch onsets),
nothing grasped, the object left in place, home. Every function reads only what the simulation
recorded in an :class:`~seqbook.loop.Episode` (object positions, ``held``, the world's events,
arm joints), never a network's prediction.

Examples
--------
>>> from seqbook.config import rng
>>> from seqbook.loop import run, tutor_agent
>>> agent, world = tutor_agent("lift_3x", 2, rng(0))
>>> ep = run(agent, world, agent.policy.plan.T + 5)
>>> lift_cycles(ep).tolist(), dropped(ep).tolist(), task_success(ep, "lift_3x").tolist()
([3, 3], [False, False], [True, True])
"""

from __future__ import annotations

import numpy as np

from seqbook._checks import check_scalar
from seqbook.robots import humanoid as hum

__all__ = [
    "TASK_JUDGES",
    "alternations",
    "dropped",
    "home_error",
    "lift_cycles",
    "task_report",
    "task_success",
]

#: the tasks judged here (the tutor's task names), in the paper's order 1, 2, 3
TASK_JUDGES: tuple[str, ...] = ("touch_both", "lift_3x", "alternate_touch_8x")
#: thresholds above the object's resting height [m] of one lift cycle (the tutor lifts by 6 cm)
CYCLE_LOW, CYCLE_HIGH = 0.02, 0.04
#: how far [m] the hands may be from their home position at the end
HOME_TOL = 0.03
#: how far [m] the object may be from where it started (tasks 1 and 3) at the end
PLACE_TOL = 0.02


def _world(ep, key: str) -> np.ndarray:
    if key not in ep.world:
        raise ValueError(
            f"the episode has no world record {key!r} (run the humanoid with record containing "
            f"'world'); it has {sorted(ep.world)}"
        )
    return np.asarray(ep.world[key])


def _events(ep, key: str) -> np.ndarray:
    if key not in ep.events:
        raise ValueError(f"the episode has no {key!r} events; it has {sorted(ep.events)}")
    return np.asarray(ep.events[key], dtype=bool)


def _onsets(flags: np.ndarray) -> np.ndarray:
    prev = np.concatenate([np.zeros_like(flags[:, :1]), flags[:, :-1]], axis=1)
    return flags & ~prev


def lift_cycles(ep, low: float = CYCLE_LOW, high: float = CYCLE_HIGH) -> np.ndarray:
    """Up–down cycles of the object (a rise above ``high``, then a fall below ``low``, metres
    above where it rested at the start), counted from the world, shape (B,) of int."""
    check_scalar("low", low, minimum=0.0)
    z = _world(ep, "obj_pos")[:, :, 2]
    dz = z - z[:, :1]
    return hum.count_cycles(dz, low, high, axis=1)


def dropped(ep, height: float = 0.01) -> np.ndarray:
    """The object was let go in the air: the hold ended (``held`` true, then false) while the
    object was more than ``height`` [m] above where it rested at the start. Shape (B,) of bool.

    (Putting it down first and then releasing it is not a drop.)"""
    z = _world(ep, "obj_pos")[:, :, 2]
    held = _world(ep, "held").astype(bool)
    up = (z - z[:, :1]) > height
    lost = held[:, :-1] & ~held[:, 1:]  # the hold ended between two snapshots
    return (lost & up[:, :-1]).any(axis=1)


def alternations(ep) -> np.ndarray:
    """Length of the alternating touch sequence (L, R, L, ... or R, L, ...) from the world's
    touch onsets, shape (B,) of int (:func:`seqbook.robots.humanoid.count_alternations`)."""
    L = _onsets(_events(ep, "touch_left"))
    R = _onsets(_events(ep, "touch_right"))
    return hum.count_alternations(L, R, axis=1)


def home_error(ep) -> np.ndarray:
    """Distance [m] of the hands (the worse one) from their home position at the end, (B,)."""
    hands = _world(ep, "hands")[:, -1]  # (B, 2, 3)
    home = hum.fk_hands(hum.HOME)
    return np.linalg.norm(hands - home, axis=-1).max(axis=-1)


def task_report(ep, task: str) -> dict:
    """Everything the judge of ``task`` looks at, per robot (arrays of shape (B,)), and
    ``success``."""
    if task not in TASK_JUDGES:
        raise ValueError(f"no judge for task {task!r}: expected one of {TASK_JUDGES}")
    pos = _world(ep, "obj_pos")
    held = _world(ep, "held")
    moved = np.linalg.norm(pos[:, -1, :2] - pos[:, 0, :2], axis=-1)
    rise = (pos[:, :, 2] - pos[:, :1, 2]).max(axis=1)
    rep = {
        "grasps": ep.count("grasp"),
        "releases": ep.count("release"),
        "held_end": held[:, -1].astype(bool),
        "home_error": home_error(ep),
        "moved": moved,
        "rise": rise,
        "cycles": lift_cycles(ep),
        "alternations": alternations(ep),
        "dropped": dropped(ep),
    }
    home = rep["home_error"] <= HOME_TOL
    if task == "touch_both":
        ok = (rep["grasps"] >= 1) & ~rep["held_end"] & (rise < CYCLE_LOW) & (moved < PLACE_TOL)
    elif task == "lift_3x":
        ok = (rep["cycles"] == 3) & ~rep["dropped"] & ~rep["held_end"]
    else:
        ok = (rep["alternations"] >= 8) & (rep["grasps"] == 0) & (moved < PLACE_TOL)
    rep["success"] = ok & home
    return rep


def task_success(ep, task: str) -> np.ndarray:
    """Whether each robot did ``task`` (judged in the world, see the module docstring), (B,)."""
    return task_report(ep, task)["success"]
