"""The context-based self-organising sequence memory of Araújo & Barreto (2002), Sec. II.

A competitive layer of ``N`` neurons stores the items of one or more sequences in its
feedforward weights (one-shot) and their order in lateral weights ``M`` (a time-delayed Hebbian
rule). Each item is presented together with two kinds of context: a *fixed* context ``c_f``
(one item of the sequence, held for the whole sequence) and a *time-varying* context ``c_v(t)``
(a tapped delay line of the last ``D`` items). Recall (``seqbook.selforg.recall``) uses the
contexts to choose between the successors of a repeated or shared item.

The extracted text of the paper lost its equations. Where this module follows a reconstruction
rather than the text (the book's chapter 02 lists which parts are reconstructed) the docstring says so
and the choice is a constructor option with the reconstruction as its default:

- per-component scaling of the states to [0, 1] (``scaling="minmax"``);
- the form of the choice function (Eq. 2) and of the responsibility update (Eq. 5);
- linearly decaying activations over the ``K`` winners (Eq. 4);
- the lateral rule learned once per link (Eq. 9) and the cyclic treatment of closed
  trajectories (``closed=True``);
- the fixed context of an open sequence (``fixed_context="auto"``: the last item, the target;
  the first item of a closed one).

Shapes: ``d`` is the size of a sensory state ``s`` (15 for the PUMA 560: position 3, joint
angles 6, torques 6), ``d_c`` the number of components kept in the delay line, ``D`` the
memory depth.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence

import numpy as np

from seqbook import config
from seqbook._checks import (
    check_choice,
    check_finite_array,
    check_indices,
    check_integer,
    check_scalar,
)
from seqbook.io import Checkpointable

FIXED_CONTEXTS = ("auto", "first", "last", "none")
SCALINGS = ("minmax", "none")


def _as_index(values, n: int, name: str) -> np.ndarray:
    """Sorted unique integer indices into ``range(n)`` from indices or a boolean mask."""
    return check_indices(name, values, n, allow_duplicates=True)


class SequenceMemory(Checkpointable):
    """Self-organising memory of temporal sequences with fixed and time-varying context.

    Parameters
    ----------
    n_neurons : int
        ``N``, the number of output neurons. It must hold every stored item ``K`` times:
        ``N >= K * sum_j N_j`` in the worst case (Sec. IV-3); reused items need fewer.
    dim : int
        ``d``, the size of one sensory state.
    K : int
        Redundancy: the number of winners that store each item (Eq. 3).
    depth : int
        ``D``, the memory depth of the tapped delay line (0 disables the time-varying context).
    a_max, a_min : float
        Activation of the first and of the K-th winner (Eq. 4, linear decay [recon]).
    eta : float
        Feedforward learning rate (Eqs. 6-8). With ``eta * a_max = 1`` the first winner copies
        the input exactly (one-shot learning, Sec. II-C).
    beta : float
        Exclusion parameter of the responsibility update ``f_i <- f_i + beta a_i`` (Eq. 5,
        form [recon]); ``beta >> 1`` excludes a neuron that has stored an item.
    lam : float
        Gain of the lateral rule (Eq. 9).
    eps : float
        Similarity radius of the choice function during training (Eq. 2), in scaled units,
        ``> 0``. Pick it a little above the numerical noise of the data, so that an item that
        repeats reuses the neuron that stored it (with ``eps = 0`` only bit-for-bit repeats
        would, so it is refused).
    fixed_context : {"auto", "first", "last", "none"}
        Which item serves as the fixed context ``c_f``. ``"auto"`` [recon]: the last item
        (the target) of an open sequence, the first item of a closed one.
    context_components : array_like of int or bool mask, optional
        The components of ``s`` kept in the delay line (default: all; e.g. ``[0, 1, 2]`` keeps
        positions only).
    scaling : {"minmax", "none"}
        ``"minmax"`` [recon]: every component is mapped to [0, 1] with the minimum and range of
        the first data learned (a component whose range is below ``min_span`` is only shifted,
        so that round-off in a constant component is not blown up). The scaling is stored with
        the network and applied to every later input. A later ``learn()`` whose data fall
        outside the first scaling is refused (call ``fit_scaling`` on all the data first).
    min_span : float
        Smallest range (original units) that is scaled; default 1e-9.
    g : callable, optional
        The decreasing context factor of the recall output (Eq. 10) with ``g(0) = 1``; default
        ``g(d) = exp(-d)`` [recon].
    W0 : ndarray, shape (n_neurons, d + d_f + D * d_c), optional
        Initial feedforward weights ``[w^s, w^f, w^v]`` (default: uniform in [0, 1] from ``rng``).
    on_overwrite : {"error", "warn"}
        What to do when a winner is a neuron that already stores a different item (the network
        is too small or ``beta`` too weak): raise ``RuntimeError`` (default) or warn.
    rng : numpy.random.Generator or int, optional
        Draws the initial weights.

    Attributes
    ----------
    W_s : ndarray, shape (N, d)
        Sensory part of the feedforward weights (scaled units).
    W_f : ndarray, shape (N, d_f)
        Fixed-context part (``d_f = d``, or 0 with ``fixed_context="none"``).
    W_v : ndarray, shape (N, D * d_c)
        Time-varying-context part: ``[s(t-1); ...; s(t-D)]`` restricted to the context
        components.
    M : ndarray, shape (N, N)
        Lateral weights, ``M[r, i]`` from neuron ``i`` to neuron ``r``.
    f : ndarray, shape (N,)
        Responsibility of each neuron (1 = free).
    alive : ndarray of bool, shape (N,)
        False for disabled (faulty) neurons.
    winners : list of ndarray, shape (L_j, K)
        The winners, by rank, of every item of every learned sequence.
    sequences : list of ndarray, shape (L_j, d)
        The learned sequences (original units), for reference and error measures.
    closed : list of bool
        Whether each learned sequence was treated as closed.
    stores : ndarray of bool, shape (N,)
        True for the neurons that won for at least one item (they hold something).

    Examples
    --------
    >>> import numpy as np
    >>> from seqbook.selforg import SequenceMemory, recall
    >>> net = SequenceMemory(6, 2, depth=1, rng=0)
    >>> _ = net.learn(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]))
    >>> net.n_used
    3
    >>> recall(net, np.array([0.0, 0.0]), 2).commands.tolist()
    [[1.0, 0.0], [1.0, 1.0]]
    """

    def __init__(
        self,
        n_neurons: int,
        dim: int,
        *,
        K: int = 1,
        depth: int = 2,
        a_max: float = 1.0,
        a_min: float = 0.9,
        eta: float = 1.0,
        beta: float = 1e3,
        lam: float = 1.0,
        eps: float = 1e-6,
        fixed_context: str = "auto",
        context_components=None,
        scaling: str = "minmax",
        min_span: float = 1e-9,
        g: Callable[[np.ndarray], np.ndarray] | None = None,
        W0: np.ndarray | None = None,
        on_overwrite: str = "error",
        rng: np.random.Generator | int | None = 0,
    ):
        n_neurons = check_integer("n_neurons", n_neurons, minimum=1)
        dim = check_integer("dim", dim, minimum=1)
        K = check_integer("K", K)
        if not 1 <= K <= n_neurons:
            raise ValueError(f"K must lie in [1, n_neurons={n_neurons}], got {K}")
        depth = check_integer("depth", depth, minimum=0)
        a_max = check_scalar("a_max", a_max, minimum=0.0, min_inclusive=False)
        eta = check_scalar("eta", eta, minimum=0.0, min_inclusive=False)
        lam = check_scalar("lam", lam, minimum=0.0, min_inclusive=False)
        a_min = check_scalar("a_min", a_min)
        if not (0 < a_min <= a_max):
            raise ValueError(f"a_min must lie in (0, a_max={a_max}], got {a_min}")
        beta = check_scalar("beta", beta, minimum=0.0)
        eps = check_scalar("eps", eps)
        if eps <= 0:
            raise ValueError(
                f"eps must be > 0 (scaled units), got {eps}: with eps = 0 a repeated or shared "
                "state reuses its neuron only if it equals the stored one bit for bit, so states "
                "that differ by round-off (from inverse kinematics, say) are stored again and "
                "the network runs out of neurons; use a radius a little above the data's "
                "round-off, e.g. 1e-6"
            )
        check_choice("fixed_context", fixed_context, FIXED_CONTEXTS)
        check_choice("scaling", scaling, SCALINGS)
        min_span = check_scalar("min_span", min_span, minimum=0.0)
        check_choice("on_overwrite", on_overwrite, ("error", "warn"))
        self.N, self.d, self.K, self.D = int(n_neurons), int(dim), int(K), int(depth)
        self.a_max, self.a_min, self.eta = float(a_max), float(a_min), float(eta)
        self.beta, self.lam, self.eps = float(beta), float(lam), float(eps)
        self.fixed_context, self.scaling, self.on_overwrite = fixed_context, scaling, on_overwrite
        self.min_span = float(min_span)
        self.g = g if g is not None else _exp_neg
        if context_components is None:
            self.ctx = np.arange(self.d)
        else:
            self.ctx = _as_index(context_components, self.d, "context_components")
        self.d_f = 0 if fixed_context == "none" else self.d
        self.d_v = self.D * len(self.ctx)
        n_in = self.d + self.d_f + self.d_v
        if W0 is None:
            W0 = config.rng(rng).uniform(0.0, 1.0, size=(self.N, n_in))
        W0 = np.array(W0, dtype=float)
        if W0.shape != (self.N, n_in):
            raise ValueError(
                f"W0 must have shape (n_neurons, d + d_f + D*d_c) = {(self.N, n_in)}, got {W0.shape}"
            )
        self.W_s = W0[:, : self.d].copy()
        self.W_f = W0[:, self.d : self.d + self.d_f].copy()
        self.W_v = W0[:, self.d + self.d_f :].copy()
        self.M = np.zeros((self.N, self.N))
        self.f = np.ones(self.N)
        self.alive = np.ones(self.N, dtype=bool)
        self.lo: np.ndarray | None = None
        self.span: np.ndarray | None = None
        self.winners: list[np.ndarray] = []
        self.sequences: list[np.ndarray] = []
        self.closed: list[bool] = []
        self.stores = np.zeros(self.N, dtype=bool)
        self.n_overwrites = 0

    def __repr__(self) -> str:
        n_in = self.d + self.d_f + self.d_v
        fc = self.fixed_context
        return (
            f"SequenceMemory(N={self.N}, d={self.d}, K={self.K}, depth D={self.D}, "
            f"fixed_context={fc!r}, eps={self.eps:g}, beta={self.beta:g}, "
            f"a=[{self.a_min:g}, {self.a_max:g}]; W ({self.N}, {n_in}) = [W_s {self.d} | "
            f"W_f {self.d_f} | W_v {self.d_v}], M ({self.N}, {self.N}); "
            f"{len(self.sequences)} sequence(s) learned, {self.n_used} neurons used, "
            f"{int(np.count_nonzero(~self.alive))} disabled)"
        )

    # ------------------------------------------------------------------ activations, scaling
    @property
    def activations(self) -> np.ndarray:
        """Activations of the winners by rank, shape (K,) (Eq. 4, linear decay [recon])."""
        if self.K == 1:
            return np.array([self.a_max])
        k = np.arange(self.K)
        # Eq. (4): a_k = a_max - (k - 1)(a_max - a_min)/(K - 1), k = 1..K
        return self.a_max - k * (self.a_max - self.a_min) / (self.K - 1)

    def fit_scaling(self, states: np.ndarray) -> None:
        """Set the per-component scaling from ``states``, shape (n, d) [recon]."""
        states = self._check_states(states, "states")
        if self.scaling == "none":
            self.lo, self.span = np.zeros(self.d), np.ones(self.d)
            return
        lo, hi = states.min(axis=0), states.max(axis=0)
        span = hi - lo
        self.lo, self.span = lo, np.where(span > self.min_span, span, 1.0)

    def scale(self, x: np.ndarray) -> np.ndarray:
        """Original units → network units, shape (..., d)."""
        if self.lo is None:
            raise RuntimeError("the scaling is not set: learn a sequence or call fit_scaling first")
        return (np.asarray(x, dtype=float) - self.lo) / self.span

    def unscale(self, z: np.ndarray) -> np.ndarray:
        """Network units → original units, shape (..., d)."""
        if self.lo is None:
            raise RuntimeError("the scaling is not set: learn a sequence or call fit_scaling first")
        return np.asarray(z, dtype=float) * self.span + self.lo

    # ------------------------------------------------------------------ learning
    def learn(self, sequences, closed: bool | Sequence[bool] = False) -> list[np.ndarray]:
        """Store sequences in one pass (one-shot learning), one after the other.

        Parameters
        ----------
        sequences : ndarray, shape (L, d), or list of such arrays
            The states of each sequence in original units.
        closed : bool or list of bool
            Whether each sequence is closed (its last item equals its first). A closed sequence
            is treated as a cycle [recon]: its delay line wraps around and the winners of the
            last item are linked to the winners of the second item.

        Returns
        -------
        list of ndarray, shape (L_j, K)
            The winners, by rank, of every item (also appended to ``self.winners``).
        """
        if isinstance(sequences, np.ndarray):
            if sequences.ndim == 2:
                sequences = [sequences]
            elif sequences.ndim == 3:
                sequences = list(sequences)  # (n_seq, L, d): sequences of equal length
            else:
                raise ValueError(
                    f"sequences must be an array of shape (L, {self.d}) or (n_seq, L, {self.d}), "
                    f"or a list of (L, {self.d}) arrays; got an array of shape {sequences.shape}"
                )
        if not isinstance(sequences, (list, tuple)) or not sequences:
            raise TypeError(
                f"sequences must be an array of shape (L, {self.d}) or (n_seq, L, {self.d}), or a "
                f"non-empty list of (L, {self.d}) arrays, got {type(sequences).__name__}"
            )
        seqs = [self._check_states(s, f"sequences[{j}]") for j, s in enumerate(sequences)]
        if isinstance(closed, (bool, np.bool_)):
            closed = [bool(closed)] * len(seqs)
        closed = list(closed)
        if len(closed) != len(seqs):
            raise ValueError(
                f"closed must have one flag per sequence ({len(seqs)}), got {len(closed)}"
            )
        fresh = self.lo is None
        if fresh:
            self.fit_scaling(np.concatenate(seqs))
        elif self.scaling == "minmax":
            self._check_within_scaling(seqs)
        # every sequence is checked before any is learned (a refused call changes nothing)
        zs = []
        try:
            for j, (seq, cl) in enumerate(zip(seqs, closed)):
                if len(seq) < (3 if cl else 2):
                    raise ValueError(
                        f"sequences[{j}] must have at least {3 if cl else 2} states, got {len(seq)}"
                    )
                z = self.scale(seq)
                if cl and np.linalg.norm(z[-1] - z[0]) > self.eps:
                    raise ValueError(
                        f"sequences[{j}] is marked closed, but its last state differs from its "
                        f"first by {np.linalg.norm(z[-1] - z[0]):.3g} (scaled units) > "
                        f"eps = {self.eps}"
                    )
                zs.append(z)
        except ValueError:
            if fresh:
                self.lo = self.span = None
            raise
        out = []
        for seq, z, cl in zip(seqs, zs, closed):
            out.append(self.learn_scaled(z, bool(cl)))
            self.sequences.append(seq.copy())
            self.closed.append(bool(cl))
        self.winners.extend(out)
        return out

    def _check_within_scaling(self, seqs: list[np.ndarray], tol: float = 1e-9) -> None:
        """Refuse data outside the [0, 1] box of the stored scaling (it would be silently far
        from every stored weight and from the random initial weights)."""
        z = self.scale(np.concatenate(seqs))
        out = (z < -tol) | (z > 1 + tol)
        if out.any():
            comps = np.flatnonzero(out.any(axis=0)).tolist()
            raise ValueError(
                f"the new data fall outside the scaling fixed by the first learn() in components "
                f"{comps} (scaled values from {z.min():.3g} to {z.max():.3g}, expected [0, 1]); "
                "call net.fit_scaling(all the data) before the first learn(), or build a new "
                "network"
            )

    def _fixed_context(self, z: np.ndarray, closed: bool) -> np.ndarray:
        if self.fixed_context == "none":
            return np.zeros(0)
        if self.fixed_context == "first" or (self.fixed_context == "auto" and closed):
            return z[0].copy()
        return z[-1].copy()

    def _delay_line(self, z: np.ndarray, t: int, closed: bool) -> np.ndarray:
        """c_v(t) = [s(t-1); ...; s(t-D)] on the context components, shape (D * d_c,)."""
        L = len(z)
        rows = []
        for k in range(1, self.D + 1):
            if closed:
                rows.append(z[(t - k) % (L - 1), self.ctx])  # the cycle wraps round [recon]
            elif t - k >= 0:
                rows.append(z[t - k, self.ctx])
            else:
                rows.append(np.zeros(len(self.ctx)))  # zero padding before the start
        return np.concatenate(rows) if rows else np.zeros(0)

    def learn_scaled(self, z: np.ndarray, closed: bool = False) -> np.ndarray:
        """One pass over one sequence ``z`` (L, d) already in scaled units: the learning rules
        of Sec. II (Eqs. 1-9) item by item. Returns the winners by rank, shape (L, K).

        :meth:`learn` checks and scales its input and calls this; call it yourself only with
        data scaled by :meth:`scale` (it does not record the sequence in ``sequences``).
        """
        z = check_finite_array("z", z, ndim=2, shape=(None, self.d))
        a_rank = self.activations
        c_f = self._fixed_context(z, closed)
        L = len(z)
        winners = np.empty((L, self.K), dtype=int)
        a_prev = None
        overwrites: list[tuple[int, list[int]]] = []  # (item, neurons) with on_overwrite="warn"
        for t in range(L):
            c_v = self._delay_line(z, t, closed)
            # Eq. (1): sensory distance to every neuron
            D_s = np.linalg.norm(self.W_s - z[t], axis=1)
            # Eq. (2): choice function with responsibility f and similarity radius eps
            C = np.where(D_s <= self.eps, D_s, self.f * D_s)
            C[~self.alive] = np.inf
            # Eq. (3): rank, the first K win
            win = np.argsort(C, kind="stable")[: self.K]
            if not np.all(np.isfinite(C[win])):
                raise RuntimeError(
                    f"fewer than K = {self.K} working neurons are left (N = {self.N})"
                )
            taken = self.stores[win] & (D_s[win] > self.eps)
            if taken.any():
                self.n_overwrites += int(taken.sum())
                msg = (
                    f"item {t} overwrote neuron(s) {win[taken].tolist()} that already stored "
                    f"another item: n_neurons = {self.N} is too small for K = {self.K} (need up to "
                    "K * total number of items) or beta is too weak"
                )
                if self.on_overwrite == "error":
                    raise RuntimeError(msg)
                overwrites.append((t, win[taken].tolist()))
            a = np.zeros(self.N)
            a[win] = a_rank  # Eq. (4)
            # Eq. (5): responsibility  f_i <- f_i + beta a_i  [recon form]
            self.f += self.beta * a
            # Eqs. (6)-(8): w_i <- w_i + eta a_i (x(t) - w_i), for the three parts of w
            step = (self.eta * a[win])[:, None]
            self.W_s[win] += step * (z[t] - self.W_s[win])
            if self.d_f:
                self.W_f[win] += step * (c_f - self.W_f[win])
            if self.d_v:
                self.W_v[win] += step * (c_v - self.W_v[win])
            # Eq. (9): M[r, i] <- lam a_r(t) a_i(t-1), each link learned once
            if a_prev is not None:
                self._link(win, a_rank, winners[t - 1], a_rank)
            winners[t] = win
            self.stores[win] = True
            a_prev = a
        if closed:
            # close the cycle: the last item's winners precede the second item's [recon]
            self._link(winners[1], a_rank, winners[L - 1], a_rank)
        if overwrites:
            import warnings

            t0, n0 = overwrites[0]
            warnings.warn(
                f"{len(overwrites)} of {L} items overwrote neurons that already stored another "
                f"item (the first: item {t0} took neuron(s) {n0}): n_neurons = {self.N} is too "
                f"small for K = {self.K} (need up to K * total number of items), beta is too "
                "weak, or the responsibilities were reset",
                RuntimeWarning,
                stacklevel=3,
            )
        return winners

    def _link(self, to: np.ndarray, a_to: np.ndarray, frm: np.ndarray, a_frm: np.ndarray):
        """Eq. (9) on the block ``M[to, frm]``: set ``lam a_r a_i`` where no link exists yet."""
        block = self.M[np.ix_(to, frm)]
        new = self.lam * np.outer(a_to, a_frm)
        self.M[np.ix_(to, frm)] = np.where(block == 0.0, new, block)

    # ------------------------------------------------------------------ faults, bookkeeping
    def disable(self, neurons) -> None:
        """Disable (fail) the given neurons: they no longer win or output anything."""
        self.alive[_as_index(neurons, self.N, "neurons")] = False

    def enable(self, neurons=None) -> None:
        """Re-enable the given neurons (default: all)."""
        if neurons is None:
            self.alive[:] = True
        else:
            self.alive[_as_index(neurons, self.N, "neurons")] = True

    @property
    def n_used(self) -> int:
        """The number of neurons that store at least one item."""
        return int(np.count_nonzero(self.stores))

    def copy(self) -> SequenceMemory:
        """A deep copy (e.g. to disable neurons without touching the original)."""
        return copy.deepcopy(self)

    def _check_states(self, x, name: str) -> np.ndarray:
        if not isinstance(x, np.ndarray) and not isinstance(x, (list, tuple)):
            raise TypeError(
                f"{name} must be an array of shape (L, {self.d}), got {type(x).__name__}"
            )
        # shape (L, d), finite
        return check_finite_array(name, x, ndim=2, shape=(None, self.d)).astype(float, copy=False)

    # ------------------------------------------------------------------ save / load
    def to_checkpoint(self) -> tuple[dict[str, np.ndarray], dict]:
        """The state as ``(arrays, meta)`` for ``seqbook.io`` (no custom ``g``)."""
        return self.to_params()

    @classmethod
    def from_checkpoint(cls, arrays: dict, meta: dict) -> SequenceMemory:
        """Rebuild a network from ``to_checkpoint()`` output (see :meth:`from_params`)."""
        return cls.from_params(arrays, meta)

    def to_params(self) -> tuple[dict[str, np.ndarray], dict]:
        """The state as ``(params, meta)`` for ``seqbook.io.save`` (no custom ``g``)."""
        if self.g is not _exp_neg:
            raise ValueError("only networks with the default context factor g can be saved")
        params = {
            "W_s": self.W_s,
            "W_f": self.W_f,
            "W_v": self.W_v,
            "M": self.M,
            "f": self.f,
            "alive": self.alive.astype(np.int8),
            "ctx": self.ctx,
            "stores": self.stores.astype(np.int8),
            "lo": self.lo if self.lo is not None else np.zeros(0),
            "span": self.span if self.span is not None else np.zeros(0),
        }
        for j, (w, s) in enumerate(zip(self.winners, self.sequences)):
            params[f"winners_{j}"] = w
            params[f"sequence_{j}"] = s
        meta = {
            "model_class": "SequenceMemory",
            "n_neurons": self.N,
            "dim": self.d,
            "K": self.K,
            "depth": self.D,
            "a_max": self.a_max,
            "a_min": self.a_min,
            "eta": self.eta,
            "beta": self.beta,
            "lam": self.lam,
            "eps": self.eps,
            "fixed_context": self.fixed_context,
            "scaling": self.scaling,
            "min_span": self.min_span,
            "on_overwrite": self.on_overwrite,
            "closed": list(self.closed),
            "n_overwrites": self.n_overwrites,
        }
        return params, meta

    @classmethod
    def from_params(cls, params: dict, meta: dict) -> SequenceMemory:
        """Rebuild a network from ``to_params()`` output."""
        # "model": the key of checkpoints written before the shared Checkpointable mixin
        kind = meta.get("model_class", meta.get("model"))
        if kind != "SequenceMemory":
            raise ValueError(f"expected a SequenceMemory checkpoint, got model_class {kind!r}")
        net = cls(
            meta["n_neurons"],
            meta["dim"],
            K=meta["K"],
            depth=meta["depth"],
            a_max=meta["a_max"],
            a_min=meta["a_min"],
            eta=meta["eta"],
            beta=meta["beta"],
            lam=meta["lam"],
            eps=meta["eps"],
            fixed_context=meta["fixed_context"],
            context_components=np.asarray(params["ctx"], dtype=int),
            scaling=meta["scaling"],
            min_span=meta["min_span"],
            on_overwrite=meta["on_overwrite"],
            W0=np.concatenate([params["W_s"], params["W_f"], params["W_v"]], axis=1),
        )
        net.M = np.array(params["M"], dtype=float)
        net.f = np.array(params["f"], dtype=float)
        net.alive = np.asarray(params["alive"]).astype(bool)
        if np.size(params["lo"]):
            net.lo, net.span = np.array(params["lo"]), np.array(params["span"])
        n_seq = len(meta["closed"])
        net.winners = [np.asarray(params[f"winners_{j}"], dtype=int) for j in range(n_seq)]
        net.sequences = [np.asarray(params[f"sequence_{j}"], dtype=float) for j in range(n_seq)]
        net.closed = [bool(c) for c in meta["closed"]]
        net.n_overwrites = int(meta["n_overwrites"])
        if "stores" in params:
            net.stores = np.asarray(params["stores"]).astype(bool)
        else:  # older checkpoints: the winners say which neurons hold something
            for w in net.winners:
                net.stores[np.asarray(w, dtype=int).ravel()] = True
        return net


def _exp_neg(d: np.ndarray) -> np.ndarray:
    """The default context factor g(d) = exp(-d) [recon]."""
    return np.exp(-d)
