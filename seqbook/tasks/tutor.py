"""A scripted tutor for the humanoid: demonstrations from Cartesian hand waypoints.

The papers teach the robot by guiding its arms (Tani, Nishimoto & Paine 2008, §4-5; Tani 2014,
§III) and record the head angles and arm encoders while the robot acts on the object. Here a
scripted tutor plays the human's part:

1. a task is a chain of named *primitives* (``approach``, ``grasp``, ``lift``, ``move_left``,
   ``release``, ``home``, ``touch_left``, ``clap``, ``roll_left``, ...); each primitive is one or
   a few *segments*;
2. when a segment starts, the tutor looks at the world (where the object is now, whether it
   is held) and sets the segment's end point, and possibly one via-point, for both hands;
3. within the segment the hands follow the minimum-jerk path through
   start → via → end (``seqbook.tasks.minjerk``; the via-point is passed half-way in time;
   without one the via-point is the mid-point, which gives the straight rest-to-rest profile);
4. each step the hand targets go through the damped-least-squares inverse kinematics
   (warm-started from the previous step) and the joint targets drive ``HumanoidWorld.step``,
   so grasping, lifting, touching and rolling happen in the simulation and are judged there.

Natural variation comes from an ``rng``: the object position (a normal jitter around the
requested position), the duration of every segment (a relative jitter) and small waypoint
noise (common to both hands, plus a smaller independent part). Labels of which primitive each
step belongs to are returned for analysis only; they are never meant as a network input.

Every demonstration of a batch runs in the same vectorised world (one Python loop over time);
shorter demonstrations hold their last posture and are masked out.

The parts: ``primitive`` and ``PRIMITIVES`` (a registry, one definition per primitive),
``TASKS`` (the papers' tasks as primitive chains), ``plan_demonstrations`` (the variation,
drawn first), ``TutorPolicy`` (the tutor as a step-wise agent: ``reset(world)``,
``act(t, sensation)`` → arm joint targets), ``run_tutor`` / ``demonstrations`` (run and
record), ``run_joint_targets`` (replay). Named object positions are in
``seqbook.tasks.positions``.

Examples
--------
>>> from seqbook.config import rng
>>> from seqbook.tasks import tutor
>>> tutor.TASKS["lift"]
['approach', 'grasp', 'lift']
>>> d = tutor.demonstrations("touch_both", 2, rng(1))
>>> d.final["n_grasp"].tolist(), d.final["n_release"].tolist()  # judged in the world
([1, 1], [1, 1])
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields

import numpy as np

from seqbook._checks import check_generator, check_int, check_nonnegative
from seqbook.robots import humanoid as hum
from seqbook.tasks.minjerk import MinJerkSpline

__all__ = [
    "DemoPlan",
    "Demos",
    "Primitive",
    "PRIMITIVES",
    "Segment",
    "TASKS",
    "demonstrate",
    "PrimitiveSpec",
    "TutorPolicy",
    "demonstrations",
    "plan_demonstrations",
    "primitive",
    "run_joint_targets",
    "run_tutor",
]

SQUEEZE = 0.003  # m, how far the tutor presses the hands into the object's sides
PRE_GAP = 0.03  # m, gap between hand and object before grasping
HOVER_UP = 0.04  # m, height above the object's top at which a hand waits before a touch
EDGE_CLEAR = 0.05  # m, height above the table of the via-point that clears the table edge
BALL_WAIT = 0.11  # m, distance of the waiting hands from the centre line in ball play


# ---------------------------------------------------------------------------------------------
# primitives
# ---------------------------------------------------------------------------------------------
@dataclass
class Context:
    """What a segment sees when it starts (all arrays over the batch B).

    Attributes
    ----------
    world : HumanoidWorld
    cmd : ndarray, shape (B, 2, 3)
        The current Cartesian hand command (end of the previous segment) [m].
    """

    world: hum.HumanoidWorld
    cmd: np.ndarray

    @property
    def obj(self) -> np.ndarray:
        """Object centre now, shape (B, 3)."""
        return self.world.obj_pos


Maker = Callable[[Context], tuple]


@dataclass(frozen=True)
class Segment:
    """One minimum-jerk movement of both hands.

    Attributes
    ----------
    make : callable
        ``make(ctx) -> (via, end)``, each of shape (B, 2, 3) (``via`` may be None).
    duration : float
        Nominal duration [s].
    joint_end : ndarray, shape (8,), optional
        If given, the segment runs in joint space: minimum jerk from the current joints
        through the inverse kinematics of the via-point to exactly these joints (``home``).
    exact : bool
        If True the duration and the waypoints get no variation (a strike of the ball: its
        speed and direction decide whether the ball arrives at the other hand).
    """

    make: Maker
    duration: float
    joint_end: np.ndarray | None = None
    exact: bool = False


@dataclass(frozen=True)
class Primitive:
    """A named behaviour primitive: a sequence of segments."""

    name: str
    segments: tuple[Segment, ...]


def _grip(world: hum.HumanoidWorld) -> float:
    """Lateral distance of a grasping hand's centre from the object centre [m]."""
    return world.half_extent[1] + world.p.hand_radius - SQUEEZE


