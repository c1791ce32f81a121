"""Figures for the self-organising sequence memory (Araújo & Barreto 2002). Each takes an ``ax``.

Data come from ``seqbook.experiments.araujo2002`` (``Result.arrays``) or from
``seqbook.selforg``; nothing here computes what a test would need.
"""

from __future__ import annotations

import numpy as np

AXIS_NAMES = ("x", "y", "z")
#: smallest font size of tick labels and legends (the book's figures stay readable)
SMALL = 9


def plot_path(ax, p, plane=(1, 2), label=None, arrows: bool = True, **kw):
    """A path of positions projected on two axes, with arrows for the direction of motion.

    p : (n, 3) [m]; plane : the two coordinates drawn (default y, z).
    """
    p = np.asarray(p)
    i, j = plane
    (line,) = ax.plot(p[:, i], p[:, j], label=label, **kw)
    if arrows and len(p) > 2:
        step = max(1, len(p) // 8)
        for k in range(0, len(p) - 1, step):
            ax.annotate(
                "", xy=(p[k + 1, i], p[k + 1, j]), xytext=(p[k, i], p[k, j]),
                arrowprops={"arrowstyle": "->", "color": line.get_color(), "lw": 1.0},
            )  # fmt: skip
    ax.set_xlabel(f"${AXIS_NAMES[i]}$ [m]")
    ax.set_ylabel(f"${AXIS_NAMES[j]}$ [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.tick_params(labelsize=SMALL)
    return line


def plot_paths(ax, desired, recalled: dict, plane=(1, 2), title=None):
    """The stored path (thick grey) and any number of recalled ones (``{label: (n, 3)}``)."""
    desired = np.asarray(desired)
    plot_path(ax, desired, plane, label="stored", arrows=False, color="0.7", lw=5)
    ax.plot(desired[:, plane[0]], desired[:, plane[1]], ".", color="0.4", ms=4)
    for k, (label, p) in enumerate(recalled.items()):
        plot_path(ax, p, plane, label=label, arrows=k == 0, lw=1.5)
    p0 = desired[0]
    ax.plot(p0[plane[0]], p0[plane[1]], "k*", ms=12, label="start")
    ax.legend(fontsize=SMALL)
    if title:
        ax.set_title(title)


def plot_joint(ax, desired, recalled: dict, joint: int = 2, title=None):
    """One joint angle over the steps: stored (grey) vs recalled (``{label: (n,) or (n, 6)}``).

    ``joint = 2`` is the elbow (joint 3) of the PUMA 560.
    """
    desired = np.asarray(desired)
    d = desired[:, joint] if desired.ndim == 2 else desired
    ax.plot(np.rad2deg(d), color="0.6", lw=4, label="stored (K = 1 training values)")
    for label, q in recalled.items():
        q = np.asarray(q)
        ax.plot(np.rad2deg(q[:, joint] if q.ndim == 2 else q), lw=1.2, label=label)
    ax.set_xlabel("step $t$")
    ax.set_ylabel(f"joint {joint + 1} angle $\\theta_{joint + 1}$ [deg]")
    ax.tick_params(labelsize=SMALL)
    ax.legend(fontsize=SMALL)
    if title:
        ax.set_title(title)


def plot_crossing(ax, p, crossing: int, successors, y, plane=(1, 2), title=None):
    """The repeated state of a figure-eight and how the output ``y`` picks the successor (Fig. 8).

    Parameters
    ----------
    p : (n, 3) stored positions; crossing : index of the repeated state
    successors : (2,) indices of the two candidate next states (chosen, rejected)
    y : (2,) their outputs (Eq. 10)
    """
    p = np.asarray(p)
    i, j = plane
    ax.plot(p[:, i], p[:, j], ".-", color="0.7", ms=4, lw=1)
    c = p[crossing]
    ax.plot(c[i], c[j], "o", ms=12, mfc="none", mec="k", label=f"repeated state {crossing}")
    for k, (s, yy, col) in enumerate(zip(successors, y, ("tab:green", "tab:red"))):
        q = p[s]
        ax.annotate(
            "", xy=(q[i], q[j]), xytext=(c[i], c[j]),
            arrowprops={"arrowstyle": "-|>", "color": col, "lw": 2},
        )  # fmt: skip
        ax.plot(q[i], q[j], "o", color=col, label=f"{'chosen' if k == 0 else 'rejected'}: state "
                f"{s}, y = {yy:.3f}")  # fmt: skip
    ax.set_xlabel(f"${AXIS_NAMES[i]}$ [m]")
    ax.set_ylabel(f"${AXIS_NAMES[j]}$ [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.tick_params(labelsize=SMALL)
    ax.legend(fontsize=SMALL, loc="lower left")
    if title:
        ax.set_title(title)


def plot_noise_curves(ax, sigma2, mse, Ks, title=None, log: bool = False, slopes=None):
    """Recall error against noise variance, one curve per K (Fig. 9/10). mse : (len(Ks), n_σ²).

    Linear axes by default (the paper's "flat" and "linear" trends read directly); ``log`` uses
    symmetric-log axes. ``slopes`` (one per K) draws each least-squares line, dashed.
    """
    sigma2, mse = np.asarray(sigma2, dtype=float), np.asarray(mse, dtype=float)
    for k, (K, m) in enumerate(zip(Ks, mse)):
        (line,) = ax.plot(sigma2, m, "o-", ms=4, label=f"$K = {K}$")
        if slopes is not None:
            b = m.mean() - slopes[k] * sigma2.mean()
            ax.plot(sigma2, b + slopes[k] * sigma2, "--", lw=0.8, color=line.get_color())
    ax.set_xlabel(r"noise variance $\sigma^2$ [(fraction of range)$^2$]")
    ax.set_ylabel("recall MSE [m$^2$]")
    if log:
        ax.set_xscale("symlog", linthresh=max(float(sigma2[sigma2 > 0].min()), 1e-12) / 2)
        ax.set_yscale("symlog", linthresh=1e-8)
    ax.tick_params(labelsize=SMALL)
    ax.legend(fontsize=SMALL)
    if title:
        ax.set_title(title)


def plot_slopes(ax, Ks, slopes_by_states: dict, title=None):
    """The slope of the error against σ² per K, one line per sampling rate (Figs. 9-10 in one).

    slopes_by_states : {n_states: {K: slope}} (``Result.metrics["noise_slope_by_states_and_K"]``).
    """
    for n, sl in slopes_by_states.items():
        ax.plot(Ks, [sl[K] for K in Ks], "o-", label=f"{n} states")
    ax.set_xticks(list(Ks))
    ax.set_xlabel("redundancy $K$")
    ax.set_ylabel(r"slope $\partial\,\mathrm{MSE} / \partial \sigma^2$ [m$^2$]")
    ax.tick_params(labelsize=SMALL)
    ax.legend(fontsize=SMALL)
    if title:
        ax.set_title(title)


def plot_seed_faults(ax, labels, mse_by_seed, title=None):
    """Fault errors of every seed (one grey line each) and their median (thick), log scale.

    mse_by_seed : (n_seeds, n_cases) position MSE [m²].
    """
    e = np.asarray(mse_by_seed, dtype=float)
    x = np.arange(e.shape[1])
    for row in e:
        ax.plot(x, row, "-", color="0.7", lw=1)
    ax.plot(x, np.median(e, axis=0), "o-", color="tab:blue", lw=2.5, label="median over seeds")
    ax.set_xticks(x, labels, rotation=20, ha="right", fontsize=SMALL)
    ax.set_yscale("log")
    ax.set_ylabel("recall MSE [m$^2$]")
    ax.tick_params(labelsize=SMALL)
    ax.legend(fontsize=SMALL)
    if title:
        ax.set_title(title)


def plot_bars(ax, labels, values, ylabel: str, log: bool = True, title=None):
    """A bar chart of named values (e.g. the recall error per fault case)."""
    x = np.arange(len(labels))
    ax.bar(x, values, color="tab:blue")
    ax.set_xticks(x, labels, rotation=20, ha="right", fontsize=SMALL)
    ax.set_ylabel(ylabel)
    ax.tick_params(labelsize=SMALL)
    if log:
        ax.set_yscale("log")
    if title:
        ax.set_title(title)


def plot_lateral(ax, M, labels=None, title=None, colorbar: bool = True):
    """The lateral weights ``M[r, i]`` (from neuron i, column, to neuron r, row) as an image.

    Pass ``M`` and ``labels`` in item order (the neurons in the order their items first occur)
    so that the successor of an item sits one column to the right; a colour bar gives the value.
    """
    M = np.asarray(M)
    im = ax.imshow(M, cmap="Greys", vmin=0, vmax=max(float(M.max()), 1e-12))
    ax.set_xlabel("from neuron $i$ (its item)")
    ax.set_ylabel("to neuron $r$ (its item)")
    if labels is not None:
        ax.set_xticks(range(len(labels)), labels)
        ax.set_yticks(range(len(labels)), labels)
    ax.tick_params(labelsize=SMALL)
    if colorbar:
        cb = ax.figure.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
        cb.set_label("$M_{ri}$")
        cb.ax.tick_params(labelsize=SMALL)
    if title:
        ax.set_title(title)
    return im


def plot_state_sequence(ax, states, labels=None, title=None):
    """A sequence of state vectors as an image (rows = steps), e.g. one-hot letters."""
    im = ax.imshow(np.asarray(states).T, cmap="Blues", aspect="auto", vmin=0, vmax=1)
    ax.set_xlabel("step $t$")
    ax.set_ylabel("state component")
    if labels is not None:
        ax.set_xticks(range(len(labels)), labels)
    ax.tick_params(labelsize=SMALL)
    cb = ax.figure.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
    cb.set_label("component value")
    cb.ax.tick_params(labelsize=SMALL)
    if title:
        ax.set_title(title)


def plot_arm_postures(ax3d, segments, path=None, every: int = 1, color="tab:blue", alpha=0.35):
    """PUMA 560 stick figures on a 3-D axis, with the wrist path.

    segments : (n, 6, 2, 3) from ``seqbook.robots.puma560.segments(q)``; path : (n, 3) [m].
    """
    seg = np.asarray(segments)
    for k in range(0, len(seg), every):
        for s in seg[k]:
            ax3d.plot(s[:, 0], s[:, 1], s[:, 2], color=color, alpha=alpha, lw=1.5)
    if path is not None:
        p = np.asarray(path)
        ax3d.plot(p[:, 0], p[:, 1], p[:, 2], "k.-", ms=3, lw=1)
        # direction of travel: an arrow from the first state towards the second
        d = p[min(4, len(p) - 1)] - p[0]
        ax3d.quiver(*p[0], *d, color="crimson", arrow_length_ratio=0.3, lw=2.5)
        ax3d.scatter(*p[0], color="k", marker="*", s=60)
    ax3d.set_xlabel("$x$ [m]")
    ax3d.set_ylabel("$y$ [m]")
    ax3d.set_zlabel("$z$ [m]")
    ax3d.tick_params(labelsize=SMALL)


def meshcat_path(vis, p, name: str = "path", color: int = 0x222222, frame: bool = True):
    """Draw a wrist path ``p`` (n, 3) [m] as a line in a meshcat scene, mark its start and, with
    ``frame``, aim the camera so that the arm's base and the whole path are in view.

    The path is drawn once (it does not move); the start is a small sphere.
    """
    import meshcat.geometry as g

    from seqbook.viz import meshcat as mv

    p = np.asarray(p, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 2:
        raise ValueError(f"p must have shape (n >= 2, 3), got {p.shape}")
    vis[name]["line"].set_object(
        g.Line(g.PointsGeometry(p.T), g.LineBasicMaterial(color=color, linewidth=2))
    )
    vis[name]["start"].set_object(g.Sphere(0.015), g.MeshLambertMaterial(color=color))
    vis[name]["start"].set_transform(np.block([[np.eye(3), p[0][:, None]], [np.zeros(3), 1.0]]))
    if frame:
        # the box that holds the base (origin, shoulder at ~0.67 m) and the path
        lo = np.minimum(p.min(axis=0), [0.0, 0.0, 0.0])
        hi = np.maximum(p.max(axis=0), [0.0, 0.0, 0.8])
        centre = 0.5 * (lo + hi)
        size = float(np.linalg.norm(hi - lo))
        mv.set_camera(vis, target=tuple(centre), offset=(1.3 * size, 0.55 * size, 0.5 * size))
    return vis
