"""Feedback of the chapter 01 and 02 checks: right answers pass (also as numpy scalars and
numeric strings), wrong answers say what is wrong without the answer, hints come in tiers and
point to sections that exist in the chapter."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from seqbook import exercises as ex
from seqbook.exercises import ch01, ch02, check

CHAPTERS = Path(__file__).resolve().parents[1] / "chapters"
NOTEBOOKS = {
    "01": CHAPTERS / "01_sequences_and_context.ipynb",
    "02": CHAPTERS / "02_self_organizing_sequence_memory.ipynb",
}


@pytest.fixture(autouse=True)
def _fresh_log():
    ex.reset_outcomes()
    yield
    ex.reset_outcomes()


def _headings(chapter: str) -> list[str]:
    nb = json.loads(NOTEBOOKS[chapter].read_text())
    out = []
    for c in nb["cells"]:
        if c["cell_type"] == "markdown":
            for line in "".join(c["source"]).splitlines():
                if line.startswith("#"):
                    out.append(line.lstrip("#").strip())
    return out


RIGHT = {
    "01.1": {"closed": {1, 3, 4}, "repeated": {2, 3}},
    "01.2": 9,
    "01.3": ch01.smallest_depth(ch01.DEPTH_SEQUENCE),
    "01.4": ["D", "C", "B"],
    "02.1": ch02._open_net().n_used,
    "02.2": ch02.smallest_toy_depth(),
    "02.3": lambda n, K: K * n - 2,
}


@pytest.mark.parametrize("ex_id", sorted(RIGHT))
def test_right_answers_pass(ex_id):
    assert check(ex_id, RIGHT[ex_id], quiet=True).ok


@pytest.mark.parametrize("ex_id", ["01.2", "01.3", "02.1", "02.2"])
def test_numbers_as_numpy_scalars_and_strings(ex_id):
    v = RIGHT[ex_id]
    assert check(ex_id, np.int64(v), quiet=True).ok
    assert check(ex_id, str(v), quiet=True).ok
    assert check(ex_id, float(v), quiet=True).ok


WRONG = {
    "01.1": [
        ({"closed": {1, 3}, "repeated": {2, 3}}, "'closed' set misses 1"),
        ({"closed": {1, 3, 4}, "repeated": {1, 2, 3}}, "holds 1 that does not belong"),
    ],
    "01.2": [(10, "too many"), (8, "too few")],
    "01.3": [(1, "wrong turn"), (6, "smaller depth")],
    "01.4": [
        (["B", "C", "D"], "wrong order"),
        (["C", "D", "C"], "present item"),
        (["D", "C"], "holds 3 items"),
    ],  # fmt: skip
    "02.1": [(60, "counts every presentation twice"), (20, "too few")],
    "02.2": [(1, "wrong branch"), (5, "smaller depth")],
    "02.3": [(lambda n, K: K * n, "too many"), (lambda n, K: K * n - 3, "too few")],
}


def _answer_text(ex_id) -> list[str]:
    v = RIGHT[ex_id]
    if ex_id == "01.1":
        return ["{1, 3, 4}", "{2, 3}"]
    if ex_id == "01.4":
        return ["D, C, B", "['D', 'C', 'B']", "D; C; B"]
    if ex_id == "02.3":
        return ["K n - 2", "K * n - 2", "Kn - 2", "minus the two"]
    return [f" {v} ", f" {v}.", f" {v}:", f"is {v}", f"= {v}"]


@pytest.mark.parametrize("ex_id", sorted(WRONG))
def test_wrong_answers_say_what_is_wrong_without_the_answer(ex_id):
    for wrong, says in WRONG[ex_id]:
        out = check(ex_id, wrong, quiet=True)
        assert out.status == "failed", (ex_id, wrong)
        assert says in out.message, (ex_id, out.message)
        for text in _answer_text(ex_id):
            assert text not in out.message, (ex_id, out.message)


@pytest.mark.parametrize("ex_id", sorted(WRONG))
def test_hints_come_in_tiers_and_name_existing_sections(ex_id):
    wrong = WRONG[ex_id][0][0]
    first = check(ex_id, wrong, quiet=True)
    assert first.hints == ()  # the first wrong try: only what is wrong
    second = check(ex_id, wrong, quiet=True)
    assert len(second.hints) == 1 and "reread the section" in second.hints[0]
    section = ex.get(ex_id).section
    assert any(h.startswith(section) for h in _headings(ex_id[:2])), (section, ex_id)
    third = check(ex_id, wrong, quiet=True)
    assert len(third.hints) == 2
    for h in third.hints:
        for text in _answer_text(ex_id):
            assert text not in h, (ex_id, h)


def test_wrong_forms_are_named():
    out = check("01.1", [1, 2], quiet=True)
    assert out.status == "failed" and "expected a dict" in out.message
    out = check("01.3", "two", quiet=True)
    assert out.status == "failed" and "memory depth" in out.message
    out = check("02.3", 57, quiet=True)
    assert out.status == "failed" and "function" in out.message
    assert check("01.2", None, quiet=True).status == "not attempted"
