"""Genomes of CTRNN navigators and their fitness in the T-maze (Paine & Tani 2005).

A genome holds everything the papers evolve (Tani, Nishimoto & Paine 2008, §5.1; after Paine &
Tani 2005): the connection weights allowed by a layout's masks (recurrent and sensor
weights), every neuron's bias, every neuron's time constant, and ``n_states`` initial states of
the task neurons. One individual is run from home once per initial state; its fitness is the
number of **distinct goals** (of 8) those runs reach.

Our choices (the papers give none of these):

* gene ranges (``RANGES``): weights and biases in [−5, 5]; ``log τ`` uniform in
  [log 1, log 100] (τ in time steps of 0.1 s: 0.1 s to 10 s); task-neuron initial
  *activations* in [0.05, 0.95] (held as potentials ``log(a / (1 − a))``); the other neurons
  start at potential 0;
* the motor units: motor neuron ``i`` drives wheel ``i`` through
  ``speed = max_speed (2 σ(MOTOR_GAIN (a_i − 1/2)) − 1)`` (fixed gain 6, not evolved);
* episodes of ``n_steps = 350`` steps (35 s; the farthest goal is ≈ 2.9 m away, ≥ 20 s at the
  top speed);
* the fitness adds a tie-breaker smaller than one goal, ``shaping × mean progress``, with
  ``progress`` (:func:`progress`) the share of a route from home to a goal that a run covered
  along the corridors before it ended (at its furthest point); ``shaping = 0`` gives the
  papers' fitness exactly. The reported goal counts never include it. (Last session's
  tie-breaker was the deepest branch level entered, 0-3; with collisions ending the runs it is
  flat for every robot that crashes before the first turn — almost every random network. One
  bottleneck run, seed 1, 40 generations × 40: 1 goal with the depth tie-breaker, 7 with this
  one.)
  ``Fitness(tie_break="coverage")`` swaps it for :func:`coverage`, the share of the corridors
  that the runs of one genome entered together (a screen of session 12, 2026-12-18, not
  adopted: on the book's first 6 seeds it gave 0.50 and 1.50 goals for the bottleneck and the
  standard network, against 0.83 and 1.33 with ``progress``; see ``paine2005_evolution``).

Our reading of the task (Tani, Nishimoto & Paine 2008, §5.1-5.2): the lower level must do
"collision-free maneuvering", and Fig. 17 counts a collision with the walls as an outcome of its
own, beside the left and the right turn. So **a collision ends the run** (``STOP_ON_COLLISION``):
from its first wall contact on, the robot stays where it touched, and only the path up to it is
judged. (Without this rule the walls of our world, frictionless as pymunk's contact solver
makes them, let a robot slide along them round every corner: the evolved robots of both
networks touched a wall about half of the time, bumping their way to 7 of the 8 goals, and
where a robot presses into a corner the twin's exact contact solution and pymunk's iterative
one part — the replay disagreements came from such contacts. Collision-free runs are identical
in the two simulators, to 1e-10 m.)
"""

from __future__ import annotations

import numpy as np

from seqbook.robots.controllers import (
    CTRNNController,
    Layout,
    bottleneck_layout,
    fully_connected_layout,
)
from seqbook.robots.mobile import TURN_STRINGS, run_maze
from seqbook.robots.mobile_batch import BatchMaze

__all__ = [
    "RANGES",
    "MOTOR_GAIN",
    "REACTIVE_TAU",
    "reactive_layout",
    "STOP_ON_COLLISION",
    "stop_at_collision",
    "NetworkGenome",
    "layout_for",
    "Episodes",
    "run_episodes",
    "goals_fitness",
    "Fitness",
    "task_code_controllers",
    "reliable_goals",
    "first_turn",
    "progress",
    "coverage",
    "COVERAGE_BIN",
    "TIE_BREAKS",
    "pymunk_goals",
    "pymunk_episodes",
]

#: gene ranges (our choice, see the module docstring)
RANGES = {"weight": (-5.0, 5.0), "bias": (-5.0, 5.0), "log_tau": (0.0, float(np.log(100.0))),
          "task_a0": (0.05, 0.95)}  # fmt: skip
#: gain of the fixed neuron → motor-unit mapping
MOTOR_GAIN = 6.0
#: episode length in steps (dt = 0.1 s)
N_STEPS = 350
#: a wall contact ends the run (see the module docstring)
STOP_ON_COLLISION = True


