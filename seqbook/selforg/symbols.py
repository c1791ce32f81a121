"""Letter sequences as state vectors, for toy experiments with the sequence memory.

Araújo & Barreto (2002, Sec. II) introduce open, closed, repeated and shared items with letter
sequences such as A-B-C-D-C-E. Here each letter becomes a one-hot vector, so that equal letters
are equal states and different letters are equally far apart.
"""

from __future__ import annotations

import string

import numpy as np

ALPHABET = string.ascii_uppercase


def encode(letters: str, alphabet: str = ALPHABET) -> np.ndarray:
    """One-hot states of a letter sequence, shape (len(letters), len(alphabet)).

    Dashes and spaces are ignored, so ``"A-B-C"`` and ``"ABC"`` are the same sequence.
    """
    if not isinstance(letters, str):
        raise TypeError(f"letters must be a string such as 'A-B-C', got {type(letters).__name__}")
    items = [c for c in letters if c not in "- "]
    bad = sorted({c for c in items if c not in alphabet})
    if bad:
        raise ValueError(f"letters {bad} are not in the alphabet {alphabet!r}")
    if not items:
        raise ValueError("letters is empty")
    x = np.zeros((len(items), len(alphabet)))
    x[np.arange(len(items)), [alphabet.index(c) for c in items]] = 1.0
    return x


def decode(states: np.ndarray, alphabet: str = ALPHABET) -> str:
    """The nearest letter of every state, joined with dashes: shape (T, len(alphabet)) → str."""
    s = np.asarray(states, dtype=float)
    if s.ndim != 2 or s.shape[1] != len(alphabet):
        raise ValueError(f"states must have shape (T, {len(alphabet)}), got {s.shape}")
    return "-".join(alphabet[i] for i in np.argmax(s, axis=1))
