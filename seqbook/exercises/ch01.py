"""Checks for chapter 01: sequences, ambiguity and context (Araújo & Barreto 2002, Sec. II).

Every check says what is wrong with a wrong answer without giving the answer; from the second
wrong try on it points to the section of the chapter that explains it (see
``seqbook.exercises``).
"""

from __future__ import annotations

from seqbook.exercises import exercise, integer
from seqbook.selforg import SequenceMemory, recall
from seqbook.selforg.symbols import decode, encode

#: the sequences of exercise 01.1
CLASSIFY = ("A-B-C-D-E", "X-Y-Z-W-X", "A-B-C-D-C-E", "X-Y-Z-W-Z-X", "P-Q-R-P")
#: the sequence of exercise 01.3
DEPTH_SEQUENCE = "A-B-C-D-B-C-E"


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


def _index_set(v, key: str) -> set[int]:
    try:
        out = {integer(i, f"an index in {key!r}") for i in v}
    except TypeError:
        raise TypeError(f"{key!r} must be a set of indices 0-4, got {v!r}") from None
    bad = sorted(i for i in out if not 0 <= i < len(CLASSIFY))
    if bad:
        raise ValueError(f"{key!r} holds indices outside 0-4: {bad}")
    return out


def _set_feedback(name: str, got: set[int], want: set[int]) -> str:
    missing, extra = len(want - got), len(got - want)
    parts = []
    if missing:
        parts.append(f"misses {missing} sequence{'s' if missing > 1 else ''}")
    if extra:
        parts.append(f"holds {extra} that {'do' if extra > 1 else 'does'} not belong")
    return f"your {name!r} set " + " and ".join(parts)


@exercise(
    "01.1",
    "The closed sequences and those with a repeated item",
    section="Open, closed, repeated, shared",
    hints=(
        "closed: the first and the last item agree; the return of a closed sequence to its "
        "start is not a repeat",
    ),
)
def _classify(answer):
    if not isinstance(answer, dict) or set(answer) != {"closed", "repeated"}:
        raise TypeError("expected a dict {'closed': set of indices, 'repeated': set of indices}")
    want = {
        "closed": {i for i, s in enumerate(CLASSIFY) if _is_closed(s)},
        "repeated": {i for i, s in enumerate(CLASSIFY) if _has_repeat(s)},
    }
    got = {k: _index_set(v, k) for k, v in answer.items()}
    if got == want:
        return True, "closed: the last item is the first; a closed cycle's return is no repeat"
    wrong = [_set_feedback(k, got[k], want[k]) for k in ("closed", "repeated") if got[k] != want[k]]
    right = [k for k in ("closed", "repeated") if got[k] == want[k]]
    msg = "; ".join(wrong)
    if right:
        msg += f" (your {right[0]!r} set is right)"
    return False, msg


@exercise(
    "01.2",
    "Neurons used by A-B-C-D-C-E and X-Y-C-W-Z together (K = 1)",
    section="1.2 A memory without context",
    hints=(
        "with K = 1 every distinct letter takes one neuron, however often and wherever it occurs",
    ),
)
def _neurons(answer):
    n = integer(answer, "the number of neurons used")
    net = SequenceMemory(40, 26, depth=2, scaling="none", rng=0)
    net.learn([encode("A-B-C-D-C-E"), encode("X-Y-C-W-Z")])
    want = net.n_used
    if n == want:
        return True, "one neuron per distinct letter: the repeated and the shared C reuse theirs"
    if n > want:
        return False, f"{n} is too many: a repeated or shared item does not take a new neuron"
    return False, f"{n} is too few: every letter that occurs at all needs a neuron of its own"


@exercise(
    "01.3",
    f"The smallest memory depth that recalls {DEPTH_SEQUENCE} correctly",
    section="1.3 Context",
    hints=(
        "the window compared in recall starts with the present item itself, so depth 1 "
        "separates nothing; count how many items the repeated stretch B-C spans",
    ),
)
def _depth(answer):
    d = integer(answer, "a memory depth")
    if d < 0:
        return False, f"a depth counts delay-line taps; it cannot be negative (you said {d})"
    want = smallest_depth(DEPTH_SEQUENCE)
    if d == want:
        return True, (
            f"depth {want}: the repeated stretch B-C is two items long, and the window the "
            "successor compares includes the present item, so one more tap is needed"
        )
    if d < want:
        return False, (
            f"with depth {d} recall from A still takes a wrong turn after the second B-C: "
            "train a network with that depth and look at where recall leaves the sequence"
        )
    return False, f"depth {d} works, but a smaller depth recalls the sequence too"


@exercise(
    "01.4",
    "The delay line c_v(t) at the second C of A-B-C-D-C-E with D = 3",
    section="1.3 Context",
    hints=("c_v(t) = [s(t-1); s(t-2); s(t-3)], most recent first; the second C is at t = 4",),
)
def _window(answer):
    if not isinstance(answer, (list, tuple)) or not all(isinstance(a, str) for a in answer):
        raise TypeError("expected a list of letters, most recent first, e.g. ['X', 'Y', 'Z']")
    got = [a.strip().upper() for a in answer]
    want = ["D", "C", "B"]
    if got == want:
        return True, "c_v(4) = [s(3); s(2); s(1)] = [D; C; B]"
    if len(got) != 3:
        return False, f"with D = 3 the delay line holds 3 items, you gave {len(got)}"
    if sorted(got) == sorted(want):
        return False, "the right letters in the wrong order: the most recent item comes first"
    if "C" in got[:1] or got == ["C", "D", "C"]:
        return False, "c_v(t) holds the items before t; the present item s(4) is not in it"
    n_bad = sum(g != w for g, w in zip(got, want))
    return False, f"{n_bad} of the 3 items are not the ones at t - 1, t - 2, t - 3"
