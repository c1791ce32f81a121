"""BPTT speed: seconds per epoch (forward + backward, ``loss_and_grad``) of the seqbook.nn models.

Three sizes from the papers:

(a) ``CTRNN``: 100 units, 24 sequences x 2500 steps;
(b) ``MTRNN`` (Tani 2014, §III-C): 36 + 64 softmax I/O units, 60 fast, 20 slow, 24 x 300 steps;
(c) ``RNNPB`` (Tani 2014, §III-A): 11 I/O, 50 hidden, 70 context, 2 PB, 12 x 300 steps;

each in float64 and float32. The peer, when ``torch`` is importable, is the same model written
in PyTorch (weights copied from ours, the same equations, one Python loop over time, eager
autograd), measured in the same process on the same number of threads as numpy's BLAS (the
timed calls of both alternate, so that a slow spell of a shared machine hits both alike), and
also on one thread (on a small, busy machine torch's per-op thread synchronisation can cost
more than it gains; the ratio uses torch's faster setting, so it never flatters us). Before timing, its
autograd gradients are compared with ours in float64 (relative error per parameter
``||g_ours - g_torch|| / ||g_torch||``; the check fails above 1e-9). Target: ours >= 3x faster.

The second peer, when ``jax`` is importable, is the same model in JAX: ``jax.jit`` of
``jax.value_and_grad`` of a loss whose time loop is ``jax.lax.scan`` (float64 through
``jax_enable_x64``), compiled once before timing (compile time is reported, not counted), its
gradients checked like torch's. Target: ours >= 1x JAX.

The physical limit is the **BLAS floor** of each case: the matrix products that BPTT of the model
needs, and nothing else, timed in the same run with numpy's ``matmul`` into preallocated arrays,
one Python loop over time as ours (per step: the recurrent product of the forward pass and the
one of the backward pass; once per epoch: the input drive, the readout and the weight gradients
as ``(T*B)``-long products). Target: ours reaches >= 60 % of it (floor time / our time).

The clock (``--clock``, default ``cpu``): CPU seconds of this process (``time.process_time``,
summed over all its threads), best of ``--repeats`` interleaved calls. Every contender runs on one
BLAS / intra-op thread, so on a quiet machine its CPU seconds are its wall seconds; on a shared
machine the wall clock also counts the time the process waits for a core (several times the
work at a load of 8 on 2 cores, and unevenly between contenders), the CPU clock does not. The
CPU clock also charges JAX for its runtime's worker threads: its compiled program runs on
threads of the XLA CPU client (measured: 3 threads took CPU time during the timed calls, the
calling thread almost none), which a wall clock on an idle multi-core machine would not count.
``--clock wall`` gives the wall-clock table.

Neither torch nor jax is ever a dependency of seqbook; this script skips a peer that is missing.

Run: ``python benchmarks/bptt_speed.py [--repeats 3] [--cases a,b,c] [--threads N] [--no-jax]
[--clock cpu|wall]``
"""

from __future__ import annotations

import argparse
import ctypes
import glob
import os
import time
from functools import partial

import numpy as np

import seqbook.nn as snn
from seqbook.nn.activations import softmax_groups

try:  # the peer; never a dependency of the package
    import torch
except ImportError:  # pragma: no cover - depends on the machine
    torch = None

try:  # the second peer; never a dependency of the package
    import jax

    jax.config.update("jax_enable_x64", True)
    import jax.numpy as jnp
    from jax.scipy.special import xlogy as jxlogy
except ImportError:  # pragma: no cover - depends on the machine
    jax = None

GRAD_RTOL = 1e-9
TARGET = 3.0  # ours / torch eager
TARGET_JAX = 1.0  # ours / JAX jit
TARGET_FLOOR = 0.6  # BLAS floor time / ours


