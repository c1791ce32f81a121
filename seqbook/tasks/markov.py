"""Continuous tutoring of stochastic action sequences: an object carried between places by a
Markov chain (Tani 2014, §III-D; Namikawa, Nishimoto & Tani 2011).

The humanoid's tutor repeats one action without pause: from the home posture both hands
*approach* the object, *grasp* it, *lift* it a little, *carry* it from the place where it lies
(``left``, ``centre`` or ``right`` of layout ``tani2014_chaos`` in
:mod:`seqbook.tasks.positions`) to one of the two other places, *put it down*, *release* it
and go back *home*; the next action starts at once. Which place comes next is drawn from a
stated Markov chain over the places; in the paper each of the two other places has
probability 50 %, and two variants lower P(right → centre) to 25 % and 12.5 %. Nothing in the
recorded sensation marks where one action ends and the next begins: the network has to find
the chunks itself. The labels (which transition, which primitive, from which place to which)
are kept for analysis only.

The parts:

``MarkovChain``
    a finite Markov chain with named states: ``sample``, ``stationary``, ``entropy_rate``,
    ``prob``, ``estimate`` / ``from_symbols`` (from observed symbols). Generic: chapter 13 uses it for abstract
    stochastic branching too.
``place_chain(p_right_centre)``, ``TUTORED``
    the paper's chains over the three places (``TUTORED``: the 50 %, 25 % and 12.5 % variants).
``plan_markov_tutoring``
    draws the place sequences and the tutor's variation (a ``MarkovPlan``, which holds the
    ``DemoPlan`` of :mod:`seqbook.tasks.tutor`).
``MarkovTutor``
    the tutor as a step-wise policy (``reset(world)``, ``act(t, sensation)``; a ``TutorPolicy``
    that also reports the current transition, primitive and places).
``markov_tutoring``
    plans, runs and records: a ``MarkovDemos``.
``place_sensation``, ``place_labels``, ``places_from_vision``
    where each place appears in the head angles (the robot's vision), which place each step
    looks at, and the sequence of places a (generated) vision sequence visits: how transitions are read off a network's
    motor imagery.

The primitives ``approach``, ``grasp``, ``lift``, ``put_down``, ``release`` and ``home`` come
from the registry of :mod:`seqbook.tasks.primitives`; the carry is built here because its
length differs from sequence to sequence (10 or 20 cm). Our choices (the paper gives no
numbers): the lift height (3 cm), the carry's durations (1.4 s for 10 cm, 2.0 s for 20 cm),
about 85 control steps of 0.1 s per transition at ``speed = 1`` (the paper's ≈ 125 steps:
``speed = 2/3``), the first place of each sequence drawn from the chain's stationary
distribution.

Examples
--------
>>> from seqbook.config import rng
>>> from seqbook.tasks.markov import TUTORED, markov_tutoring
>>> chain = TUTORED["p50"]
>>> chain.prob("right", "centre"), round(chain.entropy_rate(base=2), 3)
(0.5, 1.0)
>>> d = markov_tutoring(chain, 2, 3, rng(0))
>>> d.places.shape, d.sense.shape[2]  # 3 transitions: 4 places per sequence
((2, 4), 10)
>>> bool((d.final_places == d.places[:, -1]).all())  # judged in the world
True
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from seqbook._checks import (
    check_generator,
    check_in_range,
    check_int,
    check_nonnegative,
    check_positive,
)
from seqbook.dynamics import symbolic
from seqbook.robots import humanoid as hum
from seqbook.tasks.positions import object_positions
from seqbook.tasks.primitives import Context, Primitive, Segment, primitive
from seqbook.tasks.tutor import DemoPlan, Demos, TutorPolicy, plan_demonstrations, run_tutor

__all__ = [
    "PHASES",
    "PLACES",
    "TUTORED",
    "MarkovChain",
    "MarkovDemos",
    "MarkovPlan",
    "MarkovTutor",
    "markov_tutoring",
    "place_chain",
    "place_labels",
    "place_sensation",
    "places_from_vision",
    "plan_markov_tutoring",
]

#: the places of layout ``tani2014_chaos``, in state order
PLACES: tuple[str, ...] = ("left", "centre", "right")
#: the primitives of one transition, in order
PHASES: tuple[str, ...] = ("approach", "grasp", "lift", "carry", "put_down", "release", "home")
#: our choice: lift height [m] before the carry
LIFT_HEIGHT = 0.03
#: our choice: carry duration [s] for 10 cm; longer carries take ``sqrt(d / 10 cm)`` times it
CARRY_DURATION = 1.4


# ---------------------------------------------------------------------------------------------
# Markov chains
# ---------------------------------------------------------------------------------------------
class MarkovChain:
    """A finite Markov chain with named states.

    Parameters
    ----------
    P : array_like, shape (k, k)
        Transition matrix, ``P[i, j] = Pr(s_{t+1} = j | s_t = i)``: non-negative, rows sum to 1.
    states : sequence of str, optional
        State names (default ``"0"``, ``"1"``, ...).

    Examples
    --------
    >>> import numpy as np
    >>> from seqbook.tasks.markov import MarkovChain
    >>> coin = MarkovChain([[0.5, 0.5], [0.5, 0.5]], states=["H", "T"])
    >>> coin.stationary().round(6).tolist(), round(coin.entropy_rate(base=2), 6)
    ([0.5, 0.5], 1.0)
    >>> s = coin.sample(1000, 2, rng=np.random.default_rng(0))
    >>> s.shape, abs(coin.estimate(s).prob("H", "T") - 0.5) < 0.05
    ((2, 1000), True)
    """

    def __init__(self, P, states=None):
        try:
            P = np.array(P, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"P must be a square array of numbers, got {P!r}") from None
        if P.ndim != 2 or P.shape[0] != P.shape[1] or P.shape[0] < 1:
            raise ValueError(f"P must be a square matrix (k, k), got shape {P.shape}")
        if not np.all(np.isfinite(P)) or np.any(P < 0):
            raise ValueError("P must have finite, non-negative entries")
        if not np.allclose(P.sum(axis=1), 1.0, atol=1e-9):
            raise ValueError(f"the rows of P must sum to 1, got row sums {P.sum(axis=1).tolist()}")
        k = P.shape[0]
        states = tuple(str(i) for i in range(k)) if states is None else tuple(states)
        if len(states) != k or len(set(states)) != k or not all(isinstance(s, str) for s in states):
            raise ValueError(f"states must be {k} distinct str, got {states!r}")
        P.setflags(write=False)
        self.P = P
        self.states = states

    @property
    def k(self) -> int:
        """Number of states."""
        return self.P.shape[0]

    def __repr__(self) -> str:
        rows = "; ".join(
            f"{a}→" + ",".join(f"{b}:{p:.3g}" for b, p in zip(self.states, r) if p > 0)
            for a, r in zip(self.states, self.P)
        )
        return f"MarkovChain(k={self.k}: {rows})"

    def index(self, state) -> int:
        """The index of a state given by name or index."""
        if isinstance(state, str):
            if state not in self.states:
                raise ValueError(f"unknown state {state!r}: expected one of {self.states}")
            return self.states.index(state)
        i = check_int("state", state, 0)
        if i >= self.k:
            raise ValueError(f"state index must be < {self.k}, got {i}")
        return i

    def prob(self, a, b) -> float:
        """``Pr(next = b | now = a)`` (states by name or index)."""
        return float(self.P[self.index(a), self.index(b)])

    def stationary(self) -> np.ndarray:
        """The stationary distribution ``pi = pi P``, shape (k,)."""
        return symbolic.stationary_distribution(self.P)

    def entropy_rate(self, base: float = np.e) -> float:
        """``h = -sum_i pi_i sum_j P_ij log P_ij`` (nats; ``base=2``: bits per transition)."""
        check_positive("base", base)
        return symbolic.markov_entropy_rate(self.P, base=base)

    def sample(
        self, n_steps: int, n_chains: int = 1, *, s0=None, rng: np.random.Generator | None = None
    ) -> np.ndarray:
        """``n_chains`` state sequences of ``n_steps`` states, shape (n_chains, n_steps).

        ``s0`` (names or indices, shape (n_chains,)) fixes the first states; by default they
        are drawn from the stationary distribution.
        """
        n_steps = check_int("n_steps", n_steps)
        n_chains = check_int("n_chains", n_chains)
        rng = np.random.default_rng(0) if rng is None else check_generator("rng", rng)
        if s0 is not None:
            s0 = np.broadcast_to(np.asarray(s0, dtype=object), (n_chains,))
            s0 = np.array([self.index(s) for s in s0], dtype=int)
        return symbolic.sample_markov_chain(self.P, n_steps, n_chains, s0=s0, rng=rng)

    @classmethod
    def from_symbols(cls, symbols, states=None, *, k: int | None = None) -> MarkovChain:
        """The maximum-likelihood chain of observed state sequences (pooled over rows).

        ``symbols``: int array (T,) or (B, T) with ``k`` (or ``len(states)``) states. States
        never left get a self-loop (no data says where they go); the counts are in ``.counts``.
        """
        k = len(states) if states is not None else k
        C = symbolic.transition_counts(symbols, k).astype(float)
        rows = C.sum(axis=1, keepdims=True)
        P = np.where(rows > 0, C / np.where(rows > 0, rows, 1.0), np.eye(C.shape[0]))
        chain = cls(P, states)
        chain.counts = C.astype(int)
        return chain

    def estimate(self, symbols) -> MarkovChain:
        """The chain over this chain's states estimated from ``symbols`` (see ``from_symbols``)."""
        return type(self).from_symbols(symbols, self.states)

    def symbols(self, indices) -> str | list:
        """State names of an index array (a list, or a list of lists for a batch)."""
        a = np.asarray(indices, dtype=int)
        names = np.array(self.states, dtype=object)
        return names[a].tolist()


