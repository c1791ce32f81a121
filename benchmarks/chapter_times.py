"""Minutes per chapter: every notebook executed with nbconvert at the quick and the book scale.

Each ``chapters/NN_*.ipynb`` runs as ``jupyter nbconvert --to notebook --execute`` with
``SEQBOOK_SCALE`` set, one at a time, with one BLAS / OpenMP thread
(``OMP_NUM_THREADS=OPENBLAS_NUM_THREADS=MKL_NUM_THREADS=1``). For each execution it records

- the **CPU minutes**: user + system time of the nbconvert process and everything it waited for
  (``resource.getrusage(RUSAGE_CHILDREN)`` before and after; the Jupyter kernel is a child of
  nbconvert that it waits for, so the kernel's time is included). With one thread per process this
  is about what the chapter takes on a quiet machine, whatever else runs beside it;
- the **wall minutes** (an upper bound when other work shares the cores) and the mean one-minute
  load average during the run (sampled every 5 s; it counts the chapter's own process).

The targets (``seqbook.config``): quick about a minute (≤ 1.5 min), book ≤ 15 min on 2 cores,
judged from the CPU minutes. A chapter that fails or times out is a row that says so, with the
last line of its error.

Every execution is stored in ``--results`` (default ``benchmarks/chapter_times.json``, merged:
a chapter not run this time keeps its earlier measurement, with its date and commit), and the
table printed at the end covers every chapter in ``chapters/`` from that file, so chapters can be
timed in any order and over several invocations. A row whose notebook has changed since it was
timed says so.

``--keep DIR`` keeps each executed notebook as ``DIR/<scale>/NN_name.ipynb`` (outputs included,
e.g. to render the book-scale figures to HTML); without it they go to a temporary folder.

Run: ``python benchmarks/chapter_times.py [--scales quick,book] [--only 00,03] [--timeout 3600]
[--keep DIR] [--results FILE] [--table]`` (``--only`` keeps the order given; ``--table`` only
prints the table of the stored results).
"""

from __future__ import annotations

import argparse
import datetime as dt
import hashlib
import json
import os
import re
import resource
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from seqbook import io

ROOT = Path(__file__).resolve().parent.parent
RESULTS = Path(__file__).resolve().parent / "chapter_times.json"
TARGET_MIN = {"quick": 1.5, "book": 15.0}
SCALES = tuple(TARGET_MIN)
ONE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
_ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


def notebooks(chapters_dir: Path = ROOT / "chapters") -> list[Path]:
    """The chapter notebooks ``NN_*.ipynb`` (not the solutions), in chapter order."""
    return sorted(chapters_dir.glob("[0-9][0-9]_*.ipynb"))


def select(nbs: list[Path], only: str | None) -> list[Path]:
    """The notebooks of ``only`` (comma-separated chapter numbers), in the order given."""
    if not only:
        return list(nbs)
    by_num = {nb.name[:2]: nb for nb in nbs}
    out = []
    for num in only.split(","):
        num = num.strip().zfill(2)
        if num not in by_num:
            raise ValueError(
                f"--only: no chapter {num!r} in chapters/; the chapters are {', '.join(by_num)}"
            )
        out.append(by_num[num])
    return out


def file_hash(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:16]


def last_error_line(stderr: str) -> str:
    """The last non-empty line of an error output, without terminal colour codes."""
    lines = [ln.strip() for ln in _ANSI.sub("", stderr).splitlines() if ln.strip()]
    return lines[-1] if lines else "(no error output)"


def _commit() -> str:
    out = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True
    )
    return out.stdout.strip() or "unknown"


class _LoadSampler:
    """Mean of the one-minute load average, sampled every ``every`` seconds in a thread."""

    def __init__(self, every: float = 5.0):
        self.every, self.samples = every, [os.getloadavg()[0]]
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def _loop(self):
        while not self._stop.wait(self.every):
            self.samples.append(os.getloadavg()[0])

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.samples.append(os.getloadavg()[0])

    @property
    def mean(self) -> float:
        return sum(self.samples) / len(self.samples)


