"""Tani 2014, §III-D and appendix (after Namikawa, Nishimoto & Tani 2011): spontaneity from chaos.

The humanoid is tutored without pause to carry an object between three places (left, centre,
right) in an order drawn from a Markov chain (``seqbook.tasks.markov``): from each place the
object goes to one of the other two with probability 50 %; variants lower P(right → centre) to
25 % and 12.5 %. Nothing in the sensation marks where one action ends. An MTRNN (the landed
``seqbook.nn.MTRNN``) with 30 slow units (τ = 100) and 30 fast units (τ = 20) learns the
sensation; its I/O layer is **chapter 10's Kohonen-map coding** (``seqbook.loop.coding``:
the 2 head angles through a 6 × 6 map and the 8 arm joints through an 8 × 8 map, softmax
output groups at τ_io = 2) — not the paper's 16 gated modules × 10 units; the book has one
I/O coding for its MTRNN chapters. What is run, per trained network:

1. **Motor imagery**: the closed loop (the network's prediction is its next input, no world),
   from the learned initial state of every training sequence, for ``imagery_transitions`` × 85
   steps. The transitions are read off the *generated vision*: the decoded head pan
   (``seqbook.tasks.markov.places_from_vision``: a place counts when the gaze rests on it for at
   least 15 steps).
2. **Reproduced probabilities** (Fig. 15): P(right → centre) of the generated transitions, one
   network per tutored chain (50, 25, 12.5 %); ``repro_prob_*`` are the means over the
   ``n_networks`` networks of each chain.
3. **Aperiodicity**: a generated transition sequence is periodic when one period explains at
   least 95 % of it (``seqbook.analysis.periodicity.is_periodic``), *stalled* when it makes
   fewer than ``MIN_VISITS`` visits; ``aperiodic_fraction`` counts the sequences that are
   neither (50 % chain).
4. **Subnetwork MLE** in both readings of the appendix (``seqbook.dynamics.network_mle``, the
   metric names of chapter 04's ``attractors_chaos``): ``projection`` (perturb and evolve the
   whole network, measure on the subnetwork) and ``conditional`` (perturb only the subnetwork,
   drive the rest by the reference orbit). Random initial states (learned ones plus N(0, 1)
   noise); a network's MLE is the mean over its samples; ``*_mean`` averages the networks,
   ``*_fraction_positive`` is the share of networks with a positive MLE (the paper's 94 % / 0 %).
5. **τ_s sweep**: networks with τ_s = 50 and 20 (τ_f = 20) trained on the 50 % data; their
   conditional slow MLE is ``mle_slow_tau50`` / ``mle_slow_tau20``.
6. **Lesion**: the slow units' potentials held at the values they have after ``LESION_AT``
   steps of imagery (activations constant, as the paper's "forced to a constant value");
   ``lesion_periodic`` is the fraction of lesioned imagery runs whose transitions are periodic
   (a stalled run, which stops carrying, does not count; ``lesion_stalled_fraction`` counts
   those).
7. **Symbolic dynamics**: ``symbolic_entropy_rate`` is the entropy rate (bits per transition,
   ``h = H(next | now)`` of the pooled transition counts) of the generated transitions of the
   50 % networks, against the tutor's chain (1 bit).

Our choices (the papers give none or we depart from them): the I/O coding (above); Adam
training with the closed-loop mix ``mix`` (the network's prediction makes up that share of its
input while training, so that closed-loop imagery stays on the learned manifold); learned
initial potentials of all 30 slow units; the training length (``settings``); the visit reading
(15 steps within a quarter of the pan distance between places); MLE transient and lengths
per scale. At ``book`` scale the data are shortened: 3 networks per condition, each trained
700 epochs on 6 sequences × 6 transitions (≈ 525 steps each, 85 steps per transition), 100
transitions of imagery per run, MLE from 20 samples × 20 000 steps (``settings``); ``paper``
is the paper's 24 sequences × 20 transitions (≈ 2500 steps each: ``speed = 2/3``), 100
networks per condition, 100 MLE samples × 100 000 steps, 300 transitions of imagery.
"""

from __future__ import annotations

import functools
import json
import time

import numpy as np

from seqbook import config
from seqbook._checks import check_int
from seqbook.analysis.periodicity import is_periodic
from seqbook.dynamics import network_mle
from seqbook.experiments import OURS, Result
from seqbook.loop.coding import SOMCoding
from seqbook.nn import MTRNN, Adam, Batch, fit
from seqbook.tasks.markov import (
    TUTORED,
    markov_tutoring,
    place_labels,
    places_from_vision,
)