def reactive_layout(n_sensors: int = 8) -> Layout:
    """A purely **reactive** navigator for the diagnostic of ``paine2005_evolution`` (not a
    network of the papers): 9 neurons numbered as the standard network's (0, 1 motor, 2-6
    hidden, 7, 8 task), wired feed-forward only (sensors → hidden and motor; task → hidden and
    motor; hidden → motor; no loop, no self-connection). :class:`NetworkGenome` gives it
    τ = 1 step for every neuron (:data:`REACTIVE_TAU`), so a neuron is its input one step ago
    and no neuron keeps a memory: with the task neurons held at a constant code
    (``Fitness(constant_task=True)``) the robot's only state is its pose."""
    N = 9
    motor, hidden, task = np.array([0, 1]), np.arange(2, 7), np.array([7, 8])
    mask = np.zeros((N, N), dtype=bool)
    mask[np.ix_(hidden, task)] = True
    mask[np.ix_(motor, np.r_[hidden, task])] = True
    mask_in = np.zeros((N, n_sensors), dtype=bool)
    mask_in[np.r_[motor, hidden]] = True
    mask_out = np.zeros((2, N), dtype=bool)
    mask_out[0, 0] = mask_out[1, 1] = True
    groups = {"motor": motor, "hidden": hidden, "task": task}
    return Layout(N, int(n_sensors), groups, mask, mask_in, mask_out)


#: the time constant of every neuron of the reactive navigator (steps; no leaky memory)
REACTIVE_TAU = 1.0


def layout_for(network: str) -> Layout:
    """``"bottleneck"``: :func:`bottleneck_layout`; ``"standard"``: :func:`fully_connected_layout`;
    ``"reactive"``: :func:`reactive_layout` (a diagnostic)."""
    if network == "bottleneck":
        return bottleneck_layout()
    if network == "standard":
        return fully_connected_layout()
    if network == "reactive":
        return reactive_layout()
    raise ValueError(f"network must be 'bottleneck', 'standard' or 'reactive', got {network!r}")


