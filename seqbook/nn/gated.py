"""Gated (factored) networks for a repertoire of actions: Droniou, Ivaldi & Sigaud (2014).

The network maps the current position ``x_t`` of a hand, a trace ``m_t`` of where it has been
and an action code ``a`` (which digit; optionally a rotation) to the velocity to command next,
``ẋ_t = f(x_t, g(m_t, a))`` (Droniou et al. 2014, Eq. 7–9). In the paper's notation:

=========================================================  =====================================
``ξ_t = σ(W_in x_t + b_in)``                               position autoencoder, encoder (Eq. 10)
``m_t = (1 − α) m_{t−1} + α ξ_t``,  ``m_{−1} = 0``          memory trace (Eq. 11)
``g_t = σ(W_g1 ((W_m m_t + b_m) ∗ (W_a a)) + b_g)``        upper gated net (Eq. 12)
``ξ̃_t = σ(W_ξ̃ ((W_ξ ξ_t) ∗ (W_g2 g_t)) + b_ξ̃)``             lower gated net (Eq. 13)
``ẋ̂_t = v_s (W_out ξ̃_t + b_out)``                          velocity autoencoder, decoder
=========================================================  =====================================

``∗`` is the element-wise product of two projections (the *factors* of a gated network,
Memisevic 2011): each factor multiplies a linear view of one input by a linear view of the
other, so the action code switches and blends the mappings from position to velocity instead of
adding to them. The biases ``b_m``, ``b_g``, ``b_ξ̃`` are our choice (the paper writes none):
``b_m`` lets the action code act at the first steps, when the trace ``m`` is still ≈ 0.
Positions are divided by ``x_scale`` and velocities by ``v_scale`` (our choice, fixed, so that
the sigmoid autoencoders see numbers of order one).

As a :mod:`seqbook.nn` model (the contract of :mod:`seqbook.nn.contract`) the network predicts
the *next position* ``y_t = x_t + dt ẋ̂_t``: then ``generate`` closes the loop as the paper's
Eq. 17 without noise (``η = 10`` ms), the step API drives it in a robot loop, and the loss,
``mean ||(y_t − x_{t+1}) / (dt v_s)||²``, is the paper's velocity error ``Σ_t ||ẋ̂_t − ẋ_t||²``
with ``ẋ_t = (x_{t+1} − x_t) / dt`` in units of ``v_s``. The action code plays the role of the
learned initial state of the other models: it is held in the state (``c0_units`` are the code
units), each training sequence has its code (the constant ``codes[index]``), and
``infer_initial_state`` *recognises* an observed movement by searching the code that
reproduces it with the weights frozen.

Training follows the paper's order (§IV-B): (1) both autoencoders (:func:`pretrain_autoencoders`),
(2) the lower gated net as a gated autoencoder of ``(ξ, ξ̃)`` (:func:`pretrain_gated_autoencoder`,
Eq. 14–16), (3) the upper net regressed onto that autoencoder's ``g`` (:func:`pretrain_upper`),
(4) global fine-tuning of every matrix on the velocity error (:func:`fine_tune`), with
mini-batches of about 1000 points made of randomly chosen whole trajectories (the memory is
reset at each trajectory's start). :func:`train` runs the four stages.

Example
-------
>>> import numpy as np
>>> from seqbook.nn.gated import GatedNet
>>> net = GatedNet(2, 3, n_xi=8, n_fma=12, n_g=6, n_fg=10, n_xt=8, codes=np.eye(3),
...                rng=np.random.default_rng(0))
>>> out = net.generate(np.zeros((3, 2)), 20, index=[0, 1, 2])
>>> out["y"].shape, out["state"].shape   # positions; closed-loop state [x; m]
((3, 20, 2), (3, 21, 10))
"""

from __future__ import annotations

import numpy as np

from seqbook._checks import check_choice, check_generator, check_scalar
from seqbook.nn._base import ModelBase
from seqbook.nn._checks import check_dtype, check_finite_array, check_int
from seqbook.nn.batch import Batch, pad_batch
from seqbook.nn.closed_loop import ClosedLoop
from seqbook.nn.optim import make_optimizer
from seqbook.nn.state import State

__all__ = [
    "CONNECTIONS",
    "GatedNet",
    "ae_loss_and_grad",
    "fine_tune",
    "gated_ae_loss_and_grad",
    "point_batches",
    "pretrain_autoencoders",
    "pretrain_gated_autoencoder",
    "pretrain_upper",
    "train",
    "trajectory_batches",
    "upper_loss_and_grad",
]


def _sig(u):
    return 0.5 * (1.0 + np.tanh(0.5 * u))  # σ(u) without overflow warnings


#: the connections between unit groups (src, dst) and the weight that carries each
CONNECTIONS = {
    ("io", "xi"): "W_in",
    ("xi", "memory"): "alpha",
    ("memory", "g"): "W_m",
    ("code", "g"): "W_a",
    ("xi", "xi_tilde"): "W_xi",
    ("g", "xi_tilde"): "W_g2",
    ("xi_tilde", "io"): "W_out",
}
_GROUP_ORDER = ("io", "memory", "xi", "g", "xi_tilde", "code")


