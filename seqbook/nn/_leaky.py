"""The leaky-integrator engine behind :class:`CTRNN` and :class:`MTRNN`.

Units ``i = 0..N-1`` with time constants ``τ_i >= 1`` integrate (Euler, Δt = 1)::

    x~_t = (1 - β) x_t + β y_{t-1}              (x~_0 = x_0; β = 0: open loop)
    u_t  = (1 - 1/τ) u_{t-1} + (1/τ) (W a_{t-1} + W_in x~_t + b)      (Tani 2014, Eq. 3)
    a_t  = f(u_t)                               (per unit group: sigmoid / tanh / linear / softmax)
    y_t  = g(z_t)                               (dense readout z = W_out a + b_out, or the
                                                 potentials of the output units, z = u[io])

with the initial potential ``u_{-1}``: learned per sequence (``c0``) on chosen units, fixed
elsewhere. BPTT (Tani 2014, Eq. 6-8) runs one Python loop over time with preallocated (T, B, N)
arrays (kept in a per-model workspace and reused across calls); the weight gradients are single
(T·B)-long matrix products after the loop. Each step reads the stacked vector
``h_t = [a_{t-1}; x~_t; 1]`` through the stacked weights ``[W, W_in, b] / τ`` (one product per step;
one product for the three gradients).
"""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np

from seqbook.nn import activations as act
from seqbook.nn._base import FEEDBACK_GRADS, ModelBase
from seqbook.nn._checks import check_finite_array
from seqbook.nn.batch import Batch
from seqbook.nn.closed_loop import ClosedLoop
from seqbook.nn.losses import output_loss
from seqbook.nn.state import State

__all__ = ["FEEDBACK_GRADS", "LeakyNet"]


