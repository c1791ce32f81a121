"""The teaching path: CTRNN and Jordan CTRNN, forward pass and BPTT, one equation at a time.

The engines of :class:`seqbook.nn.CTRNN` and :class:`seqbook.nn.JordanCTRNN` are written for
speed (work arrays, stacked products, merged loops). This module computes *the same numbers* the
plain way, so that a reader can follow every line to an equation: each forward step is a small
function, and its backward step sits right below it (in the manner of micrograd). The tests check
that both give the same loss and gradients to 1e-12, and that these functions agree with finite
differences — an oracle that knows nothing of either.

Shapes: every array carries the batch of sequences first, ``(B, ·)`` per step; the only Python
loop is the one over time. Nothing here is used in training: it is for reading and checking.

CTRNN (Tani 2014, Eq. 3, Euler with Δt = 1; chapter 03)::

    x~_t = (1 - β) x_t + β y_{t-1}                          (closed-loop mix, t > 0)
    u_t  = (1 - 1/τ) u_{t-1} + (W f(u_{t-1}) + W_in x~_t + b) / τ
    y_t  = g(W_out f(u_t) + b_out)
    E    = mean over counted entries of (y_t - y*_t)²

BPTT (Tani 2014, Eq. 6-8), with δ_t = ∂E/∂u_t::

    δ_t = (1 - 1/τ) δ_{t+1} + f'(u_t) [W^T (δ_{t+1}/τ) + W_out^T ∂E/∂z_t]

Jordan CTRNN (Tani, Nishimoto & Paine 2008, §3.1, Eq. 2-3; chapter 05)::

    s_t     = (1 - β) x_t + β a_Bx(t)                       (sensory input to the hidden layer)
    h_t     = σ(W_H [s_t; a_Bc(t)] + b_H)
    a_U(t)  = σ(W_U h_t + b_U)
    u_B(t+1) = u_B(t) - u_B(t)/τ + (a_U(t) - 0.5)/(α τ),   a_B(t+1) = σ(u_B(t+1))
    y_t     = a_Bx(t+1)        (the prediction of the sensation at t + 1)

Public functions
----------------
``ctrnn_loss_and_grad(model, batch, mix=0.0)``, ``ctrnn_forward(model, inputs, u_init, mix=0.0)``,
``jordan_loss_and_grad(model, batch, mix=0.0)``, and the step pairs they are made of.

Example
-------
The plain path gives the engine's loss and gradients:

>>> import numpy as np
>>> import seqbook.nn as nn
>>> from seqbook.nn import reference as ref
>>> net = nn.CTRNN(2, 5, 2, tau=2.0, n_seq=2, c0_units=[0], rng=np.random.default_rng(0))
>>> batch = nn.next_step_batch(np.random.default_rng(1).uniform(-0.5, 0.5, size=(2, 8, 2)))
>>> loss, grads = net.loss_and_grad(batch, mix=0.5)
>>> r_loss, r_grads = ref.ctrnn_loss_and_grad(net, batch, mix=0.5)
>>> bool(abs(loss - r_loss) < 1e-12), sorted(r_grads) == sorted(grads)
(True, True)
>>> max(float(np.max(np.abs(grads[k] - r_grads[k]))) for k in grads) < 1e-12
True
"""

from __future__ import annotations

import numpy as np

# ------------------------------------------------------------------------------- activations


def sigmoid(u: np.ndarray) -> np.ndarray:
    """σ(u) = 1 / (1 + e^{-u})."""
    return 1.0 / (1.0 + np.exp(-u))


def sigmoid_prime(a: np.ndarray) -> np.ndarray:
    """σ'(u) written with a = σ(u): a (1 - a)."""
    return a * (1.0 - a)


def tanh_prime(a: np.ndarray) -> np.ndarray:
    """tanh'(u) written with a = tanh(u): 1 - a²."""
    return 1.0 - a * a


