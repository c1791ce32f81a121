"""Helpers shared by the humanoid world's tests: hand targets at the box, IK, a joint path."""

from __future__ import annotations

import numpy as np

from seqbook.robots import humanoid as H


def grasp_targets(c, gap=-0.003):
    """Both hands at the ±y side faces of a box centred at ``c`` (surface gap ``gap``), (2, 3)."""
    p = H.WorldParams()
    d = 0.5 * p.box_size[1] + p.hand_radius + gap
    c = np.asarray(c, float)
    return np.stack([c + [0, d, 0], c - [0, d, 0]])


def ik(targets, q0=None):
    """Joint angles putting the hands at ``targets``; the solve must converge."""
    res = H.ik_hands(targets, q0, max_iter=200)
    assert res.converged.all(), res.error
    return res.q


def drive(world, q_from, q_to, n):
    """Linear joint path over ``n`` steps; returns the list of event dicts."""
    out = []
    for s in np.linspace(0, 1, n + 1)[1:]:
        out.append(world.step(q_from + s * (q_to - q_from)))
    return out