# ----------------------------------------------------------------------------- threads
def numpy_blas_threads() -> tuple[int | None, str]:
    """Number of BLAS threads numpy uses, and how it was found."""
    try:
        from threadpoolctl import threadpool_info

        for info in threadpool_info():
            if info.get("user_api") == "blas":
                return int(info["num_threads"]), f"threadpoolctl ({info.get('internal_api')})"
    except ImportError:
        pass
    libdir = os.path.join(os.path.dirname(np.__file__), os.pardir, "numpy.libs")
    for path in glob.glob(os.path.join(libdir, "*openblas*")):
        lib = ctypes.CDLL(path)
        for sym in (
            "scipy_openblas_get_num_threads64_",
            "openblas_get_num_threads64_",
            "openblas_get_num_threads",
        ):
            fn = getattr(lib, sym, None)
            if fn is not None:
                return int(fn()), f"OpenBLAS {sym}()"
    return None, "unknown (no threadpoolctl, no OpenBLAS symbol found)"


#: The clock of the timed calls: "cpu" (``time.process_time``: CPU seconds of this process, all
#: its threads) or "wall" (``time.perf_counter``). Set by ``--clock``; see the module docstring.
CLOCKS = {"cpu": time.process_time, "wall": time.perf_counter}
clock = CLOCKS["cpu"]


def best_times(fns: dict, repeats: int) -> dict:
    """Seconds of the fastest of ``repeats`` calls of each function (after one warm-up call each).

    The calls are interleaved (ours, torch, ours, torch, ...): on a shared machine a slow spell
    then hits both contenders alike instead of whichever happened to be timed during it. The
    seconds are those of :data:`clock` (CPU seconds unless ``--clock wall``).
    """
    for fn in fns.values():
        fn()
    best = dict.fromkeys(fns, np.inf)
    for _ in range(repeats):
        for key, fn in fns.items():
            t0 = clock()
            fn()
            best[key] = min(best[key], clock() - t0)
    return best


# ----------------------------------------------------------------------------- our models
def make_case(name: str, dtype, rng: np.random.Generator):
    """Our model and a batch for case ``name`` in ``"abc"``."""
    if name == "a":
        model = snn.CTRNN(3, 100, 3, tau=5.0, n_seq=24, c0_units=range(10), dtype=dtype, rng=rng)
        batch = snn.Batch(rng.normal(size=(24, 2500, 3)), rng.normal(size=(24, 2500, 3)))
        label = "(a) CTRNN 100 units, 24 x 2500 steps"
    elif name == "b":
        groups = [("vision", 36, "softmax"), ("proprio", 64, "softmax")]
        model = snn.MTRNN(groups, n_fast=60, n_slow=20, n_seq=24, dtype=dtype, rng=rng)
        seqs = softmax_groups(rng.normal(size=(24, 301, 100)) * 3.0, [36, 64])
        batch = snn.next_step_batch(seqs)
        label = "(b) MTRNN 36+64 softmax I/O, 60 fast, 20 slow, 24 x 300"
    elif name == "c":
        model = snn.RNNPB(11, 50, 70, 2, n_seq=12, dtype=dtype, rng=rng)
        batch = snn.next_step_batch(rng.uniform(0.1, 0.9, size=(12, 301, 11)))
        label = "(c) RNNPB 11 I/O, 50 hidden, 70 context, 2 PB, 12 x 300"
    else:
        raise ValueError(f"case must be one of a, b, c; got {name!r}")
    # give every parameter non-trivial values so that every gradient path is exercised
    for k, v in model.params.items():
        if k in ("b", "b_H", "b_U", "b_out", "c0", "rho"):
            v[...] = 0.3 * rng.standard_normal(v.shape)
    if name == "b":
        model.params["W"] *= model.W_mask
    return model, batch, label


# ----------------------------------------------------------------------------- torch peers
def _t(x, dtype):
    return torch.as_tensor(np.ascontiguousarray(x), dtype=dtype)


