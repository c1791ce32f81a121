"""Parameter sweeps on joblib: local processes, or a Dask cluster; cached and resumable.

A paper's protocol is often *many independent runs*: 100 trained networks, 20 evolutionary runs,
a sweep over τ. :func:`sweep` runs one module-level function over a list of keyword-argument
dicts on an existing engine, `joblib <https://joblib.readthedocs.io>`_:

- ``n_jobs=1`` runs in this process (the plain loop, easiest to debug);
- ``n_jobs=N`` runs on ``N`` local worker processes (joblib's ``loky`` backend; nothing listens on
  the network, the workers talk to this process through pipes);
- ``scheduler=`` a :class:`dask.distributed.Client`, a scheduler address such as
  ``"tcp://10.0.0.5:8786"``, or ``"local"`` (a :class:`dask.distributed.LocalCluster` of ``n_jobs``
  workers bound to ``127.0.0.1``, closed when the sweep ends) runs the tasks through joblib's
  ``dask`` backend. A cluster on other machines is used only when you give its address.

With ``cache_dir`` every finished task's result is written to its own file the moment it
arrives, in the :mod:`seqbook.io` format (an ``.npz`` of the result's arrays with a JSON header
holding the rest; never pickle). This process writes the files, so the workers of a remote
cluster need no shared folder. A file is named by a hash of the function's name and the task's
arguments (:func:`task_key`) and records a hash of the code of the module that defines the
function (:func:`source_hash`: its syntax tree without docstrings, so that a changed constant or
helper of that module counts and a changed comment or docstring does not): an entry written by
other code is recomputed (other modules the function calls are not covered; use a fresh folder
after changing them). Running the same sweep again loads the finished tasks and computes
only the others, so a sweep interrupted by Ctrl-C, a killed worker or a reboot resumes where it
stopped. A cache file that cannot be read, or that does not belong to its task, is refused with a
:class:`CorruptCacheWarning` naming the file and what is wrong, moved aside (``*.corrupt``) and
recomputed: it is never silently used.

A task that raises does not stop the others: when the sweep ends, :class:`SweepError` names every
failed task with its arguments and carries the other results (which are also cached).

Seeds: give each task its own seed from :func:`seqbook.config.spawn_seeds`, computed once before
the sweep, so results do not depend on the backend, the number of workers or the order in which
tasks finish.

>>> import numpy as np
>>> from seqbook.parallel import sweep
>>> sweep(np.linspace, [{"start": 0, "stop": 1, "num": 3}, {"start": 0, "stop": 4, "num": 3}])
[array([0. , 0.5, 1. ]), array([0., 2., 4.])]

A task function is an ordinary ``def`` at the top level of a module; ``seqbook.experiments.araujo2002``
sweeps its fault seeds and noise levels this way.
"""

from __future__ import annotations

import ast
import hashlib
import inspect
import json
import math
import os
import pickle
import sys
import traceback
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from seqbook import io as sbio

__all__ = [
    "CorruptCacheWarning",
    "SweepError",
    "SweepInterrupted",
    "TaskFailure",
    "cached",
    "sweep",
    "task_key",
]

#: how long to wait for a Dask scheduler given by its address
CONNECT_TIMEOUT = "30s"
CACHE_FORMAT = "seqbook-sweep-result"
CACHE_VERSION = 1


class CorruptCacheWarning(UserWarning):
    """A cached result could not be trusted; it was moved aside and its task recomputed."""


@dataclass(frozen=True)
class TaskFailure:
    """One task that raised: its position, its arguments, the exception and its traceback text."""

    index: int
    task: dict
    exception: BaseException
    traceback: str

    def describe(self, fn_name: str) -> str:
        """``task 3: fn(seed=1, tau=2.0) raised ValueError: ...``."""
        return (
            f"task {self.index}: {fn_name}({_format_kwargs(self.task)}) raised "
            f"{type(self.exception).__name__}: {self.exception}"
        )


class SweepError(RuntimeError):
    """Some tasks of a sweep raised; the others finished.

    Attributes
    ----------
    failures : list[TaskFailure]
        The tasks that raised, in task order.
    results : list
        One entry per task, in task order; ``None`` where the task failed.
    """

    def __init__(self, message: str, failures: list[TaskFailure], results: list):
        super().__init__(message)
        self.failures = failures
        self.results = results


