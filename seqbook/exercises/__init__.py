"""Answer checks for the chapters' exercises.

A chapter's exercise cell ends with ``check("04.2", answer)``. While ``answer`` is ``None``
the check prints *not attempted*; otherwise it says whether the answer is right and, when it
is not, **what is wrong** — never the answer itself. Feedback comes in tiers: the first wrong
try says what is wrong with this answer; the second adds a pointer to the section of the
chapter that explains it; later tries add the exercise's further hints, and finally point to
the worked solution in ``chapters/solutions/``. The solutions notebooks call the same checks.

Each chapter registers its checks in ``seqbook/exercises/chNN.py`` with the decorator
:func:`exercise`::

    @exercise("04.2", "The critical weight of the pitchfork",
              section="3. A pitchfork", hints=("the origin loses stability when ...",))
    def _(answer):
        w = number(answer, "the critical weight w_c")
        ok = abs(w - 1.5) < 1e-4
        return ok, "right: ..." if ok else f"w_c = {w:.4g} is too {'small' if w < 1.5 else 'large'}"

A check returns ``(ok, message)``; when ``ok`` is false the message says what is wrong and
must not contain the answer. A check may raise ``ValueError`` / ``TypeError`` when the answer has
the wrong form; :func:`check` turns that into a failed check that names the expected form.
:func:`number`, :func:`integer` and :func:`choice` read the usual answer forms (a numpy scalar or
a numeric string counts as a number).

Every check is logged. :func:`outcomes` returns the log as a list of dicts with the keys
``id``, ``status`` (``"passed"``, ``"failed"`` or ``"not attempted"``), ``message``, ``title`` and
``attempt`` (the how-many-th check of that exercise since the last :func:`reset_outcomes`), in the
order the checks ran; an autograder runs a notebook and reads it.
"""

from __future__ import annotations

import importlib
import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

_REGISTRY: dict[str, Exercise] = {}
_LOG: list[dict[str, Any]] = []

PASSED, FAILED, NOT_ATTEMPTED = "passed", "failed", "not attempted"


@dataclass
class Exercise:
    """A registered exercise: its id, title, check function and tiered hints.

    ``section`` is the heading (or the start of it) of the section of the chapter that explains
    the exercise; ``hints`` are further hints, shown one per further wrong try.
    """

    id: str
    title: str
    fn: Callable[[Any], tuple[bool, str]]
    section: str | None = None
    hints: tuple[str, ...] = ()

    def tiers(self) -> list[str]:
        """The hints in the order a student meets them on the 2nd, 3rd, ... wrong try."""
        out = []
        if self.section:
            out.append(f"reread the section \u201c{self.section}\u201d of chapter {self.chapter}")
        out.extend(self.hints)
        out.append(
            f"the worked solution is in the solutions notebook of chapter {self.chapter} "
            "(chapters/solutions/)"
        )
        return out

    @property
    def chapter(self) -> str:
        return self.id.split(".")[0]


@dataclass
class Outcome:
    """The outcome of a check: ``status`` is ``"passed"``, ``"failed"`` or ``"not attempted"``."""

    id: str
    status: str
    message: str
    hints: tuple[str, ...] = ()
    attempt: int = 0
    _shown: bool = field(default=False, repr=False, compare=False)

    @property
    def ok(self) -> bool:
        return self.status == PASSED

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
            PASSED: "\u2713 correct",
            FAILED: "\u2717 not yet",
            NOT_ATTEMPTED: "\u2026 not attempted",
        }
        text = f"Exercise {self.id}: {mark[self.status]}" + (
            f" \u2014 {self.message}" if self.message else ""
        )
        for h in self.hints:
            text += f"\n  hint: {h}"
        return text

    __repr__ = __str__

    def as_dict(self) -> dict[str, Any]:
        return {"id": self.id, "status": self.status, "message": self.message}


def exercise(ex_id: str, title: str, *, section: str | None = None, hints: tuple[str, ...] = ()):
    """Register the decorated function as the check of exercise ``ex_id`` (e.g. ``"04.2"``).

    ``section`` names the section of the chapter that explains the exercise (shown from the
    second wrong try on); ``hints`` are further hints, one more per wrong try.
    """
    if isinstance(hints, str):
        raise TypeError("hints must be a tuple of strings, not one string")

    def deco(fn):
        if ex_id in _REGISTRY and _REGISTRY[ex_id].fn.__module__ != fn.__module__:
            raise ValueError(f"exercise {ex_id!r} is registered twice")
        _REGISTRY[ex_id] = Exercise(ex_id, title, fn, section, tuple(hints))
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


def _failed_tries(ex_id: str) -> int:
    return sum(1 for o in _LOG if o["id"] == ex_id and o["status"] == FAILED)


