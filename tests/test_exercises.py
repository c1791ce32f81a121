"""The exercise machinery: outcomes log, tiered hints, answer readers, and the feedback of the
checks of chapters 00, 03 and 04 on wrong answers (it must say what is wrong, never the answer)."""

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from seqbook import exercises
from seqbook.exercises import check, choice, integer, number, outcomes, reset_outcomes

CHAPTERS = Path(__file__).resolve().parents[1] / "chapters"


@pytest.fixture(autouse=True)
def _fresh_log():
    reset_outcomes()
    yield
    reset_outcomes()


def test_not_attempted(capsys):
    out = check("00.1", None)
    assert out.status == "not attempted" and not out
    assert "not attempted" in capsys.readouterr().out
    assert outcomes()[-1]["status"] == "not attempted"


def test_passed_and_failed(monkeypatch):
    monkeypatch.setenv("SEQBOOK_SCALE", "paper")
    assert check("00.1", "paper", quiet=True).status == "passed"
    wrong = check("00.1", "quick", quiet=True)
    assert wrong.status == "failed" and not wrong
    # says what is wrong, not the answer
    assert "paper" not in wrong.message and "not the one" in wrong.message


def test_wrong_form_is_a_failed_check_not_a_crash():
    out = check("00.1", 42, quiet=True)
    assert out.status == "failed" and "wrong form" in out.message and "string" in out.message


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


def test_outcomes_log_for_an_autograder():
    check("00.2", None, quiet=True)
    check("00.2", 5, quiet=True)
    check("00.2", 3, quiet=True)
    log = outcomes()
    assert [o["status"] for o in log] == ["not attempted", "failed", "passed"]
    assert [o["attempt"] for o in log] == [1, 2, 3]
    assert all({"id", "status", "message"} <= set(o) for o in log)
    json.dumps(log)  # an autograder can store it as it is
    log[0]["status"] = "tampered"  # outcomes() hands out copies
    assert outcomes()[0]["status"] == "not attempted"
    assert exercises.latest() == {"00.2": "passed"}
    reset_outcomes()
    assert outcomes() == [] and exercises.latest() == {}


def test_hints_come_in_tiers_and_never_reveal_the_answer():
    first = check("00.2", 4, quiet=True)
    assert first.hints == () and "3" not in str(first)
    second = check("00.2", 4, quiet=True)
    assert len(second.hints) == 1 and "The three scales" in second.hints[0]
    third = check("00.2", 4, quiet=True)
    assert len(third.hints) == 2
    last = [check("00.2", 4, quiet=True) for _ in range(3)][-1]
    assert "solutions" in last.hints[-1]
    assert len(last.hints) == len(exercises.get("00.2").tiers())
    # a right answer carries no hints, and reset starts the tiers again
    assert check("00.2", 3, quiet=True).hints == ()
    reset_outcomes()
    assert check("00.2", 4, quiet=True).hints == ()


@pytest.mark.parametrize(
    "value, expected",
    [
        (3, 3.0),
        (np.float64(2.5), 2.5),
        (np.int64(3), 3.0),
        ("4.67", 4.67),
        (" 1e-3 ", 1e-3),
        (np.array(2.0), 2.0),
        (np.array([1.5]), 1.5),
        (3.0, 3.0),
    ],
)
def test_number_accepts_numpy_scalars_and_numeric_strings(value, expected):
    assert number(value, "x") == expected


@pytest.mark.parametrize(
    "value, error",
    [
        (True, TypeError),
        (np.bool_(False), TypeError),
        ("three", ValueError),
        ([1.0], TypeError),
        (np.ones(2), ValueError),
        (float("nan"), ValueError),
        (None, TypeError),
    ],
)
def test_number_refuses_what_is_not_one_number(value, error):
    with pytest.raises(error, match="number"):
        number(value, "x")


def test_integer_and_choice():
    assert integer(np.int64(3), "n") == 3 and integer("3", "n") == 3 and integer(3.0, "n") == 3
    with pytest.raises(ValueError, match="whole number"):
        integer(2.5, "n")
    assert choice(" B ", "abcd") == "b"
    for bad in ("E", "AB", "", 1):
        with pytest.raises(ValueError, match="letters A, B, C, D"):
            choice(bad, "abcd")


def test_numpy_and_string_answers_pass_the_checks(monkeypatch):
    assert check("00.2", np.int64(3), quiet=True)
    assert check("00.2", "3", quiet=True)
    assert check("04.6", np.float64(3.828), quiet=True)
    assert check("04.8", "1.0", quiet=True)


# ------------------------------------------------------------------ the chapters' checks


def _headings(chapter: str) -> list[str]:
    path = next(CHAPTERS.glob(f"{chapter}_*.ipynb"))
    nb = json.loads(path.read_text())
    heads = []
    for cell in nb["cells"]:
        if cell["cell_type"] == "markdown":
            src = "".join(cell["source"])
            heads += [line.lstrip("#").strip() for line in src.splitlines() if line.startswith("#")]
    return heads


@pytest.mark.parametrize("chapter", [0, 3, 4])
def test_every_hint_points_to_a_section_that_exists(chapter):
    heads = _headings(f"{chapter:02d}")
    for ex_id in exercises.registered(chapter):
        ex = exercises.get(ex_id)
        assert ex.section, f"{ex_id} names no section"
        assert any(ex.section in h for h in heads), (ex_id, ex.section, heads)


