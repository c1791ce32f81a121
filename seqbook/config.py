"""Run-time configuration: the scale of every experiment and seeding helpers.

The scale decides how long a chapter's cells run:

``quick``
    for CI and a first look: every code path executes, in about a minute per chapter;
``book``
    what a reader runs: at most about 15 minutes per chapter on two cores, the chapter's
    claims hold;
``paper``
    the published protocol (hours; run it from the command line).

An experiment that sweeps many independent runs (see :mod:`seqbook.parallel`) also reads
``SEQBOOK_JOBS``, ``SEQBOOK_SCHEDULER`` and ``SEQBOOK_CACHE`` when it is run through
:func:`seqbook.experiments.run` without those options (:func:`sweep_settings`): a chapter opened at
``paper`` scale can then reuse a sweep run from the command line, or run its own on a cluster.
"""

from __future__ import annotations

import contextlib
import os
import time
from typing import TypeVar

import numpy as np

SCALES = ("quick", "book", "paper")
DEFAULT_SCALE = "book"
ENV_VAR = "SEQBOOK_SCALE"

T = TypeVar("T")


def check_scale(value: str) -> str:
    """Return ``value`` if it names a scale, else raise ``ValueError`` naming the allowed ones."""
    if value not in SCALES:
        raise ValueError(
            f"unknown scale {value!r}: expected one of {', '.join(repr(s) for s in SCALES)}"
        )
    return value


def scale() -> str:
    """The current scale, read from the environment variable ``SEQBOOK_SCALE``.

    Returns
    -------
    str
        ``"quick"``, ``"book"`` or ``"paper"``; ``"book"`` when the variable is unset or empty.

    Raises
    ------
    ValueError
        If the variable holds anything else.
    """
    value = os.environ.get(ENV_VAR, "").strip()
    if not value:
        return DEFAULT_SCALE
    try:
        return check_scale(value)
    except ValueError:
        raise ValueError(
            f"{ENV_VAR}={value!r} is not a scale: expected one of "
            f"{', '.join(repr(s) for s in SCALES)}"
        ) from None


JOBS_VAR, SCHEDULER_VAR, CACHE_VAR = "SEQBOOK_JOBS", "SEQBOOK_SCHEDULER", "SEQBOOK_CACHE"


def sweep_settings() -> dict:
    """Sweep options from the environment, for experiments run from a notebook.

    ``SEQBOOK_JOBS``
        worker processes (an integer ``>= 1``, or ``-1`` for one per core) → ``jobs``;
    ``SEQBOOK_SCHEDULER``
        a Dask scheduler address (``tcp://host:8786``) or ``local`` → ``scheduler``;
    ``SEQBOOK_CACHE``
        a folder; each experiment keeps its finished tasks in ``<folder>/<experiment name>``, the
        folder that ``python -m seqbook reproduce NAME --cache <folder>/NAME`` uses → ``cache_root``.

    Returns only the variables that are set (and not empty). A malformed value raises
    ``ValueError`` naming the variable and what was expected; nothing is guessed.
    """
    out: dict = {}
    jobs = os.environ.get(JOBS_VAR, "").strip()
    if jobs:
        try:
            n = int(jobs)
        except ValueError:
            n = 0
        if n < 1 and n != -1:
            raise ValueError(
                f"{JOBS_VAR}={jobs!r}: expected a number of workers >= 1, or -1 for one per core"
            )
        out["jobs"] = n
    scheduler = os.environ.get(SCHEDULER_VAR, "").strip()
    if scheduler:
        out["scheduler"] = scheduler
    cache = os.environ.get(CACHE_VAR, "").strip()
    if cache:
        if os.path.exists(cache) and not os.path.isdir(cache):
            raise ValueError(f"{CACHE_VAR}={cache!r}: exists and is not a folder")
        out["cache_root"] = cache
    return out