class NetworkGenome:
    """The map from genome vectors to :class:`CTRNNController` batches.

    Gene order: recurrent weights allowed by ``layout.mask`` (row-major), sensor weights allowed
    by ``layout.mask_in``, biases (N), ``log τ`` (N), task-neuron initial activations
    (``n_states`` × n_task).

    Parameters
    ----------
    layout : Layout or str
        A layout or ``"bottleneck"`` / ``"standard"``.
    n_states : int
        Task-neuron initial states per genome (the set run from home).
    max_speed : float
        Wheel speed (m/s) at full motor activation (the robot's limit, 0.2 m/s).
    fixed_tau : float, optional
        Every neuron's τ (steps) instead of the genome's ``log τ`` genes (which are then
        ignored); default ``None`` (evolved τ), :data:`REACTIVE_TAU` for ``"reactive"``.
    """

    def __init__(self, layout="bottleneck", n_states: int = 8, max_speed: float = 0.2,
                 fixed_tau: float | None = None):  # fmt: skip
        if fixed_tau is None and isinstance(layout, str) and layout == "reactive":
            fixed_tau = REACTIVE_TAU
        if fixed_tau is not None and not (np.isfinite(fixed_tau) and fixed_tau >= 1):
            raise ValueError(f"fixed_tau must be a number >= 1 (steps), got {fixed_tau!r}")
        self.fixed_tau = None if fixed_tau is None else float(fixed_tau)
        lay = layout_for(layout) if isinstance(layout, str) else layout
        if not isinstance(lay, Layout):
            raise TypeError(
                f"layout must be a Layout or a network name, got {type(layout).__name__}"
            )
        if "task" not in lay.groups or "motor" not in lay.groups:
            raise ValueError("the layout needs 'task' and 'motor' groups")
        if not isinstance(n_states, (int, np.integer)) or n_states < 1:
            raise ValueError(f"n_states must be a positive int, got {n_states!r}")
        self.layout, self.n_states, self.max_speed = lay, int(n_states), float(max_speed)
        N, S = lay.n_neurons, lay.n_sensors
        self.task = lay.groups["task"]
        sizes = {
            "W": int(lay.mask.sum()),
            "W_in": int(lay.mask_in.sum()),
            "b": N,
            "log_tau": N,
            "task_a0": self.n_states * self.task.size,
        }
        self.slices, start = {}, 0
        for k, n in sizes.items():
            self.slices[k] = slice(start, start + n)
            start += n
        self.n_genes = start
        kind = {"W": "weight", "W_in": "weight", "b": "bias", "log_tau": "log_tau",
                "task_a0": "task_a0"}  # fmt: skip
        self.low, self.high = np.empty(start), np.empty(start)
        for k, sl in self.slices.items():
            self.low[sl], self.high[sl] = RANGES[kind[k]]
        self.N, self.S = N, S

    def __repr__(self) -> str:
        return f"NetworkGenome(N={self.N}, n_genes={self.n_genes}, n_states={self.n_states})"

    def _genomes(self, genomes) -> np.ndarray:
        g = np.asarray(genomes, dtype=float)
        if g.ndim == 1:
            g = g[None]
        if g.ndim != 2 or g.shape[1] != self.n_genes:
            raise ValueError(f"genomes must have shape (P, {self.n_genes}), got {g.shape}")
        if not np.all(np.isfinite(g)):
            raise ValueError("genomes must be finite")
        return g

    def decode(self, genomes) -> dict:
        """Per-individual parameters: ``W`` (P, N, N), ``W_in`` (P, N, S), ``b``, ``tau``
        (P, N), ``task_a0`` (P, n_states, n_task)."""
        g = self._genomes(genomes)
        P, N, S, lay = g.shape[0], self.N, self.S, self.layout
        W = np.zeros((P, N, N))
        W[:, lay.mask] = g[:, self.slices["W"]]
        W_in = np.zeros((P, N, S))
        W_in[:, lay.mask_in] = g[:, self.slices["W_in"]]
        a0 = np.clip(g[:, self.slices["task_a0"]], *RANGES["task_a0"])
        return {
            "W": W,
            "W_in": W_in,
            "b": g[:, self.slices["b"]].copy(),
            "tau": np.exp(np.clip(g[:, self.slices["log_tau"]], *RANGES["log_tau"]))
            if self.fixed_tau is None
            else np.full((P, N), self.fixed_tau),
            "task_a0": a0.reshape(P, self.n_states, self.task.size),
        }

    def controllers(self, genomes, task_a0=None) -> CTRNNController:
        """One controller batch of ``P × K`` networks, individual-major (row ``p K + k`` is
        individual ``p`` started from task state ``k``).

        ``task_a0`` (P, K, n_task) replaces the genome's own initial task activations (e.g.
        a grid of the task-neuron plane, Fig. 18); default: the genome's ``n_states`` states.
        """
        d = self.decode(genomes)
        P = d["W"].shape[0]
        a0 = d["task_a0"] if task_a0 is None else np.asarray(task_a0, dtype=float)
        if a0.ndim != 3 or a0.shape[0] != P or a0.shape[2] != self.task.size:
            raise ValueError(f"task_a0 must have shape ({P}, K, {self.task.size}), got {a0.shape}")
        if np.any((a0 <= 0) | (a0 >= 1)):
            raise ValueError("task-neuron initial activations must lie in (0, 1)")
        K = a0.shape[1]

        def rep(x):
            return np.repeat(x, K, axis=0)

        u0 = np.zeros((P * K, self.N))
        u0[:, self.task] = np.log(a0 / (1.0 - a0)).reshape(P * K, -1)
        W_out = np.zeros((P * K, 2, self.N))
        motor = self.layout.groups["motor"]
        W_out[:, 0, motor[0]] = W_out[:, 1, motor[1]] = MOTOR_GAIN
        b_out = np.full((P * K, 2), -MOTOR_GAIN / 2)
        return CTRNNController(
            rep(d["W"]), rep(d["W_in"]), rep(d["b"]), rep(d["tau"]), W_out, b_out,
            self.max_speed, u0, layout=self.layout,
        )  # fmt: skip


class Episodes:
    """Runs of a controller batch from home (see :func:`run_episodes`).

    Attributes
    ----------
    poses : ndarray (T + 1, B, 3)
    units : ndarray (T + 1, B, N) or None
        Neuron activations (step 0: the initial state).
    goals : list of str or None, length B
        The first goal each run entered.
    depth : ndarray (B,) int
        Deepest branch level entered (0 trunk … 3 last branch).
    first : ndarray (B,) of str
        ``"L"``/``"R"``: the first level-1 branch entered; ``"none"``: neither (the robot stays
        in the trunk or against the end wall of the first junction).
    collisions : ndarray (B,) int
        Onsets of wall contact in the simulation (with ``stop_on_collision`` the run ends at
        the first; the simulation itself goes on, unjudged).
    stopped : ndarray (B,) int
        The step (index into ``poses``) at which the run ended by a collision, -1 if it did not
        (always -1 without ``stop_on_collision``).
    """

    def __init__(self, poses, units, goals, depth, first, collisions, stopped=None):
        self.poses, self.units, self.goals = poses, units, goals
        self.depth, self.first, self.collisions = depth, first, collisions
        B = poses.shape[1]
        self.stopped = np.full(B, -1) if stopped is None else np.asarray(stopped)


