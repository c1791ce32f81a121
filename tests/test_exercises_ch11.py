"""Chapter 11's exercise checks: right answers pass, recognised wrong ones say what is wrong
(never the answer), every hint's section exists in the chapter."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from seqbook import exercises
from seqbook.exercises import ch11, check, reset_outcomes
from seqbook.experiments import Result
from seqbook.experiments import tani2014_chaos as C
from seqbook.tasks.markov import TUTORED, places_from_vision

CHAPTER = Path(__file__).resolve().parents[1] / "chapters" / "11_chaos_and_spontaneity.ipynb"


@pytest.fixture(autouse=True)
def _fresh_log():
    reset_outcomes()
    yield
    reset_outcomes()


@pytest.fixture(scope="module")
def result():
    """A Result carrying a (briefly trained) network, as the chapter's experiment stores it."""
    from seqbook.nn import Adam, fit

    cfg = C.settings("quick")
    demos, coding = C.tutoring_data("50", 3, cfg["n_sequences"], cfg["n_transitions"], 1.0)
    model = C.make_network(coding, cfg["n_sequences"], tau_slow=100.0, seed=0)
    fit(model, C.training_batch(demos, coding), Adam(0.003), 5, loss_kwargs={"mix": 0.5})
    arrays, meta = C.as_float64(model).to_checkpoint()
    res = Result(arrays={f"model:{k}": v for k, v in arrays.items()})
    res.arrays["model_meta"] = np.array(json.dumps(meta))
    ch11.use(res)
    return res


def _hand_mle(model, conditional: bool) -> float:
    cl = model.closed_loop_map()
    slow = model.groups()["slow"]
    rest = np.setdiff1d(np.arange(model.N), slow)
    u = ch11.start_state_11_3(model)[None].copy()
    for _ in range(ch11.TRANSIENT_11_3):
        u = cl.step(u)
    d = np.zeros_like(u)
    d[:, slow] = np.random.default_rng(5).standard_normal(slow.size)
    d *= ch11.D0_11_3 / np.linalg.norm(d)
    ref, pert, total = u, u + d, 0.0
    for t in range(1, ch11.STEPS_11_3 + 1):
        both = cl.step(np.concatenate([ref, pert]))
        ref, pert = both[:1], both[1:]
        if conditional:
            pert[:, rest] = ref[:, rest]
        if t % ch11.RENORM_11_3 == 0:
            D = pert - ref
            ds = np.linalg.norm(D[:, slow])
            total += np.log(ds / ch11.D0_11_3)
            D *= ch11.D0_11_3 / (ds if conditional else np.linalg.norm(D))
            pert = ref + D
    return total / ch11.STEPS_11_3


def test_registered_and_sections_exist():
    assert exercises.registered(11) == ["11.1", "11.2", "11.3", "11.4", "11.5", "11.6"]
    nb = json.loads(CHAPTER.read_text())
    heads = [
        line.lstrip("#").strip()
        for cell in nb["cells"]
        if cell["cell_type"] == "markdown"
        for line in "".join(cell["source"]).splitlines()
        if line.startswith("#")
    ]
    for ex_id in exercises.registered(11):
        ex = exercises.get(ex_id)
        assert any(ex.section in h for h in heads), (ex_id, ex.section)


def test_not_attempted_and_needs_the_result():
    assert check("11.1", None, quiet=True).status == "not attempted"
    ch11._STATE.clear()
    out = check("11.3", 0.1, quiet=True)
    assert out.status == "failed" and "use(result)" in out.message
    with pytest.raises(TypeError, match="tani2014_chaos"):
        ch11.use(Result())


def test_chain_exercises():
    c25, c12 = TUTORED["p25"], TUTORED["p12"]
    assert check("11.1", c25.entropy_rate(base=2), quiet=True)
    assert "nats" in check("11.1", c25.entropy_rate(), quiet=True).message
    pi25 = c25.stationary()
    wrong = check("11.1", -(pi25 * np.log2(pi25)).sum(), quiet=True)
    assert not wrong and "of π" in wrong.message
    right_row = -(0.25 * np.log2(0.25) + 0.75 * np.log2(0.75))
    assert "row only" in check("11.1", right_row, quiet=True).message
    assert f"{c25.entropy_rate(base=2):.4f}" not in wrong.message
    pi = c12.stationary()
    assert check("11.2", pi[0], quiet=True)
    assert "50 % chain" in check("11.2", 1 / 3, quiet=True).message
    assert "another place" in check("11.2", pi[1], quiet=True).message
    assert "too small" in check("11.2", 0.3, quiet=True).message


def test_hand_mle_matches_the_library_and_wrong_readings_are_named(result):
    ch11.use(result)
    model = C.trained_model(result)
    lam = _hand_mle(model, conditional=True)
    assert check("11.3", lam, quiet=True)
    ref = ch11._library_mle()["conditional"]
    assert abs(lam - ref) < 0.05 * abs(ref) + 2e-4
    wrong = check("11.3", ch11.RENORM_11_3 * ref, quiet=True)
    assert not wrong and "renormalisation interval" in wrong.message
    assert "summed" in check("11.3", ch11.STEPS_11_3 * ref, quiet=True).message
    assert "sign" in check("11.3", -ref, quiet=True).message
    assert f"{ref:+.6f}" not in wrong.message


def test_reading_transitions():
    v = ch11.vision_trace_11_4()
    seq = places_from_vision(v)[0]
    assert "".join("LCR"[i] for i in seq) == ch11.PLACES_11_4
    right = seq[:-1] == 2
    assert check("11.4", np.mean(seq[1:][right] == 1), quiet=True)
    hasty = places_from_vision(v, min_dwell=1)[0]
    r = hasty[:-1] == 2
    wrong = check("11.4", np.mean(hasty[1:][r] == 1), quiet=True)
    assert not wrong and "carry between left and right" in wrong.message


def test_think_exercises():
    for ex_id in ("11.5", "11.6"):
        assert check(ex_id, "b", quiet=True)
        for letter in "acd":
            out = check(ex_id, letter, quiet=True)
            assert not out and out.message.startswith(f"not {letter.upper()}")
