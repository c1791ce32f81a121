"""Checks for chapter 02: a self-organising sequence memory for a robot arm.

Every check says what is wrong with a wrong answer without giving the answer; from the second
wrong try on it points to the section of the chapter that explains it (see
``seqbook.exercises``).
"""

from __future__ import annotations

import numpy as np

from seqbook.exercises import exercise, integer
from seqbook.selforg import SequenceMemory, recall


def _toy_eight(n: int) -> np.ndarray:
    ph = np.linspace(0, 2 * np.pi, n) + np.pi / 2
    x = np.stack([np.sin(ph), 0.5 * np.sin(2 * ph), np.zeros(n)], axis=1)
    x[-1] = x[0]
    return x


def _open_net() -> SequenceMemory:
    rng = np.random.default_rng(3)
    end = rng.uniform(size=4)
    seqs = [np.vstack([rng.uniform(size=(9, 4)), end]) for _ in range(3)]
    net = SequenceMemory(80, 4, K=2, rng=0)
    net.learn(seqs)
    return net


@exercise(
    "02.1",
    "Neurons used by three open trajectories of 10 states sharing the last, K = 2",
    section="2.1 The model",
    hints=(
        "a state that comes back reuses only its first winner (it is within the similarity "
        "radius); its second-rank copy is not, so it takes a new neuron",
    ),
)
def _neurons(answer):
    n = integer(answer, "the number of neurons used")
    want = _open_net().n_used
    if n == want:
        return True, (
            "2 x 30 copies, minus one for each of the two reuses of the shared state's first winner"
        )
    if n == 60:
        return False, "60 counts every presentation twice: the shared final state reuses a neuron"
    if n > want:
        return False, f"{n} is too many: the shared final state saves neurons when it comes back"
    return False, f"{n} is too few: with K = 2 every new state takes two neurons"


def smallest_toy_depth(n: int = 49, max_depth: int = 5) -> int:
    """The smallest depth with which two laps of the toy eight of ``n`` states are recalled."""
    x = _toy_eight(n)
    T = 2 * (n - 1)
    for depth in range(max_depth + 1):
        net = SequenceMemory(60, 3, depth=depth, rng=0)
        net.learn(x, closed=True)
        r = recall(net, x[0], T)
        target = x[(np.arange(T) + 1) % (n - 1)]
        if np.allclose(r.states[1:], target, atol=1e-9):
            return depth
    raise ValueError(f"the toy eight is not recalled with depth <= {max_depth}")


@exercise(
    "02.2",
    "The smallest memory depth that recalls the 49-state toy figure-eight",
    section="The figure-eight and its crossing",
    hints=(
        "the two successors of the crossing both stored the crossing itself in their window; "
        "the first tap that differs is the state before it",
    ),
)
def _depth(answer):
    d = integer(answer, "a memory depth")
    if d < 0:
        return False, f"a depth counts delay-line taps; it cannot be negative (you said {d})"
    want = smallest_toy_depth()
    if d == want:
        return True, "depth 2: depth 1 compares only the crossing, which both branches stored"
    if d < want:
        return False, f"with depth {d} recall takes the wrong branch at the crossing"
    return False, f"depth {d} works, but a smaller depth recalls both laps too"


@exercise(
    "02.3",
    "How many neurons a figure-eight of n states needs with redundancy K",
    section="The figure-eight and its crossing",
    hints=(
        "count K neurons per presentation, then subtract what the states that come back "
        "(the closing state and the second pass through the crossing) reuse",
    ),
)
def _formula(answer):
    if not callable(answer):
        raise TypeError("expected a function answer(n, K) -> int")
    cases = [(25, 1), (25, 3), (49, 5), (97, 2)]
    for n, K in cases:
        net = SequenceMemory(K * n + 5, 3, K=K, depth=3, rng=0)
        net.learn(_toy_eight(n), closed=True)
        got = integer(answer(n, K), f"answer({n}, {K})")
        if got != net.n_used:
            side = "too many" if got > net.n_used else "too few"
            return False, f"for n = {n}, K = {K} your formula gives {side} neurons"
    return True, "K n minus the two reused first winners (the closure and the crossing)"
