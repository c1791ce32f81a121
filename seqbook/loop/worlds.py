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
``MazeRobots`` (twin)     :class:`MazeEnv`      8 proximity         2 wheel speeds [m/s]
========================  ===================  ==================  ===========================
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from seqbook.robots import humanoid as hum
from seqbook.robots.mobile import MazeWorld
from seqbook.robots.mobile_batch import BatchMaze, MazeRobots
from seqbook.robots.mobile_objects import OBSERVATION_NAMES, ObjectsWorld

__all__ = [
    "Env",
    "HumanoidEnv",
    "MazeEnv",
    "ObjectsEnv",
    "as_env",
    "batch_of",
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
    ),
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
class MazeEnv(Env):
    """B robots in the maze: the pymunk :class:`~seqbook.robots.mobile.MazeWorld` or the numpy
    twin (:class:`~seqbook.robots.mobile_batch.BatchMaze` and its step-wise
    :class:`~seqbook.robots.mobile_batch.MazeRobots`).

    Parameters
    ----------
    world : MazeWorld, MazeRobots or BatchMaze
        A ``MazeWorld`` or ``MazeRobots`` is stepped from its current state. A ``BatchMaze``
        holds only walls and robot, so it takes ``poses`` and the env's ``world`` becomes
        ``BatchMaze.robots(poses)``.
    poses : ndarray, shape (B, 3), optional
        Initial poses ``(x, y, theta)`` for a ``BatchMaze`` (default: the maze's home pose, one
        robot).

    Notes
    -----
    The sensation is the 8 proximity readings (B, 8) in [0, 1]; the command the wheel speeds
    (B, 2) [m/s] (checked against ``max_speed``). Events: ``collision`` (onset of a wall
    contact in this step) and ``in_contact``. Snapshots: ``pose`` (B, 3). The summary holds
    ``collisions`` (B,) of the episode and, when the walls are a
    :class:`~seqbook.robots.mobile.Maze`, ``goal`` (the first goal area entered, a list of B
    names or None), computed by the runner from the recorded poses.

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
            world = world.robots(poses)
        elif poses is not None:
            raise ValueError(
                f"poses are for a BatchMaze; a {type(world).__name__} already has its robots"
            )
        if isinstance(world, MazeRobots):
            self.B = world.B
            self.robot = world.maze.robot
            self.maze = world.maze.maze
            self._pymunk = False
        elif isinstance(world, MazeWorld):
            self.B = world.n_robots
            self.robot = world.robot
            self.maze = world.maze
            self._pymunk = True
        else:
            raise TypeError(
                f"world must be a MazeWorld, MazeRobots or BatchMaze, got {type(world).__name__}"
            )
        self.world = world
        self.n_sense = self.robot.n_sensors
        self.n_command = 2
        self.sense_names = tuple(f"proximity[{k}]" for k in range(self.n_sense))
        self.sense_groups = {"proximity": np.arange(self.n_sense)}
        self._collisions0 = self.world.collisions.copy()

    @property
    def poses(self) -> np.ndarray:
        """Current poses, shape (B, 3)."""
        return self.world.poses

    def set_poses(self, poses, rows=None) -> None:
        """Put robots ``rows`` (default all) at ``poses``, at rest (the world's ``set_poses``;
        a pose that overlaps a wall is refused with a ``ValueError``)."""
        self.world.set_poses(poses, rows)

    def sense(self) -> np.ndarray:
        return self.world.sensors()

    def step(self, command: np.ndarray) -> dict:
        if not self._pymunk:
            return self.world.step(command)
        before = self.world.collisions.copy()
        self.world.step(command)
        return {"collision": self.world.collisions > before, "in_contact": self.world.in_contact}

    def snapshot(self) -> dict:
        return {"pose": self.poses}

    def summary(self) -> dict:
        return {"collisions": self.world.collisions - self._collisions0}


# ---------------------------------------------------------------------------------------------
def as_env(world, **kwargs) -> Env:
    """The env of ``world`` (an :class:`Env` is returned as it is).

    Parameters
    ----------
    world : Env, HumanoidWorld, ObjectsWorld, MazeWorld, MazeRobots or BatchMaze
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
        MazeRobots: MazeEnv,
        BatchMaze: MazeEnv,
    }
    for kind, make in makers.items():
        if isinstance(world, kind):
            return make(world, **kwargs)
    raise TypeError(
        f"world must be an Env, HumanoidWorld, ObjectsWorld, MazeWorld, MazeRobots or BatchMaze, got "
        f"{type(world).__name__}"
    )