SOURCE = "Tani 2014, §III-D"
DESCRIPTION = (
    "Tani 2014 §III-D (Namikawa et al. 2011): stochastic action transitions from chaos in an "
    "MTRNN's slow network; MLE in both readings, τ_s sweep, lesion"
)
#: the tutored chains: name -> P(right -> centre)
CONDITIONS: dict[str, float] = {"50": 0.5, "25": 0.25, "12": 0.125}
#: the paper's numbers (§III-D)
PAPER = {
    "mle_slow": 0.000533,
    "mle_fast": -0.007424,
    "positive_slow": 0.94,
    "positive_fast": 0.0,
    "mle_slow_tau50": -0.000068,
    "mle_slow_tau20": -0.005069,
}
TAU_FAST = 20.0
TAU_SLOW = 100.0
TAU_SWEEP = (50.0, 20.0)
#: steps per transition at speed 1 (for the imagery length)
STEPS_PER_TRANSITION = 85
#: fewer visits than this in an imagery run: stalled (our choice)
MIN_VISITS = 6
#: a period must explain this share of a transition sequence (our choice)
PERIODIC_FRACTION = 0.95
#: steps of intact imagery before the slow units are held (our choice)
LESION_AT = 500
#: criteria decided before measuring
REPRO_TOL = 0.15
APERIODIC_MIN = 0.9
LESION_MIN = 0.9
ENTROPY_TOL = 0.2  # bits per transition

METRICS: tuple[str, ...] = (
    "repro_prob_50",
    "repro_prob_25",
    "repro_prob_12",
    "aperiodic_fraction",
    *(
        f"subnet_{m}_{p}_{s}"
        for m in ("projection", "conditional")
        for p in ("slow", "fast")
        for s in ("mean", "fraction_positive")
    ),
    "mle_slow_tau50",
    "mle_slow_tau20",
    "lesion_periodic",
    "symbolic_entropy_rate",
    # supporting numbers
    "n_networks",
    "tutored_entropy_rate",
    "repro_prob_50_networks",
    "repro_prob_25_networks",
    "repro_prob_12_networks",
    "tutored_prob_50",
    "tutored_prob_25",
    "tutored_prob_12",
    "mle_fast_tau50",
    "mle_fast_tau20",
    "stalled_fraction",
    "lesion_stalled_fraction",
    "chaos_entropy_correlation",
    "n_networks_correlated",
    "transitions_per_run",
    "train_loss",
    "steps_per_sequence",
    "seconds",
    "seconds_per_network",
)

CLAIMS: tuple[str, ...] = (
    "repro_50",
    "repro_25",
    "repro_12",
    "repro_order",
    "aperiodic",
    "conditional_separates",
    "slow_chaotic",
    "fast_stable",
    "projection_same",
    "tau_lowers_mle",
    "tau_mle_negative",
    "lesion_periodic",
    "lesion_stops_switching",
    "entropy_rate",
    "chaos_goes_with_switching",
)


def settings(scale: str) -> dict:
    """Sizes per scale (``book``: shortened data, stated in the module docstring)."""
    scale = config.check_scale(scale)
    common = {"lr": 0.003, "mix": 0.5, "som_epochs": 40}
    return {
        "quick": dict(common, n_networks=1, n_sequences=3, n_transitions=3, speed=1.0,
                      epochs=20, imagery_transitions=12, mle_samples=4, mle_steps=1500,
                      mle_transient=200, fig_steps=400),
        "book": dict(common, n_networks=3, n_sequences=6, n_transitions=6, speed=1.0,
                     epochs=700, imagery_transitions=100, mle_samples=20, mle_steps=20_000,
                     mle_transient=1000, fig_steps=1500),
        "paper": dict(common, n_networks=100, n_sequences=24, n_transitions=20, speed=2 / 3,
                      epochs=5000, imagery_transitions=300, mle_samples=100, mle_steps=100_000,
                      mle_transient=1000, fig_steps=2500),
    }[scale]  # fmt: skip


# ---------------------------------------------------------------------------------------------
# data, training, imagery
# ---------------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=4)
def tutoring_data(condition: str, seed: int, n_sequences: int, n_transitions: int, speed: float,
                  som_epochs: int = 40):  # fmt: skip
    """The tutored sequences of one chain and their Kohonen-map coding (cached per process).

    Returns ``(demos, coding)``: a ``MarkovDemos`` and a ``SOMCoding`` fitted on its steps.
    """
    if condition not in CONDITIONS:
        raise ValueError(f"condition must be one of {tuple(CONDITIONS)}, got {condition!r}")
    r = config.rng(seed)
    demos = markov_tutoring(TUTORED[f"p{condition}"], n_sequences, n_transitions, r, speed=speed)
    coding = SOMCoding.fit(demos.sense[demos.mask], rng=r, n_epochs=som_epochs)
    return demos, coding


