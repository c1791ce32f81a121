"""Executing a chapter at a scale, with a cache so that an unchanged chapter is not run again.

The cache key is a SHA-256 of what decides a chapter's outputs: the sources of its code cells,
the scale, the sources of the library (every ``seqbook/**/*.py`` outside ``seqbook/book``) and
the versions of Python and numpy. Editing prose (markdown cells) does not re-run a chapter —
the stored outputs are merged with the notebook's current markdown when the book is rendered.
Changing a code cell or the library does. Only runs without an error are stored.
"""

from __future__ import annotations

import contextlib
import copy
import hashlib
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import nbformat
import numpy as np

from seqbook import config

_LIBRARY = Path(__file__).resolve().parents[1]


def library_digest() -> str:
    """SHA-256 over the library's Python sources (the book builder itself excluded)."""
    h = hashlib.sha256()
    for path in sorted(_LIBRARY.rglob("*.py")):
        rel = path.relative_to(_LIBRARY).as_posix()
        if rel.startswith("book/") or "__pycache__" in rel:
            continue
        h.update(rel.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def cache_key(nb, scale: str, digest: str | None = None) -> str:
    """The key of one chapter's execution: its code, the scale, the library and the versions."""
    config.check_scale(scale)
    h = hashlib.sha256()
    for cell in nb.cells:
        if cell.cell_type == "code":
            h.update(b"code\0" + cell.source.encode() + b"\0")
    h.update(f"scale={scale}\0python={sys.version}\0numpy={np.__version__}\0".encode())
    h.update((digest if digest is not None else library_digest()).encode())
    return h.hexdigest()


@dataclass
class Executed:
    """A chapter after execution: the notebook with outputs and how it went."""

    nb: object
    seconds: float
    cached: bool
    scale: str
    errors: list[dict] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.errors


def cell_errors(nb) -> list[dict]:
    """``{"cell", "ename", "evalue"}`` for every code cell whose outputs hold an error."""
    out = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        for o in cell.get("outputs", []):
            if o.get("output_type") == "error":
                out.append({"cell": i, "ename": o.get("ename", ""), "evalue": o.get("evalue", "")})
    return out


@contextlib.contextmanager
def _environ(**values):
    old = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def run_notebook(nb, *, scale: str, cwd, timeout: int = 3600, allow_errors: bool = True):
    """Execute ``nb`` (in place) in a fresh kernel with ``SEQBOOK_SCALE=scale``; returns seconds."""
    from nbclient import NotebookClient

    config.check_scale(scale)
    client = NotebookClient(
        nb,
        timeout=timeout,
        kernel_name="python3",
        allow_errors=allow_errors,
        store_widget_state=True,  # the book draws what a widget's Output captured
        resources={"metadata": {"path": str(cwd)}},
    )
    t0 = time.perf_counter()
    # the kernel inherits this process's environment; MPLBACKEND=Agg (the tests' setting) would
    # stop the inline backend from storing figures
    env = {**os.environ, config.ENV_VAR: scale}
    env.pop("MPLBACKEND", None)
    client.execute(env=env)
    return time.perf_counter() - t0


def execute(path, *, scale: str, cache_dir, timeout: int = 3600, log=None) -> Executed:
    """The chapter at ``path`` with outputs at ``scale``, from the cache when it is there.

    Parameters
    ----------
    path : path-like
        The chapter notebook (committed without outputs).
    scale : {"quick", "book", "paper"}
    cache_dir : path-like
        Where executed notebooks are kept (created if missing).
    timeout : int
        Seconds one cell may run.
    log : callable or None
        Called with one line of progress per chapter.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"expected a chapter notebook, got {str(path)!r} (no such file)")
    cache_dir = Path(cache_dir)
    cache_dir.mkdir(parents=True, exist_ok=True)
    source = nbformat.read(path, as_version=4)
    key = cache_key(source, scale)
    stored = cache_dir / f"{path.stem}.{scale}.{key[:20]}.ipynb"
    meta_file = stored.with_suffix(".json")
    if stored.is_file() and meta_file.is_file():
        meta = json.loads(meta_file.read_text())
        nb = merge_prose(nbformat.read(stored, as_version=4), source)
        if log:
            log(f"{path.stem}: cached ({scale}, ran {meta['seconds']:.0f} s)")
        return Executed(nb, float(meta["seconds"]), True, scale)
    if log:
        log(f"{path.stem}: executing at scale {scale} …")
    nb = copy.deepcopy(source)
    seconds = run_notebook(nb, scale=scale, cwd=path.parent, timeout=timeout)
    errors = cell_errors(nb)
    if log:
        status = "ok" if not errors else f"{len(errors)} cell(s) raised"
        log(f"{path.stem}: {seconds:.1f} s, {status}")
    if not errors:
        for old in cache_dir.glob(f"{path.stem}.{scale}.*"):
            old.unlink()
        nbformat.write(nb, stored)
        meta_file.write_text(
            json.dumps(
                {
                    "chapter": path.name,
                    "scale": scale,
                    "seconds": round(seconds, 2),
                    "key": key,
                    "executed": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
                }
            )
        )
    return Executed(nb, seconds, False, scale, errors)


def merge_prose(executed, source):
    """``executed`` with the markdown cells of ``source`` (the same code cells, newer prose)."""
    code_out = [c for c in executed.cells if c.cell_type == "code"]
    merged = copy.deepcopy(source)
    it = iter(code_out)
    for cell in merged.cells:
        if cell.cell_type == "code":
            done = next(it)
            cell.outputs = done.get("outputs", [])
            cell.execution_count = done.get("execution_count")
    return merged
