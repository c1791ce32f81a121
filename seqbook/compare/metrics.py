"""The measures of the comparison (chapter 13), on generated paths of a benchmark task.

Errors are in units of each component's range over the task (so that a 2-D drawing and the
15-D arm states read on one scale): ``e = mean_t mean_i ((x̂_ti − x_ti) / span_i)²`` over the
task's judged components ``i``.

Example
-------
>>> import numpy as np
>>> from seqbook.tasks import benchmarks
>>> task = benchmarks.figure_eight()
>>> want = desired(task, [0], 0, 48)                    # two laps, from the first state
>>> generation_error(task, want, [0]).tolist()
[0.0]
>>> ambiguity_success(task, want, [0])                  # 4 crossings, all on the right branch
(4, 4)
"""

from __future__ import annotations

import numpy as np

from seqbook._checks import check_finite_array, check_int
from seqbook.tasks.benchmarks import BenchmarkTask

__all__ = [
    "ambiguity_success",
    "branch_visits",
    "desired",
    "generation_error",
    "span",
    "transition_error",
]


def span(task: BenchmarkTask) -> np.ndarray:
    """The range of each component over the task, shape (d,) (1 where it is constant)."""
    flat = task.sequences.reshape(-1, task.dim)
    s = flat.max(axis=0) - flat.min(axis=0)
    return np.where(s > 1e-9, s, 1.0)


def _steps(task: BenchmarkTask, j: int, t0: int, n_steps: int) -> np.ndarray:
    """Indices into sequence ``j`` of the ``n_steps`` states after step ``t0`` (a closed one
    cycles; an open one stays at its last state)."""
    L = task.length
    k = t0 + 1 + np.arange(n_steps)
    return k % (L - 1) if task.closed[j] else np.minimum(k, L - 1)


def desired(task: BenchmarkTask, index, t0: int, n_steps: int) -> np.ndarray:
    """What should follow step ``t0`` of each sequence of ``index``: (B, n_steps, d)."""
    idx = np.atleast_1d(np.asarray(index, dtype=int))
    n_steps = check_int("n_steps", n_steps)
    return np.stack([task.sequences[j, _steps(task, j, t0, n_steps)] for j in idx])


def generation_error(task: BenchmarkTask, generated, index, t0: int = 0) -> np.ndarray:
    """Error of each generated path against the task, shape (B,) (see the module docstring).

    Parameters
    ----------
    generated : ndarray, shape (B, T, d)
        ``generated[:, t]`` is the state after step ``t0 + t`` (original units).
    index : array of int (B,)
        The sequence each row should follow.
    t0 : int
        The step generation started from.
    """
    g = check_finite_array("generated", generated, ndim=3, shape=(None, None, task.dim))
    want = desired(task, index, t0, g.shape[1])
    if want.shape != g.shape:
        raise ValueError(f"generated must have {want.shape[0]} rows (one per index), got {g.shape}")
    err = ((g - want) / span(task))[..., task.judge] ** 2
    return err.mean(axis=(1, 2))


def ambiguity_success(task: BenchmarkTask, generated, index, t0: int = 0,
                      horizon: int = 2) -> tuple[int, int]:  # fmt: skip
    """How often a generated path left an ambiguous state on the right branch.

    For every pass of a path through one of the task's ambiguous points (every lap of a closed
    sequence), the state ``horizon`` steps later is compared with the right continuation and
    with the continuations of the alternatives (the other occurrences of the same state): the
    pass succeeds when the right one is the nearest (judged components, range units).

    Returns
    -------
    (int, int)
        Passes on the right branch, passes checked.
    """
    g = check_finite_array("generated", generated, ndim=3, shape=(None, None, task.dim))
    horizon = check_int("horizon", horizon)
    idx = np.atleast_1d(np.asarray(index, dtype=int))
    sp, J = span(task), task.judge
    L, T = task.length, g.shape[1]
    ok = checked = 0
    for b, j in enumerate(idx):
        for p in task.ambiguous:
            if p.seq != j:
                continue
            laps = range(T // (L - 1) + 1) if task.closed[j] else range(1)
            for lap in laps:
                s = p.step + lap * (L - 1) + horizon  # absolute step of the checked state
                t = s - t0 - 1
                if s - horizon < t0 or not 0 <= t < T:
                    continue

                def state(jj, kk):
                    k = kk + horizon
                    k = k % (L - 1) if task.closed[jj] else min(k, L - 1)
                    return task.sequences[jj, k]

                d_right = np.linalg.norm(((g[b, t] - state(j, p.step)) / sp)[J])
                d_alt = min(
                    np.linalg.norm(((g[b, t] - state(jj, kk)) / sp)[J]) for jj, kk in p.alternatives
                )
                ok += int(d_right < d_alt)
                checked += 1
    return ok, checked


def branch_visits(
    task: BenchmarkTask, generated, radius: float = 0.15, off: float = 0.25
) -> list[np.ndarray]:
    """Stochastic tasks: the branches each generated path visited, in order.

    A state is in branch ``k`` when it lies within ``radius`` (judged components, range units)
    of ``task.branch_states[k]``; a visit is a run of consecutive states in one branch. The
    radius is about one step of the task's paths, so that a run that swings across the drawing
    does not count its chance passes as visits; and a path that leaves the drawing (a state
    farther than ``off`` from every state of the task) has no visits from there on.

    Returns
    -------
    list of ndarray of int
        One array of branch indices per path.
    """
    if task.branch_states is None:
        raise ValueError(f"task {task.name!r} has no branches (not a stochastic task)")
    g = check_finite_array("generated", generated, ndim=3, shape=(None, None, task.dim))
    bs, sp, J = task.branch_states, span(task), task.judge
    d = np.linalg.norm(((g[:, :, None] - bs[None, None]) / sp)[..., J], axis=-1)
    near = np.where(d.min(-1) < radius, d.argmin(-1), -1)  # (B, T)
    states = task.sequences.reshape(-1, task.dim)
    d_all = np.linalg.norm(((g[:, :, None] - states[None, None]) / sp)[..., J], axis=-1)
    gone = np.cumsum(d_all.min(-1) > off, axis=1) > 0  # from the first state off the drawing
    near[gone] = -1
    out = []
    for row in near:
        # a visit starts where a path enters a branch (from outside, or from another branch)
        starts = np.flatnonzero((row >= 0) & (np.r_[-1, row[:-1]] != row))
        out.append(row[starts])
    return out


def transition_error(task: BenchmarkTask, generated) -> float:
    """Stochastic tasks: how far the generated branch transitions are from the task's chain.

    The transition matrix is estimated from the branch visits of all paths (pooled counts,
    ``MarkovChain.estimate``); the error is the total-variation distance
    ``½ Σ_j |P̂_ij − P_ij|`` averaged over the rows ``i``. A branch never left (no transition
    seen from it) counts as 1 — the model never shows what follows it — and so does a path set
    with no transition at all.

    Returns
    -------
    float in [0, 1]
    """
    chain = task.chain
    if chain is None:
        raise ValueError(f"task {task.name!r} has no Markov chain (not a stochastic task)")
    C = np.zeros((chain.k, chain.k))
    for v in branch_visits(task, generated):
        if v.size >= 2:
            C += chain.estimate(v).counts
    rows = C.sum(axis=1)
    tv = np.ones(chain.k)
    seen = rows > 0
    P_hat = C[seen] / rows[seen, None]
    tv[seen] = 0.5 * np.abs(P_hat - chain.P[seen]).sum(axis=1)
    return float(tv.mean())
