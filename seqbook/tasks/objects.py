"""Scripted tutors for the objects scene (Tani 2014, §III-B; Sugita & Tani 2005).

The mobile robot with its one-joint arm (:mod:`seqbook.robots.mobile_objects`) is taught three
behaviours on each of the three objects (left / centre / right, or by colour):

* **point**: turn to face the object, raise the arm straight ahead and hold it;
* **push**: turn to the object, drive into it with the arm at rest and push it on by
  ``push_distance`` (0.2 m);
* **hit**: turn to the object, stop ``arm_length − 0.03`` m from its centre (out of the body's
  reach), raise the arm to the left, swing it fast across the front, bring it back to rest.

Each tutor is a small state machine (phases ``turn`` → ``aim`` / ``go`` → ``raise`` →
``swing`` → ``done``) that reads the world's state (pose, arm angle, object positions, body
contacts) as a teacher watching the scene would. With an ``rng`` the tutor's own parameters
vary a little from demonstration to demonstration (turn gain, push distance and speed, the hit's
stopping distance and raised angle); ``varied_start`` draws small variations of the robot's
start pose and of the object positions. Without an ``rng`` the tutor is exactly the fixed
controller the library has always had. :meth:`ObjectsTutor.take_over` lets the tutor finish its
behaviour from wherever another controller (a learner) left the robot: data that show recovery
from a learner's own errors (DAgger-style).

For learning (Tani 2014, §III-B: 3 tutored trials of each of 18 sentences, with slight
variation of the object and start positions), :func:`demonstrations` records ``n`` varied
demonstrations of each (behaviour, target) pair as the 26-D perception, :func:`to_unit` /
:func:`from_unit` scale the perception into [0, 1] and back (``observation_bounds``),
:func:`command_from_prediction` is the adapter by which a network's predicted perception drives
the robot (its predicted wheel speeds become the wheel commands, its predicted arm angle the arm
rate), and :func:`succeeded` judges an episode from the simulation's events.

Examples
--------
>>> from seqbook.robots.mobile_objects import ObjectsScene, run_objects
>>> from seqbook.tasks.objects import tutor
>>> ep = run_objects(tutor("point", "left"), 160)
>>> ep["events"]["pointed"]
{'red'}
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seqbook._checks import check_finite_array, check_generator, check_int, check_nonnegative
from seqbook.robots.mobile_objects import (
    BEHAVIOURS,
    OBSERVATION_NAMES,
    ObjectsScene,
    ObjectsWorld,
    observation_bounds,
    run_objects,
)

__all__ = [
    "EVENT_OF",
    "Demonstrations",
    "ObjectsTutor",
    "TutorParams",
    "command_from_prediction",
    "demonstrations",
    "from_unit",
    "succeeded",
    "to_unit",
    "tutor",
    "varied_start",
]

#: the event of ``ObjectsWorld.events()`` that says a behaviour was done
EVENT_OF = {"point": "pointed", "push": "pushed", "hit": "struck"}


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


@dataclass(frozen=True)
class TutorParams:
    """The numbers of the scripted behaviours (defaults: the fixed tutor).

    Attributes
    ----------
    turn_gain : float
        Turn rate per radian of heading error [1/s] (limited to ±3 rad/s).
    aim_tol : float
        Heading error [rad] at which the turn ends.
    arm_gain : float
        Arm rate per radian of arm-angle error [1/s] (limited to the arm's maximum rate).
    push_distance, push_speed : float
        How far the body pushes after the first contact [m], at what speed [m/s].
    hit_margin : float
        The robot stops to hit at ``arm_length − hit_margin`` [m] from the object's centre.
    hit_raise : float
        Arm angle [rad] from which the swing starts (π/2: to the left).
    max_turn : float
        Limit of the turn rate [rad/s].
    drive_ramp : float
        Heading error [rad] below which a push or a hit already drives while it turns: the
        forward speed rises linearly from 0 at ``drive_ramp`` to the behaviour's full speed at
        ``aim_tol``, where the turn ends. 0 (the default, the fixed tutor): turn on the spot,
        then drive at full speed — a step in the speed at a heading error of ``aim_tol``, too
        small for a camera to see, so a learner cannot tell from its perception when the step
        comes. With a ramp the speed is a function of the heading error it sees.
    """

    turn_gain: float = 6.0
    aim_tol: float = np.deg2rad(1.0)
    arm_gain: float = 8.0
    push_distance: float = 0.2
    push_speed: float = 0.12
    hit_margin: float = 0.03
    hit_raise: float = np.pi / 2
    max_turn: float = 3.0
    drive_ramp: float = 0.0

    @classmethod
    def varied(
        cls, rng: np.random.Generator, *, spread: float = 1.0, base: TutorParams | None = None
    ) -> TutorParams:
        """Parameters with small random variation (standard deviations × ``spread``) around
        ``base`` (default: the fixed tutor's): turn gain 5 %, push distance 0.02 m, push speed
        0.01 m/s, hit margin 0.005 m, raised angle 0.08 rad; each clipped at ±2σ. Draws 5
        normals from ``rng``, in that order."""
        check_generator("rng", rng)
        check_nonnegative("spread", spread)
        z = np.clip(rng.normal(0.0, 1.0, 5), -2.0, 2.0) * spread
        d = cls() if base is None else base
        if not isinstance(d, TutorParams):
            raise TypeError(f"base must be TutorParams, got {type(d).__name__}")
        return cls(
            aim_tol=d.aim_tol,
            arm_gain=d.arm_gain,
            max_turn=d.max_turn,
            drive_ramp=d.drive_ramp,
            turn_gain=d.turn_gain * (1.0 + 0.05 * z[0]),
            push_distance=d.push_distance + 0.02 * z[1],
            push_speed=d.push_speed + 0.01 * z[2],
            hit_margin=d.hit_margin - 0.005 * z[3],
            hit_raise=d.hit_raise + 0.08 * z[4],
        )


class ObjectsTutor:
    """A scripted controller for one behaviour on one object of the objects scene.

    Call it as ``tutor(world) -> (v_left, v_right, arm_rate)`` (m/s, m/s, rad/s), as
    :func:`~seqbook.robots.mobile_objects.run_objects` does, or as a step-wise agent of
    ``seqbook.loop``: ``reset(world)``, then ``act(t, sensation) -> command`` of shape (1, 3)
    (a batch of the one robot of an ``ObjectsWorld``; ``world.step(command[0])``). The tutor
    reads the world it was reset with; ``sensation``, the 26 observations, is accepted and not
    used.

    Parameters
    ----------
    behaviour : {"point", "push", "hit"}
    target : str
        A place (left, centre, right) or a colour of ``scene``.
    scene : ObjectsScene, optional
    rng : numpy.random.Generator, optional
        Vary the tutor's parameters (``TutorParams.varied``); None: the fixed tutor.
    params : TutorParams, optional
        Explicit parameters (instead of ``rng``).
    """

    def __init__(
        self,
        behaviour: str,
        target: str,
        scene: ObjectsScene | None = None,
        *,
        rng: np.random.Generator | None = None,
        params: TutorParams | None = None,
    ):
        self.scene = sc = scene or ObjectsScene()
        if behaviour not in BEHAVIOURS:
            raise ValueError(f"unknown behaviour {behaviour!r}: expected one of {BEHAVIOURS}")
        if rng is not None and params is not None:
            raise ValueError("give rng= (random parameters) or params=, not both")
        self.behaviour, self.target = behaviour, target
        self.index = sc.object_index(target)
        if params is None:
            params = TutorParams() if rng is None else TutorParams.varied(rng)
        if not isinstance(params, TutorParams):
            raise TypeError(f"params must be TutorParams, got {type(params).__name__}")
        self.params = params
        self.world = None
        self._start()

    def __repr__(self) -> str:
        return f"ObjectsTutor({self.behaviour!r}, {self.target!r}, phase={self.phase!r})"

    def _start(self) -> None:
        self.phase, self.t_phase, self.contact_at = "turn", 0, None
        self._t = 0

    def reset(self, world: ObjectsWorld) -> None:
        """Start the behaviour from its first phase in ``world``."""
        if not isinstance(world, ObjectsWorld):
            raise TypeError(f"world must be an ObjectsWorld, got {type(world).__name__}")
        self.world = world
        self._start()

    def take_over(self, world: ObjectsWorld, *, turn_tol: float = 0.2) -> str:
        """Take over ``world`` wherever another controller left it, and finish the behaviour.

        The tutor reads the state it finds (heading error to the target, distance, arm angle,
        contacts and the world's events so far) and enters the phase a teacher would continue
        from: a heading error above ``turn_tol`` [rad] with the arm at rest (or, for a push,
        before any contact) → ``turn``; a point → ``aim`` (correct the heading while raising
        the arm); a push → ``go`` (the push is measured from the first contact seen from now
        on); a hit → ``go`` while farther than the stopping distance, else ``raise`` when the
        arm is above the raised angle, ``reraise`` (lift it to the raised angle first) when it
        is below, and ``done`` once the target was struck. Used to record demonstrations that
        show recovery from the states a learner actually reaches (DAgger-style data). The
        step counter of :meth:`act` restarts at 0. Returns the phase entered.
        """
        if not isinstance(world, ObjectsWorld):
            raise TypeError(f"world must be an ObjectsWorld, got {type(world).__name__}")
        check_nonnegative("turn_tol", turn_tol)
        self.world = world
        self._start()
        sc, prm, i = self.scene, self.params, self.index
        x, y, th = world.pose
        to = world.object_positions[i] - np.array([x, y])
        dist = float(np.hypot(*to))
        err = abs(float(_wrap(np.arctan2(to[1], to[0]) - th)))
        at_rest = world.arm_angle > 0.5 * (np.pi + prm.hit_raise)
        if self.behaviour == "point":
            ph = "turn" if (err > turn_tol and at_rest) else "aim"
        elif self.behaviour == "push":
            ph = "turn" if (err > turn_tol and not world.body_contact[i]) else "go"
        elif sc.colours[i] in world.events()["struck"]:
            ph = "done"
        elif dist > sc.arm_length - prm.hit_margin:
            ph = "turn" if (err > turn_tol and at_rest) else "go"
        elif world.arm_angle >= prm.hit_raise + 0.05:
            ph = "raise"
        else:
            ph = "reraise"
        self.phase = ph
        return ph

    def act(self, t: int, sensation=None) -> np.ndarray:
        """The command for step ``t`` (0, 1, 2, ... after ``reset``), shape (1, 3)."""
        if self.world is None:
            raise RuntimeError("call reset(world) before act()")
        if t != self._t:
            raise ValueError(f"act(t={t}) after {self._t} steps: call act for t = 0, 1, 2, ...")
        self._t += 1
        return np.array(self(self.world), dtype=float)[None]

    # ------------------------------------------------------------------ the behaviours
    def _arm_to(self, world, phi):
        sc = self.scene
        return float(
            np.clip(
                self.params.arm_gain * (phi - world.arm_angle), -sc.arm_max_rate, sc.arm_max_rate
            )
        )

    @staticmethod
    def _hit_speed(dist, stop):
        # a hit's approach: slows down near its stopping distance (0 once there)
        return 0.0 if dist <= stop else float(np.clip(2.0 * (dist - stop), 0.02, 0.15))

    def _drive(self, v, omega):
        # (v_l, v_r) for forward speed v and turn rate omega, scaled into the wheel limits
        spec = self.scene.robot
        vmax, b = spec.max_speed, spec.wheel_base
        vl, vr = v - omega * b / 2, v + omega * b / 2
        s = max(1.0, abs(vl) / vmax, abs(vr) / vmax)
        return vl / s, vr / s

    def __call__(self, world) -> tuple:
        sc, prm, i = self.scene, self.params, self.index
        arm_to, drive = self._arm_to, self._drive
        x, y, th = world.pose
        goal = world.object_positions[i]
        to = goal - np.array([x, y])
        dist = float(np.hypot(*to))
        err = float(_wrap(np.arctan2(to[1], to[0]) - th))
        ph = self.phase
        self.t_phase += 1
        omega = float(np.clip(prm.turn_gain * err, -prm.max_turn, prm.max_turn))
        stop = sc.arm_length - prm.hit_margin
        if ph == "turn":
            v = 0.0
            if prm.drive_ramp > prm.aim_tol and self.behaviour != "point":
                ramp = (prm.drive_ramp - abs(err)) / (prm.drive_ramp - prm.aim_tol)
                full = prm.push_speed if self.behaviour == "push" else self._hit_speed(dist, stop)
                v = full * float(np.clip(ramp, 0.0, 1.0))
            cmd = (*drive(v, omega), arm_to(world, np.pi))
            if abs(err) < prm.aim_tol:
                self.phase, self.t_phase = ("aim" if self.behaviour == "point" else "go"), 0
            return cmd
        if self.behaviour == "point":
            return (*drive(0.0, omega), arm_to(world, 0.0))
        if self.behaviour == "push":
            if ph == "go":
                if self.contact_at is None and world.body_contact[i]:
                    self.contact_at = world.pose[:2].copy()
                pushed = (
                    0.0
                    if self.contact_at is None
                    else float(np.linalg.norm(world.pose[:2] - self.contact_at))
                )
                if pushed > prm.push_distance:
                    self.phase = "done"
                return (*drive(prm.push_speed, omega), arm_to(world, np.pi))
            return (0.0, 0.0, arm_to(world, np.pi))
        # hit
        if ph == "go":
            if dist <= stop:
                self.phase, self.t_phase = "raise", 0
                return (0.0, 0.0, arm_to(world, np.pi))
            return (*drive(self._hit_speed(dist, stop), omega), arm_to(world, np.pi))
        if ph == "reraise":  # only after take_over: the arm below the raised angle
            if world.arm_angle > prm.hit_raise - 0.05:
                self.phase = "swing"
            return (0.0, 0.0, arm_to(world, prm.hit_raise))
        if ph == "raise":
            if world.arm_angle < prm.hit_raise + 0.05:
                self.phase = "swing"
            return (0.0, 0.0, arm_to(world, prm.hit_raise))
        if ph == "swing":
            if world.arm_angle < -np.pi / 4 + 0.05:
                self.phase = "done"
            return (0.0, 0.0, -sc.arm_max_rate)
        return (0.0, 0.0, arm_to(world, np.pi))  # back to rest: the arm does not point


def tutor(
    behaviour: str,
    target: str,
    scene: ObjectsScene | None = None,
    *,
    rng: np.random.Generator | None = None,
) -> ObjectsTutor:
    """A scripted controller ``f(world) -> (v_left, v_right, arm_rate)`` for one behaviour.

    See the module and :class:`ObjectsTutor` (which this returns: also a step-wise agent).

    Parameters
    ----------
    behaviour : {"point", "push", "hit"}
    target : str
        A place (left, centre, right) or a colour of ``scene``.
    scene : ObjectsScene, optional
    rng : numpy.random.Generator, optional
        Small variation of the tutor's parameters; None gives the fixed tutor.
    """
    return ObjectsTutor(behaviour, target, scene, rng=rng)


def varied_start(
    rng: np.random.Generator,
    scene: ObjectsScene | None = None,
    *,
    object_sigma: float = 0.01,
    position_sigma: float = 0.01,
    heading_sigma: float = np.deg2rad(3.0),
) -> tuple[np.ndarray, np.ndarray]:
    """A start pose and object positions with small variation, for ``run_objects``.

    Normal jitter (clipped at ±2σ) of the robot's home position (``position_sigma`` [m] in x
    and y), heading (``heading_sigma`` [rad]) and of each object's position
    (``object_sigma`` [m]). Draws 3 then 6 normals from ``rng``.

    Returns
    -------
    pose : ndarray, shape (3,)
    objects : ndarray, shape (3, 2)
        Left, centre, right object.

    Examples
    --------
    >>> import numpy as np
    >>> from seqbook.robots.mobile_objects import run_objects
    >>> from seqbook.tasks.objects import tutor, varied_start
    >>> g = np.random.default_rng(0)
    >>> pose, objects = varied_start(g)
    >>> ep = run_objects(tutor("hit", "right", rng=g), 160, pose=pose, objects=objects)
    >>> ep["events"]["struck"]
    {'green'}
    """
    check_generator("rng", rng)
    for name, v in (
        ("object_sigma", object_sigma),
        ("position_sigma", position_sigma),
        ("heading_sigma", heading_sigma),
    ):
        check_nonnegative(name, v)
    sc = scene or ObjectsScene()
    z = np.clip(rng.normal(0.0, 1.0, 3), -2.0, 2.0)
    pose = sc.home + np.array([position_sigma * z[0], position_sigma * z[1], heading_sigma * z[2]])
    objects = (
        sc.object_positions() + np.clip(rng.normal(0.0, 1.0, (3, 2)), -2.0, 2.0) * object_sigma
    )
    return pose, objects


# --------------------------------------------------------------------------------------------
# demonstrations, scaling, the adapter and the judge
# --------------------------------------------------------------------------------------------
N_OBS = len(OBSERVATION_NAMES)


def to_unit(observations, scene: ObjectsScene | None = None) -> np.ndarray:
    """The 26 observations (..., 26) scaled into [0, 1] by ``observation_bounds`` (clipped:
    a collision can briefly exceed the wheel-torque bound)."""
    obs = check_finite_array("observations", observations, shape=(..., N_OBS))
    lo, hi = observation_bounds(scene)
    return np.clip((obs - lo) / (hi - lo), 0.0, 1.0)


def from_unit(x, scene: ObjectsScene | None = None) -> np.ndarray:
    """Inverse of :func:`to_unit`: scaled perception (..., 26) back to world units."""
    x = check_finite_array("x", x, shape=(..., N_OBS))
    lo, hi = observation_bounds(scene)
    return lo + x * (hi - lo)


def command_from_prediction(
    y,
    sensation,
    scene: ObjectsScene | None = None,
    *,
    arm_gain: float | None = None,
    arm_deadband: float = 0.0,
) -> np.ndarray:
    """The agent adapter: a predicted perception (B, 26) in [0, 1] → commands (B, 3).

    The predicted wheel speeds (``wheel_left``, ``wheel_right``) are the wheel commands (the
    world senses the commanded wheel speeds a step later), clipped to the robot's top speed; the
    predicted arm angle is the set point of a position servo on the arm,
    ``arm_gain · (φ̂_{t+1} − φ_t)``, clipped to the arm's top rate. The default gain 1 / dt
    reaches the prediction in one step; a lower gain (e.g. the tutor's 8 /s) follows it over a
    few steps and does not turn every small wobble of the prediction into arm speed. A soft
    dead band ``d`` scales the servo by ``e² / (e² + d²)`` (``e = φ̂_{t+1} − φ_t``): errors
    well above ``d`` (a swing) are followed at the full gain, wobbles well below it hardly move
    the arm, so an arm held at an object stays still.

    Parameters
    ----------
    y : ndarray, shape (B, 26)
        Predicted next perception, scaled as :func:`to_unit`.
    sensation : ndarray, shape (B, 26)
        What the robot senses now, in world units (its arm angle ``φ_t`` is the last entry).
    scene : ObjectsScene, optional
    arm_gain : float, optional
        Servo gain [1/s] (default ``1 / dt``).
    arm_deadband : float
        Soft dead band ``d`` [rad] of the servo (default 0: none).

    Returns
    -------
    ndarray, shape (B, 3)
        ``(v_left, v_right, arm_rate)`` [m/s, m/s, rad/s].
    """
    sc = scene or ObjectsScene()
    if arm_gain is not None:
        check_nonnegative("arm_gain", arm_gain)
    d = check_nonnegative("arm_deadband", arm_deadband)
    y = check_finite_array("y", y, ndim=2, shape=(None, N_OBS))
    s = check_finite_array("sensation", sensation, ndim=2, shape=(y.shape[0], N_OBS))
    pred = from_unit(y, sc)
    vmax = sc.robot.max_speed
    wheels = np.clip(pred[:, 23:25], -vmax, vmax)
    err = pred[:, 25] - s[:, 25]
    rate = err / sc.robot.dt if arm_gain is None else arm_gain * err
    if d > 0:
        rate = rate * err**2 / (err**2 + d**2)
    rate = np.clip(rate, -sc.arm_max_rate, sc.arm_max_rate)
    return np.concatenate([wheels, rate[:, None]], axis=1)


def succeeded(events: dict, behaviour: str, target: str, scene: ObjectsScene | None = None):
    """Did an episode do ``behaviour`` to ``target`` and nothing else? (judged by the world)

    True when the behaviour's event (``EVENT_OF``) names exactly the target object and no other
    act (pointed / pushed / struck) happened to any object.

    Parameters
    ----------
    events : dict
        ``ObjectsWorld.events()`` of the episode.
    behaviour : {"point", "push", "hit"}
    target : str
        A place or a colour of ``scene``.
    """
    sc = scene or ObjectsScene()
    if behaviour not in BEHAVIOURS:
        raise ValueError(f"unknown behaviour {behaviour!r}: expected one of {BEHAVIOURS}")
    missing = [k for k in EVENT_OF.values() if k not in events]
    if missing:
        raise ValueError(f"events must be ObjectsWorld.events() (with {missing}), got {events!r}")
    colour = sc.colours[sc.object_index(target)]
    want = EVENT_OF[behaviour]
    others = [k for k in EVENT_OF.values() if k != want]
    return bool(events[want] == {colour} and not any(events[k] for k in others))


@dataclass(frozen=True)
class Demonstrations:
    """Recorded tutor demonstrations (B = tasks × n, task-major).

    Attributes
    ----------
    observations : ndarray, shape (B, T + 1, 26)
        What the robot sensed, in world units (``OBSERVATION_NAMES``).
    perception : ndarray, shape (B, T + 1, 26)
        The same scaled into [0, 1] (:func:`to_unit`): what a network learns.
    commands : ndarray, shape (B, T, 3)
    poses : ndarray, shape (B, T + 1, 3)
    objects : ndarray, shape (B, T + 1, 3, 2)
    behaviour, target : tuple of str, length B
    task : ndarray of int, shape (B,)
        Which (behaviour, target) pair each row shows.
    events : tuple of dict
        ``ObjectsWorld.events()`` of each demonstration.
    success : ndarray of bool, shape (B,)
        :func:`succeeded` of each demonstration.
    """

    observations: np.ndarray
    perception: np.ndarray
    commands: np.ndarray
    poses: np.ndarray
    objects: np.ndarray
    behaviour: tuple
    target: tuple
    task: np.ndarray
    events: tuple
    success: np.ndarray

    @property
    def B(self) -> int:
        return self.observations.shape[0]


def demonstrations(
    tasks,
    n: int,
    rng: np.random.Generator,
    *,
    n_steps: int = 150,
    scene: ObjectsScene | None = None,
    spread: float = 1.0,
    params: TutorParams | None = None,
    **start_variation,
) -> Demonstrations:
    """``n`` varied demonstrations of each (behaviour, target) pair by the scripted tutor.

    Each demonstration starts from :func:`varied_start` (small jitter of the robot's home pose
    and of the objects, ``start_variation`` passed on) and is shown by a tutor with varied
    parameters (``TutorParams.varied(rng, spread=spread)``), in a fresh pymunk space, for
    ``n_steps`` steps (the tutor holds still once done).

    Parameters
    ----------
    tasks : sequence of (behaviour, target)
        E.g. ``[("point", "left"), ("push", "red")]``.
    n : int
        Demonstrations per task (paper: 3).
    rng : numpy.random.Generator
    n_steps : int
        Steps per demonstration (0.05 s each; paper: "more than 100").
    scene : ObjectsScene, optional
    spread : float
        Scale of the tutor's parameter variation (0: the fixed tutor from varied starts).
    params : TutorParams, optional
        The tutor's parameters around which they vary (default: the fixed tutor's).

    Returns
    -------
    Demonstrations

    Examples
    --------
    >>> import numpy as np
    >>> d = demonstrations([("point", "red"), ("hit", "right")], 2, np.random.default_rng(0),
    ...                    n_steps=120)
    >>> d.perception.shape, d.task.tolist(), d.success.tolist()
    ((4, 121, 26), [0, 0, 1, 1], [True, True, True, True])
    """
    sc = scene or ObjectsScene()
    check_generator("rng", rng)
    n = check_int("n", n)
    n_steps = check_int("n_steps", n_steps)
    check_nonnegative("spread", spread)
    tasks = [tuple(t) for t in tasks]
    if not tasks:
        raise ValueError("tasks must hold at least one (behaviour, target) pair, got none")
    for t in tasks:
        if len(t) != 2:
            raise ValueError(f"each task must be a (behaviour, target) pair, got {t!r}")
        if t[0] not in BEHAVIOURS:
            raise ValueError(f"unknown behaviour {t[0]!r}: expected one of {BEHAVIOURS}")
        sc.object_index(t[1])
    keys = ("observations", "commands", "poses", "objects")
    rec = {k: [] for k in keys}
    beh, tgt, task, events, ok = [], [], [], [], []
    for k, (b, target) in enumerate(tasks):
        for _ in range(n):
            pose, objects = varied_start(rng, sc, **start_variation)
            prm = TutorParams.varied(rng, spread=spread, base=params)
            ep = run_objects(
                ObjectsTutor(b, target, sc, params=prm), n_steps, sc, pose, objects=objects
            )
            for key in keys:
                rec[key].append(ep[key])
            beh.append(b)
            tgt.append(target)
            task.append(k)
            events.append(ep["events"])
            ok.append(succeeded(ep["events"], b, target, sc))
    obs = np.stack(rec["observations"])
    return Demonstrations(
        observations=obs,
        perception=to_unit(obs, sc),
        commands=np.stack(rec["commands"]),
        poses=np.stack(rec["poses"]),
        objects=np.stack(rec["objects"]),
        behaviour=tuple(beh),
        target=tuple(tgt),
        task=np.array(task),
        events=tuple(events),
        success=np.array(ok),
    )
