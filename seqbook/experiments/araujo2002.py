"""Araújo & Barreto (2002), Sec. III: a self-organising memory of PUMA 560 trajectories.

What is run (trajectories from ``seqbook.tasks.araujo``, network ``seqbook.selforg``):

1. three open trajectories of 10 states sharing their last state, K = 1: neurons used, recall
   error, time of the single training pass, recall started half-way;
2. the closed figure-eight of 49 states (one repeated state, the crossing), K = 5: recall over
   two laps, the branch taken at the crossing, and neuron faults (the first winners of 5
   states, all first winners, all first and second winners);
3. sensor noise (σ² on a grid, in units of each component's range) × K = 1..5 × 25, 49 and 97
   states: recall error curves over one lap and their mean and variance (Fig. 9, 10, Table I),
   with the paper's sensory-only recognition of the winner;
4. the projection mapping: search on positions only, read out joint angles and torques;
5. the comparison with a 15-20-15 recurrent network trained by BPTT (``seqbook.nn.CTRNN`` with
   τ = 1, an Elman network) on the same three trajectories.

The loop of recall is closed through the arm model: the network's output (the next
``[p; θ; τ]``) is sent to the arm, which moves to the commanded joint angles; the sensors then
read the wrist position (forward kinematics), the joint angles and the torque that holds the
posture (gravity load), optionally with noise, and this is the network's next input.

Recall error (Sec. III): ``MSE = (1/T) Σ_t ||p̂(t) − p(t)||²`` of the wrist position [m²],
step by step against the stored trajectory (an open trajectory that ended early stays at its
last state).

Choices that are ours (the paper's values are lost or not given): memory depth D = 3,
a_min = 0.9, β = 1e3, ε = 1e-6 (scaled units), the via-points and the figure-eight (see
``seqbook.tasks.araujo``), noise in scaled units, "1 % MSE" read as a mean squared error of
1 % of the targets' variance.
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
#: recall settings: the winner is the copy stored in the present context (our extension, see
#: ``seqbook.selforg.recall``); the paper's sensory-only recognition is run for the faults too
RECALL = {"recognise": "context"}
#: the noise curves use the paper's rule: the winner is the nearest neuron (sensory distance)
NOISE_RECALL = {"recognise": "sensory"}
P = slice(0, 3)


def settings(scale: str) -> dict:
    """The sizes that change with the scale."""
    config.check_scale(scale)
    return {
        "sigma2": config.by_scale(
            [0.0, 1e-3, 1e-2],
            [0.0, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2],
            [0.0, 1e-5, 3e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2],
            scale,
        ),
        "trials": config.by_scale(3, 20, 100, scale),
        "n_states": [25, 49, 97],
        "K": [1, 2, 3, 4, 5],
        "bptt_epochs": config.by_scale(2000, 20000, 200000, scale),
    }


def puma_plant(cmd: np.ndarray) -> np.ndarray:
    """The arm in the loop: go to the commanded joint angles, read ``[p; θ; τ]``.

    ``cmd`` (B, 15) → (B, 15): ``p`` from forward kinematics, ``τ`` the gravity load that holds
    the posture (quasi-static torques).
    """
    q = cmd[:, arm.Q_SLICE]
    return np.hstack([pm.fkine(q)[:, :3, 3], q, pm.gravload(q)])


def noisy_sensor(sigma2: np.ndarray, span: np.ndarray, rng: np.random.Generator):
    """``sense(x) = x + sqrt(σ²_b) · span · ξ``, ξ ~ N(0, I): noise of variance σ² in units of
    each component's range; ``sigma2`` has one value per run of the batch, shape (B,)."""
    sd = np.sqrt(np.asarray(sigma2, dtype=float))[:, None] * span[None]

    def sense(x):
        return x + sd * rng.standard_normal(x.shape)

    return sense


def make_net(n_neurons: int, K: int, seed: int, **kw) -> SequenceMemory:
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


