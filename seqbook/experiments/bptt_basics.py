"""Chapter 03: the measured facts behind BPTT in a CTRNN (Tani et al. 2008 §3.1; Tani 2014 Eq. 6-8).

Five small measurements, each with a statement of the papers or of the theory to compare with:

1. **Gradient check** — the hand-written BPTT of :class:`seqbook.nn.CTRNN` (mixed τ, learned
   initial states, closed-loop mix) against central differences.
2. **Initial states select sequences** (Tani et al. 2008, §3.1) — four 2-D sequences that all
   start at the same point are learned with one initial state ``c0`` each; each ``c0``
   regenerates its own sequence in closed loop, and a swapped ``c0`` does not. Trained once with
   open-loop inputs (teacher forcing) and once in closed loop; a noisy copy of one sequence is
   recognised by searching ``c0`` with the weights frozen.
3. **Error decay through time** (Tani 2014, Eq. 6-7) — ``||∂E/∂u_{T-k}||`` against the distance
   ``k`` from a loss at the last step, for several τ, measured with the library's own BPTT.
4. **τ and the longest learnable lag** — "remember the first input for L steps" (a value in
   [-1, 1], then Gaussian distractor inputs, target only at the last step), trained with the
   papers' rule (gradient descent with momentum) for τ = 1 (Elman) and τ > 1.

Protocol choices (not from the papers): sizes, sequence shapes, learning rates, epochs and the
success threshold (normalised MSE < 0.5 in at least 2 of 3 seeds) are textbook choices.
"""

from __future__ import annotations

import numpy as np

from seqbook import config
from seqbook.experiments import Result
from seqbook.nn import CTRNN, SGD, Adam, Batch, fit, gradcheck, next_step_batch, worst

DESCRIPTION = "BPTT in a CTRNN: gradient check, initial states, open/closed loop, τ vs memory"

#: time constants of the units in the initial-state network: 20 fast (τ = 2) and 10 slow (τ = 8)
TAU_MIXED = np.r_[np.full(20, 2.0), np.full(10, 8.0)]
#: learned-initial-state units of that network (the slow ones)
C0_UNITS = np.arange(20, 30)


# ----------------------------------------------------------------------------- data
def sequences(T: int = 60) -> np.ndarray:
    """Four 2-D teaching sequences that all start at (0, 0), shape (4, T + 1, 2).

    A circle run one way, the same circle run the other way, a figure eight and its mirror
    image (the trajectories part from the first step on, so the first input is the same for
    all four and only the initial state can tell them apart).
    """
    if T < 2:
        raise ValueError(f"T must be at least 2, got {T}")
    ph = 2 * np.pi * np.arange(T + 1) / 30.0
    s = [
        np.stack([0.7 * np.sin(ph), 0.7 * (1 - np.cos(ph))], -1),
        np.stack([-0.7 * np.sin(ph), 0.7 * (1 - np.cos(ph))], -1),
        np.stack([0.7 * np.sin(2 * ph), -0.5 * (1 - np.cos(ph))], -1),
        np.stack([-0.7 * np.sin(2 * ph), -0.5 * (1 - np.cos(ph))], -1),
    ]
    return np.stack(s)


