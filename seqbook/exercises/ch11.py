"""Checks for chapter 11: spontaneity from chaos."""

from __future__ import annotations

import numpy as np

from seqbook.exercises import exercise, multiple_choice, number

_STATE: dict = {}

#: exercise 11.3: the hand-made MLE (conditional reading, slow units)
TRANSIENT_11_3, STEPS_11_3, RENORM_11_3, D0_11_3 = 500, 6000, 10, 1e-8
#: exercise 11.4: the place sequence behind the made-up vision trace
PLACES_11_4 = "LRCRLCRLRCLCRLRCRLC"


def use(result) -> None:
    """Give the checks the chapter's experiment result (its first trained network)."""
    from seqbook.experiments import Result

    if not isinstance(result, Result) or "model_meta" not in result.arrays:
        raise TypeError(
            "use() expects the Result of seqbook.experiments.tani2014_chaos.run(...), got "
            f"{type(result).__name__}"
        )
    _STATE["result"] = result
    _STATE.pop("mle", None)


def _model():
    if "result" not in _STATE:
        raise ValueError(
            "the check needs the chapter's trained network: run the experiment cell, which calls "
            "seqbook.exercises.ch11.use(result)"
        )
    from seqbook.experiments.tani2014_chaos import trained_model

    return trained_model(_STATE["result"])


def start_state_11_3(model) -> np.ndarray:
    """The start of exercise 11.3: the learned initial potentials of training sequence 0, (N,)."""
    return np.asarray(model.initial_state(index=[0]).u)[0]


def _library_mle() -> dict:
    """The library's estimates for exercise 11.3 (both readings), computed once per result."""
    if "mle" not in _STATE:
        from seqbook.config import rng
        from seqbook.dynamics import network_mle

        model = _model()
        x0 = start_state_11_3(model)[None]
        kw = dict(steps=TRANSIENT_11_3 + STEPS_11_3, transient=TRANSIENT_11_3, x0=x0,
                  renorm_every=RENORM_11_3, d0=D0_11_3, rng=rng(0))  # fmt: skip
        _STATE["mle"] = {
            m: float(network_mle(model, "slow", method=m, **kw).exponents[0])
            for m in ("conditional", "projection")
        }
    return _STATE["mle"]


def vision_trace_11_4() -> np.ndarray:
    """A made-up generated vision trace (T, 2): the gaze rests at the places of ``PLACES_11_4``
    for 40 steps each and travels 12 steps between them (passing the centre on the way from
    left to right), with a little wobble."""
    from seqbook.tasks.markov import place_sensation

    c = place_sensation()
    idx = ["LCR".index(p) for p in PLACES_11_4]
    parts = []
    for a, b in zip(idx[:-1], idx[1:]):
        parts.append(np.repeat(c[a][None], 40, axis=0))
        s = np.linspace(0.0, 1.0, 12)[:, None]
        parts.append((1 - s) * c[a] + s * c[b])
    parts.append(np.repeat(c[idx[-1]][None], 40, axis=0))
    v = np.concatenate(parts)
    t = np.arange(len(v))
    return v + 0.004 * np.stack([np.sin(t / 5.0), np.cos(t / 7.0)], axis=1)


@exercise(
    "11.1",
    "The entropy rate of the 25 % chain, in bits per transition",
    section="The tutor: a Markov chain over three places",
    hints=(
        "h = Σ_i π_i H(row i): the entropy of each row of P, weighted by how often the chain is "
        "in that state (its stationary distribution π = π P), in bits (log base 2)",
    ),
)
def _entropy(answer):
    from seqbook.tasks.markov import TUTORED

    h = number(answer, "the entropy rate in bits")
    c = TUTORED["p25"]
    ref = c.entropy_rate(base=2)
    if abs(h - ref) < 1e-4:
        return True, f"h = {ref:.4f} bits: less than the 1 bit of the 50 % chain"
    if abs(h - c.entropy_rate()) < 1e-4:
        return False, "that is in nats (natural log); the exercise asks for bits"
    pi = c.stationary()
    if abs(h - float(-(pi * np.log2(pi)).sum())) < 1e-4:
        return False, (
            "that is the entropy of where the object lies (of π); the rate asks how uncertain "
            "the next place is given the current one"
        )
    right_row = c.P[2][c.P[2] > 0]
    if abs(h - float(-(right_row * np.log2(right_row)).sum())) < 1e-4:
        return False, "that is the entropy of the right place's row only; average over all rows"
    if abs(h - 1.0) < 1e-4:
        return False, "that is the 50 % chain's rate; one row of this chain is not a fair coin"
    return False, "that rate is " + ("too large" if h > ref else "too small")


