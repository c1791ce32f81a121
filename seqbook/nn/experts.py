"""Competing CTRNN experts under a slower gating CTRNN (Tani, Nishimoto & Paine 2008, §4.1).

The lower level is :class:`GatedExperts`: ``E`` small CTRNNs of leaky units (τ = 5 in the
paper) that all read the same sensation ``x_t`` and each predict the next one, ``y_t^i``. They
run as **one batched engine**: every weight is stacked over the experts (``W`` has shape
``(E, H, H)``), and one Python loop over time advances all experts and all sequences together::

    u_t^i = (1 - 1/τ) u_{t-1}^i + (1/τ) (W^i a_{t-1}^i + W_in^i x~_t + b^i),  a_t^i = tanh(u_t^i)
    y_t^i = σ(W_out^i a_t^i + b_out^i)                                       (σ: the logistic)
    y_t   = Σ_i g_t^i y_t^i                                       (Tani et al. 2008, Eq. 6)
    g_t^i = exp(s_t^i) / Σ_j exp(s_t^j),   s_t^i = −er_t^i / (2σ²)   (Eq. 7-8)

with ``er_t^i`` the mean squared error of expert ``i`` averaged over a window of the last
``window`` steps (Eq. 8's "time average of the MSE ... with a fixed time step window").

**Gate-weighted BPTT.** The experts learn from the objective

    F = mean_t  −2σ² log( (1/E) Σ_i exp(−er_t^i / (2σ²)) )

a soft minimum of the windowed errors (between the best expert's error and the mean error).
Its exact gradient with respect to expert ``i``'s prediction is the gate ``g_t^i`` (averaged
over the windows that contain the step) times that expert's own error gradient: the paper's
rule "the error of each network used for the BPTT computation is weighted by its gate
opening", written as the derivative of one number, so that it can be checked against finite
differences (``tests/test_experts.py``). Writing the rule this way is our choice; the paper
gives the rule, not an objective.

The higher level is a plain :class:`seqbook.nn.CTRNN` (τ = 20 in the paper) inside
:class:`ExpertHierarchy`. It reads its own previous prediction of the experts' error vector,
the vision part of the sensation and a constant task vector, and predicts the error vector of
the next step; for generation the prediction goes through the same softmax (Eq. 7) and opens
the gates: top-down gating. The higher level predicts the errors in a log code (see
:func:`encode_errors`), our choice: the gates depend on differences between small errors,
which a log scale spreads apart.

Our choices where the paper is silent: the size of each expert (``n_hidden``), the window,
σ², the logistic readout (predictions stay in [0, 1], the sensation's range), the log code of
the higher level, and the gating of the lower level alone (``step`` without given gates): the
windowed errors of the steps seen so far, since the error of the current step is only known
after it.

Example
-------
>>> import numpy as np
>>> from seqbook.nn.experts import GatedExperts
>>> net = GatedExperts(3, 4, 3, n_experts=5, rng=np.random.default_rng(0))
>>> net.params["W"].shape, net.params["W_out"].shape
((5, 4, 4), (5, 3, 4))
>>> x = np.random.default_rng(1).uniform(0.2, 0.8, (2, 9, 3))
>>> out = net.forward(x[:, :-1], targets=x[:, 1:])
>>> out["gates"].shape, bool(np.allclose(out["gates"].sum(-1), 1.0))
((2, 8, 5), True)
"""

from __future__ import annotations

import numpy as np

from seqbook._checks import check_choice, check_finite_array, check_int, check_positive
from seqbook.io import Checkpointable
from seqbook.nn import activations as act
from seqbook.nn import init
from seqbook.nn._base import ModelBase
from seqbook.nn._checks import check_dtype, check_mask01, check_tau
from seqbook.nn.batch import Batch
from seqbook.nn.closed_loop import ClosedLoop
from seqbook.nn.ctrnn import CTRNN
from seqbook.nn.state import State

__all__ = [
    "CODE_EPS",
    "ExpertHierarchy",
    "GatedExperts",
    "decode_errors",
    "encode_errors",
    "gate_entropy",
    "gates_from_errors",
    "windowed_errors",
]

#: the floor of the log code of the errors (an error of 0 codes as 1, an error of 1 as ~0)
CODE_EPS = 1e-6


# ---------------------------------------------------------------------------------------------
# gates
# ---------------------------------------------------------------------------------------------
def gates_from_errors(err, sigma2: float) -> np.ndarray:
    """Gate openings from (windowed) errors: ``softmax_i(−err_i / (2σ²))`` (Eq. 7-8).

    Parameters
    ----------
    err : ndarray, shape (..., E)
        Mean squared errors of the E experts (or their predictions).
    sigma2 : float
        σ² of Eq. 8: the smaller, the more winner-take-all.

    Returns
    -------
    ndarray, shape (..., E)
        Non-negative, summing to 1 over the last axis.

    Examples
    --------
    >>> gates_from_errors(np.array([0.0, 0.01, 0.1]), 0.005).round(3).tolist()
    [0.731, 0.269, 0.0]
    """
    sigma2 = check_positive("sigma2", sigma2)
    s = -np.asarray(err, dtype=float) / (2.0 * sigma2)
    s = s - s.max(axis=-1, keepdims=True)
    g = np.exp(s)
    g /= g.sum(axis=-1, keepdims=True)
    return g


def gate_entropy(gates) -> float:
    """Mean entropy of gate vectors in nats, normalised by ``log E`` (0 = one gate open, 1 = all
    equally open)."""
    g = np.asarray(gates, dtype=float)
    E = g.shape[-1]
    if E < 2:
        return 0.0
    h = -(g * np.log(np.clip(g, 1e-300, None))).sum(axis=-1)
    return float(h.mean() / np.log(E))


def windowed_errors(e, window: int, mask=None) -> np.ndarray:
    """Causal window averages of per-step errors: ``er_t = mean(e_{t-w+1}, ..., e_t)``.

    Parameters
    ----------
    e : ndarray, shape (T, B, E)
        Per-step errors (time first).
    window : int
        ``w`` (1 = the step's own error). At the start the mean runs over the steps so far.
    mask : ndarray, shape (T, B), optional
        Steps that count (padding excluded from the averages).

    Returns
    -------
    ndarray, shape (T, B, E)
    """
    return _window_forward(np.asarray(e, float), int(window), mask)[0]


def _window_forward(e, w, mask):
    T = e.shape[0]
    m = np.ones(e.shape[:2]) if mask is None else np.asarray(mask, float)
    me = e * m[..., None]
    c = np.cumsum(me, axis=0)
    cm = np.cumsum(m, axis=0)
    if w < T:
        c[w:] = c[w:] - np.cumsum(me, axis=0)[:-w]
        cm[w:] = cm[w:] - np.cumsum(m, axis=0)[:-w]
    n = np.maximum(cm, 1.0)
    return c / n[..., None], n, m


def _window_backward(G, n, m, w):
    """dF/de from dF/der of :func:`_window_forward` (the transposed window sum)."""
    H = G / n[..., None]
    S = np.cumsum(H[::-1], axis=0)[::-1]  # S_k = sum_{t >= k} H_t
    out = S.copy()
    if w < H.shape[0]:
        out[:-w] -= S[w:]
    return out * m[..., None]


def encode_errors(err, eps: float = CODE_EPS) -> np.ndarray:
    """The higher level's code of an error vector: ``log(err + ε) / log ε`` (about 1 for a
    tiny error, about 0 for an error of 1; monotone decreasing)."""
    return np.log(np.clip(np.asarray(err, float), 0.0, None) + eps) / np.log(eps)


