"""Figures of recurrent-network training: trajectories, error decay, memory length, initial states.

Every function takes data and an ``ax`` and only draws; it returns the ``ax``.
"""

from __future__ import annotations

import numpy as np


def _as_2d(name: str, x) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 2 or a.shape[1] < 2:
        raise ValueError(f"{name} must have shape (T, >= 2), got {a.shape}")
    return a


def direction_arrows(ax, path, *, n: int = 4, colour: str = "C0", size: float = 14.0):
    """Arrow heads along a 2-D path, pointing the way it is travelled (``n`` of them, evenly
    spaced in time and away from the start). Returns the list of annotations."""
    path = _as_2d("path", path)
    T = path.shape[0]
    if T < 3 or n < 1:
        return []
    out = []
    for k in np.linspace(0, T - 2, n + 2)[1:-1].astype(int):
        a, b = path[k], path[k + 1]
        if np.allclose(a, b):
            continue
        out.append(
            ax.annotate(
                "",
                xy=b,
                xytext=a,
                arrowprops={
                    "arrowstyle": "-|>",
                    "color": colour,
                    "lw": 1.5,
                    "mutation_scale": size,
                },
            )  # fmt: skip
        )
    return out


def trajectory_2d(
    ax,
    target,
    generated=None,
    *,
    title: str | None = None,
    label: str = "network",
    unit: str = "a.u.",
    colour: str = "C0",
    arrows: int = 4,
):
    """A 2-D sequence in the plane: teacher (solid, start marked, arrows for the direction of
    travel) and generated (dashed).

    Parameters
    ----------
    ax : matplotlib Axes
    target : array_like, shape (T, 2)
    generated : array_like, shape (T', 2), optional
    arrows : int
        Arrow heads along the teacher's path (0: none). A circle run one way and the same circle
        run the other way differ only in them.
    """
    target = _as_2d("target", target)
    ax.plot(target[:, 0], target[:, 1], color=colour, lw=2, alpha=0.45, label="teacher")
    ax.plot(target[0, 0], target[0, 1], "ko", ms=5, label="start")
    direction_arrows(ax, target, n=arrows, colour=colour)
    if generated is not None:
        g = _as_2d("generated", generated)
        ax.plot(g[:, 0], g[:, 1], color=colour, ls="--", lw=1.3, label=label)
    ax.set_xlabel(f"$x_1$ ({unit})")
    ax.set_ylabel(f"$x_2$ ({unit})")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title or "Teacher vs generated")
    ax.legend()
    return ax


def error_over_time(ax, errors: dict, *, title: str | None = None, unit: str = "a.u."):
    """Error per time step of several runs (e.g. closed-loop generation), log scale.

    Parameters
    ----------
    ax : matplotlib Axes
    errors : dict[str, array_like (T,)]
        Label → error at each step.
    """
    if not errors:
        raise ValueError("errors must name at least one curve")
    for name, e in errors.items():
        e = np.asarray(e, dtype=float)
        if e.ndim != 1:
            raise ValueError(f"errors[{name!r}] must be 1-D, got shape {e.shape}")
        ax.plot(np.arange(1, e.size + 1), e, label=name)
    ax.set_yscale("log")
    ax.set_xlabel("time step of generation")
    ax.set_ylabel(f"error ({unit})")
    ax.set_title(title or "Error through time")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax


def error_decay(ax, distance, norms, taus, *, title: str | None = None):
    """Norm of the back-propagated error against the distance from the loss, one curve per τ.

    Parameters
    ----------
    ax : matplotlib Axes
    distance : array_like, shape (K,)
        Steps back from the loss.
    norms : array_like, shape (n_tau, K)
        ``||∂E/∂u_{T-k}||`` (any common scale; normalised here to the value at the first distance).
    taus : sequence of float, length n_tau
    """
    d = np.asarray(distance, dtype=float)
    n = np.asarray(norms, dtype=float)
    if n.ndim != 2 or n.shape[1] != d.size or n.shape[0] != len(taus):
        raise ValueError(
            f"norms must have shape ({len(taus)}, {d.size}) (one row per τ), got {n.shape}"
        )
    for tau, row in zip(taus, n):
        ax.semilogy(d, row / row[0], label=f"τ = {tau:g}")
    ax.set_xlabel("steps back from the loss, k")
    ax.set_ylabel(r"$\|\partial E/\partial u_{T-k}\|$ / value at k = 1")
    ax.set_title(title or "How far back the error reaches")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return ax


def lag_sweep(ax, lags, nmse, taus, *, threshold: float | None = 0.5, title: str | None = None):
    """Test error of a memory task against the lag, one curve per τ (median and range over seeds).

    Parameters
    ----------
    ax : matplotlib Axes
    lags : array_like, shape (n_lag,)
    nmse : array_like, shape (n_tau, n_lag, n_seed)
        Normalised MSE (1 = no memory).
    taus : sequence of float
    threshold : float, optional
        Success line.
    """
    lags = np.asarray(lags, dtype=float)
    e = np.asarray(nmse, dtype=float)
    if e.ndim != 3 or e.shape[:2] != (len(taus), lags.size):
        raise ValueError(f"nmse must have shape ({len(taus)}, {lags.size}, n_seed), got {e.shape}")
    for k, (tau, row) in enumerate(zip(taus, e)):
        med = np.median(row, axis=1)
        ax.plot(lags, med, "o-", color=f"C{k}", label=f"τ = {tau:g} (median)")
        if row.shape[1] > 1:
            ax.fill_between(lags, row.min(axis=1), row.max(axis=1), color=f"C{k}", alpha=0.15)
    if threshold is not None:
        ax.axhline(threshold, color="k", ls=":", lw=1, label=f"success threshold {threshold:g}")
    ax.set_xscale("log", base=2)
    ax.set_xticks(lags)  # ticks at the lags that were run, labelled in steps
    ax.set_xticklabels([f"{v:g}" for v in lags])
    ax.minorticks_off()
    ax.set_xlabel("lag $L$ (steps between cue and recall)")
    ax.set_ylabel("test MSE / var(cue)")
    ax.set_title(title or "Remember the first input for $L$ steps")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax


def initial_states(ax, c0, *, labels=None, recognised=None, dims=(0, 1), title: str | None = None):
    """Learned initial states projected on two of their dimensions (and a recognised one).

    Parameters
    ----------
    ax : matplotlib Axes
    c0 : array_like, shape (n_seq, n_c0)
    labels : sequence of str, optional
    recognised : array_like, shape (m, n_c0), optional
        States found by recognition, drawn as crosses.
    dims : (int, int)
    """
    c0 = np.asarray(c0, dtype=float)
    if c0.ndim != 2 or c0.shape[1] <= max(dims):
        raise ValueError(f"c0 must have shape (n_seq, > {max(dims)}), got {c0.shape}")
    i, j = dims
    for k, row in enumerate(c0):
        name = labels[k] if labels is not None else f"sequence {k}"
        ax.plot(row[i], row[j], "o", color=f"C{k % 10}", ms=9, label=name)
    if recognised is not None:
        r = np.asarray(recognised, dtype=float).reshape(-1, c0.shape[1])
        ax.plot(r[:, i], r[:, j], "kx", ms=10, mew=2, label="recognised")
    ax.set_xlabel(f"$c_0$ unit {i} (potential)")
    ax.set_ylabel(f"$c_0$ unit {j} (potential)")
    ax.set_title(title or "Learned initial states")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax
