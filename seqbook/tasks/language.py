"""The proto-language of the objects scene (Tani 2014, §III-B; Sugita & Tani 2005).

Imperative two-word sentences ``verb noun``: three verbs (``point``, ``push``, ``hit``) and six
nouns (``left``, ``centre``, ``right``, ``red``, ``blue``, ``green``), 18 sentences. In the default
scene red stands left, blue in the centre and green right, so a colour and a place name the same
object: ``"push red"`` and ``"push left"`` ask for the same behaviour (synonyms).

Word coding (the linguistic RNNPB): one unit per word plus one for the start symbol, so 10 input
units (``WORDS`` then ``START``); the network reads one word a step and predicts the next. A
sentence ``v n`` becomes the two transitions ``<s> → v`` and ``v → n``. The network's outputs
are its 10 bottom units as well; the paper's 9 output units (the start symbol is never predicted)
are obtained by weighting the start unit's output 0 in the loss (the real-valued dims weights
of ``seqbook.nn.Batch(weights=)``), see :func:`next_word`.

``HELDOUT_SETS`` are the sets of 4 sentences that are never bound to their behaviour: set 0 is
the paper's (Fig. 7: ``push red|left`` and ``point green|right``); sets 1 and 2 (our choice; the
paper says only that it repeated the experiment with different sets) hold out two other
verb × object pairs each, with both synonyms. ``REMOVED_8`` holds out 8 sentences (our choice:
sets 0 and 1 together), the condition under which the paper reports that generalisation is lost.

Examples
--------
>>> len(SENTENCES), SENTENCES[0], SENTENCES[-1]
(18, 'point left', 'hit green')
>>> x, target, weight = next_word(["push red"])
>>> x.shape, target.shape, weight.shape
((1, 2, 10), (1, 2, 10), (1, 2, 10))
>>> [WORDS[i] for i in x[0].argmax(axis=1)[1:]], decode(target), weight[0, :, -1].tolist()
(['push'], ['push red'], [0.0, 0.0])
>>> synonym("red"), object_of("blue"), bound_sentences(HELDOUT_SETS[0])[:2]
('left', 1, ['point left', 'point centre'])
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "HELDOUT_SETS",
    "NOUNS",
    "N_UNITS",
    "OBJECT_NOUNS",
    "REMOVED_8",
    "SENTENCES",
    "START",
    "VERBS",
    "WORDS",
    "bound_sentences",
    "check_sentences",
    "decode",
    "encode",
    "object_of",
    "parse",
    "next_word",
    "synonym",
]

VERBS = ("point", "push", "hit")
#: places then colours, in the order left, centre, right of the default scene
NOUNS = ("left", "centre", "right", "red", "blue", "green")
WORDS = VERBS + NOUNS
START = "<s>"
#: input / output units of the linguistic module: the 9 words and the start symbol
N_UNITS = len(WORDS) + 1
#: the two nouns of each object of the default scene (left/red, centre/blue, right/green)
OBJECT_NOUNS = (("left", "red"), ("centre", "blue"), ("right", "green"))
SENTENCES = tuple(f"{v} {n}" for v in VERBS for n in NOUNS)
HELDOUT_SETS = (
    ("push red", "push left", "point green", "point right"),  # the paper's (Fig. 7)
    ("hit blue", "hit centre", "push green", "push right"),  # our choice
    ("point red", "point left", "hit green", "hit right"),  # our choice
)
REMOVED_8 = HELDOUT_SETS[0] + HELDOUT_SETS[1]


def parse(sentence: str) -> tuple[str, str]:
    """``"push red"`` → ``("push", "red")``; anything else is a ``ValueError``."""
    if not isinstance(sentence, str):
        raise TypeError(f"a sentence must be a str like 'push red', got {type(sentence).__name__}")
    parts = sentence.split()
    if len(parts) != 2 or parts[0] not in VERBS or parts[1] not in NOUNS:
        raise ValueError(
            f"a sentence is 'verb noun' with a verb of {VERBS} and a noun of {NOUNS}, "
            f"got {sentence!r}"
        )
    return parts[0], parts[1]


def check_sentences(sentences) -> list[str]:
    """A list of valid, distinct sentences (a single str is one sentence)."""
    if isinstance(sentences, str):
        sentences = [sentences]
    out = list(sentences)
    if not out:
        raise ValueError("sentences must hold at least one sentence, got none")
    for s in out:
        parse(s)
    if len(set(out)) != len(out):
        dup = sorted({s for s in out if out.count(s) > 1})
        raise ValueError(f"sentences must be distinct, got {dup} more than once")
    return out


def object_of(noun: str) -> int:
    """Object index (0 left, 1 centre, 2 right) a noun names in the default scene."""
    for i, pair in enumerate(OBJECT_NOUNS):
        if noun in pair:
            return i
    raise ValueError(f"unknown noun {noun!r}: expected one of {NOUNS}")


def synonym(noun: str) -> str:
    """The other noun of the same object: ``"red"`` ↔ ``"left"``, ..."""
    pair = OBJECT_NOUNS[object_of(noun)]
    return pair[1] if noun == pair[0] else pair[0]


def bound_sentences(unbound) -> list[str]:
    """The sentences of ``SENTENCES`` not in ``unbound`` (in ``SENTENCES`` order)."""
    unbound = [] if unbound is None or len(unbound) == 0 else check_sentences(unbound)
    return [s for s in SENTENCES if s not in unbound]


def encode(sentences) -> np.ndarray:
    """One-hot words with the start symbol first, shape (B, 3, 10): ``<s>``, verb, noun."""
    out = []
    for s in check_sentences(sentences):
        v, n = parse(s)
        x = np.zeros((3, N_UNITS))
        x[0, len(WORDS)] = 1.0
        x[1, WORDS.index(v)] = 1.0
        x[2, WORDS.index(n)] = 1.0
        out.append(x)
    return np.stack(out)


def next_word(sentences, levels=(0.0, 1.0)) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Next-word data of the linguistic module: inputs ``<s>, verb``, targets ``verb, noun``.

    The start unit's output is never a target: its loss weight is 0 (1 on the 9 word units), so
    a 10-unit network trained with these weights (``seqbook.nn.Batch(x, target, weights=w)``)
    has the paper's 9 outputs.

    Parameters
    ----------
    sentences : sequence of str
    levels : (float, float)
        Target values of a word unit that is off and on (the inputs stay one-hot 0/1). With
        sigmoid outputs, targets inside (0, 1) — e.g. (0.1, 0.9) — can be met exactly, so the
        error has a finite minimum in the PB (PB regression then stops at it).

    Returns
    -------
    x, target, weight : ndarray, each shape (B, 2, 10)
    """
    off, on = (float(v) for v in levels)
    if not (0.0 <= off < on <= 1.0):
        raise ValueError(f"levels must be (off, on) with 0 <= off < on <= 1, got {levels!r}")
    words = encode(sentences)
    w = np.ones(words[:, 1:].shape)
    w[..., len(WORDS)] = 0.0
    return words[:, :-1], off + (on - off) * words[:, 1:], w


def decode(y) -> list[str]:
    """Sentences read from predictions (B, 2, ≥ 9): the most active word unit of each step."""
    y = np.asarray(y, dtype=float)
    if y.ndim != 3 or y.shape[1] != 2 or y.shape[2] < len(WORDS):
        raise ValueError(f"y must have shape (B, 2, {N_UNITS}) (verb, noun), got {y.shape}")
    words = y[..., : len(WORDS)].argmax(axis=2)
    return [f"{WORDS[a]} {WORDS[b]}" for a, b in words]
