"""Checks for chapter 01: sequences, ambiguity and context (Araújo & Barreto 2002, Sec. II)."""

from __future__ import annotations

from seqbook.exercises import exercise
from seqbook.selforg import SequenceMemory, recall
from seqbook.selforg.symbols import decode, encode

#: the sequences of exercise 01.1
CLASSIFY = ("A-B-C-D-E", "X-Y-Z-W-X", "A-B-C-D-C-E", "X-Y-Z-W-Z-X", "P-Q-R-P")


def _is_closed(s: str) -> bool:
    items = s.split("-")
    return items[0] == items[-1]


def _has_repeat(s: str) -> bool:
    items = s.split("-")
    body = items[:-1] if _is_closed(s) else items
    return len(set(body)) < len(body)


def smallest_depth(letters: str, max_depth: int = 8) -> int:
    """The smallest memory depth with which ``letters`` is recalled correctly from its start."""
    seq = encode(letters)
    for depth in range(max_depth + 1):
        net = SequenceMemory(4 * len(seq), seq.shape[1], depth=depth, scaling="none", rng=0)
        net.learn(seq)
        got = decode(recall(net, seq[0], len(seq) - 1).commands)
        if got == decode(seq[1:]):
            return depth
    raise ValueError(f"{letters!r} is not recalled correctly with depth <= {max_depth}")


@exercise("01.1", "Which of the sequences are closed, and which have repeated items?")
def _classify(answer):
    if not isinstance(answer, dict) or set(answer) != {"closed", "repeated"}:
        raise TypeError("expected a dict {'closed': set of indices, 'repeated': set of indices}")
    want = {
        "closed": {i for i, s in enumerate(CLASSIFY) if _is_closed(s)},
        "repeated": {i for i, s in enumerate(CLASSIFY) if _has_repeat(s)},
    }
    got = {k: set(v) for k, v in answer.items()}
    if got == want:
        return True, "closed: the last item is the first; a closed cycle's return is no repeat"
    return False, (
        "look again: a sequence is closed when its first and last items agree; count an item as "
        "repeated only if it occurs twice within one pass of the cycle"
    )


@exercise("01.2", "Neurons used by A-B-C-D-C-E and X-Y-C-W-Z together (K = 1)")
def _neurons(answer):
    net = SequenceMemory(40, 26, depth=2, scaling="none", rng=0)
    net.learn([encode("A-B-C-D-C-E"), encode("X-Y-C-W-Z")])
    want = net.n_used
    return answer == want, f"you said {answer!r}; the network used {want}"


@exercise("01.3", "The smallest memory depth that recalls A-B-C-D-B-C-E correctly")
def _depth(answer):
    if isinstance(answer, bool) or not isinstance(answer, int):
        raise TypeError(f"expected an integer depth, got {type(answer).__name__}")
    want = smallest_depth("A-B-C-D-B-C-E")
    if answer == want:
        return True, (
            f"depth {want}: the repeated stretch B-C is two items long, and the window the "
            "successor compares includes the present item, so one more tap is needed"
        )
    return False, f"depth {answer} is {'too small' if answer < want else 'more than needed'}"


@exercise("01.4", "The delay line c_v(t) at the second C of A-B-C-D-C-E with D = 3")
def _window(answer):
    if not isinstance(answer, (list, tuple)) or not all(isinstance(a, str) for a in answer):
        raise TypeError("expected a list of letters, most recent first, e.g. ['X', 'Y', 'Z']")
    want = ["D", "C", "B"]
    return list(answer) == want, f"you said {list(answer)}; c_v(4) = [s(3); s(2); s(1)] = {want}"