class GatedNet(ModelBase):
    """The two-level gated network of Droniou et al. (2014), Fig. 2.

    Parameters
    ----------
    n_x : int
        Position dimensions (3: x, y and pen height).
    n_a : int
        Action-code units (10 digits; 12 with the two rotation units).
    n_xi, n_fma, n_g, n_fg, n_xt : int
        Sizes of ξ (and of the memory m), of the factors (m, a), of g, of the factors (g, ξ)
        and of ξ̃ (Table I: 100, 1000, 100, 100, 100).
    alpha : float
        Rate of the memory trace (the paper: 0.02).
    dt : float
        Control period [s] of the prediction ``y = x + dt ẋ̂`` (the paper's mean delay, 10 ms).
    x_scale, v_scale : float
        Fixed units of positions [m] and velocities [m/s] inside the network (our choice).
    codes : ndarray, shape (n_seq, n_a), optional
        Action code of each training sequence (``Batch.index`` selects a row). Default: one
        neutral row (every unit ``1 / n_a``).
    cut : list of [src, dst], optional
        Connections removed (see :meth:`lesioned`; ``[["xi", "memory"]]`` removes the memory).
    init_scale : float
        Standard deviation × sqrt(fan-in) of the initial weights.
    dtype : "float64" or "float32"
    rng : numpy.random.Generator
    """

    _generate_keys = None
    _no_c0_message = "GatedNet has no action-code units (n_a = 0)"

    def __init__(
        self,
        n_x: int = 3,
        n_a: int = 10,
        n_xi: int = 100,
        n_fma: int = 1000,
        n_g: int = 100,
        n_fg: int = 100,
        n_xt: int = 100,
        *,
        alpha: float = 0.02,
        dt: float = 0.01,
        x_scale: float = 0.1,
        v_scale: float = 0.2,
        codes=None,
        cut=None,
        init_scale: float = 1.0,
        dtype="float64",
        rng: np.random.Generator | None = None,
    ):
        self.n_x = check_int("n_x", n_x)
        self.n_a = check_int("n_a", n_a)
        self.n_xi = check_int("n_xi", n_xi)
        self.n_m = self.n_xi
        self.n_fma = check_int("n_fma", n_fma)
        self.n_g = check_int("n_g", n_g)
        self.n_fg = check_int("n_fg", n_fg)
        self.n_xt = check_int("n_xt", n_xt)
        self.alpha = check_scalar("alpha", alpha, minimum=0.0, maximum=1.0)
        self.dt = check_scalar("dt", dt, minimum=0.0, min_inclusive=False)
        self.x_scale = check_scalar("x_scale", x_scale, minimum=0.0, min_inclusive=False)
        self.v_scale = check_scalar("v_scale", v_scale, minimum=0.0, min_inclusive=False)
        init_scale = check_scalar("init_scale", init_scale, minimum=0.0, min_inclusive=False)
        self.dtype = check_dtype(dtype)
        rng = check_generator("rng", rng if rng is not None else np.random.default_rng(0))
        if codes is None:
            codes = np.full((1, self.n_a), 1.0 / self.n_a)
        self.codes = check_finite_array("codes", codes, ndim=2, shape=(None, self.n_a)).astype(
            self.dtype
        )
        if self.codes.shape[0] < 1:
            raise ValueError("codes must hold at least one row (one action code per sequence)")
        self.cut = self._check_cut(cut)
        self.n_in = self.n_out = self.n_x
        self.c0_units = np.arange(self.n_a)
        self.config = {
            "n_x": self.n_x,
            "n_a": self.n_a,
            "n_xi": self.n_xi,
            "n_fma": self.n_fma,
            "n_g": self.n_g,
            "n_fg": self.n_fg,
            "n_xt": self.n_xt,
            "alpha": self.alpha,
            "dt": self.dt,
            "x_scale": self.x_scale,
            "v_scale": self.v_scale,
            "cut": [list(c) for c in self.cut],
            "init_scale": init_scale,
            "dtype": self.dtype.name,
        }
        self.config_arrays = {"codes": self.codes}

        def w(n_out, n_in):
            return (init_scale / np.sqrt(n_in)) * rng.standard_normal((n_out, n_in))

        p = {
            "W_in": w(self.n_xi, self.n_x),
            "b_in": np.zeros(self.n_xi),
            "W_m": w(self.n_fma, self.n_m),
            "b_m": np.ones(self.n_fma),
            "W_a": w(self.n_fma, self.n_a),
            "W_g1": w(self.n_g, self.n_fma),
            "b_g": np.zeros(self.n_g),
            "W_xi": w(self.n_fg, self.n_xi),
            "W_g2": w(self.n_fg, self.n_g),
            "W_xt": w(self.n_xt, self.n_fg),
            "b_xt": np.zeros(self.n_xt),
            "W_out": w(self.n_x, self.n_xt),
            "b_out": np.zeros(self.n_x),
        }
        self.params = {k: v.astype(self.dtype) for k, v in p.items()}
        self._apply_cut(self.params)

    # ------------------------------------------------------------------ basics
    @property
    def n_seq(self) -> int:
        """Training sequences (rows of ``codes``)."""
        return self.codes.shape[0]

    @property
    def tau(self) -> np.ndarray:
        """Time constant of the memory units, ``1 / α`` steps (inf when α = 0 or cut)."""
        k = self.alpha * self._k_mem
        return np.full(self.n_m, np.inf if k == 0 else 1.0 / k)

    def _code_rows(self, index, B: int) -> np.ndarray:
        idx = self._check_index(index, B)
        if idx.size and idx.max() >= self.n_seq:
            raise ValueError(
                f"index must lie in [0, n_seq={self.n_seq}) (one action code per training "
                f"sequence), got values up to {idx.max()}"
            )
        return idx

    def __repr__(self) -> str:
        text = super().__repr__()
        first, rest = text.split("\n", 1)
        return f"{first}\n  n_seq {self.n_seq} action codes of {self.n_a} units\n{rest}"

    @staticmethod
    def _check_cut(cut) -> tuple[tuple[str, str], ...]:
        if cut is None:
            return ()
        out = []
        for pair in cut:
            pair = tuple(pair) if isinstance(pair, (list, tuple)) else pair
            if not isinstance(pair, tuple) or pair not in CONNECTIONS:
                raise ValueError(
                    f"cut must list (src, dst) connections among {sorted(CONNECTIONS)}, "
                    f"got {pair!r}"
                )
            out.append(pair)
        return tuple(sorted(set(out)))

    @property
    def _k_mem(self) -> float:
        """1, or 0 when the memory is cut off from ξ (then m stays at its initial value)."""
        return 0.0 if ("xi", "memory") in self.cut else 1.0

    def _apply_cut(self, arrays: dict) -> None:
        for pair in self.cut:
            name = CONNECTIONS[pair]
            if name in arrays:
                arrays[name][...] = 0.0

    def add_sequences(self, n: int = 1) -> np.ndarray:
        """Add ``n`` training sequences with the neutral code (the mean of the present codes).

        Returns the indices of the new sequences.
        """
        n = check_int("n", n)
        first = self.n_seq
        rows = np.tile(self.codes.mean(0), (n, 1))
        self.codes = np.concatenate([self.codes, rows]).astype(self.dtype)
        self.config_arrays["codes"] = self.codes
        return np.arange(first, self.n_seq)

    def _code(self, index, B: int, code=None) -> np.ndarray:
        if code is not None:
            c = check_finite_array("code", code, dtype=self.dtype)
            if c.ndim == 1:
                c = np.tile(c, (B, 1))
            if c.shape != (B, self.n_a):
                raise ValueError(
                    f"code must have shape ({self.n_a},) or ({B}, {self.n_a}), got {c.shape}"
                )
            return np.array(c, dtype=self.dtype)
        return self.codes[self._code_rows(index, B)].copy()

    # ------------------------------------------------------------------ the layers
    def _layers(self, xin, m_prev, pa):
        """One step (any leading shape): ξ, m, pm, g, px, pg, ξ̃, v, y from x_t and m_{t−1}."""
        p = self.params
        xi = _sig(xin @ (p["W_in"].T / self.x_scale) + p["b_in"])  # Eq. 10
        k = self.alpha * self._k_mem
        m = (1.0 - k) * m_prev + k * xi  # Eq. 11
        return (xi, m, *self._from_memory(xin, xi, m, pa))

    def _from_memory(self, xin, xi, m, pa):
        """pm, g, px, pg, ξ̃, v, y (Eq. 12–13 and the velocity decoder)."""
        p = self.params
        pm = m @ p["W_m"].T + p["b_m"]
        g = _sig((pm * pa) @ p["W_g1"].T + p["b_g"])  # Eq. 12
        px = xi @ p["W_xi"].T
        pg = g @ p["W_g2"].T
        xt = _sig((px * pg) @ p["W_xt"].T + p["b_xt"])  # Eq. 13
        v = self.v_scale * (xt @ p["W_out"].T + p["b_out"])
        y = xin + self.dt * v
        return pm, g, px, pg, xt, v, y

    def _back_from_memory(self, d_y, c, G, *, d_xin_direct: bool = True):
        """Back through ``_from_memory`` (leading axis flattened); returns dξ, dm, dxin, dpa."""
        p = self.params
        xin, xi, m, pa, pm, g, px, pg, xt = c
        d_v = self.dt * d_y
        d_o = self.v_scale * d_v
        G["W_out"] += d_o.T @ xt
        G["b_out"] += d_o.sum(0)
        d_h = (d_o @ p["W_out"]) * xt * (1.0 - xt)
        f = px * pg
        G["W_xt"] += d_h.T @ f
        G["b_xt"] += d_h.sum(0)
        d_f = d_h @ p["W_xt"]
        d_px, d_pg = d_f * pg, d_f * px
        G["W_xi"] += d_px.T @ xi
        d_xi = d_px @ p["W_xi"]
        G["W_g2"] += d_pg.T @ g
        d_hg = (d_pg @ p["W_g2"]) * g * (1.0 - g)
        G["W_g1"] += d_hg.T @ (pm * pa)
        G["b_g"] += d_hg.sum(0)
        d_fma = d_hg @ p["W_g1"]
        d_pm = d_fma * pa
        d_pa = d_fma * pm
        G["W_m"] += d_pm.T @ m
        G["b_m"] += d_pm.sum(0)
        d_m = d_pm @ p["W_m"]
        return d_xi, d_m, d_y, d_pa

    def _forward(self, X, code, beta, m0):
        """Forward over (T, B, n_x) inputs; a cache of (T, B, ·) arrays."""
        T, B, _ = X.shape
        pa = code @ self.params["W_a"].T  # (B, n_fma), the same at every step
        if beta is None:  # teacher forcing: ξ of all steps at once, one loop for the trace
            xin = X
            xi = _sig(X @ (self.params["W_in"].T / self.x_scale) + self.params["b_in"])
            k = self.alpha * self._k_mem
            M = np.empty((T, B, self.n_m), self.dtype)
            m = m0
            for t in range(T):
                m = (1.0 - k) * m + k * xi[t]  # Eq. 11
                M[t] = m
            pm, g, px, pg, xt, v, y = self._from_memory(xin, xi, M, pa[None])
            return dict(
                xin=xin,
                xi=xi,
                m=M,
                pm=pm,
                g=g,
                px=px,
                pg=pg,
                xt=xt,
                v=v,
                y=y,
                pa=pa,
                m0=m0,
                code=code,
            )
        names = ("xin", "xi", "m", "pm", "g", "px", "pg", "xt", "v", "y")
        cache = {k: [] for k in names}
        m, y = m0, None
        for t in range(T):
            xin = X[t] if t == 0 else (1.0 - beta) * X[t] + beta * y  # closed-loop mix
            xi, m, pm, g, px, pg, xt, v, y = self._layers(xin, m, pa)
            for k_, v_ in zip(names, (xin, xi, m, pm, g, px, pg, xt, v, y), strict=True):
                cache[k_].append(v_)
        out = {k: np.stack(v) for k, v in cache.items()}
        out.update(pa=pa, m0=m0, code=code)
        return out

    def _backward(self, cache, dY, beta):
        """BPTT: ``(grads, d code (B, n_a), d m0 (B, n_m))`` from dL/dy of shape (T, B, n_x).

        One loop over time; the prediction is fed back with β (``beta`` an array, possibly 0).
        """
        p = self.params
        G = {k: np.zeros_like(v) for k, v in p.items()}
        T, B, nx = dY.shape
        k = self.alpha * self._k_mem
        beta = np.zeros(nx, self.dtype) if beta is None else beta
        pa = cache["pa"]
        d_pa_tot = np.zeros((B, self.n_fma), self.dtype)
        carry = np.zeros((B, self.n_m), self.dtype)  # dL/dm_t from the later steps
        d_next = np.zeros((B, nx), self.dtype)  # dL/dxin_{t+1}
        for t in range(T - 1, -1, -1):
            d_y = dY[t] + beta * d_next  # xin_{t+1} = (1 − β) X_{t+1} + β y_t
            c = [cache[n][t] for n in ("xin", "xi", "m")] + [pa]
            c += [cache[n][t] for n in ("pm", "g", "px", "pg", "xt")]
            d_xi, d_m, d_xin, d_pa = self._back_from_memory(d_y, c, G)
            d_pa_tot += d_pa
            carry = carry + d_m
            d_xi = d_xi + k * carry  # Eq. 11 backwards
            carry = (1.0 - k) * carry
            xi = cache["xi"][t]
            d_h = d_xi * xi * (1.0 - xi)
            G["W_in"] += (d_h.T @ cache["xin"][t]) / self.x_scale
            G["b_in"] += d_h.sum(0)
            d_next = d_xin + (d_h @ p["W_in"]) / self.x_scale
        G["W_a"] += d_pa_tot.T @ cache["code"]
        d_code = d_pa_tot @ p["W_a"]
        self._apply_cut(G)
        return G, d_code, carry

    def _packed_loss(self, X, Tg, W, code, m0, need_grads):
        """Teacher forcing (β = 0): every counted step at once, one loop for the trace only.

        Only the counted steps (``W > 0``) go through the gated layers: the padding of a
        mini-batch costs nothing. Equal to :meth:`_backward` with β = 0 (tested).
        """
        p = self.params
        T, B, _ = X.shape
        k = self.alpha * self._k_mem
        xi_all = _sig(X @ (p["W_in"].T / self.x_scale) + p["b_in"])  # Eq. 10, all steps
        M = np.empty((T, B, self.n_m), self.dtype)
        m = m0
        for t in range(T):
            m = (1.0 - k) * m + k * xi_all[t]  # Eq. 11
            M[t] = m
        ti, bi = np.nonzero(W.any(axis=2))
        if ti.size == 0:
            raise ValueError("the batch counts no step (mask and weights are all 0)")
        pa_b = code @ p["W_a"].T
        xin, xi, mm, pa = X[ti, bi], xi_all[ti, bi], M[ti, bi], pa_b[bi]
        pm, g, px, pg, xt, v, y = self._from_memory(xin, xi, mm, pa)
        scale = 1.0 / (self.dt * self.v_scale)
        e = (y - Tg[ti, bi]) * scale  # velocity error in units of v_scale
        Wp = W[ti, bi]
        denom = W.sum()
        loss = float((Wp * e * e).sum() / denom)
        if not np.isfinite(loss):
            raise ValueError("GatedNet loss is not finite (NaN or inf): training diverged")
        if not need_grads:
            return loss, None, None
        G = {n: np.zeros_like(a) for n, a in p.items()}
        d_y = (2.0 * scale / denom) * Wp * e
        d_xi, d_m, _, d_pa = self._back_from_memory(d_y, [xin, xi, mm, pa, pm, g, px, pg, xt], G)
        D_xi = np.zeros_like(xi_all)
        D_m = np.zeros_like(M)
        D_xi[ti, bi] = d_xi
        D_m[ti, bi] = d_m
        carry = np.zeros((B, self.n_m), self.dtype)
        for t in range(T - 1, -1, -1):  # the trace, backwards in time
            carry += D_m[t]
            D_xi[t] += k * carry
            carry *= 1.0 - k
        d_h = (D_xi * xi_all * (1.0 - xi_all)).reshape(T * B, -1)
        G["W_in"] += (d_h.T @ X.reshape(T * B, -1)) / self.x_scale
        G["b_in"] += d_h.sum(0)
        S = (bi[None, :] == np.arange(B)[:, None]).astype(self.dtype)  # (B, N) row of each point
        d_pa_b = S @ d_pa
        G["W_a"] += d_pa_b.T @ code
        d_code = d_pa_b @ p["W_a"]
        self._apply_cut(G)
        return loss, G, d_code

    # ------------------------------------------------------------------ loss
    def _loss_core(self, X, Tg, *, step_w, dim_w, code, beta, m0=None, need_grads=True):
        B = X.shape[1]
        m0 = np.zeros((B, self.n_m), self.dtype) if m0 is None else m0
        W = step_w[:, :, None] * (1.0 if dim_w is None else dim_w)
        W = np.ascontiguousarray(np.broadcast_to(W, Tg.shape), dtype=self.dtype)
        if W.sum() <= 0:
            raise ValueError("the batch counts no step (mask and weights are all 0)")
        if beta is None:
            return self._packed_loss(X, Tg, W, code, m0, need_grads)
        cache = self._forward(X, code, beta, m0)
        scale = 1.0 / (self.dt * self.v_scale)
        e = (cache["y"] - Tg) * scale  # velocity error in units of v_scale
        denom = W.sum()
        loss = float((W * e * e).sum() / denom)
        if not np.isfinite(loss):
            raise ValueError("GatedNet loss is not finite (NaN or inf): training diverged")
        if not need_grads:
            return loss, None, None
        dY = (2.0 * scale / denom) * W * e
        G, d_code, _ = self._backward(cache, dY, beta)
        return loss, G, d_code

    def _batch_arrays(self, batch: Batch, mix):
        batch = self._check_batch(batch, self.n_x, self.n_x)
        beta = self._prep_mix(mix, "exact")
        sw, dw = self._loss_weights(batch)
        code = self._code(batch.index, batch.B)
        return self._tb(batch.inputs), self._tb(batch.targets), sw, dw, code, beta

    def loss_and_grad(
        self, batch: Batch, mix=0.0, feedback_grad: str = "exact"
    ) -> tuple[float, dict[str, np.ndarray]]:
        """Velocity error on ``batch`` and its gradient (hand-written BPTT through the trace).

        Parameters
        ----------
        batch : Batch
            ``inputs`` x_t and ``targets`` x_{t+1}, shape (B, T, n_x); ``index`` selects each
            row's action code.
        mix : float or ndarray (n_x,)
            Closed-loop mix β: the input at t ≥ 1 is ``(1 − β) x_t + β y_{t−1}`` (0: teacher
            forcing, the paper's training).
        feedback_grad : "exact"
            The gradient through the fed-back prediction is always exact here.

        Returns
        -------
        loss : float
            ``Σ w ||(y − x_{t+1}) / (dt v_s)||² / Σ w`` over counted entries.
        grads : dict
            Same keys and shapes as ``params``.
        """
        X, Tg, sw, dw, code, beta = self._batch_arrays(batch, mix)
        loss, G, _ = self._loss_core(X, Tg, step_w=sw, dim_w=dw, code=code, beta=beta)
        return loss, G

    def loss(self, batch: Batch, mix=0.0) -> float:
        """The loss of :meth:`loss_and_grad` alone."""
        X, Tg, sw, dw, code, beta = self._batch_arrays(batch, mix)
        return self._loss_core(X, Tg, step_w=sw, dim_w=dw, code=code, beta=beta, need_grads=False)[
            0
        ]

    # ------------------------------------------------------------------ running
    def forward(self, inputs, index=None, code=None, mix=0.0, m0=None) -> dict:
        """Run on positions ``inputs`` (B, T, n_x) with each row's action code.

        Parameters
        ----------
        inputs : ndarray, shape (B, T, n_x)
        index : int or array (B,), optional
            Training sequence of each row (its code ``codes[index]``); default ``0..B-1``.
        code : ndarray (n_a,) or (B, n_a), optional
            Action codes overriding ``codes[index]`` (e.g. an unseen rotation).
        mix : float or ndarray (n_x,)
            Closed-loop mix β (1: generation).
        m0 : ndarray (B, n_m), optional
            Memory before the first step (default 0, the paper's reset).

        Returns
        -------
        dict
            ``"y"`` (B, T, n_x) predicted next positions, ``"v"`` (B, T, n_x) velocities [m/s],
            ``"xi"``, ``"m"``, ``"g"``, ``"xi_tilde"`` (B, T, ·), and ``"state"``
            (B, T + 1, n_x + n_m): ``[x_t; m_{t−1}]`` before step t and ``[y; m]`` after the
            last, the state of :meth:`closed_loop_map`.
        """
        X = check_finite_array("inputs", inputs, ndim=3, shape=(None, None, self.n_x))
        B = X.shape[0]
        beta = self._prep_mix(mix, "exact")
        code = self._code(index, B, code)
        m0 = self._m0(m0, B)
        cache = self._forward(self._tb(X), code, beta, m0)
        mem = np.concatenate([m0[None], cache["m"]])  # m_{t−1}, t = 0..T
        pos = np.concatenate([cache["xin"], cache["y"][-1:]])
        state = np.concatenate([pos, mem], axis=2)
        return {
            "y": self._bt(cache["y"]),
            "v": self._bt(cache["v"]),
            "xi": self._bt(cache["xi"]),
            "m": self._bt(cache["m"]),
            "g": self._bt(cache["g"]),
            "xi_tilde": self._bt(cache["xt"]),
            "state": self._bt(state),
        }

    def _m0(self, m0, B: int) -> np.ndarray:
        if m0 is None:
            return np.zeros((B, self.n_m), self.dtype)
        return np.array(check_finite_array("m0", m0, ndim=2, shape=(B, self.n_m)), dtype=self.dtype)

    # ------------------------------------------------------------------ recognition hooks
    def _neutral_c0(self, B: int) -> np.ndarray:
        """Start of a code search: the mean of the training codes."""
        return np.tile(self.codes.mean(0), (B, 1))

    def _recognition_objective(self, problem: dict, *, fit_c0: bool, fit_pb: bool, index):
        def objective(variables):
            loss, _, d_code = self._loss_core(
                problem["X"],
                problem["Tg"],
                step_w=problem["step_w"],
                dim_w=problem["dim_w"],
                code=variables["c0"],
                beta=problem["beta"],
            )
            return loss, {"c0": d_code}

        return objective

    # ------------------------------------------------------------------ step API
    def initial_state(
        self, index=None, B: int | None = None, *, c0=None, pb=None, context=None
    ) -> State:
        """The state before the first step: the action code and the memory (0).

        Parameters
        ----------
        index : int or array (B,), optional
            Training sequences whose codes to use (default ``0..B-1``; with neither ``index``
            nor ``B``: every training sequence).
        B : int, optional
        c0 : ndarray (n_a,) or (B, n_a), optional
            Action codes (the code units are the model's ``c0_units``).
        pb : None
            GatedNet has no parametric bias (an error if given).
        context : ndarray (B, n_m), optional
            Initial memory m_{−1} (default 0).
        """
        if pb is not None:
            raise ValueError("GatedNet has no parametric bias: give the action code as c0")
        if B is None:
            if index is not None:
                B = int(np.size(index))
            elif c0 is not None and np.ndim(c0) == 2:
                B = np.shape(c0)[0]
            elif context is not None:
                B = np.shape(context)[0]
            else:
                B = self.n_seq
        B = check_int("B", B)
        return self._new_state(self._m0(context, B), self._code(index, B, c0))

    def _new_state(self, m, code, t: int = 0, **after_step) -> State:
        """A :class:`State` of memory ``m`` and ``code``; the step's other arrays (``x``, ``xi``,
        ``g``, ``xi_tilde``, ``v``, ``y``) are ``None`` until the first step gives them."""
        arrays = dict.fromkeys(("x", "xi", "g", "xi_tilde", "v", "y"))
        arrays.update(after_step, m=m, code=code)
        return State(self, arrays, t=t)

    def step(self, x, state: State, *, mix=None) -> tuple[np.ndarray, State]:
        """One step from the position ``x`` (B, n_x): ``(y = x + dt ẋ̂, new state)``.

        With ``mix`` β the input is ``(1 − β) x + β y_prev``; ``x`` may be ``None`` when β = 1
        after the first step. The state holds the velocity ``v`` of the step (what a robot
        would be commanded). Stepping T times equals :meth:`forward`.
        """
        state = self._check_state(state)
        beta = None if mix is None else self._prep_mix(mix, "exact")
        x = self._step_input(x, state, beta)
        if x is None:
            xin = np.array(state.y)
        elif beta is not None and state.y is not None:
            xin = (1.0 - beta) * x + beta * state.y
        else:
            xin = np.array(x, dtype=self.dtype)
        pa = state.code @ self.params["W_a"].T
        xi, m, _, g, _, _, xt, v, y = self._layers(xin, state.m, pa)
        new = self._new_state(m, state.code, state.t + 1, x=xin, xi=xi, g=g, xi_tilde=xt, v=v, y=y)
        return y.copy(), new

    def _sizes(self) -> dict[str, int]:
        return {
            "io": self.n_x,
            "memory": self.n_m,
            "xi": self.n_xi,
            "g": self.n_g,
            "xi_tilde": self.n_xt,
            "code": self.n_a,
        }

    def _units_layout(self) -> tuple[int, dict[str, np.ndarray]]:
        groups, start = {}, 0
        for name in _GROUP_ORDER:
            n = self._sizes()[name]
            groups[name] = np.arange(start, start + n)
            start += n
        groups["c0"] = groups["code"].copy()
        groups["all"] = np.arange(start)
        return start, groups

    def _state_width(self, name: str) -> int:
        return {
            "x": self.n_x,
            "m": self.n_m,
            "code": self.n_a,
            "xi": self.n_xi,
            "g": self.n_g,
            "xi_tilde": self.n_xt,
            "v": self.n_x,
        }[name]

    _STATE_OF = {
        "io": "y",
        "memory": "m",
        "xi": "xi",
        "g": "g",
        "xi_tilde": "xi_tilde",
        "code": "code",
    }

    def _unit_values(self, state: State, what: str) -> np.ndarray:
        """Flat values [y, m, ξ, g, ξ̃, code]; NaN where not defined yet (before a step)."""
        if what != "a":
            raise ValueError(f"GatedNet units have activations only: use what='a', got {what!r}")
        n, groups = self._units_layout()
        out = np.full((state.B, n), np.nan, self.dtype)
        for name in _GROUP_ORDER:
            v = getattr(state, self._STATE_OF[name])
            if v is not None:
                out[:, groups[name]] = v
        return out

    def get_units(self, state: State, group, what: str = "a") -> np.ndarray:
        """Values of a group: ``"io"`` (the last prediction), ``"memory"``, ``"xi"``, ``"g"``,
        ``"xi_tilde"`` (the last step's), ``"code"`` (= ``"c0"``), ``"all"``."""
        values = super().get_units(state, group, what)
        if np.isnan(values).any():
            raise ValueError(
                f"group {group!r} is not defined in this state (io, xi, g and xi_tilde exist "
                f"only after the first step)"
            )
        return values

    def _write_units(self, state: State, idx, values, what: str) -> None:
        if what != "a":
            raise ValueError(f"GatedNet units have activations only: use what='a', got {what!r}")
        _, groups = self._units_layout()
        for name in ("xi", "g", "xi_tilde"):
            if np.isin(idx, groups[name]).any():
                raise ValueError(
                    f"the {name!r} units are recomputed at every step from the position and "
                    f"the memory; set 'memory', 'code' or 'io' instead"
                )
        for name in ("io", "memory", "code"):
            sel = np.isin(idx, groups[name])
            if not sel.any():
                continue
            key = self._STATE_OF[name]
            cur = getattr(state, key)
            if cur is None:
                raise ValueError("'io' is the last prediction: step once before setting it")
            arr = np.array(cur)
            arr[:, idx[sel] - groups[name][0]] = values[:, sel]
            state._set(key, arr)

    def _refresh_state(self, state: State) -> None:  # pragma: no cover - no state vector
        pass

    def _connectivity(self) -> np.ndarray:
        """Flat 0/1 matrix ``C[dst, src]`` over the units: 1 on every connected group pair."""
        n, groups = self._units_layout()
        C = np.zeros((n, n))
        for src, dst in CONNECTIONS:
            if (src, dst) not in self.cut:
                C[np.ix_(groups[dst], groups[src])] = 1.0
        return C

    def _with_connectivity(self, C: np.ndarray):
        _, groups = self._units_layout()
        cut = []
        for src, dst in CONNECTIONS:
            block = C[np.ix_(groups[dst], groups[src])]
            if not block.any():
                cut.append([src, dst])
            elif not block.all():
                raise ValueError(
                    f"GatedNet cuts whole connections between groups only (a factored layer "
                    f"has no unit-to-unit weights); {src!r} -> {dst!r} was cut in part"
                )
        # as the other engines: the checkpoint with the new connectivity, its cut weights at 0
        arrays, meta = self.to_checkpoint()
        meta["config"]["cut"] = cut
        for src, dst in cut:
            name = CONNECTIONS[(src, dst)]
            if name in arrays:  # ("xi", "memory") is the rate α, held in the config
                arrays[name] = np.zeros_like(arrays[name])
        return type(self).from_checkpoint(arrays, meta)

    def lesioned(self, cut=()):
        """A copy with whole connections removed (kept at 0 in training).

        ``cut`` lists ``(src, dst)`` group pairs of :data:`CONNECTIONS`:
        ``("xi", "memory")`` freezes the trace at its initial value (the memory ablation),
        ``("memory", "g")`` leaves the upper net only its bias ``b_m`` and the code, ...
        """
        return super().lesioned(cut)

    def closed_loop_map(self, code=None, index: int = 0) -> ClosedLoop:
        """The autonomous map on ``s = [x; m_{t−1}]`` with the action code held.

        Parameters
        ----------
        code : ndarray (n_a,), optional
            Action code (default ``codes[index]``).
        index : int

        Returns
        -------
        ClosedLoop
            ``s → [x + dt ẋ̂; m_t]``, groups ``"io"`` and ``"memory"``, with its Jacobian.
        """
        if code is None:
            code = self.codes[self._check_index(index, 1)[0]]
        code = check_finite_array("code", code, ndim=1, shape=(self.n_a,), dtype=self.dtype)
        p = self.params
        pa = code @ p["W_a"].T
        nx, nm = self.n_x, self.n_m
        k = self.alpha * self._k_mem

        def step(s):
            s = np.asarray(s, dtype=self.dtype)
            _, m, _, _, _, _, _, _, y = self._layers(s[:, :nx], s[:, nx:], pa)
            return np.concatenate([y, m], axis=1)

        def jacobian(s):
            s = np.asarray(s, dtype=self.dtype)
            x = s[:, :nx]
            xi, m, pm, g, px, pg, xt, _, _ = self._layers(x, s[:, nx:], pa)
            dxi_dx = (xi * (1 - xi))[:, :, None] * (p["W_in"] / self.x_scale)[None]
            dg_dm = np.einsum("bi,ij,j,jk->bik", g * (1 - g), p["W_g1"], pa, p["W_m"])
            dv_df = self.v_scale * np.einsum("ij,bj,jk->bik", p["W_out"], xt * (1 - xt), p["W_xt"])
            df_dg = px[:, :, None] * p["W_g2"][None]
            df_dxi = pg[:, :, None] * p["W_xi"][None]
            dv_dm = np.einsum("bij,bjk,bkl->bil", dv_df, df_dg, dg_dm)  # through m_t
            dv_dx = np.einsum("bij,bjk,bkl->bil", dv_df, df_dxi, dxi_dx)
            dv_dx += k * np.einsum("bij,bjk->bik", dv_dm, dxi_dx)
            B = s.shape[0]
            J = np.zeros((B, nx + nm, nx + nm), self.dtype)
            J[:, :nx, :nx] = np.eye(nx) + self.dt * dv_dx
            J[:, :nx, nx:] = self.dt * (1.0 - k) * dv_dm
            J[:, nx:, :nx] = k * dxi_dx
            J[:, nx:, nx:] = (1.0 - k) * np.eye(nm)
            return J

        def sample_state(n, rng):
            """Positions within ±x_scale of the origin, memory a sigmoid-range trace."""
            x = rng.uniform(-self.x_scale, self.x_scale, size=(n, nx))
            m = rng.uniform(0.0, 1.0, size=(n, nm))
            return np.concatenate([x, m], axis=1).astype(self.dtype)

        return ClosedLoop(
            step=step,
            n=nx + nm,
            groups={"io": np.arange(nx), "memory": np.arange(nx, nx + nm)},
            jacobian=jacobian,
            sample_state=sample_state,
            names="[position x; memory m]",
        )


