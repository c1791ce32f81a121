"""CTRNN controllers: groups, connectivity masks (the bottleneck net), clamps and lesions."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.robots.controllers import (
    CTRNNController,
    bottleneck_layout,
    fully_connected_layout,
    random_navigators,
)

B, S = 4, 8


def _genome(N, seed=0):
    g = np.random.default_rng(seed)
    return dict(
        W=g.normal(0, 1.5, (B, N, N)),
        W_in=g.normal(0, 1.5, (B, N, S)),
        b=g.normal(0, 1, (B, N)),
        tau=g.uniform(1, 5, (B, N)),
        W_out=g.normal(0, 2, (B, 2, N)),
        b_out=g.normal(0, 1, (B, 2)),
        max_speed=0.2,
        u0=g.normal(0, 1, (B, N)),
    )


def _run(c, sensors):
    c.reset()
    wheels, u = [], []
    for s in sensors:
        wheels.append(c(s))
        u.append(c.u.copy())
    return np.array(wheels), np.array(u)


SENSORS = np.random.default_rng(9).uniform(0, 1, (30, B, S))


def test_bottleneck_layout_connectivity():
    lay = bottleneck_layout()
    g = lay.groups
    assert lay.n_neurons == 11 and len(g["lower"]) == 5 and len(g["upper"]) == 4
    assert set(g["motor"]) <= set(g["lower"]) and set(g["task"]) <= set(g["upper"])
    assert not lay.mask[np.ix_(g["upper"], g["lower"])].any()
    assert not lay.mask[np.ix_(g["lower"], g["upper"])].any()
    assert lay.mask[np.ix_(g["bottleneck"], g["lower"])].all()
    assert lay.mask[np.ix_(g["upper"], g["bottleneck"])].all()
    assert lay.mask_in[g["lower"]].all() and not np.delete(lay.mask_in, g["lower"], 0).any()
    assert lay.mask_out.sum() == 2 and lay.mask_out[0, 0] and lay.mask_out[1, 1]
    std = fully_connected_layout()
    assert std.n_neurons == 9 and std.mask.all() and std.groups["task"].tolist() == [7, 8]


def test_a_mask_equals_zeroed_weights():
    lay = bottleneck_layout()
    gen = _genome(11)
    masked = CTRNNController(**gen, layout=lay)
    zeroed = dict(gen, W=gen["W"] * lay.mask, W_in=gen["W_in"] * lay.mask_in,
                  W_out=gen["W_out"] * lay.mask_out)  # fmt: skip
    plain = CTRNNController(**zeroed)
    w1, u1 = _run(masked, SENSORS)
    w2, u2 = _run(plain, SENSORS)
    assert np.array_equal(w1, w2) and np.array_equal(u1, u2)
    np.testing.assert_array_equal(masked.W, gen["W"])  # the genome is kept
    # and the mask matters: the unmasked genome drives differently
    w3, _ = _run(CTRNNController(**gen), SENSORS)
    assert np.abs(w3 - w1).max() > 1e-3


def test_information_crosses_the_bottleneck_in_two_steps():
    lay = bottleneck_layout()
    gen = _genome(11, seed=1)
    u0b = gen["u0"].copy()
    u0b[:, lay.groups["upper"]] += 1.0  # another upper state
    a = CTRNNController(**gen, layout=lay)
    b = CTRNNController(**dict(gen, u0=u0b), layout=lay)
    _, ua = _run(a, SENSORS[:3])
    _, ub = _run(b, SENSORS[:3])
    low = lay.groups["lower"]
    assert np.array_equal(ua[0][:, low], ub[0][:, low])  # step 1: upper -> BN only
    assert np.abs(ua[1][:, low] - ub[1][:, low]).max() > 1e-6  # step 2: BN -> lower


def test_a_per_individual_mask():
    gen = _genome(5)
    m = np.ones((B, 5, 5), bool)
    m[2] = False  # individual 2 has no recurrent connections
    c = CTRNNController(**gen, mask=m)
    assert np.all(c.W_eff[2] == 0) and np.array_equal(c.W_eff[0], gen["W"][0])


def test_clamp_holds_a_group_per_individual_and_unclamp_releases():
    lay = bottleneck_layout()
    c = CTRNNController(**_genome(11), layout=lay)
    vals = np.array([[0.1, 0.9], [0.5, 0.5], [np.nan, 0.3], [0.7, np.nan]])
    c.clamp("bottleneck", vals)
    for s in SENSORS[:10]:
        c(s)
        a = c.units("bottleneck")
        np.testing.assert_allclose(a[~np.isnan(vals)], vals[~np.isnan(vals)], atol=1e-12)
    free_before = c.units("bottleneck")[2, 0]
    c(SENSORS[10])
    assert c.units("bottleneck")[2, 0] != free_before
    c.reset()  # the clamp survives a reset
    np.testing.assert_allclose(c.units("bottleneck")[0], [0.1, 0.9], atol=1e-12)
    c.unclamp("bottleneck")
    c(SENSORS[0])
    assert np.abs(c.units("bottleneck")[0] - [0.1, 0.9]).max() > 1e-6
    # clamping changes the behaviour (the papers' clamp of the BN plane steers the robot)
    c2 = CTRNNController(**_genome(11), layout=lay)
    w_free, _ = _run(c2, SENSORS)
    c2.clamp("bottleneck", [0.05, 0.95])
    w_clamped, _ = _run(c2, SENSORS)
    assert np.abs(w_free - w_clamped).max() > 1e-3


def test_clamp_potentials_and_indices():
    c = CTRNNController(**_genome(5))
    c.clamp([3, 4], [2.0, -1.0], what="u")
    c(SENSORS[0])
    np.testing.assert_array_equal(c.u[:, 3:], np.broadcast_to([2.0, -1.0], (B, 2)))
    c.unclamp([3, 4])
    assert "clamped=[]" in repr(c)


def test_lesion_lower_to_bottleneck_leaves_the_upper_level_deaf():
    lay = bottleneck_layout()
    c = CTRNNController(**_genome(11, seed=2), layout=lay)
    cut = c.lesioned(cut=[("lower", "bottleneck")])
    other = np.random.default_rng(5).uniform(0, 1, SENSORS.shape)
    _, u1 = _run(cut, SENSORS)
    _, u2 = _run(cut, other)
    top = np.concatenate([lay.groups["bottleneck"], lay.groups["upper"]])
    assert np.array_equal(u1[:, :, top], u2[:, :, top])  # upper + BN ignore the sensors now
    _, v1 = _run(c, SENSORS)
    _, v2 = _run(c, other)
    assert np.abs(v1[:, :, top] - v2[:, :, top]).max() > 1e-6  # the intact net hears them
    assert c.mask[:, 5, 0].all()  # the original is untouched


def test_lesioned_continues_from_the_current_state_and_cuts_sensors_and_motors():
    c = random_navigators(B, np.random.default_rng(0))
    for s in SENSORS[:5]:
        c(s)
    blind = c.lesioned(cut=[("sensors", "all")])
    np.testing.assert_array_equal(blind.u, c.u)
    w1 = blind(SENSORS[5])
    blind2 = c.lesioned(cut=[("sensors", "all")])
    w2 = blind2(np.zeros((B, S)))
    assert np.array_equal(w1, w2)
    still = c.lesioned(cut=[("all", "motors")])
    w = still(SENSORS[6])
    m = 0.5 * (1 + np.tanh(0.5 * c.b_out))
    np.testing.assert_allclose(w, c.max_speed * (2 * m - 1), atol=1e-15)


def test_bad_structure_and_interventions():
    gen = _genome(5)
    with pytest.raises(ValueError, match=r"mask must have shape \(5, 5\) or \(4, 5, 5\)"):
        CTRNNController(**gen, mask=np.ones((3, 3), bool))
    with pytest.raises(ValueError, match="boolean"):
        CTRNNController(**gen, mask=np.full((5, 5), 0.5))
    with pytest.raises(ValueError, match="layout is for 11 neurons"):
        CTRNNController(**gen, layout=bottleneck_layout())
    with pytest.raises(ValueError, match="group 'x' must hold neuron indices"):
        CTRNNController(**gen, groups={"x": [7]})
    with pytest.raises(ValueError, match="other than 'all'"):
        CTRNNController(**gen, groups={"all": [0]})
    c = CTRNNController(**gen, groups={"motor": [0, 1]})
    with pytest.raises(ValueError, match="unknown group 'bottleneck'"):
        c.clamp("bottleneck", [0.5, 0.5])
    with pytest.raises(ValueError, match=r"shape \(2,\) or \(4, 2\)"):
        c.clamp("motor", [0.5, 0.5, 0.5])
    with pytest.raises(ValueError, match=r"in \(0, 1\)"):
        c.clamp("motor", [0.5, 1.0])
    with pytest.raises(ValueError, match="what must be"):
        c.clamp("motor", [0.5, 0.5], what="x")
    with pytest.raises(ValueError, match="not clamped"):
        c.unclamp("motor")
    with pytest.raises(ValueError, match=r"\(src, dst\) pairs"):
        c.lesioned(cut=["motor"])
    with pytest.raises(ValueError, match="unknown group"):
        c.lesioned(cut=[("motor", "nowhere")])
    assert "groups={'motor': 2}" in repr(c)
