"""Chapter 13's experiment: every model on every common task (seqbook.experiments.comparison)."""

import copy
import re

import numpy as np
import pytest

from seqbook.compare.adapters import SelfOrgAdapter
from seqbook.experiments import Result, check_declared
from seqbook.experiments import comparison as C

MARKS = ("cannot represent: ", "not applicable: ")


@pytest.fixture(scope="module")
def result():
    return C.run("quick", seed=0, progress=False)


def test_declared_metrics_and_claims(result):
    check_declared(C, result)
    pattern = re.compile(r"^(\w+)\[(\w+)\]\[(\w+)\]$")
    cells = [k for k in C.METRICS if "[" in k]
    assert len(cells) == len(C.MEASURES) * len(C.MODEL_NAMES) * len(C.TASK_NAMES)
    for k in cells:
        q, m, t = pattern.match(k).groups()
        assert q in C.MEASURES and m in C.MODEL_NAMES and t in C.TASK_NAMES


def test_every_cell_is_measured_or_marked_with_a_reason(result):
    n_sigma = len(result.metrics["noise_sigmas"])
    for k, v in result.metrics.items():
        if "[" not in k:
            continue
        if isinstance(v, str):
            assert v.startswith(MARKS) and len(v) > 30, (k, v)
        elif k.startswith("noise_robustness"):
            assert len(v) == n_sigma and all(np.isfinite(v)), (k, v)
        elif k.startswith("fault_robustness"):
            assert len(v) == 2 and all(np.isfinite(v)), (k, v)
        else:
            assert np.isfinite(v) and v >= 0, (k, v)
    # the marks sit where they belong
    m = result.metrics
    assert m["recognition_accuracy[selforg][shared_state]"].startswith("cannot represent")
    assert m["recognition_accuracy[ctrnn][figure_eight]"].startswith("not applicable")
    assert m["ambiguity_success[rnnpb][handwriting]"].startswith("not applicable")
    assert isinstance(m["recognition_accuracy[rnnpb][handwriting]"], float)


def test_winners_are_read_from_the_errors(result):
    m = result.metrics
    for t, w in m["winners"].items():
        errs = {n: m[C.key("generation_error", n, t)] for n in C.MODEL_NAMES}
        assert errs[w] == min(errs.values())
    assert result.arrays["paths[selforg][figure_eight]"].shape == (1, 48, 2)


def test_one_shot_memory_is_exact_on_the_eight_at_any_scale(result):
    m = result.metrics
    assert m["generation_error[selforg][figure_eight]"] < 1e-5
    assert m["ambiguity_success[selforg][figure_eight]"] == 1.0
    assert m["ambiguity_success[selforg][puma_figure_eight]"] == 1.0
    assert result.claim("crossing_context")["holds"]


def test_without_a_delay_line_the_memory_loses_the_crossing(monkeypatch):
    # the ingredient of the crossing claim: the time-varying context (depth D)
    monkeypatch.setattr(SelfOrgAdapter, "DEPTH", 0)
    broken = C.cell("selforg", "figure_eight", "quick", 0)
    assert broken["ambiguity_success"] < 1.0


def _reclaim(result, **changes) -> Result:
    res = Result(metrics=copy.deepcopy(result.metrics))
    res.metrics.update(changes)
    C._claims(res)
    return res