# ====================================================================== pre-training losses
def ae_loss_and_grad(params: dict, X, *, enc: str, dec: str, scale: float):
    """Untied autoencoder ``h = σ(W_enc x/scale + b_enc)``, ``x̂ = W_dec h + b_dec`` (linear).

    Parameters
    ----------
    params : dict
        Holds ``W_<enc>``, ``b_<enc>``, ``W_<dec>``, ``b_<dec>``.
    X : ndarray, shape (N, n)
        Points (positions or velocities, in their physical units).
    enc, dec : str
        The parameter suffixes (``"in"``/``"dec"`` for positions, ``"venc"``/``"out"`` for
        velocities).
    scale : float
        The fixed unit (``x_scale`` or ``v_scale``).

    Returns
    -------
    loss : float
        ``mean_i ||x̂_i − x_i/scale||²``.
    grads : dict
        For the four parameters.
    """
    We, be, Wd, bd = (
        params[f"W_{enc}"],
        params[f"b_{enc}"],
        params[f"W_{dec}"],
        params[f"b_{dec}"],
    )
    Z = X / scale
    H = _sig(Z @ We.T + be)
    R = H @ Wd.T + bd - Z
    N = X.shape[0]
    loss = float((R * R).sum() / N)
    dR = 2.0 * R / N
    dH = (dR @ Wd) * H * (1.0 - H)
    grads = {
        f"W_{dec}": dR.T @ H,
        f"b_{dec}": dR.sum(0),
        f"W_{enc}": dH.T @ Z,
        f"b_{enc}": dH.sum(0),
    }
    return loss, grads


