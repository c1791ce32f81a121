"""The autograder: run a student's notebook and report every exercise.

``python -m seqbook check-exercises NOTEBOOK.ipynb [--scale quick] [--json]``

The notebook runs top to bottom in a fresh kernel (cells that raise do not stop it) with two
cells added: one before the first that clears the exercise log
(:func:`seqbook.exercises.reset_outcomes`), one after the last that reads it
(:func:`seqbook.exercises.outcomes`). Each exercise of the chapter(s) the notebook checks gets
the status of its **last** check:

``passed`` / ``failed``
    what the check said, with its message;
``not attempted``
    the check saw ``answer = None``, or the notebook has no ``check(...)`` cell for it;
``failed`` (not checked)
    the cell that calls the check raised before the check ran (the message names the error),
    or the run stopped (a cell timed out, the kernel died) before it.

Cells that raised are listed too (1-based cell numbers of the student's notebook). Exit codes:
0 when every attempted exercise passed (and at least one exercise exists), 1 when one failed,
2 for a usage error (no such file, not a notebook, no exercises found).
"""

from __future__ import annotations

import copy
import json
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

from seqbook import config, exercises
from seqbook.exercises import FAILED, NOT_ATTEMPTED, PASSED

_CHECK = re.compile(r"""check\(\s*["'](\d{2}\.\d+)["']""")
_MARK = "<<seqbook-outcomes>>"
_SETUP = "import seqbook.exercises as _sb_exercises\n_sb_exercises.reset_outcomes()\n"
_COLLECT = (
    "import json as _sb_json\nimport seqbook.exercises as _sb_exercises\n"
    f"print({_MARK!r} + _sb_json.dumps(_sb_exercises.outcomes(), default=str))\n"
)
STATUSES = (PASSED, FAILED, NOT_ATTEMPTED)


@dataclass
class GradeReport:
    """The outcome of grading one notebook."""

    notebook: str
    scale: str
    seconds: float
    exercises: list[dict] = field(default_factory=list)
    errors: list[dict] = field(default_factory=list)
    stopped: str | None = None

    def status(self, ex_id: str) -> str:
        """The status of exercise ``ex_id`` (``KeyError`` naming the graded ids if unknown)."""
        for e in self.exercises:
            if e["id"] == ex_id:
                return e["status"]
        raise KeyError(f"no exercise {ex_id!r} graded; graded: {[e['id'] for e in self.exercises]}")

    @property
    def summary(self) -> dict[str, int]:
        return {s: sum(e["status"] == s for e in self.exercises) for s in STATUSES}

    @property
    def ok(self) -> bool:
        """Every attempted exercise passed."""
        return bool(self.exercises) and self.summary[FAILED] == 0

    @property
    def exit_code(self) -> int:
        return 0 if self.ok else 1

    def to_json_dict(self) -> dict:
        return {
            "notebook": self.notebook,
            "scale": self.scale,
            "seconds": round(self.seconds, 3),
            "ok": self.ok,
            "summary": self.summary,
            "exercises": self.exercises,
            "errors": self.errors,
            "stopped": self.stopped,
        }

    def text(self) -> str:
        lines = [f"{self.notebook}  (scale {self.scale}, {self.seconds:.1f} s)"]
        width = max((len(e["status"]) for e in self.exercises), default=6)
        for e in self.exercises:
            lines.append(f"  {e['id']}  {e['status'].ljust(width)}  {e['title']} — {e['message']}")
        if self.errors:
            lines.append("cells that raised:")
            for err in self.errors:
                where = f" (exercise {', '.join(err['exercises'])})" if err["exercises"] else ""
                lines.append(f"  cell {err['cell']}{where}: {err['ename']}: {err['evalue']}")
        if self.stopped:
            lines.append(f"the run stopped: {self.stopped}")
        s = self.summary
        lines.append(
            f"{len(self.exercises)} exercises: {s[PASSED]} passed, {s[FAILED]} failed, "
            f"{s[NOT_ATTEMPTED]} not attempted"
        )
        return "\n".join(lines)


def _read(path: Path):
    if not path.is_file():
        raise ValueError(f"expected a notebook file, got {str(path)!r} (no such file)")
    try:
        nb = nbformat.read(path, as_version=4)
    except Exception as exc:  # nbformat raises several kinds for a file that is not a notebook
        raise ValueError(f"{str(path)!r} is not a Jupyter notebook: {exc}") from None
    return nb


