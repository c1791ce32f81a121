"""benchmarks/run_all.py: tables are replaced between their markers and nowhere else."""

from __future__ import annotations

import importlib.util
import re
import time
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


# ---------------------------------------------------------------------------------------------
# chapter_times.py

chapter_times = _load("chapter_times")
ci_time = _load("ci_time")


def _rec(status="ok", cpu=30.0, wall=90.0, load=4.2, sha="abc", **kw):
    rec = {"status": status, "cpu_s": cpu, "wall_s": wall, "load": load}
    rec.update(when="2026-12-17 13:07 UTC", commit="1234567", notebook_sha256=sha, **kw)
    return rec


def test_chapter_table_judges_cpu_minutes_and_keeps_every_chapter():
    data = {
        # 1.0 CPU min although 5 wall min: met, the target is judged from CPU time
        "00_a": {"quick": _rec(cpu=60.0, wall=300.0), "book": _rec(cpu=16 * 60.0, wall=1000.0)},
        "01_b": {"quick": _rec("failed", error="ValueError: boom | here")},
        "02_c": {"book": _rec("timed out", error="stopped after 60 s")},
    }
    table = chapter_times.markdown(data, ["00_a", "01_b", "02_c", "03_d"], {"00_a": "abc"})
    lines = table.splitlines()
    assert len(lines) == 2 + 4  # header, rule, one row per chapter: none dropped
    cells = [len(re.findall(r"(?<!\\)\|", ln)) for ln in lines]  # an error's "|" is escaped
    assert cells == [cells[0]] * len(lines)
    a, b, c, d = lines[2:]
    assert "| 00_a | 1.0 | 5.0 | 4.2 | met | 16.0 | 16.7 | 4.2 | missed |" in a
    assert "failed (ValueError: boom \\| here)" in b and "missed (did not finish)" in b
    assert b.count("not measured") == 2  # book cells
    assert "timed out (stopped after 60 s)" in c
    assert d.startswith("| 03_d | not measured | – | – | not measured | not measured |")
    changed = chapter_times.markdown(data, ["00_a"], {"00_a": "def"})
    assert "met (notebook changed since)" in changed


def test_chapter_selection_keeps_the_given_order(tmp_path):
    for n in ("00_x", "01_y", "13_z"):
        (tmp_path / f"{n}.ipynb").write_text("{}")
    nbs = chapter_times.notebooks(tmp_path)
    assert [nb.stem for nb in nbs] == ["00_x", "01_y", "13_z"]
    assert [nb.stem for nb in chapter_times.select(nbs, "13,0")] == ["13_z", "00_x"]
    with pytest.raises(ValueError, match="no chapter '07'"):
        chapter_times.select(nbs, "07")


def test_last_error_line_strips_colour_codes():
    err = "Traceback\n\x1b[0;31mValueError\x1b[0m: boom\n\n"
    assert chapter_times.last_error_line(err) == "ValueError: boom"
    assert chapter_times.last_error_line("") == "(no error output)"


def _notebook(path, source):
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(source)]
    nbformat.write(nb, path)
    return path


def test_run_chapter_measures_keeps_and_reports_failures(tmp_path):
    import nbformat

    ok = _notebook(
        tmp_path / "00_ok.ipynb",
        "import os, time\nt = time.process_time()\nwhile time.process_time() - t < 1.0: pass\n"
        "print(os.environ['SEQBOOK_SCALE'], os.environ['OPENBLAS_NUM_THREADS'])",
    )
    rec = chapter_times.run_chapter(ok, "quick", timeout=120, keep=tmp_path / "kept")
    assert rec["status"] == "ok", rec
    assert rec["cpu_s"] >= 1.0  # the kernel's busy second is counted: it is a waited-for child
    assert rec["wall_s"] >= 1.0 and rec["load"] >= 0
    kept = nbformat.read(tmp_path / "kept" / "quick" / "00_ok.ipynb", as_version=4)
    assert kept.cells[0].outputs[0]["text"].split() == ["quick", "1"]
    bad = _notebook(tmp_path / "01_bad.ipynb", "raise ValueError('boom')")
    rec = chapter_times.run_chapter(bad, "book", timeout=120)
    assert rec["status"] == "failed" and rec["error"] == "ValueError: boom"
    with pytest.raises(ValueError, match="scale must be one of"):
        chapter_times.run_chapter(ok, "paper", timeout=1)


