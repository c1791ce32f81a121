"""Checks for chapter 04: attractors, bifurcations and chaos."""

from __future__ import annotations

import math

import numpy as np

from seqbook.exercises import exercise

#: the network of exercise 04.2: x <- tanh(w A x)
A_PITCHFORK = np.array([[0.5, 0.8], [0.3, 0.4]])
#: logistic parameter of exercise 04.4
R_MLE = 3.8


def _number(answer, what: str) -> float:
    if isinstance(answer, (bool, np.bool_)) or not isinstance(answer, (int, float, np.number)):
        raise TypeError(f"expected a number ({what}), got {type(answer).__name__}")
    value = float(answer)
    if not math.isfinite(value):
        raise ValueError(f"expected a finite number ({what}), got {value}")
    return value


def _choice(answer, options: str) -> str:
    if not isinstance(answer, str) or answer.strip().lower() not in options:
        raise ValueError(f"expected one of the letters {', '.join(options)}, got {answer!r}")
    return answer.strip().lower()


@exercise("04.1", "The two fold points of the self-connected neuron (w = 6, theta = -3)")
def _folds(answer):
    from seqbook.dynamics.systems import neuron_fold_points

    got = np.sort(np.asarray(answer, dtype=float).ravel())
    if got.shape != (2,):
        raise ValueError(f"expected the two input values I of the folds, got shape {got.shape}")
    ref = neuron_fold_points(6.0, -3.0)[:, 0]
    ok = bool(np.all(np.abs(got - ref) < 1e-3))
    return ok, f"your folds at I = {got.round(5).tolist()}; exact: {ref.round(5).tolist()}"


@exercise("04.2", "The pitchfork of x <- tanh(w A x): the critical weight w_c")
def _pitchfork(answer):
    w = _number(answer, "the critical w")
    rho = float(np.max(np.abs(np.linalg.eigvals(A_PITCHFORK))))
    ref = 1.0 / rho
    return abs(w - ref) < 1e-4, (
        f"w_c = {w:.6f}; the origin loses stability when w times the leading eigenvalue of A "
        f"({rho:.6f}) reaches 1: w_c = {ref:.6f}"
    )


@exercise("04.3", "Feigenbaum's delta from computed period-doubling points")
def _delta(answer):
    d = _number(answer, "delta")
    return abs(d - 4.669) < 0.1, f"delta = {d:.4f}; Feigenbaum's constant is 4.6692016..."


@exercise("04.4", "Your renormalised two-trajectory MLE of the logistic map at r = 3.8")
def _own_mle(answer):
    from seqbook.dynamics.lyapunov import lyapunov_from_derivative

    lam = _number(answer, "the Lyapunov exponent")
    x0 = np.linspace(0.1, 0.9, 8)
    ref = float(
        lyapunov_from_derivative(
            lambda x: R_MLE * x * (1 - x),
            lambda x: R_MLE * (1 - 2 * x),
            x0,
            steps=60000,
            transient=1000,
        ).mean()
    )
    return abs(
        lam - ref
    ) < 0.01, f"your estimate {lam:.4f}; the orbit average of ln|f'| is {ref:.4f}"


@exercise("04.5", "Why a two-unit CTRNN cannot be chaotic (a, b, c or d)")
def _pb(answer):
    c = _choice(answer, "abcd")
    msg = {
        "a": "the number of weights is not the issue: a 2-D flow with any weights cannot be chaotic",
        "b": "right: in the plane a bounded orbit tends to a fixed point or a closed orbit "
        "(Poincaré-Bendixson), so chaos needs three dimensions for a flow",
        "c": "boundedness is needed for chaos, not against it",
        "d": "the Euler step is a faithful discretisation here; the reason lies in the flow",
    }[c]
    return c == "b", msg


@exercise("04.6", "Where the period-3 window of the logistic map opens")
def _period3(answer):
    r = _number(answer, "r")
    ref = 1 + math.sqrt(8)
    return abs(r - ref) < 0.005, f"r = {r:.5f}; the window opens at 1 + sqrt(8) = {ref:.5f}"


@exercise("04.7", "Which MLE reading can tell a chaotic slow part from an entrained fast part")
def _reading(answer):
    c = _choice(answer, "abc")
    msg = {
        "a": "with two-way coupling the projection reading converges to the global exponent "
        "for every part: it cannot give + for one part and - for the other",
        "b": "right: the conditional exponent evolves only the subnetwork's perturbation, "
        "driven by the reference trajectory of the rest",
        "c": "they differ: see the table in section 6",
    }[c]
    return c == "b", msg


@exercise("04.8", "Entropy rate of the logistic map at r = 4, in bits per step")
def _entropy(answer):
    h = _number(answer, "bits per step")
    return abs(h - 1.0) < 0.02, (
        f"h = {h:.4f} bit; a fair coin gives 1 bit = ln 2 nats, the Lyapunov exponent (Pesin)"
    )