def by_scale(quick: T, book: T, paper: T, scale_name: str | None = None) -> T:
    """Pick the value for the current (or the given) scale.

    >>> by_scale(50, 3000, 50000, "quick")
    50
    """
    s = check_scale(scale_name) if scale_name is not None else scale()
    return {"quick": quick, "book": book, "paper": paper}[s]


def rng(seed: int | np.random.Generator | None = 0) -> np.random.Generator:
    """A numpy random generator.

    Parameters
    ----------
    seed : int, numpy.random.Generator or None
        An integer seed (the same seed gives the same numbers), an existing generator (returned
        as is, so functions can accept either) or ``None`` for fresh entropy.
    """
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))):
        raise TypeError(
            f"seed must be an int, a numpy Generator or None, got {type(seed).__name__}"
        )
    if seed is not None and seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed}")
    return np.random.default_rng(seed)


def spawn_seeds(seed: int, n: int) -> list[int]:
    """``n`` independent seeds for the ``n`` tasks of a sweep, from one experiment seed.

    The seeds come from :meth:`numpy.random.SeedSequence.spawn`, so the streams of different tasks
    are statistically independent, and they are computed once, before any task runs: a task's seed
    depends only on ``seed`` and its position, never on the backend, the number of workers or the
    order in which tasks finish. The first ``k`` seeds of ``spawn_seeds(seed, n)`` are those of
    ``spawn_seeds(seed, k)``, so adding tasks to a sweep keeps the seeds of the old ones.

    Parameters
    ----------
    seed : int
        The experiment's seed (non-negative).
    n : int
        How many seeds.

    Returns
    -------
    list[int]
        ``n`` non-negative Python ints below 2**63 (plain ints, so they go into task dicts, JSON
        payloads and cache keys); pass each to :func:`rng`.

    >>> spawn_seeds(0, 3) == spawn_seeds(0, 5)[:3]
    True
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed must be a non-negative int, got {type(seed).__name__}")
    if seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise TypeError(f"n must be a non-negative int, got {type(n).__name__}")
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    children = np.random.SeedSequence(int(seed)).spawn(int(n))
    return [int(c.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1)) for c in children]


def one_blas_thread():
    """A context manager that runs its body with one BLAS (and OpenMP) thread.

    Experiments train with it, for two reasons. The products of these small networks run faster
    without threads, and, more importantly, a multi-threaded BLAS sums a matrix product in an
    order that depends on the number of threads: in float32, and in any chaotic training run, that
    last-bit difference grows until two machines with the same seed reach different networks.
    Under one thread the summation order is fixed, so a seed gives the same result whatever the
    machine's core count or ``OMP_NUM_THREADS`` (the same BLAS library assumed).

    >>> import numpy as np
    >>> with one_blas_thread():
    ...     float(np.ones((2, 2)) @ np.ones(2) @ np.ones(2))
    4.0
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError as exc:  # pragma: no cover - threadpoolctl is in environment.txt
        raise ImportError(
            "seqbook.config.one_blas_thread needs threadpoolctl (pip install -r environment.txt)"
        ) from exc
    return threadpool_limits(limits=1)


@contextlib.contextmanager
def clocked():
    """A context manager that times its body on two clocks and yields the dict it fills on exit.

    ``seconds`` is the wall time (``time.perf_counter``) and ``cpu_seconds`` the CPU time of this
    process (``time.process_time``). A sweep task records both, so that a paper run's cache says
    what each task cost: on a busy machine the wall time is only an upper bound, while the CPU
    time of a one-thread task is what it takes on a quiet core (``benchmarks/paper_scale.py``
    reads it). The dict is filled even when the body raises.

    >>> with clocked() as clock:
    ...     total = sum(range(1000))
    >>> sorted(clock), clock["seconds"] >= 0.0, clock["cpu_seconds"] >= 0.0
    (['cpu_seconds', 'seconds'], True, True)
    """
    times: dict[str, float] = {}
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        yield times
    finally:
        times["seconds"] = time.perf_counter() - t0
        times["cpu_seconds"] = time.process_time() - c0
