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
controller the library has always had.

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

from seqbook._checks import check_generator, check_nonnegative
from seqbook.robots.mobile_objects import BEHAVIOURS, ObjectsScene, ObjectsWorld

__all__ = ["ObjectsTutor", "TutorParams", "tutor", "varied_start"]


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
    """

    turn_gain: float = 6.0
    aim_tol: float = np.deg2rad(1.0)
    arm_gain: float = 8.0
    push_distance: float = 0.2
    push_speed: float = 0.12
    hit_margin: float = 0.03
    hit_raise: float = np.pi / 2

    @classmethod
    def varied(cls, rng: np.random.Generator, *, spread: float = 1.0) -> TutorParams:
        """Parameters with small random variation (standard deviations × ``spread``):
        turn gain 5 %, push distance 0.02 m, push speed 0.01 m/s, hit margin 0.005 m, raised
        angle 0.08 rad; each clipped at ±2σ. Draws 5 normals from ``rng``, in that order."""
        check_generator("rng", rng)
        check_nonnegative("spread", spread)
        z = np.clip(rng.normal(0.0, 1.0, 5), -2.0, 2.0) * spread
        d = cls()
        return cls(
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
        omega = float(np.clip(prm.turn_gain * err, -3.0, 3.0))
        if ph == "turn":
            cmd = (*drive(0.0, omega), arm_to(world, np.pi))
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
        stop = sc.arm_length - prm.hit_margin
        if ph == "go":
            if dist <= stop:
                self.phase, self.t_phase = "raise", 0
                return (0.0, 0.0, arm_to(world, np.pi))
            v = float(np.clip(2.0 * (dist - stop), 0.02, 0.15))
            return (*drive(v, omega), arm_to(world, np.pi))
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
