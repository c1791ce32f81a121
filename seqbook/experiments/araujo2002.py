"""Araújo & Barreto (2002), Sec. III: a self-organising memory of PUMA 560 trajectories.

What is run (trajectories from ``seqbook.tasks.araujo``, network ``seqbook.selforg``):

1. three open trajectories of 10 states sharing their last state, K = 1: neurons used, recall
   error, time of the single training pass, recall started half-way (§III-1, §III-2);
2. learning a new trajectory (the figure-eight) after the three open ones, in the same network:
   the stored trajectories are recalled as before (§II-C);
3. the closed figure-eight of 49 states (one repeated state, the crossing), K = 5: recall over
   two laps, the branch taken at the crossing, and neuron faults (the first winners of 5
   states, all first winners, all first and second winners) measured on the end-effector
   position, the joint angles and the torques (§III-3, Figs. 6-8), over several seeds, with two
   rules for recognising the winner (below);
4. sensor noise (σ² on a grid, in units of each component's range) × K = 1..5 × 25, 49 and 97
   states: recall error curves over one lap, the slope of each curve against σ² (Fig. 9), the K
   pattern at each sampling rate (Fig. 10) and the curves' mean and variance (Table I);
5. the projection mapping: search on positions only, read out joint angles and torques (§II-G);
6. the comparison with a 15-20-15 recurrent network trained by BPTT (``seqbook.nn.CTRNN`` with
   τ = 1, an Elman network) on the same three trajectories (§III-2), including recall started
   half-way with the *same* past window for both networks.

The loop of recall is closed through the arm model: the network's output (the next
``[p; θ; τ]``) is sent to the arm, which moves to the commanded joint angles; the sensors then
read the wrist position (forward kinematics), the joint angles and the torque that holds the
posture (gravity load), optionally with noise, and this is the network's next input.

Recall error (Sec. III): ``MSE = (1/T) Σ_t ||p̂(t) − p(t)||²`` of the wrist position [m²],
step by step against the stored trajectory (an open trajectory that ended early stays at its
last state). The same measure on the joint angles [rad²] and torques [(N m)²] gives
``fault_joint_mse`` and ``fault_torque_mse``.

Choices that are ours (the paper's values are lost or not given):

- memory depth D = 3, a_min = 0.9, β = 1e3, ε = 1e-6 (scaled units); the via-points and the
  figure-eight (see ``seqbook.tasks.araujo``); "1 % MSE" read as a mean squared error of 1 % of
  the targets' variance;
- noise is added to what the sensors read during recall, with variance σ² in units of each
  component's range. The σ² grid ends at 1e-3: there the noise's standard deviation over the 15
  components (√(15 σ²) ≈ 0.12 scaled units) is about half the step between consecutive states of
  the 49-state eight (0.22); beyond it the nearest stored state is a neighbour for every K and the
  error saturates near the eight's own variance. The paper's axis values are lost;
- the K of the paper's Fig. 9 statement ("flat for low K, linear for high K") is lost; we read
  "low" as K ≤ 2 and "high" as K ≥ 3, and "flat vs. linear" as a mean slope of the high-K curves
  more than 5 times that of the low-K curves;
- the *winner rule* at recall. The paper's text: the winner is the neuron nearest to the sensed
  state (``recognise="sensory"``). Ours (``recognise="context"``, the default here): of the
  neurons within ``CONTEXT_RADIUS`` = 0.1 (scaled units) of the nearest, the one whose stored
  time-varying context matches the present delay line. It matters after faults: the redundant
  copies of the crossing state are different neurons for its two occurrences, and only the copy
  of the right occurrence links to the right successor. 0.1 is about half the step between
  consecutive states of the 49-state eight; ``context_radius_sweep`` reports the fault errors for
  radii from 0 (the paper's rule, but for exact ties) to 3.

Seeds: the network's initial weights and the dead neurons are drawn from the seed. The fault
comparison is repeated over ``n_fault_seeds`` seeds (``seqbook.config.spawn_seeds``) and reported
as the fraction of seeds in which each ordering holds; the noise curves use one seed per
(sampling rate, K). Both loops run through ``seqbook.parallel.sweep`` (``jobs``, ``scheduler``,
``cache_dir``).
"""

from __future__ import annotations

import time

import numpy as np

from seqbook import config
from seqbook.experiments import Result
from seqbook.robots import puma560 as pm
from seqbook.selforg import SequenceMemory, continuation, lookup, recall, trajectory_mse
from seqbook.tasks import araujo, arm

DESCRIPTION = (
    "Araújo & Barreto 2002: one-shot self-organising memory of PUMA 560 trajectories "
    "(neurons used, faults, noise, sampling rate, IK mapping, vs BPTT)"
)

#: network settings shared by all runs (Sec. III; D, a_min, beta, eps are our choices)
NET = {"depth": 3, "a_min": 0.9, "a_max": 1.0, "eta": 1.0, "lam": 1.0, "beta": 1e3, "eps": 1e-6}
#: the radius of our context winner rule (scaled units); see the module docstring
CONTEXT_RADIUS = 0.1
#: recall settings: the winner is the copy stored in the present context (our rule, see
#: ``seqbook.selforg.recall``); the paper's sensory-only rule is run for the faults too
RECALL = {"recognise": "context", "context_radius": CONTEXT_RADIUS}
#: the noise curves use the paper's rule: the winner is the nearest neuron (sensory distance)
NOISE_RECALL = {"recognise": "sensory"}
#: winner rules compared in the fault experiment
RULES = ("context", "sensory")
#: radii of the sensitivity sweep of the context rule
RADII = (0.0, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0)
#: "low" and "high" redundancy in the Fig. 9 statement (the paper's values are lost)
LOW_K, HIGH_K = (1, 2), (3, 4, 5)
#: "flat vs. linear": the high-K curves' mean slope exceeds this many times the low-K curves'
SLOPE_FACTOR = 5.0
P = slice(0, 3)
Q = arm.Q_SLICE
TAU = arm.TAU_SLICE
SOURCE = "Araújo & Barreto 2002"

