"""The Kohonen-map adapters of the humanoid (seqbook.loop.coding.SOMCoding)."""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.nn as nn
from seqbook.loop import run
from seqbook.loop.coding import SOMCoding
from seqbook.robots.humanoid import HumanoidWorld, unscale_joints
from seqbook.tasks.tutor import demonstrations


@pytest.fixture(scope="module")
def demos():
    return demonstrations("lift", 3, np.random.default_rng(0))


@pytest.fixture(scope="module")
def coding(demos):
    return SOMCoding.fit(
        demos.sense, rng=np.random.default_rng(0), n_epochs=200, width=(4.0, 0.3), sigma=0.003
    )


def test_the_paper_s_map_sizes(coding):
    assert coding.vision.shape == (6, 6) and coding.proprio.shape == (8, 8)
    assert coding.n_code == 100
    assert coding.out_groups == [("vision", 36, "softmax"), ("proprio", 64, "softmax")]
    assert coding.input_groups["proprio"].tolist() == list(range(36, 100))


def test_encode_gives_two_distributions(coding, demos):
    x = coding.encode(demos.sense)
    assert x.shape == demos.sense.shape[:-1] + (100,)
    np.testing.assert_allclose(x[..., :36].sum(-1), 1)
    np.testing.assert_allclose(x[..., 36:].sum(-1), 1)


def test_round_trip_reconstructs_the_demonstrations(coding, demos):
    rms = coding.reconstruction_error(demos.sense)
    S = demos.sense
    spread = S.reshape(-1, 10).std(0)
    # the code keeps the movement: the error is a small part of each group's spread
    assert rms[0] < 0.5 * spread[:2].mean()
    assert rms[1] < 0.15 * spread[2:].mean()


def test_an_untrained_map_does_not_reconstruct(demos):
    """The trained map is what makes the code faithful (the round-trip test can fail)."""
    from seqbook.nn.som import KohonenMap

    rng = np.random.default_rng(0)
    raw = SOMCoding(KohonenMap((6, 6), 2, rng=rng), KohonenMap((8, 8), 8, rng=rng))
    trained = SOMCoding.fit(demos.sense, rng=np.random.default_rng(0), n_epochs=40, sigma=0.01)
    raw.sigma = trained.sigma
    assert (
        raw.reconstruction_error(demos.sense)[1] > 3 * trained.reconstruction_error(demos.sense)[1]
    )


def test_to_command_decodes_the_proprio_code_to_joint_targets(coding, demos):
    s = demos.sense[:, 10]
    y = coding.to_input(s)
    cmd = coding.to_command(y)
    q = unscale_joints(coding.decode(y))[:, 2:]
    np.testing.assert_allclose(cmd, q, atol=1e-12)
    # close to the joints that were coded
    assert np.abs(cmd - unscale_joints(s)[:, 2:]).max() < 0.06


def test_agent_runs_an_mtrnn_in_the_humanoid_world(coding):
    net = nn.MTRNN(coding.out_groups, n_fast=8, n_slow=4, n_seq=2, rng=np.random.default_rng(0))
    agent = coding.agent(net, index=[0, 1], record_states=True)
    ep = run(agent, HumanoidWorld(2), 6)
    assert ep.agent["x"].shape == (2, 6, 100) and ep.agent["y"].shape == (2, 6, 100)
    assert ep.commands.shape == (2, 6, 8) and np.all(np.isfinite(ep.commands))
    # the input the agent recorded is the code of the world's sensation
    np.testing.assert_allclose(ep.agent["x"][:, 3], coding.encode(ep.sensation[:, 3]))
    np.testing.assert_allclose(ep.commands[:, 2], coding.to_command(ep.agent["y"][:, 2]))


def test_the_agent_refuses_a_model_of_another_width(coding):
    net = nn.MTRNN([("a", 5, "softmax")], n_fast=3, n_slow=2, rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="100-cell code"):
        coding.agent(net)


def test_checkpoint_round_trip(coding, demos, tmp_path):
    back = SOMCoding.load(coding.save(tmp_path / "coding"))
    np.testing.assert_array_equal(
        back.encode(demos.sense[:, :5]), coding.encode(demos.sense[:, :5])
    )
    assert back.sigma == coding.sigma


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda c: c.to_input(np.zeros((2, 9))), r"\(\.\.\., 10\)"),
        (lambda c: c.to_command(np.zeros((2, 99))), r"\(\.\.\., 100\)"),
        (lambda c: c.decode(np.full((1, 100), np.nan)), "finite|NaN|nan"),
    ],
)
def test_bad_input_is_a_clear_value_error(coding, call, match):
    with pytest.raises(ValueError, match=match):
        call(coding)


def test_bad_maps_and_sigma():
    from seqbook.nn.som import KohonenMap

    rng = np.random.default_rng(0)
    v, p = KohonenMap((6, 6), 2, rng=rng), KohonenMap((8, 8), 8, rng=rng)
    with pytest.raises(ValueError, match="8-D"):
        SOMCoding(v, v)
    with pytest.raises(TypeError, match="KohonenMap"):
        SOMCoding(v, "map")
    with pytest.raises(ValueError, match="sigma"):
        SOMCoding(v, p, sigma=(0.01, -1))
