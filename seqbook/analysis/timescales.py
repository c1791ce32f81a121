"""Autocorrelation and the autocorrelation time of unit activity.

The normalised autocorrelation of a stationary signal ``x_t`` at lag ``k`` is
``rho(k) = C(k) / C(0)`` with ``C(k) = E[(x_t - m)(x_{t+k} - m)]``. Two standard summaries of
how long a unit remembers (Sokal 1997, "Monte Carlo methods in statistical mechanics", §3):

- the **e-folding time** ``tau_e``: the lag at which ``rho`` first falls to ``1/e``
  (``log rho`` interpolated between lags, exact for an exponential). For an AR(1) process ``x_{t+1} = phi x_t + noise``,
  ``rho(k) = phi^k`` and ``tau_e = -1 / ln(phi)``;
- the **integrated time** ``tau_int = 1 + 2 sum_{k>=1} rho(k)``, summed up to the first window
  ``M`` with ``M >= c tau_int(M)`` (Sokal's automatic window, ``c = 5``), which keeps the noise
  of far lags out. For AR(1), ``tau_int = (1 + phi) / (1 - phi)``.

A leaky unit ``u_{t+1} = (1 - 1/tau) u_t + (1/tau) input_t`` driven by white input is AR(1)
with ``phi = 1 - 1/tau``, so ``tau_e = -1/ln(1 - 1/tau) ~ tau - 1/2``: the e-folding time reads a
unit's time constant off its activity (chapter 10, slow vs fast units of an MTRNN).

Several sequences of the same units are pooled: their autocovariances (each about its own
mean) are summed before normalising, computed for all units and sequences at once by FFT.
"""

from __future__ import annotations

import numpy as np

from seqbook.analysis._checks import positive_int

_BLOCK = 1 << 22  # FFT points transformed at once (sequences x units x padded steps)


def _as_activity(x) -> tuple[np.ndarray, bool]:
    """``x`` as ``(B, T, n)`` float64 and whether the caller gave a single unit ``(T,)``."""
    arr = np.array(x, dtype=float)
    single = arr.ndim == 1
    if arr.ndim == 1:
        arr = arr[None, :, None]
    elif arr.ndim == 2:
        arr = arr[None]
    elif arr.ndim != 3:
        raise ValueError(
            f"x must have shape (T,), (T, n_units) or (B, T, n_units), got shape {arr.shape}"
        )
    if arr.shape[1] < 3:
        raise ValueError(f"x must hold at least 3 time steps, got {arr.shape[1]}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(
            f"x must be finite, got {int(np.count_nonzero(~np.isfinite(arr)))} non-finite value(s)"
        )
    return arr, single


