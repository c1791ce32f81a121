"""Chapter 13: the models side by side — every model of the book on the common tasks.

No paper compares these models; this experiment is the book's own. Every model of
:data:`seqbook.compare.MODELS` (the self-organising memory of Araújo & Barreto 2002, the CTRNN,
the Jordan-type CTRNN of Tani et al. 2008, the RNNPB and the MTRNN of Tani 2014 — with plain
sigmoid I/O and with the Kohonen-coded I/O of Tani 2014, §II-B — and the gated network of
Droniou et al. 2014) learns every task of :mod:`seqbook.tasks.benchmarks` with the same budget,
and each (model, task) cell is measured the same way:

``generation_error``
    closed loop from the first state, each sequence given its identity the model's way (two
    laps of a closed sequence), through the task's world; mean squared error per component in
    units of the component's range. On the stochastic task (e), where a per-step error against
    one random path means nothing, it is instead the distance of the branch transitions that
    the model generates *beyond* the shown paths (steps L..2L of a free run) from the chain's
    (``seqbook.compare.metrics.transition_error``, 0 = the chain's statistics, 1 = never
    branches again).
``ambiguity_success``
    fraction of passes through an ambiguous state (the crossing, the shared state, the branch
    point) that left on the right branch (judged 2 steps later).
``noise_robustness``
    the generation error with sensor noise of standard deviation σ (in units of each
    component's range) for every σ of ``noise_sigmas``.
``fault_robustness``
    the generation error with 5 % and 20 % of the units dead (nets: outgoing weights cut;
    self-organising memory: neurons disabled), averaged over fault seeds.
``memory``
    the numbers the learned model holds (weights, initial states, PB; the memory's weights and
    lateral links).
``train_seconds``
    wall-clock time of learning (one pass for the memory, the epoch budget for the nets).
``recognition_accuracy``
    which training sequence an observed one is, by the model's own recognition (initial-state
    search, PB regression); observed: another human demonstration for the handwriting, noisy
    copies (σ = 0.02) otherwise.
``midway_start_error``
    the generation error when a run starts from the middle state after the same window of 3
    past states for every model (teacher forced into the nets from a neutral state; into the
    memory's delay line), over the rest of the sequence (one lap of a closed one).

Metrics are named ``<metric>[model][task]``. A cell that a model cannot represent holds the
string ``"cannot represent: <reason>"``; one that no model can be measured on (recognition with a
single sequence) holds ``"not applicable: <reason>"``. ``winners`` names the model with the lowest
generation error per task, ``left_out`` what the library does not offer yet.

Budget (``budget`` metric): every gradient model gets the same full-batch Adam epochs, step
size and training mix ratio, closed sequences over 2 laps, about 32 hidden units (CTRNN 32;
Jordan and RNNPB 16 hidden + 16 context; MTRNN 20 fast + 8 slow, plus the I/O units; the gated
net 12 + 12 + 12 units and 2 × 24 factors), 150 recognition steps. The gated network is
trained end to end like the others, not by the paper's four stages. The memory stores each
state in K = 3 neurons, depth D = 3.

Seeds: the cell of (model, task) uses seed ``spawn_seeds(seed, cells)[cell]`` for its initial
weights, noise and faults; the sweep runs through :func:`seqbook.parallel.sweep`.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from seqbook import compare, config
from seqbook.compare import metrics as M
from seqbook.experiments import OURS, Result
from seqbook.tasks import benchmarks

DESCRIPTION = (
    "Chapter 13: every model (self-organising memory, CTRNN, Jordan CTRNN, RNNPB, MTRNN, gated "
    "net) on the "
    "common tasks — ambiguity, shared states, branching, handwriting, stochastic branching, a "
    "robot in the loop (the book's own comparison)"
)

MODEL_NAMES: tuple[str, ...] = tuple(compare.MODELS)
TASK_NAMES: tuple[str, ...] = benchmarks.available()
MEASURES: tuple[str, ...] = (
    "generation_error",
    "ambiguity_success",
    "noise_robustness",
    "fault_robustness",
    "memory",
    "train_seconds",
    "recognition_accuracy",
    "midway_start_error",
)
#: what the library does not offer yet (name -> reason), reported in ``left_out``
LEFT_OUT: dict[str, str] = {}
FAULT_FRACTIONS = (0.05, 0.2)
RECOGNITION_NOISE = 0.02
WINDOW = 3
#: a "good" generation error (range units): about 3 % of the range per component, RMS
GOOD_ERROR = 1e-3
#: the stochastic claim's threshold on the transition error (chosen before the first run)
STOCHASTIC_MAX = 0.2

METRICS: tuple[str, ...] = tuple(
    f"{q}[{m}][{t}]" for q in MEASURES for m in MODEL_NAMES for t in TASK_NAMES
) + ("scale", "budget", "noise_sigmas", "fault_fractions", "winners", "left_out")
CLAIMS: tuple[str, ...] = (
    "crossing_context",
    "one_shot_fastest",
    "midway_window",
    "goal_by_intention",
    "recognition_handwriting",
    "stochastic_mtrnn",
    "redundancy_faults",
    "eight_in_the_world",
    "no_single_winner",
)


def key(measure: str, model: str, task: str) -> str:
    """The metric name ``<measure>[model][task]``."""
    return f"{measure}[{model}][{task}]"


def settings(scale: str) -> dict:
    """The sizes that change with the scale."""
    config.check_scale(scale)
    return {
        "epochs": config.by_scale(30, 2000, 20000, scale),
        "noise_sigmas": config.by_scale([0.03], [0.01, 0.03, 0.1], [0.005, 0.01, 0.03, 0.1], scale),
        "trials": config.by_scale(1, 4, 10, scale),
        "fault_seeds": config.by_scale(1, 4, 10, scale),
        "recognition_iterations": config.by_scale(20, 150, 300, scale),
    }


def _budget(cfg: dict) -> compare.Budget:
    return compare.Budget(
        epochs=cfg["epochs"], recognition_iterations=cfg["recognition_iterations"]
    )


def _n_gen(task, t0: int = 0) -> int:
    """Steps generated from step ``t0``: two laps of a closed sequence, the rest of an open one,
    twice the shown length for the stochastic task (its second half is judged)."""
    L = task.length
    if task.stochastic:
        return 2 * (L - 1) - t0
    if all(task.closed):
        return 2 * (L - 1) if t0 == 0 else L - 1
    return L - 1 - t0


def _error(task, gen, idx, t0: int = 0) -> float:
    """The task's error measure of generated paths (see the module docstring)."""
    if task.stochastic:
        beyond = (task.length - 1) - t0  # the first step never shown
        return M.transition_error(task, gen[:, beyond:])
    return float(np.mean(M.generation_error(task, gen, idx, t0)))


