"""Checks for chapter 12: a repertoire of actions from gated networks (Droniou et al. 2014)."""

from __future__ import annotations

import numpy as np

from seqbook.exercises import exercise, integer, multiple_choice, number

#: exercise 12.1: the memory rate of the paper
ALPHA_12_1 = 0.02
#: exercise 12.2: the mean of the Poisson delay (ms)
LAMBDA_12_2 = 10.0
#: exercise 12.3: Table I sizes of the upper gated net
N_M_12_3, N_A_12_3, N_F_12_3, N_G_12_3 = 100, 10, 1000, 100
#: exercise 12.4: an angle never shown in training
THETA_12_4 = 3 * np.pi / 8


def path_12_5() -> tuple[np.ndarray, np.ndarray]:
    """A generated stroke (drawn at uneven speed) and a template, both (n, 2) in metres.

    The stroke is a straight 6 cm line from the origin, sampled densely at its start; the
    template is the same line 5 mm to its right.
    """
    s = np.linspace(0.0, 1.0, 40) ** 2  # slow start: dense samples near the origin
    stroke = np.stack([np.zeros_like(s), 0.06 * s], axis=1)
    u = np.linspace(0.0, 1.0, 7)
    template = np.stack([np.full_like(u, 0.005), 0.06 * u], axis=1)
    return stroke, template


@exercise(
    "12.1",
    "The half-life of the memory trace",
    section="3. The memory trace",
    hints=(
        "unroll m_t = (1 − α) m_{t−1} + α ξ_t: the input of k steps ago enters with weight "
        "α (1 − α)^k; solve (1 − α)^k = 1/2 for k, exactly",
    ),
)
def _half_life(answer):
    k = number(answer, "the number of steps k")
    ref = np.log(0.5) / np.log(1.0 - ALPHA_12_1)
    if abs(k - ref) < 0.02:
        return True, (
            f"{ref:.2f} steps ({10 * ref:.0f} ms at 100 Hz): the trace forgets half of a "
            "position in about a third of a second, shorter than a digit"
        )
    if abs(k - 1.0 / ALPHA_12_1) < 0.02:
        return False, "that is the time constant 1/α (a fall to 1/e), not to one half"
    if abs(k - np.log(2.0) / ALPHA_12_1) < 0.02:
        return False, "that is the continuous-time approximation ln 2 / α; use (1 − α)^k exactly"
    return False, "that is " + ("too long" if k > ref else "too short")


@exercise(
    "12.2",
    "The spread of the control delay",
    section="5. Writing under noise",
    hints=(
        "η ~ Poisson(λ) has mean λ and variance λ; the delay is 0.001 η seconds, i.e. η "
        "milliseconds",
    ),
)
def _delay_std(answer):
    s = number(answer, "the standard deviation of the delay in ms")
    ref = np.sqrt(LAMBDA_12_2)
    if abs(s - ref) < 1e-3:
        return True, f"{ref:.3f} ms: a third of the mean 10 ms step, from step to step"
    if abs(s - LAMBDA_12_2) < 1e-3:
        return False, "that is the variance (or the mean); the spread is its square root"
    if abs(s - ref / 1000) < 1e-6:
        return False, "the answer is asked in milliseconds, not seconds"
    return False, "that is " + ("too large" if s > ref else "too small")


