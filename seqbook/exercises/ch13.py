"""Checks for chapter 13: the models side by side."""

from __future__ import annotations

import numpy as np

from seqbook.exercises import count_check, exercise, integer, multiple_choice, number

_STATE: dict = {}


def use(result) -> None:
    """Give the checks the chapter's measurements: the Result of
    ``seqbook.experiments.comparison.run`` or the dict of ``comparison.run_task("figure_eight")``."""
    from seqbook.experiments import Result
    from seqbook.experiments import comparison as C

    metrics = result.metrics if isinstance(result, Result) else result
    need = [C.key("fault_robustness", m, "figure_eight") for m in C.MODEL_NAMES]
    if not isinstance(metrics, dict) or any(k not in metrics for k in need):
        raise TypeError(
            "use() expects the Result of seqbook.experiments.comparison.run(...) or the dict of "
            f"comparison.run_task('figure_eight', ...), got {type(result).__name__}"
        )
    _STATE["metrics"] = metrics


def _metrics():
    if "metrics" not in _STATE:
        raise ValueError(
            "the check reads the chapter's measurements: run the experiment cell, which calls "
            "ex13.use(result), first"
        )
    return _STATE["metrics"]


# --------------------------------------------------------------------------- 13.1
def _ctrnn_numbers(n_in, n_h, n_out, n_c0, n_seq) -> dict:
    return {
        "W": n_h * n_h,
        "W_in": n_h * n_in,
        "b": n_h,
        "W_out": n_out * n_h,
        "b_out": n_out,
        "c0": n_seq * n_c0,
    }


@exercise(
    "13.1",
    "The memory of the CTRNN on the goal-branching task",
    section="The budget",
    hints=(
        "the CTRNN of the comparison has 32 units, reads and predicts 2-D states, and learns an "
        "initial potential for 8 of its units for each of the 3 reaches; count W, W_in, the "
        "biases, the readout and c0",
    ),
)
def _memory_check(answer):
    n = integer(answer, "the number of stored numbers")
    p = _ctrnn_numbers(2, 32, 2, 8, 3)
    return count_check(
        n,
        p,
        f"{sum(p.values())}: W 1024, W_in 64, b 32, W_out 64, b_out 2 and c0 3 × 8 = 24",
        (
            (-p["c0"], "the learned initial states are stored numbers too: one row per reach"),
            (-p["b"] - p["b_out"], "you left out the biases of the units and of the readout"),
            (-p["c0"] + 8, "each of the 3 reaches has its own initial state"),
        ),
    )


# --------------------------------------------------------------------------- 13.2
@exercise(
    "13.2",
    "The transition error of a drawing that alternates the lobes",
    section="Stochastic branching",
    hints=(
        "estimate P̂ from the visits L, R, L, R, ...: after L always R, after R always L; then "
        "take half the sum of |P̂ − P| over each row and average the two rows",
    ),
)
def _tv_check(answer):
    from seqbook.tasks.benchmarks import LOBE_P

    e = number(answer, "the transition error")
    P = np.asarray(LOBE_P)
    P_hat = np.array([[0.0, 1.0], [1.0, 0.0]])
    rows = 0.5 * np.abs(P_hat - P).sum(axis=1)
    ref = float(rows.mean())
    if abs(e - ref) < 1e-6:
        return True, f"{ref:g}: row L is 0.5 from the chain, row R 0.25"
    if abs(e - 2 * ref) < 1e-6:
        return False, "the total-variation distance is half the sum of the absolute differences"
    if abs(e - rows.sum()) < 1e-6:
        return False, "average the rows, do not add them"
    if abs(e - rows[0]) < 1e-6 or abs(e - rows[1]) < 1e-6:
        return False, "that is one row; the error averages both branches"
    return False, "that is not the distance of the alternating chain from the task's chain"


