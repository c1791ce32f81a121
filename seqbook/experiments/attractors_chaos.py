"""Attractors, bifurcations and chaos: the measurements behind chapter 04.

Every number that the chapter compares with a paper or with a known answer is computed here,
with the tools of :mod:`seqbook.dynamics` on the reference systems of
:mod:`seqbook.dynamics.systems`:

1. the pitchfork of ``x <- tanh(w x)`` at ``w = 1``, and the choice of a branch by a goal
   context when the gain rises slowly through it, after an approach shared by every goal (the
   reading of goal-directed branching in Tani, Nishimoto & Paine 2008, §6.1, Fig. 20; the
   context that fades too early loses the goal, as with their halved τ, §3.3);
2. the period-doubling points ``r_1 .. r_5`` of the logistic map and Feigenbaum's ``delta``
   (Feigenbaum 1978);
3. the Lyapunov exponent of the logistic map against ``r`` by the two-trajectory method
   (Benettin et al. 1980) and by the orbit average of ``ln |f'|``, and ``lambda(r = 4)`` against
   ``ln 2``;
4. the chaotic four-unit CTRNN: its QR spectrum against its two-trajectory MLE, the zero
   exponent of a flow, the sum of the exponents against the mean divergence, and the same MLE at
   half the Euler step (the chaos is not a discretisation artefact);
5. the MLE of the slow and the fast level of a two-timescale network in the two readings of
   Tani (2014, appendix), "projection" and "conditional", against the paper's
   ``+0.000533`` (positive in 94 %) and ``-0.007424`` (positive in 0 %);
6. the entropy rate of the logistic map at ``r = 4`` (partition at ``x = 1/2``) against
   ``lambda = ln 2`` (Pesin's identity), and the cell transitions of the chaotic CTRNN.

Random streams: ``seed + 5`` for the starts and contexts of the goal branching, ``seed + 4`` for
the logistic and CTRNN estimates (initial states and separations, drawn in the order of the
sections), ``seed`` for the weights of the slow/fast network and ``seed + 1`` for its MLE samples
(the same samples for every reading and level).
``seed = 0`` gives the numbers printed in chapter 04.
"""

from __future__ import annotations

import math

import numpy as np

from seqbook import config
from seqbook.dynamics import (
    block_entropy,
    collapse_repeats,
    continue_natural,
    entropy_rate,
    iterate,
    lyapunov_from_derivative,
    lyapunov_spectrum,
    max_lyapunov,
    network_mle,
    orbit_diagram,
    symbolize,
    transition_matrix,
)
from seqbook.dynamics import systems as S
from seqbook.experiments import OURS, Result

DESCRIPTION = (
    "Chapter 04: pitchfork and branch choice, period doubling, Lyapunov exponents of maps and "
    "CTRNNs, subnetwork MLE (Tani 2014), entropy rate"
)

#: Tani (2014, §III-D): mean MLE of the slow / fast level over 100 trained MTRNNs, and the
#: fraction of networks with a positive exponent
PAPER_MLE = {"slow": (0.000533, 0.94), "fast": (-0.007424, 0.0)}
#: period-doubling points of the logistic map (Feigenbaum 1978; Strogatz §10.2), 6 decimals
R_KNOWN = (3.0, 1.0 + math.sqrt(6.0), 3.544090, 3.564407, 3.568759)
FEIGENBAUM_DELTA = 4.669202
LN2 = math.log(2.0)


def logistic_map(x, r):
    """``F(x, r) = r x (1 - x)``, elementwise."""
    return r * x * (1 - x)


def tanh_map(x, w):
    """``F(x, w) = tanh(w x)``, elementwise."""
    return np.tanh(w * x)


def pitchfork(w_grid: np.ndarray, F=tanh_map) -> tuple[dict, dict]:
    """Continue the origin of ``x <- tanh(w x)`` over ``w_grid`` and the upper branch back.

    Parameters
    ----------
    w_grid : ndarray, shape (K,)
        Increasing self-weights.
    F : callable
        The map ``F(x, w)`` (default :func:`tanh_map`; the tests pass a map whose symmetry is
        broken, which has a fold instead of a pitchfork).

    Returns
    -------
    metrics : dict
        ``pitchfork_w`` (first bifurcation on the origin's branch) and
        ``pitchfork_is_branch_point`` (its type is a branch point, not a fold or flip).
    arrays : dict
        ``pitchfork_w_grid`` (K,), ``pitchfork_origin_x`` (K,), ``pitchfork_origin_stable`` (K,),
        ``pitchfork_upper_w`` (K,), ``pitchfork_upper_x`` (K,) (the upper branch, decreasing w).
    """
    origin = continue_natural(F, [0.0], w_grid)
    upper = continue_natural(F, [1.0], w_grid[::-1])
    bifs = origin.bifurcations
    bif = bifs[0] if bifs else None
    metrics = {
        "pitchfork_w": float(bif.p) if bif is not None else float("nan"),
        "pitchfork_is_branch_point": bif is not None and bif.type == "branch point",
    }
    arrays = {
        "pitchfork_w_grid": origin.p,
        "pitchfork_origin_x": origin.x[:, 0],
        "pitchfork_origin_stable": origin.stable,
        "pitchfork_upper_w": upper.p,
        "pitchfork_upper_x": upper.x[:, 0],
    }
    return metrics, arrays


