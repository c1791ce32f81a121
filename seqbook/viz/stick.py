"""matplotlib 3-D stick figures of the robots, for printed figures.

Every function draws on a given 3-D axis (``fig.add_subplot(projection="3d")``) and returns
the artists it added. Links are lines between the endpoints of a robot's ``segments(q)``,
their width proportional to the link radius.
"""

from __future__ import annotations

import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from seqbook.robots import humanoid as hum
from seqbook.robots import puma560 as puma

__all__ = [
    "draw_ball",
    "draw_box",
    "draw_humanoid",
    "draw_humanoid_sequence",
    "draw_puma",
    "draw_segments",
    "draw_table",
    "set_equal_3d",
]

_WIDTH_PER_M = 160.0  # line width [pt] per metre of link radius


def _check_3d(ax) -> None:
    if getattr(ax, "name", None) != "3d":
        raise TypeError("ax must be a 3-D axis: fig.add_subplot(projection='3d')")


def draw_segments(ax, seg, radii=None, color="C0", alpha: float = 1.0, **kwargs) -> list:
    """Draw segments as lines.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    seg : array_like, shape (S, 2, 3)
        Segment endpoints [m].
    radii : array_like, shape (S,), optional
        Link radii [m]; line widths are proportional (default 2 pt each).
    color, alpha
        Line colour and opacity.
    **kwargs
        Passed to ``ax.plot``.

    Returns
    -------
    list of Line3D
    """
    _check_3d(ax)
    seg = np.asarray(seg, dtype=float)
    if seg.ndim != 3 or seg.shape[1:] != (2, 3):
        raise ValueError(f"seg must have shape (S, 2, 3), got {seg.shape}")
    widths = (
        np.full(seg.shape[0], 2.0)
        if radii is None
        else np.maximum(0.8, _WIDTH_PER_M * np.asarray(radii, dtype=float))
    )
    if widths.shape != (seg.shape[0],):
        raise ValueError(f"radii must have shape ({seg.shape[0]},), got {widths.shape}")
    lines = []
    for s, w in zip(seg, widths, strict=True):
        (ln,) = ax.plot(
            s[:, 0],
            s[:, 1],
            s[:, 2],
            color=color,
            alpha=alpha,
            lw=w,
            solid_capstyle="round",
            **kwargs,
        )
        lines.append(ln)
    return lines


def _box_faces(centre, size) -> list:
    c = np.asarray(centre, dtype=float)
    h = 0.5 * np.asarray(size, dtype=float)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h + c
    idx = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    return [corners[list(f)] for f in idx]


def draw_box(ax, centre, size, color="tab:red", alpha: float = 0.9) -> Poly3DCollection:
    """A solid box with ``centre`` (3,) and edge lengths ``size`` (3,) [m]."""
    _check_3d(ax)
    pc = Poly3DCollection(
        _box_faces(centre, size), facecolor=color, edgecolor="k", lw=0.3, alpha=alpha
    )
    ax.add_collection3d(pc)
    return pc


def draw_ball(ax, centre, radius: float, color="tab:green", alpha: float = 0.9):
    """A sphere of ``radius`` [m] at ``centre`` (3,)."""
    _check_3d(ax)
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 18), np.linspace(0, np.pi, 10))
    c = np.asarray(centre, dtype=float)
    x = c[0] + radius * np.cos(u) * np.sin(v)
    y = c[1] + radius * np.sin(u) * np.sin(v)
    z = c[2] + radius * np.cos(v)
    return ax.plot_surface(x, y, z, color=color, alpha=alpha, linewidth=0)


def draw_table(ax, params: hum.WorldParams | None = None, color="tan", alpha: float = 0.5) -> list:
    """The humanoid's table: the top as a slab and four legs."""
    _check_3d(ax)
    p = hum.WorldParams() if params is None else params
    (x0, x1), (y0, y1) = p.table_x, p.table_y
    top = draw_box(
        ax,
        [(x0 + x1) / 2, (y0 + y1) / 2, p.table_z - p.table_thickness / 2],
        [x1 - x0, y1 - y0, p.table_thickness],
        color=color,
        alpha=alpha,
    )
    legs = [
        ax.plot([x, x], [y, y], [0, p.table_z - p.table_thickness], color="saddlebrown", lw=2)[0]
        for x in (x0 + 0.01, x1 - 0.01)
        for y in (y0 + 0.01, y1 - 0.01)
    ]
    return [top, *legs]