def training_batch(demos, coding: SOMCoding) -> Batch:
    """Next-step prediction of the code, masked after each sequence's end."""
    X = coding.encode(demos.sense)  # (B, T, 100)
    return Batch(X[:, :-1], X[:, 1:], demos.mask[:, 1:].astype(float), None)


def make_network(coding: SOMCoding, n_sequences: int, *, tau_slow: float, seed: int,
                 dtype=np.float32) -> MTRNN:  # fmt: skip
    """The MTRNN of §III-D: 30 slow (τ_s), 30 fast (τ = 20), the coding's softmax groups (τ = 2);
    learned initial potentials on all slow units (our choice). Trained in float32 (our choice:
    twice as fast); analysed in float64 (``as_float64``)."""
    return MTRNN(coding.out_groups, n_fast=30, n_slow=30, tau_io=2.0, tau_fast=TAU_FAST,
                 tau_slow=tau_slow, n_seq=n_sequences, c0_units="slow", dtype=dtype,
                 rng=config.rng(seed))  # fmt: skip


def as_float64(model: MTRNN) -> MTRNN:
    """A float64 copy of a trained model: a separation of 1e-8 (the MLE's) survives in it."""
    arrays, meta = model.to_checkpoint()
    meta = dict(meta, config=dict(meta["config"], dtype="float64"))
    return type(model).from_checkpoint(arrays, meta)


def imagery(model: MTRNN, coding: SOMCoding, u0: np.ndarray, steps: int, *, x0=None,
            hold_slow_at: int | None = None, record_units: bool = False) -> dict:  # fmt: skip
    """Closed-loop motor imagery: the prediction is the next input, no world.

    One Python loop over time, batched over the rows of ``u0`` (B, N); the map is
    ``model.closed_loop_map().step`` (the one the Lyapunov exponents analyse).

    Parameters
    ----------
    u0 : ndarray, shape (B, N)
        Initial potentials (e.g. ``model.initial_state(index=...).u``, the learned ones).
    x0 : ndarray, shape (B, n_code), optional
        The first input (a training sequence's first code, as in training); without it the
        loop starts from the prediction of ``u0``.
    hold_slow_at : int, optional
        The lesion: from this step on the slow units' potentials stay at their values then.
    record_units : bool
        Also keep the fast and slow activations and the decoded proprioception.

    Returns
    -------
    dict
        ``vision`` (B, steps, 2): decoded head pan and tilt; with ``record_units`` also
        ``proprio`` (B, steps, 8), ``fast``, ``slow`` (B, steps, 30).
    """
    u0 = np.asarray(u0, dtype=float)
    if u0.ndim != 2 or u0.shape[1] != model.N:
        raise ValueError(f"u0 must have shape (B, {model.N}) (potentials), got {u0.shape}")
    steps = check_int("steps", steps)
    if x0 is not None and np.shape(x0) != (u0.shape[0], model.n_in):
        raise ValueError(
            f"x0 must have shape ({u0.shape[0]}, {model.n_in}) (codes), got {np.shape(x0)}"
        )
    cl = model.closed_loop_map()
    g = model.groups()
    vis, fast, slow = g["vision"], g["fast"], g["slow"]
    protos = coding.vision.prototypes
    B = u0.shape[0]
    out = {"vision": np.empty((B, steps, 2))}
    if record_units:
        out["proprio"] = np.empty((B, steps, 8))
        out["fast"] = np.empty((B, steps, fast.size))
        out["slow"] = np.empty((B, steps, slow.size))
    u = np.array(u0, dtype=float)
    held = None
    for t in range(steps):
        if t == 0 and x0 is not None:
            # Tani 2014, Eq. 3 with the sensed first input, as in training
            u = np.asarray(model.step(x0, model.initial_state(context=u))[1].u)
        else:
            u = cl.step(u)
        if hold_slow_at is not None and t >= hold_slow_at:
            if held is None:
                held = u[:, slow].copy()
            u[:, slow] = held
        z = u[:, vis]
        e = np.exp(z - z.max(axis=1, keepdims=True))
        out["vision"][:, t] = (e / e.sum(axis=1, keepdims=True)) @ protos
        if record_units:
            a = 1.0 / (1.0 + np.exp(-u[:, np.r_[fast, slow]]))
            out["fast"][:, t], out["slow"][:, t] = a[:, : fast.size], a[:, fast.size :]
            out["proprio"][:, t] = coding.decode(_softmax_groups(u, model))[:, 2:]
    if not np.all(np.isfinite(out["vision"])):
        raise FloatingPointError("motor imagery diverged (non-finite vision)")
    return out