#: goal branching (section 2): the context's time constant, its coupling into the behaviour
#: unit, and the shorter time constant with which the context fades before the branch point
CONTEXT_TAU, CONTEXT_COUPLING, CONTEXT_TAU_SHORT = 10.0, 0.05, 1.2


def goal_branching(
    x0: np.ndarray,
    c0: np.ndarray,
    w_t: np.ndarray,
    *,
    coupling: float = CONTEXT_COUPLING,
    tau_c: float = CONTEXT_TAU,
) -> np.ndarray:
    """A behaviour unit ``x`` and a goal context ``c`` while the gain rises through the pitchfork.

    ``x_t = tanh(w_t x_{t-1} + coupling c_{t-1})`` and ``c_t = (1 - 1/tau_c) c_{t-1}``: before the
    branch point (``w < 1``) every run is pulled close to 0, offset only a little by the context
    (the common "approach" of Tani et al. 2008, §3.3); past it, ``x`` falls onto one of the two branches.
    Which one is *not* forced by a symmetry of the map: the sensory start ``x0`` and the context
    ``c0`` are drawn independently and their signs disagree in about half of the runs. If the
    context still carries the goal when ``w`` reaches 1, its sign decides; if it has faded
    (small ``tau_c``) or does not reach ``x`` (``coupling = 0``), the remnant of ``x0`` decides.

    Parameters
    ----------
    x0, c0 : ndarray, shape (B,)
        Initial behaviour state and initial context (the goal) of each run.
    w_t : ndarray, shape (T,)
        The gain at every step (rising through 1).
    coupling, tau_c : float
        Coupling of the context into ``x`` and the context's time constant (>= 1).

    Returns
    -------
    ndarray, shape (T, B)
        ``x_t`` of every run.
    """
    x = np.array(x0, dtype=float)
    c = np.array(c0, dtype=float)
    if x.shape != c.shape or x.ndim != 1:
        raise ValueError(f"x0 and c0 must be 1-D of the same length, got {x.shape} and {c.shape}")
    if not tau_c >= 1.0:
        raise ValueError(f"tau_c must be >= 1, got {tau_c!r}")
    traj = np.empty((w_t.size, x.size))
    for t in range(w_t.size):
        x = np.tanh(w_t[t] * x + coupling * c)
        c = (1.0 - 1.0 / tau_c) * c
        traj[t] = x
    return traj


def branch_selection(
    rng: np.random.Generator, B: int = 48, w_t: np.ndarray | None = None
) -> tuple[dict, dict]:
    """Which branch the runs of :func:`goal_branching` take: by context, by sensory start.

    Draws ``x0 ~ U(-0.3, 0.3)`` and ``c0 = ±U(0.3, 1)`` (independent signs) from ``rng``, and
    runs the slow context (``tau_c`` = :data:`CONTEXT_TAU`), a fast one
    (:data:`CONTEXT_TAU_SHORT`) and an uncoupled one with the same draws.

    Returns
    -------
    metrics : dict
        ``branch_by_context`` (fraction of runs that end on the branch of ``sign c0``),
        ``branch_context_disagrees`` (fraction with ``sign x0 != sign c0``),
        ``branch_by_context_short_tau`` and ``branch_by_context_uncoupled`` (the same fraction
        with the fading and with the uncoupled context), ``branch_by_x0_uncoupled``.
    arrays : dict
        ``goal_w_t`` (T,), ``goal_x0``, ``goal_c0`` (B,), ``goal_traj`` (T, B) of the slow
        context, ``goal_traj_short`` (T, B).
    """
    w_t = np.linspace(0.5, 2.0, 80) if w_t is None else np.asarray(w_t, dtype=float)
    x0 = rng.uniform(-0.3, 0.3, B)
    c0 = rng.choice([-1.0, 1.0], B) * rng.uniform(0.3, 1.0, B)
    slow = goal_branching(x0, c0, w_t)
    short = goal_branching(x0, c0, w_t, tau_c=CONTEXT_TAU_SHORT)
    none = goal_branching(x0, c0, w_t, coupling=0.0)

    def by(traj, ref):
        return float(np.mean(np.sign(traj[-1]) == np.sign(ref)))

    metrics = {
        "branch_by_context": by(slow, c0),
        "branch_context_disagrees": float(np.mean(np.sign(x0) != np.sign(c0))),
        "branch_by_context_short_tau": by(short, c0),
        "branch_by_context_uncoupled": by(none, c0),
        "branch_by_x0_uncoupled": by(none, x0),
    }
    arrays = {
        "goal_w_t": w_t,
        "goal_x0": x0,
        "goal_c0": c0,
        "goal_traj": slow,
        "goal_traj_short": short,
    }
    return metrics, arrays


