"""A generational genetic algorithm for real-valued genomes (numpy only, seeded).

The papers this book follows (Paine & Tani 2005; Tani, Nishimoto & Paine 2008, experiment 3)
evolve CTRNN controllers but do not give their operators; the ones here are **our choices**,
each a parameter of :class:`GA`:

* genomes are vectors of ``n_genes`` reals, gene ``i`` confined to ``[low[i], high[i]]``;
* the first generation is drawn uniformly inside the ranges;
* **elitism**: the ``elite`` best genomes pass unchanged to the next generation (default 2), so
  the best fitness never decreases when fitness is deterministic;
* **selection**: every other child has a parent chosen by a tournament of ``tournament``
  genomes drawn with replacement (default 3; the fittest of them wins, ties to the first);
* **crossover** (optional, ``crossover`` = probability, default 0): uniform crossover with a
  second tournament winner;
* **mutation**: each gene of a child is perturbed with probability ``mutation_rate`` (default
  0.2) by Gaussian noise of standard deviation ``mutation_scale × (high − low)`` (default 0.1)
  and clipped to its range. ``mutation_rate = 0`` and ``crossover = 0`` leave selection alone:
  the population then only loses diversity and the best fitness never improves.

Fitness is evaluated for the whole population at once: ``fitness(genomes (P, n_genes)) ->
(P,)``, so the caller can simulate all ``P`` individuals in one batch (``seqbook.evolve.navigation``
evaluates 80 individuals × 8 initial states = 640 robots in one :class:`~seqbook.robots.mobile_batch.BatchMaze`).

>>> import numpy as np
>>> from seqbook.evolve import GA, evolve
>>> sphere = lambda g: -np.sum(g**2, axis=1)            # best at the origin
>>> ga = GA(np.full(3, -5.0), np.full(3, 5.0), population=30)
>>> out = evolve(sphere, ga, generations=40, seed=0)
>>> bool(out.best_fitness[-1] > out.best_fitness[0]), bool(np.all(np.diff(out.best_fitness) >= 0))
(True, True)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["GA", "Evolution", "evolve"]


class GA:
    """Operators and sizes of the genetic algorithm (see the module docstring).

    Parameters
    ----------
    low, high : array_like, shape (n_genes,)
        Gene ranges, ``low < high``.
    population : int
        Genomes per generation (≥ 2).
    elite : int
        Genomes copied unchanged (0 ≤ elite < population).
    tournament : int
        Tournament size (≥ 1; 1 = random parents, no selection pressure).
    mutation_rate : float in [0, 1]
        Probability that a gene of a child is mutated.
    mutation_scale : float ≥ 0
        Standard deviation of a mutation as a fraction of the gene's range.
    crossover : float in [0, 1]
        Probability that a child is the uniform crossover of two parents.
    """

    def __init__(
        self,
        low,
        high,
        *,
        population: int = 80,
        elite: int = 2,
        tournament: int = 3,
        mutation_rate: float = 0.2,
        mutation_scale: float = 0.1,
        crossover: float = 0.0,
    ):
        low, high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
        if low.ndim != 1 or low.shape != high.shape or low.size == 0:
            raise ValueError(
                f"low and high must be 1-D arrays of one shape, got {low.shape} and {high.shape}"
            )
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high)) and np.all(high > low)):
            raise ValueError("gene ranges must be finite with high > low for every gene")
        for name, v in (("population", population), ("elite", elite), ("tournament", tournament)):
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool):
                raise TypeError(f"{name} must be an int, got {type(v).__name__}")
        if population < 2:
            raise ValueError(f"population must be >= 2, got {population}")
        if not 0 <= elite < population:
            raise ValueError(f"elite must be in [0, population={population}), got {elite}")
        if tournament < 1:
            raise ValueError(f"tournament must be >= 1, got {tournament}")
        for name, v in (("mutation_rate", mutation_rate), ("crossover", crossover)):
            if not (np.isfinite(v) and 0.0 <= v <= 1.0):
                raise ValueError(f"{name} must be a probability in [0, 1], got {v}")
        if not (np.isfinite(mutation_scale) and mutation_scale >= 0):
            raise ValueError(f"mutation_scale must be >= 0, got {mutation_scale}")
        self.low, self.high = low, high
        self.population, self.elite, self.tournament = int(population), int(elite), int(tournament)
        self.mutation_rate, self.mutation_scale = float(mutation_rate), float(mutation_scale)
        self.crossover = float(crossover)

    @property
    def n_genes(self) -> int:
        return self.low.size

    def __repr__(self) -> str:
        return (
            f"GA(n_genes={self.n_genes}, population={self.population}, elite={self.elite}, "
            f"tournament={self.tournament}, mutation_rate={self.mutation_rate}, "
            f"mutation_scale={self.mutation_scale}, crossover={self.crossover})"
        )

    def initial(self, rng: np.random.Generator) -> np.ndarray:
        """A first generation drawn uniformly in the ranges, shape (population, n_genes)."""
        return self.low + (self.high - self.low) * rng.random((self.population, self.n_genes))

    def _check(self, genomes, fitness):
        g = np.asarray(genomes, dtype=float)
        f = np.asarray(fitness, dtype=float)
        if g.shape != (self.population, self.n_genes):
            raise ValueError(
                f"genomes must have shape ({self.population}, {self.n_genes}), got {g.shape}"
            )
        if f.shape != (self.population,) or not np.all(np.isfinite(f)):
            raise ValueError(
                f"fitness must be {self.population} finite numbers, got shape {f.shape}"
            )
        return g, f

    def select(self, fitness: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
        """Indices of ``n`` tournament winners."""
        entrants = rng.integers(0, fitness.size, size=(n, self.tournament))
        return entrants[np.arange(n), np.argmax(fitness[entrants], axis=1)]

    def mutate(self, genomes: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Gaussian mutation of each gene with probability ``mutation_rate``, clipped."""
        hit = rng.random(genomes.shape) < self.mutation_rate
        step = rng.standard_normal(genomes.shape) * (self.mutation_scale * (self.high - self.low))
        return np.clip(genomes + hit * step, self.low, self.high)

    def next_generation(self, genomes, fitness, rng: np.random.Generator) -> np.ndarray:
        """The next generation: the elite, then mutated (crossed) tournament winners.

        The elite come first, best first (ties keep the earlier genome)."""
        g, f = self._check(genomes, fitness)
        order = np.argsort(-f, kind="stable")
        n_child = self.population - self.elite
        children = g[self.select(f, n_child, rng)]
        if self.crossover > 0:
            mates = g[self.select(f, n_child, rng)]
            cross = rng.random(n_child) < self.crossover
            swap = (rng.random(children.shape) < 0.5) & cross[:, None]
            children = np.where(swap, mates, children)
        children = self.mutate(children, rng)
        return np.concatenate([g[order[: self.elite]], children])


