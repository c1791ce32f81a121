"""Judging a humanoid episode from the world, not from the network: was the object lifted, moved,
kept hold of?

Every function reads only what the simulation recorded in an :class:`~seqbook.loop.Episode`
(the object's position ``world["obj_pos"]``, whether it is held ``world["held"]``, the grasp and
release events), never a prediction, so a network that merely *predicts* a lift without doing it
fails. Each returns one boolean per robot, shape (B,).

Examples
--------
>>> import numpy as np
>>> from seqbook.config import rng
>>> from seqbook.loop import run, tutor_agent
>>> agent, world = tutor_agent("lift", 2, rng(0))
>>> ep = run(agent, world, agent.policy.plan.T)
>>> lifted(ep).tolist(), kept_hold(ep).tolist()
([True, True], [True, True])
>>> moved(ep, [0.0, 1.0], 0.05).tolist()  # a lift does not move the box to the left
[False, False]
"""

from __future__ import annotations

import numpy as np

from seqbook._checks import check_finite_array, check_scalar

__all__ = ["kept_hold", "lifted", "moved"]


def _world(ep, key: str) -> np.ndarray:
    if key not in ep.world:
        raise ValueError(
            f"the episode has no world record {key!r} (run the humanoid with record containing "
            f"'world'); it has {sorted(ep.world)}"
        )
    return np.asarray(ep.world[key])


def lifted(ep, height: float = 0.03) -> np.ndarray:
    """The object is held at the end and its centre is at least ``height`` [m] above where it
    rested at the start.

    Parameters
    ----------
    ep : Episode
        A humanoid episode with world records.
    height : float
        Lift required [m] (the tutor's ``lift`` raises it by 6 cm).

    Returns
    -------
    ndarray of bool, shape (B,)
    """
    height = check_scalar("height", height, minimum=0.0)
    z = _world(ep, "obj_pos")[:, :, 2]
    return _world(ep, "held")[:, -1] & (z[:, -1] - z[:, 0] >= height)


def moved(ep, direction, distance: float, *, held: bool = True) -> np.ndarray:
    """The object's centre moved at least ``distance`` [m] along ``direction`` (x forward, y to
    the robot's left) from its start, and (``held=True``) is held at the end.

    Parameters
    ----------
    ep : Episode
    direction : array_like, shape (2,)
        Horizontal direction (normalised here), e.g. ``(0, 1)`` for ``move_left``.
    distance : float
    held : bool
        Also require the object to be held at the end (False: e.g. after ``put_left``).

    Returns
    -------
    ndarray of bool, shape (B,)
    """
    d = check_finite_array("direction", direction, shape=(2,))
    n = float(np.hypot(*d))
    if n == 0:
        raise ValueError("direction must not be (0, 0)")
    distance = check_scalar("distance", distance, minimum=0.0)
    xy = _world(ep, "obj_pos")[:, :, :2]
    ok = (xy[:, -1] - xy[:, 0]) @ (d / n) >= distance
    return ok & _world(ep, "held")[:, -1] if held else ok


def kept_hold(ep) -> np.ndarray:
    """The object was grasped and never released or dropped afterwards (held at the end)."""
    if "grasp" not in ep.events or "release" not in ep.events:
        raise ValueError(f"the episode has no grasp/release events; it has {sorted(ep.events)}")
    g = np.asarray(ep.events["grasp"], bool)
    r = np.asarray(ep.events["release"], bool)
    first = np.where(g.any(axis=1), g.argmax(axis=1), g.shape[1])
    after = np.arange(g.shape[1])[None, :] >= first[:, None]
    return g.any(axis=1) & ~(r & after).any(axis=1) & _world(ep, "held")[:, -1]
