"""Continuous-time RNN of leaky-integrator units (discrete Elman network when τ = 1).

Equations (Euler, Δt = 1; Tani 2014, Eq. 3 with the sign typo fixed)::

    u_t = (1 - 1/τ) u_{t-1} + (1/τ) (W a_{t-1} + W_in x~_t + b),   a_t = f(u_t)
    y_t = g(W_out a_t + b_out)
    x~_t = (1 - β) x_t + β y_{t-1}     (β = ``mix``; 0 = open loop)

``f`` is sigmoid or tanh, ``g`` linear, sigmoid or softmax (MSE for the first two, KL for
softmax). Each training sequence ``k`` has its own initial potential on the units ``c0_units``:
``u_{-1}[c0_units] = c0[k]``; the other units start at ``u0`` (default 0).

Parameters (``model.params``)
-----------------------------
``W`` (N, N), ``W_in`` (N, n_in), ``b`` (N,), ``W_out`` (n_out, N), ``b_out`` (n_out,),
``c0`` (n_seq, len(c0_units)) — present only when ``c0_units`` is non-empty.

Example
-------
Three circles of different speeds, learned from one initial state each, and regenerated in
closed loop from their first point:

>>> import numpy as np
>>> from seqbook import config
>>> from seqbook.nn import CTRNN, Adam, fit, next_step_batch
>>> t = np.arange(41)[None, :, None]
>>> w = np.array([1.0, 1.5, 2.0])[:, None, None] * 2 * np.pi / 40
>>> seqs = 0.8 * np.concatenate([np.sin(w * t), np.cos(w * t)], axis=-1)   # (3, 41, 2)
>>> net = CTRNN(2, 16, 2, tau=2.0, n_seq=3, c0_units=range(4), rng=config.rng(0))
>>> net
CTRNN(n_in=2, n_hidden=16, n_out=2, activation='tanh', readout='linear', n_seq=3, c0_units=[0, 1, 2, 3], weight_scale=1.0, dtype=float64)
  tau: 2 (all 16 units)
  params (350 numbers): W (16, 16), W_in (16, 2), b (16,), W_out (2, 16), b_out (2,), c0 (3, 4)
>>> history = fit(net, next_step_batch(seqs), Adam(0.01), epochs=300, loss_kwargs={"mix": 0.5})
>>> bool(history[-1] < 0.1 * history[0])
True
>>> out = net.generate(seqs[:, 0], steps=40, index=[0, 1, 2])
>>> out["y"].shape
(3, 40, 2)
"""

from __future__ import annotations

import numpy as np

from seqbook.nn import init
from seqbook.nn._checks import check_dtype, check_int, check_mask01, check_tau, check_units
from seqbook.nn._leaky import LeakyNet
from seqbook.nn.activations import check_activation
from seqbook.nn.closed_loop import ClosedLoop

READOUTS = ("linear", "sigmoid", "softmax")


