"""seqbook.nn.gated: the gated network of Droniou, Ivaldi & Sigaud (2014).

Hand-written gradients of every training stage against finite differences, the fast
teacher-forced path against the step-by-step loop, the closed-loop Jacobian, recognition of the
action code, the memory lesion, and that the paper's training order lowers each stage's loss.
"""

from __future__ import annotations

import numpy as np
import pytest

import seqbook.nn as nn
from seqbook.nn import gated as gt


def small(seed=0, **kw):
    rng = np.random.default_rng(seed)
    args = dict(n_xi=6, n_fma=9, n_g=5, n_fg=7, n_xt=6, alpha=0.3, dt=0.1, x_scale=1.0,
                v_scale=1.0, codes=np.eye(3), rng=rng)  # fmt: skip
    args.update(kw)
    return gt.GatedNet(2, 3, **args)


def paths(B=3, T=9, seed=1):
    rng = np.random.default_rng(seed)
    steps = 0.05 * rng.standard_normal((B, T, 2))
    steps[:, 0] = 0.0
    return np.cumsum(steps, axis=1)  # random walks from the origin


@pytest.mark.parametrize("mix", [0.0, 0.4, 1.0])
def test_fine_tuning_gradient_equals_finite_differences(mix):
    net = small()
    b = nn.next_step_batch(paths())
    b.mask[1, 5:] = 0.0  # a shorter row
    rep = nn.gradcheck(lambda p: net.loss_and_grad(b, mix=mix), net.params,
                       np.random.default_rng(0), n_entries=8)  # fmt: skip
    assert nn.worst(rep) < 1e-6, nn.format_report(rep)


def test_pretraining_gradients_equal_finite_differences():
    rng = np.random.default_rng(2)
    X = rng.normal(size=(40, 3))
    p = {"W_in": rng.normal(size=(6, 3)), "b_in": rng.normal(size=6),
         "W_dec": rng.normal(size=(3, 6)), "b_dec": rng.normal(size=3)}  # fmt: skip
    rep = nn.gradcheck(lambda q: gt.ae_loss_and_grad(q, X, enc="in", dec="dec", scale=0.5), p,
                       rng, n_entries=8)  # fmt: skip
    assert nn.worst(rep) < 1e-6, nn.format_report(rep)
    XI, XT = rng.uniform(0.05, 0.95, (30, 6)), rng.uniform(0.05, 0.95, (30, 5))
    q = {"W_xi": rng.normal(size=(7, 6)), "W_g2": rng.normal(size=(7, 4)),
         "W_xt": rng.normal(size=(5, 7)), "b_xt": rng.normal(size=5),
         "c_g": rng.normal(size=4), "c_xi": rng.normal(size=6)}  # fmt: skip
    rep = nn.gradcheck(lambda v: gt.gated_ae_loss_and_grad(v, XI, XT), q, rng, n_entries=8)
    assert nn.worst(rep) < 1e-6, nn.format_report(rep)
    M, A, G = rng.uniform(size=(30, 6)), rng.uniform(size=(30, 3)), rng.uniform(size=(30, 4))
    u = {"W_m": rng.normal(size=(9, 6)), "b_m": rng.normal(size=9),
         "W_a": rng.normal(size=(9, 3)), "W_g1": rng.normal(size=(4, 9)),
         "b_g": rng.normal(size=4)}  # fmt: skip
    rep = nn.gradcheck(lambda v: gt.upper_loss_and_grad(v, M, A, G), u, rng, n_entries=8)
    assert nn.worst(rep) < 1e-6, nn.format_report(rep)


