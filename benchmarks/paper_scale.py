"""Paper-scale time of every experiment: measured, or projected from a measured fraction.

Each experiment of ``seqbook.experiments.EXPERIMENTS`` runs as ``python -m seqbook reproduce NAME
--scale paper --json`` in a subprocess (through ``_tqdm_probe.py``, which logs its progress bars),
with 1 worker (``--jobs 1`` for one whose ``run`` sweeps) and one BLAS thread. The CPU seconds of
the run (``resource.getrusage(RUSAGE_CHILDREN)``) are recorded next to its wall seconds: with one
thread, CPU seconds are about what the run takes on a quiet core. A run that ends within
``--budget`` wall seconds is *measured*. A run still going is stopped there and *projected*: a
progress bar opened at ``t0`` that has done ``n`` of ``total`` steps by the stop needs about
``t0 + (stop - t0) * total / n`` wall seconds; the projection is the largest of these over the open
bars, and its CPU figure is that times the run's measured CPU share (CPU seconds / wall seconds).
Bars the run had not opened yet are not counted, so such a projection tends to be low ("≈ ... +").

**2 cores.** An experiment that does not sweep is one process: 2 cores do not make it faster. For
one that sweeps, the 2-core figure is projected from the 1-worker figure divided by the sweep
scaling of 2 workers that ``sweep_speed.py`` measured (read from the sweep table of
``benchmarks/README.md``, or ``--scaling``); the parts of a run outside its sweep do not divide, so
this figure is low.

**A paper sweep already running** (``--cache NAME=DIR``): the experiment is not run. The finished
tasks in ``DIR`` (the ``seqbook.parallel.sweep`` cache of that experiment's paper protocol at seed
0, read through ``seqbook.parallel``: ``.npz`` + JSON, checksums verified, never unpickled) give the
measured fraction: their per-task seconds, averaged, times the protocol's number of tasks is the
1-worker figure, divided by the measured sweep scaling on 2 cores. The per-task seconds are the
``cpu_seconds`` a task records itself when every finished task does (``seqbook.config.clocked``, as
in ``tani2008_goals``, ``tani2008_experts``, ``tani2014_language``, ``tani2014_mtrnn`` and
``comparison``: its worker's CPU time, about the time on a quiet core whatever the load), else its
``seconds`` (``tani2014_chaos.network_run``, ``droniou2014.train_network``); otherwise the
sweep's own progress bar, given with ``--bars NAME=FILE[,FILE...]`` (the stderr of the ``reproduce``
run): with 1 worker the time between two completions is one task's. The recorded ``seconds`` and
the bars are wall seconds of a machine shared with other work, i.e. upper bounds of the CPU seconds. Without either, the row says
that no per-task time was recorded.

When all of a sweep's tasks are in the cache, the 1-worker figure is the *sum* of their recorded
seconds: measured (the part of the run outside the sweep, e.g. the final analyses, not counted).

**Rows are kept** in ``--results`` (default ``benchmarks/paper_times.json``, merged like
``chapter_times.json``): each row holds its own time, commit and load, so the table can be filled
over several sessions (``--only NAME,...`` re-measures those rows and keeps the others) — the
whole protocol takes hours per experiment and rarely fits in one sitting. The table printed last
holds every experiment of ``seqbook.experiments.EXPERIMENTS``: a row never measured says so.

Target: the published protocol in one night, ≤ 8 h on 2 cores.

Run: ``python benchmarks/paper_scale.py [--budget 600] [--only NAME,...] [--cache NAME=DIR]
[--bars NAME=FILE] [--scaling 1.9] [--results FILE]``
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from seqbook import experiments, io

HERE = Path(__file__).resolve().parent
README = HERE / "README.md"
TARGET_H = 8.0
RESULTS = HERE / "paper_times.json"
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def sweeps(name: str) -> bool:
    return experiments.sweeps(name)


# --------------------------------------------------------------------------------------------
# a run, measured or projected from its progress bars


def _project(log: Path, elapsed: float) -> tuple[float | None, str]:
    """A lower bound of the whole run's seconds from the bars open when it was stopped."""
    bars: dict = {}
    if log.exists():
        for line in log.read_text().splitlines():
            try:
                ev = json.loads(line)
            except ValueError:
                continue
            b = bars.setdefault(ev["bar"], {"desc": ev.get("desc"), "t0": ev["t"]})
            b.update(n=ev.get("n") or 0, total=ev.get("total"), t=ev["t"], open=ev["ev"] != "close")
    best, why = None, f"still running after {elapsed:.0f} s; no progress bar reported a fraction"
    for b in bars.values():
        if not b["open"] or not b["total"] or b["n"] <= 0:
            continue
        s = elapsed - b["t0"]  # the bar has done n of total in s seconds
        est = b["t0"] + s * b["total"] / b["n"]
        if best is None or est > best:
            best = est
            why = f"bar {b['desc']!r} at {b['n']}/{b['total']} after {s:.0f} s"
    return best, why


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def run_one(name: str, jobs: int | None, budget: float) -> dict:
    with tempfile.TemporaryDirectory(prefix="seqbook-paper-") as tmp:
        log = Path(tmp, "bars.jsonl")
        cmd = [sys.executable, str(HERE / "_tqdm_probe.py"), str(log), "reproduce", name]
        cmd += ["--scale", "paper", "--json"]
        if jobs is not None:
            cmd += ["--jobs", str(jobs), "--cache", str(Path(tmp, "cache"))]
        cpu0, t0 = _children_cpu(), time.perf_counter()
        proc = subprocess.Popen(
            cmd,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            start_new_session=True,
            env=dict(os.environ, **ONE_THREAD),
        )
        try:
            out, err = proc.communicate(timeout=budget)
            elapsed = time.perf_counter() - t0
        except subprocess.TimeoutExpired:
            elapsed = time.perf_counter() - t0
            os.killpg(proc.pid, 9)  # the run and any worker processes it started
            proc.communicate()
            cpu = _children_cpu() - cpu0
            est, why = _project(log, elapsed)
            share = cpu / elapsed if elapsed > 0 else 1.0
            return {
                "seconds": est,
                "cpu_seconds": None if est is None else est * share,
                "how": "projected",
                "why": why,
                "budget": budget,
                "run_wall": elapsed,
                "run_cpu": cpu,
            }
        cpu = _children_cpu() - cpu0
        if proc.returncode != 0:
            last = [ln for ln in err.splitlines() if ln.strip()][-1:] or [""]
            return {
                "seconds": None,
                "cpu_seconds": None,
                "how": f"failed (exit {proc.returncode})",
                "why": last[0][:200],
            }
        payload = json.loads(out.strip().splitlines()[-1])
        return {
            "seconds": payload["seconds"],
            "cpu_seconds": cpu,
            "how": "measured",
            "why": "",
            "run_wall": elapsed,
            "run_cpu": cpu,
        }