def gated_ae_loss_and_grad(params: dict, XI, XT):
    """The lower net as a gated autoencoder of ``(ξ, ξ̃)`` (Droniou et al. 2014, Eq. 14–16).

    ``g = σ(W_g2ᵀ (W_ξ ξ ∗ W_ξ̃ᵀ ξ̃) + c_g)``, ``ξ_rec = σ(W_ξᵀ (W_g2 g ∗ W_ξ̃ᵀ ξ̃) + c_ξ)``,
    ``ξ̃_rec = σ(W_ξ̃ (W_ξ ξ ∗ W_g2 g) + b_ξ̃)``; the loss is
    ``mean_i (||ξ_rec − ξ||² + ||ξ̃_rec − ξ̃||²)``. The weights are tied (transposes), as in the
    paper; the biases ``c_g``, ``c_ξ`` (our choice) exist only in pre-training, ``b_ξ̃`` is the
    network's own.

    Parameters
    ----------
    params : dict
        ``W_xi`` (F, n_ξ), ``W_g2`` (F, n_g), ``W_xt`` (n_ξ̃, F), ``b_xt``, ``c_g``, ``c_xi``.
    XI : ndarray (N, n_ξ)
    XT : ndarray (N, n_ξ̃)

    Returns
    -------
    loss, grads
    """
    Wxi, Wg2, Wxt = params["W_xi"], params["W_g2"], params["W_xt"]
    N = XI.shape[0]
    px = XI @ Wxi.T  # (N, F)
    pt = XT @ Wxt  # W_ξ̃ᵀ ξ̃, (N, F)
    G = _sig((px * pt) @ Wg2 + params["c_g"])  # Eq. 14
    pg = G @ Wg2.T
    XIr = _sig((pg * pt) @ Wxi + params["c_xi"])  # Eq. 15
    XTr = _sig((px * pg) @ Wxt.T + params["b_xt"])  # Eq. 16
    r1, r2 = XIr - XI, XTr - XT
    loss = float(((r1 * r1).sum() + (r2 * r2).sum()) / N)
    d1 = (2.0 / N) * r1 * XIr * (1.0 - XIr)  # d/d pre-activation of ξ_rec
    d2 = (2.0 / N) * r2 * XTr * (1.0 - XTr)
    g = {k: np.zeros_like(params[k]) for k in ("W_xi", "W_g2", "W_xt", "b_xt", "c_g", "c_xi")}
    g["c_xi"] = d1.sum(0)
    g["b_xt"] = d2.sum(0)
    # ξ_rec: u1 = (pg * pt) @ W_xi
    g["W_xi"] += (pg * pt).T @ d1
    d_f1 = d1 @ Wxi.T  # (N, F)
    d_pg = d_f1 * pt
    d_pt = d_f1 * pg
    # ξ̃_rec: u2 = (px * pg) @ W_xtᵀ
    g["W_xt"] += d2.T @ (px * pg)
    d_f2 = d2 @ Wxt  # (N, F)
    d_px = d_f2 * pg
    d_pg += d_f2 * px
    # pg = G @ W_g2ᵀ
    g["W_g2"] += d_pg.T @ G
    d_G = d_pg @ Wg2
    d_u = d_G * G * (1.0 - G)
    g["c_g"] = d_u.sum(0)
    # G: u = (px * pt) @ W_g2
    f0 = px * pt
    g["W_g2"] += f0.T @ d_u
    d_f0 = d_u @ Wg2.T
    d_px += d_f0 * pt
    d_pt += d_f0 * px
    g["W_xi"] += d_px.T @ XI  # px = ξ W_ξᵀ
    g["W_xt"] += XT.T @ d_pt  # pt = ξ̃ W_ξ̃
    return loss, g