class LeakyNet(ModelBase):
    """Engine; use :class:`seqbook.nn.CTRNN` or :class:`seqbook.nn.MTRNN`.

    Subclasses define: ``N, n_in, n_out, tau (N,), segments [(slice, kind)]`` covering the units,
    ``readout`` (``"dense"`` or ``"units"``; for ``"units"`` the outputs are units ``0..n_out-1``),
    ``out_groups [(name, size, kind)]``, ``W_mask``/``W_in_mask`` (or None), ``c0_units``,
    ``u0`` (N,) and ``params`` with ``W, W_in, b`` (+ ``W_out, b_out`` for dense, ``c0``).
    """

    #: a callable ``hook(t, u_t)`` or None (default): called at every step ``t`` of the time
    #: loop behind :meth:`forward`, :meth:`loss` and :meth:`loss_and_grad` (the training's
    #: forward pass) with the step's potentials ``u_t`` (B, N) after Eq. 3 and before
    #: ``a_t = f(u_t)``; it may change ``u_t`` in place (e.g. add noise to some units). The
    #: cache keeps the changed potentials, so for an additive change the backward pass is the
    #: exact gradient of the perturbed forward pass. Not saved with the model, not copied, not
    #: used by the step-by-step API (:meth:`initial_state`, :meth:`step`). Set it for a block of
    #: code with :meth:`potential_hook_set`.
    potential_hook = None

    def potential_hook_set(self, hook):
        """Context manager: ``potential_hook`` is ``hook`` inside the block and what it was before
        after it (also on an exception); ``hook`` None leaves the forward pass untouched."""
        if hook is not None and not callable(hook):
            raise TypeError(f"potential_hook must be callable or None, got {type(hook).__name__}")
        return self._hook_block(hook)

    @contextmanager
    def _hook_block(self, hook):
        own = "potential_hook" in self.__dict__  # set on this model, not the class default
        saved = self.__dict__.get("potential_hook")
        self.potential_hook = hook
        try:
            yield self
        finally:
            if own:
                self.potential_hook = saved
            else:
                self.__dict__.pop("potential_hook", None)

    # ------------------------------------------------------------------ set-up helpers
    def _setup_engine(self):
        self.inv_tau = (1.0 / self.tau).astype(self.dtype)
        self.decay = (1.0 - 1.0 / self.tau).astype(self.dtype)
        self.elementwise = all(k != "softmax" for _, k in self.segments)
        self.io = slice(0, self.n_out)
        self._out_sls = act._slices([g[1] for g in self.out_groups])
        # adjacent segments of the same kind form one block (one ufunc call per step, not one per
        # segment): [(slice, kind, group sizes)]; the sizes matter only for softmax blocks
        blocks = []
        for sl, kind in self.segments:
            if blocks and blocks[-1][1] == kind and blocks[-1][0].stop == sl.start:
                prev, _, sizes = blocks.pop()
                blocks.append((slice(prev.start, sl.stop), kind, sizes + (sl.stop - sl.start,)))
            else:
                blocks.append((sl, kind, (sl.stop - sl.start,)))
        self._blocks = blocks
        one = len(blocks) == 1 and blocks[0][1] != "softmax"
        self._f_all = {"tanh": np.tanh, "sigmoid": act.sigmoid}.get(blocks[0][1]) if one else None
        grads = {"tanh": act.tanh_grad_from_a, "sigmoid": act.sigmoid_grad_from_a}
        self._fp_all = grads.get(blocks[0][1]) if one else None

    # ------------------------------------------------------------------ pieces
    def _act(self, u: np.ndarray, out: np.ndarray | None = None, work=None) -> np.ndarray:
        """Unit activations ``a = f(u)`` per block of units.

        ``work``: from :meth:`_softmax_work`, contiguous scratch for the softmax blocks (the time
        loops pass it; the result is the same to the bit).
        """
        if out is None:
            out = np.empty_like(u)
        if self._f_all is not None:  # one elementwise function for all units
            return self._f_all(u, out)
        for i, (sl, kind, sizes) in enumerate(self._blocks):
            if kind == "softmax":
                act.softmax_groups(u[..., sl], sizes, out[..., sl], work=work and work[i])
            else:
                act.apply(kind, u[..., sl], out[..., sl])
        return out

    def _softmax_work(self, B: int) -> list | None:
        """Per block: a contiguous (B, block width) scratch for a softmax block, else None."""
        if self.elementwise:
            return None
        return [
            np.empty((B, sl.stop - sl.start), self.dtype) if kind == "softmax" else None
            for sl, kind, _ in self._blocks
        ]

    def _fprime(self, a: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Elementwise derivative from activations (entries of softmax units unused)."""
        fp = np.empty_like(a) if out is None else out
        if self._fp_all is not None:  # one elementwise function for all units
            return self._fp_all(a, fp)
        for sl, kind, _ in self._blocks:
            if kind != "softmax":
                act.grad_from_a(kind, a[..., sl], fp[..., sl])
        return fp

    def _act_backward(self, da, a, fp, out, work=None):
        """``out = dE/du`` from ``da = dE/da``; ``fp`` from :meth:`_fprime` (may be ``out``);
        ``work`` as for :meth:`_act`."""
        if self.elementwise:
            return np.multiply(da, fp, out=out)
        for i, (sl, kind, sizes) in enumerate(self._blocks):
            if kind == "softmax":
                act.softmax_groups_backward(
                    a[..., sl], da[..., sl], sizes, out[..., sl], work=work and work[i]
                )
            else:
                np.multiply(da[..., sl], fp[..., sl], out=out[..., sl])
        return out

    def _act_jacobian(self, u: np.ndarray, a: np.ndarray) -> np.ndarray:
        """``da/du``, shape (B, N, N)."""
        B, N = u.shape
        J = np.zeros((B, N, N), dtype=u.dtype)
        fp = self._fprime(a)
        for sl, kind in self.segments:
            if kind == "softmax":
                J[:, sl, sl] = act.softmax_groups_jacobian(a[:, sl], [sl.stop - sl.start])
            else:
                idx = np.arange(sl.start, sl.stop)
                J[:, idx, idx] = fp[:, sl]
        return J

    def _out(self, z: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Dense readout output function ``y = g(z)`` per output group."""
        if out is None:
            out = np.empty_like(z)
        for sl, (_, size, kind) in zip(self._out_sls, self.out_groups):
            if kind == "softmax":
                act.softmax_groups(z[..., sl], [size], out[..., sl])
            else:
                act.apply(kind, z[..., sl], out[..., sl])
        return out

    def _out_backward(self, y: np.ndarray, dy: np.ndarray) -> np.ndarray:
        dz = np.empty_like(dy)
        for sl, (_, size, kind) in zip(self._out_sls, self.out_groups):
            if kind == "softmax":
                act.softmax_groups_backward(y[..., sl], dy[..., sl], [size], dz[..., sl])
            elif kind == "sigmoid":
                dz[..., sl] = dy[..., sl] * y[..., sl] * (1.0 - y[..., sl])
            else:
                dz[..., sl] = dy[..., sl]
        return dz

    def _out_jacobian(self, y: np.ndarray) -> np.ndarray:
        B, n = y.shape
        J = np.zeros((B, n, n), dtype=y.dtype)
        for sl, (_, size, kind) in zip(self._out_sls, self.out_groups):
            idx = np.arange(sl.start, sl.stop)
            if kind == "softmax":
                J[:, sl, sl] = act.softmax_groups_jacobian(y[:, sl], [size])
            elif kind == "sigmoid":
                J[:, idx, idx] = y[:, sl] * (1.0 - y[:, sl])
            else:
                J[:, idx, idx] = 1.0
        return J

    def _weights(self):
        """``(W/τ, W_in/τ, b/τ)``: the weights divided by the receiving unit's τ (masked)."""
        p = self.params
        W = p["W"] if self.W_mask is None else p["W"] * self.W_mask
        W_in = p["W_in"] if self.W_in_mask is None else p["W_in"] * self.W_in_mask
        inv_tau = self.inv_tau[:, None]
        return W * inv_tau, W_in * inv_tau, p["b"] * self.inv_tau

    def _initial_potentials(self, index=None, B: int | None = None, c0=None) -> np.ndarray:
        """``u_{-1}`` (B, N): learned ``c0[index]`` (or the given ``c0``) on ``c0_units``, ``u0`` elsewhere."""
        if index is None:
            B = self.n_seq if B is None else B
        idx = self._check_index(index, B if B is not None else np.size(index))
        u = np.repeat(self.u0[None, :].astype(self.dtype), idx.size, axis=0)
        if c0 is not None:
            c0 = check_finite_array("c0", c0, ndim=2, shape=(idx.size, self.c0_units.size))
            u[:, self.c0_units] = c0
        elif self.c0_units.size:
            u[:, self.c0_units] = self.params["c0"][idx]
        return u

    def _check_u_init(self, u_init, B: int) -> np.ndarray:
        return check_finite_array("u_init", u_init, ndim=2, shape=(B, self.N), dtype=self.dtype)

    # ------------------------------------------------------------------ forward / backward
    def _forward(self, X: np.ndarray, u_init: np.ndarray, beta: np.ndarray | None) -> dict:
        """Run the network on X (T, B, n_in); returns the cache (all (T, B, ·)).

        Step t reads the stacked vector ``h_t = [a_{t-1}; x~_t; 1]``, kept in ``H`` (T + 1, B,
        N + n_in + 1): one product with ``Wh = [W, W_in, b] / τ`` gives the whole bracket of
        Eq. 3, and the backward pass gets the gradients of W, W_in and b from one product too.
        """
        T, B, n_in = X.shape
        N, dt = self.N, self.dtype
        W_over_tau, W_in_over_tau, b_over_tau = self._weights()
        WhT = np.ascontiguousarray(
            np.concatenate([W_over_tau, W_in_over_tau, b_over_tau[:, None]], axis=1).T
        )
        decay = np.tile(self.decay, (B, 1))  # (B, N): a full array multiplies faster than (N,)
        H = self._buf("H", (T + 1, B, N + n_in + 1))
        U = self._buf("U", (T, B, N))
        A = self._buf("A", (T, B, N))
        Xt = H[:T, :, N:-1]  # x~_t, the input part of h_t
        a_init = self._act(u_init)
        H[0, :, :N] = a_init  # a_{-1} = f(u_{-1})
        Xt[...] = X  # with feedback (β > 0), x~_t is overwritten step by step below
        H[:, :, -1] = 1.0  # the constant input that b multiplies
        dense = self.readout == "dense"
        fb = beta is not None
        if dense:
            W_outT, b_out = self.params["W_out"].T, self.params["b_out"]
            Z = self._buf("Z", (T, B, self.n_out))
            Y = self._buf("Y", (T, B, self.n_out))
        if fb:
            one_m_beta = 1.0 - beta
        tmp = np.empty((B, N), dt)
        work = self._softmax_work(B)
        u_prev = u_init
        hook = self.potential_hook
        for t in range(T):
            Ut = U[t]
            if fb and t > 0:
                # the fed-back input: x~_t = (1 - β) x_t + β y_{t-1}
                y_prev = Y[t - 1] if dense else A[t - 1, :, : self.n_out]
                np.multiply(X[t], one_m_beta, out=Xt[t])
                Xt[t] += beta * y_prev
            # Tani 2014, Eq. 3 (Euler, Δt = 1): u_t = (1 - 1/τ) u_{t-1} + (W a_{t-1} + W_in x_t + b)/τ
            np.matmul(H[t], WhT, out=Ut)  # the bracket /τ: [W, W_in, b]/τ · [a_{t-1}; x~_t; 1]
            np.multiply(u_prev, decay, out=tmp)  # the leak: (1 - 1/τ) u_{t-1}
            Ut += tmp
            if hook is not None:
                hook(t, Ut)  # ``potential_hook``: may change u_t in place
            self._act(Ut, A[t], work)  # a_t = f(u_t)
            H[t + 1, :, :N] = A[t]  # ... which is part of the next step's input h_{t+1}
            if dense:
                # readout z_t = W_out a_t + b_out, y_t = g(z_t) (for all t after the loop unless
                # y_t is fed back)
                np.matmul(A[t], W_outT, out=Z[t])
                if fb:
                    Z[t] += b_out
                    self._out(Z[t], Y[t])
            u_prev = Ut
        if dense and not fb:
            Z += b_out
            self._out(Z, Y)
        if not dense:
            Z = U[:, :, : self.n_out]
            Y = A[:, :, : self.n_out]
        return dict(U=U, A=A, H=H, Z=Z, Y=Y, Xt=Xt, u_init=u_init, a_init=a_init)

    def _backward(
        self, cache: dict, dZ: np.ndarray, *, beta, feedback_grad: str, need_weights: bool = True
    ):
        """BPTT (Tani 2014, Eq. 6-8). ``dZ`` (T, B, n_out) = dE/dz from the loss."""
        U, A, Y = cache["U"], cache["A"], cache["Y"]
        T, B, N = U.shape
        no = self.n_out
        W_over_tau, W_in_over_tau, _ = self._weights()
        decay = np.tile(self.decay, (B, 1))
        dense = self.readout == "dense"
        exact = beta is not None and feedback_grad == "exact"
        dU = self._fprime(A, self._buf("dU", U.shape))  # f'(u_t); becomes dE/du_t in the loop
        if dense:
            W_out = self.params["W_out"]
            DZ = dZ.copy() if exact else dZ  # exact: gains the fed-back path in the loop
        delta = np.zeros((B, N), self.dtype)
        da = np.empty((B, N), self.dtype)
        tmp = np.empty((B, N), self.dtype)
        work = self._softmax_work(B)
        dy_fb = None
        for t in range(T - 1, -1, -1):
            # Tani 2014, Eq. 7: error from step t+1 through W (with the 1/τ_k of the receiver)
            np.matmul(delta, W_over_tau, out=da)
            if dense:
                if dy_fb is not None:
                    DZ[t] += self._out_backward(Y[t], dy_fb)
                np.matmul(DZ[t], W_out, out=tmp)  # the readout at step t: W_out^T e_t
                da += tmp
            elif dy_fb is not None:
                da[:, :no] += dy_fb
            dUt = dU[t]
            self._act_backward(da, A[t], dUt, dUt, work)  # dU[t] held f'(u_t)
            if not dense:
                dUt[:, :no] += dZ[t]
            # Tani 2014, Eq. 7: (1 - 1/τ_i) of the unit's own error at t+1
            np.multiply(delta, decay, out=tmp)
            dUt += tmp
            delta = dUt
            # the path through the fed-back prediction: x~_t = (1-β) x_t + β y_{t-1}
            dy_fb = (delta @ W_in_over_tau) * beta if (exact and t > 0) else None
        # Tani 2014, Eq. 8: error at the initial state u_{-1}
        np.matmul(delta, W_over_tau, out=da)
        a0 = cache["a_init"]
        du_init = self._act_backward(da, a0, self._fprime(a0), np.empty_like(da))
        du_init += decay * delta
        grads = {}
        if need_weights:
            TB = T * B
            # Tani 2014, Eq. 6: dE/dw_ij = sum_t (1/τ_i) dE/du_{i,t} a_{j,t-1}; the same product
            # with h_t = [a_{t-1}; x~_t; 1] gives W, W_in and b together
            dWh = dU.reshape(TB, N).T @ cache["H"][:T].reshape(TB, -1)
            dWh *= self.inv_tau[:, None]
            dW, dW_in = np.ascontiguousarray(dWh[:, :N]), np.ascontiguousarray(dWh[:, N:-1])
            if self.W_mask is not None:
                dW *= self.W_mask
            if self.W_in_mask is not None:
                dW_in *= self.W_in_mask
            grads = {"W": dW, "W_in": dW_in, "b": dWh[:, -1].copy()}
            if dense:
                grads["W_out"] = DZ.reshape(TB, -1).T @ A.reshape(TB, N)
                grads["b_out"] = DZ.sum(axis=(0, 1))
        return grads, du_init

    # ------------------------------------------------------------------ public API
    _generate_keys = ("u", "a", "y")

    def forward(self, inputs, index=None, u_init=None, mix=0.0) -> dict:
        """Run the network on given inputs.

        Parameters
        ----------
        inputs : ndarray, shape (B, T, n_in)
        index : int or array (B,), optional
            Training sequence of each row (selects ``c0``); default ``0..B-1``.
        u_init : ndarray, shape (B, N), optional
            Initial potentials ``u_{-1}`` (overrides ``index``).
        mix : float or ndarray (n_in,)
            β: fraction of the own previous prediction in the input (0 open loop, 1 closed loop).

        Returns
        -------
        dict
            ``"u"``, ``"a"`` (B, T, N); ``"z"``, ``"y"`` (B, T, n_out); ``"x"`` the inputs used.
        """
        X = check_finite_array("inputs", inputs, ndim=3, shape=(None, None, self.n_in))
        B = X.shape[0]
        beta = self._prep_mix(mix, "exact")
        u0 = self._initial_potentials(index, B) if u_init is None else self._check_u_init(u_init, B)
        cache = self._forward(self._tb(X), u0, beta)
        return {
            "u": self._bt(cache["U"]),
            "a": self._bt(cache["A"]),
            "z": self._bt(cache["Z"]),
            "y": self._bt(cache["Y"]),
            "x": self._bt(cache["Xt"]),
        }

    def _loss_core(
        self,
        X,
        Tg,
        *,
        step_w,
        dim_w,
        u_init,
        beta,
        feedback_grad: str,
        need_weights: bool = True,
    ):
        """Forward, loss and BPTT on (T, B, ·) arrays: ``(loss, grads, dE/du_{-1})``."""
        cache = self._forward(X, u_init, beta)
        loss, dZ = output_loss(
            cache["Z"], cache["Y"], Tg, self.out_groups, step_weight=step_w, dim_weight=dim_w
        )
        dZ = dZ.astype(self.dtype, copy=False)
        grads, du_init = self._backward(
            cache, dZ, beta=beta, feedback_grad=feedback_grad, need_weights=need_weights
        )
        return loss, grads, du_init

    def _check_targets(self, batch: Batch):
        counted = None
        for sl, (name, _size, kind) in zip(self._out_sls, self.out_groups):
            if kind == "softmax":
                tg = batch.targets[..., sl]
                if counted is None:
                    counted = batch.mask > 0
                # reductions, not elementwise comparisons: no (B, T, n) temporaries per call
                # (the same decisions as elementwise tests, NaN included; Batch refuses NaN)
                off = np.abs(tg.sum(-1)[counted] - 1.0)
                if tg.min(initial=0.0) < 0 or off.max(initial=0.0) > 1e-4:
                    raise ValueError(
                        f"targets of softmax group {name!r} must be distributions (>= 0, summing "
                        f"to 1 at counted steps)"
                    )

    def loss_and_grad(
        self, batch: Batch, mix=0.0, feedback_grad: str = "exact"
    ) -> tuple[float, dict[str, np.ndarray]]:
        """Loss on ``batch`` and its gradient for every parameter (BPTT).

        Parameters
        ----------
        batch : Batch
            With ``weights``, each step (and dim) counts with its weight.
        mix : float or ndarray (n_in,)
            Closed-loop mix β (needs n_in == n_out). With ``feedback_grad="exact"`` the gradient
            includes the path through the fed-back prediction (equals finite differences);
            ``"paper"`` treats the fed-back input as a constant (an approximation).
        feedback_grad : {"exact", "paper"}

        Returns
        -------
        loss : float
        grads : dict
            Same keys and shapes as ``params``.
        """
        batch = self._check_batch(batch, self.n_in, self.n_out)
        self._check_targets(batch)
        beta = self._prep_mix(mix, feedback_grad)
        idx = self._check_index(batch.index, batch.B)
        u0 = self._initial_potentials(idx)
        step_w, dim_w = self._loss_weights(batch)
        loss, grads, du_init = self._loss_core(
            self._tb(batch.inputs, "X"),
            self._tb(batch.targets, "Tg"),
            step_w=step_w,
            dim_w=dim_w,
            u_init=u0,
            beta=beta,
            feedback_grad=feedback_grad,
        )
        if self.c0_units.size:
            g = np.zeros_like(self.params["c0"])
            np.add.at(g, idx, du_init[:, self.c0_units])
            grads["c0"] = g
        return loss, {k: grads[k] for k in self.params}

    def loss(self, batch: Batch, mix=0.0) -> float:
        """Loss only (same definition as :meth:`loss_and_grad`)."""
        batch = self._check_batch(batch, self.n_in, self.n_out)
        beta = self._prep_mix(mix, "exact")
        cache = self._forward(self._tb(batch.inputs), self._initial_potentials(batch.index), beta)
        if batch.weights is None:
            step_w, dim_w = batch.mask.T, None
        else:
            step_w, dim_w = self._loss_weights(batch)
        loss, _ = output_loss(
            cache["Z"],
            cache["Y"],
            self._tb(batch.targets),
            self.out_groups,
            step_weight=step_w,
            dim_weight=dim_w,
        )
        return loss

    # ------------------------------------------------------------------ recognition hooks
    def _neutral_c0(self, B: int) -> np.ndarray:
        """Start of the recognition search: the fixed ``u0`` of the c0 units."""
        return np.repeat(self.u0[None, self.c0_units], B, axis=0)

    def _recognition_objective(self, problem: dict, *, fit_c0: bool, fit_pb: bool, index):
        """``variables -> (loss, grads)`` of the recognition search (weights frozen)."""
        B = problem["B"]
        u0 = np.repeat(self.u0[None, :], B, axis=0).astype(self.dtype)
        units = self.c0_units

        def objective(variables):
            u0[:, units] = variables["c0"]
            loss, _, du = self._loss_core(
                problem["X"],
                problem["Tg"],
                step_w=problem["step_w"],
                dim_w=problem["dim_w"],
                u_init=u0,
                beta=problem["beta"],
                feedback_grad="exact",
                need_weights=False,
            )
            return loss, {"c0": du[:, units]}

        return objective

    # ------------------------------------------------------------------ step API
    def initial_state(
        self, index=None, B: int | None = None, *, c0=None, pb=None, context=None
    ) -> State:
        """The state before the first step: initial potentials ``u_{-1}`` and ``a_{-1} = f(u_{-1})``.

        Parameters
        ----------
        index : int or array (B,), optional
            Training sequences whose learned ``c0`` to start from (default ``0..B-1``; with
            neither ``index`` nor ``B``: every training sequence).
        B : int, optional
            Batch size (with a scalar ``index``: B copies of that sequence's start).
        c0 : ndarray (B, len(c0_units)), optional
            Initial potentials of the ``c0_units`` (e.g. found by :meth:`infer_initial_state`).
        pb : None
            These models have no parametric bias.
        context : ndarray (B, N), optional
            The whole initial potential ``u_{-1}`` (e.g. ``forward(...)["u"][:, t]`` to resume
            after step t).

        Returns
        -------
        State
            Arrays ``u``, ``a`` (B, N) and ``y = None``. Indexing the state indexes ``u``, as
            for the (B, N) array this method used to return (``state[:, units] = c0``).
        """
        if pb is not None:
            raise ValueError(f"{type(self).__name__} has no parametric bias: pb must be None")
        if context is not None:
            if c0 is not None:
                raise ValueError("give c0 (the c0_units) or context (all units), not both")
            ctx = np.asarray(context)
            u = self._check_u_init(context, ctx.shape[0] if B is None and ctx.ndim == 2 else B)
            u = np.array(u, dtype=self.dtype)
        else:
            if B is None and index is None and c0 is not None:
                B = np.shape(c0)[0]
            u = self._initial_potentials(index, B, c0)
        return self._new_state(u)

    def _new_state(self, u: np.ndarray, y=None, t: int = 0) -> State:
        return State(self, {"u": u, "a": self._act(u), "y": y}, t=t, vector="u")

    def step(self, x, state: State, *, mix=None) -> tuple[np.ndarray, State]:
        """One time step of Eq. 3: read input ``x`` (B, n_in), return ``(y_t, new state)``.

        ``y_t`` (B, n_out) is the prediction of the next input. With ``mix`` β (scalar or per
        input dim) the input is ``(1 - β) x + β y_{t-1}`` (the previous prediction held by the
        state; the first step always reads ``x``), exactly as :meth:`forward` with ``mix``;
        ``x`` may be ``None`` when β = 1 everywhere (pure generation). Stepping T times equals
        :meth:`forward` / :meth:`generate` on the same inputs. The given state is not changed.
        """
        state = self._check_state(state)
        beta = None if mix is None else self._prep_mix(mix, "exact")
        x = self._step_input(x, state, beta)
        B, N, dense = state.B, self.N, self.readout == "dense"
        y_prev = state.y
        if x is None:
            x_used = np.array(y_prev)
        elif beta is not None and y_prev is not None:
            # the fed-back input: x~_t = (1 - β) x_t + β y_{t-1}
            x_used = np.multiply(x, 1.0 - beta)
            x_used += beta * y_prev
        else:
            x_used = x
        W_over_tau, W_in_over_tau, b_over_tau = self._weights()
        WhT = np.ascontiguousarray(
            np.concatenate([W_over_tau, W_in_over_tau, b_over_tau[:, None]], axis=1).T
        )
        h = np.empty((B, N + self.n_in + 1), self.dtype)
        h[:, :N] = state.a
        h[:, N:-1] = x_used
        h[:, -1] = 1.0
        # Tani 2014, Eq. 3: u_t = (1 - 1/τ) u_{t-1} + (W a_{t-1} + W_in x~_t + b)/τ
        u = np.matmul(h, WhT)
        u += state.u * np.tile(self.decay, (B, 1))
        a = self._act(u)
        if dense:
            z = np.matmul(a, self.params["W_out"].T)
            z += self.params["b_out"]
            y = self._out(z)
        else:
            y = a[:, : self.n_out].copy()
        new = State(self, {"u": u, "a": a, "y": y}, t=state.t + 1, vector="u")
        return y.copy(), new

    def _units_layout(self) -> tuple[int, dict[str, np.ndarray]]:
        groups = {"all": np.arange(self.N)}
        groups.update(self._named_groups())
        return self.N, groups

    def _named_groups(self) -> dict[str, np.ndarray]:  # pragma: no cover - per model
        return {}

    def _state_width(self, name: str) -> int:
        return self.N

    def _unit_values(self, state: State, what: str) -> np.ndarray:
        if what not in ("a", "u"):
            raise ValueError(f"what must be 'a' (activations) or 'u' (potentials), got {what!r}")
        return state.a if what == "a" else state.u

    def _write_units(self, state: State, idx, values, what: str) -> None:
        arr = self._unit_values(state, what)
        arr[:, idx] = values
        if what == "u":
            self._refresh_state(state)

    def _refresh_state(self, state: State) -> None:
        """After ``u`` was written: ``a = f(u)``."""
        state._set("a", self._act(state.u))

    def _connectivity(self) -> np.ndarray:
        """(N, N) 0/1 matrix: ``C[dst, src] = 1`` where unit src drives unit dst (``W_mask``)."""
        return np.ones((self.N, self.N)) if self.W_mask is None else np.array(self.W_mask, float)

    def _with_connectivity(self, C: np.ndarray):
        arrays, meta = self.to_checkpoint()
        arrays["const.W_mask"] = C
        arrays["W"] = arrays["W"] * C
        return type(self).from_checkpoint(arrays, meta)

    def _new_rows(self, key: str, n: int) -> np.ndarray:
        """Rows for :meth:`add_sequences`: the neutral start ``u0`` of the c0 units."""
        return self._neutral_c0(n)

    def _closed_loop(self, x_const, groups: dict, names: str) -> ClosedLoop:
        W_over_tau, W_in_over_tau, b_over_tau = self._weights()
        decay = self.decay
        dense = self.readout == "dense"
        feedback = x_const is None
        if feedback and self.n_in != self.n_out:
            raise ValueError(
                f"closed_loop_map without x needs n_in == n_out (own prediction fed back); got "
                f"n_in={self.n_in}, n_out={self.n_out}: pass a constant input x of shape ({self.n_in},)"
            )
        if not feedback:
            x = check_finite_array("x", x_const, ndim=1, shape=(self.n_in,), dtype=self.dtype)
            drive = x @ W_in_over_tau.T + b_over_tau
        N = self.N
        params = self.params

        def _y(u, a):
            if dense:
                z = a @ params["W_out"].T + params["b_out"]
                return self._out(z)
            return a[:, : self.n_out]

        def step(u):
            u = np.asarray(u, dtype=self.dtype)
            a = self._act(u)
            nxt = decay * u + a @ W_over_tau.T
            nxt += (_y(u, a) @ W_in_over_tau.T + b_over_tau) if feedback else drive
            return nxt

        def jacobian(u):
            u = np.asarray(u, dtype=self.dtype)
            a = self._act(u)
            Ja = self._act_jacobian(u, a)
            J = np.matmul(W_over_tau, Ja)
            if feedback:
                if dense:
                    y = _y(u, a)
                    Jy = np.matmul(self._out_jacobian(y), params["W_out"]) @ Ja
                else:
                    Jy = Ja[:, : self.n_out, :]
                J += np.matmul(W_in_over_tau, Jy)
            J[:, np.arange(N), np.arange(N)] += decay
            return J

        u_ref = self._initial_potentials(np.arange(self.n_seq))

        def sample_state(n, rng):
            """Learned initial states (random sequence) plus N(0, 1) noise on every unit."""
            rows = rng.integers(0, self.n_seq, size=n)
            return u_ref[rows] + rng.standard_normal((n, N)).astype(self.dtype)

        return ClosedLoop(
            step=step, n=N, groups=groups, jacobian=jacobian, sample_state=sample_state, names=names
        )
