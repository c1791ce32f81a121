"""Multiple-timescale RNN (Yamashita & Tani 2008; Tani 2014, §II-B, Eq. 3-8).

Units in three levels, each with its own time constant: input-output units (τ = 2; here the
*output* units, whose potentials are the logits of softmax groups, e.g. a 36-cell vision map and a
64-cell proprioception map), fast context units (τ = 5) and slow context units (τ = 70)::

    u_t = (1 - 1/τ) u_{t-1} + (1/τ) (W a_{t-1} + W_in x~_t + b)        (Tani 2014, Eq. 3)
    a_t = softmax per output group (I/O units), sigmoid (context units)
    y_t = a_t[io]       loss: KL per softmax group (Eq. 4), MSE for sigmoid/linear groups
    x~_t = (1 - β) x_t + β y_{t-1}       β = ``mix`` (e.g. 0.9: 90 % own prediction)

(``a = σ(u + b)`` in the paper is the same model with the bias moved into the potential.) The
learned initial potentials of the intention units (Eq. 8) are ``c0``. BPTT is Eq. 6-7; with
``mix > 0`` the gradient includes the path through the fed-back prediction
(``feedback_grad="exact"``, equal to finite differences) unless ``feedback_grad="paper"``
treats the fed-back input as a constant (an approximation).

Connectivity (defaults, as in the paper): slow units and I/O units are not connected (either
way); I/O groups are not connected with each other; input group g drives I/O group g and the
fast units [choice: the paper's separate input units are folded into ``W_in``].

Unit order in ``u``: ``[io groups..., fast, slow]``.

Parameters (``model.params``)
-----------------------------
``W`` (N, N), ``W_in`` (N, n_in), ``b`` (N,), ``c0`` (n_seq, len(c0_units)).

Example
-------
Two softmax groups, fast and slow context; the level connectivity keeps slow and I/O apart:

>>> import numpy as np
>>> net = MTRNN([("vision", 4, "softmax"), ("proprio", 3, "softmax")], n_fast=6, n_slow=3,
...             n_seq=2, rng=np.random.default_rng(0))
>>> sorted(net.unit_groups())
['all', 'c0', 'fast', 'io', 'proprio', 'slow', 'vision']
>>> g = net.unit_groups()
>>> bool(np.all(net.params["W"][np.ix_(g["io"], g["slow"])] == 0))
True
>>> x0 = np.full((2, 7), [0.25] * 4 + [1 / 3] * 3)
>>> y = net.generate(x0, steps=10, index=[0, 1])["y"]            # (B, steps, n_io)
>>> np.allclose(y[..., :4].sum(-1), 1) and np.allclose(y[..., 4:].sum(-1), 1)
True
"""

from __future__ import annotations

import numpy as np

from seqbook.nn import init
from seqbook.nn._checks import check_dtype, check_int, check_mask01, check_tau, check_units
from seqbook.nn._leaky import LeakyNet
from seqbook.nn.activations import _slices
from seqbook.nn.closed_loop import ClosedLoop
from seqbook.nn.losses import OUTPUT_KINDS


def _check_groups(groups) -> list[tuple[str, int, str]]:
    out = []
    try:
        items = [tuple(g) for g in groups]
    except TypeError:
        raise ValueError(
            f"out_groups must be a list of (name, size, kind), got {groups!r}"
        ) from None
    if not items:
        raise ValueError("out_groups must name at least one output group")
    for g in items:
        if len(g) != 3 or not isinstance(g[0], str):
            raise ValueError(f"each output group must be (name, size, kind), got {g!r}")
        name, size, kind = g
        check_int(f"size of output group {name!r}", size)
        if kind not in OUTPUT_KINDS:
            raise ValueError(
                f"kind of output group {name!r} must be one of {list(OUTPUT_KINDS)}, got {kind!r}"
            )
        out.append((name, int(size), kind))
    names = [g[0] for g in out]
    reserved = {"all", "io", "fast", "slow", "c0"}
    if len(set(names)) != len(names) or reserved & set(names):
        raise ValueError(
            f"output group names must be distinct and not in {sorted(reserved)}, got {names}"
        )
    return out