# --------------------------------------------------------------------------- 13.3
@exercise(
    "13.3",
    "Which model breaks first under dead units?",
    section="Faults",
    hints=(
        "read fault_robustness[model][figure_eight]: its second number is the error with 20 % "
        "of the units dead; the model that breaks first has the largest",
    ),
)
def _fault_check(answer):
    from seqbook.experiments import comparison as C

    m = _metrics()
    if not isinstance(answer, str) or answer.strip() not in C.MODEL_NAMES:
        raise ValueError(f"answer with a model name, one of {list(C.MODEL_NAMES)}, got {answer!r}")
    f20 = {n: m[C.key("fault_robustness", n, "figure_eight")][1] for n in C.MODEL_NAMES}
    worst = max(f20, key=f20.get)
    name = answer.strip()
    if name == worst:
        return True, f"right: {name} reaches an error of {f20[name]:.3g} with 20 % dead units"
    if name == min(f20, key=f20.get):
        return (
            False,
            f"{name} is the most robust of all in these measurements, not the first to break",
        )
    return False, (
        f"{name}'s error with 20 % dead units is {f20[name]:.3g}; another model's is larger"
    )


# --------------------------------------------------------------------------- 13.4
_MC = {
    "13.4": {
        "a": "the RNNPB is not trained longer: every net has the same budget",
        "b": "the window of 3 states is the same for every model, and the RNNPB's context is "
        "no longer than the others'",
        "c": "the RNNPB holds its intention apart from its state: a midway start keeps the PB of "
        "the sequence, while the CTRNN, Jordan and MTRNN keep theirs in the initial state, which "
        "a run that starts in the middle does not have",
        "d": "the RNNPB does not see the past window at all",
    },
    "13.6": {
        "a": "the memory does store the hub; the crossing of the eight is such a state too",
        "b": "at the hub it sends the successor whose stored context matches the present delay "
        "line: the same context gives the same branch every time, and no probability of a "
        "branch is stored anywhere, so it can replay a fixed lobe pattern but never draw one",
        "c": "noise is not the reason: the error is measured on clean runs",
        "d": "its neurons are enough: N = 2 K × the stored states",
    },
}
_RIGHT = {"13.4": "c", "13.6": "b"}


@exercise(
    "13.4",
    "Why does the RNNPB resume a sequence from its middle better than the CTRNN?",
    section="Starting midway",
    hints=("ask where each model keeps which sequence it is running",),
)
def _mc4(answer):
    return multiple_choice(answer, _MC["13.4"], _RIGHT["13.4"])


# --------------------------------------------------------------------------- 13.5
@exercise(
    "13.5",
    "Add a model variant — an Elman network — to the comparison",
    section="Adding a model",
    hints=(
        "subclass seqbook.compare.NetAdapter with a name, a build(task, rng) that returns "
        "nn.CTRNN(task.dim, 32, task.dim, tau=1.0, n_seq=task.n_seq, c0_units=range(8), rng=rng) "
        "and a fault_units() that returns the hidden units; give the class as the answer",
    ),
)
def _variant_check(answer):
    from seqbook import compare, nn
    from seqbook.tasks import benchmarks

    if not (isinstance(answer, type) and issubclass(answer, compare.NetAdapter)):
        raise TypeError(f"answer with a subclass of seqbook.compare.NetAdapter, got {answer!r}")
    builtin = ("selforg", "ctrnn", "jordan", "rnnpb", "mtrnn", "mtrnn_som", "gated")
    if not answer.name or answer.name in builtin:
        return False, "give the variant a name of its own (the class attribute name)"
    task = benchmarks.goal_branching()
    a = answer(budget=compare.Budget(epochs=3, recognition_iterations=2))
    a.learn(task)
    model = a.model
    if not isinstance(model, nn.CTRNN):
        return (
            False,
            f"an Elman network is a CTRNN with τ = 1; build returned {type(model).__name__}",
        )
    if not np.all(model.tau == 1.0):
        return False, "an Elman network has no leak: every τ must be 1"
    if model.n_seq != task.n_seq or not model.c0_units.size:
        return False, "each sequence needs its own learned initial state (n_seq and c0_units)"
    gen = a.generate(np.arange(task.n_seq), 4)
    if gen.shape != (task.n_seq, 4, task.dim):
        return False, "the adapter does not generate one path per sequence"
    units = np.asarray(a.fault_units())
    if units.size != model.N:
        return False, "every hidden unit of the Elman network can die: fault_units is all of them"
    return True, "right: the variant learns, generates and can be broken like the others"


@exercise(
    "13.6",
    "Why can the memory not continue the stochastic branching?",
    section="Stochastic branching",
    hints=(
        "ask what the memory stores of a path that was shown once, and what comes after its end",
    ),
)
def _mc6(answer):
    return multiple_choice(answer, _MC["13.6"], _RIGHT["13.6"])
