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

torch is never a dependency of seqbook; this script skips the peer without it.

Run: ``python benchmarks/bptt_speed.py [--repeats 3] [--cases a,b,c] [--threads N]``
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

GRAD_RTOL = 1e-9
TARGET = 3.0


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


def best_times(fns: dict, repeats: int) -> dict:
    """Seconds of the fastest of ``repeats`` calls of each function (after one warm-up call each).

    The calls are interleaved (ours, torch, ours, torch, ...): on a shared machine a slow spell
    then hits both contenders alike instead of whichever happened to be timed during it.
    """
    for fn in fns.values():
        fn()
    best = dict.fromkeys(fns, np.inf)
    for _ in range(repeats):
        for key, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            best[key] = min(best[key], time.perf_counter() - t0)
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


# ----------------------------------------------------------------------------- main
def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--cases", default="a,b,c")
    ap.add_argument("--threads", type=int, default=None, help="torch threads (default: numpy's)")
    args = ap.parse_args(argv)
    n_np, how = numpy_blas_threads()
    print(f"numpy {np.__version__}: {n_np} BLAS threads ({how}); {os.cpu_count()} CPUs")
    if torch is not None:
        n_t = args.threads or n_np or os.cpu_count()
        torch.set_num_threads(n_t)
        print(f"torch {torch.__version__}: {torch.get_num_threads()} threads, eager autograd")
    else:
        n_t = 0
        print("torch not importable: no peer")
    rows = []
    for name in args.cases.split(","):
        for dtype in (np.float64, np.float32):
            model, batch, label = make_case(name, dtype, np.random.default_rng(0))
            run_ours = partial(model.loss_and_grad, batch)
            row = {"case": label, "dtype": np.dtype(dtype).name}
            if torch is None:
                row["ours"] = best_times({"ours": run_ours}, args.repeats)["ours"]
            else:
                tdt = torch.float64 if dtype == np.float64 else torch.float32
                loss_fn, P = torch_peer(name, model, batch, tdt)
                if dtype == np.float64:
                    loss, g = model.loss_and_grad(batch)
                    tl, tg = torch_grads(loss_fn, P)
                    rel = {
                        k: float(np.linalg.norm(g[k] - tg[k]) / max(np.linalg.norm(tg[k]), 1e-300))
                        for k in g
                    }
                    worst = max(rel.values())
                    loss_rel = abs(loss - tl) / abs(tl)
                    print(
                        f"{label}: loss rel. diff {loss_rel:.1e}; max grad rel. error "
                        f"{worst:.1e} ({max(rel, key=rel.get)})"
                    )
                    if worst > GRAD_RTOL or loss_rel > GRAD_RTOL:
                        raise AssertionError(f"{label}: gradients differ from torch's: {rel}")
                    row["grad_rel_error"] = worst
                run_torch = partial(torch_grads, loss_fn, P)
                t = best_times({"ours": run_ours, "torch": run_torch}, args.repeats)
                row["ours"], row["torch_n"] = t["ours"], t["torch"]
                row["torch"] = row["torch_n"]
                if n_t > 1:  # also torch on one thread: its small ops can lose to thread sync
                    torch.set_num_threads(1)
                    t = best_times({"ours": run_ours, "torch": run_torch}, args.repeats)
                    torch.set_num_threads(n_t)
                    row["ours"] = min(row["ours"], t["ours"])
                    row["torch_1"] = t["torch"]
                    row["torch"] = min(row["torch_n"], row["torch_1"])
                row["speedup"] = row["torch"] / row["ours"]
            rows.append(row)
            print(
                f"  {row['dtype']}: ours {row['ours']:.3f} s"
                + (
                    f", torch {row['torch_n']:.3f} s ({n_t} threads)"
                    + (f", {row['torch_1']:.3f} s (1 thread)" if "torch_1" in row else "")
                    + f", best torch / ours x{row['speedup']:.2f}"
                    if "torch" in row
                    else ""
                )
            )
    print()
    print(
        "| case | dtype | ours [s/epoch] | torch eager, numpy's threads [s/epoch] | "
        "torch eager, 1 thread [s/epoch] | best torch / ours | target ≥ 3 |"
    )
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        if "torch" in r:
            met = "met" if r["speedup"] >= TARGET else f"missed ({r['speedup'] / TARGET:.0%})"
            t1 = f"{r['torch_1']:.3f}" if "torch_1" in r else "–"
            print(
                f"| {r['case']} | {r['dtype']} | {r['ours']:.3f} | {r['torch_n']:.3f} | {t1} | "
                f"{r['speedup']:.2f} | {met} |"
            )
        else:
            print(f"| {r['case']} | {r['dtype']} | {r['ours']:.3f} | – | – | – | – |")
    return rows


if __name__ == "__main__":
    main()