def period_doubling_points(k_max: int = 5) -> np.ndarray:
    """The first ``k_max`` period-doubling points of the logistic map, by continuation.

    ``r_1`` is where the fixed point's multiplier passes ``-1``; ``r_2`` where the 2-cycle's does
    (a fixed point of ``F^2`` continued from the settled cycle at ``r = 3.2``); each later
    ``r_{k+1}`` continues the settled ``2^k``-cycle as a fixed point of ``F^{2^k}`` from just
    after ``r_k`` over a window scaled by the last gap.

    Returns
    -------
    ndarray, shape (k_max,)
    """
    if k_max < 2:
        raise ValueError(f"k_max must be at least 2, got {k_max}")
    r1 = continue_natural(logistic_map, [0.6], np.linspace(2.8, 3.2, 9)).bifurcations[0].p
    x2 = np.array([0.5])
    for _ in range(5000):  # onto the stable 2-cycle at r = 3.2
        x2 = logistic_map(x2, 3.2)
    grid2 = np.linspace(3.2, 3.5, 13)
    r2 = continue_natural(iterate(logistic_map, 2), x2, grid2).bifurcations[0].p
    rs = [r1, r2]
    for k in range(2, k_max):
        gap = rs[-1] - rs[-2]
        r_start = rs[-1] + 0.02 * gap
        xk = np.array([0.5])
        for _ in range(20000):  # onto the stable 2^k-cycle
            xk = logistic_map(xk, r_start)
        grid = np.linspace(r_start, rs[-1] + 0.4 * gap, 80)
        bif = continue_natural(iterate(logistic_map, 2**k), xk, grid).bifurcations
        rs.append([b.p for b in bif if b.type == "period doubling"][0])
    return np.array(rs, dtype=float)


def logistic_exponents(r: np.ndarray, n_steps: int, rng: np.random.Generator) -> tuple[dict, dict]:
    """Lyapunov exponent of the logistic map over ``r`` (two estimates) and at ``r = 4``.

    Parameters
    ----------
    r : ndarray, shape (R,)
    n_steps : int
        Steps per estimate (after a transient of 1000 steps, 100 at ``r = 4``).
    rng : numpy.random.Generator
        Draws the 16 initial states and 4 separations per state at ``r = 4``.

    Returns
    -------
    metrics : dict
        ``lyapunov_r4`` (mean of 64 estimates), ``lyapunov_r4_std``,
        ``lyapunov_agreement_median`` and ``_max`` (``|Benettin - derivative average|`` over r),
        ``lyapunov_curves_finite``.
    arrays : dict
        ``lyap_r``, ``lyap_benettin``, ``lyap_derivative`` (R,), ``lyap_r4_samples`` (16, 4).
    """
    cl = S.logistic(r)  # one r per row
    lam_b = max_lyapunov(
        cl.step, np.full((r.size, 1), 0.3), steps=n_steps, transient=1000, d0=1e-7, renorm_every=1
    )[:, 0]
    lam_d = lyapunov_from_derivative(
        lambda x: r * x * (1 - x),
        lambda x: r * (1 - 2 * x),
        np.full(r.size, 0.3),
        steps=n_steps,
        transient=1000,
    )
    lam4 = max_lyapunov(
        S.logistic(4.0).step,
        rng.uniform(0.1, 0.9, (16, 1)),
        steps=n_steps,
        transient=100,
        n_separations=4,
        rng=rng,
    )
    agree = np.abs(lam_b - lam_d)
    metrics = {
        "lyapunov_r4": float(lam4.mean()),
        "lyapunov_r4_std": float(lam4.std()),
        "lyapunov_agreement_median": float(np.median(agree)),
        "lyapunov_agreement_max": float(agree.max()),
        "lyapunov_curves_finite": bool(np.all(np.isfinite(lam_b)) and np.all(np.isfinite(lam_d))),
    }
    arrays = {
        "lyap_r": r,
        "lyap_benettin": lam_b,
        "lyap_derivative": lam_d,
        "lyap_r4_samples": lam4,
    }
    return metrics, arrays