def recall_task(rng: np.random.Generator, B: int, lag: int, sigma: float = 0.2):
    """ "Remember the first input for ``lag`` steps": a batch and the cues.

    ``x_0 = c ~ U(-1, 1)``, ``x_t ~ N(0, sigma^2)`` for ``1 <= t <= lag``; the target ``c``
    counts only at the last step ``t = lag``.

    Returns
    -------
    batch : Batch
        inputs (B, lag + 1, 1), targets (B, lag + 1, 1), mask 1 only at the last step.
    cue : ndarray, shape (B,)
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    if lag < 1:
        raise ValueError(f"lag must be >= 1, got {lag}")
    cue = rng.uniform(-1.0, 1.0, size=B)
    X = sigma * rng.standard_normal((B, lag + 1, 1))
    X[:, 0, 0] = cue
    Y = np.zeros((B, lag + 1, 1))
    Y[:, -1, 0] = cue
    mask = np.zeros((B, lag + 1))
    mask[:, -1] = 1.0
    return Batch(X, Y, mask), cue


# ----------------------------------------------------------------------------- measurements
def gradient_check(seed: int = 0) -> dict:
    """:func:`seqbook.nn.gradcheck` of a small CTRNN (mixed τ, c0, closed-loop mix 0.5)."""
    rng = config.rng(seed)
    net = CTRNN(2, 6, 2, tau=[1.0, 2.0, 3.0, 5.0, 8.0, 20.0], n_seq=3, c0_units=[3, 4, 5], rng=rng)
    for k in ("b", "b_out", "c0"):
        net.params[k][...] = 0.3 * rng.standard_normal(net.params[k].shape)
    X = 0.5 * rng.standard_normal((3, 12, 2))
    batch = Batch(X[:, :-1], X[:, 1:], index=np.array([0, 1, 2]))
    return gradcheck(lambda p: net.loss_and_grad(batch, mix=0.5), net.params, rng, n_entries=12)


def initial_state_net(seed: int = 0) -> CTRNN:
    """The untrained 30-unit CTRNN of the initial-state experiment (4 sequences, 10 c0 units)."""
    return CTRNN(2, 30, 2, tau=TAU_MIXED, n_seq=4, c0_units=C0_UNITS, rng=config.rng(seed))


def train_initial_states(seqs: np.ndarray, mix: float, epochs: int, seed: int = 0, progress=False):
    """Train weights and one initial state per sequence; ``mix`` 0 = open loop, 1 = closed loop.

    Returns
    -------
    net : CTRNN
    history : ndarray, shape (epochs,)
    """
    net = initial_state_net(seed)
    batch = next_step_batch(seqs)
    hist = fit(
        net,
        batch,
        Adam(0.01, clip=1.0),
        epochs,
        loss_kwargs={"mix": mix},
        progress=progress,
        desc=f"initial states, mix={mix}",
    )
    return net, hist


def closed_loop_rmse(net: CTRNN, seqs: np.ndarray, index=None, u_init=None) -> np.ndarray:
    """RMSE between closed-loop generation from ``seqs[:, 0]`` and ``seqs[:, 1:]``, shape (B,).

    ``index`` chooses the learned initial state of each row (default: its own).
    """
    B, T1, _ = seqs.shape
    idx = np.arange(B) if index is None and u_init is None else index
    y = net.generate(seqs[:, 0], T1 - 1, index=idx, u_init=u_init)["y"]
    return np.sqrt(((y - seqs[:, 1:]) ** 2).mean(axis=(1, 2)))


def open_loop_rmse(net: CTRNN, seqs: np.ndarray) -> np.ndarray:
    """RMSE of the one-step predictions with the true inputs (teacher forcing), shape (B,)."""
    y = net.forward(seqs[:, :-1], index=np.arange(seqs.shape[0]))["y"]
    return np.sqrt(((y - seqs[:, 1:]) ** 2).mean(axis=(1, 2)))


def error_decay(net: CTRNN, inputs: np.ndarray, k_max: int, u_init=None) -> np.ndarray:
    """``||∂E/∂u_{T-1-k}||`` for k = 1..k_max; E is a unit squared error at the last step only.

    Measured with the library's BPTT: a probe CTRNN with the same weights learns the initial
    potential of *every* unit; its row ``k`` starts from the state ``u_{T-1-k}`` of the reference
    run and is fed the last ``k`` inputs, so the gradient of its initial state (Tani 2014, Eq. 8)
    is the error that reaches ``k`` steps before the loss (all rows share the same loss).

    Parameters
    ----------
    net : CTRNN
    inputs : ndarray, shape (T, n_in)
        One input sequence; ``T >= k_max + 1``.
    k_max : int
    u_init : ndarray, shape (N,), optional
        Initial potentials of the reference run (default: the net's ``u0``).

    Returns
    -------
    ndarray, shape (k_max,)
        Entry ``k - 1`` is the norm at distance ``k`` steps.
    """
    if not isinstance(net, CTRNN):
        raise TypeError(f"net must be a seqbook.nn.CTRNN, got {type(net).__name__}")
    x = np.asarray(inputs, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != net.n_in:
        raise ValueError(f"inputs must have shape (T, {net.n_in}), got {x.shape}")
    T = x.shape[0]
    if not (1 <= k_max <= T - 1):
        raise ValueError(f"k_max must lie in [1, T - 1 = {T - 1}], got {k_max}")
    N = net.N
    u0 = net.u0 if u_init is None else np.asarray(u_init, dtype=np.float64)
    ref = net.forward(x[None], u_init=u0[None].astype(net.dtype))
    U, Y = ref["u"][0], ref["y"][0]
    probe = CTRNN(
        net.n_in, N, net.n_out, tau=net.tau, activation=net.activation,
        readout=net.readout_kind, n_seq=k_max, c0_units=np.arange(N),
    )  # fmt: skip
    for k in ("W", "W_in", "b", "W_out", "b_out"):
        probe.params[k] = np.array(net.params[k], dtype=np.float64)
    X = np.zeros((k_max, k_max, net.n_in))
    Tg = np.zeros((k_max, k_max, net.n_out))
    mask = np.zeros((k_max, k_max))
    target = Y[-1] - 1.0  # a fixed unit error on every output at the last step
    for k in range(1, k_max + 1):
        # row k-1 starts from u_{T-1-k} and replays the last k inputs: dE/d(its c0) = dE/du_{T-1-k}
        X[k - 1, :k] = x[T - k :]
        Tg[k - 1, k - 1] = target
        mask[k - 1, k - 1] = 1.0
        probe.params["c0"][k - 1] = U[T - 1 - k]
    _, g = probe.loss_and_grad(Batch(X, Tg, mask, np.arange(k_max)))
    return np.linalg.norm(g["c0"], axis=1) * k_max  # undo the mean over the k_max rows


def decay_slope(norms: np.ndarray) -> float:
    """Least-squares slope of ``ln ||δ||`` against the distance (per step; < 0 = decay)."""
    n = np.asarray(norms, dtype=float)
    k = np.arange(1, n.size + 1)
    return float(np.polyfit(k, np.log(n), 1)[0])


def decay_network(tau: float, seed: int = 0, n_hidden: int = 30, weight_scale: float = 0.8):
    """An untrained CTRNN (same weights for every τ: the same seed) for the decay measurement."""
    return CTRNN(1, n_hidden, 1, tau=tau, weight_scale=weight_scale, rng=config.rng(seed))


def lag_sweep(
    lags, taus, seeds, epochs: int, sigma: float = 0.2, n_hidden: int = 12, progress=False
) -> np.ndarray:
    """Normalised test MSE of the recall task, shape (len(taus), len(lags), len(seeds)).

    Each cell trains a fresh CTRNN (weight scale 0.5) on 64 sequences with gradient descent
    with momentum (Tani et al. 2008, Eq. 4-5; lr 0.1, momentum 0.9, norm clip 1) and tests on
    256 new ones: ``mean((y_L - c)^2) / var(c)`` (1 = no memory of the cue).
    """
    out = np.empty((len(taus), len(lags), len(seeds)))
    cells = [
        (i, j, s) for i in range(len(taus)) for j in range(len(lags)) for s in range(len(seeds))
    ]
    it = cells
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(cells, desc="lag sweep", leave=False)
    for i, j, s in it:
        lag, seed = int(lags[j]), int(seeds[s])
        rng = config.rng(1000 * seed + lag)
        train, _ = recall_task(rng, 64, lag, sigma)
        test, cue = recall_task(rng, 256, lag, sigma)
        net = CTRNN(1, n_hidden, 1, tau=float(taus[i]), weight_scale=0.5, rng=config.rng(seed))
        fit(net, train, SGD(0.1, momentum=0.9, clip=1.0), epochs)
        y = net.forward(test.inputs)["y"][:, -1, 0]
        out[i, j, s] = np.mean((y - cue) ** 2) / np.var(cue)
    return out


def longest_lag(lags, nmse: np.ndarray, threshold: float = 0.5) -> np.ndarray:
    """Per τ, the longest lag up to which every lag is learned (nMSE < threshold in most seeds).

    ``nmse`` has shape (n_tau, n_lag, n_seed); returns shape (n_tau,), 0 where even the shortest
    lag fails.
    """
    ok = (nmse < threshold).mean(axis=2) > 0.5
    out = np.zeros(ok.shape[0])
    for i, row in enumerate(ok):
        n = int(np.argmin(row)) if not row.all() else row.size
        out[i] = lags[n - 1] if n > 0 else 0
    return out


# ----------------------------------------------------------------------------- experiment
def run(scale: str = "book", seed: int = 0, progress: bool = True) -> Result:
    """All measurements of chapter 03 at ``scale``."""
    scale = config.check_scale(scale)
    epochs_is, rec_iters = config.by_scale((500, 150), (2000, 300), (5000, 600), scale)
    lags = config.by_scale([5, 20], [5, 10, 20, 40, 80, 160], [5, 10, 20, 40, 80, 160, 320], scale)
    taus_lag = config.by_scale([1.0, 4.0], [1.0, 4.0, 10.0], [1.0, 4.0, 10.0], scale)
    # six seeds at book scale: with three, round-off-level changes flipped the verdict
    seeds_lag = config.by_scale(
        [seed], list(range(seed, seed + 6)), list(range(seed, seed + 10)), scale
    )
    epochs_lag = config.by_scale(60, 500, 1000, scale)
    taus_decay = [1.0, 2.0, 5.0, 10.0, 20.0]
    k_max = config.by_scale(40, 100, 200, scale)
    res = Result()
    m = res.metrics

    # 1. gradient check
    report = gradient_check(seed)
    m["gradcheck_max_rel_error"] = worst(report)
    for k, r in report.items():
        m[f"gradcheck_rel_error_{k}"] = r["rel_error"]

    # 2. initial states, open vs closed loop, recognition
    seqs = sequences(60)
    nets, hists = {}, {}
    for name, mix in (("open", 0.0), ("closed", 1.0)):
        nets[name], hists[name] = train_initial_states(seqs, mix, epochs_is, seed, progress)
        own = closed_loop_rmse(nets[name], seqs)
        m[f"{name}_trained_closed_loop_rmse"] = own.tolist()
        m[f"{name}_trained_open_loop_rmse"] = open_loop_rmse(nets[name], seqs).tolist()
        res.arrays[f"history_{name}"] = hists[name]
        res.arrays[f"generated_{name}"] = nets[name].generate(
            seqs[:, 0], seqs.shape[1] - 1, index=np.arange(4)
        )["y"]
    net = nets["closed"]
    swapped = closed_loop_rmse(net, seqs, index=np.array([1, 0, 3, 2]))
    m["swapped_c0_closed_loop_rmse"] = swapped.tolist()
    res.arrays["c0"] = net.params["c0"].copy()
    res.arrays["sequences"] = seqs
    # recognition: a noisy copy of sequence 2, weights frozen, c0 searched from the neutral state
    rng = config.rng(seed + 7)
    observed = seqs[2:3] + 0.02 * rng.standard_normal(seqs[2:3].shape)
    c0_rec, rec_hist = net.infer_initial_state(
        observed, iterations=rec_iters, lr=0.05, closed_loop=True
    )
    u_rec = net.initial_state(np.array([0]))
    u_rec[:, C0_UNITS] = c0_rec
    m["recognised_rmse"] = float(closed_loop_rmse(net, seqs[2:3], u_init=u_rec)[0])
    m["recognised_c0_distance"] = float(np.linalg.norm(c0_rec[0] - net.params["c0"][2]))
    m["recognised_c0_nearest"] = int(
        np.argmin(np.linalg.norm(net.params["c0"] - c0_rec[0], axis=1))
    )
    res.arrays["recognition_history"] = rec_hist
    res.arrays["c0_recognised"] = c0_rec

    # 3. error decay through time
    x = config.rng(seed + 3).standard_normal((k_max + 1, 1))
    decay = np.stack([error_decay(decay_network(tau, seed), x, k_max) for tau in taus_decay])
    slopes = [decay_slope(d) for d in decay]
    m["decay_taus"] = taus_decay
    m["decay_slope_per_step"] = slopes
    res.arrays["decay_norms"] = decay
    res.arrays["decay_distance"] = np.arange(1, k_max + 1)

    # 4. τ and the longest learnable lag
    nmse = lag_sweep(lags, taus_lag, seeds_lag, epochs_lag, progress=progress)
    longest = longest_lag(np.asarray(lags), nmse)
    m["lag_taus"] = taus_lag
    m["lags"] = list(lags)
    m["lag_median_nmse"] = np.median(nmse, axis=2).tolist()
    m["longest_lag"] = longest.tolist()
    res.arrays["lag_nmse"] = nmse

    # ------------------------------------------------------------------ claims
    res.add_claim(
        "hand-written BPTT equals the finite-difference gradient (max rel. error < 1e-6)",
        "exact gradient (Tani 2014, Eq. 6-8)",
        f"{m['gradcheck_max_rel_error']:.1e}",
        m["gradcheck_max_rel_error"] < 1e-6,
    )
    own = np.array(m["closed_trained_closed_loop_rmse"])
    res.add_claim(
        "each learned initial state regenerates its own sequence in closed loop (RMSE < 0.05)",
        "Tani et al. 2008, §3.1",
        "RMSE " + ", ".join(f"{v:.3f}" for v in own),
        bool(np.all(own < 0.05)),
    )
    res.add_claim(
        "the initial state, not the (shared) first input, selects the sequence: a swapped c0 "
        "gives at least 5x the error",
        "Tani et al. 2008, §3.1",
        f"swapped min {swapped.min():.3f} vs own max {own.max():.3f}",
        bool(swapped.min() > 5 * own.max()),
    )
    open_cl = np.array(m["open_trained_closed_loop_rmse"])
    open_ol = np.array(m["open_trained_open_loop_rmse"])
    compound = float(np.mean(open_cl) / np.mean(open_ol))
    m["open_trained_closed_over_open_loop_rmse"] = compound
    res.add_claim(
        "after open-loop-only training the closed-loop error is several times (> 3x) the "
        "one-step error: fed-back errors compound",
        "teacher forcing vs generation (Tani et al. 2008, §3.1)",
        f"closed / open-loop RMSE {compound:.1f}",
        compound > 3.0,
    )
    ratio = float(np.mean(open_cl) / np.mean(own))
    m["closed_loop_error_ratio_open_vs_closed_training"] = ratio
    res.add_claim(
        "training in closed loop gives a lower closed-loop error than open-loop training",
        "closed-loop mix in training (Tani 2014, §II-B)",
        f"closed-loop RMSE, open- / closed-loop-trained: {ratio:.2f}",
        ratio > 1.0,
    )
    res.add_claim(
        "recognition (weights frozen, c0 searched) regenerates the observed sequence "
        "(RMSE < 0.1) near its learned c0",
        "Tani et al. 2008, §3.1",
        f"RMSE {m['recognised_rmse']:.3f}, nearest c0 = sequence {m['recognised_c0_nearest']}",
        m["recognised_rmse"] < 0.1 and m["recognised_c0_nearest"] == 2,
    )
    res.add_claim(
        "larger τ carries the error further back: the decay per step shrinks as τ grows",
        "Tani 2014, Eq. 6-7",
        "slopes " + ", ".join(f"τ={t:g}: {s:.3f}" for t, s in zip(taus_decay, slopes)),
        bool(np.all(np.diff(slopes) > 0)),
    )
    slow_best = float(max(longest[1:]))
    res.add_claim(
        "slow units (τ > 1) learn longer lags than the Elman network (τ = 1)",
        "Tani 2014, Eq. 6-7 (with the papers' gradient descent)",
        "longest lag " + ", ".join(f"τ={t:g}: {v:g}" for t, v in zip(taus_lag, longest)),
        slow_best > longest[0],
    )
    return res