def _pair(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    return np.stack([left, right], axis=1)


def _sides(centre: np.ndarray, dy) -> np.ndarray:
    """Left and right hand at ``centre ± (0, dy, 0)``, shape (B, 2, 3)."""
    off = np.zeros_like(centre)
    off[:, 1] = dy
    return _pair(centre + off, centre - off)


def _edge_via(ctx: Context, end: np.ndarray) -> np.ndarray | None:
    """A via-point above the table's front edge for hands that start below the table top."""
    p = ctx.world.p
    low = ctx.cmd[..., 2] < p.table_z + 0.03  # (B, 2)
    if not low.any():
        return None
    via = end.copy()
    via[..., 0] = p.table_x[0] - p.hand_radius
    via[..., 1] = 0.5 * (ctx.cmd[..., 1] + end[..., 1])
    via[..., 2] = p.table_z + EDGE_CLEAR
    mid = 0.5 * (ctx.cmd + end)
    return np.where(low.any(axis=1)[:, None, None], via, mid)


def _approach(ctx: Context):
    end = _sides(ctx.obj, _grip(ctx.world) + PRE_GAP)
    return _edge_via(ctx, end), end


def _grasp(ctx: Context):
    return None, _sides(ctx.obj, _grip(ctx.world))


def _shift(d) -> Maker:
    d = np.asarray(d, dtype=float)

    def make(ctx: Context):
        return None, ctx.cmd + d

    return make


def _put_down(ctx: Context):
    w = ctx.world
    drop = ctx.obj[:, 2] - w.rest_z(ctx.obj[:, :2]) + SQUEEZE  # (B,)
    end = ctx.cmd.copy()
    end[..., 2] -= drop[:, None]
    return None, end


def _release(part: float) -> Maker:
    def make(ctx: Context):
        end = ctx.cmd.copy()
        end[:, 0, 1] += part
        end[:, 1, 1] -= part
        return None, end

    return make


def _home(ctx: Context):
    w = ctx.world
    home = np.broadcast_to(hum.fk_hands(hum.HOME), ctx.cmd.shape).copy()
    via = home.copy()
    via[..., 0] = w.p.table_x[0] - w.p.hand_radius
    via[..., 2] = w.p.table_z + EDGE_CLEAR
    return via, home


def _hover(ctx: Context):
    w = ctx.world
    top = ctx.obj[:, 2] + w.half_extent[2] + w.p.hand_radius + HOVER_UP
    centre = ctx.obj.copy()
    centre[:, 2] = top
    end = _sides(centre, w.half_extent[1] + 0.03)
    return _edge_via(ctx, end), end


def _touch(hand: int) -> tuple[Maker, Maker]:
    def down(ctx: Context):
        w = ctx.world
        r = w.p.hand_radius
        contact = ctx.obj.copy()
        contact[:, 1] += 0.015 * hum._SIDE[hand]
        contact[:, 2] += w.half_extent[2] + r - SQUEEZE
        above = contact.copy()
        above[:, 2] += 0.03
        via, end = ctx.cmd.copy(), ctx.cmd.copy()
        via[:, hand] = above
        end[:, hand] = contact
        via[:, 1 - hand] = 0.5 * (via[:, 1 - hand] + end[:, 1 - hand])
        return via, end

    def up(ctx: Context):
        _, hov = _hover(ctx)
        end = ctx.cmd.copy()
        end[:, hand] = hov[:, hand]
        return None, end

    return down, up


def _clap_pose(gap: float) -> Maker:
    def make(ctx: Context):
        w = ctx.world
        centre = np.zeros_like(ctx.obj)
        centre[:, 0] = 0.13
        centre[:, 2] = w.p.table_z + 0.12
        end = _sides(centre, gap)
        return _edge_via(ctx, end), end

    return make


def _ball_ready(pusher: int) -> Maker:
    """Hands at the ball's height and x: the pusher touching the ball, the other waiting."""

    def make(ctx: Context):
        w = ctx.world
        r_sum = w.p.ball_radius + w.p.hand_radius
        centre = ctx.obj.copy()
        centre[:, 1] = 0.0
        end = _sides(centre, BALL_WAIT)
        s = hum._SIDE[pusher]
        end[:, pusher, 1] = ctx.obj[:, 1] + s * (r_sum + 0.002)
        return _edge_via(ctx, end), end

    return make


def _roll(pusher: int, depth: float) -> tuple[Maker, Maker, Maker]:
    """One roll: both hands line up with the ball; the pusher, touching the ball, strikes it
    towards the other hand, which waits to catch it; then the pusher goes back to wait."""
    catcher = 1 - pusher
    s = hum._SIDE[pusher]  # +1 left hand (pushes towards -y), -1 right hand

    def align(ctx: Context):
        end = ctx.cmd.copy()
        end[:, :, 0] = ctx.obj[:, None, 0]
        end[:, :, 2] = ctx.obj[:, None, 2]
        end[:, catcher, 1] = -s * BALL_WAIT
        return None, end

    def push(ctx: Context):
        w = ctx.world
        # stop the stroke 2 cm before the ball would reach the catching hand
        room = BALL_WAIT - w.p.ball_radius - w.p.hand_radius + s * ctx.obj[:, 1]
        stroke = np.clip(room - 0.02, 0.02, depth)
        end = ctx.cmd.copy()
        end[:, pusher, 1] = ctx.cmd[:, pusher, 1] - s * stroke
        return None, end

    def back(ctx: Context):
        end = ctx.cmd.copy()
        end[:, pusher, 1] = s * BALL_WAIT
        return None, end

    return align, push, back


# ---------------------------------------------------------------------------------------------
# the registry: one definition per primitive
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PrimitiveSpec:
    """A registered primitive: its name, what the hands do, its parameters and its builder.

    Attributes
    ----------
    name : str
    what : str
        What the hands do (one line, shown in the table of ``primitive``).
    params : dict
        Parameter names and their defaults (float, or str for a choice).
    choices : dict
        Allowed values of the string parameters.
    build : callable
        ``build(params: dict, seg) -> tuple of Segment``, where ``seg(make, duration,
        joint_end=None, exact=False)`` makes a ``Segment`` whose duration is divided by the
        primitive's ``speed``.
    """

    name: str
    what: str
    params: dict
    choices: dict
    build: Callable


_REGISTRY: dict[str, PrimitiveSpec] = {}


def _register(name: str, what: str, *, choices: dict | None = None, **params):
    """Register the decorated builder as primitive ``name`` (names are unique)."""

    def deco(build):
        if name in _REGISTRY:
            raise ValueError(f"primitive {name!r} is registered twice")
        _REGISTRY[name] = PrimitiveSpec(name, what, dict(params), dict(choices or {}), build)
        return build

    return deco


def _one(maker: Maker, duration: float, **kw):
    """The builder of a one-segment primitive with a fixed maker."""
    return lambda prm, seg: (seg(maker, duration, **kw),)


for _name in ("approach", "reach"):
    _register(_name, "to both sides of the object, 3 cm away (over the table edge)")(
        _one(_approach, 1.6)
    )
_register("grasp", "in to the object's sides (squeezing 3 mm): the world grasps")(_one(_grasp, 0.8))


@_register("lift", "both hands up", height=0.06)
def _build_lift(prm, seg):
    return (seg(_shift([0.0, 0.0, prm["height"]]), 1.0),)


_register("put_down", "down until the held object rests on the table")(_one(_put_down, 1.0))

_MOVES = {
    "move_left": ("both hands to the left, +y (a held object follows)", (0, 1, 0), 0.10),
    "move_right": ("both hands to the right, −y (a held object follows)", (0, -1, 0), 0.10),
    "move_forward": ("both hands forward, +x", (1, 0, 0), 0.04),
    "move_backward": ("both hands back, −x", (-1, 0, 0), 0.04),
}
for _name, (_what, _direction, _default) in _MOVES.items():

    def _build_move(prm, seg, _direction=_direction):
        d = prm["distance"]
        return (seg(_shift([c * d for c in _direction]), 1.4),)

    _register(_name, _what, distance=_default)(_build_move)


@_register("release", "hands part sideways by ``part`` each", part=0.04)
def _build_release(prm, seg):
    return (seg(_release(prm["part"]), 0.8),)


@_register("drop_ball", "release a lifted ball (it falls)", part=0.04)
def _build_drop_ball(prm, seg):
    return (seg(_release(prm["part"]), 0.5),)


_register("home", "back to ``HOME`` over the table edge (in joint space)")(
    _one(_home, 1.6, joint_end=hum.HOME)
)
_register("hover", "both hands above the object, ready to touch")(_one(_hover, 1.4))
for _name, _hand in (("touch_left", 0), ("touch_right", 1)):

    def _build_touch(prm, seg, _hand=_hand):
        down, up = _touch(_hand)
        return (seg(down, 0.8), seg(up, 0.7))

    _register(_name, f"the {_name[6:]} hand taps the object's top, then hovers again")(_build_touch)
_register("clap_ready", "hands in front of the chest, 5 cm apart")(_one(_clap_pose(0.05), 1.4))


@_register("clap", "hands together and apart again")
def _build_clap(prm, seg):
    r = hum.WorldParams().hand_radius
    return (seg(_clap_pose(r - 0.002), 0.5), seg(_clap_pose(0.05), 0.5))


@_register(
    "ball_ready",
    "at ball height: the pusher touches the ball, the other waits 11 cm off centre",
    choices={"pusher": ("left", "right")},
    pusher="right",
)
def _build_ball_ready(prm, seg):
    return (seg(_ball_ready(0 if prm["pusher"] == "left" else 1), 1.6),)


for _name, _pusher in (("roll_left", 1), ("roll_right", 0)):

    def _build_roll(prm, seg, _pusher=_pusher):
        align, push, back = _roll(_pusher, prm["depth"])
        return (seg(align, 0.3, exact=True), seg(push, 0.3, exact=True), seg(back, 0.6))

    _register(
        _name,
        f"the {('left', 'right')[_pusher]} hand strikes the ball towards "
        f"{'−y' if _pusher == 0 else '+y'}; the other hand catches it",
        depth=0.05,
    )(_build_roll)

del _name, _hand, _pusher, _what, _direction, _default

#: Names of the registered primitives, in registration order.
PRIMITIVES = tuple(_REGISTRY)


def _primitive_table() -> str:
    """The reST table of the registered primitives (built from the registry)."""
    head = ("name", "what the hands do", "parameters")
    rows = [head] + [
        (
            s.name,
            s.what,
            ", ".join(
                f"{k}={v!r}" if isinstance(v, str) else f"{k}={v:g}" for k, v in s.params.items()
            ),
        )
        for s in _REGISTRY.values()
    ]
    width = [max(len(r[i]) for r in rows) for i in range(3)]
    rule = "  ".join("=" * n for n in width)

    def line(r):
        return "  ".join(c.ljust(n) for c, n in zip(r, width, strict=True)).rstrip()

    return "\n".join([rule, line(head), rule] + [line(r) for r in rows[1:]] + [rule])


def primitive(name: str, **kwargs) -> Primitive:
    """A named primitive with its parameters.

    The table is built from the registry (``PRIMITIVES``), so names cannot drift from it:

    {table}

    Parameters
    ----------
    name : str
        One of ``PRIMITIVES``.
    **kwargs
        The parameters of the table; durations scale with ``speed`` (default 1, >1 faster).

    Returns
    -------
    Primitive

    Examples
    --------
    >>> from seqbook.tasks.tutor import primitive
    >>> p = primitive("lift", height=0.04)
    >>> p.name, len(p.segments), p.segments[0].duration
    ('lift', 1, 1.0)
    >>> primitive("touch_left", speed=2).segments[1].duration
    0.35
    """
    speed = float(kwargs.pop("speed", 1.0))
    if not speed > 0:
        raise ValueError(f"speed must be > 0, got {speed}")
    spec = _REGISTRY.get(name)
    if spec is None:
        raise ValueError(f"unknown primitive {name!r}: expected one of {sorted(PRIMITIVES)}")

    def seg(make, dur, joint_end=None, exact=False):
        return Segment(make, dur / speed, joint_end, exact)

    prm = {}
    for key, default in spec.params.items():
        if key in spec.choices:
            v = kwargs.pop(key, default)
            if v not in spec.choices[key]:
                allowed = " or ".join(repr(c) for c in spec.choices[key])
                raise ValueError(f"{name}: {key} must be {allowed}, got {v!r}")
        else:
            v = float(kwargs.pop(key, default))
            if not np.isfinite(v):
                raise ValueError(f"{name}: {key} must be finite, got {v}")
        prm[key] = v
    if kwargs:
        raise ValueError(f"primitive {name!r} got unexpected parameters {sorted(kwargs)}")
    return Primitive(name, spec.build(prm, seg))


primitive.__doc__ = primitive.__doc__.replace("{table}", _primitive_table().replace("\n", "\n    "))


# Tasks of the papers as primitive chains (name or (name, params)).
TASKS = {
    # Tani et al. 2008, experiment 1: approach and hold, then (a) lift, (b) right, (c) left
    "lift": ["approach", "grasp", "lift"],
    "move_right": ["approach", "grasp", ("lift", {"height": 0.02}), "move_right"],
    "move_left": ["approach", "grasp", ("lift", {"height": 0.02}), "move_left"],
    # experiment 2: task 1 touch with both hands, let go, home; task 2 lift up/down 3 times;
    # task 3 alternate touches 8 times
    "touch_both": ["approach", "grasp", "release", "home"],
    "lift_3x": ["approach", "grasp"] + ["lift", "put_down"] * 3 + ["release", "home"],
    "alternate_touch_8x": ["hover"] + ["touch_left", "touch_right"] * 4 + ["home"],
    # Tani 2014 §III-A: ball play 1 (roll left <-> right) and 2 (grasp, lift, drop)
    "ball_roll": ["ball_ready"] + ["roll_left", "roll_right"] * 3,
    "ball_lift_drop": ["approach", "grasp", "lift", "drop_ball"] * 2 + ["home"],
    # a pick-and-place: put the box down 10 cm to the left
    "put_left": [
        "approach",
        "grasp",
        ("lift", {"height": 0.04}),
        "move_left",
        "put_down",
        "release",
        "home",
    ],
    "clap_3x": ["clap_ready", "clap", "clap", "clap", "home"],
}


def _as_primitives(task) -> list[Primitive]:
    if isinstance(task, str):
        if task not in TASKS:
            raise ValueError(f"unknown task {task!r}: expected one of {sorted(TASKS)}")
        task = TASKS[task]
    if not isinstance(task, Sequence) or len(task) == 0:
        raise ValueError(
            f"task must be a task name or a non-empty list of primitives, got {task!r}"
        )
    out = []
    for item in task:
        if isinstance(item, Primitive):
            out.append(item)
        elif isinstance(item, str):
            out.append(primitive(item))
        elif isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str):
            out.append(primitive(item[0], **dict(item[1])))
        else:
            raise ValueError(
                f"task item must be a Primitive, a name or (name, params), got {item!r}"
            )
    return out


