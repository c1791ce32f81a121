"""Checks for chapter 04: attractors, bifurcations and chaos."""

from __future__ import annotations

import math

import numpy as np

from seqbook.exercises import choice, exercise, number

#: the network of exercise 04.2: x <- tanh(w A x)
A_PITCHFORK = np.array([[0.5, 0.8], [0.3, 0.4]])
#: logistic parameter of exercise 04.4
R_MLE = 3.8


def _number(answer, what: str) -> float:
    return number(answer, what)


def _choice(answer, options: str) -> str:
    return choice(answer, options)


@exercise(
    "04.1",
    "The two fold points of the self-connected neuron (w = 6, theta = -3)",
    section="A self-connected neuron: bistability, folds, hysteresis",
    hints=(
        "a fold is where the equilibrium curve I(u) turns back: solve G(u, I) = 0 and "
        "∂G/∂u = 0 together (two equations, two unknowns), or detect the fold in a continuation "
        "with D.continue_arclength",
    ),
)
def _folds(answer):
    from seqbook.dynamics.systems import neuron_fold_points

    got = np.sort(np.asarray(answer, dtype=float).ravel())
    if got.shape != (2,):
        raise ValueError(f"expected the two input values I of the folds, got shape {got.shape}")
    if not np.all(np.isfinite(got)):
        raise ValueError("the fold values must be finite numbers")
    ref = neuron_fold_points(6.0, -3.0)[:, 0]
    err = np.abs(got - ref)
    if bool(np.all(err < 1e-3)):
        return True, f"folds at I = {ref.round(5).tolist()}"
    u_folds = np.sort(neuron_fold_points(6.0, -3.0)[:, 1])
    if np.all(np.abs(got - u_folds) < 1e-3):
        return False, "those are the potentials u at the folds; the exercise asks for the input I"
    if np.all(np.abs(got - np.sort(1 / (1 + np.exp(-u_folds)))) < 1e-3):
        return (
            False,
            "those are the firing rates σ(u) at the folds; the exercise asks for the input I",
        )
    which = [name for name, e in zip(("lower", "upper"), err) if e >= 1e-3]
    return False, f"the {' and the '.join(which)} fold is off by more than 1e-3"


@exercise(
    "04.2",
    "The pitchfork of x <- tanh(w A x): the critical weight w_c",
    section="The pitchfork, and a goal as a branch",
    hints=(
        "the Jacobian of x <- tanh(w A x) at x = 0 is w A; the origin is stable while all its "
        "eigenvalues lie inside the unit circle",
    ),
)
def _pitchfork(answer):
    w = _number(answer, "the critical w")
    eig = np.linalg.eigvals(A_PITCHFORK)
    rho = float(np.max(np.abs(eig)))
    ref = 1.0 / rho
    if abs(w - ref) < 1e-4:
        return True, (
            f"w_c = {ref:.6f}: the origin loses stability when w times the leading eigenvalue "
            f"of A ({rho:.6f}) reaches 1"
        )
    if abs(w - rho) < 1e-4:
        return (
            False,
            "that is the leading eigenvalue of A itself; w_c is where w times it reaches 1",
        )
    if abs(w - 1.0 / float(np.min(np.abs(eig)))) < 1e-4:
        return (
            False,
            "that is where the smaller eigenvalue reaches 1; the origin is unstable before",
        )
    return False, f"w_c = {w:.6g} is too {'small' if w < ref else 'large'}"


@exercise(
    "04.3",
    "Feigenbaum's delta from computed period-doubling points",
    section="Period doubling: the logistic map",
    hints=(
        "δ_k = (r_k - r_{k-1}) / (r_{k+1} - r_k) converges to Feigenbaum's constant only as k "
        "grows: the estimate from r_1, r_2, r_3 is off by almost 2 %; use r_3, r_4, r_5",
    ),
)
def _delta(answer):
    from seqbook.experiments.attractors_chaos import R_KNOWN

    d = _number(answer, "delta")
    r = np.asarray(R_KNOWN)
    estimates = (r[1:-1] - r[:-2]) / (r[2:] - r[1:-1])  # from (r1..r3), (r2..r4), (r3..r5)
    ref = float(estimates[-1])
    if abs(d - ref) < 0.006:
        return True, f"δ = {d:.4f}, near Feigenbaum's constant 4.6692 (the limit as k grows)"
    for k, est in ((1, estimates[0]), (2, estimates[1])):
        if abs(d - est) < 0.006:
            return False, (
                f"δ = {d:.4f} is the estimate from r_{k}, r_{k + 1}, r_{k + 2}; the exercise asks "
                "for the one from the last three points, which is closer to the limit"
            )
    if abs(d - 1 / ref) < 0.01:
        return False, f"δ = {d:.4f} is below 1: the ratio is upside down"
    return False, f"δ = {d:.4f} is too {'small' if d < ref else 'large'} (within 0.006 is needed)"