def decode_errors(code, eps: float = CODE_EPS) -> np.ndarray:
    """The inverse of :func:`encode_errors` (clipped at 0)."""
    return np.clip(np.exp(np.asarray(code, float) * np.log(eps)) - eps, 0.0, None)


# ---------------------------------------------------------------------------------------------
# the lower level
# ---------------------------------------------------------------------------------------------
class GatedExperts(ModelBase):
    """E CTRNN experts with softmax gates on their windowed errors, as one batched engine.

    Parameters
    ----------
    n_in, n_hidden, n_out : int
        Input size, hidden units per expert (``H``), output size.
    n_experts : int
        ``E`` (16 in the paper).
    tau : float
        Time constant of the experts' units (5 in the paper), >= 1.
    sigma2 : float
        σ² of Eq. 8 (hand-tuned in the paper; ours: see the experiment).
    window : int
        Steps of the error's time average (the paper: "a fixed time step window"; ours).
    weight_scale : float
        Recurrent weights ~ N(0, weight_scale² / H) per expert.
    n_seq : int
        Kept for the model contract (the experts have no per-sequence parameters).
    W_mask : 0/1 array (E, H, H), optional
        Recurrent connectivity within each expert (``lesioned``).
    dtype : float32 or float64
    rng : numpy.random.Generator, optional

    Attributes
    ----------
    params : dict
        ``W`` (E, H, H), ``W_in`` (E, H, n_in), ``b`` (E, H), ``W_out`` (E, n_out, H),
        ``b_out`` (E, n_out).
    """

    def __init__(
        self,
        n_in: int,
        n_hidden: int,
        n_out: int,
        n_experts: int = 16,
        tau: float = 5.0,
        sigma2: float = 0.002,
        window: int = 3,
        weight_scale: float = 1.0,
        n_seq: int = 1,
        W_mask=None,
        dtype=np.float64,
        rng: np.random.Generator | None = None,
    ):
        from seqbook.config import rng as make_rng

        rng = make_rng(0) if rng is None else rng
        self.n_in = check_int("n_in", n_in)
        self.H = self.n_hidden = check_int("n_hidden", n_hidden)
        self.n_out = check_int("n_out", n_out)
        self.E = self.n_experts = check_int("n_experts", n_experts)
        self.n_seq = check_int("n_seq", n_seq)
        self.dtype = check_dtype(dtype)
        tau_a = np.asarray(tau, dtype=float)
        if tau_a.ndim != 0:
            raise ValueError(
                f"tau must be one number (all experts' units), got shape {tau_a.shape}"
            )
        self.tau = check_tau(float(tau_a), self.E * self.H)
        self.tau_value = float(tau_a)
        self.sigma2 = check_positive("sigma2", sigma2)
        self.window = check_int("window", window)
        self.c0_units = np.zeros(0, dtype=int)
        E, H, dt = self.E, self.H, self.dtype
        self.W_mask = (
            None if W_mask is None else check_mask01("W_mask", W_mask, (E, H, H)).astype(dt)
        )
        self.params = {
            "W": np.stack([init.scaled_recurrent(H, rng, weight_scale, dt) for _ in range(E)]),
            "W_in": np.stack(
                [init.glorot_uniform((H, self.n_in), rng, dtype=dt) for _ in range(E)]
            ),
            "b": np.zeros((E, H), dt),
            "W_out": np.stack(
                [init.glorot_uniform((self.n_out, H), rng, dtype=dt) for _ in range(E)]
            ),
            "b_out": np.zeros((E, self.n_out), dt),
        }
        if self.W_mask is not None:
            self.params["W"] *= self.W_mask
        self.config = {
            "n_in": self.n_in,
            "n_hidden": H,
            "n_out": self.n_out,
            "n_experts": E,
            "tau": self.tau_value,
            "sigma2": self.sigma2,
            "window": self.window,
            "weight_scale": float(weight_scale),
            "n_seq": self.n_seq,
            "dtype": str(self.dtype),
        }
        self.config_arrays = {} if self.W_mask is None else {"W_mask": self.W_mask}
        self.decay = 1.0 - 1.0 / self.tau_value
        self.inv_tau = 1.0 / self.tau_value

    def __repr__(self) -> str:
        head = super().__repr__().splitlines()
        head.insert(
            1, f"  experts: {self.E} × {self.H} units, σ² = {self.sigma2:g}, window = {self.window}"
        )
        return "\n".join(head)

    # ------------------------------------------------------------------ pieces
    def _weights(self):
        W = self.params["W"] if self.W_mask is None else self.params["W"] * self.W_mask
        return W, self.params["W_in"], self.params["b"]

    def _readout(self, A):
        """``y^i = σ(W_out^i a^i + b_out^i)`` for A (E, ..., H) -> (E, ..., n_out)."""
        E = self.E
        shp = A.shape
        Z = np.matmul(A.reshape(E, -1, shp[-1]), np.swapaxes(self.params["W_out"], 1, 2))
        Z += self.params["b_out"][:, None, :]
        return act.sigmoid(Z, Z).reshape(shp[:-1] + (self.n_out,))

    def _run(self, X, u_init, *, gates=None, targets=None, beta=None, sigma2=None, mask=None):
        """The forward pass on X (T, B, n_in). Returns the cache (experts first: (E, T, B, ·)).

        Gates: given (T, B, E); from the targets (posterior: windowed errors up to and including
        the step); or (neither) from the errors of the steps seen so far (bottom-up).
        """
        T, B, n_in = X.shape
        E, H = self.E, self.H
        s2 = self.sigma2 if sigma2 is None else sigma2
        if beta is not None and targets is not None and gates is None:
            return self._run_train_feedback(X, u_init, targets, beta, s2, mask)
        W, W_in, b = self._weights()
        WT = np.swapaxes(W, 1, 2) * self.inv_tau  # (E, H, H): a @ W^T / τ
        W_inT = np.swapaxes(W_in, 1, 2) * self.inv_tau  # (E, n_in, H)
        b_tau = (b * self.inv_tau)[:, None, :]  # (E, 1, H)
        U = np.empty((E, T, B, H), self.dtype)
        A = np.empty((E, T, B, H), self.dtype)
        Xt = np.array(X, dtype=self.dtype)  # x~_t (the fed-back mix overwrites it)
        fb = beta is not None
        online = gates is None and targets is None
        step_gated = fb or online
        if not step_gated:
            # the input drive of every step at once: (W_in x_t + b) / τ, (E, T·B, H)
            D = np.matmul(Xt.reshape(1, T * B, n_in), W_inT) + b_tau
            D = D.reshape(E, T, B, H)
        u = np.broadcast_to(u_init, (E, B, H))
        a = np.tanh(u)
        a_init = a
        G = None if gates is None else np.asarray(gates, self.dtype)
        Yx = np.empty((E, T, B, self.n_out), self.dtype) if step_gated else None
        Gs = np.empty((T, B, E), self.dtype) if (step_gated and G is None) else None
        Y = np.empty((T, B, self.n_out), self.dtype) if step_gated else None
        win = np.zeros((self.window, B, E))  # past errors (bottom-up gating)
        Tg = None if (targets is None or not fb) else np.asarray(targets, self.dtype)
        if Tg is not None:
            M = np.ones((T, B)) if mask is None else np.asarray(mask, float)
            E_hist = np.zeros((T, B, E))
        for t in range(T):
            if step_gated:
                if fb and t > 0:
                    Xt[t] = (1.0 - beta) * X[t] + beta * Y[t - 1]
                d = np.matmul(Xt[t], W_inT) + b_tau
            else:
                d = D[:, t]
            # the experts' leaky units (τ = 5, §4.1): u_t = (1 - 1/τ) u_{t-1} + (W a + W_in x + b)/τ
            un = np.matmul(a, WT)
            un += d
            un += self.decay * u
            U[:, t] = un
            a = np.tanh(un)
            A[:, t] = a
            u = un
            if step_gated:
                yx = self._readout(a)  # (E, B, n_out)
                Yx[:, t] = yx
                if G is not None:
                    g = G[t]
                elif Tg is not None:
                    # training with feedback: the posterior gates of the step (its own error
                    # included), as _posterior computes them after an open-loop pass
                    E_hist[t] = ((yx - Tg[t][None]) ** 2).mean(axis=-1).T * M[t][:, None]
                    lo = max(0, t - self.window + 1)
                    cnt = np.maximum(M[lo : t + 1].sum(axis=0), 1.0)[:, None]
                    g = gates_from_errors(E_hist[lo : t + 1].sum(axis=0) / cnt, s2)
                    Gs[t] = g
                else:
                    if t == 0:
                        g = np.full((B, E), 1.0 / E)
                    else:
                        n = min(t, self.window)
                        g = gates_from_errors(win[:n].mean(axis=0), s2)
                    Gs[t] = g
                # Eq. 6: y_t = Σ_i g_t^i y_t^i
                Y[t] = np.einsum("be,ebo->bo", g, yx)
                if online and t + 1 < T:
                    e_now = ((yx - X[t + 1][None]) ** 2).mean(axis=-1).T  # (B, E)
                    win = np.roll(win, 1, axis=0)
                    win[0] = e_now
        if not step_gated:
            Yx = self._readout(A)  # (E, T, B, n_out)
        cache = dict(U=U, A=A, Xt=Xt, Yx=Yx, a_init=a_init, u_init=u_init)
        if step_gated:
            cache["G"] = G if G is not None else Gs
            cache["Y"] = Y
        return cache

    def _run_train_feedback(self, X, u_init, targets, beta, s2, mask):
        """:meth:`_run` for closed-loop training (``beta`` and ``targets`` given, no gates).

        The same computation as the general loop, arranged for speed (it is the inner loop of
        every training epoch): the open-loop part of the input drive, ``(W_in (1 - β) x_t +
        b) / τ``, is computed for all steps at once before the loop; inside it only the fed-back
        part ``W_in β y_{t-1} / τ`` is added; the window sum of the errors is kept as a running
        sum and the gates' softmax is written out.
        """
        T, B, n_in = X.shape
        E, H, n_out, w = self.E, self.H, self.n_out, self.window
        dt = self.dtype
        W, W_in, b = self._weights()
        WT = np.swapaxes(W, 1, 2) * self.inv_tau  # (E, H, H)
        W_inT = np.swapaxes(W_in, 1, 2) * self.inv_tau  # (E, n_in, H)
        W_fbT = beta[None, :, None] * W_inT  # the fed-back part of the input weights
        W_outT = np.swapaxes(self.params["W_out"], 1, 2)  # (E, H, n_out)
        b_out = self.params["b_out"][:, None, :]
        X = np.asarray(X, dt)
        Tg = np.asarray(targets, dt)
        # the open-loop drive of every step: (W_in ((1 - β) x_t) + b) / τ; at t = 0 nothing is
        # fed back yet, so the input is x_0 itself
        Xo = X * (1.0 - beta)
        Xo[0] = X[0]
        D = np.matmul(Xo.reshape(1, T * B, n_in), W_inT) + (b * self.inv_tau)[:, None, :]
        D = D.reshape(E, T, B, H)
        M = np.ones((T, B)) if mask is None else np.asarray(mask, float)
        cm = np.cumsum(M, axis=0)
        if w < T:
            cm[w:] = cm[w:] - cm[:-w]
        # s_t = −(window sum / count) / 2σ²: the factor of the running sum, (T, B, 1)
        fac = (-1.0 / (2.0 * s2 * n_out)) / np.maximum(cm, 1.0)[..., None]
        Mo = M[..., None]
        U = np.empty((E, T, B, H), dt)
        A = np.empty((E, T, B, H), dt)
        Yx = np.empty((E, T, B, n_out), dt)
        Gs = np.empty((T, B, E), dt)
        Y = np.empty((T, B, n_out), dt)
        e_hist = np.zeros((T, B, E))  # per-step squared errors (sums over the dims), masked
        run = np.zeros((B, E))  # their sum over the window
        u = np.broadcast_to(u_init, (E, B, H))
        a = np.tanh(u)
        a_init = a
        decay = self.decay
        for t in range(T):
            un = np.matmul(a, WT)
            un += D[:, t]
            if t > 0:
                un += np.matmul(Y[t - 1], W_fbT)
            un += decay * u
            U[:, t] = un
            a = np.tanh(un)
            A[:, t] = a
            u = un
            z = np.matmul(a, W_outT)
            z += b_out
            # the logistic σ(z) = (1 + tanh(z / 2)) / 2 (the same function; tanh is much faster
            # than scipy's expit on these small arrays)
            z *= 0.5
            yx = np.tanh(z, out=z)
            yx += 1.0
            yx *= 0.5  # (E, B, n_out)
            Yx[:, t] = yx
            diff = yx - Tg[t]
            et = np.einsum("ebo,ebo->be", diff, diff)
            et *= Mo[t]
            e_hist[t] = et
            run += et
            if t >= w:
                run -= e_hist[t - w]
            # Eq. 7-8 with the posterior windowed errors of the step (its own error included)
            sg = run * fac[t]
            sg -= sg.max(axis=-1, keepdims=True)
            np.exp(sg, out=sg)
            sg /= sg.sum(axis=-1, keepdims=True)
            Gs[t] = sg
            Y[t] = np.einsum("be,ebo->bo", sg, yx)  # Eq. 6
        Xt = Xo
        Xt[1:] += beta * Y[:-1]
        return dict(U=U, A=A, Xt=Xt, Yx=Yx, a_init=a_init, u_init=u_init, G=Gs, Y=Y)

    def _posterior(self, cache, Tg, mask, sigma2):
        """Errors, windowed errors and gates from the targets (T, B, n_out)."""
        Yx = cache["Yx"]
        diff = Yx - Tg[None]  # (E, T, B, n_out)
        e = np.moveaxis(np.einsum("etbo,etbo->etb", diff, diff), 0, -1) / self.n_out  # (T, B, E)
        er, n, m = _window_forward(e, self.window, mask)
        g = gates_from_errors(er, sigma2)
        return diff, e, er, n, m, g

    # ------------------------------------------------------------------ public API
    def forward(self, inputs, index=None, mix=0.0, *, gates=None, targets=None) -> dict:
        """Run the experts on given inputs.

        Parameters
        ----------
        inputs : ndarray, shape (B, T, n_in)
        index : ignored (no per-sequence parameters; kept for the contract)
        mix : float or ndarray (n_in,)
            β: share of the gated prediction ``y_{t-1}`` in the input (0 = open loop).
        gates : ndarray, shape (B, T, E), optional
            Gate openings to use (e.g. from the higher level).
        targets : ndarray, shape (B, T, n_out), optional
            With ``mix = 0`` and no ``gates``: the gates of training, from the windowed errors
            against these targets (each step's own error included).

        Returns
        -------
        dict
            ``"y"`` (B, T, n_out) the gated prediction, ``"y_experts"`` (B, T, E, n_out),
            ``"gates"`` (B, T, E), ``"u"``, ``"a"`` (B, T, E·H); with targets also
            ``"errors"`` (B, T, E) per-step and ``"windowed"`` (B, T, E) windowed errors.
        """
        X = check_finite_array("inputs", inputs, ndim=3, shape=(None, None, self.n_in))
        B, T, _ = X.shape
        beta = self._prep_mix(mix, "exact")
        G = None
        if gates is not None:
            G = np.swapaxes(self._check_gates(gates, B, T), 0, 1)
        Tg = None
        if targets is not None:
            Tg = check_finite_array("targets", targets, ndim=3, shape=(B, T, self.n_out))
            if beta is not None or G is not None:
                raise ValueError(
                    "targets set the gates of training: give them with mix = 0 and without gates"
                )
        u0 = np.zeros((self.E, B, self.H), self.dtype)
        cache = self._run(self._tb(X), u0, gates=G, targets=Tg, beta=beta)
        out = {}
        if Tg is not None:
            _, e, er, _, _, g = self._posterior(cache, self._tb(Tg), None, self.sigma2)
            Y = np.einsum("tbe,etbo->tbo", g, cache["Yx"])
            out.update(errors=self._bt(e), windowed=self._bt(er))
        elif "Y" in cache:
            g, Y = cache["G"], cache["Y"]
        else:  # given gates, open loop
            g = G
            Y = np.einsum("tbe,etbo->tbo", g, cache["Yx"])
        out.update(
            y=self._bt(Y),
            y_experts=np.transpose(cache["Yx"], (2, 1, 0, 3)).copy(),
            gates=self._bt(g),
            u=self._flat_units(cache["U"]),
            a=self._flat_units(cache["A"]),
            x=self._bt(cache["Xt"]),
        )
        return out

    def _flat_units(self, U):
        """(E, T, B, H) -> (B, T, E·H), expert-major."""
        E, T, B, H = U.shape
        return np.transpose(U, (2, 1, 0, 3)).reshape(B, T, E * H).copy()

    def _check_gates(self, gates, B, T):
        g = check_finite_array("gates", gates, ndim=3, shape=(B, T, self.E), dtype=self.dtype)
        if np.any(g < 0) or not np.allclose(g.sum(-1), 1.0, atol=1e-6):
            raise ValueError("gates must be non-negative and sum to 1 over the experts")
        return g

    def loss_and_grad(self, batch: Batch, mix=0.0, feedback_grad: str = "exact", *, sigma2=None):
        """The soft-minimum objective F of the windowed errors and its gradient.

        The gradient is gate-weighted BPTT: expert ``i``'s error at step ``k`` counts with the
        mean gate ``g^i`` of the windows that contain ``k`` (see the module docstring).

        Parameters
        ----------
        batch : Batch
            Inputs (B, T, n_in), targets (B, T, n_out); ``mask`` and step ``weights`` (B, T)
            weight the steps (per-dim weights are refused).
        mix : float or ndarray (n_in,)
            β: the input is ``(1 - β) x_t + β y_{t-1}`` with ``y`` the gated prediction under
            the training gates (closed-loop training, as chapter 05 needed). With β > 0 only
            ``feedback_grad="paper"`` is offered: the fed-back inputs are held fixed in the
            backward pass (the exact path through the gated feedback is not implemented).
        feedback_grad : {"exact", "paper"}
            ``"exact"`` (β = 0: the exact gradient) or ``"paper"`` (see ``mix``).
        sigma2 : float, optional
            σ² of this call (e.g. an annealing schedule); default the model's.

        Returns
        -------
        loss : float
        grads : dict, the keys and shapes of ``params``
        """
        beta = self._prep_mix(mix, feedback_grad)
        if beta is not None and feedback_grad == "exact":
            raise ValueError(
                "GatedExperts has the exact gradient only open loop (mix = 0); with mix "
                f"{np.asarray(mix).tolist()} pass feedback_grad='paper' (fed-back inputs held fixed)"
            )
        return self._loss(batch, sigma2, need_grad=True, beta=beta)

    def loss(self, batch: Batch, mix=0.0, *, sigma2=None) -> float:
        """The objective F alone (see :meth:`loss_and_grad`)."""
        beta = self._prep_mix(mix, "exact")
        return self._loss(batch, sigma2, need_grad=False, beta=beta)[0]

    def _loss(self, batch, sigma2, *, need_grad, beta=None):
        batch = self._check_batch(batch, self.n_in, self.n_out)
        if batch.weights is not None and batch.weights.ndim == 3:
            raise ValueError("GatedExperts weighs steps, not output dims: weights must be (B, T)")
        s2 = self.sigma2 if sigma2 is None else check_positive("sigma2", sigma2)
        X, Tg = self._tb(batch.inputs), self._tb(batch.targets)
        mask = batch.mask.T.astype(float)
        sw, _ = self._loss_weights(batch)  # (T, B) mask × weights
        total = float(sw.sum())
        if total <= 0:
            raise ValueError("the batch has no counted step (mask × weights is all 0)")
        T, B = mask.shape
        E, H = self.E, self.H
        u0 = np.zeros((E, B, H), self.dtype)
        cache = self._run(X, u0, targets=Tg, beta=beta, mask=mask)
        diff, e, er, n, m, g = self._posterior(cache, Tg, mask, s2)
        self._last_gates = g
        # F = Σ_t w_t φ_t / Σ w,  φ_t = −2σ² log((1/E) Σ_i exp(−er_t^i / 2σ²))
        s = -er / (2 * s2)
        smax = s.max(axis=-1)
        lse = smax + np.log(np.exp(s - smax[..., None]).sum(axis=-1))
        phi = -2 * s2 * (lse - np.log(E))
        loss = float((sw * phi).sum() / total)
        if not need_grad:
            return loss, {}
        # dF/der = w g / Σw ; dF/de through the window; de/dy = 2 (y - target) / n_out
        Gr = (sw / total)[..., None] * g
        de = _window_backward(Gr, n, m, self.window)  # (T, B, E)
        Yx = cache["Yx"]
        # dF/dz = dF/dy σ'(z), σ' = y (1 - y)   (E, T, B, n_out)
        dZ = diff
        dZ *= (2.0 / self.n_out) * np.moveaxis(de, -1, 0)[..., None]
        dZ *= Yx
        dZ *= 1.0 - Yx
        grads = self._bptt(cache, dZ)
        A = cache["A"]
        TB = T * B
        grads["W_out"] = np.matmul(
            np.swapaxes(dZ.reshape(E, TB, self.n_out), 1, 2), A.reshape(E, TB, H)
        )
        grads["b_out"] = dZ.sum(axis=(1, 2))
        return loss, {k: grads[k] for k in self.params}

    def _bptt(self, cache, dZ):
        """BPTT of every expert at once from dE/dz (E, T, B, n_out) of the readout."""
        A, Xt = cache["A"], cache["Xt"]
        E, T, B, H = A.shape
        W, _, _ = self._weights()
        W_tau = W * self.inv_tau  # (E, H, H)
        TB = T * B
        # the readout's error W_out^T e_t of every step, and f'(u) = 1 - a², before the loop
        dU = np.matmul(dZ.reshape(E, TB, self.n_out), self.params["W_out"]).reshape(E, T, B, H)
        fp = 1.0 - A * A
        delta = np.zeros((E, B, H), self.dtype)
        for t in range(T - 1, -1, -1):
            # error from step t+1 through W/τ, plus the readout's error at t, through f'(u_t);
            # plus the leak (1 - 1/τ) of the unit's own error at t+1
            da = np.matmul(delta, W_tau)
            da += dU[:, t]
            da *= fp[:, t]
            da += self.decay * delta
            dU[:, t] = da
            delta = da
        # dE/dW^i = Σ_t (1/τ) δ_t^i a_{t-1}^i ; a_{-1} = tanh(u_{-1})
        Aprev = np.empty_like(A)
        Aprev[:, 0] = cache["a_init"]
        Aprev[:, 1:] = A[:, :-1]
        dUf = dU.reshape(E, TB, H)
        dUT = np.swapaxes(dUf, 1, 2)  # (E, H, T·B)
        dW = np.matmul(dUT, Aprev.reshape(E, TB, H)) * self.inv_tau
        if self.W_mask is not None:
            dW *= self.W_mask
        dW_in = np.matmul(dUT, Xt.reshape(TB, self.n_in)) * self.inv_tau
        db = dUf.sum(axis=1) * self.inv_tau
        return {"W": dW, "W_in": dW_in, "b": db}

    def errors(self, sense) -> dict:
        """Teacher-forced errors of whole sequences (B, T + 1, n): per step, windowed, gates.

        Returns
        -------
        dict
            ``"errors"``, ``"windowed"``, ``"gates"`` (B, T, E) and ``"y"`` (B, T, n_out).
        """
        s = check_finite_array("sense", sense, ndim=3, shape=(None, None, self.n_in))
        out = self.forward(s[:, :-1], targets=s[:, 1:])
        return {k: out[k] for k in ("errors", "windowed", "gates", "y")}

    # ------------------------------------------------------------------ step API
    def initial_state(self, index=None, B: int | None = None, *, c0=None, pb=None, context=None):
        """The neutral state (all potentials 0, as in the paper) of B runs.

        Parameters
        ----------
        index : ignored unless B is None (then its length is B)
        B : int
        c0, pb : None
            The experts have neither learned initial states nor parametric bias.
        context : ndarray (B, E·H), optional
            The potentials to start from (e.g. ``forward(...)["u"][:, t]`` to resume).

        Returns
        -------
        State
            ``u``, ``a`` (B, E·H) expert-major, ``y`` the last gated prediction (None),
            ``y_experts`` (None before the first step), ``window`` (B, window, E) past errors.
        """
        if c0 is not None or pb is not None:
            raise ValueError(
                "GatedExperts has no learned initial state or PB: c0 and pb must be None"
            )
        if context is not None:
            u = check_finite_array(
                "context", context, ndim=2, shape=(None, self.E * self.H), dtype=self.dtype
            )
            u = np.array(u)
            if B is not None and u.shape[0] != B:
                raise ValueError(f"context has {u.shape[0]} rows, B = {B}")
        else:
            if B is None:
                B = 1 if index is None else int(np.size(index))
            B = check_int("B", B)
            u = np.zeros((B, self.E * self.H), self.dtype)
        return self._new_state(u)

    def _new_state(self, u, y=None, yx=None, window=None, t: int = 0):
        B = u.shape[0]
        win = np.zeros((B, self.window, self.E)) if window is None else window
        return State(
            self, {"u": u, "a": np.tanh(u), "y": y, "y_experts": yx, "window": win}, t=t, vector="u"
        )

    def step(self, x, state: State, *, mix=None, gates=None):
        """One step of every expert: ``(y_t, new state)``.

        ``gates`` (B, E) open the experts' outputs (top-down, e.g. from the higher level);
        without them the gates come from the windowed errors of the steps seen so far (the
        error of the previous prediction is known once ``x`` arrives; uniform at the first
        step), exactly as :meth:`forward` without gates and targets.
        """
        state = self._check_state(state)
        beta = None if mix is None else self._prep_mix(mix, "exact")
        x = self._step_input(x, state, beta)
        B, E, H = state.B, self.E, self.H
        win = state.window.copy()
        n_seen = min(state.t, self.window)
        if state.y_experts is not None and x is not None and gates is None:
            e_prev = ((state.y_experts - x[:, None]) ** 2).mean(axis=-1)  # (B, E)
            win = np.roll(win, 1, axis=1)
            win[:, 0] = e_prev
        if x is None:
            x_used = np.array(state.y)
        elif beta is not None and state.y is not None:
            x_used = (1.0 - beta) * x + beta * state.y
        else:
            x_used = x
        if gates is not None:
            g = check_finite_array("gates", gates, ndim=2, shape=(B, E), dtype=self.dtype)
        elif n_seen == 0:
            g = np.full((B, E), 1.0 / E)
        else:
            g = gates_from_errors(win[:, :n_seen].mean(axis=1), self.sigma2)
        W, W_in, b = self._weights()
        u = state.u.reshape(B, E, H).transpose(1, 0, 2)
        a = np.tanh(u)
        d = np.matmul(x_used, np.swapaxes(W_in, 1, 2)) + b[:, None, :]
        un = (np.matmul(a, np.swapaxes(W, 1, 2)) + d) * self.inv_tau + self.decay * u
        yx = self._readout(np.tanh(un))  # (E, B, n_out)
        y = np.einsum("be,ebo->bo", g, yx)
        new = self._new_state(
            un.transpose(1, 0, 2).reshape(B, E * H).copy(),
            y=y,
            yx=yx.transpose(1, 0, 2).copy(),
            window=win,
            t=state.t + 1,
        )
        new._set("gates", g)
        return y.copy(), new

    # ------------------------------------------------------------------ units, lesions
    def _units_layout(self):
        E, H = self.E, self.H
        groups = {"all": np.arange(E * H), "hidden": np.arange(E * H)}
        for i in range(E):
            groups[f"expert{i}"] = np.arange(i * H, (i + 1) * H)
        return E * H, groups

    def _state_width(self, name: str) -> int:
        return {"window": self.window, "y_experts": self.n_out}.get(name, self.E * self.H)

    def _unit_values(self, state, what):
        if what not in ("a", "u"):
            raise ValueError(f"what must be 'a' (activations) or 'u' (potentials), got {what!r}")
        return state.a if what == "a" else state.u

    def _write_units(self, state, idx, values, what):
        self._unit_values(state, what)[:, idx] = values
        if what == "u":
            self._refresh_state(state)

    def _refresh_state(self, state):
        state._set("a", np.tanh(state.u))

    def _connectivity(self):
        E, H = self.E, self.H
        C = np.zeros((E * H, E * H))
        Wm = np.ones((E, H, H)) if self.W_mask is None else self.W_mask
        for i in range(E):
            C[i * H : (i + 1) * H, i * H : (i + 1) * H] = Wm[i]
        return C

    def _with_connectivity(self, C):
        E, H = self.E, self.H
        mask = np.stack([C[i * H : (i + 1) * H, i * H : (i + 1) * H] for i in range(E)])
        arrays, meta = self.to_checkpoint()
        arrays["const.W_mask"] = mask
        arrays["W"] = arrays["W"] * mask
        return type(self).from_checkpoint(arrays, meta)

    def _new_rows(self, key, n):  # pragma: no cover - no per-sequence parameters
        raise ValueError("GatedExperts has no per-sequence parameters")

    def _neutral_c0(self, B):  # pragma: no cover - no c0 units
        return np.zeros((B, 0))

    _no_c0_message = (
        "GatedExperts has no learned initial state: the paper starts every expert from the "
        "neutral state (§4.1); recognise a task with the higher level's task vector instead"
    )

    # ------------------------------------------------------------------ dynamics
    def closed_loop_map(self, gates=None) -> ClosedLoop:
        """The experts in closed loop under fixed gates: the gated prediction is the next input.

        Parameters
        ----------
        gates : ndarray (E,), optional
            Fixed gate openings (default: all equal). ``np.eye(E)[i]`` runs expert ``i`` alone.

        Returns
        -------
        ClosedLoop
            On the potentials (E·H,), expert-major; groups ``"all"``, ``"hidden"``,
            ``"expert<i>"``; with the analytic Jacobian.
        """
        if self.n_in != self.n_out:
            raise ValueError(f"closed loop needs n_in == n_out, got {self.n_in}, {self.n_out}")
        E, H = self.E, self.H
        g = (
            np.full(E, 1.0 / E)
            if gates is None
            else check_finite_array("gates", gates, ndim=1, shape=(E,))
        )
        if np.any(g < 0) or not np.isclose(g.sum(), 1.0):
            raise ValueError("gates must be non-negative and sum to 1")
        W, W_in, b = self._weights()
        W_out = self.params["W_out"]

        def parts(x):
            u = np.asarray(x, float).reshape(-1, E, H).transpose(1, 0, 2)  # (E, B, H)
            a = np.tanh(u)
            yx = self._readout(a)  # (E, B, n)
            y = np.einsum("e,ebo->bo", g, yx)
            return u, a, yx, y

        def step(x):
            u, a, yx, y = parts(x)
            d = np.matmul(y, np.swapaxes(W_in, 1, 2)) + b[:, None, :]
            un = (np.matmul(a, np.swapaxes(W, 1, 2)) + d) * self.inv_tau + self.decay * u
            return un.transpose(1, 0, 2).reshape(-1, E * H)

        def jacobian(x):
            u, a, yx, y = parts(x)
            Bn = u.shape[1]
            fp = 1.0 - a**2  # (E, B, H)
            # dy/du^j = g_j diag(y_j (1 - y_j)) W_out^j diag(f'_j): (B, n, E, H)
            dy = (
                g[:, None, None, None]
                * (yx * (1 - yx))[..., None]
                * W_out[:, None]
                * fp[:, :, None, :]
            )
            dy = dy.transpose(1, 2, 0, 3)  # (B, n, E, H)
            # block (e, j): W_in^e / τ @ dy/du^j
            J = np.einsum("ehn,bnjk->behjk", W_in * self.inv_tau, dy)
            for e in range(E):
                J[:, e, :, e, :] += W[e][None] * self.inv_tau * fp[e][:, None, :]
                J[:, e, np.arange(H), e, np.arange(H)] += self.decay
            return J.reshape(Bn, E * H, E * H)

        def sample_state(n, rng):
            return rng.standard_normal((n, E * H))

        return ClosedLoop(
            step=step,
            n=E * H,
            groups=self._units_layout()[1],
            jacobian=jacobian,
            sample_state=sample_state,
            names="membrane potentials u of the experts",
        )


