"""Is a symbol sequence periodic, with which period, and how much of it does that period explain?

Chapter 11 reads a network's generated behaviour as a string of primitives or transitions
(e.g. ``"LCRCLR..."``) and asks whether it is periodic (a limit cycle; the slow units lesioned)
or not (chaotic itinerancy; Namikawa, Nishimoto & Tani 2011). Here a period ``p`` is scored by
how often the symbol ``p`` steps back predicts the present one,

    ``fraction(p) = mean_{t >= p} [s_t == s_{t-p}]``,

which is 1 for an exactly periodic sequence and about ``sum_a P(a)^2`` for independent symbols,
whatever ``p``. The reported period is the smallest ``p`` whose fraction is within ``tol`` of the
best (default ``tol = 0.05``): the multiples ``2p, 3p, ...`` of a true period score as well,
and a long multiple can even score slightly better by comparing a glitch only once.
A sequence that settles into a cycle after a transient is also described by its ``onset``: the
first step from which it repeats exactly with that period.

Every candidate period and every sequence of a batch are compared at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seqbook.analysis._checks import nonnegative_float, positive_int

_BLOCK = 1 << 24  # booleans compared at once (batch x periods x steps)


def _as_codes(symbols) -> tuple[np.ndarray, bool, np.ndarray]:
    """Symbols of any kind (a str is a sequence of characters) as int ``(B, T)``, and the kinds."""
    if isinstance(symbols, str):
        symbols = list(symbols)
    s = np.asarray(symbols)
    if s.ndim not in (1, 2) or s.shape[-1] < 2:
        raise ValueError(
            "symbols must have shape (T,) or (B, T) with T >= 2 (one sequence, or a batch of "
            f"equal length), got shape {s.shape}"
        )
    if s.dtype.kind == "f" and not np.all(np.isfinite(s)):
        raise ValueError("symbols must not contain NaN or inf")
    if s.dtype.kind == "O":
        raise TypeError("symbols must be numbers or strings of one kind, got an object array")
    kinds, codes = np.unique(s, return_inverse=True)
    codes = codes.reshape(s.shape)
    return np.atleast_2d(codes), s.ndim == 1, kinds


@dataclass(frozen=True)
class Periodicity:
    """The best period of each sequence (arrays of shape ``(B,)`` for a batch, scalars for one).

    Attributes
    ----------
    period : int or ndarray of int
        Smallest period whose ``fraction`` is within ``tol`` of the best.
    fraction : float or ndarray
        Fraction of steps ``t >= period`` with ``s_t == s_{t - period}``: the share of the
        sequence that the period explains (1 for an exactly periodic sequence).
    onset : int or ndarray of int
        First step from which the sequence repeats exactly with ``period`` to its end.
    tail_fraction : float or ndarray
        ``(T - onset) / T``: the share of the sequence that is an exact cycle.
    fractions : ndarray, shape (max_period,) or (B, max_period)
        ``fraction(p)`` for ``p = 1 .. max_period`` (for a periodogram-like plot).
    cycle : list, or list of lists for a batch
        The last ``period`` symbols, in the caller's symbols (the cycle the sequence ends in).
    """

    period: int | np.ndarray
    fraction: float | np.ndarray
    onset: int | np.ndarray
    tail_fraction: float | np.ndarray
    fractions: np.ndarray
    cycle: list


def find_period(
    symbols,
    *,
    max_period: int | None = None,
    min_repeats: int = 2,
    tol: float = 0.05,
) -> Periodicity:
    """The period of a symbol sequence and the fraction of the sequence it explains.

    Parameters
    ----------
    symbols : array_like, shape (T,) or (B, T), or a str
        Integers, labels such as ``"L"``/``"C"``/``"R"``, or a string read character by
        character. A 2-D array is a batch of equally long sequences.
    max_period : int, optional
        Longest period tried (default and upper limit: ``T // min_repeats``).
    min_repeats : int
        A period must fit at least this many times in the sequence (``>= 2``).
    tol : float
        Periods whose fraction is within ``tol`` of the best count as equally good; the
        smallest of them is reported (``tol = 0``: the best-scoring period, which for a sequence
        with a glitch may be a multiple of the true one).

    Returns
    -------
    Periodicity

    Examples
    --------
    >>> r = find_period("ABCABCABCABC")
    >>> int(r.period), float(r.fraction), int(r.onset)
    (3, 1.0, 0)

    A transient, then a cycle of period 2 (as a lesioned network settles into one):

    >>> r = find_period("CCRLRLRLRLRLRLRLRLRL")
    >>> int(r.period), int(r.onset), float(r.tail_fraction), round(float(r.fraction), 3)
    (2, 2, 0.9, 0.889)
    >>> r.cycle
    ['R', 'L']
    """
    codes, single, kinds = _as_codes(symbols)
    B, T = codes.shape
    min_repeats = positive_int(min_repeats, "min_repeats", minimum=2)
    p_max = T // min_repeats
    if p_max < 1:
        raise ValueError(
            f"symbols must be at least min_repeats = {min_repeats} steps long, got T = {T}"
        )
    P = p_max if max_period is None else positive_int(max_period, "max_period")
    if P > p_max:
        raise ValueError(
            f"max_period must be <= T // min_repeats = {p_max} (T = {T}), got {max_period}"
        )
    tol = nonnegative_float(tol, "tol")
    t = np.arange(T)
    fractions = np.empty((B, P))
    last_bad = np.empty((B, P), dtype=int)  # latest t with s_t != s_{t-p}, or -1
    step = max(1, _BLOCK // max(1, B * T))
    for p0 in range(1, P + 1, step):
        p = np.arange(p0, min(P, p0 + step - 1) + 1)
        back = t[None, :] - p[:, None]  # (P_block, T)
        valid = back >= 0
        # s_t == s_{t-p} for every sequence, period and step, shape (B, P_block, T)
        same = codes[:, None, :] == codes[:, np.maximum(back, 0)]
        bad = valid[None] & ~same
        fractions[:, p - 1] = (valid[None] & same).sum(axis=2) / (T - p)[None, :]
        rev = np.argmax(bad[:, :, ::-1], axis=2)
        last_bad[:, p - 1] = np.where(bad.any(axis=2), T - 1 - rev, -1)
    best = fractions.max(axis=1, keepdims=True)
    period_idx = np.argmax(fractions >= best - tol, axis=1)  # the smallest good period
    rows = np.arange(B)
    period = period_idx + 1
    frac = fractions[rows, period_idx]
    lb = last_bad[rows, period_idx]
    # a mismatch of s_t with s_{t-p} means the exact cycle starts after t - p
    onset = np.where(lb >= 0, lb - period + 1, 0)
    tail = (T - onset) / T
    cycle = [[kinds[c].item() for c in codes[b, T - period[b] :]] for b in range(B)]
    if single:
        return Periodicity(
            period=int(period[0]),
            fraction=float(frac[0]),
            onset=int(onset[0]),
            tail_fraction=float(tail[0]),
            fractions=fractions[0],
            cycle=cycle[0],
        )
    return Periodicity(
        period=period,
        fraction=frac,
        onset=onset,
        tail_fraction=tail,
        fractions=fractions,
        cycle=cycle,
    )


def is_periodic(
    symbols,
    *,
    min_fraction: float = 0.95,
    max_period: int | None = None,
    min_repeats: int = 2,
) -> bool | np.ndarray:
    """Whether a sequence is (nearly) periodic: its best period explains ``>= min_fraction``.

    Parameters
    ----------
    symbols : array_like, shape (T,) or (B, T), or a str
    min_fraction : float
        In ``(0, 1]``; 1 asks for an exactly periodic sequence from the first step.
    max_period, min_repeats
        As :func:`find_period`.

    Returns
    -------
    bool, or ndarray of bool, shape (B,)

    Examples
    --------
    >>> import numpy as np
    >>> is_periodic("LRLRLRLRLR"), is_periodic(np.random.default_rng(0).integers(0, 3, 300))
    (True, False)
    """
    m = float(min_fraction)
    if not 0.0 < m <= 1.0:
        raise ValueError(f"min_fraction must be in (0, 1], got {min_fraction}")
    r = find_period(symbols, max_period=max_period, min_repeats=min_repeats)
    out = np.asarray(r.fraction) >= m
    return bool(out) if out.ndim == 0 else out


__all__ = ["Periodicity", "find_period", "is_periodic"]
