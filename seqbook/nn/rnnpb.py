"""RNN with parametric bias (Tani & Ito 2003; Tani 2014, §II-A and §III-A-B).

A Jordan-type network (see :mod:`seqbook.nn._jordan`) whose hidden layer also receives a
parametric-bias vector ``pb = σ(ρ)``, one per training sequence, learned with the weights by BPTT.
By default the context is discrete (``a_Bc(t+1) = a_Uc(t)``, ``integrate=False``) and starts
neutral (0.5); pass ``tau``/``integrate=True`` for the leaky bottom layer of the 2008 CTRNN.

Recognition (:meth:`RNNPB.regress_pb`) updates ρ from the prediction error with the weights
frozen. :class:`OnlinePBRegressor` does it online over a sliding window of the recent past
(Tani 2014: 50 forward/backward passes over the last 30 steps at every step). Two RNNPBs can be
bound through their PB (Sugita & Tani 2005; Tani 2014, §III-B): ``regress_pb(..., pb_target=p_other,
k_b=...)`` and :meth:`RNNPB.bind_pb` apply ``Δρ = -ε ∂E/∂ρ + k_b (p_other - p)``.

Training two bound modules (one optimiser step each, then the mutual pull; :func:`fit_bound`
is this loop)::

    for epoch in range(epochs):
        for net, opt in ((lang, opt_l), (beh, opt_b)):
            loss, g = net.loss_and_grad(batch_of[net])
            opt.step(net.params, g)
        p_l, p_b = lang.pb.copy(), beh.pb.copy()
        lang.bind_pb(p_b, k_b)          # Δρ_L += k_b (p_B - p_L)
        beh.bind_pb(p_l, k_b)           # Δρ_B += k_b (p_L - p_B)

(sequences that are trained unbound are simply left out of ``bind_pb``'s ``index``).

Parameters (``model.params``)
-----------------------------
``W_H`` (n_hidden, n_x + n_context + n_pb), ``b_H``, ``W_U`` (n_x + n_context, n_hidden), ``b_U``,
``rho`` (n_seq, n_pb); ``c0`` (n_seq, len(c0_units)) only if ``c0_units`` is given.

Example
-------
>>> import numpy as np
>>> net = RNNPB(2, 8, 4, 2, n_seq=3, rng=np.random.default_rng(0))
>>> net.pb.shape                                       # σ(ρ): 0.5 before training
(3, 2)
>>> obs = np.random.default_rng(1).uniform(0.2, 0.8, size=(1, 10, 2))
>>> pb, history, path = net.regress_pb(obs, iterations=20, lr=0.5, return_path=True)
>>> pb.shape, path.shape, bool(history[-1] <= history[0])
((1, 2), (21, 1, 2), True)
"""

from __future__ import annotations

from collections import deque

import numpy as np
from scipy.special import expit

from seqbook._checks import check_generator
from seqbook.nn._checks import check_finite_array, check_int
from seqbook.nn._jordan import JordanNet
from seqbook.nn.batch import Batch
from seqbook.nn.closed_loop import ClosedLoop
from seqbook.nn.optim import make_optimizer
from seqbook.nn.state import State
from seqbook.nn.train import _update

__all__ = ["RNNPB", "OnlinePBRegressor", "fit_bound"]