def ctrnn_chaos(
    T: int, n_spec: int, rng: np.random.Generator, dt: float = 0.02
) -> tuple[dict, dict]:
    """Two nearby orbits, the QR spectrum and the MLE of the chaotic four-unit CTRNN.

    Parameters
    ----------
    T : int
        Steps of the recorded pair of orbits (after 2000 steps onto the attractor).
    n_spec : int
        Steps of the spectrum and MLE estimates (twice as many at ``dt / 2``).
    rng : numpy.random.Generator
        Draws, in this order: the orbits' initial state and offset, 4 initial states for the
        estimates, the QR frame, the separations at ``dt`` and at ``dt / 2``.
    dt : float
        Euler step in units of the time constant.

    Returns
    -------
    metrics : dict
        ``ctrnn_lambda1`` .. ``ctrnn_lambda4`` (per unit time, mean over initial states),
        ``ctrnn_mle`` and ``ctrnn_mle_std`` (Benettin, 4 states x 2 separations),
        ``ctrnn_mle_half_dt``, ``ctrnn_spectrum_sum``, ``ctrnn_mean_divergence``,
        ``ctrnn_kaplan_yorke``, ``ctrnn_spectrum_finite``.
    arrays : dict
        ``ctrnn_orbit`` (T, 2, 4), ``ctrnn_time`` (T,), ``ctrnn_separation`` (T,),
        ``ctrnn_spectrum`` (4, 4), ``ctrnn_mle_samples`` (4, 2).
    """
    cl = S.chaotic_ctrnn(dt=dt)
    u = rng.standard_normal((2, 4))
    u[1] = u[0] + 1e-8 * rng.standard_normal(4)
    for _ in range(2000):  # onto the attractor (both rows)
        u = cl.step(u)
    u[1] = u[0] + 1e-9 * np.ones(4) / 2  # a second orbit 1e-9 away
    orbit = np.empty((T, 2, 4))
    for t in range(T):
        u = cl.step(u)
        orbit[t] = u
    x0 = rng.standard_normal((4, 4))
    spec = lyapunov_spectrum(
        cl.step, cl.jacobian, x0, steps=n_spec, transient=2000, dt=dt, reorth_every=5, rng=rng
    )
    mle = max_lyapunov(cl.step, x0, steps=n_spec, transient=2000, dt=dt, n_separations=2, rng=rng)
    mle_fine = max_lyapunov(
        S.chaotic_ctrnn(dt=dt / 2).step,
        x0,
        steps=2 * n_spec,
        transient=4000,
        dt=dt / 2,
        rng=rng,
    )
    # volumes contract at the mean divergence: tr Df = -n + sum_i W_ii (1 - tanh^2 u_i)
    div = float(np.mean(-4 + (1 - np.tanh(orbit[:, 0]) ** 2) @ np.diag(S.CHAOTIC_W)))
    lam = spec.mean(axis=0)
    metrics = {f"ctrnn_lambda{i + 1}": float(lam[i]) for i in range(4)}
    metrics.update(
        {
            "ctrnn_mle": float(mle.mean()),
            "ctrnn_mle_std": float(mle.std()),
            "ctrnn_mle_half_dt": float(mle_fine.mean()),
            "ctrnn_spectrum_sum": float(spec.sum(axis=1).mean()),
            "ctrnn_mean_divergence": div,
            # Kaplan-Yorke: j + (λ1 + ... + λj) / |λ_{j+1}|, j the largest with a sum >= 0 (here 2)
            "ctrnn_kaplan_yorke": kaplan_yorke_dimension(lam),
            "ctrnn_spectrum_finite": bool(np.all(np.isfinite(spec))),
        }
    )
    arrays = {
        "ctrnn_orbit": orbit,
        "ctrnn_time": dt * np.arange(1, T + 1),
        "ctrnn_separation": np.linalg.norm(orbit[:, 1] - orbit[:, 0], axis=1),
        "ctrnn_spectrum": spec,
        "ctrnn_mle_samples": mle,
    }
    return metrics, arrays


def kaplan_yorke_dimension(exponents) -> float:
    """The Kaplan-Yorke (Lyapunov) dimension ``j + (λ_1 + ... + λ_j) / |λ_{j+1}|``.

    ``j`` is the largest number of exponents (sorted decreasing) whose sum is still >= 0; the
    dimension is 0 if ``λ_1 < 0`` and the full dimension ``n`` if all partial sums are >= 0.
    """
    lam = np.sort(np.asarray(exponents, dtype=float))[::-1]
    sums = np.cumsum(lam)
    if sums[0] < 0:
        return 0.0
    j = int(np.max(np.flatnonzero(sums >= 0))) + 1
    if j == lam.size:
        return float(lam.size)
    return float(j + sums[j - 1] / abs(lam[j]))


