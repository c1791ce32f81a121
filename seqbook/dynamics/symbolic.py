"""Symbolic dynamics: turn a trajectory into symbols and measure the symbol sequence.

A partition of the state space into cells, each with a symbol, turns an orbit into a string.
From the string we estimate the transition matrix ``P[i, j] = Pr(s_{t+1} = j | s_t = i)`` and
block entropies ``H_L`` (the Shannon entropy of words of length ``L``); the entropy rate
``h = lim (H_L - H_{L-1})`` measures how unpredictable the next symbol is (Lind & Marcus,
*Symbolic Dynamics and Coding*, ch. 4; Cover & Thomas, ch. 4). For a generating partition of a
one-dimensional chaotic map the entropy rate equals the Lyapunov exponent (Pesin's identity):
the logistic map at ``r = 4`` split at ``x = 1/2`` gives a fair coin, ``h = ln 2``.

Chapter 11 reads a chaotic network's motor output as a string of action primitives and
estimates its transition probabilities with :func:`transition_matrix` on
:func:`collapse_repeats` of the primitive labels.
"""

from __future__ import annotations

import numpy as np

from seqbook.dynamics._checks import positive_int


def _as_symbols(symbols, n_symbols: int | None = None) -> tuple[np.ndarray, int]:
    s = np.asarray(symbols)
    if s.ndim not in (1, 2) or s.shape[-1] < 1:
        raise ValueError(f"symbols must have shape (T,) or (B, T), got shape {s.shape}")
    if not np.issubdtype(s.dtype, np.integer):
        if (
            np.issubdtype(s.dtype, np.floating)
            and np.all(np.isfinite(s))
            and np.all(s == np.round(s))
        ):
            s = s.astype(int)
        else:
            raise TypeError(f"symbols must be integers 0 .. n_symbols-1, got dtype {s.dtype}")
    if s.min() < 0:
        raise ValueError(f"symbols must be >= 0, got minimum {s.min()}")
    k = int(s.max()) + 1 if n_symbols is None else positive_int(n_symbols, "n_symbols")
    if s.max() >= k:
        raise ValueError(f"symbols must be < n_symbols = {k}, got maximum {s.max()}")
    return np.atleast_2d(s), k


def symbolize(x, edges=None, centers=None) -> np.ndarray:
    """Partition states into symbols: by thresholds on a scalar, or by the nearest centre.

    Parameters
    ----------
    x : array_like, shape (..., ) with ``edges``, or (..., n) with ``centers``
        The trajectory (finite values).
    edges : array_like, shape (k - 1,), increasing
        Thresholds: symbol ``i`` for ``edges[i-1] <= x < edges[i]``.
    centers : array_like, shape (k, n)
        Cell centres: symbol ``i`` for the centre nearest to the state (a Voronoi partition).

    Returns
    -------
    ndarray of int
        Shape of ``x`` (edges) or ``x.shape[:-1]`` (centres).
    """
    x = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(x)):
        raise ValueError("x must be finite to be partitioned into symbols")
    if (edges is None) == (centers is None):
        raise ValueError("give exactly one of edges (thresholds) or centers (cell centres)")
    if edges is not None:
        e = np.asarray(edges, dtype=float).ravel()
        if e.size == 0 or np.any(np.diff(e) <= 0):
            raise ValueError(f"edges must be a non-empty increasing array, got {edges!r}")
        return np.searchsorted(e, x, side="right")
    c = np.asarray(centers, dtype=float)
    if c.ndim != 2 or x.shape[-1] != c.shape[1]:
        raise ValueError(
            f"centers must have shape (k, n) with n = x.shape[-1] = {x.shape[-1]}, got {c.shape}"
        )
    d = np.sum((x[..., None, :] - c) ** 2, axis=-1)
    return np.argmin(d, axis=-1)


def transition_counts(symbols, n_symbols: int | None = None) -> np.ndarray:
    """Counts ``C[i, j]`` of ``s_t = i, s_{t+1} = j``, pooled over sequences.

    Parameters
    ----------
    symbols : array_like of int, shape (T,) or (B, T)
    n_symbols : int, optional
        Alphabet size (default: largest symbol + 1).

    Returns
    -------
    ndarray of int, shape (k, k)
    """
    s, k = _as_symbols(symbols, n_symbols)
    pairs = (s[:, :-1] * k + s[:, 1:]).ravel()
    return np.bincount(pairs, minlength=k * k).reshape(k, k)


