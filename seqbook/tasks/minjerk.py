"""Minimum-jerk movements: the point-to-point profile and the spline through via-points.

Flash & Hogan (1985) showed that smooth, unconstrained reaching movements of the hand are well
described by the path that minimises the integrated squared jerk,

    C = ∫_0^T ||d³x/dt³||² dt .

Between rest states (zero velocity and acceleration at both ends) the minimiser is the quintic

    x(t) = x0 + (x1 − x0) s(τ),   s(τ) = 10 τ³ − 15 τ⁴ + 6 τ⁵,   τ = t / T,

(Flash & Hogan 1985, Eq. 4 in our notation). Through via-points passed at given times the
minimiser is a piecewise quintic whose velocity, acceleration, jerk and snap are continuous at
the via-points (the Euler–Lagrange equation on each piece is d⁶x/dt⁶ = 0, and the free interior
boundary terms force continuity of derivatives 1–4); we solve for it exactly with one linear
system. The times of the via-points are inputs (uniform by default), not optimised.

Everything works on any number of coordinates at once (joint space, Cartesian, a batch of
movements): the points have shape ``(m, ...)`` and the trailing dimensions are carried along.
Velocities and accelerations are the analytic derivatives of the polynomials.

Examples
--------
>>> import numpy as np
>>> from seqbook.tasks.minjerk import minjerk, minjerk_profile
>>> s, sd, sdd = minjerk_profile(np.array([0.0, 0.5, 1.0]))
>>> s.tolist(), sd.tolist()  # half-way at mid-time, peak speed 15/8, at rest at both ends
([0.0, 0.5, 1.0], [0.0, 1.875, 0.0])
>>> m = minjerk(np.zeros(2), np.ones(2), 5)
>>> m.x[:, 0].tolist()
[0.0, 0.103515625, 0.5, 0.896484375, 1.0]
"""

from __future__ import annotations

from math import factorial
from typing import NamedTuple

import numpy as np

from seqbook._checks import check_int

__all__ = ["MinJerkSpline", "Samples", "minjerk", "minjerk_profile", "minjerk_via"]


class Samples(NamedTuple):
    """A sampled movement: times and the position, velocity and acceleration at them.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Times [s].
    x, xd, xdd : ndarray, shape (n, ...)
        Position, velocity and acceleration (trailing shape of the points).
    """

    t: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    xdd: np.ndarray


