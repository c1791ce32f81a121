"""The PUMA 560 arm in numpy: kinematics, inverse kinematics and rigid-body dynamics.

The model is the one of Corke's Robotics Toolbox (standard Denavit–Hartenberg convention,
kinematic and dynamic parameters from Corke & Armstrong-Hélouvry 1994, joint limits from
Wang & Chen 1991); the numbers are listed in ``shared/reference/puma560.md``.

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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = [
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
qz = np.zeros(DOF)  #: zero angles: arm straight up, forearm pointing forward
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


def _as_config(q, name: str = "q") -> np.ndarray:
    """Float array of shape (..., 6) with finite values, else ValueError/TypeError."""
    try:
        q = np.asarray(q, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            f"{name} must be an array of joint angles, got {type(q).__name__}"
        ) from None
    if q.ndim == 0 or q.shape[-1] != DOF:
        raise ValueError(
            f"{name} must have shape (..., {DOF}) (one angle per joint), got shape {q.shape}"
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


def _skew_axis_error(R_d: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Rotation vector (world frame) that turns R into R_d: log(R_d Rᵀ), shape (..., 3)."""
    R_e = R_d @ np.swapaxes(R, -1, -2)
    flat = R_e.reshape(-1, 3, 3)
    return Rotation.from_matrix(flat).as_rotvec().reshape(R_e.shape[:-2] + (3,))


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


#: The default model (with the pedestal, d1 = 0.67183 m).
PUMA560 = Puma560()

link_frames = PUMA560.link_frames
fkine = PUMA560.fkine
segments = PUMA560.segments
jacobian = PUMA560.jacobian
jacobian_dot_qd = PUMA560.jacobian_dot_qd