def subnetwork_mle(
    n_samples: int, steps: int, seed: int = 0, progress: bool = False, **network
) -> tuple[dict, dict]:
    """MLE of the slow and the fast level of a slow/fast network, in both readings.

    The network is :func:`seqbook.dynamics.systems.slow_fast_network` with the paper's sizes and
    time constants (30 + 30 units, ``tau = 100`` and ``20``; Tani 2014, §III-D); its weights are
    drawn from ``seed``, the initial states and separations from ``seed + 1`` (the same for
    every reading and level). ``network`` overrides keyword arguments of ``slow_fast_network``
    (e.g. ``core=0.5 * CHAOTIC_W``, a core that is not chaotic: the tests use it).

    Returns
    -------
    metrics : dict
        ``subnet_{projection,conditional}_{slow,fast}_{mean,fraction_positive}`` (per step),
        ``subnet_exponents_finite``.
    arrays : dict
        ``subnet_{method}_{part}_exponents`` (n_samples,) and ``_history``
        (steps / 10, n_samples): running estimates after every renormalisation.
    """
    kw = {"tau_slow": 100.0, "tau_fast": 20.0, "rng": config.rng(seed), **network}
    net = S.slow_fast_network(30, 30, **kw)
    jobs = [(m, p) for m in ("projection", "conditional") for p in ("slow", "fast")]
    bar = None
    if hasattr(progress, "update"):  # a bar of the caller's (one bar, no nested ones)
        bar = progress
    elif progress:
        from tqdm import tqdm  # text on stderr: it shows in a notebook and in its export

        bar = tqdm(total=len(jobs), desc="subnetwork MLE", unit="reading")
    metrics, arrays, finite = {}, {}, True
    for method, part in jobs:
        if bar is not None:
            bar.set_postfix_str(f"{method}, {part}", refresh=True)
        est = network_mle(
            net,
            part,
            method=method,
            steps=steps,
            n_samples=n_samples,
            rng=config.rng(seed + 1),
            record=True,
        )
        key = f"subnet_{method}_{part}"
        metrics[f"{key}_mean"] = est.mean
        metrics[f"{key}_fraction_positive"] = est.fraction_positive
        arrays[f"{key}_exponents"] = est.exponents
        arrays[f"{key}_history"] = est.history
        finite = finite and bool(np.all(np.isfinite(est.exponents)))
        if bar is not None:
            bar.update(1)
    if bar is not None and bar is not progress:
        bar.close()
    metrics["subnet_exponents_finite"] = finite
    return metrics, arrays


def symbolic_entropy(n_sym: int, ctrnn_orbit: np.ndarray) -> tuple[dict, dict]:
    """Block entropies of the logistic map (r = 4 and 3.5) and the CTRNN's cell transitions.

    Parameters
    ----------
    n_sym : int
        Length of each logistic orbit (after 100 transient steps, from ``x_0 = 0.1234``).
    ctrnn_orbit : ndarray, shape (T, 2, 4)
        The recorded CTRNN orbits of :func:`ctrnn_chaos` (the first one is symbolised by the
        sign pattern of ``(u_1, u_3)``).

    Returns
    -------
    metrics : dict
        ``entropy_rate_r4`` and ``entropy_rate_r3_5`` (nats, words of length 8),
        ``ctrnn_cell_transitions``.
    arrays : dict
        ``symbols_r4`` (n_sym,), ``block_L`` (8,), ``block_entropy_r4``, ``block_entropy_r3_5``
        (8,), ``transition_matrix_r4`` (2, 2), ``ctrnn_transition_matrix`` (4, 4).
    """
    x = orbit_diagram(logistic_map, [4.0, 3.5], [0.1234], transient=100, n_keep=n_sym)
    s_chaos = symbolize(x[:, 0, 0], edges=[0.5])
    s_period = symbolize(x[:, 1, 0], edges=[0.5])
    Ls = np.arange(1, 9)
    # the chaotic CTRNN: sign pattern of (u1, u3), repeats collapsed
    sym_c = 2 * (ctrnn_orbit[:, 0, 0] > 0) + (ctrnn_orbit[:, 0, 2] > 0)
    seq_c = collapse_repeats(sym_c)
    metrics = {
        "entropy_rate_r4": float(entropy_rate(s_chaos, L=8)),
        "entropy_rate_r3_5": float(entropy_rate(s_period, L=8)),
        "ctrnn_cell_transitions": int(seq_c.size),
    }
    arrays = {
        "symbols_r4": s_chaos,
        "block_L": Ls,
        "block_entropy_r4": np.array([block_entropy(s_chaos, L) for L in Ls]),
        "block_entropy_r3_5": np.array([block_entropy(s_period, L) for L in Ls]),
        "transition_matrix_r4": transition_matrix(s_chaos),
        "ctrnn_transition_matrix": transition_matrix(seq_c, n_symbols=4),
    }
    return metrics, arrays