def place_chain(p_right_centre: float = 0.5, p_branch: float = 0.5) -> MarkovChain:
    """The paper's chain over ``PLACES``: from each place the object goes to one of the two
    others; from ``left`` and ``centre`` with probabilities ``p_branch`` (to the lower-index
    other place: ``left → centre``, ``centre → left``) and ``1 - p_branch``; from ``right`` to
    ``centre`` with ``p_right_centre`` and to ``left`` with the rest.

    Tani 2014, §III-D: ``p_branch = 0.5`` and ``p_right_centre`` 0.5, 0.25 or 0.125 (Fig. 15).
    """
    p = check_in_range("p_right_centre", p_right_centre, 0.0, 1.0)
    q = check_in_range("p_branch", p_branch, 0.0, 1.0)
    P = [[0.0, q, 1.0 - q], [q, 0.0, 1.0 - q], [1.0 - p, p, 0.0]]
    return MarkovChain(P, PLACES)


#: the tutored chains: P(right → centre) = 50 % (the paper's main task), 25 % and 12.5 %
TUTORED: dict[str, MarkovChain] = {
    "p50": place_chain(0.5),
    "p25": place_chain(0.25),
    "p12": place_chain(0.125),
}


# ---------------------------------------------------------------------------------------------
# the tutor
# ---------------------------------------------------------------------------------------------
def _carry(dest_xy: np.ndarray, j: int, duration: float) -> Primitive:
    """Carry the held object to ``dest_xy[:, j]`` (per sequence): both hands shift by the
    distance from where the object is now to there (so drift does not accumulate)."""

    def make(ctx: Context):
        d = dest_xy[:, j] - ctx.obj[:, :2]  # (B, 2)
        end = ctx.cmd.copy()
        end[..., :2] += d[:, None, :]
        return None, end

    return Primitive("carry", (Segment(make, duration),))