ACTIVATIONS = {"tanh": (np.tanh, tanh_prime), "sigmoid": (sigmoid, sigmoid_prime)}
READOUTS = {
    "linear": (lambda z: z, lambda y: np.ones_like(y)),
    "sigmoid": (sigmoid, sigmoid_prime),
}


# ------------------------------------------------------------------------------- the loss


def loss_weight(batch, n_out: int) -> np.ndarray:
    """The weight of every entry of the loss, shape (T, B, n_out): the batch's 0/1 ``mask``
    times its ``weights`` (per step, or per step and dimension), time axis first."""
    w = np.asarray(batch.mask, dtype=np.float64)[:, :, None] * np.ones(n_out)
    extra = getattr(batch, "weights", None)
    if extra is not None:
        extra = np.asarray(extra, dtype=np.float64)
        w = w * (extra[:, :, None] if extra.ndim == 2 else extra)
    return np.swapaxes(w, 0, 1)


def mse(y: np.ndarray, target: np.ndarray, w: np.ndarray) -> tuple[float, np.ndarray]:
    """Weighted mean squared error, and ∂E/∂y.

    ``y, target, w`` (T, B, n); ``w`` from :func:`loss_weight`. E = Σ w (y - y*)² / Σ w.
    """
    count = w.sum()
    if count == 0:
        return 0.0, np.zeros_like(y)
    err = y - target
    return float(np.sum(w * err**2) / count), 2.0 * w * err / count


# ------------------------------------------------------------------------------- CTRNN steps


