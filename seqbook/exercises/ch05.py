"""Checks for chapter 05 (goals in the initial state).

Exercises 05.2-05.4 act with the chapter's trained network in the humanoid world; the chapter
hands its experiment result over once with :func:`use` (``ex05.use(result)``), and the checks
rebuild the network from it (:func:`seqbook.experiments.tani2008_goals.trained_network`). Every
answer is judged by what the robot does in the simulated world, never by the network's
prediction.
"""

from __future__ import annotations

import numpy as np
from scipy.special import logit

from seqbook.exercises import exercise, multiple_choice, number

_STATE: dict = {}


def use(result) -> None:
    """Give the checks the chapter's experiment result (its trained network and contexts)."""
    from seqbook.experiments import Result
    from seqbook.experiments.tani2008_goals import trained_network

    if not isinstance(result, Result) or "net_c0" not in result.arrays:
        raise TypeError(
            "use() expects the Result of seqbook.experiments.tani2008_goals.run(...), got "
            f"{type(result).__name__}"
        )
    _STATE["result"] = result
    _STATE["net"] = trained_network(result)


def _net():
    if "net" not in _STATE:
        raise ValueError(
            "the checks need the chapter's trained network: run the experiment cell, which calls "
            "ex05.use(result), first"
        )
    return _STATE["net"]


def _activations(answer, what: str) -> np.ndarray:
    a = np.asarray(answer, dtype=float)
    if a.shape != (2,):
        raise ValueError(f"expected {what}: two activations, shape (2,), got shape {a.shape}")
    if not np.all(np.isfinite(a)) or np.any((a <= 0) | (a >= 1)):
        raise ValueError(f"expected {what} strictly between 0 and 1, got {a.tolist()}")
    return a


def _goal_in_world(a: np.ndarray, object_xy) -> tuple[int, dict]:
    """The goal the trained network reaches from the activations ``a`` (2,), judged in the
    world, and what the object did."""
    from seqbook.experiments import tani2008_goals as E

    ep = E.act(_net(), logit(a)[None], np.asarray(object_xy, dtype=float))
    pos = ep.world["obj_pos"][0]
    d = pos[-1] - pos[0]
    return int(E.goal_reached(ep)[0]), {"dx": d[0], "dy": d[1], "dz": d[2],
                                        "held": bool(ep.world["held"][0, -1])}  # fmt: skip


def _what_happened(info: dict) -> str:
    if not info["held"]:
        return "the robot does not hold the object at the end"
    return (
        f"the object ended {100 * info['dz']:+.1f} cm up, {100 * info['dy']:+.1f} cm to the left "
        f"(+) / right (−) of its start"
    )


# ---------------------------------------------------------------------------------------------
@exercise(
    "05.1",
    "How far from the box's centre is each hand when the tutor grasps it?",
    section="The robot, the tutor and the three goals",
    hints=(
        "the hands grasp the box at its ±y faces; add the half-width of the box along y and "
        "the hand's radius, then take off how far the tutor presses in (tasks.tutor.SQUEEZE)",
    ),
)
def _grip(answer):
    from seqbook.robots.humanoid import WorldParams
    from seqbook.tasks.tutor import SQUEEZE

    v = number(answer, "the distance in metres")
    p = WorldParams()
    want = p.box_size[1] / 2 + p.hand_radius - SQUEEZE
    if abs(v - want) < 1e-6:
        return True, f"{v:.4f} m: half the box (y) plus the hand radius, minus the squeeze"
    if abs(v - 100 * want) < 1e-4 or abs(v - 1000 * want) < 1e-3:
        return False, f"{v:g} looks like centimetres or millimetres: answer in metres"
    if abs(v - (p.box_size[1] + p.hand_radius - SQUEEZE)) < 1e-6:
        return False, "that uses the whole width of the box; the hand sits at one face"
    if abs(v - (p.box_size[1] / 2 + p.hand_radius)) < 1e-6:
        return False, "close: the tutor presses the hands a little into the box's sides"
    return False, f"{v:.4f} m is too {'large' if v > want else 'small'}"


@exercise(
    "05.2",
    "Find an initial context from which the robot carries the object to the left, object at the "
    "right position",
    section="The initial-context map",
    hints=(
        "look at where the move_left sequences' contexts lie in the map (Fig. of the map), "
        "and pick a point inside their cluster",
        "expit(result.arrays['goal_c0']) holds the goals' representative contexts as activations",
    ),
)
def _find_context(answer):
    from seqbook.experiments.tani2008_goals import GOALS
    from seqbook.tasks.positions import object_position

    a = _activations(answer, "an initial context")
    g, info = _goal_in_world(a, object_position("right"))
    if g == GOALS.index("move_left"):
        return True, f"from {np.round(a, 3).tolist()} the robot moved the object to the left"
    reached = "no goal" if g < 0 else GOALS[g]
    return False, f"from this context the world judged {reached}: {_what_happened(info)}"