@dataclass(frozen=True)
class MarkovPlan:
    """Everything a batch of Markov tutoring sequences draws, fixed before it runs.

    Attributes
    ----------
    demo : DemoPlan
        The tutor's plan (primitives, durations, waypoint noise) for all transitions.
    chain : MarkovChain
    places : ndarray of int, shape (B, n_transitions + 1)
        The place (index into ``PLACES``) before each transition and after the last.
    place_xy : ndarray, shape (B, n_transitions + 1, 2)
        Where the object is put each time [m] (the layout's place plus a small jitter).
    layout : str
    """

    demo: DemoPlan
    chain: MarkovChain
    places: np.ndarray
    place_xy: np.ndarray
    layout: str

    @property
    def B(self) -> int:
        return self.demo.B

    @property
    def T(self) -> int:
        return self.demo.T

    @property
    def n_transitions(self) -> int:
        return self.places.shape[1] - 1

    def make_world(self) -> hum.HumanoidWorld:
        """A fresh world with every object at its sequence's first place."""
        return self.demo.make_world()


def plan_markov_tutoring(
    chain: MarkovChain,
    n_sequences: int,
    n_transitions: int,
    rng: np.random.Generator,
    *,
    start=None,
    layout: str = "tani2014_chaos",
    speed: float = 1.0,
    lift_height: float = LIFT_HEIGHT,
    place_sigma: float = 0.003,
    timing: float = 0.1,
    noise: float = 0.002,
    gain: float = 1.0,
) -> MarkovPlan:
    """Draw the place sequences and the tutor's variation of a batch of tutoring sequences.

    Parameters
    ----------
    chain : MarkovChain
        Over the places of ``layout`` (states named like them, e.g. ``place_chain(0.25)``).
        A chain with self-loops is refused: staying put is not a transition.
    n_sequences, n_transitions : int
        Batch size ``B`` and transitions per sequence (paper: 24 × 20).
    rng : numpy.random.Generator
        Draws, in order: the place sequences, the jitter of the places, the tutor's timing
        and waypoint noise (``plan_demonstrations``).
    start : str, int or sequence, optional
        The first place of every sequence (default: from the chain's stationary distribution).
    layout : str
        A layout of ``seqbook.tasks.positions`` whose place names are the chain's states.
    speed : float
        Durations divided by this (1: ≈ 85 steps per transition; the paper's ≈ 125: 2/3).
    lift_height : float
        How high the object is lifted before it is carried [m].
    place_sigma : float
        Standard deviation [m] of the jitter of every place the object is put down at.
    timing, noise, gain
        As for ``seqbook.tasks.tutor.demonstrations``.

    Returns
    -------
    MarkovPlan
    """
    if not isinstance(chain, MarkovChain):
        raise TypeError(f"chain must be a MarkovChain, got {type(chain).__name__}")
    check_generator("rng", rng)
    B = check_int("n_sequences", n_sequences)
    n_tr = check_int("n_transitions", n_transitions)
    speed = check_positive("speed", speed)
    lift_height = check_nonnegative("lift_height", lift_height)
    place_sigma = check_nonnegative("place_sigma", place_sigma)
    names, xy = object_positions(layout)
    if set(chain.states) != set(names) or len(names) != chain.k:
        raise ValueError(
            f"the chain's states {chain.states} must be the places of layout {layout!r}: {names}"
        )
    if np.any(np.diag(chain.P) > 0):
        raise ValueError("the chain must not stay at a place (P[i, i] > 0): every step carries")
    order = [names.index(s) for s in chain.states]
    xy = xy[order]  # coordinates in the chain's state order
    s0 = None if start is None else start
    places = chain.sample(n_tr + 1, B, s0=s0, rng=rng)  # (B, n_tr + 1)
    jitter = np.clip(rng.normal(0.0, 1.0, (B, n_tr + 1, 2)), -2.5, 2.5) * place_sigma
    place_xy = xy[places] + jitter
    prims = []
    for j in range(n_tr):
        prims += [
            primitive("approach", speed=speed),
            primitive("grasp", speed=speed),
            primitive("lift", height=lift_height, speed=speed),
            _carry(place_xy, j + 1, CARRY_DURATION / speed),
            primitive("put_down", speed=speed),
            primitive("release", speed=speed),
            primitive("home", speed=speed),
        ]
    demo = plan_demonstrations(
        prims,
        B,
        rng,
        object_xy=place_xy[:, 0],
        object_sigma=0.0,
        timing=timing,
        noise=noise,
        gain=gain,
    )
    # the carries last sqrt(distance / 10 cm) times their nominal duration (our choice)
    dist = np.linalg.norm(np.diff(place_xy, axis=1), axis=-1)  # (B, n_tr)
    is_carry = np.array([demo.primitives[i].name == "carry" for i, _ in demo.segments])
    steps = demo.steps.copy()
    factor = np.sqrt(np.maximum(dist, 0.02) / 0.10)
    steps[:, is_carry] = np.maximum(2, np.rint(steps[:, is_carry] * factor)).astype(int)
    starts = np.concatenate([np.zeros((B, 1), int), np.cumsum(steps, axis=1)], axis=1)
    demo = replace(demo, steps=steps, starts=starts, lengths=starts[:, -1] + 1)
    return MarkovPlan(demo=demo, chain=chain, places=places, place_xy=place_xy, layout=layout)


