"""Droniou, Ivaldi & Sigaud (2014): a repertoire of digit-writing actions from gated networks.

Chapter 12. Four networks of :class:`seqbook.nn.gated.GatedNet`, each trained in the paper's
order (autoencoders → gated autoencoder → upper net → global fine-tuning):

1. **repertoire** — the ten digits (Hershey stand-in for the iCub recordings,
   :mod:`seqbook.tasks.digits`), one-hot action code. Each digit is generated 10 times in closed
   loop with the paper's noise (Eq. 17: ``x_{t+1} = x_t + 0.001 η (ẋ̂_t + ν)``, η ~ Poisson(10)
   a control delay in ms, ν ~ N(0, 0.0025 m/s) per axis) for the digit's mean duration, then
   classified by the nearest-template classifier built from the training data
   (:class:`seqbook.analysis.templates.TemplateClassifier`): ``digit_recognition_rate``; the
   mean distance to the digit's mean shape after arc-length resampling: ``mean_shape_error``
   [cm];
2. **memory ablation** — the same network and training with the trace cut off
   (``cut=[("xi", "memory")]``: m stays 0, the upper net sees only the action code), generated
   and scored the same way: ``memory_ablation_shape_error`` (the paper's discussion: the
   memory is what lets corners and crossings — 2, 9; 4, 6, 8 — have two velocities at one
   position);
3. **rotation** — one demonstration per digit rotated by Θ ∈ {0, ±π/4, ±π/2} (50
   trajectories), two extra code units ½(1 + cos Θ), ½(1 + sin Θ); generated without noise at
   Θ = kπ/8, k = −4 … 4 with a 10 ms step (Fig. 6); the error against the rotated demonstration:
   ``rotation_seen_error`` (k even), ``rotation_unseen_error`` (k odd) [cm];
4. **LASA** — the same architecture on real human handwriting (Khansari-Zadeh & Billard 2011,
   :mod:`seqbook.tasks.lasa`), each shape's seven demonstrations time-normalised to 2 s at
   100 Hz and started at the origin (our choice); generated with the paper's noise:
   ``lasa_shape_error`` [cm].

The demonstrations overlap consecutive minimum-jerk movements
(:data:`seqbook.tasks.digits.OVERLAP`, our choice): with rest-to-rest movements the pen stopped
at every corner and at both ends of a pen lift, and the 4, whose pen lift ends at rest on its own start point, was written
from its first stroke again after the lift (the same position and no velocity input: only the trace
tells the two visits apart) — in closed loop and without noise too, so neither the noise nor
the classifier (it recognises new demonstrations) was the cause.

Why closed-loop writing left the demonstrated path (the 3 read as a 1, seed 0): the one-step
velocity map was under-fitted, and the closed loop compounds a one-step error. With Adam at a
constant rate of 0.003 the fine-tuning loss wandered between 0.029 and 0.045 (units of
``v_scale``²) over its last 20 of 60 epochs: a teacher-forced velocity error of 0.03–0.06 m/s
for every digit, about 20 % of the mean writing speed (0.22 m/s). Sixty more epochs of the same seed-0 network,
with the rate decayed from 0.001 to 0.0001, brought the loss to 0.017, the mean shape error of
the noisy runs from 2.58 to 1.13 cm and their recognition from 0.87 to 1.00. So the ``book``
fine-tuning now runs 120 epochs with the rate falling geometrically from 0.003 to 0.0001
(``lr_end``, our choice, the same for the four networks and every seed; the paper gives neither
an epoch count nor a schedule). With the earlier rest-to-rest demonstrations a decayed run (90
epochs, to 0.0003) had written worse; those demonstrations stalled at their rest points, which
:data:`~seqbook.tasks.digits.OVERLAP` removed.

Our choices where the paper is silent or the book's time budget rules (each named in
``SETTINGS``): Adam instead of SGD with momentum (lr 0.003 instead of 0.001, decayed in the
fine-tuning at ``book`` scale as above, constant at ``paper`` scale as in the paper; far fewer
epochs), fewer factors (m, a) at ``book`` scale (300 instead of 1000), fewer demonstrations per
digit at ``book`` scale (the paper's 76 at ``paper`` scale), whole trajectories per
mini-batch, biases on the gated layers, fixed position / velocity units.
"""

from __future__ import annotations

import numpy as np

from seqbook import config
from seqbook.analysis.templates import TemplateClassifier, resample_all
from seqbook.experiments import OURS, Result
from seqbook.nn.gated import GatedNet, train
from seqbook.parallel import sweep
from seqbook.tasks import digits as dg
from seqbook.tasks.lasa import load_lasa

DESCRIPTION = "Droniou et al. 2014: digit-writing repertoire from gated networks (chapter 12)"
METRICS = (
    "digit_recognition_rate",
    "mean_shape_error",
    "memory_ablation_shape_error",
    "memory_ablation_recognition_rate",
    "corner_digits_ablation_ratio",
    "other_digits_ablation_ratio",
    "rotation_seen_error",
    "rotation_unseen_error",
    "lasa_shape_error",
    "train_seconds",
)
CLAIMS = (
    "digits_recognised",
    "memory_needed",
    "memory_at_corners",
    "rotation_interpolates",
    "lasa_learned",
)

#: the paper's generation noise (Eq. 17): Poisson delay (ms) and command noise (m/s per axis)
DELAY_LAMBDA = 10.0
COMMAND_NOISE = 0.0025
#: generations per digit (the issue: 10)
N_GENERATIONS = 10
#: the rotation angles of training and of the test fan (Fig. 6)
TRAIN_ANGLES = np.array([-np.pi / 2, -np.pi / 4, 0.0, np.pi / 4, np.pi / 2])
FAN_K = np.arange(-4, 5)
#: digits with sharp corners or crossings (Droniou et al. 2014, §VI)
CORNER_DIGITS = (2, 4, 6, 8, 9)
#: LASA shapes of the second repertoire (our choice: varied curves, corners and a crossing)
LASA_SHAPES = ("Angle", "GShape", "NShape", "Sshape", "WShape", "Leaf_1")
#: thresholds of the claims (the issue's "done when", ours where it is silent)
RECOGNITION_MIN = 0.9
ABLATION_RATIO_MIN = 1.2
ROTATION_RATIO_MAX = 2.0
CORNER_MARGIN = 1.1
LASA_ERROR_MAX_CM = 1.0
N_RESAMPLE = 64

SETTINGS = {
    "quick": dict(n_per_digit=3, sizes=(24, 48, 16, 24, 24), epochs=(2, 2, 2, 3),
                  rot_epochs=(2, 2, 2, 3), lasa_epochs=(2, 2, 2, 3), lasa_shapes=2,
                  lasa_points=120, n_gen=2, lr=3e-3, lr_end=1e-3, dtype="float32"),
    "book": dict(n_per_digit=20, sizes=(100, 300, 100, 100, 100), epochs=(5, 5, 5, 120),
                 rot_epochs=(20, 20, 20, 200), lasa_epochs=(20, 20, 20, 200), lasa_shapes=6,
                 lasa_points=200, n_gen=N_GENERATIONS, lr=3e-3, lr_end=1e-4, dtype="float32"),
    "paper": dict(n_per_digit=dg.N_PAPER, sizes=(100, 1000, 100, 100, 100),
                  epochs=(20, 20, 20, 300), rot_epochs=(50, 50, 50, 1000),
                  lasa_epochs=(50, 50, 50, 1000), lasa_shapes=6, lasa_points=200,
                  n_gen=N_GENERATIONS, lr=1e-3, lr_end=None, dtype="float64"),
}  # fmt: skip


# ---------------------------------------------------------------------------------------------
# data
# ---------------------------------------------------------------------------------------------
def rotation_code(theta) -> np.ndarray:
    """The two rotation units ½(1 + cos Θ), ½(1 + sin Θ) (§V-B), shape (..., 2)."""
    theta = np.asarray(theta, dtype=float)
    return np.stack([0.5 * (1 + np.cos(theta)), 0.5 * (1 + np.sin(theta))], axis=-1)


def digit_data(n_per_digit: int, seed: int) -> dg.DigitDemos:
    """The repertoire's training demonstrations (10 digits × ``n_per_digit``)."""
    return dg.digit_demos(n_per_digit, rng=np.random.default_rng(seed))