# ---------------------------------------------------------------------------------------------
# running a task: plan, a step-wise tutor, record
# ---------------------------------------------------------------------------------------------
_PER_STEP = {"axis": "step"}  # (B, T, ...) per demonstration and step
_PER_DEMO = {"axis": "demo"}  # (B, ...) per demonstration
_WHOLE = {"axis": "whole"}  # kept as it is by ``demonstrate``


@dataclass
class Demos:
    """A batch of demonstrations (time-major per demonstration: ``[B, T, ...]``).

    Attributes
    ----------
    sense : ndarray, shape (B, T, 10)
        Sensations in [0, 1] (``HumanoidWorld.sense``): 2 head + 8 arm joints.
    targets : ndarray, shape (B, T, 8)
        Arm joint targets sent at each step [rad].
    ball : ndarray, shape (B, T, 3) or None
        Scaled ball position (``HumanoidWorld.sense_ball``) when the object is a ball.
    obj_pos : ndarray, shape (B, T, 3)
        Object centre [m] (for judging, not a sensation).
    hands : ndarray, shape (B, T, 2, 3)
        Hand centres [m].
    held : ndarray of bool, shape (B, T)
    events : dict of ndarray of bool, shape (B, T)
        The world's events of the step taken at t (see ``HumanoidWorld.step``).
    labels : ndarray of int, shape (B, T)
        Index into ``label_names`` of the primitive executed at t (analysis only).
    label_names : tuple of str
        The task's primitives in order.
    mask : ndarray of bool, shape (B, T)
        True on the steps that belong to the demonstration (lengths differ).
    lengths : ndarray of int, shape (B,)
    object_xy : ndarray, shape (B, 2)
        Initial object positions used.
    cart : ndarray, shape (B, T, 2, 3)
        The tutor's Cartesian hand command at each step [m].
    ik_error : ndarray, shape (B, T)
        Inverse-kinematics error of the worse hand at each step [m].
    final : dict
        ``HumanoidWorld.state()`` at the end.
    """

    sense: np.ndarray = field(metadata=_PER_STEP)
    targets: np.ndarray = field(metadata=_PER_STEP)
    ball: np.ndarray | None = field(metadata=_PER_STEP)
    obj_pos: np.ndarray = field(metadata=_PER_STEP)
    hands: np.ndarray = field(metadata=_PER_STEP)
    held: np.ndarray = field(metadata=_PER_STEP)
    events: dict = field(metadata=_PER_STEP)
    labels: np.ndarray = field(metadata=_PER_STEP)
    label_names: tuple = field(metadata=_WHOLE)
    mask: np.ndarray = field(metadata=_PER_STEP)
    lengths: np.ndarray = field(metadata=_WHOLE)
    object_xy: np.ndarray = field(metadata=_PER_DEMO)
    cart: np.ndarray = field(metadata=_PER_STEP)
    ik_error: np.ndarray = field(metadata=_PER_STEP)
    final: dict = field(metadata=_WHOLE)