# --------------------------------------------------------------------------------------------
# a running paper sweep: project from its cache


def _source(name: str, fn: str, group: str, tasks: str = "", tasks_of=None):
    """A loader of experiment ``name``'s paper sweep: ``() -> (fn, tasks, group)``, the tasks
    from ``module.<tasks>("paper", 0)`` (or ``tasks_of(module)``); imported only when read."""

    def load():
        import importlib

        m = importlib.import_module(f"seqbook.experiments.{name}")
        return getattr(m, fn), (tasks_of(m) if tasks_of else getattr(m, tasks)("paper", 0)), group

    return load


#: experiment -> () -> (the sweep's task function, the paper protocol's tasks, a grouping key)
CACHE_SOURCES = {
    "bptt_basics": _source("bptt_basics", "train_task", "kind", "sweep_tasks"),
    "tani2014_chaos": _source("tani2014_chaos", "network_run", "analyse",
                              tasks_of=lambda m: m._tasks(m.settings("paper"), 0)),
    "paine2005_evolution": _source("paine2005_evolution", "evolve_run", "network", "run_tasks"),
    "droniou2014": _source("droniou2014", "train_network", "kind", "network_tasks"),
    "tani2008_goals": _source("tani2008_goals", "train_network", "network", "network_tasks"),
    "tani2008_experts": _source("tani2008_experts", "train_model", "training", "training_tasks"),
    "tani2014_language": _source("tani2014_language", "train_condition", "condition",
                                 "condition_tasks"),
    "tani2014_mtrnn": _source("tani2014_mtrnn", "sweep_task", "ratio", "sweep_tasks"),
    "comparison": _source("comparison", "cell", "model", "cell_tasks"),
}  # fmt: skip


