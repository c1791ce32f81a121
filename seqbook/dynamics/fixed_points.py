"""Fixed points of maps and flows, and their stability.

A fixed point of a map ``x <- F(x)`` solves ``G(x) = F(x) - x = 0``; an equilibrium of a flow
``dx/dt = f(x)`` solves ``f(x) = 0``. Both are found by Newton's method, batched over many
starting points (``np.linalg.solve`` on a stack of Jacobians). Stability follows from the
eigenvalues of the Jacobian ``DF`` (map: inside the unit circle is stable) or ``Df`` (flow:
negative real part is stable) (Strogatz, *Nonlinear Dynamics and Chaos*, §6.3 and §10.1).

All functions take vectorised callables: ``F(x)`` with ``x`` of shape ``(B, n)`` returns
``(B, n)``, and ``jacobian(x)`` returns ``(B, n, n)``. Without a Jacobian a central finite
difference is used (:func:`numerical_jacobian`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from seqbook.dynamics._checks import as_map, as_states, positive_int

KINDS = ("map", "flow")


def _check_kind(kind: str) -> str:
    if kind not in KINDS:
        raise ValueError(f"kind must be 'map' or 'flow', got {kind!r}")
    return kind


def numerical_jacobian(F: Callable[[np.ndarray], np.ndarray], x, eps: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian of ``F`` at every row of ``x`` (one call of ``F``).

    Parameters
    ----------
    F : callable
        ``F(x)``, shape ``(M, n)`` → ``(M, m)``.
    x : ndarray, shape (B, n)
    eps : float
        Step of the difference.

    Returns
    -------
    ndarray, shape (B, m, n)
    """
    x = as_states(x, "x")
    B, n = x.shape
    E = eps * np.eye(n)
    # rows: x + e_j for all j, then x - e_j for all j, stacked in one batch
    X = np.concatenate(
        [(x[:, None, :] + E).reshape(B * n, n), (x[:, None, :] - E).reshape(B * n, n)]
    )
    Y = np.asarray(F(X), dtype=float)
    m = Y.shape[1]
    Yp = Y[: B * n].reshape(B, n, m)
    Ym = Y[B * n :].reshape(B, n, m)
    return np.transpose((Yp - Ym) / (2 * eps), (0, 2, 1))


def _residual_and_jac(F, jacobian, x, kind):
    Fx = np.asarray(F(x), dtype=float)
    J = np.asarray(jacobian(x), dtype=float) if jacobian is not None else numerical_jacobian(F, x)
    if kind == "map":
        # G(x) = F(x) - x, DG = DF - I
        return Fx - x, J - np.eye(x.shape[1]), J
    return Fx, J, J


def newton(
    F: Callable[[np.ndarray], np.ndarray],
    x0,
    *,
    jacobian: Callable[[np.ndarray], np.ndarray] | None = None,
    kind: str = "map",
    tol: float = 1e-10,
    max_iter: int = 50,
    max_step: float | None = None,
):
    """Batched Newton iteration for fixed points (``kind="map"``) or equilibria (``"flow"``).

    Parameters
    ----------
    F : callable, ClosedLoop or model
        The map ``F`` or the vector field ``f``; ``(B, n)`` → ``(B, n)``. A ``ClosedLoop`` (or
        a model, through ``closed_loop_map()``) gives its ``step`` and its ``jacobian``.
    x0 : array_like, shape (B, n) or (n,)
        Starting points.
    jacobian : callable, optional
        ``DF`` / ``Df``, ``(B, n)`` → ``(B, n, n)``; finite differences if omitted.
    kind : {"map", "flow"}
    tol : float
        Convergence when the residual norm ``|G(x)|`` is below ``tol``.
    max_iter : int
    max_step : float, optional
        Cap on the length of a Newton step (damping far from a solution).

    Returns
    -------
    x : ndarray, shape (B, n)
    converged : ndarray of bool, shape (B,)
    residual : ndarray, shape (B,)
    """
    kind = _check_kind(kind)
    F, jacobian = as_map(F, jacobian, "F")
    x = as_states(x0, "x0")
    max_iter = positive_int(max_iter, "max_iter")
    res = np.full(x.shape[0], np.inf)
    for _ in range(max_iter):
        G, DG, _ = _residual_and_jac(F, jacobian, x, kind)
        res = np.linalg.norm(G, axis=1)
        active = np.isfinite(res) & (res > tol)
        if not np.any(active):
            break
        try:
            dx = np.linalg.solve(DG[active], -G[active][..., None])[..., 0]
        except np.linalg.LinAlgError:
            dx = -(np.linalg.pinv(DG[active]) @ G[active][..., None])[..., 0]
        if max_step is not None:
            norm = np.linalg.norm(dx, axis=1, keepdims=True)
            dx *= np.minimum(1.0, max_step / np.maximum(norm, 1e-300))
        x[active] += dx
        bad = ~np.all(np.isfinite(x), axis=1)
        x[bad] = np.nan
    G, _, _ = _residual_and_jac(F, jacobian, np.nan_to_num(x), kind)
    res = np.where(np.all(np.isfinite(x), axis=1), np.linalg.norm(G, axis=1), np.inf)
    return x, res <= tol, res


