"""Refactors of ``seqbook.nn`` keep results bit-identical.

``tests/data/nn_reference.npz`` holds the outputs of a few models (forward, loss_and_grad,
generate, recognition, closed-loop map, a short ``fit``) at fixed seeds, computed with the code as
it was *before* the model base was merged (#24). This test recomputes them and compares with
``np.array_equal`` (every bit). Regenerate only on a deliberate change of behaviour:

    python tests/test_bit_identical.py --write
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import seqbook.io as sio
from seqbook import nn

DATA = Path(__file__).with_name("data") / "nn_reference.npz"


def _batch(rng, B, T, n_in, n_out, kind="linear", n_seq=None):
    X = rng.normal(size=(B, T, n_in)) * 0.8
    if kind == "softmax":
        z = rng.normal(size=(B, T, n_out))
        Tg = np.exp(z) / np.exp(z).sum(-1, keepdims=True)
    elif kind == "unit":
        X = rng.uniform(0.1, 0.9, size=(B, T, n_in))
        Tg = rng.uniform(0.1, 0.9, size=(B, T, n_out))
    else:
        Tg = rng.normal(size=(B, T, n_out)) * 0.5
    mask = np.ones((B, T))
    mask[1, T // 2 :] = 0
    index = np.arange(B) % (n_seq or B)
    return nn.Batch(X, Tg, mask, index)


def _mtrnn_batch(rng, B, T, sizes, n_seq):
    cols = []
    for s in sizes:
        z = rng.normal(size=(B, T + 1, s)) * 2
        cols.append(np.exp(z) / np.exp(z).sum(-1, keepdims=True))
    seqs = np.concatenate(cols, axis=-1)
    b = nn.next_step_batch(seqs, index=np.arange(B) % n_seq)
    b.mask[0, -3:] = 0
    return b, seqs


def _record(out: dict, prefix: str, d: dict) -> None:
    for k, v in d.items():
        out[f"{prefix}.{k}"] = np.asarray(v)


def compute() -> dict[str, np.ndarray]:
    """Every stored result, recomputed with the current code."""
    out: dict[str, np.ndarray] = {}
    # --- CTRNN: tanh, linear readout, c0 units, per-dim mix
    rng = np.random.default_rng(11)
    m = nn.CTRNN(2, 7, 2, tau=np.linspace(1, 4, 7), n_seq=3, c0_units=[0, 2, 5], rng=rng)
    b = _batch(rng, 3, 9, 2, 2)
    _record(out, "ctrnn.forward", m.forward(b.inputs, index=[2, 0, 1], mix=np.array([0.0, 0.6])))
    loss, g = m.loss_and_grad(b, mix=0.4)
    _record(out, "ctrnn.grad", dict(g, loss=loss))
    loss, g = m.loss_and_grad(b, mix=np.array([1.0, 0.3]), feedback_grad="paper")
    _record(out, "ctrnn.grad_paper", dict(g, loss=loss))
    out["ctrnn.loss"] = np.asarray(m.loss(b, mix=0.2))
    _record(out, "ctrnn.generate", m.generate(b.inputs[:, 0], 12, index=[1, 1, 2]))
    u_init = rng.normal(size=(2, 7))
    _record(out, "ctrnn.generate_u", m.generate(b.inputs[:2, 0], 5, u_init=u_init))
    c0, hist = m.infer_initial_state(b, iterations=15, lr=0.05)
    out["ctrnn.infer.c0"], out["ctrnn.infer.hist"] = c0, hist
    c0, hist = m.infer_initial_state(
        b.inputs, mask=np.array([1.0, 0.0]), iterations=10, optimizer="sgd", lr=0.02
    )
    out["ctrnn.infer_dims.c0"], out["ctrnn.infer_dims.hist"] = c0, hist
    cl = m.closed_loop_map()
    x = rng.normal(size=(4, 7))
    out["ctrnn.cl.step"], out["ctrnn.cl.jac"] = cl.step(x), cl.jacobian(x)
    cl = m.closed_loop_map(x=np.array([0.3, -0.2]))
    out["ctrnn.clx.step"], out["ctrnn.clx.jac"] = cl.step(x), cl.jacobian(x)
    hist = nn.fit(m, b, nn.Adam(0.01), epochs=8, loss_kwargs={"mix": 0.3})
    out["ctrnn.fit.hist"] = hist
    _record(out, "ctrnn.fit.params", m.params)

    # --- CTRNN: sigmoid units, softmax readout, masks, float32
    rng = np.random.default_rng(12)
    Wm = (rng.uniform(size=(6, 6)) < 0.6).astype(float)
    m = nn.CTRNN(
        3,
        6,
        3,
        tau=2.0,
        activation="sigmoid",
        readout="softmax",
        n_seq=2,
        c0_units=[1, 4],
        W_mask=Wm,
        dtype=np.float32,
        rng=rng,
    )
    b = _batch(rng, 2, 7, 3, 3, kind="softmax")
    loss, g = m.loss_and_grad(b, mix=0.5)
    _record(out, "ctrnn32.grad", dict(g, loss=loss))
    _record(out, "ctrnn32.forward", m.forward(b.inputs, mix=1.0))
    hist = nn.fit(m, b, nn.SGD(0.05, momentum=0.9), epochs=5, keys=["W", "c0"])
    out["ctrnn32.fit.hist"] = hist
    _record(out, "ctrnn32.fit.params", m.params)

    # --- MTRNN: two softmax groups and a sigmoid group
    rng = np.random.default_rng(13)
    sizes = [4, 3]
    m = nn.MTRNN(
        [("v", 4, "softmax"), ("p", 3, "softmax")],
        n_fast=5,
        n_slow=3,
        tau_slow=10.0,
        n_seq=2,
        c0_units="slow",
        rng=rng,
    )
    b, seqs = _mtrnn_batch(rng, 2, 8, sizes, 2)
    for fg in ("exact", "paper"):
        loss, g = m.loss_and_grad(b, mix=0.9, feedback_grad=fg)
        _record(out, f"mtrnn.grad_{fg}", dict(g, loss=loss))
    _record(out, "mtrnn.forward", m.forward(b.inputs, mix=np.array([0.9] * 4 + [0.1] * 3)))
    _record(out, "mtrnn.generate", m.generate(seqs[:, 0], 10))
    c0, hist = m.infer_initial_state(seqs, mask=np.array([1.0] * 4 + [0.0] * 3), iterations=8)
    out["mtrnn.infer.c0"], out["mtrnn.infer.hist"] = c0, hist
    c0, hist = m.infer_initial_state(b, closed_loop=True, iterations=6, c0_init=np.ones((2, 3)))
    out["mtrnn.infer_cl.c0"], out["mtrnn.infer_cl.hist"] = c0, hist
    cl = m.closed_loop_map()
    x = rng.normal(size=(3, m.N))
    out["mtrnn.cl.step"], out["mtrnn.cl.jac"] = cl.step(x), cl.jacobian(x)
    hist = nn.fit(m, b, nn.Adam(0.02), epochs=6, loss_kwargs={"mix": 0.5})
    out["mtrnn.fit.hist"] = hist
    _record(out, "mtrnn.fit.params", m.params)

    # --- MTRNN with a sigmoid output group
    rng = np.random.default_rng(14)
    m = nn.MTRNN([("a", 3, "sigmoid"), ("b", 2, "linear")], n_fast=4, n_slow=2, n_seq=2, rng=rng)
    b = _batch(rng, 2, 6, 5, 5, kind="unit")
    loss, g = m.loss_and_grad(b, mix=0.3)
    _record(out, "mtrnn_sig.grad", dict(g, loss=loss))

    # --- JordanCTRNN
    rng = np.random.default_rng(15)
    m = nn.JordanCTRNN(3, 6, 5, tau=np.linspace(1.5, 4, 8), alpha=0.2, n_seq=3, rng=rng)
    m.params["c0"][:] = rng.normal(size=m.params["c0"].shape)
    b = _batch(rng, 3, 9, 3, 3, kind="unit")
    loss, g = m.loss_and_grad(b, mix=0.5)
    _record(out, "jordan.grad", dict(g, loss=loss))
    loss, g = m.loss_and_grad(b, mix=np.array([1.0, 0.0, 0.5]), feedback_grad="paper")
    _record(out, "jordan.grad_paper", dict(g, loss=loss))
    out["jordan.loss"] = np.asarray(m.loss(b, mix=0.1))
    _record(out, "jordan.forward", m.forward(b.inputs, index=[2, 1, 0]))
    _record(out, "jordan.forward_c0", m.forward(b.inputs, c0=rng.normal(size=(3, 2)), mix=0.7))
    _record(out, "jordan.generate", m.generate(b.inputs[:, 0], 11, index=[0, 2, 1]))
    c0, hist = m.infer_initial_state(b, iterations=12, lr=0.1)
    out["jordan.infer.c0"], out["jordan.infer.hist"] = c0, hist
    c0, hist = m.infer_initial_state(
        b.inputs, mask=np.array([1.0, 1.0, 0.0]), iterations=7, optimizer="sgd", lr=0.5
    )
    out["jordan.infer_sgd.c0"], out["jordan.infer_sgd.hist"] = c0, hist
    cl = m.closed_loop_map()
    x = rng.normal(size=(4, 8))
    out["jordan.cl.step"], out["jordan.cl.jac"] = cl.step(x), cl.jacobian(x)
    hist = nn.fit(m, b, nn.SGD(0.1, momentum=0.9), epochs=6)
    out["jordan.fit.hist"] = hist
    _record(out, "jordan.fit.params", m.params)

    # --- RNNPB (discrete) and RNNPB (integrating, learned c0)
    rng = np.random.default_rng(16)
    m = nn.RNNPB(3, 7, 4, 2, n_seq=3, rng=rng)
    m.params["rho"][:] = rng.normal(size=(3, 2))
    b = _batch(rng, 3, 8, 3, 3, kind="unit")
    loss, g = m.loss_and_grad(b, mix=0.25)
    _record(out, "rnnpb.grad", dict(g, loss=loss))
    _record(out, "rnnpb.forward", m.forward(b.inputs, pb=np.array([0.2, 0.7])))
    _record(out, "rnnpb.generate", m.generate(b.inputs[:, 0], 9))
    pb, hist = m.regress_pb(b, iterations=10, lr=0.3, momentum=0.5)
    out["rnnpb.regress.pb"], out["rnnpb.regress.hist"] = pb, hist
    pb, hist = m.regress_pb(
        b.inputs,
        mask=np.array([1.0, 0.0, 1.0]),
        iterations=6,
        optimizer="adam",
        lr=0.05,
        pb_target=np.array([0.3, 0.6]),
        k_b=0.1,
    )
    out["rnnpb.regress_bind.pb"], out["rnnpb.regress_bind.hist"] = pb, hist
    m.bind_pb(np.full((3, 2), 0.4), 0.2)
    out["rnnpb.bound.rho"] = m.params["rho"].copy()
    reg = nn.OnlinePBRegressor(m, window=4, passes=3, lr=0.2)
    out["rnnpb.online.pb"] = reg.run(b.inputs[:2])
    reg = nn.OnlinePBRegressor(m, window=3, passes=2, lr=0.2, mask=np.array([1.0, 1.0, 0.0]))
    out["rnnpb.online_mask.pb"] = reg.run(b.inputs[:2, :6])
    cl = m.closed_loop_map(index=1)
    x = rng.uniform(0.1, 0.9, size=(3, 7))
    out["rnnpb.cl.step"], out["rnnpb.cl.jac"] = cl.step(x), cl.jacobian(x)
    hist = nn.fit(m, b, nn.Adam(0.05), epochs=5)
    out["rnnpb.fit.hist"] = hist
    _record(out, "rnnpb.fit.params", m.params)

    rng = np.random.default_rng(17)
    m = nn.RNNPB(3, 6, 4, 2, n_seq=2, integrate=True, tau=3.0, alpha=0.5, c0_units=[0, 3], rng=rng)
    m.params["c0"][:] = rng.normal(size=(2, 2))
    b = _batch(rng, 2, 7, 3, 3, kind="unit")
    loss, g = m.loss_and_grad(b, mix=0.6)
    _record(out, "rnnpb_int.grad", dict(g, loss=loss))
    _record(out, "rnnpb_int.forward", m.forward(b.inputs, index=[1, 0], mix=0.3))
    pb, hist = m.regress_pb(b, iterations=5, lr=0.2, index=[1, 0], closed_loop=True)
    out["rnnpb_int.regress.pb"], out["rnnpb_int.regress.hist"] = pb, hist
    cl = m.closed_loop_map(pb=np.array([0.3, 0.8]))
    x = rng.normal(size=(3, 7))
    out["rnnpb_int.cl.step"], out["rnnpb_int.cl.jac"] = cl.step(x), cl.jacobian(x)
    reg = nn.OnlinePBRegressor(m, window=3, passes=2, lr=0.2)
    out["rnnpb_int.online.pb"] = reg.run(b.inputs)
    return out


@pytest.fixture(scope="module")
def stored():
    arrays, meta = sio.load(DATA)
    return arrays


@pytest.fixture(scope="module")
def now():
    return compute()


def test_reference_has_every_result(stored, now):
    assert sorted(stored) == sorted(now)


@pytest.mark.parametrize(
    "prefix", ["ctrnn.", "ctrnn32.", "mtrnn.", "mtrnn_sig.", "jordan.", "rnnpb.", "rnnpb_int."]
)
def test_results_bit_identical(stored, now, prefix):
    keys = sorted(k for k in stored if k.startswith(prefix))
    assert keys
    differ = []
    for k in keys:
        a, b = stored[k], now[k]
        if a.shape != b.shape or a.dtype != b.dtype or not np.array_equal(a, b):
            err = np.max(np.abs(a - b)) if a.shape == b.shape else "shape"
            differ.append(f"{k}: {err}")
    assert not differ, "results changed:\n" + "\n".join(differ)


if __name__ == "__main__":
    if "--write" in sys.argv:
        DATA.parent.mkdir(exist_ok=True)
        res = compute()
        sio.save(DATA, res, {"what": "seqbook.nn reference results (tests/test_bit_identical.py)"})
        print(f"wrote {len(res)} arrays to {DATA}")