def rotation_data(seed: int) -> tuple[dg.DigitDemos, np.ndarray, np.ndarray]:
    """One demonstration per digit rotated by the 5 training angles: (demos, codes, angles)."""
    one = dg.digit_demos(1, rng=np.random.default_rng(seed + 1))
    paths, vels, labels, angles = [], [], [], []
    for th in TRAIN_ANGLES:
        R = _rot(th)
        for i in range(10):
            n = one.lengths[i]
            paths.append(one.x[i, :n] @ R.T)
            vels.append(one.xd[i, :n] @ R.T)
            labels.append(i)
            angles.append(th)
    x, xd, lengths = dg.pad_paths(paths, vels)
    labels, angles = np.array(labels), np.array(angles)
    codes = np.concatenate([np.eye(10)[labels], rotation_code(angles)], axis=1)
    return dg.DigitDemos(x, xd, lengths, labels, one.dt), codes, angles


def _rot(th: float) -> np.ndarray:
    c, s = np.cos(th), np.sin(th)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def lasa_data(n_shapes: int, n_points: int) -> tuple[np.ndarray, np.ndarray, tuple]:
    """LASA demonstrations in metres, starting at the origin: (x (n, T, 2), labels, names)."""
    data = load_lasa(LASA_SHAPES[:n_shapes], n_points=n_points, start_at_origin=True)
    x = data.pos.reshape(-1, n_points, 2) / 1000.0  # mm -> m
    labels = np.repeat(np.arange(len(data.names)), data.pos.shape[1])
    return x, labels, data.names


# ---------------------------------------------------------------------------------------------
# training (one task of the sweep per network)
# ---------------------------------------------------------------------------------------------
def _new_net(n_x: int, codes: np.ndarray, s: dict, seed: int, cut=None) -> GatedNet:
    n_xi, n_fma, n_g, n_fg, n_xt = s["sizes"]
    return GatedNet(n_x, codes.shape[1], n_xi=n_xi, n_fma=n_fma, n_g=n_g, n_fg=n_fg,
                    n_xt=n_xt, codes=codes, cut=cut, dtype=s["dtype"],
                    rng=np.random.default_rng(seed))  # fmt: skip


def train_network(kind: str, scale: str, seed: int) -> dict:
    """Train one of the four networks; ``{"arrays", "meta", "history", "seconds"}``.

    ``kind``: ``"repertoire"``, ``"ablation"``, ``"rotation"`` or ``"lasa"``.
    """
    import time

    s = SETTINGS[config.check_scale(scale)]
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed + 100)
    if kind in ("repertoire", "ablation"):
        d = digit_data(s["n_per_digit"], seed)
        cut = [("xi", "memory")] if kind == "ablation" else None
        net = _new_net(3, np.eye(10), s, seed, cut=cut)
        x, lengths, index, epochs = d.x, d.lengths, d.labels, s["epochs"]
    elif kind == "rotation":
        d, codes, _ = rotation_data(seed)
        net = _new_net(3, codes, s, seed)
        x, lengths, index, epochs = d.x, d.lengths, np.arange(len(codes)), s["rot_epochs"]
    elif kind == "lasa":
        x, labels, _ = lasa_data(s["lasa_shapes"], s["lasa_points"])
        net = _new_net(2, np.eye(labels.max() + 1), s, seed)
        lengths, index, epochs = np.full(x.shape[0], x.shape[1]), labels, s["lasa_epochs"]
    else:
        raise ValueError(
            f"kind must be 'repertoire', 'ablation', 'rotation' or 'lasa', got {kind!r}"
        )
    with config.one_blas_thread():  # a fixed summation order: one seed, one result everywhere
        hist = train(net, x, lengths, index, epochs=epochs, lr=s["lr"], lr_end=s["lr_end"],
                     rng=rng)  # fmt: skip
    arrays, meta = net.to_checkpoint()
    return {"arrays": arrays, "meta": meta, "history": hist,
            "seconds": time.perf_counter() - t0}  # fmt: skip


