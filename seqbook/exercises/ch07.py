"""Checks for chapter 07 (evolving a hierarchy).

Exercises 07.3 and 07.4 act with the chapter's evolved champion in the maze; the chapter hands
its experiment result over once with :func:`use` (``ex07.use(result)``). Answers are judged by
what the robot does in the maze (the numpy twin), never by a number read off a figure.
"""

from __future__ import annotations

import numpy as np

from seqbook.exercises import exercise, integer, multiple_choice

_STATE: dict = {}


def use(result) -> None:
    """Give the checks the chapter's experiment result (its champion genome)."""
    from seqbook.experiments import Result

    if not isinstance(result, Result) or "champion_genome" not in result.arrays:
        raise TypeError(
            "use() expects the Result of seqbook.experiments.paine2005_evolution.run(...), got "
            f"{type(result).__name__}"
        )
    _STATE["result"] = result


def _champion():
    if "result" not in _STATE:
        raise ValueError(
            "the checks need the chapter's evolved champion: run the experiment cell, which calls "
            "ex07.use(result), first"
        )
    from seqbook.evolve import NetworkGenome

    res = _STATE["result"]
    return NetworkGenome("bottleneck", n_states=res.metrics["n_states"]), res.arrays[
        "champion_genome"
    ][None]


def _maze():
    """The numpy twin of the maze the chapter's result was evolved in (``"plain"`` for a result
    from before the maze was recorded)."""
    from seqbook.experiments.paine2005_evolution import maze_of

    return maze_of(_STATE["result"].metrics.get("maze", "plain"))


def _pair(answer, what: str) -> np.ndarray:
    a = np.asarray(answer, dtype=float)
    if a.shape != (2,):
        raise ValueError(f"expected {what}: two activations, shape (2,), got shape {a.shape}")
    if not np.all(np.isfinite(a)) or np.any((a <= 0) | (a >= 1)):
        raise ValueError(f"expected {what} strictly between 0 and 1, got {a.tolist()}")
    return a


def target_goal() -> str | None:
    """The goal of exercise 07.4: the champion's reached goal that the fewest task-neuron
    starts of the map lead to (the hardest to hit); None when no start of the map reaches a
    goal (a champion of a few generations, as at ``quick`` scale, may crash on every route)."""
    res = _STATE.get("result")
    if res is None:
        _champion()
    m = res.arrays["tn_map"]
    names, counts = np.unique(m[m != ""], return_counts=True)
    if names.size == 0:
        return None
    return str(names[np.argmin(counts)])


# ---------------------------------------------------------------------------------------------
@exercise(
    "07.1",
    "How many genes does a genome of the bottleneck network have?",
    section="The genome",
    hints=(
        "count the allowed recurrent connections (layout.mask.sum()), the allowed sensor "
        "connections (layout.mask_in.sum()), one bias and one τ per neuron, and two "
        "activations per task-neuron initial state (8 states)",
    ),
)
def _genes(answer):
    from seqbook.robots.controllers import bottleneck_layout

    n = integer(answer, "the number of genes")
    lay = bottleneck_layout()
    want = int(lay.mask.sum() + lay.mask_in.sum() + 2 * lay.n_neurons + 8 * 2)
    if n == want:
        return True, f"{n} genes: weights allowed by the masks, biases, τ and 8 task states"
    full = 11 * 11 + 11 * 8 + 2 * 11 + 8 * 2
    if n == full:
        return False, "that counts every possible connection: the masks forbid some of them"
    if n == want - 16:
        return False, "the genome also holds the task neurons' initial states"
    if n == want - 11:
        return False, "every neuron has its own evolved time constant"
    return False, f"{n} is too {'large' if n > want else 'small'}"


def _rise(rate: float) -> float:
    from seqbook.experiments.paine2005_evolution import evolve_run

    out = evolve_run("bottleneck", 3, 6, 10, n_states=8, mutation_rate=rate)
    return float(out["best_fitness"][-1] - out["best_fitness"][0])


@exercise(
    "07.2",
    "Mutation rate vs progress: the rise of the best fitness over 6 generations with mutation "
    "off and on",
    section="The genetic algorithm",
    hints=(
        "run E.evolve_run('bottleneck', 3, 6, 10, mutation_rate=r) for r = 0 and r = 0.2 and "
        "take best_fitness[-1] - best_fitness[0] of each; answer (rise_off, rise_on)",
    ),
)
def _mutation(answer):
    a = np.asarray(answer, dtype=float)
    if a.shape != (2,) or not np.all(np.isfinite(a)):
        raise ValueError(f"expected two numbers (rise with mutation off, on), got {answer!r}")
    off, on = _rise(0.0), _rise(0.2)
    if abs(a[0] - off) > 1e-9:
        if a[0] != 0:
            return False, (
                "with mutation off no new genome ever appears: selection only copies the "
                "first generation, so think about what that does to the best fitness"
            )
        return False, "the first number is not what the run with mutation off gives"
    if abs(a[1] - on) > 1e-9:
        return False, "the second number is not what the run with mutation_rate = 0.2 gives"
    return True, f"right: off {off:g} (selection alone cannot improve), on {on:.3g}"


