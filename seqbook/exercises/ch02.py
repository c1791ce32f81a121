"""Checks for chapter 02: a self-organising sequence memory for a robot arm."""

from __future__ import annotations

import numpy as np

from seqbook.exercises import exercise
from seqbook.selforg import SequenceMemory, recall


def _toy_eight(n: int) -> np.ndarray:
    ph = np.linspace(0, 2 * np.pi, n) + np.pi / 2
    x = np.stack([np.sin(ph), 0.5 * np.sin(2 * ph), np.zeros(n)], axis=1)
    x[-1] = x[0]
    return x


@exercise("02.1", "Neurons used by three open trajectories of 10 states sharing the last, K = 2")
def _neurons(answer):
    rng = np.random.default_rng(3)
    end = rng.uniform(size=4)
    seqs = [np.vstack([rng.uniform(size=(9, 4)), end]) for _ in range(3)]
    net = SequenceMemory(80, 4, K=2, rng=0)
    net.learn(seqs)
    want = net.n_used
    msg = f"you said {answer!r}; the network used {want}"
    if answer == want:
        msg += ": 2 x 30 copies, minus one for each of the two reuses of the shared state's first winner"
    return answer == want, msg


@exercise("02.2", "The smallest memory depth that recalls the 49-state toy figure-eight")
def _depth(answer):
    if isinstance(answer, bool) or not isinstance(answer, int):
        raise TypeError(f"expected an integer depth, got {type(answer).__name__}")
    x = _toy_eight(49)
    want = None
    for depth in range(6):
        net = SequenceMemory(60, 3, depth=depth, rng=0)
        net.learn(x, closed=True)
        r = recall(net, x[0], 96)
        target = x[(np.arange(96) + 1) % 48]
        if np.allclose(r.states[1:], target, atol=1e-9):
            want = depth
            break
    return answer == want, f"you said {answer}; the smallest depth is {want}"


@exercise("02.3", "How many neurons a figure-eight of n states needs with redundancy K")
def _formula(answer):
    if not callable(answer):
        raise TypeError("expected a function answer(n, K) -> int")
    cases = [(25, 1), (25, 3), (49, 5), (97, 2)]
    for n, K in cases:
        net = SequenceMemory(K * n + 5, 3, K=K, depth=3, rng=0)
        net.learn(_toy_eight(n), closed=True)
        if answer(n, K) != net.n_used:
            return (
                False,
                f"for n = {n}, K = {K} you predict {answer(n, K)}, the network used {net.n_used}",
            )
    return True, "K n minus the two reused first winners (the closure and the crossing)"