def _open_part(res: Result, seed: int) -> SequenceMemory:
    op = araujo.open_trajectories()
    seqs = [o.states() for o in op]
    net = make_net(40, 1, seed)
    t0 = time.perf_counter()
    net.learn(seqs)
    res.metrics["train_seconds"] = time.perf_counter() - t0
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
    # recall started half-way, from state 4, without its past (Sec. III-2)
    mid = [recall(net, s[4], len(s) - 5, plant=puma_plant, **RECALL) for s in seqs]
    res.metrics["selforg_midway_recall_mse"] = float(
        np.mean([trajectory_mse(r.states[1:, P], s[5:, P]) for r, s in zip(mid, seqs)])
    )
    # projection mapping (Sec. II-G): search on positions, read out joint angles and torques
    ik = [recall(net, s[0], len(s) - 1, plant=puma_plant, search=[0, 1, 2], **RECALL) for s in seqs]
    dq = np.concatenate([r.commands[:, arm.Q_SLICE] - s[1:, arm.Q_SLICE] for r, s in zip(ik, seqs)])
    dtau = np.concatenate(
        [r.commands[:, arm.TAU_SLICE] - s[1:, arm.TAU_SLICE] for r, s in zip(ik, seqs)]
    )
    res.metrics["ik_mapping_joint_error"] = float(np.mean(np.sum(dq**2, axis=1)))
    res.metrics["ik_mapping_torque_error"] = float(np.mean(np.sum(dtau**2, axis=1)))
    # between the stored positions the map is a look-up table: the nearest stored posture
    mids = np.concatenate([0.5 * (s[1:, P] + s[:-1, P]) for s in seqs])
    q_true = arm.ik_path(mids, R=araujo.HAND_R)
    query = np.zeros((len(mids), 15))
    query[:, P] = mids
    q_look = lookup(net, query, search=[0, 1, 2])[:, arm.Q_SLICE]
    res.metrics["ik_lookup_midpoint_joint_rmse"] = float(np.sqrt(np.mean((q_look - q_true) ** 2)))
    return net


def _figure_eight_part(res: Result, seed: int, rng: np.random.Generator) -> None:
    x = araujo.figure_eight(49).states()
    T = 2 * (len(x) - 1)
    desired = continuation(x, 0, T, True)
    res.arrays["fig8_desired"] = x

    def run(n, recognise=RECALL["recognise"]):
        r = recall(n, x[0], T, plant=puma_plant, recognise=recognise)
        return float(trajectory_mse(r.states[1:, P], desired[:, P])), r

    # K = 1 (the training values) and K = 5
    net1 = make_net(60, 1, seed)
    net1.learn(x, closed=True)
    m1, r1 = run(net1)
    res.metrics["fig8_k1_recall_mse"] = m1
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

    net = make_net(5 * 49 + 10, 5, seed)
    (w,) = net.learn(x, closed=True)
    res.metrics["fig8_neurons_used"] = net.n_used
    m, r = run(net)
    res.metrics["fig8_recall_mse"] = m
    res.arrays["fig8_recalled"] = r.states
    taken = crossing_taken(r.states, x)
    res.metrics["fig8_crossing_resolved"] = bool(len(taken) == 4 and all(taken))
    dead_5 = rng.choice(48, size=5, replace=False)
    cases = {
        "fig8_mse_5_of_49_dead": w[np.sort(dead_5), 0],
        "fig8_mse_first_winners_dead": w[:, 0],
        "fig8_mse_second_winners_dead": w[:, :2].ravel(),
    }
    for name, dead in cases.items():
        broken = net.copy()
        broken.disable(dead)
        m_f, r_f = run(broken)
        res.metrics[name] = m_f
        res.arrays[name.replace("_mse", "_recalled")] = r_f.states
    res.arrays["fig8_dead_5_states"] = np.sort(dead_5)
    # the same faults with the paper's sensory-only recognition of the winner
    sens = [run(net, "sensory")[0]]
    for dead in cases.values():
        broken = net.copy()
        broken.disable(dead)
        sens.append(run(broken, "sensory")[0])
    res.metrics["fig8_faults_sensory_recognition"] = sens
    # depth 0 (no time-varying context) for comparison: the crossing is a coin toss
    net0 = make_net(60, 1, seed, depth=0)
    net0.learn(x, closed=True)
    m0, r0 = run(net0)
    res.metrics["fig8_depth0_recall_mse"] = m0
    res.arrays["fig8_depth0_recalled"] = r0.states
    # with torques from the full inverse dynamics the crossing is no repeated 15-D state
    xd = araujo.figure_eight(49, torque="dynamic").states()
    netd = make_net(5 * 49 + 10, 5, seed)
    netd.learn(xd, closed=True)
    res.metrics["fig8_neurons_used_dynamic_torque"] = netd.n_used


