"""Checks for chapter 00 (preface): a warm-up that shows how exercises work."""

from __future__ import annotations

from seqbook import config
from seqbook.exercises import exercise


@exercise("00.1", "The scale this notebook runs at")
def _scale(answer):
    if not isinstance(answer, str):
        raise TypeError(f"expected a string such as 'book', got {type(answer).__name__}")
    actual = config.scale()
    if answer == actual:
        return True, f"the notebook runs at scale {actual!r}"
    return False, f"you said {answer!r}, but config.scale() is {actual!r}"


@exercise("00.2", "How many scales the book knows")
def _nscales(answer):
    n = len(config.SCALES)
    return answer == n, f"you said {answer!r}; the book knows {n}: {', '.join(config.SCALES)}"