_SPLINE = MinJerkSpline(np.eye(3), times=[0.0, 0.5, 1.0])


def _weights(tau: np.ndarray) -> np.ndarray:
    """Minimum-jerk weights of (start, via, end) at normalised times tau, shape (B, 3)."""
    return _SPLINE(np.clip(tau, 0.0, 1.0))[0]


@dataclass(frozen=True)
class DemoPlan:
    """Everything a batch of demonstrations draws from its ``rng``, fixed before it runs.

    Made by ``plan_demonstrations``; ``TutorPolicy`` executes it and ``make_world`` builds
    the world it was planned for.

    Attributes
    ----------
    primitives : tuple of Primitive
        The task's primitives in order.
    segments : tuple of (int, Segment)
        Every segment of the task with the index of its primitive, ``K`` in all.
    object_xy : ndarray, shape (B, 2)
        Object positions [m] with their jitter.
    steps : ndarray of int, shape (B, K)
        Duration of every segment in control steps (with the timing jitter).
    starts : ndarray of int, shape (B, K + 1)
        Step at which each segment starts; ``starts[:, -1]`` is where the last one ends.
    waypoint_noise : ndarray, shape (B, K, 2, 2, 3)
        Noise [m] added to (via, end) × (left, right hand) × xyz of every segment.
    lengths : ndarray of int, shape (B,)
        Samples of each demonstration (``starts[:, -1] + 1``: the final state is recorded).
    obj : str
    gain : float
    world_params : WorldParams or None
    """

    primitives: tuple
    segments: tuple
    object_xy: np.ndarray
    steps: np.ndarray
    starts: np.ndarray
    waypoint_noise: np.ndarray
    lengths: np.ndarray
    obj: str
    gain: float
    world_params: hum.WorldParams | None

    @property
    def B(self) -> int:
        """Number of demonstrations."""
        return self.object_xy.shape[0]

    @property
    def T(self) -> int:
        """Steps of the longest demonstration (the batch's common length)."""
        return int(self.lengths.max())

    @property
    def label_names(self) -> tuple:
        return tuple(p.name for p in self.primitives)

    def make_world(self) -> hum.HumanoidWorld:
        """A fresh ``HumanoidWorld`` of ``B`` worlds with the planned objects and gain."""
        return hum.HumanoidWorld(
            self.B, obj=self.obj, object_xy=self.object_xy, gain=self.gain, params=self.world_params
        )