def exercise_cells(nb) -> dict[str, int]:
    """Exercise id -> index of the last code cell that calls ``check("NN.k", ...)``."""
    found: dict[str, int] = {}
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            for ex_id in _CHECK.findall(cell.source):
                found[ex_id] = i
    return found


def expected_exercises(nb, path: Path) -> list[str]:
    """The registered exercises of every chapter the notebook checks (or its file name names)."""
    chapters = {int(i.split(".")[0]) for i in exercise_cells(nb)}
    m = re.match(r"^(\d\d)_", path.name)
    if m:
        chapters.add(int(m[1]))
    ids: list[str] = []
    for ch in sorted(chapters):
        ids += exercises.registered(ch)
    ids += [i for i in exercise_cells(nb) if i not in ids]  # a check of an unknown id
    return ids


def _outcomes_from(cell) -> list[dict] | None:
    for o in cell.get("outputs", []):
        if o.get("output_type") == "stream":
            for line in o.get("text", "").splitlines():
                if line.startswith(_MARK):
                    return json.loads(line[len(_MARK) :])
    return None


def grade(path, *, scale: str | None = None, timeout: int = 1800) -> GradeReport:
    """Run the notebook at ``path`` at ``scale`` and grade its exercises.

    Parameters
    ----------
    path : path-like
        The student's notebook (``.ipynb``).
    scale : {"quick", "book", "paper"}, optional
        Default: ``$SEQBOOK_SCALE`` or ``book`` (:func:`seqbook.config.scale`).
    timeout : int
        Seconds one cell may run.
    """
    from seqbook.book.execute import cell_errors, run_notebook

    scale = config.scale() if scale is None else config.check_scale(scale)
    if isinstance(timeout, bool) or not isinstance(timeout, int) or timeout <= 0:
        raise ValueError(f"timeout must be a positive number of seconds, got {timeout!r}")
    path = Path(path)
    nb = _read(path)
    expected = expected_exercises(nb, path)
    if not expected:
        raise ValueError(
            f'no exercises in {str(path)!r}: no check("NN.k", ...) call and no chapter number '
            "(NN_...) in the file name"
        )
    cells_of = exercise_cells(nb)

    run = copy.deepcopy(nb)
    run.cells.insert(0, nbformat.v4.new_code_cell(_SETUP))
    run.cells.append(nbformat.v4.new_code_cell(_COLLECT))
    stopped = None
    t0 = time.perf_counter()
    try:
        run_notebook(run, scale=scale, cwd=path.parent.resolve(), timeout=timeout)
    except Exception as exc:  # a cell timed out or the kernel died: grade what ran
        stopped = f"{type(exc).__name__}: {str(exc).strip().splitlines()[0] if str(exc) else ''}"
    seconds = time.perf_counter() - t0

    log = _outcomes_from(run.cells[-1]) or []
    last = {o["id"]: o for o in log}
    errors = []
    for e in cell_errors(run):
        i = e["cell"] - 1  # index in the student's notebook
        if i < 0 or i >= len(nb.cells):
            continue
        ids = [x for x, c in cells_of.items() if c == i]
        errors.append({"cell": i + 1, "ename": e["ename"], "evalue": e["evalue"], "exercises": ids})
    raised = {e["cell"] - 1: e for e in errors}

    rows = []
    for ex_id in expected:
        try:
            title = exercises.get(ex_id).title
        except ValueError as exc:
            title, unknown = "(unknown exercise)", str(exc)
        else:
            unknown = None
        cell = cells_of.get(ex_id)
        if ex_id in last:
            status, message = last[ex_id]["status"], last[ex_id]["message"]
        elif unknown is not None:
            status, message = FAILED, unknown
        elif cell is None:
            status, message = NOT_ATTEMPTED, "no check(...) cell for this exercise in the notebook"
        elif cell in raised:
            err = raised[cell]
            status = FAILED
            message = f"not checked: cell {cell + 1} raised {err['ename']}: {err['evalue']}"
        elif stopped:
            status, message = FAILED, f"not checked: the run stopped ({stopped})"
        else:
            status, message = FAILED, f"not checked: cell {cell + 1} never reached the check"
        rows.append(
            {
                "id": ex_id,
                "title": title,
                "status": status,
                "message": message,
                "cell": None if cell is None else cell + 1,
            }
        )
    return GradeReport(str(path), scale, seconds, rows, errors, stopped)


__all__ = ["grade", "GradeReport", "expected_exercises", "exercise_cells"]