#: the metric keys ``run`` returns
METRICS: tuple[str, ...] = (
    "scale",
    # open trajectories (§III-1, §III-2)
    "train_seconds",
    "open_neurons_used",
    "open_recall_mse",
    "selforg_midway_recall_mse",
    "selforg_midway_stored_context_mse",
    "ik_mapping_joint_error",
    "ik_mapping_torque_error",
    "ik_lookup_midpoint_joint_rmse",
    # a new trajectory after the stored ones (§II-C)
    "incremental_recall_mse_before",
    "incremental_recall_mse",
    "incremental_new_recall_mse",
    "incremental_stored_weights_change",
    # the figure-eight (§III-3, Figs. 6-8)
    "fig8_k1_recall_mse",
    "fig8_crossing_neuron",
    "fig8_neurons_used",
    "fig8_recall_mse",
    "fig8_crossing_resolved",
    "fig8_mse_5_of_49_dead",
    "fig8_mse_first_winners_dead",
    "fig8_mse_second_winners_dead",
    "fig8_faults_sensory_recognition",
    "fault_joint_mse",
    "fault_torque_mse",
    "fault_order_seed_fraction",
    "fault_order_joint_torque_seed_fraction",
    "fault_n_seeds",
    "context_radius_sweep",
    "fig8_depth0_recall_mse",
    "fig8_depth0_crossings_right",
    "fig8_neurons_used_dynamic_torque",
    # noise and sampling rate (Figs. 9, 10, Table I)
    "noise_mse_table",
    "noise_slope_by_K",
    "noise_linearity_r2_by_K",
    "noise_slope_by_states_and_K",
    "fig10_k_pattern",
    # the recurrent network (§III-2)
    "bptt_rnn_seconds",
    "bptt_rnn_epochs",
    "bptt_rnn_final_mse",
    "bptt_rnn_target_mse",
    "bptt_rnn_recall_mse",
    "bptt_rnn_midway_recall_mse",
    "bptt_rnn_midway_no_window_mse",
    "bptt_speed_ratio",
)

#: the claim ids ``run`` makes, in table order
CLAIMS: tuple[str, ...] = (
    "open_neurons",
    "open_exact",
    "incremental",
    "crossing",
    "depth0_fails",
    "fault_order",
    "fault_order_sensory",
    "fault_joints_torques",
    "noise_slope_k",
    "noise_linear_high_k",
    "fig10_k_pattern",
    "k_rate_tradeoff",
    "table1_rate",
    "ik_mapping",
    "faster_than_bptt",
    "bptt_target",
    "midway",
)


def settings(scale: str) -> dict:
    """The sizes that change with the scale."""
    config.check_scale(scale)
    return {
        "sigma2": config.by_scale(
            [0.0, 5e-4, 1e-3],
            [0.0, 1e-4, 2e-4, 4e-4, 6e-4, 8e-4, 1e-3],
            np.linspace(0.0, 1e-3, 11).tolist(),
            scale,
        ),
        "trials": config.by_scale(4, 30, 100, scale),
        "n_states": [25, 49, 97],
        "K": [1, 2, 3, 4, 5],
        "n_fault_seeds": config.by_scale(5, 10, 30, scale),
        "bptt_epochs": config.by_scale(2000, 20000, 200000, scale),
    }


def _puma_sense(q: np.ndarray) -> np.ndarray:
    """``[p; θ; τ]`` at joint angles ``q`` (B, 6): forward kinematics and the gravity load."""
    return np.hstack([pm.fkine(q)[:, :3, 3], q, pm.gravload(q)])


_PLANT_CACHE: dict[bytes, np.ndarray] = {}
_PLANT_CACHE_MAX = 200_000


def puma_plant(cmd: np.ndarray) -> np.ndarray:
    """The arm in the loop: go to the commanded joint angles, read ``[p; θ; τ]``.

    ``cmd`` (B, 15) → (B, 15): ``p`` from forward kinematics, ``τ`` the gravity load that holds
    the posture (quasi-static torques).

    The commands are stored states, a small set that recurs at every step, so the readings are
    memoised per joint-angle vector (exact: the same ``q`` gives the same reading); only new
    postures go through the arm model, in one batch.
    """
    q = np.ascontiguousarray(cmd[:, Q], dtype=float)
    keys = [row.tobytes() for row in q]
    miss = [i for i, k in enumerate(keys) if k not in _PLANT_CACHE]
    if miss:
        if len(_PLANT_CACHE) > _PLANT_CACHE_MAX:
            _PLANT_CACHE.clear()
        fresh = _puma_sense(q[miss])
        for i, row in zip(miss, fresh):
            _PLANT_CACHE[keys[i]] = row
    return np.stack([_PLANT_CACHE[k] for k in keys])


def noisy_sensor(sigma2: np.ndarray, span: np.ndarray, rng: np.random.Generator):
    """``sense(x) = x + sqrt(σ²_b) · span · ξ``, ξ ~ N(0, I): noise of variance σ² in units of
    each component's range; ``sigma2`` has one value per run of the batch, shape (B,)."""
    sd = np.sqrt(np.asarray(sigma2, dtype=float))[:, None] * span[None]

    def sense(x):
        return x + sd * rng.standard_normal(x.shape)

    return sense


