"""Every model in seqbook.nn against the written contract (seqbook.nn.contract).

Signatures via ``satisfies_contract`` and, for each clause, behaviour: gradients equal finite
differences, ``step`` equals ``forward``, a checkpoint round-trips, ``generate`` follows the
closed-loop map, recognition returns its path, hooks see the unit groups.
"""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.nn as nn
from seqbook.nn.contract import RecurrentModel, satisfies_contract


def build(name):
    rng = np.random.default_rng(3)
    if name == "CTRNN":
        return nn.CTRNN(2, 6, 2, tau=np.linspace(1, 3, 6), n_seq=2, c0_units=[0, 1], rng=rng)
    if name == "MTRNN":
        return nn.MTRNN([("a", 2, "sigmoid")], 3, 2, tau_slow=5.0, n_seq=2, rng=rng)
    if name == "JordanCTRNN":
        return nn.JordanCTRNN(2, 5, 4, tau=2.0, alpha=0.3, n_seq=2, rng=rng)
    if name == "RNNPB":
        m = nn.RNNPB(2, 5, 4, 2, n_seq=2, c0_units=[0], rng=rng)
        m.params["rho"][:] = rng.normal(size=(2, 2))
        return m
    if name == "RNNPB-integrating":
        return nn.RNNPB(2, 5, 4, 2, n_seq=2, integrate=True, tau=3.0, c0_units=[1], rng=rng)
    if name == "GatedNet":
        codes = rng.uniform(size=(2, 3))
        return nn.GatedNet(2, 3, n_xi=5, n_fma=7, n_g=4, n_fg=6, n_xt=5, alpha=0.5, dt=0.1, x_scale=1.0, v_scale=1.0, codes=codes, rng=rng)  # fmt: skip
    raise KeyError(name)


MODELS = ["CTRNN", "MTRNN", "JordanCTRNN", "RNNPB", "RNNPB-integrating", "GatedNet"]


def data(B=2, T=7, seed=0):
    return np.random.default_rng(seed).uniform(0.15, 0.85, size=(B, T + 1, 2))


@pytest.fixture(params=MODELS)
def model(request):
    return build(request.param)


def test_signatures(model):
    assert isinstance(model, RecurrentModel)
    assert satisfies_contract(model) == []


def test_contract_check_can_fail():
    class Half:
        params = {"W": np.zeros(2)}
        dtype = np.float64

        def forward(self, inputs):
            return {}

    missing = satisfies_contract(Half())
    assert "method step" in missing and "attribute n_in" in missing and "__repr__" in missing
    assert not isinstance(Half(), RecurrentModel)


def test_params_and_gradients(model):
    b = nn.next_step_batch(data())
    loss, grads = model.loss_and_grad(b, mix=0.3)
    assert set(grads) == set(model.params)
    assert all(grads[k].shape == v.shape for k, v in model.params.items())
    assert np.isclose(model.loss(b, mix=0.3), loss, rtol=1e-12)
    rep = nn.gradcheck(
        lambda p: model.loss_and_grad(b, mix=0.3),
        model.params,
        np.random.default_rng(0),
        n_entries=6,
    )
    assert nn.worst(rep) < 1e-6, nn.format_report(rep)


def test_forward_step_generate_and_closed_loop(model):
    X = data()[:, :-1]
    out = model.forward(X, mix=0.5)
    assert out["y"].shape == (2, 7, model.n_out)
    state, ys = model.initial_state(), []
    for t in range(7):
        y, state = model.step(X[:, t], state, mix=0.5)
        ys.append(y)
    np.testing.assert_allclose(np.stack(ys, 1), out["y"], atol=1e-12)
    gen = model.generate(X[:, 0], 5, index=[0, 0])  # the closed-loop map of sequence 0
    assert gen["y"].shape == (2, 5, model.n_out)
    cl = model.closed_loop_map()
    assert isinstance(cl, nn.ClosedLoop)
    # the generated run follows the closed-loop map from its second state on
    states = gen["u"] if "u" in gen else gen["state"][:, 1:]
    np.testing.assert_allclose(cl.step(states[:, 1]), states[:, 2], atol=1e-12)


def test_recognition_returns_its_path(model):
    c0, hist, path = model.infer_initial_state(data(), iterations=4, lr=0.1, return_path=True)
    assert c0.shape == (2, model.c0_units.size) and hist.shape == (4,)
    assert path.shape == (5, 2, model.c0_units.size) and np.array_equal(path[-1], c0)


def test_checkpoint_round_trip(model, tmp_path):
    path = model.save(tmp_path / "m")
    again = type(model).load(path)
    assert type(again) is type(model)
    for k, v in model.params.items():
        assert np.array_equal(again.params[k], v)
    X = data()[:, :-1]
    np.testing.assert_array_equal(again.forward(X)["y"], model.forward(X)["y"])
    other = nn.CTRNN if not isinstance(model, nn.CTRNN) else nn.MTRNN
    with pytest.raises(ValueError, match=r"checkpoint holds model_class"):
        other.load(path)


def test_repr_introduces_the_model(model):
    text = repr(model)
    assert text.startswith(type(model).__name__ + "(")
    for k, v in model.params.items():
        assert f"{k} {tuple(v.shape)}" in text
    assert "params (" in text
    if getattr(model, "integrate", True):
        assert "tau:" in text


def test_hooks_and_growth(model):
    groups = model.unit_groups()
    assert "all" in groups and all(g.ndim == 1 for g in groups.values())
    state = model.initial_state(B=2)
    _, state = model.step(data()[:, 0], state)
    assert model.get_units(state, "all").shape == (2, groups["all"].size)
    new = model.add_sequences(1)
    assert new.tolist() == [2] and model.n_seq == 3
    assert isinstance(model.lesioned(), type(model))


def test_the_contract_test_covers_every_exported_model():
    """A new engine exported from seqbook.nn cannot skip this file: its class must be listed."""
    from seqbook.nn._base import ModelBase

    exported = {
        name
        for name in nn.__all__
        if isinstance(getattr(nn, name), type) and issubclass(getattr(nn, name), ModelBase)
    }
    covered = {type(build(name)).__name__ for name in MODELS}
    assert exported and exported <= covered, f"models not in MODELS: {sorted(exported - covered)}"


def test_every_model_world_and_memory_introduces_itself():
    """``__repr__`` with sizes on the models' helpers, the sequence memory and every world."""
    import seqbook.loop as loop
    import seqbook.robots.mobile as mobile
    import seqbook.robots.mobile_batch as mobile_batch
    from seqbook.robots.humanoid import HumanoidWorld
    from seqbook.robots.mobile_objects import ObjectsWorld
    from seqbook.robots.puma560 import Puma560
    from seqbook.selforg import SequenceMemory

    classes = [
        nn.OnlinePBRegressor,
        nn.State,
        SequenceMemory,
        HumanoidWorld,
        ObjectsWorld,
        mobile.MazeWorld,
        mobile_batch.BatchMaze,
        mobile_batch.MazeRobots,
        Puma560,
        loop.HumanoidEnv,
        loop.ObjectsEnv,
        loop.MazeEnv,
    ]
    plain = [c.__name__ for c in classes if c.__repr__ is object.__repr__]
    assert not plain, f"no __repr__: {plain}"
    reg = nn.OnlinePBRegressor(build("RNNPB"), window=3, passes=2, lr=0.1)
    assert repr(reg).startswith("OnlinePBRegressor(RNNPB n_x=2, n_pb=2; window=3, passes=2")
    assert "no observation yet" in repr(reg)
    reg.step(data(B=2)[:, 0])
    assert "B=2" in repr(reg)