def _depth(maze, poses) -> np.ndarray:
    """Deepest level of the maze's branch rectangles entered by each run (0 … 3)."""
    f = maze.free  # trunk, 2 level-1, 4 level-2, 8 level-3 rectangles (make_maze's order)
    level = np.repeat([0, 1, 2, 3], [1, 2, 4, 8])
    if len(f) != level.size:
        raise ValueError("the maze is not make_maze's three-level H-tree")
    x, y = poses[..., 0, None], poses[..., 1, None]
    inside = (x >= f[:, 0]) & (x <= f[:, 2]) & (y >= f[:, 1]) & (y <= f[:, 3])  # (T, B, 15)
    return np.max(np.where(inside.any(axis=0), level, 0), axis=-1)


def progress(maze, poses) -> np.ndarray:
    """How far along the maze each run got: the furthest point of its path, measured along
    the corridors from home (trunk, then the branch of each level from its junction), as a
    share of the route from home to the end of a level-3 branch; shape (B,), in [0, 1].

    ``poses`` (T + 1, B, 2 or 3); the maze must be :func:`~seqbook.robots.mobile.make_maze`'s
    H-tree (trunk, 2 + 4 + 8 branch rectangles, junctions in the same order)."""
    f, j = maze.free, maze.junctions
    if len(f) != 15 or len(j) != 7:
        raise ValueError("the maze is not make_maze's three-level H-tree")
    # branch k (1..14) leaves junction start[k]; the trunk (k = 0) leaves home
    start = np.r_[0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6]
    origin = np.concatenate([maze.home[None, :2], j[start[1:]]])  # (15, 2)
    centre = 0.5 * (f[:, :2] + f[:, 2:])
    axis = centre - origin
    axis[0] = (0.0, 1.0)  # the trunk runs north from home
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    arm = 2.0 * np.linalg.norm(centre[1:] - origin[1:], axis=1)  # junction to next junction
    level = np.repeat([0, 1, 2, 3], [1, 2, 4, 8])
    trunk = float(np.linalg.norm(j[0] - maze.home[:2]))
    per_level = np.array([0.0, trunk, trunk + arm[0], trunk + arm[0] + arm[2]])
    total = per_level[3] + arm[-1]
    p = np.asarray(poses, dtype=float)[..., :2]
    x, y = p[..., 0, None], p[..., 1, None]  # (T, B, 1)
    inside = (x >= f[:, 0]) & (x <= f[:, 2]) & (y >= f[:, 1]) & (y <= f[:, 3])  # (T, B, 15)
    along = (x - origin[:, 0]) * axis[:, 0] + (y - origin[:, 1]) * axis[:, 1]
    dist = np.where(inside, per_level[level] + np.maximum(along, 0.0), 0.0)
    return np.clip(dist.max(axis=(0, 2)) / total, 0.0, 1.0)


#: bin length (m) along the corridors for :func:`coverage` (our choice: half a robot diameter)
COVERAGE_BIN = 0.05


