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
4. projected Gauss–Seidel over the contacts (as pymunk's solver, frictionless, inelastic):
   the velocity component into a wall is removed, ``v -= min(0, v·n) n``, and the bias
   velocity is raised until ``v_bias·n = beta max(0, overlap - slop) / dt`` with pymunk's
   ``beta = 1 - collision_bias**dt``.

Sensor rays use the analytic ray–segment intersection (the same formula as Chipmunk's segment
query). To keep the cost per robot low, walls are looked up in a uniform grid: each cell lists
the walls that come within sensor reach of any point of the cell.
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

__all__ = ["BatchMaze", "run"]

_FAR = 1e9  # coordinates of the padding wall, out of every robot's reach


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


class BatchMaze:
    """The maze walls and robot, prepared for batched sensing and stepping.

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
        self.walls = w
        self.n_iterations = int(n_iterations)
        self._build_grid()

    def _build_grid(self) -> None:
        spec = self.robot
        reach = spec.radius + spec.sensor_range
        self.cell = reach
        lo = self.walls.reshape(-1, 2).min(0) - reach
        hi = self.walls.reshape(-1, 2).max(0) + reach
        self.origin = lo
        self.shape = np.maximum(np.ceil((hi - lo) / self.cell).astype(int), 1)
        nx, ny = self.shape
        wlo = self.walls.min(axis=1) - reach - 1e-9  # (W, 2) wall boxes grown by the reach
        whi = self.walls.max(axis=1) + reach + 1e-9
        cx0 = lo[0] + self.cell * np.arange(nx)
        cy0 = lo[1] + self.cell * np.arange(ny)
        # cell (i, j) overlaps the grown box of wall k
        ox = (cx0[:, None] <= whi[None, :, 0]) & (cx0[:, None] + self.cell >= wlo[None, :, 0])
        oy = (cy0[:, None] <= whi[None, :, 1]) & (cy0[:, None] + self.cell >= wlo[None, :, 1])
        near = ox[:, None, :] & oy[None, :, :]  # (nx, ny, W)
        K = max(int(near.sum(-1).max()), 1)
        pad = np.array([[_FAR, _FAR], [_FAR + 1.0, _FAR]])
        walls_pad = np.concatenate([self.walls, pad[None]], axis=0)
        idx = np.full((nx * ny, K), len(self.walls), dtype=np.intp)
        flat = near.reshape(nx * ny, -1)
        for c in range(nx * ny):  # one-off table, not a hot path
            k = np.flatnonzero(flat[c])
            idx[c, : k.size] = k
        self.K = K
        self._cand = idx
        # per-cell candidate wall coordinates: a (C, K) and edge e = b - a
        self._ax = walls_pad[idx, 0, 0]
        self._ay = walls_pad[idx, 0, 1]
        self._ex = walls_pad[idx, 1, 0] - self._ax
        self._ey = walls_pad[idx, 1, 1] - self._ay
        self._elen2 = self._ex**2 + self._ey**2

    def _cells(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        i = np.clip(((x - self.origin[0]) / self.cell).astype(np.intp), 0, self.shape[0] - 1)
        j = np.clip(((y - self.origin[1]) / self.cell).astype(np.intp), 0, self.shape[1] - 1)
        return i * self.shape[1] + j

    def sensors(self, poses) -> np.ndarray:
        """Proximity readings, shape (B, n_sensors), for poses (B, 3); see ``MazeWorld.sensors``."""
        p = np.asarray(poses, dtype=float)
        return self._sensors(p[:, 0], p[:, 1], p[:, 2])

    def _sensors(self, x, y, th) -> np.ndarray:
        spec = self.robot
        R, L = spec.radius, spec.sensor_range
        c = self._cells(x, y)
        ax, ay = self._ax[c][:, None, :], self._ay[c][:, None, :]  # (B, 1, K)
        ex, ey = self._ex[c][:, None, :], self._ey[c][:, None, :]
        ang = th[:, None] + spec.sensor_angles  # (B, S)
        ux, uy = np.cos(ang), np.sin(ang)
        ox = (x[:, None] + R * ux)[..., None]  # ray origin on the rim, (B, S, 1)
        oy = (y[:, None] + R * uy)[..., None]
        dx = (L * ux)[..., None]  # ray vector (range L)
        dy = (L * uy)[..., None]
        # o + t d = a + s e  ->  t = (a - o) x e / (d x e),  s = (a - o) x d / (d x e)
        den = _cross(dx, dy, ex, ey)
        aox, aoy = ax - ox, ay - oy
        with np.errstate(divide="ignore", invalid="ignore"):
            t = _cross(aox, aoy, ex, ey) / den
            s = _cross(aox, aoy, dx, dy) / den
        hit = (t > 0.0) & (t < 1.0) & (s >= 0.0) & (s <= 1.0) & (den != 0.0)
        t = np.where(hit, t, 1.0).min(axis=-1)
        return 1.0 - t

    def _contacts(self, x, y):
        """Contact normals (wall → centre) and overlaps with candidate walls, shape (B, K)."""
        R = self.robot.radius
        c = self._cells(x, y)
        ax, ay, ex, ey = self._ax[c], self._ay[c], self._ex[c], self._ey[c]
        px, py = x[:, None] - ax, y[:, None] - ay
        s = np.clip((px * ex + py * ey) / self._elen2[c], 0.0, 1.0)
        # delta from the centre to the closest wall point
        qx = ax + s * ex - x[:, None]
        qy = ay + s * ey - y[:, None]
        d2 = qx * qx + qy * qy
        touch = d2 < R * R
        dist = np.sqrt(d2)
        with np.errstate(divide="ignore", invalid="ignore"):
            nx, ny = -qx / dist, -qy / dist
        return touch, nx, ny, R - dist

    def check_poses(self, poses) -> np.ndarray:
        return check_poses(poses, self.walls, self.robot.radius, self.maze)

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
            Keep the sensors and wheel speeds of every step (``False`` keeps only poses).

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
        p0 = self.check_poses(poses)
        B, S = p0.shape[0], spec.n_sensors
        dt, slop, beta = spec.dt, spec.collision_slop, spec.bias_coef
        x, y, th = p0[:, 0].copy(), p0[:, 1].copy(), p0[:, 2].copy()
        vx, vy, w = np.zeros(B), np.zeros(B), np.zeros(B)
        bx, by = np.zeros(B), np.zeros(B)
        was_touching = np.zeros(B, dtype=bool)
        collisions = np.zeros(B, dtype=int)
        out_p = np.empty((n_steps + 1, B, 3))
        out_s = np.empty((n_steps, B, S)) if record else None
        out_w = np.empty((n_steps, B, 2)) if record else None
        out_c = np.empty((n_steps, B), dtype=bool)
        out_p[0] = p0
        for t in range(n_steps):
            s = self._sensors(x, y, th)
            if sensor_noise > 0:
                s = s + sensor_noise * rng.standard_normal(s.shape)
            wheels = check_wheels(controller(s), B, spec.max_speed)
            if record:
                out_s[t] = s
                out_w[t] = wheels
            # 1. positions: x += (v + v_bias) dt, theta += omega dt
            x += (vx + bx) * dt
            y += (vy + by) * dt
            th += w * dt
            # 2. contacts at the new positions
            touch, nx, ny, overlap = self._contacts(x, y)
            # 3. velocity from the wheels (differential drive)
            vx, vy, w = spec.body_velocity(th, wheels)
            bx, by = np.zeros(B), np.zeros(B)
            # 4. projected Gauss-Seidel over the contacts of the robots that touch a wall
            any_touch = touch.any(axis=1)
            collisions += any_touch & ~was_touching
            was_touching = any_touch
            out_c[t] = any_touch
            rows = np.flatnonzero(any_touch)
            if rows.size:
                vx, vy, bx, by = self._solve(
                    rows, touch, nx, ny, overlap, vx, vy, bx, by, beta, slop, dt
                )
            out_p[t + 1, :, 0] = x
            out_p[t + 1, :, 1] = y
            out_p[t + 1, :, 2] = th
        return {
            "poses": out_p,
            "sensors": out_s,
            "wheels": out_w,
            "collisions": collisions,
            "in_contact": out_c,
        }

    def _solve(self, rows, touch, nx, ny, overlap, vx, vy, bx, by, beta, slop, dt):
        """Projected Gauss–Seidel (pymunk's contact solver) for the robots ``rows``."""
        tr = touch[rows]
        n_c = tr.sum(axis=1)
        m = int(n_c.max())
        # pack each robot's contacts into slots 0..n_c-1, in wall order
        order = np.argsort(~tr, axis=1, kind="stable")[:, :m]
        valid = np.take_along_axis(tr, order, 1)
        cnx = np.take_along_axis(nx[rows], order, 1)
        cny = np.take_along_axis(ny[rows], order, 1)
        # target bias velocity along n: beta max(0, overlap - slop) / dt
        target = beta * np.maximum(0.0, np.take_along_axis(overlap[rows], order, 1) - slop) / dt
        target = np.where(valid, target, 0.0)
        cnx = np.where(valid, cnx, 0.0)
        cny = np.where(valid, cny, 0.0)
        ux, uy = vx[rows].copy(), vy[rows].copy()
        qx, qy = bx[rows].copy(), by[rows].copy()
        jn = np.zeros_like(target)  # accumulated normal impulse (per unit mass), >= 0
        jb = np.zeros_like(target)  # accumulated bias impulse, >= 0
        n_iter = 1 if m == 1 else self.n_iterations
        for _ in range(n_iter):
            for k in range(m):
                nk_x, nk_y = cnx[:, k], cny[:, k]
                # bias impulse: raise v_bias . n to the target
                new = np.maximum(jb[:, k] + target[:, k] - (qx * nk_x + qy * nk_y), 0.0)
                d = new - jb[:, k]
                jb[:, k] = new
                qx += d * nk_x
                qy += d * nk_y
                # normal impulse: no velocity into the wall
                new = np.maximum(jn[:, k] - (ux * nk_x + uy * nk_y), 0.0)
                d = new - jn[:, k]
                jn[:, k] = new
                ux += d * nk_x
                uy += d * nk_y
        vx, vy, bx, by = vx.copy(), vy.copy(), bx.copy(), by.copy()
        vx[rows], vy[rows], bx[rows], by[rows] = ux, uy, qx, qy
        return vx, vy, bx, by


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
