"""Checks for chapter 08: intentions as parametric bias."""

from __future__ import annotations

import numpy as np

from seqbook.exercises import count_check, exercise, number

#: exercise 08.2: one PB-regression step on ρ
RHO_08_2, GRAD_PB_08_2, LR_08_2 = 1.2, 0.3, 0.5
#: exercise 08.3: the cost of online PB regression
STEPS_08_3, WINDOW_08_3, PASSES_08_3 = 160, 30, 50
#: exercise 08.4: learned PBs and the nudge step
PB_LEARNED_08_4 = np.array([[0.25, 0.70], [0.75, 0.30]])
NUDGE_AT_08_4 = 40


def pb_path_08_4() -> np.ndarray:
    """The PB of a switching run (T = 100, 2): it stays near play 1's PB, then drifts toward
    play 2's after the nudge at step ``NUDGE_AT_08_4`` (a made-up, deterministic path)."""
    t = np.arange(100)
    s = 1.0 / (1.0 + np.exp(-(t - 63) / 4.0))  # the drift
    wobble = 0.02 * np.sin(t / 3.0)[:, None]
    return PB_LEARNED_08_4[0] + s[:, None] * (PB_LEARNED_08_4[1] - PB_LEARNED_08_4[0]) + wobble


#: exercise 08.6: a sphere hand's push off the ball's centre line (m, m/s)
R_SUM_08_6, DX_08_6, V_HAND_08_6 = 0.045, 0.006, 0.3

#: exercise 08.5: learned PBs, recognised PBs and their plays
PB_LEARNED_08_5 = np.array([[0.20, 0.30], [0.80, 0.60]])
PB_RECOGNISED_08_5 = np.array([[0.25, 0.28], [0.18, 0.36], [0.70, 0.62], [0.86, 0.55]])
PLAY_08_5 = np.array([0, 0, 1, 1])


def _n_params(n_x, n_h, n_c, n_pb, n_seq) -> dict:
    return {
        "W_H": n_h * (n_x + n_c + n_pb),
        "b_H": n_h,
        "W_U": (n_x + n_c) * n_h,
        "b_U": n_x + n_c,
        "rho": n_seq * n_pb,
    }


@exercise(
    "08.1",
    "The trainable numbers of RNNPB(11, 50, 70, 2) learning two plays",
    section="The RNNPB: a generative model with a parametric bias",
    hints=(
        "the hidden layer reads the 11 inputs, the 70 context units and the 2 PB units; the "
        "output layer writes the 11 predictions and the 70 next context values; count the "
        "biases, and one PB vector (ρ) per play",
    ),
)
def _n_params_check(answer):
    n = number(answer, "the number of trainable parameters")
    p = _n_params(11, 50, 70, 2, 2)
    return count_check(
        n,
        p,
        f"{sum(p.values())}: W_H {p['W_H']}, b_H 50, W_U {p['W_U']}, b_U 81 and ρ {p['rho']}",
        (
            (-p["rho"], "the PB values are learned too: count ρ, one vector per play"),
            (-p["b_H"] - p["b_U"], "you left out the biases of the two layers"),
            (-50 * 2, "the hidden layer also reads the PB units"),
            (-70 * 50, "the context units are both read (hidden layer) and written (output layer)"),
        ),
    )


@exercise(
    "08.2",
    "One step of PB regression on ρ",
    section="Recognition: regressing the PB from the prediction error",
    hints=("pb = σ(ρ), so ∂E/∂ρ = ∂E/∂pb · σ(ρ)(1 − σ(ρ)); the step is Δρ = −ε ∂E/∂ρ",),
)
def _rho_step(answer):
    d = number(answer, "the change Δρ")
    s = 1.0 / (1.0 + np.exp(-RHO_08_2))
    ref = -LR_08_2 * GRAD_PB_08_2 * s * (1 - s)
    if abs(d - ref) < 1e-6:
        return True, f"Δρ = {ref:.6f}: the sigmoid's slope σ(1 − σ) = {s * (1 - s):.4f} shrinks it"
    if abs(d + ref) < 1e-6:
        return False, "the sign: the step goes down the gradient"
    if abs(d + LR_08_2 * GRAD_PB_08_2) < 1e-6 or abs(d - LR_08_2 * GRAD_PB_08_2) < 1e-6:
        return (
            False,
            "the gradient is given with respect to pb, not ρ: the sigmoid's slope is missing",
        )
    return False, "that step is " + ("too large" if abs(d) > abs(ref) else "too small")