def transition_matrix(symbols, n_symbols: int | None = None) -> np.ndarray:
    """Maximum-likelihood transition matrix ``P[i, j] = C[i, j] / sum_j C[i, j]``.

    Rows of symbols that never occur before the end of a sequence are ``NaN`` (no data to
    estimate them from).

    Returns
    -------
    ndarray, shape (k, k)
    """
    C = transition_counts(symbols, n_symbols).astype(float)
    rows = C.sum(axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(rows > 0, C / np.where(rows > 0, rows, 1.0), np.nan)


def stationary_distribution(P) -> np.ndarray:
    """The stationary distribution ``pi = pi P`` of a transition matrix (left eigenvector)."""
    P = np.asarray(P, dtype=float)
    if P.ndim != 2 or P.shape[0] != P.shape[1] or not np.all(np.isfinite(P)):
        raise ValueError(f"P must be a finite square matrix, got shape {P.shape}")
    if np.any(P < 0) or not np.allclose(P.sum(axis=1), 1.0, atol=1e-9):
        raise ValueError("P must be a stochastic matrix (non-negative, rows summing to 1)")
    w, v = np.linalg.eig(P.T)
    pi = np.real(v[:, np.argmin(np.abs(w - 1.0))])
    return pi / pi.sum()


def markov_entropy_rate(P, base: float = np.e) -> float:
    """Entropy rate of a stationary Markov chain, ``h = -sum_i pi_i sum_j P_ij log P_ij``."""
    P = np.asarray(P, dtype=float)
    pi = stationary_distribution(P)
    with np.errstate(divide="ignore", invalid="ignore"):
        plogp = np.where(P > 0, P * np.log(np.where(P > 0, P, 1.0)), 0.0)
    return float(-(pi @ plogp.sum(axis=1)) / np.log(base))


def block_entropy(symbols, L: int, n_symbols: int | None = None, base: float = np.e) -> float:
    """Shannon entropy ``H_L`` of the words of length ``L`` (pooled over sequences).

    Parameters
    ----------
    symbols : array_like of int, shape (T,) or (B, T)
    L : int
        Word length (``T >= L``).
    base : float
        Logarithm base (``e``: nats, 2: bits).
    """
    s, k = _as_symbols(symbols, n_symbols)
    L = positive_int(L, "L")
    T = s.shape[1]
    if T < L:
        raise ValueError(f"need sequences of length >= L = {L}, got length {T}")
    if L * np.log(k) > 62 * np.log(2):
        raise ValueError(f"words of length {L} over {k} symbols do not fit a 64-bit code")
    code = np.zeros((s.shape[0], T - L + 1), dtype=np.int64)
    for i in range(L):
        code = code * k + s[:, i : T - L + 1 + i]
    _, counts = np.unique(code.ravel(), return_counts=True)
    p = counts / counts.sum()
    return float(-(p * np.log(p)).sum() / np.log(base))


def entropy_rate(symbols, L: int = 4, n_symbols: int | None = None, base: float = np.e) -> float:
    """Estimate of the entropy rate as ``H_L - H_{L-1}`` (``H_0 = 0``)."""
    L = positive_int(L, "L")
    h_prev = block_entropy(symbols, L - 1, n_symbols, base) if L > 1 else 0.0
    return block_entropy(symbols, L, n_symbols, base) - h_prev


def sample_markov_chain(P, steps: int, n_chains: int = 1, *, s0=None, rng=None) -> np.ndarray:
    """Sample ``n_chains`` sequences of a Markov chain at once.

    Parameters
    ----------
    P : array_like, shape (k, k)
        Stochastic matrix.
    steps : int
        Length of each sequence.
    n_chains : int
    s0 : array_like of int, shape (n_chains,), optional
        First symbols (default: drawn from the stationary distribution).
    rng : numpy.random.Generator, optional

    Returns
    -------
    ndarray of int, shape (n_chains, steps)
    """
    from seqbook.config import rng as make_rng

    rng = make_rng(0) if rng is None else rng
    P = np.asarray(P, dtype=float)
    pi = stationary_distribution(P)
    steps = positive_int(steps, "steps")
    n_chains = positive_int(n_chains, "n_chains")
    cum = np.cumsum(P, axis=1)
    cum[:, -1] = 1.0
    out = np.empty((n_chains, steps), dtype=int)
    if s0 is None:
        out[:, 0] = np.minimum(np.searchsorted(np.cumsum(pi), rng.random(n_chains)), P.shape[0] - 1)
    else:
        out[:, 0] = np.asarray(s0, dtype=int).reshape(n_chains)
    u = rng.random((n_chains, steps))
    for t in range(1, steps):
        # s_t = first j with u < sum_{j' <= j} P[s_{t-1}, j']
        out[:, t] = np.sum(u[:, t, None] >= cum[out[:, t - 1]], axis=1)
    return out


def collapse_repeats(symbols) -> np.ndarray:
    """Drop immediate repetitions: ``[0, 0, 1, 1, 1, 0] -> [0, 1, 0]`` (a sequence of transitions).

    Parameters
    ----------
    symbols : array_like of int, shape (T,)

    Returns
    -------
    ndarray of int, shape (T',)
    """
    s = np.asarray(symbols).ravel()
    if s.size == 0:
        return s
    keep = np.r_[True, s[1:] != s[:-1]]
    return s[keep]


__all__ = [
    "symbolize",
    "transition_counts",
    "transition_matrix",
    "stationary_distribution",
    "markov_entropy_rate",
    "block_entropy",
    "entropy_rate",
    "sample_markov_chain",
    "collapse_repeats",
]