def gated_ae_code(params: dict, XI, XT) -> np.ndarray:
    """The gated autoencoder's ``g`` of Eq. 14, shape (N, n_g): the upper net's targets."""
    px = XI @ params["W_xi"].T
    pt = XT @ params["W_xt"]
    return _sig((px * pt) @ params["W_g2"] + params["c_g"])


def upper_loss_and_grad(params: dict, M, PA_code, Gt):
    """The upper net regressed onto targets ``g`` (stage 3): ``mean_i ||g(m_i, a_i) − g_i||²``.

    Parameters
    ----------
    params : dict
        ``W_m``, ``b_m``, ``W_a``, ``W_g1``, ``b_g``.
    M : ndarray (N, n_m)
        Memory traces.
    PA_code : ndarray (N, n_a)
        Action codes.
    Gt : ndarray (N, n_g)
        Targets.
    """
    pm = M @ params["W_m"].T + params["b_m"]
    pa = PA_code @ params["W_a"].T
    G = _sig((pm * pa) @ params["W_g1"].T + params["b_g"])
    N = M.shape[0]
    r = G - Gt
    loss = float((r * r).sum() / N)
    d_u = (2.0 / N) * r * G * (1.0 - G)
    d_f = d_u @ params["W_g1"]
    d_pm, d_pa = d_f * pa, d_f * pm
    grads = {
        "W_g1": d_u.T @ (pm * pa),
        "b_g": d_u.sum(0),
        "W_m": d_pm.T @ M,
        "b_m": d_pm.sum(0),
        "W_a": d_pa.T @ PA_code,
    }
    return loss, grads