@dataclass
class Evolution:
    """What :func:`evolve` returns.

    Attributes
    ----------
    best_fitness, mean_fitness : ndarray, shape (generations,)
        Per generation (fitness of the generation as evaluated).
    best_genome : ndarray, shape (n_genes,)
        The fittest genome of the last evaluated generation.
    best_genomes : ndarray, shape (generations, n_genes)
        The fittest genome of every generation.
    genomes, fitness : ndarray
        The last evaluated generation and its fitness.
    """

    best_fitness: np.ndarray
    mean_fitness: np.ndarray
    best_genome: np.ndarray
    best_genomes: np.ndarray
    genomes: np.ndarray
    fitness: np.ndarray


def evolve(
    fitness: Callable[[np.ndarray], np.ndarray],
    ga: GA,
    generations: int,
    *,
    seed: int | np.random.Generator = 0,
    initial=None,
    progress=False,
) -> Evolution:
    """Run ``generations`` generations of ``ga`` on ``fitness`` (higher is better).

    Parameters
    ----------
    fitness : callable
        ``fitness(genomes (P, n_genes)) -> (P,)``, the whole population at once.
    ga : GA
    generations : int
        Number of evaluated generations (≥ 1); the first is the initial population.
    seed : int or numpy Generator
    initial : ndarray, shape (P, n_genes), optional
        First generation (default: uniform in the ranges).
    progress : bool or a tqdm-like bar
        ``True``: a bar over generations; a bar object is advanced by one per generation.
    """
    if not isinstance(ga, GA):
        raise TypeError(f"ga must be a GA, got {type(ga).__name__}")
    if not isinstance(generations, (int, np.integer)) or generations < 1:
        raise ValueError(f"generations must be a positive int, got {generations!r}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    g = ga.initial(rng) if initial is None else np.array(initial, dtype=float)
    if g.shape != (ga.population, ga.n_genes):
        raise ValueError(f"initial must have shape ({ga.population}, {ga.n_genes}), got {g.shape}")
    bar, own = progress, False
    if progress is True:
        from tqdm import tqdm

        bar, own = tqdm(total=int(generations), desc="generations", mininterval=1.0), True
    best, mean, bests = [], [], []
    f = None
    for gen in range(int(generations)):
        if gen > 0:
            g = ga.next_generation(g, f, rng)
        f = np.asarray(fitness(g), dtype=float)
        if f.shape != (ga.population,):
            raise ValueError(f"fitness returned shape {f.shape}, expected ({ga.population},)")
        i = int(np.argmax(f))
        best.append(f[i])
        mean.append(f.mean())
        bests.append(g[i].copy())
        if hasattr(bar, "update"):
            bar.update(1)
    if own:
        bar.close()
    return Evolution(np.asarray(best), np.asarray(mean), bests[-1], np.asarray(bests), g, f)
