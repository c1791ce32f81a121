"""Gradient checks by central differences.

>>> import numpy as np
>>> from seqbook.nn import CTRNN, next_step_batch
>>> rng = np.random.default_rng(0)
>>> model = CTRNN(2, 5, 2, tau=2.0, n_seq=2, c0_units=[0], rng=rng)
>>> batch = next_step_batch(rng.normal(size=(2, 8, 2)))
>>> report = gradcheck(lambda p: model.loss_and_grad(batch), model.params, rng)
>>> sorted(report) == sorted(model.params)
True
>>> bool(worst(report) < 1e-6)
True

``fun`` must read the *same* ``params`` dict that is passed (the check perturbs its entries in
place and restores them). For every parameter a random subset of entries is perturbed by ``±eps``;
the report gives, per parameter, the relative error ``||g_analytic - g_numeric|| / (||g_analytic||
+ ||g_numeric||)`` over the sampled entries (0 when both are exactly 0) and the largest absolute
difference.

Public names
------------
``gradcheck, worst, format_report``
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np

from seqbook._checks import check_generator


def gradcheck(
    fun: Callable[[dict], tuple[float, dict]],
    params: dict[str, np.ndarray],
    rng: np.random.Generator,
    n_entries: int = 8,
    eps: float = 1e-6,
    keys: Iterable[str] | None = None,
) -> dict[str, dict[str, float]]:
    """Compare analytic gradients with central differences.

    Parameters
    ----------
    fun : callable
        ``fun(params) -> (loss, grads)``; ``grads`` has the keys of ``params``.
    params : dict[str, ndarray]
        Parameters (float64 recommended); perturbed in place and restored.
    rng : numpy.random.Generator
        Chooses the entries.
    n_entries : int
        Entries sampled per parameter (all entries if the parameter is smaller).
    eps : float
        Half step of the central difference.
    keys : iterable of str, optional
        Parameters to check (default all).

    Returns
    -------
    dict[str, dict]
        Per parameter: ``rel_error``, ``max_abs_error``, ``n`` (entries checked), ``grad_norm``
        (norm of the analytic gradient over the sampled entries).
    """
    check_generator("rng", rng)
    _, grads = fun(params)
    grads = {k: np.array(v, dtype=np.float64, copy=True) for k, v in grads.items()}
    keys = list(params) if keys is None else list(keys)
    report = {}
    for k in keys:
        if k not in grads:
            raise ValueError(f"fun returned no gradient for parameter {k!r}")
        p = params[k]
        flat = p.reshape(-1)
        if p.size and not np.shares_memory(flat, p):  # (an empty array has nothing to check)
            raise ValueError(f"params[{k!r}] must be a contiguous array")
        n = flat.size
        idx = np.arange(n) if n <= n_entries else rng.choice(n, size=n_entries, replace=False)
        num = np.empty(idx.size)
        for j, i in enumerate(idx):
            old = flat[i]
            flat[i] = old + eps
            lp = fun(params)[0]
            flat[i] = old - eps
            lm = fun(params)[0]
            flat[i] = old
            num[j] = (lp - lm) / (2 * eps)
        ana = grads[k].reshape(-1)[idx]
        diff = np.linalg.norm(ana - num)
        denom = np.linalg.norm(ana) + np.linalg.norm(num)
        report[k] = {
            "rel_error": 0.0 if denom == 0 else float(diff / denom),
            "max_abs_error": float(np.max(np.abs(ana - num))) if idx.size else 0.0,
            "n": int(idx.size),
            "grad_norm": float(np.linalg.norm(ana)),
        }
    return report


def worst(report: dict[str, dict[str, float]]) -> float:
    """Largest relative error in a :func:`gradcheck` report."""
    return max((r["rel_error"] for r in report.values()), default=0.0)


def format_report(report: dict[str, dict[str, float]]) -> str:
    """One line per parameter: name, relative error, max abs error, entries checked."""
    lines = [f"{'param':<10} {'rel_error':>10} {'max_abs':>10} {'n':>4} {'|g|':>10}"]
    for k, r in report.items():
        lines.append(
            f"{k:<10} {r['rel_error']:10.2e} {r['max_abs_error']:10.2e} {r['n']:4d} "
            f"{r['grad_norm']:10.2e}"
        )
    return "\n".join(lines)