class SweepInterrupted(RuntimeError):
    """The sweep stopped before every task finished (a worker died, the cluster went away, ...).

    Attributes
    ----------
    done : list[int]
        Indices of the tasks that finished (and are cached, when the sweep has a ``cache_dir``).
    """

    def __init__(self, message: str, done: list[int]):
        super().__init__(message)
        self.done = done


# --------------------------------------------------------------------------------------------
# validation and canonical task keys


def _fn_name(fn: Callable) -> str:
    if not callable(fn):
        raise TypeError(f"fn must be a callable, got {type(fn).__name__}")
    module = getattr(fn, "__module__", None)
    qualname = getattr(fn, "__qualname__", None)
    if not isinstance(module, str) or not isinstance(qualname, str) or "<" in qualname:
        raise TypeError(
            f"fn must be a function defined at the top level of a module (worker processes "
            f"import it by name and the cache keys results by it), got {fn!r}; put fixed "
            f"arguments into the task dicts instead of a lambda, closure or functools.partial"
        )
    return f"{module}:{qualname}"


def _check_tasks(tasks) -> list[dict]:
    if isinstance(tasks, (str, bytes, dict)) or not isinstance(tasks, Sequence):
        raise TypeError(
            f"tasks must be a list of keyword-argument dicts, got {type(tasks).__name__}"
        )
    out = []
    for i, t in enumerate(tasks):
        if not isinstance(t, dict):
            raise TypeError(
                f"tasks[{i}] must be a dict of keyword arguments, got {type(t).__name__}"
            )
        for k in t:
            if not isinstance(k, str) or not k.isidentifier():
                raise TypeError(f"tasks[{i}] has a key {k!r}; keyword names must be identifiers")
        out.append(t)
    return out


def _check_n_jobs(n_jobs) -> int:
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)):
        raise TypeError(f"n_jobs must be an int (>= 1, or -1 for every core), got {n_jobs!r}")
    n_jobs = int(n_jobs)
    if n_jobs == -1:
        return os.cpu_count() or 1
    if n_jobs < 1:
        raise ValueError(f"n_jobs must be >= 1, or -1 for every core, got {n_jobs}")
    return n_jobs


