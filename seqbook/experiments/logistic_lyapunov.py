"""The Lyapunov exponent of the logistic map ``x <- r x (1 - x)`` against ``r``.

A small, complete experiment that exercises the whole path from ``run`` to the CLI. The exponent
is the orbit average of ``ln |f'(x)| = ln |r (1 - 2x)|``, computed for all values of ``r`` at
once (one Python loop over time, numpy over ``r`` and over initial conditions). Known answers
(Strogatz, *Nonlinear Dynamics and Chaos*, §10.5; Feigenbaum 1978): the exponent
at ``r = 4`` is ``ln 2``; it is zero at the period-doubling points ``r = 3`` and ``1 + sqrt 6``;
it turns positive past the onset of chaos near ``r = 3.5699``.
"""

from __future__ import annotations

import math

import numpy as np

from seqbook import config
from seqbook.experiments import Result

DESCRIPTION = "Lyapunov exponent of the logistic map against r (known answer: ln 2 at r = 4)"

R_INF = 3.569946  # onset of chaos (Feigenbaum point)

#: the metric keys ``run`` returns
METRICS: tuple[str, ...] = (
    "lyapunov_at_r4",
    "relative_error_at_r4",
    "first_r_with_positive_exponent",
    "n_r",
    "n_steps",
)
#: the claim ids ``run`` makes
CLAIMS: tuple[str, ...] = ("ln2_at_r4", "positive_past_r_inf")


def lyapunov_logistic(r: np.ndarray, n_steps: int, n_transient: int, x0: np.ndarray) -> np.ndarray:
    """Orbit-average estimate of the Lyapunov exponent for each ``r`` and initial condition.

    Parameters
    ----------
    r : ndarray, shape (R,)
        Parameter values in (0, 4].
    n_steps, n_transient : int
        Steps averaged, and steps discarded first.
    x0 : ndarray, shape (S,)
        Initial conditions in (0, 1).

    Returns
    -------
    ndarray, shape (R, S)
        The exponent for every pair (r, x0).
    """
    r = np.asarray(r, dtype=float)
    x0 = np.asarray(x0, dtype=float)
    if r.ndim != 1 or np.any(~np.isfinite(r)) or np.any((r <= 0) | (r > 4)):
        raise ValueError(f"r must be a 1-D array of values in (0, 4], got {r!r}")
    if x0.ndim != 1 or np.any((x0 <= 0) | (x0 >= 1)):
        raise ValueError(f"x0 must be a 1-D array of values in (0, 1), got {x0!r}")
    if n_steps < 1 or n_transient < 0:
        raise ValueError(f"need n_steps >= 1 and n_transient >= 0, got {n_steps}, {n_transient}")
    x = np.broadcast_to(x0, (r.size, x0.size)).copy()
    rr = r[:, None]
    for _ in range(n_transient):
        x = rr * x * (1.0 - x)
    total = np.zeros_like(x)
    tiny = np.finfo(float).tiny
    for _ in range(n_steps):
        total += np.log(np.maximum(np.abs(rr * (1.0 - 2.0 * x)), tiny))
        x = rr * x * (1.0 - x)
    return total / n_steps


def run(scale: str = "book", seed: int = 0, progress: bool = True) -> Result:
    """Sweep ``r`` over [2.5, 4] and compare with the known exponents."""
    scale = config.check_scale(scale)
    rng = config.rng(seed)
    n_r, n_steps, n_x0 = config.by_scale(
        (200, 2000, 4), (1000, 20000, 8), (4000, 100000, 16), scale
    )
    r = np.linspace(2.5, 4.0, n_r)
    x0 = rng.uniform(0.05, 0.95, size=n_x0)
    from tqdm.auto import tqdm  # text on stderr: a few seconds at book scale on a busy machine

    bar = tqdm(total=2, desc="logistic_lyapunov", unit="stage", disable=not progress, leave=False)
    bar.set_postfix_str(f"{n_r} values of r")
    lam = lyapunov_logistic(r, n_steps, n_transient=500, x0=x0).mean(axis=1)
    bar.update(1)
    bar.set_postfix_str("r = 4")
    lam4 = float(lyapunov_logistic(np.array([4.0]), n_steps * 5, 500, x0).mean())
    bar.update(1)
    bar.close()
    r_pos = r[lam > 1e-3]
    first_positive = float(r_pos.min()) if r_pos.size else float("nan")
    res = Result()
    res.metrics = {
        "lyapunov_at_r4": lam4,
        "relative_error_at_r4": abs(lam4 - math.log(2)) / math.log(2),
        "first_r_with_positive_exponent": first_positive,
        "n_r": n_r,
        "n_steps": n_steps,
    }
    res.add_claim(
        "λ(r = 4) = ln 2",
        round(math.log(2), 6),
        round(lam4, 6),
        abs(lam4 - math.log(2)) < 0.01 * math.log(2),
        id="ln2_at_r4",
        source="known result (Strogatz, Nonlinear Dynamics and Chaos, §10.5); not in the papers",
        criterion="|λ(4) − ln 2| < 1 % of ln 2",
    )
    res.add_claim(
        "λ turns positive at the onset of chaos r∞",
        R_INF,
        round(first_positive, 4),
        abs(first_positive - R_INF) < 0.02,
        id="positive_past_r_inf",
        source="known result (Feigenbaum 1978: r∞ ≈ 3.5699); not in the papers",
        criterion="|first r with λ > 10⁻³ − r∞| < 0.02",
    )
    res.arrays = {"r": r, "lyapunov": lam}
    return res