def read_cache(fn, tasks: list[dict], cache_dir: Path) -> dict:
    """The finished tasks of ``tasks`` in a ``seqbook.parallel.sweep`` cache; reads, never writes.

    Returns ``{"finished": {index: result}, "stale": n, "unreadable": n, "foreign": n}``:
    ``stale`` entries were written by another version of ``fn`` (not counted), ``unreadable`` ones
    fail their checks, ``foreign`` files in the folder belong to no task of ``tasks``."""
    from seqbook import parallel

    cache_dir = Path(cache_dir)
    if not cache_dir.is_dir():
        raise ValueError(f"--cache: {cache_dir} is not a folder")
    keys = [parallel.task_key(fn, t) for t in tasks]
    found = parallel._scan_cache(cache_dir, fn, tasks, keys=keys)
    finished = {i: v for i, (kind, v) in enumerate(found) if kind == "ok"}
    stale = sum(kind == "stale" for kind, _ in found)
    unreadable = sum(kind == "corrupt" for kind, _ in found)
    foreign = sum(1 for p in cache_dir.glob("*.npz") if p.stem not in set(keys))
    return {"finished": finished, "stale": stale, "unreadable": unreadable, "foreign": foreign}


_BAR = re.compile(r"(\d+)/(\d+) \[(?:(\d+):)?(\d+):(\d+)<")


def bar_task_seconds(text: str) -> list[float]:
    """Per-task seconds from a tqdm bar's text output of a 1-worker sweep.

    Each refresh reads ``n/total [elapsed<...``; when ``n`` grows by one, the elapsed time since the
    previous refresh is one task's (with 1 worker the tasks run one after the other). A bar that
    starts again (``n`` not growing, a resumed run) starts a new segment; a refresh where ``n`` grew
    by more than one is skipped (two tasks in one interval cannot be told apart)."""
    out, prev = [], None
    for m in _BAR.finditer(text.replace("\r", "\n")):
        n = int(m.group(1))
        el = int(m.group(3) or 0) * 3600 + int(m.group(4)) * 60 + int(m.group(5))
        if prev is not None and n == prev[0] + 1 and el >= prev[1]:
            out.append(float(el - prev[1]))
        prev = (n, el)
    return out


def project_cache(name: str, cache_dir: Path, bars: list[Path], scaling: float) -> dict:
    fn, tasks, group = CACHE_SOURCES[name]()
    got = read_cache(fn, tasks, cache_dir)
    fin = got["finished"]
    total = len(tasks)

    def recorded(key):
        return [
            float(v[key])
            for v in fin.values()
            if isinstance(v, dict) and isinstance(v.get(key), (int, float))
        ]

    clock = "wall"
    secs = recorded("cpu_seconds")
    if secs and len(secs) == len(fin):  # every finished task clocked its own CPU time
        clock = "cpu"
        source = f"the `cpu_seconds` each finished task recorded ({len(secs)} tasks)"
    else:
        secs = recorded("seconds")
    if clock == "wall" and secs:
        source = f"the `seconds` each finished task recorded ({len(secs)} tasks)"
    elif clock == "wall":
        secs = []
        for b in bars:
            secs += bar_task_seconds(Path(b).read_text(errors="replace"))
        source = (
            f"its 1-worker progress bar ({len(secs)} task intervals in "
            f"{', '.join(Path(b).name for b in bars)})"
            if secs
            else None
        )
    groups = sorted({str(tasks[i].get(group)) for i in fin})
    row = {
        "finished": len(fin),
        "total": total,
        "stale": got["stale"],
        "unreadable": got["unreadable"],
        "foreign": got["foreign"],
        "groups": groups,
        "group_key": group,
        "how": "cache",
        "clock": clock,
    }
    if not secs:
        row.update(seconds=None, why="no per-task time recorded" if fin else "no task finished")
        return row
    mean = sum(secs) / len(secs)
    complete = len(fin) == total and len(secs) == total  # every task ran and recorded its time
    one = sum(secs) if complete else mean * total
    row.update(
        per_task=mean,
        per_task_min=min(secs),
        per_task_max=max(secs),
        n_times=len(secs),
        source=source,
        complete=complete,
        seconds=one,
        two=one / scaling,
        scaling=scaling,
    )
    return row


# --------------------------------------------------------------------------------------------