def _right_answers():
    from seqbook.dynamics.lyapunov import lyapunov_from_derivative
    from seqbook.exercises import ch03, ch04

    eig = np.max(np.abs(np.linalg.eigvals(ch04.A_PITCHFORK)))
    return {
        "00.2": 3,
        "03.1": ch03.true_gradient("b"),
        "03.2": ch03.true_gradient("u_prev"),
        "03.3": ch03.measured_decay(),
        "03.5": "B",
        "03.6": "C",
        "04.2": 1 / eig,
        "04.3": 4.6682,
        "04.4": float(
            lyapunov_from_derivative(
                lambda x: 3.8 * x * (1 - x),
                lambda x: 3.8 * (1 - 2 * x),
                np.linspace(0.1, 0.9, 8),
                steps=60000,
                transient=1000,
            ).mean()
        ),
        "04.5": "b",
        "04.6": 3.828,
        "04.7": "b",
        "04.8": 1.0,
    }


def test_right_answers_pass():
    for ex_id, answer in _right_answers().items():
        out = check(ex_id, answer, quiet=True)
        assert out.ok, (ex_id, out.message)


def _wrong_answers():
    """(id, wrong answer, words the feedback must contain)."""
    from seqbook.exercises import ch03

    g_b = ch03.true_gradient("b")
    tau = ch03.step_problem()["tau"]
    return [
        ("00.2", 4, "more than"),
        ("00.2", 2, "fewer than"),
        ("03.1", -g_b, "opposite sign"),
        ("03.1", g_b * tau, "1/τ"),
        ("03.1", _no_tanh_prime_b(), "derivative of tanh"),
        ("03.1", np.zeros(4), "disagree"),
        ("03.3", 0.75**11, "one leak step off"),
        ("03.3", 1.5, "more than 1"),
        ("03.5", "A", "not A"),
        ("03.6", "B", "not B"),
        (
            "04.2",
            float(np.max(np.abs(np.linalg.eigvals(exercises.ch04.A_PITCHFORK)))),
            "eigenvalue",
        ),
        ("04.3", 4.7514, "r_1, r_2, r_3"),
        ("04.3", 4.6563, "r_2, r_3, r_4"),
        ("04.4", math.log(2), "r = 4"),
        ("04.4", -0.2, "negative"),
        ("04.5", "c", "not c"),
        ("04.6", 3.83, "three decimals"),
        ("04.6", 3.9, "outside"),
        ("04.7", "c", "section 6"),
        ("04.8", math.log(2), "nats"),
    ]


def _no_tanh_prime_b():
    from seqbook.exercises import ch03

    p = ch03.step_problem()
    inv = 1 / p["tau"]
    u = (1 - inv) * p["u_prev"] + inv * (
        p["W"] @ np.tanh(p["u_prev"]) + p["W_in"] @ p["x"] + p["b"]
    )
    return inv * (np.tanh(u) - p["target"])


def _answer_text(ex_id, answer):
    """Strings that would give away the right answer in the feedback."""
    if isinstance(answer, str):
        return [f"not {answer}"]  # a wrong-answer message must not say "not <the right letter>"
    if isinstance(answer, np.ndarray):
        return [f"{answer[0]:.3f}"]
    return [f"{answer:.4f}", f"{answer:.3f}"] if isinstance(answer, float) else [f"is {answer}"]


def test_wrong_answers_get_feedback_that_says_what_is_wrong():
    right = _right_answers()
    for ex_id, wrong, words in _wrong_answers():
        reset_outcomes()
        out = check(ex_id, wrong, quiet=True)
        assert out.status == "failed", (ex_id, wrong, out.message)
        assert words in out.message, (ex_id, out.message)
        assert not re.match(r"(right|yes|correct)\b", out.message), out.message
        assert out.hints == (), "the first wrong try shows no hints yet"
        for leak in _answer_text(ex_id, right[ex_id]):
            assert leak not in out.message, (ex_id, leak, out.message)


def test_fold_feedback_names_the_quantity():
    from seqbook.dynamics.systems import neuron_fold_points

    folds = neuron_fold_points(6.0, -3.0)
    assert check("04.1", folds[:, 0], quiet=True)
    assert "potentials u" in check("04.1", folds[:, 1], quiet=True).message
    off = folds[:, 0] + [0.0, 0.01]
    msg = check("04.1", off, quiet=True).message
    assert "upper fold" in msg and "lower" not in msg


def test_chapter_01_and_02_checks_still_run():
    assert check("01.4", ["D", "C", "B"], quiet=True)
    assert not check("01.4", ["B", "C", "D"], quiet=True)
    assert check("02.2", None, quiet=True).status == "not attempted"


def test_gradient_feedback_names_the_missing_path():
    from seqbook.exercises import ch03

    p = ch03.step_problem()
    inv = 1 / p["tau"]
    ref = ch03.true_gradient("u_prev")
    a = np.tanh(ch03.step_problem()["u_prev"])
    u = (1 - inv) * p["u_prev"] + inv * (p["W"] @ a + p["W_in"] @ p["x"] + p["b"])
    delta = (np.tanh(u) - p["target"]) * (1 - np.tanh(u) ** 2)
    leak = (1 - inv) * delta
    assert check("03.2", ref, quiet=True)
    assert "leak term only" in check("03.2", leak, quiet=True).message
    assert "recurrent path only" in check("03.2", ref - leak, quiet=True).message
    transposed = leak + (1 - a**2) * (p["W"] @ (inv * delta))
    assert "transpose" in check("03.2", transposed, quiet=True).message
    with_no_fprime = leak + p["W"].T @ (inv * delta)
    assert "derivative of tanh" in check("03.2", with_no_fprime, quiet=True).message


def test_recognition_feedback_when_the_wrong_sequence_comes_back():
    from seqbook.experiments.bptt_basics import sequences

    s = sequences(60)
    assert check("03.4", s[3, 1:], quiet=True)
    out = check("03.4", s[2, 1:], quiet=True)  # the other figure eight
    assert not out and "closer to another sequence" in out.message
    assert "wrong form" in check("03.4", s[3], quiet=True).message  # 61 points, not 60