# ====================================================================== data and training
def _check_trajectories(x, lengths, n_x: int):
    x = check_finite_array("x", x, ndim=3, shape=(None, None, n_x))
    lengths = np.asarray(lengths)
    if lengths.shape != (x.shape[0],) or lengths.dtype.kind not in "iu":
        raise ValueError(f"lengths must be {x.shape[0]} integers, got {lengths!r}")
    if lengths.min() < 2 or lengths.max() > x.shape[1]:
        raise ValueError(
            f"lengths must lie in [2, {x.shape[1]}] (at least one transition), got "
            f"[{lengths.min()}, {lengths.max()}]"
        )
    return x, lengths.astype(int)


def trajectory_batches(lengths, rng: np.random.Generator, points: int = 1000) -> list:
    """Mini-batches of whole trajectories, randomly chosen, of about ``points`` points each.

    The trajectories are shuffled and taken in turn until a batch holds at least ``points``
    transitions (the paper concatenates random trajectories until 1000 points; we keep
    whole trajectories so that every row starts with the memory at 0 — our choice).

    Returns
    -------
    list of ndarray of int
        Row indices of each mini-batch; every trajectory is in exactly one.
    """
    lengths = np.asarray(lengths, dtype=int)
    points = check_int("points", points)
    order = rng.permutation(lengths.size)
    out, cur, n = [], [], 0
    for i in order:
        cur.append(i)
        n += lengths[i] - 1
        if n >= points:
            out.append(np.array(cur))
            cur, n = [], 0
    if cur:
        out.append(np.array(cur))
    return out


