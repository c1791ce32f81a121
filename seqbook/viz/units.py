"""Rasters and time courses of units, gates and PB, with labelled primitive segments.

The papers read a trained network by drawing its units over time under the behaviour they
produce: context units and head direction over a lift (Tani, Nishimoto & Paine 2008, Fig. 4),
gate openings of the experts with the joints (ibid., Figs. 10-11), fast and slow units of an
MTRNN under a sequence of primitives (Tani 2014, Fig. 14). These functions draw such panels:

- :func:`segment_spans`: the primitive segments as shaded spans with their names;
- :func:`raster`: activity of many units as a heat map (time on x, unit on y, a colour bar);
- :func:`time_courses`: a few signals as lines (joints, vision, PB, a handful of units);
- :func:`gate_openings`: gate values in ``[0, 1]`` (stacked when they sum to one);
- :func:`autocorrelations`: ``rho(k)`` of units with the ``1/e`` level and their times;
- :func:`primitive_figure`: stacked panels on one time axis, aligned colour bars, the segments
  named once on top and shaded in every panel.

Segments are given as ``(start, stop, name)`` step ranges (half-open) or as one label per step
(converted with :func:`seqbook.analysis.label_runs`). The same name always gets the same colour.
Step ``k`` occupies the time interval ``[t0 + k dt, t0 + (k + 1) dt)``: a raster's pixel and a
segment ``[start, stop)`` cover exactly their steps, and every panel ends at ``t0 + T dt``.
Every function takes data and an ``ax`` (or a figure) and only draws; it returns the ``ax``.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib import colors as mcolors
from matplotlib import transforms as mtransforms
from matplotlib.ticker import MaxNLocator

from seqbook.analysis.segments import label_runs

TICK_SIZE = 10  # points; the book asks for at least 9
_PALETTE = plt.get_cmap("tab10").colors
SEGMENT_GID = "segment"  # gid of the spans, names and boundaries (tests and callers find them)


def _as_series(x, name: str) -> np.ndarray:
    """``x`` as float ``(T, n)``; a 1-D array is one signal."""
    a = np.array(x, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"{name} must have shape (T, n) or (T,), got shape {np.shape(x)}")
    if np.isinf(a).any():
        raise ValueError(f"{name} must not contain inf (NaN marks a missing value)")
    return a


def _check_dt(dt) -> float:
    dt = float(dt)
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a finite number > 0, got {dt}")
    return dt


def as_segments(segments, T: int | None = None) -> list[tuple[int, int, str]]:
    """Normalise segments to a list of ``(start, stop, name)`` with ``0 <= start < stop``.

    Parameters
    ----------
    segments : list of (start, stop, name), or array_like of labels, shape (T,)
        Step ranges ``[start, stop)``, or one label per step (runs become segments).
    T : int, optional
        Number of steps drawn; segments must end at or before ``T``.

    Returns
    -------
    list of (int, int, str)

    Examples
    --------
    >>> as_segments(["reach", "reach", "grasp"])
    [(0, 2, 'reach'), (2, 3, 'grasp')]
    >>> as_segments([(0, 5, "UD"), (5, 9, "LR")], T=9)
    [(0, 5, 'UD'), (5, 9, 'LR')]
    """
    if segments is None:
        return []
    items = list(segments)
    if not items:
        return []
    if items and all(isinstance(s, (tuple, list)) and len(s) == 3 for s in items):
        out = []
        for s in items:
            a, b, name = s
            if isinstance(a, bool) or isinstance(b, bool):
                raise TypeError(f"segment bounds must be step numbers, got {s!r}")
            a, b = int(a), int(b)
            if not 0 <= a < b:
                raise ValueError(f"a segment must have 0 <= start < stop, got {s!r}")
            out.append((a, b, str(name)))
    else:
        out = [(a, b, str(name)) for a, b, name in label_runs(items)]
    if T is not None and out and max(b for _, b, _ in out) > T:
        raise ValueError(
            f"segments must end at or before the last step T = {T}, got a stop at "
            f"{max(b for _, b, _ in out)}"
        )
    return out


def segment_colors(segments) -> dict[str, tuple]:
    """One colour per segment name, in order of first appearance (``tab10``)."""
    names = []
    for _, _, name in as_segments(segments):
        if name not in names:
            names.append(name)
    return {n: _PALETTE[i % len(_PALETTE)] for i, n in enumerate(names)}


def _time_label(time_unit: str, dt: float) -> str:
    return "time step $t$" if time_unit == "step" and dt == 1.0 else f"time $t$ ({time_unit})"


def _style(ax) -> None:
    ax.tick_params(labelsize=TICK_SIZE)


def segment_spans(
    ax,
    segments,
    *,
    dt: float = 1.0,
    t0: float = 0.0,
    names: bool = True,
    style: str = "shade",
    colors: dict | None = None,
    alpha: float = 0.18,
    fontsize: float = 9,
    boundary_color: str = "k",
) -> list:
    """Draw primitive segments as coloured spans along the time axis, with their names.

    Parameters
    ----------
    ax : matplotlib Axes
        Time on the x axis.
    segments : list of (start, stop, name), or array_like of labels, shape (T,)
        In steps; drawn from ``t0 + start * dt`` to ``t0 + stop * dt``.
    dt, t0 : float
        Time per step and the time of step 0.
    names : bool
        Write each segment's name (centred, at the top).
    style : {"shade", "band"}
        ``"shade"``: translucent spans over the full height, behind the data (for line plots);
        ``"band"``: an opaque strip just above the axes (for heat maps, which shading would
        tint), with dotted boundaries across the axes.
    colors : dict, optional
        Colour per name (default :func:`segment_colors`).
    alpha : float
        Opacity of the shaded spans.
    fontsize : float
        Of the names (points).
    boundary_color : str
        Of the dotted boundaries drawn with ``style="band"`` (white reads best on a heat map).

    Returns
    -------
    list of matplotlib patches
        One per segment, each with ``gid == "segment"`` (as are the names and boundaries).

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> fig, ax = plt.subplots()
    >>> spans = segment_spans(ax, ["reach"] * 5 + ["grasp"] * 3 + ["lift"] * 8)
    >>> len(spans), [t.get_text() for t in ax.texts]
    (3, ['reach', 'grasp', 'lift'])
    >>> plt.close(fig)
    """
    if style not in ("shade", "band"):
        raise ValueError(f"style must be 'shade' or 'band', got {style!r}")
    dt = _check_dt(dt)
    segs = as_segments(segments)
    colors = segment_colors(segs) if colors is None else colors
    missing = {n for _, _, n in segs} - set(colors)
    if missing:
        raise ValueError(f"colors has no entry for segment name(s) {sorted(missing)}")
    trans = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
    patches = []
    for a, b, name in segs:
        x0, x1 = t0 + a * dt, t0 + b * dt
        if style == "shade":
            p = ax.axvspan(x0, x1, color=colors[name], alpha=alpha, lw=0, zorder=0)
            y_text, va, clip = 0.985, "top", True
        else:
            (p,) = ax.fill(
                [x0, x1, x1, x0],
                [1.0, 1.0, 1.07, 1.07],
                transform=trans,
                color=colors[name],
                alpha=0.85,
                lw=0,
                clip_on=False,
            )
            if a > 0:
                ax.axvline(x0, color=boundary_color, lw=0.9, ls=":", alpha=0.8, gid=SEGMENT_GID)
            y_text, va, clip = 1.035, "center", False
        p.set_gid(SEGMENT_GID)
        patches.append(p)
        if names:
            ax.text(
                0.5 * (x0 + x1),
                y_text,
                name,
                transform=trans,
                ha="center",
                va=va,
                fontsize=fontsize,
                clip_on=clip,
                gid=SEGMENT_GID,
            )
    return patches


def raster(
    ax,
    activity,
    *,
    dt: float = 1.0,
    t0: float = 0.0,
    time_unit: str = "step",
    unit_labels=None,
    ylabel: str = "unit $i$",
    cmap: str = "viridis",
    vmin: float | None = None,
    vmax: float | None = None,
    colorbar: bool = True,
    cbar_label: str = "activation $a_i(t)$",
    cax=None,
    segments=None,
    title: str | None = None,
):
    """Activity of many units as a heat map: time on x, one row per unit, a colour bar.

    Parameters
    ----------
    ax : matplotlib Axes
    activity : array_like, shape (T, n_units)
        E.g. the 20 slow units of an episode, ``(T, 20)``; NaN cells are left blank.
    dt, t0 : float
        Time per step and of step 0.
    time_unit : str
        ``"step"`` (with ``dt = 1``) labels the axis "time step $t$".
    unit_labels : sequence of str, optional
        Names of the rows (mathtext welcome, e.g. ``["$c_1$", "$c_2$"]``); default numbers.
    cmap, vmin, vmax
        Colour map and its limits (default: the data's range).
    colorbar : bool
        Draw a colour bar labelled ``cbar_label`` (in ``cax`` when given).
    segments : list of (start, stop, name), or labels of shape (T,), optional
        Primitive segments, drawn as a named band above the map.

    Returns
    -------
    ax
        The image is ``ax.images[-1]``; its colour bar ``ax.images[-1].colorbar``.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> fig, ax = plt.subplots()
    >>> a = np.random.default_rng(0).uniform(size=(40, 6))  # 40 steps of 6 units
    >>> ax = raster(ax, a, segments=[(0, 15, "UD"), (15, 40, "LR")])
    >>> ax.images[-1].colorbar.ax.get_ylabel()
    'activation $a_i(t)$'
    >>> plt.close(fig)
    """
    A = _as_series(activity, "activity")
    dt = _check_dt(dt)
    T, n = A.shape
    if unit_labels is not None and len(unit_labels) != n:
        raise ValueError(f"unit_labels must name the {n} units, got {len(unit_labels)} names")
    im = ax.imshow(
        A.T,
        aspect="auto",
        origin="lower",
        interpolation="nearest",
        cmap=cmap,
        norm=mcolors.Normalize(vmin=vmin, vmax=vmax),
        # step k fills [t0 + k dt, t0 + (k + 1) dt); unit i is row i + 1
        extent=(t0, t0 + T * dt, 0.5, n + 0.5),
    )
    if unit_labels is not None:
        ax.set_yticks(np.arange(1, n + 1))
        ax.set_yticklabels(unit_labels)
    elif n <= 10:
        ax.set_yticks(np.arange(1, n + 1))
    else:
        ax.yaxis.set_major_locator(MaxNLocator(nbins=5, integer=True, min_n_ticks=2))
    ax.set_xlabel(_time_label(time_unit, dt))
    ax.set_ylabel(ylabel)
    if colorbar:
        cb = ax.figure.colorbar(im, ax=None if cax is not None else ax, cax=cax, pad=0.02)
        cb.set_label(cbar_label)
        cb.ax.tick_params(labelsize=TICK_SIZE)
    if segments is not None:
        segment_spans(ax, as_segments(segments, T), dt=dt, t0=t0, style="band", boundary_color="w")
    if title:
        ax.set_title(title, pad=18 if segments is not None else 6)
    _style(ax)
    return ax


def time_courses(
    ax,
    x,
    *,
    dt: float = 1.0,
    t0: float = 0.0,
    time_unit: str = "step",
    labels=None,
    symbol: str = "x",
    ylabel: str = "value",
    ylim=None,
    legend: bool | None = None,
    linestyle: str = "-",
    segments=None,
    title: str | None = None,
):
    """A few signals over time as lines, over shaded, named primitive segments.

    Parameters
    ----------
    ax : matplotlib Axes
    x : array_like, shape (T, n) or (T,)
        E.g. joint angles, vision, PB values, a handful of context units.
    dt, t0, time_unit
        As :func:`raster`.
    labels : sequence of str, optional
        One per signal; default ``$x_1$, $x_2$, ...`` with ``symbol`` for ``x``.
    ylabel : str
    ylim : (float, float), optional
    legend : bool, optional
        Default: a legend when there are at most 8 signals.
    linestyle : str
        E.g. ``"--"`` to draw a network's signals over a teacher's.
    segments : list of (start, stop, name), or labels of shape (T,), optional

    Returns
    -------
    ax

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> fig, ax = plt.subplots()
    >>> pb = np.linspace([0.2, 0.8], [0.7, 0.3], 30)  # PB moving through a switch
    >>> ax = time_courses(ax, pb, symbol="p", ylabel="PB", segments=["play 1"] * 12 + ["play 2"] * 18)
    >>> [t.get_text() for t in ax.get_legend().get_texts()]
    ['$p_{1}$', '$p_{2}$']
    >>> plt.close(fig)
    """
    X = _as_series(x, "x")
    dt = _check_dt(dt)
    T, n = X.shape
    if labels is None:
        labels = [f"${symbol}_{{{i + 1}}}$" for i in range(n)]
    elif len(labels) != n:
        raise ValueError(f"labels must name the {n} signals, got {len(labels)} names")
    t = t0 + dt * np.arange(T)
    for i in range(n):
        ax.plot(t, X[:, i], ls=linestyle, lw=1.4, color=f"C{i % 10}", label=labels[i])
    if segments is not None:
        segment_spans(ax, as_segments(segments, T), dt=dt, t0=t0)
    ax.set_xlim(t0, t0 + dt * T)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_xlabel(_time_label(time_unit, dt))
    ax.set_ylabel(ylabel)
    if legend or (legend is None and n <= 8):
        ax.legend(fontsize=9, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
    if title:
        ax.set_title(title)
    _style(ax)
    return ax


def gate_openings(
    ax,
    g,
    *,
    dt: float = 1.0,
    t0: float = 0.0,
    time_unit: str = "step",
    labels=None,
    stacked: bool | None = None,
    segments=None,
    title: str | None = None,
):
    """Gate values of competing experts over time (Tani, Nishimoto & Paine 2008, Figs. 10-11).

    Parameters
    ----------
    ax : matplotlib Axes
    g : array_like, shape (T, n_experts)
        Gate openings in ``[0, 1]``.
    labels : sequence of str, optional
        Default ``$g_1$, $g_2$, ...``.
    stacked : bool, optional
        Stacked areas (default when every row sums to 1, as softmax gates do), else lines.
    segments : list of (start, stop, name), or labels of shape (T,), optional

    Returns
    -------
    ax

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> fig, ax = plt.subplots()
    >>> s = np.linspace(0, 1, 50)[:, None]
    >>> ax = gate_openings(ax, np.hstack([1 - s, s]))  # expert 1 hands over to expert 2
    >>> len(ax.collections)  # stacked: the rows sum to one
    2
    >>> plt.close(fig)
    """
    G = _as_series(g, "g")
    finite = G[np.isfinite(G)]
    if finite.size and (finite.min() < -1e-9 or finite.max() > 1 + 1e-9):
        raise ValueError(
            f"g must hold gate openings in [0, 1], got values in [{finite.min():.3g}, {finite.max():.3g}]"
        )
    dt = _check_dt(dt)
    T, n = G.shape
    if labels is None:
        labels = [f"$g_{{{i + 1}}}$" for i in range(n)]
    elif len(labels) != n:
        raise ValueError(f"labels must name the {n} gates, got {len(labels)} names")
    sums_to_one = bool(np.all(np.isfinite(G))) and np.allclose(G.sum(axis=1), 1.0, atol=1e-6)
    stacked = sums_to_one if stacked is None else bool(stacked)
    t = t0 + dt * np.arange(T)
    if stacked:
        ax.stackplot(t, G.T, labels=labels, colors=[f"C{i % 10}" for i in range(n)], alpha=0.85)
    else:
        for i in range(n):
            ax.plot(t, G[:, i], lw=1.4, color=f"C{i % 10}", label=labels[i])
    if segments is not None:
        # names above the axes: stacked areas fill the whole height
        segment_spans(ax, as_segments(segments, T), dt=dt, t0=t0, style="band")
    ax.set_xlim(t0, t0 + dt * T)
    ax.set_ylim(0.0, 1.0)
    ax.set_xlabel(_time_label(time_unit, dt))
    ax.set_ylabel("gate opening $g_i$")
    if n <= 10:
        ax.legend(fontsize=9, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
    if title:
        ax.set_title(title, pad=18 if segments is not None else 6)
    _style(ax)
    return ax


def autocorrelations(
    ax,
    rho,
    *,
    dt: float = 1.0,
    time_unit: str = "step",
    labels=None,
    tau=None,
    colors=None,
    title: str | None = None,
):
    """Autocorrelation of units against lag, with the ``1/e`` level and each unit's time.

    Parameters
    ----------
    ax : matplotlib Axes
    rho : array_like, shape (n_lags,) or (n_lags, n_units)
        From :func:`seqbook.analysis.autocorrelation` (lag 0 first).
    dt : float
        Time per lag.
    labels : sequence of str, optional
        One per unit (e.g. ``["slow", "fast"]`` for group means); default ``unit 1, ...``.
    tau : array_like, shape (n_units,), optional
        Autocorrelation times in lags (e.g. from ``autocorrelation_time``), marked on the
        ``1/e`` line; infinite or NaN values are not marked.
    colors : sequence of colours, optional

    Returns
    -------
    ax

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> fig, ax = plt.subplots()
    >>> k = np.arange(60)
    >>> rho = np.stack([0.95**k, 0.6**k], axis=1)
    >>> ax = autocorrelations(ax, rho, labels=["slow", "fast"], tau=-1 / np.log([0.95, 0.6]))
    >>> print(ax.get_ylabel())
    autocorrelation $\\rho(k)$
    >>> plt.close(fig)
    """
    R = _as_series(rho, "rho")
    dt = _check_dt(dt)
    L, n = R.shape
    if labels is None:
        labels = [f"unit {i + 1}" for i in range(n)]
    elif len(labels) != n:
        raise ValueError(f"labels must name the {n} units, got {len(labels)} names")
    if tau is not None:
        tau = np.atleast_1d(np.asarray(tau, dtype=float))
        if tau.shape != (n,):
            raise ValueError(f"tau must have shape ({n},), one time per unit, got {tau.shape}")
    colors = [f"C{i % 10}" for i in range(n)] if colors is None else list(colors)
    k = dt * np.arange(L)
    for i in range(n):
        ax.plot(k, R[:, i], lw=1.4, color=colors[i], label=labels[i])
        if tau is not None and np.isfinite(tau[i]):
            ax.plot([tau[i] * dt], [np.exp(-1.0)], "o", ms=6, color=colors[i], mec="k", zorder=3)
    ax.axhline(np.exp(-1.0), color="0.4", lw=1, ls="--", label="$1/e$")
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.set_xlim(0, k[-1] if L > 1 else 1)
    ax.set_xlabel("lag $k$" if time_unit == "step" and dt == 1.0 else f"lag ({time_unit})")
    ax.set_ylabel(r"autocorrelation $\rho(k)$")
    if n <= 8:
        ax.legend(fontsize=9, frameon=False)
    if title:
        ax.set_title(title)
    _style(ax)
    return ax


_KINDS = ("lines", "raster", "gates")


def primitive_figure(
    panels,
    *,
    segments=None,
    dt: float = 1.0,
    t0: float = 0.0,
    time_unit: str = "step",
    fig=None,
    height_ratios=None,
    title: str | None = None,
):
    """Stacked panels on one time axis, as the papers' unit-activity figures.

    Parameters
    ----------
    panels : list of dict
        One per row, top to bottom: ``{"kind": "lines" | "raster" | "gates", "data": (T, n),
        "ylabel": str, ...}``; other keys go to :func:`time_courses`, :func:`raster` or
        :func:`gate_openings` (e.g. ``labels``, ``cbar_label``, ``vmin``, ``linestyle``,
        and ``"extra"``: a second ``(T, n)`` array drawn dashed over a ``"lines"`` panel, such
        as the network's output over the teacher's).
    segments : list of (start, stop, name), or labels of shape (T,), optional
        Named once in a band above the top panel, shaded (lines) or marked by dotted
        boundaries (rasters, gates) in every panel.
    dt, t0, time_unit
        The shared time axis.
    fig : matplotlib Figure, optional
        Drawn into (cleared first); default a new figure sized for the rows.
    height_ratios : sequence of float, optional
    title : str, optional

    Returns
    -------
    fig, axes : Figure, list of Axes
        ``axes[i]`` is row ``i``; colour bars sit in a separate column so the rows stay aligned.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> joints, slow = rng.normal(size=(80, 3)), rng.uniform(size=(80, 10))
    >>> fig, axes = primitive_figure(
    ...     [{"kind": "lines", "data": joints, "ylabel": "joints", "symbol": r"\\theta"},
    ...      {"kind": "raster", "data": slow, "ylabel": "slow units"}],
    ...     segments=[(0, 30, "reach"), (30, 80, "lift")])
    >>> len(axes), axes[1].images[0].colorbar is not None
    (2, True)
    >>> plt.close(fig)
    """
    if not isinstance(panels, (list, tuple)) or not panels:
        raise ValueError("panels must be a non-empty list of dicts with 'kind' and 'data'")
    dt = _check_dt(dt)
    lengths = []
    for i, p in enumerate(panels):
        if not isinstance(p, dict) or "data" not in p or p.get("kind") not in _KINDS:
            raise ValueError(
                f"panels[{i}] must be a dict with 'kind' in {_KINDS} and 'data', got {p!r:.80}"
            )
        lengths.append(_as_series(p["data"], f"panels[{i}]['data']").shape[0])
    if len(set(lengths)) > 1:
        raise ValueError(f"every panel must span the same T steps, got lengths {lengths}")
    T = lengths[0]
    segs = as_segments(segments, T) if segments is not None else []
    colors = segment_colors(segs)
    n = len(panels)
    if height_ratios is not None and len(height_ratios) != n:
        raise ValueError(f"height_ratios must have {n} entries, got {len(height_ratios)}")
    if fig is None:
        fig = plt.figure(figsize=(9, 1.2 + 1.7 * n))
    else:
        fig.clear()
    height = fig.get_size_inches()[1]
    top = 1.0 - (0.75 if title else 0.4) / height  # room for the segment band (and the title)
    gs = fig.add_gridspec(
        n,
        2,
        width_ratios=(1.0, 0.025),
        height_ratios=height_ratios,
        hspace=0.18,
        wspace=0.03,
        top=top,
        bottom=0.5 / height,
    )
    axes = []
    for i, p in enumerate(panels):
        ax = fig.add_subplot(gs[i, 0], sharex=axes[0] if axes else None)
        axes.append(ax)
        kw = {k: v for k, v in p.items() if k not in ("kind", "data", "extra")}
        common = dict(dt=dt, t0=t0, time_unit=time_unit)
        if p["kind"] == "raster":
            cax = fig.add_subplot(gs[i, 1]) if kw.get("colorbar", True) else None
            raster(ax, p["data"], cax=cax, **common, **kw)
        elif p["kind"] == "gates":
            gate_openings(ax, p["data"], **common, **kw)
            if ax.get_legend() is not None:
                ax.get_legend().remove()
            _side_legend(fig, gs[i, 1], ax)
        else:
            time_courses(ax, p["data"], legend=False, **common, **kw)
            if p.get("extra") is not None:
                extra = _as_series(p["extra"], f"panels[{i}]['extra']")
                if extra.shape[0] != T:
                    raise ValueError(
                        f"panels[{i}]['extra'] must span T = {T} steps, got {extra.shape[0]}"
                    )
                t = t0 + dt * np.arange(T)
                for j in range(extra.shape[1]):
                    ax.plot(t, extra[:, j], ls="--", lw=1.2, color=f"C{j % 10}")
            _side_legend(fig, gs[i, 1], ax)
        if segs:
            if p["kind"] == "lines":
                segment_spans(ax, segs, dt=dt, t0=t0, names=False, colors=colors)
            elif i > 0:  # the top panel gets its boundaries with the band below
                c = "w" if p["kind"] == "raster" else "k"
                for a, _, _ in segs:
                    if a > 0:
                        ax.axvline(t0 + a * dt, color=c, lw=0.9, ls=":", alpha=0.8, gid=SEGMENT_GID)
        if i < n - 1:
            ax.set_xlabel("")
            ax.tick_params(labelbottom=False)
    axes[0].set_xlim(t0, t0 + dt * T)  # shared: step k fills [t0 + k dt, t0 + (k + 1) dt)
    if segs:
        c = "w" if panels[0]["kind"] == "raster" else "k"
        segment_spans(axes[0], segs, dt=dt, t0=t0, style="band", colors=colors, boundary_color=c)
    if title:
        fig.suptitle(title, y=1.0 - 0.15 / height, va="top")
    return fig, axes


def _side_legend(fig, cell, ax) -> None:
    """Put ``ax``'s legend in the narrow right-hand column cell (keeps rows aligned)."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles or len(handles) > 8:
        return
    lax = fig.add_subplot(cell)
    lax.axis("off")
    lax.legend(handles, labels, loc="center left", fontsize=9, frameon=False, borderaxespad=0)


__all__ = [
    "as_segments",
    "autocorrelations",
    "gate_openings",
    "primitive_figure",
    "raster",
    "segment_colors",
    "segment_spans",
    "time_courses",
]