def _sensor(sigma: float, sp: np.ndarray, rng: np.random.Generator):
    sd = sigma * sp

    def sense(x):
        return x + sd * rng.standard_normal(x.shape)

    return sense


@cache
def _task(name: str) -> benchmarks.BenchmarkTask:
    """The task ``name``, built once per process (the arm's eight solves inverse kinematics)."""
    return benchmarks.make(name)


def cell(model: str, task: str, scale: str, seed: int) -> dict:
    """Every measure of one (model, task) cell; a dict of numbers, lists and strings, plus the
    generated paths (``"paths"``, (n_seq, T, d)) for the figures, and the cell's own ``seconds``
    (wall) and ``cpu_seconds`` (what ``benchmarks/paper_scale.py`` reads from a paper run's
    cache). One task of :func:`run`'s sweep."""
    with config.clocked() as clock:
        out = _measure(model, task, scale, seed)
    return {**out, **clock}


def _measure(model: str, task: str, scale: str, seed: int) -> dict:
    cfg = settings(scale)
    t = _task(task)
    rng = config.rng(seed)
    ad = compare.make(model, seed=seed, budget=_budget(cfg))
    out: dict = {"train_seconds": ad.learn(t), "memory": ad.memory()}
    idx = np.arange(t.n_seq)
    sp = M.span(t)
    n = _n_gen(t)
    gen = ad.generate(idx, n)
    out["paths"] = gen
    out["generation_error"] = _error(t, gen, idx)
    # ambiguity
    if t.stochastic:
        out["ambiguity_success"] = (
            "not applicable: the branch at the hub is drawn at random (see generation_error: "
            "the transition statistics)"
        )
    elif not t.ambiguous:
        out["ambiguity_success"] = (
            "not applicable: no state of this task recurs with another successor"
        )
    else:
        ok, checked = M.ambiguity_success(t, gen, idx)
        out["ambiguity_success"] = ok / checked
    # noise
    R = cfg["trials"]
    rows = np.repeat(idx, R)
    noisy = []
    for sigma in cfg["noise_sigmas"]:
        g = ad.generate(rows, n, sense=_sensor(sigma, sp, rng))
        noisy.append(_error(t, g, rows))
    out["noise_robustness"] = noisy
    # faults
    faults = []
    for frac in FAULT_FRACTIONS:
        errs = []
        for _ in range(cfg["fault_seeds"]):
            broken = ad.with_dead_units(frac, rng)
            errs.append(_error(t, broken.generate(idx, n), idx))
        faults.append(float(np.mean(errs)))
    out["fault_robustness"] = faults
    # recognition
    if t.n_seq < 2:
        out["recognition_accuracy"] = "not applicable: one sequence, nothing to tell apart"
    elif t.stochastic:
        out["recognition_accuracy"] = (
            "not applicable: the paths are samples of one process, not classes"
        )
    else:
        if t.test_sequences is not None:
            obs, labels = t.test_sequences, t.test_labels
        else:
            obs = np.repeat(t.sequences, R, axis=0)
            obs = obs + RECOGNITION_NOISE * sp * rng.standard_normal(obs.shape)
            labels = rows
        try:
            out["recognition_accuracy"] = float(np.mean(ad.recognise(obs) == labels))
        except compare.CannotRepresent as e:
            out["recognition_accuracy"] = f"cannot represent: {e}"
    # midway start
    t0 = (t.length - 1) // 2
    hist = t.sequences[:, t0 - WINDOW : t0]
    g = ad.generate(idx, _n_gen(t, t0), start=t.sequences[:, t0], history=hist)
    out["midway_start_error"] = _error(t, g, idx, t0)
    return out


def cell_seeds(seed: int = 0) -> dict[tuple[str, str], int]:
    """The seed of every (model, task) cell of :func:`run` (``spawn_seeds`` in table order)."""
    cells = [(m, t) for t in TASK_NAMES for m in MODEL_NAMES]
    return dict(zip(cells, config.spawn_seeds(seed, len(cells))))


def cell_tasks(scale: str, seed: int = 0) -> list[dict]:
    """The sweep's tasks of :func:`run` at ``scale``, one :func:`cell` call per (model, task) in
    table order (what a ``cache_dir`` holds)."""
    scale = config.check_scale(scale)
    return [{"model": m, "task": t, "scale": scale, "seed": s}
            for (m, t), s in cell_seeds(seed).items()]  # fmt: skip


def run_task(task: str, scale: str = "book", seed: int = 0) -> dict:
    """The metrics of one task's column for every model, as :func:`run` measures them (the
    same seeds), without the other tasks: ``{"<measure>[model][task]": value}``."""
    if task not in TASK_NAMES:
        raise ValueError(f"unknown task {task!r}: expected one of {list(TASK_NAMES)}")
    seeds = cell_seeds(seed)
    out = {}
    for m in MODEL_NAMES:
        o = cell(m, task, scale, seeds[(m, task)])
        out.update({key(q, m, task): o[q] for q in MEASURES})
    return out


def _winners(res: Result) -> dict:
    win = {}
    for t in TASK_NAMES:
        errs = {m: res.metrics[key("generation_error", m, t)] for m in MODEL_NAMES}
        win[t] = min(errs, key=errs.get)
    return win


def run(scale: str = "book", seed: int = 0, progress: bool = True, *, jobs: int = 1,
        scheduler=None, cache_dir=None) -> Result:  # fmt: skip
    """Fill the table (see the module docstring); ``jobs``, ``scheduler`` and ``cache_dir`` go
    to :func:`seqbook.parallel.sweep` (the results do not depend on them)."""
    from seqbook.parallel import sweep

    cfg = settings(scale)
    tasks = cell_tasks(scale, seed)
    cells = [(t["model"], t["task"]) for t in tasks]
    outs = sweep(
        cell, tasks, n_jobs=jobs, scheduler=scheduler, cache_dir=cache_dir, progress=progress,
        desc="comparison",
    )  # fmt: skip
    res = Result()
    for (m, t), o in zip(cells, outs):
        for q in MEASURES:
            res.metrics[key(q, m, t)] = o[q]
        res.arrays[f"paths[{m}][{t}]"] = np.asarray(o["paths"])
    b = _budget(cfg)
    res.metrics["scale"] = scale
    res.metrics["budget"] = {
        "epochs": b.epochs, "adam_lr": b.lr, "train_mix": b.mix, "laps": b.laps,
        "recognition_iterations": b.recognition_iterations, "recurrent_units": 32,
        "selforg_K": compare.adapters.SelfOrgAdapter.K,
        "selforg_depth": compare.adapters.SelfOrgAdapter.DEPTH,
    }  # fmt: skip
    res.metrics["noise_sigmas"] = list(cfg["noise_sigmas"])
    res.metrics["fault_fractions"] = list(FAULT_FRACTIONS)
    res.metrics["winners"] = _winners(res)
    res.metrics["left_out"] = dict(LEFT_OUT)
    _claims(res)
    return res