class MTRNN(LeakyNet):
    """Multiple-timescale RNN.

    Parameters
    ----------
    out_groups : list of (name, size, kind)
        Output (I/O) unit groups; kind ``"softmax"`` (KL), ``"sigmoid"`` or ``"linear"`` (MSE).
        Paper: ``[("vision", 36, "softmax"), ("proprio", 64, "softmax")]``.
    n_fast, n_slow : int
        Fast and slow context units (paper: 60 and 20).
    tau_io, tau_fast, tau_slow : float
        Time constants (paper: 2, 5, 70).
    n_seq : int
        Training sequences (rows of ``c0``).
    c0_units : indices into the N units, bool mask (N,), "slow" or None
        Units with learned initial potentials. Default: the first 2 slow units (the paper's
        intention units); ``"slow"``: all slow units.
    in_sizes : list of int, optional
        Sizes of the input groups matched to the output groups for the default ``W_in_mask``
        (default: the output group sizes, i.e. the inputs are coded like the outputs).
    W_mask : 0/1 array (N, N), optional
        Replaces the default level connectivity (row = receiving unit).
    W_in_mask : 0/1 array (N, n_in), optional
    weight_scale : float
    dtype : float32 or float64
    rng : numpy.random.Generator, optional
    """

    def __init__(
        self,
        out_groups,
        n_fast: int,
        n_slow: int,
        tau_io: float = 2.0,
        tau_fast: float = 5.0,
        tau_slow: float = 70.0,
        n_seq: int = 1,
        c0_units="default",
        in_sizes=None,
        W_mask=None,
        W_in_mask=None,
        weight_scale: float = 1.0,
        dtype=np.float64,
        rng: np.random.Generator | None = None,
    ):
        from seqbook.config import rng as make_rng

        rng = make_rng(0) if rng is None else rng
        self.out_groups = _check_groups(out_groups)
        self.n_io = self.n_out = sum(g[1] for g in self.out_groups)
        self.n_fast = check_int("n_fast", n_fast, 0)
        self.n_slow = check_int("n_slow", n_slow, 0)
        self.N = N = self.n_io + self.n_fast + self.n_slow
        self.n_seq = check_int("n_seq", n_seq)
        self.dtype = dt = check_dtype(dtype)
        in_sizes = (
            [g[1] for g in self.out_groups] if in_sizes is None else [int(s) for s in in_sizes]
        )
        if len(in_sizes) != len(self.out_groups) or any(s < 0 for s in in_sizes):
            raise ValueError(
                f"in_sizes must give one non-negative size per output group ({len(self.out_groups)}), "
                f"got {in_sizes}"
            )
        self.in_sizes = in_sizes
        self.n_in = sum(in_sizes)
        for name, v in (("tau_io", tau_io), ("tau_fast", tau_fast), ("tau_slow", tau_slow)):
            check_tau(v, 1, name)
        self.tau_io, self.tau_fast, self.tau_slow = float(tau_io), float(tau_fast), float(tau_slow)
        self.tau = np.concatenate(
            [
                np.full(self.n_io, tau_io),
                np.full(self.n_fast, tau_fast),
                np.full(self.n_slow, tau_slow),
            ]
        ).astype(dt)
        self.sl_io = slice(0, self.n_io)
        self.sl_fast = slice(self.n_io, self.n_io + self.n_fast)
        self.sl_slow = slice(self.n_io + self.n_fast, N)
        if isinstance(c0_units, str):
            if c0_units == "default":
                c0_units = np.arange(self.sl_slow.start, self.sl_slow.start + min(2, self.n_slow))
            elif c0_units == "slow":
                c0_units = np.arange(self.sl_slow.start, N)
            else:
                raise ValueError(
                    f"c0_units must be indices, a bool mask, 'default' or 'slow', got {c0_units!r}"
                )
        self.c0_units = check_units("c0_units", c0_units, N)
        self.u0 = np.zeros(N, dt)
        io_sls = _slices([g[1] for g in self.out_groups])
        in_sls = _slices(in_sizes)
        self.segments = [(sl, g[2]) for sl, g in zip(io_sls, self.out_groups)]
        if self.n_fast:
            self.segments.append((self.sl_fast, "sigmoid"))
        if self.n_slow:
            self.segments.append((self.sl_slow, "sigmoid"))
        self.readout = "units"
        if W_mask is None:
            Wm = np.ones((N, N))
            Wm[self.sl_io, self.sl_slow] = 0
            Wm[self.sl_slow, self.sl_io] = 0
            for i, si in enumerate(io_sls):
                for j, sj in enumerate(io_sls):
                    if i != j:
                        Wm[si, sj] = 0
        else:
            Wm = check_mask01("W_mask", W_mask, (N, N))
        if W_in_mask is None:
            Wim = np.zeros((N, self.n_in))
            for si, sx in zip(io_sls, in_sls):
                Wim[si, sx] = 1
            Wim[self.sl_fast, :] = 1
        else:
            Wim = check_mask01("W_in_mask", W_in_mask, (N, self.n_in))
        self.W_mask, self.W_in_mask = Wm.astype(dt), Wim.astype(dt)
        self.params = {
            "W": init.scaled_recurrent(N, rng, weight_scale, dt) * self.W_mask,
            "W_in": init.normal((N, self.n_in), weight_scale / np.sqrt(max(1, self.n_in)), rng, dt)
            * self.W_in_mask,
            "b": np.zeros(N, dt),
        }
        if self.c0_units.size:
            self.params["c0"] = np.zeros((self.n_seq, self.c0_units.size), dt)
        self.config = {
            "out_groups": [list(g) for g in self.out_groups],
            "n_fast": self.n_fast,
            "n_slow": self.n_slow,
            "tau_io": self.tau_io,
            "tau_fast": self.tau_fast,
            "tau_slow": self.tau_slow,
            "n_seq": self.n_seq,
            "c0_units": self.c0_units.tolist(),
            "in_sizes": in_sizes,
            "weight_scale": float(weight_scale),
            "dtype": str(dt),
        }
        self.config_arrays = {"W_mask": self.W_mask, "W_in_mask": self.W_in_mask}
        self._setup_engine()

    def groups(self) -> dict[str, np.ndarray]:
        """Unit indices of ``"io"``, ``"fast"``, ``"slow"``, each output group and ``"c0"``."""
        g = {
            "io": np.arange(self.n_io),
            "fast": np.arange(self.sl_fast.start, self.sl_fast.stop),
            "slow": np.arange(self.sl_slow.start, self.sl_slow.stop),
        }
        for sl, (name, _, _) in zip(_slices([x[1] for x in self.out_groups]), self.out_groups):
            g[name] = np.arange(sl.start, sl.stop)
        if self.c0_units.size:
            g["c0"] = self.c0_units
        return g

    _named_groups = groups

    def closed_loop_map(self, x=None) -> ClosedLoop:
        """The autonomous map on the potentials ``u`` (own prediction fed back unless ``x``).

        Groups: ``"io"``, ``"fast"``, ``"slow"``, one per output group, ``"c0"``.
        """
        return self._closed_loop(x, self.groups(), "membrane potentials u [io, fast, slow]")