def _check_variation(*, n, rng, object_sigma, timing, noise) -> None:
    """The arguments of a batch of demonstrations that the world does not check itself."""
    check_generator("rng", rng)
    check_int("n", n)
    for name, v in (("object_sigma", object_sigma), ("timing", timing), ("noise", noise)):
        check_nonnegative(name, v)


def plan_demonstrations(
    task,
    n: int,
    rng: np.random.Generator,
    *,
    obj: str = "box",
    object_xy=None,
    object_sigma: float = 0.005,
    timing: float = 0.1,
    noise: float = 0.002,
    gain: float = 1.0,
    world_params: hum.WorldParams | None = None,
) -> DemoPlan:
    """Draw the variation of ``n`` demonstrations of a task (see ``demonstrations``).

    The draws, in this order: the object jitter (B, 2), the timing jitter (B, K), the
    common and the per-hand waypoint noise. Parameters as for ``demonstrations``.

    Returns
    -------
    DemoPlan

    Examples
    --------
    >>> from seqbook.config import rng
    >>> from seqbook.tasks.tutor import plan_demonstrations
    >>> plan = plan_demonstrations("lift", 2, rng(0))
    >>> plan.label_names, plan.steps.shape
    (('approach', 'grasp', 'lift'), (2, 3))
    """
    _check_variation(n=n, rng=rng, object_sigma=object_sigma, timing=timing, noise=noise)
    prims = _as_primitives(task)
    segs = tuple((i, s) for i, p in enumerate(prims) for s in p.segments)
    K = len(segs)
    B = int(n)
    xy = np.broadcast_to(
        np.asarray(hum.DEFAULT_OBJECT_XY if object_xy is None else object_xy, dtype=float),
        (B, 2),
    )
    xy = xy + np.clip(rng.normal(0.0, 1.0, (B, 2)), -2.5, 2.5) * object_sigma
    # the world checks everything about itself (object on the table, gain) before the plan
    dt = hum.HumanoidWorld(B, obj=obj, object_xy=xy, gain=gain, params=world_params).p.dt
    # durations in steps, waypoint noise
    nominal = np.array([s.duration for _, s in segs]) / dt  # (K,)
    varies = np.array([not s.exact for _, s in segs], dtype=float)  # (K,)
    jitter = 1.0 + varies * timing * np.clip(rng.normal(0.0, 1.0, (B, K)), -2.5, 2.5)
    steps = np.maximum(2, np.rint(nominal * jitter)).astype(int)  # (B, K)
    common = np.clip(rng.normal(0.0, 1.0, (B, K, 2, 1, 3)), -2, 2) * noise
    own = np.clip(rng.normal(0.0, 1.0, (B, K, 2, 2, 3)), -2, 2) * (noise / 3.0)
    wp_noise = (common + own) * varies[None, :, None, None, None]  # (B, K, via/end, hand, xyz)
    starts = np.concatenate([np.zeros((B, 1), int), np.cumsum(steps, axis=1)], axis=1)
    return DemoPlan(
        primitives=tuple(prims),
        segments=segs,
        object_xy=xy,
        steps=steps,
        starts=starts,
        waypoint_noise=wp_noise,
        lengths=starts[:, -1] + 1,  # one sample per state, incl. the final one
        obj=obj,
        gain=float(gain),
        world_params=world_params,
    )


