"""The PUMA 560 arm in numpy: kinematics, inverse kinematics and rigid-body dynamics.

The model is the one of Corke's Robotics Toolbox (standard Denavit–Hartenberg convention,
kinematic and dynamic parameters from Corke & Armstrong-Hélouvry 1994, joint limits from
Wang & Chen 1991); the numbers are the constants below.

Standard DH: the transform from link frame ``i-1`` to link frame ``i`` is

    A_i = Rz(q_i) · Tz(d_i) · Tx(a_i) · Rx(alpha_i),

and the pose of the end effector (the wrist centre, no tool) is ``A_1 A_2 ... A_6``.
The base frame is the world frame. With ``Puma560(pedestal=True)`` (the default) the base
frame sits on the floor and joint 2 is ``d1 = 0.67183`` m above it; with ``pedestal=False``
(the older MATLAB model, ``d1 = 0``) the base frame is at the shoulder. The toolbox's
reference ``fkine(qz)`` translation (0.4521, −0.15005, 1.10363) has ``z = 0.67183 + 0.4318``,
so it was produced *with* the pedestal; gravity load and inverse dynamics do not depend on
``d1`` (a vertical shift of the base changes no torque).

Every function takes a batch of configurations, ``q`` of shape ``(..., 6)`` in radians, and
works on the whole batch at once (the only Python loops run over the six joints and, in the
inverse kinematics, over iterations).

Which functions check joint limits
----------------------------------
``check_joints`` raises for a configuration outside ``QLIM``. It is called on the seeds of
``ik``/``ik_position`` and by the trajectory generators of ``seqbook.tasks.arm``.
Forward kinematics, the Jacobian and the dynamics only check the shape and finiteness of
their inputs: they are well defined for any angle, and tests and plots sometimes need
configurations outside the mechanical range. The inverse kinematics keeps its iterates
inside the limits (each step is projected onto ``QLIM``).

Module-level functions (``fkine``, ``segments``, ``rne``, ...) use the default model
``PUMA560 = Puma560()``; make another ``Puma560`` for other settings.

Examples
--------
>>> import numpy as np
>>> from seqbook.robots import puma560 as P
>>> P.fkine(np.zeros(6))[:3, 3].round(4).tolist()  # the toolbox's fkine(qz)
[0.4521, -0.15, 1.1036]
>>> P.gravload(np.zeros(6)).round(2).tolist()  # N m: joints 2 and 3 hold the arm
[0.0, 37.48, 0.25, 0.0, 0.0, 0.0]
>>> q = np.array([0.1, -0.5, 0.3, 0.0, 0.2, 0.0])
>>> res = P.ik_position(P.position(q), q + 0.05)
>>> bool(res.converged), bool(res.residual < 1e-9)
(True, True)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from seqbook._checks import check_bool

__all__ = [
    "position",
    "rne",
    "inertia",
    "ik_position",
    "ik",
    "gravload",
    "friction",
    "coriolis",
    "GRAVITY",
    "HAND_LENGTH",
    "IKResult",
    "PEDESTAL",
    "PUMA560",
    "Puma560",
    "QLIM",
    "SEGMENT_NAMES",
    "SEGMENT_RADII",
    "check_joints",
    "fkine",
    "jacobian",
    "jacobian_dot_qd",
    "link_frames",
    "qn",
    "qr",
    "qs",
    "qz",
    "segments",
]

DOF = 6
PEDESTAL = 0.67183  # m, height of the shoulder above the floor (26.45 in)
GRAVITY = np.array([0.0, 0.0, -9.81])  # m/s², world frame

# ---- standard DH table --------------------------------------------------------------------
_A = np.array([0.0, 0.4318, 0.0203, 0.0, 0.0, 0.0])  # a_i [m]
_D_NO_PEDESTAL = np.array([0.0, 0.0, 0.15005, 0.4318, 0.0, 0.0])  # d_i [m], d1 set by model
_ALPHA = np.array([np.pi / 2, 0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, 0.0])  # alpha_i [rad]

#: Joint limits [rad], shape (6, 2): (lower, upper) per joint (Wang & Chen 1991).
QLIM = np.deg2rad(
    np.array(
        [
            [-160.0, 160.0],
            [-45.0, 225.0],
            [-225.0, 45.0],
            [-110.0, 170.0],
            [-100.0, 100.0],
            [-266.0, 266.0],
        ]
    )
)

# ---- link dynamics (frame of link i, standard DH) -----------------------------------------
_M = np.array([0.0, 17.4, 4.8, 0.82, 0.34, 0.09])  # kg
_R_COM = np.array(
    [
        [0.0, 0.0, 0.0],
        [-0.3638, 0.006, 0.2275],
        [-0.0203, -0.0141, 0.070],
        [0.0, 0.019, 0.0],
        [0.0, 0.0, 0.0],
        [0.0, 0.0, 0.032],
    ]
)  # m, centre of mass in the link frame
_I_DIAG = np.array(
    [
        [0.0, 0.35, 0.0],
        [0.13, 0.524, 0.539],
        [0.066, 0.086, 0.0125],
        [1.8e-3, 1.3e-3, 1.8e-3],
        [0.3e-3, 0.4e-3, 0.3e-3],
        [0.15e-3, 0.15e-3, 0.04e-3],
    ]
)  # kg m², (Ixx, Iyy, Izz) about the centre of mass; all products of inertia are 0
_JM = np.array([200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6])  # kg m², motor rotor inertia
_G = np.array([-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686])  # gear ratio
_B = np.array([1.48e-3, 0.817e-3, 1.38e-3, 71.2e-6, 82.6e-6, 36.7e-6])  # motor viscous
_TC = np.array(
    [
        [0.395, -0.435],
        [0.126, -0.071],
        [0.132, -0.105],
        [11.2e-3, -16.9e-3],
        [9.26e-3, -14.5e-3],
        [3.96e-3, -10.5e-3],
    ]
)  # N m at the motor, Coulomb friction for q̇ > 0 and q̇ < 0

# ---- named poses --------------------------------------------------------------------------
qz = np.zeros(DOF)  #: zero angles: upper arm horizontal (forward), forearm up
qr = np.array([0.0, np.pi / 2, -np.pi / 2, 0.0, 0.0, 0.0])  #: "ready": arm straight up
qs = np.array([0.0, 0.0, -np.pi / 2, 0.0, 0.0, 0.0])  #: "stretch": arm horizontal
qn = np.array([0.0, np.pi / 4, -np.pi, 0.0, np.pi / 4, 0.0])  #: "nominal": dextrous pose

# ---- drawing contract ---------------------------------------------------------------------
#: Names of the drawn segments, in the order of ``segments(q)``.
SEGMENT_NAMES = ("pedestal", "shoulder", "upper_arm", "elbow", "forearm", "hand")
#: Radii [m] of the cylinders a viewer draws for the segments, shape (6,).
SEGMENT_RADII = np.array([0.09, 0.07, 0.055, 0.05, 0.04, 0.025])
#: Length [m] of the drawn hand segment along the approach axis z6 (drawing only: the
#: kinematic end point is the wrist centre, the origin of frame 6).
HAND_LENGTH = 0.06


_QUANTITY = {
    "qd": ("joint velocities", "velocity"),
    "qdd": ("joint accelerations", "acceleration"),
}


def _as_config(q, name: str = "q") -> np.ndarray:
    """Float array of shape (..., 6) with finite values, else ValueError/TypeError.

    The message names what the argument holds: angles for ``q``, velocities for ``qd``,
    accelerations for ``qdd``."""
    what, one = _QUANTITY.get(name, ("joint angles", "angle"))
    try:
        q = np.asarray(q, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of {what}, got {type(q).__name__}") from None
    if q.ndim == 0 or q.shape[-1] != DOF:
        raise ValueError(
            f"{name} must have shape (..., {DOF}) (one {one} per joint), got shape {q.shape}"
        )
    bad = ~np.isfinite(q)
    if bad.any():
        j = int(np.argwhere(bad)[0][-1])
        raise ValueError(f"{name} contains NaN or inf (first at joint {j + 1}): {q[bad][0]}")
    return q


def check_joints(q, name: str = "q", tol: float = 1e-9) -> np.ndarray:
    """Check a batch of joint vectors against the shape (..., 6) and the limits ``QLIM``.

    Parameters
    ----------
    q : array_like, shape (..., 6)
        Joint angles [rad].
    name : str
        Argument name used in the error message.
    tol : float
        Angles up to ``tol`` rad outside a limit are accepted (round-off).

    Returns
    -------
    ndarray, shape (..., 6)
        ``q`` as a float array.

    Raises
    ------
    ValueError
        Wrong length, NaN/inf, or a joint outside its limit; the message names the joint,
        its limits in degrees and the offending value.
    """
    q = _as_config(q, name)
    lo, hi = QLIM[:, 0], QLIM[:, 1]
    out = (q < lo - tol) | (q > hi + tol)
    if out.any():
        idx = tuple(np.argwhere(out)[0])
        j = idx[-1]
        where = f" at index {idx[:-1]}" if len(idx) > 1 else ""
        raise ValueError(
            f"{name}: joint {j + 1} = {np.rad2deg(q[idx]):.4g} deg{where} is outside its limits "
            f"[{np.rad2deg(lo[j]):.0f}, {np.rad2deg(hi[j]):.0f}] deg"
        )
    return q


def _dh(theta: np.ndarray, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard DH transform Rz(theta) Tz(d) Tx(a) Rx(alpha), shape (..., 4, 4)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    A = np.zeros(theta.shape + (4, 4))
    A[..., 0, 0] = ct
    A[..., 0, 1] = -st * ca
    A[..., 0, 2] = st * sa
    A[..., 0, 3] = a * ct
    A[..., 1, 0] = st
    A[..., 1, 1] = ct * ca
    A[..., 1, 2] = -ct * sa
    A[..., 1, 3] = a * st
    A[..., 2, 1] = sa
    A[..., 2, 2] = ca
    A[..., 2, 3] = d
    A[..., 3, 3] = 1.0
    return A


def _rotation_error(R_d: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Rotation vector (world frame) that turns R into R_d: log(R_d Rᵀ), shape (..., 3)."""
    R_e = R_d @ np.swapaxes(R, -1, -2)
    flat = R_e.reshape(-1, 3, 3)
    return Rotation.from_matrix(flat).as_rotvec().reshape(R_e.shape[:-2] + (3,))