def test_recognition_gradient_and_fast_path_equal_the_loop():
    net = small()
    b = nn.next_step_batch(paths())
    X, Tg, sw, dw, code, _ = net._batch_arrays(b, 0.0)
    fast = net._loss_core(X, Tg, step_w=sw, dim_w=dw, code=code, beta=None)
    loop = net._loss_core(X, Tg, step_w=sw, dim_w=dw, code=code, beta=np.zeros(2))
    assert fast[0] == pytest.approx(loop[0], rel=1e-12)
    for k in net.params:
        np.testing.assert_allclose(fast[1][k], loop[1][k], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(fast[2], loop[2], rtol=1e-9, atol=1e-12)
    # d loss / d code against central differences
    eps, i = 1e-6, (1, 2)
    up, dn = code.copy(), code.copy()
    up[i] += eps
    dn[i] -= eps
    f = lambda c: net._loss_core(X, Tg, step_w=sw, dim_w=dw, code=c, beta=None)[0]  # noqa: E731
    assert fast[2][i] == pytest.approx((f(up) - f(dn)) / (2 * eps), rel=1e-6)


def test_closed_loop_jacobian_equals_finite_differences():
    net = small(alpha=0.2)
    cl = net.closed_loop_map(index=1)
    s = cl.sample_state(3, np.random.default_rng(4))
    J = cl.jacobian(s)
    eps = 1e-6
    num = np.stack(
        [(cl.step(s + eps * e) - cl.step(s - eps * e)) / (2 * eps) for e in np.eye(cl.n)], -1
    )
    np.testing.assert_allclose(J, num, atol=1e-8)


def test_step_api_drives_the_network_like_forward():
    net = small()
    X = paths(B=2)
    out = net.forward(X, index=[0, 2], mix=0.5)
    state = net.initial_state(index=[0, 2])
    ys = []
    for t in range(X.shape[1]):
        y, state = net.step(X[:, t], state, mix=0.5)
        ys.append(y)
    np.testing.assert_allclose(np.stack(ys, 1), out["y"], atol=1e-12)
    np.testing.assert_allclose(state.m, out["m"][:, -1], atol=1e-12)
    np.testing.assert_allclose(net.get_units(state, "code"), np.eye(3)[[0, 2]])
    np.testing.assert_allclose((state.y - state.x) / net.dt, state.v, atol=1e-12)
    with pytest.raises(ValueError, match="recomputed at every step"):
        net.set_units(state, "g", 0.5)


def test_memory_trace_and_its_lesion():
    net = small(alpha=0.25)
    X = paths(B=1, T=6)
    out = net.forward(X)
    m = np.zeros(net.n_m)
    for t in range(6):  # Eq. 11
        m = 0.75 * m + 0.25 * out["xi"][0, t]
        np.testing.assert_allclose(out["m"][0, t], m, atol=1e-14)
    cut = net.lesioned([("xi", "memory")])
    assert np.all(cut.forward(X)["m"] == 0.0) and np.all(np.isinf(cut.tau))
    b = nn.next_step_batch(X)
    _, grads = cut.loss_and_grad(b)
    assert np.all(grads["W_m"] == 0.0)  # the trace never moves: nothing to learn from it
    upper = net.lesioned([("memory", "g")])
    assert np.all(upper.params["W_m"] == 0.0)
    assert np.all(upper.loss_and_grad(b)[1]["W_m"] == 0.0)
    again = gt.GatedNet.from_checkpoint(*upper.to_checkpoint())
    assert again.cut == (("memory", "g"),) and np.all(again.params["W_m"] == 0.0)
    with pytest.raises(ValueError, match="whole connections"):
        net.lesioned([(np.array([0]), "xi")])


def test_recognition_finds_the_action_code():
    """A movement generated with code 2 is recognised as code 2 (search with weights frozen)."""
    net = small(seed=5, init_scale=2.0)
    gen = net.generate(np.zeros((3, 2)), 15, index=[0, 1, 2])["y"]
    observed = np.concatenate([np.zeros((3, 1, 2)), gen], axis=1)
    code, hist = net.infer_initial_state(observed, iterations=300, lr=0.05, closed_loop=True)
    assert hist[-1] < 0.05 * hist[0]
    assert np.argmax(code, axis=1).tolist() == [0, 1, 2]


def test_stages_in_the_papers_order_lower_their_losses():
    rng = np.random.default_rng(0)
    t = np.linspace(0, 1, 40)
    base = np.stack([0.05 * np.sin(2 * np.pi * t), 0.03 * (1 - np.cos(2 * np.pi * t))], -1)
    x = np.stack([base, base[:, ::-1] * [1, -1], 0.5 * base])
    codes = np.eye(3)
    net = gt.GatedNet(2, 3, n_xi=12, n_fma=20, n_g=8, n_fg=12, n_xt=12, dt=0.025,
                      x_scale=0.05, v_scale=0.3, codes=codes, rng=rng)  # fmt: skip
    before = net.loss(nn.next_step_batch(x))
    h = gt.train(net, x, np.full(3, 40), np.arange(3), epochs=(30, 30, 30, 60), lr=3e-3,
                 rng=rng, points=40)  # fmt: skip
    for k in ("position", "velocity", "gated", "upper", "fine"):
        assert h[k][-1] < 0.7 * h[k][0], (k, h[k][[0, -1]])
    assert net.loss(nn.next_step_batch(x)) < 0.3 * before


def test_batches_of_about_1000_points():
    lengths = np.random.default_rng(0).integers(100, 400, size=50)
    bs = gt.trajectory_batches(lengths, np.random.default_rng(1), 1000)
    assert sorted(np.concatenate(bs).tolist()) == list(range(50))
    sizes = np.array([(lengths[r] - 1).sum() for r in bs])
    assert np.all(sizes[:-1] >= 1000) and np.all(sizes[:-1] < 1400)
    pb = gt.point_batches(2500, np.random.default_rng(1), 1000)
    assert [p.size for p in pb] == [1000, 1000, 500]


def test_bad_input_is_named():
    net = small()
    with pytest.raises(ValueError, match="index must lie in"):
        net.forward(paths(B=2), index=[0, 3])
    with pytest.raises(ValueError, match="code must have shape"):
        net.forward(paths(B=2), code=np.ones(4))
    with pytest.raises(ValueError, match="cut must list"):
        small(cut=[("g", "memory")])
    with pytest.raises(ValueError, match="no parametric bias"):
        net.initial_state(pb=np.zeros(2))
    with pytest.raises(ValueError, match="alpha"):
        small(alpha=1.5)
    with pytest.raises(ValueError, match="lengths must lie"):
        gt.fine_tune(net, paths(), np.array([9, 1, 9]), np.arange(3), epochs=1)