# ---------------------------------------------------------------------------------------------
# paper_scale.py: projection from a running sweep's cache


def test_bar_task_seconds_reads_one_worker_intervals():
    text = (
        "runs:   0%|   | 0/40 [00:00<?, ?task/s]\rruns:   2%|▎  | 1/40 [13:12<8:35:01, 792s/task]"
        "\rruns:   5%|▌  | 2/40 [19:58<5:58:04, 565s/task]\rruns: 10%| | 4/40 [26:59<3:10, 3s/task]"
        "\nruns:  65%|██ | 26/40 [00:00<?, ?task/s]\rruns:  68%|██ | 27/40 [02:33<33:10, 153s/task]"
        "\rruns:  70%|██ | 28/40 [1:00:03<33:10, 153s/task]"
    )
    # 0 -> 1: 792 s; 1 -> 2: 406 s; 2 -> 4 skipped (two tasks); the resumed bar: 153 s, then 3450 s
    assert paper_scale.bar_task_seconds(text) == [792.0, 406.0, 153.0, 3450.0]
    assert paper_scale.bar_task_seconds("no bar") == []


def toy_task(seed: int, group: str) -> dict:
    return {"value": float(seed), "seconds": 10.0 * (seed + 1)}


def toy_untimed(seed: int, group: str) -> dict:
    return {"value": float(seed)}


def toy_cpu_timed(seed: int, group: str) -> dict:
    return {"value": float(seed), "seconds": 100.0, "cpu_seconds": 10.0 * (seed + 1)}


def test_project_cache_from_the_finished_tasks(tmp_path, monkeypatch):
    from seqbook.parallel import sweep

    tasks = [{"seed": s, "group": "ab"[s % 2]} for s in range(6)]
    cache = tmp_path / "cache"
    sweep(toy_task, tasks[:3], cache_dir=cache)  # 3 of 6 finished: 10, 20, 30 s
    (cache / "0123.npz").write_bytes(b"not ours")  # a file of no task: counted, not read
    monkeypatch.setitem(paper_scale.CACHE_SOURCES, "comparison", lambda: (toy_task, tasks, "group"))
    r = paper_scale.project_cache("comparison", cache, [], scaling=1.6)
    assert (r["finished"], r["total"], r["foreign"], r["stale"]) == (3, 6, 1, 0)
    assert r["per_task"] == pytest.approx(20.0) and r["seconds"] == pytest.approx(120.0)
    assert r["two"] == pytest.approx(120.0 / 1.6) and r["groups"] == ["a", "b"]
    assert "3 tasks" in r["source"]
    table = paper_scale.markdown([{"experiment": "comparison", "sweeps": True, "one": r}], 1.6)
    assert "3 of 6 tasks finished" in table and "met (projected from the measured" in table

    # no recorded seconds: the 1-worker progress bar is the source; without it, no figure
    cache2 = tmp_path / "cache2"
    sweep(toy_untimed, tasks[:2], cache_dir=cache2)
    monkeypatch.setitem(
        paper_scale.CACHE_SOURCES, "comparison", lambda: (toy_untimed, tasks, "group")
    )
    r = paper_scale.project_cache("comparison", cache2, [], scaling=2.0)
    assert r["seconds"] is None and r["why"] == "no per-task time recorded"
    bars = tmp_path / "bars.err"
    bars.write_text("r: 0/6 [00:00<?, ?]\rr: 1/6 [01:00<5:00, 60s/task]\rr: 2/6 [03:00<4:00, 2]")
    r = paper_scale.project_cache("comparison", cache2, [bars], scaling=2.0)
    assert r["per_task"] == pytest.approx(90.0) and r["seconds"] == pytest.approx(540.0)
    assert "progress bar (2 task intervals in bars.err)" in r["source"]
    with pytest.raises(ValueError, match="is not a folder"):
        paper_scale.read_cache(toy_task, tasks, tmp_path / "missing")