def _dls_step(J: np.ndarray, e: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """Damped least-squares step Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e for a batch, shape (N, 6)."""
    Jt = np.swapaxes(J, 1, 2)
    JJt = J @ Jt
    k = JJt.shape[-1]
    JJt[:, np.arange(k), np.arange(k)] += lam[:, None] ** 2
    return (Jt @ np.linalg.solve(JJt, e[..., None]))[..., 0]


@dataclass(frozen=True)
class IKResult:
    """Outcome of an inverse-kinematics solve.

    Attributes
    ----------
    q : ndarray, shape (..., 6)
        The best configuration found (inside ``QLIM``).
    residual : ndarray, shape (...)
        Norm of the final task error: position error [m] for ``ik_position``; for ``ik`` the
        norm of ``[position error (m); rotation-vector error (rad)]``.
    converged : ndarray of bool, shape (...)
        ``residual <= tol``. An unreachable target ends with ``converged == False``.
    iterations : ndarray of int, shape (...)
        Iterations used (summed over restarts).
    """

    q: np.ndarray
    residual: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray


class Puma560:
    """A PUMA 560 model (standard DH, Corke's toolbox parameters).

    Parameters
    ----------
    pedestal : bool
        ``True`` (default): ``d1 = 0.67183`` m, the base frame on the floor under the
        shoulder; this is the setting the toolbox's reference ``fkine`` values were produced
        with. ``False``: ``d1 = 0`` (older MATLAB model), base frame at the shoulder.
    gravity : array_like, shape (3,)
        Gravitational acceleration in the world frame [m/s²], default (0, 0, −9.81).

    Attributes
    ----------
    d, a, alpha : ndarray, shape (6,)
        DH parameters [m, m, rad].
    qlim : ndarray, shape (6, 2)
        Joint limits [rad].
    m, r, I : ndarray, shapes (6,), (6, 3), (6, 3, 3)
        Link masses [kg], centres of mass [m] and inertia tensors about them [kg m²], in the
        link frames.
    Jm, G, B, Tc : ndarray, shapes (6,), (6,), (6,), (6, 2)
        Motor inertia, gear ratio, motor viscous and Coulomb friction (q̇ > 0, q̇ < 0).
    segment_radii : ndarray, shape (6,)
        Cylinder radii for ``segments`` (``SEGMENT_RADII``).
    """

    dof = DOF

    def __init__(self, pedestal: bool = True, gravity=GRAVITY):
        if not isinstance(pedestal, (bool, np.bool_)):
            raise TypeError(f"pedestal must be True or False, got {pedestal!r}")
        g = np.asarray(gravity, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity must be a finite vector of shape (3,), got {gravity!r}")
        self.pedestal = bool(pedestal)
        self.d = _D_NO_PEDESTAL.copy()
        self.d[0] = PEDESTAL if self.pedestal else 0.0
        self.a = _A.copy()
        self.alpha = _ALPHA.copy()
        self.qlim = QLIM.copy()
        self.gravity = g
        self.m = _M.copy()
        self.r = _R_COM.copy()
        self.I = np.zeros((DOF, 3, 3))
        self.I[:, [0, 1, 2], [0, 1, 2]] = _I_DIAG
        self.Jm = _JM.copy()
        self.G = _G.copy()
        self.B = _B.copy()
        self.Tc = _TC.copy()
        self.segment_radii = SEGMENT_RADII.copy()
        # p*_i: origin of frame i seen from frame i-1, expressed in frame i (Luh, Walker & Paul)
        self._pstar = np.stack(
            [self.a, self.d * np.sin(self.alpha), self.d * np.cos(self.alpha)], axis=-1
        )

    def __repr__(self) -> str:
        return f"Puma560(pedestal={self.pedestal})"

    # ---- kinematics -----------------------------------------------------------------------
    def _link_transforms(self, q: np.ndarray) -> list[np.ndarray]:
        """The six A_i, each of shape (..., 4, 4)."""
        return [_dh(q[..., i], self.d[i], self.a[i], self.alpha[i]) for i in range(DOF)]

    def link_frames(self, q) -> np.ndarray:
        """Poses of the base and of the six link frames in the world frame.

        Parameters
        ----------
        q : array_like, shape (..., 6)
            Joint angles [rad].

        Returns
        -------
        ndarray, shape (..., 7, 4, 4)
            ``T[..., 0]`` is the base (identity), ``T[..., i]`` = A_1 ... A_i.
        """
        q = _as_config(q)
        T = np.empty(q.shape[:-1] + (DOF + 1, 4, 4))
        T[..., 0, :, :] = np.eye(4)
        for i, A in enumerate(self._link_transforms(q)):
            T[..., i + 1, :, :] = T[..., i, :, :] @ A
        return T

    def fkine(self, q) -> np.ndarray:
        """End-effector pose (frame 6, the wrist centre), shape (..., 4, 4)."""
        return self.link_frames(q)[..., DOF, :, :]

    def position(self, q) -> np.ndarray:
        """End-effector position [m], shape (..., 3)."""
        return self.fkine(q)[..., :3, 3]

    def segments(self, q) -> np.ndarray:
        """Start and end points of the segments a viewer draws as cylinders.

        Segments, in the order of ``SEGMENT_NAMES``: pedestal (floor to shoulder), shoulder
        offset (``d3`` along the joint-2 axis), upper arm (``a2``), elbow offset (``a3``),
        forearm (``d4``, to the wrist centre) and hand (``HAND_LENGTH`` along the approach
        axis z6, drawing only). The pedestal always starts on the floor, 0.67183 m under the
        shoulder, also in the ``pedestal=False`` model (where the floor is at z = −0.67183).

        Parameters
        ----------
        q : array_like, shape (..., 6)
            Joint angles [rad].

        Returns
        -------
        ndarray, shape (..., 6, 2, 3)
            ``[..., s, 0]`` start and ``[..., s, 1]`` end of segment s, metres, world frame.
            Draw segment s with radius ``SEGMENT_RADII[s]``.
        """
        T = self.link_frames(q)
        o = T[..., :3, 3]  # (..., 7, 3) frame origins
        z = T[..., :3, 2]  # (..., 7, 3) z axes
        floor = np.zeros(o.shape[:-2] + (3,))
        floor[..., 2] = self.d[0] - PEDESTAL
        shoulder = o[..., 1, :]
        offset_end = shoulder + self.d[2] * z[..., 1, :]
        elbow = o[..., 2, :] + self.d[2] * z[..., 2, :]
        points = [
            (floor, shoulder),
            (shoulder, offset_end),
            (offset_end, elbow),
            (elbow, o[..., 3, :]),
            (o[..., 3, :], o[..., 4, :]),
            (o[..., 6, :], o[..., 6, :] + HAND_LENGTH * z[..., 6, :]),
        ]
        return np.stack([np.stack(p, axis=-2) for p in points], axis=-3)

    def jacobian(self, q) -> np.ndarray:
        """Geometric Jacobian of the end effector in the world frame.

        Column i is ``[z_{i-1} × (p − o_{i-1}); z_{i-1}]`` for the revolute joint i, so
        ``[v; ω] = J q̇`` with v the linear velocity of the wrist centre [m/s] and ω the
        angular velocity of the hand [rad/s], both in the world frame.

        Parameters
        ----------
        q : array_like, shape (..., 6)

        Returns
        -------
        ndarray, shape (..., 6, 6)
            Rows: (vx, vy, vz, ωx, ωy, ωz); columns: joints.
        """
        T = self.link_frames(q)
        o = T[..., :DOF, :3, 3]  # o_0 .. o_5
        z = T[..., :DOF, :3, 2]  # z_0 .. z_5
        p = T[..., DOF, :3, 3][..., None, :]
        J = np.empty(T.shape[:-3] + (6, DOF))
        J[..., :3, :] = np.swapaxes(np.cross(z, p - o), -1, -2)
        J[..., 3:, :] = np.swapaxes(z, -1, -2)
        return J

    def jacobian_dot_qd(self, q, qd) -> np.ndarray:
        """The bias acceleration J̇(q, q̇) q̇ of the end effector (q̈ = 0), world frame.

        Computed by the kinematic recursion over the links (angular velocity
        ``ω_i = ω_{i−1} + z_{i−1} q̇_i``, origin velocity ``v_i = v_{i−1} + ω_i × r_i``, and
        their derivatives with q̈ = 0), so ``[a; α] = J q̈ + J̇ q̇``.

        Parameters
        ----------
        q, qd : array_like, shape (..., 6)

        Returns
        -------
        ndarray, shape (..., 6)
            (linear acceleration [m/s²], angular acceleration [rad/s²]).
        """
        q, qd = np.broadcast_arrays(_as_config(q), _as_config(qd, "qd"))
        T = self.link_frames(q)
        o = T[..., :3, 3]
        z = T[..., :3, 2]
        shape = q.shape[:-1] + (3,)
        w = np.zeros(shape)
        wd = np.zeros(shape)
        ad = np.zeros(shape)
        for i in range(DOF):
            zq = z[..., i, :] * qd[..., i, None]
            # angular acceleration: the axis z_{i-1} turns with the frame i-1 (ω_{i-1})
            wd = wd + np.cross(w, zq)
            w = w + zq
            r = o[..., i + 1, :] - o[..., i, :]
            ad = ad + np.cross(wd, r) + np.cross(w, np.cross(w, r))
        return np.concatenate([ad, wd], axis=-1)

    # ---- inverse kinematics ---------------------------------------------------------------
    def _dls(self, target, q0, *, mode: str, tol, max_iter, restarts, rng, lam0) -> IKResult:
        """Damped least squares (Levenberg–Marquardt damping) over a flat batch."""
        lo, hi = self.qlim[:, 0], self.qlim[:, 1]
        N = target[0].shape[0]
        q = np.array(q0, dtype=float)
        iters = np.zeros(N, dtype=int)

        def error(qq, idx):
            T = self.fkine(qq)
            e_p = target[0][idx] - T[:, :3, 3]
            if mode == "position":
                return e_p
            return np.concatenate([e_p, _rotation_error(target[1][idx], T[:, :3, :3])], axis=1)

        all_idx = np.arange(N)
        e = error(q, all_idx)
        E = np.linalg.norm(e, axis=1)
        rows = slice(0, 3) if mode == "position" else slice(0, 6)
        for attempt in range(restarts + 1):
            if attempt > 0:
                # a fresh random seed for every target still unsolved
                idx = np.flatnonzero(E > tol)
                if idx.size == 0:
                    break
                q_try = lo + (hi - lo) * rng.random((idx.size, DOF))
                e_try = error(q_try, idx)
                E_try = np.linalg.norm(e_try, axis=1)
                keep_q, keep_e, keep_E = q[idx].copy(), e[idx].copy(), E[idx].copy()
                q[idx], e[idx], E[idx] = q_try, e_try, E_try
            else:
                keep_q = None
            lam = np.full(N, lam0)
            for _ in range(max_iter):
                act = np.flatnonzero((E > tol) & (lam < 1e8))
                if act.size == 0:
                    break
                iters[act] += 1
                J = self.jacobian(q[act])[:, rows, :]
                dq = _dls_step(J, e[act], lam[act])
                # a joint resting on a limit and pushed further is frozen for this step
                # (active set), so the others can slide along the limit
                qa = q[act]
                blocked = ((qa <= lo) & (dq < 0)) | ((qa >= hi) & (dq > 0))
                rb = np.flatnonzero(blocked.any(axis=1))
                if rb.size:
                    Jb = J[rb] * ~blocked[rb, None, :]
                    dq[rb] = _dls_step(Jb, e[act][rb], lam[act][rb])
                q_new = np.clip(qa + dq, lo, hi)
                e_new = error(q_new, act)
                E_new = np.linalg.norm(e_new, axis=1)
                better = E_new < E[act]
                ok = act[better]
                q[ok], e[ok], E[ok] = q_new[better], e_new[better], E_new[better]
                lam[ok] = np.maximum(lam[ok] * 0.3, 1e-9)
                lam[act[~better]] *= 10.0
            if keep_q is not None:
                # keep the better of the previous attempt and this restart
                worse = E[idx] > keep_E
                w = idx[worse]
                q[w], e[w], E[w] = keep_q[worse], keep_e[worse], keep_E[worse]
        return IKResult(q=q, residual=E, converged=E <= tol, iterations=iters)

    def _ik_common(self, target, q0, *, mode, tol, max_iter, restarts, rng, lam0) -> IKResult:
        """Check the common arguments of ``ik``/``ik_position`` and run ``_dls`` on a flat batch."""
        batch = target[0].shape[:-1]
        N = int(np.prod(batch, dtype=int))
        if q0 is None:
            q0 = qn
        q0 = check_joints(q0, "q0")
        try:
            q0 = np.broadcast_to(q0, batch + (DOF,)).reshape(N, DOF)
        except ValueError:
            raise ValueError(
                f"q0 must have shape (6,) or broadcast to {batch + (DOF,)}, got {q0.shape}"
            ) from None
        if not (np.isfinite(tol) and tol > 0):
            raise ValueError(f"tol must be a positive number, got {tol}")
        if (
            isinstance(restarts, bool)
            or not isinstance(restarts, (int, np.integer))
            or restarts < 0
        ):
            raise ValueError(f"restarts must be a non-negative integer, got {restarts!r}")
        if restarts > 0 and not isinstance(rng, np.random.Generator):
            raise TypeError(
                f"rng must be a numpy Generator when restarts > 0, got {type(rng).__name__}"
            )
        flat = tuple(t.reshape((N,) + t.shape[len(batch) :]) for t in target)
        res = self._dls(
            flat,
            q0,
            mode=mode,
            tol=tol,
            max_iter=int(max_iter),
            restarts=int(restarts),
            rng=rng,
            lam0=lam0,
        )
        return IKResult(
            q=res.q.reshape(batch + (DOF,)),
            residual=res.residual.reshape(batch),
            converged=res.converged.reshape(batch),
            iterations=res.iterations.reshape(batch),
        )

    def ik(
        self,
        T,
        q0=None,
        *,
        tol: float = 1e-10,
        max_iter: int = 200,
        restarts: int = 0,
        rng: np.random.Generator | None = None,
        lam0: float = 1e-2,
    ) -> IKResult:
        """Full-pose inverse kinematics by damped least squares within the joint limits.

        Iterates ``Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e`` with ``e = [p_d − p; log(R_d Rᵀ)]`` (position
        error in metres, rotation-vector error in radians, world frame), projecting each step
        onto ``QLIM``. The damping λ adapts per target (Levenberg–Marquardt: a step that lowers
        ``||e||`` is taken and λ shrinks; otherwise λ grows). A target that the arm cannot
        reach within its limits ends with ``converged == False`` and its residual.

        Damped least squares is a local method: from a far seed it can stop in a local
        minimum, typically against a joint limit. For poses drawn uniformly within the limits
        we measured about 70 % solved from ``qn``, 93 % with 5 restarts and 98 % with 10;
        along a path, seeding each step from the previous solution solves every step.

        Parameters
        ----------
        T : array_like, shape (..., 4, 4)
            Target poses of frame 6 (the wrist centre), world frame.
        q0 : array_like, shape (6,) or (..., 6), optional
            Seeds (checked against ``QLIM``); default ``qn``.
        tol : float
            Convergence threshold on ``||e||``.
        max_iter : int
            Iterations per attempt.
        restarts : int
            For targets not solved from ``q0``, retry up to this many times from seeds drawn
            uniformly within the limits (requires ``rng``); the best attempt is kept.
        rng : numpy.random.Generator, optional
            Random source for the restarts.
        lam0 : float
            Initial damping.

        Returns
        -------
        IKResult
            ``q`` (..., 6), ``residual`` (...), ``converged`` (...), ``iterations`` (...).
        """
        T = np.asarray(T, dtype=float)
        if T.ndim < 2 or T.shape[-2:] != (4, 4):
            raise ValueError(f"T must have shape (..., 4, 4), got {T.shape}")
        if not np.all(np.isfinite(T)):
            raise ValueError("T (target pose) contains NaN or inf")
        R = T[..., :3, :3]
        orth = np.abs(R @ np.swapaxes(R, -1, -2) - np.eye(3)).max(initial=0.0)
        if orth > 1e-6 or np.any(np.linalg.det(R) < 0):
            raise ValueError(
                f"T[..., :3, :3] must be rotation matrices (|R Rᵀ − I| = {orth:.2g} found)"
            )
        return self._ik_common(
            (T[..., :3, 3], R),
            q0,
            mode="pose",
            tol=tol,
            max_iter=max_iter,
            restarts=restarts,
            rng=rng,
            lam0=lam0,
        )

    def ik_position(
        self,
        p,
        q0=None,
        *,
        tol: float = 1e-10,
        max_iter: int = 200,
        restarts: int = 0,
        rng: np.random.Generator | None = None,
        lam0: float = 1e-2,
    ) -> IKResult:
        """Position-only inverse kinematics of the wrist centre (damped least squares).

        As ``ik`` with the three position rows of the Jacobian only; the arm is redundant for
        this task, and the damped step picks the smallest joint motion, so the solution
        depends on the seed.

        Parameters
        ----------
        p : array_like, shape (..., 3)
            Target positions [m], world frame.
        q0, tol, max_iter, restarts, rng, lam0
            As in ``ik``.

        Returns
        -------
        IKResult
        """
        p = np.asarray(p, dtype=float)
        if p.ndim == 0 or p.shape[-1] != 3:
            raise ValueError(f"p must have shape (..., 3), got {p.shape}")
        if not np.all(np.isfinite(p)):
            raise ValueError("p (target position) contains NaN or inf")
        return self._ik_common(
            (p,),
            q0,
            mode="position",
            tol=tol,
            max_iter=max_iter,
            restarts=restarts,
            rng=rng,
            lam0=lam0,
        )

    # ---- dynamics -------------------------------------------------------------------------
    def rne(
        self,
        q,
        qd,
        qdd,
        *,
        gravity=None,
        motor: bool = True,
        friction: bool = True,
    ) -> np.ndarray:
        """Inverse dynamics by the recursive Newton–Euler algorithm (standard DH).

        The forward pass propagates the angular velocity and acceleration and the linear
        acceleration of each link frame (gravity enters as an upward acceleration of the
        base); the backward pass sums forces and moments from the hand to the base
        (Luh, Walker & Paul 1980, in the link-frame form of Corke's ``rne``).

        Parameters
        ----------
        q, qd, qdd : array_like, shape (..., 6)
            Joint positions [rad], velocities [rad/s], accelerations [rad/s²] (broadcast).
        gravity : array_like, shape (3,), optional
            World-frame gravity; default the model's (0, 0, −9.81). Pass zeros for none.
        motor : bool
            Add the reflected rotor inertia ``G² Jm q̈`` (default True, as the toolbox).
        friction : bool
            Add the joint friction ``G² B q̇ + |G| Tc(sign q̇)`` (default True, as the toolbox;
            Coulomb friction is 0 at q̇ = 0).

        Returns
        -------
        tau : ndarray, shape (..., 6)
            Joint torques [N m].

        Raises
        ------
        TypeError
            ``motor`` or ``friction`` not a bool (``None`` or ``"yes"`` would silently mean
            False or True).
        ValueError
            ``q``, ``qd``, ``qdd`` of the wrong shape or with NaN/inf; a bad ``gravity``.
        """
        motor = check_bool("motor", motor)
        friction = check_bool("friction", friction)
        q, qd, qdd = np.broadcast_arrays(
            _as_config(q), _as_config(qd, "qd"), _as_config(qdd, "qdd")
        )
        g = self.gravity if gravity is None else np.asarray(gravity, dtype=float)
        if g.shape != (3,) or not np.all(np.isfinite(g)):
            raise ValueError(f"gravity must be a finite vector of shape (3,), got {gravity!r}")
        shape = q.shape
        q, qd, qdd = (x.reshape(-1, DOF) for x in (q, qd, qdd))
        N = q.shape[0]
        Rs = [A[:, :3, :3] for A in self._link_transforms(q)]
        w = np.zeros((N, 3))
        wd = np.zeros((N, 3))
        vd = np.broadcast_to(-g, (N, 3))
        F, Nm = [], []
        for i in range(DOF):
            Rt = np.swapaxes(Rs[i], 1, 2)
            ps, r = self._pstar[i], self.r[i]
            # joint axis z0 = (0, 0, 1) in frame i-1: z0 q̇ and ω × (z0 q̇) = (ω_y q̇, −ω_x q̇, 0)
            zqd = np.zeros((N, 3))
            zqd[:, 2] = qd[:, i]
            zqdd = np.zeros((N, 3))
            zqdd[:, 2] = qdd[:, i]
            wxz = np.stack([w[:, 1] * qd[:, i], -w[:, 0] * qd[:, i], np.zeros(N)], axis=1)
            wd = np.einsum("nij,nj->ni", Rt, wd + zqdd + wxz)
            w = np.einsum("nij,nj->ni", Rt, w + zqd)
            vd = np.cross(wd, ps) + np.cross(w, np.cross(w, ps)) + np.einsum("nij,nj->ni", Rt, vd)
            # acceleration of the centre of mass, then Newton and Euler
            vc = np.cross(wd, r) + np.cross(w, np.cross(w, r)) + vd
            F.append(self.m[i] * vc)
            Iw = w @ self.I[i].T
            Nm.append(wd @ self.I[i].T + np.cross(w, Iw))
        f = np.zeros((N, 3))
        n = np.zeros((N, 3))
        tau = np.empty((N, DOF))
        for i in range(DOF - 1, -1, -1):
            ps, r = self._pstar[i], self.r[i]
            if i < DOF - 1:
                R = Rs[i + 1]
                n = np.einsum("nij,nj->ni", R, n + np.cross(np.einsum("nji,j->ni", R, ps), f))
                f = np.einsum("nij,nj->ni", R, f)
            n = n + np.cross(ps + r, F[i]) + Nm[i]
            f = f + F[i]
            # τ_i = n_i · (R_iᵀ z0): the joint axis seen in frame i is row 2 of R_i
            tau[:, i] = np.einsum("ni,ni->n", n, Rs[i][:, 2, :])
        if motor:
            tau = tau + self.G**2 * self.Jm * qdd
        if friction:
            tau = tau + self.friction(qd)
        return tau.reshape(shape)

    def friction(self, qd) -> np.ndarray:
        """Joint friction torque ``G² B q̇ + |G| Tc`` (Tc by the sign of q̇; 0 at rest).

        The torque the motors must supply to overcome friction (it has the sign of q̇).

        Parameters
        ----------
        qd : array_like, shape (..., 6)

        Returns
        -------
        ndarray, shape (..., 6)
        """
        qd = _as_config(qd, "qd")
        tc = np.where(qd > 0, self.Tc[:, 0], np.where(qd < 0, self.Tc[:, 1], 0.0))
        return self.G**2 * self.B * qd + np.abs(self.G) * tc

    def gravload(self, q, gravity=None) -> np.ndarray:
        """Joint torques that hold the arm still against gravity, shape (..., 6)."""
        q = _as_config(q)
        z = np.zeros_like(q)
        return self.rne(q, z, z, gravity=gravity, motor=False, friction=False)

    def inertia(self, q, motor: bool = True) -> np.ndarray:
        """Joint-space inertia matrix M(q), shape (..., 6, 6).

        Column j is the RNE torque for q̈ = e_j with no gravity and no velocity; with
        ``motor=True`` the reflected rotor inertias ``G² Jm`` are on the diagonal.
        """
        motor = check_bool("motor", motor)
        q = _as_config(q)
        qq = np.broadcast_to(q[..., None, :], q.shape[:-1] + (DOF, DOF))
        eye = np.broadcast_to(np.eye(DOF), qq.shape)
        cols = self.rne(
            qq, np.zeros_like(qq), eye, gravity=np.zeros(3), motor=motor, friction=False
        )
        return np.swapaxes(cols, -1, -2)

    def coriolis(self, q, qd) -> np.ndarray:
        """Coriolis and centripetal torques c(q, q̇) (no gravity, no friction), shape (..., 6)."""
        q, qd = np.broadcast_arrays(_as_config(q), _as_config(qd, "qd"))
        return self.rne(q, qd, np.zeros_like(q), gravity=np.zeros(3), motor=False, friction=False)


#: The default model (with the pedestal, d1 = 0.67183 m).
PUMA560 = Puma560()

link_frames = PUMA560.link_frames
fkine = PUMA560.fkine
position = PUMA560.position
segments = PUMA560.segments
jacobian = PUMA560.jacobian
jacobian_dot_qd = PUMA560.jacobian_dot_qd
ik = PUMA560.ik
ik_position = PUMA560.ik_position
rne = PUMA560.rne
friction = PUMA560.friction
gravload = PUMA560.gravload
inertia = PUMA560.inertia
coriolis = PUMA560.coriolis
