"""Common matplotlib figures: learning curves and teaching-vs-generated sequences.

Every function takes the data and an ``ax`` and only draws; it returns the ``ax``.
"""

from __future__ import annotations

import numpy as np

#: the book's figure settings: every text at least 9 pt (ticks included), mathtext for symbols
BOOK_STYLE = {
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "legend.fontsize": 9,
    "figure.titlesize": 12,
    "figure.dpi": 100,
    "savefig.dpi": 150,
    "axes.formatter.use_mathtext": True,
}


def book_style() -> dict:
    """Apply :data:`BOOK_STYLE` to matplotlib (call it once at the top of a chapter).

    Returns the previous values of the changed settings, so a caller can restore them.
    """
    import matplotlib as mpl

    old = {k: mpl.rcParams[k] for k in BOOK_STYLE}
    mpl.rcParams.update(BOOK_STYLE)
    return old


def loss_curve(
    ax,
    history,
    *,
    label: str | None = None,
    logy: bool = True,
    title: str | None = None,
    ylabel: str = "training loss",
):
    """Draw a learning curve.

    Parameters
    ----------
    ax : matplotlib Axes
    history : array_like, shape (epochs,)
        Loss per epoch.
    """
    h = np.asarray(history, dtype=float)
    if h.ndim != 1 or h.size == 0:
        raise ValueError(f"history must be a non-empty 1-D array, got shape {h.shape}")
    ax.plot(np.arange(1, h.size + 1), h, label=label)
    if logy and np.all(h > 0):
        ax.set_yscale("log")
    ax.set_xlabel("epoch")
    ax.set_ylabel(ylabel)
    ax.set_title(title or "Learning curve")
    ax.grid(True, alpha=0.3)
    if label:
        ax.legend()
    return ax


def sequences(
    ax,
    target,
    generated=None,
    *,
    dims=None,
    dt: float = 1.0,
    time_unit: str = "step",
    ylabel: str = "value",
    title: str | None = None,
    dim_names=None,
):
    """Teaching sequence (solid) and generated sequence (dashed), one colour per dimension.

    Parameters
    ----------
    ax : matplotlib Axes
    target : array_like, shape (T, n)
    generated : array_like, shape (T', n), optional
    dims : sequence of int, optional
        Dimensions to draw (default: all, at most 10).
    dt : float
        Time per step, for the x axis.
    """
    target = np.asarray(target, dtype=float)
    if target.ndim == 1:
        target = target[:, None]
    if target.ndim != 2:
        raise ValueError(f"target must have shape (T, n), got {target.shape}")
    if generated is not None:
        generated = np.asarray(generated, dtype=float)
        if generated.ndim == 1:
            generated = generated[:, None]
        if generated.ndim != 2 or generated.shape[1] != target.shape[1]:
            raise ValueError(
                f"generated must have shape (T', {target.shape[1]}), got {generated.shape}"
            )
    dims = list(range(min(target.shape[1], 10))) if dims is None else list(dims)
    for k, d in enumerate(dims):
        colour = f"C{k % 10}"
        name = dim_names[d] if dim_names is not None else f"dim {d}"
        ax.plot(
            np.arange(target.shape[0]) * dt,
            target[:, d],
            color=colour,
            lw=1.5,
            label=f"{name} (teacher)",
        )
        if generated is not None:
            ax.plot(
                np.arange(generated.shape[0]) * dt,
                generated[:, d],
                color=colour,
                lw=1.2,
                ls="--",
                label=f"{name} (network)",
            )
    ax.set_xlabel(f"time ({time_unit})")
    ax.set_ylabel(ylabel)
    ax.set_title(
        title or ("Teacher (solid) vs network (dashed)" if generated is not None else "Sequence")
    )
    if len(dims) <= 4:
        ax.legend(ncol=2)
    return ax


def mark_empty(ax, message: str):
    """Write ``message`` across ``ax``, for a panel whose run produced nothing to draw.

    A figure must never be left silently blank: when an experiment at a small scale generates,
    say, no transition at all, the panel says so (and why) in a boxed note at its centre, and the
    axes keep their labels. Returns the ``ax``.
    """
    if not isinstance(message, str) or not message.strip():
        raise ValueError(f"mark_empty needs a non-empty message, got {message!r}")
    ax.text(
        0.5,
        0.5,
        message,
        transform=ax.transAxes,
        ha="center",
        va="center",
        wrap=True,
        fontsize=9,
        color="0.25",
        bbox={"boxstyle": "round", "facecolor": "0.95", "edgecolor": "0.6"},
    )
    return ax