# ---------------------------------------------------------------------------------------------
# generation and scoring
# ---------------------------------------------------------------------------------------------
def generate_noisy(
    net: GatedNet,
    code: np.ndarray,
    steps: int,
    rng: np.random.Generator,
    *,
    delay_lambda: float = DELAY_LAMBDA,
    noise: float = COMMAND_NOISE,
) -> np.ndarray:
    """Closed-loop writing with the paper's noise (Eq. 17), batched over the rows of ``code``.

    ``x_{t+1} = x_t + 0.001 η (ẋ̂_t + ν)`` with η ~ Poisson(``delay_lambda``) (ms) and
    ν ~ N(0, ``noise``) m/s per axis, from x_0 = 0. ``delay_lambda=None`` gives the noise-free
    run with a fixed 10 ms step (``noise`` is then ignored too).

    Returns
    -------
    ndarray, shape (B, steps + 1, n_x)
        The positions, x_0 included.
    """
    code = np.atleast_2d(np.asarray(code, dtype=float))
    B = code.shape[0]
    x = np.zeros((B, net.n_x))
    out = np.empty((B, steps + 1, net.n_x))
    out[:, 0] = x
    state = net.initial_state(c0=code)
    for t in range(steps):
        _, state = net.step(x, state)
        v = np.asarray(state.v, dtype=float)
        if delay_lambda is None:
            x = x + net.dt * v
        else:
            eta = rng.poisson(delay_lambda, size=(B, 1))
            x = x + 0.001 * eta * (v + noise * rng.standard_normal(v.shape))
        out[:, t + 1] = x
    return out


def shape_errors(paths, templates) -> np.ndarray:
    """Mean point distance [cm] of each path (x, y) to its template after resampling, (B,)."""
    P = resample_all([np.asarray(p)[:, :2] for p in paths], N_RESAMPLE)
    return 100.0 * np.linalg.norm(P - templates, axis=-1).mean(axis=-1)


def mean_templates(paths, labels, n_classes: int) -> np.ndarray:
    """Each class's mean (x, y) shape after arc-length resampling, (n_classes, N_RESAMPLE, 2)."""
    P = resample_all([np.asarray(p)[:, :2] for p in paths], N_RESAMPLE)
    labels = np.asarray(labels)
    return np.stack([P[labels == k].mean(axis=0) for k in range(n_classes)])


def score_repertoire(net, d: dg.DigitDemos, clf, tmpl, n_gen: int, rng) -> dict:
    """Generate ``n_gen`` noisy runs per digit; recognition, shape errors and the runs."""
    steps = np.array([int(np.rint(d.lengths[d.labels == k].mean())) for k in range(10)])
    runs, labels = [], []
    for k in range(10):
        g = generate_noisy(net, np.tile(np.eye(10)[k], (n_gen, 1)), int(steps[k]), rng)
        runs.extend(list(g))
        labels.extend([k] * n_gen)
    labels = np.array(labels)
    pred = clf.predict([r[:, :2] for r in runs])
    err = shape_errors(runs, tmpl[labels])
    return {"runs": runs, "labels": labels, "pred": pred, "errors": err,
            "rate": float(np.mean(pred == labels)),
            "per_digit": np.array([err[labels == k].mean() for k in range(10)])}  # fmt: skip


def _load(out: dict) -> GatedNet:
    return GatedNet.from_checkpoint(out["arrays"], out["meta"])


def _settings(scale: str) -> dict:
    return SETTINGS[config.check_scale(scale)]


#: the four networks of the chapter, in the order they are trained (the sweep's tasks)
NETWORKS = ("repertoire", "ablation", "rotation", "lasa")


def network_tasks(scale: str, seed: int) -> list[dict]:
    """The sweep's tasks at ``scale``: one :func:`train_network` call per network of
    :data:`NETWORKS` (what a ``cache_dir`` holds, and what :func:`seqbook.parallel.cached` reads
    to watch a long ``paper`` run)."""
    scale = config.check_scale(scale)
    return [dict(kind=k, scale=scale, seed=int(seed)) for k in NETWORKS]


