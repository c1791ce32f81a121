"""One learn / generate / recognise interface over every sequence model of the book.

A :class:`ModelAdapter` wraps one model class for the comparison of chapter 13:

- ``learn(task)`` trains (or, for the self-organising memory, stores) the task's sequences and
  returns the seconds it took;
- ``generate(index, n_steps, ...)`` runs the model in a closed loop from the first state of the
  sequences ``index``, each given its identity the way the model keeps one (a learned initial
  state, a parametric bias, a fixed context), through the task's world and a sensor;
- ``generate(..., start=, history=)`` starts from an intermediate state after a window of past
  states (teacher forced), the same window for every model;
- ``recognise(observed)`` says which training sequence each observed sequence is, by the
  model's own recognition (initial-state search, PB regression), or raises
  :class:`CannotRepresent` when the model has none;
- ``with_dead_units(fraction, rng)`` is a copy with that fraction of its units dead;
- ``memory()`` counts the numbers the model stores.

Gradient models work on states scaled per component to [0.1, 0.9] (the range the sigmoid
outputs of the Jordan-type networks reach); the self-organising memory scales its own inputs.
Everything else is in the original units of the task.

A model enters with a few lines: subclass :class:`NetAdapter`, write ``build`` (the network for
a task) and ``fault_units`` (the units that can die), and :func:`register` it::

    class ElmanAdapter(NetAdapter):
        name = "elman"
        def build(self, task, rng):
            return nn.CTRNN(task.dim, 32, task.dim, tau=1.0, n_seq=task.n_seq,
                            c0_units=range(8), rng=rng)
        def fault_units(self):
            return self.model.unit_groups()["hidden"]

    register(ElmanAdapter)
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from seqbook import nn
from seqbook._checks import check_finite_array, check_generator, check_int, check_scalar
from seqbook.compare.faults import dead_units_copy
from seqbook.selforg import SequenceMemory, recall
from seqbook.tasks.benchmarks import BenchmarkTask

__all__ = [
    "Budget",
    "CannotRepresent",
    "CTRNNAdapter",
    "GatedAdapter",
    "JordanAdapter",
    "MODELS",
    "MTRNNAdapter",
    "MTRNNSOMAdapter",
    "SOMCode",
    "ModelAdapter",
    "NetAdapter",
    "RNNPBAdapter",
    "SelfOrgAdapter",
    "Scaler",
    "make",
    "register",
]


class CannotRepresent(Exception):
    """The model has no way to do what was asked; ``str(e)`` is the reason."""


@dataclass(frozen=True)
class Budget:
    """What every gradient model gets (the same for all of them).

    Attributes
    ----------
    epochs : int
        Full-batch Adam updates.
    lr : float
        Adam's step size.
    mix : float
        Closed-loop mix ratio β of training (0 = teacher forcing; the fed-back prediction is
        part of the gradient).
    laps : int
        Closed sequences are trained over this many laps.
    recognition_iterations : int
        Steps of the recognition search (initial state or PB).
    recognition_lr : float
    """

    epochs: int = 2000
    lr: float = 0.01
    mix: float = 0.5
    laps: int = 2
    recognition_iterations: int = 150
    recognition_lr: float = 0.05

    def __post_init__(self):
        check_int("epochs", self.epochs)
        check_int("laps", self.laps)
        check_int("recognition_iterations", self.recognition_iterations)
        check_scalar("lr", self.lr, minimum=0.0, min_inclusive=False)
        check_scalar("recognition_lr", self.recognition_lr, minimum=0.0, min_inclusive=False)
        check_scalar("mix", self.mix, minimum=0.0, maximum=1.0)


class Scaler:
    """Per-component affine map of a task's states to [lo, hi] (constant components: shifted)."""

    def __init__(self, states: np.ndarray, lo: float = 0.1, hi: float = 0.9):
        flat = np.asarray(states, dtype=float).reshape(-1, np.shape(states)[-1])
        self.min = flat.min(axis=0)
        span = flat.max(axis=0) - self.min
        self.span = np.where(span > 1e-9, span, 1.0)
        self.lo, self.hi = float(lo), float(hi)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.lo + (self.hi - self.lo) * (np.asarray(x) - self.min) / self.span

    def inverse(self, z: np.ndarray) -> np.ndarray:
        return self.min + (np.asarray(z) - self.lo) / (self.hi - self.lo) * self.span


