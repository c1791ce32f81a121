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

The parts: ``primitive``, ``PRIMITIVES`` and ``TASKS`` (in :mod:`seqbook.tasks.primitives`,
a registry with one definition per primitive and the papers' tasks as primitive chains;
importable from here too), ``plan_demonstrations`` (the variation,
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

from dataclasses import dataclass, field, fields

import numpy as np

from seqbook._checks import check_generator, check_int, check_nonnegative
from seqbook.robots import humanoid as hum
from seqbook.tasks.minjerk import MinJerkSpline

# the primitives moved to seqbook.tasks.primitives; their names stay importable from here
from seqbook.tasks.primitives import (  # noqa: F401
    _REGISTRY,
    BALL_WAIT,
    EDGE_CLEAR,
    HOVER_UP,
    PRE_GAP,
    PRIMITIVES,
    SQUEEZE,
    TASKS,
    Context,
    Maker,
    Primitive,
    PrimitiveSpec,
    Segment,
    _as_primitives,
    _register,
    primitive,
)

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
        return self._q_cmd.copy()  # the caller may change its command; the plan stays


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