def test_a_complete_cache_is_measured_as_the_sum_of_its_tasks(tmp_path, monkeypatch):
    from seqbook.parallel import sweep

    tasks = [{"seed": s, "group": "ab"[s % 2]} for s in range(3)]
    cache = tmp_path / "cache"
    sweep(toy_task, tasks, cache_dir=cache)  # 10 + 20 + 30 s
    monkeypatch.setitem(paper_scale.CACHE_SOURCES, "comparison", lambda: (toy_task, tasks, "group"))
    r = paper_scale.project_cache("comparison", cache, [], scaling=2.0)
    assert r["complete"] and r["seconds"] == pytest.approx(60.0)
    row = {"experiment": "comparison", "sweeps": True, "one": r}
    c = paper_scale.cells(row, 2.0)
    assert c["mark"] == "met" and "measured in the cache: all 3 tasks finished" in c["one"]
    stored = {**row, "cells": c, "when": "2026-12-17 18:00 UTC", "commit": "abc1234", "load": 0.3}
    assert paper_scale.markdown([stored]).endswith("| cache read 2026-12-17 18:00 UTC `abc1234` |")
    # one task missing: projected again (mean × total), never "measured"
    (cache / f"{__import__('seqbook').parallel.task_key(toy_task, tasks[2])}.npz").unlink()
    r = paper_scale.project_cache("comparison", cache, [], scaling=2.0)
    assert not r["complete"] and r["seconds"] == pytest.approx(45.0)
    assert paper_scale.cells({**row, "one": r}, 2.0)["mark"].startswith("met (projected")
    assert "wall seconds, an upper bound" in paper_scale.cells(row, 2.0)["one"]


def test_tasks_that_clock_their_cpu_time_are_measured_in_cpu_seconds(tmp_path, monkeypatch):
    from seqbook.parallel import sweep

    tasks = [{"seed": s, "group": "a"} for s in range(3)]
    cache = tmp_path / "cache"
    sweep(toy_cpu_timed, tasks, cache_dir=cache)  # 100 s wall each under load, 10 + 20 + 30 CPU s
    monkeypatch.setitem(
        paper_scale.CACHE_SOURCES, "comparison", lambda: (toy_cpu_timed, tasks, "group")
    )
    r = paper_scale.project_cache("comparison", cache, [], scaling=2.0)
    assert r["clock"] == "cpu" and r["complete"] and r["seconds"] == pytest.approx(60.0)
    assert "cpu_seconds" in r["source"]
    one = paper_scale.cells({"experiment": "comparison", "sweeps": True, "one": r}, 2.0)["one"]
    assert "CPU seconds of the worker processes" in one and "upper bound" not in one


@pytest.mark.parametrize(
    ("name", "group"), [("droniou2014", "kind"), ("tani2008_goals", "network")]
)
def test_network_sweeps_are_cache_sources_with_the_runs_tasks(name, group):
    import importlib

    m = importlib.import_module(f"seqbook.experiments.{name}")
    fn, tasks, key = paper_scale.CACHE_SOURCES[name]()
    assert fn is m.train_network and key == group
    assert [t[group] for t in tasks] == list(m.NETWORKS)
    assert {t["scale"] for t in tasks} == {"paper"}
    assert tasks == m.network_tasks("paper", 0)  # what the CLI's --scale paper run caches


def test_the_mtrnn_ratio_sweep_is_a_cache_source_with_the_runs_tasks():
    from seqbook.experiments import tani2014_mtrnn as m

    fn, tasks, key = paper_scale.CACHE_SOURCES["tani2014_mtrnn"]()
    assert fn is m.sweep_task and key == "ratio" and len(tasks) == 25
    assert tasks == m.sweep_tasks("paper", 0) and {t["scale"] for t in tasks} == {"paper"}


@pytest.mark.parametrize(
    ("name", "fn", "tasks", "group", "n"),
    [
        ("tani2014_language", "train_condition", "condition_tasks", "condition", 4),
        ("tani2008_experts", "train_model", "training_tasks", "training", 5),
        ("bptt_basics", "train_task", "sweep_tasks", "kind", 27),
        ("comparison", "cell", "cell_tasks", "model", 42),
    ],
)
def test_the_other_sweeps_are_cache_sources_with_the_runs_tasks(name, fn, tasks, group, n):
    import importlib

    m = importlib.import_module(f"seqbook.experiments.{name}")
    got_fn, got, key = paper_scale.CACHE_SOURCES[name]()
    assert got_fn is getattr(m, fn) and key == group and len(got) == n
    assert got == getattr(m, tasks)("paper", 0) and {t["scale"] for t in got} == {"paper"}


