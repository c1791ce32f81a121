"""Chapter 03: the measured facts behind BPTT in a CTRNN (Tani et al. 2008 §3.1; Tani 2014 Eq. 6-8).

Five small measurements, each with a statement of the papers or of the theory to compare with:

1. **Gradient check** — the hand-written BPTT of :class:`seqbook.nn.CTRNN` (mixed τ, learned
   initial states, closed-loop mix) against central differences.
2. **Initial states select sequences** (Tani et al. 2008, §3.1) — four 2-D sequences that all
   start at the same point are learned with one initial state ``c0`` each; each ``c0``
   regenerates its own sequence in closed loop, and a swapped ``c0`` does not. Trained with
   open-loop inputs (teacher forcing) and in closed loop, from several seeds (1 / 4 / 6 at
   quick / book / paper), to compare the two trainings with a stated margin; a noisy copy of one
   sequence is recognised by searching ``c0`` with the weights frozen.
3. **Error decay through time** (Tani 2014, Eq. 6-7) — ``||∂E/∂u_{T-k}||`` against the distance
   ``k`` from a loss at the last step, for several τ, measured with the library's own BPTT.
4. **τ and the longest learnable lag** — "remember the first input for L steps" (a value in
   [-1, 1], then Gaussian distractor inputs, target only at the last step), trained with the
   papers' rule (gradient descent with momentum) for τ = 1 (Elman) and τ > 1.

Protocol choices (not from the papers): sizes, sequence shapes, learning rates, epochs, the
success threshold of the lag task (normalised MSE < 0.5 in most seeds), the closed- vs open-loop
margin (:data:`CLOSED_LOOP_MARGIN`) and the compounding factor (:data:`COMPOUND_FACTOR`) are
textbook choices. Departures from Tani et al. (2008, §3.1): a fully recurrent tanh CTRNN with a
linear readout instead of their sigmoid Jordan network, Adam instead of their momentum rule for the
initial-state networks, and 10 learned initial units instead of 2 (chapter 05 uses theirs).
"""

from __future__ import annotations

import numpy as np

