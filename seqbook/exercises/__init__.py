"""Answer checks for the chapters' exercises.

A chapter's exercise cell ends with ``check("04.2", answer)``. While ``answer`` is ``None``
the check prints *not attempted*; otherwise it prints whether the answer is right and why.
The solutions notebooks in ``chapters/solutions/`` call the same checks.

Each chapter registers its checks in ``seqbook/exercises/chNN.py`` with the decorator
:func:`exercise`::

    @exercise("04.2", "Feigenbaum's delta from three period-doubling points")
    def _(answer):
        ok = abs(answer - 4.669) < 0.1
        return ok, f"delta = {answer:.4f}; expected about 4.669 (within 0.1)"

A check returns ``(ok, message)``. It may raise ``ValueError`` / ``TypeError`` when the
answer has the wrong form; :func:`check` turns that into a failed check with the message.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

_REGISTRY: dict[str, Exercise] = {}


@dataclass
class Exercise:
    id: str
    title: str
    fn: Callable[[Any], tuple[bool, str]]


@dataclass
class Outcome:
    """The outcome of a check: ``status`` is ``"correct"``, ``"incorrect"`` or ``"not attempted"``."""

    id: str
    status: str
    message: str
    _shown: bool = field(default=False, repr=False, compare=False)

    @property
    def ok(self) -> bool:
        return self.status == "correct"

    def __bool__(self) -> bool:
        return self.ok

    def _ipython_display_(self) -> None:
        # check() has printed the outcome already; showing the returned value again would
        # print it twice in a notebook cell that ends with check(...)
        if not self._shown:
            print(self)
            self._shown = True

    def __str__(self) -> str:
        mark = {
            "correct": "✓ correct",
            "incorrect": "✗ not yet",
            "not attempted": "… not attempted",
        }
        return f"Exercise {self.id}: {mark[self.status]}" + (
            f" — {self.message}" if self.message else ""
        )

    __repr__ = __str__


def exercise(ex_id: str, title: str):
    """Register the decorated function as the check of exercise ``ex_id`` (e.g. ``"04.2"``)."""

    def deco(fn):
        if ex_id in _REGISTRY and _REGISTRY[ex_id].fn.__module__ != fn.__module__:
            raise ValueError(f"exercise {ex_id!r} is registered twice")
        _REGISTRY[ex_id] = Exercise(ex_id, title, fn)
        return fn

    return deco


def _load_chapter(ex_id: str) -> None:
    chapter = ex_id.split(".")[0]
    if not chapter.isdigit():
        raise ValueError(f"exercise ids look like '04.2' (chapter.number), got {ex_id!r}")
    try:
        importlib.import_module(f"seqbook.exercises.ch{int(chapter):02d}")
    except ModuleNotFoundError as exc:
        if exc.name != f"seqbook.exercises.ch{int(chapter):02d}":
            raise


def get(ex_id: str) -> Exercise:
    """The registered exercise ``ex_id``; an unknown id raises ``ValueError``."""
    if not isinstance(ex_id, str):
        raise TypeError(f"exercise id must be a string like '04.2', got {type(ex_id).__name__}")
    _load_chapter(ex_id)
    if ex_id not in _REGISTRY:
        known = sorted(k for k in _REGISTRY if k.split(".")[0] == ex_id.split(".")[0])
        raise ValueError(
            f"no exercise {ex_id!r}; chapter {ex_id.split('.')[0]} has: {', '.join(known) or 'none'}"
        )
    return _REGISTRY[ex_id]


def check(ex_id: str, answer: Any, *, quiet: bool = False) -> Outcome:
    """Check ``answer`` to exercise ``ex_id``, print the outcome and return it.

    ``None`` means not attempted. The returned :class:`Outcome` is truthy when correct.
    """
    ex = get(ex_id)
    if answer is None:
        out = Outcome(ex_id, "not attempted", f"{ex.title}: set `answer` and run the cell again")
    else:
        try:
            ok, msg = ex.fn(answer)
        except (ValueError, TypeError, IndexError, KeyError) as exc:
            ok, msg = False, f"the answer has the wrong form: {exc}"
        out = Outcome(ex_id, "correct" if ok else "incorrect", msg)
    if not quiet:
        print(out)
        out._shown = True
    return out


def registered(chapter: int | None = None) -> list[str]:
    """Ids of the registered exercises (of one chapter, if given), loading that chapter."""
    if chapter is not None:
        _load_chapter(f"{chapter:02d}.1")
        return sorted(k for k in _REGISTRY if int(k.split(".")[0]) == chapter)
    return sorted(_REGISTRY)


__all__ = ["check", "exercise", "get", "registered", "Outcome"]