@exercise(
    "11.2",
    "How often the 12.5 % chain leaves the object on the left",
    section="The tutor: a Markov chain over three places",
    hints=("solve π = π P with Σ π = 1 (the left eigenvector of P for eigenvalue 1)",),
)
def _stationary(answer):
    from seqbook.tasks.markov import TUTORED

    p = number(answer, "the stationary probability of 'left'")
    pi = TUTORED["p12"].stationary()
    if abs(p - pi[0]) < 1e-4:
        return True, f"π = {np.round(pi, 4).tolist()} (left, centre, right)"
    if abs(p - 1 / 3) < 1e-4:
        return False, "1/3 holds for the 50 % chain only; the 12.5 % chain is not symmetric"
    if any(abs(p - q) < 1e-4 for q in pi[1:]):
        return False, "that is the share of another place (the states are left, centre, right)"
    return False, "that share is " + ("too large" if p > pi[0] else "too small")


@exercise(
    "11.3",
    "The slow network's MLE of the chapter's trained network, by hand (conditional reading)",
    section="The Lyapunov exponent of a subnetwork, by hand",
    hints=(
        "follow two copies with cl = model.closed_loop_map(): the reference u and u + δ with δ "
        "nonzero on the slow units only; after each step copy the reference's fast and I/O "
        "units into the perturbed copy; every 10 steps add ln(|δ_slow| / d0) and rescale δ to d0",
        "divide the sum of the logs by the number of measured steps (not the number of "
        "renormalisations)",
    ),
)
def _mle(answer):
    lam = number(answer, "the exponent λ per step")
    ref = _library_mle()
    c, p = ref["conditional"], ref["projection"]
    tol = 0.05 * abs(c) + 2e-4
    if abs(lam - c) <= tol:
        return True, (
            f"λ_slow = {c:+.6f} per step (the library: network_mle, method='conditional'); "
            f"the projection reading gives {p:+.6f}"
        )
    if abs(p - c) > 2 * tol and abs(lam - p) <= 0.05 * abs(p) + 2e-4:
        return False, (
            "that is the projection reading: the perturbed copy's fast and I/O units must follow "
            "the reference's, not evolve on their own"
        )
    if abs(lam - RENORM_11_3 * c) <= RENORM_11_3 * tol:
        return False, "that is per renormalisation interval; divide by the steps, not the intervals"
    if abs(lam - STEPS_11_3 * c) <= STEPS_11_3 * tol:
        return False, "that is the summed log growth; divide it by the number of measured steps"
    if np.sign(lam) != np.sign(c):
        return False, "the sign is wrong: check which distance is in the numerator of the log"
    return False, "that exponent is " + ("too large" if lam > c else "too small")


@exercise(
    "11.4",
    "P(right → centre) read off a vision trace",
    section="Reading transitions off the generated vision",
    hints=(
        "a place counts only where the gaze rests on it (seqbook.tasks.markov.places_from_vision "
        "with its default min_dwell); a carry from left to right passes the centre without "
        "stopping there",
    ),
)
def _read(answer):
    from seqbook.tasks.markov import places_from_vision

    p = number(answer, "the probability P(right → centre)")
    v = vision_trace_11_4()
    seq = places_from_vision(v)[0]
    right = seq[:-1] == 2
    ref = float(np.mean(seq[1:][right] == 1))
    if abs(p - ref) < 1e-9:
        return (
            True,
            f"{int(right.sum())} departures from the right, {ref:.3f} of them to the centre",
        )
    hasty = places_from_vision(v, min_dwell=1)[0]
    r2 = hasty[:-1] == 2
    if r2.any() and abs(p - float(np.mean(hasty[1:][r2] == 1))) < 1e-9:
        return False, "a centre passed in a carry between left and right was counted as a visit"
    if abs(p - float(np.mean(seq[:-1][seq[1:] == 1] == 2))) < 1e-9:
        return False, "that is P(right | arriving at the centre): condition on leaving the right"
    return False, "that probability is " + ("too large" if p > ref else "too small")


_MC = {
    "11.5": {
        "a": "the projection reading measures the subnetwork's own instability — no: it lets "
        "the perturbation spread through the whole network first",
        "b": "a perturbation of either level spreads to the other through the two-way coupling, "
        "so the separation measured on either part grows at the whole network's rate",
        "c": "τ does not scale the exponent away: both readings are per step of the same map",
        "d": "the projection reading is no less precise; it answers a different question",
    },
    "11.6": {
        "a": "a noise-driven model can be tuned to the same transition probabilities",
        "b": "a deterministic network started twice from the same state makes the same choices "
        "again; a network driven by injected noise does not",
        "c": "the entropy rate of a chaotic orbit's symbols can equal that of a random chain",
        "d": "injected noise gives aperiodic sequences too",
    },
}
_RIGHT = {"11.5": "b", "11.6": "b"}


@exercise(
    "11.5",
    "Why does only the conditional reading tell the slow level from the fast one?",
    section="Two readings of the subnetwork exponent",
    hints=("perturb only the fast units and let the whole network run: where does it go?",),
)
def _mc5(answer):
    return multiple_choice(answer, _MC["11.5"], _RIGHT["11.5"])


@exercise(
    "11.6",
    "Which observation tells deterministic chaos from injected randomness?",
    section="Chaos or noise?",
    hints=("which of the four could a hidden Markov model with a random number generator match?",),
)
def _mc6(answer):
    return multiple_choice(answer, _MC["11.6"], _RIGHT["11.6"])