def minjerk_profile(tau) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The normalised minimum-jerk profile and its first two derivatives.

    Parameters
    ----------
    tau : array_like
        Normalised time in [0, 1] (any shape).

    Returns
    -------
    s, ds, dds : ndarray, same shape as ``tau``
        ``s = 10τ³ − 15τ⁴ + 6τ⁵`` (0 → 1) and its derivatives with respect to τ.

    Raises
    ------
    ValueError
        If any ``tau`` is outside [0, 1] or not finite.
    """
    tau = np.asarray(tau, dtype=float)
    if not np.all(np.isfinite(tau)) or np.any((tau < 0.0) | (tau > 1.0)):
        raise ValueError(
            f"tau must lie in [0, 1], got values in [{np.nanmin(tau)}, {np.nanmax(tau)}]"
        )
    t2 = tau * tau
    # Flash & Hogan 1985, Eq. 4 (rest-to-rest quintic) and its derivatives
    s = t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2)
    ds = 30.0 * t2 * (1.0 - 2.0 * tau + t2)
    dds = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2)
    return s, ds, dds


def _check_n(n) -> int:
    return check_int("n (number of samples)", n, minimum=2)


def _check_duration(duration) -> float:
    duration = float(duration)
    if not np.isfinite(duration) or duration <= 0.0:
        raise ValueError(f"duration must be a positive finite number of seconds, got {duration}")
    return duration


def minjerk(x0, x1, n: int, duration: float = 1.0) -> Samples:
    """Rest-to-rest minimum-jerk movement from ``x0`` to ``x1``, sampled at ``n`` times.

    Parameters
    ----------
    x0, x1 : array_like, same shape (...)
        Start and end points.
    n : int
        Number of samples (>= 2), uniform in time, both ends included.
    duration : float
        Movement time T [s].

    Returns
    -------
    Samples
        ``t`` (n,), ``x``, ``xd``, ``xdd`` of shape (n, ...).
    """
    x0 = np.asarray(x0, dtype=float)
    x1 = np.asarray(x1, dtype=float)
    if x0.shape != x1.shape:
        raise ValueError(f"x0 and x1 must have the same shape, got {x0.shape} and {x1.shape}")
    if not (np.all(np.isfinite(x0)) and np.all(np.isfinite(x1))):
        raise ValueError("x0 and x1 must be finite (found NaN or inf)")
    n = _check_n(n)
    T = _check_duration(duration)
    t = np.linspace(0.0, T, n)
    s, ds, dds = minjerk_profile(t / T)
    dx = x1 - x0
    expand = (slice(None),) + (None,) * x0.ndim
    return Samples(t, x0 + s[expand] * dx, (ds / T)[expand] * dx, (dds / T**2)[expand] * dx)


def _deriv_row(s: float, r: int) -> np.ndarray:
    """Coefficients of the r-th derivative of (1, s, ..., s⁵) at s, shape (6,)."""
    row = np.zeros(6)
    for j in range(r, 6):
        row[j] = factorial(j) / factorial(j - r) * s ** (j - r)
    return row


class MinJerkSpline:
    """Minimum-jerk path through via-points passed at given times, rest to rest.

    Parameters
    ----------
    points : array_like, shape (m, ...)
        The via-points, m >= 2, first = start, last = end; any trailing shape (e.g. (6,)
        joint angles or (3,) positions, or (batch, 3)).
    times : array_like, shape (m,), optional
        Strictly increasing passage times [s]. Default: uniform on [0, duration].
    duration : float
        Total time when ``times`` is not given.

    Notes
    -----
    The path is a quintic on each of the ``m − 1`` intervals, with zero velocity and
    acceleration at both ends, and continuous derivatives up to the fourth at the interior
    via-points: the minimiser of the integrated squared jerk under these constraints
    (Flash & Hogan 1985). With m = 2 it is the quintic of ``minjerk``. The path may overshoot
    between via-points (it is a spline, not a monotone interpolant).
    """

    def __init__(self, points, times=None, duration: float = 1.0):
        P = np.asarray(points, dtype=float)
        if P.ndim == 0 or P.shape[0] < 2:
            raise ValueError(
                f"points must have shape (m, ...) with m >= 2 via-points, got shape {P.shape}"
            )
        if not np.all(np.isfinite(P)):
            raise ValueError("points contain NaN or inf")
        m = P.shape[0]
        if times is None:
            times = np.linspace(0.0, _check_duration(duration), m)
        times = np.asarray(times, dtype=float)
        if times.shape != (m,):
            raise ValueError(f"times must have shape ({m},) (one per via-point), got {times.shape}")
        if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0.0):
            raise ValueError(f"times must be finite and strictly increasing, got {times}")
        self.points = P
        self.times = times
        self.trailing_shape = P.shape[1:]
        self.coef = self._solve(P.reshape(m, -1), np.diff(times))  # (m-1, 6, C)

    @staticmethod
    def _solve(P: np.ndarray, h: np.ndarray) -> np.ndarray:
        """Coefficients of the C4 piecewise quintic, shape (m − 1, 6, C)."""
        k = h.size  # number of pieces
        A = np.zeros((6 * k, 6 * k))
        b = np.zeros((6 * k, P.shape[1]))
        row = 0
        for i in range(k):
            c = slice(6 * i, 6 * i + 6)
            # interpolation at both ends of piece i
            A[row, c] = _deriv_row(0.0, 0)
            b[row] = P[i]
            A[row + 1, c] = _deriv_row(h[i], 0)
            b[row + 1] = P[i + 1]
            row += 2
        # rest at the start and at the end: zero velocity and acceleration
        for r in (1, 2):
            A[row, 0:6] = _deriv_row(0.0, r)
            A[row + 1, 6 * (k - 1) : 6 * k] = _deriv_row(h[-1], r)
            row += 2
        # Euler–Lagrange: derivatives 1..4 continuous at interior via-points
        for i in range(k - 1):
            for r in (1, 2, 3, 4):
                A[row, 6 * i : 6 * i + 6] = _deriv_row(h[i], r)
                A[row, 6 * i + 6 : 6 * i + 12] = -_deriv_row(0.0, r)
                row += 1
        coef = np.linalg.solve(A, b)
        return coef.reshape(k, 6, -1)

    def __call__(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration at times ``t``.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times within [times[0], times[-1]].

        Returns
        -------
        x, xd, xdd : ndarray, shape (n, ...)
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        t0, t1 = self.times[0], self.times[-1]
        span = 1e-12 * max(1.0, abs(t1))
        if t.ndim != 1 or not np.all(np.isfinite(t)) or t.min() < t0 - span or t.max() > t1 + span:
            raise ValueError(f"t must be a 1-D array of times in [{t0}, {t1}], got {t}")
        seg = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.coef.shape[0] - 1)
        s = (t - self.times[seg])[:, None]
        c = self.coef[seg]  # (n, 6, C)
        x = c[:, 5]
        xd = 5.0 * c[:, 5]
        xdd = 20.0 * c[:, 5]
        for j in (4, 3, 2, 1, 0):  # Horner
            x = x * s + c[:, j]
            if j >= 1:
                xd = xd * s + j * c[:, j]
            if j >= 2:
                xdd = xdd * s + j * (j - 1) * c[:, j]
        shape = (t.size,) + self.trailing_shape
        return x.reshape(shape), xd.reshape(shape), xdd.reshape(shape)

    def sample(self, n: int) -> Samples:
        """``n`` samples uniform in time from the first to the last via-point (both included)."""
        t = np.linspace(self.times[0], self.times[-1], _check_n(n))
        return Samples(t, *self(t))


def minjerk_via(points, n: int, duration: float = 1.0, times=None) -> Samples:
    """Minimum-jerk path through via-points, rest to rest, sampled at ``n`` uniform times.

    Parameters
    ----------
    points : array_like, shape (m, ...)
        Via-points (m >= 2), e.g. joint vectors (m, 6) or positions (m, 3).
    n : int
        Number of samples (>= 2), both ends included.
    duration : float
        Total time [s] when ``times`` is not given (the via-points are then equally spaced
        in time).
    times : array_like, shape (m,), optional
        Passage times of the via-points.

    Returns
    -------
    Samples
        ``t`` (n,), ``x``, ``xd``, ``xdd`` of shape (n, ...).
    """
    return MinJerkSpline(points, times=times, duration=duration).sample(n)