@exercise(
    "12.3",
    "The weights of the upper gated net",
    section="2. Gated connections",
    hints=(
        "g = σ(W_g1 ((W_m m) ∗ (W_a a))): W_m maps m (100) to the 1000 factors, W_a maps a (10) "
        "to the same factors, W_g1 maps the factors to g (100); count the three matrices",
    ),
)
def _upper_weights(answer):
    n = integer(answer, "the number of weights")
    ref = N_F_12_3 * (N_M_12_3 + N_A_12_3) + N_G_12_3 * N_F_12_3
    if n == ref:
        full = N_M_12_3 * N_A_12_3 * N_G_12_3
        return True, (
            f"{ref} weights — more than the {full} of the full three-way tensor m × a → g: "
            "with 1000 factors the factorisation buys flexibility, not fewer weights; for the "
            "lower net (100 factors) it saves a factor 33"
        )
    if n == N_M_12_3 * N_A_12_3 * N_G_12_3:
        return False, "that is the unfactored three-way tensor; count the three factor matrices"
    if n == N_F_12_3 * N_M_12_3 + N_G_12_3 * N_F_12_3:
        return False, "the action code a has its own projection W_a onto the factors"
    if n == N_F_12_3 * (N_M_12_3 + N_A_12_3):
        return False, "W_g1, from the factors to g, is part of the upper net too"
    return False, "that count is " + ("too large" if n > ref else "too small")


@exercise(
    "12.4",
    "The rotation units of an unseen angle",
    section="7. Rotation as a parameter",
    hints=("the two units are ½(1 + cos Θ) and ½(1 + sin Θ), in this order, Θ in radians",),
)
def _rotation_units(answer):
    a = np.asarray(answer, dtype=float).ravel()
    if a.shape != (2,):
        raise ValueError(f"expected two numbers (the two rotation units), got shape {a.shape}")
    th = THETA_12_4
    ref = np.array([0.5 * (1 + np.cos(th)), 0.5 * (1 + np.sin(th))])
    if np.allclose(a, ref, atol=1e-4):
        return True, "right: both units stay in (0, 1) and move smoothly with Θ"
    if np.allclose(a, ref[::-1], atol=1e-4):
        return False, "the order: the cosine unit comes first"
    if np.allclose(a, [np.cos(th), np.sin(th)], atol=1e-4):
        return False, "the units are shifted and halved into [0, 1]: ½(1 + ·)"
    if np.allclose(a, [0.5 * (1 + np.cos(67.5)), 0.5 * (1 + np.sin(67.5))], atol=1e-4):
        return False, "Θ = 3π/8 is in radians (67.5° was taken as 67.5 rad)"
    return False, "those are not the two rotation units of Θ = 3π/8"


@exercise(
    "12.5",
    "A shape error by hand",
    section="5. Writing under noise",
    hints=(
        "resample both paths to the same number of points equally spaced along their length "
        "(seqbook.analysis.templates.resample), then average the distances of corresponding "
        "points; the answer is in cm",
    ),
)
def _shape_error(answer):
    e = number(answer, "the shape error in cm")
    stroke, template = path_12_5()
    ref = 0.5  # two straight 6 cm lines 5 mm apart: every resampled pair is 5 mm apart
    if abs(e - ref) < 1e-3:
        return True, (
            "0.5 cm: after resampling by arc length the uneven speed of the stroke no longer "
            "counts, only its shape and place"
        )
    n = min(len(stroke), len(template))
    raw = 100 * np.linalg.norm(stroke[:n] - template[:n], axis=1).mean()
    if abs(e - raw) < 1e-3:
        return False, "corresponding points must be equally spaced along each path: resample first"
    if abs(e - ref / 100) < 1e-5:
        return False, "the answer is asked in cm, not metres"
    return False, "that is " + ("too large" if e > ref else "too small")


_MC_12_6 = {
    "a": "the crossing of an 8 is passed twice, in two directions: at one position x the "
    "network must command two velocities, and only the trace m (where the pen has been) tells "
    "the two passes apart",
    "b": "saturation does not depend on where the pen has been; the network without memory "
    "has the same sigmoids",
    "c": "the 8 of the Hershey font is written in one stroke, without a pen lift",
    "d": "the action code a is the same on both passes of the crossing: it cannot tell them apart",
}


@exercise(
    "12.6",
    "Why the memory matters at a crossing",
    section="6. Without the memory",
    hints=("compare what the network reads on the first and on the second pass of the crossing",),
)
def _crossing(answer):
    return multiple_choice(answer, _MC_12_6, "a")
