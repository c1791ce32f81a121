"""One-parameter bifurcation diagrams: continuation of fixed points and orbit diagrams.

*Continuation* follows one fixed point ``x*(p)`` as a parameter ``p`` changes, starting each
Newton solve from the previous solution. Its stability is recomputed at every ``p``; where an
eigenvalue crosses the stability boundary (map: ``|mu| = 1``; flow: ``Re(lambda) = 0``) the
crossing is located by bisection and named by the eigenvalue that crosses (Kuznetsov,
*Elements of Applied Bifurcation Theory*, ch. 3-4):

- a real eigenvalue through ``+1`` (map) / ``0`` (flow): a fold, or — when the branch goes on,
  only with its stability changed — a branch point (pitchfork or transcritical);
- a real eigenvalue through ``-1`` (map): period doubling (flip);
- a complex pair: Neimark-Sacker (map) / Hopf (flow).

:func:`continue_natural` steps ``p`` on a given grid and stops at a fold, where the branch turns
back; :func:`continue_arclength` (pseudo-arclength) follows the branch around folds, so the
S-shaped curve of a bistable neuron comes out whole. :func:`orbit_diagram` iterates a
one-dimensional map for all parameter values at once and keeps the points of the attractor.

Convention: ``F(x, p)`` takes states of shape ``(B, n)`` and a scalar ``p`` and returns
``(B, n)``; ``jacobian(x, p)`` returns ``(B, n, n)``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from seqbook.dynamics._checks import positive_int
from seqbook.dynamics.fixed_points import (
    _check_kind,
    eigen_sorted,
    is_stable,
    newton,
    numerical_jacobian,
)


@dataclass
class Bifurcation:
    """A detected bifurcation point on a branch.

    Attributes
    ----------
    p : float
        Parameter value (refined by bisection or a parabola through the turning point).
    x : ndarray, shape (n,)
        The fixed point there.
    type : str
        ``"fold"``, ``"branch point"``, ``"period doubling"``, ``"Neimark-Sacker"``, ``"Hopf"``.
    eigenvalue : complex
        The critical eigenvalue at ``p``.
    """

    p: float
    x: np.ndarray
    type: str
    eigenvalue: complex

    def __str__(self) -> str:
        return f"{self.type} at p = {self.p:.8f} (critical eigenvalue {self.eigenvalue:.4f})"


@dataclass
class Branch:
    """A continued branch of fixed points.

    Attributes
    ----------
    p : ndarray, shape (K,)
    x : ndarray, shape (K, n)
    eigenvalues : ndarray, shape (K, n)
        Sorted by decreasing ``|mu|`` (map) or real part (flow).
    stable : ndarray of bool, shape (K,)
    kind : str
    bifurcations : list of Bifurcation
    """

    p: np.ndarray
    x: np.ndarray
    eigenvalues: np.ndarray
    stable: np.ndarray
    kind: str
    bifurcations: list = field(default_factory=list)


def _jac(F, jacobian, x, p):
    if jacobian is not None:
        return np.asarray(jacobian(x, p), dtype=float)
    return numerical_jacobian(lambda y: F(y, p), x)


def _n_unstable(ev: np.ndarray, kind: str) -> int:
    return int(np.sum(np.abs(ev) > 1.0)) if kind == "map" else int(np.sum(ev.real > 0.0))


def _critical(ev: np.ndarray, kind: str) -> complex:
    """The eigenvalue closest to the stability boundary."""
    g = np.abs(np.abs(ev) - 1.0) if kind == "map" else np.abs(ev.real)
    return complex(ev[int(np.argmin(g))])


def _name(mu: complex, kind: str, tol: float = 1e-4) -> str:
    if abs(mu.imag) > tol:
        return "Neimark-Sacker" if kind == "map" else "Hopf"
    if kind == "map" and mu.real < 0:
        return "period doubling"
    return "branch point"


def _solve_at(F, jacobian, x, p, *, kind, tol, max_iter):
    xs, ok, _ = newton(
        lambda y: F(y, p),
        x[None],
        jacobian=None if jacobian is None else (lambda y: jacobian(y, p)),
        kind=kind,
        tol=tol,
        max_iter=max_iter,
    )
    return xs[0], bool(ok[0])


def _bisect(F, jacobian, *, x_lo, p_lo, p_hi, n_lo, kind, tol, max_iter, n_bisect=60):
    """Locate where the count of unstable eigenvalues changes between ``p_lo`` and ``p_hi``."""
    x_c = x_lo
    for _ in range(n_bisect):
        p_mid = 0.5 * (p_lo + p_hi)
        x_mid, ok = _solve_at(F, jacobian, x_c, p_mid, kind=kind, tol=tol, max_iter=max_iter)
        if ok:
            ev = eigen_sorted(_jac(F, jacobian, x_mid[None], p_mid), kind)[0]
        if ok and _n_unstable(ev, kind) == n_lo:
            p_lo, x_c = p_mid, x_mid
        else:
            p_hi = p_mid
        if abs(p_hi - p_lo) < 1e-14 * max(1.0, abs(p_lo)):
            break
    ev = eigen_sorted(_jac(F, jacobian, x_c[None], p_lo), kind)[0]
    return p_lo, x_c, _critical(ev, kind)


def continue_natural(
    F: Callable[[np.ndarray, float], np.ndarray],
    x0,
    params,
    *,
    jacobian: Callable[[np.ndarray, float], np.ndarray] | None = None,
    kind: str = "map",
    tol: float = 1e-11,
    max_iter: int = 50,
    refine: bool = True,
    max_jump_ratio: float = 10.0,
) -> Branch:
    """Natural-parameter continuation of a fixed point over a grid of parameter values.

    Parameters
    ----------
    F : callable
        ``F(x, p)``: map or vector field, ``x`` of shape ``(B, n)``, scalar ``p``.
    x0 : array_like, shape (n,)
        A point near the fixed point at ``params[0]``.
    params : array_like, shape (P,)
        Parameter values, in the order to follow (increasing or decreasing).
    jacobian : callable, optional
        ``jacobian(x, p)``, shape ``(B, n, n)``; finite differences if omitted.
    kind : {"map", "flow"}
    tol, max_iter :
        Newton settings.
    refine : bool
        Locate each stability change by bisection in ``p``.
    max_jump_ratio : float
        A Newton solution farther from the previous one than this many times the previous step
        is a jump to another branch (past a fold) and ends the branch like a failed solve.

    Returns
    -------
    Branch
        Stops before the first parameter value where Newton fails (past a fold); the fold is
        then reported, located by bisection between the last two values.
    """
    kind = _check_kind(kind)
    params = np.asarray(params, dtype=float).ravel()
    if params.size < 2 or not np.all(np.isfinite(params)):
        raise ValueError(f"params must hold at least 2 finite values, got {params.size}")
    x = np.array(x0, dtype=float).ravel()
    if not np.all(np.isfinite(x)):
        raise ValueError(f"x0 must be finite, got {x0!r}")
    xs, evs, ps, bifs = [], [], [], []
    for p in params:
        x_new, ok = _solve_at(F, jacobian, x, p, kind=kind, tol=tol, max_iter=max_iter)
        if ok and len(xs) >= 2:
            last = np.linalg.norm(xs[-1] - xs[-2])
            ok = np.linalg.norm(x_new - xs[-1]) <= max_jump_ratio * last + 1e-9
        if not ok:
            if ps and refine:
                # past a fold: follow the branch by arclength from the last solution to its turn
                arc = continue_arclength(
                    F,
                    xs[-1],
                    ps[-1],
                    p_range=(min(ps[-1], p) - abs(p - ps[-1]), max(ps[-1], p) + abs(p - ps[-1])),
                    ds=abs(p - ps[-1]) / 20,
                    n_steps=200,
                    direction=np.sign(p - ps[-1]),
                    jacobian=jacobian,
                    kind=kind,
                    tol=tol,
                )
                bifs.extend(b for b in arc.bifurcations if b.type == "fold")
            break
        ev = eigen_sorted(_jac(F, jacobian, x_new[None], p), kind)[0]
        if ps and _n_unstable(ev, kind) != _n_unstable(evs[-1], kind):
            if refine:
                p_c, x_c, mu = _bisect(
                    F,
                    jacobian,
                    x_lo=xs[-1],
                    p_lo=ps[-1],
                    p_hi=p,
                    n_lo=_n_unstable(evs[-1], kind),
                    kind=kind,
                    tol=tol,
                    max_iter=max_iter,
                )
            else:
                p_c, x_c, mu = 0.5 * (ps[-1] + p), 0.5 * (xs[-1] + x_new), _critical(ev, kind)
            bifs.append(Bifurcation(p_c, x_c, _name(mu, kind), mu))
        xs.append(x_new)
        evs.append(ev)
        ps.append(p)
        x = x_new
    if not xs:
        raise ValueError(f"Newton did not converge at params[0] = {params[0]} from x0 = {x0!r}")
    ev = np.array(evs)
    return Branch(
        p=np.array(ps),
        x=np.array(xs),
        eigenvalues=ev,
        stable=is_stable(ev, kind),
        kind=kind,
        bifurcations=bifs,
    )


def continue_arclength(
    F: Callable[[np.ndarray, float], np.ndarray],
    x0,
    p0: float,
    *,
    p_range: tuple[float, float],
    ds: float = 0.01,
    n_steps: int = 2000,
    direction: float = 1.0,
    jacobian: Callable[[np.ndarray, float], np.ndarray] | None = None,
    kind: str = "map",
    tol: float = 1e-11,
    max_iter: int = 20,
) -> Branch:
    """Pseudo-arclength continuation: follows a branch of fixed points around folds.

    The unknown is ``y = (x, p)``; each step predicts along the unit tangent ``t`` of the curve
    ``G(x, p) = 0`` and corrects with Newton on ``[G(y); t . (y - y_pred)] = 0``
    (Keller 1977). Folds show up as sign changes of ``dp/ds``; they are located by a parabola
    through the three points around the turning point. Other stability changes are located by
    linear interpolation of the critical test function along the arc.

    Parameters
    ----------
    F, jacobian, kind :
        As in :func:`continue_natural`.
    x0 : array_like, shape (n,)
        A point near the fixed point at ``p0``.
    p0 : float
    p_range : (float, float)
        Stop when ``p`` leaves this interval.
    ds : float
        Arclength step in ``(x, p)`` space.
    n_steps : int
        Maximum number of steps.
    direction : float
        ``+1`` starts towards increasing ``p``, ``-1`` towards decreasing ``p``.

    Returns
    -------
    Branch
    """
    kind = _check_kind(kind)
    n_steps = positive_int(n_steps, "n_steps")
    lo, hi = float(min(p_range)), float(max(p_range))
    x0_flat = np.array(x0, dtype=float).ravel()
    x, ok = _solve_at(F, jacobian, x0_flat, float(p0), kind=kind, tol=tol, max_iter=50)
    if not ok:
        raise ValueError(f"Newton did not converge at p0 = {p0} from x0 = {x0!r}")
    n = x.size
    eye = np.eye(n)

    def G(y):
        out = np.asarray(F(y[None, :n], y[n]), dtype=float)[0]
        return out - y[:n] if kind == "map" else out

    def DG(y, eps=1e-7):
        Jx = _jac(F, jacobian, y[None, :n], y[n])[0]
        if kind == "map":
            Jx = Jx - eye
        Gp = (G(np.r_[y[:n], y[n] + eps]) - G(np.r_[y[:n], y[n] - eps])) / (2 * eps)
        return np.column_stack([Jx, Gp])

    y = np.r_[x, float(p0)]
    # initial tangent: null vector of DG, oriented by `direction` in p
    _, _, Vt = np.linalg.svd(DG(y))
    t = Vt[-1]
    if t[n] * direction < 0:
        t = -t
    ys, evs, bifs = [y.copy()], [], []
    evs.append(eigen_sorted(_jac(F, jacobian, y[None, :n], y[n]), kind)[0])
    for _ in range(n_steps):
        y_pred = y + ds * t
        z = y_pred.copy()
        for _ in range(max_iter):
            A = np.vstack([DG(z), t])
            r = np.r_[G(z), t @ (z - y_pred)]
            if np.linalg.norm(r) < tol:
                break
            z = z - np.linalg.solve(A, r)
        else:
            if np.linalg.norm(np.r_[G(z), t @ (z - y_pred)]) > 1e3 * tol:
                break
        # new tangent, keeping the orientation
        _, _, Vt = np.linalg.svd(DG(z))
        t_new = Vt[-1]
        if t_new @ t < 0:
            t_new = -t_new
        t, y = t_new, z
        ys.append(y.copy())
        evs.append(eigen_sorted(_jac(F, jacobian, y[None, :n], y[n]), kind)[0])
        if not (lo <= y[n] <= hi):
            break
    Y = np.array(ys)
    ev = np.array(evs)
    p = Y[:, n]
    dp = np.diff(p)
    # folds: p turns back
    for k in range(1, len(p) - 1):
        if dp[k - 1] * dp[k] < 0:
            c = np.polyfit([-1.0, 0.0, 1.0], p[k - 1 : k + 2], 2)
            s_star = -c[1] / (2 * c[0]) if c[0] != 0 else 0.0
            p_c = float(np.polyval(c, s_star))
            w = float(np.clip(s_star, -1, 1))
            j = k + (1 if w > 0 else -1)
            x_c = Y[k, :n] + abs(w) * (Y[j, :n] - Y[k, :n])
            bifs.append(Bifurcation(p_c, x_c, "fold", _critical(ev[k], kind)))
    # other stability changes (not at a turning point)
    nu = np.array([_n_unstable(e, kind) for e in ev])
    for k in range(len(p) - 1):
        if nu[k] != nu[k + 1] and not any(
            abs(b.p - p[k]) <= 2 * ds for b in bifs if b.type == "fold"
        ):
            mu = _critical(ev[k + 1], kind)
            bifs.append(
                Bifurcation(
                    float(0.5 * (p[k] + p[k + 1])),
                    0.5 * (Y[k, :n] + Y[k + 1, :n]),
                    _name(mu, kind),
                    mu,
                )
            )
    bifs.sort(key=lambda b: b.p)
    return Branch(
        p=p, x=Y[:, :n], eigenvalues=ev, stable=is_stable(ev, kind), kind=kind, bifurcations=bifs
    )


def orbit_diagram(
    step: Callable[[np.ndarray, np.ndarray], np.ndarray],
    params,
    x0,
    *,
    transient: int = 1000,
    n_keep: int = 200,
) -> np.ndarray:
    """Points on the attractor of a one-dimensional map for every parameter value at once.

    Parameters
    ----------
    step : callable
        ``step(x, p)`` with ``x`` of shape ``(P, m)`` and ``p`` of shape ``(P, 1)``,
        elementwise (e.g. ``lambda x, r: r * x * (1 - x)``).
    params : array_like, shape (P,)
        Parameter values.
    x0 : array_like, shape (m,)
        Initial conditions, the same for every parameter value.
    transient : int
        Steps discarded first (the orbit settles on the attractor).
    n_keep : int
        Steps kept after the transient.

    Returns
    -------
    ndarray, shape (n_keep, P, m)
        The kept iterates.
    """
    p = np.asarray(params, dtype=float).ravel()
    if p.size == 0 or not np.all(np.isfinite(p)):
        raise ValueError(f"params must be a non-empty array of finite values, got {params!r}")
    x0 = np.asarray(x0, dtype=float).ravel()
    if x0.size == 0 or not np.all(np.isfinite(x0)):
        raise ValueError(f"x0 must be a non-empty array of finite values, got {x0!r}")
    transient = positive_int(transient, "transient", minimum=0)
    n_keep = positive_int(n_keep, "n_keep")
    pp = p[:, None]
    x = np.broadcast_to(x0, (p.size, x0.size)).copy()
    for _ in range(transient):
        x = step(x, pp)
    out = np.empty((n_keep, p.size, x0.size))
    for t in range(n_keep):
        x = step(x, pp)
        out[t] = x
    if not np.all(np.isfinite(out)):
        raise ValueError("the orbit became non-finite: the map diverges for some parameter value")
    return out


def iterate(F: Callable[[np.ndarray, float], np.ndarray], k: int):
    """The ``k``-fold composition ``F^k(x, p)`` (fixed points of ``F^k`` are period-k points)."""
    k = positive_int(k, "k")

    def Fk(x, p):
        for _ in range(k):
            x = F(x, p)
        return x

    return Fk


__all__ = [
    "Branch",
    "Bifurcation",
    "continue_natural",
    "continue_arclength",
    "orbit_diagram",
    "iterate",
]
