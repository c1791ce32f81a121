"""Checks for chapter 10: a functional hierarchy from multiple timescales."""

from __future__ import annotations

import numpy as np

from seqbook.exercises import exercise, integer, multiple_choice, number

#: exercise 10.1: the unit counts of the chapter's MTRNN
N_VISION_10_1, N_PROPRIO_10_1, N_FAST_10_1, N_SLOW_10_1 = 36, 64, 30, 20

#: exercise 10.2: a 1-D map of three cells, a sensation and the temperature
PROTOTYPES_10_2 = np.array([[0.2, 0.4], [0.3, 0.5], [0.6, 0.5]])
X_10_2 = np.array([0.28, 0.46])
SIGMA_10_2 = 0.01

#: exercise 10.3: a unit's activity after its input is switched off at step 0
TAU_10_3 = 13.0


def trace_10_3() -> np.ndarray:
    """The potential of a leaky unit (Tani 2014, Eq. 3 with no input) from u = 1, 60 steps,
    with a little measurement noise (deterministic)."""
    t = np.arange(60)
    wobble = 0.004 * np.sin(1.7 * t)
    return (1.0 - 1.0 / TAU_10_3) ** t + wobble


#: exercise 10.4: how much of an error signal survives k steps back in a unit of time constant τ
TAU_10_4, STEPS_10_4 = 70.0, 50

#: exercise 10.6: the object's height above its start [m] in a generated run; amplitude 5 cm
HIGH_10_6, LOW_10_6 = 0.025, 0.01


def height_10_6() -> np.ndarray:
    """A made-up height trace (T = 240): three full lifts, one that stops short, a final lift."""
    t = np.arange(240)
    z = np.zeros(240)
    for start, amp in ((20, 0.05), (60, 0.048), (100, 0.052), (140, 0.018), (180, 0.05)):
        k = (t >= start) & (t < start + 24)
        z[k] += amp * np.sin(np.pi * (t[k] - start) / 24)
    return z


def _mtrnn_weights(nv, np_, nf, ns) -> int:
    """Allowed recurrent connections: within each I/O group, I/O <-> fast, fast, fast <-> slow,
    slow."""
    io = nv * nv + np_ * np_
    io_fast = 2 * (nv + np_) * nf
    return io + io_fast + nf * nf + 2 * nf * ns + ns * ns


@exercise(
    "10.1",
    "The recurrent weights an MTRNN may have",
    section="The MTRNN: three levels, three time constants",
    hints=(
        "the slow units touch neither I/O group, and the two I/O groups do not touch each "
        "other; every other pair of levels is connected both ways, and each level to itself",
        "add: vision↔vision, proprio↔proprio, (vision + proprio)↔fast in both directions, "
        "fast↔fast, fast↔slow in both directions, slow↔slow",
    ),
)
def _weights_check(answer):
    n = integer(answer, "the number of allowed entries of W")
    nv, np_, nf, ns = N_VISION_10_1, N_PROPRIO_10_1, N_FAST_10_1, N_SLOW_10_1
    ref = _mtrnn_weights(nv, np_, nf, ns)
    N = nv + np_ + nf + ns
    if n == ref:
        return True, f"{ref} of the {N * N} entries of a full {N} × {N} matrix"
    if n == N * N:
        return False, "that is a fully connected network: the levels are not all connected"
    if n == ref + 2 * (nv + np_) * ns:
        return False, "the slow units are not connected to the I/O units (either way)"
    if n == ref + 2 * nv * np_:
        return False, "vision and proprioception do not touch each other directly"
    if n == ref - (nv + np_) * nf or n == ref - nf * ns:
        return False, "connections between two levels run both ways: count each direction"
    return False, "that count is " + ("too large" if n > ref else "too small")