def torch_leaky(model, batch, dtype):
    """PyTorch CTRNN / MTRNN (Tani 2014, Eq. 3-4) on ``batch``; returns ``(loss_fn, params)``."""
    P = {k: _t(v, dtype).requires_grad_(True) for k, v in model.params.items()}
    inv_tau = _t(1.0 / model.tau, dtype)
    decay = 1.0 - inv_tau
    X = _t(np.swapaxes(batch.inputs, 0, 1), dtype)  # (T, B, n_in)
    Tg = _t(np.swapaxes(batch.targets, 0, 1), dtype)
    M = _t(batch.mask.T, dtype)  # (T, B)
    idx = torch.as_tensor(batch.index)
    c0_units = torch.as_tensor(model.c0_units)
    u0 = _t(np.repeat(model.u0[None], batch.B, axis=0), dtype)
    W_mask = None if model.W_mask is None else _t(model.W_mask, dtype)
    W_in_mask = None if model.W_in_mask is None else _t(model.W_in_mask, dtype)
    dense = model.readout == "dense"
    segments = model.segments
    n_out = model.n_out

    def act(u):
        if len(segments) == 1 and segments[0][1] == "tanh":
            return torch.tanh(u)
        parts = []
        for sl, kind in segments:
            us = u[..., sl]
            if kind == "softmax":
                parts.append(torch.softmax(us, dim=-1))
            elif kind == "sigmoid":
                parts.append(torch.sigmoid(us))
            elif kind == "tanh":
                parts.append(torch.tanh(us))
            else:
                parts.append(us)
        return torch.cat(parts, dim=-1)

    def loss_fn():
        W = P["W"] if W_mask is None else P["W"] * W_mask
        W_in = P["W_in"] if W_in_mask is None else P["W_in"] * W_in_mask
        WsT = (W * inv_tau[:, None]).T
        # unbind (not drive[t]): indexing would make autograd build a full-size gradient per step
        drive = (X @ (W_in * inv_tau[:, None]).T + P["b"] * inv_tau).unbind(0)
        u = u0
        if len(c0_units):
            u = u0.clone()
            u[:, c0_units] = P["c0"][idx]
        a = act(u)
        us = []
        for t in range(X.shape[0]):
            # Tani 2014, Eq. 3 (Euler, Δt = 1)
            u = decay * u + a @ WsT + drive[t]
            a = act(u)
            us.append(u)
        U = torch.stack(us)
        if dense:
            Y = act(U) @ P["W_out"].T + P["b_out"]
            w = M[..., None].expand_as(Y)
            return (w * (Y - Tg) ** 2).sum() / w.sum()
        # softmax output groups: KL divergence (Tani 2014, Eq. 4), averaged over counted steps
        loss = 0.0
        for sl, _group in zip(model._out_sls, model.out_groups):
            logy = torch.log_softmax(U[..., sl], dim=-1)
            tg = Tg[..., sl]
            loss = loss + (M[..., None] * (torch.xlogy(tg, tg) - tg * logy)).sum()
        return loss / M.sum()

    assert n_out == Tg.shape[-1]
    return loss_fn, P


def torch_rnnpb(model, batch, dtype):
    """PyTorch RNNPB (discrete Jordan context, Tani & Ito 2003) on ``batch``."""
    P = {k: _t(v, dtype).requires_grad_(True) for k, v in model.params.items()}
    X = _t(np.swapaxes(batch.inputs, 0, 1), dtype)
    Tg = _t(np.swapaxes(batch.targets, 0, 1), dtype)
    M = _t(batch.mask.T, dtype)
    idx = torch.as_tensor(batch.index)
    nx, nb, nc = model.n_x, model.n_b, model.n_c
    B = batch.B

    def loss_fn():
        W_H = P["W_H"]
        pb = torch.sigmoid(P["rho"][idx])
        ctx = torch.full((B, nc), 0.5, dtype=dtype)
        if "c0" in P:
            ctx = ctx.clone()
            ctx[:, torch.as_tensor(model.c0_units)] = torch.sigmoid(P["c0"][idx])
        drive = (X @ W_H[:, :nx].T + (pb @ W_H[:, nb:].T + P["b_H"])).unbind(0)
        W_HcT, W_UT = W_H[:, nx:nb].T, P["W_U"].T
        ys = []
        for t in range(X.shape[0]):
            # Tani et al. 2008 §3.1: h = σ(W_H [s; a_Bc; pb] + b_H), a_U = σ(W_U h + b_U)
            h = torch.sigmoid(drive[t] + ctx @ W_HcT)
            a_U = torch.sigmoid(h @ W_UT + P["b_U"])
            ys.append(a_U[:, :nx])
            ctx = a_U[:, nx:]
        Y = torch.stack(ys)
        w = M[..., None].expand_as(Y)
        return (w * (Y - Tg) ** 2).sum() / w.sum()

    return loss_fn, P


