"""The Jordan-type engine behind :class:`JordanCTRNN` and :class:`RNNPB`.

Layers (Tani et al. 2008, §3.1; Tani & Ito 2003)::

    bottom   a_B = [a_Bx; a_Bc]         sensory prediction + context (n_x + n_c)
    hidden   h_t  = σ(W_H [s_t; a_Bc_t; pb] + b_H)        s_t = (1-β) x_t + β a_Bx_t
    upper    a_U_t = σ(W_U h_t + b_U)                     (n_x + n_c)

and the next bottom state either by leaky integration (``integrate=True``, Tani et al. 2008, Eq. 2-3)::

    u_B(t+1) = u_B(t) - u_B(t)/τ + (a_U(t) - 0.5)/(α τ),   a_B(t+1) = σ(u_B(t+1))

or directly (``integrate=False``, the discrete RNNPB): ``a_B(t+1) = a_U(t)``.
The prediction of step t is ``y_t = a_Bx(t+1)`` (compared with ``targets[:, t]``). The state at
step 0 has the first input as its sensory part (``a_Bx(0) = x_0``; with integration
``u_Bx(0) = logit(x_0)``, so inputs must lie in (0, 1)) and the context ``σ(c0)`` on the learned
units, 0.5 elsewhere. ``pb = σ(ρ)`` is one vector per training sequence (absent when n_pb = 0).
"""

from __future__ import annotations

import numpy as np
from scipy.special import expit, logit

from seqbook.nn import init
from seqbook.nn._base import ModelBase, observed_batch
from seqbook.nn._checks import (
    check_dtype,
    check_finite_array,
    check_int,
    check_mix,
    check_tau,
    check_units,
)
from seqbook.nn._leaky import FEEDBACK_GRADS
from seqbook.nn.activations import sigmoid_grad_from_a
from seqbook.nn.batch import Batch
from seqbook.nn.closed_loop import ClosedLoop
from seqbook.nn.losses import mse


