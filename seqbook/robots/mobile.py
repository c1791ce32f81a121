"""A pymunk world for a small circular mobile robot (Khepera-like), and a T-junction maze.

The robot is a disc of radius ``R`` driven by two wheels a distance ``wheel_base`` apart
(differential drive). Each step the two wheel speeds ``v_l, v_r`` (m/s) set the body velocity

.. math::  v = (v_l + v_r) / 2, \\qquad \\omega = (v_r - v_l) / b,
           \\dot{\\mathbf{x}} = v\\,(\\cos\\theta, \\sin\\theta)

and pymunk resolves contacts with the (static, frictionless) walls: a robot driven into a wall
keeps its tangential velocity and slides along it; each new contact counts as one collision.
Eight proximity sensors at the Khepera angles cast rays from the rim; a sensor reads
``1 - d / sensor_range`` for the nearest wall at distance ``d`` from the rim and ``0`` when no
wall lies within range.

The maze follows Paine & Tani (2005) as used in Tani, Nishimoto & Paine (2008, experiment 3):
a corridor leaves the home area and branches at three levels of T-junctions (an H-tree), which
gives 8 goal areas named by the turns that lead to them (``"LLL"`` ... ``"RRR"``).

Units: metres, seconds, radians; headings are measured anticlockwise from the +x axis.

Timing (as in pymunk's semi-implicit integrator): during a step, positions are first advanced
with the current velocity, then the velocity is set from the wheel speeds given to that step
and corrected by the contact solver. A wheel command therefore moves the robot from the *next*
step on. :mod:`seqbook.robots.mobile_batch` follows the same order.

Each :class:`MazeWorld` builds a fresh :class:`pymunk.Space` (pymunk caches contact impulses
between steps, so a reused space would not repeat an episode exactly).

Examples
--------
>>> import numpy as np
>>> from seqbook.robots.mobile import MazeWorld, make_maze
>>> maze = make_maze()
>>> maze.goal_names[:3], len(maze.goal_names)
(('LLL', 'LLR', 'LRL'), 8)
>>> w = MazeWorld(maze, maze.home[None])
>>> w.sensors().shape
(1, 8)
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pymunk

__all__ = [
    "KHEPERA_ANGLES",
    "RobotSpec",
    "Maze",
    "make_maze",
    "walls_from_rectangles",
    "MazeWorld",
    "run_maze",
    "check_wheels",
    "TURN_STRINGS",
]

# Khepera I infrared sensors 0..7 (left side, front, right side, rear right, rear left), radians
KHEPERA_ANGLES = np.deg2rad([90.0, 45.0, 10.0, -10.0, -45.0, -90.0, -170.0, 170.0])

TURN_STRINGS = tuple(a + b + c for a in "LR" for b in "LR" for c in "LR")

# collision categories (bit masks for pymunk.ShapeFilter)
CAT_WALL = 0b001
CAT_ROBOT = 0b010
CAT_OBJECT = 0b100


@dataclass(frozen=True)
class RobotSpec:
    """Geometry and limits of the differential-drive robot.

    Parameters
    ----------
    radius : float
        Body radius ``R`` (m).
    wheel_base : float
        Distance between the two wheels ``b`` (m).
    max_speed : float
        Largest allowed wheel speed magnitude (m/s).
    dt : float
        Time step (s).
    sensor_angles : ndarray, shape (n_sensors,)
        Directions of the proximity sensors relative to the heading (rad).
    sensor_range : float
        Sensing distance measured from the rim (m).
    mass : float
        Body mass (kg); matters only for pushing movable objects.
    collision_slop : float
        Overlap (m) that the contact solver tolerates without pushing apart.
    collision_bias : float
        pymunk's ``Space.collision_bias``: the fraction of an overlap left uncorrected after 1 s.
    """

    radius: float = 0.05
    wheel_base: float = 0.09
    max_speed: float = 0.2
    dt: float = 0.1
    sensor_angles: np.ndarray = field(default_factory=lambda: KHEPERA_ANGLES.copy())
    sensor_range: float = 0.15
    mass: float = 1.0
    collision_slop: float = 1e-3
    collision_bias: float = (1.0 - 0.1) ** 60

    def __post_init__(self):
        for name in ("radius", "wheel_base", "max_speed", "dt", "sensor_range", "mass"):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0:
                raise ValueError(f"RobotSpec.{name} must be a positive finite number, got {v!r}")
        a = np.asarray(self.sensor_angles, dtype=float)
        if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)):
            raise ValueError(
                f"RobotSpec.sensor_angles must be a non-empty 1-D array of finite angles, got {a!r}"
            )
        object.__setattr__(self, "sensor_angles", a)
        if not 0.0 <= self.collision_bias < 1.0:
            raise ValueError(
                f"RobotSpec.collision_bias must be in [0, 1), got {self.collision_bias}"
            )

    @property
    def n_sensors(self) -> int:
        return int(self.sensor_angles.size)

    @property
    def bias_coef(self) -> float:
        """Fraction of an overlap (beyond the slop) that one step corrects (pymunk's rule)."""
        return 1.0 - self.collision_bias**self.dt

    def body_velocity(self, theta, wheels):
        """Body velocity from wheel speeds (differential drive).

        Parameters
        ----------
        theta : ndarray, shape (B,)
            Headings (rad).
        wheels : ndarray, shape (B, 2)
            Left and right wheel speeds (m/s).

        Returns
        -------
        vx, vy, omega : ndarray, shape (B,) each
        """
        # v = (v_l + v_r) / 2, omega = (v_r - v_l) / b
        v = 0.5 * (wheels[:, 0] + wheels[:, 1])
        omega = (wheels[:, 1] - wheels[:, 0]) / self.wheel_base
        return v * np.cos(theta), v * np.sin(theta), omega


def check_wheels(wheels, n_robots: int, max_speed: float, name: str = "wheels") -> np.ndarray:
    """Validate wheel speeds: shape ``(n_robots, 2)``, finite, ``|v| <= max_speed``."""
    w = np.asarray(wheels, dtype=float)
    if w.shape != (n_robots, 2):
        raise ValueError(f"{name} must have shape ({n_robots}, 2), got {w.shape}")
    if not np.all(np.isfinite(w)):
        bad = np.argwhere(~np.isfinite(w))[0]
        raise ValueError(
            f"{name} must be finite wheel speeds (m/s); robot {bad[0]} wheel {bad[1]} is "
            f"{w[bad[0], bad[1]]}"
        )
    if np.any(np.abs(w) > max_speed * (1 + 1e-9)):
        i = np.unravel_index(np.argmax(np.abs(w)), w.shape)
        raise ValueError(
            f"{name} must lie in [-{max_speed}, {max_speed}] m/s (RobotSpec.max_speed); "
            f"robot {i[0]} wheel {i[1]} is {w[i]}"
        )
    return w


# ----------------------------------------------------------------------------- geometry
def _in_rects(p: np.ndarray, rects: np.ndarray) -> np.ndarray:
    """Whether points ``p`` (N, 2) lie strictly inside any rectangle ``(xmin, ymin, xmax, ymax)``."""
    x, y = p[:, 0:1], p[:, 1:2]
    inside = (x > rects[:, 0]) & (x < rects[:, 2]) & (y > rects[:, 1]) & (y < rects[:, 3])
    return inside.any(axis=1)


def walls_from_rectangles(rects) -> np.ndarray:
    """Wall segments bounding the union of axis-aligned free-space rectangles.

    Parameters
    ----------
    rects : array_like, shape (n, 4)
        Free-space rectangles ``(xmin, ymin, xmax, ymax)``; they may overlap or share edges.

    Returns
    -------
    walls : ndarray, shape (n_walls, 2, 2)
        Segments ``[[x0, y0], [x1, y1]]``, collinear neighbours merged.
    """
    r = np.asarray(rects, dtype=float)
    if r.ndim != 2 or r.shape[1] != 4 or np.any(r[:, 2] <= r[:, 0]) or np.any(r[:, 3] <= r[:, 1]):
        raise ValueError(f"rects must be (n, 4) rectangles with xmax > xmin, ymax > ymin; got {r}")
    xs = np.unique(np.concatenate([r[:, 0], r[:, 2]]))
    ys = np.unique(np.concatenate([r[:, 1], r[:, 3]]))
    eps = 1e-9 * (1.0 + np.abs(r).max())
    pieces = {"h": [], "v": []}  # (fixed coordinate, lo, hi)
    for x0, y0, x1, y1 in r:
        for fixed, lo, hi, out, kind in (
            (y0, x0, x1, (0.0, -1.0), "h"),
            (y1, x0, x1, (0.0, 1.0), "h"),
            (x0, y0, y1, (-1.0, 0.0), "v"),
            (x1, y0, y1, (1.0, 0.0), "v"),
        ):
            cuts = xs if kind == "h" else ys
            c = np.concatenate([[lo], cuts[(cuts > lo) & (cuts < hi)], [hi]])
            mids = 0.5 * (c[:-1] + c[1:])
            if kind == "h":
                probe = np.stack([mids + out[0] * eps, np.full_like(mids, fixed + out[1] * eps)], 1)
            else:
                probe = np.stack([np.full_like(mids, fixed + out[0] * eps), mids + out[1] * eps], 1)
            wall = ~_in_rects(probe, r)
            for a, b, w in zip(c[:-1], c[1:], wall):
                if w:
                    pieces[kind].append((round(fixed, 12), a, b))
    walls = []
    for kind in ("h", "v"):
        segs = sorted(set(pieces[kind]))
        merged: list[list[float]] = []
        for fixed, a, b in segs:
            if merged and merged[-1][0] == fixed and abs(merged[-1][2] - a) <= eps:
                merged[-1][2] = max(merged[-1][2], b)
            else:
                merged.append([fixed, a, b])
        for fixed, a, b in merged:
            walls.append([[a, fixed], [b, fixed]] if kind == "h" else [[fixed, a], [fixed, b]])
    return np.asarray(walls, dtype=float)


def _rotate_left(h: np.ndarray) -> np.ndarray:
    return np.array([-h[1], h[0]])


@dataclass(frozen=True)
class Maze:
    """A maze: wall segments, free-space rectangles, named goal areas and the home pose.

    Attributes
    ----------
    walls : ndarray, shape (n_walls, 2, 2)
    free : ndarray, shape (n_rects, 4)
        Free-space rectangles ``(xmin, ymin, xmax, ymax)`` whose union is the maze floor.
    goals : dict[str, ndarray shape (4,)]
        Goal rectangles by turn string.
    home : ndarray, shape (3,)
        Home pose ``(x, y, theta)``.
    home_area : ndarray, shape (4,)
    junctions : ndarray, shape (7, 2)
        Centres of the T-junctions (level 1, 2, 2, 3, 3, 3, 3).
    """

    walls: np.ndarray
    free: np.ndarray
    goals: dict
    home: np.ndarray
    home_area: np.ndarray
    junctions: np.ndarray

    @property
    def goal_names(self) -> tuple[str, ...]:
        return tuple(self.goals)

    def goal(self, name: str) -> np.ndarray:
        """The rectangle ``(xmin, ymin, xmax, ymax)`` of goal ``name`` (a turn string)."""
        if name not in self.goals:
            raise ValueError(f"unknown goal name {name!r}: expected one of {', '.join(self.goals)}")
        return self.goals[name]

    def goal_center(self, name: str) -> np.ndarray:
        g = self.goal(name)
        return np.array([(g[0] + g[2]) / 2, (g[1] + g[3]) / 2])

    def goals_reached(self, xy) -> list:
        """The first goal area entered by each trajectory.

        Parameters
        ----------
        xy : array_like, shape (T, B, 2) or (T, B, 3)
            Positions (poses may be passed; the heading is ignored) over time.

        Returns
        -------
        list of str or None, length B
        """
        p = np.asarray(xy, dtype=float)
        if p.ndim != 3 or p.shape[2] not in (2, 3):
            raise ValueError(f"xy must have shape (T, B, 2) or (T, B, 3), got {p.shape}")
        if not np.all(np.isfinite(p[..., :2])):
            raise ValueError("xy must contain finite positions")
        names = list(self.goals)
        rect = np.stack([self.goals[n] for n in names])  # (G, 4)
        x, y = p[..., 0, None], p[..., 1, None]  # (T, B, 1)
        inside = (x >= rect[:, 0]) & (x <= rect[:, 2]) & (y >= rect[:, 1]) & (y <= rect[:, 3])
        T = p.shape[0]
        first = np.where(inside.any(axis=0), inside.argmax(axis=0), T)  # (B, G)
        out = []
        for b in range(p.shape[1]):  # B names, not a hot path
            g = int(np.argmin(first[b]))
            out.append(names[g] if first[b, g] < T else None)
        return out

    def goal_reached(self, xy) -> str | None:
        """The first goal entered by one trajectory ``xy`` of shape (T, 2) or (T, 3), or None."""
        p = np.asarray(xy, dtype=float)
        if p.ndim != 2:
            raise ValueError(f"xy must have shape (T, 2) or (T, 3), got {p.shape}")
        return self.goals_reached(p[:, None, :])[0]

    def contains(self, xy) -> np.ndarray:
        """Whether points ``xy`` (N, 2) lie on the maze floor (inside the free rectangles)."""
        p = np.atleast_2d(np.asarray(xy, dtype=float))
        x, y = p[:, 0:1], p[:, 1:2]
        f = self.free
        return ((x >= f[:, 0]) & (x <= f[:, 2]) & (y >= f[:, 1]) & (y <= f[:, 3])).any(axis=1)


def make_maze(
    width: float = 0.3,
    trunk: float = 0.6,
    arms: tuple[float, float, float] = (1.2, 0.6, 0.45),
    goal_depth: float = 0.2,
    home_depth: float = 0.2,
    neck: float | None = None,
    neck_length: float = 0.15,
    taper_length: float = 0.15,
) -> Maze:
    """A home corridor and three levels of T-junctions (an H-tree), with 8 goal areas.

    The robot starts at home heading north (+y). At each junction the corridor ends against a
    wall and branches to the robot's left and right; the goal at the end of the third branch is
    named by the three turns, e.g. ``"LRR"`` = left, then right, then right.

    Parameters
    ----------
    width : float
        Corridor width (m).
    trunk : float
        Distance from the home pose to the first junction centre (m).
    arms : (a1, a2, a3)
        Half-lengths (junction centre to the next junction centre) of the branches at levels
        1, 2 and 3 (m). Requires ``a3 + width < a1`` and ``a2 > width``.
    goal_depth : float
        Length of each goal area at the far end of a level-3 branch (m).
    home_depth : float
        Length of the dead end behind the home pose (m).
    neck : float, optional
        With a width (m), every junction is approached through a **funnel**: the corridor
        narrows linearly over ``taper_length`` to a neck of width ``neck``, which runs
        ``neck_length`` up to where the junction's side openings begin (short walls close the
        corners beside the neck's mouth). The funnel walls lie inside the free rectangles
        (the floor's outline, ``free``, is unchanged; the pockets behind the funnel walls are
        unreachable). Default ``None``: straight corridors. Requires ``radius·2 < neck <
        width`` for a robot to pass, and the funnel to fit the straight part of every approach
        (``trunk − width/2`` for the first junction, ``arms[i] − width`` for the others).
    """
    a1, a2, a3 = (float(a) for a in arms)
    for name, v in (
        ("width", width),
        ("trunk", trunk),
        ("goal_depth", goal_depth),
        ("home_depth", home_depth),
        ("arms[0]", a1),
        ("arms[1]", a2),
        ("arms[2]", a3),
    ):
        if not np.isfinite(v) or v <= 0:
            raise ValueError(f"make_maze: {name} must be a positive length, got {v}")
    if a3 + width >= a1:
        raise ValueError(f"make_maze: arms must satisfy a3 + width < a1, got a1={a1}, a3={a3}")
    if a2 <= width or trunk <= width or a3 <= width or goal_depth >= a3:
        raise ValueError(
            "make_maze: need a2 > width, trunk > width, a3 > width and goal_depth < a3; got "
            f"a2={a2}, trunk={trunk}, a3={a3}, goal_depth={goal_depth}, width={width}"
        )
    hw = width / 2
    home = np.array([0.0, 0.0, np.pi / 2])
    rects = [[-hw, -home_depth - hw, hw, trunk]]  # trunk from the home dead end to junction 1
    goals: dict[str, np.ndarray] = {}
    junctions = [[0.0, trunk]]
    # the three branch levels: from junction centre c, heading h, the branches go left and right
    frontier = [(np.array([0.0, trunk]), np.array([0.0, 1.0]), "")]
    for level, a in enumerate((a1, a2, a3)):
        nxt = []
        for c, h, turns in frontier:
            for t, d in (("L", _rotate_left(h)), ("R", -_rotate_left(h))):
                end = c + a * d
                lo = np.minimum(c, end) - hw
                hi = np.maximum(c, end) + hw
                rects.append([lo[0], lo[1], hi[0], hi[1]])
                if level < 2:
                    junctions.append(end.tolist())
                    nxt.append((end, d, turns + t))
                else:
                    # goal area: the last goal_depth of the branch, up to its end wall
                    g0 = end + hw * d - goal_depth * d
                    g1 = end + hw * d
                    glo = np.minimum(g0, g1)
                    ghi = np.maximum(g0, g1)
                    perp = np.abs(_rotate_left(d)) * hw
                    goals[turns + t] = np.array(
                        [glo[0] - perp[0], glo[1] - perp[1], ghi[0] + perp[0], ghi[1] + perp[1]]
                    )
        frontier = nxt
    free = np.asarray(rects, dtype=float)
    goals = {k: goals[k] for k in TURN_STRINGS}
    walls = walls_from_rectangles(free)
    if neck is not None:
        walls = np.concatenate([walls, _funnel_walls(home[:2], np.asarray(junctions, dtype=float),
                                                     hw, float(neck), float(neck_length),
                                                     float(taper_length))])  # fmt: skip
    return Maze(
        walls=walls,
        free=free,
        goals=goals,
        home=home,
        home_area=np.array([-hw, -home_depth - hw, hw, home_depth]),
        junctions=np.asarray(junctions, dtype=float),
    )


def _funnel_walls(home, J, hw, neck, neck_length, taper_length) -> np.ndarray:
    """The funnel walls of :func:`make_maze` before each of the 7 junctions ``J`` (see ``neck``)."""
    for name, v in (("neck", neck), ("neck_length", neck_length), ("taper_length", taper_length)):
        if not np.isfinite(v) or v <= 0:
            raise ValueError(f"make_maze: {name} must be a positive length, got {v}")
    if neck >= 2 * hw:
        raise ValueError(f"make_maze: neck must be narrower than the corridor, got {neck}")
    parent = [None, 0, 0, 1, 1, 2, 2]
    n = neck / 2
    out = []
    for k in range(7):
        origin = home if k == 0 else J[parent[k]]
        d = float(np.linalg.norm(J[k] - origin))
        h = (J[k] - origin) / d  # the approach direction
        straight = d - hw - (0.0 if k == 0 else hw)  # from home / the last junction's square
        if neck_length + taper_length > straight + 1e-12:
            raise ValueError(
                f"make_maze: the funnel ({neck_length} + {taper_length} m) does not fit the "
                f"{straight:.3g} m straight approach to junction {k}"
            )
        p = _rotate_left(h)

        def pt(along, lat, k=k, h=h, p=p):
            return J[k] - along * h + lat * p

        a0, a1, a2 = hw, hw + neck_length, hw + neck_length + taper_length
        for s in (1.0, -1.0):
            out += [[pt(a0, s * hw), pt(a0, s * n)], [pt(a0, s * n), pt(a1, s * n)],
                    [pt(a1, s * n), pt(a2, s * hw)]]  # fmt: skip
    return np.asarray(out, dtype=float)


def segment_point_distance(walls: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Distances from points ``xy`` (N, 2) to segments ``walls`` (W, 2, 2); shape (N, W)."""
    a = walls[:, 0]
    ab = walls[:, 1] - a
    ap = xy[:, None, :] - a
    t = np.clip((ap * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
    d = ap - t[..., None] * ab
    return np.sqrt((d * d).sum(-1))


def check_poses(poses, walls: np.ndarray, radius: float, maze: Maze | None = None) -> np.ndarray:
    """Validate robot poses: shape (B, 3), finite, the disc clear of every wall (and on the floor)."""
    p = np.asarray(poses, dtype=float)
    if p.ndim == 1:
        p = p[None]
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"poses must have shape (B, 3) as (x, y, theta), got {np.shape(poses)}")
    if not np.all(np.isfinite(p)):
        raise ValueError("poses must be finite (x, y, theta)")
    if len(walls):
        dist = segment_point_distance(walls, p[:, :2]).min(axis=1)
        bad = np.flatnonzero(dist < radius)
        if bad.size:
            i = bad[0]
            raise ValueError(
                f"robot {i} at ({p[i, 0]:.3f}, {p[i, 1]:.3f}) overlaps a wall: the nearest wall is "
                f"{dist[i]:.4f} m from its centre, less than the robot radius {radius} m"
            )
    if maze is not None:
        off = np.flatnonzero(~maze.contains(p[:, :2]))
        if off.size:
            i = off[0]
            raise ValueError(
                f"robot {i} at ({p[i, 0]:.3f}, {p[i, 1]:.3f}) is inside a wall block (not on "
                "the maze floor)"
            )
    return p


# ----------------------------------------------------------------------------- pymunk world
class MazeWorld:
    """B robots in a pymunk space with static walls (robots do not see or touch each other).

    Parameters
    ----------
    walls : ndarray, shape (n_walls, 2, 2) or a :class:`Maze`
    poses : ndarray, shape (B, 3)
        Initial poses ``(x, y, theta)``.
    robot : RobotSpec
    sensor_noise : float
        Standard deviation of Gaussian noise added to each sensor reading (0: none).
    rng : numpy.random.Generator, optional
        Needed when ``sensor_noise > 0``.

    Notes
    -----
    The interface a closed-loop runner uses: ``n_robots`` (B); ``sensors()`` — the proximity
    readings (B, 8) in [0, 1]; ``step(wheels)`` — wheel speeds (B, 2) [m/s], returns None (the
    contact onsets are counted in ``collisions`` (B,), ``in_contact`` (B,) is the contact now);
    ``poses`` (B, 3); the perturbation ``set_poses(poses, rows=None)``. A fresh world per
    episode (pymunk caches contact impulses). The numpy twin with the same interface, whose
    ``step`` returns the events, is ``seqbook.robots.mobile_batch.MazeRobots``.
    """

    def __init__(
        self,
        walls,
        poses,
        robot: RobotSpec | None = None,
        sensor_noise: float = 0.0,
        rng: np.random.Generator | None = None,
    ):
        self.robot = robot or RobotSpec()
        self.maze = walls if isinstance(walls, Maze) else None
        w = np.asarray(self.maze.walls if self.maze else walls, dtype=float)
        if w.ndim != 3 or w.shape[1:] != (2, 2) or not np.all(np.isfinite(w)):
            raise ValueError(f"walls must be a finite (n_walls, 2, 2) array, got shape {w.shape}")
        self.walls = w
        p = check_poses(poses, w, self.robot.radius, self.maze)
        if not np.isfinite(sensor_noise) or sensor_noise < 0:
            raise ValueError(f"sensor_noise must be a non-negative number, got {sensor_noise}")
        if sensor_noise > 0 and rng is None:
            raise ValueError("sensor_noise > 0 needs an rng (numpy Generator)")
        self.sensor_noise = float(sensor_noise)
        self.rng = rng
        self.n_robots = p.shape[0]
        self._wheels = np.zeros((self.n_robots, 2))
        self.collisions = np.zeros(self.n_robots, dtype=int)
        self._n_contacts = np.zeros(self.n_robots, dtype=int)

        sp = pymunk.Space()  # a fresh space for every episode (no cached impulses)
        sp.collision_slop = self.robot.collision_slop
        sp.collision_bias = self.robot.collision_bias
        # drop a contact's cached impulse as soon as the contact ends (a stale impulse would
        # otherwise pull the robot back to the wall when it touches again)
        sp.collision_persistence = 1
        self.space = sp
        wall_filter = pymunk.ShapeFilter(categories=CAT_WALL)
        for (x0, y0), (x1, y1) in w:
            s = pymunk.Segment(sp.static_body, (x0, y0), (x1, y1), 0.0)
            s.friction, s.elasticity, s.filter, s.collision_type = 0.0, 0.0, wall_filter, 1
            sp.add(s)
        self.bodies = []
        robot_filter = pymunk.ShapeFilter(categories=CAT_ROBOT, mask=CAT_WALL | CAT_OBJECT)
        for i, (x, y, th) in enumerate(p):
            body = pymunk.Body(self.robot.mass, float("inf"))
            body.position = (x, y)
            body.angle = th
            body.velocity_func = self._make_velocity_func(i)
            shape = pymunk.Circle(body, self.robot.radius)
            shape.friction, shape.elasticity = 0.0, 0.0
            shape.filter, shape.collision_type = robot_filter, 2
            shape.robot_index = i
            sp.add(body, shape)
            self.bodies.append(body)
        sp.on_collision(2, 1, begin=self._begin, separate=self._separate)
        self._sensor_filter = pymunk.ShapeFilter(mask=CAT_WALL)

    def __repr__(self) -> str:
        return (
            f"MazeWorld(B={self.n_robots}, walls={len(self.walls)}, "
            f"collisions={self.collisions.tolist()})"
        )

    # collisions: count the onsets of contact with any wall
    def _begin(self, arbiter, space, data):
        i = arbiter.shapes[0].robot_index
        if self._n_contacts[i] == 0:
            self.collisions[i] += 1
        self._n_contacts[i] += 1

    def _separate(self, arbiter, space, data):
        i = arbiter.shapes[0].robot_index
        self._n_contacts[i] = max(0, self._n_contacts[i] - 1)

    def _make_velocity_func(self, i: int) -> Callable:
        spec = self.robot

        def velocity_func(body, gravity, damping, dt):
            vl, vr = self._wheels[i]
            v = 0.5 * (vl + vr)
            th = body.angle
            body.velocity = (v * math.cos(th), v * math.sin(th))
            body.angular_velocity = (vr - vl) / spec.wheel_base

        return velocity_func

    @property
    def poses(self) -> np.ndarray:
        """Current poses, shape (B, 3)."""
        return np.array([(b.position.x, b.position.y, b.angle) for b in self.bodies])

    @property
    def in_contact(self) -> np.ndarray:
        """Whether each robot touches a wall now, shape (B,)."""
        return self._n_contacts > 0

    def sensors(self) -> np.ndarray:
        """Proximity readings in [0, 1], shape (B, n_sensors): ``1 - d / range``, 0 if nothing."""
        spec = self.robot
        out = np.zeros((self.n_robots, spec.n_sensors))
        R, L = spec.radius, spec.sensor_range
        q = self.space.segment_query_first
        f = self._sensor_filter
        angles = spec.sensor_angles.tolist()
        for i, b in enumerate(self.bodies):  # pymunk answers one ray at a time
            x, y, th = b.position.x, b.position.y, b.angle
            for k, alpha in enumerate(angles):
                c, s = math.cos(th + alpha), math.sin(th + alpha)
                hit = q((x + R * c, y + R * s), (x + (R + L) * c, y + (R + L) * s), 0.0, f)
                if hit is not None:
                    out[i, k] = 1.0 - hit.alpha
        if self.sensor_noise > 0:
            out = out + self.sensor_noise * self.rng.standard_normal(out.shape)
        return out

    def set_poses(self, poses, rows=None) -> None:
        """Put robots ``rows`` (default all) at ``poses`` ((n, 3) or (3,)), at rest.

        A perturbation between steps (the experimenter picks the robot up and puts it down):
        the bodies move, their velocities are zeroed and pymunk's spatial index is updated. A
        pose that overlaps a wall or leaves the maze is refused with a ``ValueError`` and no
        robot moves. Contacts are re-evaluated by pymunk at the next step (a robot put
        against a wall counts a collision then; one taken away from a wall leaves it).

        Examples
        --------
        >>> import numpy as np
        >>> from seqbook.robots.mobile import MazeWorld, make_maze
        >>> maze = make_maze()
        >>> w = MazeWorld(maze, np.tile(maze.home, (2, 1)))
        >>> w.set_poses(maze.home + [0.0, 0.1, 0.3], rows=[1])
        >>> w.poses.round(3).tolist()[1]
        [0.0, 0.1, 1.871]
        """
        if rows is None:
            rows = np.arange(self.n_robots)
        else:
            r = np.asarray(rows)
            if r.dtype == bool:
                if r.shape != (self.n_robots,):
                    raise ValueError(
                        f"rows as a mask must have shape ({self.n_robots},), got {r.shape}"
                    )
                r = np.flatnonzero(r)
            r = np.atleast_1d(r)
            if r.dtype.kind not in "iu" or r.ndim != 1:
                raise TypeError(f"rows must be None, indices or a bool mask, got {rows!r}")
            if r.size and (r.min() < 0 or r.max() >= self.n_robots):
                raise ValueError(
                    f"rows must be robot indices in [0, {self.n_robots}), got {r.tolist()}"
                )
            if np.unique(r).size != r.size:
                raise ValueError(f"rows must not repeat a robot, got {r.tolist()}")
            rows = r
        p = np.asarray(poses, dtype=float)
        if p.shape not in ((3,), (rows.size, 3)):
            raise ValueError(f"poses must have shape (3,) or ({rows.size}, 3), got {p.shape}")
        p = check_poses(
            np.broadcast_to(p, (rows.size, 3)), self.walls, self.robot.radius, self.maze
        )
        for i, (x, y, th) in zip(rows, p, strict=True):
            b = self.bodies[int(i)]
            b.position, b.angle = (float(x), float(y)), float(th)
            b.velocity, b.angular_velocity = (0.0, 0.0), 0.0
            self.space.reindex_shapes_for_body(b)

    def step(self, wheels) -> None:
        """Advance one time step with wheel speeds ``wheels`` (B, 2) in m/s."""
        self._wheels[:] = check_wheels(wheels, self.n_robots, self.robot.max_speed)
        self.space.step(self.robot.dt)


def run_maze(
    controller: Callable,
    n_steps: int,
    poses,
    walls=None,
    robot: RobotSpec | None = None,
    sensor_noise: float = 0.0,
    rng: np.random.Generator | None = None,
) -> dict:
    """Run B robots in a fresh pymunk world for ``n_steps`` steps.

    Parameters
    ----------
    controller : callable
        ``controller(sensors) -> wheels`` with sensors of shape (B, n_sensors) and wheel speeds
        (m/s) of shape (B, 2); a stateful controller keeps its own state.
    n_steps : int
    poses : ndarray, shape (B, 3)
    walls : Maze or ndarray (n_walls, 2, 2), optional
        Default: ``make_maze()``.
    robot : RobotSpec, optional

    Returns
    -------
    dict with ``poses`` (n_steps + 1, B, 3), ``sensors`` (n_steps, B, n_sensors),
    ``wheels`` (n_steps, B, 2), ``collisions`` (B,) and ``in_contact`` (n_steps, B).
    """
    if not isinstance(n_steps, (int, np.integer)) or n_steps < 0:
        raise ValueError(f"n_steps must be a non-negative integer, got {n_steps!r}")
    world = MazeWorld(walls if walls is not None else make_maze(), poses, robot, sensor_noise, rng)
    B, S = world.n_robots, world.robot.n_sensors
    out_p = np.empty((n_steps + 1, B, 3))
    out_s = np.empty((n_steps, B, S))
    out_w = np.empty((n_steps, B, 2))
    out_c = np.empty((n_steps, B), dtype=bool)
    out_p[0] = world.poses
    for t in range(n_steps):
        out_s[t] = world.sensors()
        out_w[t] = controller(out_s[t])
        world.step(out_w[t])
        out_p[t + 1] = world.poses
        out_c[t] = world.in_contact
    return {
        "poses": out_p,
        "sensors": out_s,
        "wheels": out_w,
        "collisions": world.collisions.copy(),
        "in_contact": out_c,
    }