def torch_peer(name, model, batch, dtype):
    return (torch_rnnpb if name == "c" else torch_leaky)(model, batch, dtype)


def torch_grads(loss_fn, P):
    keys = list(P)
    loss = loss_fn()
    g = torch.autograd.grad(loss, [P[k] for k in keys])
    return float(loss.detach()), {k: gi.detach().numpy() for k, gi in zip(keys, g)}


# ----------------------------------------------------------------------------- JAX peers
def _j(x, dtype):
    return jnp.asarray(np.ascontiguousarray(x), dtype=dtype)


def jax_leaky(model, batch, dtype):
    """JAX CTRNN / MTRNN (Tani 2014, Eq. 3-4): ``(loss(P), P)`` with the time loop in lax.scan."""
    P = {k: _j(v, dtype) for k, v in model.params.items()}
    inv_tau = _j(1.0 / model.tau, dtype)
    decay = 1.0 - inv_tau
    X = _j(np.swapaxes(batch.inputs, 0, 1), dtype)  # (T, B, n_in)
    Tg = _j(np.swapaxes(batch.targets, 0, 1), dtype)
    M = _j(batch.mask.T, dtype)  # (T, B)
    idx = jnp.asarray(batch.index)
    c0_units = jnp.asarray(model.c0_units, dtype=jnp.int32)
    u0 = _j(np.repeat(model.u0[None], batch.B, axis=0), dtype)
    W_mask = None if model.W_mask is None else _j(model.W_mask, dtype)
    W_in_mask = None if model.W_in_mask is None else _j(model.W_in_mask, dtype)
    dense = model.readout == "dense"
    segments = model.segments
    out_sls = list(model._out_sls)
    tg_log_tg = None if dense else jxlogy(Tg, Tg)

    def act(u):
        if len(segments) == 1 and segments[0][1] == "tanh":
            return jnp.tanh(u)
        parts = []
        for sl, kind in segments:
            us = u[..., sl]
            if kind == "softmax":
                parts.append(jax.nn.softmax(us, axis=-1))
            elif kind == "sigmoid":
                parts.append(jax.nn.sigmoid(us))
            elif kind == "tanh":
                parts.append(jnp.tanh(us))
            else:
                parts.append(us)
        return jnp.concatenate(parts, axis=-1)

    def loss_fn(P):
        W = P["W"] if W_mask is None else P["W"] * W_mask
        W_in = P["W_in"] if W_in_mask is None else P["W_in"] * W_in_mask
        WsT = (W * inv_tau[:, None]).T
        drive = X @ (W_in * inv_tau[:, None]).T + P["b"] * inv_tau
        u = u0
        if c0_units.size:
            u = u0.at[:, c0_units].set(P["c0"][idx])

        def step(carry, d):
            u, a = carry
            u = decay * u + a @ WsT + d  # Tani 2014, Eq. 3 (Euler, Δt = 1)
            a = act(u)
            return (u, a), u

        _, U = jax.lax.scan(step, (u, act(u)), drive)
        if dense:
            Y = act(U) @ P["W_out"].T + P["b_out"]
            w = jnp.broadcast_to(M[..., None], Y.shape)
            return (w * (Y - Tg) ** 2).sum() / w.sum()
        loss = 0.0
        for sl in out_sls:  # KL divergence per softmax group (Tani 2014, Eq. 4)
            logy = jax.nn.log_softmax(U[..., sl], axis=-1)
            loss = loss + (M[..., None] * (tg_log_tg[..., sl] - Tg[..., sl] * logy)).sum()
        return loss / M.sum()

    return loss_fn, P


