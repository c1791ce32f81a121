"""Paper-scale time of every experiment: measured, or projected from a measured fraction.

Each experiment of ``seqbook.experiments.EXPERIMENTS`` runs as ``python -m seqbook reproduce NAME
--scale paper --json`` in a subprocess (through ``_tqdm_probe.py``, which logs its progress bars),
with 1 worker and, when its ``run`` sweeps (takes ``jobs``), again with ``--jobs 2``. A run that
ends within ``--budget`` seconds is *measured*. A run still going is stopped there and *projected*:
a progress bar opened at ``t0`` that has done ``n`` of ``total`` steps by the stop needs about
``t0 + (stop - t0) * total / n``; the projection is the largest of these over the open bars. Bars
the run had not opened yet are not counted, so a projection tends to be low ("≈ ... +").

Target: the published protocol in one night, ≤ 8 h on 2 cores.

Run: ``python benchmarks/paper_scale.py [--budget 600] [--only NAME,...]``
"""

from __future__ import annotations

import argparse
import inspect
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from seqbook import experiments

HERE = Path(__file__).resolve().parent
TARGET_H = 8.0


def sweeps(name: str) -> bool:
    params = inspect.signature(experiments.get(name).run).parameters
    return all(k in params for k in ("jobs", "scheduler", "cache_dir"))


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


def run_one(name: str, jobs: int | None, budget: float) -> dict:
    with tempfile.TemporaryDirectory(prefix="seqbook-paper-") as tmp:
        log = Path(tmp, "bars.jsonl")
        cmd = [sys.executable, str(HERE / "_tqdm_probe.py"), str(log), "reproduce", name]
        cmd += ["--scale", "paper", "--json"]
        if jobs is not None:
            cmd += ["--jobs", str(jobs), "--cache", str(Path(tmp, "cache"))]
        t0 = time.perf_counter()
        proc = subprocess.Popen(
            cmd,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
            start_new_session=True,
        )
        try:
            out, _ = proc.communicate(timeout=budget)
            elapsed = time.perf_counter() - t0
        except subprocess.TimeoutExpired:
            elapsed = time.perf_counter() - t0
            os.killpg(proc.pid, 9)  # the run and any worker processes it started
            proc.communicate()
            est, why = _project(log, elapsed)
            return {"seconds": est, "how": "projected", "why": why, "budget": budget}
        if proc.returncode != 0:
            return {"seconds": None, "how": f"failed (exit {proc.returncode})", "why": ""}
        payload = json.loads(out.strip().splitlines()[-1])
        return {"seconds": payload["seconds"], "how": "measured", "why": ""}


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=float, default=600.0, help="seconds per run before projecting")
    ap.add_argument("--only", default=None, help="comma-separated experiment names")
    args = ap.parse_args(argv)
    names = args.only.split(",") if args.only else list(experiments.EXPERIMENTS)
    rows = []
    for name in names:
        row = {"experiment": name, "sweeps": sweeps(name)}
        row["one"] = run_one(name, 1 if row["sweeps"] else None, args.budget)
        if row["sweeps"]:
            row["two"] = run_one(name, 2, args.budget)
        rows.append(row)
        print(name, row, flush=True)
    print(markdown(rows))
    return rows


def _fmt(r: dict | None) -> str:
    if r is None:
        return "– (does not sweep: one process)"
    s = r["seconds"]
    if s is None:
        return f"> {r['budget']:.0f} s ({r['why']})" if r["how"] == "projected" else r["how"]
    h = f"{s / 3600:.2f} h" if s >= 3600 else f"{s / 60:.1f} min" if s >= 60 else f"{s:.0f} s"
    if r["how"] == "projected":
        return f"≈ {h}+ (projected: {r['why']}; stopped at {r['budget']:.0f} s)"
    return f"{h} (measured)"


def markdown(rows: list[dict]) -> str:
    lines = [
        "| experiment | sweeps | 1 worker | 2 workers (2 cores) | target ≤ 8 h on 2 cores |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        best = r.get("two") or r["one"]
        s = best["seconds"]
        if s is None:
            mark = "unknown"
        elif best["how"] == "measured" or s > TARGET_H * 3600:
            mark = "met" if s <= TARGET_H * 3600 else "missed"
        else:
            mark = "open: a projection that tends to be low (rerun with a larger --budget)"
        lines.append(
            f"| `{r['experiment']}` | {'yes' if r['sweeps'] else 'no'} | {_fmt(r['one'])} | "
            f"{_fmt(r.get('two'))} | {mark} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