class CTRNN(LeakyNet):
    """Leaky-integrator RNN with a dense readout and learned initial states.

    Parameters
    ----------
    n_in, n_hidden, n_out : int
        Sizes (``N = n_hidden``).
    tau : float or array (n_hidden,)
        Time constants, each >= 1 (1 = Elman network).
    activation : {"tanh", "sigmoid"}
    readout : {"linear", "sigmoid", "softmax"}
    n_seq : int
        Number of training sequences (rows of ``c0``).
    c0_units : None, bool mask (n_hidden,) or indices
        Units whose initial potential is learned per sequence.
    u0 : float or array (n_hidden,)
        Fixed initial potential of the other units (and start of recognition).
    W_mask : 0/1 array (n_hidden, n_hidden), optional
        Connectivity of ``W`` (0 = no connection; kept at 0 in training).
    W_in_mask : 0/1 array (n_hidden, n_in), optional
    weight_scale : float
        Recurrent weights ~ N(0, weight_scale^2 / n_hidden); input/readout Glorot-uniform.
    dtype : float32 or float64
    rng : numpy.random.Generator, optional
        For the initial weights (default ``seqbook.config.rng(0)``).
    """

    def __init__(
        self,
        n_in: int,
        n_hidden: int,
        n_out: int,
        tau=1.0,
        activation: str = "tanh",
        readout: str = "linear",
        n_seq: int = 1,
        c0_units=None,
        u0=0.0,
        W_mask=None,
        W_in_mask=None,
        weight_scale: float = 1.0,
        dtype=np.float64,
        rng: np.random.Generator | None = None,
    ):
        from seqbook.config import rng as make_rng

        rng = make_rng(0) if rng is None else rng
        self.n_in = check_int("n_in", n_in, 0)
        self.N = self.n_hidden = check_int("n_hidden", n_hidden)
        self.n_out = check_int("n_out", n_out)
        self.n_seq = check_int("n_seq", n_seq)
        self.dtype = check_dtype(dtype)
        self.activation = check_activation(activation, "activation", ("tanh", "sigmoid"))
        self.readout_kind = check_activation(readout, "readout", READOUTS)
        self.tau = check_tau(tau, self.N)
        self.c0_units = check_units("c0_units", c0_units, self.N)
        u0a = np.asarray(u0, dtype=np.float64)
        if u0a.ndim == 0:
            u0a = np.full(self.N, float(u0a))
        if u0a.shape != (self.N,) or not np.all(np.isfinite(u0a)):
            raise ValueError(f"u0 must be a finite scalar or shape ({self.N},), got {np.shape(u0)}")
        self.u0 = u0a.astype(self.dtype)
        N = self.N
        self.W_mask = (
            None if W_mask is None else check_mask01("W_mask", W_mask, (N, N)).astype(self.dtype)
        )
        self.W_in_mask = (
            None
            if W_in_mask is None
            else check_mask01("W_in_mask", W_in_mask, (N, self.n_in)).astype(self.dtype)
        )
        self.segments = [(slice(0, N), self.activation)]
        self.readout = "dense"
        self.out_groups = [("out", self.n_out, self.readout_kind)]
        dt = self.dtype
        self.params = {
            "W": init.scaled_recurrent(N, rng, weight_scale, dt),
            "W_in": init.glorot_uniform((N, self.n_in), rng, dtype=dt)
            if self.n_in
            else np.zeros((N, 0), dt),
            "b": np.zeros(N, dt),
            "W_out": init.glorot_uniform((self.n_out, N), rng, dtype=dt),
            "b_out": np.zeros(self.n_out, dt),
        }
        if self.W_mask is not None:
            self.params["W"] *= self.W_mask
        if self.W_in_mask is not None:
            self.params["W_in"] *= self.W_in_mask
        if self.c0_units.size:
            self.params["c0"] = np.repeat(self.u0[None, self.c0_units], self.n_seq, axis=0).astype(
                dt
            )
        self.config = {
            "n_in": self.n_in,
            "n_hidden": N,
            "n_out": self.n_out,
            "activation": self.activation,
            "readout": self.readout_kind,
            "n_seq": self.n_seq,
            "c0_units": self.c0_units.tolist(),
            "weight_scale": float(weight_scale),
            "dtype": str(self.dtype),
        }
        self.config_arrays = {"tau": self.tau, "u0": self.u0}
        if self.W_mask is not None:
            self.config_arrays["W_mask"] = self.W_mask
        if self.W_in_mask is not None:
            self.config_arrays["W_in_mask"] = self.W_in_mask
        self._setup_engine()

    def _named_groups(self) -> dict[str, np.ndarray]:
        groups = {"hidden": np.arange(self.N)}
        if self.c0_units.size:
            groups["c0"] = self.c0_units
        return groups

    def closed_loop_map(self, x=None) -> ClosedLoop:
        """The autonomous map on the potentials ``u`` (shape (N,)).

        Parameters
        ----------
        x : ndarray (n_in,), optional
            Constant input. Default: the prediction is fed back (needs n_in == n_out).

        Returns
        -------
        ClosedLoop
            Groups: ``"all"``, ``"hidden"`` (all units) and ``"c0"`` (the learned-initial-state
            units, if any). ``sample_state``: a learned initial state plus N(0, 1) noise.
        """
        return self._closed_loop(x, self._named_groups(), "membrane potentials u")