@exercise(
    "10.2",
    "A sensation as a softmax population code",
    section="Kohonen coding of vision and proprioception",
    hints=(
        "q_i = exp(−‖x − k_i‖² / σ) / Σ_j exp(−‖x − k_j‖² / σ); compute the three squared "
        "distances first",
    ),
)
def _code_check(answer):
    try:
        q = np.asarray(answer, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return False, "give the code as three numbers (one per cell)"
    if q.size != 3:
        return False, f"the map has 3 cells, so the code has 3 numbers; got {q.size}"
    d2 = ((PROTOTYPES_10_2 - X_10_2) ** 2).sum(-1)
    ref = np.exp(-d2 / SIGMA_10_2)
    ref /= ref.sum()
    if np.allclose(q, ref, atol=2e-3):
        return True, f"q = {np.round(ref, 3).tolist()}: most weight on the nearest cell"
    if not np.isclose(q.sum(), 1.0, atol=1e-3):
        return False, "a softmax code sums to 1 over the cells"
    d = np.sqrt(d2)
    alt = np.exp(-d / SIGMA_10_2)
    if np.allclose(q, alt / alt.sum(), atol=2e-3):
        return False, "the exponent uses the squared distance, not the distance"
    return False, "check the sign of the exponent and the division by σ"


@exercise(
    "10.3",
    "Measure a unit's time constant from its activity",
    section="Measuring timescales",
    hints=(
        "without input, Eq. 3 gives u_t = (1 − 1/τ)^t u_0: the potential falls to 1/e after "
        "about τ steps",
        "fit log u_t against t (the slope is log(1 − 1/τ)), or find where u first drops below 1/e",
    ),
)
def _tau_check(answer):
    tau = number(answer, "the time constant τ (steps)")
    if abs(tau - TAU_10_3) <= 1.0:
        return True, f"τ ≈ {TAU_10_3:g} steps: u falls by the factor 1 − 1/τ per step"
    if abs(1.0 / tau - TAU_10_3) < 1.0 or tau < 1:
        return False, "τ is a number of steps (> 1), not a rate"
    if abs(tau - TAU_10_3 * np.log(2)) <= 1.0:
        return False, "that is the half-life; τ is the time to fall to 1/e"
    return False, "τ is " + ("smaller" if tau > TAU_10_3 else "larger") + " than that"


@exercise(
    "10.4",
    "How far back a slow unit remembers its error",
    section="The MTRNN: three levels, three time constants",
    hints=(
        "by Eq. 7 a unit passes the share (1 − 1/τ) of its delta error one step back to "
        "itself; over k steps that is (1 − 1/τ)^k",
    ),
)
def _memory_check(answer):
    s = number(answer, "the surviving share")
    ref = (1.0 - 1.0 / TAU_10_4) ** STEPS_10_4
    if abs(s - ref) < 5e-3:
        fast = (1.0 - 1.0 / 5.0) ** STEPS_10_4
        return True, f"{ref:.3f}; a fast unit (τ = 5) keeps {fast:.1e} over the same 50 steps"
    if abs(s - np.exp(-STEPS_10_4 / TAU_10_4)) < 5e-3:
        return False, "close, but that is the continuous-time limit; Eq. 7 is a product of steps"
    if abs(s - (1.0 / TAU_10_4) ** STEPS_10_4) < 1e-6:
        return False, "1/τ is the share that is replaced each step, not the share kept"
    return False, "the share kept per step is 1 − 1/τ; raise it to the number of steps"


@exercise(
    "10.5",
    "Predict the τ-ratio sweep",
    section="The τ ratio decides the hierarchy",
    hints=(
        "a novel task may change only the slow units: it works if the fast units already hold "
        "the primitives in a reusable form, i.e. if the basic training separated them from "
        "their order",
    ),
)
def _sweep_check(answer):
    return multiple_choice(
        answer,
        {
            "a": "with equal time constants nothing forces the two levels apart, so the fast "
            "units also store the order of the primitives and cannot be reused",
            "b": "the basic tasks are learned about equally well at every ratio; the "
            "difference shows only when the primitives must be reused",
            "c": "a larger ratio makes the slow units slower, which is what lets them hold the "
            "order while the fast units hold the primitives",
            "d": "the fast units are frozen in the additional training; their time constant "
            "is the same (5) at every ratio",
        },
        "a",
    )


@exercise(
    "10.6",
    "Count the up–down primitives the world shows",
    section="The tasks, and how the world judges them",
    hints=(
        "a cycle counts when the height rises above the high threshold and then falls below "
        "the low one (a Schmitt trigger)",
        "a lift that never reaches the high threshold is not a primitive",
    ),
)
def _count_check(answer):
    n = integer(answer, "the number of up–down cycles")
    z = height_10_6()
    up, ref = False, 0
    for v in z:
        if not up and v > HIGH_10_6:
            up = True
        elif up and v < LOW_10_6:
            up, ref = False, ref + 1
    if n == ref:
        return True, f"{ref}: the fourth lift (1.8 cm) never reaches the high threshold"
    if n == ref + 1:
        return False, "one of the lifts does not reach the high threshold"
    return False, "count the rises above the high threshold that fall back below the low one"