def make_net(n_neurons: int, K: int, seed: int, **kw) -> SequenceMemory:
    """A ``SequenceMemory`` for the 15-D arm states with ``NET``'s settings (``kw`` overrides)."""
    opts = dict(NET)
    opts.update(kw)
    return SequenceMemory(n_neurons, 15, K=K, rng=config.rng(seed), **opts)


def crossing_taken(rec_states: np.ndarray, seq: np.ndarray, t0: int = 0) -> list[bool]:
    """For every step at which recall should leave the repeated state, whether the recalled
    position is nearest to the right successor (among all distinct stored states)."""
    pairs = araujo.repeated_states(seq)
    body = seq[:-1, P]
    L = len(seq) - 1
    want = {(i + 1) % L for pair in pairs for i in pair}
    out = []
    for t in range(rec_states.shape[0] - 1):
        k = (t0 + t + 1) % L
        if k in want:
            nearest = int(np.argmin(np.linalg.norm(body - rec_states[t + 1, P], axis=1)))
            out.append(nearest == k)
    return out


def _errors(states: np.ndarray, desired: np.ndarray) -> tuple[float, float, float]:
    """Recall MSE of positions [m²], joint angles [rad²] and torques [(N m)²]."""
    return tuple(float(trajectory_mse(states[1:, s], desired[:, s])) for s in (P, Q, TAU))


def _rising(e) -> bool:
    return bool(np.all(np.diff(np.asarray(e, dtype=float)) > 0))


# ---------------------------------------------------------------------- per-task functions
def crossing_check(seed: int, *, n_states: int = 49, K: int = 5, depth: int = NET["depth"],
                   recognise: str = "context") -> dict:  # fmt: skip
    """Learn the figure-eight and recall two laps: the branch taken at each crossing.

    Returns ``{"taken": [bool, ...] (4 crossings in two laps), "resolved": all taken,
    "mse": position MSE, "states": recalled states (T + 1, 15), "neurons_used"}``.
    """
    x = araujo.figure_eight(n_states).states()
    T = 2 * (len(x) - 1)
    net = make_net(K * n_states + 10, K, seed, depth=depth)
    net.learn(x, closed=True)
    rule = dict(RECALL, recognise=recognise)
    r = recall(net, x[0], T, plant=puma_plant, **rule)
    taken = crossing_taken(r.states, x)
    mse = float(trajectory_mse(r.states[1:, P], continuation(x, 0, T, True)[:, P]))
    return {"taken": taken, "resolved": bool(len(taken) == 4 and all(taken)), "mse": mse,
            "states": r.states, "neurons_used": net.n_used}  # fmt: skip


def fault_seed(seed: int, *, K: int = 5, n_states: int = 49, n_dead: int = 5,
               rules: tuple = RULES, radius: float = CONTEXT_RADIUS,
               keep_states: bool = False) -> dict:  # fmt: skip
    """The fault experiment of §III-3 for one seed (initial weights and dead neurons).

    Four cases, in this order: no faults; the first winners of ``n_dead`` random states dead;
    all first winners dead; all first and second winners dead. For each winner rule in
    ``rules``: ``{rule: {"p": [4 MSE, m²], "q": [rad²], "tau": [(N m)²]}}``; with
    ``keep_states`` also ``{rule + "_states": (4, T + 1, 15)}``; and ``"dead_states"``.
    """
    rng = config.rng(seed)
    x = araujo.figure_eight(n_states).states()
    L = len(x) - 1
    T = 2 * L
    desired = continuation(x, 0, T, True)
    net = make_net(K * n_states + 10, K, seed)
    (w,) = net.learn(x, closed=True)
    dead_n = np.sort(rng.choice(L, size=n_dead, replace=False))
    cases = [np.zeros(0, dtype=int), w[dead_n, 0], w[:, 0], w[:, :2].ravel()]
    out: dict = {"dead_states": dead_n.tolist()}
    for rule in rules:
        errs = {"p": [], "q": [], "tau": []}
        states = []
        for dead in cases:
            broken = net.copy()
            if dead.size:
                broken.disable(dead)
            r = recall(broken, x[0], T, plant=puma_plant, recognise=rule, context_radius=radius)
            for k, e in zip(("p", "q", "tau"), _errors(r.states, desired)):
                errs[k].append(e)
            states.append(r.states)
        out[rule] = errs
        if keep_states:
            out[rule + "_states"] = np.stack(states)
    return out


def incremental_learning(seed: int, *, forget_responsibility: bool = False) -> dict:
    """§II-C: learn the three open trajectories, recall them, learn the figure-eight in the
    same network, recall all four.

    Returns ``{"before": [3 MSE], "after": [3 MSE], "new": MSE of the eight over two laps,
    "weights_change": largest change of a stored neuron's weights (scaled units)}``.
    What protects the stored neurons is their responsibility ``f`` (Eq. 5, the exclusion
    mechanism); ``forget_responsibility=True`` resets it to 1 before the new trajectory is
    learned, so that its items may overwrite stored ones (a warning, not an error).
    """
    seqs = [o.states() for o in araujo.open_trajectories()]
    x = araujo.figure_eight(49).states()
    net = make_net(40 + 49 + 10, 1, seed, on_overwrite="warn")
    # one scaling for all four (the second learn() must not fall outside the first's range)
    net.fit_scaling(np.concatenate(seqs + [x]))
    net.learn(seqs)

    def stored_mse():
        recs = [recall(net, s[0], len(s) - 1, plant=puma_plant, **RECALL) for s in seqs]
        return [float(trajectory_mse(r.states[1:, P], s[1:, P])) for r, s in zip(recs, seqs)]

    before = stored_mse()
    used = np.unique(np.concatenate(net.winners).ravel())  # the neurons of the stored three
    W0 = np.hstack([net.W_s, net.W_f, net.W_v])[used]
    M0 = net.M[np.ix_(used, used)].copy()
    if forget_responsibility:
        net.f[:] = 1.0
    net.learn(x, closed=True)
    after = stored_mse()
    W1 = np.hstack([net.W_s, net.W_f, net.W_v])[used]
    change = max(float(np.abs(W1 - W0).max()), float(np.abs(net.M[np.ix_(used, used)] - M0).max()))
    T = 2 * (len(x) - 1)
    r = recall(net, x[0], T, plant=puma_plant, **RECALL)
    new = float(trajectory_mse(r.states[1:, P], continuation(x, 0, T, True)[:, P]))
    return {"before": before, "after": after, "new": new, "weights_change": change}


