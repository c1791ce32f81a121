"""The worlds as the loop sees them: one small adapter ("env") per robot world.

The runner (:func:`seqbook.loop.run`) talks to every world through the same five members, so
that one loop serves the humanoid, the objects scene and the maze:

``B``
    number of robots stepped together (the world's batch);
``sense() -> ndarray (B, n_sense)``
    what the robot senses now;
``step(command (B, n_command)) -> dict[str, ndarray (B,)]``
    one control step; returns this step's events (contacts, grasps, collisions, ...);
``snapshot() -> dict[str, ndarray (B, ...)]``
    the world's physical state now (for judging and plotting, never a sensation);
``summary() -> dict``
    the world's own judgement at the end of an episode.

``world`` is the wrapped robot world itself (what a scripted tutor reads). An env never knows
a network; the agent adapters of :mod:`seqbook.loop.agents` map sensations to model inputs and
model outputs to commands.

========================  ===================  ==================  ===========================
world                     env                  sensation           command
========================  ===================  ==================  ===========================
``HumanoidWorld``         :class:`HumanoidEnv`  10 scaled joints    8 arm joint targets [rad]
                                               (or 11: ball + arm)
``ObjectsWorld``          :class:`ObjectsEnv`   26 observations     (v_left, v_right, arm rate)
``MazeWorld`` (pymunk)    :class:`MazeEnv`      8 proximity         2 wheel speeds [m/s]
``BatchMaze`` (twin)      :class:`MazeEnv`      8 proximity         2 wheel speeds [m/s]
========================  ===================  ==================  ===========================
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from seqbook.robots import humanoid as hum
from seqbook.robots.mobile import MazeWorld, check_poses
from seqbook.robots.mobile_batch import BatchMaze
from seqbook.robots.mobile_objects import OBSERVATION_NAMES, ObjectsWorld

__all__ = [
    "Env",
    "HumanoidEnv",
    "MazeEnv",
    "ObjectsEnv",
    "as_env",
    "batch_of",
    "TwinRobots",
]


class Env:
    """Base class of the world adapters (see the module docstring for the members).

    Subclasses set ``world``, ``B``, ``n_sense``, ``n_command``, ``sense_names`` (or None),
    ``sense_groups`` (named index arrays into the sensation) and ``command_name``.
    """

    world: object
    B: int
    n_sense: int
    n_command: int
    sense_names: tuple | None = None
    sense_groups: dict = {}
    command_name: str = "command"
    event_names: tuple = ()

    def sense(self) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def step(self, command: np.ndarray) -> dict:  # pragma: no cover - abstract
        raise NotImplementedError

    def snapshot(self) -> dict:
        return {}

    def summary(self) -> dict:
        return {}

    def check_command(self, command, who: str = "the agent") -> np.ndarray:
        """``command`` as a float array of shape (B, n_command), else a ``ValueError``.

        Parameters
        ----------
        command : array_like
        who : str
            Who produced it (named in the message).
        """
        try:
            c = np.asarray(command, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(
                f"{who} returned a {type(command).__name__}; {type(self).__name__} expects "
                f"{self.command_name} as an array of shape ({self.B}, {self.n_command})"
            ) from None
        if c.shape != (self.B, self.n_command):
            raise ValueError(
                f"{who} returned a command of shape {c.shape}; {type(self).__name__} expects "
                f"{self.command_name} of shape (B={self.B}, {self.n_command})"
            )
        if not np.all(np.isfinite(c)):
            row = int(np.argwhere(~np.isfinite(c))[0, 0])
            raise ValueError(f"{who} returned a non-finite command (row {row}: {c[row]})")
        return c

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(B={self.B}, sense {self.n_sense}, "
            f"{self.command_name} {self.n_command})"
        )


def batch_of(world) -> int:
    """Number of robots stepped together in ``world`` (an env or a robot world)."""
    if isinstance(world, Env):
        return world.B
    if isinstance(world, hum.HumanoidWorld):
        return world.B
    if isinstance(world, MazeWorld):
        return world.n_robots
    if isinstance(world, TwinRobots):
        return world.B
    if isinstance(world, ObjectsWorld):
        return 1
    B = getattr(world, "B", None)
    if isinstance(B, (int, np.integer)) and not isinstance(B, bool):
        return int(B)
    raise TypeError(
        f"cannot tell the batch size of a {type(world).__name__}: expected an Env, HumanoidWorld, "
        "ObjectsWorld, MazeWorld or a world with an integer attribute B"
    )


# ---------------------------------------------------------------------------------------------
# humanoid
# ---------------------------------------------------------------------------------------------
_BALL_NAMES = ("ball_x", "ball_y", "ball_z")
_SENSES = {
    # name: (function of the world, names)
    "joints": (lambda w: w.sense(), hum.JOINT_NAMES),
    "ball": (
        lambda w: np.concatenate([w.sense_ball(), w.sense()[:, 2:]], axis=1),
        _BALL_NAMES + hum.ARM_JOINT_NAMES,
    ),  # fmt: skip
}


class HumanoidEnv(Env):
    """The humanoid at its table (:class:`seqbook.robots.humanoid.HumanoidWorld`), batched.

    Parameters
    ----------
    world : HumanoidWorld
        Stepped from its current state (build a fresh world, or ``reset`` it, per episode).
    sense : {"joints", "ball"} or callable
        ``"joints"`` (default): ``world.sense()``, the 10 scaled joints of Tani et al. (2008):
        head pan and tilt (vision: the head tracks the object) and 8 arm joints, in [0, 1].
        ``"ball"``: the 11 numbers of the ball play of Tani (2014, §III-A): the ball position
        scaled by ``world.ball_scale()`` and the 8 scaled arm joints. A callable
        ``sense(world) -> (B, n)`` gives any other sensation.

    Notes
    -----
    The command is the arm joint target (B, 8) [rad] of the world's position controller; a
    target outside ``ARM_LIMITS`` is refused by the world with the joint named. Events are the
    world's (``touch_left``, ``touch_right``, ``clap``, ``grasp``, ``release``, ``land``,
    ``cross``, ``held``); snapshots hold ``q``, ``head``, ``hands``, ``obj_pos``, ``obj_vel``
    and ``held``; the summary is ``world.state()`` (with the event counts ``n_<event>``).

    Examples
    --------
    >>> from seqbook.robots.humanoid import HumanoidWorld
    >>> env = HumanoidEnv(HumanoidWorld(2))
    >>> env
    HumanoidEnv(B=2, sense 10, arm joint targets 8)
    >>> env.sense().shape, sorted(env.sense_groups)
    ((2, 10), ['arm', 'vision'])
    """

    command_name = "arm joint targets"
    event_names = hum.EVENTS + ("held",)

    def __init__(self, world, sense="joints"):
        if not isinstance(world, hum.HumanoidWorld):
            raise TypeError(f"world must be a HumanoidWorld, got {type(world).__name__}")
        self.world = world
        self.B = world.B
        self.n_command = 8
        if callable(sense):
            self._sense = sense
            s = np.asarray(sense(world), dtype=float)
            if s.ndim != 2 or s.shape[0] != self.B:
                raise ValueError(
                    f"sense(world) must return shape ({self.B}, n_sense), got {s.shape}"
                )
            self.sense_names = None
            self.sense_groups = {}
        elif sense in _SENSES:
            self._sense, self.sense_names = _SENSES[sense]
            n = len(self.sense_names)
            head = 2 if sense == "joints" else 3
            self.sense_groups = {
                ("vision" if sense == "joints" else "ball"): np.arange(head),
                "arm": np.arange(head, n),
            }
        else:
            raise ValueError(f"sense must be 'joints', 'ball' or a callable, got {sense!r}")
        self.sense_kind = sense if isinstance(sense, str) else "custom"
        self.n_sense = int(np.shape(self._sense(world))[1])

    def sense(self) -> np.ndarray:
        return np.asarray(self._sense(self.world), dtype=float)

    def step(self, command: np.ndarray) -> dict:
        return self.world.step(command)

    def snapshot(self) -> dict:
        w = self.world
        return {
            "q": w.q.copy(),
            "head": w.head.copy(),
            "hands": w.hands.copy(),
            "obj_pos": w.obj_pos.copy(),
            "obj_vel": w.obj_vel.copy(),
            "held": w.held.copy(),
        }

    def summary(self) -> dict:
        return self.world.state()


# ---------------------------------------------------------------------------------------------
# objects scene
# ---------------------------------------------------------------------------------------------
class ObjectsEnv(Env):
    """The objects scene of Tani (2014, §III-B) (:class:`~seqbook.robots.mobile_objects.ObjectsWorld`).

    One robot per pymunk space, so ``B = 1``: the sensation is ``world.observe()[None]`` (1, 26)
    and the command ``(v_left, v_right, arm_rate)`` of shape (1, 3). Snapshots hold ``pose``
    (1, 3), ``arm_angle`` (1,), ``objects`` (1, 3, 2) and ``pointing`` (1,) (the object index
    the arm points at, -1 for none); per-step events ``body_contact`` (1, 3) (ever touched
    so far); the summary is ``world.events()`` (``pointed``, ``pushed``, ``struck``, ...).

    Examples
    --------
    >>> env = ObjectsEnv(ObjectsWorld())
    >>> env.sense().shape, env.n_command
    ((1, 26), 3)
    """

    command_name = "(v_left, v_right, arm_rate)"
    event_names = ("body_contact",)

    def __init__(self, world):
        if not isinstance(world, ObjectsWorld):
            raise TypeError(f"world must be an ObjectsWorld, got {type(world).__name__}")
        self.world = world
        self.B = 1
        self.n_sense = len(OBSERVATION_NAMES)
        self.n_command = 3
        self.sense_names = OBSERVATION_NAMES
        self.sense_groups = {
            "vision": np.arange(21),
            "torque": np.arange(21, 23),
            "wheels": np.arange(23, 25),
            "arm": np.arange(25, 26),
        }

    def sense(self) -> np.ndarray:
        return self.world.observe()[None]

    def step(self, command: np.ndarray) -> dict:
        self.world.step(command[0])
        return {"body_contact": self.world.body_contact.copy()[None]}

    def snapshot(self) -> dict:
        w = self.world
        return {
            "pose": w.pose[None],
            "arm_angle": np.array([w.arm_angle]),
            "objects": w.object_positions[None],
            "pointing": np.array([w.pointing_at()]),
        }

    def summary(self) -> dict:
        return self.world.events()


# ---------------------------------------------------------------------------------------------
# maze
# ---------------------------------------------------------------------------------------------
class TwinRobots:
    """B robots in a :class:`BatchMaze`, stepped one step at a time (the world a
    :class:`MazeEnv` of the numpy twin hands to agents and perturbations).

    ``BatchMaze.run`` keeps the robots' state in local variables for its whole loop; this class
    holds the same variables between steps and advances them with the twin's own sensing,
    contact and solver methods in the order of ``BatchMaze.run`` (``tests/test_loop.py`` keeps
    the two bit-identical).

    Attributes
    ----------
    maze : BatchMaze
    B : int
    poses : ndarray, shape (B, 3)
    collisions : ndarray of int, shape (B,)
        Onsets of wall contact so far.
    in_contact : ndarray of bool, shape (B,)
    """

    def __init__(self, maze: BatchMaze, poses):
        self.maze = maze
        p0 = maze.check_poses(poses)
        self.B = p0.shape[0]
        self.xy = np.ascontiguousarray(p0[:, :2].T)  # (2, B)
        self.th = p0[:, 2].copy()
        self.v = np.zeros((2, self.B))
        self.vb = np.zeros((2, self.B))
        self.w = np.zeros(self.B)
        self.was_touching = np.zeros(self.B, dtype=bool)
        self.collisions = np.zeros(self.B, dtype=int)
        self.in_contact = np.zeros(self.B, dtype=bool)

    @property
    def poses(self) -> np.ndarray:
        return np.concatenate([self.xy.T, self.th[:, None]], axis=1)

    def set_poses(self, poses, rows=None) -> None:
        """Move robots ``rows`` (default all) to ``poses``; their velocities are zeroed."""
        rows = np.arange(self.B) if rows is None else np.asarray(rows, dtype=int).reshape(-1)
        p = self.maze.check_poses(np.broadcast_to(np.asarray(poses, float), (rows.size, 3)))
        self.xy[:, rows] = p[:, :2].T
        self.th[rows] = p[:, 2]
        self.v[:, rows] = 0.0
        self.vb[:, rows] = 0.0
        self.w[rows] = 0.0

    def sensors(self) -> np.ndarray:
        m = self.maze
        with np.errstate(divide="ignore", invalid="ignore"):
            c = m._cells(self.xy[0], self.xy[1])
            # the transposed (n_sensors, B) array, as BatchMaze.run hands it to its controller
            # (the memory layout decides the rounding of the controller's products)
            return m._sensors(self.xy, np.cos(self.th), np.sin(self.th), c).T

    def step(self, wheels: np.ndarray) -> None:
        m = self.maze
        spec = m.robot
        dt, slop, beta = spec.dt, spec.collision_slop, spec.bias_coef
        half_b = 0.5 * spec.wheel_base
        with np.errstate(divide="ignore", invalid="ignore"):
            # the body of BatchMaze.run, one step
            self.xy += (self.v + self.vb) * dt
            self.th += self.w * dt
            cos_th, sin_th = np.cos(self.th), np.sin(self.th)
            cell = m._cells(self.xy[0], self.xy[1])
            touch, nx, ny, overlap = m._contacts(self.xy, cell)
            speed = 0.5 * (wheels[:, 0] + wheels[:, 1])
            self.w = (wheels[:, 1] - wheels[:, 0]) / (2 * half_b)
            self.v = np.stack([speed * cos_th, speed * sin_th])
            self.vb = np.zeros((2, self.B))
            any_touch = touch.any(axis=0)
            self.collisions += any_touch & ~self.was_touching
            self.was_touching = any_touch
            self.in_contact = any_touch
            rows = np.flatnonzero(any_touch)
            if rows.size:
                m._solve(
                    rows, touch, nx, ny, overlap, self.v, self.vb, beta * (overlap - slop) / dt
                )


class MazeEnv(Env):
    """B robots in the maze: the pymunk :class:`~seqbook.robots.mobile.MazeWorld` or the numpy
    twin :class:`~seqbook.robots.mobile_batch.BatchMaze`.

    Parameters
    ----------
    world : MazeWorld or BatchMaze
        A ``MazeWorld`` is stepped from its current state. A ``BatchMaze`` holds only walls and
        robot, so it needs ``poses``; the env's ``world`` is then a :class:`TwinRobots`.
    poses : ndarray, shape (B, 3), optional
        Initial poses ``(x, y, theta)`` for a ``BatchMaze`` (default: the maze's home pose, one
        robot).

    Notes
    -----
    The sensation is the 8 proximity readings (B, 8) in [0, 1]; the command the wheel speeds
    (B, 2) [m/s] (checked against ``max_speed``). Events: ``collision`` (onset of a wall
    contact in this step) and ``in_contact``. Snapshots: ``pose`` (B, 3). The summary holds
    ``collisions`` (B,) and, when the maze is a :class:`~seqbook.robots.mobile.Maze`, ``goal``
    (the first goal area entered, a list of B names or None) computed from the recorded poses
    by the runner.

    Examples
    --------
    >>> env = MazeEnv(BatchMaze(), poses=None)
    >>> env.sense().shape, env.n_command
    ((1, 8), 2)
    """

    command_name = "wheel speeds"
    event_names = ("collision", "in_contact")

    def __init__(self, world, poses=None):
        if isinstance(world, BatchMaze):
            if poses is None:
                if world.maze is None:
                    raise ValueError("a BatchMaze built from bare walls needs poses (B, 3)")
                poses = world.maze.home[None]
            self._twin = TwinRobots(world, poses)
            self.world = self._twin
            self.B = self._twin.B
            self.robot = world.robot
            self.maze = world.maze
        elif isinstance(world, MazeWorld):
            if poses is not None:
                raise ValueError("poses are for a BatchMaze; a MazeWorld already has its robots")
            self._twin = None
            self.world = world
            self.B = world.n_robots
            self.robot = world.robot
            self.maze = world.maze
        else:
            raise TypeError(f"world must be a MazeWorld or a BatchMaze, got {type(world).__name__}")
        self.n_sense = self.robot.n_sensors
        self.n_command = 2
        self.sense_names = tuple(f"proximity[{k}]" for k in range(self.n_sense))
        self.sense_groups = {"proximity": np.arange(self.n_sense)}
        self._collisions0 = self._collisions().copy()

    def _collisions(self) -> np.ndarray:
        return self._twin.collisions if self._twin is not None else self.world.collisions

    @property
    def poses(self) -> np.ndarray:
        """Current poses, shape (B, 3)."""
        return self._twin.poses if self._twin is not None else self.world.poses

    def set_poses(self, poses, rows=None) -> None:
        """Put robots ``rows`` (default all) at ``poses`` (B_rows, 3) or (3,), at rest.

        Works on the twin; a pymunk ``MazeWorld`` moves its bodies and zeroes their velocity.
        A pose that overlaps a wall is refused (``ValueError``).
        """
        if self._twin is not None:
            self._twin.set_poses(poses, rows)
            return
        rows = np.arange(self.B) if rows is None else np.asarray(rows, dtype=int).reshape(-1)
        p = np.broadcast_to(np.asarray(poses, dtype=float), (rows.size, 3))
        p = check_poses(p, self.world.walls, self.robot.radius, self.world.maze)
        for i, (x, y, th) in zip(rows, p):
            b = self.world.bodies[int(i)]
            b.position, b.angle = (float(x), float(y)), float(th)
            b.velocity, b.angular_velocity = (0.0, 0.0), 0.0
            self.world.space.reindex_shapes_for_body(b)

    def sense(self) -> np.ndarray:
        return self._twin.sensors() if self._twin is not None else self.world.sensors()

    def step(self, command: np.ndarray) -> dict:
        from seqbook.robots.mobile import check_wheels

        wheels = check_wheels(command, self.B, self.robot.max_speed)
        before = self._collisions().copy()
        if self._twin is not None:
            self._twin.step(wheels)
            contact = self._twin.in_contact.copy()
        else:
            self.world.step(wheels)
            contact = self.world.in_contact.copy()
        return {"collision": self._collisions() > before, "in_contact": contact}

    def snapshot(self) -> dict:
        return {"pose": self.poses}

    def summary(self) -> dict:
        return {"collisions": self._collisions() - self._collisions0}


# ---------------------------------------------------------------------------------------------
def as_env(world, **kwargs) -> Env:
    """The env of ``world`` (an :class:`Env` is returned as it is).

    Parameters
    ----------
    world : Env, HumanoidWorld, ObjectsWorld, MazeWorld or BatchMaze
    **kwargs
        Passed to the env (e.g. ``sense="ball"`` for the humanoid, ``poses`` for a BatchMaze).
    """
    if isinstance(world, Env):
        if kwargs:
            raise ValueError(f"options {sorted(kwargs)} are for a bare world, not an Env")
        return world
    makers: dict[type, Callable] = {
        hum.HumanoidWorld: HumanoidEnv,
        ObjectsWorld: ObjectsEnv,
        MazeWorld: MazeEnv,
        BatchMaze: MazeEnv,
    }
    for kind, make in makers.items():
        if isinstance(world, kind):
            return make(world, **kwargs)
    raise TypeError(
        f"world must be an Env, HumanoidWorld, ObjectsWorld, MazeWorld or BatchMaze, got "
        f"{type(world).__name__}"
    )
