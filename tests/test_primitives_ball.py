"""The ball primitives' stroke parameters: ``roll_left``/``roll_right`` with ``depth``, ``push``
and ``gap`` (the defaults are the original flick; chapter 08 uses a longer, carrying stroke)."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook import config
from seqbook.robots import humanoid as hum
from seqbook.tasks import tutor
from seqbook.tasks.primitives import primitive

#: a carrying stroke: 12 cm at most in 1 s, ending 1.5 cm before the catching hand
CARRY = {"depth": 0.12, "push": 1.0, "gap": 0.015}


def _rolls(kw, n, world=None, seed=0):
    task = ["ball_ready"] + [("roll_left", kw), ("roll_right", kw)] * 6
    return tutor.demonstrations(task, n, config.rng(seed), obj="ball", world_params=world)


def test_the_default_roll_is_the_original_flick():
    for name in ("roll_left", "roll_right"):
        p = primitive(name)
        assert [s.duration for s in p.segments] == [0.3, 0.3, 0.6]
        assert [s.exact for s in p.segments] == [True, True, False]
        assert [s.duration for s in primitive(name, push=1.0).segments] == [0.3, 1.0, 0.6]
        assert [s.duration for s in primitive(name, push=1.0, speed=2).segments] == [0.15, 0.5, 0.3]


@pytest.mark.parametrize("bad", [{"depth": 0.0}, {"push": 0.0}, {"push": -1.0}, {"gap": -0.01}])
def test_a_stroke_without_length_or_time_is_refused(bad):
    with pytest.raises(ValueError, match="roll_left"):
        primitive("roll_left", **bad)


def _peak_ball_step(d):
    """Largest y-step [m] of the ball in one control step (per demonstration)."""
    return np.abs(np.diff(d.obj_pos[:, :, 1], axis=1)).max(axis=1)


@pytest.mark.parametrize("palm", [0.0, 0.02])
def test_the_carrying_stroke_rolls_the_ball_across_every_time_and_more_gently(palm):
    world = hum.WorldParams(palm=palm)
    flick, carry = _rolls({}, 4, world), _rolls(CARRY, 4, world)
    # the first stroke starts with the ball at the centre line: 11 crossings in 12 strokes
    assert flick.events["cross"].sum(axis=1).tolist() == [11] * 4
    assert carry.events["cross"].sum(axis=1).tolist() == [11] * 4
    # the ball is sent more gently (about 2.2 cm per step at most instead of 3.1), and the
    # play lasts longer
    assert (_peak_ball_step(carry) < 0.8 * _peak_ball_step(flick)).all()
    assert carry.mask.sum(axis=1).min() > flick.mask.sum(axis=1).max()


def test_a_stroke_that_stops_far_short_of_the_catcher_leaves_the_ball_short():
    # the same carrying stroke stopping 2 cm short, slowly: the ball no longer reaches the
    # catching hand, and the next strokes start away from it (the gap is not a free choice)
    kw = dict(CARRY, gap=0.02)
    d = _rolls(kw, 2, hum.WorldParams(palm=0.02))
    assert d.events["cross"].sum(axis=1).max() < 11