def observed_demo(seed: int = 11) -> dict:
    """The demonstration of exercise 05.3: a goal shown with the object at an unseen position
    (0.16, −0.02), seen by the robot's head only. Returns ``{"sense": (1, T + 1, 10)}`` (use only
    the 2 head dims) and the object position; the goal is not given."""
    from seqbook.experiments.tani2008_goals import teaching_data

    d = teaching_data(seed, goals=("move_right",), repeats=1, object_xy=[[0.16, -0.02]])
    return {"sense": d["sense"], "object_xy": d["object_xy"][0]}


@exercise(
    "05.3",
    "Recognise the goal of a new demonstration from vision alone",
    section="Recognition: searching the initial context",
    hints=(
        "call E.recognise(net, demo['sense']); it returns the logits and the search path of "
        "activations: the answer is the path's last point",
    ),
)
def _recognise(answer):
    from seqbook.experiments import tani2008_goals as E

    a = _activations(answer, "the recognised initial context")
    res = _STATE.get("result")
    if res is None:
        _net()
    g = int(E.nearest_goal(logit(a)[None], res.arrays["c0"], res.arrays["c0_goal"])[0])
    if g == E.GOALS.index("move_right"):
        return True, "the search ended in the move_right cluster: the goal shown was moving right"
    return False, f"this context lies nearest the {E.GOALS[g]} cluster, not the goal shown"


@exercise(
    "05.4",
    "Predict what the point halfway between the lift and the move_left contexts does, then run it",
    section="Basins of the goals",
    hints=(
        "read the basin map at the midpoint of the two representatives; answer with a goal "
        "name ('lift', 'move_right', 'move_left') or 'none'",
        "then check your prediction with E.act(net, logit(mid)[None], object_position('centre'))",
    ),
)
def _predict_midpoint(answer):
    from scipy.special import expit

    from seqbook.experiments.tani2008_goals import GOALS
    from seqbook.tasks.positions import object_position

    if not isinstance(answer, str) or answer.strip() not in GOALS + ("none",):
        raise ValueError(f"answer with one of {GOALS + ('none',)}, got {answer!r}")
    _net()
    gc = expit(_STATE["result"].arrays["goal_c0"])
    mid = 0.5 * (gc[GOALS.index("lift")] + gc[GOALS.index("move_left")])
    g, info = _goal_in_world(mid, object_position("centre"))
    truth = "none" if g < 0 else GOALS[g]
    if answer.strip() == truth:
        return True, f"right: the world judged {truth} ({_what_happened(info)})"
    return False, f"the world judged something else: {_what_happened(info)}"


_MC = {
    "05.5": {
        "a": "a short τ does not make the network forget its weights; it changes how long a "
        "state lasts",
        "b": "with a short τ the context units follow their input quickly: the sensation of "
        "the approach, which differs with the object's position, overwrites the goal before the "
        "branch point, while the hands follow the object better",
        "c": "the number of context units is the same for every τ",
        "d": "the world is the same; the network is the one that changed",
    },
    "05.6": {
        "a": "the search does change the initial context; the weights are what stays frozen",
        "b": "the arm is not observed at all in the recognition of Fig. 7",
        "c": "the head follows the object, and the object's path after the grasp differs "
        "between the goals: the initial context that makes the network predict that path is the "
        "goal's",
        "d": "nothing in the search compares the observed sequence with the teaching data",
    },
}
_RIGHT = {"05.5": "b", "05.6": "c"}


def _mc(ex_id, answer):
    return multiple_choice(answer, _MC[ex_id], _RIGHT[ex_id])


@exercise(
    "05.5",
    "Why does a halved τ lose the goal but follow the object better?",
    section="The τ trade-off",
    hints=("ask how many steps a context unit with time constant τ keeps a value",),
)
def _mc5(answer):
    return _mc("05.5", answer)


@exercise(
    "05.6",
    "Why can the goal be recognised from the head's movement alone?",
    section="Recognition: searching the initial context",
    hints=("what does the head look at, and when do the goals' sensations start to differ?",),
)
def _mc6(answer):
    return _mc("05.6", answer)
