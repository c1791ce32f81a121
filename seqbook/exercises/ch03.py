"""Checks for chapter 03 (recurrent networks and BPTT from scratch).

Exercises 03.1-03.2 use :func:`step_problem`, one Euler step of a tiny CTRNN with given arrays::

    u = (1 - 1/τ) u_prev + (1/τ) (W tanh(u_prev) + W_in x + b),   a = tanh(u),
    E = ½ Σ_i (a_i - target_i)²
"""

from __future__ import annotations

import numpy as np

from seqbook import config
from seqbook.exercises import exercise, multiple_choice, number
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


def true_gradient(key: str, h: float = 1e-6) -> np.ndarray:
    """Central-difference gradient of :func:`step_loss` with respect to ``key``."""
    p = step_problem()
    g = np.zeros_like(p[key])
    for i in np.ndindex(g.shape):
        up, dn = p[key].copy(), p[key].copy()
        up[i] += h
        dn[i] -= h
        g[i] = (step_loss({**p, key: up}) - step_loss({**p, key: dn})) / (2 * h)
    return g


def _diagnose(g: np.ndarray, key: str) -> str:
    """What is wrong with a gradient ``g`` (not the answer): the common slips, recognised."""
    p = step_problem()
    ref = true_gradient(key)
    inv = 1.0 / p["tau"]
    u = (1.0 - inv) * p["u_prev"] + inv * (
        p["W"] @ np.tanh(p["u_prev"]) + p["W_in"] @ p["x"] + p["b"]
    )
    a = np.tanh(u)
    delta = (a - p["target"]) * (1 - a**2)  # dE/du

    def same(candidate):  # is g this (wrong) candidate?
        return np.allclose(g, candidate, rtol=1e-4, atol=1e-9)

    if same(-ref):
        return "it has the right size but the opposite sign: E grows with (a - target)"
    if key == "b":
        if same(delta):
            return "it misses the factor 1/τ with which b enters u"
        if same(inv * (a - p["target"])):
            return "it misses the derivative of tanh at u (the chain rule through a = tanh u)"
    if key == "u_prev":
        leak = (1.0 - inv) * delta
        fprime = 1 - np.tanh(p["u_prev"]) ** 2
        if same(leak):
            return "it has the leak term only: u_prev also acts through W tanh(u_prev)"
        if same(fprime * (p["W"].T @ (inv * delta))):
            return (
                "it has the recurrent path only: u_prev also reaches u through the leak (1 - 1/τ)"
            )
        if same(leak + fprime * (p["W"] @ (inv * delta))):
            return "the recurrent path needs the transpose of W: the error flows back along the weights"
        if same(leak + p["W"].T @ (inv * delta)):
            return "the recurrent path misses the derivative of tanh at u_prev"
    bad = np.abs(g - ref) > 1e-4 * (np.abs(ref) + 1e-9)
    return f"the entries {np.flatnonzero(bad).tolist()} disagree with central differences"


def _check_grad(answer, key: str):
    p = step_problem()
    g = np.asarray(answer, dtype=float)
    if g.shape != p[key].shape:
        raise ValueError(f"expected an array of shape {p[key].shape}, got {g.shape}")
    if not np.all(np.isfinite(g)):
        raise ValueError("the gradient has non-finite entries")
    params = {key: p[key].copy()}

    def fun(q):
        return step_loss({**p, key: q[key]}), {key: g}

    report = gradcheck(fun, params, config.rng(0), n_entries=p[key].size)
    err = worst(report)
    if err < 1e-6:
        return True, f"relative error against central differences {err:.1e} (needs < 1e-6)"
    return (
        False,
        f"relative error against central differences {err:.1e} (needs < 1e-6): "
        + _diagnose(g, key),
    )


@exercise(
    "03.1",
    "dE/db for one CTRNN step",
    section="BPTT, step by step",
    hints=("write δ = dE/du first: (a - target) times tanh'(u); then ask how u depends on b",),
)
def _db(answer):
    return _check_grad(answer, "b")


@exercise(
    "03.2",
    "dE/du_prev for one CTRNN step (the leak and the recurrent path)",
    section="BPTT, step by step",
    hints=(
        "u_prev reaches u twice: directly through the leak (1 - 1/τ) u_prev, and through "
        "W tanh(u_prev); add the two contributions",
    ),
)
def _du(answer):
    return _check_grad(answer, "u_prev")