def noise_curve(*, n_states: int, K: int, sigma2: list, trials: int, seed: int) -> dict:
    """Recall MSE of one lap of the figure-eight of ``n_states`` with redundancy ``K`` under
    sensor noise of variance ``sigma2`` (list), ``trials`` runs each, all in one batch.

    Returns ``{"mse": [mean MSE per σ²], "neurons_used": int}``.
    """
    rng = config.rng(seed)
    sig2 = np.asarray(sigma2, dtype=float)
    x = araujo.figure_eight(n_states).states()
    net = make_net(K * n_states + 10, K, seed)
    net.learn(x, closed=True)
    s2 = np.repeat(sig2, trials)
    sense = noisy_sensor(s2, net.span, rng)
    start = sense(np.repeat(x[:1], len(s2), axis=0))
    T = n_states - 1
    r = recall(net, start, T, plant=puma_plant, sense=sense, **NOISE_RECALL)
    mse = trajectory_mse(r.states[:, 1:, P], continuation(x, 0, T, True)[:, P])
    return {"mse": mse.reshape(len(sig2), trials).mean(axis=1).tolist(), "neurons_used": net.n_used}


def line_fit(x, y) -> tuple[float, float]:
    """Least-squares slope of ``y`` against ``x`` and the R² of the line (nan if y is constant)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    dx, dy = x - x.mean(), y - y.mean()
    sxx, syy = float(dx @ dx), float(dy @ dy)
    slope = float(dx @ dy) / sxx
    r2 = float((dx @ dy) ** 2 / (sxx * syy)) if syy > 0 else float("nan")
    return slope, r2


def slope_ratio(slopes: dict) -> float:
    """Mean slope of the high-K curves over the mean slope of the low-K ones (inf if 0)."""
    hi = float(np.mean([slopes[k] for k in HIGH_K]))
    lo = float(np.mean([slopes[k] for k in LOW_K]))
    if lo <= 0:
        return float("inf") if hi > 0 else float("nan")
    return hi / lo


def k_pattern_holds(slopes: dict) -> bool:
    """The Fig. 9 pattern: high-K slopes positive and > ``SLOPE_FACTOR`` × the low-K slopes."""
    hi = float(np.mean([slopes[k] for k in HIGH_K]))
    lo = float(np.mean([slopes[k] for k in LOW_K]))
    return bool(hi > 0 and hi > SLOPE_FACTOR * max(lo, 0.0))


def _sweep(fn, tasks, *, jobs, scheduler, cache_dir, progress, desc):
    from seqbook.parallel import sweep

    return sweep(fn, tasks, n_jobs=jobs, scheduler=scheduler, cache_dir=cache_dir,
                 progress=progress, desc=desc)  # fmt: skip


# ---------------------------------------------------------------------- the parts of run()
def _open_part(res: Result, seed: int) -> SequenceMemory:
    op = araujo.open_trajectories()
    seqs = [o.states() for o in op]
    # the single training pass, timed as the fastest of 5 fresh networks (a few milliseconds:
    # one run would mostly time the machine's other work)
    times = []
    for _ in range(5):
        net = make_net(40, 1, seed)
        t0 = time.perf_counter()
        net.learn(seqs)
        times.append(time.perf_counter() - t0)
    res.metrics["train_seconds"] = min(times)
    res.metrics["open_neurons_used"] = net.n_used
    recs = [recall(net, s[0], len(s) - 1, plant=puma_plant, **RECALL) for s in seqs]
    mse = [float(trajectory_mse(r.states[1:, P], s[1:, P])) for r, s in zip(recs, seqs)]
    res.metrics["open_recall_mse"] = float(np.mean(mse))
    res.arrays["open_desired"] = np.stack(seqs)
    res.arrays["open_recalled"] = np.stack([r.states for r in recs])
    res.arrays["open_train_neurons"] = np.stack([w[:, 0] for w in net.winners])
    res.arrays["open_recall_neurons"] = np.stack(
        [np.concatenate([[r.winner[0]], r.output]) for r in recs]
    )
    # recall started half-way, at state 4 (Sec. II-E, III-2), given the true past window
    # (states 1-3, the D = 3 states before), as the recurrent network is below
    D = net.D
    mid = [recall(net, s[4], len(s) - 5, history=s[4 - D : 4], plant=puma_plant, **RECALL)
           for s in seqs]  # fmt: skip
    res.metrics["selforg_midway_recall_mse"] = float(
        np.mean([trajectory_mse(r.states[1:, P], s[5:, P]) for r, s in zip(mid, seqs)])
    )
    res.arrays["selforg_midway"] = np.stack([r.states for r in mid])
    # ... and without any past: the delay line is the context stored by the recognised neuron
    mid0 = [recall(net, s[4], len(s) - 5, plant=puma_plant, **RECALL) for s in seqs]
    res.metrics["selforg_midway_stored_context_mse"] = float(
        np.mean([trajectory_mse(r.states[1:, P], s[5:, P]) for r, s in zip(mid0, seqs)])
    )
    # projection mapping (Sec. II-G): search on positions, read out joint angles and torques
    ik = [recall(net, s[0], len(s) - 1, plant=puma_plant, search=[0, 1, 2], **RECALL) for s in seqs]
    dq = np.concatenate([r.commands[:, Q] - s[1:, Q] for r, s in zip(ik, seqs)])
    dtau = np.concatenate([r.commands[:, TAU] - s[1:, TAU] for r, s in zip(ik, seqs)])
    res.metrics["ik_mapping_joint_error"] = float(np.mean(np.sum(dq**2, axis=1)))
    res.metrics["ik_mapping_torque_error"] = float(np.mean(np.sum(dtau**2, axis=1)))
    # between the stored positions the map is a look-up table: the nearest stored posture
    mids = np.concatenate([0.5 * (s[1:, P] + s[:-1, P]) for s in seqs])
    q_true = arm.ik_path(mids, R=araujo.HAND_R)
    query = np.zeros((len(mids), 15))
    query[:, P] = mids
    q_look = lookup(net, query, search=[0, 1, 2])[:, Q]
    res.metrics["ik_lookup_midpoint_joint_rmse"] = float(np.sqrt(np.mean((q_look - q_true) ** 2)))
    return net


def _incremental_part(res: Result, seed: int) -> None:
    inc = incremental_learning(seed)
    res.metrics["incremental_recall_mse_before"] = inc["before"]
    res.metrics["incremental_recall_mse"] = inc["after"]
    res.metrics["incremental_new_recall_mse"] = inc["new"]
    res.metrics["incremental_stored_weights_change"] = inc["weights_change"]


def _figure_eight_part(res: Result, seed: int) -> None:
    x = araujo.figure_eight(49).states()
    T = 2 * (len(x) - 1)
    desired = continuation(x, 0, T, True)
    res.arrays["fig8_desired"] = x

    # K = 1 (the training values, Fig. 6's solid line)
    net1 = make_net(60, 1, seed)
    net1.learn(x, closed=True)
    r1 = recall(net1, x[0], T, plant=puma_plant, **RECALL)
    res.metrics["fig8_k1_recall_mse"] = float(trajectory_mse(r1.states[1:, P], desired[:, P]))
    res.arrays["fig8_k1_recalled"] = r1.states
    pairs = araujo.repeated_states(x)
    c = pairs[0][0]
    steps = [t for t in range(T) if (t % 48) in (pairs[0][0] - 1, pairs[0][1] - 1)]
    # at the crossing (the step whose input is the repeated state): the chosen successor, the
    # rejected one and their outputs y (Fig. 8)
    res.arrays["fig8_crossing_index"] = np.array(pairs[0])
    res.arrays["fig8_crossing_steps"] = np.array(steps) + 1
    # neuron -> the stored state it holds (K = 1: one neuron per distinct state)
    state_of = np.full(net1.N, -1)
    state_of[net1.winners[0][:-1, 0]] = np.arange(len(x) - 1)
    state_of[net1.winners[0][c, 0]] = c
    res.arrays["fig8_crossing_chosen"] = state_of[r1.output[np.array(steps) + 1]]
    res.arrays["fig8_crossing_rejected"] = state_of[r1.runner_up[np.array(steps) + 1]]
    res.arrays["fig8_crossing_y"] = r1.y[np.array(steps) + 1]
    res.metrics["fig8_crossing_neuron"] = int(net1.winners[0][c, 0])

    # K = 5: two laps and the branch at the crossing (Fig. 6, 8)
    cr = crossing_check(seed)
    res.metrics["fig8_neurons_used"] = cr["neurons_used"]
    res.metrics["fig8_recall_mse"] = cr["mse"]
    res.metrics["fig8_crossing_resolved"] = cr["resolved"]
    res.arrays["fig8_recalled"] = cr["states"]

    # depth 0 (no time-varying context): the crossing is a tie that context cannot break
    c0 = crossing_check(seed, K=1, depth=0)
    res.metrics["fig8_depth0_recall_mse"] = c0["mse"]
    res.metrics["fig8_depth0_crossings_right"] = [bool(t) for t in c0["taken"]]
    res.arrays["fig8_depth0_recalled"] = c0["states"]

    # with torques from the full inverse dynamics the crossing is no repeated 15-D state
    xd = araujo.figure_eight(49, torque="dynamic").states()
    netd = make_net(5 * 49 + 10, 5, seed)
    netd.learn(xd, closed=True)
    res.metrics["fig8_neurons_used_dynamic_torque"] = netd.n_used


def _fault_part(res: Result, cfg: dict, seed: int, progress: bool, sw: dict) -> None:
    # this seed: the figures' numbers
    f = fault_seed(seed, keep_states=True)
    ctx, sens = f["context"], f["sensory"]
    res.metrics["fig8_mse_5_of_49_dead"] = ctx["p"][1]
    res.metrics["fig8_mse_first_winners_dead"] = ctx["p"][2]
    res.metrics["fig8_mse_second_winners_dead"] = ctx["p"][3]
    res.metrics["fig8_faults_sensory_recognition"] = sens["p"]
    res.metrics["fault_joint_mse"] = ctx["q"]
    res.metrics["fault_torque_mse"] = ctx["tau"]
    names = ("5_of_49_dead", "first_winners_dead", "second_winners_dead")
    for k, name in enumerate(names, start=1):
        res.arrays["fig8_recalled_" + name] = f["context_states"][k]
        res.arrays["fig8_recalled_" + name + "_sensory"] = f["sensory_states"][k]
    res.arrays["fig8_dead_5_states"] = np.array(f["dead_states"])
    res.arrays["fault_mse_context"] = np.array([ctx["p"], ctx["q"], ctx["tau"]])
    res.arrays["fault_mse_sensory"] = np.array([sens["p"], sens["q"], sens["tau"]])
    # other seeds: how often each ordering holds
    seeds = config.spawn_seeds(seed, cfg["n_fault_seeds"])
    runs = _sweep(fault_seed, [{"seed": s} for s in seeds], progress=progress,
                  desc="araujo2002 faults", **sw)  # fmt: skip
    res.metrics["fault_n_seeds"] = len(seeds)
    res.metrics["fault_order_seed_fraction"] = {
        rule: float(np.mean([_rising(r[rule]["p"]) and r[rule]["p"][-1] < 1e-3 for r in runs]))
        for rule in RULES
    }
    res.metrics["fault_order_joint_torque_seed_fraction"] = {
        rule: float(np.mean([_rising(r[rule]["q"]) and _rising(r[rule]["tau"]) for r in runs]))
        for rule in RULES
    }
    res.arrays["fault_seed_mse_p"] = np.array([[r[rule]["p"] for rule in RULES] for r in runs])
    # the context rule's radius (our choice) on this seed
    sweep_r = {}
    for rad in RADII:
        sweep_r[str(rad)] = fault_seed(seed, rules=("context",), radius=rad)["context"]["p"]
    res.metrics["context_radius_sweep"] = sweep_r


def _noise_part(res: Result, cfg: dict, seed: int, progress: bool, sw: dict) -> None:
    sig2 = [float(v) for v in cfg["sigma2"]]
    trials, Ks, ns = cfg["trials"], cfg["K"], cfg["n_states"]
    jobs = [(n, K) for n in ns for K in Ks]
    seeds = config.spawn_seeds(seed, len(jobs))
    tasks = [{"n_states": n, "K": K, "sigma2": sig2, "trials": trials, "seed": s}
             for (n, K), s in zip(jobs, seeds)]  # fmt: skip
    out = _sweep(noise_curve, tasks, progress=progress, desc="araujo2002 noise", **sw)
    table = np.array([o["mse"] for o in out]).reshape(len(ns), len(Ks), len(sig2))
    used = np.array([o["neurons_used"] for o in out]).reshape(len(ns), len(Ks))
    res.arrays["noise_sigma2"] = np.asarray(sig2)
    res.arrays["noise_mse"] = table
    res.arrays["noise_neurons_used"] = used
    res.metrics["noise_mse_table"] = {
        "sigma2": sig2,
        "n_states": list(ns),
        "K": list(Ks),
        "trials": trials,
        "mse": table.tolist(),  # [n_states][K][sigma2], m^2
        "curve_mean": table.mean(axis=2).tolist(),  # Table I: mean of each curve
        "curve_var": table.var(axis=2).tolist(),  # Table I: variance of each curve
        "neurons_used": used.tolist(),
    }
    fits = {n: {K: line_fit(sig2, table[i, k]) for k, K in enumerate(Ks)} for i, n in enumerate(ns)}
    res.metrics["noise_slope_by_K"] = {K: fits[49][K][0] for K in Ks}
    res.metrics["noise_linearity_r2_by_K"] = {K: fits[49][K][1] for K in Ks}
    res.metrics["noise_slope_by_states_and_K"] = {n: {K: fits[n][K][0] for K in Ks} for n in ns}
    res.metrics["fig10_k_pattern"] = {n: table[i].mean(axis=1).tolist() for i, n in enumerate(ns)}


def _bptt_part(res: Result, cfg: dict, seed: int, progress: bool) -> None:
    from seqbook.nn.batch import next_step_batch
    from seqbook.nn.ctrnn import CTRNN
    from seqbook.nn.optim import Adam
    from seqbook.nn.train import fit

    S = np.stack([o.states() for o in araujo.open_trajectories()])  # (3, 10, 15)
    flat = S.reshape(-1, 15)
    lo, span = flat.min(axis=0), flat.max(axis=0) - flat.min(axis=0)
    span = np.where(span > 1e-9, span, 1.0)
    Z = (S - lo) / span
    batch = next_step_batch(Z)
    var = float(np.mean((batch.targets - batch.targets.reshape(-1, 15).mean(axis=0)) ** 2))
    target = 0.01 * var  # "1 % MSE": 1 % of the targets' variance
    rnn = CTRNN(15, 20, 15, tau=1.0, activation="tanh", readout="linear", rng=config.rng(seed))
    t0 = time.perf_counter()
    hist = fit(
        rnn, batch, Adam(0.01), epochs=cfg["bptt_epochs"],
        callback=lambda e, loss: loss < target, progress=progress, desc="BPTT 15-20-15",
    )  # fmt: skip
    res.metrics["bptt_rnn_seconds"] = time.perf_counter() - t0
    res.metrics["bptt_rnn_epochs"] = len(hist)
    final = float(np.mean((rnn.forward(batch.inputs)["y"] - batch.targets) ** 2))
    res.metrics["bptt_rnn_final_mse"] = final
    res.metrics["bptt_rnn_target_mse"] = target
    res.metrics["bptt_speed_ratio"] = res.metrics["bptt_rnn_seconds"] / max(
        res.metrics["train_seconds"], 1e-9
    )
    res.arrays["bptt_loss"] = hist
    gen = rnn.generate(Z[:, 0], steps=9)["y"] * span + lo
    res.metrics["bptt_rnn_recall_mse"] = float(
        np.mean(np.sum((gen[..., P] - S[:, 1:, P]) ** 2, -1))
    )
    # half-way, with the same past window as the self-organising network: from zero potentials
    # the network reads states 1-3 (teacher forced), then runs closed-loop from state 4
    D = NET["depth"]
    warm = rnn.forward(Z[:, 4 - D : 4], u_init=np.zeros((3, rnn.N)))
    mid = rnn.generate(Z[:, 4], steps=5, u_init=warm["u"][:, -1])["y"] * span + lo
    res.metrics["bptt_rnn_midway_recall_mse"] = float(
        np.mean(np.sum((mid[..., P] - S[:, 5:, P]) ** 2, -1))
    )
    res.arrays["bptt_midway"] = mid
    # ... and without a past (zero potentials at state 4)
    mid0 = rnn.generate(Z[:, 4], steps=5, u_init=np.zeros((3, rnn.N)))["y"] * span + lo
    res.metrics["bptt_rnn_midway_no_window_mse"] = float(
        np.mean(np.sum((mid0[..., P] - S[:, 5:, P]) ** 2, -1))
    )
    res.arrays["bptt_midway_no_window"] = mid0


def run(scale: str = "book", seed: int = 0, progress: bool = True, *, jobs: int = 1,
        scheduler=None, cache_dir=None) -> Result:  # fmt: skip
    """Run the experiment at ``scale`` (quick | book | paper); see the module docstring.

    ``jobs``, ``scheduler`` and ``cache_dir`` go to ``seqbook.parallel.sweep`` for the fault
    seeds and the noise curves (results do not depend on them).
    """
    cfg = settings(scale)
    sw = {"jobs": jobs, "scheduler": scheduler, "cache_dir": cache_dir}
    res = Result()
    res.metrics["scale"] = scale
    _open_part(res, seed)
    _incremental_part(res, seed)
    _figure_eight_part(res, seed)
    _fault_part(res, cfg, seed, progress, sw)
    _noise_part(res, cfg, seed, progress, sw)
    _bptt_part(res, cfg, seed, progress)
    _claims(res)
    return res


def _claims(res: Result) -> None:
    m = res.metrics
    res.add_claim(
        "three open trajectories of 10 states sharing the final state use 28 neurons (K = 1)",
        28, m["open_neurons_used"], m["open_neurons_used"] == 28,
        id="open_neurons", source=f"{SOURCE}, §III-2",
        criterion="neurons used == 28 (30 states, the shared final state stored once)",
    )  # fmt: skip
    res.add_claim(
        "open trajectories are recalled exactly (K = 1): MSE = 0 [m²]",
        0.0, m["open_recall_mse"], m["open_recall_mse"] < 1e-20,
        id="open_exact", source=f"{SOURCE}, §III-1, Figs. 4-5",
        criterion="mean position MSE < 1e-20 m² (zero up to round-off)",
    )  # fmt: skip
    before, after = m["incremental_recall_mse_before"], m["incremental_recall_mse"]
    res.add_claim(
        "learning a new trajectory (the figure-eight) does not disturb the stored ones",
        "no interference", {"stored before": before, "stored after": after,
                            "new": m["incremental_new_recall_mse"]},
        bool(max(after) < 1e-20 and max(before) < 1e-20
             and m["incremental_new_recall_mse"] < 1e-20),
        id="incremental", source=f"{SOURCE}, §II-C",
        criterion="the 3 stored trajectories' MSE < 1e-20 m² before and after, and the new one's",
    )  # fmt: skip
    res.add_claim(
        "the figure-eight takes the right branch at the crossing on both laps (K = 5)",
        True, m["fig8_crossing_resolved"], m["fig8_crossing_resolved"],
        id="crossing", source=f"{SOURCE}, §III-3, Fig. 8",
        criterion="at all 4 crossings of two laps the recalled position is nearest to the right "
        "successor",
    )  # fmt: skip
    right = m["fig8_depth0_crossings_right"]
    res.add_claim(
        "without time-varying context (D = 0) the crossing is not resolved",
        "context needed", {f"crossings right (of {len(right)})": sum(right),
                           "MSE": m["fig8_depth0_recall_mse"]},
        bool(not all(right) and m["fig8_depth0_recall_mse"] > 1e-3),
        id="depth0_fails", source=f"{SOURCE}, §III-3 (the role of c_v at the crossing)",
        criterion="D = 0: at least one of the 4 crossings wrong and position MSE > 1e-3 m²",
    )  # fmt: skip
    e = [m["fig8_recall_mse"], m["fig8_mse_5_of_49_dead"], m["fig8_mse_first_winners_dead"],
         m["fig8_mse_second_winners_dead"]]  # fmt: skip
    frac = m["fault_order_seed_fraction"]
    res.add_claim(
        "faults (our context winner rule): error rises none < 5 of 49 first winners dead < all "
        "first winners dead < first and second dead, and the third winners still recall",
        "rising", {"this seed": e, "fraction of seeds": frac["context"]},
        bool(frac["context"] >= 0.8),
        id="fault_order", source=f"{SOURCE}, §III-3, Fig. 6",
        criterion=f"the order holds (strictly rising, last < 1e-3 m²) in ≥ 80 % of "
        f"{m['fault_n_seeds']} seeds",
    )  # fmt: skip
    res.add_claim(
        "the same faults with the paper's rule (winner = nearest neuron by sensory distance)",
        "rising", {"this seed": m["fig8_faults_sensory_recognition"],
                   "fraction of seeds": frac["sensory"]},
        bool(frac["sensory"] >= 0.8),
        id="fault_order_sensory", source=f"{SOURCE}, §II-E, §III-3, Fig. 6",
        criterion=f"the order holds in ≥ 80 % of {m['fault_n_seeds']} seeds",
    )  # fmt: skip
    fjt = m["fault_order_joint_torque_seed_fraction"]
    res.add_claim(
        "the same fault ordering for the joint angles and the torques (context rule)",
        "same behaviour", {"joints [rad²]": m["fault_joint_mse"],
                           "torques [(N m)²]": m["fault_torque_mse"],
                           "fraction of seeds": fjt["context"]},
        bool(fjt["context"] >= 0.8),
        id="fault_joints_torques", source=f"{SOURCE}, §III-3, Fig. 7",
        criterion=f"joint and torque MSE both strictly rising in ≥ 80 % of {m['fault_n_seeds']} "
        "seeds",
    )  # fmt: skip
    sl = m["noise_slope_by_K"]
    res.add_claim(
        "49 states: the error is flat in σ² for low K and grows for high K (sensitivity = "
        "slope of the error against σ²)",
        "flat K ≤ 2, linear K ≥ 3", {"slope per K [m²]": [sl[k] for k in sorted(sl)],
                                      "ratio": slope_ratio(sl)},
        k_pattern_holds(sl),
        id="noise_slope_k", source=f"{SOURCE}, §III (noise), Fig. 9",
        criterion=f"mean slope(K ≥ 3) > 0 and > {SLOPE_FACTOR:g} × mean slope(K ≤ 2)",
    )  # fmt: skip
    r2 = m["noise_linearity_r2_by_K"]
    res.add_claim(
        "49 states: for high K the error follows a linear trend in σ²",
        "linear", [r2[k] for k in HIGH_K],
        bool(all(np.isfinite(r2[k]) and r2[k] >= 0.8 for k in HIGH_K)),
        id="noise_linear_high_k", source=f"{SOURCE}, §III (noise), Fig. 9",
        criterion="R² of the least-squares line ≥ 0.8 for each K ≥ 3",
    )  # fmt: skip
    sn = m["noise_slope_by_states_and_K"]
    res.add_claim(
        "25 and 97 states: the same K pattern as at 49 states",
        "same as Fig. 9", {n: slope_ratio(sn[n]) for n in (25, 97)},
        bool(k_pattern_holds(sn[25]) and k_pattern_holds(sn[97])),
        id="fig10_k_pattern", source=f"{SOURCE}, §III (sampling rate), Fig. 10",
        criterion=f"at 25 and at 97 states: mean slope(K ≥ 3) > {SLOPE_FACTOR:g} × mean "
        "slope(K ≤ 2)",
    )  # fmt: skip
    kp = m["fig10_k_pattern"]
    excess = {n: float(np.mean([kp[n][k - 1] for k in HIGH_K]) -
                       np.mean([kp[n][k - 1] for k in LOW_K])) for n in (25, 97)}  # fmt: skip
    res.add_claim(
        "a high K costs more at a high sampling rate than at a low one",
        "high K with many states performs poorly", excess,
        bool(excess[97] > excess[25]),
        id="k_rate_tradeoff", source=f"{SOURCE}, §V",
        criterion="mean error(K ≥ 3) − mean error(K ≤ 2) larger at 97 states than at 25 [m²]",
    )  # fmt: skip
    t = m["noise_mse_table"]
    cm = np.asarray(t["curve_mean"]).mean(axis=1)  # per sampling rate, mean over K
    cv = np.asarray(t["curve_var"]).mean(axis=1)
    res.add_claim(
        "Table I: the mean and variance of the error curves grow as the sampling rate falls "
        "(25 > 49 > 97 states)",
        "25 > 49 > 97", {"mean": cm.tolist(), "variance": cv.tolist()},
        bool(cm[0] > cm[1] > cm[2] and cv[0] > cv[1] > cv[2]),
        id="table1_rate", source=f"{SOURCE}, §III (sampling rate), Table I",
        criterion="curve mean and curve variance (averaged over K) strictly fall from 25 to 49 "
        "to 97 states",
    )  # fmt: skip
    res.add_claim(
        "searching on positions only maps them to the stored joint angles and torques (IK)",
        "exact on the trajectory", m["ik_mapping_joint_error"],
        bool(m["ik_mapping_joint_error"] < 1e-20 and m["ik_mapping_torque_error"] < 1e-20),
        id="ik_mapping", source=f"{SOURCE}, §II-G",
        criterion="joint [rad²] and torque [(N m)²] squared errors of the read-out < 1e-20",
    )  # fmt: skip
    ratio = m["bptt_speed_ratio"]
    res.add_claim(
        "one pass is much faster than BPTT to 1 % MSE (paper: ~5 s vs ~1 h, 720×)",
        720, ratio, bool(ratio >= 10),
        id="faster_than_bptt", source=f"{SOURCE}, §III-2",
        criterion="BPTT seconds / one-pass seconds ≥ 10 (times on this machine)",
    )  # fmt: skip
    res.add_claim(
        "the BPTT network reaches 1 % MSE (training stops there, so this says only that it got "
        "there within the epoch budget)",
        0.01, {"final": m["bptt_rnn_final_mse"], "target": m["bptt_rnn_target_mse"],
               "epochs": m["bptt_rnn_epochs"]},
        bool(m["bptt_rnn_final_mse"] <= m["bptt_rnn_target_mse"] * 1.05),
        id="bptt_target", source=f"{SOURCE}, §III-2",
        criterion="final MSE ≤ 1.05 × target (1 % of the targets' variance, scaled units)",
    )  # fmt: skip
    res.add_claim(
        "recall can start from an intermediate state; the recurrent network cannot (both get "
        "the same 3 past states)",
        "selforg yes, RNN no",
        {"selforg [m²]": m["selforg_midway_recall_mse"],
         "RNN [m²]": m["bptt_rnn_midway_recall_mse"]},
        bool(m["selforg_midway_recall_mse"] < 1e-6 and m["bptt_rnn_midway_recall_mse"] > 1e-4),
        id="midway", source=f"{SOURCE}, §II-E, §III-2",
        criterion="from state 4 with states 1-3 as past: selforg MSE < 1e-6 m² (1 mm RMS) and "
        "RNN MSE > 1e-4 m² (1 cm RMS)",
    )  # fmt: skip
