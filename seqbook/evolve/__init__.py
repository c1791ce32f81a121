"""seqbook.evolve: a genetic algorithm, and genomes of CTRNN navigators for the T-maze.

- :mod:`seqbook.evolve.ga`: :class:`GA` (real-valued genomes, elitism, tournament selection,
  Gaussian mutation, optional crossover; our choices, documented) and :func:`evolve`;
- :mod:`seqbook.evolve.navigation`: :class:`NetworkGenome` (genome → per-individual
  :class:`~seqbook.robots.controllers.CTRNNController` weights, biases, τ and task-neuron
  initial states), :class:`Fitness` (distinct goals reached from home, the whole population in
  one :class:`~seqbook.robots.mobile_batch.BatchMaze`), :func:`run_episodes`,
  :func:`pymunk_goals`; a wall contact ends a run (``STOP_ON_COLLISION``) (Paine & Tani 2005; Tani, Nishimoto & Paine 2008, experiment 3).
"""

from seqbook.evolve.ga import GA, Evolution, evolve
from seqbook.evolve.navigation import (
    Episodes,
    Fitness,
    NetworkGenome,
    coverage,
    first_turn,
    goals_fitness,
    layout_for,
    progress,
    pymunk_episodes,
    pymunk_goals,
    reliable_goals,
    run_episodes,
    stop_at_collision,
    task_code_controllers,
)

__all__ = [
    "GA",
    "Evolution",
    "evolve",
    "Episodes",
    "Fitness",
    "NetworkGenome",
    "first_turn",
    "goals_fitness",
    "coverage",
    "layout_for",
    "progress",
    "pymunk_episodes",
    "pymunk_goals",
    "reliable_goals",
    "run_episodes",
    "stop_at_collision",
    "task_code_controllers",
]