class TutorPolicy:
    """The scripted tutor as a step-wise agent: ``reset(world)``, then ``act(t, sensation)``.

    It plays a ``DemoPlan`` in a ``HumanoidWorld`` of the same batch size: at the first step
    of each segment it looks at the world (where the object is now, the current hand
    command) and sets the segment's via- and end point; every step it moves the hands along
    the minimum-jerk path, solves the inverse kinematics (warm-started from the previous
    step) and returns the arm joint targets. After its last segment a demonstration holds
    its final posture. Running it step by step,

    .. code-block:: python

        world = plan.make_world()
        policy.reset(world)
        for t in range(plan.T):
            s = world.sense()
            world.step(policy.act(t, s))

    is exactly what ``demonstrations`` does (and records).

    Parameters
    ----------
    plan : DemoPlan
    ik_iter : int
        Inverse-kinematics iterations per step (``4 ik_iter`` for the via-point of a
        joint-space segment).

    Attributes (after each ``act``)
    -------------------------------
    cart : ndarray, shape (B, 2, 3)
        The Cartesian hand command [m] that the joint targets realise.
    ik_error : ndarray, shape (B,)
        Inverse-kinematics error of the worse hand [m] (0 in joint-space segments).
    label : ndarray of int, shape (B,)
        Index of the primitive being executed (into ``plan.label_names``).
    done : ndarray of bool, shape (B,)
        The demonstration has finished its last segment (it holds its posture).

    Notes
    -----
    The scripted tutor is a teacher who watches the scene: it reads the object's position
    and its own previous command from the world, not from ``sensation``, which it accepts
    (shape (B, 10), ``HumanoidWorld.sense``) so that it has the same interface as a network
    agent. A perturbation of the world between steps (``HumanoidWorld.displace_object``) is
    seen at the next segment start. The command is arm joint targets [rad], shape (B, 8),
    inside ``ARM_LIMITS``, for ``HumanoidWorld.step``.

    Examples
    --------
    >>> from seqbook.config import rng
    >>> from seqbook.tasks.tutor import TutorPolicy, plan_demonstrations
    >>> plan = plan_demonstrations("lift", 2, rng(0))
    >>> world, policy = plan.make_world(), TutorPolicy(plan)
    >>> policy.reset(world)
    >>> for t in range(plan.T):
    ...     _ = world.step(policy.act(t, world.sense()))
    >>> world.held.tolist()
    [True, True]
    """

    def __init__(self, plan: DemoPlan, *, ik_iter: int = 30):
        if not isinstance(plan, DemoPlan):
            raise TypeError(
                f"plan must be a DemoPlan (from plan_demonstrations), got {type(plan).__name__}"
            )
        self.plan = plan
        self.ik_iter = check_int("ik_iter", ik_iter)
        self.world = None

    @property
    def B(self) -> int:
        """Batch size (the number of demonstrations, and of worlds it acts in)."""
        return self.plan.B

    def __repr__(self) -> str:
        return (
            f"TutorPolicy(task={'-'.join(self.plan.label_names)}, B={self.B}, "
            f"T={self.plan.T}, ik_iter={self.ik_iter})"
        )

    def reset(self, world: hum.HumanoidWorld) -> None:
        """Start the plan from the world's current hands and joints."""
        if not isinstance(world, hum.HumanoidWorld):
            raise TypeError(f"world must be a HumanoidWorld, got {type(world).__name__}")
        if world.B != self.B:
            raise ValueError(f"world has B={world.B} worlds; this tutor plans B={self.B}")
        B = self.B
        self.world = world
        self._cmd = world.hands.copy()  # Cartesian command, (B, 2, 3)
        self._P = np.stack([self._cmd] * 3, axis=1)  # (B, 3, 2, 3) start, via, end of segment
        self._q_cmd = world.q.copy()
        self._Pq = np.stack([self._q_cmd] * 3, axis=1)  # (B, 3, 8) the same in joint space
        self._in_joints = np.zeros(B, dtype=bool)  # demos whose segment runs in joint space
        self._prim_of_seg = np.array([i for i, _ in self.plan.segments])
        self._active_k = np.full(B, -1)
        self._t = 0

    def act(self, t: int, sensation=None) -> np.ndarray:
        """Arm joint targets [rad] for step ``t``, shape (B, 8).

        ``t`` counts the calls since ``reset`` (0, 1, 2, ...): the tutor plans its segments
        in order. ``sensation`` (B, n) is accepted and not used (see the class notes).
        """
        if self.world is None:
            raise RuntimeError("call reset(world) before act()")
        if t != self._t:
            raise ValueError(
                f"act(t={t}) after {self._t} steps: call act for t = 0, 1, 2, ... after reset"
            )
        if sensation is not None:
            s = np.asarray(sensation)
            if s.ndim != 2 or s.shape[0] != self.B:
                raise ValueError(
                    f"sensation must have shape ({self.B}, n) (e.g. HumanoidWorld.sense(), "
                    f"n = 10), got {s.shape}"
                )
        plan, world, B = self.plan, self.world, self.B
        K = len(plan.segments)
        rows = np.arange(B)
        cmd, q_cmd = self._cmd, self._q_cmd
        k = np.clip((t >= plan.starts[:, 1:]).sum(axis=1), 0, K - 1)  # segment index, (B,)
        done = t >= plan.starts[:, -1]
        local = t - plan.starts[rows, k]
        self.label = self._prim_of_seg[k]
        self.done = done
        # plan the segments that start now, from what the tutor sees
        new = ~done & (k != self._active_k)
        for kk in np.unique(k[new]):
            sel = new & (k == kk)
            seg = plan.segments[kk][1]
            via, end = seg.make(Context(world, cmd))
            if via is None:
                via = 0.5 * (cmd + end)
            via = via + plan.waypoint_noise[:, kk, 0]
            end = end + plan.waypoint_noise[:, kk, 1]
            self._P[sel] = np.stack([cmd, via, end], axis=1)[sel]
            self._in_joints[sel] = seg.joint_end is not None
            if seg.joint_end is not None:
                q_via = hum.ik_hands(via, q_cmd, max_iter=4 * self.ik_iter).q
                q_end = np.broadcast_to(np.asarray(seg.joint_end, float), (B, 8))
                self._Pq[sel] = np.stack([q_cmd, q_via, q_end], axis=1)[sel]
            self._active_k[sel] = kk
        tau = np.where(done, 1.0, (local + 1) / plan.steps[rows, k])
        W = _weights(tau)  # (B, 3)
        cart = np.einsum("bm,bmhx->bhx", W, self._P)
        res = hum.ik_hands(cart, q_cmd, max_iter=self.ik_iter)
        # joint-space segments (home): minimum jerk through the joints, exact end posture
        q_joint = np.clip(
            np.einsum("bm,bmj->bj", W, self._Pq), hum.ARM_LIMITS[:, 0], hum.ARM_LIMITS[:, 1]
        )
        in_joints = self._in_joints
        self._q_cmd = np.where(in_joints[:, None], q_joint, res.q)
        self._cmd = np.where(in_joints[:, None, None], hum.fk_hands(self._q_cmd), cart)
        self.cart = self._cmd
        self.ik_error = np.where(in_joints, 0.0, res.error.max(axis=-1))
        self._t += 1
        return self._q_cmd