def kill_tree(pid: int) -> None:
    """Kill process ``pid`` and all its descendants: the Jupyter kernel runs in a session of its
    own (and may have worker processes), so killing nbconvert's process group would leave it."""
    try:
        import psutil  # installed with dask.distributed (environment.txt)
    except ImportError:
        psutil = None
    procs = []
    if psutil is not None:
        try:
            root = psutil.Process(pid)
            procs = root.children(recursive=True)
        except psutil.NoSuchProcess:
            pass
    try:
        os.killpg(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    for p in procs:
        try:
            p.kill()
        except psutil.NoSuchProcess:
            pass


def _children_cpu() -> float:
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def run_chapter(nb: Path, scale: str, timeout: float, keep: Path | None = None) -> dict:
    """Execute ``nb`` at ``scale``; a record with ``status`` ``"ok"``, ``"failed"`` or
    ``"timed out"``, ``cpu_s``, ``wall_s``, ``load``, and ``error`` (the last line) if not ok."""
    if scale not in TARGET_MIN:
        raise ValueError(f"scale must be one of {SCALES}, got {scale!r}")
    env = dict(os.environ, SEQBOOK_SCALE=scale, MPLBACKEND="Agg", **ONE_THREAD)
    rec = {
        "when": dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "commit": _commit(),
        "notebook_sha256": file_hash(nb),
        "threads": 1,
    }
    with tempfile.TemporaryDirectory(prefix="seqbook-nb-") as tmp:
        out = Path(keep, scale) if keep is not None else Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        cmd = [sys.executable, "-m", "jupyter", "nbconvert", "--to", "notebook", "--execute"]
        cmd += ["--output-dir", str(out), "--output", nb.stem]
        cmd += ["--ExecutePreprocessor.timeout=-1", str(nb)]
        cpu0, t0 = _children_cpu(), time.perf_counter()
        with _LoadSampler() as load:
            proc = subprocess.Popen(
                cmd,
                env=env,
                cwd=nb.parent,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
                start_new_session=True,  # a timeout ends the kernel too, not only nbconvert
            )
            try:
                _, err = proc.communicate(timeout=timeout)
                status = "ok" if proc.returncode == 0 else "failed"
            except subprocess.TimeoutExpired:
                kill_tree(proc.pid)
                _, err = proc.communicate()
                status = "timed out"
        rec.update(
            status=status,
            wall_s=round(time.perf_counter() - t0, 2),
            cpu_s=round(_children_cpu() - cpu0, 2),
            load=round(load.mean, 2),
        )
    if status == "failed":
        rec["error"] = last_error_line(err)
        print(f"{nb.name} at {scale} failed:\n{err[-2000:]}", file=sys.stderr)
    elif status == "timed out":
        rec["error"] = f"stopped after {timeout:.0f} s"
    return rec


def load_results(path: Path) -> dict:
    """``{chapter: {scale: record}}`` kept in ``path`` (empty if there is none yet)."""
    return io.load_json_table(path, "chapter-times file ({chapter: {scale: record}})")


def save_results(path: Path, data: dict) -> None:
    io.save_json_table(path, data)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scales", default="quick,book")
    ap.add_argument("--only", default=None, help="comma-separated chapter numbers, e.g. 00,03")
    ap.add_argument("--timeout", type=float, default=3600.0, help="seconds per execution")
    ap.add_argument("--keep", type=Path, default=None, help="keep executed notebooks in DIR/scale")
    ap.add_argument("--results", type=Path, default=RESULTS, help="JSON file of all measurements")
    ap.add_argument("--table", action="store_true", help="print the stored table, run nothing")
    args = ap.parse_args(argv)
    scales = [s for s in args.scales.split(",") if s]
    bad = [s for s in scales if s not in TARGET_MIN]
    if bad:
        ap.error(f"--scales: unknown scale(s) {bad}; the scales are {', '.join(SCALES)}")
    all_nbs = notebooks()
    try:
        nbs = [] if args.table else select(all_nbs, args.only)
    except ValueError as exc:
        ap.error(str(exc))
    data = load_results(args.results)
    for nb in nbs:
        for scale in scales:
            rec = run_chapter(nb, scale, args.timeout, args.keep)
            data = load_results(args.results)  # another invocation may have written meanwhile
            data.setdefault(nb.stem, {})[scale] = rec
            save_results(args.results, data)
            print(f"{nb.stem} {scale}: {json.dumps(rec)}", flush=True)
    current = {nb.stem: file_hash(nb) for nb in all_nbs}
    print(markdown(data, [nb.stem for nb in all_nbs], current))
    return data


def _cells(rec: dict | None, scale: str, current_hash: str | None) -> list[str]:
    if rec is None:
        return ["not measured", "–", "–", "not measured"]
    wall = f"{rec['wall_s'] / 60:.1f}"
    load = f"{rec['load']:.1f}"
    if rec["status"] != "ok":
        why = rec.get("error", "").replace("|", "\\|")
        return [f"{rec['status']} ({why})", wall, load, "missed (did not finish)"]
    cpu = rec["cpu_s"] / 60
    mark = "met" if cpu <= TARGET_MIN[scale] else "missed"
    if current_hash is not None and rec.get("notebook_sha256") not in (None, current_hash):
        mark += " (notebook changed since)"
    return [f"{cpu:.1f}", wall, load, mark]


def markdown(data: dict, chapters: list[str], current: dict | None = None, scales=SCALES) -> str:
    """The README table: one row per chapter of ``chapters``, from the stored ``data``."""
    current = current or {}
    head = "| chapter |"
    for s in scales:
        head += f" {s} CPU [min] | {s} wall [min] | load | {s} ≤ {TARGET_MIN[s]:g} CPU min |"
    lines = [head + " measured (UTC, commit) |", "|---|" + "---:|---:|---:|---|" * len(scales)]
    lines[-1] += "---|"
    for ch in chapters:
        recs = data.get(ch, {})
        cells, when = [], []
        for s in scales:
            rec = recs.get(s)
            cells += _cells(rec, s, current.get(ch))
            if rec is not None:
                when.append(f"{s} {rec['when'].removesuffix(' UTC')} `{rec['commit']}`")
        lines.append(f"| {ch} | " + " | ".join(cells) + f" | {'; '.join(when) or '–'} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
