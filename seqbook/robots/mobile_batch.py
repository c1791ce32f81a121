"""A numpy twin of :class:`seqbook.robots.mobile.MazeWorld` that steps B robots at once.

Same robot (:class:`~seqbook.robots.mobile.RobotSpec`), same sensors and the same contact rule
as the pymunk world, written as array operations over robots × rays × walls, so that a genetic
algorithm can evaluate a whole population (e.g. 80 individuals × 8 initial states = 640 robots)
with one Python loop over time.

One step, in pymunk's order (Chipmunk's ``cpSpaceStep``):

1. positions advance with the velocity left by the previous step plus the overlap-correcting
   bias velocity: ``x += (v + v_bias) dt``, ``theta += omega dt``;
2. contacts are found at the new positions: a wall is touched when its distance to the centre
   is below the radius ``R``; the unit normal ``n`` points from the wall to the centre and the
   overlap is ``R - dist``;
3. the velocity is set from the wheel speeds (differential drive, using the new heading);
4. the contact constraints of pymunk's solver (frictionless, inelastic): no velocity into a
   wall (``v·n >= 0``) and a bias velocity that removes the overlap beyond the slop
   (``v_bias·n >= beta (overlap - slop) / dt`` with pymunk's ``beta = 1 - collision_bias**dt``),
   with non-negative impulses along the normals. For one contact this is exactly pymunk's
   result, ``v -= min(0, v·n) n``; for two (a corner) the twin solves the constraints exactly
   where pymunk's iterative solver stops a little short, which is the one source of
   disagreement (see ``tests/test_mobile_agreement.py``); three or more contacts use
   projected Gauss–Seidel as pymunk does.

Sensor rays use the analytic ray–segment intersection (the same formula as Chipmunk's segment
query). To keep the cost per robot low, walls are looked up in a uniform grid: each cell lists
the walls that come within sensor reach of any point of the cell.

Examples
--------
>>> import numpy as np
>>> from seqbook.robots.controllers import random_navigators
>>> from seqbook.robots.mobile_batch import BatchMaze
>>> twin = BatchMaze()  # the default maze
>>> poses = np.tile(twin.maze.home, (4, 1))
>>> out = twin.run(random_navigators(4, np.random.default_rng(0)), 50, poses)
>>> out["poses"].shape  # (n_steps + 1, B, 3)
(51, 4, 3)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from seqbook.robots.mobile import (
    Maze,
    RobotSpec,
    check_poses,
    check_wheels,
    make_maze,
)

__all__ = ["BatchMaze", "MazeRobots", "run"]

_FAR = 1e9  # coordinates of the padding wall, out of every robot's reach


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


class BatchMaze:
    """The maze walls and robot, prepared for batched sensing and stepping.

    Arrays inside are laid out with the robot axis last (``(..., B)``), which keeps numpy's
    inner loops long for small per-robot dimensions (rays, candidate walls).

    Parameters
    ----------
    walls : Maze or ndarray, shape (n_walls, 2, 2)
    robot : RobotSpec, optional
    n_iterations : int
        Gauss–Seidel sweeps over simultaneous contacts (pymunk's default: 10).
    """

    def __init__(self, walls=None, robot: RobotSpec | None = None, n_iterations: int = 10):
        self.robot = robot or RobotSpec()
        if walls is None:
            walls = make_maze()
        self.maze = walls if isinstance(walls, Maze) else None
        w = np.asarray(self.maze.walls if self.maze else walls, dtype=float)
        if w.ndim != 3 or w.shape[1:] != (2, 2) or not np.all(np.isfinite(w)) or len(w) == 0:
            raise ValueError(f"walls must be a finite (n_walls, 2, 2) array, got shape {w.shape}")
        if np.any(np.all(w[:, 0] == w[:, 1], axis=1)):
            raise ValueError("walls must have two distinct end points each")
        self.walls = w
        self.n_iterations = int(n_iterations)
        ca, sa = np.cos(self.robot.sensor_angles), np.sin(self.robot.sensor_angles)
        # u = (cos(th + a), sin(th + a)) = rot_c cos(th) + rot_s sin(th), each (2, S, 1)
        self._rot_c = np.stack([ca, sa])[:, :, None]
        self._rot_s = np.stack([-sa, ca])[:, :, None]
        self._build_grid()

    def __repr__(self) -> str:
        return f"BatchMaze(walls={len(self.walls)}, n_iterations={self.n_iterations})"

    # ------------------------------------------------------------------ wall look-up tables
    def _build_grid(self) -> None:
        spec = self.robot
        reach = spec.radius + spec.sensor_range  # a sensor ray ends this far from the centre
        self.cell = reach / 2
        lo = self.walls.reshape(-1, 2).min(0) - reach
        hi = self.walls.reshape(-1, 2).max(0) + reach
        self.origin = lo
        self.shape = np.maximum(np.ceil((hi - lo) / self.cell).astype(int), 1)
        w = self.walls
        e = w[:, 1] - w[:, 0]
        horizontal = e[:, 1] == 0.0
        vertical = (e[:, 0] == 0.0) & ~horizontal
        general = ~horizontal & ~vertical
        # Sensor tables: the walls within reach of each cell. Axis-aligned walls (all of the
        # maze's) are stored as (fixed coordinate h, extent lo..hi along the wall), class 0
        # horizontal (h = y), class 1 vertical (h = x); other walls as general segments.
        self._a = None
        tables = [self._table(horizontal, reach), self._table(vertical, reach)]
        if tables[0] is not None or tables[1] is not None:
            Ka = max(t.shape[0] for t in tables if t is not None)
            idx = np.full((2, Ka, tables[0 if tables[0] is not None else 1].shape[1]), len(w))
            for k, t in enumerate(tables):
                if t is not None:
                    idx[k, : t.shape[0]] = t
            fixed = (w[:, 0, 1], w[:, 0, 0])
            along_lo = (w[:, :, 0].min(1), w[:, :, 1].min(1))
            along_hi = (w[:, :, 0].max(1), w[:, :, 1].max(1))
            # each (2, Ka, n_cells); padding: a far wall of zero extent
            self._a = tuple(
                np.stack([np.append(v[k], _FAR)[idx[k]] for k in (0, 1)])
                for v in (fixed, along_lo, along_hi)
            )
        t = self._table(general, reach)
        self._g = None if t is None else self._segment_table(t)
        # contact table: walls within 1.5 radii of each cell
        self._c = self._segment_table(self._table(np.ones(len(w), bool), 1.5 * spec.radius))

    def _table(self, use: np.ndarray, grow: float):
        """Indices (K, n_cells) of the walls in ``use`` within ``grow`` of each cell, or None.

        Missing entries hold ``n_walls`` (the padding wall)."""
        if not use.any():
            return None
        nx, ny = self.shape
        wlo = self.walls.min(axis=1) - grow - 1e-9  # wall boxes grown by ``grow``
        whi = self.walls.max(axis=1) + grow + 1e-9
        cx0 = self.origin[0] + self.cell * np.arange(nx)
        cy0 = self.origin[1] + self.cell * np.arange(ny)
        ox = (cx0[:, None] <= whi[None, :, 0]) & (cx0[:, None] + self.cell >= wlo[None, :, 0])
        oy = (cy0[:, None] <= whi[None, :, 1]) & (cy0[:, None] + self.cell >= wlo[None, :, 1])
        near = (ox[:, None, :] & oy[None, :, :] & use).reshape(nx * ny, -1)  # (cells, W)
        K = max(int(near.sum(-1).max()), 1)
        idx = np.full((K, nx * ny), len(self.walls), dtype=np.intp)
        for c in range(nx * ny):  # one-off table, not a hot path
            k = np.flatnonzero(near[c])
            idx[: k.size, c] = k
        return idx

    def _segment_table(self, idx):
        """(ax, ay, ex, ey, |e|^2), each (K, n_cells); the padding is a far unit segment."""
        a = np.append(self.walls[:, 0], [[_FAR, _FAR]], axis=0)[idx]
        b = np.append(self.walls[:, 1], [[_FAR + 1.0, _FAR]], axis=0)[idx]
        e = b - a
        return a[..., 0], a[..., 1], e[..., 0], e[..., 1], (e * e).sum(-1)

    def _cells(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        i = np.clip(((x - self.origin[0]) / self.cell).astype(np.intp), 0, self.shape[0] - 1)
        j = np.clip(((y - self.origin[1]) / self.cell).astype(np.intp), 0, self.shape[1] - 1)
        return i * self.shape[1] + j

    # ------------------------------------------------------------------ sensing and contacts
    def sensors(self, poses) -> np.ndarray:
        """Proximity readings, shape (B, n_sensors), for poses (B, 3); see ``MazeWorld.sensors``."""
        p = np.asarray(poses, dtype=float)
        if p.ndim != 2 or p.shape[1] != 3:
            raise ValueError(f"poses must have shape (B, 3), got {p.shape}")
        xy = np.ascontiguousarray(p[:, :2].T)
        c = self._cells(xy[0], xy[1])
        with np.errstate(divide="ignore", invalid="ignore"):
            return self._sensors(xy, np.cos(p[:, 2]), np.sin(p[:, 2]), c).T.copy()

    def _sensors(self, xy, cos_th, sin_th, c) -> np.ndarray:
        """Readings (n_sensors, B) for positions ``xy`` (2, B), headings as cos/sin, cells ``c``.

        Call inside ``np.errstate(divide="ignore", invalid="ignore")``."""
        spec = self.robot
        R, L = spec.radius, spec.sensor_range
        # ray directions u = rot(theta) (cos a, sin a), shape (2, S, B)
        u = self._rot_c * cos_th + self._rot_s * sin_th
        o = xy[:, None, :] + R * u  # ray origins on the rim
        d = L * u  # ray vectors (length L)
        t_min = None
        if self._a is not None:
            # wall {p = h, lo <= q <= hi} in (perpendicular p, along q) coordinates, class 0
            # horizontal (p = y), class 1 vertical (p = x): t = (h - o_p) / d_p, a hit if
            # t > 0 and lo <= o_q + t d_q <= hi
            h, lo, hi = (np.take(v, c, axis=2)[:, :, None] for v in self._a)  # (2, Ka, 1, B)
            t = (h - o[::-1, None]) / d[::-1, None]  # (2, Ka, S, B)
            q = o[:, None] + t * d[:, None]
            t = np.where((t > 0.0) & (q >= lo) & (q <= hi), t, 1.0)
            t_min = t.reshape(-1, *t.shape[2:]).min(axis=0)
        if self._g is not None:
            # o + t d = a + s e:  t = (a - o) x e / (d x e),  s = (a - o) x d / (d x e)
            ax, ay, ex, ey, _ = (np.take(v, c, axis=1)[:, None] for v in self._g)  # (Kg, 1, B)
            den = _cross(d[0], d[1], ex, ey)  # (Kg, S, B)
            aox, aoy = ax - o[0], ay - o[1]
            t = _cross(aox, aoy, ex, ey) / den
            s = _cross(aox, aoy, d[0], d[1]) / den
            t = np.where((t > 0.0) & (s >= 0.0) & (s <= 1.0), t, 1.0).min(axis=0)
            t_min = t if t_min is None else np.minimum(t_min, t)
        # reading = 1 - d / range, 0 when no wall within range
        return 1.0 - np.minimum(t_min, 1.0)

    def _contacts(self, xy, c):
        """Touching walls, unit normals (wall → centre) and overlaps; each (Kc, B)."""
        R = self.robot.radius
        x, y = xy
        ax, ay, ex, ey, elen2 = (np.take(v, c, axis=1) for v in self._c)
        s = np.clip(((x - ax) * ex + (y - ay) * ey) / elen2, 0.0, 1.0)
        # delta from the centre to the closest wall point
        qx = ax + s * ex - x
        qy = ay + s * ey - y
        d2 = qx * qx + qy * qy
        touch = d2 < R * R
        dist = np.sqrt(d2)
        return touch, -qx / dist, -qy / dist, R - dist

    def check_poses(self, poses) -> np.ndarray:
        return check_poses(poses, self.walls, self.robot.radius, self.maze)

    # ------------------------------------------------------------------ stepping
    def robots(self, poses) -> MazeRobots:
        """B robots at ``poses`` (B, 3) in this maze, to be stepped one step at a time."""
        return MazeRobots(self, poses)

    def run(
        self,
        controller: Callable,
        n_steps: int,
        poses,
        sensor_noise: float = 0.0,
        rng: np.random.Generator | None = None,
        record: bool = True,
    ) -> dict:
        """Step B robots for ``n_steps`` steps with one loop over time.

        Parameters
        ----------
        controller : callable
            ``controller(sensors (B, n_sensors)) -> wheels (B, 2)`` in m/s; stateful
            controllers keep their own state.
        n_steps : int
        poses : ndarray, shape (B, 3)
            Initial poses ``(x, y, theta)``.
        sensor_noise : float
            Standard deviation of Gaussian noise on each reading (needs ``rng``).
        record : bool
            Keep the sensors and wheel speeds of every step (``False``: ``None`` for those).

        Returns
        -------
        dict with ``poses`` (n_steps + 1, B, 3), ``sensors`` (n_steps, B, n_sensors),
        ``wheels`` (n_steps, B, 2), ``collisions`` (B,) (onsets of wall contact) and
        ``in_contact`` (n_steps, B) — the same keys as :func:`seqbook.robots.mobile.run_maze`.
        """
        if not isinstance(n_steps, (int, np.integer)) or n_steps < 0:
            raise ValueError(f"n_steps must be a non-negative integer, got {n_steps!r}")
        if not np.isfinite(sensor_noise) or sensor_noise < 0:
            raise ValueError(f"sensor_noise must be a non-negative number, got {sensor_noise}")
        if sensor_noise > 0 and rng is None:
            raise ValueError("sensor_noise > 0 needs an rng (numpy Generator)")
        spec = self.robot
        robots = MazeRobots(self, poses)
        B, S = robots.B, spec.n_sensors
        vmax = spec.max_speed * (1 + 1e-9)
        out_p = np.empty((n_steps + 1, B, 3))
        out_s = np.empty((n_steps, B, S)) if record else None
        out_w = np.empty((n_steps, B, 2)) if record else None
        out_c = np.empty((n_steps, B), dtype=bool)
        out_p[0] = robots.poses
        with np.errstate(divide="ignore", invalid="ignore"):
            for t in range(n_steps):
                s = robots._read()
                if sensor_noise > 0:
                    s = s + sensor_noise * rng.standard_normal(s.shape)
                wheels = np.asarray(controller(s), dtype=float)
                if wheels.shape != (B, 2) or not np.abs(wheels).max() <= vmax:
                    check_wheels(wheels, B, spec.max_speed)  # raises with the details
                if record:
                    out_s[t] = s
                    out_w[t] = wheels
                robots._advance(wheels)
                out_c[t] = robots.in_contact
                out_p[t + 1, :, :2] = robots.xy.T
                out_p[t + 1, :, 2] = robots.th
        return {
            "poses": out_p,
            "sensors": out_s,
            "wheels": out_w,
            "collisions": robots.collisions,
            "in_contact": out_c,
        }

    def _solve(self, rows, *, touch, nx, ny, overlap, v, vb, target) -> None:
        """Pymunk's contact constraints, in place on ``v`` and ``vb`` (2, B) for ``rows``.

        Each contact ``i`` (normal ``n_i``) needs ``v . n_i >= 0`` and
        ``vb . n_i >= max(target_i, 0)``, with non-negative impulses along the normals that
        vanish where a constraint is slack (a linear complementarity problem). pymunk
        approaches its solution by warm-started projected Gauss–Seidel; here it is solved
        exactly for one or two contacts and by projected Gauss–Seidel for more."""
        n_c = touch[:, rows].sum(axis=0)
        one = rows[n_c == 1]
        if one.size:
            k = touch[:, one].argmax(axis=0)
            n1 = np.stack([nx[k, one], ny[k, one]])
            # v -= min(v . n, 0) n ;  vb = max(target, 0) n
            v[:, one] -= np.minimum((v[:, one] * n1).sum(0), 0.0) * n1
            vb[:, one] = np.maximum(target[k, one], 0.0) * n1
        two = rows[n_c == 2]
        if two.size:
            tt = touch[:, two]
            k1 = tt.argmax(axis=0)
            k2 = tt.shape[0] - 1 - tt[::-1].argmax(axis=0)
            n1 = np.stack([nx[k1, two], ny[k1, two]])
            n2 = np.stack([nx[k2, two], ny[k2, two]])
            cos12 = (n1 * n2).sum(0)
            u = v[:, two]
            l1, l2 = _lcp2(-(u * n1).sum(0), -(u * n2).sum(0), cos12)
            v[:, two] = u + l1 * n1 + l2 * n2
            m1, m2 = _lcp2(np.maximum(target[k1, two], 0), np.maximum(target[k2, two], 0), cos12)
            vb[:, two] = m1 * n1 + m2 * n2
        many = rows[n_c > 2]
        if many.size:
            self._pgs(many, touch=touch, nx=nx, ny=ny, target=target, v=v, vb=vb)

    def _pgs(self, many, *, touch, nx, ny, target, v, vb) -> None:
        """Projected Gauss–Seidel (pymunk's solver) for robots with three or more contacts."""
        tm = touch[:, many]
        m = int(tm.sum(axis=0).max())
        order = np.argsort(~tm, axis=0, kind="stable")[:m]  # the contacts first, in wall order
        valid = np.take_along_axis(tm, order, 0)
        cnx = np.where(valid, np.take_along_axis(nx[:, many], order, 0), 0.0)
        cny = np.where(valid, np.take_along_axis(ny[:, many], order, 0), 0.0)
        tg = np.where(valid, np.maximum(np.take_along_axis(target[:, many], order, 0), 0.0), 0.0)
        ux, uy = v[0, many], v[1, many]
        qx, qy = np.zeros(many.size), np.zeros(many.size)
        jn = np.zeros_like(tg)  # accumulated normal impulse (per unit mass), >= 0
        jb = np.zeros_like(tg)  # accumulated bias impulse, >= 0
        for _ in range(self.n_iterations):
            for k in range(m):
                nk_x, nk_y = cnx[k], cny[k]
                new = np.maximum(jb[k] + tg[k] - (qx * nk_x + qy * nk_y), 0.0)
                d = new - jb[k]
                jb[k] = new
                qx, qy = qx + d * nk_x, qy + d * nk_y
                new = np.maximum(jn[k] - (ux * nk_x + uy * nk_y), 0.0)
                d = new - jn[k]
                jn[k] = new
                ux, uy = ux + d * nk_x, uy + d * nk_y
        v[0, many], v[1, many], vb[0, many], vb[1, many] = ux, uy, qx, qy


class MazeRobots:
    """B robots of a :class:`BatchMaze`, stepped one step at a time.

    The state ``BatchMaze.run`` advances (``run`` is built on this class): positions ``xy``
    (2, B) [m], headings ``th`` (B,) [rad], the velocity ``v`` (2, B) and the
    overlap-correcting bias velocity ``vb`` (2, B) [m/s] left by the last contact solve, the
    turn rate ``w`` (B,) [rad/s], and the contact bookkeeping.

    The world interface for a closed-loop runner: ``B``; ``sensors()`` — the 8 proximity
    readings (B, 8) in [0, 1]; ``step(wheels)`` — wheel speeds (B, 2) [m/s], returns the
    events ``{"collision": onset of a wall contact, "in_contact": touching a wall}`` (B,)
    bool; ``poses`` (B, 3); ``collisions`` (B,) counts; the perturbation
    ``set_poses(poses, rows=None)``.

    Parameters
    ----------
    maze : BatchMaze
    poses : ndarray, shape (B, 3)
        Initial poses ``(x, y, theta)`` (checked against the walls).

    Examples
    --------
    >>> import numpy as np
    >>> from seqbook.robots.mobile_batch import BatchMaze
    >>> maze = BatchMaze()
    >>> robots = maze.robots(np.tile(maze.maze.home, (3, 1)))
    >>> robots.sensors().shape
    (3, 8)
    >>> ev = robots.step(np.full((3, 2), 0.1))
    >>> sorted(ev), robots.poses.shape
    (['collision', 'in_contact'], (3, 3))
    """

    def __init__(self, maze: BatchMaze, poses):
        if not isinstance(maze, BatchMaze):
            raise TypeError(f"maze must be a BatchMaze, got {type(maze).__name__}")
        self.maze = maze
        p0 = maze.check_poses(poses)
        self.B = p0.shape[0]
        self.xy = np.ascontiguousarray(p0[:, :2].T)  # (2, B)
        self.th = p0[:, 2].copy()
        self.v = np.zeros((2, self.B))  # velocity after the contact solve
        self.vb = np.zeros((2, self.B))  # overlap-correcting bias velocity
        self.w = np.zeros(self.B)
        self._cos, self._sin = np.cos(self.th), np.sin(self.th)
        self._cell = maze._cells(self.xy[0], self.xy[1])
        self.was_touching = np.zeros(self.B, dtype=bool)
        self.collisions = np.zeros(self.B, dtype=int)
        self.in_contact = np.zeros(self.B, dtype=bool)

    def __repr__(self) -> str:
        return f"MazeRobots(B={self.B}, walls={len(self.maze.walls)})"

    @property
    def poses(self) -> np.ndarray:
        """Current poses ``(x, y, theta)``, shape (B, 3)."""
        return np.concatenate([self.xy.T, self.th[:, None]], axis=1)

    def set_poses(self, poses, rows=None) -> None:
        """Put robots ``rows`` (default all) at ``poses`` ((n, 3) or (3,)), at rest.

        A perturbation between steps: the robots' velocities and bias velocities are zeroed
        (the first step from there moves them with the wheels' speed, as from a start). A pose
        that overlaps a wall or leaves the maze is refused with a ``ValueError`` and nothing
        moves. The contact counter is not changed: a robot put against a wall counts a
        collision at its next step, as one that drove there would.
        """
        rows = _rows(rows, self.B)
        p = np.asarray(poses, dtype=float)
        if p.shape not in ((3,), (rows.size, 3)):
            raise ValueError(f"poses must have shape (3,) or ({rows.size}, 3), got {p.shape}")
        p = self.maze.check_poses(np.broadcast_to(p, (rows.size, 3)))
        self.xy[:, rows] = p[:, :2].T
        self.th[rows] = p[:, 2]
        self.v[:, rows] = 0.0
        self.vb[:, rows] = 0.0
        self.w[rows] = 0.0
        self._cos, self._sin = np.cos(self.th), np.sin(self.th)
        self._cell = self.maze._cells(self.xy[0], self.xy[1])

    def sensors(self) -> np.ndarray:
        """Proximity readings in [0, 1], shape (B, n_sensors) (see ``MazeWorld.sensors``)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return self._read()

    def _read(self) -> np.ndarray:
        """``sensors()`` inside the caller's errstate: the transposed (S, B) readings, as
        ``BatchMaze.run`` hands them to its controller (the memory layout decides the
        rounding of a controller's products)."""
        return self.maze._sensors(self.xy, self._cos, self._sin, self._cell).T

    def step(self, wheels) -> dict:
        """Advance one time step with wheel speeds (B, 2) [m/s]; returns the events."""
        spec = self.maze.robot
        wheels = check_wheels(wheels, self.B, spec.max_speed)
        before = self.collisions.copy()
        with np.errstate(divide="ignore", invalid="ignore"):
            self._advance(wheels)
        return {"collision": self.collisions > before, "in_contact": self.in_contact.copy()}

    def _advance(self, wheels: np.ndarray) -> None:
        """One step of the twin (pymunk's order, see the module); call inside an errstate."""
        m = self.maze
        spec = m.robot
        dt, slop, beta = spec.dt, spec.collision_slop, spec.bias_coef
        half_b = 0.5 * spec.wheel_base
        # 1. positions: x += (v + v_bias) dt, theta += omega dt
        self.xy += (self.v + self.vb) * dt
        self.th += self.w * dt
        cos_th, sin_th = np.cos(self.th), np.sin(self.th)
        self._cos, self._sin = cos_th, sin_th
        # 2. contacts at the new positions
        cell = m._cells(self.xy[0], self.xy[1])
        self._cell = cell
        touch, nx, ny, overlap = m._contacts(self.xy, cell)
        # 3. velocity from the wheels: v = (v_l + v_r) / 2, omega = (v_r - v_l) / b
        speed = 0.5 * (wheels[:, 0] + wheels[:, 1])
        self.w = (wheels[:, 1] - wheels[:, 0]) / (2 * half_b)
        self.v = np.stack([speed * cos_th, speed * sin_th])
        self.vb = np.zeros((2, self.B))
        # 4. contact solve for the robots that touch a wall
        any_touch = touch.any(axis=0)
        self.collisions += any_touch & ~self.was_touching
        self.was_touching = any_touch
        self.in_contact = any_touch
        rows = np.flatnonzero(any_touch)
        if rows.size:
            m._solve(
                rows,
                touch=touch,
                nx=nx,
                ny=ny,
                overlap=overlap,
                v=self.v,
                vb=self.vb,
                target=beta * (overlap - slop) / dt,
            )


def _rows(rows, B: int) -> np.ndarray:
    """Robot indices (sorted, unique) from None (all), an index, indices or a bool mask."""
    if rows is None:
        return np.arange(B)
    r = np.asarray(rows)
    if r.dtype == bool:
        if r.shape != (B,):
            raise ValueError(f"rows as a mask must have shape ({B},), got {r.shape}")
        return np.flatnonzero(r)
    r = np.atleast_1d(r)
    if r.dtype.kind not in "iu" or r.ndim != 1:
        raise TypeError(f"rows must be None, indices or a bool mask of shape ({B},), got {rows!r}")
    if r.size and (r.min() < 0 or r.max() >= B):
        raise ValueError(f"rows must be robot indices in [0, {B}), got {r.tolist()}")
    if np.unique(r).size != r.size:
        raise ValueError(f"rows must not repeat a robot, got {r.tolist()}")
    return r


def _lcp2(b1, b2, c):
    """Impulses ``l >= 0`` along unit normals n1, n2 (``n1 . n2 = c``) that lift the normal
    components by at least ``b`` with complementarity: ``G l - b >= 0``, ``l . (G l - b) = 0``,
    ``G = [[1, c], [c, 1]]``. Returns ``(l1, l2)``, each shape (M,)."""
    # both active: G l = b
    det = 1.0 - c * c
    ok_det = det > 1e-12
    safe = np.where(ok_det, det, 1.0)
    l1_both, l2_both = (b1 - c * b2) / safe, (b2 - c * b1) / safe
    both = ok_det & (l1_both >= 0) & (l2_both >= 0)
    only1 = (b1 > 0) & (c * b1 >= b2)  # l1 = b1, and contact 2 is then satisfied
    only2 = (b2 > 0) & (c * b2 >= b1)
    l1 = np.where(only1, b1, np.where(only2, 0.0, np.where(both, l1_both, 0.0)))
    l2 = np.where(only1, 0.0, np.where(only2, b2, np.where(both, l2_both, 0.0)))
    return l1, l2


def run(
    controller: Callable,
    n_steps: int,
    poses,
    walls=None,
    robot: RobotSpec | None = None,
    sensor_noise: float = 0.0,
    rng: np.random.Generator | None = None,
    record: bool = True,
) -> dict:
    """Convenience wrapper: ``BatchMaze(walls, robot).run(controller, n_steps, poses, ...)``."""
    return BatchMaze(walls, robot).run(controller, n_steps, poses, sensor_noise, rng, record)