def test_claims_fail_when_their_ingredient_is_broken(result):
    k = C.key
    cases = {
        "crossing_context": {k("ambiguity_success", "selforg", "figure_eight"): 0.5},
        "one_shot_fastest": {k("train_seconds", "selforg", t): 1e3 for t in C.TASK_NAMES},
        "midway_window": {k("midway_start_error", "selforg", "shared_state"): 10.0},
        "goal_by_intention": {k("ambiguity_success", "rnnpb", "goal_branching"): 0.0},
        "recognition_handwriting": {k("recognition_accuracy", "jordan", "handwriting"): 0.1},
        "stochastic_mtrnn": {k("generation_error", "mtrnn", "stochastic_branching"): 0.9},
        "redundancy_faults": {k("fault_robustness", "selforg", "figure_eight"): [0.0, 99.0]},
        "eight_in_the_world": {
            k("generation_error", "ctrnn", "figure_eight"): 0.0,
            k("generation_error", "ctrnn", "puma_figure_eight"): 1.0,
        },
        "no_single_winner": {"winners": {t: "ctrnn" for t in C.TASK_NAMES}},
    }
    assert set(cases) == set(C.CLAIMS)
    for cid, change in cases.items():
        assert not _reclaim(result, **change).claim(cid)["holds"], cid
    # and the right ingredients make them hold
    good = {k("ambiguity_success", n, "goal_branching"): 1.0 for n in C.MODEL_NAMES} | {
        k("generation_error", "mtrnn", "stochastic_branching"): 0.0
    }
    held = _reclaim(result, **good)
    assert held.claim("goal_by_intention")["holds"] and held.claim("stochastic_mtrnn")["holds"]


def test_bad_scale():
    with pytest.raises(ValueError, match="scale"):
        C.settings("huge")


# --------------------------------------------------------------------------- the exercises
def test_exercise_sections_exist_in_the_chapter():
    import json
    from pathlib import Path

    from seqbook import exercises

    path = Path(__file__).resolve().parents[1] / "chapters" / "13_models_side_by_side.ipynb"
    heads = [
        line.lstrip("#").strip()
        for cell in json.loads(path.read_text())["cells"]
        if cell["cell_type"] == "markdown"
        for line in "".join(cell["source"]).splitlines()
        if line.startswith("#")
    ]
    ids = exercises.registered(13)
    assert len(ids) >= 5
    for ex_id in ids:
        assert any(exercises.get(ex_id).section in h for h in heads), ex_id


def test_exercise_checks_accept_the_right_answers_and_explain_wrong_ones(result):
    from seqbook import compare, nn
    from seqbook.exercises import ch13, check

    ch13.use(result)
    f20 = {
        n: result.metrics[C.key("fault_robustness", n, "figure_eight")][1] for n in C.MODEL_NAMES
    }
    worst = max(f20, key=f20.get)

    class Elman(compare.NetAdapter):
        name = "elman_x"

        def build(self, task, rng):
            return nn.CTRNN(task.dim, 8, task.dim, tau=1.0, n_seq=task.n_seq, c0_units=[0], rng=rng)

        def fault_units(self):
            return self.model.unit_groups()["hidden"]

    class Leaky(Elman):
        name = "leaky_x"

        def build(self, task, rng):
            return nn.CTRNN(task.dim, 8, task.dim, tau=2.0, n_seq=task.n_seq, c0_units=[0], rng=rng)

    right = {"13.1": 1210, "13.2": 0.375, "13.3": worst, "13.4": "c", "13.5": Elman, "13.6": "b"}
    for ex_id, ans in right.items():
        assert check(ex_id, ans, quiet=True).ok, ex_id
    wrong = [
        ("13.1", 1186, "initial states"),
        ("13.1", 1176, "biases"),
        ("13.2", 0.75, "half the sum"),
        ("13.2", 0.5, "one row"),
        ("13.4", "a", "not A"),
        ("13.5", Leaky, "every τ must be 1"),
        ("13.6", "d", "not D"),
    ]
    other = next(n for n in C.MODEL_NAMES if n != worst)
    wrong.append(
        ("13.3", other, "with 20 % dead units" if other != min(f20, key=f20.get) else "most robust")
    )
    for ex_id, ans, words in wrong:
        out = check(ex_id, ans, quiet=True)
        assert not out.ok and words in out.message, (ex_id, out.message)
        assert str(right[ex_id]) not in out.message or ex_id in ("13.4", "13.6"), (
            ex_id,
            out.message,
        )
