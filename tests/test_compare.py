"""The learn / generate / recognise adapters, dead units and measures of seqbook.compare."""

import numpy as np
import pytest

from seqbook import compare, nn
from seqbook.compare import metrics as M
from seqbook.compare.adapters import CTRNNAdapter, NetAdapter
from seqbook.tasks import benchmarks as B

FAST = compare.Budget(epochs=5, recognition_iterations=3)


@pytest.fixture(scope="module")
def eight():
    return B.figure_eight()


@pytest.fixture(scope="module")
def branching():
    return B.goal_branching()


@pytest.fixture(scope="module")
def learned(branching):
    out = {}
    for name in compare.MODELS:
        a = compare.make(name, seed=1, budget=FAST)
        a.learn(branching)
        out[name] = a
    return out


# --------------------------------------------------------------------------- measures
def test_desired_path_has_no_error_and_takes_every_branch(eight):
    want = M.desired(eight, [0], 0, 48)
    assert M.generation_error(eight, want, [0]).tolist() == [0.0]
    assert M.ambiguity_success(eight, want, [0]) == (4, 4)


def test_half_a_lap_off_takes_the_wrong_lobe_at_every_crossing(eight):
    # the same eight, half a lap ahead: it passes the crossing when the right path does, then
    # enters the other lobe
    wrong = M.desired(eight, [0], 12, 48)
    assert M.ambiguity_success(eight, wrong, [0]) == (0, 4)
    assert M.generation_error(eight, wrong, [0])[0] > 0.05


def test_transition_error_of_known_paths():
    t = B.stochastic_branching()
    left, right = B.lobe(-1, B.LOBE_STATES), B.lobe(+1, B.LOBE_STATES)
    alternating = np.concatenate([left, right] * 6)[None]
    # P̂ = [[0, 1], [1, 0]] against [[.5, .5], [.75, .25]]: TV 0.5 and 0.25
    assert M.transition_error(t, alternating) == pytest.approx(0.375)
    still = np.full((1, 50, 2), 0.5)
    assert M.transition_error(t, still) == 1.0
    # a run that leaves the drawing has no visits from there on, even if it swings back across
    gone = np.concatenate([left, right, np.full((3, 2), -4.0), left, right, left])[None]
    assert [v.tolist() for v in M.branch_visits(t, gone)] == [[0, 1]]
    with pytest.raises(ValueError, match="not a stochastic task"):
        M.transition_error(B.figure_eight(), still)


# --------------------------------------------------------------------------- dead units
def test_dead_units_cut_outgoing_weights_of_a_copy():
    net = nn.CTRNN(2, 6, 2, rng=np.random.default_rng(0))
    broken = compare.dead_units_copy(net, np.array([1, 4]))
    assert np.all(broken.params["W"][:, [1, 4]] == 0) and np.all(
        broken.params["W_out"][:, [1, 4]] == 0
    )
    assert np.all(net.params["W"][:, [1, 4]] != 0)
    everything = compare.dead_units_copy(net, np.arange(6))
    y = everything.generate(np.full((1, 2), 0.3), 5)["y"]
    np.testing.assert_allclose(y, np.broadcast_to(net.params["b_out"], y.shape))


def test_dead_units_of_jordan_type_nets():
    net = nn.RNNPB(2, 5, 3, 2, rng=np.random.default_rng(0))
    g = net.unit_groups()
    broken = compare.dead_units_copy(net, np.r_[g["context"][:1], g["hidden"][:2]])
    assert np.all(broken.params["W_H"][:, g["context"][0]] == 0)
    assert np.all(broken.params["W_U"][:, :2] == 0) and np.any(broken.params["W_U"][:, 2:] != 0)
    with pytest.raises(ValueError, match="parametric-bias"):
        compare.dead_units_copy(net, g["pb"])
    with pytest.raises(ValueError, match="unit indices"):
        compare.dead_units_copy(net, np.array([99]))


def test_dead_units_of_the_gated_network():
    from seqbook.nn.gated import GatedNet

    net = GatedNet(2, 3, n_xi=4, n_fma=6, n_g=3, n_fg=5, n_xt=4, codes=np.eye(3))
    g = net.unit_groups()
    broken = compare.dead_units_copy(net, np.r_[g["xi"][1], g["g"][0], g["xi_tilde"][2]])
    p = broken.params
    assert np.all(p["W_xi"][:, 1] == 0) and np.all(p["W_m"][:, 1] == 0)
    assert np.all(p["W_g2"][:, 0] == 0) and np.all(p["W_out"][:, 2] == 0)
    assert np.count_nonzero(p["W_out"] == 0) == 2  # only that column
    with pytest.raises(ValueError, match="xi, g and xi_tilde"):
        compare.dead_units_copy(net, g["code"])


