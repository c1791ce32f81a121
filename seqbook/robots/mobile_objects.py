"""The objects scene of Tani (2014, Sec. III-B; Sugita & Tani 2005): a mobile robot with a
colour camera and a one-joint arm in front of a red, a blue and a green object.

The robot (the differential-drive disc of :mod:`seqbook.robots.mobile`) starts at home facing
north (+y). Three movable cylinders stand 0.6 m away at the left (35° to the left of the
heading), centre and right (35° to the right); by default red is left, blue centre and green
right (colour and place name the same object, as in the paper). The floor's friction is a
velocity damping of the objects.

The arm is a rod of length ``arm_length`` hinged at the robot's centre and swinging in the
horizontal plane; its angle ``phi`` is measured from the heading, anticlockwise (0 = straight
ahead, +pi/2 = left, rest at pi = pointing back), limited to [-pi/2, pi]. A motor drives the
arm's angular velocity (relative to the body) with a torque limit.

Each step returns 26 numbers (Tani 2014, Sec. III-B): 21 visual features (7 angular sectors
of a 1-D colour camera × 3 colours: the fraction of the sector's rays that first meet an
object of that colour; with ``ObjectsScene(camera_tuning="triangle")`` each sector weighs the
rays of an overlapping triangular receptive field instead, so that the features tell where in a
sector an object is), the average wheel torque, the arm torque, the two wheel speeds and the
arm angle (see :data:`OBSERVATION_NAMES`, :func:`observation_bounds`).

The simulation also judges what a behaviour did (:meth:`ObjectsWorld.events`): which object
the arm *pointed* at (the arm's ray meets it while the arm is held still for 1 s), which object
the body *pushed* (touched and moved by more than 5 cm) and which object the arm *struck*
(touched while swinging faster than 2 rad/s). :func:`run_objects` runs one episode in a fresh
space; the scripted tutors for point / push / hit live in :mod:`seqbook.tasks.objects`
(``seqbook.robots.mobile_objects.tutor`` still finds them).

Examples
--------
>>> from seqbook.robots.mobile_objects import OBSERVATION_NAMES, ObjectsWorld
>>> w = ObjectsWorld()
>>> w.observe().shape, OBSERVATION_NAMES[-1]
((26,), 'arm_angle')
>>> w.object_positions.round(3).tolist()[1]  # the centre object, 0.6 m ahead
[0.0, 0.6]
>>> w.step((0.05, 0.05, 0.0)); round(float(w.pose[1]), 4)  # a wheel command acts a step later
0.0
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pymunk

from seqbook.robots.mobile import CAT_OBJECT, CAT_ROBOT, CAT_WALL, RobotSpec, check_wheels

__all__ = [
    "CAMERA_TUNINGS",
    "COLOURS",
    "PLACES",
    "BEHAVIOURS",
    "OBSERVATION_NAMES",
    "ObjectsScene",
    "ObjectsWorld",
    "observation_bounds",
    "run_objects",
]

COLOURS = ("red", "blue", "green")
PLACES = ("left", "centre", "right")
BEHAVIOURS = ("point", "push", "hit")
N_SECTORS = 7
OBSERVATION_NAMES = tuple(
    [f"camera[{k}].{c}" for k in range(N_SECTORS) for c in COLOURS]
    + ["wheel_torque", "arm_torque", "wheel_left", "wheel_right", "arm_angle"]
)
CAMERA_TUNINGS = ("box", "triangle")
CAT_ARM = 0b1000
_T_WALL, _T_ROBOT, _T_OBJECT, _T_ARM = 1, 2, 3, 4


@dataclass(frozen=True)
class ObjectsScene:
    """Geometry and physics of the objects scene (lengths in m, angles in rad).

    Parameters
    ----------
    robot : RobotSpec
        The mobile robot (time step 0.05 s and mass 2 kg by default here).
    arena : (xmin, ymin, xmax, ymax)
        Walls around the scene.
    distance, spread : float
        Objects at ``distance`` from home, at ``+spread``, 0 and ``-spread`` from the heading.
    colours : tuple of str
        Colours of the objects at left, centre, right.
    object_radius, object_mass, damping : float
        Cylinders and their floor friction (``pymunk.Space.damping``: fraction of velocity
        kept after one second).
    arm_length, arm_mass, arm_max_rate, arm_max_torque : float
    wheel_radius : float
        For the wheel torque readout.
    fov, camera_range, rays_per_sector : camera field of view (centred on the heading),
        range and rays per sector.
    camera_tuning : {"box", "triangle"}
        How a sector's feature weighs its rays. ``"box"`` (default): the fraction of the
        sector's own rays that meet an object of the colour — an object anywhere inside the
        17° centre sector gives the same value, so heading errors of ±5° (wider than the ±3.8°
        within which the arm's ray meets an object at 0.6 m) look alike and their sign is lost.
        ``"triangle"``: overlapping receptive fields, each ray weighted ``1 − |a − c_k| / Δ``
        (``c_k`` the sector's centre, ``Δ`` the sector width; every ray of the field of view
        counts for the two nearest sectors) and the feature the weighted fraction of hits — a
        population code whose neighbouring sectors tell where in the sector the object is,
        and on which side.
    point_hold, point_rate, push_distance, hit_rate : event thresholds (s, rad/s, m, rad/s).
    """

    robot: RobotSpec = RobotSpec(dt=0.05, mass=2.0)
    arena: tuple = (-1.0, -0.4, 1.0, 1.3)
    distance: float = 0.6
    spread: float = np.deg2rad(35.0)
    colours: tuple = COLOURS
    object_radius: float = 0.04
    object_mass: float = 0.2
    damping: float = 0.02
    arm_length: float = 0.15
    arm_mass: float = 0.05
    arm_max_rate: float = 6.0
    arm_max_torque: float = 0.5
    wheel_radius: float = 0.02
    fov: float = np.deg2rad(120.0)
    camera_range: float = 1.5
    rays_per_sector: int = 5
    camera_tuning: str = "box"
    point_hold: float = 1.0
    point_rate: float = 0.3
    push_distance: float = 0.05
    hit_rate: float = 2.0

    def __post_init__(self):
        if self.camera_tuning not in CAMERA_TUNINGS:
            raise ValueError(
                f"camera_tuning must be one of {CAMERA_TUNINGS}, got {self.camera_tuning!r}"
            )
        if not isinstance(self.rays_per_sector, (int, np.integer)) or self.rays_per_sector < 1:
            raise ValueError(
                f"rays_per_sector must be a positive integer, got {self.rays_per_sector!r}"
            )
        if sorted(self.colours) != sorted(COLOURS):
            raise ValueError(f"colours must be a permutation of {COLOURS}, got {self.colours}")
        for name in (
            "distance",
            "object_radius",
            "object_mass",
            "arm_length",
            "arm_mass",
            "arm_max_rate",
            "arm_max_torque",
            "camera_range",
            "fov",
        ):
            v = getattr(self, name)
            if not np.isfinite(v) or v <= 0:
                raise ValueError(f"ObjectsScene.{name} must be positive, got {v}")

    @property
    def home(self) -> np.ndarray:
        return np.array([0.0, 0.0, np.pi / 2])

    def object_positions(self) -> np.ndarray:
        """Initial object centres, shape (3, 2), in the order left, centre, right."""
        a = self.home[2] + np.array([self.spread, 0.0, -self.spread])
        return self.distance * np.stack([np.cos(a), np.sin(a)], axis=1)

    def ray_angles(self) -> np.ndarray:
        """The camera's ray directions relative to the heading (rad), leftmost first."""
        n = N_SECTORS * self.rays_per_sector
        return self.fov / 2 - (np.arange(n) + 0.5) * self.fov / n

    def sector_weights(self) -> np.ndarray:
        """Weight of each ray in each sector's feature, shape (7, n_rays); rows sum to 1.

        ``"box"``: 1 / rays_per_sector on the sector's own rays; ``"triangle"``: ``1 − |a −
        c_k| / Δ`` (clipped at 0) over all rays, normalised (see ``camera_tuning``).
        """
        a = self.ray_angles()
        width = self.fov / N_SECTORS
        centres = self.fov / 2 - (np.arange(N_SECTORS) + 0.5) * width
        if self.camera_tuning == "box":
            w = np.arange(a.size)[None] // self.rays_per_sector == np.arange(N_SECTORS)[:, None]
            w = w.astype(float)
        else:
            w = np.clip(1.0 - np.abs(a[None] - centres[:, None]) / width, 0.0, None)
        return w / w.sum(axis=1, keepdims=True)

    def object_index(self, target: str) -> int:
        """Index (0 left, 1 centre, 2 right) of an object named by place or colour."""
        if target in PLACES:
            return PLACES.index(target)
        if target in self.colours:
            return self.colours.index(target)
        raise ValueError(
            f"unknown object {target!r}: expected a place {PLACES} or a colour {self.colours}"
        )


def observation_bounds(scene: ObjectsScene | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of the 26 observations (to scale them into [0, 1])."""
    sc = scene or ObjectsScene()
    r = sc.robot
    # wheels must at most stop the robot in one step: |torque| <= r_w m v_max / dt / 2
    tw = sc.wheel_radius * r.mass * 2 * r.max_speed / r.dt / 2
    lo = np.concatenate(
        [np.zeros(21), [-tw, -sc.arm_max_torque, -r.max_speed, -r.max_speed, -np.pi / 2]]
    )
    hi = np.concatenate([np.ones(21), [tw, sc.arm_max_torque, r.max_speed, r.max_speed, np.pi]])
    return lo, hi


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


class ObjectsWorld:
    """One robot with an arm and three objects in a fresh pymunk space.

    Parameters
    ----------
    scene : ObjectsScene, optional
    pose : ndarray, shape (3,), optional
        Start pose (default: home).
    arm_angle : float
        Start arm angle (default: rest, ``pi``).
    objects : array_like, shape (3, 2), optional
        Start positions of the left, centre and right object [m] (default
        ``scene.object_positions()``; e.g. jittered by ``seqbook.tasks.objects.varied_start``).

    Notes
    -----
    The interface a closed-loop runner uses: one robot per pymunk space (not batched; run
    several worlds for several robots) and a fresh world per episode (no ``reset``: pymunk
    caches contact impulses, see the module). ``observe()`` is the sensation, shape (26,)
    (``OBSERVATION_NAMES``; ``observation_bounds`` scales it to [0, 1]); ``step(command)``
    takes ``(v_left, v_right, arm_rate)`` [m/s, m/s, rad/s] and returns None; what happened is
    read from ``body_contact`` (3,) during the episode and judged by ``events()`` at its end.
    The scripted tutors are ``seqbook.tasks.objects.tutor`` (``reset(world)``, ``act(t, s)``).
    """

    def __init__(
        self,
        scene: ObjectsScene | None = None,
        pose=None,
        arm_angle: float = np.pi,
        objects=None,
    ):
        self.scene = sc = scene or ObjectsScene()
        spec = sc.robot
        pose = sc.home if pose is None else np.asarray(pose, dtype=float)
        if pose.shape != (3,) or not np.all(np.isfinite(pose)):
            raise ValueError(f"pose must be a finite (x, y, theta), got {pose!r}")
        if not (np.isfinite(arm_angle) and -np.pi / 2 <= arm_angle <= np.pi):
            raise ValueError(f"arm_angle must be in [-pi/2, pi], got {arm_angle}")
        x0, y0, x1, y1 = sc.arena
        if not (
            x0 + spec.radius <= pose[0] <= x1 - spec.radius
            and y0 + spec.radius <= pose[1] <= y1 - spec.radius
        ):
            raise ValueError(f"pose {pose[:2]} puts the robot inside or beyond the arena walls")
        obj0 = sc.object_positions() if objects is None else np.array(objects, dtype=float)
        if obj0.shape != (3, 2) or not np.all(np.isfinite(obj0)):
            raise ValueError(
                f"objects must be finite (x, y) of the left, centre and right object, shape "
                f"(3, 2), got {np.shape(objects)}"
            )
        r_o = sc.object_radius
        inside = (obj0[:, 0] - r_o >= x0) & (obj0[:, 0] + r_o <= x1)
        inside &= (obj0[:, 1] - r_o >= y0) & (obj0[:, 1] + r_o <= y1)
        if not inside.all():
            raise ValueError(f"objects {obj0.tolist()} must lie inside the arena {sc.arena}")
        apart = np.linalg.norm(obj0[:, None] - obj0[None], axis=-1) + 1e9 * np.eye(3)
        if apart.min() < 2 * r_o:
            raise ValueError(f"objects {obj0.tolist()} overlap each other")
        gap = np.linalg.norm(obj0 - pose[:2], axis=1).min()
        if gap < spec.radius + sc.object_radius:
            raise ValueError(f"pose {pose[:2]} overlaps an object (centre distance {gap:.3f} m)")
        self.t = 0
        self._wheels = np.zeros(2)
        self._arm_rate = 0.0
        self._v_cmd_prev = np.zeros(2)

        sp = pymunk.Space()  # fresh: no cached impulses from an earlier episode
        sp.collision_slop = spec.collision_slop
        sp.collision_bias = spec.collision_bias
        sp.damping = sc.damping  # floor friction of the objects (and the arm)
        self.space = sp
        corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        for a, b in zip(corners, corners[1:] + corners[:1]):
            s = pymunk.Segment(sp.static_body, a, b, 0.0)
            s.friction, s.elasticity = 0.5, 0.0
            s.filter, s.collision_type = pymunk.ShapeFilter(categories=CAT_WALL), _T_WALL
            sp.add(s)
        # robot body: velocity set from the wheels (infinite moment: contacts cannot spin it)
        body = pymunk.Body(spec.mass, float("inf"))
        body.position, body.angle = (pose[0], pose[1]), pose[2]
        body.velocity_func = self._velocity_func
        shape = pymunk.Circle(body, spec.radius)
        shape.friction, shape.elasticity = 0.0, 0.0
        shape.filter = pymunk.ShapeFilter(group=1, categories=CAT_ROBOT)
        shape.collision_type = _T_ROBOT
        sp.add(body, shape)
        self.body = body
        # arm: a rod hinged at the centre, driven by a rate motor, limited to [-pi/2, pi]
        L = sc.arm_length
        arm = pymunk.Body(sc.arm_mass, pymunk.moment_for_segment(sc.arm_mass, (0, 0), (L, 0), 0))
        arm.position, arm.angle = body.position, pose[2] + arm_angle
        rod = pymunk.Segment(arm, (0, 0), (L, 0), 0.008)
        rod.friction, rod.elasticity = 0.3, 0.0
        rod.filter = pymunk.ShapeFilter(group=1, categories=CAT_ARM)
        rod.collision_type = _T_ARM
        self.arm = arm
        self.motor = pymunk.SimpleMotor(body, arm, 0.0)
        self.motor.max_force = sc.arm_max_torque
        pivot = pymunk.PivotJoint(body, arm, body.position)
        limit = pymunk.RotaryLimitJoint(body, arm, -np.pi / 2, np.pi)
        sp.add(arm, rod, self.motor, pivot, limit)
        # objects
        self.objects = []
        for p in obj0:
            m, r = sc.object_mass, sc.object_radius
            ob = pymunk.Body(m, pymunk.moment_for_circle(m, 0, r))
            ob.position = tuple(p)
            c = pymunk.Circle(ob, r)
            c.friction, c.elasticity = 0.3, 0.0
            c.filter = pymunk.ShapeFilter(categories=CAT_OBJECT)
            c.collision_type = _T_OBJECT
            c.object_index = len(self.objects)
            sp.add(ob, c)
            self.objects.append(ob)
        self.start_positions = obj0.copy()
        # event bookkeeping
        self._body_touch = np.zeros(3, dtype=bool)
        self.body_contact = np.zeros(3, dtype=bool)  # ever touched by the body
        self.arm_strike_rate = np.zeros(3)  # fastest arm speed at a contact with each object
        self._still_steps = 0
        self._pointing = -1
        self.pointed_steps = np.zeros(3, dtype=int)  # longest still pointing, in steps
        self._run_len = 0
        sp.on_collision(_T_ROBOT, _T_OBJECT, pre_solve=self._robot_object)
        sp.on_collision(_T_ARM, _T_OBJECT, pre_solve=self._arm_object)
        self._camera_filter = pymunk.ShapeFilter(mask=CAT_WALL | CAT_OBJECT)
        self._rays = sc.ray_angles()
        self._sector_weights = sc.sector_weights()
        self._object_filter = pymunk.ShapeFilter(mask=CAT_WALL | CAT_OBJECT)
        self._arm_torque = 0.0
        self._wheel_torque = 0.0

    def __repr__(self) -> str:
        x, y, th = self.pose
        return (
            f"ObjectsWorld(t={self.t}, pose=({x:.3f}, {y:.3f}, {th:.3f}), "
            f"arm_angle={self.arm_angle:.3f}, colours={self.scene.colours})"
        )

    # ---------------------------------------------------------------- physics callbacks
    def _velocity_func(self, body, gravity, damping, dt):
        vl, vr = self._wheels
        v = 0.5 * (vl + vr)
        th = body.angle
        body.velocity = (v * np.cos(th), v * np.sin(th))
        body.angular_velocity = (vr - vl) / self.scene.robot.wheel_base

    def _robot_object(self, arbiter, space, data):
        self._body_touch[arbiter.shapes[1].object_index] = True

    def _arm_object(self, arbiter, space, data):
        i = arbiter.shapes[1].object_index
        self.arm_strike_rate[i] = max(self.arm_strike_rate[i], abs(self.arm_rate))

    # ---------------------------------------------------------------- state
    @property
    def pose(self) -> np.ndarray:
        b = self.body
        return np.array([b.position.x, b.position.y, b.angle])

    @property
    def arm_angle(self) -> float:
        """Arm angle relative to the heading (rad)."""
        return float(self.arm.angle - self.body.angle)

    @property
    def arm_rate(self) -> float:
        return float(self.arm.angular_velocity - self.body.angular_velocity)

    @property
    def object_positions(self) -> np.ndarray:
        """Current object centres, shape (3, 2) (left, centre, right)."""
        return np.array([(o.position.x, o.position.y) for o in self.objects])

    def arm_tip(self) -> np.ndarray:
        a = self.arm.angle
        return np.array(self.body.position) + self.scene.arm_length * np.array(
            [np.cos(a), np.sin(a)]
        )

    def camera(self) -> np.ndarray:
        """The 21 visual features: (7 sectors × 3 colours), sector 0 leftmost; shape (21,)."""
        sc = self.scene
        rays = self._rays
        x, y, th = self.pose
        hits = np.zeros((rays.size, 3))
        for j, a in enumerate(rays):  # pymunk answers one ray at a time
            end = (x + sc.camera_range * np.cos(th + a), y + sc.camera_range * np.sin(th + a))
            hit = self.space.segment_query_first((x, y), end, 0.0, self._camera_filter)
            if hit is not None and hasattr(hit.shape, "object_index"):
                hits[j, COLOURS.index(sc.colours[hit.shape.object_index])] = 1.0
        if sc.camera_tuning == "box":  # the sum in the order the library always used
            n = sc.rays_per_sector
            out = np.zeros((N_SECTORS, 3))
            for j in np.flatnonzero(hits.any(axis=1)):
                out[j // n] += hits[j] / n
            return out.reshape(-1)
        return (self._sector_weights @ hits).reshape(-1)

    def observe(self) -> np.ndarray:
        """The 26 observations (see :data:`OBSERVATION_NAMES`)."""
        return np.concatenate(
            [
                self.camera(),
                [
                    self._wheel_torque,
                    self._arm_torque,
                    self._wheels[0],
                    self._wheels[1],
                    self.arm_angle,
                ],
            ]
        )

    def pointing_at(self) -> int:
        """Index of the object the arm's ray meets first (within 1 m), or -1."""
        a = self.arm.angle
        p = np.array(self.body.position)
        d = np.array([np.cos(a), np.sin(a)])
        hit = self.space.segment_query_first(
            tuple(p + self.scene.arm_length * d), tuple(p + 1.0 * d), 0.0, self._object_filter
        )
        if hit is None or not hasattr(hit.shape, "object_index"):
            return -1
        return hit.shape.object_index

    # ---------------------------------------------------------------- stepping
    def step(self, command) -> None:
        """Advance one step with ``command = (v_left, v_right, arm_rate)`` (m/s, m/s, rad/s)."""
        sc, spec = self.scene, self.scene.robot
        c = np.asarray(command, dtype=float)
        if c.shape != (3,):
            raise ValueError(f"command must be (v_left, v_right, arm_rate), got shape {c.shape}")
        if not np.all(np.isfinite(c)):
            raise ValueError(f"command must be finite, got {c}")
        self._wheels = check_wheels(c[None, :2], 1, spec.max_speed, "command[:2] (wheels)")[0]
        if abs(c[2]) > sc.arm_max_rate * (1 + 1e-9):
            raise ValueError(
                f"command[2] (arm rate) must lie in [-{sc.arm_max_rate}, {sc.arm_max_rate}] "
                f"rad/s, got {c[2]}"
            )
        self.motor.rate = -c[2]  # pymunk's SimpleMotor drives w_a - w_b
        v_cmd = 0.5 * (self._wheels[0] + self._wheels[1])
        self._body_touch[:] = False
        self.space.step(spec.dt)
        self.t += 1
        # readouts: wheel torque from the force that keeps the commanded speed (acceleration
        # plus the push-back of contacts, along the heading), arm torque from the motor
        th = self.body.angle
        h = np.array([np.cos(th), np.sin(th)])
        v_after = np.array(self.body.velocity) @ h
        force = spec.mass * ((v_cmd - self._v_cmd_prev[0]) + (v_cmd - v_after)) / spec.dt
        self._v_cmd_prev[0] = v_cmd
        self._wheel_torque = sc.wheel_radius * force / 2
        self._arm_torque = -self.motor.impulse / spec.dt
        # events
        self.body_contact |= self._body_touch
        p = self.pointing_at() if abs(self.arm_rate) < sc.point_rate else -1
        self._run_len = self._run_len + 1 if (p >= 0 and p == self._pointing) else int(p >= 0)
        self._pointing = p
        if p >= 0:
            self.pointed_steps[p] = max(self.pointed_steps[p], self._run_len)

    def events(self) -> dict:
        """What the episode did, judged from the simulation.

        Returns
        -------
        dict with ``pointed``, ``pushed``, ``struck`` (sets of object colours), and the raw
        measures ``pointed_seconds`` (3,), ``displacement`` (3,) in m, ``body_contact`` (3,),
        ``strike_rate`` (3,) in rad/s, in the order left, centre, right.
        """
        sc = self.scene
        disp = np.linalg.norm(self.object_positions - self.start_positions, axis=1)
        held = self.pointed_steps * sc.robot.dt
        names = sc.colours
        return {
            "pointed": {names[i] for i in range(3) if held[i] >= sc.point_hold - 1e-9},
            "pushed": {
                names[i] for i in range(3) if self.body_contact[i] and disp[i] > sc.push_distance
            },
            "struck": {names[i] for i in range(3) if self.arm_strike_rate[i] >= sc.hit_rate},
            "pointed_seconds": held,
            "displacement": disp,
            "body_contact": self.body_contact.copy(),
            "strike_rate": self.arm_strike_rate.copy(),
        }


# --------------------------------------------------------------------------- tutors
def __getattr__(name: str):
    """``tutor`` moved to :mod:`seqbook.tasks.objects` (robots hold worlds, tasks hold tutors);
    the old path keeps working through this lazy re-export (no import at module load, so
    ``robots`` does not depend on ``tasks``)."""
    if name == "tutor":
        from seqbook.tasks.objects import tutor  # noqa: PLC0415 (the re-export stub)

        return tutor
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def run_objects(
    controller: Callable,
    n_steps: int,
    scene: ObjectsScene | None = None,
    pose=None,
    *,
    objects=None,
) -> dict:
    """Run one episode of the objects scene in a fresh pymunk space.

    Parameters
    ----------
    controller : callable
        ``controller(world) -> (v_left, v_right, arm_rate)``; it may read the world's state
        (a tutor) or only ``world.observe()`` (a learned model).
    n_steps : int
    scene, pose, objects
        As for :class:`ObjectsWorld`.

    Returns
    -------
    dict with ``observations`` (n_steps + 1, 26), ``commands`` (n_steps, 3), ``poses``
    (n_steps + 1, 3), ``arm_angle`` (n_steps + 1,), ``objects`` (n_steps + 1, 3, 2) and
    ``events`` (see :meth:`ObjectsWorld.events`).
    """
    if not isinstance(n_steps, (int, np.integer)) or n_steps < 0:
        raise ValueError(f"n_steps must be a non-negative integer, got {n_steps!r}")
    world = ObjectsWorld(scene, pose, objects=objects)
    obs = np.empty((n_steps + 1, len(OBSERVATION_NAMES)))
    cmd = np.empty((n_steps, 3))
    poses = np.empty((n_steps + 1, 3))
    arm = np.empty(n_steps + 1)
    objs = np.empty((n_steps + 1, 3, 2))
    obs[0], poses[0], arm[0], objs[0] = (
        world.observe(),
        world.pose,
        world.arm_angle,
        world.object_positions,
    )
    for t in range(n_steps):
        cmd[t] = controller(world)
        world.step(cmd[t])
        obs[t + 1], poses[t + 1] = world.observe(), world.pose
        arm[t + 1], objs[t + 1] = world.arm_angle, world.object_positions
    return {
        "observations": obs,
        "commands": cmd,
        "poses": poses,
        "arm_angle": arm,
        "objects": objs,
        "events": world.events(),
    }