def _laps(seq: np.ndarray, closed: bool, laps: int) -> np.ndarray:
    """A closed sequence (last = first) repeated for ``laps`` laps: (laps (L-1) + 1, d)."""
    if not closed or laps == 1:
        return seq
    body = seq[:-1]
    return np.concatenate([np.tile(body, (laps, 1)), seq[:1]])


class ModelAdapter:
    """The common interface (see the module docstring). Subclasses set ``name`` and ``kind``."""

    name: str = ""
    kind: str = ""
    #: what the model keeps as a sequence's identity (for tables)
    identity: str = ""

    def __init__(self, *, seed: int = 0, budget: Budget | None = None):
        self.seed = int(seed)
        self.budget = Budget() if budget is None else budget
        if not isinstance(self.budget, Budget):
            raise TypeError(f"budget must be a Budget, got {type(self.budget).__name__}")
        self.task: BenchmarkTask | None = None

    def __repr__(self) -> str:
        what = "untrained" if self.task is None else f"learned {self.task.name!r}"
        return f"{type(self).__name__}({self.name}, {what})"

    # ---------------------------------------------------------------- interface
    def learn(self, task: BenchmarkTask) -> float:
        """Learn every sequence of ``task``; returns the wall-clock seconds of learning."""
        if not isinstance(task, BenchmarkTask):
            raise TypeError(f"task must be a BenchmarkTask, got {type(task).__name__}")
        self.task = task
        t0 = time.perf_counter()
        self._learn(task)
        return time.perf_counter() - t0

    def generate(self, index, n_steps: int, *, start=None, history=None, sense=None,
                 world: bool = True) -> np.ndarray:  # fmt: skip
        """Closed-loop generation, batched over the rows of ``index``.

        Parameters
        ----------
        index : int or array of int (B,)
            The training sequences to generate (each given its identity).
        n_steps : int
        start : ndarray (B, d), optional
            The first state (default: the first state of each sequence).
        history : ndarray (B, h, d), optional
            Past states before ``start``, oldest first, fed before it (a midway start).
        sense : callable, optional
            ``sense(reading) -> what the model sees``, (B, d) → (B, d) (sensor noise).
        world : bool
            Send the commands through the task's world (if it has one).

        Returns
        -------
        ndarray, shape (B, n_steps, d)
            The states reached (the world's readings before the sensor), original units.
        """
        task = self._need_task()
        idx = np.atleast_1d(np.asarray(index))
        if idx.dtype.kind not in "iu" or idx.ndim != 1 or idx.min() < 0 or idx.max() >= task.n_seq:
            raise ValueError(f"index must be sequence numbers in [0, {task.n_seq}), got {index!r}")
        n_steps = check_int("n_steps", n_steps)
        B, d = idx.size, task.dim
        x0 = task.sequences[idx, 0] if start is None else check_finite_array(
            "start", start, ndim=2, shape=(B, d))  # fmt: skip
        if history is not None:
            history = check_finite_array("history", history, ndim=3, shape=(B, None, d))
        plant = task.world if world else None
        return self._generate(idx, x0, n_steps, history=history, plant=plant, sense=sense)

    def recognise(self, observed) -> np.ndarray:
        """The training sequence each observed sequence (B, T, d) is (original units)."""
        task = self._need_task()
        obs = check_finite_array("observed", observed, ndim=3, shape=(None, None, task.dim))
        return self._recognise(obs)

    def with_dead_units(self, fraction: float, rng: np.random.Generator):
        """A copy in which ``round(fraction × units)`` units, drawn by ``rng``, are dead."""
        self._need_task()
        fraction = check_scalar("fraction", fraction, minimum=0.0, maximum=1.0)
        check_generator("rng", rng)
        return self._with_dead_units(fraction, rng)

    def memory(self) -> int:
        """The numbers the learned model stores (weights, initial states, PB, links)."""
        self._need_task()
        return self._memory()

    def n_units(self) -> int:
        """The units that can fail."""
        self._need_task()
        return self._n_units()

    # ---------------------------------------------------------------- helpers
    def _need_task(self) -> BenchmarkTask:
        if self.task is None:
            raise ValueError(f"{self.name}: call learn(task) first")
        return self.task

    def _learn(self, task):  # pragma: no cover - abstract
        raise NotImplementedError

    def _generate(self, idx, x0, n_steps, *, history, plant, sense):  # pragma: no cover
        raise NotImplementedError

    def _recognise(self, obs):  # pragma: no cover - abstract
        raise NotImplementedError

    def _with_dead_units(self, fraction, rng):  # pragma: no cover - abstract
        raise NotImplementedError

    def _memory(self):  # pragma: no cover - abstract
        raise NotImplementedError

    def _n_units(self):  # pragma: no cover - abstract
        raise NotImplementedError


