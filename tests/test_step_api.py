"""The step API: ``initial_state`` / ``step`` equal ``forward`` / ``generate`` for every model.

Also: copy-and-resume, the refusal of foreign states, unit groups / get_units / set_units,
``lesioned``, and ``OnlinePBRegressor.step -> (pb, y_next)``.
"""

from __future__ import annotations

import numpy as np
import pytest

from seqbook import nn

TOL = 1e-12


def make(kind: str, dtype=np.float64):
    rng = np.random.default_rng(5)
    if kind == "ctrnn":
        return nn.CTRNN(
            3, 7, 3, tau=np.linspace(1, 5, 7), n_seq=3, c0_units=[0, 3], dtype=dtype, rng=rng
        )
    if kind == "ctrnn_softmax":
        Wm = (rng.uniform(size=(6, 6)) < 0.6).astype(float)
        return nn.CTRNN(
            3,
            6,
            3,
            tau=2.0,
            activation="sigmoid",
            readout="softmax",
            n_seq=3,
            c0_units=[1, 2],
            W_mask=Wm,
            dtype=dtype,
            rng=rng,
        )
    if kind == "mtrnn":
        m = nn.MTRNN(
            [("v", 2, "softmax"), ("p", 1, "sigmoid")],
            n_fast=4,
            n_slow=3,
            tau_slow=8.0,
            n_seq=3,
            c0_units="slow",
            dtype=dtype,
            rng=rng,
        )
        m.params["c0"][:] = rng.normal(size=m.params["c0"].shape)
        return m
    if kind == "jordan":
        m = nn.JordanCTRNN(
            3, 6, 4, tau=np.linspace(1.5, 4, 7), alpha=0.3, n_seq=3, dtype=dtype, rng=rng
        )
        m.params["c0"][:] = rng.normal(size=m.params["c0"].shape)
        return m
    if kind == "rnnpb":
        m = nn.RNNPB(3, 6, 4, 2, n_seq=3, dtype=dtype, rng=rng)
        m.params["rho"][:] = rng.normal(size=(3, 2))
        return m
    if kind == "rnnpb_int":
        m = nn.RNNPB(
            3,
            6,
            4,
            2,
            n_seq=3,
            integrate=True,
            tau=3.0,
            alpha=0.5,
            c0_units=[0, 2],
            dtype=dtype,
            rng=rng,
        )
        m.params["rho"][:] = rng.normal(size=(3, 2))
        m.params["c0"][:] = rng.normal(size=(3, 2))
        return m
    raise KeyError(kind)


KINDS = ["ctrnn", "ctrnn_softmax", "mtrnn", "jordan", "rnnpb", "rnnpb_int"]
MIXES = [0.0, 0.5, np.array([1.0, 0.0, 0.3]), 1.0]