def point_batches(n_points: int, rng: np.random.Generator, points: int = 1000) -> list:
    """A random partition of ``n_points`` points into mini-batches of ``points`` (stages 1–3)."""
    order = rng.permutation(check_int("n_points", n_points))
    return [order[i : i + points] for i in range(0, order.size, points)]


def _transitions(model: GatedNet, x, lengths, index) -> Batch:
    """The next-step batch of the trajectories: inputs x_t, targets x_{t+1}, masked."""
    ins = [x[i, : lengths[i] - 1] for i in range(x.shape[0])]
    tgs = [x[i, 1 : lengths[i]] for i in range(x.shape[0])]
    return pad_batch(ins, tgs, index=index)


def _fit_points(params, keys, loss_fn, n, rng, *, epochs, lr, optimizer, points, progress, desc):
    opt = make_optimizer(optimizer, lr, **({"momentum": 0.95} if optimizer == "sgd" else {}))
    hist = []
    it = range(epochs)
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(it, desc=desc, leave=False)
    for _ in it:
        tot = 0.0
        batches = point_batches(n, rng, points)
        for rows in batches:
            loss, grads = loss_fn(rows)
            if not np.isfinite(loss):
                raise ValueError(f"{desc}: the loss became {loss}; lower lr (now {lr})")
            opt.step(params, grads, keys=keys)
            tot += loss * rows.size
        hist.append(tot / n)
    return np.array(hist)


def _points(x, lengths):
    """Positions x_t and forward-difference velocities of every transition, (N, n_x) each."""
    P = np.concatenate([x[i, : lengths[i] - 1] for i in range(x.shape[0])])
    Q = np.concatenate([x[i, 1 : lengths[i]] for i in range(x.shape[0])])
    return P, Q


def pretrain_autoencoders(
    model: GatedNet,
    x,
    lengths,
    *,
    epochs: int = 20,
    lr: float = 1e-3,
    optimizer: str = "adam",
    rng: np.random.Generator | None = None,
    points: int = 1000,
    progress: bool = False,
) -> dict:
    """Stage 1: the position and the velocity autoencoders (untied, sigmoid hidden, linear out).

    Trains ``W_in, b_in`` (with a decoder ``W_dec, b_dec`` used only here) on the positions and
    ``W_out, b_out`` (with an encoder ``W_venc, b_venc`` used only here) on the velocities
    ``(x_{t+1} − x_t)/dt``, in mini-batches of ``points`` points.

    Returns
    -------
    dict
        ``"position"``, ``"velocity"`` loss histories and ``"aux"`` the pre-training-only
        weights (``W_dec``, ``b_dec``, ``W_venc``, ``b_venc``; the velocity encoder feeds
        stage 2).
    """
    rng = check_generator("rng", rng if rng is not None else np.random.default_rng(0))
    optimizer = check_choice("optimizer", optimizer, ("adam", "sgd"))
    x, lengths = _check_trajectories(x, lengths, model.n_x)
    P, Q = _points(x, lengths)
    V = (Q - P) / model.dt
    p = model.params
    aux = {
        "W_dec": (rng.standard_normal((model.n_x, model.n_xi)) / np.sqrt(model.n_xi)),
        "b_dec": np.zeros(model.n_x),
        "W_venc": rng.standard_normal((model.n_xt, model.n_x)) / np.sqrt(model.n_x),
        "b_venc": np.zeros(model.n_xt),
    }
    aux = {k: v.astype(model.dtype) for k, v in aux.items()}
    both = {**aux, **{k: p[k] for k in ("W_in", "b_in", "W_out", "b_out")}}
    kw = dict(epochs=epochs, lr=lr, optimizer=optimizer, points=points, progress=progress)
    h_pos = _fit_points(
        both,
        ["W_in", "b_in", "W_dec", "b_dec"],
        lambda r: ae_loss_and_grad(both, P[r], enc="in", dec="dec", scale=model.x_scale),
        P.shape[0],
        rng,
        desc="position autoencoder",
        **kw,
    )
    h_vel = _fit_points(
        both,
        ["W_venc", "b_venc", "W_out", "b_out"],
        lambda r: ae_loss_and_grad(both, V[r], enc="venc", dec="out", scale=model.v_scale),
        V.shape[0],
        rng,
        desc="velocity autoencoder",
        **kw,
    )
    model._apply_cut(p)
    return {"position": h_pos, "velocity": h_vel, "aux": aux}


def _encode_velocity(aux, V, v_scale):
    return _sig((V / v_scale) @ aux["W_venc"].T + aux["b_venc"])


def _teacher_memory(model: GatedNet, x, lengths):
    """ξ_t and m_t of every transition under teacher forcing, (N, n_ξ) each."""
    out = model.forward(x[:, :-1] if x.shape[1] > 1 else x, index=np.zeros(x.shape[0], int))
    XI = np.concatenate([out["xi"][i, : lengths[i] - 1] for i in range(x.shape[0])])
    M = np.concatenate([out["m"][i, : lengths[i] - 1] for i in range(x.shape[0])])
    return XI, M