#: the metric keys of :func:`run`, in the order they are computed
METRICS: tuple[str, ...] = (
    "pitchfork_w", "pitchfork_is_branch_point",
    "branch_by_context", "branch_context_disagrees", "branch_by_context_short_tau",
    "branch_by_context_uncoupled", "branch_by_x0_uncoupled",
    "r1", "r2", "r3", "r4", "r5", "feigenbaum_delta",
    "lyapunov_r4", "lyapunov_r4_std", "lyapunov_agreement_median", "lyapunov_agreement_max",
    "lyapunov_curves_finite",
    "ctrnn_lambda1", "ctrnn_lambda2", "ctrnn_lambda3", "ctrnn_lambda4", "ctrnn_mle",
    "ctrnn_mle_std", "ctrnn_mle_half_dt", "ctrnn_spectrum_sum", "ctrnn_mean_divergence",
    "ctrnn_kaplan_yorke", "ctrnn_spectrum_finite",
    *(f"subnet_{m}_{p}_{s}" for m in ("projection", "conditional") for p in ("slow", "fast")
      for s in ("mean", "fraction_positive")),
    "subnet_exponents_finite",
    "entropy_rate_r4", "entropy_rate_r3_5", "ctrnn_cell_transitions",
    "n_lyapunov_steps", "n_spectrum_steps", "n_mle_samples", "n_mle_steps", "n_symbols",
)  # fmt: skip
#: the claim ids of :func:`run`, in table order
CLAIMS: tuple[str, ...] = (
    "pitchfork_at_w1",
    "branch_by_context",
    "fading_context_loses_goal",
    "period_doubling_r1_r2",
    "feigenbaum_delta",
    "lyapunov_r4_ln2",
    "ctrnn_chaos",
    "qr_matches_benettin",
    "not_an_euler_artefact",
    "volume_contraction",
    "subnet_projection_signs",
    "subnet_conditional_signs",
    "entropy_rate_pesin",
)

_TANI08 = "Tani, Nishimoto & Paine 2008"


