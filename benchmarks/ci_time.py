"""CI time: ``bash .ci/run`` in a fresh clone of the committed tree, its phases timed.

The clone (``git clone`` of this repository's ``HEAD`` into a temporary folder) is what CI sees:
uncommitted files are not in it. ``.ci/run`` makes a fresh virtual environment, installs
``environment.txt``, lints and runs the whole test suite at the quick scale; it prints the seconds
since its start after each phase, which this script reads. Target: ≤ 30 min on 2 cores.

Run: ``python benchmarks/ci_time.py`` (clones and runs CI, 12-15 min), or
``python benchmarks/ci_time.py --log FILE --commit SHA`` to read the output of a ``.ci/run`` that
was already made in a fresh clone of commit ``SHA`` (e.g. the check before landing), so the table
can say what that run measured without running CI a second time.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET_MIN = 30.0


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--log", type=Path, default=None, help="the output of a finished .ci/run")
    ap.add_argument("--commit", default=None, help="with --log: the commit that run tested")
    args = ap.parse_args(argv)
    if args.log is not None:
        if not args.commit:
            ap.error("--log needs --commit: the log does not say which commit it tested")
        if not args.log.is_file():
            ap.error(f"--log {args.log}: no such file")
        row = from_log(args.log.read_text(errors="replace"), args.commit)
        print(markdown(row))
        return row
    if args.commit:
        ap.error("--commit goes with --log (without it, CI runs on this repository's HEAD)")
    with tempfile.TemporaryDirectory(prefix="seqbook-ci-") as tmp:
        clone = Path(tmp, "repo")
        subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
        shared = ROOT.parent / "shared"  # the papers and design notes beside the repository,
        if shared.is_dir():  # as CI has them (tests that read them would otherwise skip)
            Path(tmp, "shared").symlink_to(shared)
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=clone, capture_output=True, text=True
        ).stdout.strip()
        env = {k: v for k, v in os.environ.items() if k != "SEQBOOK_SCALE"}
        env["CI"] = "true"
        t0 = time.perf_counter()
        proc = subprocess.run(
            ["bash", ".ci/run"], cwd=clone, env=env, capture_output=True, text=True
        )
        total = time.perf_counter() - t0
    out = proc.stdout + proc.stderr
    row = {"commit": head, "seconds": total, "exit": proc.returncode, **parse(out)}
    if proc.returncode != 0:
        print(out[-3000:], file=sys.stderr)
    print(markdown(row))
    return row


def parse(out: str) -> dict:
    """The phases' seconds since CI's start (``install: 49 s`` ...) and pytest's final counts.

    The counts come from the last pytest summary line (``== 2109 passed, 1 skipped in 820.1s ==``),
    so a test's own output that happens to contain "3 passed" is not taken for it."""
    phases = {k: int(v) for k, v in re.findall(r"^(install|lint|tests): (\d+) s", out, re.M)}
    summary = [ln for ln in out.splitlines() if re.search(r"\d+ (passed|failed|error)", ln)]
    counts = {}
    if summary:
        for n, what in re.findall(r"(\d+) (passed|failed|skipped|errors?)\b", summary[-1]):
            counts[what.rstrip("s") if what.startswith("error") else what] = int(n)
    return {
        "install": phases.get("install"),
        "lint": phases.get("lint"),
        "tests": phases.get("tests"),
        "passed": counts.get("passed"),
        "failed": counts.get("failed", 0) + counts.get("error", 0),
    }


def from_log(out: str, commit: str) -> dict:
    """A row from the output of a finished ``.ci/run``: its phases, counts and exit status (the
    ``tests: N s (exit E)`` line; a log without it is a run that did not finish its tests, and
    counts as failed). The total is the last phase's seconds since CI's start (the clone before
    it, a few seconds, is not in the log)."""
    got = parse(out)
    m = re.search(r"^tests: \d+ s \(exit (\d+)\)", out, re.M)
    code = int(m.group(1)) if m else 1
    done = [got[k] for k in ("install", "lint", "tests") if got[k] is not None]
    if not done:
        raise ValueError("the log has no phase line of .ci/run (install: N s ...): not a CI log")
    return {"commit": commit, "seconds": float(max(done)), "exit": code, **got}


def markdown(r: dict) -> str:
    def phase(a, b):
        if r.get(a) is None or (b and r.get(b) is None):
            return "–"
        return f"{(r[a] - (r[b] if b else 0)) / 60:.1f}"

    ok = r["exit"] == 0
    failed_in = next((p for p in ("install", "lint", "tests") if r.get(p) is None), "tests")
    mark = (
        ("met" if r["seconds"] / 60 <= TARGET_MIN else "missed")
        if ok
        else f"not measured: CI failed in {failed_in} (exit {r['exit']})"
    )
    passed = "–" if r.get("passed") is None else str(r["passed"])
    if r.get("failed"):
        passed += f" ({r['failed']} failed)"
    return "\n".join(
        [
            "| commit | install [min] | lint [min] | tests [min] | tests passed | total [min] | "
            "target ≤ 30 min |",
            "|---|---:|---:|---:|---:|---:|---|",
            f"| {r['commit']} | {phase('install', None)} | {phase('lint', 'install')} | "
            f"{phase('tests', 'lint')} | {passed} | "
            f"{r['seconds'] / 60:.1f} | {mark} |",
        ]
    )


if __name__ == "__main__":
    main()