class JordanNet(ModelBase):
    """Engine; use :class:`seqbook.nn.JordanCTRNN` or :class:`seqbook.nn.RNNPB`."""

    def __init__(
        self,
        n_x: int,
        n_hidden: int,
        n_context: int,
        n_pb: int = 0,
        integrate: bool = True,
        tau=1.0,
        alpha: float = 1.0,
        n_seq: int = 1,
        c0_units=None,
        weight_scale: float = 1.0,
        dtype=np.float64,
        rng: np.random.Generator | None = None,
    ):
        from seqbook.config import rng as make_rng

        rng = make_rng(0) if rng is None else rng
        self.n_x = self.n_in = self.n_out = check_int("n_x", n_x)
        self.n_h = check_int("n_hidden", n_hidden)
        self.n_c = check_int("n_context", n_context, 0)
        self.n_pb = check_int("n_pb", n_pb, 0)
        self.n_b = self.n_x + self.n_c
        self.n_seq = check_int("n_seq", n_seq)
        self.integrate = bool(integrate)
        self.dtype = dt = check_dtype(dtype)
        self.tau = check_tau(tau, self.n_b, dtype=dt)
        if not (np.isfinite(alpha) and alpha > 0):
            raise ValueError(f"alpha must be a finite number > 0, got {alpha!r}")
        self.alpha = float(alpha)
        self.decay = (1.0 - 1.0 / self.tau).astype(dt)
        self.k = (1.0 / (self.alpha * self.tau)).astype(dt)
        self.c0_units = check_units("c0_units", c0_units, self.n_c)
        n_in_h = self.n_b + self.n_pb
        self.params = {
            "W_H": init.glorot_uniform((self.n_h, n_in_h), rng, gain=weight_scale, dtype=dt),
            "b_H": np.zeros(self.n_h, dt),
            "W_U": init.glorot_uniform((self.n_b, self.n_h), rng, gain=weight_scale, dtype=dt),
            "b_U": np.zeros(self.n_b, dt),
        }
        if self.c0_units.size:
            self.params["c0"] = np.zeros((self.n_seq, self.c0_units.size), dt)
        if self.n_pb:
            self.params["rho"] = np.zeros((self.n_seq, self.n_pb), dt)
        self._cfg = {
            "n_x": self.n_x, "n_hidden": self.n_h, "n_context": self.n_c, "n_pb": self.n_pb,
            "alpha": self.alpha, "n_seq": self.n_seq, "c0_units": self.c0_units.tolist(),
            "weight_scale": float(weight_scale), "dtype": str(dt),
        }  # fmt: skip
        self.config_arrays = {"tau": self.tau}

    # ------------------------------------------------------------------ state helpers
    def _ctx_native(self, c_logit: np.ndarray) -> np.ndarray:
        """Context logits → the engine's context state (u_Bc, or a_Bc without integration)."""
        return c_logit if self.integrate else expit(c_logit)

    def _state0(self, x0: np.ndarray, ctx0: np.ndarray) -> np.ndarray:
        """Bottom state at step 0 from the first input and the native context, shape (B, n_b)."""
        if self.integrate:
            if np.any(x0 <= 0) or np.any(x0 >= 1):
                raise ValueError(
                    "with integration the first input sets u_Bx(0) = logit(x_0), so inputs[:, 0] "
                    f"must lie in (0, 1); got values in [{x0.min()}, {x0.max()}]"
                )
            xs = logit(x0)
        else:
            xs = x0
        return np.concatenate([xs, ctx0], axis=1).astype(self.dtype)

    def context_logits(self, index, B: int, c0=None) -> np.ndarray:
        """Initial context logits (B, n_c): ``c0`` on the learned units, 0 (a = 0.5) elsewhere.

        ``c0`` (B, len(c0_units)) overrides the learned ``params["c0"][index]``.
        """
        cl = np.zeros((B, self.n_c), self.dtype)
        if c0 is not None:
            c0 = check_finite_array("c0", c0, ndim=2, shape=(B, self.c0_units.size))
            cl[:, self.c0_units] = c0
        elif self.c0_units.size:
            cl[:, self.c0_units] = self.params["c0"][self._check_index(index, B)]
        return cl

    def _pb(self, index, B, pb=None) -> np.ndarray:
        if not self.n_pb:
            return np.zeros((B, 0), self.dtype)
        if pb is not None:
            pb = check_finite_array("pb", pb, dtype=self.dtype)
            if pb.ndim == 1:
                pb = np.repeat(pb[None], B, axis=0)
            if pb.shape != (B, self.n_pb):
                raise ValueError(f"pb must have shape ({self.n_pb},) or ({B}, {self.n_pb})")
            return pb
        idx = self._check_index(index, B)
        return expit(self.params["rho"][idx])

    # ------------------------------------------------------------------ forward / backward
    def _split(self):
        W_H = self.params["W_H"]
        nx, nb = self.n_x, self.n_b
        return (
            np.ascontiguousarray(W_H[:, :nx]),
            np.ascontiguousarray(W_H[:, nx:nb]),
            np.ascontiguousarray(W_H[:, nb:]),
        )

    def _forward(self, X, state0, pb, beta):
        """X (T, B, n_x); state0 (B, n_b); pb (B, n_pb). Returns the cache."""
        T, B, nx = X.shape
        nb, nh, dt = self.n_b, self.n_h, self.dtype
        W_Hx, W_Hc, W_Hp = self._split()
        W_HxT, W_HcT, W_UT = W_Hx.T.copy(), W_Hc.T.copy(), self.params["W_U"].T.copy()
        b_U = self.params["b_U"]
        const = self.params["b_H"] + pb @ W_Hp.T  # (B, n_h)
        b_U = np.tile(b_U, (B, 1))  # (B, n_b): a full array adds faster than (n_b,)
        fb = beta is not None
        # work arrays are reused across calls (see ModelBase._buf)
        S = self._buf("S", (T, B, nx)) if fb else X
        H = self._buf("H", (T, B, nh))
        AB = self._buf("AB", (T + 1, B, nb))
        # without integration the next bottom state is the upper layer: a_B(t+1) = a_U(t)
        AU = self._buf("AU", (T, B, nb)) if self.integrate else AB[1:]
        UB = self._buf("UB", (T + 1, B, nb)) if self.integrate else None
        if self.integrate:
            UB[0] = state0
            expit(state0, out=AB[0])
        else:
            AB[0] = state0
        if not fb:
            np.matmul(X.reshape(T * B, nx), W_HxT, out=H.reshape(T * B, nh))
            H += const
        tmp = np.empty((B, nh), dt)
        tmpb = np.empty((B, nb), dt)
        for t in range(T):
            ab = AB[t]
            if fb:
                np.multiply(X[t], 1.0 - beta, out=S[t])
                S[t] += beta * ab[:, :nx]
                np.matmul(S[t], W_HxT, out=H[t])
                H[t] += const
            # Tani et al. 2008, §3.1: h = σ(W_H [a_Bx; a_Bc] + b_H), a_U = σ(W_U h + b_U)
            if self.n_c:
                np.matmul(ab[:, nx:], W_HcT, out=tmp)
                H[t] += tmp
            expit(H[t], out=H[t])
            np.matmul(H[t], W_UT, out=AU[t])
            AU[t] += b_U
            expit(AU[t], out=AU[t])
            if self.integrate:
                # Tani et al. 2008, Eq. 2: u_B(t+1) = u_B(t) - u_B(t)/τ + (a_U(t) - 0.5)/(α τ)
                np.subtract(AU[t], 0.5, out=tmpb)
                tmpb *= self.k
                np.multiply(UB[t], self.decay, out=UB[t + 1])
                UB[t + 1] += tmpb
                # Eq. 3: a_B(t+1) = sigmoid(u_B(t+1))
                expit(UB[t + 1], out=AB[t + 1])
        return {"S": S, "H": H, "AU": AU, "AB": AB, "UB": UB, "pb": pb}

    def _backward(self, c, dY, beta, feedback_grad, need_weights=True):
        """BPTT; dY (T, B, n_x) = dE/dy_t. Returns grads, dE/d(context logits at 0), dE/dpb."""
        S, H, AU, AB = c["S"], c["H"], c["AU"], c["AB"]
        T, B, nx = dY.shape
        nb, nh = self.n_b, self.n_h
        W_Hx, W_Hc, W_Hp = self._split()
        W_U = self.params["W_U"]
        exact = beta is not None and feedback_grad == "exact"
        integ = self.integrate
        # loss enters the state at t+1: dE/du_Bx (integrate) or dE/da_Bx (direct)
        Lx = dY * sigmoid_grad_from_a(AB[1:, :, :nx]) if integ else dY
        # σ' of the upper and hidden layers, overwritten by dE/dz_U and dE/dz_H below
        DZU = sigmoid_grad_from_a(AU, self._buf("DZU", AU.shape))
        DZH = sigmoid_grad_from_a(H, self._buf("DZH", H.shape))
        DAB = sigmoid_grad_from_a(AB[:T], self._buf("DAB", AU.shape)) if integ else None
        g = np.zeros((B, nb), self.dtype)
        g[:, :nx] = Lx[T - 1]
        dab = np.zeros((B, nb), self.dtype)
        dh = np.empty((B, nh), self.dtype)
        for t in range(T - 1, -1, -1):
            # g = dE/d state(t+1); through a_U(t) (Eq. 2: factor 1/(α τ))
            dzu = DZU[t]
            dzu *= g
            if integ:
                dzu *= self.k
            dzh = DZH[t]
            np.matmul(dzu, W_U, out=dh)
            dzh *= dh
            # dE/da_B(t) through the hidden layer's input [s; a_Bc]
            if exact:
                np.matmul(dzh, W_Hx, out=dab[:, :nx])
                dab[:, :nx] *= beta
            if self.n_c:
                np.matmul(dzh, W_Hc, out=dab[:, nx:])
            if integ:
                dab *= DAB[t]
                g *= self.decay
                g += dab
            else:
                np.copyto(g, dab)
            if t > 0:
                g[:, :nx] += Lx[t - 1]
        dctx0 = g[:, nx:]
        sum_dzh = DZH.sum(axis=0)  # (B, n_h)
        dpb = sum_dzh @ W_Hp
        grads = {}
        if need_weights:
            TB = T * B
            dzh2 = DZH.reshape(TB, nh)
            dW_H = np.empty_like(self.params["W_H"])
            dW_H[:, :nx] = dzh2.T @ S.reshape(TB, nx)
            dW_H[:, nx:nb] = dzh2.T @ AB[:T, :, nx:].reshape(TB, self.n_c)
            dW_H[:, nb:] = sum_dzh.T @ c["pb"]
            grads = {
                "W_H": dW_H,
                "b_H": sum_dzh.sum(axis=0),
                "W_U": DZU.reshape(TB, nb).T @ H.reshape(TB, nh),
                "b_U": DZU.sum(axis=(0, 1)),
            }
        return grads, dctx0, dpb

    def _loss_core(
        self, X, Tg, step_w, dim_w, ctx_logit0, pb, beta, feedback_grad, need_weights, native=False
    ):
        """Loss and grads; ``ctx_logit0`` are context logits (or the native state if ``native``)."""
        state0 = self._state0(X[0], ctx_logit0 if native else self._ctx_native(ctx_logit0))
        c = self._forward(X, state0, pb, beta)
        Y = c["AB"][1:, :, : self.n_x]
        w = step_w[..., None] if dim_w is None else step_w[..., None] * dim_w
        loss, dY = mse(Y, Tg, w)
        grads, dctx0, dpb = self._backward(
            c, dY.astype(self.dtype), beta, feedback_grad, need_weights
        )
        if not self.integrate and not native:  # context logits → a_Bc(0) = σ(logit)
            s0 = expit(ctx_logit0)
            dctx0 = dctx0 * s0 * (1.0 - s0)
        return loss, grads, dctx0, dpb

    def _prep_mix(self, mix, feedback_grad):
        if feedback_grad not in FEEDBACK_GRADS:
            raise ValueError(
                f"feedback_grad must be one of {list(FEEDBACK_GRADS)}, got {feedback_grad!r}"
            )
        return check_mix(mix, self.n_x, self.n_x, self.dtype)

    # ------------------------------------------------------------------ public API
    def loss_and_grad(self, batch: Batch, mix=0.0, feedback_grad: str = "exact"):
        """Mean squared error of the sensory prediction and its gradient (BPTT).

        Parameters
        ----------
        batch : Batch
            ``inputs`` (B, T, n_x): the sensation at t; ``targets`` (B, T, n_x): at t+1.
        mix : float or ndarray (n_x,)
            β, the share of the own prediction in the sensory input (0 = open loop).
        feedback_grad : {"exact", "paper"}
            "paper" treats the fed-back prediction as a constant input (an approximation).

        Returns
        -------
        loss : float
        grads : dict with the keys of ``params``
        """
        batch = self._check_batch(batch, self.n_x, self.n_x)
        beta = self._prep_mix(mix, feedback_grad)
        idx = self._check_index(batch.index, batch.B)
        cl = self.context_logits(idx, batch.B)
        pb = self._pb(idx, batch.B)
        loss, grads, dctx0, dpb = self._loss_core(
            self._tb(batch.inputs, "X"), self._tb(batch.targets, "Tg"),
            batch.mask.T.astype(self.dtype),
            None, cl, pb, beta, feedback_grad, True,
        )  # fmt: skip
        if self.c0_units.size:
            gc = np.zeros_like(self.params["c0"])
            np.add.at(gc, idx, dctx0[:, self.c0_units])
            grads["c0"] = gc
        if self.n_pb:
            gr = np.zeros_like(self.params["rho"])
            np.add.at(gr, idx, dpb * pb * (1.0 - pb))
            grads["rho"] = gr
        return loss, {k: grads[k] for k in self.params}

    def loss(self, batch: Batch, mix=0.0) -> float:
        """Loss only (same definition as :meth:`loss_and_grad`)."""
        batch = self._check_batch(batch, self.n_x, self.n_x)
        beta = self._prep_mix(mix, "exact")
        idx = self._check_index(batch.index, batch.B)
        X = self._tb(batch.inputs)
        cl = self.context_logits(idx, batch.B)
        c = self._forward(X, self._state0(X[0], self._ctx_native(cl)), self._pb(idx, batch.B), beta)
        w = batch.mask.T[..., None]
        return mse(c["AB"][1:, :, : self.n_x], self._tb(batch.targets), w)[0]

    def forward(self, inputs, index=None, c0=None, pb=None, mix=0.0) -> dict:
        """Run on given inputs (open loop when ``mix = 0``: the actual sensation is the input).

        Parameters
        ----------
        inputs : ndarray, shape (B, T, n_x)
            Sensation at each step, in (0, 1) for the integrating model.
        index : int or array (B,), optional
            Training sequence of each row (selects ``c0`` and ``pb``).
        c0 : ndarray (B, len(c0_units)), optional
            Context logits overriding the learned ones.
        pb : ndarray (n_pb,) or (B, n_pb), optional
            PB values overriding ``σ(ρ[index])``.
        mix : float or ndarray (n_x,)

        Returns
        -------
        dict
            ``"y"`` (B, T, n_x) predictions of the next sensation; ``"context"`` (B, T+1, n_c)
            context activations a_Bc; ``"state"`` (B, T+1, n_b) the bottom state (u_B with
            integration, a_B without); ``"h"`` (B, T, n_h).
        """
        X = check_finite_array("inputs", inputs, ndim=3, shape=(None, None, self.n_x))
        B = X.shape[0]
        beta = self._prep_mix(mix, "exact")
        cl = self.context_logits(index, B, c0)
        pbv = self._pb(index, B, pb)
        X = self._tb(X)
        c = self._forward(X, self._state0(X[0], self._ctx_native(cl)), pbv, beta)
        st = c["UB"] if self.integrate else c["AB"]
        return {
            "y": self._bt(c["AB"][1:, :, : self.n_x]),
            "context": self._bt(c["AB"][:, :, self.n_x :]),
            "state": self._bt(st),
            "h": self._bt(c["H"]),
        }

    def generate(self, x0, steps: int, index=None, c0=None, pb=None) -> dict:
        """Closed loop: the predicted sensation is the next input. Returns as :meth:`forward`.

        ``state[:, t + 1]`` equals ``closed_loop_map(...).step(state[:, t])``.
        """
        steps = check_int("steps", steps)
        x0 = check_finite_array("x0", x0, ndim=2, shape=(None, self.n_x))
        X = np.zeros((x0.shape[0], steps, self.n_x))
        X[:, 0] = x0
        return self.forward(X, index=index, c0=c0, pb=pb, mix=1.0)

    def _recognise(self, observed, mask, iterations, closed_loop, fit_c0, fit_pb, step_fn,
                   c0_init=None, rho_init=None, index=None):  # fmt: skip
        iterations = check_int("iterations", iterations)
        batch, dim_w, step_w = observed_batch(observed, self.n_x, self.n_x, mask)
        B = batch.B
        mix = 1.0 if closed_loop else (0.0 if dim_w is None else 1.0 - dim_w)
        beta = self._prep_mix(mix, "exact")
        X, Tg = self._tb(batch.inputs), self._tb(batch.targets)
        sw = step_w.T.astype(self.dtype)
        dw = None if dim_w is None else dim_w.astype(self.dtype)
        state = {}
        if fit_c0:
            state["c0"] = (
                np.zeros((B, self.c0_units.size), self.dtype)
                if c0_init is None
                else check_finite_array("c0_init", c0_init, ndim=2, shape=(B, self.c0_units.size))
            ).astype(self.dtype)
        if fit_pb:
            state["rho"] = (
                np.zeros((B, self.n_pb), self.dtype)
                if rho_init is None
                else check_finite_array("rho_init", rho_init, ndim=2, shape=(B, self.n_pb))
            ).astype(self.dtype)
        hist = np.empty(iterations)
        for it in range(iterations):
            cl = self.context_logits(index, B, state["c0"] if fit_c0 else None)
            pb = expit(state["rho"]) if fit_pb else self._pb(index, B)
            loss, _, dctx0, dpb = self._loss_core(X, Tg, sw, dw, cl, pb, beta, "exact", False)
            hist[it] = loss
            g = {}
            if fit_c0:
                g["c0"] = dctx0[:, self.c0_units]
            if fit_pb:
                g["rho"] = dpb * pb * (1.0 - pb)
            step_fn(state, g)
        return state, hist

    def _closed_loop(self, pb, c0_groups) -> ClosedLoop:
        nb, nx = self.n_b, self.n_x
        W_H, b_H = self.params["W_H"], self.params["b_H"]
        W_U, b_U = self.params["W_U"], self.params["b_U"]
        W_Hb = W_H[:, :nb]
        const = b_H + (W_H[:, nb:] @ pb if self.n_pb else 0.0)
        integ = self.integrate

        def step(x):
            x = np.asarray(x, dtype=self.dtype)
            ab = expit(x) if integ else x
            h = expit(ab @ W_Hb.T + const)
            au = expit(h @ W_U.T + b_U)
            return self.decay * x + self.k * (au - 0.5) if integ else au

        def jacobian(x):
            x = np.asarray(x, dtype=self.dtype)
            ab = expit(x) if integ else x
            h = expit(ab @ W_Hb.T + const)
            au = expit(h @ W_U.T + b_U)
            # d a_U / d a_B = diag(a_U') W_U diag(h') W_H[:, :n_b]
            J = np.einsum("bi,ij,bj,jk->bik", au * (1 - au), W_U, h * (1 - h), W_Hb)
            if integ:
                J *= self.k[None, :, None]
                J *= (ab * (1 - ab))[:, None, :]
                J[:, np.arange(nb), np.arange(nb)] += self.decay
            return J

        def sample_state(n, rng):
            """Sensory part uniform in the sigmoid's range, context around its initial values."""
            a = rng.uniform(0.05, 0.95, size=(n, nb)).astype(self.dtype)
            return logit(a) if integ else a

        groups = {"io": np.arange(nx), "context": np.arange(nx, nb)}
        if self.c0_units.size:
            groups["c0"] = nx + self.c0_units
        names = "bottom potentials u_B = [u_Bx; u_Bc]" if integ else "activations [y; c]"
        return ClosedLoop(step=step, n=nb, groups=groups, jacobian=jacobian,
                          sample_state=sample_state, names=names)  # fmt: skip