class _Recorder:
    """Preallocated arrays of a batch of demonstrations, filled step by step."""

    def __init__(self, B: int, T: int, *, ball: bool):
        self.sense = np.zeros((B, T, 10))
        self.targets = np.zeros((B, T, 8))
        self.ball = np.zeros((B, T, 3)) if ball else None
        self.obj_pos = np.zeros((B, T, 3))
        self.hands = np.zeros((B, T, 2, 3))
        self.held = np.zeros((B, T), dtype=bool)
        self.events = {e: np.zeros((B, T), dtype=bool) for e in hum.EVENTS}
        self.labels = np.zeros((B, T), dtype=int)
        self.cart = np.zeros((B, T, 2, 3))
        self.ik_error = np.zeros((B, T))

    def observe(self, t: int, world: hum.HumanoidWorld, sensation: np.ndarray) -> None:
        """What the world is at step t, before the command."""
        self.sense[:, t] = sensation
        if self.ball is not None:
            self.ball[:, t] = world.sense_ball()
        self.obj_pos[:, t] = world.obj_pos
        self.hands[:, t] = world.hands

    def command(self, t: int, policy: TutorPolicy, targets: np.ndarray) -> None:
        """The tutor's command at step t and what it planned."""
        self.labels[:, t] = policy.label
        self.cart[:, t] = policy.cart
        self.ik_error[:, t] = policy.ik_error
        self.targets[:, t] = targets

    def outcome(self, t: int, events: dict) -> None:
        """The world's events of the step taken at t."""
        self.held[:, t] = events["held"]
        for e in hum.EVENTS:
            self.events[e][:, t] = events[e]

    def result(self, plan: DemoPlan, world: hum.HumanoidWorld) -> Demos:
        T = self.sense.shape[1]
        return Demos(
            sense=self.sense,
            targets=self.targets,
            ball=self.ball,
            obj_pos=self.obj_pos,
            hands=self.hands,
            held=self.held,
            events=self.events,
            labels=self.labels,
            label_names=plan.label_names,
            mask=np.arange(T)[None, :] < plan.lengths[:, None],
            lengths=plan.lengths,
            object_xy=plan.object_xy,
            cart=self.cart,
            ik_error=self.ik_error,
            final=world.state(),
        )