@exercise(
    "07.3",
    "Clamp the bottleneck neurons so that the champion turns right at the first junction",
    section="Clamping the bottleneck",
    hints=(
        "read the clamp map: pick (a5, a6) inside a region marked R",
        "result.arrays['clamp_map'][i, j] is the outcome for a5 = clamp_grid[i], a6 = clamp_grid[j]",
    ),
)
def _clamp(answer):
    from seqbook.evolve import run_episodes

    a = _pair(answer, "bottleneck activations (a5, a6)")
    gm, g = _champion()
    n_steps = _STATE["result"].metrics["n_steps"]
    c = gm.controllers(g, task_a0=gm.decode(g)["task_a0"][:, :1])
    c.clamp("bottleneck", a)
    first = run_episodes(c, n_steps, maze=_maze()).first[0]
    if first == "R":
        return True, f"clamped at {np.round(a, 3).tolist()} the robot turned right"
    if first == "L":
        return False, "from these clamped values the robot turned left at the first junction"
    return False, "from these clamped values the robot entered neither branch (a collision)"


@exercise(
    "07.4",
    "Find a task-neuron initial state from which the champion reaches the goal ex07.target_goal()",
    section="The task-neuron map",
    hints=(
        "find the cells of result.arrays['tn_map'] that hold the target goal; the axes are "
        "result.arrays['tn_grid'] (row: first task neuron, column: second)",
    ),
)
def _tn(answer):
    from seqbook.evolve import run_episodes

    a = _pair(answer, "task-neuron initial activations")
    gm, g = _champion()
    want = target_goal()
    if want is None:
        return False, (
            "this run's champion reaches no goal from any start of its task-neuron map (too few "
            "generations: every route ends at a wall), so there is no target; run the chapter at "
            "book scale"
        )
    got = run_episodes(gm.controllers(g, task_a0=a[None, None]),
                       _STATE["result"].metrics["n_steps"], maze=_maze()).goals[0]  # fmt: skip
    if got == want:
        return True, f"from {np.round(a, 3).tolist()} the robot reached {want}"
    if got is None:
        return False, "from this start the robot reached no goal"
    same = sum(x == y for x, y in zip(got, want))
    return False, f"the robot reached another goal; {same} of its 3 turns agree with the target's"


_MC = {
    "07.5": {
        "a": "the bottleneck does not change the time step; every neuron is integrated with "
        "the same dt",
        "b": "the lower neurons must follow the walls step by step, and only they see the "
        "sensors; the upper neurons hear the world only through two bottleneck neurons, so "
        "they can keep a slow plan that fast sensory changes do not overwrite — evolution is "
        "free to make them slow without spoiling the wall following",
        "c": "the masks set the time constants; τ is not evolved in the bottleneck network",
        "d": "slow neurons are cheaper to simulate, and the GA favours cheap networks",
    },
    "07.6": {
        "a": "the cut robot still reaches the same goals, so the lower level was not needed",
        "b": "the upper neurons were frozen by the cut",
        "c": "the upper level's activity is generated by its own recurrent dynamics from the "
        "task-neuron initial state: it unfolds the plan top-down, and what the lower level "
        "feeds back through the bottleneck changes it little",
        "d": "the correlation is high because the upper neurons do not change at all during "
        "an episode",
    },
}
_RIGHT = {"07.5": "b", "07.6": "c"}


def _mc(ex_id, answer):
    return multiple_choice(answer, _MC[ex_id], _RIGHT[ex_id])


@exercise(
    "07.5",
    "Why can a bottleneck let the levels of a network evolve different time scales?",
    section="Time constants",
    hints=("ask which neurons must react to a wall within a few steps, and which need not",),
)
def _mc5(answer):
    return _mc("07.5", answer)


@exercise(
    "07.6",
    "What does a high correlation of the upper activity with the lower → bottleneck links cut "
    "mean?",
    section="Cutting the bottom-up links",
    hints=("where does the upper level's activity come from when it hears nothing from below?",),
)
def _mc6(answer):
    return _mc("07.6", answer)


@exercise(
    "07.7",
    "A robot without memory and with one constant code per task state enters every junction "
    "in exactly the same pose: which goals can it reach, over all its task states?",
    section="A maze that needs a plan",
    hints=(
        "with no memory, what the robot does at a junction depends only on what it senses there "
        "and on its code",
        "answer with a collection of goal names, e.g. {'LLL', 'LRL'}",
    ),
)
def _memoryless(answer):
    from seqbook.robots.mobile import TURN_STRINGS

    if isinstance(answer, str) or not hasattr(answer, "__iter__"):
        raise ValueError(f"expected a collection of goal names such as {{'LLL'}}, got {answer!r}")
    got = {str(a).upper() for a in answer}
    bad = got - set(TURN_STRINGS)
    if bad:
        raise ValueError(f"not goal names: {sorted(bad)}; goals are {', '.join(TURN_STRINGS)}")
    right = {"LLL", "RRR"}
    if got == right:
        return True, (
            "right: the same pose and the same code give the same turn at every junction, so "
            "one code yields LLL or RRR; a maze that holds a reactive robot to these two goals "
            "asks for a plan"
        )
    mixed = sorted(got - right)
    if mixed:
        return False, (
            f"{', '.join(mixed)} would need the robot to turn one way at one junction and the "
            "other way at the next, from the same pose with the same code"
        )
    return False, "different task states carry different codes: can two codes turn differently?"
