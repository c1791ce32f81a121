"""Checks for chapter 00 (preface): a warm-up that shows how exercises work."""

from __future__ import annotations

from seqbook import config
from seqbook.exercises import exercise, integer


@exercise(
    "00.1",
    "The scale this notebook runs at",
    section="The three scales",
    hints=(
        "the scale is read from the environment variable SEQBOOK_SCALE; `sb.config` has a "
        "function that returns it",
    ),
)
def _scale(answer):
    if not isinstance(answer, str):
        raise TypeError(f"expected a string such as 'quick', got {type(answer).__name__}")
    name = answer.strip().lower()
    actual = config.scale()
    if name == actual:
        return True, f"the notebook runs at scale {actual!r}"
    if name not in config.SCALES:
        return False, f"{answer!r} is not one of the book's scales ({', '.join(config.SCALES)})"
    return False, f"{answer!r} is a scale of the book, but not the one this notebook runs at"


@exercise(
    "00.2",
    "How many scales the book knows",
    section="The three scales",
    hints=("count the entries of `sb.config.SCALES`",),
)
def _nscales(answer):
    got = integer(answer, "how many scales")
    n = len(config.SCALES)
    if got == n:
        return True, f"{n} scales: {', '.join(config.SCALES)}"
    return (
        False,
        f"{got} is {'fewer' if got < n else 'more'} than the number of scales the book knows",
    )
