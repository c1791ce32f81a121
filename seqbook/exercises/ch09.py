"""Checks for chapter 09: binding words and actions."""

from __future__ import annotations

import numpy as np

from seqbook.exercises import exercise, multiple_choice, number

#: exercise 09.2: one bound update of a linguistic PB unit
RHO_L_09_2, GRAD_PB_09_2, PB_B_09_2, LR_09_2, K_B_09_2 = 0.4, 0.2, 0.8, 0.1, 0.3
#: exercise 09.4: the adapter (dt, arm range and top rate of the default scene)
DT_09_4, ARM_LO_09_4, ARM_HI_09_4, ARM_MAX_09_4 = 0.05, -np.pi / 2, np.pi, 6.0
Y_ARM_09_4, PHI_09_4 = 0.30, 0.20  # predicted (scaled) and current (rad) arm angle
DEADBAND_09_4 = 0.05  # the servo's soft dead band d [rad]


def pb_grid_09_3() -> np.ndarray:
    """PB vectors (18, 2) of the 18 sentences (verb-major, nouns left, centre, right, red, blue,
    green): a made-up, deterministic grid with synonyms close together."""
    verb = np.repeat([0.2, 0.5, 0.8], 6)
    obj = np.tile([0.2, 0.5, 0.8, 0.24, 0.53, 0.77], 3)
    wobble = 0.01 * np.sin(np.arange(18))
    return np.stack([verb + wobble, obj], axis=1)


def _synonym_ratio(pb: np.ndarray) -> tuple[float, float, float]:
    verb = np.repeat(np.arange(3), 6)
    obj = np.tile([0, 1, 2, 0, 1, 2], 3)
    D = np.linalg.norm(pb[:, None] - pb[None], axis=-1)
    i, j = np.triu_indices(18, 1)
    same = verb[i] == verb[j]
    syn = same & (obj[i] == obj[j])
    other = same & (obj[i] != obj[j])
    all_other = ~(obj[i] == obj[j]) | ~same
    a, b = D[i[syn], j[syn]].mean(), D[i[other], j[other]].mean()
    return a / b, a, D[i[all_other], j[all_other]].mean()


def _n_params(n_x, n_h, n_c, n_pb, n_seq) -> int:
    return n_h * (n_x + n_c + n_pb) + n_h + (n_x + n_c) * n_h + (n_x + n_c) + n_seq * n_pb


@exercise(
    "09.1",
    "The trainable numbers of the two bound modules",
    section="Two modules and the binding",
    hints=(
        "the linguistic module is RNNPB(10, 50, 4, 6) with one PB vector per bound sentence (14); "
        "the behavioural module is RNNPB(26, 70, 4, 6) with one per sentence (18)",
        "each module: W_H reads inputs, context and PB; W_U writes inputs and context; two bias "
        "vectors; ρ has one row per training sequence",
    ),
)
def _params_check(answer):
    n = number(answer, "the number of trainable parameters of both modules")
    ling, beh = _n_params(10, 50, 4, 6, 14), _n_params(26, 70, 4, 6, 18)
    ref = ling + beh
    if n == ref:
        return True, f"{ref}: {ling} in the linguistic and {beh} in the behavioural module"
    if n == ref - 14 * 6 - 18 * 6:
        return False, "the PB values are learned too: count ρ, one row per sentence of each module"
    if n == ref - 14 * 6 + 18 * 6:
        return False, "the linguistic module has a PB row only for the 14 bound sentences"
    if n == ling or n == beh:
        return False, "that is one module; the question asks for both"
    if n == ref - (50 + 14 + 70 + 30):
        return False, "you left out the biases of the two layers"
    return False, "that count is " + ("too large" if n > ref else "too small")


@exercise(
    "09.2",
    "One bound update of a linguistic PB unit",
    section="Two modules and the binding",
    hints=(
        "the update is Δρ_L = −ε ∂E/∂ρ_L + k_b (p_B − p_L) with p_L = σ(ρ_L); the gradient is "
        "given with respect to p_L, so ∂E/∂ρ_L = ∂E/∂p_L · σ(ρ_L)(1 − σ(ρ_L))",
    ),
)
def _bound_step(answer):
    d = number(answer, "the change Δρ_L")
    p = 1.0 / (1.0 + np.exp(-RHO_L_09_2))
    own = -LR_09_2 * GRAD_PB_09_2 * p * (1 - p)
    pull = K_B_09_2 * (PB_B_09_2 - p)
    ref = own + pull
    if abs(d - ref) < 1e-6:
        return True, f"Δρ_L = {ref:.6f}: the pull ({pull:.4f}) outweighs the own error ({own:.4f})"
    if abs(d - pull) < 1e-6:
        return False, "that is the pull alone; the PB also follows its own prediction error"
    if abs(d - own) < 1e-6:
        return False, "that is the own error alone; add the pull toward the partner's PB"
    if abs(d - (own + K_B_09_2 * (PB_B_09_2 - RHO_L_09_2))) < 1e-6:
        return False, "the pull compares PB values p = σ(ρ), not ρ with p"
    if abs(d - (-LR_09_2 * GRAD_PB_09_2 + pull)) < 1e-6:
        return False, "the gradient is given with respect to p_L: the sigmoid's slope is missing"
    if abs(d - (own - pull)) < 1e-6:
        return False, "the sign of the pull: the PB moves toward the partner's"
    return False, "that change is " + ("too large" if d > ref else "too small")