def measured_scaling(readme: Path = README) -> float | None:
    """The 2-loky-jobs speed-up of the sweep table in ``readme`` (``None`` if absent)."""
    if not readme.exists():
        return None
    m = re.search(r"^\| 2 loky jobs \| [^|]+ \| ([0-9.]+)× \|", readme.read_text(), re.M)
    return float(m.group(1)) if m else None


def _pairs(items: list[str], flag: str) -> dict[str, str]:
    out = {}
    for it in items:
        name, sep, val = it.partition("=")
        if not sep or not name or not val:
            raise ValueError(f"{flag} expects NAME=VALUE, got {it!r}")
        if name not in experiments.EXPERIMENTS:
            raise ValueError(f"{flag}: {name!r} is not an experiment of seqbook.experiments")
        out[name] = val
    return out


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=float, default=600.0, help="seconds per run before projecting")
    ap.add_argument("--only", default=None, help="comma-separated experiment names")
    ap.add_argument("--cache", action="append", default=[], help="NAME=DIR of a running sweep")
    ap.add_argument("--bars", action="append", default=[], help="NAME=FILE[,FILE] progress bars")
    ap.add_argument("--scaling", type=float, default=None, help="2-worker sweep speed-up")
    ap.add_argument("--results", type=Path, default=RESULTS, help="the stored rows (JSON)")
    args = ap.parse_args(argv)
    try:
        caches = _pairs(args.cache, "--cache")
        bars = {k: v.split(",") for k, v in _pairs(args.bars, "--bars").items()}
        for name in caches:
            if name not in CACHE_SOURCES:
                raise ValueError(
                    f"--cache: no task list known for {name!r}; known: {', '.join(CACHE_SOURCES)}"
                )
    except ValueError as exc:
        ap.error(str(exc))
    scaling, scaling_src = args.scaling, "given with --scaling"
    if scaling is None:
        scaling, scaling_src = measured_scaling(), "measured by sweep_speed.py"
    if scaling is None:
        scaling, scaling_src = 2.0, "the ideal (no sweep scaling measured)"
    names = args.only.split(",") if args.only else list(experiments.EXPERIMENTS)
    unknown = [n for n in names if n not in experiments.EXPERIMENTS]
    if unknown:
        ap.error(f"--only: not experiments of seqbook.experiments: {', '.join(unknown)}")
    stored = load_results(args.results)
    rows = []
    for name in names:
        load = os.getloadavg()[0]
        row = {"experiment": name, "sweeps": sweeps(name)}
        if name in caches:
            row["one"] = project_cache(name, Path(caches[name]), bars.get(name, []), scaling)
        else:
            row["one"] = run_one(name, 1 if row["sweeps"] else None, args.budget)
        row["cells"] = cells(row, scaling)
        row["when"] = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
        row["commit"], row["load"] = _commit(), round(max(load, os.getloadavg()[0]), 2)
        rows.append(row)
        stored[name] = {k: v for k, v in row.items() if k != "experiment"}
        save_results(args.results, stored)  # after each row: a later failure loses nothing
        print(name, row, flush=True)
    print(f"sweep scaling on 2 workers: {scaling:.2f}× ({scaling_src})")
    print(markdown(table_rows(stored), scaling))
    return rows


def _dur(s: float) -> str:
    return f"{s / 3600:.2f} h" if s >= 3600 else f"{s / 60:.1f} min" if s >= 60 else f"{s:.0f} s"


def _clock(r: dict) -> str:
    """What a cache row's seconds are: the tasks' own CPU time, or wall time under load."""
    if r.get("clock") == "cpu":
        return "CPU seconds of the worker processes, about the time on a quiet core"
    return "wall seconds, an upper bound of the CPU time under load"


