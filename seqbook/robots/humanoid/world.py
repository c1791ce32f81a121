"""The humanoid's table world: ``HumanoidWorld`` (B worlds at once) and its ``WorldParams``.

See :mod:`seqbook.robots.humanoid` for the rules of the world.

Examples
--------
>>> from seqbook.robots.humanoid import HOME, HumanoidWorld
>>> w = HumanoidWorld(2, object_xy=[[0.16, 0.04], [0.16, -0.04]])
>>> w.obj_pos.round(3).tolist()  # resting on the table top (z = 0.22 + 0.03)
[[0.16, 0.04, 0.25], [0.16, -0.04, 0.25]]
>>> ev = w.step(HOME)
>>> ev["touch_left"].tolist(), w.t
([False, False], 1)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seqbook._checks import check_choice, check_in_range, check_int
from seqbook.robots.humanoid.body import _SIDE, HOME
from seqbook.robots.humanoid.events import EVENTS
from seqbook.robots.humanoid.joints import _as_float, check_arm_joints, scale_joints
from seqbook.robots.humanoid.kinematics import fk_hands, look_at

__all__ = ["DEFAULT_OBJECT_XY", "HumanoidWorld", "WorldParams"]

DEFAULT_OBJECT_XY = np.array([0.16, 0.0])


@dataclass(frozen=True)
class WorldParams:
    """Geometry and physics of the table world (metres, seconds, radians).

    Attributes
    ----------
    table_z : float
        Height of the table top.
    table_x, table_y : tuple of float
        Extent of the table top.
    box_size : tuple of float
        Box edge lengths along x, y, z; the hands grasp it at its ±y faces.
    ball_radius, hand_radius : float
    touch_tol : float
        A hand touches the object when their surfaces are closer than this.
    grasp_tol, release_tol : float
        Surface gap allowed for grasping and (larger, hysteresis) for keeping hold.
    clap_tol : float
        Hand surfaces closer than this count as a clap.
    gravity, mu_roll, rim_restitution : float
        Gravity [m/s²], rolling friction (deceleration ``mu_roll · gravity``), rim bounce.
    palm : float
        Half-width [m] of the flat palm with which a hand pushes a rolling ball: the hand is
        then a vertical paddle of half-width ``palm`` along x and z (thickened by
        ``hand_radius``) and a ball it meets within that width is pushed straight along y.
        0 (default): the hand pushes the ball as the sphere it is, and a push off the ball's
        centre line deflects the ball sideways (see ``HumanoidWorld._ball_contacts``).
    push_box : bool
        Whether a hand pushes a free box resting on the table (default False: a hand passes
        into the box, and only a grasp moves it). With True, a hand whose surface presses
        into the box (its centre still outside) slides the box over the table along the
        horizontal part of the contact normal until the surfaces touch, as a hand pushes a
        box (a hand at a side face pushes it sideways, one on the top does not move it);
        pressed from both sides the box sits midway between the hands (a squeeze, which the
        grasp check may turn into a grasp). A box is never pushed while held or in the air.
        See ``HumanoidWorld._push_box``.
    dt : float
        Duration of one control step [s].
    n_sub : int
        Physics sub-steps per control step (grasp checks, ball contacts and rolling).
    cross_band : float
        Half-width of the band around ``y = 0`` that a crossing of the centre line must clear.
    """

    table_z: float = 0.22
    table_x: tuple = (0.08, 0.40)
    table_y: tuple = (-0.25, 0.25)
    table_thickness: float = 0.02
    box_size: tuple = (0.05, 0.08, 0.06)
    ball_radius: float = 0.03
    hand_radius: float = 0.015
    touch_tol: float = 0.005
    grasp_tol: float = 0.006
    release_tol: float = 0.02
    clap_tol: float = 0.005
    gravity: float = 9.81
    mu_roll: float = 0.03
    rim_restitution: float = 0.3
    palm: float = 0.0
    push_box: bool = False
    dt: float = 0.1
    n_sub: int = 10
    cross_band: float = 0.01


class HumanoidWorld:
    """``B`` copies of the humanoid at its table with one object each (box or ball).

    Parameters
    ----------
    batch : int
        Number of independent worlds ``B``.
    obj : {"box", "ball"}
        The object on the table.
    object_xy : array_like, shape (2,) or (B, 2), optional
        Object position on the table [m] (default ``DEFAULT_OBJECT_XY``).
    q0 : array_like, shape (8,) or (B, 8), optional
        Initial arm joints (default ``HOME``).
    gain : float
        Position-controller gain in (0, 1]: ``q ← q + gain (target − q)``.
    head_gain : float
        Head tracking gain in (0, 1].
    params : WorldParams
        Geometry and physics.

    Attributes
    ----------
    q : ndarray, shape (B, 8)
        Arm joints [rad].
    head : ndarray, shape (B, 2)
        Head pan and tilt [rad].
    obj_pos, obj_vel : ndarray, shape (B, 3)
        Object centre [m] and velocity [m/s].
    held : ndarray of bool, shape (B,)
    hands : ndarray, shape (B, 2, 3)
        Hand centres [m].
    t : int
        Steps taken.

    Notes
    -----
    The interface a closed-loop runner (``seqbook.loop``) uses, every array batched over ``B``:

    * ``B`` — the number of worlds;
    * ``reset(object_xy=None, q0=None)`` — a fresh episode (object at rest, arms at ``q0``);
    * ``sense()`` — the sensation, shape (B, 10) in [0, 1]: head pan and tilt (vision) and the
      8 arm joints (proprioception), scaled by ``scale_joints``; ``sense_ball()`` (B, 3) adds
      the ball position scaled by ``ball_scale()`` (the 11-D input of Tani 2014's ball play);
    * ``step(target_joints)`` — the command, arm joint targets [rad] of shape (B, 8) (or
      (8,) for all) inside ``ARM_LIMITS`` (``unscale_joints(s)[..., 2:]`` turns a predicted
      sensation ``s`` into one); returns the step's events, a dict of (B,) bool arrays with the
      keys of ``EVENTS`` and ``held``;
    * ``state()`` — a copy of everything, including the event counters ``n_<event>`` (B,);
    * perturbations between steps: ``displace_object(...)``, ``displace_ball(...)``.

    Examples
    --------
    >>> from seqbook.robots.humanoid import HOME, HumanoidWorld
    >>> w = HumanoidWorld(3)
    >>> w.sense().shape
    (3, 10)
    >>> ev = w.step(HOME)
    >>> sorted(ev)
    ['clap', 'cross', 'grasp', 'held', 'land', 'release', 'touch_left', 'touch_right']
    >>> ev["held"].shape
    (3,)
    """

    def __init__(
        self,
        batch: int = 1,
        obj: str = "box",
        object_xy=None,
        q0=None,
        gain: float = 1.0,
        head_gain: float = 1.0,
        params: WorldParams | None = None,
    ):
        self.B = check_int("batch", batch)
        self.obj = check_choice("obj", obj, ("box", "ball"))
        self.gain = check_in_range("gain", gain, 0.0, 1.0, closed="right")
        self.head_gain = check_in_range("head_gain", head_gain, 0.0, 1.0, closed="right")
        if params is not None and not isinstance(params, WorldParams):
            raise TypeError(f"params must be a WorldParams, got {type(params).__name__}")
        self.p = WorldParams() if params is None else params
        if not (np.isfinite(self.p.palm) and self.p.palm >= 0.0):
            raise ValueError(
                f"WorldParams.palm (the half-width of a hand's palm) must be a finite number "
                f">= 0 [m], got {self.p.palm!r}"
            )
        self.reset(object_xy=object_xy, q0=q0)

    def __repr__(self) -> str:
        return (
            f"HumanoidWorld(B={self.B}, obj={self.obj!r}, gain={self.gain:g}, "
            f"head_gain={self.head_gain:g}, t={self.t}, held={int(self.held.sum())}/{self.B})"
        )

    # ----------------------------------------------------------------------------------------
    @property
    def half_extent(self) -> np.ndarray:
        """Half sizes of the object along x, y, z [m], shape (3,)."""
        if self.obj == "box":
            return 0.5 * np.asarray(self.p.box_size, dtype=float)
        return np.full(3, self.p.ball_radius)

    def on_table(self, xy) -> np.ndarray:
        """Whether points ``xy`` (..., 2) lie over the table top, shape (...)."""
        xy = np.asarray(xy, dtype=float)
        (x0, x1), (y0, y1) = self.p.table_x, self.p.table_y
        return (xy[..., 0] >= x0) & (xy[..., 0] <= x1) & (xy[..., 1] >= y0) & (xy[..., 1] <= y1)

    def rest_z(self, xy) -> np.ndarray:
        """Height of the object centre when it rests at ``xy`` (table or floor), shape (...)."""
        hz = self.half_extent[2]
        return np.where(self.on_table(xy), self.p.table_z + hz, hz)

    def _check_table_xy(self, xy, n: int, name: str = "object_xy") -> np.ndarray:
        """Object positions of shape (2,) or (1 or n, 2) on the table, as an (n, 2) copy."""
        xy = _as_float(xy, name, 2)
        if xy.ndim > 2 or (xy.ndim == 2 and xy.shape[0] not in (1, n)):
            raise ValueError(f"{name} must have shape (2,) or ({n}, 2), got {xy.shape}")
        xy = np.broadcast_to(xy, (n, 2)).copy()
        if not np.isfinite(xy).all():
            raise ValueError(f"{name} contains NaN or inf")
        h = self.half_extent
        (x0, x1), (y0, y1) = self.p.table_x, self.p.table_y
        inside = (
            (xy[:, 0] - h[0] >= x0)
            & (xy[:, 0] + h[0] <= x1)
            & (xy[:, 1] - h[1] >= y0)
            & (xy[:, 1] + h[1] <= y1)
        )
        if not inside.all():
            b = int(np.argmin(inside))
            raise ValueError(
                f"{name}[{b}] = {xy[b].tolist()} puts the {self.obj} off the table "
                f"(x in {self.p.table_x}, y in {self.p.table_y} for its centre minus/plus "
                f"its half size {h[:2].tolist()})"
            )
        return xy

    def reset(self, object_xy=None, q0=None) -> None:
        """Put the arms at ``q0`` and the object at rest at ``object_xy`` (see the class)."""
        B = self.B
        xy = self._check_table_xy(DEFAULT_OBJECT_XY if object_xy is None else object_xy, B)
        q = check_arm_joints(HOME if q0 is None else q0, "q0")
        if q.ndim > 2 or (q.ndim == 2 and q.shape[0] not in (1, B)):
            raise ValueError(f"q0 must have shape (8,) or ({B}, 8), got {q.shape}")
        self.q = np.broadcast_to(q, (B, 8)).copy()
        self.hands = fk_hands(self.q)
        self.obj_pos = np.concatenate([xy, self.rest_z(xy)[:, None]], axis=1)
        self.obj_vel = np.zeros((B, 3))
        self.held = np.zeros(B, dtype=bool)
        self.grip_offset = np.zeros((B, 3))
        self.head = look_at(self.obj_pos)
        self.side = np.sign(np.where(np.abs(xy[:, 1]) > self.p.cross_band, xy[:, 1], 0.0))
        self.counts = {f"n_{e}": np.zeros(B, dtype=int) for e in EVENTS}
        self.last = {e: np.zeros(B, dtype=bool) for e in EVENTS}
        self.t = 0

    # ----------------------------------------------------------------------------------------
    def joints(self) -> np.ndarray:
        """Head and arm joints [rad], shape (B, 10) (order ``JOINT_NAMES``)."""
        return np.concatenate([self.head, self.q], axis=1)

    def sense(self) -> np.ndarray:
        """The 10 sensations of the papers, scaled to [0, 1]: 2 head angles (vision) and
        8 arm joints (proprioception); ``unscale_joints`` inverts it. Shape (B, 10)."""
        return scale_joints(self.joints())

    def ball_scale(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lo, hi)`` of shape (3,) mapping the ball position to [0, 1] in ``sense_ball``:
        the table's x and y range, and z from the table top to 0.15 m above it."""
        lo = np.array([self.p.table_x[0], self.p.table_y[0], self.p.table_z])
        hi = np.array([self.p.table_x[1], self.p.table_y[1], self.p.table_z + 0.15])
        return lo, hi

    def sense_ball(self) -> np.ndarray:
        """Object (ball) position scaled by ``ball_scale`` to [0, 1] over the table, (B, 3)."""
        lo, hi = self.ball_scale()
        return (self.obj_pos - lo) / (hi - lo)

    def state(self) -> dict:
        """Copy of the world state as plain arrays (a dict of ndarrays)."""
        out = {
            "q": self.q.copy(),
            "head": self.head.copy(),
            "hands": self.hands.copy(),
            "obj_pos": self.obj_pos.copy(),
            "obj_vel": self.obj_vel.copy(),
            "held": self.held.copy(),
            "t": np.array(self.t),
        }
        out.update({k: v.copy() for k, v in self.counts.items()})
        out.update({k: v.copy() for k, v in self.last.items()})
        return out

    # ----------------------------------------------------------------------------------------
    def _touching(self, hands: np.ndarray, tol: float) -> np.ndarray:
        """Whether each hand's surface is within ``tol`` of the object's, shape (B, 2)."""
        rel = hands - self.obj_pos[:, None, :]
        if self.obj == "box":
            h = self.half_extent
            outside = np.maximum(np.abs(rel) - h, 0.0)
            dist = np.linalg.norm(outside, axis=-1)
        else:
            dist = np.linalg.norm(rel, axis=-1) - self.p.ball_radius
        return dist <= self.p.hand_radius + tol

    def _grip_ok(self, hands: np.ndarray, tol: float, squeeze: float) -> np.ndarray:
        """Left hand on the +y side and right hand on the -y side of the object, each with a
        surface gap in [-squeeze, tol], shape (B,)."""
        rel = hands - self.obj_pos[:, None, :]
        r = self.p.hand_radius
        if self.obj == "box":
            h = self.half_extent
            face = h[1] + r
            gap = _SIDE * rel[..., 1] - face  # (B, 2) signed gap to the own side face
            in_face = (np.abs(rel[..., 0]) <= h[0] + tol) & (np.abs(rel[..., 2]) <= h[2] + tol)
            ok = (gap <= tol) & (gap >= -squeeze) & in_face
        else:
            d = np.linalg.norm(rel, axis=-1)
            gap = d - self.p.ball_radius - r
            sideways = _SIDE * rel[..., 1] >= 0.7 * d
            ok = (gap <= tol) & (gap >= -squeeze) & sideways
        return ok.all(axis=-1)

    def step(self, target_joints) -> dict:
        """Advance every world by one control step.

        The step runs in named phases: ``_move`` (the position controller sets the joints;
        the hands' path over the step follows), then ``n_sub`` physics sub-steps, each of
        ``_push_box`` (a box world with ``WorldParams.push_box`` only), ``_grip`` (grasp and
        release), ``_free_motion`` (fall, and for a ball the hand
        contacts (``_ball_contacts``), rolling friction and the rim) and ``_place`` (held or
        free), then ``_settle_box``, ``_track_head`` and ``_events``.

        Parameters
        ----------
        target_joints : array_like, shape (B, 8) or (8,)
            Desired arm joints [rad], inside ``ARM_LIMITS``.

        Returns
        -------
        dict of ndarray of bool, shape (B,)
            This step's events: ``touch_left``, ``touch_right``, ``clap`` (contacts now),
            ``held`` (object held after the step), ``grasp``, ``release``, ``land``,
            ``cross`` (onsets during the step).

        Raises
        ------
        ValueError
            Wrong shape, NaN, or a target outside a joint limit (the message names the joint).
        """
        target = self._check_target(target_joints)
        p = self.p
        hands_old, hands_new, hand_vel = self._move(target)
        onsets = {e: np.zeros(self.B, dtype=bool) for e in ("grasp", "release", "land")}
        sub_dt = p.dt / p.n_sub
        for k in range(1, p.n_sub + 1):
            hands = hands_old + (k / p.n_sub) * (hands_new - hands_old)
            if p.push_box and self.obj == "box":
                self._push_box(hands)
            held_pos, vel_held = self._grip(hands, sub_dt, onsets)
            pos, vel = self._free_motion(hands, hand_vel, sub_dt, onsets)
            self._place(held_pos, vel_held, pos, vel)
        self._settle_box()
        self.hands = hands_new
        self._track_head()
        return self._events(hands_new, onsets)

    # ---------------------------------------------------------------- perturbations
    def _worlds(self, worlds) -> np.ndarray:
        """Indices (sorted, unique) of the worlds named by ``worlds`` (None: all)."""
        if worlds is None:
            return np.arange(self.B)
        w = np.asarray(worlds)
        if w.dtype == bool:
            if w.shape != (self.B,):
                raise ValueError(f"worlds as a mask must have shape ({self.B},), got {w.shape}")
            return np.flatnonzero(w)
        if w.dtype.kind not in "iu" or w.ndim > 1:
            raise TypeError(
                f"worlds must be None, an index, a list of indices or a bool mask of shape "
                f"({self.B},), got {worlds!r}"
            )
        w = np.atleast_1d(w)
        if w.size and (w.min() < -self.B or w.max() >= self.B):
            raise ValueError(f"worlds must be indices in [0, {self.B}), got {w.tolist()}")
        return np.unique(w % self.B)

    def displace_object(self, offset=None, *, to=None, velocity=None, worlds=None) -> None:
        """Move the object by hand, between two steps (a perturbation of the experimenter).

        Exactly one of ``offset`` (a horizontal shift) and ``to`` (a new horizontal position)
        is given. The object keeps its height above what it rests on: a resting object rests
        at the new place (table top), a falling one keeps falling. A held object is taken out
        of the hands (``held`` becomes False; no ``release`` event is counted, since the robot
        did not let go) and falls from where it is put. Moving the object across the centre
        line is not counted as a ``cross`` event. The head follows at the next step (the
        sensation changes one step later, as a camera that tracks the object would see it).

        Parameters
        ----------
        offset : array_like, shape (2,) or (n, 2), optional
            Shift ``(dx, dy)`` [m] in the world frame (x forward, y to the robot's left).
        to : array_like, shape (2,) or (n, 2), optional
            New position ``(x, y)`` [m] of the object centre.
        velocity : array_like, shape (2,) or (n, 2), optional
            New horizontal velocity [m/s] (a ball only; a box has no sliding and is left at
            rest). Default: the object is put down at rest (velocity 0).
        worlds : int, sequence of int or bool array of shape (B,), optional
            Which of the ``B`` worlds to perturb (default all); ``n`` is their number.

        Raises
        ------
        ValueError
            Neither or both of ``offset`` and ``to``; a new position off the table; a velocity
            for a box; wrong shapes or NaN.

        Examples
        --------
        >>> from seqbook.robots.humanoid import HumanoidWorld
        >>> w = HumanoidWorld(2, object_xy=[0.16, 0.0])
        >>> w.displace_object([0.0, 0.02], worlds=1)  # 2 cm to the left in world 1
        >>> w.obj_pos[:, :2].round(3).tolist()
        [[0.16, 0.0], [0.16, 0.02]]
        """
        if (offset is None) == (to is None):
            raise ValueError("displace_object needs exactly one of offset= and to=")
        idx = self._worlds(worlds)
        n = idx.size
        if n == 0:
            return
        if offset is not None:
            d = _as_float(offset, "offset", 2)
            if d.ndim > 2 or (d.ndim == 2 and d.shape[0] not in (1, n)):
                raise ValueError(f"offset must have shape (2,) or ({n}, 2), got {d.shape}")
            if not np.isfinite(d).all():
                raise ValueError("offset contains NaN or inf")
            xy = self._check_table_xy(self.obj_pos[idx, :2] + d, n, "the displaced object")
        else:
            xy = self._check_table_xy(to, n, "to")
        v = np.zeros((n, 2))
        if velocity is not None:
            if self.obj != "ball":
                raise ValueError(
                    "velocity= is for a ball (a box does not slide); got a velocity for a box"
                )
            v = _as_float(velocity, "velocity", 2)
            if v.ndim > 2 or (v.ndim == 2 and v.shape[0] not in (1, n)):
                raise ValueError(f"velocity must have shape (2,) or ({n}, 2), got {v.shape}")
            if not np.isfinite(v).all():
                raise ValueError("velocity contains NaN or inf")
            v = np.broadcast_to(v, (n, 2))
        old = self.obj_pos[idx]
        # height above what the object rests on, kept (0 for a resting object)
        above = old[:, 2] - self.rest_z(old[:, :2])
        self.obj_pos[idx, :2] = xy
        self.obj_pos[idx, 2] = self.rest_z(xy) + above
        resting = above <= 1e-9
        self.obj_vel[idx, :2] = v
        self.obj_vel[idx, 2] = np.where(resting, 0.0, self.obj_vel[idx, 2])
        self.held[idx] = False
        self.grip_offset[idx] = 0.0
        y = xy[:, 1]
        side_now = np.where(y > self.p.cross_band, 1.0, np.where(y < -self.p.cross_band, -1.0, 0.0))
        self.side[idx] = np.where(side_now != 0, side_now, self.side[idx])

    def displace_ball(self, offset=None, *, to=None, velocity=None, worlds=None) -> None:
        """``displace_object`` for a ball world: shift or place the ball and optionally give it
        a horizontal velocity [m/s] (the unexpected nudge of Tani 2014, §III-A, Fig. 4).

        Examples
        --------
        >>> from seqbook.robots.humanoid import HOME, HumanoidWorld
        >>> w = HumanoidWorld(1, obj="ball", object_xy=[0.2, 0.1])
        >>> w.displace_ball(velocity=[0.0, -0.3], offset=[0.0, 0.0])
        >>> for _ in range(10):
        ...     _ = w.step(HOME)
        >>> bool(w.obj_pos[0, 1] < 0.1)  # it rolled towards the centre line
        True
        """
        if self.obj != "ball":
            raise ValueError(
                f"displace_ball needs a world with obj='ball', this one has {self.obj!r}"
            )
        self.displace_object(offset, to=to, velocity=velocity, worlds=worlds)

    # ---------------------------------------------------------------- the phases of a step
    def _check_target(self, target_joints) -> np.ndarray:
        """Checked joint targets, shape (8,) or (1 or B, 8)."""
        target = check_arm_joints(target_joints, "target_joints")
        if target.ndim > 2 or (target.ndim == 2 and target.shape[0] not in (1, self.B)):
            raise ValueError(
                f"target_joints must have shape (8,) or ({self.B}, 8), got {target.shape}"
            )
        return target

    def _move(self, target: np.ndarray):
        """Position controller; returns the hands before and after [m] and their velocity."""
        # position controller (Tani et al. 2008 §5: the robot moves at a fraction of the gain)
        self.q = self.q + self.gain * (target - self.q)
        hands_old = self.hands
        hands_new = fk_hands(self.q)
        hand_vel = (hands_new - hands_old) / self.p.dt  # (B, 2, 3)
        return hands_old, hands_new, hand_vel

    def _push_box(self, hands: np.ndarray) -> None:
        """The hands push a free box resting on the table over the table (``WorldParams.push_box``).

        Each hand is a sphere of radius ``r`` (``hand_radius``) whose centre lies outside the
        box: its contact normal ``n`` points from the box's nearest point to the centre, at a
        distance ``d < r`` (the penetration is ``r − d``). The box, held down by the table,
        moves only horizontally: by ``−(r − d) n_xy`` for one pressing hand (so a hand at a ±y
        face pushes the box along y until the surfaces touch, one at the front face pushes it
        forward, one on the top, ``n_xy = 0``, does not move it), by the mean of the two
        hands' moves when both press (squeezed from both sides the box sits midway and the two
        penetrations are equal: a squeeze, which ``_grip`` may turn into a grasp). A hand whose
        centre is inside the box passes into it, as without pushing. The move is quasi-static
        (the box stops with the hand) and happens at the sub-step's hand positions, before
        the grasp check.
        """
        r = self.p.hand_radius
        h = self.half_extent
        rest = self.rest_z(self.obj_pos[:, :2])
        free = ~self.held & (self.obj_pos[:, 2] <= rest + 1e-9)
        rel = hands - self.obj_pos[:, None, :]  # (B, 2, 3)
        d = rel - np.clip(rel, -h, h)  # from the box's nearest point to the hand centre
        dist = np.linalg.norm(d, axis=-1)  # (B, 2); 0 inside the box
        press = free[:, None] & (dist > 1e-12) & (dist < r)
        n = d / np.maximum(dist, 1e-12)[..., None]
        move = np.where(press[..., None], -(r - dist)[..., None] * n, 0.0)  # (B, 2, 3)
        n_press = press.sum(axis=1)
        shift = move.sum(axis=1) / np.maximum(n_press, 1)[:, None]
        self.obj_pos[:, :2] = self.obj_pos[:, :2] + shift[:, :2]  # pushed past the rim it falls

    def _grip(self, hands: np.ndarray, sub_dt: float, onsets: dict):
        """Grasp and release at hand positions ``hands`` (B, 2, 3); returns where a held
        object is carried to and its velocity (both (B, 3))."""
        p = self.p
        keep = self.held & self._grip_ok(hands, p.release_tol, p.hand_radius)
        onsets["release"] |= self.held & ~keep
        new = ~self.held & self._grip_ok(hands, p.grasp_tol, 0.5 * p.hand_radius)
        onsets["grasp"] |= new
        mid = hands.mean(axis=1)
        self.grip_offset = np.where(new[:, None], self.obj_pos - mid, self.grip_offset)
        self.held = keep | new
        # held: the object moves with the hands, resting on the table at most
        held_pos = mid + self.grip_offset
        held_pos[:, 2] = np.maximum(held_pos[:, 2], self.rest_z(held_pos[:, :2]))
        vel_held = (held_pos - self.obj_pos) / sub_dt
        return held_pos, vel_held

    def _free_motion(self, hands: np.ndarray, hand_vel: np.ndarray, sub_dt: float, onsets):
        """A free object over one sub-step: it falls, or (ball) is pushed and rolls; returns
        its position and velocity (B, 3) (used where it is not held)."""
        p = self.p
        pos = self.obj_pos.copy()
        vel = self.obj_vel.copy()
        rest = self.rest_z(pos[:, :2])
        airborne = pos[:, 2] > rest + 1e-9
        vel[:, 2] = np.where(airborne, vel[:, 2] - p.gravity * sub_dt, 0.0)
        if self.obj == "ball":
            rolling = ~airborne & self.on_table(pos[:, :2])
            self._ball_contacts(pos, vel, hands=hands, hand_vel=hand_vel, rolling=rolling)
            self._roll(pos, vel, rolling, sub_dt)
        pos[:, 2] = pos[:, 2] + vel[:, 2] * sub_dt
        rest = self.rest_z(pos[:, :2])
        landed = airborne & (pos[:, 2] <= rest)
        onsets["land"] |= landed & ~self.held
        pos[:, 2] = np.maximum(pos[:, 2], rest)
        vel[:, 2] = np.where(pos[:, 2] <= rest, 0.0, vel[:, 2])
        return pos, vel

    def _ball_contacts(self, pos, vel, *, hands, hand_vel, rolling) -> None:
        """Hands push a rolling ball (inelastic contact along the horizontal normal): the ball
        is moved out of the hand and takes at least the hand's normal speed (in place).

        The contact point of a hand is its point nearest the ball: the hand centre for a
        spherical hand (``palm = 0``), else the nearest point of its palm, a paddle of
        half-width ``palm`` along x and z, so a ball met within the palm is pushed along y
        only, whatever its offset from the hand centre."""
        r_sum = self.p.ball_radius + self.p.hand_radius
        w = self.p.palm
        for a in range(2):
            c = hands[:, a]
            if w > 0:
                c = c.copy()
                for ax in (0, 2):
                    c[:, ax] = np.clip(pos[:, ax], c[:, ax] - w, c[:, ax] + w)
            d = pos - c
            dist = np.linalg.norm(d, axis=-1)
            dxy = np.linalg.norm(d[:, :2], axis=-1)
            contact = rolling & (dist < r_sum) & (dxy > 1e-9)
            n = d[:, :2] / np.maximum(dxy, 1e-12)[:, None]
            need = np.sqrt(np.maximum(r_sum**2 - d[:, 2] ** 2, 0.0))
            pos[:, :2] = np.where(contact[:, None], c[:, :2] + n * need[:, None], pos[:, :2])
            vn_hand = (hand_vel[:, a, :2] * n).sum(-1)
            vn_ball = (vel[:, :2] * n).sum(-1)
            dv = np.where(contact & (vn_ball < vn_hand), vn_hand - vn_ball, 0.0)
            vel[:, :2] += dv[:, None] * n

    def _roll(self, pos, vel, rolling, sub_dt: float) -> None:
        """Rolling friction (|v| decreases by mu g dt, never reverses), the horizontal move and
        the rim's reflection, for a ball on the table (in place)."""
        p = self.p
        h = self.half_extent
        speed = np.linalg.norm(vel[:, :2], axis=-1)
        dec = np.where(rolling, p.mu_roll * p.gravity * sub_dt, 0.0)
        fac = np.where(speed > dec, 1.0 - dec / np.maximum(speed, 1e-12), 0.0)
        vel[:, :2] *= np.where(rolling, fac, 1.0)[:, None]
        pos[:, :2] += vel[:, :2] * sub_dt
        # the table rim
        for ax, (lo_, hi_) in ((0, p.table_x), (1, p.table_y)):
            lo_b, hi_b = lo_ + h[ax], hi_ - h[ax]
            over = rolling & ((pos[:, ax] < lo_b) | (pos[:, ax] > hi_b))
            pos[:, ax] = np.where(over, np.clip(pos[:, ax], lo_b, hi_b), pos[:, ax])
            vel[:, ax] = np.where(over, -p.rim_restitution * vel[:, ax], vel[:, ax])

    def _place(self, held_pos, vel_held, pos, vel) -> None:
        """The object ends the sub-step in the hands (held) or where it moved freely."""
        self.obj_pos = np.where(self.held[:, None], held_pos, pos)
        self.obj_vel = np.where(self.held[:, None], vel_held, vel)

    def _settle_box(self) -> None:
        """A box is not rolling: once released and landed it stays put."""
        if self.obj == "box":
            on = self.obj_pos[:, 2] <= self.rest_z(self.obj_pos[:, :2]) + 1e-9
            self.obj_vel = np.where((~self.held & on)[:, None], 0.0, self.obj_vel)

    def _track_head(self) -> None:
        """Head tracking: the camera turns towards the object."""
        self.head = self.head + self.head_gain * (look_at(self.obj_pos) - self.head)

    def _events(self, hands_new: np.ndarray, onsets: dict) -> dict:
        """Contacts and crossings now, the counters, and the step's event dict."""
        p = self.p
        touch = self._touching(hands_new, p.touch_tol)
        hand_gap = np.linalg.norm(hands_new[:, 0] - hands_new[:, 1], axis=-1)
        clap = hand_gap <= 2 * p.hand_radius + p.clap_tol
        y = self.obj_pos[:, 1]
        side_now = np.where(y > p.cross_band, 1.0, np.where(y < -p.cross_band, -1.0, 0.0))
        cross = (side_now != 0) & (self.side != 0) & (side_now != self.side)
        self.side = np.where(side_now != 0, side_now, self.side)
        now = {
            "touch_left": touch[:, 0],
            "touch_right": touch[:, 1],
            "clap": clap,
            "grasp": onsets["grasp"],
            "release": onsets["release"],
            "land": onsets["land"],
            "cross": cross,
        }
        for e in ("touch_left", "touch_right", "clap"):
            self.counts[f"n_{e}"] += now[e] & ~self.last[e]
        for e in ("grasp", "release", "land", "cross"):
            self.counts[f"n_{e}"] += now[e]
        self.last = {e: v.copy() for e, v in now.items()}
        self.t += 1
        out = dict(now)
        out["held"] = self.held.copy()
        return out