# ---------------------------------------------------------------------------------------------
# the self-organising memory (Araújo & Barreto 2002)
# ---------------------------------------------------------------------------------------------
class SelfOrgAdapter(ModelAdapter):
    """``seqbook.selforg.SequenceMemory``: one-shot storage, recall with fixed and delay-line
    context (Araújo & Barreto 2002). ``N = 2 K × stored states`` neurons (those that store
    something are the units counted, and the ones that can fail), K = 3 redundant winners,
    memory depth D = 3; the winner at recall is the copy stored in the present context
    (``recognise="context"``, as chapter 02 runs it). Identity: the fixed context (the first
    state of a closed sequence, the last — the goal — of an open one)."""

    name = "selforg"
    kind = "self-organising, one shot"
    identity = "fixed context c_f"
    K, DEPTH = 3, 3
    RECALL = {"recognise": "context", "context_radius": 0.1}

    def _learn(self, task):
        n_items = task.n_seq * task.length  # every state, the closing one included
        # twice K × the states: a state that a later sequence repeats only approximately can
        # take fresh winners; neurons left free hold nothing and are not counted or broken
        self.net = SequenceMemory(
            2 * self.K * n_items, task.dim, K=self.K, depth=self.DEPTH, a_min=0.9, beta=1e3,
            eps=1e-6, rng=self.seed,
        )  # fmt: skip
        self.net.fit_scaling(task.sequences.reshape(-1, task.dim))
        for j in range(task.n_seq):
            self.net.learn([task.sequences[j]], closed=task.closed[j])

    def _fixed_context(self, idx):
        t = self.task
        return np.stack([t.sequences[j, 0] if t.closed[j] else t.sequences[j, -1] for j in idx])

    def _generate(self, idx, x0, n_steps, *, history, plant, sense):
        D = self.DEPTH
        if history is not None and history.shape[1] < D:
            raise ValueError(f"history must hold at least D = {D} states")
        if not self.net.alive.any():  # nothing left to recall: the plant stays where it is
            return np.repeat(np.asarray(x0, dtype=float)[:, None], n_steps, axis=1)
        r = recall(
            self.net, x0, n_steps, history=history, c_f=self._fixed_context(idx), plant=plant,
            sense=sense, **self.RECALL,
        )  # fmt: skip
        return r.states[:, 1:]

    def _recognise(self, obs):
        raise CannotRepresent(
            "the self-organising memory recalls a sequence from a state; it has no recognition "
            "of a whole observed sequence (Araújo & Barreto 2002)"
        )

    def _with_dead_units(self, fraction, rng):
        new = type(self)(seed=self.seed, budget=self.budget)
        new.task = self.task
        new.net = self.net.copy()
        used = np.flatnonzero(self.net.stores)
        n = int(round(fraction * used.size))
        if n:
            new.net.disable(rng.choice(used, n, replace=False))
        return new

    def _memory(self):
        n = self.net
        width = n.W_s.shape[1] + n.W_f.shape[1] + n.W_v.shape[1]
        return int(n.n_used * width + np.count_nonzero(n.M))

    def _n_units(self):
        return int(self.net.n_used)