from seqbook import config
from seqbook.experiments import OURS, Result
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
    bar = callback = None
    if progress:
        from tqdm import tqdm  # text on stderr: it shows in a notebook and in its export

        bar = tqdm(total=epochs, desc=f"training, mix={mix:g}", unit="epoch", mininterval=1.0)

        def callback(epoch, loss):
            bar.update(1)

    hist = fit(
        net, batch, Adam(0.01, clip=1.0), epochs, loss_kwargs={"mix": mix}, callback=callback
    )
    if bar is not None:
        bar.close()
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
    256 new ones: ``mean((y_L - c)^2) / var(c)`` (1 = no memory of the cue). ``progress`` is
    a bool or a tqdm bar to advance by one per trained network.
    """
    out = np.empty((len(taus), len(lags), len(seeds)))
    cells = [
        (i, j, s) for i in range(len(taus)) for j in range(len(lags)) for s in range(len(seeds))
    ]
    bar = None
    if hasattr(progress, "update"):  # a bar of the caller's (one bar, no nested ones)
        bar = progress
    elif progress:
        from tqdm import tqdm  # text on stderr: it shows in a notebook and in its export

        bar = tqdm(total=len(cells), desc="lag sweep", unit="net")
    for i, j, s in cells:
        lag, seed = int(lags[j]), int(seeds[s])
        rng = config.rng(1000 * seed + lag)
        train, _ = recall_task(rng, 64, lag, sigma)
        test, cue = recall_task(rng, 256, lag, sigma)
        net = CTRNN(1, n_hidden, 1, tau=float(taus[i]), weight_scale=0.5, rng=config.rng(seed))
        fit(net, train, SGD(0.1, momentum=0.9, clip=1.0), epochs)
        y = net.forward(test.inputs)["y"][:, -1, 0]
        out[i, j, s] = np.mean((y - cue) ** 2) / np.var(cue)
        if bar is not None:
            bar.update(1)
    if bar is not None and bar is not progress:
        bar.close()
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
#: closed- vs open-loop training: the closed-loop-trained network must have a closed-loop RMSE
#: at least this factor lower, in more than half of the seeds
CLOSED_LOOP_MARGIN = 1.25
#: open-loop training: the closed-loop error must exceed the one-step error by this factor
COMPOUND_FACTOR = 3.0

#: the metric keys of :func:`run`
METRICS: tuple[str, ...] = (
    "gradcheck_max_rel_error",
    *(f"gradcheck_rel_error_{k}" for k in ("W", "W_in", "b", "W_out", "b_out", "c0")),
    "open_trained_closed_loop_rmse", "open_trained_open_loop_rmse",
    "closed_trained_closed_loop_rmse", "closed_trained_open_loop_rmse",
    "swapped_c0_closed_loop_rmse",
    "recognised_rmse", "recognised_c0_distance", "recognised_c0_nearest",
    "loop_seeds", "open_trained_compound_per_seed", "closed_vs_open_training_per_seed",
    "open_trained_closed_over_open_loop_rmse", "closed_loop_error_ratio_open_vs_closed_training",
    "decay_taus", "decay_slope_per_step",
    "lag_taus", "lags", "lag_median_nmse", "longest_lag",
)  # fmt: skip
#: the claim ids of :func:`run`, in table order
CLAIMS: tuple[str, ...] = (
    "gradient_exact",
    "own_initial_state_regenerates",
    "initial_state_selects",
    "open_loop_errors_compound",
    "closed_loop_training_helps",
    "recognition_by_initial_state",
    "slow_units_carry_error",
    "slow_units_longer_lags",
)

_TANI08 = "Tani, Nishimoto & Paine 2008"


def _loop_pair(seqs: np.ndarray, epochs: int, seed: int, progress=False) -> dict:
    """Train open- and closed-loop once each from ``seed``; the four RMSE vectors and the nets."""
    out = {}
    for name, mix in (("open", 0.0), ("closed", 1.0)):
        net, hist = train_initial_states(seqs, mix, epochs, seed, progress)
        out[name] = {
            "net": net,
            "history": hist,
            "closed_loop": closed_loop_rmse(net, seqs),
            "open_loop": open_loop_rmse(net, seqs),
        }
    return out


# ----------------------------------------------------------------------------- the sweep
def _sizes(scale: str) -> dict:
    """The sizes of :func:`run` at ``scale`` (the seeds of the lag sweep relative to ``seed``)."""
    scale = config.check_scale(scale)
    epochs_is, rec_iters = config.by_scale((500, 150), (2000, 300), (5000, 600), scale)
    return {
        "epochs_is": epochs_is,
        "rec_iters": rec_iters,
        "n_loop_seeds": config.by_scale(1, 4, 6, scale),
        "lags": config.by_scale(
            [5, 20], [5, 10, 20, 40, 80, 160], [5, 10, 20, 40, 80, 160, 320], scale
        ),  # fmt: skip
        "taus_lag": config.by_scale([1.0, 4.0], [1.0, 4.0, 10.0], [1.0, 4.0, 10.0], scale),
        # six seeds at book scale: with three, round-off-level changes flipped the verdict
        "n_seeds_lag": config.by_scale(1, 6, 10, scale),
        "epochs_lag": config.by_scale(60, 500, 1000, scale),
        "k_max": config.by_scale(40, 100, 200, scale),
    }


def loop_pair_task(scale: str, seed: int) -> dict:
    """One task of :func:`run`'s sweep: the open- and the closed-loop initial-state network
    trained from ``seed`` at ``scale``; for each, the checkpoint (``{"arrays", "meta"}``), the
    loss history and the closed- and open-loop RMSE per sequence, and the task's own
    ``seconds`` and ``cpu_seconds`` (:func:`seqbook.config.clocked`)."""
    sz = _sizes(scale)
    with config.clocked() as clock, config.one_blas_thread():
        pair = _loop_pair(sequences(60), sz["epochs_is"], int(seed))
    out = {}
    for name, p in pair.items():
        arrays, meta = p.pop("net").to_checkpoint()
        out[name] = {"arrays": arrays, "meta": meta, **p}
    return {**out, **clock}


def lag_task(tau: float, lag: int, scale: str, seed: int, *, progress=False) -> dict:
    """One task of :func:`run`'s sweep: the lag-sweep cell (``tau``, ``lag``) over the sweep's
    seeds (``seed``, ``seed + 1``, …); ``{"nmse": (n_seeds,), "seconds", "cpu_seconds"}``.
    ``progress``: a tqdm bar advanced per network (only for a run in this process)."""
    sz = _sizes(scale)
    seeds = list(range(int(seed), int(seed) + sz["n_seeds_lag"]))
    with config.clocked() as clock, config.one_blas_thread():
        nmse = lag_sweep([int(lag)], [float(tau)], seeds, sz["epochs_lag"], progress=progress)
    return {"nmse": nmse[0, 0], **clock}


def sweep_tasks(scale: str, seed: int) -> list[dict]:
    """The sweep's tasks at ``scale``, each the keywords of one :func:`train_task` call: first
    one ``kind="pair"`` task per loop seed, then one ``kind="lag"`` task per τ and lag (τ-major);
    what a ``cache_dir`` holds."""
    scale = config.check_scale(scale)
    sz = _sizes(scale)
    pairs = [dict(kind="pair", scale=scale, seed=int(seed) + k) for k in range(sz["n_loop_seeds"])]
    lags = [dict(kind="lag", tau=float(t), lag=int(g), scale=scale, seed=int(seed))
            for t in sz["taus_lag"] for g in sz["lags"]]  # fmt: skip
    return pairs + lags


def train_task(kind: str, scale: str, seed: int, tau=None, lag=None, *, progress=False) -> dict:
    """The sweep's task function: :func:`loop_pair_task` (``kind="pair"``) or :func:`lag_task`
    (``kind="lag"``, with ``tau`` and ``lag``), so that one sweep (one cache) holds both."""
    if kind == "pair":
        return loop_pair_task(scale, seed)
    if kind == "lag":
        if tau is None or lag is None:
            raise ValueError("a 'lag' task needs tau and lag")
        return lag_task(tau, lag, scale, seed, progress=progress)
    raise ValueError(f"kind must be 'pair' or 'lag', got {kind!r}")


def _pair_nets(out: dict) -> dict:
    """:func:`loop_pair_task`'s result with each network rebuilt from its checkpoint."""
    return {name: {**{k: v for k, v in out[name].items() if k not in ("arrays", "meta")},
                   "net": CTRNN.from_checkpoint(out[name]["arrays"], out[name]["meta"])}
            for name in ("open", "closed")}  # fmt: skip