def _autocov(arr: np.ndarray, max_lag: int) -> np.ndarray:
    """Pooled autocovariance for lags ``0 .. max_lag``, shape (max_lag + 1, n)."""
    B, T, n = arr.shape
    nfft = 1 << int(np.ceil(np.log2(2 * T - 1)))
    total = np.zeros((max_lag + 1, n))
    # blocks of (sequences x units) small enough to transform at once
    per_block = max(1, _BLOCK // nfft)
    units = min(n, per_block)
    seqs = max(1, per_block // units)
    for b0 in range(0, B, seqs):
        for j0 in range(0, n, units):
            z = arr[b0 : b0 + seqs, :, j0 : j0 + units]
            z = z - z.mean(axis=1, keepdims=True)
            f = np.fft.rfft(z, n=nfft, axis=1)
            acov = np.fft.irfft(f * np.conj(f), n=nfft, axis=1)[:, : max_lag + 1]
            total[:, j0 : j0 + units] += acov.sum(axis=0)
    # the estimator 1/(T - k) sum_t z_t z_{t+k}, pooled over sequences (unbiased but for the
    # mean, which each sequence estimates itself)
    return total / (B * (T - np.arange(max_lag + 1)))[:, None]


def autocorrelation(x, max_lag: int | None = None) -> np.ndarray:
    """Normalised autocorrelation ``rho(k)`` of each unit, pooled over sequences.

    Parameters
    ----------
    x : array_like, shape (T,), (T, n_units) or (B, T, n_units)
        Activity: one unit, several units, or a batch of sequences of the same units (time
        is axis 0 of a 2-D array and axis 1 of a 3-D array, the book's ``[batch, time, dim]``).
    max_lag : int, optional
        Largest lag (default ``T - 1``; at most ``T - 1``).

    Returns
    -------
    ndarray, shape (max_lag + 1,) for a 1-D ``x``, else (max_lag + 1, n_units)
        ``rho(0) = 1``; NaN for a unit whose activity is constant.

    Notes
    -----
    The estimator divides the lag-``k`` sum by the ``T - k`` products it has (unbiased but for
    the mean), so the short lags that set an e-folding time are not shrunk toward 0. The price
    is at long lags: from only ``T - k`` products the estimate is noisy and, unlike the
    ``1/T`` estimator, not bounded by 1 in magnitude — a slow drift over a short sequence gives
    values below −1 near ``k = T - 1``. Read or plot ``rho`` up to ``T / 2`` at most (the default
    window of :func:`autocorrelation_time`), better ``T / 4`` (Box & Jenkins' rule of thumb).

    Examples
    --------
    A period-4 square wave is uncorrelated at lag 1, anti-correlated at lag 2 and back in
    phase at lag 4:

    >>> import numpy as np
    >>> x = np.tile([1.0, 1.0, -1.0, -1.0], 250)
    >>> autocorrelation(x, max_lag=4).round(2)
    array([ 1.,  0., -1., -0.,  1.])
    """
    arr, single = _as_activity(x)
    T = arr.shape[1]
    max_lag = T - 1 if max_lag is None else positive_int(max_lag, "max_lag", minimum=0)
    if max_lag > T - 1:
        raise ValueError(f"max_lag must be <= T - 1 = {T - 1}, got {max_lag}")
    c = _autocov(arr, max_lag)
    with np.errstate(invalid="ignore", divide="ignore"):
        rho = np.where(c[:1] > 0, c / np.where(c[:1] > 0, c[:1], 1.0), np.nan)
    return rho[:, 0] if single else rho


def _e_folding(rho: np.ndarray) -> np.ndarray:
    """First lag where ``rho`` falls to ``1/e``, linearly interpolated; inf if it never does."""
    L, n = rho.shape
    target = np.exp(-1.0)
    below = rho <= target
    below[0] = False
    has = below.any(axis=0)
    k = np.argmax(below, axis=0)  # first lag at or below 1/e
    km = np.maximum(k - 1, 0)
    cols = np.arange(n)
    r0, r1 = rho[km, cols], rho[k, cols]
    with np.errstate(invalid="ignore", divide="ignore"):
        # interpolate log rho (exact for an exponential decay), or rho where it is not positive
        log_frac = (np.log(r0) + 1.0) / (np.log(r0) - np.log(r1))
        lin_frac = (r0 - target) / (r0 - r1)
        frac = np.where(r1 > 0, log_frac, lin_frac)
        frac = np.where(r0 > r1, frac, 0.0)
    tau = np.where(has, km + frac, np.inf)
    return np.where(np.isnan(rho[0]), np.nan, tau)


def _integrated(rho: np.ndarray, c: float) -> np.ndarray:
    """Integrated time with Sokal's window ``M >= c tau_int(M)``; inf if no window fits."""
    L, n = rho.shape
    tau_M = 1.0 + 2.0 * np.cumsum(rho[1:], axis=0)  # tau_int summed up to lag M = 1 .. L - 1
    M = np.arange(1, L)[:, None]
    ok = M >= c * tau_M
    has = ok.any(axis=0)
    first = np.argmax(ok, axis=0)
    tau = np.where(has, tau_M[first, np.arange(n)], np.inf)
    return np.where(np.isnan(rho[0]), np.nan, tau)


def autocorrelation_time(
    x,
    *,
    method: str = "e-folding",
    max_lag: int | None = None,
    window: float = 5.0,
) -> np.ndarray | float:
    """Autocorrelation time of each unit's activity, in steps.

    Parameters
    ----------
    x : array_like, shape (T,), (T, n_units) or (B, T, n_units)
        As :func:`autocorrelation`. For a trustworthy estimate ``T`` should be many times the
        time being measured (a slow unit needs long sequences, or several of them).
    method : {"e-folding", "integrated"}
        ``"e-folding"``: first lag where ``rho`` reaches ``1/e``; ``"integrated"``:
        ``1 + 2 sum rho(k)`` over Sokal's automatic window.
    max_lag : int, optional
        Largest lag examined (default ``T // 2``).
    window : float
        Sokal's ``c`` for ``"integrated"`` (``> 0``).

    Returns
    -------
    float for a 1-D ``x``, else ndarray, shape (n_units,)
        ``inf`` where ``rho`` does not decay within ``max_lag`` (the unit is slower than the
        window can tell), NaN for a constant unit. Values below one step only say that the
        unit forgets within a step (white noise gives a few tenths).

    Examples
    --------
    An AR(1) process with ``phi = 0.9`` has ``tau_e = -1/ln 0.9 = 9.49`` and
    ``tau_int = 1.9 / 0.1 = 19``:

    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> x = np.zeros((20, 5000))
    >>> for t in range(1, 5000):
    ...     x[:, t] = 0.9 * x[:, t - 1] + rng.normal(size=20)
    >>> x = x[:, :, None]  # (B = 20 sequences, T, 1 unit)
    >>> tau_e = autocorrelation_time(x)[0]
    >>> tau_int = autocorrelation_time(x, method="integrated")[0]
    >>> round(float(tau_e), 1), round(float(tau_int), 1)  # estimates from 100 000 samples
    (9.4, 18.2)
    """
    if method not in ("e-folding", "integrated"):
        raise ValueError(f"method must be 'e-folding' or 'integrated', got {method!r}")
    arr, single = _as_activity(x)
    T = arr.shape[1]
    max_lag = T // 2 if max_lag is None else positive_int(max_lag, "max_lag")
    if max_lag > T - 1:
        raise ValueError(f"max_lag must be <= T - 1 = {T - 1}, got {max_lag}")
    rho = autocorrelation(arr, max_lag)
    if method == "e-folding":
        tau = _e_folding(rho)
    else:
        if not (np.isfinite(window) and window > 0):
            raise ValueError(f"window must be a finite number > 0, got {window}")
        tau = _integrated(rho, float(window))
    return float(tau[0]) if single else tau


def timescale_ratio(slow, fast, *, method: str = "e-folding", max_lag: int | None = None) -> float:
    """Median autocorrelation time of the ``slow`` units over that of the ``fast`` units.

    Parameters
    ----------
    slow, fast : array_like, shape (T,), (T, n) or (B, T, n)
        Activities of the two groups (e.g. an MTRNN's slow and fast context units).
    method, max_lag
        As :func:`autocorrelation_time`. Constant units (NaN) are left out of the medians.

    Returns
    -------
    float
        ``> 1`` when the slow units are slower; ``inf`` if a slow median did not decay.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(2000.0)
    >>> slow, fast = np.sin(2 * np.pi * t / 400), np.sin(2 * np.pi * t / 40)
    >>> round(timescale_ratio(slow, fast))
    10
    """
    ts = np.atleast_1d(autocorrelation_time(slow, method=method, max_lag=max_lag))
    tf = np.atleast_1d(autocorrelation_time(fast, method=method, max_lag=max_lag))
    if np.all(np.isnan(ts)) or np.all(np.isnan(tf)):
        raise ValueError("slow and fast must each hold at least one unit whose activity varies")
    return float(np.nanmedian(ts) / np.nanmedian(tf))


__all__ = ["autocorrelation", "autocorrelation_time", "timescale_ratio"]
