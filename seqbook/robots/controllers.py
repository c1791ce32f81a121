"""Small vectorised controllers for the mobile robot: B continuous-time RNNs at once.

A CTRNN (Beer 1995; the unit of Paine & Tani 2005 and Tani, Nishimoto & Paine 2008, Sec. 4)

.. math::  \\tau_i \\dot u_i = -u_i + \\sum_j W_{ij} a_j + \\sum_k W^{in}_{ik} s_k + b_i,
           \\qquad a_i = \\sigma(u_i)

is integrated with the robot's time step (explicit Euler). Two motor units read the neurons,
``m = sigma(W_out a + b_out)``, and set the wheel speeds ``max_speed (2 m - 1)``. Every
parameter carries a leading batch axis, so one object drives a whole population.

Structure and interventions (for the evolved bottleneck network of Paine & Tani 2005 and
Tani, Nishimoto & Paine 2008, §5, Figs. 17-19):

* named unit groups (``groups=``) and connectivity masks (``mask``, ``mask_in``,
  ``mask_out``): a masked weight is 0 whatever the genome says; ``bottleneck_layout`` gives
  the bottleneck architecture, ``fully_connected_layout`` the standard one;
* ``clamp(group, values)`` holds a group at given activations (or potentials), per
  individual; ``unclamp`` releases it;
* ``lesioned(cut=[(src, dst), ...])`` is a copy with the connections from group ``src`` to
  group ``dst`` cut (``"sensors"`` as a source, ``"motors"`` as a destination), continuing
  from the current state.

Examples
--------
>>> import numpy as np
>>> from seqbook.robots.controllers import CTRNNController, bottleneck_layout
>>> lay = bottleneck_layout()
>>> lay.n_neurons, sorted(lay.groups)
(11, ['bottleneck', 'lower', 'motor', 'task', 'upper'])
>>> rng = np.random.default_rng(0)
>>> B, N, S = 3, lay.n_neurons, 8
>>> c = CTRNNController(rng.normal(size=(B, N, N)), rng.normal(size=(B, N, S)),
...                     np.zeros((B, N)), np.full((B, N), 2.0), rng.normal(size=(B, 2, N)),
...                     np.zeros((B, 2)), 0.2, layout=lay)
>>> bool(np.all(c.W_eff[:, lay.groups["upper"]][:, :, lay.groups["lower"]] == 0))
True
>>> c.clamp("bottleneck", [[0.2, 0.8]] * 3)
>>> wheels = c(np.zeros((B, S)))
>>> c.units("bottleneck").round(6).tolist()[0]
[0.2, 0.8]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "CTRNNController",
    "Layout",
    "bottleneck_layout",
    "fully_connected_layout",
    "random_navigators",
]


def _sigmoid(x):
    return 0.5 * (1.0 + np.tanh(0.5 * x))


@dataclass(frozen=True)
class Layout:
    """Unit groups and connectivity of a CTRNN controller.

    Attributes
    ----------
    n_neurons : int
    n_sensors : int
    groups : dict of str -> ndarray of int
        Named groups of neuron indices (``"all"`` is added by the controller).
    mask : ndarray of bool, shape (N, N)
        ``mask[i, j]``: neuron j may connect to neuron i.
    mask_in : ndarray of bool, shape (N, S)
        ``mask_in[i, k]``: sensor k may reach neuron i.
    mask_out : ndarray of bool, shape (2, N)
        ``mask_out[m, i]``: neuron i may drive motor unit m (0 left, 1 right wheel).
    """

    n_neurons: int
    n_sensors: int
    groups: dict
    mask: np.ndarray
    mask_in: np.ndarray
    mask_out: np.ndarray


def bottleneck_layout(n_sensors: int = 8) -> Layout:
    """The bottleneck CTRNN of Paine & Tani (2005; Tani, Nishimoto & Paine 2008, §5).

    11 neurons: 5 *lower* neurons (0-4) receive the proximity sensors and among them the 2
    *motor* neurons (0, 1) drive the left and right wheel motor units; 2 *bottleneck*
    neurons (5, 6) are the only link between the lower and the 4 *upper* neurons (7-10), of
    which 7 and 8 are the *task* neurons (their initial states select the route). Lower,
    bottleneck and upper neurons are fully connected within their level (self-connections
    included); lower ↔ bottleneck and bottleneck ↔ upper connect both ways; lower and upper
    do not touch. Which neurons connect inside a level, and that links go both ways, are
    our reading of the papers' figures ([choice]).

    Returns
    -------
    Layout
    """
    lower, bottleneck, upper = np.arange(0, 5), np.arange(5, 7), np.arange(7, 11)
    N = 11
    level = np.zeros(N, dtype=int)
    level[bottleneck], level[upper] = 1, 2
    mask = np.abs(level[:, None] - level[None, :]) <= 1  # neighbouring levels only
    mask_in = np.zeros((N, n_sensors), dtype=bool)
    mask_in[lower] = True
    mask_out = np.zeros((2, N), dtype=bool)
    mask_out[0, 0] = mask_out[1, 1] = True
    groups = {
        "lower": lower,
        "motor": np.array([0, 1]),
        "bottleneck": bottleneck,
        "upper": upper,
        "task": np.array([7, 8]),
    }
    return Layout(N, int(n_sensors), groups, mask, mask_in, mask_out)


def fully_connected_layout(n_neurons: int = 9, n_sensors: int = 8, n_task: int = 2) -> Layout:
    """The standard network of Paine & Tani (2005): ``n_neurons`` fully connected neurons,
    all receiving the sensors; neurons 0 and 1 are the motor neurons (each drives its wheel's
    motor unit) and the last ``n_task`` are the task neurons."""
    N = int(n_neurons)
    if N < 2 + n_task:
        raise ValueError(f"n_neurons must be >= 2 + n_task = {2 + n_task}, got {n_neurons}")
    mask_out = np.zeros((2, N), dtype=bool)
    mask_out[0, 0] = mask_out[1, 1] = True
    groups = {"motor": np.array([0, 1]), "task": np.arange(N - n_task, N)}
    return Layout(
        N, int(n_sensors), groups, np.ones((N, N), bool), np.ones((N, n_sensors), bool), mask_out
    )


class CTRNNController:
    """B CTRNNs mapping proximity sensors to wheel speeds.

    Parameters
    ----------
    W : ndarray, shape (B, N, N)
        Recurrent weights (``W[b, i, j]`` from neuron j to neuron i).
    W_in : ndarray, shape (B, N, S)
        Sensor weights.
    b : ndarray, shape (B, N)
        Biases.
    tau : ndarray, shape (B, N)
        Time constants in units of the time step ``dt`` (``tau >= 1``).
    W_out : ndarray, shape (B, 2, N)
        Weights from the neurons to the left and right motor units.
    b_out : ndarray, shape (B, 2)
    max_speed : float
        Wheel speed (m/s) at motor activation 1 (activation 0 gives ``-max_speed``).
    u0 : ndarray, shape (B, N), optional
        Initial potentials (default zeros).
    layout : Layout, optional
        Groups and masks (e.g. ``bottleneck_layout()``); ``groups``, ``mask``, ``mask_in``
        and ``mask_out`` given explicitly override its parts.
    groups : dict of str -> sequence of int, optional
        Named neuron groups (``"all"`` is always there).
    mask, mask_in, mask_out : array_like of bool, shape (N, N) / (N, S) / (2, N), or with a
        leading batch axis B (a mask per individual), optional
        Connectivity: the weights used are ``W * mask`` etc. (``W_eff``, ``W_in_eff``,
        ``W_out_eff``); the genome arrays ``W``, ``W_in``, ``W_out`` are kept as given.

    Attributes
    ----------
    u : ndarray, shape (B, N)
        Potentials now.
    """

    def __init__(
        self,
        W,
        W_in,
        b,
        tau,
        W_out,
        b_out,
        max_speed: float,
        u0=None,
        *,
        layout: Layout | None = None,
        groups: dict | None = None,
        mask=None,
        mask_in=None,
        mask_out=None,
    ):
        W, W_in, b, tau = (np.asarray(a, dtype=float) for a in (W, W_in, b, tau))
        W_out, b_out = np.asarray(W_out, dtype=float), np.asarray(b_out, dtype=float)
        if W.ndim != 3 or W.shape[1] != W.shape[2]:
            raise ValueError(f"W must have shape (B, N, N), got {W.shape}")
        B, N = W.shape[:2]
        if W_in.ndim != 3 or W_in.shape[:2] != (B, N):
            raise ValueError(f"W_in must have shape ({B}, {N}, n_sensors), got {W_in.shape}")
        expect = {"b": (B, N), "tau": (B, N), "W_out": (B, 2, N), "b_out": (B, 2)}
        for name, arr in (("b", b), ("tau", tau), ("W_out", W_out), ("b_out", b_out)):
            if arr.shape != expect[name]:
                raise ValueError(f"{name} must have shape {expect[name]}, got {arr.shape}")
        for name, arr in (
            ("W", W),
            ("W_in", W_in),
            ("b", b),
            ("tau", tau),
            ("W_out", W_out),
            ("b_out", b_out),
        ):
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} must be finite")
        if np.any(tau < 1.0):
            raise ValueError(f"tau must be >= 1 (in time steps), got min {tau.min()}")
        if not np.isfinite(max_speed) or max_speed <= 0:
            raise ValueError(f"max_speed must be positive, got {max_speed}")
        self.W, self.W_in, self.b, self.tau = W, W_in, b, tau
        self.W_out, self.b_out, self.max_speed = W_out, b_out, float(max_speed)
        self.u0 = np.zeros((B, N)) if u0 is None else np.array(u0, dtype=float)
        if self.u0.shape != (B, N):
            raise ValueError(f"u0 must have shape {(B, N)}, got {self.u0.shape}")
        S = W_in.shape[2]
        if layout is not None:
            if not isinstance(layout, Layout):
                raise TypeError(f"layout must be a Layout, got {type(layout).__name__}")
            if (layout.n_neurons, layout.n_sensors) != (N, S):
                raise ValueError(
                    f"layout is for {layout.n_neurons} neurons and {layout.n_sensors} sensors; "
                    f"the weights have N={N}, S={S}"
                )
            groups = layout.groups if groups is None else groups
            mask = layout.mask if mask is None else mask
            mask_in = layout.mask_in if mask_in is None else mask_in
            mask_out = layout.mask_out if mask_out is None else mask_out
        self._groups = self._check_groups(groups, N)
        self.mask = self._check_mask("mask", mask, (N, N))
        self.mask_in = self._check_mask("mask_in", mask_in, (N, S))
        self.mask_out = self._check_mask("mask_out", mask_out, (2, N))
        self._clamps: dict[str, tuple[np.ndarray, np.ndarray, str]] = {}
        self._apply_masks()
        self.reset()

    # ------------------------------------------------------------------ structure
    def _check_groups(self, groups, N: int) -> dict:
        out = {"all": np.arange(N)}
        if groups is None:
            return out
        if not isinstance(groups, dict):
            raise TypeError(
                f"groups must be a dict of name -> indices, got {type(groups).__name__}"
            )
        for name, idx in groups.items():
            if not isinstance(name, str) or name in ("all", "sensors", "motors"):
                raise ValueError(
                    f"group names must be strings other than 'all', 'sensors', 'motors', "
                    f"got {name!r}"
                )
            i = np.asarray(idx).reshape(-1)
            if i.dtype.kind not in "iu" or i.size == 0 or i.min() < 0 or i.max() >= N:
                raise ValueError(
                    f"group {name!r} must hold neuron indices in [0, {N}), got {idx!r}"
                )
            out[name] = i.astype(int)
        return out

    def _check_mask(self, name: str, mask, shape: tuple):
        if mask is None:
            return None
        m = np.asarray(mask)
        if m.dtype != bool and not np.isin(m, (0, 1)).all():
            raise ValueError(f"{name} must be boolean (or 0/1)")
        m = m.astype(bool)
        if m.shape not in (shape, (self.batch,) + shape):
            raise ValueError(
                f"{name} must have shape {shape} or {(self.batch,) + shape}, got {m.shape}"
            )
        return np.broadcast_to(m, (self.batch,) + shape).copy()

    def _apply_masks(self) -> None:
        """Effective weights: the genome times the masks (the genome itself if unmasked)."""
        self.W_eff = self.W if self.mask is None else self.W * self.mask
        self.W_in_eff = self.W_in if self.mask_in is None else self.W_in * self.mask_in
        self.W_out_eff = self.W_out if self.mask_out is None else self.W_out * self.mask_out

    @property
    def batch(self) -> int:
        return self.W.shape[0]

    @property
    def n_neurons(self) -> int:
        return self.W.shape[1]

    @property
    def groups(self) -> dict:
        """Named neuron groups (a copy), ``"all"`` included."""
        return {k: v.copy() for k, v in self._groups.items()}

    def group(self, name) -> np.ndarray:
        """Neuron indices of group ``name`` (or the indices themselves, checked)."""
        if isinstance(name, str):
            if name not in self._groups:
                raise ValueError(
                    f"unknown group {name!r}: this controller has {sorted(self._groups)}"
                )
            return self._groups[name]
        return self._check_groups({"_": name}, self.n_neurons)["_"]

    def __repr__(self) -> str:
        named = {k: len(v) for k, v in self._groups.items() if k != "all"}
        return (
            f"CTRNNController(B={self.batch}, N={self.n_neurons}, S={self.W_in.shape[2]}, "
            f"tau in [{self.tau.min():.3g}, {self.tau.max():.3g}], groups={named}, "
            f"masked={self.mask is not None or self.mask_in is not None or self.mask_out is not None}, "
            f"clamped={sorted(self._clamps)})"
        )

    # ------------------------------------------------------------------ running
    def reset(self) -> None:
        """Set the potentials back to ``u0`` (clamped groups at their clamp values)."""
        self.u = self.u0.copy()
        self._hold()

    def __call__(self, s: np.ndarray) -> np.ndarray:
        """One Euler step from sensors ``s`` (B, S); returns wheel speeds (B, 2) in m/s."""
        a = _sigmoid(self.u)
        # tau du/dt = -u + W a + W_in s + b   (Euler, dt = 1 step)
        net = (
            np.einsum("bij,bj->bi", self.W_eff, a)
            + np.einsum("bik,bk->bi", self.W_in_eff, s)
            + self.b
        )
        self.u = self.u + (-self.u + net) / self.tau
        self._hold()
        a = _sigmoid(self.u)
        m = _sigmoid(np.einsum("bmi,bi->bm", self.W_out_eff, a) + self.b_out)
        return self.max_speed * (2.0 * m - 1.0)

    # ------------------------------------------------------------------ interventions
    def units(self, group="all", what: str = "a") -> np.ndarray:
        """Activations (``what="a"``) or potentials (``"u"``) of a group now, shape (B, g)."""
        u = self.u[:, self.group(group)]
        if what == "a":
            return _sigmoid(u)
        if what == "u":
            return u.copy()
        raise ValueError(f"what must be 'a' or 'u', got {what!r}")

    def clamp(self, group, values, what: str = "a") -> None:
        """Hold a group of neurons at ``values`` from now on (until ``unclamp``).

        Parameters
        ----------
        group : str or sequence of int
        values : array_like, shape (g,) or (B, g)
            Activations in (0, 1) (``what="a"``; held through the potential
            ``u = log(a / (1 − a))``) or potentials (``what="u"``). A NaN entry leaves that
            neuron of that individual free (e.g. clamp only some individuals).
        what : {"a", "u"}

        The clamped values replace the potentials after every Euler step, so the other
        neurons and the motors read them at every step (Paine & Tani 2005's clamping of the
        bottleneck neurons). To fix a group at the values it has now (a lesion that freezes
        it): ``c.clamp(g, c.units(g, what="u"), what="u")``.
        """
        idx = self.group(group)
        v = np.asarray(values, dtype=float)
        if v.shape not in ((idx.size,), (self.batch, idx.size)):
            raise ValueError(
                f"clamp values for {idx.size} neurons must have shape ({idx.size},) or "
                f"({self.batch}, {idx.size}), got {v.shape}"
            )
        v = np.broadcast_to(v, (self.batch, idx.size)).copy()
        free = np.isnan(v)
        if what == "a":
            if np.any((v[~free] <= 0) | (v[~free] >= 1)):
                raise ValueError("clamped activations must lie in (0, 1)")
            with np.errstate(invalid="ignore"):
                v = np.log(v / (1.0 - v))
        elif what == "u":
            if np.any(np.isinf(v)):
                raise ValueError("clamped potentials must be finite (NaN: leave free)")
        else:
            raise ValueError(f"what must be 'a' or 'u', got {what!r}")
        self._clamps[group if isinstance(group, str) else str(idx.tolist())] = (idx, v, free)
        self._hold()

    def unclamp(self, group=None) -> None:
        """Release a clamped group (``None``: all)."""
        if group is None:
            self._clamps.clear()
            return
        key = group if isinstance(group, str) else str(self.group(group).tolist())
        if key not in self._clamps:
            raise ValueError(f"group {group!r} is not clamped; clamped: {sorted(self._clamps)}")
        del self._clamps[key]

    def _hold(self) -> None:
        for idx, v, free in self._clamps.values():
            self.u[:, idx] = np.where(free, self.u[:, idx], v)

    def lesioned(self, cut=()) -> CTRNNController:
        """A copy with connections cut, continuing from the current state.

        Parameters
        ----------
        cut : sequence of (src, dst)
            Cut every connection from group ``src`` to group ``dst`` (groups by name or
            indices; ``"sensors"`` as ``src`` cuts sensor inputs, ``"motors"`` as ``dst`` the
            drive of the motor units). E.g. ``[("lower", "bottleneck")]``: the upper level
            runs without hearing the lower one (Tani, Nishimoto & Paine 2008, Fig. 19).

        Returns
        -------
        CTRNNController
            Same genome, masks with the cut connections removed, the same potentials ``u``,
            ``u0`` and clamps.
        """
        B, N, S = self.batch, self.n_neurons, self.W_in.shape[2]
        mask = np.ones((B, N, N), bool) if self.mask is None else self.mask.copy()
        mask_in = np.ones((B, N, S), bool) if self.mask_in is None else self.mask_in.copy()
        mask_out = np.ones((B, 2, N), bool) if self.mask_out is None else self.mask_out.copy()
        for pair in cut:
            if not (isinstance(pair, tuple | list) and len(pair) == 2):
                raise ValueError(f"cut must be a list of (src, dst) pairs, got {pair!r}")
            src, dst = pair
            if isinstance(src, str) and src == "sensors":
                if isinstance(dst, str) and dst == "motors":
                    raise ValueError("sensors do not connect to the motors directly")
                mask_in[:, self.group(dst), :] = False
            elif isinstance(dst, str) and dst == "motors":
                mask_out[:, :, self.group(src)] = False
            else:
                s_idx, d_idx = self.group(src), self.group(dst)
                mask[:, d_idx[:, None], s_idx[None, :]] = False
        new = CTRNNController(
            self.W,
            self.W_in,
            self.b,
            self.tau,
            self.W_out,
            self.b_out,
            self.max_speed,
            self.u0,
            groups={k: v for k, v in self._groups.items() if k != "all"},
            mask=mask,
            mask_in=mask_in,
            mask_out=mask_out,
        )
        new._clamps = {k: (i, v.copy(), f.copy()) for k, (i, v, f) in self._clamps.items()}
        new.u = self.u.copy()
        return new


def random_navigators(
    B: int,
    rng: np.random.Generator,
    max_speed: float = 0.2,
    n_neurons: int = 5,
    gain: float = 3.0,
    drive: float = 0.5,
    spread: float = 0.5,
    turn_bias: float = 1.0,
) -> CTRNNController:
    """B random 8-sensor CTRNNs that drive forward, steer away from walls and turn at random.

    Neurons 0 and 1 act as left/right motor neurons: each gets a wall-avoiding sensor pattern
    (a wall on the left excites the left-wheel neuron and inhibits the right one) scaled by
    ``gain``, plus random sensor weights (standard deviation ``spread``) and an opposite random
    bias (standard deviation ``turn_bias``) that makes the network prefer one side. The other
    neurons are random hidden neurons with slow time constants (5 to 50 steps) feeding both
    motors, so different networks choose different branches at the junctions. With the
    defaults in :func:`seqbook.robots.mobile.make_maze`, about half of the robots reach a goal
    within 400 steps, spread over all 8 goals.

    Parameters
    ----------
    B : int
        Number of controllers.
    rng : numpy.random.Generator
    max_speed : float
        Wheel speed scale (m/s).
    n_neurons : int
        Neurons per network (at least 3).
    gain : float
        Strength of the wall-avoiding sensor pattern.
    drive : float
        Forward drive: the motor bias is ``drive - 2 +`` noise (0 means no net drive at rest).
    spread : float
        Standard deviation of the random weights.
    turn_bias : float
        Standard deviation of the random left/right preference.
    """
    N, S = int(n_neurons), 8
    if N < 3:
        raise ValueError(f"n_neurons must be >= 3, got {n_neurons}")
    # sensors: L90, L45, L10, R10, R45, R90, rear right, rear left (KHEPERA_ANGLES)
    avoid = gain * np.array([1.0, 1.5, 2.0, -2.0, -1.5, -1.0, 0.0, 0.0])
    W_in = spread * rng.normal(0.0, 1.0, (B, N, S))
    W_in[:, 0] += avoid
    W_in[:, 1] -= avoid
    W = spread * rng.normal(0.0, 1.0, (B, N, N))
    b = rng.normal(0.0, 1.0, (B, N))
    pref = turn_bias * rng.standard_normal(B)
    b[:, 0] += pref
    b[:, 1] -= pref
    tau = np.concatenate(
        [rng.uniform(1.0, 3.0, (B, 2)), np.exp(rng.uniform(np.log(5.0), np.log(50.0), (B, N - 2)))],
        axis=1,
    )
    W_out = np.zeros((B, 2, N))
    W_out[:, 0, 0] = 4.0
    W_out[:, 1, 1] = 4.0
    W_out[:, :, 2:] = spread * rng.normal(0.0, 1.0, (B, 2, N - 2))
    b_out = drive - 2.0 + 0.3 * rng.standard_normal((B, 2))
    return CTRNNController(W, W_in, b, tau, W_out, b_out, max_speed)
