"""The claims API of ``seqbook.experiments`` and the claims table."""

import numpy as np
import pytest

from seqbook import experiments
from seqbook.experiments import OURS, Result, check_declared, claim
from seqbook.viz.tables import claims_table


def _result():
    r = Result(metrics={"a": 1.0, "b": 2})
    r.add_claim("a is one", 1.0, np.float64(1.0), np.bool_(True), id="a_one",
                source=OURS, criterion="a == 1")  # fmt: skip
    r.add_claim("b is three", 3, 2, False, id="b_three", source="Paper 2000, Fig. 1",
                criterion="b == 3")  # fmt: skip
    return r


def test_claim_dict_has_the_seven_keys_and_plain_numbers():
    c = claim("x", np.array([1.0, 2.0]), np.float32(0.5), np.bool_(False), id="x",
              source=OURS, criterion="x < 1")  # fmt: skip
    assert tuple(c) == experiments.CLAIM_KEYS
    assert c["paper"] == [1.0, 2.0] and type(c["ours"]) is float and c["holds"] is False


def test_claim_by_id_and_unknown_id_names_the_known_ones():
    r = _result()
    assert r.claim("b_three")["paper"] == 3
    assert r.claim_ids == ("a_one", "b_three")
    with pytest.raises(KeyError, match="a_one, b_three"):
        r.claim("c")


def test_id_source_and_criterion_are_required():
    r = Result()
    with pytest.raises(TypeError, match="criterion"):
        r.add_claim("x", 1, 1, True, id="x", source=OURS)
    with pytest.raises(TypeError, match="id"):
        r.add_claim("x", 1, 1, True, source=OURS, criterion="c")
    with pytest.raises(TypeError, match="source must be a non-empty str, got None"):
        claim("x", 1, 1, True, id="x", source=None, criterion="c")


def test_repeated_or_malformed_id_is_refused():
    r = _result()
    with pytest.raises(ValueError, match="already used"):
        r.add_claim("again", 1, 1, True, id="a_one", source=OURS, criterion="c")
    with pytest.raises(ValueError, match="must match"):
        r.add_claim("bad", 1, 1, True, id="Has Space", source=OURS, criterion="c")
    with pytest.raises(TypeError, match="source must be a non-empty str"):
        r.add_claim("bad", 1, 1, True, id="ok", source="", criterion="c")
    with pytest.raises(TypeError, match="holds must be a bool"):
        r.add_claim("bad", 1, 1, "yes", id="ok2", source=OURS, criterion="c")


def test_check_declared_accepts_exact_and_names_the_differences():
    class Mod:
        __name__ = "fake"
        METRICS = ("a", "b")
        CLAIMS = ("a_one", "b_three")

    check_declared(Mod, _result())
    Mod.METRICS = ("a", "c")
    with pytest.raises(ValueError, match=r"missing \['c'\], undeclared \['b'\]"):
        check_declared(Mod, _result())
    Mod.METRICS = ("a", "b")
    Mod.CLAIMS = ("b_three", "a_one")
    with pytest.raises(ValueError, match="differ from CLAIMS"):
        check_declared(Mod, _result())
    Mod.CLAIMS = ("a_one", "b_three")
    r = _result()
    r.claims[0]["source"] = None
    with pytest.raises(ValueError, match="has no source"):
        check_declared(Mod, r)


def test_table_has_source_and_criterion_and_shows_numbers_not_quoted_strings():
    r = _result()
    r.add_claim("list", [0.123456, 2], [np.float64(1e-7), 3.0], True, id="lst",
                source=OURS, criterion="c")  # fmt: skip
    t = claims_table(r.claims)
    assert t.header == ["id", "claim", "paper", "ours", "holds", "source", "criterion"]
    s = str(t)
    assert "[0.1235, 2]" in s and "[1.000e-07, 3]" in s and "'" not in s
    assert "Paper 2000, Fig. 1" in s and "a == 1" in s and "✓" in s and "✗" in s
    h = t._repr_html_()
    assert h.count("<tr>") == 4 and "<th style='text-align:left'>criterion</th>" in h
    # a claim from before the transition shows dashes, not an error
    old = claims_table([{"claim": "x", "paper": 1, "ours": 1, "holds": True}])
    assert "—" in str(old)
    with pytest.raises(ValueError, match="needs the key 'holds'"):
        claims_table([{"claim": "x", "paper": 1, "ours": 1}])


@pytest.mark.parametrize("name", experiments.EXPERIMENTS)
def test_every_experiment_declares_its_metrics_and_claim_ids(name):
    mod = experiments.get(name)
    for attr in ("METRICS", "CLAIMS"):
        v = getattr(mod, attr, None)
        assert isinstance(v, tuple) and v and all(isinstance(s, str) for s in v), (name, attr)
        assert len(set(v)) == len(v), f"{name}.{attr} has repeated names"
    assert all(experiments._ID.match(c) for c in mod.CLAIMS), mod.CLAIMS
