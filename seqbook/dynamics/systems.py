"""Reference dynamical systems with known behaviour, for the chapter, the tests and benchmarks.

- :func:`logistic` — ``x <- r x (1 - x)``: period doubling and chaos (Strogatz §10.2).
- :func:`tanh_map` — ``x <- tanh(w x)``: a pitchfork at ``w = 1``.
- :func:`self_connected_neuron` — one CTRNN neuron with a self-connection: bistability,
  folds and hysteresis (Beer 1995).
- :func:`chaotic_ctrnn` — four continuous-time leaky tanh units whose flow is chaotic.
- :func:`slow_fast_network` — a two-timescale leaky network in the MTRNN form of Tani (2014,
  Eq. 3 with Euler ``dt = 1``): a chaotic slow part coupled both ways to a contracting fast part.

Each returns a :class:`seqbook.nn.closed_loop.ClosedLoop` (batched ``step`` and ``jacobian``)
so that every tool of ``seqbook.dynamics`` applies to it exactly as to a trained model.
"""

from __future__ import annotations

import numpy as np

from seqbook.nn.closed_loop import ClosedLoop


def _tile(p: np.ndarray, rows: int) -> np.ndarray:
    """Per-sample parameters ``(P,)`` repeated for a stack of ``rows`` states (``rows % P == 0``)."""
    if rows % p.size:
        raise ValueError(
            f"a batch of {rows} states does not fit {p.size} parameter values (expected a multiple)"
        )
    return np.tile(p, rows // p.size)


def logistic(r) -> ClosedLoop:
    """The logistic map ``x_{t+1} = r x_t (1 - x_t)`` on states of shape ``(B, 1)``.

    Parameters
    ----------
    r : float or array_like, shape (P,)
        Growth parameter(s) in (0, 4]. With ``P`` values, a batch of ``B = k P`` states uses
        ``r[b % P]`` for row ``b`` (so the stacked batches of :func:`max_lyapunov` work).

    Returns
    -------
    ClosedLoop
        ``n = 1``; ``sample_state`` draws uniformly from (0, 1).
    """
    r = np.atleast_1d(np.asarray(r, dtype=float)).ravel()
    if r.size == 0 or not np.all(np.isfinite(r)) or np.any((r <= 0) | (r > 4)):
        raise ValueError(f"r must hold values in (0, 4], got {r!r}")

    def step(x):
        rr = _tile(r, x.shape[0])[:, None]
        return rr * x * (1.0 - x)

    def jacobian(x):
        rr = _tile(r, x.shape[0])[:, None]
        return (rr * (1.0 - 2.0 * x))[:, :, None]

    return ClosedLoop(
        step=step,
        n=1,
        jacobian=jacobian,
        sample_state=lambda k, rng: rng.uniform(0.01, 0.99, size=(k, 1)),
        names="population x",
    )


def tanh_map(w) -> ClosedLoop:
    """``x_{t+1} = tanh(w x_t)``: fixed point 0 for all ``w``; ``±x*`` appear at ``w = 1``.

    Parameters
    ----------
    w : float or array_like, shape (P,)
        Self-connection weight(s); per-row as in :func:`logistic`.
    """
    w = np.atleast_1d(np.asarray(w, dtype=float)).ravel()
    if w.size == 0 or not np.all(np.isfinite(w)):
        raise ValueError(f"w must be finite, got {w!r}")

    def step(x):
        return np.tanh(_tile(w, x.shape[0])[:, None] * x)

    def jacobian(x):
        ww = _tile(w, x.shape[0])[:, None]
        return (ww * (1.0 - np.tanh(ww * x) ** 2))[:, :, None]

    return ClosedLoop(
        step=step,
        n=1,
        jacobian=jacobian,
        sample_state=lambda k, rng: rng.uniform(-1, 1, size=(k, 1)),
        names="activation x",
    )


def sigmoid(z):
    """The logistic function ``1 / (1 + exp(-z))``."""
    return 0.5 * (1.0 + np.tanh(0.5 * z))


def neuron_field(u, w: float, theta: float, I, tau: float = 1.0):
    """Vector field of a self-connected CTRNN neuron (Beer 1995).

    ``tau du/dt = -u + w sigma(u + theta) + I``; works elementwise on any shape of ``u``
    (``I`` broadcasts).
    """
    return (-u + w * sigmoid(u + theta) + I) / tau


def neuron_fold_points(w: float, theta: float) -> np.ndarray:
    """The two fold points ``(I, u)`` of the self-connected neuron, in closed form.

    At a fold ``dF/du = 0``: ``w sigma'(u + theta) = 1``, i.e. ``s (1 - s) = 1 / w`` with
    ``s = sigma(u + theta)``; this has solutions only for ``w > 4``.

    Returns
    -------
    ndarray, shape (2, 2)
        Rows ``(I, u)``, sorted by ``I``.
    """
    if not w > 4:
        raise ValueError(f"the neuron is bistable only for w > 4, got w = {w}")
    s = 0.5 * (1.0 + np.array([-1.0, 1.0]) * np.sqrt(1.0 - 4.0 / w))
    u = np.log(s / (1.0 - s)) - theta
    # fixed point: 0 = -u + w s + I
    I = u - w * s
    out = np.column_stack([I, u])
    return out[np.argsort(out[:, 0])]


def self_connected_neuron(
    w: float = 6.0, theta: float = -3.0, I: float = 0.0, tau: float = 1.0, dt: float = 0.05
) -> ClosedLoop:
    """One CTRNN neuron with a self-connection, Euler-discretised.

    ``u_{t+1} = u_t + dt * (-u_t + w sigma(u_t + theta) + I) / tau``. For ``w > 4`` and ``I``
    between the two fold points (:func:`neuron_fold_points`) it has two stable fixed points and a
    saddle between them; sweeping ``I`` up and down shows hysteresis. With the default
    ``theta = -w / 2`` the picture is symmetric about ``I = 0``.
    """
    for name, val in (("w", w), ("theta", theta), ("I", I), ("tau", tau), ("dt", dt)):
        if not np.isfinite(val):
            raise ValueError(f"{name} must be finite, got {val!r}")
    if tau <= 0 or dt <= 0:
        raise ValueError(f"tau and dt must be positive, got tau={tau}, dt={dt}")

    def step(u):
        return u + dt * neuron_field(u, w, theta, I, tau)

    def jacobian(u):
        s = sigmoid(u + theta)
        return (1.0 + dt * (-1.0 + w * s * (1.0 - s)) / tau)[:, :, None]

    return ClosedLoop(
        step=step,
        n=1,
        jacobian=jacobian,
        sample_state=lambda k, rng: rng.uniform(-8, 8, size=(k, 1)),
        names="membrane potential u",
    )


#: Weights of the chaotic four-unit network ``du/dt = -u + W tanh(u)``. Found with this library:
#: a batched random search over 400 matrices with entries ``N(0, 4^2 / 4)`` rounded to two
#: decimals (``numpy.random.default_rng(104)``, candidate 199), keeping the only one whose MLE
#: was above 0.05 at both ``dt = 0.02`` and ``dt = 0.01``. Checked afterwards: the QR spectrum is
#: about (+0.18, 0.00, -0.62, -1.45) per unit time at ``dt = 0.02, 0.01, 0.005`` (one zero
#: exponent along the flow, as a chaotic flow must have), for many initial states.
CHAOTIC_W = np.array(
    [
        [0.79, 2.80, 0.43, 1.22],
        [-0.13, 1.44, -1.79, 0.08],
        [-1.40, 1.90, 1.67, -2.12],
        [-0.64, 0.20, -0.46, -0.98],
    ]
)


def leaky_network(
    W: np.ndarray, tau, b=None, groups: dict | None = None, names: str = "potentials u"
) -> ClosedLoop:
    """A leaky tanh network ``u_{t+1} = (1 - 1/tau) u_t + (1/tau) (W tanh(u_t) + b)``.

    This is the Euler step (``dt = 1``) of ``tau du/dt = -u + W tanh(u) + b``, the form of the
    MTRNN context units (Tani 2014, Eq. 3, with the sign of ``u`` corrected); with ``tau`` large
    it is a faithful discretisation of the flow with time step ``1 / tau``.

    Parameters
    ----------
    W : ndarray, shape (n, n)
    tau : float or ndarray, shape (n,)
        Time constants (>= 1).
    b : ndarray, shape (n,), optional
    groups : dict, optional
        Named subnetworks for :class:`ClosedLoop`.

    Returns
    -------
    ClosedLoop
    """
    W = np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[0] != W.shape[1] or not np.all(np.isfinite(W)):
        raise ValueError(f"W must be a finite square matrix, got shape {W.shape}")
    n = W.shape[0]
    tau = np.broadcast_to(np.asarray(tau, dtype=float), (n,)).copy()
    if not np.all(np.isfinite(tau)) or np.any(tau < 1):
        raise ValueError(f"tau must be >= 1 (Euler with dt = 1), got {tau!r}")
    b = np.zeros(n) if b is None else np.asarray(b, dtype=float).reshape(n)
    keep = 1.0 - 1.0 / tau
    inv = 1.0 / tau
    Wi = inv[:, None] * W
    # (W / tau)^T and b / tau, so that a step is one matmul and two in-place updates
    WiT = np.ascontiguousarray(Wi.T)
    bi = inv * b
    has_b = bool(np.any(b != 0))

    def step(u):
        # Tani 2014, Eq. 3 (Euler, dt = 1): u_t = (1 - 1/tau) u_{t-1} + (1/tau)(W a_{t-1} + b)
        out = np.tanh(u) @ WiT
        out += keep * u
        if has_b:
            out += bi
        return out

    def jacobian(u):
        s = 1.0 - np.tanh(u) ** 2
        return np.diag(keep)[None] + Wi[None] * s[:, None, :]

    return ClosedLoop(
        step=step,
        n=n,
        groups=groups or {},
        jacobian=jacobian,
        sample_state=lambda k, rng: rng.uniform(-1.0, 1.0, size=(k, n)),
        names=names,
    )


def chaotic_ctrnn(dt: float = 0.01, W: np.ndarray | None = None) -> ClosedLoop:
    """Four continuous-time leaky units ``du/dt = -u + W tanh(u)`` (Euler, step ``dt``), chaotic.

    Parameters
    ----------
    dt : float
        Euler step in units of the time constant (``<= 0.05`` keeps the flow faithful).
    W : ndarray, shape (n, n), optional
        Weights (default :data:`CHAOTIC_W`).

    Returns
    -------
    ClosedLoop
        One step advances time by ``dt``: divide per-step exponents by ``dt``.
    """
    if not (np.isfinite(dt) and 0 < dt <= 1):
        raise ValueError(f"dt must lie in (0, 1], got {dt!r}")
    W = CHAOTIC_W if W is None else np.asarray(W, dtype=float)
    return leaky_network(W, tau=1.0 / dt, names="potentials u (flow time step dt)")


def slow_fast_network(
    n_slow: int = 30,
    n_fast: int = 30,
    *,
    tau_slow: float = 20.0,
    tau_fast: float = 2.0,
    core: np.ndarray | None = None,
    g_slow: float = 0.5,
    g_fast: float = 0.5,
    drive: float = 1.5,
    feedback: float = 0.5,
    core_feedback: float = 0.0,
    rng: np.random.Generator | None = None,
) -> ClosedLoop:
    """A two-timescale leaky network: a chaotic slow part, an entrained fast part, coupled both ways.

    The slow part holds a chaotic core (the first ``k`` slow units, with weights ``core``,
    default :data:`CHAOTIC_W`, ``k = 4``) that drives the other slow units; the fast part is
    driven by all slow units and feeds back to all of them. Blocks of the weight matrix
    (Gaussian with the standard deviation given, ``m`` the number of presynaptic units):

    ============================  =========================
    core → core                   ``core`` (fixed)
    core → other slow             ``drive / sqrt(k)``
    other slow → other slow       ``g_slow / sqrt(m)``
    slow → fast                   ``drive / sqrt(n_slow)``
    fast → fast                   ``g_fast / sqrt(n_fast)``
    fast → other slow             ``feedback / sqrt(n_fast)``
    fast → core                   ``core_feedback / sqrt(n_fast)``
    ============================  =========================

    The default ``core_feedback = 0`` keeps the core autonomous: a four-unit chaotic flow sits in
    a small window of weight space, and even weak input from the fast units can move it to a
    periodic orbit (with ``core_feedback = 0.3`` it does, for the default seed).

    ``g_slow, g_fast < 1`` make those recurrences contracting, so the only source of chaos is the
    core. The map is :func:`leaky_network` with ``tau_slow`` on the slow and ``tau_fast`` on the
    fast units, the form of an MTRNN's context layers (Tani 2014, Eq. 3).

    Returns
    -------
    ClosedLoop
        Groups ``"slow"`` (indices ``0 .. n_slow-1``), ``"core"`` and ``"fast"``.
    """
    from seqbook.config import rng as make_rng

    rng = make_rng(0) if rng is None else rng
    core = CHAOTIC_W if core is None else np.asarray(core, dtype=float)
    k = core.shape[0]
    ns, nf = int(n_slow), int(n_fast)
    if ns < k or nf < 1:
        raise ValueError(f"need n_slow >= {k} (the core) and n_fast >= 1, got {n_slow}, {n_fast}")
    n = ns + nf
    W = np.zeros((n, n))
    W[:k, :k] = core
    if ns > k:
        W[k:ns, :k] = rng.standard_normal((ns - k, k)) * drive / np.sqrt(k)
        W[k:ns, k:ns] = rng.standard_normal((ns - k, ns - k)) * g_slow / np.sqrt(ns - k)
    W[ns:, :ns] = rng.standard_normal((nf, ns)) * drive / np.sqrt(ns)
    W[ns:, ns:] = rng.standard_normal((nf, nf)) * g_fast / np.sqrt(nf)
    W[:k, ns:] = rng.standard_normal((k, nf)) * core_feedback / np.sqrt(nf)
    W[k:ns, ns:] = rng.standard_normal((ns - k, nf)) * feedback / np.sqrt(nf)
    tau = np.r_[np.full(ns, float(tau_slow)), np.full(nf, float(tau_fast))]
    return leaky_network(
        W,
        tau,
        groups={"slow": np.arange(ns), "core": np.arange(k), "fast": np.arange(ns, n)},
        names="potentials u (slow, fast)",
    )


__all__ = [
    "logistic",
    "tanh_map",
    "sigmoid",
    "neuron_field",
    "neuron_fold_points",
    "self_connected_neuron",
    "CHAOTIC_W",
    "leaky_network",
    "chaotic_ctrnn",
    "slow_fast_network",
]