# ---------------------------------------------------------------------------------------------
# gradient models (seqbook.nn)
# ---------------------------------------------------------------------------------------------
class NetAdapter(ModelAdapter):
    """The shared half of every ``seqbook.nn`` model: BPTT training with :class:`Budget`,
    closed-loop stepping (one Python loop over time, batched over runs), recognition by the
    model's initial-state search (or PB regression), dead units as weight masks.

    Subclasses write ``build(task, rng) -> model`` and ``fault_units() -> unit indices``; a
    model whose identity is not its initial state overrides ``_identity_state``.
    """

    kind = "recurrent net, BPTT"
    identity = "learned initial state c0"

    def build(self, task: BenchmarkTask, rng: np.random.Generator):  # pragma: no cover
        raise NotImplementedError

    def fault_units(self) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    # ---------------------------------------------------------------- learning
    def _learn(self, task):
        from seqbook import config

        self.scaler = self._coder(task)
        seqs = np.stack(
            [_laps(task.sequences[j], task.closed[j], self.budget.laps) for j in range(task.n_seq)]
        )
        self.model = self.build(task, config.rng(self.seed))
        self.history = nn.fit(
            self.model, nn.next_step_batch(self.scaler(seqs)), nn.Adam(self.budget.lr),
            epochs=self.budget.epochs, loss_kwargs={"mix": self.budget.mix},
        )  # fmt: skip

    def _coder(self, task):
        """The map from a task's states to the network's inputs (``__call__``) and back
        (``inverse``): per-component scaling to [0.1, 0.9]."""
        return Scaler(task.sequences)

    # ---------------------------------------------------------------- running
    def _identity_state(self, model, idx):
        """The state before the first step of sequences ``idx`` (their learned start)."""
        return model.initial_state(index=idx)

    def _neutral_state(self, model, idx):
        """The state of a run that knows nothing of its past (a midway start)."""
        B = idx.size
        n_c0 = model.c0_units.size
        if n_c0:
            return model.initial_state(B=B, c0=np.zeros((B, n_c0)))
        return model.initial_state(B=B)

    def _generate(self, idx, x0, n_steps, *, history, plant, sense):
        m, sc = self.model, self.scaler
        if history is None:
            state = self._identity_state(m, idx)
        else:
            state = self._neutral_state(m, idx)
            for k in range(history.shape[1]):  # the past window, teacher forced
                _, state = m.step(sc(history[:, k]), state, mix=0.0)
        x = sc(x0)
        out = np.empty((idx.size, n_steps, x0.shape[1]))
        for t in range(n_steps):
            y, state = m.step(x, state, mix=0.0)
            reading = sc.inverse(y)
            if plant is not None:
                reading = plant(reading)
            out[:, t] = reading
            seen = sense(reading) if sense is not None else reading
            x = sc(seen)
        return out

    # ---------------------------------------------------------------- recognition
    def _learned_codes(self):
        return self.model.params["c0"]

    def _search(self, obs_scaled):
        b = self.budget
        c0, _ = self.model.infer_initial_state(
            obs_scaled, iterations=b.recognition_iterations, lr=b.recognition_lr
        )
        return c0

    def _recognise(self, obs):
        code = self._search(self.scaler(obs))
        learned = self._learned_codes()
        d = np.linalg.norm(code[:, None] - learned[None], axis=-1)
        return np.argmin(d, axis=1)

    # ---------------------------------------------------------------- faults, size
    def _with_dead_units(self, fraction, rng):
        units = self.fault_units()
        n = int(round(fraction * units.size))
        dead = rng.choice(units, n, replace=False) if n else np.array([], dtype=int)
        new = type(self)(seed=self.seed, budget=self.budget)
        new.task, new.scaler, new.history = self.task, self.scaler, self.history
        new.model = dead_units_copy(self.model, dead)
        new.dead = np.sort(dead)
        return new

    def _memory(self):
        return int(sum(v.size for v in self.model.params.values()))

    def _n_units(self):
        return int(self.fault_units().size)