def run(scale="book", seed=0, progress=True, *, jobs=1, scheduler=None, cache_dir=None) -> Result:
    """All measurements of chapter 12 at ``scale`` (see the module docstring).

    The four networks are trained as one :func:`seqbook.parallel.sweep` (``jobs`` processes,
    or a Dask ``scheduler``; ``cache_dir`` keeps finished networks).
    """
    scale = config.check_scale(scale)
    s = _settings(scale)
    kinds = NETWORKS
    tasks = network_tasks(scale, seed)
    outs = sweep(train_network, tasks, n_jobs=jobs, scheduler=scheduler, cache_dir=cache_dir,
                 progress=progress, desc="droniou2014: training")  # fmt: skip
    nets = {k: _load(o) for k, o in zip(kinds, outs, strict=True)}
    with config.one_blas_thread():  # closed loop in float32: the summation order of training
        res = _measure(nets, outs, kinds, s, seed)
    res.models = nets  # the trained networks, for the chapter's own explorations
    _add_claims(res)
    return res


def _measure(nets: dict, outs: list, kinds: tuple, s: dict, seed: int) -> Result:
    """Generate with the four trained networks and score them (the metrics and arrays)."""
    res = Result()
    rng = np.random.default_rng(seed + 7)

    # 1-2. the repertoire under noise, with and without the memory
    d = digit_data(s["n_per_digit"], seed)
    paths = d.paths()
    clf = TemplateClassifier(N_RESAMPLE, arc_dims=(0, 1)).fit([p[:, :2] for p in paths], d.labels)
    tmpl = mean_templates(paths, d.labels, 10)
    full = score_repertoire(nets["repertoire"], d, clf, tmpl, s["n_gen"], rng)
    abl = score_repertoire(nets["ablation"], d, clf, tmpl, s["n_gen"], rng)
    m = res.metrics
    m["digit_recognition_rate"] = full["rate"]
    m["mean_shape_error"] = float(full["errors"].mean())
    m["memory_ablation_shape_error"] = float(abl["errors"].mean())
    m["memory_ablation_recognition_rate"] = abl["rate"]
    ratio = abl["per_digit"] / full["per_digit"]
    corner = np.isin(np.arange(10), CORNER_DIGITS)
    m["corner_digits_ablation_ratio"] = float(ratio[corner].mean())
    m["other_digits_ablation_ratio"] = float(ratio[~corner].mean())

    # 3. rotation: seen and unseen angles, no noise, 10 ms steps
    rd, _, _ = rotation_data(seed)
    base = [  # Θ = 0 is the third training angle: rows 20..29 are the unrotated samples
        rd.x[20 + i, : rd.lengths[20 + i]] for i in range(10)
    ]
    fan_theta = FAN_K * np.pi / 8
    fan_runs, fan_err = [], np.empty((FAN_K.size, 10))
    for j, th in enumerate(fan_theta):
        code = np.concatenate([np.eye(10), np.tile(rotation_code(th), (10, 1))], axis=1)
        steps = int(np.rint(np.mean([len(b) for b in base])))
        g = generate_noisy(nets["rotation"], code, steps, rng, delay_lambda=None)
        truth = [b @ _rot(th).T for b in base]
        T = resample_all([t[:, :2] for t in truth], N_RESAMPLE)
        fan_err[j] = shape_errors(list(g), T)
        fan_runs.append(g)
    seen = FAN_K % 2 == 0
    m["rotation_seen_error"] = float(fan_err[seen].mean())
    m["rotation_unseen_error"] = float(fan_err[~seen].mean())

    # 4. LASA handwriting
    lx, llab, lnames = lasa_data(s["lasa_shapes"], s["lasa_points"])
    ltmpl = mean_templates(list(lx), llab, len(lnames))
    n_l = len(lnames)
    lasa_runs = generate_noisy(
        nets["lasa"], np.repeat(np.eye(n_l), s["n_gen"], axis=0), lx.shape[1] - 1, rng
    )
    lasa_lab = np.repeat(np.arange(n_l), s["n_gen"])
    lasa_err = shape_errors(list(lasa_runs), ltmpl[lasa_lab])
    m["lasa_shape_error"] = float(lasa_err.mean())
    m["train_seconds"] = {k: round(float(o["seconds"]), 1) for k, o in zip(kinds, outs,
                                                                         strict=True)}  # fmt: skip

    res.arrays.update(
        demo_x=d.x, demo_lengths=d.lengths, demo_labels=d.labels, templates=tmpl,
        gen_runs=np.array(_pad(full["runs"])), gen_labels=full["labels"], gen_pred=full["pred"],
        gen_errors=full["errors"], gen_per_digit=full["per_digit"],
        abl_runs=np.array(_pad(abl["runs"])), abl_pred=abl["pred"], abl_errors=abl["errors"],
        abl_per_digit=abl["per_digit"],
        fan_theta=fan_theta, fan_runs=np.stack(fan_runs), fan_errors=fan_err,
        fan_seen=seen, rot_base=np.array(_pad(base)),
        lasa_demos=lx, lasa_labels=llab, lasa_names=np.array(lnames), lasa_runs=lasa_runs,
        lasa_run_labels=lasa_lab, lasa_errors=lasa_err, lasa_templates=ltmpl,
    )  # fmt: skip
    for k, o in zip(kinds, outs, strict=True):
        for stage, h in o["history"].items():
            res.arrays[f"history_{k}_{stage}"] = np.asarray(h)
    return res