def test_som_code_round_trip(branching):
    a = compare.make("mtrnn_som", budget=FAST)
    a.learn(branching)
    code = a.scaler(branching.sequences)
    assert code.shape == (3, branching.length, 36)
    np.testing.assert_allclose(code.sum(-1), 1.0)
    back = a.scaler.inverse(code)
    # the map quantises: back near the states, within a map cell
    assert np.abs(back - branching.sequences).max() < 0.2


# --------------------------------------------------------------------------- adapters
@pytest.mark.parametrize("name", list(compare.MODELS))
def test_every_adapter_speaks_the_interface(name, learned, branching):
    a = learned[name]
    idx = np.arange(branching.n_seq)
    gen = a.generate(idx, 16)
    assert gen.shape == (3, 16, 2) and np.all(np.isfinite(gen))
    # no dead unit: the same paths bit for bit; 100 % dead: not the same paths
    same = a.with_dead_units(0.0, np.random.default_rng(0)).generate(idx, 16)
    np.testing.assert_array_equal(same, gen)
    dead = a.with_dead_units(1.0, np.random.default_rng(0)).generate(idx, 16)
    assert not np.allclose(dead, gen)
    assert a.memory() > 0 and a.n_units() > 0
    # a midway start with a window of past states
    mid = a.generate(idx, 4, start=branching.sequences[:, 8], history=branching.sequences[:, 5:8])
    assert mid.shape == (3, 4, 2)
    if name == "selforg":
        with pytest.raises(compare.CannotRepresent, match="no recognition"):
            a.recognise(branching.sequences)
    else:
        assert a.recognise(branching.sequences).shape == (3,)
        extra = a.scaler.som.prototypes.size if name == "mtrnn_som" else 0
        assert a.memory() == sum(v.size for v in a.model.params.values()) + extra


def test_selforg_stores_in_one_shot_and_resumes_midway(eight):
    a = compare.make("selforg")
    a.learn(eight)
    gen = a.generate([0], 48)
    # the redundant copies store 90 % of a state (a_min = 0.9): small, not zero
    assert M.generation_error(eight, gen, [0])[0] < 1e-5
    assert M.ambiguity_success(eight, gen, [0]) == (4, 4)
    mid = a.generate([0], 24, start=eight.sequences[:, 12], history=eight.sequences[:, 9:12])
    assert M.generation_error(eight, mid, [0], t0=12)[0] < 1e-5


def test_a_trained_net_draws_the_eight(eight):
    a = compare.make("ctrnn", budget=compare.Budget(epochs=600))
    a.learn(eight)
    err = M.generation_error(eight, a.generate([0], 48), [0])[0]
    untrained = compare.make("ctrnn", budget=compare.Budget(epochs=1))
    untrained.learn(eight)
    assert err < 0.1 * M.generation_error(eight, untrained.generate([0], 48), [0])[0]


def test_the_arm_executes_the_commands():
    t = B.puma_figure_eight()
    a = compare.make("selforg")
    a.learn(t)
    went = a.generate([0], 24)
    # what the generation returns is what the arm read: the wrist where its joints put it
    np.testing.assert_allclose(went, B.puma_world(went[0])[None], atol=1e-12)
    np.testing.assert_allclose(went[..., :3], t.sequences[:, 1:, :3], atol=0.01)
    assert M.ambiguity_success(t, went, [0]) == (2, 2)


def test_a_model_enters_with_a_few_lines(branching):
    class ElmanAdapter(NetAdapter):
        name = "elman_test"

        def build(self, task, rng):
            return nn.CTRNN(
                task.dim, 8, task.dim, tau=1.0, n_seq=task.n_seq, c0_units=range(2), rng=rng
            )

        def fault_units(self):
            return self.model.unit_groups()["hidden"]

    compare.register(ElmanAdapter)
    try:
        a = compare.make("elman_test", budget=FAST)
        a.learn(branching)
        assert a.generate([0, 2], 5).shape == (2, 5, 2)
        assert a.n_units() == 8
    finally:
        del compare.MODELS["elman_test"]


def test_clear_errors(branching):
    a = CTRNNAdapter(budget=FAST)
    with pytest.raises(ValueError, match="learn"):
        a.generate([0], 3)
    with pytest.raises(TypeError, match="BenchmarkTask"):
        a.learn(np.zeros((1, 3, 2)))
    a.learn(branching)
    with pytest.raises(ValueError, match="index"):
        a.generate([3], 3)
    with pytest.raises(ValueError, match="fraction"):
        a.with_dead_units(1.5, np.random.default_rng(0))
    with pytest.raises(ValueError, match="unknown model"):
        compare.make("lstm")
    with pytest.raises(ValueError, match="epochs"):
        compare.Budget(epochs=0)
    with pytest.raises(TypeError, match="Budget"):
        CTRNNAdapter(budget={"epochs": 3})
    with pytest.raises(TypeError, match="ModelAdapter"):
        compare.register(int)
