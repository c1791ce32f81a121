import pytest

from seqbook import exercises
from seqbook.exercises import check


def test_not_attempted(capsys, monkeypatch):
    out = check("00.1", None)
    assert out.status == "not attempted" and not out
    assert "not attempted" in capsys.readouterr().out


def test_correct_and_incorrect(monkeypatch):
    monkeypatch.setenv("SEQBOOK_SCALE", "paper")
    assert check("00.1", "paper", quiet=True).ok
    wrong = check("00.1", "quick", quiet=True)
    assert wrong.status == "incorrect" and "paper" in wrong.message


def test_wrong_form_is_a_failed_check_not_a_crash():
    out = check("00.1", 42, quiet=True)
    assert out.status == "incorrect" and "wrong form" in out.message


def test_unknown_ids():
    with pytest.raises(ValueError, match="no exercise '00.9'"):
        check("00.9", 1)
    with pytest.raises(ValueError, match="look like"):
        check("x.1", 1)
    with pytest.raises(TypeError):
        check(1.2, 1)


def test_registered_lists_chapter():
    assert exercises.registered(0) == ["00.1", "00.2"]


def test_outcome_is_shown_once_in_a_notebook(capsys):
    out = check("00.2", 3)
    out._ipython_display_()  # what IPython does with a cell's last value
    assert capsys.readouterr().out.count("Exercise 00.2") == 1
    quiet = check("00.2", 3, quiet=True)
    quiet._ipython_display_()
    assert capsys.readouterr().out.count("Exercise 00.2") == 1