def _noise_part(res: Result, cfg: dict, seed: int, rng, progress: bool) -> None:
    sig2 = np.asarray(cfg["sigma2"], dtype=float)
    trials, Ks, ns = cfg["trials"], cfg["K"], cfg["n_states"]
    table = np.zeros((len(ns), len(Ks), len(sig2)))
    used = np.zeros((len(ns), len(Ks)), dtype=int)
    jobs = [(i, n, k, K) for i, n in enumerate(ns) for k, K in enumerate(Ks)]
    it = jobs
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(jobs, desc="araujo2002 noise", leave=False)
    for i, n, k, K in it:
        x = araujo.figure_eight(n).states()
        net = make_net(K * n + 10, K, seed)
        net.learn(x, closed=True)
        used[i, k] = net.n_used
        s2 = np.repeat(sig2, trials)
        sense = noisy_sensor(s2, net.span, rng)
        start = sense(np.repeat(x[:1], len(s2), axis=0))
        T = n - 1
        r = recall(net, start, T, plant=puma_plant, sense=sense, **NOISE_RECALL)
        mse = trajectory_mse(r.states[:, 1:, P], continuation(x, 0, T, True)[:, P])
        table[i, k] = mse.reshape(len(sig2), trials).mean(axis=1)
    res.arrays["noise_sigma2"] = sig2
    res.arrays["noise_mse"] = table
    res.arrays["noise_neurons_used"] = used
    res.metrics["noise_mse_table"] = {
        "sigma2": sig2.tolist(),
        "n_states": list(ns),
        "K": list(Ks),
        "trials": trials,
        "mse": table.tolist(),  # [n_states][K][sigma2], m^2
        "curve_mean": table.mean(axis=2).tolist(),  # Table I: mean of each curve
        "curve_var": table.var(axis=2).tolist(),  # Table I: variance of each curve
        "neurons_used": used.tolist(),
    }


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
    res.arrays["bptt_loss"] = hist
    gen = rnn.generate(Z[:, 0], steps=9)["y"] * span + lo
    res.metrics["bptt_rnn_recall_mse"] = float(
        np.mean(np.sum((gen[..., P] - S[:, 1:, P]) ** 2, -1))
    )
    mid = rnn.generate(Z[:, 4], steps=5)["y"] * span + lo
    res.metrics["bptt_rnn_midway_recall_mse"] = float(
        np.mean(np.sum((mid[..., P] - S[:, 5:, P]) ** 2, -1))
    )
    res.arrays["bptt_midway"] = mid


def run(scale: str = "book", seed: int = 0, progress: bool = True) -> Result:
    """Run the experiment at ``scale`` (quick | book | paper); see the module docstring."""
    cfg = settings(scale)
    rng = config.rng(seed)
    res = Result()
    res.metrics["scale"] = scale
    _open_part(res, seed)
    _figure_eight_part(res, seed, rng)
    _noise_part(res, cfg, seed, rng, progress)
    _bptt_part(res, cfg, seed, progress)
    _claims(res)
    return res


