"""The humanoid's behaviour primitives: a registry of named movements and the papers' tasks.

A task is a chain of named *primitives* (``approach``, ``grasp``, ``lift``, ``move_left``,
``release``, ``home``, ``touch_left``, ``clap``, ``roll_left``, ...); each primitive is one or a
few *segments*. When a segment starts, the tutor (:mod:`seqbook.tasks.tutor`) looks at the world
(where the object is now, whether it is held) and the segment's *maker* sets its end point, and
possibly one via-point, for both hands. Every primitive is defined once, by registering its
builder (``_register``); ``PRIMITIVES`` and the table of ``primitive`` are built from that
registry, so names cannot drift from the documentation.

Examples
--------
>>> from seqbook.tasks.primitives import PRIMITIVES, TASKS, primitive
>>> "lift" in PRIMITIVES, TASKS["move_left"][-1]
(True, 'move_left')
>>> [s.duration for s in primitive("touch_right").segments]
[0.8, 0.7]
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from seqbook.robots import humanoid as hum

__all__ = [
    "BALL_WAIT",
    "EDGE_CLEAR",
    "HOVER_UP",
    "PRE_GAP",
    "PRIMITIVES",
    "SQUEEZE",
    "TASKS",
    "Context",
    "Primitive",
    "PrimitiveSpec",
    "Segment",
    "primitive",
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


def _roll(pusher: int, depth: float, gap: float = 0.02) -> tuple[Maker, Maker, Maker]:
    """One roll: both hands line up with the ball; the pusher, touching the ball, strikes it
    towards the other hand, which waits to catch it; then the pusher goes back to wait.

    The stroke moves the pusher ``depth`` m along y, but no further than would bring the
    ball (were it carried all the way) within ``gap`` m of the catching hand."""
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
        # stop the stroke ``gap`` before the ball would reach the catching hand
        room = BALL_WAIT - w.p.ball_radius - w.p.hand_radius + s * ctx.obj[:, 1]
        stroke = np.clip(room - gap, 0.02, depth)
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


def _hold(ctx: Context):
    """Both hands stay where the last segment's command had them."""
    return None, ctx.cmd.copy()


for _name, _hand in (("touch_left", 0), ("touch_right", 1)):

    def _build_touch(prm, seg, _hand=_hand):
        down, up = _touch(_hand)
        if not prm["dwell"] >= 0:
            raise ValueError(f"dwell must be >= 0 s, got {prm['dwell']}")
        hold = (seg(_hold, prm["dwell"]),) if prm["dwell"] > 0 else ()
        return (seg(down, 0.8), *hold, seg(up, 0.7))

    _register(
        _name,
        f"the {_name[6:]} hand taps the object's top (resting ``dwell`` s on it), then hovers again",
        dwell=0.0,
    )(_build_touch)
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
        if not prm["depth"] > 0 or not prm["gap"] >= 0 or not prm["push"] > 0:
            raise ValueError(
                f"{'roll_left' if _pusher == 1 else 'roll_right'}: depth and push must be > 0 "
                f"and gap >= 0, got depth={prm['depth']}, push={prm['push']}, gap={prm['gap']}"
            )
        align, push, back = _roll(_pusher, prm["depth"], prm["gap"])
        return (seg(align, 0.3, exact=True), seg(push, prm["push"], exact=True), seg(back, 0.6))

    _register(
        _name,
        f"the {('left', 'right')[_pusher]} hand strikes the ball towards "
        f"{'−y' if _pusher == 0 else '+y'}; the other hand catches it (stroke ``depth`` m "
        f"in ``push`` s, stopping ``gap`` m short of the catcher)",
        depth=0.05,
        push=0.3,
        gap=0.02,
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