def check(ex_id: str, answer: Any, *, quiet: bool = False) -> Outcome:
    """Check ``answer`` to exercise ``ex_id``, print the outcome, log it and return it.

    ``None`` means not attempted. The returned :class:`Outcome` is truthy when correct. On the
    n-th wrong try (since :func:`reset_outcomes`) the outcome carries the first n - 1 hints of
    :meth:`Exercise.tiers`.
    """
    ex = get(ex_id)
    attempt = sum(1 for o in _LOG if o["id"] == ex_id) + 1
    hints: tuple[str, ...] = ()
    if answer is None:
        out = Outcome(
            ex_id, NOT_ATTEMPTED, f"{ex.title}: set `answer` and run the cell again", (), attempt
        )
    else:
        try:
            ok, msg = ex.fn(answer)
        except (ValueError, TypeError, IndexError, KeyError) as exc:
            ok, msg = False, f"the answer has the wrong form: {exc}"
        ok = bool(ok)
        if not ok:
            n_wrong = _failed_tries(ex_id) + 1
            hints = tuple(ex.tiers()[: n_wrong - 1])
        out = Outcome(ex_id, PASSED if ok else FAILED, msg, hints, attempt)
    _LOG.append({**out.as_dict(), "title": ex.title, "attempt": attempt})
    if not quiet:
        print(out)
        out._shown = True
    return out


def outcomes() -> list[dict[str, Any]]:
    """The log of every check since the last :func:`reset_outcomes`, oldest first (copies).

    Each entry has the keys ``id``, ``status`` (``"passed"``, ``"failed"``, ``"not attempted"``),
    ``message``, ``title`` and ``attempt``.
    """
    return [dict(o) for o in _LOG]


def latest() -> dict[str, str]:
    """Exercise id -> status of its most recent check (since :func:`reset_outcomes`)."""
    return {o["id"]: o["status"] for o in _LOG}


def reset_outcomes() -> None:
    """Clear the outcomes log (and with it the count of wrong tries behind the hints)."""
    _LOG.clear()


def registered(chapter: int | None = None) -> list[str]:
    """Ids of the registered exercises (of one chapter, if given), loading that chapter."""
    if chapter is not None:
        _load_chapter(f"{chapter:02d}.1")
        return sorted(k for k in _REGISTRY if int(k.split(".")[0]) == chapter)
    return sorted(_REGISTRY)


# ---------------------------------------------------------------- answer readers


def number(answer: Any, what: str) -> float:
    """``answer`` as a finite float: a Python or numpy number, a 0-d/1-element array or a
    numeric string (``"4.67"``). Booleans are refused. ``what`` names the quantity asked for."""
    value = answer
    if isinstance(value, str):
        try:
            value = float(value.strip())
        except ValueError:
            raise ValueError(f"expected a number ({what}), got the string {answer!r}") from None
    elif isinstance(value, np.ndarray):
        if value.size != 1:
            raise ValueError(f"expected one number ({what}), got an array of shape {value.shape}")
        value = value.reshape(()).item()
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"expected a number ({what}), got {type(answer).__name__}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"expected a finite number ({what}), got {value}")
    return value


def integer(answer: Any, what: str) -> int:
    """``answer`` as an int: :func:`number` whose value is a whole number (``3``, ``3.0``,
    ``np.int64(3)``, ``"3"``)."""
    value = number(answer, what)
    if value != round(value):
        raise ValueError(f"expected a whole number ({what}), got {value:g}")
    return int(round(value))


def choice(answer: Any, options: str) -> str:
    """``answer`` as one of the letters in ``options`` (case and surrounding blanks ignored)."""
    letters = ", ".join(options.upper())
    if not isinstance(answer, str) or len(answer.strip()) != 1:
        raise ValueError(f"answer with one of the letters {letters}, got {answer!r}")
    c = answer.strip().lower()
    if c not in options.lower():
        raise ValueError(f"answer with one of the letters {letters}, got {answer!r}")
    return c


def count_check(
    n: int, parts: dict[str, int], explain: str, slips: tuple[tuple[int, str], ...] = ()
) -> tuple[bool, str]:
    """Judge a counted total (parameters, stored numbers, ...): ``(correct, feedback)``.

    The right total is ``sum(parts.values())``; ``explain`` is the feedback for it (best written
    with the parts). ``slips`` are the usual mistakes, each ``(offset, message)``: an answer of
    ``total + offset`` gets that message (the first matching slip wins). Any other answer is told
    only whether it is too large or too small.

    >>> count_check(9, {"W": 9, "b": 3}, "12: W 9 and b 3", ((-3, "count the biases"),))
    (False, 'count the biases')
    """
    ref = sum(int(v) for v in parts.values())
    if n == ref:
        return True, explain
    for offset, message in slips:
        if n == ref + offset:
            return False, message
    return False, "that count is " + ("too large" if n > ref else "too small")


def multiple_choice(answer: Any, explanations: dict[str, str], right: str) -> tuple[bool, str]:
    """Judge a lettered answer: ``(correct, feedback)``, the feedback explaining the letter chosen.

    ``explanations`` maps each letter to why that option is right or wrong; the feedback for a
    wrong letter explains that letter only, never which one is right.

    >>> multiple_choice(" B", {"a": "too slow", "b": "the gate closes"}, "b")
    (True, 'yes: the gate closes')
    >>> multiple_choice("a", {"a": "too slow", "b": "the gate closes"}, "b")
    (False, 'not A: too slow')
    """
    c = choice(answer, "".join(explanations))
    ok = c == right
    why = explanations[c]
    return ok, (f"yes: {why}" if ok else f"not {c.upper()}: {why}")


__all__ = [
    "check",
    "choice",
    "multiple_choice",
    "exercise",
    "get",
    "integer",
    "latest",
    "number",
    "outcomes",
    "registered",
    "reset_outcomes",
    "Exercise",
    "Outcome",
]