def pretrain_gated_autoencoder(
    model: GatedNet,
    x,
    lengths,
    aux: dict,
    *,
    epochs: int = 20,
    lr: float = 1e-3,
    optimizer: str = "adam",
    rng: np.random.Generator | None = None,
    points: int = 1000,
    progress: bool = False,
) -> dict:
    """Stage 2: the lower gated net as a gated autoencoder of (ξ_t, ξ̃_t) (Eq. 14–16).

    ``ξ`` comes from the trained position encoder, ``ξ̃`` from the velocity encoder of stage 1
    (``aux``). Trains ``W_xi``, ``W_g2``, ``W_xt``, ``b_xt`` (and ``c_g``, ``c_xi``, added to
    ``aux``).

    Returns
    -------
    dict
        ``"history"`` and ``"aux"`` (with ``c_g``, ``c_xi``).
    """
    rng = check_generator("rng", rng if rng is not None else np.random.default_rng(0))
    x, lengths = _check_trajectories(x, lengths, model.n_x)
    P, Q = _points(x, lengths)
    XI, _ = _teacher_memory(model, x, lengths)
    XT = _encode_velocity(aux, (Q - P) / model.dt, model.v_scale)
    aux.setdefault("c_g", np.zeros(model.n_g, model.dtype))
    aux.setdefault("c_xi", np.zeros(model.n_xi, model.dtype))
    p = model.params
    both = {k: p[k] for k in ("W_xi", "W_g2", "W_xt", "b_xt")} | {
        "c_g": aux["c_g"],
        "c_xi": aux["c_xi"],
    }
    hist = _fit_points(
        both,
        list(both),
        lambda r: gated_ae_loss_and_grad(both, XI[r], XT[r]),
        XI.shape[0],
        rng,
        epochs=epochs,
        lr=lr,
        optimizer=optimizer,
        points=points,
        progress=progress,
        desc="gated autoencoder",
    )
    model._apply_cut(p)
    return {"history": hist, "aux": aux}


def pretrain_upper(
    model: GatedNet,
    x,
    lengths,
    index,
    aux: dict,
    *,
    epochs: int = 20,
    lr: float = 1e-3,
    optimizer: str = "adam",
    rng: np.random.Generator | None = None,
    points: int = 1000,
    progress: bool = False,
) -> np.ndarray:
    """Stage 3: the upper gated net regressed onto the gated autoencoder's ``g`` (Eq. 12, 14).

    Inputs are the teacher-forced traces ``m_t`` and each trajectory's code ``codes[index]``.
    Returns the loss history.
    """
    rng = check_generator("rng", rng if rng is not None else np.random.default_rng(0))
    x, lengths = _check_trajectories(x, lengths, model.n_x)
    index = model._code_rows(index, x.shape[0])
    P, Q = _points(x, lengths)
    XI, M = _teacher_memory(model, x, lengths)
    XT = _encode_velocity(aux, (Q - P) / model.dt, model.v_scale)
    Gt = gated_ae_code(
        {k: model.params[k] for k in ("W_xi", "W_g2", "W_xt")} | {"c_g": aux["c_g"]}, XI, XT
    )
    A = np.concatenate([np.tile(model.codes[i], (lengths[j] - 1, 1)) for j, i in enumerate(index)])
    p = model.params
    keys = ["W_m", "b_m", "W_a", "W_g1", "b_g"]

    def loss_fn(r):
        loss, grads = upper_loss_and_grad(p, M[r], A[r], Gt[r])
        model._apply_cut(grads)
        return loss, grads

    return _fit_points(
        p,
        keys,
        loss_fn,
        M.shape[0],
        rng,
        epochs=epochs,
        lr=lr,
        optimizer=optimizer,
        points=points,
        progress=progress,
        desc="upper gated net",
    )


def fine_tune(
    model: GatedNet,
    x,
    lengths,
    index,
    *,
    epochs: int = 20,
    lr: float = 1e-3,
    optimizer: str = "adam",
    rng: np.random.Generator | None = None,
    points: int = 1000,
    progress: bool = False,
    mix=0.0,
    lr_end: float | None = None,
) -> np.ndarray:
    """Stage 4: every matrix on the velocity error, mini-batches of ~``points`` points.

    Parameters
    ----------
    x : ndarray (n, T, n_x)
        Trajectories (padded).
    lengths : ndarray of int (n,)
    index : ndarray of int (n,)
        Each trajectory's row of ``model.codes``.
    mix : float
        Closed-loop mix during training (0: teacher forcing, the paper's).
    lr_end : float, optional
        Learning rate of the last epoch: the rate falls geometrically from ``lr`` to it (our
        choice; default: constant ``lr``, as the paper).

    Returns
    -------
    ndarray
        Mean loss per epoch.
    """
    rng = check_generator("rng", rng if rng is not None else np.random.default_rng(0))
    optimizer = check_choice("optimizer", optimizer, ("adam", "sgd"))
    x, lengths = _check_trajectories(x, lengths, model.n_x)
    index = model._code_rows(index, x.shape[0])
    opt = make_optimizer(optimizer, lr, **({"momentum": 0.95} if optimizer == "sgd" else {}))
    hist = []
    it = range(epochs)
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(it, desc="fine-tuning", leave=False)
    if lr_end is not None:
        lr_end = check_scalar("lr_end", lr_end, minimum=0.0, min_inclusive=False)
    for epoch in it:
        if lr_end is not None and epochs > 1:
            opt.lr = lr * (lr_end / lr) ** (epoch / (epochs - 1))
        tot, n = 0.0, 0
        for rows in trajectory_batches(lengths, rng, points):
            T = int(lengths[rows].max())
            b = _transitions(model, x[rows, :T], lengths[rows], index[rows])
            loss, grads = model.loss_and_grad(b, mix=mix)
            opt.step(model.params, grads)
            w = int(b.mask.sum())
            tot, n = tot + loss * w, n + w
        hist.append(tot / n)
        if not np.isfinite(hist[-1]):
            raise ValueError(f"fine-tuning diverged at epoch {epoch} (loss {hist[-1]})")
    return np.array(hist)


def train(
    model: GatedNet,
    x,
    lengths,
    index,
    *,
    epochs=(20, 20, 20, 40),
    lr: float = 1e-3,
    optimizer: str = "adam",
    rng: np.random.Generator | None = None,
    points: int = 1000,
    progress: bool = False,
    lr_end: float | None = None,
) -> dict:
    """The paper's training, in order: autoencoders, gated autoencoder, upper net, fine-tuning.

    Parameters
    ----------
    epochs : 4 ints
        Epochs of each stage (0 skips it, e.g. ``(0, 0, 0, n)``: fine-tuning from scratch).
    lr, optimizer
        The paper: SGD, lr 0.001, momentum 0.95; our default: Adam, lr 0.001 (our choice:
        it reaches the same error in far fewer epochs, which the book's time budget needs).
    lr_end : float, optional
        Final learning rate of the fine-tuning (see :func:`fine_tune`).

    Returns
    -------
    dict
        Histories ``"position"``, ``"velocity"``, ``"gated"``, ``"upper"``, ``"fine"``.
    """
    rng = check_generator("rng", rng if rng is not None else np.random.default_rng(0))
    e = [check_int(f"epochs[{i}]", v, minimum=0) for i, v in enumerate(epochs)]
    if len(e) != 4:
        raise ValueError(f"epochs must give 4 stages, got {epochs!r}")
    kw = dict(lr=lr, optimizer=optimizer, rng=rng, points=points, progress=progress)
    out = {}
    if e[0]:
        ae = pretrain_autoencoders(model, x, lengths, epochs=e[0], **kw)
        out.update(position=ae["position"], velocity=ae["velocity"])
        if e[1]:
            out["gated"] = pretrain_gated_autoencoder(
                model, x, lengths, ae["aux"], epochs=e[1], **kw
            )["history"]
            if e[2]:
                out["upper"] = pretrain_upper(
                    model, x, lengths, index, ae["aux"], epochs=e[2], **kw
                )
    if e[3]:
        out["fine"] = fine_tune(model, x, lengths, index, epochs=e[3], lr_end=lr_end, **kw)
    return out