def measured_decay() -> float:
    """The library's share of ||δ|| left 10 steps further back (W = 0, τ = 4, 8 units)."""
    from seqbook.experiments.bptt_basics import decay_network, error_decay

    net = decay_network(4.0, seed=0, n_hidden=8)
    net.params["W"][:] = 0.0
    d = error_decay(net, config.rng(0).standard_normal((21, 1)), 20)
    return float(d[10] / d[0])


@exercise(
    "03.3",
    "Share of the error left 10 steps further back when W = 0 and τ = 4",
    section="How far back does the error reach?",
    hints=(
        "with W = 0 the only path back in time is the unit's own leak; each step back keeps "
        "the same share of δ, set by τ alone",
    ),
)
def _decay(answer):
    value = number(answer, "the share of the error norm")
    measured = measured_decay()
    if abs(value - measured) <= 0.01 * measured:
        return True, f"you said {value:.4g}; the library measures {measured:.4g}"
    per_step = 1.0 - 1.0 / 4.0
    if any(abs(value - per_step**k) <= 0.01 * per_step**k for k in (9, 11)):
        return False, f"{value:.4g} is one leak step off: count the steps from 1 back to 11 back"
    if value > 1:
        return False, f"{value:.4g} is more than 1: with W = 0 nothing can make the error grow"
    return (
        False,
        f"{value:.4g} is too {'large' if value > measured else 'small'} (needs 1 % agreement)",
    )


@exercise(
    "03.4",
    "Recognise the mirrored figure eight by initial-state search and regenerate it",
    section="Several sequences, one learned initial state each",
    hints=(
        "`infer_initial_state` returns the recognised values of the learned initial units; put "
        "them into a copy of `net.initial_state([0])` at the columns `bb.C0_UNITS`",
    ),
)
def _recognise(answer):
    from seqbook.experiments.bptt_basics import sequences

    target = sequences(60)[3, 1:]
    y = np.asarray(answer, dtype=float)
    if y.shape != target.shape:
        raise ValueError(f"expected the regenerated sequence, shape {target.shape}, got {y.shape}")
    rmse = float(np.sqrt(np.mean((y - target) ** 2)))
    others = [
        float(np.sqrt(np.mean((y - s) ** 2))) for i, s in enumerate(sequences(60)[:, 1:]) if i != 3
    ]
    wrong = min(others)
    ok = rmse < 0.1 and rmse < wrong / 3
    msg = (
        f"closed-loop RMSE to the mirrored figure eight {rmse:.3f} (needs < 0.1); to the nearest other "
        f"sequence {wrong:.3f} (needs > 3x)"
    )
    if not ok and wrong < rmse:
        msg += ": the regenerated sequence is closer to another sequence, so the search settled on "
        msg += "a wrong initial state"
    return ok, msg


#: exercises 03.5-03.6: option -> (right?, why)
_MC = {
    "03.5": {
        "a": "1/τ scales the whole update of a slow unit down, not up",
        "b": "the error at u_t keeps (1 - 1/τ) of the error at u_{t+1} through the unit's own leak, "
        "a path that bypasses W and f'; it shrinks by that factor per step, not by |W f'|",
        "c": "saturation is not what differs between slow and fast units here: look at which "
        "terms of the backward recursion involve τ",
        "d": "the book's BPTT is not truncated; every unit gets the full backward pass",
    },
    "03.6": {
        "a": "the gradient is the same hand-written BPTT, checked against finite differences; "
        "it is right for the loss that open-loop training minimises",
        "b": "both kinds of training learn the same initial state; the difference is in what "
        "the network is fed at each step",
        "c": "its own small prediction errors come back as inputs it never saw in training, "
        "and each step adds to the last: the errors compound",
        "d": "generation runs the very same network, with the same τ",
    },
}
_RIGHT = {"03.5": "b", "03.6": "c"}


def _mc(ex_id, answer):
    return multiple_choice(answer, _MC[ex_id], _RIGHT[ex_id])


@exercise(
    "03.5",
    "Why slow units carry the error further back",
    section="BPTT, step by step",
    hints=("write the backward step for one unit with W = 0: what multiplies δ_{t+1}?",),
)
def _mc5(answer):
    return _mc("03.5", answer)


@exercise(
    "03.6",
    "What goes wrong in closed loop after open-loop-only training",
    section="Open loop and closed loop",
    hints=("compare what the network is fed at each step in training and in generation",),
)
def _mc6(answer):
    return _mc("03.6", answer)
