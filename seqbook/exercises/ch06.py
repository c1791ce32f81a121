"""Checks for chapter 06 (behaviour primitives from competing experts).

Exercises 06.3 and 06.4 read the chapter's experiment result, handed over once with
:func:`use` (``ex06.use(result)``); the answers about the robot are judged from what the world
recorded, never from the network's prediction.
"""

from __future__ import annotations

import numpy as np

from seqbook.exercises import exercise, integer, multiple_choice, number

_STATE: dict = {}


def use(result) -> None:
    """Give the checks the chapter's experiment result."""
    from seqbook.experiments import Result

    if not isinstance(result, Result) or "final_gates" not in result.arrays:
        raise TypeError(
            "use() expects the Result of seqbook.experiments.tani2008_experts.run(...), got "
            f"{type(result).__name__}"
        )
    _STATE["result"] = result


def _result():
    if "result" not in _STATE:
        raise ValueError(
            "the checks need the chapter's experiment result: run the experiment cell, which "
            "calls ex06.use(result), first"
        )
    return _STATE["result"]


#: the errors of exercise 06.1
ERRORS_061 = np.array([0.0020, 0.0005, 0.0040, 0.0006])
SIGMA2_061 = 1e-4


@exercise(
    "06.1",
    "The gate opening of expert 1 for the errors ERRORS_061 with σ² = 1e-4",
    section="The gating mixture",
    hints=(
        "Eq. 7-8: s_i = −err_i / (2σ²), g_i = exp(s_i) / Σ_j exp(s_j); experts count from 0",
        "subtract the largest s_i before taking exp (the numbers are large), or use "
        "seqbook.nn.experts.gates_from_errors",
    ),
)
def _gate(answer):
    from seqbook.nn.experts import gates_from_errors

    v = number(answer, "a gate opening between 0 and 1")
    g = gates_from_errors(ERRORS_061, SIGMA2_061)
    if abs(v - g[1]) < 1e-3:
        return True, f"g_1 = {g[1]:.3f}: expert 3 (error 0.0006) keeps {g[3]:.3f}"
    if abs(v - g[0]) < 1e-3 or abs(v - g[3]) < 1e-3:
        return False, "that is another expert's gate: experts count from 0"
    if not 0 <= v <= 1:
        return False, "a gate opening lies between 0 and 1 (the gates sum to 1)"
    g_sigma = gates_from_errors(ERRORS_061, SIGMA2_061**0.5)
    if abs(v - g_sigma[1]) < 1e-3:
        return False, "σ² is already the variance: divide by 2σ², not by 2σ"
    return False, f"{v:.3f} is too {'large' if v > g[1] else 'small'}"


@exercise(
    "06.2",
    "The σ² at which the better of two experts (errors 0.001 and 0.002) gets a gate of 0.9",
    section="The gating mixture",
    hints=(
        "with two experts the softmax is a logistic function of the difference of the errors: "
        "g = 1 / (1 + exp(−Δ / (2σ²)))",
        "solve for σ²: Δ / (2σ²) = ln(0.9 / 0.1)",
    ),
)
def _sigma(answer):
    v = number(answer, "σ²")
    want = 0.001 / (2 * np.log(9.0))
    if v <= 0:
        return False, "σ² must be positive"
    if abs(v / want - 1) < 0.02:
        return True, f"σ² = {want:.3g}: a smaller σ² makes the same difference more decisive"
    if abs(v / (want**0.5) - 1) < 0.02:
        return False, "that is σ, not σ²"
    return False, f"with σ² = {v:.3g} the better expert's gate would be " + (
        f"{1 / (1 + np.exp(-0.001 / (2 * v))):.3f}, not 0.9"
    )


@exercise(
    "06.3",
    "How many experts does the trained robot use (dominant gate on ≥ 2 % of its steps)?",
    section="Primitives in the gates",
    hints=(
        "result.arrays['final_gates'] holds the gates of every generated run, shape "
        "(runs, steps, 16); take the argmax over the experts at every step",
        "count, per expert, the steps where it is the argmax, and keep those with at least 2 % "
        "of all steps",
    ),
)
def _active(answer):
    from seqbook.experiments.tani2008_experts import active_experts

    n = integer(answer, "a number of experts")
    want = active_experts(_result().arrays["final_gates"])
    if n == want:
        return True, f"{want} of 16 experts take turns; the others stay below threshold"
    if n == 16:
        return False, "every expert has some gate opening, but not every one is ever the largest"
    return False, f"{n} is too {'many' if n > want else 'few'}"


@exercise(
    "06.4",
    "Count the up–down cycles of the hands in the pantomime run from the world's record",
    section="Pantomime and frozen vision",
    hints=(
        "result.arrays['pantomime_hands'] is (steps, 2 hands, xyz); take the mean height of "
        "the two hands minus result.arrays['object_rest_z']",
        "count rises above 0.04 m followed by falls below 0.02 m "
        "(seqbook.robots.humanoid.count_cycles)",
    ),
)
def _cycles(answer):
    from seqbook.experiments import tani2008_experts as E
    from seqbook.robots.humanoid import count_cycles

    n = integer(answer, "a number of cycles")
    A = _result().arrays
    z = A["pantomime_hands"][..., 2].mean(axis=-1) - A["object_rest_z"]
    want = int(count_cycles(z, E.HAND_LOW, E.HAND_HIGH))
    if n == want:
        return True, f"{want} cycles (the paper's robot made 3); the object was out of reach"
    return False, f"{n} is not what the world recorded: check the thresholds and the reference"


_MC = {
    "06.5": {
        "a": "the gates can be predicted exactly; the errors cannot",
        "b": "the softmax makes the gates switch almost in jumps (winner takes all), while the "
        "errors change smoothly: a smooth sequence is easier for a slow CTRNN to learn",
        "c": "the errors need fewer output units than the gates",
        "d": "the lower level cannot read gates",
    },
    "06.6": {
        "a": "the higher level sends different gates when vision is frozen",
        "b": "the frozen world stops the robot's arms",
        "c": "vision and proprioception are learned together by each expert: the lift expert "
        "needs the head angles to move with the arms, and a constant vision input pins its "
        "dynamics at a fixed point",
        "d": "the pantomime run has more experts",
    },
    "06.7": {
        "a": "with fewer experts each one must hold more primitives, which interfere in its "
        "shared weights (the problem of chapter 05); the paper saw learning become unstable",
        "b": "fewer experts always learn better because each gets more data",
        "c": "the number of experts does not matter once σ² is tuned",
        "d": "fewer experts make the higher level slower",
    },
}
_RIGHT = {"06.5": "b", "06.6": "c", "06.7": "a"}


@exercise(
    "06.5",
    "Why does the higher level predict the experts' errors rather than their gates?",
    section="The slower higher level",
    hints=("compare how a gate and an error change over time around a switch",),
)
def _mc5(answer):
    return multiple_choice(answer, _MC["06.5"], _RIGHT["06.5"])


@exercise(
    "06.6",
    "Why does the lifting freeze when the vision input is held constant?",
    section="Pantomime and frozen vision",
    hints=("look at the gates of the two runs, then at what the lift expert reads",),
)
def _mc6(answer):
    return multiple_choice(answer, _MC["06.6"], _RIGHT["06.6"])


@exercise(
    "06.7",
    "What happens to learning when there are fewer experts than primitives?",
    section="Local versus distributed representations",
    hints=("recall chapter 05's capacity curve",),
)
def _mc7(answer):
    return multiple_choice(answer, _MC["06.7"], _RIGHT["06.7"])