@exercise(
    "08.3",
    "Forward steps of online PB regression in one run",
    section="Online recognition over a sliding window",
    hints=(
        "at step t the window holds min(t, W) transitions (none at t = 0); each of the P passes "
        "runs the network forward over every transition of the window once",
    ),
)
def _online_cost(answer):
    n = number(answer, "the number of forward steps in the passes")
    T, W, P = STEPS_08_3, WINDOW_08_3, PASSES_08_3
    ref = P * sum(min(t, W) for t in range(T))
    if n == ref:
        return True, f"{ref} forward steps (and as many backward) for {T} robot steps"
    if n == P * W * T:
        return False, "at the start the window is not yet full: early steps have fewer transitions"
    if n == P * W * (T - 1):
        return False, "the window fills up only gradually: count min(t, W) at each step"
    if n == W * T or n == sum(min(t, W) for t in range(T)):
        return False, "each step runs P passes over the window, not one"
    return False, "that count is " + ("too large" if n > ref else "too small")


@exercise(
    "08.4",
    "The switching delay of a PB path",
    section="The switch: a nudge of the ball changes the intention",
    hints=(
        "the delay counts steps from the nudge to the first step at which the PB lies nearer "
        "(Euclidean distance) to play 2's learned PB than to play 1's",
    ),
)
def _delay(answer):
    d = number(answer, "the delay in steps")
    pb = pb_path_08_4()
    dist = np.linalg.norm(pb[:, None, :] - PB_LEARNED_08_4[None], axis=-1)
    nearer = np.flatnonzero(dist[NUDGE_AT_08_4:, 1] < dist[NUDGE_AT_08_4:, 0])
    ref = int(nearer[0])
    if d == ref:
        return True, f"{ref} steps after the nudge the PB is nearer play 2's"
    if d == ref + NUDGE_AT_08_4:
        return False, "that is the step of the switch counted from the start, not from the nudge"
    if abs(d - ref) == 1:
        return False, "one step off: the nudge's step itself counts as delay 0"
    return False, "that delay is " + ("too long" if d > ref else "too short")


@exercise(
    "08.5",
    "The separation of two learned PBs",
    section="Recognition: regressing the PB from the prediction error",
    hints=(
        "separation = ‖pb₁ − pb₂‖ divided by the mean distance of each recognised PB from the "
        "learned PB of its own play",
    ),
)
def _separation(answer):
    s = number(answer, "the separation ratio")
    L, R, p = PB_LEARNED_08_5, PB_RECOGNISED_08_5, PLAY_08_5
    dist = np.linalg.norm(L[0] - L[1])
    ref = dist / np.mean(np.linalg.norm(R - L[p], axis=1))
    if abs(s - ref) < 1e-4:
        return True, f"{ref:.4f}: the plays' PBs lie {ref:.1f} spreads apart"
    if abs(s - dist / np.mean(np.linalg.norm(R - L[1 - p], axis=1))) < 1e-4:
        return False, "each recognised PB is compared with its own play's learned PB"
    if abs(s - dist) < 1e-4:
        return False, "that is the distance alone; divide it by the spread"
    if abs(s - dist / np.mean(np.std(R, axis=0))) < 1e-4:
        return False, "the spread is the mean distance from the learned PB, not a std of all PBs"
    return False, "that ratio is " + ("too large" if s > ref else "too small")


@exercise(
    "08.6",
    "The sideways share of a push by a sphere hand",
    section="Can the tutor's own commands roll the ball?",
    hints=(
        "the contact normal points from the hand centre to the ball centre: n = (dx, dy) / r "
        "with dy = √(r² − dx²); the ball takes the hand's speed along n, v_n = v · n_y, so its "
        "velocity is v_n · n",
    ),
)
def _sideways(answer):
    vx = number(answer, "the ball's sideways speed v_x [m/s]")
    r, dx, v = R_SUM_08_6, DX_08_6, V_HAND_08_6
    dy = np.sqrt(r**2 - dx**2)
    ref = v * (dy / r) * (dx / r)
    if abs(vx - ref) < 1e-5:
        vy = v * (dy / r) ** 2
        return True, (
            f"v_x = {ref:.4f} m/s beside v_y = {vy:.3f} m/s: over a 12 cm roll the ball drifts "
            f"{100 * 0.12 * ref / vy:.1f} cm sideways, past the other hand's centre; a palm "
            "pushes along y only"
        )
    if abs(vx + ref) < 1e-5:
        return False, "the sign: the ball is pushed away from the hand, toward its own offset"
    if abs(vx - v * dx / r) < 1e-5:
        return False, "the ball takes the hand's speed along the normal only, v · n_y, not all of v"
    if abs(vx) < 1e-9:
        return False, "that is a palm's push; a sphere hand pushes along the line of the centres"
    return False, "that speed is " + ("too large" if abs(vx) > ref else "too small")