def classify(eigenvalues, kind: str = "map", tol: float = 1e-7) -> list[str]:
    """Name the type of each fixed point from its Jacobian eigenvalues.

    Parameters
    ----------
    eigenvalues : array_like, shape (B, n)
    kind : {"map", "flow"}
        Map: compare ``|mu|`` with 1; flow: compare ``Re(lambda)`` with 0.
    tol : float
        Eigenvalues within ``tol`` of the boundary make the point *non-hyperbolic*.

    Returns
    -------
    list of str
        ``"stable node"``, ``"stable focus"``, ``"unstable node"``, ``"unstable focus"``,
        ``"saddle"``, ``"saddle focus"`` or ``"non-hyperbolic"``.
    """
    kind = _check_kind(kind)
    ev = np.atleast_2d(np.asarray(eigenvalues))
    g = np.abs(ev) - 1.0 if kind == "map" else ev.real
    complex_ = np.any(np.abs(ev.imag) > tol, axis=1)
    labels = []
    for gi, ci in zip(g, complex_):
        n_in, n_out = int(np.sum(gi < -tol)), int(np.sum(gi > tol))
        if n_in + n_out < gi.size:
            labels.append("non-hyperbolic")
        elif n_out == 0:
            labels.append("stable focus" if ci else "stable node")
        elif n_in == 0:
            labels.append("unstable focus" if ci else "unstable node")
        else:
            labels.append("saddle focus" if ci else "saddle")
    return labels


def is_stable(eigenvalues, kind: str = "map") -> np.ndarray:
    """``True`` where every eigenvalue lies strictly in the stable region; shape ``(B,)``."""
    kind = _check_kind(kind)
    ev = np.atleast_2d(np.asarray(eigenvalues))
    return np.all(np.abs(ev) < 1.0, axis=1) if kind == "map" else np.all(ev.real < 0.0, axis=1)


@dataclass
class FixedPoints:
    """Distinct fixed points (or equilibria) with their stability.

    Attributes
    ----------
    x : ndarray, shape (K, n)
    eigenvalues : ndarray, shape (K, n)
        Of ``DF`` (map) or ``Df`` (flow), sorted by decreasing ``|mu|`` (map) / real part (flow).
    labels : list of str
        :func:`classify` of each point.
    stable : ndarray of bool, shape (K,)
    residual : ndarray, shape (K,)
    kind : str
    """

    x: np.ndarray
    eigenvalues: np.ndarray
    labels: list
    stable: np.ndarray
    residual: np.ndarray
    kind: str

    def __len__(self) -> int:
        return self.x.shape[0]

    def __str__(self) -> str:
        rows = [f"{len(self)} fixed point(s) of a {self.kind}:"]
        for xi, lab, ev in zip(self.x, self.labels, self.eigenvalues):
            rows.append(f"  x = {np.array2string(xi, precision=4)}  {lab}  eig {ev[:3].round(4)}")
        return "\n".join(rows)


def eigen_sorted(J: np.ndarray, kind: str) -> np.ndarray:
    """Eigenvalues of a stack of Jacobians ``(B, n, n)``, sorted by |mu| (map) / Re (flow)."""
    ev = np.linalg.eigvals(J)
    key = -np.abs(ev) if kind == "map" else -ev.real
    return np.take_along_axis(ev, np.argsort(key, axis=1, kind="stable"), axis=1)


