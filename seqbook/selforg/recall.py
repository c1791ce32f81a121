"""Recall from a :class:`~seqbook.selforg.network.SequenceMemory` as a closed loop (Sec. II-E).

At every step the sensed state is presented to the network; the neuron nearest to it (the
winner ``i*``, K = 1 at recall) sends activity through its lateral links, and the candidate
successor whose stored contexts best match the present contexts wins the output (Eq. 10):

    y_r = g(D_f,r) * g(D_v,r) * M[r, i*] * a_i*,      r* = argmax_r y_r.

The stored state ``w_{r*}^s`` is the command. A ``plant`` callable turns the command into the
next true state of the "environment" (an arm, say), a ``sense`` callable turns the true state
into what the network sees next (for example with sensor noise). The network knows no robot:
the experiment passes the arm's model in. Recall ends for a run when no neuron receives
activity (all ``y_r = 0``, the end of an open sequence); the plant then stays where it is.

Every run of a batch goes through the loop at once (one Python loop over time steps).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from seqbook._checks import check_choice, check_finite_array, check_integer, check_scalar
from seqbook.selforg.network import SequenceMemory, _as_index

WINDOWS = ("successor", "literal")
RECOGNISE = ("sensory", "context")


@dataclass
class Recall:
    """What one (batched) recall produced.

    Without a batch axis when ``start`` had shape (d,). ``T`` is the number of steps.

    Attributes
    ----------
    states : ndarray, shape (B, T + 1, d)
        True states of the plant (original units); ``states[:, 0]`` is the start.
    sensed : ndarray, shape (B, T + 1, d)
        What the network saw.
    commands : ndarray, shape (B, T, d)
        The network's outputs ``w_{r*}^s`` (the current state is repeated once a run ended).
    winner : ndarray of int, shape (B, T)
        The neuron ``i*`` that recognised the sensed state at each step, also at the step at
        which the run ended (-1 after it). Only working neurons that store an item recognise.
    output : ndarray of int, shape (B, T)
        The neuron ``r*`` whose stored state was sent (-1 once ended).
    ended : ndarray of int, shape (B,)
        The step at which the run ended (``T`` if it never did).
    tie : ndarray of bool, shape (B, T)
        True where two candidates storing different states got the same output ``y`` (the
        choice between them was arbitrary: an ambiguity that context did not resolve).
    runner_up : ndarray of int, shape (B, T)
        The candidate with the second-highest output (-1 if none or ended).
    y : ndarray, shape (B, T, 2)
        The outputs ``y`` of ``output`` and ``runner_up`` (Eq. 10).
    start_distance : ndarray, shape (B,)
        Distance (scaled units, on the searched components) from the start to the stored state
        of the neuron that recognised it: 0 when recall starts at a stored state; large when
        the start is far from everything the network holds (recall then continues from the
        nearest stored state, or ends at once if that has no successor).
    """

    states: np.ndarray
    sensed: np.ndarray
    commands: np.ndarray
    winner: np.ndarray
    output: np.ndarray
    ended: np.ndarray
    tie: np.ndarray
    runner_up: np.ndarray
    y: np.ndarray
    start_distance: np.ndarray

    def squeeze(self) -> Recall:
        """The same recall without the batch axis (for a batch of one)."""
        return Recall(*(getattr(self, k)[0] for k in self.__dataclass_fields__))


def _search_mask(net: SequenceMemory, search) -> np.ndarray:
    m = np.zeros(net.d, dtype=bool)
    m[_as_index(np.arange(net.d) if search is None else search, net.d, "search")] = True
    if not m.any():
        raise ValueError("search must select at least one component of the state")
    return m


def _distances(x: np.ndarray, W: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """||x_b - W_n|| over the columns ``cols``: x (B, n), W (N, n) → (B, N)."""
    if not cols.any():
        return np.zeros((x.shape[0], W.shape[0]))
    diff = x[:, None, cols] - W[None, :, cols]
    return np.sqrt(np.einsum("bnk,bnk->bn", diff, diff))


def recall(
    net: SequenceMemory,
    start: np.ndarray,
    n_steps: int,
    *,
    history: np.ndarray | None = None,
    c_f: np.ndarray | None = None,
    plant: Callable[[np.ndarray], np.ndarray] | None = None,
    sense: Callable[[np.ndarray], np.ndarray] | None = None,
    search=None,
    eps: float = np.inf,
    window: str = "successor",
    recognise: str = "sensory",
    context_radius: float = 0.1,
) -> Recall:
    """Recall the continuation of ``start`` in a closed loop.

    Parameters
    ----------
    net : SequenceMemory
        A trained network (disabled neurons take no part).
    start : ndarray, shape (d,) or (B, d)
        The triggering state(s), original units (sensed as given: add noise yourself if the
        first reading should be noisy).
    n_steps : int
        ``T``, the number of steps to run (a closed sequence cycles for ever).
    history : ndarray, shape (h, d) or (B, h, d), optional
        The states before ``start``, oldest first, ``h >= D``; they fill the delay line.
        Default: the time-varying context stored by the neuron that recognises ``start``
        (recall can begin at any stored state without knowing its past).
    c_f : ndarray, shape (d,) or (B, d), optional
        The fixed context (the sequence identifier); default: the one stored by the neuron
        that recognises ``start``. Ignored with ``fixed_context="none"``.
    plant : callable, optional
        ``plant(command) -> true state``, both (B, d) in original units; default: the command
        is reached exactly.
    sense : callable, optional
        ``sense(true state) -> sensed state``, (B, d) → (B, d); default: exact sensors.
    search : array_like of int or bool mask, optional
        Components of the state that take part in every distance (the projection ``P`` of
        Sec. II-G); default all. Searching on positions only and reading out the other
        components turns the memory into an (anticipative) inverse-kinematics map.
    eps : float
        Similarity radius of the choice function at recall (Eq. 2 with the stored
        responsibilities); default ``inf``: the nearest working neuron wins.
    window : {"successor", "literal"}
        Which delay-line window is compared with a candidate's stored context [recon].
        ``"successor"``: ``[s(t); ...; s(t-D+1)]``, the window the successor saw when it was
        stored; ``"literal"``: ``c_v(t) = [s(t-1); ...; s(t-D)]``.
    recognise : {"sensory", "context"}
        How the winner ``i*`` is found (``context_radius``, scaled units, only for
        ``"context"``). ``"sensory"`` (the paper's text): the smallest choice
        function, i.e. sensory distance only. ``"context"`` (our extension, not in the paper):
        the largest ``g(C_i) g(D_v,i)``, where ``D_v,i`` compares the present delay line
        ``c_v(t)`` with the neuron's own stored context, so that of several copies of a repeated
        state the one stored in the present context wins. It matters when the first winner of a
        repeated state has failed: its redundant copies are different neurons for each
        occurrence, and only the copy of the right occurrence links to the right successor.

    Returns
    -------
    Recall
    """
    if not isinstance(net, SequenceMemory):
        raise TypeError(f"net must be a SequenceMemory, got {type(net).__name__}")
    if net.lo is None or not net.stores.any():
        raise ValueError("net has learned nothing yet: call net.learn(...) first")
    n_steps = check_integer("n_steps", n_steps, minimum=1)
    check_choice("recognise", recognise, RECOGNISE)
    check_choice("window", window, WINDOWS)
    eps = check_scalar("eps", eps, minimum=0.0) if np.isfinite(eps) else _check_inf("eps", eps)
    context_radius = check_scalar("context_radius", context_radius, minimum=0.0)
    start = np.asarray(start, dtype=float) if not isinstance(start, str) else start
    x = check_finite_array("start", start, shape=(..., net.d))
    single = x.ndim == 1
    x = x[None] if single else x
    if x.ndim != 2:
        raise ValueError(f"start must have shape ({net.d},) or (B, {net.d}), got {x.shape}")
    B, d, D, T = x.shape[0], net.d, net.D, int(n_steps)
    P = _search_mask(net, search)
    P_v = np.tile(P[net.ctx], D)  # the same projection on every tap of the delay line
    n_c = len(net.ctx)
    W_s, W_f, W_v = net.W_s, net.W_f, net.W_v
    dead = ~net.alive
    # only working neurons that store an item recognise (the others hold random weights)
    blind = dead | ~net.stores
    if np.all(dead):
        raise RuntimeError("every neuron is disabled")

    def winners_of(z, hist=None):
        D_s = _distances(z, W_s, P)  # Eq. (15): distance on the projected components
        C = np.where(D_s <= eps, D_s, net.f[None] * D_s)  # Eq. (2) at recall
        C[:, blind] = np.inf
        if hist is None or recognise == "sensory" or D == 0:
            return np.argmin(C, axis=1)
        # our extension: of the neurons (about) as near as the nearest, the one whose own
        # stored context matches the present delay line c_v(t)
        near = np.isfinite(C) & (C <= C.min(axis=1, keepdims=True) + context_radius)
        D_own = _distances(hist.reshape(len(z), D * n_c), W_v, P_v)
        return np.argmin(np.where(near, D_own, np.inf), axis=1)

    states = np.empty((B, T + 1, d))
    sensed = np.empty((B, T + 1, d))
    commands = np.empty((B, T, d))
    winner = np.full((B, T), -1)
    output = np.full((B, T), -1)
    tie = np.zeros((B, T), dtype=bool)
    runner_up = np.full((B, T), -1)
    y_top = np.zeros((B, T, 2))
    ended = np.full(B, T)
    states[:, 0] = x
    sensed[:, 0] = x
    z = net.scale(x)
    i0 = winners_of(z)
    nobody = np.all(blind)  # every neuron that stores something is disabled
    start_distance = np.full(B, np.inf) if nobody else np.linalg.norm((z - W_s[i0]) * P, axis=1)
    # the delay line, most recent first: hist[:, k] = s(t-1-k) on the context components
    if history is None:
        hist = W_v[i0].reshape(B, D, n_c).copy()
    else:
        h = np.asarray(history, dtype=float)
        h = np.broadcast_to(h, (B,) + h.shape) if h.ndim == 2 else h
        if h.ndim != 3 or h.shape[0] != B or h.shape[2] != d or h.shape[1] < D:
            raise ValueError(
                f"history must have shape (h, {d}) or ({B}, h, {d}) with h >= depth = {D}, "
                f"got {np.shape(history)}"
            )
        hist = net.scale(h[:, h.shape[1] - D :][:, ::-1])[:, :, net.ctx]
    if net.d_f == 0:
        cf = np.zeros((B, 0))
    elif c_f is None:
        cf = W_f[i0].copy()
    else:
        cf_in = check_finite_array("c_f", c_f, shape=(..., d))
        if cf_in.ndim not in (1, 2) or (cf_in.ndim == 2 and cf_in.shape[0] not in (1, B)):
            raise ValueError(
                f"c_f must have shape ({d},) or ({B}, {d}) (one fixed context per run), "
                f"got {cf_in.shape}"
            )
        cf = np.broadcast_to(net.scale(cf_in), (B, d)).copy()
    # Eq. (10), first factor: the fixed context does not change during recall
    g_f = net.g(_distances(cf, W_f, P)) if net.d_f else np.ones((B, net.N))
    done = np.zeros(B, dtype=bool)
    rows = np.arange(B)
    a_star = net.a_max
    for t in range(T):
        i_star = winners_of(z, hist)
        was_done = done.copy()
        if window == "successor":
            win = np.concatenate([z[:, None, net.ctx], hist[:, : D - 1]], axis=1)
        else:
            win = hist
        g_v = net.g(_distances(win.reshape(B, D * n_c), W_v, P_v)) if D else 1.0
        # Eq. (10): y_r = g(D_f,r) g(D_v,r) M[r, i*] a_i*
        y = g_f * g_v * net.M[:, i_star].T * a_star
        y[:, dead] = 0.0
        if nobody:
            y[:] = 0.0
        r_star = np.argmax(y, axis=1)
        y_best = y[rows, r_star]
        done |= y_best <= 0.0
        ended = np.where(done & (ended == T), t, ended)
        if net.N > 1:
            y2 = y.copy()
            y2[rows, r_star] = -np.inf
            r2 = np.argmax(y2, axis=1)
            same = np.linalg.norm(W_s[r2] - W_s[r_star], axis=1) <= net.eps
            tie[:, t] = (~done) & (y2[rows, r2] >= y_best * (1 - 1e-9)) & ~same
            has2 = (~done) & (y2[rows, r2] > 0)
            runner_up[:, t] = np.where(has2, r2, -1)
            y_top[:, t, 1] = np.where(has2, y2[rows, r2], 0.0)
        y_top[:, t, 0] = np.where(done, 0.0, y_best)
        winner[:, t] = np.where(was_done | nobody, -1, i_star)
        output[:, t] = np.where(done, -1, r_star)
        cmd = np.where(done[:, None], states[:, t], net.unscale(W_s[r_star]))
        commands[:, t] = cmd
        true = plant(cmd) if plant is not None else cmd
        true = np.where(done[:, None], states[:, t], true)
        seen = sense(true) if sense is not None else true
        seen = np.where(done[:, None], sensed[:, t], seen)
        states[:, t + 1] = true
        sensed[:, t + 1] = seen
        if D:
            hist = np.concatenate([z[:, None, net.ctx], hist[:, :-1]], axis=1)
        z = net.scale(seen)
    out = Recall(
        states=states,
        sensed=sensed,
        commands=commands,
        winner=winner,
        output=output,
        ended=ended,
        tie=tie,
        runner_up=runner_up,
        y=y_top,
        start_distance=start_distance,
    )
    return out.squeeze() if single else out


def _check_inf(name: str, value) -> float:
    if value == np.inf:
        return np.inf
    raise ValueError(f"{name} must be a number >= 0 or inf, got {value!r}")


def lookup(net: SequenceMemory, query: np.ndarray, search) -> np.ndarray:
    """Open-loop mapping: the stored state of the neuron nearest to ``query`` on ``search``.

    With ``search`` the position components, the other components of the result are the joint
    angles and torques stored for the nearest stored position (an inverse-kinematics table).

    Parameters
    ----------
    query : ndarray, shape (d,) or (B, d)
        Only the ``search`` components are read.

    Returns
    -------
    ndarray, shape like ``query``
        The full stored states (original units).
    """
    q = np.asarray(query, dtype=float)
    single = q.ndim == 1
    q = q[None] if single else q
    if q.ndim != 2 or q.shape[1] != net.d:
        raise ValueError(f"query must have shape ({net.d},) or (B, {net.d}), got {np.shape(query)}")
    P = _search_mask(net, search)
    if not np.all(np.isfinite(q[:, P])):
        raise ValueError("query contains NaN or inf in the searched components")
    D_s = _distances(net.scale(q), net.W_s, P)
    D_s[:, ~net.alive | ~net.stores] = np.inf  # only working neurons that store something
    if not np.isfinite(D_s).any():
        raise ValueError("no working neuron stores anything: learn first, or enable neurons")
    out = net.unscale(net.W_s[np.argmin(D_s, axis=1)])
    return out[0] if single else out


def continuation(seq: np.ndarray, t0: int, n_steps: int, closed: bool) -> np.ndarray:
    """The states that should follow item ``t0`` of ``seq`` for ``n_steps`` steps.

    An open sequence stays at its last item after its end; a closed one (last item = first)
    cycles. Shape (n_steps, d).
    """
    seq = np.asarray(seq)
    L = len(seq)
    k = t0 + 1 + np.arange(n_steps)
    idx = k % (L - 1) if closed else np.minimum(k, L - 1)
    return seq[idx]


def trajectory_mse(recalled: np.ndarray, desired: np.ndarray) -> np.ndarray:
    """``MSE = (1/T) sum_t ||p_hat(t) - p(t)||^2`` (Sec. III), over the last axes.

    recalled : (..., T, k), desired : (T, k) → (...,)
    """
    r, dsr = np.asarray(recalled, dtype=float), np.asarray(desired, dtype=float)
    if r.shape[-2:] != dsr.shape:
        raise ValueError(
            f"recalled (..., T, k) must end in desired's shape {dsr.shape}, got {r.shape}"
        )
    return np.mean(np.sum((r - dsr) ** 2, axis=-1), axis=-1)