def mixed_input(x: np.ndarray, y_prev: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """The input the network sees: x~ = (1 - β) x + β y_prev (β = 0 open loop, 1 closed loop)."""
    return (1.0 - beta) * x + beta * y_prev


def mixed_input_backward(dx_mixed: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """∂E/∂y_prev from ∂E/∂x~: the fed-back prediction receives β of the input's error."""
    return beta * dx_mixed


def euler_step(p: dict, tau: np.ndarray, f, u_prev: np.ndarray, x: np.ndarray) -> np.ndarray:
    """One Euler step of the leaky units (Tani 2014, Eq. 3 with Δt = 1).

    u_t = (1 - 1/τ) u_{t-1} + (W f(u_{t-1}) + W_in x_t + b) / τ
    """
    a_prev = f(u_prev)
    bracket = a_prev @ p["W"].T + x @ p["W_in"].T + p["b"]
    return (1.0 - 1.0 / tau) * u_prev + bracket / tau


def euler_step_backward(
    p: dict, tau: np.ndarray, f, fprime, u_prev: np.ndarray, x: np.ndarray, du: np.ndarray,
    grads: dict,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Backward of :func:`euler_step`: ``du`` = ∂E/∂u_t (B, N) → (∂E/∂u_{t-1}, ∂E/∂x_t).

    Adds this step's share to ``grads["W"]``, ``["W_in"]``, ``["b"]`` (Tani 2014, Eq. 6: each
    weight gets the error of the receiving unit times 1/τ of that unit).
    """
    a_prev = f(u_prev)
    g = du / tau  # the error of the bracket (W a + W_in x + b)
    grads["W"] += g.T @ a_prev
    grads["W_in"] += g.T @ x
    grads["b"] += g.sum(axis=0)
    # Tani 2014, Eq. 7: the unit's own leak, plus the recurrent path through W and f'
    du_prev = (1.0 - 1.0 / tau) * du + (g @ p["W"]) * fprime(a_prev)
    dx = g @ p["W_in"]
    return du_prev, dx


def readout(p: dict, f, g, u: np.ndarray) -> np.ndarray:
    """y_t = g(W_out f(u_t) + b_out)."""
    return g(f(u) @ p["W_out"].T + p["b_out"])


def readout_backward(
    p: dict, f, fprime, gprime, u: np.ndarray, y: np.ndarray, dy: np.ndarray, grads: dict
) -> np.ndarray:
    """Backward of :func:`readout`: ``dy`` = ∂E/∂y_t → ∂E/∂u_t through the output at t."""
    a = f(u)
    dz = dy * gprime(y)
    grads["W_out"] += dz.T @ a
    grads["b_out"] += dz.sum(axis=0)
    return (dz @ p["W_out"]) * fprime(a)


# ------------------------------------------------------------------------------- CTRNN passes


def _ctrnn_parts(model):
    if model.readout_kind not in READOUTS:
        raise ValueError(
            f"the reference CTRNN covers the readouts {sorted(READOUTS)} (MSE), got "
            f"{model.readout_kind!r}"
        )
    p = {k: np.array(v, dtype=np.float64) for k, v in model.params.items()}
    if model.W_mask is not None:
        p["W"] = p["W"] * model.W_mask
    if model.W_in_mask is not None:
        p["W_in"] = p["W_in"] * model.W_in_mask
    f, fprime = ACTIVATIONS[model.activation]
    g, gprime = READOUTS[model.readout_kind]
    return p, np.asarray(model.tau, dtype=np.float64), f, fprime, g, gprime


def _beta(mix, n_in: int) -> np.ndarray:
    beta = np.broadcast_to(np.asarray(mix, dtype=np.float64), (n_in,))
    if np.any(beta < 0) or np.any(beta > 1):
        raise ValueError(f"mix must lie in [0, 1], got {mix!r}")
    return beta


def ctrnn_forward(model, inputs: np.ndarray, u_init: np.ndarray, mix=0.0) -> dict:
    """The CTRNN's forward pass, step by step.

    Parameters
    ----------
    model : seqbook.nn.CTRNN
        Only its parameters and settings are read.
    inputs : ndarray, shape (B, T, n_in)
    u_init : ndarray, shape (B, N)
        The potentials u_{-1} before the first step.
    mix : float or ndarray (n_in,)
        β of the closed-loop mix.

    Returns
    -------
    dict
        ``"u"`` (B, T, N), ``"y"`` (B, T, n_out), ``"x"`` (B, T, n_in): the inputs seen.
    """
    p, tau, f, _, g, _ = _ctrnn_parts(model)
    beta = _beta(mix, model.n_in)
    X = np.asarray(inputs, dtype=np.float64)
    u = np.asarray(u_init, dtype=np.float64)
    U, Y, Xs = [], [], []
    for t in range(X.shape[1]):
        x = X[:, t] if t == 0 else mixed_input(X[:, t], Y[-1], beta)
        u = euler_step(p, tau, f, u, x)
        U.append(u)
        Y.append(readout(p, f, g, u))
        Xs.append(x)
    stack = lambda v: np.stack(v, axis=1)  # noqa: E731
    return {"u": stack(U), "y": stack(Y), "x": stack(Xs)}


def ctrnn_loss_and_grad(model, batch, mix=0.0) -> tuple[float, dict[str, np.ndarray]]:
    """Loss and BPTT gradient of a CTRNN on a batch, the plain way.

    Equals ``model.loss_and_grad(batch, mix=mix)`` (the exact gradient through the fed-back
    prediction); the keys of the gradient are those of ``model.params``.
    """
    p, tau, f, fprime, g, gprime = _ctrnn_parts(model)
    beta = _beta(mix, model.n_in)
    index = np.arange(batch.B) if batch.index is None else np.asarray(batch.index)
    u_init = np.array(model.initial_state(index), dtype=np.float64)  # u_{-1}: u0, c0 on its units
    X = np.asarray(batch.inputs, dtype=np.float64)
    T = X.shape[1]

    # forward: keep what each backward step needs
    U_prev, Xs, U, Y = [], [], [], []
    u = u_init
    for t in range(T):
        x = X[:, t] if t == 0 else mixed_input(X[:, t], Y[-1], beta)
        U_prev.append(u)
        Xs.append(x)
        u = euler_step(p, tau, f, u, x)
        U.append(u)
        Y.append(readout(p, f, g, u))

    # the loss, with the time axis first as in the engine
    Yt = np.stack(Y)  # (T, B, n_out)
    loss, dY = mse(Yt, np.swapaxes(batch.targets, 0, 1), loss_weight(batch, model.n_out))

    # backward: from the last step to the first
    grads = {k: np.zeros_like(v) for k, v in p.items()}
    du_next = np.zeros_like(u_init)  # ∂E/∂u_t through the steps after t
    dy_fed_back = np.zeros_like(Y[0])  # ∂E/∂y_t through the input of step t + 1
    for t in range(T - 1, -1, -1):
        dy = dY[t] + dy_fed_back
        du = du_next + readout_backward(p, f, fprime, gprime, U[t], Y[t], dy, grads)
        du_next, dx = euler_step_backward(p, tau, f, fprime, U_prev[t], Xs[t], du, grads)
        dy_fed_back = mixed_input_backward(dx, beta) if t > 0 else 0.0
    # Tani 2014, Eq. 8: du_next is now ∂E/∂u_{-1}; its learned entries are the gradient of c0
    if model.W_mask is not None:
        grads["W"] *= model.W_mask
    if model.W_in_mask is not None:
        grads["W_in"] *= model.W_in_mask
    if "c0" in p:
        grads["c0"] = np.zeros_like(p["c0"])
        np.add.at(grads["c0"], index, du_next[:, model.c0_units])
    return loss, grads


# ------------------------------------------------------------------------------- Jordan steps


def hidden_layer(p: dict, s: np.ndarray, a_context: np.ndarray) -> np.ndarray:
    """h_t = σ(W_H [s_t; a_Bc(t)] + b_H) (Tani et al. 2008, §3.1)."""
    return sigmoid(np.concatenate([s, a_context], axis=1) @ p["W_H"].T + p["b_H"])


def hidden_layer_backward(
    p: dict, s: np.ndarray, a_context: np.ndarray, h: np.ndarray, dh: np.ndarray, grads: dict
) -> tuple[np.ndarray, np.ndarray]:
    """Backward of :func:`hidden_layer`: ∂E/∂h_t → (∂E/∂s_t, ∂E/∂a_Bc(t))."""
    dz = dh * sigmoid_prime(h)
    inp = np.concatenate([s, a_context], axis=1)
    grads["W_H"] += dz.T @ inp
    grads["b_H"] += dz.sum(axis=0)
    d_inp = dz @ p["W_H"]
    n_x = s.shape[1]
    return d_inp[:, :n_x], d_inp[:, n_x:]


def upper_layer(p: dict, h: np.ndarray) -> np.ndarray:
    """a_U(t) = σ(W_U h_t + b_U)."""
    return sigmoid(h @ p["W_U"].T + p["b_U"])


def upper_layer_backward(
    p: dict, h: np.ndarray, a_upper: np.ndarray, da_upper: np.ndarray, grads: dict
) -> np.ndarray:
    """Backward of :func:`upper_layer`: ∂E/∂a_U(t) → ∂E/∂h_t."""
    dz = da_upper * sigmoid_prime(a_upper)
    grads["W_U"] += dz.T @ h
    grads["b_U"] += dz.sum(axis=0)
    return dz @ p["W_U"]


def bottom_integration(
    u_bottom: np.ndarray, a_upper: np.ndarray, tau: np.ndarray, alpha: float
) -> np.ndarray:
    """Tani et al. 2008, Eq. 2: u_B(t+1) = u_B(t) - u_B(t)/τ + (a_U(t) - 0.5)/(α τ)."""
    return u_bottom - u_bottom / tau + (a_upper - 0.5) / (alpha * tau)


def bottom_integration_backward(
    du_next: np.ndarray, tau: np.ndarray, alpha: float
) -> tuple[np.ndarray, np.ndarray]:
    """Backward of :func:`bottom_integration`: ∂E/∂u_B(t+1) → (∂E/∂u_B(t), ∂E/∂a_U(t))."""
    return (1.0 - 1.0 / tau) * du_next, du_next / (alpha * tau)


# ------------------------------------------------------------------------------- Jordan pass


def jordan_loss_and_grad(model, batch, mix=0.0) -> tuple[float, dict[str, np.ndarray]]:
    """Loss and BPTT gradient of a :class:`seqbook.nn.JordanCTRNN`, the plain way.

    Equals ``model.loss_and_grad(batch, mix=mix)``. The state at step 0 is the first sensation
    and the initial context: ``u_Bx(0) = logit(x_0)``, ``u_Bc(0)`` = the learned ``c0`` on the
    adapted units and 0 (activation 0.5) on the others.
    """
    if getattr(model, "n_pb", 0) or not getattr(model, "integrate", True):
        raise ValueError("the reference Jordan network is the integrating JordanCTRNN (no PB)")
    p = {k: np.array(v, dtype=np.float64) for k, v in model.params.items()}
    tau, alpha, n_x = np.asarray(model.tau, np.float64), model.alpha, model.n_x
    beta = _beta(mix, n_x)
    index = np.arange(batch.B) if batch.index is None else np.asarray(batch.index)
    X = np.asarray(batch.inputs, dtype=np.float64)
    B, T, _ = X.shape
    u_context0 = np.zeros((B, model.n_c))
    if "c0" in p:
        u_context0[:, model.c0_units] = p["c0"][index]
    u = np.concatenate([np.log(X[:, 0] / (1.0 - X[:, 0])), u_context0], axis=1)  # logit(x_0)

    # forward
    A_B, S, H, A_U, A_next = [], [], [], [], []
    for t in range(T):
        a_b = sigmoid(u)  # Eq. 3: a_B(t) = σ(u_B(t))
        s = mixed_input(X[:, t], a_b[:, :n_x], beta)  # β = 0: the sensation itself
        h = hidden_layer(p, s, a_b[:, n_x:])
        a_u = upper_layer(p, h)
        u = bottom_integration(u, a_u, tau, alpha)
        A_B.append(a_b)
        S.append(s)
        H.append(h)
        A_U.append(a_u)
        A_next.append(sigmoid(u))  # a_B(t+1); its sensory part is the prediction y_t
    Y = [a[:, :n_x] for a in A_next]

    loss, dY = mse(np.stack(Y), np.swapaxes(batch.targets, 0, 1), loss_weight(batch, n_x))

    # backward
    grads = {k: np.zeros_like(v) for k, v in p.items()}
    du = np.zeros_like(u)  # ∂E/∂u_B(t+1) through the steps after t
    for t in range(T - 1, -1, -1):
        # the loss at t reads y_t = a_Bx(t+1) = σ(u_Bx(t+1))
        du[:, :n_x] += dY[t] * sigmoid_prime(A_next[t][:, :n_x])
        du_b, da_u = bottom_integration_backward(du, tau, alpha)
        dh = upper_layer_backward(p, H[t], A_U[t], da_u, grads)
        ds, da_context = hidden_layer_backward(p, S[t], A_B[t][:, n_x:], H[t], dh, grads)
        da_b = np.concatenate([mixed_input_backward(ds, beta), da_context], axis=1)
        du = du_b + da_b * sigmoid_prime(A_B[t])  # a_B(t) = σ(u_B(t))
    if "c0" in p:
        grads["c0"] = np.zeros_like(p["c0"])
        np.add.at(grads["c0"], index, du[:, n_x:][:, model.c0_units])
    return loss, grads


__all__ = [
    "ctrnn_forward",
    "ctrnn_loss_and_grad",
    "jordan_loss_and_grad",
    "euler_step",
    "euler_step_backward",
    "readout",
    "readout_backward",
    "mixed_input",
    "mixed_input_backward",
    "hidden_layer",
    "hidden_layer_backward",
    "upper_layer",
    "upper_layer_backward",
    "bottom_integration",
    "bottom_integration_backward",
    "mse",
    "sigmoid",
]