def run(
    scale: str = "book",
    seed: int = 0,
    progress: bool = True,
    *,
    jobs: int = 1,
    scheduler=None,
    cache_dir=None,
) -> Result:
    """All measurements of chapter 03 at ``scale``.

    Sizes (quick / book / paper): initial-state training 500 / 2000 / 5000 epochs, trained open-
    and closed-loop from 1 / 4 / 6 seeds; error decay over 40 / 100 / 200 steps; lag sweep over
    2 / 6 / 7 lags, 2 / 3 / 3 values of τ, 1 / 6 / 10 seeds, 60 / 500 / 1000 epochs.

    The trainings (:func:`sweep_tasks`: one task per loop seed and one per cell of the lag
    sweep) are one :func:`seqbook.parallel.sweep` (``jobs`` processes, or a Dask ``scheduler``;
    ``cache_dir`` keeps every finished task, so an interrupted ``paper`` run resumes). With one
    job, no scheduler and no cache they run in this process under one bar. The result does not
    depend on ``jobs``.
    """
    sz = _sizes(scale)
    scale = config.check_scale(scale)
    rec_iters = sz["rec_iters"]
    n_loop_seeds = sz["n_loop_seeds"]
    lags, taus_lag = sz["lags"], sz["taus_lag"]
    seeds_lag = list(range(seed, seed + sz["n_seeds_lag"]))
    taus_decay = [1.0, 2.0, 5.0, 10.0, 20.0]
    k_max = sz["k_max"]
    res = Result()
    m = res.metrics
    tasks = sweep_tasks(scale, seed)
    in_process = jobs == 1 and scheduler is None and cache_dir is None
    # one bar for the whole run: 2 trainings per loop seed, the decay, one step per lag-sweep net
    n_tasks = 2 * n_loop_seeds + 1 + len(taus_lag) * len(lags) * len(seeds_lag)
    bar = None
    if progress and in_process:
        from tqdm import tqdm  # text on stderr: it shows in a notebook and in its export

        bar = tqdm(total=n_tasks, desc="bptt_basics", unit="net", mininterval=1.0)

    def done(n=1, stage=None):
        if bar is not None:
            if stage:
                bar.set_postfix_str(stage, refresh=True)
            bar.update(n)

    if in_process:
        outs = []
        for t in tasks:
            if t["kind"] == "pair":
                done(0, f"open/closed-loop training, seed {t['seed']}")
            else:
                done(0, f"lag sweep, τ = {t['tau']:g}, lag {t['lag']}")
            outs.append(train_task(**t, progress=bar if bar is not None else False))
            if t["kind"] == "pair":
                done(2)
    else:
        from seqbook.parallel import sweep

        outs = sweep(train_task, tasks, n_jobs=jobs, scheduler=scheduler, cache_dir=cache_dir,
                     progress=progress, desc="bptt_basics: training")  # fmt: skip
    pair_outs = [o for t, o in zip(tasks, outs, strict=True) if t["kind"] == "pair"]
    lag_outs = [o for t, o in zip(tasks, outs, strict=True) if t["kind"] == "lag"]
    res.arrays["train_cpu_seconds"] = np.array([o["cpu_seconds"] for o in pair_outs + lag_outs])

    # 1. gradient check
    report = gradient_check(seed)
    m["gradcheck_max_rel_error"] = worst(report)
    for k, r in report.items():
        m[f"gradcheck_rel_error_{k}"] = r["rel_error"]

    # 2. initial states, open vs closed loop (several seeds), recognition
    seqs = sequences(60)
    loop_seeds = [t["seed"] for t in tasks if t["kind"] == "pair"]
    pairs = [_pair_nets(o) for o in pair_outs]
    first = pairs[0]
    for name in ("open", "closed"):
        m[f"{name}_trained_closed_loop_rmse"] = first[name]["closed_loop"].tolist()
        m[f"{name}_trained_open_loop_rmse"] = first[name]["open_loop"].tolist()
        res.arrays[f"history_{name}"] = first[name]["history"]
        res.arrays[f"generated_{name}"] = first[name]["net"].generate(
            seqs[:, 0], seqs.shape[1] - 1, index=np.arange(4)
        )["y"]
    net = first["closed"]["net"]
    swapped = closed_loop_rmse(net, seqs, index=np.array([1, 0, 3, 2]))
    m["swapped_c0_closed_loop_rmse"] = swapped.tolist()
    res.arrays["c0"] = net.params["c0"].copy()
    res.arrays["sequences"] = seqs
    m["loop_seeds"] = loop_seeds
    m["open_trained_compound_per_seed"] = [
        float(np.mean(p["open"]["closed_loop"]) / np.mean(p["open"]["open_loop"])) for p in pairs
    ]
    m["closed_vs_open_training_per_seed"] = [
        float(np.mean(p["open"]["closed_loop"]) / np.mean(p["closed"]["closed_loop"]))
        for p in pairs
    ]
    m["open_trained_closed_over_open_loop_rmse"] = m["open_trained_compound_per_seed"][0]
    m["closed_loop_error_ratio_open_vs_closed_training"] = m["closed_vs_open_training_per_seed"][0]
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
    m["decay_taus"] = taus_decay
    m["decay_slope_per_step"] = [decay_slope(d) for d in decay]
    res.arrays["decay_norms"] = decay
    res.arrays["decay_distance"] = np.arange(1, k_max + 1)
    done(1)

    # 4. τ and the longest learnable lag (the sweep's lag tasks, τ-major)
    nmse = np.stack([o["nmse"] for o in lag_outs]).reshape(len(taus_lag), len(lags), -1)
    m["lag_taus"] = taus_lag
    m["lags"] = list(lags)
    m["lag_median_nmse"] = np.median(nmse, axis=2).tolist()
    m["longest_lag"] = longest_lag(np.asarray(lags), nmse).tolist()
    res.arrays["lag_nmse"] = nmse
    if bar is not None:
        bar.close()
    _add_claims(res)
    return res