def _add_claims(res: Result) -> None:
    """The claims of chapter 04, decided from ``res.metrics`` alone (the tests feed it the
    metrics of broken ingredients and check that the claims then fail)."""
    m = res.metrics
    w = m["pitchfork_w"]
    res.add_claim(
        "x ← tanh(w x): the origin loses stability in a pitchfork (branch point) at w = 1",
        1.0,
        round(w, 8) if math.isfinite(w) else "no bifurcation",
        bool(m["pitchfork_is_branch_point"]) and abs(w - 1) < 1e-6,
        id="pitchfork_at_w1",
        source=f"{_TANI08}, §6.1, Fig. 20 (branching as a pitchfork); w = 1 from the "
        "linearisation, Strogatz §3.4",
        criterion="continuation detects a branch point (not a fold) with |w − 1| < 1e-6",
    )
    by_c, disagree = m["branch_by_context"], m["branch_context_disagrees"]
    res.add_claim(
        "the goal context, not the sensory start, selects the branch after a shared approach",
        "the initial context state selects the goal",
        f"{100 * by_c:.0f} % by context; the start disagreed with it in {100 * disagree:.0f} %; "
        f"uncoupled context: {100 * m['branch_by_context_uncoupled']:.0f} %",
        by_c == 1.0 and disagree >= 0.25,
        id="branch_by_context",
        source=f"{_TANI08}, §3.3 (Fig. 4, 6) and §6.1, Fig. 20",
        criterion="every run ends on the branch of sign(c0), and sign(x0) ≠ sign(c0) in ≥ 25 % "
        "of the runs (so the sensory start cannot be what decides)",
    )
    short = m["branch_by_context_short_tau"]
    res.add_claim(
        f"a context that fades before the branch point loses the goal (τ_c = {CONTEXT_TAU_SHORT:g} "
        f"instead of {CONTEXT_TAU:g})",
        "τ less than half the normal value: goals not achieved",
        f"{100 * short:.0f} % by context",
        short < 0.9,
        id="fading_context_loses_goal",
        source=f"{_TANI08}, §3.3 (the τ trade-off)",
        criterion="fraction of runs on the branch of sign(c0) < 90 % with the fast context",
    )
    r1, r2 = m["r1"], m["r2"]
    res.add_claim(
        "logistic period doubling r₁ = 3, r₂ = 1 + √6",
        "3, 3.449490",
        f"{r1:.6f}, {r2:.6f}",
        abs(r1 - 3) < 1e-6 and abs(r2 - 1 - math.sqrt(6)) < 1e-6,
        id="period_doubling_r1_r2",
        source="known answer: Strogatz, Nonlinear Dynamics and Chaos, §10.2",
        criterion="|r₁ − 3| < 1e-6 and |r₂ − (1 + √6)| < 1e-6",
    )
    r345 = [m["r3"], m["r4"], m["r5"]]
    res.add_claim(
        "logistic r₃, r₄, r₅ and Feigenbaum's δ from the last three",
        f"{R_KNOWN[2]:.6f}, {R_KNOWN[3]:.6f}, {R_KNOWN[4]:.6f}; δ = {FEIGENBAUM_DELTA}",
        ", ".join(f"{r:.6f}" for r in r345) + f"; δ ≈ {m['feigenbaum_delta']:.4f}",
        all(abs(r - k) < 1e-6 for r, k in zip(r345, R_KNOWN[2:]))
        and abs(m["feigenbaum_delta"] - FEIGENBAUM_DELTA) < 0.005,
        id="feigenbaum_delta",
        source="known answer: Feigenbaum 1978; r₃–r₅ as tabulated in Strogatz §10.2",
        criterion="|r_k − table| < 1e-6 (k = 3, 4, 5) and |δ − 4.669202| < 0.005",
    )
    lam4 = m["lyapunov_r4"]
    res.add_claim(
        "logistic λ(r = 4) = ln 2 (two-trajectory estimate)",
        round(LN2, 6),
        round(lam4, 6),
        abs(lam4 - LN2) < 0.01 * LN2,
        id="lyapunov_r4_ln2",
        source="known answer (Strogatz §10.5); method: Benettin et al. 1980, as in Tani 2014, "
        "appendix",
        criterion="|λ(4) − ln 2| < 1 % of ln 2",
    )
    lam1, lam2 = m["ctrnn_lambda1"], m["ctrnn_lambda2"]
    res.add_claim(
        "a ≥ 3-unit CTRNN can be chaotic: λ₁ > 0, λ₂ ≈ 0 (flow)",
        "λ₁ > 0, λ₂ = 0",
        f"λ₁ = {lam1:.3f}, λ₂ = {lam2:+.4f}",
        lam1 > 0.1 and abs(lam2) < 0.02,
        id="ctrnn_chaos",
        source="Beer 1995 (chaos in small CTRNNs); λ₂ = 0 along the flow, Strogatz §10.5",
        criterion="λ₁ > 0.1 and |λ₂| < 0.02 per unit time (QR spectrum)",
    )
    res.add_claim(
        "QR spectrum agrees with the two-trajectory MLE",
        "equal",
        f"{lam1:.3f} vs {m['ctrnn_mle']:.3f}",
        abs(lam1 - m["ctrnn_mle"]) < 0.02,
        id="qr_matches_benettin",
        source=OURS,
        criterion="|λ₁(QR) − MLE(two-trajectory)| < 0.02",
    )
    res.add_claim(
        "the CTRNN's chaos is not an Euler artefact: MLE at dt = 0.02 and at dt = 0.01",
        "equal",
        f"{m['ctrnn_mle']:.3f} vs {m['ctrnn_mle_half_dt']:.3f}",
        abs(m["ctrnn_mle"] - m["ctrnn_mle_half_dt"]) < 0.03,
        id="not_an_euler_artefact",
        source=OURS,
        criterion="|MLE(dt) − MLE(dt/2)| < 0.03",
    )
    res.add_claim(
        "the exponents sum to the mean divergence of the flow (volumes contract)",
        "Σλ = ⟨div f⟩ < 0",
        f"{m['ctrnn_spectrum_sum']:.3f} vs {m['ctrnn_mean_divergence']:.3f}",
        abs(m["ctrnn_spectrum_sum"] - m["ctrnn_mean_divergence"]) < 0.05
        and m["ctrnn_mean_divergence"] < 0,
        id="volume_contraction",
        source="known answer (Liouville; Strogatz §9.2)",
        criterion="|Σλ − ⟨div f⟩| < 0.05 and ⟨div f⟩ < 0",
    )
    paper = (
        f"{PAPER_MLE['slow'][0]:+.6f} ({100 * PAPER_MLE['slow'][1]:.0f} %), "
        f"−{abs(PAPER_MLE['fast'][0]):.6f} ({100 * PAPER_MLE['fast'][1]:.0f} %)"
    )
    for method, label, cid, src in (
        ("projection", "projection reading", "subnet_projection_signs",
         "Tani 2014, §III-D and appendix (the reading as written)"),
        ("conditional", "conditional reading", "subnet_conditional_signs",
         "Tani 2014, §III-D (the sign pattern); the reading: Pecora & Carroll 1990"),
    ):  # fmt: skip
        s_mean = m[f"subnet_{method}_slow_mean"]
        f_mean = m[f"subnet_{method}_fast_mean"]
        s_pos = m[f"subnet_{method}_slow_fraction_positive"]
        f_pos = m[f"subnet_{method}_fast_fraction_positive"]
        res.add_claim(
            f"slow level MLE > 0, fast level < 0 — {label}",
            paper,
            f"{s_mean:+.6f} ({100 * s_pos:.0f} %), {f_mean:+.6f} ({100 * f_pos:.0f} %)",
            s_mean > 0 and f_mean < 0,
            id=cid,
            source=src,
            criterion="mean slow-level exponent > 0 and mean fast-level exponent < 0",
        )
    h = m["entropy_rate_r4"]
    res.add_claim(
        "entropy rate of the logistic map at r = 4 equals λ = ln 2 (Pesin)",
        round(LN2, 4),
        round(h, 4),
        abs(h - LN2) < 0.02,
        id="entropy_rate_pesin",
        source="known answer (Pesin's identity; the partition at x = 1/2 is generating)",
        criterion="|h(L = 8) − ln 2| < 0.02 nats",
    )