def _num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _claims(res: Result) -> None:
    m = res.metrics
    nets = [n for n in MODEL_NAMES if n != "selforg"]
    det = [t for t in TASK_NAMES if t not in benchmarks.STOCHASTIC]
    # 1. the crossing, in the plane and on the arm
    amb = {
        t: m[key("ambiguity_success", "selforg", t)] for t in ("figure_eight", "puma_figure_eight")
    }
    res.add_claim(
        "the self-organising memory takes the right branch at every crossing of the eight, in "
        "the plane and with the PUMA 560 in the loop",
        "right branch at the crossing (K = 5, 49 states)", amb,
        all(_num(v) and v == 1.0 for v in amb.values()),
        id="crossing_context", source="Araújo & Barreto 2002, §III-3, Fig. 8",
        criterion="ambiguity_success[selforg] = 1 on figure_eight and puma_figure_eight",
    )  # fmt: skip
    # 2. one-shot learning is fast
    ratio = min(
        min(m[key("train_seconds", n, t)] for n in nets) / max(m[key("train_seconds", "selforg", t)], 1e-9)
        for t in TASK_NAMES
    )  # fmt: skip
    res.add_claim(
        "one-shot storage is far faster than BPTT training, on every task",
        "~5 s vs ~1 h (720×)", round(ratio, 1), ratio >= 10,
        id="one_shot_fastest", source="Araújo & Barreto 2002, §III-2",
        criterion="min over tasks of (fastest net's train_seconds / selforg's) ≥ 10",
    )  # fmt: skip
    # 3. starting midway with the same window
    mid = {t: {n: m[key("midway_start_error", n, t)] for n in MODEL_NAMES} for t in det}
    res.add_claim(
        "given the same 3 past states, the memory resumes a sequence from its middle better "
        "than every recurrent net, on every deterministic task",
        "selforg resumes, the RNN does not", mid,
        all(v["selforg"] < min(v[n] for n in nets) for v in mid.values()),
        id="midway_window", source="Araújo & Barreto 2002, §II-E, §III-2",
        criterion="midway_start_error[selforg] < min over nets, on every task but (e)",
    )  # fmt: skip
    # 4. goals from intentions
    goal = {n: m[key("ambiguity_success", n, "goal_branching")] for n in MODEL_NAMES}
    res.add_claim(
        "every model, given its goal identity (initial state, PB, fixed context), takes the "
        "right branch after the common prefix",
        "the goal is set by the initial context", goal,
        all(v == 1.0 for v in goal.values()),
        id="goal_by_intention", source="Tani, Nishimoto & Paine 2008, exp. 1 (structure)",
        criterion="ambiguity_success[model][goal_branching] = 1 for every model",
    )  # fmt: skip
    # 5. recognition of another human stroke
    rec = {n: m[key("recognition_accuracy", n, "handwriting")] for n in ("jordan", "rnnpb")}
    res.add_claim(
        "another demonstration of each of the 10 handwritten shapes is recognised by "
        "initial-state search (Jordan CTRNN) and by PB regression (RNNPB)",
        "recognition by initial state / PB", rec,
        all(_num(v) and v >= 0.8 for v in rec.values()),
        id="recognition_handwriting", source="Tani et al. 2008, §5; Tani 2014, §III-A",
        criterion="recognition_accuracy ≥ 0.8 for jordan and rnnpb on handwriting",
    )  # fmt: skip
    # 6. stochastic branching
    sto = {n: m[key("generation_error", n, "stochastic_branching")] for n in MODEL_NAMES}
    res.add_claim(
        "the MTRNN continues the stochastic branching beyond the shown paths with the chain's "
        "transition probabilities, and better than the other models",
        "probabilistic transitions reproduced (slow context, chaos)", sto,
        bool(sto["mtrnn"] < STOCHASTIC_MAX and sto["mtrnn"] <= min(sto.values())),
        id="stochastic_mtrnn", source="Tani 2014, §III-D",
        criterion=f"transition error[mtrnn] < {STOCHASTIC_MAX} and the lowest of all models",
    )  # fmt: skip
    # 7. redundancy against faults
    f20 = {n: m[key("fault_robustness", n, "figure_eight")][1] for n in MODEL_NAMES}
    res.add_claim(
        "with 20 % of its units dead, the memory (K = 3 redundant winners) draws the eight "
        "better than every net with 20 % dead units",
        "graceful degradation with K", f20,
        bool(f20["selforg"] < min(f20[n] for n in nets)),
        id="redundancy_faults", source=OURS,
        criterion="fault_robustness[selforg][figure_eight] at 20 % < min over nets",
    )  # fmt: skip
    # 8. the plane and the world agree
    good = {
        n: (m[key("generation_error", n, "figure_eight")] < GOOD_ERROR,
            m[key("generation_error", n, "puma_figure_eight")] < GOOD_ERROR)
        for n in MODEL_NAMES
    }  # fmt: skip
    res.add_claim(
        "a model that draws the planar eight well also drives the PUMA 560 through its eight",
        "—", {n: list(v) for n, v in good.items()},
        all(b or not a for a, b in good.values()),
        id="eight_in_the_world", source=OURS,
        criterion=f"for every model: error(a) < {GOOD_ERROR} ⇒ error(f) < {GOOD_ERROR} "
        "(judged on the wrist position the arm reached)",
    )  # fmt: skip
    # 9. no model wins everything
    win = m["winners"]
    res.add_claim(
        "no model has the lowest generation error on every task",
        "—", win, len(set(win.values())) > 1,
        id="no_single_winner", source=OURS,
        criterion="the per-task winners of generation_error are not all one model",
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# reading the table (the chapter's sentences come from these, never from fixed text)
# ---------------------------------------------------------------------------------------------
#: measures where larger is better (the others: smaller is better)
HIGHER_IS_BETTER = frozenset({"ambiguity_success", "recognition_accuracy"})


def value(metrics: dict, measure: str, model: str, task: str):
    """The number a table cell ranks by: the last σ of ``noise_robustness``, the 20 % of
    ``fault_robustness``, the value itself otherwise; ``None`` for a marked cell."""
    v = metrics[key(measure, model, task)]
    if isinstance(v, str):
        return None
    if isinstance(v, (list, tuple)):
        return float(v[-1])
    return float(v)


def ranking(metrics: dict, measure: str, task: str) -> list[str]:
    """The models from best to worst on one measure of one task (marked cells left out)."""
    vals = {m: value(metrics, measure, m, task) for m in MODEL_NAMES}
    vals = {m: v for m, v in vals.items() if v is not None}
    sign = -1.0 if measure in HIGHER_IS_BETTER else 1.0
    return sorted(vals, key=lambda m: sign * vals[m])


def table_rows(metrics: dict, measure: str) -> tuple[list[str], list[list]]:
    """``(header, rows)`` of one measure: a row per task, a column per model; a marked cell
    shows its mark ("cannot represent", "not applicable") without the reason."""
    header = ["task"] + list(MODEL_NAMES)
    rows = []
    for t in TASK_NAMES:
        row = [t]
        for m in MODEL_NAMES:
            v = metrics[key(measure, m, t)]
            row.append(v.split(":")[0] if isinstance(v, str) else v)
        rows.append(row)
    return header, rows


def reasons(metrics: dict) -> dict[str, str]:
    """Every distinct reason of a marked cell -> the cells that carry it."""
    out: dict[str, list[str]] = {}
    for k, v in metrics.items():
        if "[" in k and isinstance(v, str):
            out.setdefault(v, []).append(k)
    return {r: ", ".join(ks) for r, ks in out.items()}


def verdicts(metrics: dict) -> list[str]:
    """One sentence per task naming, from the measurements, the best model on generation, on
    noise, on faults and on the midway start."""
    lines = []
    for t in TASK_NAMES:
        parts = []
        for q, what in (
            ("generation_error", "generation"),
            ("noise_robustness", f"noise σ = {metrics['noise_sigmas'][-1]:g}"),
            ("fault_robustness", f"{int(100 * FAULT_FRACTIONS[-1])} % dead units"),
            ("midway_start_error", "midway start"),
            ("recognition_accuracy", "recognition"),
        ):
            order = ranking(metrics, q, t)
            if order:
                best = order[0]
                parts.append(f"{what}: {best} ({value(metrics, q, best, t):.3g})")
        lines.append(f"{t}: " + "; ".join(parts))
    return lines