def _claims(res: Result) -> None:
    m = res.metrics
    res.add_claim(
        "three open trajectories of 10 states sharing the final state use 28 neurons",
        28, m["open_neurons_used"], m["open_neurons_used"] == 28,
    )  # fmt: skip
    res.add_claim(
        "open trajectories are recalled exactly (K = 1): MSE = 0 [m²]",
        0.0, m["open_recall_mse"], m["open_recall_mse"] < 1e-20,
    )  # fmt: skip
    res.add_claim(
        "the figure-eight takes the right branch at the crossing on both laps (K = 5)",
        True, m["fig8_crossing_resolved"], m["fig8_crossing_resolved"],
    )  # fmt: skip
    res.add_claim(
        "without time-varying context (D = 0) the crossing is not resolved (higher error)",
        "context needed", f"{m['fig8_depth0_recall_mse']:.3g} vs {m['fig8_k1_recall_mse']:.3g}",
        m["fig8_depth0_recall_mse"] > 100 * max(m["fig8_k1_recall_mse"], 1e-12),
    )  # fmt: skip
    e = [m["fig8_recall_mse"], m["fig8_mse_5_of_49_dead"], m["fig8_mse_first_winners_dead"],
         m["fig8_mse_second_winners_dead"]]  # fmt: skip
    res.add_claim(
        "fault tolerance: error rises from no faults < 5 of 49 first winners dead < all first "
        "winners dead < first and second winners dead (winner recognised in context, ours)",
        "rising", e, bool(np.all(np.diff(e) > 0) and e[-1] < 1e-3),
    )  # fmt: skip
    es = m["fig8_faults_sensory_recognition"]
    res.add_claim(
        "the same with the winner recognised by sensory distance only (the paper's text)",
        "rising", es, bool(np.all(np.diff(es) > 0) and es[-1] < 1e-3),
    )  # fmt: skip
    t = m["noise_mse_table"]
    mse = np.asarray(t["mse"])
    rising = mse[:, :, -1] > mse[:, :, 0]
    res.add_claim(
        "recall error grows with the noise variance σ² (mean over K and sampling rates; share of "
        "the 15 curves that end higher than they start)",
        "grows",
        f"{mse[:, :, -1].mean():.3g} vs {mse[:, :, 0].mean():.3g} at σ² = 0; "
        f"{rising.mean():.0%} of curves rise",
        bool(mse[:, :, -1].mean() > mse[:, :, 0].mean() and rising.mean() >= 0.8),
    )
    i49 = t["n_states"].index(49)
    Ks = np.asarray(t["K"])
    lowK, highK = mse[i49, Ks <= 2].mean(), mse[i49, Ks >= 3].mean()
    res.add_claim(
        "K >= 3 is more sensitive to noise than K <= 2 (49 states, mean over σ²)",
        "K >= 3 higher", f"{highK:.3g} vs {lowK:.3g}", highK > lowK,
    )  # fmt: skip
    cm = np.asarray(t["curve_mean"]).mean(axis=1)  # per sampling rate, mean over K
    cv = np.asarray(t["curve_var"]).mean(axis=1)
    res.add_claim(
        "Table I: the mean and variance of the error curves grow as the sampling rate falls "
        "(25 > 49 > 97 states)",
        "25 > 49 > 97", f"mean {[f'{v:.3g}' for v in cm]}, var {[f'{v:.3g}' for v in cv]}",
        bool(cm[0] > cm[1] > cm[2] and cv[0] > cv[1] > cv[2]),
    )  # fmt: skip
    used = np.asarray(t["neurons_used"])
    res.add_claim(
        "more states need more neurons",
        "25 < 49 < 97", used[:, 0].tolist(), bool(np.all(np.diff(used, axis=0) > 0)),
    )  # fmt: skip
    res.add_claim(
        "searching on positions only maps them to the stored joint angles and torques (IK)",
        "exact on the trajectory", m["ik_mapping_joint_error"], m["ik_mapping_joint_error"] < 1e-20,
    )  # fmt: skip
    res.add_claim(
        "one pass is much faster than BPTT to 1 % MSE (paper: ~5 s vs ~1 h)",
        "5 s vs 1 h", f"{m['train_seconds']:.2g} s vs {m['bptt_rnn_seconds']:.2g} s",
        m["train_seconds"] < m["bptt_rnn_seconds"],
    )  # fmt: skip
    res.add_claim(
        "the BPTT network reaches 1 % MSE",
        "1 %", f"{m['bptt_rnn_final_mse']:.3g} (target {m['bptt_rnn_target_mse']:.3g})",
        m["bptt_rnn_final_mse"] <= m["bptt_rnn_target_mse"] * 1.05,
    )  # fmt: skip
    res.add_claim(
        "recall can start from an intermediate state; the recurrent network cannot",
        "selforg yes, RNN no",
        f"{m['selforg_midway_recall_mse']:.3g} vs {m['bptt_rnn_midway_recall_mse']:.3g} m²",
        m["selforg_midway_recall_mse"] < 1e-20
        and m["bptt_rnn_midway_recall_mse"] > 100 * max(m["selforg_midway_recall_mse"], 1e-12),
    )  # fmt: skip