class CTRNNAdapter(NetAdapter):
    """``nn.CTRNN``: 32 leaky tanh units (τ = 2), linear readout, a learned initial potential
    of 8 units per sequence (Tani 2014, Eq. 3 and 8)."""

    name = "ctrnn"
    N_HIDDEN, TAU, N_C0 = 32, 2.0, 8

    def build(self, task, rng):
        return nn.CTRNN(
            task.dim, self.N_HIDDEN, task.dim, tau=self.TAU, n_seq=task.n_seq,
            c0_units=range(self.N_C0), rng=rng,
        )  # fmt: skip

    def fault_units(self):
        return self.model.unit_groups()["hidden"]


class JordanAdapter(NetAdapter):
    """``nn.JordanCTRNN`` (Tani, Nishimoto & Paine 2008, §3.1): 16 hidden, 16 integrated context
    units (τ = 2, α = 0.1), a learned initial context on 4 of them."""

    name = "jordan"
    N_HIDDEN, N_CONTEXT, N_C0 = 16, 16, 4

    def build(self, task, rng):
        return nn.JordanCTRNN(
            task.dim, self.N_HIDDEN, self.N_CONTEXT, tau=2.0, alpha=0.1, n_seq=task.n_seq,
            c0_units=range(self.N_C0), rng=rng,
        )  # fmt: skip

    def fault_units(self):
        g = self.model.unit_groups()
        return np.concatenate([g["hidden"], g["context"]])


class RNNPBAdapter(NetAdapter):
    """``nn.RNNPB`` (Tani & Ito 2003; Tani 2014, §II-A): 16 hidden, 16 context units, 3 PB
    units; the PB is the identity; recognition by PB regression."""

    name = "rnnpb"
    identity = "parametric bias PB"
    N_HIDDEN, N_CONTEXT, N_PB = 16, 16, 3

    def build(self, task, rng):
        return nn.RNNPB(
            task.dim, self.N_HIDDEN, self.N_CONTEXT, self.N_PB, n_seq=task.n_seq, rng=rng
        )

    def fault_units(self):
        g = self.model.unit_groups()
        return np.concatenate([g["hidden"], g["context"]])

    def _neutral_state(self, model, idx):
        # the PB is an intention held apart from the state: a midway start keeps it
        return model.initial_state(index=idx)

    def _learned_codes(self):
        return self.model.pb

    def _search(self, obs_scaled):
        b = self.budget
        pb, _ = self.model.regress_pb(
            obs_scaled, iterations=b.recognition_iterations, lr=10 * b.recognition_lr,
            optimizer="adam",
        )  # fmt: skip
        return pb


class MTRNNAdapter(NetAdapter):
    """``nn.MTRNN`` (Yamashita & Tani 2008; Tani 2014, §II-B): sigmoid I/O units (τ = 2),
    20 fast (τ = 5) and 8 slow (τ = 20) context units; the slow units' initial potentials are
    the identity. τ_slow = 20 instead of the paper's 70: our sequences last 17-49 steps."""

    name = "mtrnn"
    N_FAST, N_SLOW, TAU = 20, 8, (2.0, 5.0, 20.0)

    def build(self, task, rng):
        return nn.MTRNN(
            [("x", task.dim, "sigmoid")], n_fast=self.N_FAST, n_slow=self.N_SLOW,
            tau_io=self.TAU[0], tau_fast=self.TAU[1], tau_slow=self.TAU[2], n_seq=task.n_seq,
            c0_units="slow", rng=rng,
        )  # fmt: skip

    def fault_units(self):
        g = self.model.unit_groups()
        return np.concatenate([g["fast"], g["slow"]])


class SOMCode:
    """States → a Kohonen map's population code and back (Tani 2014, §II-B: the MTRNN's
    sparse I/O): ``q = softmax(−‖s − k_i‖² / σ)`` of the scaled state ``s``, and back
    ``Σ q_i k_i`` unscaled."""

    def __init__(self, scaler: Scaler, som, sigma: float):
        self.scaler, self.som, self.sigma = scaler, som, float(sigma)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.som.encode(self.scaler(x), sigma=self.sigma)

    def inverse(self, q: np.ndarray) -> np.ndarray:
        return self.scaler.inverse(self.som.decode(q))