def run(scale: str = "book", seed: int = 0, progress: bool = True) -> Result:
    """Compute every measured fact of chapter 04 at ``scale`` and compare with the known values.

    Sizes (quick / book / paper): logistic exponent curve 240 / 1200 / 3000 values of ``r`` with
    3000 / 20 000 / 100 000 steps; CTRNN orbit 10 000 / 20 000 / 40 000 steps and spectrum
    20 000 / 100 000 / 200 000 steps; subnetwork MLE 10 / 100 / 100 samples of
    20 000 / 100 000 / 100 000 steps (the paper: 100 samples of 100 000 steps); symbol strings
    20 000 / 200 000 / 1 000 000 steps.

    Returns
    -------
    Result
        ``metrics`` (see the section functions of this module, plus ``r1`` .. ``r5`` and
        ``feigenbaum_delta``), ``claims`` and ``arrays`` for the chapter's figures.
    """
    scale = config.check_scale(scale)
    n_r, n_lam = config.by_scale((240, 3000), (1200, 20000), (3000, 100000), scale)
    T_c, n_spec = config.by_scale((10000, 20000), (20000, 100000), (40000, 200000), scale)
    n_mle, steps_mle = config.by_scale((10, 20000), (100, 100000), (100, 100000), scale)
    n_sym = config.by_scale(20000, 200000, 1000000, scale)
    rng = config.rng(seed + 4)

    res = Result()
    # one bar: five stages, and the subnetwork stage counts its four readings x levels
    stages = ["period doubling", "logistic λ", "CTRNN", "subnetwork MLE", "symbols", None]
    bar = None
    if progress:
        from tqdm import tqdm  # text on stderr: it shows in a notebook and in its export

        bar = tqdm(total=9, desc="attractors_chaos", unit="stage", mininterval=1.0)
    next_stage = iter(stages)

    def done(metrics: dict, arrays: dict, n: int = 1) -> None:
        res.metrics.update(metrics)
        res.arrays.update(arrays)
        if bar is not None:
            stage = next(next_stage)
            if stage:
                bar.set_postfix_str(stage, refresh=True)
            bar.update(n)

    m1, a1 = pitchfork(np.linspace(0.2, 2.0, 91))
    m2, a2 = branch_selection(config.rng(seed + 5))
    done({**m1, **m2}, {**a1, **a2})

    rs = period_doubling_points(5)
    # delta_k = (r_k - r_{k-1}) / (r_{k+1} - r_k)
    deltas = (rs[1:-1] - rs[:-2]) / (rs[2:] - rs[1:-1])
    done(
        {
            **{f"r{k + 1}": float(r) for k, r in enumerate(rs)},
            "feigenbaum_delta": float(deltas[-1]),
        },
        {"period_doubling_r": rs, "feigenbaum_deltas": deltas},
    )
    done(*logistic_exponents(np.linspace(2.8, 4.0, n_r), n_lam, rng))
    done(*ctrnn_chaos(T_c, n_spec, rng))
    done(*subnetwork_mle(n_mle, steps_mle, seed=seed, progress=bar if bar else False), n=0)
    done(*symbolic_entropy(n_sym, res.arrays["ctrnn_orbit"]))
    if bar is not None:
        bar.close()
    res.metrics.update({"n_lyapunov_steps": n_lam, "n_spectrum_steps": n_spec})
    res.metrics.update({"n_mle_samples": n_mle, "n_mle_steps": steps_mle, "n_symbols": n_sym})
    _add_claims(res)
    return res