def unique_rows(x: np.ndarray, tol: float) -> np.ndarray:
    """Indices of rows of ``x`` that differ by more than ``tol`` from every earlier kept row."""
    keep: list[int] = []
    for i in range(x.shape[0]):
        if all(np.max(np.abs(x[i] - x[j])) > tol for j in keep):
            keep.append(i)
    return np.array(keep, dtype=int)


def find_fixed_points(
    F: Callable[[np.ndarray], np.ndarray],
    x0,
    *,
    jacobian: Callable[[np.ndarray], np.ndarray] | None = None,
    kind: str = "map",
    tol: float = 1e-10,
    max_iter: int = 50,
    max_step: float | None = None,
    dedupe_tol: float = 1e-6,
) -> FixedPoints:
    """Distinct fixed points reached by Newton from many starts, classified by stability.

    Parameters
    ----------
    F, jacobian, kind, tol, max_iter, max_step :
        As in :func:`newton`.
    x0 : array_like, shape (B, n)
        Starting points (e.g. a grid or random states).
    dedupe_tol : float
        Solutions closer than this (max norm) count as one.

    Returns
    -------
    FixedPoints
        Sorted by the first coordinate.
    """
    kind = _check_kind(kind)
    F, jacobian = as_map(F, jacobian, "F")
    x, ok, res = newton(
        F, x0, jacobian=jacobian, kind=kind, tol=tol, max_iter=max_iter, max_step=max_step
    )
    x, res = x[ok], res[ok]
    order = np.lexsort(x.T[::-1]) if x.size else np.array([], dtype=int)
    x, res = x[order], res[order]
    keep = unique_rows(x, dedupe_tol)
    n = np.shape(as_states(x0))[1]
    x, res = x[keep].reshape(-1, n), res[keep]
    if x.shape[0] == 0:
        empty = np.zeros((0, n), dtype=complex)
        return FixedPoints(
            x=x, eigenvalues=empty, labels=[], stable=np.zeros(0, bool), residual=res, kind=kind
        )
    J = np.asarray(jacobian(x)) if jacobian is not None else numerical_jacobian(F, x)
    ev = eigen_sorted(J, kind)
    return FixedPoints(
        x=x,
        eigenvalues=ev,
        labels=classify(ev, kind),
        stable=is_stable(ev, kind),
        residual=res,
        kind=kind,
    )


def closed_loop_fixed_points(
    closed_loop,
    *,
    n_starts: int = 64,
    rng: np.random.Generator | None = None,
    x0=None,
    tol: float = 1e-10,
    max_iter: int = 100,
    max_step: float | None = 1.0,
    dedupe_tol: float = 1e-6,
) -> FixedPoints:
    """Fixed points of a recurrent network running autonomously (a ``ClosedLoop``).

    Parameters
    ----------
    closed_loop : seqbook.nn.closed_loop.ClosedLoop
        Its ``step`` is the map; its ``jacobian`` is used when present.
    n_starts : int
        Random starting states from ``closed_loop.sample_state`` (or standard normal).
    rng : numpy.random.Generator, optional
    x0 : array_like, shape (B, n), optional
        Starting states instead of random ones.

    Returns
    -------
    FixedPoints
    """
    from seqbook.config import rng as make_rng
    from seqbook.nn.closed_loop import ClosedLoop

    if not isinstance(closed_loop, ClosedLoop):
        raise TypeError(f"closed_loop must be a ClosedLoop, got {type(closed_loop).__name__}")
    if x0 is None:
        rng = make_rng(0) if rng is None else rng
        n_starts = positive_int(n_starts, "n_starts")
        if closed_loop.sample_state is not None:
            x0 = closed_loop.sample_state(n_starts, rng)
        else:
            x0 = rng.standard_normal((n_starts, closed_loop.n))
    x0 = as_states(x0, "x0", n=closed_loop.n)
    return find_fixed_points(
        closed_loop.step,
        x0,
        jacobian=closed_loop.jacobian,
        kind="map",
        tol=tol,
        max_iter=max_iter,
        max_step=max_step,
        dedupe_tol=dedupe_tol,
    )


__all__ = [
    "numerical_jacobian",
    "newton",
    "classify",
    "is_stable",
    "find_fixed_points",
    "closed_loop_fixed_points",
    "FixedPoints",
    "eigen_sorted",
]