class MTRNNSOMAdapter(MTRNNAdapter):
    """The MTRNN with the Kohonen-coded I/O of Tani (2014, §II-B, §III-C): a 6 × 6 map
    (``seqbook.nn.som.KohonenMap``) of the task's scaled states, fitted on the training data;
    the network reads and predicts the map's softmax code (σ = 0.01), one softmax group with
    the KL loss; the prediction is decoded as the expected prototype. The map's prototypes count
    in ``memory``; its fitting in ``train_seconds``."""

    name = "mtrnn_som"
    identity = "learned initial state of the slow units"
    SHAPE, SIGMA, SOM_EPOCHS = (6, 6), 0.01, 30

    def _coder(self, task):
        from seqbook import config
        from seqbook.nn.som import KohonenMap

        sc = Scaler(task.sequences)
        rng = config.rng(self.seed)
        som = KohonenMap(self.SHAPE, task.dim, rng=rng)
        som.fit(sc(task.sequences), n_epochs=self.SOM_EPOCHS, rng=rng)
        return SOMCode(sc, som, self.SIGMA)

    def build(self, task, rng):
        n = self.SHAPE[0] * self.SHAPE[1]
        return nn.MTRNN(
            [("x", n, "softmax")], n_fast=self.N_FAST, n_slow=self.N_SLOW,
            tau_io=self.TAU[0], tau_fast=self.TAU[1], tau_slow=self.TAU[2], n_seq=task.n_seq,
            c0_units="slow", rng=rng,
        )  # fmt: skip

    def _memory(self):
        return super()._memory() + int(self.scaler.som.prototypes.size)


class GatedAdapter(NetAdapter):
    """``nn.gated.GatedNet`` (Droniou, Ivaldi & Sigaud 2014): position → velocity through two
    gated (factored) layers, a memory trace, and a one-hot action code per sequence as the
    identity; recognition searches the code. Sizes ξ 12, factors 24, g 12, factors 24, ξ̃ 12;
    one step per control period (dt = 1), memory rate α = 0.1 (the paper's 0.02 is for its
    1000-point digits); trained like every other net here — end to end by the common budget,
    not by the paper's four stages."""

    name = "gated"
    identity = "action code a"
    SIZES = {"n_xi": 12, "n_fma": 24, "n_g": 12, "n_fg": 24, "n_xt": 12}

    def build(self, task, rng):
        from seqbook.nn.gated import GatedNet

        return GatedNet(
            task.dim, task.n_seq, **self.SIZES, alpha=0.1, dt=1.0, x_scale=1.0, v_scale=0.1,
            codes=np.eye(task.n_seq), rng=rng,
        )  # fmt: skip

    def fault_units(self):
        g = self.model.unit_groups()
        return np.concatenate([g["xi"], g["g"], g["xi_tilde"]])

    def _neutral_state(self, model, idx):
        # the action code is an intention held apart from the state: a midway start keeps it
        return model.initial_state(index=idx)

    def _learned_codes(self):
        return self.model.codes


#: model name -> adapter class, in table order
MODELS: dict[str, type[ModelAdapter]] = {}


def register(cls: type[ModelAdapter]) -> type[ModelAdapter]:
    """Add an adapter class to :data:`MODELS` under ``cls.name`` (usable as a decorator)."""
    if not (isinstance(cls, type) and issubclass(cls, ModelAdapter)) or not cls.name:
        raise TypeError(f"register needs a ModelAdapter subclass with a name, got {cls!r}")
    MODELS[cls.name] = cls
    return cls


for _cls in (
    SelfOrgAdapter,
    CTRNNAdapter,
    JordanAdapter,
    RNNPBAdapter,
    MTRNNAdapter,
    MTRNNSOMAdapter,
    GatedAdapter,
):
    register(_cls)


def make(name: str, *, seed: int = 0, budget: Budget | None = None) -> ModelAdapter:
    """A fresh adapter of the model ``name`` (a key of :data:`MODELS`)."""
    if name not in MODELS:
        raise ValueError(f"unknown model {name!r}: expected one of {list(MODELS)}")
    return MODELS[name](seed=seed, budget=budget)