def inputs(kind, B=3, T=9, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(0.1, 0.9, size=(B, T, 3))


def step_through(m, X, state, mix):
    ys, states = [], []
    for t in range(X.shape[1]):
        y, state = m.step(X[:, t], state, mix=mix)
        ys.append(y)
        states.append(state)
    return np.stack(ys, axis=1), states


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("mix_i", range(len(MIXES)))
def test_stepping_equals_forward(kind, mix_i):
    m, mix = make(kind), MIXES[mix_i]
    X = inputs(kind)
    index = np.array([2, 0, 1])
    out = m.forward(X, index=index, mix=mix)
    ys, states = step_through(m, X, m.initial_state(index), mix)
    np.testing.assert_allclose(ys, out["y"], rtol=0, atol=TOL)
    if "u" in out:  # leaky models: the whole state, every step
        np.testing.assert_allclose(np.stack([s.u for s in states], 1), out["u"], atol=TOL)
        np.testing.assert_allclose(np.stack([s.a for s in states], 1), out["a"], atol=TOL)
    else:
        bottom = np.stack([np.concatenate([s.x_state, s.context], 1) for s in states], 1)
        np.testing.assert_allclose(bottom, out["state"][:, 1:], atol=TOL)
        np.testing.assert_allclose(np.stack([s.h for s in states], 1), out["h"], atol=TOL)
    assert states[-1].t == X.shape[1]


@pytest.mark.parametrize("kind", KINDS)
def test_stepping_closed_loop_equals_generate(kind):
    m = make(kind)
    x0 = inputs(kind)[:, 0]
    gen = m.generate(x0, 12, index=[1, 1, 2])
    state = m.initial_state([1, 1, 2])
    y, state = m.step(x0, state, mix=1.0)
    ys = [y]
    for _ in range(11):
        y, state = m.step(None, state, mix=1.0)  # pure generation: no input needed
        ys.append(y)
    np.testing.assert_allclose(np.stack(ys, 1), gen["y"], atol=TOL)


@pytest.mark.parametrize("kind", ["ctrnn", "mtrnn", "jordan", "rnnpb_int"])
def test_c0_init_equals_forward(kind):
    m = make(kind)
    X = inputs(kind, B=2)
    c0 = np.random.default_rng(1).normal(size=(2, m.c0_units.size))
    if "u" in m.forward(X[:, :1]):
        u_init = np.array(m.initial_state(B=2))
        u_init[:, m.c0_units] = c0
        ref = m.forward(X, u_init=u_init, mix=0.4)["y"]
    else:
        ref = m.forward(X, c0=c0, mix=0.4)["y"]
    ys, _ = step_through(m, X, m.initial_state(c0=c0), 0.4)
    np.testing.assert_allclose(ys, ref, atol=TOL)


@pytest.mark.parametrize("kind", ["rnnpb", "rnnpb_int"])
def test_pb_init_equals_forward(kind):
    m = make(kind)
    X = inputs(kind, B=2)
    pb = np.array([[0.2, 0.9], [0.6, 0.4]])
    ref = m.forward(X, index=[0, 0], pb=pb, mix=np.array([0.0, 1.0, 0.5]))["y"]
    ys, _ = step_through(m, X, m.initial_state(0, 2, pb=pb), np.array([0.0, 1.0, 0.5]))
    np.testing.assert_allclose(ys, ref, atol=TOL)


@pytest.mark.parametrize("kind", KINDS)
def test_context_init_resumes_a_run(kind):
    """``context=`` the full state of step t: stepping on equals forward from step t (open loop)."""
    m = make(kind)
    X = inputs(kind)
    out = m.forward(X, index=[0, 1, 2])
    t = 4
    if "u" in out:
        state = m.initial_state(context=out["u"][:, t - 1])
        ys, _ = step_through(m, X[:, t:], state, 0.0)
        np.testing.assert_allclose(ys, out["y"][:, t:], atol=TOL)
    else:
        # the context of step 0 as the full context gives the run from step 0
        ctx0 = out["state"][:, 0, m.n_x :]
        ys, _ = step_through(m, X, m.initial_state([0, 1, 2], context=ctx0), 0.0)
        np.testing.assert_allclose(ys, out["y"], atol=TOL)


@pytest.mark.parametrize("kind", KINDS)
def test_copy_and_resume(kind):
    m = make(kind)
    X = inputs(kind)
    _, states = step_through(m, X[:, :5], m.initial_state([0, 1, 2]), 0.5)
    branch = states[-1].copy()
    ys_a, _ = step_through(m, X[:, 5:], states[-1], 0.5)
    ys_b, _ = step_through(m, X[:, 5:], branch, 0.5)
    np.testing.assert_array_equal(ys_a, ys_b)
    # the full run equals the resumed one, and stepping never changes the given state
    before = branch.as_dict()
    m.step(X[:, 5] * 0.5, branch, mix=0.5)
    for k, v in before.items():
        if v is not None:
            np.testing.assert_array_equal(v, getattr(branch, k))
    ref = m.forward(X, index=[0, 1, 2], mix=0.5)["y"][:, 5:]
    np.testing.assert_allclose(ys_a, ref, atol=TOL)


@pytest.mark.parametrize("kind", ["ctrnn", "jordan"])
def test_float32_steps_match_forward(kind):
    m = make(kind, dtype=np.float32)
    X = inputs(kind)
    ys, states = step_through(m, X, m.initial_state([0, 1, 2]), 0.5)
    assert ys.dtype == np.float32
    np.testing.assert_allclose(ys, m.forward(X, mix=0.5)["y"], atol=1e-5)


def test_state_refuses_foreign_models_and_batches():
    m, other = make("ctrnn"), make("ctrnn")
    state = m.initial_state([0, 1])
    with pytest.raises(ValueError, match=r"state belongs to another model \(CTRNN\)"):
        other.step(np.zeros((2, 3)), state)
    with pytest.raises(ValueError, match=r"x must have shape \(2, 3\) \(the state's batch\)"):
        m.step(np.zeros((3, 3)), state)
    with pytest.raises(TypeError, match=r"state must be a seqbook.nn.State"):
        m.step(np.zeros((2, 3)), np.zeros((2, 7)))
    with pytest.raises(ValueError, match=r"x is needed"):
        m.step(None, state, mix=1.0)  # no previous prediction yet
    with pytest.raises(ValueError, match=r"mix must lie in \[0, 1\]"):
        m.step(np.zeros((2, 3)), state, mix=2.0)
    j = make("jordan")
    with pytest.raises(ValueError, match=r"state belongs to another model \(CTRNN\)"):
        j.step(np.full((2, 3), 0.5), state)
    with pytest.raises(ValueError, match=r"CTRNN has no parametric bias"):
        m.initial_state([0], pb=[0.5])
    with pytest.raises(ValueError, match=r"context must have shape \(2, 4\)"):
        j.initial_state([0, 1], context=np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"u_init must have shape \(2, 7\)"):
        m.initial_state([0, 1], context=np.zeros((2, 6)))
    # moving a state to a model of the same layout is explicit
    moved = state.for_model(other)
    y1, _ = other.step(np.ones((2, 3)), moved)
    assert y1.shape == (2, 3)
    with pytest.raises(ValueError, match=r"same class and size"):
        state.for_model(j)


def test_state_is_documented_and_copyable():
    m = make("rnnpb")
    state = m.initial_state(B=3)
    assert state.B == 3 and state.t == 0 and state.x_state is None
    assert "pb" in state.names and state.pb.shape == (3, 2)
    assert "State(RNNPB, B=3" in repr(state)
    with pytest.raises(AttributeError, match=r"has no 'u'; it holds"):
        _ = state.u
    with pytest.raises(TypeError, match=r"no single state vector"):
        np.asarray(state)


def test_leaky_state_indexes_like_the_old_array():
    """``initial_state`` used to return u_{-1} (B, N); indexing and np.asarray still work."""
    m = make("ctrnn")
    state = m.initial_state(np.array([0]))
    assert state.shape == (1, 7)
    state[:, m.c0_units] = np.array([[0.5, -1.0]])
    np.testing.assert_array_equal(state.a, np.tanh(state.u))  # a follows u
    X = inputs("ctrnn", B=1)
    np.testing.assert_allclose(
        m.forward(X, u_init=state)["y"], step_through(m, X, state, 0.0)[0], atol=TOL
    )


@pytest.mark.parametrize("kind", KINDS)
def test_unit_groups_and_unknown_groups(kind):
    m = make(kind)
    groups = m.unit_groups()
    assert "all" in groups
    state = m.initial_state([0, 1, 2])
    _, state = m.step(inputs(kind)[:, 0], state)
    for name, idx in groups.items():
        v = m.get_units(state, name)
        assert v.shape == (3, idx.size)
    with pytest.raises(ValueError, match=r"unknown unit group 'nope' of \w+: expected one of \["):
        m.get_units(state, "nope")
    with pytest.raises(ValueError, match=r"unknown unit group 'nope'"):
        m.lesioned(cut=[("nope", "all")])


@pytest.mark.parametrize("kind", ["ctrnn", "mtrnn"])
def test_set_units_clamps_what_the_next_step_reads(kind):
    m = make(kind)
    X = inputs(kind)
    state = m.initial_state([0, 1, 2])
    _, state = m.step(X[:, 0], state)
    name = "c0"
    clamped = m.set_units(state.copy(), name, 0.25, what="a")
    np.testing.assert_array_equal(m.get_units(clamped, name), 0.25)
    # by hand: the next potentials read the clamped activations
    W_over_tau, W_in_over_tau, b_over_tau = m._weights()
    u_next = m.decay * clamped.u + clamped.a @ W_over_tau.T + X[:, 1] @ W_in_over_tau.T + b_over_tau
    _, nxt = m.step(X[:, 1], clamped)
    np.testing.assert_allclose(nxt.u, u_next, atol=TOL)
    # potentials: a follows
    m.set_units(clamped, name, [1.0, -2.0, 0.5][: m.c0_units.size], what="u")
    np.testing.assert_allclose(clamped.a, m._act(clamped.u), atol=0)


def test_set_units_on_jordan_models():
    m = make("rnnpb_int")
    X = inputs("rnnpb_int")
    state = m.initial_state([0, 1, 2])
    with pytest.raises(ValueError, match=r"step once before setting 'io'"):
        m.set_units(state, "io", 0.5)
    m.set_units(state, "pb", [0.1, 0.9])
    np.testing.assert_array_equal(state.pb, [[0.1, 0.9]] * 3)
    ref = m.forward(X, index=[0, 1, 2], pb=np.array([0.1, 0.9]))["y"]
    np.testing.assert_allclose(step_through(m, X, state, 0.0)[0], ref, atol=TOL)
    _, s1 = m.step(X[:, 0], m.initial_state([0, 1, 2]))
    m.set_units(s1, "context", 0.0, what="u")
    np.testing.assert_array_equal(m.get_units(s1, "context", what="a"), 0.5)
    # hidden units are held during the next step: the upper layer reads the set values
    held = s1.copy()
    m.set_units(held, [m.n_b, m.n_b + 2], [0.9, 0.1])
    _, s2 = m.step(X[:, 1], held)
    np.testing.assert_array_equal(s2.h[:, [0, 2]], [[0.9, 0.1]] * 3)
    from scipy.special import expit

    a_U = expit(s2.h @ m.params["W_U"].T + m.params["b_U"])
    u_B = m.decay * np.concatenate([s1.x_state, s1.context], 1) + m.k * (a_U - 0.5)
    np.testing.assert_allclose(np.concatenate([s2.x_state, s2.context], 1), u_B, atol=TOL)
    assert s2.h_clamp is None  # for one step only
    _, free = m.step(X[:, 1], s1)
    assert not np.allclose(free.h[:, [0, 2]], [[0.9, 0.1]])
    with pytest.raises(ValueError, match=r"hidden units have no potentials"):
        m.set_units(s1, "hidden", 0.5, what="u")
    d = make("rnnpb")
    with pytest.raises(ValueError, match=r"no potentials"):
        d.get_units(d.initial_state(B=3), "context", what="u")


def test_lesioned_leaky_model_cuts_and_keeps_cut_in_training():
    m = make("mtrnn")
    g = m.unit_groups()
    les = m.lesioned(cut=[("slow", "fast")])
    assert np.all(les.params["W"][np.ix_(g["fast"], g["slow"])] == 0)
    assert np.any(m.params["W"][np.ix_(g["fast"], g["slow"])] != 0)
    assert np.array_equal(
        les.params["W"][np.ix_(g["slow"], g["fast"])], m.params["W"][np.ix_(g["slow"], g["fast"])]
    )
    X = inputs("mtrnn")
    assert not np.allclose(les.forward(X)["y"], m.forward(X)["y"])
    b = nn.next_step_batch(
        np.concatenate([X[..., :2] / X[..., :2].sum(-1, keepdims=True), X[..., 2:]], -1)
    )
    nn.fit(les, b, nn.Adam(0.05), epochs=3)
    assert np.all(les.params["W"][np.ix_(g["fast"], g["slow"])] == 0)
    with pytest.raises(ValueError, match=r"no connections from 'slow' to 'io'"):
        m.lesioned(cut=[("slow", "io")])


def test_lesioned_jordan_model():
    m = make("rnnpb")
    g = m.unit_groups()
    les = m.lesioned(cut=[("pb", "hidden"), ("hidden", "context")])
    nb = m.n_b
    assert np.all(les.params["W_H"][:, nb:] == 0)
    assert np.all(les.params["W_U"][m.n_x :] == 0)
    assert np.array_equal(les.params["W_U"][: m.n_x], m.params["W_U"][: m.n_x])
    X = inputs("rnnpb")
    # without PB input the sequences cannot differ by their PB
    y = les.forward(X[:1].repeat(2, 0), index=[0, 1])["y"]
    np.testing.assert_allclose(y[0], y[1], atol=1e-15)
    _, grads = les.loss_and_grad(nn.next_step_batch(X))
    assert np.all(grads["W_H"][:, nb:] == 0) and np.all(grads["W_U"][m.n_x :] == 0)
    # a checkpoint keeps the lesion
    arrays, meta = les.to_checkpoint()
    again = nn.RNNPB.from_checkpoint(arrays, meta)
    np.testing.assert_array_equal(again.W_H_mask, les.W_H_mask)
    assert g["pb"].size == 2


def test_online_pb_regressor_step_returns_pb_and_prediction():
    m = make("rnnpb")
    obs = inputs("rnnpb", B=2, T=8, seed=3)
    reg = nn.OnlinePBRegressor(m, window=4, passes=3, lr=0.2)
    for t in range(obs.shape[1]):
        pb, y_next = reg.step(obs[:, t])
        assert pb.shape == (2, 2) and y_next.shape == (2, 3)
        np.testing.assert_array_equal(reg.state.y, y_next)
        np.testing.assert_array_equal(reg.pb, pb)
        # the prediction is the model's run over the window with the new PB
        window = np.stack(list(reg.obs), axis=1)
        state = m.initial_state(0, 2, pb=pb, context=reg.ctx[0])
        ys, _ = step_through(m, window, state, 0.0)
        np.testing.assert_allclose(ys[:, -1], y_next, atol=TOL)
    # PB history from run() is the first element of step()
    reg2 = nn.OnlinePBRegressor(m, window=4, passes=3, lr=0.2)
    np.testing.assert_array_equal(reg2.run(obs)[:, -1], pb)