def coverage(maze, poses, P: int, K: int, bin_length: float = COVERAGE_BIN) -> np.ndarray:
    """How much of the maze's corridors the ``K`` runs of each of ``P`` individuals covered
    **together**: every corridor of :func:`~seqbook.robots.mobile.make_maze`'s H-tree (trunk and
    the 2 + 4 + 8 branches) is cut along its axis into bins of ``bin_length``; the result is the
    share of all bins that at least one of an individual's runs entered; shape (P,), in [0, 1].

    Unlike :func:`progress` (the mean over the runs of how far each got), a run that gets further
    than the others counts in full, and runs that take different branches add up, so the number
    grows with every new stretch of corridor the individual's task states reach, on the way to
    new goals. ``poses`` (T + 1, P K, 2 or 3), individual-major (run ``p K + k``)."""
    f = maze.free
    if len(f) != 15 or len(maze.junctions) != 7:
        raise ValueError("the maze is not make_maze's three-level H-tree")
    p = np.asarray(poses, dtype=float)[..., :2]
    if p.ndim != 3 or p.shape[1] != P * K:
        raise ValueError(f"poses must have shape (T + 1, {P * K}, 2 or 3), got {p.shape}")
    start = np.r_[0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6]
    origin = np.concatenate([maze.home[None, :2], maze.junctions[start[1:]]])  # (15, 2)
    axis = 0.5 * (f[:, :2] + f[:, 2:]) - origin
    axis[0] = (0.0, 1.0)  # the trunk runs north from home
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    corners = np.stack([f[:, [0, 1]], f[:, [0, 3]], f[:, [2, 1]], f[:, [2, 3]]], axis=1)
    length = np.max(np.einsum("kcd,kd->kc", corners - origin[:, None], axis), axis=1)
    n_bins = np.maximum(np.ceil(length / bin_length).astype(int), 1)  # (15,)
    first_bin = np.concatenate([[0], np.cumsum(n_bins)[:-1]])
    x, y = p[..., 0, None], p[..., 1, None]  # (T + 1, B, 1)
    inside = (x >= f[:, 0]) & (x <= f[:, 2]) & (y >= f[:, 1]) & (y <= f[:, 3])  # (T + 1, B, 15)
    along = (x - origin[:, 0]) * axis[:, 0] + (y - origin[:, 1]) * axis[:, 1]
    b = np.clip((along // bin_length).astype(int), 0, n_bins - 1) + first_bin  # global bin ids
    t, r, k = np.nonzero(inside)
    hit = np.zeros((P, int(n_bins.sum())), dtype=bool)
    hit[r // K, b[t, r, k]] = True
    return hit.mean(axis=1)


#: the tie-breakers :class:`Fitness` knows (see the module docstring)
TIE_BREAKS = ("progress", "coverage")


def first_turn(maze, poses, width=None) -> np.ndarray:
    """``"L"``, ``"R"`` or ``"none"``: which side of the first junction each run entered first
    (more than one corridor width off its axis)."""
    j = maze.junctions[0]
    w = (maze.home_area[2] - maze.home_area[0]) if width is None else width
    dx = poses[..., 0] - j[0]  # the first junction opens to -x (left) and +x (right)
    side = np.where(dx < -w, 1, np.where(dx > w, 2, 0))  # (T, B)
    T = side.shape[0]
    hit = side > 0
    t0 = np.where(hit.any(axis=0), hit.argmax(axis=0), T)
    out = np.full(side.shape[1], "none", dtype=object)
    ok = t0 < T
    s = side[np.minimum(t0, T - 1), np.arange(side.shape[1])]
    out[ok & (s == 1)] = "L"
    out[ok & (s == 2)] = "R"
    return out.astype(str)


def stop_at_collision(poses: np.ndarray, in_contact: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The paths as judged when a collision ends the run: each robot's pose held from its
    first wall contact on.

    Parameters
    ----------
    poses : ndarray, shape (T + 1, B, 3)
    in_contact : ndarray of bool, shape (T, B)
        Wall contact after each step (``in_contact[t]`` belongs to ``poses[t + 1]``).

    Returns
    -------
    poses : ndarray, shape (T + 1, B, 3)
        A copy, frozen after the first contact.
    stopped : ndarray of int, shape (B,)
        Index into ``poses`` of the first contact, -1 for runs without one.
    """
    poses, hit = np.asarray(poses), np.asarray(in_contact, dtype=bool)
    if poses.ndim != 3 or hit.shape != (poses.shape[0] - 1, poses.shape[1]):
        raise ValueError(
            f"poses (T + 1, B, 3) and in_contact (T, B) must match, got {poses.shape} and "
            f"{hit.shape}"
        )
    any_hit = hit.any(axis=0)
    stop = np.where(any_hit, hit.argmax(axis=0) + 1, poses.shape[0] - 1)
    idx = np.minimum(np.arange(poses.shape[0])[:, None], stop[None, :])  # (T + 1, B)
    held = np.take_along_axis(poses, np.repeat(idx[..., None], poses.shape[2], axis=2), axis=0)
    return held, np.where(any_hit, stop, -1)


def _episodes(m, poses, units, in_contact, collisions, stop_on_collision: bool) -> Episodes:
    stopped = None
    if stop_on_collision:
        poses, stopped = stop_at_collision(poses, in_contact)
    return Episodes(poses, units, m.goals_reached(poses), _depth(m, poses),
                    first_turn(m, poses), collisions, stopped)  # fmt: skip


def run_episodes(
    controller: CTRNNController,
    n_steps: int = N_STEPS,
    *,
    maze: BatchMaze | None = None,
    record_units: bool = False,
    stop_on_collision: bool = STOP_ON_COLLISION,
    sensor_noise: float = 0.0,
    rng: np.random.Generator | None = None,
) -> Episodes:
    """Run every network of ``controller`` once from home in the numpy twin, one loop over time.

    With ``stop_on_collision`` a wall contact ends a run (:func:`stop_at_collision`). With
    ``sensor_noise`` > 0 every reading the controller gets has independent Gaussian noise of
    that standard deviation added (drawn from ``rng``, required then)."""
    if not (np.isfinite(sensor_noise) and sensor_noise >= 0):
        raise ValueError(f"sensor_noise must be a non-negative number, got {sensor_noise}")
    if sensor_noise > 0 and rng is None:
        raise ValueError("sensor_noise > 0 needs an rng (numpy Generator)")
    maze = maze or BatchMaze()
    B = controller.batch
    controller.reset()
    robots = maze.robots(np.tile(maze.maze.home, (B, 1)))
    poses = np.empty((n_steps + 1, B, 3))
    in_contact = np.empty((n_steps, B), dtype=bool)
    units = np.empty((n_steps + 1, B, controller.n_neurons)) if record_units else None
    poses[0] = robots.poses
    if record_units:
        units[0] = controller.units()
    ended = np.zeros(B, dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        for t in range(n_steps):
            s = robots._read()
            if sensor_noise > 0:
                s = s + sensor_noise * rng.standard_normal(s.shape)
            wheels = controller(s)
            robots._advance(wheels)
            poses[t + 1, :, :2] = robots.xy.T
            poses[t + 1, :, 2] = robots.th
            in_contact[t] = robots.in_contact
            if record_units:
                units[t + 1] = controller.units()
            elif stop_on_collision:
                ended |= robots.in_contact
                if ended.all():  # every run has ended: the rest would not be judged
                    poses[t + 2 :] = poses[t + 1]
                    in_contact[t + 1 :] = True
                    break
    return _episodes(maze.maze, poses, units, in_contact, robots.collisions.copy(),
                     stop_on_collision)  # fmt: skip


def goals_fitness(goals, P: int, K: int) -> np.ndarray:
    """Distinct goals reached by each of ``P`` individuals over its ``K`` runs (individual-major)."""
    g = np.asarray([TURN_STRINGS.index(x) if x is not None else -1 for x in goals])
    if g.size != P * K:
        raise ValueError(f"expected {P * K} goals, got {g.size}")
    hit = np.zeros((P, 9), bool)
    hit[np.repeat(np.arange(P), K), g + 1] = True
    return hit[:, 1:].sum(axis=1)


def reliable_goals(goals, P: int, R: int, K: int) -> np.ndarray:
    """Distinct goals each of ``P`` individuals reaches **reliably**: a goal counts when one of
    its ``K`` task states reaches it in every one of its ``R`` repeats (``goals`` ordered
    individual, repeat, state). With ``R = 1`` this is :func:`goals_fitness`."""
    g = np.asarray([TURN_STRINGS.index(x) if x is not None else -1 for x in goals])
    if g.size != P * R * K:
        raise ValueError(f"expected {P * R * K} goals, got {g.size}")
    g = g.reshape(P, R, K)
    ok = (g == g[:, :1]).all(axis=1) & (g[:, 0] >= 0)  # (P, K): same goal in every repeat
    hit = np.zeros((P, 8), bool)
    p, k = np.nonzero(ok)
    hit[p, g[p, 0, k]] = True
    return hit.sum(axis=1)


def task_code_controllers(genome: NetworkGenome, genomes) -> CTRNNController:
    """:meth:`NetworkGenome.controllers` with the task neurons **clamped** at their initial
    activations for the whole run: the route can then be chosen only by a constant code, never
    by an unfolding time course of the task neurons (a diagnostic, not the papers' model)."""
    g = genome._genomes(genomes)
    c = genome.controllers(g)
    c.clamp("task", genome.decode(g)["task_a0"].reshape(g.shape[0] * genome.n_states, -1))
    return c


class Fitness:
    """The fitness of a population: ``Fitness(genome_map, ...)(genomes) -> (P,)``.

    Distinct goals reached over the genome's task states plus ``shaping ×`` a tie-breaker in
    [0, 1] (see the module docstring): ``tie_break="progress"``, the mean :func:`progress` of the
    runs, or ``"coverage"``, the share of the corridors the runs covered together
    (:func:`coverage`); ``last`` keeps the goal counts of the last call. With
    ``constant_task`` the task neurons are held at their initial activations
    (:func:`task_code_controllers`; a diagnostic of whether the task needs their dynamics).

    With ``sensor_noise`` > 0 each task state is run ``repeats`` times, each run with fresh
    Gaussian noise on every reading (drawn from ``numpy.random.default_rng(seed)``, one stream
    over all calls), and a goal counts only when it is reached **reliably**
    (:func:`reliable_goals`: in every repeat of one state); ``shaping`` then averages the
    progress over all runs. ``repeats = 1`` and no noise is the plain count."""

    def __init__(self, genome: NetworkGenome, n_steps: int = N_STEPS, shaping: float = 0.1,
                 maze: BatchMaze | None = None,
                 stop_on_collision: bool = STOP_ON_COLLISION,
                 constant_task: bool = False, sensor_noise: float = 0.0, repeats: int = 1,
                 seed: int = 0, tie_break: str = "progress"):  # fmt: skip
        if tie_break not in TIE_BREAKS:
            raise ValueError(f"tie_break must be one of {TIE_BREAKS}, got {tie_break!r}")
        self.tie_break = tie_break
        if not (np.isfinite(shaping) and 0 <= shaping < 1):
            raise ValueError(f"shaping must be in [0, 1) (less than one goal), got {shaping}")
        if not (np.isfinite(sensor_noise) and sensor_noise >= 0):
            raise ValueError(f"sensor_noise must be a non-negative number, got {sensor_noise}")
        if not isinstance(repeats, (int, np.integer)) or repeats < 1:
            raise ValueError(f"repeats must be a positive int, got {repeats!r}")
        self.genome, self.n_steps, self.shaping = genome, int(n_steps), float(shaping)
        self.maze = maze or BatchMaze()
        self.stop_on_collision = bool(stop_on_collision)
        self.constant_task = bool(constant_task)
        self.sensor_noise, self.repeats = float(sensor_noise), int(repeats)
        self.rng = np.random.default_rng(seed)
        self.last = None

    def __call__(self, genomes) -> np.ndarray:
        g = self.genome._genomes(genomes)
        P, K, R = g.shape[0], self.genome.n_states, self.repeats
        make = task_code_controllers if self.constant_task else NetworkGenome.controllers
        c = make(self.genome, np.repeat(g, R, axis=0) if R > 1 else g)
        ep = run_episodes(c, self.n_steps, maze=self.maze,
                          stop_on_collision=self.stop_on_collision,
                          sensor_noise=self.sensor_noise, rng=self.rng)  # fmt: skip
        goals = reliable_goals(ep.goals, P, R, K)
        self.last = goals
        if self.tie_break == "coverage":
            prog = coverage(self.maze.maze, ep.poses, P, R * K)
        else:
            prog = progress(self.maze.maze, ep.poses).reshape(P, R * K).mean(axis=1)
        return goals + self.shaping * prog


def pymunk_episodes(controller: CTRNNController, n_steps: int = N_STEPS, maze=None,
                    stop_on_collision: bool = STOP_ON_COLLISION) -> Episodes:  # fmt: skip
    """:func:`run_episodes` in the pymunk world (``seqbook.robots.mobile.run_maze``)."""
    m = maze.maze if isinstance(maze, BatchMaze) else (maze or BatchMaze().maze)
    controller.reset()
    out = run_maze(controller, n_steps, np.tile(m.home, (controller.batch, 1)), walls=m)
    return _episodes(m, out["poses"], None, out["in_contact"], out["collisions"],
                     stop_on_collision)  # fmt: skip


def pymunk_goals(controller: CTRNNController, n_steps: int = N_STEPS, maze=None,
                 stop_on_collision: bool = STOP_ON_COLLISION) -> list:  # fmt: skip
    """The goals reached when the same networks drive robots in the pymunk world."""
    return pymunk_episodes(controller, n_steps, maze, stop_on_collision).goals
