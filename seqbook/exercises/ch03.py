"""Checks for chapter 03 (recurrent networks and BPTT from scratch).

Exercises 03.1-03.2 use :func:`step_problem`, one Euler step of a tiny CTRNN with given arrays::

    u = (1 - 1/τ) u_prev + (1/τ) (W tanh(u_prev) + W_in x + b),   a = tanh(u),
    E = ½ Σ_i (a_i - target_i)²
"""

from __future__ import annotations

import numpy as np

from seqbook import config
from seqbook.exercises import exercise
from seqbook.nn import gradcheck, worst


def step_problem(seed: int = 3) -> dict[str, np.ndarray]:
    """The arrays of exercises 03.1-03.2 (N = 4 units, 2 inputs).

    Returns
    -------
    dict
        ``u_prev`` (4,), ``x`` (2,), ``W`` (4, 4), ``W_in`` (4, 2), ``b`` (4,), ``tau`` (4,),
        ``target`` (4,).
    """
    rng = config.rng(seed)
    return {
        "u_prev": rng.normal(size=4),
        "x": rng.normal(size=2),
        "W": rng.normal(size=(4, 4)) * 0.8,
        "W_in": rng.normal(size=(4, 2)),
        "b": rng.normal(size=4) * 0.3,
        "tau": np.array([1.0, 2.0, 5.0, 10.0]),
        "target": rng.uniform(-0.5, 0.5, size=4),
    }


def step_loss(p: dict[str, np.ndarray]) -> float:
    """``E`` of :func:`step_problem`'s step for the arrays in ``p``."""
    inv = 1.0 / p["tau"]
    # Tani 2014, Eq. 3 (Euler, Δt = 1)
    u = (1.0 - inv) * p["u_prev"] + inv * (
        p["W"] @ np.tanh(p["u_prev"]) + p["W_in"] @ p["x"] + p["b"]
    )
    return 0.5 * float(np.sum((np.tanh(u) - p["target"]) ** 2))


def _check_grad(answer, key: str):
    p = step_problem()
    g = np.asarray(answer, dtype=float)
    if g.shape != p[key].shape:
        raise ValueError(f"expected an array of shape {p[key].shape}, got {g.shape}")
    params = {key: p[key].copy()}

    def fun(q):
        return step_loss({**p, key: q[key]}), {key: g}

    report = gradcheck(fun, params, config.rng(0), n_entries=p[key].size)
    err = worst(report)
    return err < 1e-6, f"relative error against central differences {err:.1e} (needs < 1e-6)"


@exercise("03.1", "dE/db for one CTRNN step")
def _db(answer):
    return _check_grad(answer, "b")


@exercise("03.2", "dE/du_prev for one CTRNN step (the leak and the recurrent path)")
def _du(answer):
    return _check_grad(answer, "u_prev")


@exercise("03.3", "Share of the error left 10 steps further back when W = 0 and τ = 4")
def _decay(answer):
    from seqbook.experiments.bptt_basics import decay_network, error_decay

    value = float(answer)
    net = decay_network(4.0, seed=0, n_hidden=8)
    net.params["W"][:] = 0.0
    d = error_decay(net, config.rng(0).standard_normal((21, 1)), 20)
    measured = float(d[10] / d[0])
    ok = abs(value - measured) <= 0.01 * measured
    return ok, f"you said {value:.4g}; the library measures ||δ|| ratio {measured:.4g}"


@exercise("03.4", "Recognise the mirrored figure eight by initial-state search and regenerate it")
def _recognise(answer):
    from seqbook.experiments.bptt_basics import sequences

    target = sequences(60)[3, 1:]
    y = np.asarray(answer, dtype=float)
    if y.shape != target.shape:
        raise ValueError(f"expected the regenerated sequence, shape {target.shape}, got {y.shape}")
    rmse = float(np.sqrt(np.mean((y - target) ** 2)))
    wrong = min(
        float(np.sqrt(np.mean((y - s) ** 2))) for i, s in enumerate(sequences(60)[:, 1:]) if i != 3
    )
    ok = rmse < 0.1 and rmse < wrong / 3
    return ok, (
        f"closed-loop RMSE to the mirrored figure eight {rmse:.3f} (needs < 0.1); to the nearest other "
        f"sequence {wrong:.3f} (needs > 3x)"
    )


_MC = {
    "03.5": (
        "B",
        "the error at u_t keeps (1 - 1/τ) of the error at u_{t+1} through the unit's own leak, "
        "a path that bypasses W and f'; it shrinks by that factor per step, not by |W f'|",
    ),
    "03.6": (
        "C",
        "its own small prediction errors come back as inputs it never saw in training, "
        "and each step adds to the last: the errors compound",
    ),
}


def _mc(ex_id, answer):
    if not isinstance(answer, str) or answer.strip().upper() not in "ABCD" or not answer.strip():
        raise ValueError(f"answer with one letter A, B, C or D, got {answer!r}")
    right, why = _MC[ex_id]
    ok = answer.strip().upper() == right
    return ok, (f"yes: {why}" if ok else "not this one; reread the BPTT recursion above")


@exercise("03.5", "Why slow units carry the error further back")
def _mc5(answer):
    return _mc("03.5", answer)


@exercise("03.6", "What goes wrong in closed loop after open-loop-only training")
def _mc6(answer):
    return _mc("03.6", answer)
