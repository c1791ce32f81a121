"""The common tasks of chapter 13: one set of sequences on which every model is compared.

Each paper of this book tests its model on its own task. These tasks put the structures that
make sequences hard side by side, each as a :class:`BenchmarkTask` (sequences of states in the
original units, which of them are closed, the points where the present state alone does not tell
the next one, and — for a robot task — the world that executes a command):

=====================  =====================================================================
``figure_eight``       (a) a closed 1:2 Lissajous eight in the unit square; its crossing is a
                       repeated state with two different successors (Araújo & Barreto 2002,
                       §III-3, on a PUMA 560)
``shared_state``       (b) three open trajectories through one common state in their middle;
                       the shared item is followed by a different state in each
``goal_branching``     (c) three movements with an identical prefix that branch to three goals
                       (the structure of Tani et al. 2008, exp. 1: only the goal — the
                       intention — tells the branch)
``handwriting``        (d) 10 shapes of real human handwriting from the LASA data set
                       (``seqbook.tasks.lasa``), one demonstration each, resampled
``stochastic_branching`` (e) a sample path of a Markov chain over movement segments
                       (``seqbook.tasks.markov``): after the common segment the path branches
                       with fixed probabilities (Tani 2014, §III-D)
``puma_figure_eight``  (f) the PUMA 560 figure-eight of ``seqbook.tasks.araujo``: a model's
                       command (a 15-D state ``[p; θ; τ]``) is executed by the arm, which goes
                       to the commanded joint angles; the world's reading is the next input, and
                       the error is judged on the wrist position the arm reached
=====================  =====================================================================

The tasks know no model: ``seqbook.compare`` turns them into training data for each model and
measures what the models make of them.

Example
-------
>>> from seqbook.tasks import benchmarks
>>> task = benchmarks.figure_eight()
>>> task.n_seq, task.length, task.dim, task.closed
(1, 25, 2, (True,))
>>> [(p.seq, p.step) for p in task.ambiguous]        # the crossing, passed twice
[(0, 6), (0, 18)]
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from seqbook._checks import check_finite_array, check_int
from seqbook.tasks.minjerk import minjerk_profile

__all__ = [
    "STOCHASTIC",
    "AmbiguousPoint",
    "BenchmarkTask",
    "TASKS",
    "ambiguous_points",
    "available",
    "figure_eight",
    "goal_branching",
    "handwriting",
    "lobe",
    "make",
    "puma_figure_eight",
    "puma_world",
    "shared_state",
    "stochastic_branching",
]

#: two states closer than this (max-norm, original units) are "the same state"
SAME_STATE_TOL = 1e-9


@dataclass(frozen=True)
class AmbiguousPoint:
    """A state at which the present state alone does not tell the next one.

    Attributes
    ----------
    seq, step : int
        Where it occurs: ``sequences[seq][step]``.
    alternatives : tuple of (int, int)
        The other occurrences ``(seq', step')`` of the same state whose successor differs.
    """

    seq: int
    step: int
    alternatives: tuple[tuple[int, int], ...]


@dataclass(frozen=True)
class BenchmarkTask:
    """One common task: sequences of states and what makes them hard.

    Attributes
    ----------
    name : str
        Identifier (a key of :data:`TASKS`).
    title : str
        A short description for tables.
    sequences : ndarray, shape (n_seq, L, d)
        The sequences, original units; a closed one ends with its first state.
    closed : tuple of bool
        Whether each sequence is a cycle.
    labels : tuple of str
        A name for each sequence (a shape, a goal, a trajectory).
    judge : ndarray of int
        The components on which errors are measured (all, or the wrist position of the arm).
    ambiguous : tuple of AmbiguousPoint
        States with different successors (computed from ``sequences``).
    world : callable or None
        ``world(command) -> reading``, both (B, d) in original units: what a robot does with a
        command and what its sensors then read. ``None``: the command is the next state.
    branch_states : ndarray or None
        Stochastic tasks, shape (n_branches, d): a state inside each branch (to classify which
        branch a generated path took).
    chain : MarkovChain or None
        Stochastic tasks: the chain over the branches that drew the sequences.
    test_sequences : ndarray or None, shape (n_test, L, d)
        Other demonstrations of the same sequences (for recognition), with ``test_labels``
        (n_test,) the training sequence each one shows.
    source : str
        Where the task's structure comes from.
    """

    name: str
    title: str
    sequences: np.ndarray
    closed: tuple[bool, ...]
    labels: tuple[str, ...]
    judge: np.ndarray
    ambiguous: tuple[AmbiguousPoint, ...] = ()
    world: Callable[[np.ndarray], np.ndarray] | None = field(default=None, compare=False)
    branch_states: np.ndarray | None = None
    chain: object = field(default=None, compare=False)
    test_sequences: np.ndarray | None = None
    test_labels: np.ndarray | None = None
    source: str = ""

    @property
    def n_seq(self) -> int:
        return int(self.sequences.shape[0])

    @property
    def length(self) -> int:
        return int(self.sequences.shape[1])

    @property
    def dim(self) -> int:
        return int(self.sequences.shape[2])

    @property
    def stochastic(self) -> bool:
        return self.chain is not None

    def __repr__(self) -> str:
        kinds = "closed" if all(self.closed) else "open" if not any(self.closed) else "mixed"
        world = ", in a world" if self.world is not None else ""
        return (
            f"BenchmarkTask({self.name!r}: {self.n_seq} {kinds} sequence(s) of {self.length} "
            f"states, d={self.dim}, {len(self.ambiguous)} ambiguous point(s){world})"
        )


def _make(name, title, sequences, closed, labels, *, judge=None, world=None, source="",
          chain=None, branch_states=None, test_sequences=None,
          test_labels=None) -> BenchmarkTask:  # fmt: skip
    """Check the sequences and find their ambiguous points."""
    seqs = check_finite_array("sequences", sequences, ndim=3)
    n, L, d = seqs.shape
    closed = tuple(bool(c) for c in closed)
    if len(closed) != n or len(labels) != n:
        raise ValueError(f"need one closed flag and one label per sequence ({n})")
    for j, c in enumerate(closed):
        if c and np.max(np.abs(seqs[j, -1] - seqs[j, 0])) > SAME_STATE_TOL:
            raise ValueError(f"sequence {j} is marked closed but does not end at its first state")
    judge = np.arange(d) if judge is None else np.asarray(judge, dtype=int)
    return BenchmarkTask(
        name=name,
        title=title,
        sequences=seqs,
        closed=closed,
        labels=tuple(labels),
        judge=judge,
        ambiguous=ambiguous_points(seqs, closed),
        world=world,
        branch_states=branch_states,
        chain=chain,
        test_sequences=test_sequences,
        test_labels=None if test_labels is None else np.asarray(test_labels, dtype=int),
        source=source,
    )


def ambiguous_points(sequences, closed=None, tol: float = SAME_STATE_TOL) -> tuple:
    """The occurrences of states that recur (in any sequence) with a different successor.

    Parameters
    ----------
    sequences : ndarray, shape (n_seq, L, d)
    closed : sequence of bool, optional
        A closed sequence's last state (its first one again) is not an occurrence of its own.
    tol : float
        States (and successors) equal after rounding to a grid of ``tol`` are the same.

    Returns
    -------
    tuple of AmbiguousPoint
        Ordered by sequence and step.
    """
    seqs = check_finite_array("sequences", sequences, ndim=3)
    n, L, d = seqs.shape
    closed = (False,) * n if closed is None else tuple(closed)
    # every occurrence that has a successor: (seq, step), its state and its successor
    where = [(j, k) for j in range(n) for k in range(L - 1)]
    states = np.stack([seqs[j, k] for j, k in where])
    succ = np.stack([seqs[j, k + 1] for j, k in where])
    grid = lambda x: np.round(x / tol).astype(np.int64)  # noqa: E731 - a one-line key
    _, group = np.unique(grid(states), axis=0, return_inverse=True)
    group = group.ravel()
    succ_key = grid(succ)
    out = []
    for g in np.flatnonzero(np.bincount(group) > 1):
        members = np.flatnonzero(group == g)
        keys = succ_key[members]
        for a in members:
            alts = tuple(
                where[b] for b, kb in zip(members, keys) if b != a and np.any(kb != succ_key[a])
            )
            if alts:
                out.append(AmbiguousPoint(where[a][0], where[a][1], alts))
    return tuple(sorted(out, key=lambda p: (p.seq, p.step)))


# ---------------------------------------------------------------------------------------------
# (a) the figure-eight
# ---------------------------------------------------------------------------------------------
def figure_eight(n_states: int = 25, A: float = 0.35, B: float = 0.25) -> BenchmarkTask:
    """(a) A closed 1:2 Lissajous figure-eight in the unit square.

    ``x = 0.5 + A sin φ``, ``y = 0.5 + B sin 2φ``, ``φ = π/2 + 2π k / (n_states − 1)``: it
    starts at the tip of a lobe; with ``n_states − 1`` divisible by 4 the crossing (0.5, 0.5) is
    sampled on both passes, one repeated state whose successor lies in the other lobe each time.

    Parameters
    ----------
    n_states : int
        States including the closing one (a multiple of 4, plus 1: 25, 49, ...).
    A, B : float
        Half-widths along x and y.
    """
    n_states = check_int("n_states", n_states, 5)
    if (n_states - 1) % 4:
        raise ValueError(
            f"n_states - 1 must be divisible by 4 so that the crossing is sampled, got {n_states}"
        )
    phi = np.pi / 2 + 2 * np.pi * np.arange(n_states) / (n_states - 1)
    xy = np.stack([0.5 + A * np.sin(phi), 0.5 + B * np.sin(2 * phi)], axis=-1)
    xy[np.abs(np.sin(phi)) < 1e-9] = (0.5, 0.5)  # the crossing, exactly the same state
    xy[-1] = xy[0]
    return _make(
        "figure_eight", "(a) figure-eight with a crossing", xy[None], (True,), ("eight",),
        source="Araújo & Barreto 2002, §III-3 (a PUMA 560 eight); here in the plane",
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# (b) three trajectories sharing a state
# ---------------------------------------------------------------------------------------------
def _smooth_path(points: np.ndarray, n: int) -> np.ndarray:
    """``n`` states along the polyline ``points`` (m, d), each leg with a minimum-jerk-like
    time profile but passing the inner points without stopping (cubic Hermite, Catmull-Rom)."""
    m = len(points)
    P = np.concatenate([points[:1], points, points[-1:]])
    s = np.linspace(0.0, m - 1, n)
    seg = np.minimum(s.astype(int), m - 2)
    u = (s - seg)[:, None]
    p0, p1, p2, p3 = P[seg], P[seg + 1], P[seg + 2], P[seg + 3]
    # Catmull-Rom: passes every point, continuous velocity
    return 0.5 * (
        2 * p1
        + (-p0 + p2) * u
        + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u**2
        + (-p0 + 3 * p1 - 3 * p2 + p3) * u**3
    )


def shared_state(n_states: int = 13) -> BenchmarkTask:
    """(b) Three open trajectories that pass through one common state in their middle.

    Each runs from its own start through the centre (0.5, 0.5) — state ``n_states // 2`` of
    every trajectory, the same state bit for bit — to its own end, along a curve. At the shared
    state the successor differs in each trajectory; what came before tells which.

    Parameters
    ----------
    n_states : int
        States per trajectory (odd, >= 5).
    """
    n_states = check_int("n_states", n_states, 5)
    if n_states % 2 == 0:
        raise ValueError(f"n_states must be odd (the shared state in the middle), got {n_states}")
    c = np.array([0.5, 0.5])
    out = []
    for ang in np.deg2rad([90.0, 210.0, 330.0]):
        a = c + 0.4 * np.array([np.cos(ang), np.sin(ang)])  # start
        b = c + 0.4 * np.array([np.cos(ang + 2.4), np.sin(ang + 2.4)])  # end, off the line
        bend = c + 0.22 * np.array([np.cos(ang - 0.5), np.sin(ang - 0.5)])
        path = _smooth_path(np.stack([a, bend, c, b]), 2 * n_states - 1)
        # resample so that the centre is exactly the middle state
        first = path[: n_states + n_states // 2]
        k_c = int(np.argmin(np.linalg.norm(first - c, axis=1)))
        before = np.linspace(0, k_c, n_states // 2 + 1)
        after = np.linspace(k_c, len(path) - 1, n_states - n_states // 2)
        idx = np.concatenate([before, after[1:]])
        seq = np.stack([np.interp(idx, np.arange(len(path)), path[:, i]) for i in range(2)], -1)
        seq[n_states // 2] = c
        out.append(seq)
    return _make(
        "shared_state", "(b) three trajectories sharing a state", np.stack(out),
        (False,) * 3, ("up", "lower left", "lower right"),
        source="Araújo & Barreto 2002, §II (repeated and shared items)",
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# (c) goal branching after a common prefix
# ---------------------------------------------------------------------------------------------
GOALS = {"left": (0.15, 0.85), "centre": (0.5, 0.9), "right": (0.85, 0.85)}


def goal_branching(n_prefix: int = 8, n_branch: int = 8) -> BenchmarkTask:
    """(c) Three reaches with an identical prefix, then a branch to one of three goals.

    The prefix rises from (0.5, 0.1) to the branch point (0.5, 0.5) in ``n_prefix`` steps, a
    minimum-jerk profile (Flash & Hogan 1985) with the branch point passed at speed; each
    branch ends at rest at its goal after ``n_branch`` more steps. Nothing in the states before
    the branch point tells the goal: only an intention does (the learned initial state of
    Tani et al. 2008, exp. 1, a parametric bias, a fixed context).
    """
    n_prefix = check_int("n_prefix", n_prefix, 2)
    n_branch = check_int("n_branch", n_branch, 2)
    L = n_prefix + n_branch + 1
    tau = np.linspace(0.0, 1.0, L)
    s, _, _ = minjerk_profile(tau)
    split = s[n_prefix]
    start, branch = np.array([0.5, 0.1]), np.array([0.5, 0.5])
    out = []
    for goal in GOALS.values():
        g = np.asarray(goal)
        seq = np.empty((L, 2))
        # one minimum-jerk profile for the whole reach, the path bent at the branch point
        pre = s[: n_prefix + 1] / split
        seq[: n_prefix + 1] = start + pre[:, None] * (branch - start)
        post = (s[n_prefix:] - split) / (1.0 - split)
        seq[n_prefix:] = branch + post[:, None] * (g - branch)
        out.append(seq)
    seqs = np.stack(out)
    seqs[:, : n_prefix + 1] = seqs[0, : n_prefix + 1]  # the prefix identical bit for bit
    return _make(
        "goal_branching", "(c) goal branching after a common prefix", seqs, (False,) * 3,
        tuple(GOALS), source="Tani, Nishimoto & Paine 2008, exp. 1 (the structure)",
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# (d) real human handwriting (LASA)
# ---------------------------------------------------------------------------------------------
#: the 10 LASA shapes of the task (letters)
LASA_SHAPES = ("Angle", "CShape", "GShape", "JShape", "LShape", "NShape", "PShape", "RShape",
               "Sshape", "WShape")  # fmt: skip


def handwriting(n_points: int = 40, shapes=LASA_SHAPES, demo: int = 0,
                test_demo: int = 1) -> BenchmarkTask:  # fmt: skip
    """(d) A repertoire of 10 shapes of real human handwriting (LASA, Khansari-Zadeh & Billard
    2011), read by :func:`seqbook.tasks.lasa.load_lasa`.

    Demonstration ``demo`` of each shape, resampled to ``n_points`` points uniform in time, in
    the recording's millimetres. Every LASA recording ends at the origin, so the 10 shapes share
    their last state (as the three open trajectories of Araújo & Barreto do). Demonstration
    ``test_demo`` — another stroke of the same writer — is kept for recognition.
    """
    from seqbook.tasks.lasa import load_lasa

    n_points = check_int("n_points", n_points, 5)
    data = load_lasa(tuple(shapes), n_points=n_points)
    seqs = data.pos[:, demo].copy()
    seqs[:, -1] = 0.0  # the shared target, exactly
    test = data.pos[:, test_demo].copy()
    return _make(
        "handwriting", "(d) 10 shapes of human handwriting (LASA)", seqs,
        (False,) * len(shapes), data.names, test_sequences=test,
        test_labels=np.arange(len(shapes)),
        source="LASA handwriting set (Khansari-Zadeh & Billard 2011), as in Droniou et al. 2014",
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# (e) stochastic branching
# ---------------------------------------------------------------------------------------------
#: our chain over the two lobes: after the left lobe either lobe is equally likely; after the
#: right lobe the left one comes three times in four (cf. the 50 % and 25 % chains of Tani 2014)
LOBE_P = ((0.5, 0.5), (0.75, 0.25))
LOBE_STATES = 12


def lobe(side: int, n: int = LOBE_STATES) -> np.ndarray:
    """One loop of ``n`` states from the hub (0.5, 0.5) round the left (-1) or right (+1) lobe,
    a circle of radius 0.2 through the hub; the hub itself is state 0."""
    ang = 2 * np.pi * np.arange(n) / n
    cx = 0.5 + 0.2 * side
    # left lobe counter-clockwise from angle 0, right lobe clockwise from angle π: both leave
    # the hub upwards
    th = ang if side < 0 else np.pi - ang
    pts = np.stack([cx + 0.2 * np.cos(th), 0.5 + 0.2 * np.sin(th)], -1)
    pts[0] = (0.5, 0.5)
    return pts


def stochastic_branching(n_paths: int = 4, n_laps: int = 8, seed: int = 0,
                         P=LOBE_P) -> BenchmarkTask:  # fmt: skip
    """(e) Sample paths of a Markov chain over two lobes that meet at a hub.

    Every lap leaves the hub (0.5, 0.5), goes round the left or the right lobe
    (``LOBE_STATES`` states) and comes back; which lobe comes next is drawn from the
    :class:`seqbook.tasks.markov.MarkovChain` ``P`` over ("left", "right") — the structure of the
    stochastic transitions of Tani (2014, §III-D) on a drawing. The hub is an ambiguous state
    whose successor is a coin flip: a model can at best reproduce the probabilities.

    Parameters
    ----------
    n_paths : int
        Sample paths (sequences), each ``n_laps`` laps, the first lobe from the stationary
        distribution.
    seed : int
        Draws the paths.
    """
    from seqbook import config
    from seqbook.tasks.markov import MarkovChain

    n_paths = check_int("n_paths", n_paths)
    n_laps = check_int("n_laps", n_laps, 2)
    chain = MarkovChain(P, states=["left", "right"])
    lobes = chain.sample(n_laps, n_paths, rng=config.rng(seed))
    loops = [lobe(-1, LOBE_STATES), lobe(+1, LOBE_STATES)]
    seqs = np.stack([np.concatenate([loops[k] for k in row] + [loops[0][:1]]) for row in lobes])
    tips = np.array([[0.1, 0.5], [0.9, 0.5]])
    return _make(
        "stochastic_branching", "(e) stochastic branching at a hub", seqs, (False,) * n_paths,
        tuple(f"path {i + 1}" for i in range(n_paths)), chain=chain, branch_states=tips,
        source="Tani 2014, §III-D (stochastic transitions; the structure)",
    )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# (f) the PUMA 560 figure-eight, in the world
# ---------------------------------------------------------------------------------------------
def puma_world(command: np.ndarray) -> np.ndarray:
    """The PUMA 560 executes a command: it goes to the commanded joint angles and reads
    ``[p; θ; τ]`` there (wrist position by forward kinematics, quasi-static torques, the gravity
    load of the posture). ``command`` (B, 15) → reading (B, 15); only the joint angles of the
    command are used — a network that predicts a position inconsistent with its joint angles
    is judged by where the arm actually went."""
    from seqbook.robots import puma560 as pm
    from seqbook.tasks.arm import Q_SLICE

    cmd = check_finite_array("command", command, ndim=2, shape=(None, 15))
    q = np.ascontiguousarray(cmd[:, Q_SLICE])
    return np.hstack([pm.fkine(q)[:, :3, 3], q, pm.gravload(q)])


def puma_figure_eight(n_states: int = 25) -> BenchmarkTask:
    """(f) The PUMA 560 figure-eight of Araújo & Barreto (2002) with the arm in the loop.

    The eight of :func:`seqbook.tasks.araujo.figure_eight` (``n_states`` states, quasi-static
    torques, so the crossing is a repeated 15-D state). A model's command is executed by
    :func:`puma_world`; errors are judged on the wrist position the arm reached.
    """
    from seqbook.tasks import araujo
    from seqbook.tasks.arm import P_SLICE

    traj = araujo.figure_eight(n_states)
    x = traj.states()
    return _make(
        "puma_figure_eight", "(f) PUMA 560 figure-eight, the arm in the loop", x[None],
        (True,), ("eight",), judge=np.arange(15)[P_SLICE], world=puma_world,
        source="Araújo & Barreto 2002, §III-3, Fig. 8",
    )  # fmt: skip


#: task name -> factory (in table order); tasks whose library module has not landed are absent
TASKS: dict[str, Callable[[], BenchmarkTask]] = {
    "figure_eight": figure_eight,
    "shared_state": shared_state,
    "goal_branching": goal_branching,
    "handwriting": handwriting,
    "stochastic_branching": stochastic_branching,
    "puma_figure_eight": puma_figure_eight,
}


#: the tasks whose sequences are samples of a random process
STOCHASTIC = frozenset({"stochastic_branching"})


def available() -> tuple[str, ...]:
    """The names of the tasks, in table order."""
    return tuple(TASKS)


def make(name: str) -> BenchmarkTask:
    """The task ``name`` (a key of :data:`TASKS`) with its default settings."""
    if name not in TASKS:
        raise ValueError(f"unknown benchmark task {name!r}: expected one of {list(TASKS)}")
    return TASKS[name]()