def test_paper_rows_are_stored_and_a_partial_run_keeps_the_others(tmp_path, monkeypatch):
    results = tmp_path / "paper_times.json"
    calls = []

    def fake_run_one(name, jobs, budget):
        calls.append((name, jobs))
        return {"seconds": 120.0, "cpu_seconds": 100.0, "how": "measured", "why": "",
                "run_wall": 120.0, "run_cpu": 100.0}  # fmt: skip

    monkeypatch.setattr(paper_scale, "run_one", fake_run_one)
    monkeypatch.setattr(paper_scale, "measured_scaling", lambda: 1.5)
    paper_scale.main(["--only", "logistic_lyapunov", "--results", str(results)])
    first = paper_scale.load_results(results)
    assert (
        list(first) == ["logistic_lyapunov"]
        and first["logistic_lyapunov"]["cells"]["mark"] == "met"
    )
    assert {"when", "commit", "load"} <= set(first["logistic_lyapunov"])
    paper_scale.main(["--only", "araujo2002", "--results", str(results)])
    both = paper_scale.load_results(results)
    assert set(both) == {"logistic_lyapunov", "araujo2002"}
    assert both["logistic_lyapunov"] == first["logistic_lyapunov"]  # kept, not re-measured
    assert calls == [("logistic_lyapunov", None), ("araujo2002", 1)]
    table = paper_scale.markdown(paper_scale.table_rows(both)).splitlines()
    assert len(table) == 2 + len(paper_scale.experiments.EXPERIMENTS)  # every experiment a row
    never = [ln for ln in table if "no run stored" in ln]
    assert len(never) == len(paper_scale.experiments.EXPERIMENTS) - 2
    with pytest.raises(SystemExit):
        paper_scale.main(["--only", "no_such_experiment", "--results", str(results)])
    results.write_text("[1, 2]")
    with pytest.raises(ValueError, match="not a paper-times file"):
        paper_scale.load_results(results)


def test_the_stored_paper_rows_name_only_experiments_that_exist():
    stored = paper_scale.load_results(paper_scale.RESULTS)
    assert set(stored) <= set(paper_scale.experiments.EXPERIMENTS)
    for name, row in stored.items():
        assert {"cells", "when", "commit", "load", "sweeps"} <= set(row), name


def test_paper_table_marks_every_row():
    rows = [
        {"experiment": "a", "sweeps": False,
         "one": {"how": "measured", "seconds": 100.0, "cpu_seconds": 90.0, "why": ""}},
        {"experiment": "b", "sweeps": True,
         "one": {"how": "projected", "seconds": 4e4, "cpu_seconds": 2e4, "why": "bar 'x' at 1/9",
                 "budget": 120.0, "run_wall": 120.0, "run_cpu": 60.0}},
        {"experiment": "c", "sweeps": True,
         "one": {"how": "projected", "seconds": 8e4, "cpu_seconds": 7e4, "why": "bar 'y' at 1/99",
                 "budget": 120.0, "run_wall": 120.0, "run_cpu": 105.0}},
        {"experiment": "d", "sweeps": False,
         "one": {"how": "failed (exit 1)", "seconds": None, "cpu_seconds": None, "why": "boom"}},
    ]  # fmt: skip
    lines = paper_scale.markdown(rows, scaling=2.0).splitlines()[2:]
    assert "1.5 min CPU, 1.7 min wall (measured)" in lines[0] and lines[0].endswith("| met | – |")
    assert "(one process: as 1 worker)" in lines[0]
    # 2e4 CPU s / 2.0 = 2.78 h on 2 cores: below 8 h but a low projection, so not "met"
    assert "≈ 2.78 h+ (projected: 1 worker / 2.00)" in lines[1] and "| open:" in lines[1]
    assert "at a CPU share of 0.50" in lines[1]
    assert lines[2].endswith("| missed (projected) | – |")  # 7e4 / 2 = 9.7 h > 8 h
    assert "failed (exit 1): boom" in lines[3] and lines[3].endswith("| not measured | – |")