def _canonical(value: Any, where: str) -> Any:
    """A JSON-ready canonical form of a task argument (arrays by dtype, shape and content hash)."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else {"__float__": repr(v)}
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biuf":
            raise TypeError(f"{where} is an array of dtype {value.dtype}; use numeric arrays")
        a = np.ascontiguousarray(value)
        digest = hashlib.sha256(a.tobytes()).hexdigest()
        return {"__ndarray__": [str(a.dtype), list(a.shape), digest]}
    if isinstance(value, (list, tuple)):
        return [_canonical(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, dict):
        for k in value:
            if not isinstance(k, str):
                raise TypeError(f"{where} has a non-string key {k!r}")
        return {k: _canonical(value[k], f"{where}[{k!r}]") for k in sorted(value)}
    raise TypeError(
        f"{where} is a {type(value).__name__}; a cached sweep keys each task by its arguments, "
        f"which must be numbers, strings, booleans, None, numeric arrays, or lists/dicts of them"
    )


def task_key(fn: Callable, task: dict) -> str:
    """The cache key of ``fn(**task)``: a SHA-256 of the function's name and the canonical arguments.

    Equal arguments give equal keys whatever their order in the dict, and ``1`` and ``np.int64(1)``
    are the same argument. The key does not cover the function's code: after changing what a task
    computes, use a fresh ``cache_dir`` (:func:`source_hash` is stored and a mismatch is
    recomputed, see :func:`sweep`, but other modules the function calls are not covered).
    """
    name = _fn_name(fn)
    canon = _canonical(dict(task), "task")
    text = json.dumps({"fn": name, "task": canon}, sort_keys=True, allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]


def _strip_docstrings(tree: ast.AST) -> ast.AST:
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                if isinstance(body[0].value.value, str):
                    node.body = body[1:] or [ast.Pass()]
    return tree


def source_hash(fn: Callable) -> str | None:
    """The code version a cached result of ``fn`` is stored with (16 hex digits), or ``None``
    when the source cannot be read (e.g. a function typed at the interactive prompt).

    It hashes the syntax tree of the whole module that defines ``fn``, without docstrings: a
    task's result depends on the module's constants (an experiment's sizes, its world's
    parameters) and helpers as much as on the function's own lines, so any change to them makes
    the cached entries stale, while an edited comment, docstring or layout does not (why the
    module and not only the function: a changed module constant used to leave a cache silently
    handing back results of the old setting). Code in other modules is not covered.
    """
    try:
        module = inspect.getmodule(fn)
        src = inspect.getsource(module if module is not None else fn)
    except (OSError, TypeError):
        return None
    try:
        text = ast.dump(_strip_docstrings(ast.parse(src)), include_attributes=False)
    except SyntaxError:
        text = src
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _format_kwargs(task: dict, limit: int = 60) -> str:
    parts = []
    for k, v in task.items():
        r = repr(v)
        if len(r) > limit:
            r = r[: limit - 3] + "..."
        parts.append(f"{k}={r}")
    return ", ".join(parts)


# --------------------------------------------------------------------------------------------
# results <-> (JSON structure, arrays), without pickle

_MARKERS = ("__ndarray__", "__tuple__", "__float__", "__npscalar__", "__dict__")


def _encode(value: Any, arrays: dict, where: str) -> Any:
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, np.generic):
        if value.dtype.kind not in "biuf":
            raise TypeError(f"{where} is a numpy {value.dtype} scalar; results hold numbers")
        name = f"a{len(arrays)}"
        arrays[name] = np.asarray(value)
        return {"__npscalar__": name}
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return value if math.isfinite(value) else {"__float__": repr(value)}
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "biuf":
            raise TypeError(
                f"{where} is an array of dtype {value.dtype}; cached results hold bool, integer "
                f"and float arrays only (no object arrays, no pickle)"
            )
        name = f"a{len(arrays)}"
        arrays[name] = value
        return {"__ndarray__": name}
    if isinstance(value, tuple):
        return {"__tuple__": [_encode(v, arrays, f"{where}[{i}]") for i, v in enumerate(value)]}
    if isinstance(value, list):
        return [_encode(v, arrays, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, dict):
        for k in value:
            if not isinstance(k, str):
                raise TypeError(f"{where} has a non-string key {k!r}; cached results need str keys")
        enc = {k: _encode(v, arrays, f"{where}[{k!r}]") for k, v in value.items()}
        if len(enc) == 1 and next(iter(enc)) in _MARKERS:
            return {"__dict__": enc}
        return enc
    raise TypeError(
        f"{where} is a {type(value).__name__}; a cached sweep stores results as numbers, strings, "
        f"booleans, None, numeric arrays and lists/tuples/dicts of them (return e.g. "
        f"result.to_json_dict() or a model's params instead of the object)"
    )


def _decode(value: Any, arrays: dict) -> Any:
    if isinstance(value, list):
        return [_decode(v, arrays) for v in value]
    if isinstance(value, dict):
        if len(value) == 1:
            ((k, v),) = value.items()
            if k == "__ndarray__":
                return arrays[v]
            if k == "__npscalar__":
                return arrays[v][()]
            if k == "__float__":
                return float(v)
            if k == "__tuple__":
                return tuple(_decode(x, arrays) for x in v)
            if k == "__dict__":
                return {kk: _decode(vv, arrays) for kk, vv in v.items()}
        return {k: _decode(v, arrays) for k, v in value.items()}
    return value


def _digest(structure_text: str, arrays: dict) -> str:
    h = hashlib.sha256(structure_text.encode("utf-8"))
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}:{a.dtype}:{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _write_entry(
    path: Path, *, key: str, fn_name: str, src: str | None, task: dict, result
) -> None:
    arrays: dict[str, np.ndarray] = {}
    structure = _encode(result, arrays, "the result")
    text = json.dumps(structure, allow_nan=False)
    meta = {
        "format": CACHE_FORMAT,
        "format_version": CACHE_VERSION,
        "key": key,
        "fn": fn_name,
        "fn_source_sha256": src,
        "task": _canonical(dict(task), "task"),
        "result": text,
        "digest": _digest(text, arrays),
    }
    sbio.save(path, arrays, meta)


def _read_entry(path: Path, *, key: str, src: str | None):
    """The cached result at ``path``; ``ValueError`` saying why when it cannot be trusted.

    Returns ``(result, stale)`` where ``stale`` is True when the entry was written by a different
    version of the function's source.
    """
    arrays, meta = sbio.load(path)
    if meta.get("format") != CACHE_FORMAT or meta.get("format_version") != CACHE_VERSION:
        raise ValueError(f"{path}: not a seqbook sweep result (format {meta.get('format')!r})")
    if meta.get("key") != key:
        raise ValueError(f"{path}: holds the result of another task (key {meta.get('key')!r})")
    text = meta.get("result")
    if not isinstance(text, str) or meta.get("digest") != _digest(text, arrays):
        raise ValueError(f"{path}: the result does not match its checksum (modified or damaged)")
    try:
        result = _decode(json.loads(text), arrays)
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: the result structure is unreadable ({exc})") from None
    stale = src is not None and meta.get("fn_source_sha256") not in (None, src)
    return result, stale


def _scan_cache(cache: Path, fn: Callable, tasks: list, *, keys=None, src=None) -> list:
    """What ``cache`` holds for each task: ``(kind, value)`` with ``kind`` one of ``"ok"``
    (``value`` is the result), ``"missing"``, ``"stale"`` (written by another version of
    ``fn``'s source) or ``"corrupt"`` (``value`` is the ``ValueError`` saying why). Reads only."""
    keys = [task_key(fn, t) for t in tasks] if keys is None else keys
    src = source_hash(fn) if src is None else src
    out = []
    for key in keys:
        path = cache / f"{key}.npz"
        if not path.exists():
            out.append(("missing", None))
            continue
        try:
            value, stale = _read_entry(path, key=key, src=src)
        except ValueError as exc:
            out.append(("corrupt", exc))
            continue
        out.append(("stale", None) if stale else ("ok", value))
    return out


def cached(fn: Callable, tasks: Sequence[dict], cache_dir: str | os.PathLike) -> list:
    """What a (possibly unfinished) cached :func:`sweep` of ``fn`` over ``tasks`` holds so far.

    Reads, never computes and never changes the folder: use it to watch a long sweep or to
    analyse the tasks that have finished while the others run. Returns one entry per task, in
    task order: the task's result, or ``None`` when ``cache_dir`` has no usable result for it
    (not run yet, written by another version of ``fn``'s source, or unreadable — an unreadable
    file is named in a :class:`CorruptCacheWarning`; :func:`sweep` would set it aside and
    recompute it).

    >>> import numpy as np, tempfile
    >>> from seqbook.parallel import cached, sweep
    >>> tasks = [{"start": 0, "stop": 1, "num": 2}, {"start": 0, "stop": 4, "num": 2}]
    >>> d = tempfile.mkdtemp()
    >>> _ = sweep(np.linspace, tasks[:1], cache_dir=d)
    >>> cached(np.linspace, tasks, d)
    [array([0., 1.]), None]
    """
    fn_name = _fn_name(fn)
    tasks = _check_tasks(tasks)
    cache = Path(cache_dir)
    if not cache.is_dir():
        raise ValueError(f"cache_dir {cache} is not an existing folder")
    out: list = []
    for i, (kind, value) in enumerate(_scan_cache(cache, fn, tasks)):
        if kind == "corrupt":
            warnings.warn(
                f"the cached result of task {i} ({fn_name}({_format_kwargs(tasks[i])})) is not "
                f"usable: {value}",
                CorruptCacheWarning,
                stacklevel=2,
            )
        out.append(value if kind == "ok" else None)
    return out


# --------------------------------------------------------------------------------------------
# the worker side


def _run_task(fn: Callable, index: int, task: dict):
    """Run one task in a worker; never raises (errors come back as data)."""
    try:
        return index, True, fn(**task), None
    except Exception as exc:  # noqa: BLE001 - every task error is reported with its arguments
        tb = traceback.format_exc()
        try:
            pickle.dumps(exc)
        except Exception:  # noqa: BLE001 - an exception that cannot travel back is re-created
            exc = RuntimeError(f"{type(exc).__name__}: {exc}")
        return index, False, exc, tb


# --------------------------------------------------------------------------------------------
# the sweep


def _progress_bar(total: int, initial: int, desc: str | None, enabled: bool):
    from tqdm.auto import tqdm

    return tqdm(
        total=total,
        initial=initial,
        desc=desc or "tasks",
        unit="task",
        file=sys.stderr,
        disable=not enabled,
        leave=False,
    )


def _open_scheduler(scheduler, n_workers: int):
    """A ``(client, close)`` pair for ``scheduler``: a Client, an address, or ``"local"``."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as exc:  # pragma: no cover - dask[distributed] is in environment.txt
        raise ImportError(
            f"scheduler={scheduler!r} needs dask.distributed: pip install 'dask[distributed]'"
        ) from exc
    if isinstance(scheduler, Client):
        return scheduler, lambda: None
    if not isinstance(scheduler, str) or not scheduler.strip():
        raise TypeError(
            f"scheduler must be a dask.distributed.Client, a scheduler address such as "
            f"'tcp://127.0.0.1:8786', or 'local', got {scheduler!r}"
        )
    if scheduler == "local":
        cluster = LocalCluster(
            n_workers=n_workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            # no dashboard; the scheduler's small HTTP server (health checks) on a free loopback port
            scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
        )
        client = Client(cluster)

        def close():
            client.close()
            cluster.close()

        return client, close
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError) as exc:
        raise ConnectionError(
            f"cannot reach the Dask scheduler at {scheduler!r} within {CONNECT_TIMEOUT} ({exc}); "
            f"start it (`dask scheduler`) and its workers (`dask worker {scheduler}`), or use "
            f"scheduler='local' for a cluster on this machine"
        ) from None
    return client, client.close


def sweep(
    fn: Callable,
    tasks: Sequence[dict],
    *,
    n_jobs: int = 1,
    scheduler=None,
    cache_dir: str | os.PathLike | None = None,
    progress: bool = False,
    desc: str | None = None,
) -> list:
    """Run ``fn(**task)`` for every task; results in task order.

    Parameters
    ----------
    fn : callable
        A function defined at the top level of an importable module (workers import it by name).
    tasks : list of dict
        One dict of keyword arguments per task. Give each task its own seed (see
        :func:`seqbook.config.spawn_seeds`) rather than a shared generator.
    n_jobs : int, default 1
        ``1``: run in this process. ``N > 1``: ``N`` local worker processes (joblib's loky).
        ``-1``: one per core. With ``scheduler`` it is the number of workers of a ``"local"``
        cluster and otherwise ignored (the cluster's workers decide).
    scheduler : dask.distributed.Client, str or None
        Run through joblib's Dask backend on this client, on the scheduler at this address, or on a
        new ``"local"`` cluster bound to 127.0.0.1.
    cache_dir : str or Path, optional
        Folder for one result file per task (created if missing). Finished tasks are loaded instead
        of recomputed. Task arguments must then be numbers, strings, booleans, None, numeric
        arrays or lists/dicts of them, and so must results (tuples are kept as tuples).
    progress : bool, default False
        A progress bar over tasks on stderr.
    desc : str, optional
        The progress bar's label.

    Returns
    -------
    list
        ``[fn(**task) for task in tasks]``.

    Raises
    ------
    SweepError
        One or more tasks raised; every failed task is named with its arguments, ``.results`` holds
        the others (``None`` at the failures) and they are cached.
    SweepInterrupted
        The engine lost tasks (e.g. a worker process was killed); the finished ones are cached,
        and calling :func:`sweep` again computes only the rest.

    Warns
    -----
    CorruptCacheWarning
        A cache file was unreadable, damaged or not this task's; it is renamed ``*.corrupt`` and
        the task recomputed.
    """
    fn_name = _fn_name(fn)
    tasks = _check_tasks(tasks)
    n_jobs = _check_n_jobs(n_jobs)
    n = len(tasks)
    results: list = [None] * n
    done = [False] * n

    cache: Path | None = None
    keys: list[str] = []
    src = None
    if cache_dir is not None:
        cache = Path(cache_dir)
        if cache.exists() and not cache.is_dir():
            raise ValueError(f"cache_dir {cache} exists and is not a folder")
        cache.mkdir(parents=True, exist_ok=True)
        src = source_hash(fn)
        keys = [task_key(fn, t) for t in tasks]
        for i, (kind, value) in enumerate(_scan_cache(cache, fn, tasks, keys=keys, src=src)):
            if kind == "corrupt":
                path = cache / f"{keys[i]}.npz"
                aside = path.with_name(path.name + ".corrupt")
                os.replace(path, aside)
                warnings.warn(
                    f"refusing the cached result of task {i} ({fn_name}({_format_kwargs(tasks[i])})):"
                    f" {value}; moved it to {aside.name} and recomputing the task",
                    CorruptCacheWarning,
                    stacklevel=2,
                )
            elif kind == "ok":
                results[i] = value
                done[i] = True
            # "missing", or "stale" (written by another version of fn): compute (and overwrite)

    failures: list[TaskFailure] = []

    def accept(index: int, ok: bool, value, tb) -> None:
        if not ok:
            failures.append(TaskFailure(index, tasks[index], value, tb))
            return
        if cache is not None:
            try:
                _write_entry(
                    cache / f"{keys[index]}.npz",
                    key=keys[index],
                    fn_name=fn_name,
                    src=src,
                    task=tasks[index],
                    result=value,
                )
            except (TypeError, ValueError) as exc:
                failures.append(TaskFailure(index, tasks[index], exc, ""))
                return
        results[index] = value
        done[index] = True

    todo = [i for i in range(n) if not done[i]]
    bar = _progress_bar(n, n - len(todo), desc, progress)
    try:
        if todo and scheduler is None and n_jobs == 1:
            for i in todo:
                accept(*_run_task(fn, i, tasks[i]))
                bar.update(1)
        elif todo:
            _run_parallel(fn, tasks, todo, n_jobs, scheduler, accept, bar, done, cache)
    finally:
        bar.close()

    if failures:
        failures.sort(key=lambda f: f.index)
        lines = "\n  ".join(f.describe(fn_name) for f in failures)
        kept = f" (cached in {cache})" if cache is not None else ""
        first_tb = next((f.traceback for f in failures if f.traceback), "")
        msg = (
            f"{len(failures)} of {n} tasks failed; the other {n - len(failures)} results are "
            f"kept{kept}:\n  {lines}"
        )
        if first_tb:
            msg += f"\n\nTraceback of task {failures[0].index} (in its worker):\n{first_tb}"
        raise SweepError(msg, failures, results)
    return results


def _run_parallel(fn, tasks, todo, n_jobs, scheduler, accept, bar, done, cache) -> None:
    import joblib
    from joblib import Parallel, delayed

    close = None
    if scheduler is not None:
        client, close = _open_scheduler(scheduler, n_jobs)
        config = joblib.parallel_config(backend="dask", client=client)
        n_par = -1
    else:
        config = joblib.parallel_config(backend="loky")
        n_par = n_jobs
    try:
        with config:
            par = Parallel(n_jobs=n_par, return_as="generator_unordered", batch_size=1)
            try:
                for out in par(delayed(_run_task)(fn, i, tasks[i]) for i in todo):
                    accept(*out)
                    bar.update(1)
            except Exception as exc:
                finished = [i for i in range(len(tasks)) if done[i]]
                where = (
                    f"; they are cached in {cache}: call sweep again (or rerun the command) to "
                    f"compute only the other {len(tasks) - len(finished)}"
                    if cache is not None
                    else "; give cache_dir to keep finished results across interruptions"
                )
                raise SweepInterrupted(
                    f"the sweep was interrupted after {len(finished)} of {len(tasks)} tasks "
                    f"finished ({type(exc).__name__}: {exc}){where}",
                    finished,
                ) from exc
    finally:
        if close is not None:
            close()