def jax_rnnpb(model, batch, dtype):
    """JAX RNNPB (discrete Jordan context, Tani & Ito 2003), the time loop in lax.scan."""
    P = {k: _j(v, dtype) for k, v in model.params.items()}
    X = _j(np.swapaxes(batch.inputs, 0, 1), dtype)
    Tg = _j(np.swapaxes(batch.targets, 0, 1), dtype)
    M = _j(batch.mask.T, dtype)
    idx = jnp.asarray(batch.index)
    nx, nb, nc = model.n_x, model.n_b, model.n_c
    B = batch.B
    c0_units = None if "c0" not in P else jnp.asarray(model.c0_units, dtype=jnp.int32)

    def loss_fn(P):
        W_H = P["W_H"]
        pb = jax.nn.sigmoid(P["rho"][idx])
        ctx = jnp.full((B, nc), 0.5, dtype=dtype)
        if c0_units is not None:
            ctx = ctx.at[:, c0_units].set(jax.nn.sigmoid(P["c0"][idx]))
        drive = X @ W_H[:, :nx].T + (pb @ W_H[:, nb:].T + P["b_H"])
        W_HcT, W_UT, b_U = W_H[:, nx:nb].T, P["W_U"].T, P["b_U"]

        def step(ctx, d):
            # Tani et al. 2008 §3.1: h = σ(W_H [s; a_Bc; pb] + b_H), a_U = σ(W_U h + b_U)
            h = jax.nn.sigmoid(d + ctx @ W_HcT)
            a_U = jax.nn.sigmoid(h @ W_UT + b_U)
            return a_U[:, nx:], a_U[:, :nx]

        _, Y = jax.lax.scan(step, ctx, drive)
        w = jnp.broadcast_to(M[..., None], Y.shape)
        return (w * (Y - Tg) ** 2).sum() / w.sum()

    return loss_fn, P


def jax_peer(name, model, batch, dtype):
    """``(run, grads)``: a compiled value-and-grad call and a function returning numpy grads."""
    loss_fn, P = (jax_rnnpb if name == "c" else jax_leaky)(model, batch, dtype)
    vg = jax.jit(jax.value_and_grad(loss_fn))

    def run():
        loss, g = vg(P)
        jax.block_until_ready(g)
        return loss, g

    def grads():
        loss, g = run()
        return float(loss), {k: np.asarray(v) for k, v in g.items()}

    return run, grads


