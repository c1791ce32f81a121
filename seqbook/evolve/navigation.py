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
* the fitness adds a tie-breaker smaller than one goal, ``shaping × mean depth / 3``, with
  ``depth`` the deepest branch level (0–3) a run entered; ``shaping = 0`` gives the papers'
  fitness exactly. The reported goal counts never include it.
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
    "NetworkGenome",
    "layout_for",
    "Episodes",
    "run_episodes",
    "goals_fitness",
    "Fitness",
    "first_turn",
    "pymunk_goals",
]

#: gene ranges (our choice, see the module docstring)
RANGES = {"weight": (-5.0, 5.0), "bias": (-5.0, 5.0), "log_tau": (0.0, float(np.log(100.0))),
          "task_a0": (0.05, 0.95)}  # fmt: skip
#: gain of the fixed neuron → motor-unit mapping
MOTOR_GAIN = 6.0
#: episode length in steps (dt = 0.1 s)
N_STEPS = 350


def layout_for(network: str) -> Layout:
    """``"bottleneck"``: :func:`bottleneck_layout`; ``"standard"``: :func:`fully_connected_layout`."""
    if network == "bottleneck":
        return bottleneck_layout()
    if network == "standard":
        return fully_connected_layout()
    raise ValueError(f"network must be 'bottleneck' or 'standard', got {network!r}")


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
    """

    def __init__(self, layout="bottleneck", n_states: int = 8, max_speed: float = 0.2):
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
            "tau": np.exp(np.clip(g[:, self.slices["log_tau"]], *RANGES["log_tau"])),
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
    """

    def __init__(self, poses, units, goals, depth, first, collisions):
        self.poses, self.units, self.goals = poses, units, goals
        self.depth, self.first, self.collisions = depth, first, collisions


def _depth(maze, poses) -> np.ndarray:
    """Deepest level of the maze's branch rectangles entered by each run (0 … 3)."""
    f = maze.free  # trunk, 2 level-1, 4 level-2, 8 level-3 rectangles (make_maze's order)
    level = np.repeat([0, 1, 2, 3], [1, 2, 4, 8])
    if len(f) != level.size:
        raise ValueError("the maze is not make_maze's three-level H-tree")
    x, y = poses[..., 0, None], poses[..., 1, None]
    inside = (x >= f[:, 0]) & (x <= f[:, 2]) & (y >= f[:, 1]) & (y <= f[:, 3])  # (T, B, 15)
    return np.max(np.where(inside.any(axis=0), level, 0), axis=-1)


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


def run_episodes(
    controller: CTRNNController,
    n_steps: int = N_STEPS,
    *,
    maze: BatchMaze | None = None,
    record_units: bool = False,
) -> Episodes:
    """Run every network of ``controller`` once from home in the numpy twin, one loop over time."""
    maze = maze or BatchMaze()
    B = controller.batch
    controller.reset()
    robots = maze.robots(np.tile(maze.maze.home, (B, 1)))
    poses = np.empty((n_steps + 1, B, 3))
    units = np.empty((n_steps + 1, B, controller.n_neurons)) if record_units else None
    poses[0] = robots.poses
    if record_units:
        units[0] = controller.units()
    with np.errstate(divide="ignore", invalid="ignore"):
        for t in range(n_steps):
            wheels = controller(robots._read())
            robots._advance(wheels)
            poses[t + 1, :, :2] = robots.xy.T
            poses[t + 1, :, 2] = robots.th
            if record_units:
                units[t + 1] = controller.units()
    m = maze.maze
    return Episodes(poses, units, m.goals_reached(poses), _depth(m, poses),
                    first_turn(m, poses), robots.collisions.copy())  # fmt: skip


def goals_fitness(goals, P: int, K: int) -> np.ndarray:
    """Distinct goals reached by each of ``P`` individuals over its ``K`` runs (individual-major)."""
    g = np.asarray([TURN_STRINGS.index(x) if x is not None else -1 for x in goals])
    if g.size != P * K:
        raise ValueError(f"expected {P * K} goals, got {g.size}")
    hit = np.zeros((P, 9), bool)
    hit[np.repeat(np.arange(P), K), g + 1] = True
    return hit[:, 1:].sum(axis=1)


class Fitness:
    """The fitness of a population: ``Fitness(genome_map, ...)(genomes) -> (P,)``.

    Distinct goals reached over the genome's task states plus ``shaping × mean depth / 3``
    (see the module docstring); ``last`` keeps the goal counts of the last call."""

    def __init__(self, genome: NetworkGenome, n_steps: int = N_STEPS, shaping: float = 0.1,
                 maze: BatchMaze | None = None):  # fmt: skip
        if not (np.isfinite(shaping) and 0 <= shaping < 1):
            raise ValueError(f"shaping must be in [0, 1) (less than one goal), got {shaping}")
        self.genome, self.n_steps, self.shaping = genome, int(n_steps), float(shaping)
        self.maze = maze or BatchMaze()
        self.last = None

    def __call__(self, genomes) -> np.ndarray:
        g = self.genome._genomes(genomes)
        P, K = g.shape[0], self.genome.n_states
        ep = run_episodes(self.genome.controllers(g), self.n_steps, maze=self.maze)
        goals = goals_fitness(ep.goals, P, K)
        self.last = goals
        depth = ep.depth.reshape(P, K).mean(axis=1)
        return goals + self.shaping * depth / 3.0


def pymunk_goals(controller: CTRNNController, n_steps: int = N_STEPS, maze=None) -> list:
    """The goals reached when the same networks drive robots in the pymunk world."""
    m = maze.maze if isinstance(maze, BatchMaze) else (maze or BatchMaze().maze)
    controller.reset()
    out = run_maze(controller, n_steps, np.tile(m.home, (controller.batch, 1)), walls=m)
    return m.goals_reached(out["poses"])