def _softmax_groups(u: np.ndarray, model: MTRNN) -> np.ndarray:
    """The I/O activations (softmax per output group) of potentials u (B, N)."""
    g = model.groups()
    parts = []
    for name, _, _ in model.out_groups:
        z = u[:, g[name]]
        e = np.exp(z - z.max(axis=1, keepdims=True))
        parts.append(e / e.sum(axis=1, keepdims=True))
    return np.concatenate(parts, axis=1)


def transition_stats(visits: list) -> dict:
    """Counts, P(right → centre), periodic/stalled flags and the entropy rate of visit sequences.

    ``visits``: one int array of places (0 left, 1 centre, 2 right) per imagery run.
    """
    C = np.zeros((3, 3), int)
    periodic, stalled = [], []
    for v in visits:
        if v.size >= 2:
            np.add.at(C, (v[:-1], v[1:]), 1)
        s = v.size < MIN_VISITS
        stalled.append(s)
        periodic.append(bool(not s and is_periodic(v, min_fraction=PERIODIC_FRACTION)))
    n_right = C[2].sum()
    p_rc = float(C[2, 1] / n_right) if n_right else float("nan")
    return {
        "counts": C,
        "p_right_centre": p_rc,
        "periodic": np.array(periodic),
        "stalled": np.array(stalled),
        "entropy_rate": count_entropy_rate(C),
        "visits": np.array([v.size for v in visits]),
    }