# ---------------------------------------------------------------------------------------------
# the two levels
# ---------------------------------------------------------------------------------------------
class ExpertHierarchy(Checkpointable):
    """The lower :class:`GatedExperts` under a slower CTRNN that opens their gates (§4.1).

    The higher level is ``CTRNN(n, n_higher, n, tau=tau_higher, readout="sigmoid")`` with
    ``n = E + n_vision + n_task``: its input at step t is ``[its own previous error code (fed
    back), the vision dims of x~_t, the task vector]``; its first ``E`` outputs are the coded
    error vector (:func:`encode_errors`) of the experts' predictions at step t, and the gates
    are ``softmax(−decode(code) / (2σ²))``. The other outputs exist only so that the CTRNN's
    own closed-loop training (``mix`` on the code dims) applies; their loss weight is 0 (the
    paper: vision and task are "just inputs and they are not for prediction").

    Parameters
    ----------
    lower : GatedExperts
    n_higher : int
        Units of the higher CTRNN (ours).
    n_task : int
        Size of the task vector (3 tasks in the paper, one-hot).
    vision : sequence of int
        The input dims the higher level sees (the head angles: 0, 1).
    tau_higher : float
        20 in the paper (4 × the experts' τ).
    code0 : float or ndarray (E,)
        The higher level's first fed-back input (before it has predicted anything).
    higher : CTRNN, optional
        A trained higher level (default: a new one).
    rng : numpy.random.Generator, optional

    Examples
    --------
    >>> import numpy as np
    >>> low = GatedExperts(10, 4, 10, n_experts=3, rng=np.random.default_rng(0))
    >>> net = ExpertHierarchy(low, n_higher=6, n_task=3, rng=np.random.default_rng(1))
    >>> state = net.initial_state(index=[0, 2])
    >>> y, state = net.step(np.full((2, 10), 0.5), state)
    >>> y.shape, state.gates.shape
    ((2, 10), (2, 3))
    """

    def __init__(
        self,
        lower: GatedExperts,
        n_higher: int = 20,
        n_task: int = 3,
        vision=(0, 1),
        tau_higher: float = 20.0,
        code0=0.3,
        higher: CTRNN | None = None,
        rng: np.random.Generator | None = None,
    ):
        if not isinstance(lower, GatedExperts):
            raise TypeError(f"lower must be a GatedExperts, got {type(lower).__name__}")
        self.lower = lower
        self.E = lower.E
        self.n_in = lower.n_in
        self.n_out = lower.n_out
        self.n_task = check_int("n_task", n_task)
        self.n_seq = self.n_task
        self.vision = np.asarray(vision, dtype=int).reshape(-1)
        if self.vision.size and (self.vision.min() < 0 or self.vision.max() >= self.n_in):
            raise ValueError(
                f"vision dims must lie in [0, {self.n_in}), got {self.vision.tolist()}"
            )
        c0v = np.broadcast_to(np.asarray(code0, dtype=float), (self.E,)).copy()
        self.code0 = check_finite_array("code0", c0v, ndim=1, shape=(self.E,))
        n_h_in = self.E + self.vision.size + self.n_task
        if higher is None:
            higher = CTRNN(
                n_h_in,
                check_int("n_higher", n_higher),
                n_h_in,
                tau=tau_higher,
                activation="tanh",
                readout="sigmoid",
                rng=rng,
            )
        if not isinstance(higher, CTRNN) or higher.n_in != n_h_in or higher.n_out != n_h_in:
            raise ValueError(
                f"higher must be a CTRNN with {n_h_in} inputs and outputs (the first {self.E} "
                f"outputs are the error code; the others are not trained)"
            )
        self.higher = higher
        self.dtype = lower.dtype
        self.c0_units = np.zeros(0, dtype=int)

    @property
    def params(self) -> dict:
        """Both levels' parameters, named ``lower.<k>`` and ``higher.<k>`` (views)."""
        out = {f"lower.{k}": v for k, v in self.lower.params.items()}
        out.update({f"higher.{k}": v for k, v in self.higher.params.items()})
        return out

    @property
    def config(self) -> dict:
        return {
            "n_task": self.n_task,
            "vision": self.vision.tolist(),
            "tau_higher": float(self.higher.tau[0]),
            "n_higher": self.higher.N,
        }

    def __repr__(self) -> str:
        low = repr(self.lower).replace("\n", "\n  ")
        high = repr(self.higher).replace("\n", "\n  ")
        return (
            f"ExpertHierarchy(E={self.E}, n_task={self.n_task}, vision={self.vision.tolist()})"
            f"\n  lower: {low}\n  higher: {high}"
        )

    # ------------------------------------------------------------------ the higher level's data
    def task_vectors(self, index) -> np.ndarray:
        """One-hot task vectors (B, n_task) of task indices."""
        idx = np.atleast_1d(np.asarray(index))
        if idx.dtype.kind not in "iu" or idx.ndim != 1 or idx.min() < 0 or idx.max() >= self.n_task:
            raise ValueError(f"task index must be integers in [0, {self.n_task}), got {index!r}")
        return np.eye(self.n_task)[idx]

    def higher_batch(self, sense, task, *, windowed=None, lead: int = 0) -> Batch:
        """The higher level's teaching data from sensations (B, T + 1, n_in) and tasks (B,).

        Targets: the coded windowed errors of the trained lower level (teacher forced), with
        loss weight 1 on the code outputs and 0 on the others; inputs: ``[code0 at t = 0, else
        the previous target; vision_t; task]`` — train it with ``mix=higher_mix()`` so that the
        previous code is its own prediction.

        ``lead`` (steps, default 0): the target of step t is the windowed error of step
        ``t + lead`` (the last step's beyond the end). The lower level's window trails (the
        mean of the last ``window`` errors), so its gates switch about ``window / 2`` steps
        after the experts' errors cross; with ``lead = window // 2`` the higher level learns
        the errors averaged over a window *centred* on the step instead, and opens the next
        gate where the primitive changes. (The lower level cannot be trained that way: in
        closed-loop training its gates feed its own next input.)
        """
        s = check_finite_array("sense", sense, ndim=3, shape=(None, None, self.n_in))
        lead = int(lead)
        if lead < 0:
            raise ValueError(f"lead must be >= 0, got {lead}")
        if windowed is None:
            windowed = self.lower.errors(s)["windowed"]
        windowed = np.asarray(windowed, float)
        if lead:
            last = np.repeat(windowed[:, -1:], min(lead, windowed.shape[1]), axis=1)
            windowed = np.concatenate([windowed[:, lead:], last], axis=1)[:, : windowed.shape[1]]
        code = encode_errors(windowed)  # (B, T, E)
        B, T, _ = code.shape
        tv = self.task_vectors(task) if np.ndim(task) <= 1 else np.asarray(task, float)
        if tv.shape != (B, self.n_task):
            raise ValueError(f"task must give {B} task vectors of size {self.n_task}")
        prev = np.concatenate([np.broadcast_to(self.code0, (B, 1, self.E)), code[:, :-1]], 1)
        inputs = np.concatenate(
            [prev, s[:, :-1][..., self.vision], np.broadcast_to(tv[:, None], (B, T, self.n_task))],
            axis=-1,
        )
        targets = np.zeros_like(inputs)
        targets[..., : self.E] = code
        weights = np.zeros_like(inputs)
        weights[..., : self.E] = 1.0
        return Batch(inputs, targets, weights=weights)

    def higher_mix(self, feedback: float = 1.0) -> np.ndarray:
        """Per-input-dim mix of the higher level: ``feedback`` on its own previous output."""
        m = np.zeros(self.higher.n_in)
        m[: self.E] = feedback
        return m

    # ------------------------------------------------------------------ generation
    def initial_state(self, index=None, B: int | None = None, *, c0=None, pb=None, context=None):
        """The neutral state of both levels for B runs of the tasks ``index``.

        Parameters
        ----------
        index : int or array (B,)
            Task of each run (a one-hot task vector).
        B : int, optional
        c0 : None
        pb : ndarray (B, n_task), optional
            An explicit task vector instead of ``index`` (e.g. a blend of two tasks).
        context : None
        """
        if c0 is not None or context is not None:
            raise ValueError(
                "ExpertHierarchy starts from the neutral state: c0 and context "
                "must be None (choose the task with index or pb)"
            )
        if pb is not None:
            tv = check_finite_array("pb", pb, ndim=2, shape=(None, self.n_task))
        else:
            if index is None:
                raise ValueError("give the task: index (task numbers) or pb (task vectors)")
            idx = np.atleast_1d(np.asarray(index))
            if B is not None and idx.size == 1:
                idx = np.full(B, int(idx[0]))
            tv = self.task_vectors(idx)
        if B is not None and tv.shape[0] != B:
            raise ValueError(f"{tv.shape[0]} task vectors for B = {B}")
        B = tv.shape[0]
        arrays = {
            "u_low": np.zeros((B, self.E * self.lower.H), self.dtype),
            "u_high": np.repeat(self.higher.u0[None], B, axis=0).astype(self.dtype),
            "code": np.repeat(self.code0[None], B, axis=0),
            "task": tv.astype(float),
            "gates": np.full((B, self.E), 1.0 / self.E),
            "y": None,
        }
        return State(self, arrays, t=0)

    def step(self, x, state: State, *, mix=None):
        """One step of both levels: the higher level opens the gates, the experts predict.

        ``mix`` (scalar or per input dim) feeds the gated prediction back into the input (and
        so into the higher level's vision): ``mix`` 1 on the vision dims is the pantomime.
        """
        if not isinstance(state, State) or state.model is not self:
            raise ValueError("state must come from this ExpertHierarchy's initial_state()")
        beta = None if mix is None else self.lower._prep_mix(mix, "exact")
        if x is None:
            if state.y is None or beta is None or not np.all(beta == 1):
                raise ValueError("x is needed unless mix = 1 everywhere after the first step")
            x_used = np.array(state.y)
        else:
            x = check_finite_array("x", x, ndim=2, shape=(state.B, self.n_in), dtype=self.dtype)
            x_used = x if (beta is None or state.y is None) else (1 - beta) * x + beta * state.y
        h_in = np.concatenate([state.code, x_used[:, self.vision], state.task], axis=1)
        out, hs = self.higher.step(h_in, self.higher.initial_state(context=state.u_high))
        code = out[:, : self.E]
        # Eq. 7 with the predicted errors: top-down gating
        g = gates_from_errors(decode_errors(code), self.lower.sigma2)
        ls = self.lower.initial_state(context=state.u_low)
        y, ls = self.lower.step(x_used, ls, gates=g)
        arrays = dict(u_low=ls.u, u_high=hs.u, code=code, task=state.task, gates=g, y=y)
        new = State(self, arrays, t=state.t + 1)
        new._set("y_experts", ls.y_experts)
        new._set("x_used", x_used)
        return y.copy(), new

    def generate_in_mind(self, x0, steps: int, index=None, *, mix=1.0, inputs=None) -> dict:
        """Run both levels without a world: the prediction is fed back (``mix``) on every dim
        (motor and visual imagery); ``inputs`` (B, steps, n_in) for the dims not fed back."""
        x0 = check_finite_array("x0", x0, ndim=2, shape=(None, self.n_in))
        B = x0.shape[0]
        steps = check_int("steps", steps)
        state = self.initial_state(index, B)
        ys, gs = [], []
        for t in range(steps):
            xt = x0 if t == 0 else (inputs[:, t] if inputs is not None else np.zeros_like(x0))
            y, state = self.step(xt, state, mix=mix)
            ys.append(y)
            gs.append(state.gates)
        return {"y": np.stack(ys, 1), "gates": np.stack(gs, 1)}

    def unit_groups(self) -> dict:
        nl = self.E * self.lower.H
        groups = {f"lower.{k}": v for k, v in self.lower.unit_groups().items()}
        groups["lower"] = np.arange(nl)
        groups["higher"] = np.arange(nl, nl + self.higher.N)
        groups["all"] = np.arange(nl + self.higher.N)
        return groups

    def get_units(self, state: State, group, what: str = "a") -> np.ndarray:
        groups = self.unit_groups()
        idx = groups[group] if isinstance(group, str) else np.asarray(group, int)
        if isinstance(group, str) and group not in groups:
            raise ValueError(f"unknown unit group {group!r}: expected one of {sorted(groups)}")
        check_choice("what", what, ("a", "u"))
        u = np.concatenate([state.u_low, state.u_high], axis=1)
        v = u if what == "u" else np.tanh(u)
        return v[:, idx].copy()

    def closed_loop_map(self, task=0) -> ClosedLoop:
        """Both levels in closed loop (every sense imagined) for one task: a map on
        ``[u_low (E·H), u_high (n_higher)]``, with its analytic Jacobian.

        One step: the higher level's previous output (its error code) opens the gates, the
        experts' gated prediction is the imagined sensation; the higher level reads the code,
        the imagined vision and the task vector, the experts read the imagined sensation."""
        tv = self.task_vectors([task])[0] if np.ndim(task) == 0 else np.asarray(task, float)
        E, H, Nh = self.E, self.lower.H, self.higher.N
        nl = E * H
        low, high = self.lower, self.higher
        Wh, Wh_in, bh = high._weights()

        def step(x):
            x = np.asarray(x, float)
            ul, uh = x[:, :nl], x[:, nl:]
            ah = np.tanh(uh)
            code_prev = act.sigmoid(ah @ high.params["W_out"][:E].T + high.params["b_out"][:E])
            g_prev = gates_from_errors(decode_errors(code_prev), low.sigma2)
            u = ul.reshape(-1, E, H).transpose(1, 0, 2)
            yx = low._readout(np.tanh(u))
            y_prev = np.einsum("be,ebo->bo", g_prev, yx)
            h_in = np.concatenate(
                [code_prev, y_prev[:, self.vision], np.broadcast_to(tv, (x.shape[0], tv.size))], 1
            )
            uh_n = high.decay * uh + ah @ Wh.T + h_in @ Wh_in.T + bh
            W, W_in, b = low._weights()
            d = np.matmul(y_prev, np.swapaxes(W_in, 1, 2)) + b[:, None, :]
            un = (np.matmul(np.tanh(u), np.swapaxes(W, 1, 2)) + d) * low.inv_tau + low.decay * u
            return np.concatenate([un.transpose(1, 0, 2).reshape(-1, nl), uh_n], axis=1)

        W_out_l = low.params["W_out"]  # (E, n, H)
        Wo_h = high.params["W_out"][:E]  # (E, Nh)
        nv = self.vision.size
        log_eps = np.log(CODE_EPS)

        def jacobian(x):
            x = np.asarray(x, float)
            Bn = x.shape[0]
            ul, uh = x[:, :nl], x[:, nl:]
            ah = np.tanh(uh)
            fph = 1.0 - ah**2  # (B, Nh)
            code = act.sigmoid(ah @ Wo_h.T + high.params["b_out"][:E])  # (B, E)
            g = gates_from_errors(decode_errors(code), low.sigma2)
            u = ul.reshape(-1, E, H).transpose(1, 0, 2)  # (E, B, H)
            a = np.tanh(u)
            fpl = 1.0 - a**2
            yx = low._readout(a)  # (E, B, n)
            # d code / d u_high: σ'(·) W_out_h diag(f'), (B, E, Nh)
            dcode = (code * (1 - code))[..., None] * Wo_h[None] * fph[:, None, :]
            # the gates of the decoded code: s = −(exp(c log ε) − ε) / 2σ², g = softmax(s)
            ds_dc = -(log_eps * np.exp(code * log_eps)) / (2.0 * low.sigma2)  # (B, E)
            dg_ds = g[:, :, None] * (np.eye(E)[None] - g[:, None, :])  # (B, E, E): d g_i / d s_j
            dg = np.einsum("bij,bj,bjk->bik", dg_ds, ds_dc, dcode)  # (B, E, Nh)
            # d y / d u_high = Σ_e yx_e d g_e / d u_high, (B, n, Nh)
            dy_h = np.einsum("ebo,bek->bok", yx, dg)
            # d y / d u_low^j = g_j diag(yx_j (1 - yx_j)) W_out^j diag(f'_j), (B, n, E, H)
            dy_l = (
                g.T[:, :, None, None]
                * (yx * (1 - yx))[..., None]
                * W_out_l[:, None]
                * fpl[:, :, None, :]
            ).transpose(1, 2, 0, 3)
            J = np.zeros((Bn, nl + Nh, nl + Nh))
            # the experts' rows: W_in^e / τ d y + their own recurrence and leak
            Wl, Wl_in, _ = low._weights()
            Jl = np.einsum("ehn,bnjk->behjk", Wl_in * low.inv_tau, dy_l)
            for e in range(E):
                Jl[:, e, :, e, :] += Wl[e][None] * low.inv_tau * fpl[e][:, None, :]
                Jl[:, e, np.arange(H), e, np.arange(H)] += low.decay
            J[:, :nl, :nl] = Jl.reshape(Bn, nl, nl)
            J[:, :nl, nl:] = np.einsum("ehn,bnk->behk", Wl_in * low.inv_tau, dy_h).reshape(
                Bn, nl, Nh
            )
            # the higher level's rows: its inputs [code, vision of y, task]
            Wc, Wv = Wh_in[:, :E], Wh_in[:, E : E + nv]
            J[:, nl:, nl:] = (
                high.decay * np.eye(Nh)[None]
                + Wh[None] * fph[:, None, :]
                + np.einsum("he,bek->bhk", Wc, dcode)
                + np.einsum("hv,bvk->bhk", Wv, dy_h[:, self.vision])
            )
            J[:, nl:, :nl] = np.einsum("hv,bvjk->bhjk", Wv, dy_l[:, self.vision]).reshape(
                Bn, Nh, nl
            )
            return J

        groups = {"lower": np.arange(nl), "higher": np.arange(nl, nl + Nh)}

        def sample_state(n, rng):
            return rng.standard_normal((n, nl + Nh))

        return ClosedLoop(
            step=step,
            n=nl + Nh,
            groups=groups,
            jacobian=jacobian,
            sample_state=sample_state,
            names="potentials [u_lower; u_higher]",
        )

    # ------------------------------------------------------------------ checkpoints
    def to_checkpoint(self):
        la, lm = self.lower.to_checkpoint()
        ha, hm = self.higher.to_checkpoint()
        arrays = {f"lower.{k}": v for k, v in la.items()}
        arrays.update({f"higher.{k}": v for k, v in ha.items()})
        arrays["code0"] = self.code0.copy()
        meta = {
            "model_class": type(self).__name__,
            "config": {"n_task": self.n_task, "vision": self.vision.tolist()},
            "lower": lm,
            "higher": hm,
        }
        return arrays, meta

    @classmethod
    def from_checkpoint(cls, arrays, meta):
        cls.check_checkpoint_class(meta)
        for part in ("lower", "higher"):
            if part not in meta:
                raise ValueError(f"checkpoint of an ExpertHierarchy lacks the {part!r} level")
        la = {k[6:]: v for k, v in arrays.items() if k.startswith("lower.")}
        ha = {k[7:]: v for k, v in arrays.items() if k.startswith("higher.")}
        lower = GatedExperts.from_checkpoint(la, meta["lower"])
        higher = CTRNN.from_checkpoint(ha, meta["higher"])
        cfg = meta["config"]
        return cls(
            lower, n_task=cfg["n_task"], vision=cfg["vision"], code0=arrays["code0"], higher=higher
        )