def _pad(paths) -> list:
    """Paths of unequal length padded with their last point, as one (B, T, d) list."""
    T = max(len(p) for p in paths)
    return [np.concatenate([p, np.repeat(p[-1:], T - len(p), axis=0)]) for p in paths]


def _add_claims(res: Result) -> None:
    m = res.metrics
    res.add_claim(
        "Digits written in closed loop under control-delay and command noise are recognisable",
        "generated digits readable under noise (Fig. 5; no rate given)",
        round(m["digit_recognition_rate"], 3),
        m["digit_recognition_rate"] >= RECOGNITION_MIN,
        id="digits_recognised",
        source="Droniou et al. 2014, §V-A, Fig. 5",
        criterion=f"nearest-template recognition of {N_GENERATIONS} noisy generations per "
        f"digit ≥ {RECOGNITION_MIN}",
    )
    res.add_claim(
        "Without the memory trace the digits are written measurably worse",
        "the memory gives different velocities at one position (corners, crossings)",
        {"with": round(m["mean_shape_error"], 2), "without": round(m["memory_ablation_shape_error"], 2)},
        m["memory_ablation_shape_error"] >= ABLATION_RATIO_MIN * m["mean_shape_error"],
        id="memory_needed",
        source="Droniou et al. 2014, §VI",
        criterion=f"shape error without memory ≥ {ABLATION_RATIO_MIN} × with memory (cm)",
    )  # fmt: skip
    res.add_claim(
        "The memory matters most for digits with corners and crossings (2, 4, 6, 8, 9)",
        "memory needed at sharp corners (2, 9) and crossings (4, 6, 8)",
        {"corner digits": round(m["corner_digits_ablation_ratio"], 2),
         "others": round(m["other_digits_ablation_ratio"], 2)},
        m["corner_digits_ablation_ratio"] >= CORNER_MARGIN * m["other_digits_ablation_ratio"],
        id="memory_at_corners",
        source="Droniou et al. 2014, §VI",
        criterion=f"mean per-digit error ratio (without / with memory) of 2, 4, 6, 8, 9 ≥ "
        f"{CORNER_MARGIN} × that of 0, 1, 3, 5, 7 (one seed)",
    )  # fmt: skip
    res.add_claim(
        "Rotation angles never shown are generated about as well as the trained ones",
        "unseen angles interpolate (Fig. 6)",
        {"seen": round(m["rotation_seen_error"], 2), "unseen": round(m["rotation_unseen_error"], 2)},
        m["rotation_unseen_error"] <= ROTATION_RATIO_MAX * m["rotation_seen_error"],
        id="rotation_interpolates",
        source="Droniou et al. 2014, §V-B, Fig. 6",
        criterion=f"error at Θ = odd kπ/8 ≤ {ROTATION_RATIO_MAX} × error at even kπ/8 (cm)",
    )  # fmt: skip
    res.add_claim(
        "The same architecture learns real human handwriting (LASA shapes)",
        "— (the paper uses its own iCub recordings)",
        round(m["lasa_shape_error"], 2),
        m["lasa_shape_error"] <= LASA_ERROR_MAX_CM,
        id="lasa_learned",
        source=OURS,
        criterion=f"mean shape error of noisy generations ≤ {LASA_ERROR_MAX_CM} cm "
        "(the shapes are about 4.5 cm across)",
    )