@exercise(
    "04.4",
    "Your renormalised two-trajectory MLE of the logistic map at r = 3.8",
    section="The maximum Lyapunov exponent",
    hints=(
        "keep d0 small (1e-8) and reset y = x + d0 sign(y - x) after every step; skip a "
        "transient of a few hundred steps before you start the sum, and divide by the number "
        "of steps you summed",
    ),
)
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
    if abs(lam - ref) < 0.01:
        return True, f"your estimate {lam:.4f}; the orbit average of ln|f'| is {ref:.4f}"
    if abs(lam - math.log(2)) < 0.01:
        return False, "that is the exponent at r = 4 (ln 2); the exercise is at r = 3.8"
    if lam < 0:
        return False, f"{lam:.4f} is negative, but the logistic map is chaotic at r = 3.8"
    return False, f"{lam:.4f} is off by more than 0.01 (too {'small' if lam < ref else 'large'})"


_WHY_45 = {
    "a": "the number of weights is not the issue: a 2-D flow with any weights cannot be chaotic",
    "b": "in the plane a bounded orbit tends to a fixed point or a closed orbit "
    "(Poincaré-Bendixson), so chaos needs three dimensions for a flow",
    "c": "boundedness is needed for chaos, not against it",
    "d": "the Euler step is a faithful discretisation here; the reason lies in the flow",
}


@exercise(
    "04.5",
    "Why a two-unit CTRNN cannot be chaotic (a, b, c or d)",
    section="Chaos in a network of continuous-time units",
    hints=(
        "in how many dimensions can two orbits of a flow wind around each other without crossing?",
    ),
)
def _pb(answer):
    c = _choice(answer, "abcd")
    return c == "b", ("right: " if c == "b" else f"not {c}: ") + _WHY_45[c]


@exercise(
    "04.6",
    "Where the period-3 window of the logistic map opens",
    section="Period doubling: the logistic map",
    hints=(
        "call D.orbit_diagram on a fine grid of r in [3.82, 3.835] and find the first r at which "
        "a long orbit visits only three values",
    ),
)
def _period3(answer):
    r = _number(answer, "r")
    ref = 1 + math.sqrt(8)
    if abs(r - ref) < 0.0007:
        return (
            True,
            f"r = {r:.4f}; the window opens at 1 + sqrt(8) = {ref:.5f} (a tangent bifurcation)",
        )
    if abs(r - 3.83) < 1e-9:
        return (
            False,
            "3.83 is the rough place the chapter names; zoom in and give r to three decimals",
        )
    if not 3.82 <= r <= 3.835:
        return False, f"r = {r:.4f} lies outside the zoom window 3.82 <= r <= 3.835"
    return False, f"r = {r:.4f} is too {'small' if r < ref else 'large'} at three decimals"


_WHY_47 = {
    "a": "with two-way coupling the projection reading converges to the global exponent "
    "for every part: it cannot give + for one part and - for the other",
    "b": "the conditional exponent evolves only the subnetwork's perturbation, "
    "driven by the reference trajectory of the rest",
    "c": "they differ: compare the exponents the two readings print in section 6",
}


@exercise(
    "04.7",
    "Which MLE reading can tell a chaotic slow part from an entrained fast part",
    section="The MLE of a subnetwork: two readings of Tani (2014)",
    hints=("which reading lets a perturbation of one part leak into the other part and back?",),
)
def _reading(answer):
    c = _choice(answer, "abc")
    return c == "b", ("right: " if c == "b" else f"not {c}: ") + _WHY_47[c]


@exercise(
    "04.8",
    "Entropy rate of the logistic map at r = 4, in bits per step",
    section="Symbolic dynamics: from a chaotic orbit to transition probabilities",
    hints=(
        "D.entropy_rate(symbols, 8, base=2) on the symbol string A['symbols_r4'] (block entropy "
        "of length-8 words minus that of length-7 words)",
    ),
)
def _entropy(answer):
    h = _number(answer, "bits per step")
    if abs(h - 1.0) < 0.02:
        return (
            True,
            f"h = {h:.4f} bit; a fair coin gives 1 bit = ln 2 nats, the Lyapunov exponent (Pesin)",
        )
    if abs(h - math.log(2)) < 0.02:
        return False, f"h = {h:.4f} is in nats, not bits"
    if h > 1.0:
        return False, f"h = {h:.4f} bit is more than two symbols can carry per step"
    return False, f"h = {h:.4f} bit is too small (within 0.02 is needed)"