@exercise(
    "09.3",
    "The synonym distance ratio of a PB grid",
    section="The PB grid",
    hints=(
        "pairs of sentences with the same verb: synonyms name the same object (left/red, "
        "centre/blue, right/green); divide their mean PB distance by the mean distance of the "
        "same-verb pairs that name different objects",
    ),
)
def _ratio(answer):
    r = number(answer, "the ratio")
    ref, syn, all_other = _synonym_ratio(pb_grid_09_3())
    if abs(r - ref) < 1e-4:
        return True, f"{ref:.4f}: synonyms lie {1 / ref:.0f} times closer than other objects"
    if abs(r - syn) < 1e-4:
        return False, "that is the synonyms' mean distance alone; divide it by the other pairs'"
    if abs(r - syn / all_other) < 1e-4:
        return False, "compare with same-verb pairs only (a different verb adds its own distance)"
    if abs(r - 1 / ref) < 1e-3:
        return False, "the ratio is upside down: synonyms' distance over the others'"
    return False, "that ratio is " + ("too large" if r > ref else "too small")


@exercise(
    "09.4",
    "The arm rate the adapter commands",
    section="Understanding a sentence: recognition, then action",
    hints=(
        "undo the scaling: φ̂ = lo + y (hi − lo) with the arm's range [−π/2, π]; the rate reaches "
        "φ̂ in one step of dt = 0.05 s, scaled by the dead band's e² / (e² + d²) with "
        "e = φ̂ − φ, and is clipped to ±6 rad/s",
    ),
)
def _arm_rate(answer):
    w = number(answer, "the arm rate [rad/s]")
    phi_hat = ARM_LO_09_4 + Y_ARM_09_4 * (ARM_HI_09_4 - ARM_LO_09_4)
    e = phi_hat - PHI_09_4
    raw = e / DT_09_4 * e**2 / (e**2 + DEADBAND_09_4**2)
    ref = float(np.clip(raw, -ARM_MAX_09_4, ARM_MAX_09_4))
    if abs(w - ref) < 1e-6:
        return True, f"{ref:.4f} rad/s: the prediction asks for {raw:.2f} rad/s, the motor's limit"
    if abs(w - raw) < 1e-6:
        return False, "the arm's motor has a top rate: clip the command"
    if abs(w - (Y_ARM_09_4 - PHI_09_4) / DT_09_4) < 1e-6:
        return False, "the prediction is scaled into [0, 1]: undo the scaling first"
    if abs(w - (phi_hat - PHI_09_4)) < 1e-6:
        return False, "that is an angle step; a rate divides it by the time step"
    return False, "that rate is " + ("too large" if w > ref else "too small")


_HELDOUT = {
    "a": "no: push is still bound with four nouns and red with two other verbs, so the grid can "
    "place push red; this is the paper's own held-out set",
    "b": "the word push never reaches the linguistic module: no PB reproduces a sentence with "
    "an untrained input word, and no bound pair tells where push behaviours lie",
    "c": "no: every verb and every object stays bound in many sentences",
    "d": "no: each of the four is held out alone, its synonym stays bound and pins its place",
}


@exercise(
    "09.5",
    "Which held-out set breaks the grid?",
    section="Sentences never bound to their actions",
    hints=(
        "for an unbound sentence to be understood, its verb and its noun must each take part in "
        "bound sentences: the grid is built from those",
    ),
)
def _which_set(answer):
    return multiple_choice(answer, _HELDOUT, "b")


_START = {
    "a": "no: the start unit is an input like any word; leaving it out of the loss does not "
    "change what the network reads",
    "b": "the next word after any word is never the start symbol, so its output has nothing to "
    "learn; weight 0 turns the 10 outputs into the paper's 9 without a second kind of network",
    "c": "no: the weights change the loss, not the network's sizes; the start unit's output is "
    "still computed, only never compared",
    "d": "no: PB regression uses the same loss, so it ignores the start unit's output as well",
}


@exercise(
    "09.6",
    "Why the start symbol's output is weighted 0",
    section="Two modules and the binding",
    hints=("what would the target of the start unit's output be, at any step?",),
)
def _start(answer):
    return multiple_choice(answer, _START, "b")