class MarkovTutor(TutorPolicy):
    """The Markov tutor as a step-wise policy: ``reset(world)``, then ``act(t, sensation)``.

    A ``TutorPolicy`` of the plan's ``DemoPlan`` (so ``seqbook.loop`` runs it like any tutor);
    after each ``act`` it also tells, for analysis only:

    Attributes
    ----------
    transition : ndarray of int, shape (B,)
        Which transition is under way (0 … n_transitions − 1).
    phase : ndarray of int, shape (B,)
        Which primitive of it (index into ``PHASES``).
    origin, destination : ndarray of int, shape (B,)
        The transition's places (indices into ``plan.chain.states``).

    Examples
    --------
    >>> from seqbook.config import rng
    >>> from seqbook.tasks.markov import PHASES, TUTORED, MarkovTutor, plan_markov_tutoring
    >>> plan = plan_markov_tutoring(TUTORED["p50"], 2, 2, rng(0))
    >>> world, policy = plan.make_world(), MarkovTutor(plan)
    >>> policy.reset(world)
    >>> for t in range(plan.T):
    ...     _ = world.step(policy.act(t, world.sense()))
    >>> policy.transition.tolist(), [PHASES[p] for p in policy.phase]
    ([1, 1], ['home', 'home'])
    """

    def __init__(self, plan: MarkovPlan, *, ik_iter: int = 30):
        if not isinstance(plan, MarkovPlan):
            raise TypeError(
                f"plan must be a MarkovPlan (from plan_markov_tutoring), got {type(plan).__name__}"
            )
        super().__init__(plan.demo, ik_iter=ik_iter)
        self.markov = plan

    def __repr__(self) -> str:
        m = self.markov
        return (
            f"MarkovTutor(B={self.B}, n_transitions={m.n_transitions}, T={m.T}, chain={m.chain!r})"
        )

    def act(self, t: int, sensation=None) -> np.ndarray:
        q = super().act(t, sensation)
        n = len(PHASES)
        self.transition = self.label // n
        self.phase = self.label % n
        rows = np.arange(self.B)
        self.origin = self.markov.places[rows, self.transition]
        self.destination = self.markov.places[rows, self.transition + 1]
        return q