class RNNPB(JordanNet):
    """Jordan-type RNN with parametric bias.

    Parameters
    ----------
    n_x : int
        Input/output units (ball play: 11), values in (0, 1).
    n_hidden : int
        Hidden units (ball play: 50).
    n_context : int
        Context units (ball play: 70).
    n_pb : int
        PB units (ball play: 2).
    n_seq : int
        Training sequences (rows of ``rho``).
    integrate : bool
        Leaky bottom layer (Eq. 2 of Tani et al. 2008) instead of the discrete copy.
    tau, alpha : see :class:`JordanCTRNN` (used only with ``integrate=True``).
    c0_units : optional
        Context units with a learned initial state (default none: neutral 0.5).
    weight_scale : float
    dtype : float32 or float64
    rng : numpy.random.Generator, optional
    W_H_mask, W_U_mask : 0/1 arrays, optional
        Connectivity of ``W_H`` (n_hidden, n_x + n_context + n_pb) and ``W_U`` (see
        :meth:`lesioned`).
    """

    def __init__(
        self,
        n_x: int,
        n_hidden: int,
        n_context: int,
        n_pb: int,
        n_seq: int = 1,
        integrate: bool = False,
        tau=1.0,
        alpha: float = 1.0,
        c0_units=None,
        weight_scale: float = 1.0,
        dtype=np.float64,
        rng: np.random.Generator | None = None,
        W_H_mask=None,
        W_U_mask=None,
    ):
        check_int("n_pb", n_pb, 1)
        super().__init__(
            n_x=n_x,
            n_hidden=n_hidden,
            n_context=n_context,
            n_pb=n_pb,
            integrate=integrate,
            tau=tau,
            alpha=alpha,
            n_seq=n_seq,
            c0_units=c0_units,
            weight_scale=weight_scale,
            dtype=dtype,
            rng=rng,
            W_H_mask=W_H_mask,
            W_U_mask=W_U_mask,
        )
        self.config = dict(self._cfg, integrate=self.integrate)

    @property
    def pb(self) -> np.ndarray:
        """The learned PB values ``σ(ρ)``, shape (n_seq, n_pb)."""
        return expit(self.params["rho"])

    def regress_pb(
        self,
        observed,
        mask=None,
        iterations: int = 200,
        lr: float = 0.1,
        closed_loop: bool = False,
        optimizer: str = "sgd",
        momentum: float = 0.0,
        pb_target=None,
        k_b: float = 0.0,
        rho_init=None,
        index=None,
        *,
        return_path: bool = False,
    ):
        """Recognition by PB regression: fit ρ of each observed sequence, weights frozen.

        Each iteration: ``Δρ = -lr ∂E/∂ρ (+ m Δρ_prev) + k_b (pb_target - σ(ρ))`` (with
        ``optimizer="adam"`` the first term is an Adam step).

        Parameters
        ----------
        observed : Batch or ndarray (B, T, n_x)
            Observed sequences (an array gives the next-step batch ``s[:-1] -> s[1:]``).
        mask : ndarray (n_x,) or (B, T), optional
            Observed dims (1 = counts) or counted steps. With a dims mask and
            ``closed_loop=False`` the unobserved dims are fed from the own prediction.
        iterations : int
        lr : float
            ε.
        closed_loop : bool
        optimizer : "sgd" or "adam"
        momentum : float
            For "sgd".
        pb_target : ndarray (n_pb,) or (B, n_pb), optional
            The other module's PB to be pulled toward (binding).
        k_b : float
            Binding strength (0 = no binding).
        rho_init : ndarray (B, n_pb), optional
            Start (default 0, PB = 0.5).
        index : array (B,), optional
            Learned initial context to use (only if the model has ``c0``).
        return_path : bool
            Also return the search path.

        Returns
        -------
        pb : ndarray (B, n_pb)
        history : ndarray (iterations,)
            Loss before each update.
        path : ndarray (iterations + 1, B, n_pb)
            Only with ``return_path=True``: the PB before each update and after the last
            (``path[i]`` gave ``history[i]``; ``path[-1]`` is the result).
        """
        opt = make_optimizer(
            optimizer, lr, **({"momentum": momentum} if optimizer == "sgd" else {})
        )
        pull = self._pull(pb_target, k_b)

        def update(variables, grads):
            opt.step(variables, grads)
            if pull is not None:
                # binding (Sugita & Tani 2005): Δρ += k_b (pb_target - σ(ρ))
                variables["rho"] += pull(expit(variables["rho"]))

        iterations = check_int("iterations", iterations)
        problem = self._recognition_problem(observed, mask, closed_loop)
        B = problem["B"]
        rho = (
            np.zeros((B, self.n_pb), self.dtype)
            if rho_init is None
            else check_finite_array("rho_init", rho_init, ndim=2, shape=(B, self.n_pb))
        ).astype(self.dtype)
        variables = {"rho": rho}
        objective = self._recognition_objective(problem, fit_c0=False, fit_pb=True, index=index)
        hist, path = self._search(
            variables,
            objective,
            update,
            iterations=iterations,
            path_of=(lambda v: expit(v["rho"])) if return_path else None,
        )
        pb = expit(variables["rho"])
        return (pb, hist, path) if return_path else (pb, hist)

    def _pull(self, pb_target, k_b):
        if not (np.isfinite(k_b) and k_b >= 0):
            raise ValueError(f"k_b must be a finite number >= 0, got {k_b!r}")
        if k_b == 0:
            return None
        if pb_target is None:
            raise ValueError("k_b > 0 needs pb_target (the other module's PB)")
        tgt = check_finite_array("pb_target", pb_target, dtype=self.dtype)
        if tgt.shape[-1] != self.n_pb or tgt.ndim > 2:
            raise ValueError(f"pb_target must have shape ({self.n_pb},) or (B, {self.n_pb})")
        return lambda p: k_b * (tgt - p)

    def bind_pb(self, pb_target, k_b: float, index=None) -> None:
        """Pull the learned PB toward another module's: ``ρ[index] += k_b (pb_target - σ(ρ[index]))``.

        Call after each optimiser step when training two bound RNNPBs (Sugita & Tani 2005).

        Parameters
        ----------
        pb_target : ndarray (len(index), n_pb)
        k_b : float
        index : array of int, optional
            Rows of ``rho`` (default all).
        """
        idx = np.arange(self.n_seq) if index is None else self._check_index(index, np.size(index))
        pull = self._pull(pb_target, k_b)
        if pull is not None:
            self.params["rho"][idx] += pull(expit(self.params["rho"][idx]))

    def closed_loop_map(self, pb=None, index: int = 0) -> ClosedLoop:
        """The autonomous map on the bottom state with PB fixed.

        Parameters
        ----------
        pb : ndarray (n_pb,), optional
            PB values (default: the learned PB of sequence ``index``).
        index : int

        Returns
        -------
        ClosedLoop
            State ``[y; c]`` (activations; potentials with ``integrate=True``). Groups ``"io"``,
            ``"context"`` (and ``"c0"``).
        """
        if pb is None:
            pb = self.pb[self._check_index(index, 1)[0]]
        pb = check_finite_array("pb", pb, ndim=1, shape=(self.n_pb,), dtype=self.dtype)
        return self._closed_loop(pb, None)


