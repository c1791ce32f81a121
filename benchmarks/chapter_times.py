"""Minutes per chapter: every notebook executed with nbconvert at the quick and the book scale.

Each ``chapters/NN_*.ipynb`` runs as ``jupyter nbconvert --to notebook --execute`` (into a temporary
folder: the committed notebook stays without outputs) with ``SEQBOOK_SCALE`` set, one at a time.
Targets (``seqbook.config``): quick about a minute per chapter (≤ 1.5 min), book ≤ 15 min on
2 cores.

Run: ``python benchmarks/chapter_times.py [--scales quick,book] [--only 00,03] [--timeout 3600]``
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET_MIN = {"quick": 1.5, "book": 15.0}


def run_chapter(nb: Path, scale: str, timeout: float) -> float | None:
    """Seconds to execute ``nb`` at ``scale``; ``None`` if it failed or timed out."""
    env = dict(os.environ, SEQBOOK_SCALE=scale, MPLBACKEND="Agg")
    with tempfile.TemporaryDirectory(prefix="seqbook-nb-") as out:
        cmd = [sys.executable, "-m", "jupyter", "nbconvert", "--to", "notebook", "--execute"]
        cmd += ["--output-dir", out, "--ExecutePreprocessor.timeout=-1", str(nb)]
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(
                cmd, env=env, cwd=nb.parent, capture_output=True, text=True, timeout=timeout
            )
        except subprocess.TimeoutExpired:
            return None
        sec = time.perf_counter() - t0
    if proc.returncode != 0:
        print(f"{nb.name} at {scale} failed:\n{proc.stderr[-2000:]}", file=sys.stderr)
        return None
    return sec


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scales", default="quick,book")
    ap.add_argument("--only", default=None, help="comma-separated chapter numbers, e.g. 00,03")
    ap.add_argument("--timeout", type=float, default=3600.0)
    args = ap.parse_args(argv)
    scales = args.scales.split(",")
    nbs = sorted((ROOT / "chapters").glob("[0-9][0-9]_*.ipynb"))
    if args.only:
        keep = set(args.only.split(","))
        nbs = [nb for nb in nbs if nb.name[:2] in keep]
    rows = []
    for nb in nbs:
        row = {"chapter": nb.stem}
        for scale in scales:
            row[scale] = run_chapter(nb, scale, args.timeout)
            print(f"{nb.stem} {scale}: {row[scale]}", flush=True)
        rows.append(row)
    print(markdown(rows, scales))
    return rows


def markdown(rows: list[dict], scales=("quick", "book")) -> str:
    head = "| chapter | " + " | ".join(
        f"{s} [min] | target ≤ {TARGET_MIN[s]:g} min" for s in scales
    )
    lines = [head + " |", "|---|" + "---:|---|" * len(scales)]
    for r in rows:
        cells = []
        for s in scales:
            sec = r.get(s)
            if sec is None:
                cells += ["failed or timed out", "missed"]
            else:
                m = sec / 60
                cells += [f"{m:.1f}", "met" if m <= TARGET_MIN[s] else "missed"]
        lines.append(f"| {r['chapter']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
