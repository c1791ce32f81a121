"""The autograder: solutions pass, an untouched chapter is not attempted, a wrong answer fails,
a cell that raises is reported (and does not crash the grader)."""

from __future__ import annotations

import json
from pathlib import Path

import nbformat
import pytest

from seqbook import autograde, cli, config, exercises

REPO = Path(__file__).resolve().parents[1]
CHAPTER = REPO / "chapters" / "00_preface.ipynb"
SOLUTIONS = REPO / "chapters" / "solutions" / "00_preface_solutions.ipynb"


def _cell_of(nb, ex_id: str) -> int:
    cells = autograde.exercise_cells(nb)
    assert ex_id in cells, f"no check({ex_id!r}, ...) cell in the notebook"
    return cells[ex_id]


def _with_answer(nb, ex_id: str, line: str):
    """``nb`` with ``line`` put just before the check of ``ex_id`` (it overrides the answer)."""
    nb = nbformat.from_dict(json.loads(json.dumps(nb)))
    cell = nb.cells[_cell_of(nb, ex_id)]
    lines = cell.source.splitlines()
    k = next(i for i, s in enumerate(lines) if f'check("{ex_id}"' in s or f"check('{ex_id}'" in s)
    cell.source = "\n".join(lines[:k] + [line] + lines[k:])
    return nb


@pytest.fixture(scope="module")
def solutions():
    return nbformat.read(SOLUTIONS, as_version=4)


def test_solutions_pass(tmp_path, solutions):
    path = tmp_path / SOLUTIONS.name
    nbformat.write(solutions, path)
    report = autograde.grade(path, scale="quick")
    ids = exercises.registered(0)
    assert [e["id"] for e in report.exercises] == ids
    assert all(e["status"] == "passed" for e in report.exercises), report.text()
    assert report.errors == [] and report.exit_code == 0 and report.ok
    assert report.summary == {"passed": len(ids), "failed": 0, "not attempted": 0}


def test_an_untouched_chapter_is_not_attempted():
    report = autograde.grade(CHAPTER, scale="quick")
    nb = nbformat.read(CHAPTER, as_version=4)
    assert [e["id"] for e in report.exercises] == exercises.registered(0)
    for e in report.exercises:
        assert e["status"] == "not attempted", report.text()
        assert e["cell"] == _cell_of(nb, e["id"]) + 1
        assert e["title"] == exercises.get(e["id"]).title
    assert report.errors == [] and report.exit_code == 0


def test_one_wrong_answer_fails_alone(tmp_path, solutions):
    wrong = len(config.SCALES) + 1  # 00.2 asks how many scales there are
    path = tmp_path / "00_preface_student.ipynb"
    nbformat.write(_with_answer(solutions, "00.2", f"answer = {wrong}"), path)
    report = autograde.grade(path, scale="quick")
    assert report.status("00.1") == "passed"
    assert report.status("00.2") == "failed"
    failed = next(e for e in report.exercises if e["id"] == "00.2")
    assert failed["message"] == exercises.get("00.2").fn(wrong)[1]  # the check's own words
    assert report.exit_code == 1 and not report.ok
    # the solutions assert their check: that cell raised, and the report says which exercise
    assert [(e["ename"], e["exercises"]) for e in report.errors] == [("AssertionError", ["00.2"])]
    with pytest.raises(KeyError, match="00.1"):
        report.status("99.1")


def test_a_cell_that_raises_is_reported_not_a_crash(tmp_path, solutions):
    nb = _with_answer(solutions, "00.1", "answer = undefined_name_in_the_student_code")
    boom = nbformat.v4.new_code_cell("raise RuntimeError('a broken cell between the exercises')")
    at = _cell_of(nb, "00.2")
    nb.cells.insert(at, boom)
    path = tmp_path / "00_preface_student.ipynb"
    nbformat.write(nb, path)
    report = autograde.grade(path, scale="quick")
    assert report.status("00.1") == "failed"
    first = next(e for e in report.exercises if e["id"] == "00.1")
    assert "NameError" in first["message"] and first["message"].startswith("not checked")
    assert report.status("00.2") == "passed"  # the cells after the error still ran
    errors = {e["ename"]: e for e in report.errors}
    assert set(errors) == {"NameError", "RuntimeError"}
    assert errors["RuntimeError"]["cell"] == at + 1 and errors["RuntimeError"]["exercises"] == []
    assert errors["NameError"]["exercises"] == ["00.1"]
    assert report.exit_code == 1
    text = report.text()
    assert "cells that raised" in text and "a broken cell between the exercises" in text


def test_cli_check_exercises(tmp_path, capsys, solutions):
    path = tmp_path / SOLUTIONS.name
    nbformat.write(solutions, path)
    assert cli.main(["check-exercises", str(path), "--scale", "quick", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert set(payload) == {
        "notebook",
        "scale",
        "seconds",
        "ok",
        "summary",
        "exercises",
        "errors",
        "stopped",
    }
    assert payload["scale"] == "quick" and payload["ok"] is True
    assert {e["status"] for e in payload["exercises"]} == {"passed"}
    assert set(payload["exercises"][0]) == {"id", "title", "status", "message", "cell"}

    wrong = tmp_path / "00_preface_wrong.ipynb"
    nbformat.write(_with_answer(solutions, "00.2", "answer = 17"), wrong)
    assert cli.main(["check-exercises", str(wrong), "--scale", "quick"]) == 1
    out = capsys.readouterr().out
    assert "00.1  passed" in out and "00.2  failed" in out
    assert "2 exercises: 1 passed, 1 failed, 0 not attempted" in out


def test_bad_input_is_a_usage_error(tmp_path, capsys):
    assert cli.main(["check-exercises", str(tmp_path / "missing.ipynb"), "--scale", "quick"]) == 2
    assert "no such file" in capsys.readouterr().err
    text = tmp_path / "essay.ipynb"
    text.write_text("not json at all")
    assert cli.main(["check-exercises", str(text), "--scale", "quick"]) == 2
    assert "not a Jupyter notebook" in capsys.readouterr().err
    plain = tmp_path / "scratch.ipynb"
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("x = 1")]
    nbformat.write(nb, plain)
    with pytest.raises(ValueError, match="no exercises"):
        autograde.grade(plain, scale="quick")
    with pytest.raises(ValueError, match="unknown scale"):
        autograde.grade(plain, scale="huge")
    with pytest.raises(ValueError, match="timeout"):
        autograde.grade(plain, scale="quick", timeout=0)