def _add_claims(res: Result) -> None:
    """The claims of chapter 03, decided from ``res.metrics`` alone (the tests feed it the
    metrics of broken ingredients and check that the claims then fail)."""
    m = res.metrics
    err = m["gradcheck_max_rel_error"]
    res.add_claim(
        "hand-written BPTT (Tani 2014, Eq. 6-8) equals the finite-difference gradient",
        "exact gradient",
        f"max. rel. error {err:.1e}",
        err < 1e-6,
        id="gradient_exact",
        source=OURS,
        criterion="max. relative error over 12 sampled entries of every parameter < 1e-6",
    )
    own = np.array(m["closed_trained_closed_loop_rmse"])
    res.add_claim(
        "each learned initial state regenerates its own sequence in closed loop",
        "each goal generated from its initial context",
        "RMSE " + ", ".join(f"{v:.3f}" for v in own),
        bool(np.all(own < 0.05)),
        id="own_initial_state_regenerates",
        source=f"{_TANI08}, §3.1 (Training) and §3.3, Fig. 4",
        criterion="closed-loop RMSE < 0.05 for all four sequences (seed 0, closed-loop training)",
    )
    swapped = np.array(m["swapped_c0_closed_loop_rmse"])
    res.add_claim(
        "the initial state, not the shared first input, selects the sequence",
        "the initial context state map is organised by goal",
        f"swapped c0: min RMSE {swapped.min():.3f}; own: max {own.max():.3f}",
        bool(swapped.min() > 5 * own.max()),
        id="initial_state_selects",
        source=f"{_TANI08}, §3.3, Fig. 6",
        criterion="smallest RMSE with a swapped c0 > 5 × the largest RMSE with its own c0",
    )
    compound = np.array(m["open_trained_compound_per_seed"])
    res.add_claim(
        "after open-loop-only training the closed-loop error is several times the one-step "
        "error: fed-back errors compound",
        "—",
        "closed / one-step RMSE " + ", ".join(f"{v:.1f}" for v in compound),
        bool(np.all(compound > COMPOUND_FACTOR)),
        id="open_loop_errors_compound",
        source=OURS,
        criterion=f"closed-loop / one-step RMSE > {COMPOUND_FACTOR:g} in every one of "
        f"{compound.size} seed(s)",
    )
    ratio = np.array(m["closed_vs_open_training_per_seed"])
    won = float(np.mean(ratio >= CLOSED_LOOP_MARGIN))
    res.add_claim(
        "training in closed loop gives a lower closed-loop error than open-loop training",
        "—",
        "open- / closed-loop-trained closed-loop RMSE " + ", ".join(f"{v:.2f}" for v in ratio),
        won > 0.5,
        id="closed_loop_training_helps",
        source=OURS,
        criterion=f"ratio ≥ {CLOSED_LOOP_MARGIN:g} in more than half of {ratio.size} seed(s)",
    )
    res.add_claim(
        "recognition (weights frozen, c0 searched) regenerates the observed sequence near its "
        "learned c0",
        "the search converges to the right goal cluster",
        f"RMSE {m['recognised_rmse']:.3f}, nearest c0 = sequence {m['recognised_c0_nearest']}",
        m["recognised_rmse"] < 0.1 and m["recognised_c0_nearest"] == 2,
        id="recognition_by_initial_state",
        source=f"{_TANI08}, §3.1 (Generation and recognition) and §3.3, Fig. 7",
        criterion="closed-loop RMSE < 0.1 and the nearest learned c0 is the observed sequence's",
    )
    taus, slopes = m["decay_taus"], np.array(m["decay_slope_per_step"])
    res.add_claim(
        "larger τ carries the error further back: the decay per step shrinks as τ grows",
        "error back-propagates with a small decay rate when τ is large",
        "slopes " + ", ".join(f"τ={t:g}: {v:.3f}" for t, v in zip(taus, slopes)),
        bool(np.all(np.diff(slopes) > 0) and abs(slopes[0]) > 5 * abs(slopes[-1])),
        id="slow_units_carry_error",
        source="Tani 2014, §II-B, Eq. 7 and the text below it",
        criterion=f"ln-norm slope per step rises with τ, and |slope(τ={taus[0]:g})| > 5 × "
        f"|slope(τ={taus[-1]:g})| (the estimate 1 - (1 - ρ)/τ predicts {taus[-1] / taus[0]:g} ×)",
    )
    longest = np.array(m["longest_lag"])
    res.add_claim(
        "slow units (τ > 1) learn longer lags than the Elman network (τ = 1)",
        "slow dynamics enable learning of long-term correlations",
        "longest lag " + ", ".join(f"τ={t:g}: {v:g}" for t, v in zip(m["lag_taus"], longest)),
        bool(longest[1:].max() > longest[0]),
        id="slow_units_longer_lags",
        source="Tani 2014, §II-B, below Eq. 7",
        criterion="longest lag (nMSE < 0.5 in most seeds; lags double) of the best τ > 1 exceeds "
        "that of τ = 1, trained with gradient descent with momentum",
    )