def run_tutor(plan: DemoPlan, *, ik_iter: int = 30) -> Demos:
    """Run a planned batch of demonstrations step by step and record it (see ``Demos``)."""
    world = plan.make_world()
    policy = TutorPolicy(plan, ik_iter=ik_iter)
    policy.reset(world)
    rec = _Recorder(plan.B, plan.T, ball=plan.obj == "ball")
    for t in range(plan.T):
        s = world.sense()
        rec.observe(t, world, s)
        q = policy.act(t, s)
        rec.command(t, policy, q)
        rec.outcome(t, world.step(q))
    return rec.result(plan, world)


def demonstrations(
    task,
    n: int,
    rng: np.random.Generator,
    *,
    obj: str = "box",
    object_xy=None,
    object_sigma: float = 0.005,
    timing: float = 0.1,
    noise: float = 0.002,
    gain: float = 1.0,
    ik_iter: int = 30,
    world_params: hum.WorldParams | None = None,
) -> Demos:
    """Run a task ``n`` times with natural variation, all in one batched world.

    Three parts: ``plan_demonstrations`` draws the variation, ``TutorPolicy`` acts step by
    step in the world, and the steps are recorded into ``Demos`` (``run_tutor``).

    Parameters
    ----------
    task : str or list
        A key of ``TASKS`` or a list of primitives (``Primitive``, names, or (name, params)).
    n : int
        Number of demonstrations ``B``.
    rng : numpy.random.Generator
        Source of the variation.
    obj : {"box", "ball"}
    object_xy : array_like, shape (2,) or (n, 2), optional
        Nominal object positions (default ``DEFAULT_OBJECT_XY``; named positions of the
        papers: ``seqbook.tasks.positions``).
    object_sigma : float
        Standard deviation [m] of the jitter added to each object position (x and y).
    timing : float
        Relative standard deviation of every segment's duration (clipped at ±2.5σ).
    noise : float
        Standard deviation [m] of the waypoint noise (both hands together; a third of it
        independently per hand); clipped at ±2σ.
    gain : float
        The world's position-controller gain.
    ik_iter : int
        Inverse-kinematics iterations per step.
    world_params : WorldParams, optional

    Returns
    -------
    Demos

    Examples
    --------
    >>> from seqbook.config import rng
    >>> from seqbook.tasks.tutor import demonstrations
    >>> d = demonstrations("lift", 2, rng(0))
    >>> d.sense.shape[0], d.sense.shape[2], d.label_names
    (2, 10, ('approach', 'grasp', 'lift'))
    >>> d.final["held"].tolist()  # judged in the world: both lifted the box
    [True, True]
    """
    plan = plan_demonstrations(
        task,
        n,
        rng,
        obj=obj,
        object_xy=object_xy,
        object_sigma=object_sigma,
        timing=timing,
        noise=noise,
        gain=gain,
        world_params=world_params,
    )
    return run_tutor(plan, ik_iter=ik_iter)


def demonstrate(task, rng: np.random.Generator, **kwargs) -> Demos:
    """One demonstration: ``demonstrations(task, 1, rng, **kwargs)`` with the batch axis
    removed (``sense`` (T, 10), ``targets`` (T, 8), ...; ``final`` keeps its batch of 1,
    ``lengths`` stays of shape (1,))."""
    d = demonstrations(task, 1, rng, **kwargs)
    T = int(d.lengths[0])

    def one(v, axis):
        if v is None or axis == "whole":
            return v
        if isinstance(v, dict):
            return {k: one(x, axis) for k, x in v.items()}
        return v[0, :T] if axis == "step" else v[0]

    return Demos(**{f.name: one(getattr(d, f.name), f.metadata["axis"]) for f in fields(Demos)})


def run_joint_targets(
    targets,
    *,
    obj: str = "box",
    object_xy=None,
    gain: float = 1.0,
    world_params: hum.WorldParams | None = None,
) -> dict:
    """Replay arm joint targets in a fresh world (e.g. a network's closed-loop output).

    Parameters
    ----------
    targets : array_like, shape (B, T, 8)
        Arm joint targets [rad], inside the limits.
    obj, object_xy, gain, world_params
        As for ``demonstrations`` (no jitter is added to ``object_xy`` here).

    Returns
    -------
    dict
        ``sense`` (B, T, 10), ``obj_pos`` (B, T, 3), ``held`` (B, T), ``events`` (dict of
        (B, T)), ``final`` (the world state).
    """
    targets = hum.check_arm_joints(targets, "targets")
    if targets.ndim != 3:
        raise ValueError(f"targets must have shape (B, T, 8), got {targets.shape}")
    B, T, _ = targets.shape
    world = hum.HumanoidWorld(B, obj=obj, object_xy=object_xy, gain=gain, params=world_params)
    sense = np.zeros((B, T, 10))
    obj_pos = np.zeros((B, T, 3))
    held = np.zeros((B, T), dtype=bool)
    events = {e: np.zeros((B, T), dtype=bool) for e in hum.EVENTS}
    for t in range(T):
        sense[:, t] = world.sense()
        obj_pos[:, t] = world.obj_pos
        ev = world.step(targets[:, t])
        held[:, t] = ev["held"]
        for e in hum.EVENTS:
            events[e][:, t] = ev[e]
    return {
        "sense": sense,
        "obj_pos": obj_pos,
        "held": held,
        "events": events,
        "final": world.state(),
    }