# ----------------------------------------------------------------------------- BLAS floor
def blas_floor(name: str, model, batch, dtype):
    """A function doing only the matrix products of one BPTT epoch of case ``name``.

    Per step (one Python loop over time, as ours): the recurrent product of the forward pass and
    the one of the backward pass; once per epoch, (T*B)-long products: the input drive, the
    readout forward and backward and the weight gradients. Operands are random (the values do
    not change the time of a product); outputs go to preallocated arrays.
    """
    rng = np.random.default_rng(0)
    T, B = batch.inputs.shape[1], batch.B

    def r(*shape):
        return rng.standard_normal(shape).astype(dtype)

    if name in ("a", "b"):
        N, n_in, n_out = model.N, model.n_in, model.n_out
        K = N + n_in + 1  # the stacked [a; x; 1] a step reads (ours)
        H, D = r(T, B, K), r(T, B, N)
        WsT, Ws = r(K, N), r(N, N)
        U, G = np.empty((T, B, N), dtype), np.empty((B, N), dtype)
        gW = np.empty((N, K), dtype)
        dense = model.readout == "dense"
        if dense:
            W_outT, W_out = r(N, n_out), r(n_out, N)
            Y, dY = np.empty((T * B, n_out), dtype), r(T * B, n_out)
            dA, gWo = np.empty((T * B, N), dtype), np.empty((n_out, N), dtype)

        def run():
            for t in range(T):
                np.matmul(H[t], WsT, out=U[t])  # forward: [a; x; 1] @ [W, W_in, b]^T / τ
            for t in range(T - 1, -1, -1):
                np.matmul(D[t], Ws, out=G)  # backward through the recurrent weights
            np.matmul(D.reshape(T * B, N).T, H.reshape(T * B, K), out=gW)  # dW, dW_in, db
            if dense:
                A = U.reshape(T * B, N)
                np.matmul(A, W_outT, out=Y)
                np.matmul(dY, W_out, out=dA)
                np.matmul(dY.T, A, out=gWo)

        flops = T * B * K * N + T * B * N * N + N * T * B * K
        if dense:
            flops += 3 * T * B * N * n_out
        return run, flops

    nx, nc, nh, nU = model.n_x, model.n_c, model.n_h, model.n_x + model.n_c
    nH = model.params["W_H"].shape[1]
    X, Ctx, dU, dH = r(T * B, nx), r(T, B, nc), r(T, B, nU), r(T, B, nh)
    Hh, Hin = r(T * B, nh), r(T * B, nH)
    WxT, WcT, WUT, WU, Wc = r(nx, nh), r(nc, nh), r(nh, nU), r(nU, nh), r(nh, nc)
    drive = np.empty((T * B, nh), dtype)
    h, aU = np.empty((B, nh), dtype), np.empty((B, nU), dtype)
    gh, gc = np.empty((B, nh), dtype), np.empty((B, nc), dtype)
    gWU, gWH = np.empty((nU, nh), dtype), np.empty((nh, nH), dtype)

    def run():
        np.matmul(X, WxT, out=drive)  # input drive, once
        for t in range(T):
            np.matmul(Ctx[t], WcT, out=h)  # context -> hidden
            np.matmul(h, WUT, out=aU)  # hidden -> output and context units
        for t in range(T - 1, -1, -1):
            np.matmul(dU[t], WU, out=gh)
            np.matmul(gh, Wc, out=gc)
        np.matmul(dU.reshape(T * B, nU).T, Hh, out=gWU)
        np.matmul(dH.reshape(T * B, nh).T, Hin, out=gWH)

    flops = T * B * (nx * nh + 2 * nc * nh + 2 * nh * nU) + nU * T * B * nh + nh * T * B * nH
    return run, flops


def _check_peer(label, peer, ours_loss, ours_g, loss, g) -> float:
    rel = {
        k: float(np.linalg.norm(ours_g[k] - g[k]) / max(np.linalg.norm(g[k]), 1e-300))
        for k in ours_g
    }
    worst = max(rel.values())
    loss_rel = abs(ours_loss - loss) / abs(loss)
    print(
        f"{label}: {peer} loss rel. diff {loss_rel:.1e}; max grad rel. error "
        f"{worst:.1e} ({max(rel, key=rel.get)})"
    )
    if worst > GRAD_RTOL or loss_rel > GRAD_RTOL:
        raise AssertionError(f"{label}: gradients differ from {peer}'s: {rel}")
    return worst