@dataclass
class MarkovDemos:
    """A recorded batch of Markov tutoring sequences.

    Attributes
    ----------
    demos : Demos
        Everything the humanoid tutor records (``sense`` (B, T, 10), ``mask``, ``labels``, ...).
    places : ndarray of int, shape (B, n_transitions + 1)
        The tutored place sequence of each row.
    transition : ndarray of int, shape (B, T)
        Transition under way at each step (analysis only; -1 after the end of a row).
    phase : ndarray of int, shape (B, T)
        Primitive under way (index into ``PHASES``; -1 after the end of a row).
    final_places : ndarray of int, shape (B,)
        The place nearest to where the object lies at the end (judged in the world).
    plan : MarkovPlan
    """

    demos: Demos
    places: np.ndarray
    transition: np.ndarray
    phase: np.ndarray
    final_places: np.ndarray
    plan: MarkovPlan

    @property
    def sense(self) -> np.ndarray:
        """Sensations (B, T, 10): head pan and tilt (vision), 8 arm joints; in [0, 1]."""
        return self.demos.sense

    @property
    def mask(self) -> np.ndarray:
        return self.demos.mask

    @property
    def lengths(self) -> np.ndarray:
        return self.demos.lengths

    @property
    def chain(self) -> MarkovChain:
        return self.plan.chain