def test_measured_scaling_reads_the_sweep_table(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("x\n| 1 job (this process) | 6.77 | 1.00× | yes | – |\n"
                      "| 2 loky jobs | 3.60 | 1.88× | yes | ≥ 1.7×, met |\n")  # fmt: skip
    assert paper_scale.measured_scaling(readme) == pytest.approx(1.88)
    readme.write_text("no table")
    assert paper_scale.measured_scaling(readme) is None


# ---------------------------------------------------------------------------------------------
# ci_time.py: the log of .ci/run


CI_LOG = """\
install: 49 s
chromium: Chromium 120 (61 s)
seqbook 0.1 python 3.11.7
All checks passed!
lint: 62 s
tests/test_x.py::test_prints PASSED  # a test printing '3 passed' must not count
3 passed
........................................................................ [100%]
=============== 2109 passed, 1 skipped, 4 warnings in 820.07s (0:13:40) ===============
tests: 880 s (exit 0)
"""


def test_ci_log_parsing_and_table():
    got = ci_time.parse(CI_LOG)
    assert got == {"install": 49, "lint": 62, "tests": 880, "passed": 2109, "failed": 0}
    row = {"commit": "abc1234", "seconds": 900.0, "exit": 0, **got}
    line = ci_time.markdown(row).splitlines()[2]
    assert line == "| abc1234 | 0.8 | 0.2 | 13.6 | 2109 | 15.0 | met |"
    bad = CI_LOG.replace("2109 passed, 1 skipped", "2100 passed, 2 failed, 1 error").replace(
        "exit 0", "exit 1"
    )
    got = ci_time.parse(bad)
    assert (got["passed"], got["failed"]) == (2100, 3)
    line = ci_time.markdown({"commit": "abc", "seconds": 900.0, "exit": 1, **got}).splitlines()[2]
    assert "2100 (3 failed)" in line and "not measured: CI failed in tests (exit 1)" in line


def test_kill_tree_ends_a_grandchild_in_its_own_session(tmp_path):
    """The Jupyter kernel is a child of nbconvert in a session of its own: a timeout must end it
    too (killing nbconvert's process group alone would leave it running)."""
    import subprocess
    import sys

    import psutil

    pid_file = tmp_path / "grandchild.pid"
    code = (
        "import subprocess, sys, time\n"
        "p = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(600)'],"
        " start_new_session=True)\n"
        f"open({str(pid_file)!r}, 'w').write(str(p.pid))\n"
        "time.sleep(600)\n"
    )
    parent = subprocess.Popen([sys.executable, "-c", code], start_new_session=True)
    for _ in range(600):
        if pid_file.exists() and pid_file.read_text():
            break
        time.sleep(0.1)
    grandchild = psutil.Process(int(pid_file.read_text()))
    chapter_times.kill_tree(parent.pid)
    parent.wait(timeout=30)
    gone, alive = psutil.wait_procs([grandchild], timeout=30)
    assert not alive, "the grandchild in its own session was left running"


def test_run_chapter_reports_a_timeout(tmp_path):
    nb = _notebook(tmp_path / "02_slow.ipynb", "import time\ntime.sleep(600)")
    rec = chapter_times.run_chapter(nb, "quick", timeout=3)
    assert rec["status"] == "timed out" and rec["error"] == "stopped after 3 s"
    assert 3 <= rec["wall_s"] < 60


def test_ci_row_from_the_log_of_a_finished_run(tmp_path, capsys):
    row = ci_time.from_log(CI_LOG, "abc1234")
    assert row["seconds"] == 880.0 and row["exit"] == 0 and row["passed"] == 2109
    assert ci_time.markdown(row).splitlines()[2].endswith("| 14.7 | met |")
    # a log cut before the tests' end line is a failed run, not a met one
    cut = CI_LOG[: CI_LOG.index("tests: 880 s")]
    assert ci_time.from_log(cut, "abc")["exit"] == 1
    with pytest.raises(ValueError, match="not a CI log"):
        ci_time.from_log("hello", "abc")
    log = tmp_path / "ci.log"
    log.write_text(CI_LOG)
    assert ci_time.main(["--log", str(log), "--commit", "abc1234"]) == row
    assert "| abc1234 |" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        ci_time.main(["--log", str(log)])  # which commit did it test?
    with pytest.raises(SystemExit):
        ci_time.main(["--commit", "abc1234"])