def set_equal_3d(ax, centre=None, half: float | None = None) -> None:
    """Equal scale on the three axes, a cube of half-width ``half`` around ``centre``
    (default: the data limits)."""
    _check_3d(ax)
    lims = np.array([ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d()])
    c = lims.mean(axis=1) if centre is None else np.asarray(centre, dtype=float)
    r = (lims[:, 1] - lims[:, 0]).max() / 2 if half is None else float(half)
    ax.set_xlim3d(c[0] - r, c[0] + r)
    ax.set_ylim3d(c[1] - r, c[1] + r)
    ax.set_zlim3d(c[2] - r, c[2] + r)
    ax.set_box_aspect((1, 1, 1))


def _labels(ax) -> None:
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")


def draw_humanoid(
    ax,
    q=None,
    obj_pos=None,
    obj: str | None = "box",
    params: hum.WorldParams | None = None,
    color="C0",
    alpha: float = 1.0,
    table: bool = True,
    frame: bool = True,
) -> list:
    """The humanoid at ``q`` (10,) with (optionally) its table and the object.

    Parameters
    ----------
    ax : Axes3D
    q : array_like, shape (10,), optional
        Head and arm joints [rad] (default: home posture looking at the default object).
    obj_pos : array_like, shape (3,), optional
        Object centre [m] (default: resting at ``DEFAULT_OBJECT_XY``).
    obj : {"box", "ball", None}
    params : WorldParams, optional
    color, alpha
        Colour and opacity of the robot.
    table : bool
        Draw the table.
    frame : bool
        Set equal axes around the scene and label them.

    Returns
    -------
    list of artists
    """
    _check_3d(ax)
    p = hum.WorldParams() if params is None else params
    if obj is not None and obj_pos is None:
        half = p.box_size[2] / 2 if obj == "box" else p.ball_radius
        obj_pos = np.r_[hum.DEFAULT_OBJECT_XY, p.table_z + half]
    if q is None:
        q = np.r_[hum.look_at(obj_pos if obj_pos is not None else [0.16, 0, p.table_z]), hum.HOME]
    out = []
    if table:
        out += draw_table(ax, p)
    if obj == "box":
        out.append(draw_box(ax, obj_pos, p.box_size))
    elif obj == "ball":
        out.append(draw_ball(ax, obj_pos, p.ball_radius))
    elif obj is not None:
        raise ValueError(f"obj must be 'box', 'ball' or None, got {obj!r}")
    out += draw_segments(ax, hum.segments(q), hum.SEGMENT_RADII, color=color, alpha=alpha)
    if frame:
        set_equal_3d(ax, centre=(0.12, 0.0, 0.24), half=0.25)
        _labels(ax)
    return out


def draw_humanoid_sequence(
    ax, q, obj_pos=None, obj: str | None = "box", every: int = 10, color="C0", params=None
) -> list:
    """Snapshots of a trajectory ``q`` (T, 10) every ``every`` steps, fading from light (early)
    to solid (late); the object is drawn at the last snapshot (and its path as a line)."""
    _check_3d(ax)
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[1] != 10:
        raise ValueError(f"q must have shape (T, 10), got {q.shape}")
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise ValueError(f"every must be a positive integer, got {every!r}")
    idx = np.unique(np.r_[np.arange(0, q.shape[0], every), q.shape[0] - 1])
    out = draw_table(ax, params) if obj is not None else []
    for n, t in enumerate(idx):
        a = 0.15 + 0.85 * n / max(len(idx) - 1, 1)
        out += draw_segments(ax, hum.segments(q[t]), hum.SEGMENT_RADII, color=color, alpha=a)
    if obj_pos is not None and obj is not None:
        obj_pos = np.asarray(obj_pos, dtype=float)
        p = hum.WorldParams() if params is None else params
        out += ax.plot(obj_pos[:, 0], obj_pos[:, 1], obj_pos[:, 2], "k:", lw=1)
        if obj == "box":
            out.append(draw_box(ax, obj_pos[idx[-1]], p.box_size))
        else:
            out.append(draw_ball(ax, obj_pos[idx[-1]], p.ball_radius))
    set_equal_3d(ax, centre=(0.12, 0.0, 0.24), half=0.25)
    _labels(ax)
    return out


def draw_puma(ax, q=None, color="0.45", alpha: float = 1.0, frame: bool = True) -> list:
    """The PUMA 560 at ``q`` (6,) (default ``qz``) as a stick figure."""
    _check_3d(ax)
    q = puma.qz if q is None else q
    out = draw_segments(ax, puma.segments(q), puma.SEGMENT_RADII, color=color, alpha=alpha)
    if frame:
        set_equal_3d(ax, centre=(0.2, 0.0, 0.6), half=0.75)
        _labels(ax)
    return out