def _fmt_one(r: dict) -> str:
    if r["how"] == "cache":
        if r["seconds"] is None:
            return f"– ({r['why']}: {r['finished']} of {r['total']} tasks in the cache)"
        grp = f"; {r['group_key']} {', '.join(r['groups'])}" if r["groups"] else ""
        if r.get("complete"):
            return (
                f"{_dur(r['seconds'])} (measured in the cache: all {r['total']} tasks finished"
                f"{grp}, the sum of {r['source']}, {_dur(r['per_task_min'])}–"
                f"{_dur(r['per_task_max'])} each; the analyses after the sweep not counted; "
                f"{_clock(r)})"
            )
        return (
            f"≈ {_dur(r['seconds'])} (projected from the cache: {r['finished']} of {r['total']} "
            f"tasks finished{grp}; {_dur(r['per_task'])} per task, range "
            f"{_dur(r['per_task_min'])}–{_dur(r['per_task_max'])}, from {r['source']}; "
            f"{_clock(r)})"
        )
    s = r["seconds"]
    if s is None:
        return (
            f"> {r['budget']:.0f} s ({r['why']})"
            if r["how"] == "projected"
            else (f"{r['how']}: {r['why']}")
        )
    if r["how"] == "projected":
        return (
            f"≈ {_dur(r['cpu_seconds'])}+ CPU (projected: {r['why']}, stopped at "
            f"{r['budget']:.0f} s; wall ≈ {_dur(s)}+ at a CPU share of "
            f"{r['run_cpu'] / r['run_wall']:.2f})"
        )
    return f"{_dur(r['cpu_seconds'])} CPU, {_dur(s)} wall (measured)"


def _two(row: dict, scaling: float) -> tuple[float | None, str]:
    r = row["one"]
    if r["how"] == "cache":
        if r["seconds"] is None:
            return None, "–"
        return r["two"], f"≈ {_dur(r['two'])} (projected: 1 worker / {r['scaling']:.2f})"
    one = r.get("cpu_seconds")
    if one is None:
        return None, "–"
    plus = "+" if r["how"] == "projected" else ""
    if not row["sweeps"]:
        return one, f"{'≈ ' if plus else ''}{_dur(one)}{plus} (one process: as 1 worker)"
    return one / scaling, f"≈ {_dur(one / scaling)}{plus} (projected: 1 worker / {scaling:.2f})"


def cells(row: dict, scaling: float = 2.0) -> dict:
    """The table's three judged cells of a measured ``row``: ``one``, ``two`` and ``mark``."""
    r = row["one"]
    two, two_txt = _two(row, scaling)
    if two is None:
        mark = "not measured"
    elif two > TARGET_H * 3600:
        mark = "missed" + (" (projected)" if not _measured(r) else "")
    elif _measured(r):
        mark = "met"
    elif r["how"] == "cache":
        mark = "met (projected from the measured fraction)"
    else:
        mark = "open: the projection is a lower bound below 8 h (phases not begun uncounted)"
    return {"one": _fmt_one(r), "two": two_txt, "mark": mark}


def _measured(r: dict) -> bool:
    return r["how"] == "measured" or (r["how"] == "cache" and bool(r.get("complete")))


def markdown(rows: list[dict], scaling: float = 2.0) -> str:
    """The paper table; a row carries its ``cells`` (a stored row) or its raw ``one``."""
    lines = [
        "| experiment | sweeps | 1 worker | 2 cores | target ≤ 8 h on 2 cores | measured |",
        "|---|---|---|---|---|---|",
    ]
    for row in rows:
        c = row.get("cells") or cells(row, scaling)
        if not row.get("when"):
            when = "–"
        elif (row.get("one") or {}).get(
            "how"
        ) == "cache":  # the tasks ran earlier, under their load
            when = f"cache read {row['when']} `{row['commit']}`"
        else:
            when = f"{row['when']} `{row['commit']}`, load {row['load']:.1f}"
        lines.append(
            f"| `{row['experiment']}` | {'yes' if row['sweeps'] else 'no'} | {c['one']} | "
            f"{c['two']} | {c['mark']} | {when} |"
        )
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------
# the stored rows


def load_results(path: Path) -> dict:
    """``{experiment: row}`` kept in ``path`` (empty if there is none yet)."""
    return io.load_json_table(path, "paper-times file ({experiment: row})")


def save_results(path: Path, data: dict) -> None:
    io.save_json_table(path, data)


def table_rows(stored: dict, names: list[str] | None = None) -> list[dict]:
    """One row per experiment, in registry order: the stored one, or "no run stored"."""
    rows = []
    for name in names or list(experiments.EXPERIMENTS):
        if name in stored:
            rows.append({"experiment": name, **stored[name]})
        else:
            rows.append({
                "experiment": name, "sweeps": sweeps(name),
                "cells": {"one": "–", "two": "–", "mark": "not measured (no run stored)"},
            })  # fmt: skip
    return rows


def _commit() -> str:
    out = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=HERE, capture_output=True, text=True
    )
    return out.stdout.strip() or "unknown"


if __name__ == "__main__":
    main()