def markov_tutoring(
    chain: MarkovChain, n_sequences: int, n_transitions: int, rng: np.random.Generator, **kwargs
) -> MarkovDemos:
    """Plan, run and record ``n_sequences`` continuous tutoring sequences (one batched world).

    Parameters as for ``plan_markov_tutoring`` (``kwargs``: ``start``, ``layout``, ``speed``,
    ``lift_height``, ``place_sigma``, ``timing``, ``noise``, ``gain``).

    Returns
    -------
    MarkovDemos
    """
    plan = plan_markov_tutoring(chain, n_sequences, n_transitions, rng, **kwargs)
    demos = run_tutor(plan.demo)
    n = len(PHASES)
    on = demos.mask
    transition = np.where(on, demos.labels // n, -1)
    phase = np.where(on, demos.labels % n, -1)
    names, xy = object_positions(plan.layout)
    xy = xy[[names.index(s) for s in chain.states]]
    end = demos.final["obj_pos"][:, :2]
    final = np.argmin(np.linalg.norm(end[:, None] - xy[None], axis=-1), axis=1)
    return MarkovDemos(
        demos=demos,
        places=plan.places,
        transition=transition,
        phase=phase,
        final_places=final,
        plan=plan,
    )


# ---------------------------------------------------------------------------------------------
# reading places off vision
# ---------------------------------------------------------------------------------------------
def place_sensation(layout: str = "tani2014_chaos", states=PLACES) -> np.ndarray:
    """The head angles (scaled like ``HumanoidWorld.sense()[..., :2]``) that look at an object
    resting at each place, shape (k, 2): where the places are in the robot's vision."""
    names, xy = object_positions(layout, names=states)
    world = hum.HumanoidWorld(len(names), object_xy=xy)
    centre = np.concatenate([xy, world.rest_z(xy)[:, None]], axis=1)
    head = hum.look_at(centre)
    joints = np.concatenate([head, np.broadcast_to(hum.HOME, (len(names), 8))], axis=1)
    return hum.scale_joints(joints)[:, :2]


def _check_vision(vision) -> np.ndarray:
    v = np.asarray(vision, dtype=float)
    if v.ndim not in (2, 3) or v.shape[-1] != 2:
        raise ValueError(f"vision must have shape (T, 2) or (B, T, 2), got {np.shape(vision)}")
    if not np.all(np.isfinite(v)):
        raise ValueError("vision must be finite")
    return v


def place_labels(vision, centres=None, *, tol: float | None = None) -> np.ndarray:
    """The place each step looks at: the index of the nearest place by head pan when within
    ``tol`` of it, else -1 (between places, e.g. while the object is carried).

    Parameters
    ----------
    vision : array_like, shape (..., T, 2)
        Scaled head pan and tilt (``sense[..., :2]``), tutored or generated.
    centres : array_like, shape (k, 2), optional
        ``place_sensation()`` by default.
    tol : float, optional
        Largest pan distance from a place (default: a quarter of the smallest pan distance
        between two places).

    Returns
    -------
    ndarray of int, shape (..., T)
    """
    v = _check_vision(vision)
    c = place_sensation() if centres is None else np.asarray(centres, dtype=float)
    if c.ndim != 2 or c.shape[1] != 2 or c.shape[0] < 2:
        raise ValueError(f"centres must have shape (k >= 2, 2), got {c.shape}")
    pan = c[:, 0]
    gaps = np.abs(pan[:, None] - pan[None])[~np.eye(len(pan), dtype=bool)]
    tol = 0.25 * gaps.min() if tol is None else check_positive("tol", tol)
    d = np.abs(v[..., 0, None] - pan)  # (..., T, k)
    near = np.argmin(d, axis=-1)
    return np.where(np.take_along_axis(d, near[..., None], -1)[..., 0] <= tol, near, -1)


def places_from_vision(
    vision, centres=None, *, min_dwell: int = 15, tol: float | None = None, mask=None
) -> list[np.ndarray]:
    """The places a vision sequence visits, in order (immediate repeats collapsed).

    A step is *at* place ``i`` when ``place_labels`` says so; a *visit* is a run of at least
    ``min_dwell`` such steps (a carried object passes the centre on its way from left to right
    without stopping there; our choice: 15 steps, 1.5 s, about a fifth of the time the object
    rests at a place).

    Parameters
    ----------
    vision : array_like, shape (T, 2) or (B, T, 2)
        Scaled head pan and tilt (``sense[..., :2]``), tutored or generated.
    centres, tol
        As for ``place_labels``.
    min_dwell : int
    mask : array_like of bool, shape (B, T), optional
        Steps that count (e.g. ``Demos.mask``).

    Returns
    -------
    list of ndarray of int
        One array of place indices per sequence (lengths differ).
    """
    v = _check_vision(vision)
    if v.ndim == 2:
        v = v[None]
    min_dwell = check_int("min_dwell", min_dwell)
    at = place_labels(v, centres, tol=tol)
    if mask is not None:
        m = np.asarray(mask, dtype=bool)
        if m.shape != at.shape:
            raise ValueError(f"mask must have shape {at.shape}, got {m.shape}")
        at = np.where(m, at, -1)
    out = []
    for row in at:  # run-length encoding of each sequence (numpy over time)
        edge = np.flatnonzero(np.r_[True, row[1:] != row[:-1]])
        length = np.diff(np.r_[edge, row.size])
        sym = row[edge]
        keep = (sym >= 0) & (length >= min_dwell)
        out.append(symbolic.collapse_repeats(sym[keep]).astype(int))
    return out
