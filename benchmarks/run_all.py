"""Run every benchmark and rewrite the tables of benchmarks/README.md between their markers.

Each benchmark runs in its own subprocess (its own BLAS thread settings, no state shared between
torch, JAX and the rest); its last Markdown table replaces what stands between
``<!-- begin: NAME -->`` and ``<!-- end: NAME -->`` in ``benchmarks/README.md``, under a line that
says when it was measured, at which commit, and how loaded the machine was (the load average over
the minute before; above 1.2 on this 2-core machine the row is marked *contended*). The prose
around the markers is never touched; a benchmark that fails keeps its old table.

Run: ``python benchmarks/run_all.py [--only bptt,mle,...] [--skip ci,paper] [--budget 600]``
(chapters: ``--scales quick,book --chapters 00,05 --keep DIR``, or ``--stored`` to rewrite the
table from ``chapter_times.json`` without executing; paper: ``--cache NAME=DIR``,
``--bars NAME=FILE``, ``--paper-only NAME,...``; ci: ``--ci-log FILE --ci-commit SHA`` reads a CI run
already made instead of running it; see the scripts' docstrings) with the names

  bptt      bptt_speed.py     ours vs torch eager vs JAX jit vs the BLAS floor
  mle       mle_speed.py      subnetwork MLE at Tani 2014's protocol
  mobile    mobile_speed.py   the numpy mobile twin vs pymunk
  puma      robots_speed.py   PUMA 560 batched kinematics and dynamics
  sweep     sweep_speed.py    seqbook.parallel.sweep: 1 and 2 workers, a LocalCluster, a resume
  chapters  chapter_times.py  minutes per chapter at quick and book scale (nbconvert --execute)
  ci        ci_time.py        bash .ci/run in a fresh clone
  paper     paper_scale.py    each experiment's paper-scale time (measured or projected)
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import re
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
README = HERE / "README.md"
CONTENDED_LOAD = 1.2

#: name -> (script, extra arguments, extra environment)
BENCHMARKS: dict[str, tuple[str, list[str], dict[str, str]]] = {
    "bptt": ("bptt_speed.py", [], {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}),
    "mle": ("mle_speed.py", [], {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}),
    "mobile": ("mobile_speed.py", [], {}),
    "puma": ("robots_speed.py", [], {}),
    "sweep": ("sweep_speed.py", [], {}),
    "chapters": ("chapter_times.py", [], {}),
    "ci": ("ci_time.py", [], {}),
    "paper": ("paper_scale.py", [], {}),
}


def last_table(text: str) -> str | None:
    """The last block of consecutive Markdown table lines in ``text``."""
    blocks, cur = [], []
    for line in text.splitlines():
        if line.startswith("|"):
            cur.append(line)
        elif cur:
            blocks.append(cur)
            cur = []
    if cur:
        blocks.append(cur)
    return "\n".join(blocks[-1]) if blocks else None


def replace_between(readme: str, name: str, body: str) -> str:
    begin, end = f"<!-- begin: {name} -->", f"<!-- end: {name} -->"
    pat = re.compile(re.escape(begin) + r".*?" + re.escape(end), re.S)
    if not pat.search(readme):
        raise ValueError(f"{README} has no {begin} ... {end} markers")
    return pat.sub(lambda _m: f"{begin}\n{body}\n{end}", readme, count=1)


def _commit() -> str:
    out = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=HERE, capture_output=True, text=True
    )
    return out.stdout.strip() or "unknown"


def run(name: str, extra: list[str]) -> tuple[str | None, str]:
    """Run benchmark ``name`` with ``extra`` arguments; (its table under a note, its stdout)."""
    script, args, env_extra = BENCHMARKS[name]
    load = os.getloadavg()[0]
    env = dict(os.environ, **env_extra)
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, str(HERE / script), *args, *extra],
        env=env,
        capture_output=True,
        text=True,
    )
    sec = time.perf_counter() - t0
    table = last_table(proc.stdout) if proc.returncode == 0 else None
    if table is None:
        sys.stderr.write(f"{name}: failed (exit {proc.returncode})\n{proc.stderr[-3000:]}\n")
        return None, ""
    when = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    state = (
        f"**contended** (load average {load:.1f} on {os.cpu_count()} cores: other work was "
        f"running; re-measure on a quiet machine)"
        if load > CONTENDED_LOAD
        else f"quiet (load average {load:.1f} on {os.cpu_count()} cores)"
    )
    note = f"_Measured {when} at commit `{_commit()}` in {sec:.0f} s; machine {state}._"
    if name == "chapters":
        note = (
            f"_Table written {when} at commit `{_commit()}` from `benchmarks/chapter_times.json`:"
            f" each execution has its own time and commit (last column) and load (the mean "
            f"one-minute load average on {os.cpu_count()} cores during that execution, its own "
            f"process included). One BLAS thread: the CPU minutes are about the time on a quiet "
            f"machine and the targets are judged from them; wall minutes under load are upper "
            f"bounds._"
        )
    if name == "ci" and "--log" in extra:
        log, commit = extra[extra.index("--log") + 1], extra[extra.index("--commit") + 1]
        note = (
            f"_Read {when} from `{Path(log).name}`, the output of `bash .ci/run` in a fresh clone "
            f"of commit `{commit}` (that run's own phase times; the machine's load during it is "
            f"not in the log)._"
        )
    if name == "paper":
        note = (
            f"_Table written {when} at commit `{_commit()}` from `benchmarks/paper_times.json`:"
            f" each row has its own time, commit and load (the one-minute load average on "
            f"{os.cpu_count()} cores when it was measured; above {CONTENDED_LOAD} other work was "
            f"running, and wall seconds are upper bounds). Rows not re-measured by this run are "
            f"kept as they were._"
        )
    return f"{note}\n\n{table}", proc.stdout


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=None, help="comma-separated benchmark names (default: all)")
    ap.add_argument(
        "--skip", default="", help="comma-separated benchmark names to leave as they are"
    )
    ap.add_argument("--budget", type=float, default=600.0, help="paper: seconds per run")
    ap.add_argument("--scales", default="quick,book", help="chapters: scales to time")
    ap.add_argument(
        "--chapters", default=None, help="chapters: chapter numbers to time, in this order"
    )
    ap.add_argument("--keep", default=None, help="chapters: keep executed notebooks in DIR/scale")
    ap.add_argument(
        "--stored",
        action="store_true",
        help="chapters: rewrite the table from chapter_times.json, execute nothing",
    )
    ap.add_argument(
        "--cache",
        action="append",
        default=[],
        help="paper: NAME=DIR of a running paper sweep's cache to project from (repeatable)",
    )
    ap.add_argument(
        "--bars",
        action="append",
        default=[],
        help="paper: NAME=FILE[,FILE] of that sweep's progress-bar output (repeatable)",
    )
    ap.add_argument("--paper-only", default=None, help="paper: experiment names to run")
    ap.add_argument("--ci-log", default=None, help="ci: the output of a finished .ci/run")
    ap.add_argument("--ci-commit", default=None, help="ci: the commit that --ci-log tested")
    ap.add_argument("--dry-run", action="store_true", help="print the tables, leave README alone")
    args = ap.parse_args(argv)
    names = args.only.split(",") if args.only else list(BENCHMARKS)
    skip = set(filter(None, args.skip.split(",")))
    unknown = [n for n in [*names, *skip] if n not in BENCHMARKS]
    if unknown:
        ap.error(f"unknown benchmark(s) {unknown}; the names are {', '.join(BENCHMARKS)}")
    readme = README.read_text()
    for name in names:  # check every marker before spending minutes on the runs
        if name not in skip:
            replace_between(readme, name, "")
    failed = []
    for name in names:
        if name in skip:
            continue
        extra = {"paper": ["--budget", str(args.budget)], "chapters": ["--scales", args.scales]}
        if args.chapters:
            extra["chapters"] += ["--only", args.chapters]
        if args.keep:
            extra["chapters"] += ["--keep", args.keep]
        if args.stored:
            extra["chapters"] = ["--table"]
        for c in args.cache:
            extra["paper"] += ["--cache", c]
        for b in args.bars:
            extra["paper"] += ["--bars", b]
        if args.paper_only:
            extra["paper"] += ["--only", args.paper_only]
        if args.ci_log or args.ci_commit:
            extra["ci"] = ["--log", str(args.ci_log), "--commit", str(args.ci_commit)]
        print(f"== {name}", flush=True)
        body, out = run(name, extra.get(name, []))
        if body is None:
            failed.append(name)
            continue
        print(body, flush=True)
        if not args.dry_run:
            readme = replace_between(README.read_text(), name, body)
            README.write_text(readme)  # after each benchmark: a later failure loses nothing
    if failed:
        print(f"failed (tables kept as they were): {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
