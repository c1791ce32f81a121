"""benchmarks/run_all.py: tables are replaced between their markers and nowhere else."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


run_all = _load("run_all")
paper_scale = _load("paper_scale")


def test_replace_between_keeps_the_prose_and_other_tables():
    readme = (
        "# T\nprose one\n<!-- begin: a -->\nold a\n<!-- end: a -->\nprose two\n"
        "<!-- begin: b -->\n| old | b |\n<!-- end: b -->\ntail\n"
    )
    new = run_all.replace_between(readme, "a", "| new | a |")
    assert new == readme.replace("old a", "| new | a |")
    assert run_all.replace_between(new, "a", "again") == readme.replace("old a", "again")
    with pytest.raises(ValueError, match="no <!-- begin: c -->"):
        run_all.replace_between(readme, "c", "x")


def test_last_table_takes_the_last_block():
    out = "noise\n| a | b |\n|---|---|\n| 1 | 2 |\ntext\n| x |\n|---|\n| 9 |\n"
    assert run_all.last_table(out) == "| x |\n|---|\n| 9 |"
    assert run_all.last_table("no table here") is None


def test_every_benchmark_has_markers_in_the_readme():
    readme = (ROOT / "benchmarks" / "README.md").read_text()
    for name in run_all.BENCHMARKS:
        run_all.replace_between(readme, name, "x")  # raises if the markers are missing
        assert (ROOT / "benchmarks" / run_all.BENCHMARKS[name][0]).exists()


def test_paper_projection_from_progress_bars(tmp_path):
    log = tmp_path / "bars.jsonl"
    log.write_text(
        '{"ev": "open", "bar": 1, "desc": "stages", "n": 0, "total": 4, "t": 2.0}\n'
        '{"ev": "update", "bar": 1, "desc": "stages", "n": 1, "total": 4, "t": 12.0}\n'
        '{"ev": "open", "bar": 2, "desc": "inner", "n": 0, "total": 10, "t": 12.0}\n'
        '{"ev": "update", "bar": 2, "desc": "inner", "n": 5, "total": 10, "t": 17.0}\n'
        '{"ev": "close", "bar": 2, "desc": "inner", "n": 10, "total": 10, "t": 22.0}\n'
    )
    est, why = paper_scale._project(log, elapsed=22.0)
    # the open bar: 1 of 4 stages in the 20 s since it opened at t = 2 -> 2 + 20 * 4 = 82 s
    assert est == pytest.approx(82.0)
    assert "stages" in why and "1/4" in why
    est, why = paper_scale._project(tmp_path / "missing.jsonl", elapsed=5.0)
    assert est is None and "no progress bar" in why