class OnlinePBRegressor:
    """Online PB regression over a sliding window (Tani 2014, §III-A: 50 passes over 30 steps).

    At every new observation the PB is updated by ``passes`` forward/backward passes over the last
    ``window`` transitions (weights frozen). The context at the window's first step is taken from
    the network's own run (recorded with the PB of the time), so only the PB is regressed.
    Batched: B observation streams at once.

    Parameters
    ----------
    model : RNNPB
    window : int
        Transitions in the window (paper: 30).
    passes : int
        Forward/backward passes per step (paper: 50).
    lr : float
        ε of the PB update.
    mask : ndarray (n_x,), optional
        Observed dims that count.
    optimizer : "sgd" or "adam"
    pb_init : ndarray (n_pb,) or (B, n_pb), optional
        Start (default 0.5).
    pb_target, k_b : optional
        Binding toward another PB (as in :meth:`RNNPB.regress_pb`).
    dead_band : float
        The PB is left as it is at a step whose window error at the current PB (the masked
        mean squared error, :meth:`window_loss`) is below ``dead_band``: the PB moves only when
        the prediction error rises above it (default 0: every step regresses, as before).
    optimizer_kwargs : dict, optional
        Passed to the optimiser (e.g. ``{"eps": 1e-4}`` for Adam's ``eps``).

    Example
    -------
    A robot acts on the prediction while its PB adapts to what it sees:

    >>> import numpy as np
    >>> net = RNNPB(2, 8, 4, 2, n_seq=1, rng=np.random.default_rng(0))
    >>> x = np.random.default_rng(1).uniform(0.2, 0.8, size=(1, 6, 2))
    >>> reg = OnlinePBRegressor(net, window=4, passes=5, lr=0.1)
    >>> for t in range(x.shape[1]):
    ...     pb_t, y_next = reg.step(x[:, t])
    >>> pb_t.shape, y_next.shape, reg.state.t
    ((1, 2), (1, 2), 5)
    """

    def __init__(
        self,
        model: RNNPB,
        window: int = 30,
        passes: int = 50,
        lr: float = 0.1,
        mask=None,
        optimizer: str = "sgd",
        pb_init=None,
        pb_target=None,
        k_b: float = 0.0,
        dead_band: float = 0.0,
        optimizer_kwargs: dict | None = None,
    ):
        if not isinstance(model, RNNPB):
            raise TypeError(f"model must be an RNNPB, got {type(model).__name__}")
        dead_band = float(dead_band)
        if not np.isfinite(dead_band) or dead_band < 0:
            raise ValueError(f"dead_band must be a finite number >= 0, got {dead_band!r}")
        self.dead_band = dead_band
        self.optimizer_kwargs = dict(optimizer_kwargs or {})
        if self.optimizer_kwargs:
            make_optimizer(optimizer, lr, **self.optimizer_kwargs)  # validate them now
        self.model = model
        self.window = check_int("window", window)
        self.passes = check_int("passes", passes)
        self.lr = lr
        self.optimizer = optimizer
        self.mask = mask
        self.pb_target, self.k_b = pb_target, k_b
        model._pull(pb_target, k_b)  # validate
        self._pb_init = pb_init
        self.reset()

    def __repr__(self) -> str:
        seen = "no observation yet" if self.state is None else f"B={self.state.B}, t={self.state.t}"
        bind = f", binding k_b={self.k_b:g}" if self.pb_target is not None and self.k_b else ""
        if self.dead_band:
            bind += f", dead_band={self.dead_band:g}"
        return (
            f"OnlinePBRegressor(RNNPB n_x={self.model.n_x}, n_pb={self.model.n_pb}; "
            f"window={self.window}, passes={self.passes}, lr={self.lr:g}, "
            f"optimizer={self.optimizer!r}{bind}; {seen})"
        )

    def reset(self) -> None:
        """Forget the observed history (and the running state)."""
        self.obs: deque = deque(maxlen=self.window + 1)
        self.ctx: deque = deque(maxlen=self.window + 1)  # native context aligned with obs
        self.rho = None
        self.state = None
        #: each stream's window error at the PB before the last step's passes, (B,); only
        #: computed with a dead band (``None`` otherwise)
        self.last_loss = None

    @property
    def pb(self) -> np.ndarray | None:
        """The current PB, shape (B, n_pb) (``None`` before the first step)."""
        return None if self.rho is None else expit(self.rho)

    def step(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Add observation ``x`` (B, n_x); return the updated PB and the prediction of the next step.

        Returns
        -------
        pb : ndarray (B, n_pb)
            The PB after this step's regression.
        y_next : ndarray (B, n_x)
            The model's prediction of the next observation, made with the new PB from the
            model's running state after ``x`` (what a robot acts on while the PB adapts).
            The state is kept in :attr:`state` (a :class:`seqbook.nn.State` whose ``y`` is
            ``y_next``).
        """
        m = self.model
        x = check_finite_array("x", x, ndim=2, shape=(None, m.n_x), dtype=m.dtype)
        B = x.shape[0]
        if self.rho is None:
            p0 = np.full((B, m.n_pb), 0.5) if self._pb_init is None else self._pb_init
            p0 = np.broadcast_to(check_finite_array("pb_init", p0), (B, m.n_pb))
            if np.any(p0 <= 0) or np.any(p0 >= 1):
                raise ValueError("pb_init must lie in (0, 1)")
            self.rho = np.log(p0 / (1 - p0)).astype(m.dtype)
            self.ctx.append(m._ctx_native(np.zeros((B, m.n_c), m.dtype)))
            self.obs.append(x)
            pb = expit(self.rho)
            state = m.initial_state(0, B, pb=pb, context=self.ctx[0])
            y_next, self.state = m.step(x, state, mix=self._mix())
            return pb, y_next
        if x.shape[0] != self.rho.shape[0]:
            raise ValueError(f"x must have {self.rho.shape[0]} rows (streams), got {x.shape[0]}")
        X, Tg, c0 = self._next_window(x)
        if len(self.obs) == self.obs.maxlen:
            # the window is full: appending drops its oldest observation, so drop that
            # observation's context too (``ctx[k]`` goes with ``obs[k]``)
            self.ctx.popleft()
        self.obs.append(x)
        mix, dim_w = self._mix(), self._dim_weight()
        beta = m._prep_mix(mix, "exact")
        sw = np.ones(X.shape[:2], m.dtype)
        variables = {"rho": self.rho}
        opt = make_optimizer(self.optimizer, self.lr, **self.optimizer_kwargs)
        pull = m._pull(self.pb_target, self.k_b)
        # the dead band: streams whose window error at the current PB is below it keep their PB
        self.last_loss = None
        active = None
        if self.dead_band > 0:
            self.last_loss = self._stream_losses(X, Tg, c0, expit(self.rho), beta, dim_w)
            active = (self.last_loss >= self.dead_band)[:, None]
        for _ in range(self.passes if active is None or active.any() else 0):
            pb = expit(variables["rho"])
            _, _, _, dpb = m._loss_core(
                X,
                Tg,
                step_w=sw,
                dim_w=dim_w,
                context0=c0,
                pb=pb,
                beta=beta,
                feedback_grad="exact",
                need_weights=False,
                native=True,
            )
            if active is not None:
                dpb = dpb * active
            opt.step(variables, {"rho": dpb * pb * (1.0 - pb)})
            if pull is not None:
                d = pull(expit(variables["rho"]))
                variables["rho"] += d if active is None else d * active
        self.rho = variables["rho"]
        # re-run the window with the new PB and record the context at every observation
        pb = expit(self.rho)
        state0 = m._state0(X[0], c0)
        cache = m._forward(X, state0, pb, beta)
        bottom = cache["UB"] if m.integrate else cache["AB"]
        ctx = bottom[:, :, m.n_x :]
        # copies: the forward pass reuses its work arrays on the next call
        self.ctx = deque([ctx[t].copy() for t in range(ctx.shape[0])], maxlen=self.window + 1)
        # the running state at the newest observation, then one step on it: the prediction
        last = bottom[-1]
        arrays = {
            "x_state": np.array(last[:, : m.n_x]),
            "context": np.array(last[:, m.n_x :]),
            "a": np.array(cache["AB"][-1]),
            "h": np.array(cache["H"][-1]),
            "h_clamp": None,
            "pb": np.array(pb),
            "y": np.array(cache["AB"][-1][:, : m.n_x]),
        }
        state = State(m, arrays, t=len(self.obs) - 1)
        y_next, self.state = m.step(x, state, mix=mix)
        return pb, y_next

    def window_loss(self, x: np.ndarray, pb=None) -> float:
        """The loss the next :meth:`step` with observation ``x`` would descend, at PB ``pb``.

        The (masked) mean squared prediction error over the window that ``x`` (B, n_x) completes,
        run from the context recorded at the window's first observation, with the PB held at
        ``pb`` ((n_pb,) or (B, n_pb); default the current PB). Nothing is changed or recorded:
        comparing two PBs here says which one the regression would move toward. ``nan`` before
        the first observation (there is no window yet).
        """
        m = self.model
        x = check_finite_array("x", x, ndim=2, shape=(None, m.n_x), dtype=m.dtype)
        if self.rho is None:
            return float("nan")
        B = self.rho.shape[0]
        if x.shape[0] != B:
            raise ValueError(f"x must have {B} rows (streams), got {x.shape[0]}")
        p = expit(self.rho) if pb is None else check_finite_array("pb", pb, dtype=m.dtype)
        if p.shape[-1] != m.n_pb or p.ndim > 2:
            raise ValueError(f"pb must have shape ({m.n_pb},) or ({B}, {m.n_pb}), got {p.shape}")
        if np.any(p <= 0) or np.any(p >= 1):
            raise ValueError("pb must lie in (0, 1)")
        p = np.broadcast_to(p, (B, m.n_pb)).astype(m.dtype)
        X, Tg, c0 = self._next_window(x)
        loss, _, _, _ = m._loss_core(
            X,
            Tg,
            step_w=np.ones(X.shape[:2], m.dtype),
            dim_w=self._dim_weight(),
            context0=c0,
            pb=p,
            beta=m._prep_mix(self._mix(), "exact"),
            feedback_grad="exact",
            need_weights=False,
            native=True,
        )
        return float(loss)

    def _stream_losses(self, X, Tg, c0, pb, beta, dim_w) -> np.ndarray:
        """Each stream's (masked) mean squared error over the window (T, B, n_x) at ``pb``, (B,)."""
        m = self.model
        cache = m._forward(X, m._state0(X[0], c0), pb, beta)
        err = (cache["AB"][1:, :, : m.n_x] - Tg) ** 2  # (T, B, n_x)
        w = np.ones(m.n_x) if dim_w is None else np.asarray(dim_w, float)
        return (err * w).sum(axis=(0, 2)) / max(float(w.sum()) * err.shape[0], 1e-300)

    def _next_window(self, x):
        """The window that observation ``x`` completes, without recording it: inputs and targets
        (T, B, n_x) in the engine's layout, and the context recorded at the window's first
        observation (a full window slides: its oldest observation and context drop out)."""
        full = len(self.obs) == self.obs.maxlen
        obs = list(self.obs)[1:] if full else list(self.obs)
        seq = np.stack(obs + [x], axis=1)  # (B, W+1, n_x)
        m = self.model
        return m._tb(seq[:, :-1]), m._tb(seq[:, 1:]), self.ctx[1] if full else self.ctx[0]

    def _dim_weight(self):
        if self.mask is None:
            return None
        dim_w = np.asarray(self.mask, dtype=float)
        if dim_w.shape != (self.model.n_x,):
            raise ValueError(f"mask must have shape ({self.model.n_x},), got {dim_w.shape}")
        return dim_w

    def _mix(self):
        dim_w = self._dim_weight()
        return 0.0 if dim_w is None else 1.0 - dim_w

    def run(self, observations: np.ndarray) -> np.ndarray:
        """Feed (B, T, n_x) observations step by step; PB after each step, shape (B, T, n_pb)."""
        obs = check_finite_array("observations", observations, ndim=3)
        return np.stack([self.step(obs[:, t])[0] for t in range(obs.shape[1])], axis=1)


def _pb_noisy_update(model, batch, s, rng, **kw) -> float:
    """One ``_update`` with ``ρ`` shifted by N(0, s²) for the pass, the step kept on the clean ρ
    (``fit_bound``'s ``pb_noise``); s = 0: exactly ``_update``."""
    if s == 0:
        return _update(model, batch, **kw)
    eps = rng.normal(0.0, s, model.params["rho"].shape)
    model.params["rho"] += eps
    try:
        return _update(model, batch, **kw)
    finally:
        model.params["rho"] -= eps


def fit_bound(
    a: RNNPB,
    b: RNNPB,
    batch_a,
    batch_b,
    opt_a,
    opt_b,
    epochs: int,
    *,
    pairs,
    k_b: float,
    input_noise=0.0,
    rng: np.random.Generator | None = None,
    loss_kwargs=None,
    pb_noise=0.0,
    pb_decay=0.0,
    callback=None,
    progress: bool = False,
    desc: str = "bound training",
) -> np.ndarray:
    """Train two RNNPBs bound through their PB (Sugita & Tani 2005; Tani 2014, §III-B).

    Each epoch: one optimiser step of ``a`` on ``batch_a`` and of ``b`` on ``batch_b`` (each
    PB by its own prediction error, as :func:`~seqbook.nn.fit`), then the mutual pull of the
    bound pairs, from the PB values after both steps::

        ρ_a[i] += k_b (σ(ρ_b[j]) − σ(ρ_a[i])),   ρ_b[j] += k_b (σ(ρ_a[i]) − σ(ρ_b[j]))

    for every ``(i, j)`` in ``pairs``. Rows of either module that appear in no pair are trained
    unbound (by their own error alone). With plain gradient descent (the paper's rule) the
    own-error step shrinks as the error falls and the pull wins; with Adam the own-error step
    of ρ stays about ``lr``, so the gap left between bound PBs scales like ``lr / k_b``: choose
    ``k_b`` well above the learning rate.

    Parameters
    ----------
    a, b : RNNPB
        E.g. the linguistic and the behavioural module.
    batch_a, batch_b : Batch
        Their training data (``index`` selects each row's PB).
    opt_a, opt_b : SGD or Adam
    epochs : int
    pairs : array_like of int, shape (n_pairs, 2)
        ``(row of a.rho, row of b.rho)`` of each bound pair; each row at most once per module.
    k_b : float
        Binding strength (0: the modules learn independently).
    input_noise : float or (float, float)
        Standard deviation of Gaussian noise added to the inputs of ``batch_a`` and of
        ``batch_b`` (one number: both), drawn anew each epoch; the targets stay clean, so a
        module learns to predict the demonstrated next step from a slightly wrong present (a
        regulariser for acting in closed loop). Default 0: the batches as given.
    rng : numpy.random.Generator
        Needed when ``input_noise`` is not 0.
    loss_kwargs : (dict, dict), optional
        Extra keyword arguments of ``a.loss_and_grad`` and ``b.loss_and_grad`` (e.g.
        ``({}, {"mix": beta})`` to feed some of ``b``'s own predictions back in training).
    pb_noise : float or (float, float)
        Standard deviation of Gaussian noise added to the internal PB values ``ρ`` of ``a`` and
        of ``b`` (one number: both) for each epoch's forward and backward pass, drawn anew each
        epoch; the update is applied to the clean ``ρ``. A module then learns each sequence
        from a neighbourhood of its PB (a regulariser: a PB found near the learned one, e.g. by
        recognition in the partner module, calls up the same sequence). Default 0: none.
    pb_decay : float or (float, float)
        Weight decay ``c`` of the internal PB values ``ρ`` of ``a`` and of ``b`` (one number:
        both): ``c ρ`` is added to the gradient of ``ρ`` before each step, a pull of every PB
        toward 0.5 that keeps the PBs off the faces of the unit cube, where the sigmoid is flat
        (with Adam, whose step does not shrink with the gradient, PBs otherwise drift into the
        corners). Default 0: none. The recorded losses are the prediction errors alone.
    callback : callable, optional
        ``callback(epoch, loss_a, loss_b)`` after each epoch; returning ``True`` stops.
    progress : bool
        tqdm bar.

    Returns
    -------
    ndarray, shape (epochs_run, 2)
        Loss of ``a`` and of ``b`` before each update.

    Example
    -------
    >>> import numpy as np
    >>> from seqbook.nn import Adam, Batch
    >>> g = np.random.default_rng(0)
    >>> a = RNNPB(2, 6, 2, 2, n_seq=2, rng=g)
    >>> b = RNNPB(3, 6, 2, 2, n_seq=3, rng=g)
    >>> xa, xb = g.uniform(0.2, 0.8, (2, 5, 2)), g.uniform(0.2, 0.8, (3, 5, 3))
    >>> h = fit_bound(a, b, Batch(xa[:, :-1], xa[:, 1:]), Batch(xb[:, :-1], xb[:, 1:]),
    ...               Adam(0.05), Adam(0.05), 300, pairs=[(0, 0), (1, 2)], k_b=0.2)
    >>> h.shape, bool(np.abs(a.pb - b.pb[[0, 2]]).max() < 0.05)
    ((300, 2), True)
    """
    for name, m in (("a", a), ("b", b)):
        if not isinstance(m, RNNPB):
            raise TypeError(f"{name} must be an RNNPB, got {type(m).__name__}")
    if a.n_pb != b.n_pb:
        raise ValueError(
            f"bound modules need the same number of PB units, got {a.n_pb} and {b.n_pb}"
        )
    epochs = check_int("epochs", epochs)
    a._pull(np.zeros(a.n_pb), k_b)  # validates k_b
    P = np.asarray(pairs)
    if P.size == 0:
        P = np.zeros((0, 2), dtype=int)
    if P.ndim != 2 or P.shape[1] != 2 or P.dtype.kind not in "iu":
        raise ValueError(f"pairs must be integers of shape (n_pairs, 2), got {P.dtype} {P.shape}")
    for col, m, name in ((0, a, "a"), (1, b, "b")):
        rows = P[:, col]
        if rows.size and (rows.min() < 0 or rows.max() >= m.n_seq):
            raise ValueError(
                f"pairs[:, {col}] must be rows of {name}.rho in [0, {m.n_seq}), got {rows.tolist()}"
            )
        if np.unique(rows).size != rows.size:
            raise ValueError(
                f"pairs[:, {col}] names a row of {name}.rho more than once: {rows.tolist()}"
            )
    ia, ib = P[:, 0], P[:, 1]
    sig = np.broadcast_to(np.asarray(input_noise, dtype=float), (2,))
    if not np.all(np.isfinite(sig)) or np.any(sig < 0):
        raise ValueError(f"input_noise must be finite numbers >= 0, got {input_noise!r}")
    if np.any(sig > 0):
        check_generator("rng", rng)
    pb_sig = np.broadcast_to(np.asarray(pb_noise, dtype=float), (2,))
    if not np.all(np.isfinite(pb_sig)) or np.any(pb_sig < 0):
        raise ValueError(f"pb_noise must be finite numbers >= 0, got {pb_noise!r}")
    if np.any(pb_sig > 0):
        check_generator("rng", rng)
    decay = np.broadcast_to(np.asarray(pb_decay, dtype=float), (2,))
    if not np.all(np.isfinite(decay)) or np.any(decay < 0):
        raise ValueError(f"pb_decay must be finite numbers >= 0, got {pb_decay!r}")

    def noisy(batch, s):
        if s == 0:
            return batch
        x = batch.inputs + rng.normal(0.0, s, batch.inputs.shape)
        return Batch(x, batch.targets, batch.mask, batch.index, batch.weights)

    if loss_kwargs is None:
        loss_kwargs = ({}, {})
    if not (isinstance(loss_kwargs, (tuple, list)) and len(loss_kwargs) == 2
            and all(isinstance(k, dict) for k in loss_kwargs)):  # fmt: skip
        raise TypeError(f"loss_kwargs must be a pair of dicts (for a, for b), got {loss_kwargs!r}")
    history = np.empty((epochs, 2))
    it = range(epochs)
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(it, desc=desc, leave=False)
    n = 0
    for epoch in it:
        kw = dict(keys=None, masks={}, epoch=epoch)
        history[epoch, 0] = _pb_noisy_update(
            a, noisy(batch_a, sig[0]), pb_sig[0], rng, optimizer=opt_a,
            loss_kwargs=loss_kwargs[0], l2={"rho": decay[0]} if decay[0] else None, **kw,
        )  # fmt: skip
        history[epoch, 1] = _pb_noisy_update(
            b, noisy(batch_b, sig[1]), pb_sig[1], rng, optimizer=opt_b,
            loss_kwargs=loss_kwargs[1], l2={"rho": decay[1]} if decay[1] else None, **kw,
        )  # fmt: skip
        if ia.size and k_b > 0:
            # binding (Tani 2014, §III-B): Δρ_L += k_b (p_B − p_L), Δρ_B += k_b (p_L − p_B)
            p_a, p_b = a.pb[ia], b.pb[ib]
            a.bind_pb(p_b, k_b, index=ia)
            b.bind_pb(p_a, k_b, index=ib)
        n = epoch + 1
        if callback is not None and callback(epoch, history[epoch, 0], history[epoch, 1]):
            break
    return history[:n]