# ----------------------------------------------------------------------------- main
def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cases", default="a,b,c")
    ap.add_argument("--threads", type=int, default=None, help="torch threads (default: numpy's)")
    ap.add_argument("--no-jax", action="store_true", help="skip the JAX peer")
    ap.add_argument("--clock", choices=sorted(CLOCKS), default="cpu", help="cpu (default) or wall")
    args = ap.parse_args(argv)
    global clock
    clock = CLOCKS[args.clock]
    print(f"clock: {args.clock} seconds ({clock.__name__}), best of {args.repeats}")
    use_jax = jax is not None and not args.no_jax
    n_np, how = numpy_blas_threads()
    print(f"numpy {np.__version__}: {n_np} BLAS threads ({how}); {os.cpu_count()} CPUs")
    if torch is not None:
        n_t = args.threads or n_np or os.cpu_count()
        torch.set_num_threads(n_t)
        print(f"torch {torch.__version__}: {torch.get_num_threads()} threads, eager autograd")
    else:
        n_t = 0
        print("torch not importable: no torch peer")
    if use_jax:
        print(f"jax {jax.__version__}: jit(value_and_grad) over lax.scan, x64 enabled")
    else:
        print("jax not importable (or --no-jax): no JAX peer")
    rows = []
    for name in args.cases.split(","):
        for dtype in (np.float64, np.float32):
            model, batch, label = make_case(name, dtype, np.random.default_rng(0))
            run_ours = partial(model.loss_and_grad, batch)
            floor_fn, flops = blas_floor(name, model, batch, dtype)
            row = {"case": label, "dtype": np.dtype(dtype).name, "flops": flops}
            fns = {"ours": run_ours, "floor": floor_fn}
            if dtype == np.float64:
                loss, g = model.loss_and_grad(batch)
            if torch is not None:
                tdt = torch.float64 if dtype == np.float64 else torch.float32
                loss_fn, P = torch_peer(name, model, batch, tdt)
                run_torch = partial(torch_grads, loss_fn, P)
                if dtype == np.float64:
                    row["grad_rel_error"] = _check_peer(label, "torch", loss, g, *run_torch())
                fns["torch"] = run_torch
            if use_jax:
                jdt = jnp.float64 if dtype == np.float64 else jnp.float32
                run_jax, jax_grads = jax_peer(name, model, batch, jdt)
                t0 = time.perf_counter()
                jl, jg = jax_grads()  # the first call compiles
                row["jax_compile"] = time.perf_counter() - t0
                if dtype == np.float64:
                    row["jax_grad_rel_error"] = _check_peer(label, "jax", loss, g, jl, jg)
                fns["jax"] = run_jax
            t = best_times(fns, args.repeats)
            row.update(ours=t["ours"], floor=t["floor"])
            if "torch" in t:
                row["torch_n"] = row["torch"] = t["torch"]
                if n_t > 1:  # also torch on one thread: its small ops can lose to thread sync
                    torch.set_num_threads(1)
                    t1 = best_times({"ours": run_ours, "torch": run_torch}, args.repeats)
                    torch.set_num_threads(n_t)
                    row["ours"] = min(row["ours"], t1["ours"])
                    row["torch_1"] = t1["torch"]
                    row["torch"] = min(row["torch_n"], row["torch_1"])
                row["vs_torch"] = row["torch"] / row["ours"]
            if "jax" in t:
                row["jax"] = t["jax"]
                row["vs_jax"] = row["jax"] / row["ours"]
            row["floor_frac"] = row["floor"] / row["ours"]
            rows.append(row)
            print(
                f"  {row['dtype']}: ours {row['ours']:.4f} s, BLAS floor {row['floor']:.4f} s "
                f"({row['flops'] / row['floor'] / 1e9:.1f} G mult-add/s; ours at "
                f"{row['floor_frac']:.0%} of it)"
                + (
                    f", torch {row['torch']:.4f} s (x{row['vs_torch']:.2f})"
                    if "torch" in row
                    else ""
                )
                + (f", jax {row['jax']:.4f} s (x{row['vs_jax']:.2f})" if "jax" in row else "")
            )
    for row in rows:
        row["clock"] = args.clock
    print()
    print(markdown(rows))
    return rows


def _met(ratio, target) -> str:
    if ratio is None:
        return "– (peer missing)"
    return "met" if ratio >= target else f"missed ({ratio / target:.0%})"


def markdown(rows: list[dict]) -> str:
    """The README table of ``rows`` (as returned by :func:`main`)."""
    unit = "CPU s" if rows and rows[0].get("clock", "cpu") == "cpu" else "s"
    lines = [
        f"| case | dtype | ours [{unit}/epoch] | BLAS floor [{unit}] | floor / ours (≥ 60 %) | "
        f"torch eager [{unit}] | torch / ours (≥ 3) | JAX jit [{unit}] | JAX / ours (≥ 1) |",
        "|---|---|---:|---:|---|---:|---|---:|---|",
    ]
    for r in rows:
        vt, vj = r.get("vs_torch"), r.get("vs_jax")
        lines.append(
            f"| {r['case']} | {r['dtype']} | {r['ours']:.4f} | {r['floor']:.4f} | "
            f"{r['floor_frac']:.0%}, {_met(r['floor_frac'], TARGET_FLOOR)} | "
            + (f"{r['torch']:.4f} | {vt:.2f}, {_met(vt, TARGET)} | " if vt else "– | – | ")
            + (f"{r['jax']:.4f} | {vj:.2f}, {_met(vj, TARGET_JAX)} |" if vj else "– | – |")
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