def count_entropy_rate(C) -> float:
    """``H(next | now)`` in bits of transition counts ``C`` (k, k): the entropy-rate estimate
    ``h_2 = H_2 - H_1`` of the symbol sequence; NaN without transitions."""
    C = np.asarray(C, dtype=float)
    total = C.sum()
    if total == 0:
        return float("nan")
    rows = C.sum(axis=1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        P = np.where(C > 0, C / np.where(rows > 0, rows, 1.0), 1.0)
    return float(-(C * np.log2(P)).sum() / total) + 0.0  # + 0.0: no "-0.0" for a cycle


# ---------------------------------------------------------------------------------------------
# one network (a task of seqbook.parallel.sweep)
# ---------------------------------------------------------------------------------------------
def network_run(*, condition: str, tau_slow: float, seed: int, data_seed: int, analyse: str,
                n_sequences: int, n_transitions: int, speed: float, epochs: int, lr: float,
                mix: float, som_epochs: int, imagery_transitions: int, mle_samples: int,
                mle_steps: int, mle_transient: int, fig_steps: int) -> dict:  # fmt: skip
    """Train one network on one chain's data and analyse it.

    ``analyse``: ``"transitions"`` (imagery and transition statistics), ``"full"`` (also the
    subnetwork MLE in both readings, the lesion and the Fig. 14 arrays) or ``"tau"`` (also the
    conditional MLE of both levels). Returns plain numbers, lists and arrays.
    """
    if analyse not in ("transitions", "full", "tau"):
        raise ValueError(f"analyse must be 'transitions', 'full' or 'tau', got {analyse!r}")
    # one BLAS thread: a fixed summation order, so a seed trains the same network (and the
    # chaotic imagery and MLE read the same dynamics) on every machine and in every worker
    with config.one_blas_thread():
        t0 = time.perf_counter()
        demos, coding = tutoring_data(condition, data_seed, n_sequences, n_transitions, speed,
                                      som_epochs)  # fmt: skip
        batch = training_batch(demos, coding)
        model = make_network(coding, n_sequences, tau_slow=tau_slow, seed=seed)
        history = fit(model, batch, Adam(lr), epochs, loss_kwargs={"mix": mix})
        t_train = time.perf_counter() - t0
        model = as_float64(model)
        u0 = np.asarray(model.initial_state(index=np.arange(n_sequences)).u)
        steps = int(round(imagery_transitions * STEPS_PER_TRANSITION / speed))
        dwell = max(2, int(round(15 / speed)))
        x0 = coding.encode(demos.sense[:, 0])
        img = imagery(model, coding, u0, steps, x0=x0)
        stats = transition_stats(places_from_vision(img["vision"], min_dwell=dwell))
        out = {
            "loss": float(history[-1]),
            "loss_first": float(history[0]),
            "counts": stats["counts"],
            "p_right_centre": stats["p_right_centre"],
            "periodic": stats["periodic"],
            "stalled": stats["stalled"],
            "visits": stats["visits"],
            "entropy_rate": stats["entropy_rate"],
            "train_seconds": t_train,
            "steps_per_sequence": float(demos.lengths.mean()),
        }
        if analyse in ("full", "tau"):
            jobs = [(m, p) for m in ("projection", "conditional") for p in ("slow", "fast")]
            if analyse == "tau":
                jobs = [("conditional", "slow"), ("conditional", "fast")]
            for method, part in jobs:
                est = network_mle(model, part, method=method, steps=mle_steps, n_samples=mle_samples,
                                  transient=mle_transient, rng=config.rng(seed + 1))  # fmt: skip
                out[f"mle_{method}_{part}"] = est.exponents
        if analyse == "full":
            les = imagery(model, coding, u0, steps + LESION_AT, x0=x0, hold_slow_at=LESION_AT)
            ls = transition_stats(places_from_vision(les["vision"][:, LESION_AT:], min_dwell=dwell))
            out.update(lesion_periodic=ls["periodic"], lesion_stalled=ls["stalled"],
                       lesion_counts=ls["counts"], lesion_visits=ls["visits"])  # fmt: skip
            fig = imagery(model, coding, u0[:1], fig_steps, x0=x0[:1], record_units=True)
            arrays, meta = model.to_checkpoint()
            out.update(model_arrays=arrays, model_meta=json.dumps(meta))
            out.update(fig_vision=fig["vision"][0], fig_proprio=fig["proprio"][0],
                       fig_fast=fig["fast"][0], fig_slow=fig["slow"][0],
                       fig_place=place_labels(fig["vision"][0]),
                       fig_lesion_vision=les["vision"][0],
                       tutored_vision=demos.sense[0, : int(demos.lengths[0]), :2],
                       tutored_places=demos.places[0], loss_history=history)  # fmt: skip
        out["seconds"] = time.perf_counter() - t0
        return out


# ---------------------------------------------------------------------------------------------
# the experiment
# ---------------------------------------------------------------------------------------------
def _tasks(cfg: dict, seed: int) -> list[dict]:
    n = cfg["n_networks"]
    keys = ("n_sequences", "n_transitions", "speed", "epochs", "lr", "mix", "som_epochs",
            "imagery_transitions", "mle_samples", "mle_steps", "mle_transient", "fig_steps")  # fmt: skip
    base = {k: cfg[k] for k in keys}
    data_seeds = dict(zip(CONDITIONS, config.spawn_seeds(seed + 10_000, len(CONDITIONS))))
    groups = [("50", TAU_SLOW, "full")] + [(c, TAU_SLOW, "transitions") for c in ("25", "12")]
    groups += [("50", tau, "tau") for tau in TAU_SWEEP]
    seeds = config.spawn_seeds(seed, n * len(groups))
    tasks = []
    for gi, (cond, tau, analyse) in enumerate(groups):
        for r in range(n):
            tasks.append(dict(base, condition=cond, tau_slow=float(tau), analyse=analyse,
                              seed=int(seeds[gi * n + r]),
                              data_seed=int(data_seeds[cond])))  # fmt: skip
    return tasks


def finished_networks(cache_dir, scale: str = "paper", seed: int = 0) -> list[dict]:
    """The networks a (possibly unfinished) cached sweep of :func:`run` has finished so far.

    Reads, never computes (:func:`seqbook.parallel.cached`): watch a long ``paper`` sweep, or look
    at its first networks, while the rest train. One dict per finished network, in task order:
    ``index`` (of the task), ``condition``, ``tau_slow``, ``analyse``, ``seed``, the measured wall
    ``seconds`` and ``train_seconds`` of the task, the final training ``loss``, the reproduced
    ``p_right_centre``, the fractions of ``periodic`` and ``stalled`` imagery sequences, and, where the
    task computed them, the mean of each subnetwork MLE (``mle_{reading}_{part}``) and the fraction
    of periodic lesioned sequences (``lesion_periodic``). A folder that does not exist is refused.
    """
    from seqbook import parallel

    tasks = _tasks(settings(scale), seed)
    out = []
    for i, (task, v) in enumerate(zip(tasks, parallel.cached(network_run, tasks, cache_dir))):
        if v is None:
            continue
        row = {"index": i, **{k: task[k] for k in ("condition", "tau_slow", "analyse", "seed")}}
        row.update(seconds=float(v["seconds"]), train_seconds=float(v["train_seconds"]),
                   loss=float(v["loss"]), p_right_centre=float(v["p_right_centre"]),
                   periodic=float(np.mean(v["periodic"])),
                   stalled=float(np.mean(v["stalled"])))  # fmt: skip
        for key in sorted(v):
            if key.startswith("mle_"):
                row[key] = float(np.mean(v[key]))
        if "lesion_periodic" in v:
            lp, ls = np.asarray(v["lesion_periodic"]), np.asarray(v["lesion_stalled"])
            row["lesion_periodic"] = float(np.mean(lp & ~ls))
        out.append(row)
    return out


def trained_model(result: Result) -> MTRNN:
    """The first trained network of the 50 % chain (τ_s = 100) of a result, in float64."""
    if not isinstance(result, Result) or "model_meta" not in result.arrays:
        raise TypeError(
            "trained_model() expects the Result of seqbook.experiments.tani2014_chaos.run(...), "
            f"got {type(result).__name__}"
        )
    arrays = {k[6:]: v for k, v in result.arrays.items() if k.startswith("model:")}
    return MTRNN.from_checkpoint(arrays, json.loads(str(result.arrays["model_meta"])))


def spearman(x, y) -> float:
    """Spearman's rank correlation (average ranks for ties); NaN for fewer than 3 pairs or a
    constant input."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size < 3 or x.size != y.size:
        return float("nan")

    def rank(v):
        order = np.argsort(v, kind="stable")
        r = np.empty(v.size)
        r[order] = np.arange(v.size, dtype=float)
        for u in np.unique(v):  # ties get their mean rank
            r[v == u] = r[v == u].mean()
        return r

    rx, ry = rank(x), rank(y)
    if np.ptp(rx) == 0 or np.ptp(ry) == 0:
        return float("nan")
    return float(np.corrcoef(rx, ry)[0, 1])


def _network_mean(runs: list, key: str) -> tuple[float, float, np.ndarray]:
    """Mean over networks of each network's mean exponent, the share of networks with a positive
    one, and the per-network means."""
    per = np.array([float(np.mean(r[key])) for r in runs])
    return float(per.mean()), float(np.mean(per > 0)), per


def run(scale: str = "book", seed: int = 0, progress: bool = True, *, jobs: int = 1,
        scheduler=None, cache_dir=None) -> Result:  # fmt: skip
    """Run the experiment (see the module docstring). ``jobs`` / ``scheduler`` / ``cache_dir``
    go to ``seqbook.parallel.sweep`` over the networks (resumable with ``cache_dir``)."""
    from seqbook.parallel import sweep

    t_start = time.perf_counter()
    cfg = settings(scale)
    n = cfg["n_networks"]
    tasks = _tasks(cfg, seed)
    out = sweep(network_run, tasks, n_jobs=jobs, scheduler=scheduler, cache_dir=cache_dir,
                progress=progress, desc="tani2014_chaos networks")  # fmt: skip
    by = {}
    for task, r in zip(tasks, out):
        by.setdefault((task["condition"], task["tau_slow"], task["analyse"]), []).append(r)
    main = by[("50", TAU_SLOW, "full")]
    res = Result()
    m = res.metrics
    for c in CONDITIONS:
        runs = by[(c, TAU_SLOW, "full" if c == "50" else "transitions")]
        p = np.array([r["p_right_centre"] for r in runs])
        m[f"repro_prob_{c}"] = float(np.nanmean(p)) if np.isfinite(p).any() else float("nan")
        m[f"repro_prob_{c}_networks"] = p.tolist()
        m[f"tutored_prob_{c}"] = CONDITIONS[c]
        res.arrays[f"counts_{c}"] = np.stack([r["counts"] for r in runs])
    periodic = np.concatenate([r["periodic"] for r in main])
    stalled = np.concatenate([r["stalled"] for r in main])
    m["aperiodic_fraction"] = float(np.mean(~periodic & ~stalled))
    m["stalled_fraction"] = float(np.mean(stalled))
    for method in ("projection", "conditional"):
        for part in ("slow", "fast"):
            mean, pos, per = _network_mean(main, f"mle_{method}_{part}")
            m[f"subnet_{method}_{part}_mean"] = mean
            m[f"subnet_{method}_{part}_fraction_positive"] = pos
            res.arrays[f"subnet_{method}_{part}_networks"] = per
            res.arrays[f"subnet_{method}_{part}_samples"] = np.stack(
                [r[f"mle_{method}_{part}"] for r in main])  # fmt: skip
    for tau in TAU_SWEEP:
        runs = by[("50", tau, "tau")]
        k = int(tau)
        for part in ("slow", "fast"):
            mean, _, per = _network_mean(runs, f"mle_conditional_{part}")
            m[f"mle_{part}_tau{k}"] = mean
            res.arrays[f"mle_{part}_tau{k}_networks"] = per
        res.arrays[f"repro_prob_50_tau{k}_networks"] = np.array(
            [r["p_right_centre"] for r in runs])  # fmt: skip
    lp = np.concatenate([r["lesion_periodic"] for r in main])
    ls = np.concatenate([r["lesion_stalled"] for r in main])
    m["lesion_periodic"] = float(np.mean(lp & ~ls))
    m["lesion_stalled_fraction"] = float(np.mean(ls))
    C = sum(r["counts"] for r in main)
    m["symbolic_entropy_rate"] = count_entropy_rate(C)
    m["tutored_entropy_rate"] = TUTORED["p50"].entropy_rate(base=2)
    m["n_networks"] = n
    m["transitions_per_run"] = float(np.mean(np.concatenate([r["visits"] for r in main]) - 1))
    m["train_loss"] = float(np.mean([r["loss"] for r in out]))
    m["steps_per_sequence"] = float(main[0]["steps_per_sequence"])
    m["seconds_per_network"] = float(np.mean([r["seconds"] for r in out]))
    first = main[0]
    for key in ("fig_vision", "fig_proprio", "fig_fast", "fig_slow", "fig_place",
                "fig_lesion_vision", "tutored_vision", "tutored_places", "loss_history"):  # fmt: skip
        res.arrays[key] = np.asarray(first[key])
    for k, v in first["model_arrays"].items():
        res.arrays[f"model:{k}"] = np.asarray(v)
    res.arrays["model_meta"] = np.array(first["model_meta"])
    res.arrays["counts_lesion"] = np.stack([r["lesion_counts"] for r in main])
    res.arrays["entropy_rate_networks"] = np.array([r["entropy_rate"] for r in main])
    # chaos and irregular choices across every network trained on the 50 % chain
    mle = list(res.arrays["subnet_conditional_slow_networks"])
    ent = list(res.arrays["entropy_rate_networks"])
    for tau in TAU_SWEEP:
        runs = by[("50", tau, "tau")]
        res.arrays[f"entropy_rate_tau{int(tau)}_networks"] = np.array(
            [r["entropy_rate"] for r in runs])  # fmt: skip
        mle += list(res.arrays[f"mle_slow_tau{int(tau)}_networks"])
        ent += list(res.arrays[f"entropy_rate_tau{int(tau)}_networks"])
    mle, ent = np.array(mle), np.array(ent)
    ok = np.isfinite(mle) & np.isfinite(ent)
    m["chaos_entropy_correlation"] = spearman(mle[ok], ent[ok])
    m["n_networks_correlated"] = int(ok.sum())
    _add_claims(res)
    m["seconds"] = time.perf_counter() - t_start
    return res


def _add_claims(res: Result) -> None:
    m = res.metrics
    for c in CONDITIONS:
        p, want = m[f"repro_prob_{c}"], CONDITIONS[c]
        res.add_claim(
            f"The generated P(right → centre) follows the tutored {100 * want:g} %",
            f"mean of 100 networks near {want:g} (Fig. 15)", round(p, 3),
            bool(np.isfinite(p) and abs(p - want) <= REPRO_TOL), id=f"repro_{c}",
            source=f"{SOURCE}, Fig. 15",
            criterion=f"|repro_prob_{c} − {want:g}| ≤ {REPRO_TOL} (mean over {m['n_networks']} "
            "networks)",
        )  # fmt: skip
    ps = [m[f"repro_prob_{c}"] for c in CONDITIONS]
    res.add_claim(
        "Lower tutored probabilities give lower generated ones", "50 > 25 > 12.5 % (Fig. 15)",
        [round(p, 3) for p in ps], bool(np.all(np.isfinite(ps)) and ps[0] > ps[1] > ps[2]),
        id="repro_order", source=f"{SOURCE}, Fig. 15",
        criterion="repro_prob_50 > repro_prob_25 > repro_prob_12",
    )  # fmt: skip
    a = m["aperiodic_fraction"]
    res.add_claim(
        "Generated transition sequences are aperiodic (new combinations, not a cycle)",
        "aperiodic over 300 transitions", f"{a:.2f} aperiodic ({m['stalled_fraction']:.2f} "
        f"stalled, {m['transitions_per_run']:.0f} transitions per run)", a >= APERIODIC_MIN,
        id="aperiodic", source=SOURCE,
        criterion=f"aperiodic_fraction ≥ {APERIODIC_MIN} (no period explains ≥ "
        f"{PERIODIC_FRACTION:.0%}; ≥ {MIN_VISITS} visits)",
    )  # fmt: skip
    cs, cf = m["subnet_conditional_slow_mean"], m["subnet_conditional_fast_mean"]
    res.add_claim(
        "Conditional reading: the slow network's MLE exceeds the fast network's",
        f"{PAPER['mle_slow']:+.6f} > {PAPER['mle_fast']:+.6f}", f"{cs:+.6f} vs {cf:+.6f}",
        bool(cs > cf), id="conditional_separates", source=f"{SOURCE} and appendix",
        criterion="subnet_conditional_slow_mean > subnet_conditional_fast_mean",
    )  # fmt: skip
    pos = m["subnet_conditional_slow_fraction_positive"]
    res.add_claim(
        "The slow network is chaotic (positive conditional MLE in most networks)",
        f"mean {PAPER['mle_slow']:+.6f}, 94 % of networks positive",
        f"mean {cs:+.6f}, {pos:.0%} positive", bool(cs > 0 and pos >= 0.5), id="slow_chaotic",
        source=f"{SOURCE} and appendix",
        criterion="subnet_conditional_slow_mean > 0 and fraction_positive ≥ 0.5",
    )  # fmt: skip
    fpos = m["subnet_conditional_fast_fraction_positive"]
    res.add_claim(
        "The fast network is not chaotic on its own (negative conditional MLE)",
        f"mean {PAPER['mle_fast']:+.6f}, 0 % positive", f"mean {cf:+.6f}, {fpos:.0%} positive",
        bool(cf < 0 and fpos <= 0.1), id="fast_stable", source=f"{SOURCE} and appendix",
        criterion="subnet_conditional_fast_mean < 0 and fraction_positive ≤ 0.1",
    )  # fmt: skip
    ps_, pf_ = m["subnet_projection_slow_mean"], m["subnet_projection_fast_mean"]
    gap_c = abs(cs - cf)
    res.add_claim(
        "Projection reading: both levels grow at the same (global) rate, so it cannot separate "
        "them", "— (the appendix's wording allows both readings)",
        f"{ps_:+.6f} vs {pf_:+.6f} (conditional gap {gap_c:.6f})",
        bool(abs(ps_ - pf_) <= 0.25 * gap_c), id="projection_same", source=OURS,
        criterion="|projection slow − fast| ≤ 0.25 × |conditional slow − fast|",
    )  # fmt: skip
    t50, t20 = m["mle_slow_tau50"], m["mle_slow_tau20"]
    res.add_claim(
        "Shortening τ_s lowers the slow network's MLE",
        f"τ_s 100 / 50 / 20: {PAPER['mle_slow']:+.6f} / {PAPER['mle_slow_tau50']:+.6f} / "
        f"{PAPER['mle_slow_tau20']:+.6f}", f"{cs:+.6f} / {t50:+.6f} / {t20:+.6f}",
        bool(cs > t50 > t20), id="tau_lowers_mle", source=SOURCE,
        criterion="conditional slow MLE: τ_s = 100 > 50 > 20",
    )  # fmt: skip
    res.add_claim(
        "With τ_s ≤ 50 the slow network's MLE is negative (no chaos)",
        f"{PAPER['mle_slow_tau50']:+.6f}, {PAPER['mle_slow_tau20']:+.6f}",
        f"{t50:+.6f}, {t20:+.6f}", bool(t50 < 0 and t20 < 0), id="tau_mle_negative",
        source=SOURCE, criterion="mle_slow_tau50 < 0 and mle_slow_tau20 < 0",
    )  # fmt: skip
    lp, ls = m["lesion_periodic"], m["lesion_stalled_fraction"]
    res.add_claim(
        "Slow units held constant: only periodic transition sequences remain",
        "simple periodic sequences", f"{lp:.2f} periodic ({ls:.2f} stalled: no transitions)",
        lp >= LESION_MIN, id="lesion_periodic", source=SOURCE,
        criterion=f"lesion_periodic ≥ {LESION_MIN} (runs with ≥ {MIN_VISITS} visits whose "
        f"period explains ≥ {PERIODIC_FRACTION:.0%})",
    )  # fmt: skip
    res.add_claim(
        "Slow units held constant: the aperiodic switching stops (periodic, or no transitions)",
        "—", f"{lp + ls:.2f} periodic or stalled", lp + ls >= LESION_MIN,
        id="lesion_stops_switching", source=OURS,
        criterion=f"lesion_periodic + lesion_stalled_fraction ≥ {LESION_MIN}",
    )  # fmt: skip
    h, h0 = m["symbolic_entropy_rate"], m["tutored_entropy_rate"]
    res.add_claim(
        "The generated transitions are as unpredictable as the tutor's chain (entropy rate)",
        "— (symbolic dynamics: a stochastic finite-state description of the chaos, §IV)",
        f"{h:.3f} vs {h0:.3f} bits per transition",
        bool(np.isfinite(h) and abs(h - h0) <= ENTROPY_TOL), id="entropy_rate", source=OURS,
        criterion=f"|symbolic_entropy_rate − tutored| ≤ {ENTROPY_TOL} bits",
    )  # fmt: skip
    r = m["chaos_entropy_correlation"]
    res.add_claim(
        "Across networks, a more chaotic slow level goes with more irregular choices",
        "— (the paper's reading of its MLE and lesion results)",
        f"Spearman ρ = {r:.2f} over {m['n_networks_correlated']} networks",
        bool(np.isfinite(r) and r > 0.5), id="chaos_goes_with_switching", source=OURS,
        criterion="Spearman correlation of conditional slow MLE and entropy rate > 0.5 over the "
        "50 % networks of τ_s = 100, 50 and 20",
    )  # fmt: skip
