"""The Markov tutor of chapter 11: the chains, continuous tutoring judged in the world, and
reading the visited places off vision."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.config import rng
from seqbook.dynamics import symbolic
from seqbook.tasks.markov import (
    PHASES,
    PLACES,
    TUTORED,
    MarkovChain,
    MarkovTutor,
    markov_tutoring,
    place_chain,
    place_sensation,
    places_from_vision,
    plan_markov_tutoring,
)


@pytest.fixture(scope="module")
def tutored():
    return markov_tutoring(TUTORED["p50"], 3, 4, rng(3))


def test_the_papers_chains():
    for key, p in (("p50", 0.5), ("p25", 0.25), ("p12", 0.125)):
        c = TUTORED[key]
        assert c.states == PLACES
        assert c.prob("right", "centre") == p and c.prob("right", "left") == 1 - p
        assert c.prob("left", "centre") == 0.5 and c.prob("centre", "right") == 0.5
        np.testing.assert_allclose(np.diag(c.P), 0.0)
    # 50 %: every place equally often, one bit per transition
    np.testing.assert_allclose(TUTORED["p50"].stationary(), [1 / 3] * 3, atol=1e-12)
    assert TUTORED["p50"].entropy_rate(base=2) == pytest.approx(1.0, abs=1e-12)
    # 12.5 %: pi = pi P by hand, and h = sum_i pi_i H(row i)
    c = TUTORED["p12"]
    pi = c.stationary()
    np.testing.assert_allclose(pi @ c.P, pi, atol=1e-12)
    rows = [np.log(2), np.log(2), -(0.125 * np.log(0.125) + 0.875 * np.log(0.875))]
    assert c.entropy_rate() == pytest.approx(float(pi @ rows), rel=1e-12)
    assert c.entropy_rate() < TUTORED["p25"].entropy_rate() < TUTORED["p50"].entropy_rate()


def test_sampling_follows_the_matrix_and_is_seeded():
    c = place_chain(0.25)
    s = c.sample(4000, 3, rng=rng(1))
    assert s.shape == (3, 4000) and s.dtype.kind == "i"
    np.testing.assert_array_equal(s, c.sample(4000, 3, rng=rng(1)))
    est = c.estimate(s)
    np.testing.assert_allclose(est.P, c.P, atol=0.03)
    assert est.counts.sum() == 3 * 3999
    np.testing.assert_array_equal(c.sample(5, 2, s0="right", rng=rng(0))[:, 0], [2, 2])
    # the same draws as the library's sampler
    np.testing.assert_array_equal(
        c.sample(50, 2, s0=[0, 1], rng=rng(2)),
        symbolic.sample_markov_chain(c.P, 50, 2, s0=[0, 1], rng=rng(2)),
    )


def test_generic_chain_and_bad_input():
    three = MarkovChain(np.full((3, 3), 1 / 3))
    assert three.states == ("0", "1", "2") and three.entropy_rate() == pytest.approx(np.log(3))
    assert "MarkovChain(k=3" in repr(three)
    with pytest.raises(ValueError, match="rows of P must sum to 1"):
        MarkovChain([[0.5, 0.4], [0.5, 0.5]])
    with pytest.raises(ValueError, match="square matrix"):
        MarkovChain([[1.0, 0.0]])
    with pytest.raises(ValueError, match="non-negative"):
        MarkovChain([[1.5, -0.5], [0.5, 0.5]])
    with pytest.raises(ValueError, match="2 distinct str"):
        MarkovChain(np.eye(2), states=["a", "a"])
    with pytest.raises(ValueError, match="unknown state 'up'"):
        TUTORED["p50"].prob("up", "left")
    with pytest.raises(ValueError, match="p_right_centre"):
        place_chain(1.5)
    with pytest.raises(ValueError, match="must not stay at a place"):
        plan_markov_tutoring(MarkovChain(np.full((3, 3), 1 / 3), PLACES), 1, 2, rng(0))
    with pytest.raises(ValueError, match="places of layout"):
        plan_markov_tutoring(MarkovChain([[0, 1], [1, 0]], ["a", "b"]), 1, 2, rng(0))
    with pytest.raises(TypeError, match="MarkovChain"):
        plan_markov_tutoring(np.eye(3), 1, 2, rng(0))
    with pytest.raises(TypeError, match="MarkovPlan"):
        MarkovTutor("plan")


def test_tutoring_moves_the_object_as_the_chain_says(tutored):
    d = tutored
    B, n_tr = d.places.shape[0], d.places.shape[1] - 1
    assert (n_tr, B) == (4, 3)
    np.testing.assert_array_equal(d.final_places, d.places[:, -1])  # judged in the world
    assert np.all(d.places[:, 1:] != d.places[:, :-1])  # every transition moves the object
    np.testing.assert_array_equal(d.demos.final["n_grasp"], [n_tr] * B)
    np.testing.assert_array_equal(d.demos.final["n_release"], [n_tr] * B)
    # no cue in the sensation: 10 numbers of head and arm angles, nothing else
    assert d.sense.shape[2] == 10 and np.all((d.sense >= 0) & (d.sense <= 1))
    # the labels, for analysis: transitions 0..3 in order, each with the 7 primitives in order
    for b in range(B):
        m = d.mask[b]
        tr, ph = d.transition[b, m], d.phase[b, m]
        assert np.all(np.diff(tr) >= 0) and set(tr) == set(range(n_tr))
        for j in range(n_tr):
            assert symbolic.collapse_repeats(ph[tr == j]).tolist() == list(range(len(PHASES)))
        assert np.all(d.transition[b, ~m] == -1)


def test_places_read_off_vision(tutored):
    d = tutored
    visits = places_from_vision(d.sense[..., :2], mask=d.mask)
    for v, p in zip(visits, d.places):
        np.testing.assert_array_equal(v, p)
    # a broken reader that counts any step as a visit sees the centre in a left <-> right carry
    lr = np.flatnonzero(np.abs(np.diff(d.places, axis=1)).max(axis=1) == 2)
    if lr.size:
        b = lr[0]
        hasty = places_from_vision(d.sense[b, :, :2], min_dwell=1, mask=d.mask[b : b + 1])[0]
        assert len(hasty) > len(d.places[b])
    c = place_sensation()
    assert c.shape == (3, 2) and c[0, 0] > c[1, 0] > c[2, 0]  # left is +pan
    with pytest.raises(ValueError, match=r"shape \(T, 2\) or \(B, T, 2\)"):
        places_from_vision(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="finite"):
        places_from_vision(np.full((5, 2), np.nan))


def test_left_right_carries_in_the_data():
    # at least one left <-> right transition in a seeded batch, so the broken reader is tested
    d = plan_markov_tutoring(TUTORED["p50"], 3, 4, rng(3))
    assert np.any(np.abs(np.diff(d.places, axis=1)) == 2)


def test_step_wise_policy_is_the_recording(tutored):
    plan = plan_markov_tutoring(TUTORED["p50"], 3, 4, rng(3))
    world, policy = plan.make_world(), MarkovTutor(plan)
    policy.reset(world)
    sense = np.zeros((plan.B, plan.T, 10))
    trans = np.zeros((plan.B, plan.T), int)
    for t in range(plan.T):
        sense[:, t] = world.sense()
        world.step(policy.act(t, sense[:, t]))
        trans[:, t] = policy.transition
        assert np.all(policy.origin != policy.destination)
    np.testing.assert_array_equal(sense, tutored.sense)
    m = tutored.mask
    np.testing.assert_array_equal(trans[m], tutored.transition[m])


def test_speed_shortens_the_transitions():
    slow = plan_markov_tutoring(TUTORED["p50"], 2, 3, rng(0))
    fast = plan_markov_tutoring(TUTORED["p50"], 2, 3, rng(0), speed=2.0)
    ratio = fast.demo.lengths / slow.demo.lengths
    assert np.all((ratio > 0.4) & (ratio < 0.6))
    per = slow.demo.lengths / 3
    assert np.all((per > 75) & (per < 100))  # about 85 steps of 0.1 s per transition
