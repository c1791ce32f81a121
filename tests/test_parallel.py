"""seqbook.parallel.sweep: same results on every backend, cached, resumable, honest about errors."""

from __future__ import annotations

import os
import re
import signal
import sys
import time
import uuid
import warnings
from pathlib import Path

import numpy as np
import pytest

from seqbook import config
from seqbook import io as sbio
from seqbook.parallel import (
    CorruptCacheWarning,
    SweepError,
    SweepInterrupted,
    cached,
    sweep,
    task_key,
)

# ---------------------------------------------------------------------------------------------
# task functions (module level: worker processes import them by name)


def simulate(seed, n=12, tau=2.0, log_dir=None):
    """A small seeded computation with the kinds of values a sweep returns."""
    if log_dir is not None:  # one file per call, to count calls across processes
        Path(log_dir, f"{seed}-{os.getpid()}-{uuid.uuid4().hex}").touch()
    r = config.rng(seed)
    W = r.normal(scale=1.0 / np.sqrt(n), size=(n, n))
    x = r.normal(size=n)
    traj = np.empty((30, n))
    for t in range(30):  # a leaky tanh network, 30 steps
        x = x + (np.tanh(W @ x) - x) / tau
        traj[t] = x
    return {
        "traj": traj,
        "final_norm": float(np.linalg.norm(x)),
        "argmax": np.int64(np.argmax(x)),
        "pair": (int(seed % 7), "label"),
        "nan": float("nan"),
    }


def fail_on_three(x):
    if x == 3:
        raise ValueError(f"x must not be 3 (got {x})")
    return x * x


def returns_object(x):
    return {"value": object()}


def die_on_cue(i, cache_dir, log_dir, victim):
    """Task ``victim`` kills its own worker process once some earlier results are cached."""
    Path(log_dir, f"{i}-{uuid.uuid4().hex}").touch()
    if i == victim and Path(log_dir, "armed").exists():
        deadline = time.monotonic() + 20
        while len(list(Path(cache_dir).glob("*.npz"))) < 3 and time.monotonic() < deadline:
            time.sleep(0.02)
        os.kill(os.getpid(), signal.SIGKILL)
    time.sleep(0.05)
    return i * 10


def _calls(log_dir) -> list[int]:
    return sorted(int(p.name.split("-")[0]) for p in Path(log_dir).iterdir() if p.name != "armed")


def _same(a, b):
    assert type(a) is type(b), (type(a), type(b))
    if isinstance(a, dict):
        assert list(a) == list(b)
        for k in a:
            _same(a[k], b[k])
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            _same(x, y)
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape
        np.testing.assert_array_equal(a, b)
    elif isinstance(a, float) and np.isnan(a):
        assert np.isnan(b)
    else:
        assert a == b


TASKS = [{"seed": s, "tau": tau} for s, tau in zip(config.spawn_seeds(3, 6), [1.5, 2, 3] * 2)]


@pytest.fixture(scope="module")
def reference():
    return [simulate(**t) for t in TASKS]


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("dask.distributed")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        cluster = distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
        )
        client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


# ---------------------------------------------------------------------------------------------
# identical results on every backend


def test_one_job_equals_the_plain_loop(reference):
    _same(sweep(simulate, TASKS), reference)


def test_two_loky_jobs_give_identical_results(reference):
    _same(sweep(simulate, TASKS, n_jobs=2), reference)


def test_dask_local_cluster_gives_identical_results(reference, dask_client):
    _same(sweep(simulate, TASKS, scheduler=dask_client), reference)
    # the same cluster reached by its address (as `--scheduler tcp://...` does)
    address = dask_client.scheduler.address
    assert address.startswith("tcp://127.0.0.1:")
    _same(sweep(simulate, TASKS[:2], scheduler=address), reference[:2])


def test_cached_results_are_identical_and_not_recomputed(reference, tmp_path):
    logs = tmp_path / "logs"
    logs.mkdir()
    tasks = [dict(t, log_dir=str(logs)) for t in TASKS]
    first = sweep(simulate, tasks, n_jobs=2, cache_dir=tmp_path / "cache")
    _same(first, reference)
    assert len(_calls(logs)) == len(TASKS)
    assert len(list((tmp_path / "cache").glob("*.npz"))) == len(TASKS)
    again = sweep(simulate, tasks, n_jobs=1, cache_dir=tmp_path / "cache")
    _same(again, reference)  # types survive the round trip: tuples, numpy scalars, nan
    assert len(_calls(logs)) == len(TASKS)  # nothing was recomputed


def test_results_do_not_depend_on_task_order(reference):
    order = [4, 1, 5, 0, 3, 2]
    out = sweep(simulate, [TASKS[i] for i in order], n_jobs=2)
    _same(out, [reference[i] for i in order])


# ---------------------------------------------------------------------------------------------
# interruption and resume


def test_resume_after_a_killed_worker_redoes_only_unfinished_tasks(tmp_path):
    cache, logs = tmp_path / "cache", tmp_path / "logs"
    logs.mkdir()
    (logs / "armed").touch()
    tasks = [{"i": i, "cache_dir": str(cache), "log_dir": str(logs), "victim": 5} for i in range(8)]
    with pytest.raises(SweepInterrupted, match="call sweep again") as info:
        sweep(die_on_cue, tasks, n_jobs=2, cache_dir=cache)
    finished = sorted(info.value.done)
    assert len(finished) >= 3 and 5 not in finished
    cached = {p.stem for p in cache.glob("*.npz")}
    assert cached == {task_key(die_on_cue, tasks[i]) for i in finished}

    (logs / "armed").unlink()
    calls_before = _calls(logs)
    out = sweep(die_on_cue, tasks, n_jobs=2, cache_dir=cache)
    assert out == [10 * i for i in range(8)]
    new_calls = _calls(logs)
    for c in calls_before:
        new_calls.remove(c)
    assert sorted(new_calls) == sorted(set(range(8)) - set(finished))


# ---------------------------------------------------------------------------------------------
# corrupt cache entries


def _corrupt_truncate(path, tasks, cache):
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _corrupt_garbage(path, tasks, cache):
    path.write_bytes(b"not an npz at all")


def _corrupt_other_task(path, tasks, cache):
    other = cache / f"{task_key(simulate, tasks[1])}.npz"
    path.write_bytes(other.read_bytes())


def _corrupt_modified_array(path, tasks, cache):
    arrays, meta = sbio.load(path)
    name = next(k for k, a in arrays.items() if a.ndim == 2)
    arrays[name] = arrays[name] + 1e-12
    for k in ("library_version", "format_version"):
        meta.pop(k)
    sbio.save(path, arrays, meta)


@pytest.mark.parametrize(
    "damage",
    [_corrupt_truncate, _corrupt_garbage, _corrupt_other_task, _corrupt_modified_array],
    ids=["truncated", "garbage", "other-task", "modified-array"],
)
def test_corrupt_cache_entry_is_refused_and_recomputed(damage, reference, tmp_path):
    cache, logs = tmp_path / "cache", tmp_path / "logs"
    logs.mkdir()
    tasks = [dict(t, log_dir=str(logs)) for t in TASKS[:3]]
    sweep(simulate, tasks, cache_dir=cache)
    target = cache / f"{task_key(simulate, tasks[0])}.npz"
    damage(target, tasks, cache)
    with pytest.warns(CorruptCacheWarning, match=r"refusing the cached result of task 0 .*seed="):
        out = sweep(simulate, tasks, cache_dir=cache)
    _same(out, reference[:3])
    assert len(_calls(logs)) == 4  # three first time, only the damaged one again
    assert target.with_name(target.name + ".corrupt").exists()
    with warnings.catch_warnings():
        warnings.simplefilter("error", CorruptCacheWarning)  # the rewritten entry is sound
        _same(sweep(simulate, tasks, cache_dir=cache), reference[:3])
    assert len(_calls(logs)) == 4


# ---------------------------------------------------------------------------------------------
# failing tasks


@pytest.mark.parametrize("n_jobs", [1, 2])
def test_failing_task_is_named_with_its_arguments_and_others_are_kept(n_jobs, tmp_path):
    tasks = [{"x": x} for x in range(6)]
    with pytest.raises(SweepError) as info:
        sweep(fail_on_three, tasks, n_jobs=n_jobs, cache_dir=tmp_path)
    err = info.value
    assert "1 of 6 tasks failed" in str(err)
    assert re.search(
        r"task 3: [\w.]*:fail_on_three\(x=3\) raised ValueError: x must not be 3", str(err)
    )
    assert [f.index for f in err.failures] == [3]
    assert err.failures[0].task == {"x": 3}
    assert isinstance(err.failures[0].exception, ValueError)
    assert "raise ValueError" in err.failures[0].traceback
    assert err.results == [0, 1, 4, None, 16, 25]
    assert len(list(tmp_path.glob("*.npz"))) == 5  # the finished ones are cached


def test_unstorable_result_is_a_task_failure_naming_the_task(tmp_path):
    with pytest.raises(SweepError, match=r"returns_object\(x=1\) raised TypeError: .*object"):
        sweep(returns_object, [{"x": 1}], cache_dir=tmp_path)


# ---------------------------------------------------------------------------------------------
# bad input


def test_bad_arguments_are_refused_clearly(tmp_path):
    with pytest.raises(TypeError, match="top level of a module"):
        sweep(lambda x: x, [{"x": 1}])
    with pytest.raises(TypeError, match="list of keyword-argument dicts"):
        sweep(fail_on_three, {"x": 1})
    with pytest.raises(TypeError, match=r"tasks\[1\] must be a dict"):
        sweep(fail_on_three, [{"x": 1}, 2])
    with pytest.raises(ValueError, match="n_jobs must be >= 1"):
        sweep(fail_on_three, [{"x": 1}], n_jobs=0)
    with pytest.raises(TypeError, match="n_jobs must be an int"):
        sweep(fail_on_three, [{"x": 1}], n_jobs=2.0)
    with pytest.raises(TypeError, match=r"task\['x'\] is a object"):
        sweep(fail_on_three, [{"x": object()}], cache_dir=tmp_path)
    with pytest.raises(TypeError, match="scheduler must be"):
        sweep(fail_on_three, [{"x": 1}], scheduler=3)
    assert sweep(fail_on_three, []) == []


def test_task_keys_are_canonical():
    assert task_key(simulate, {"seed": 1, "tau": 2.0}) == task_key(
        simulate, {"tau": 2.0, "seed": np.int64(1)}
    )
    assert task_key(simulate, {"seed": 1}) != task_key(simulate, {"seed": 2})
    assert task_key(simulate, {"seed": 1}) != task_key(fail_on_three, {"seed": 1})
    a = np.arange(4.0)
    assert task_key(simulate, {"w": a}) == task_key(simulate, {"w": a.copy()})
    assert task_key(simulate, {"w": a}) != task_key(simulate, {"w": a + 1})


def test_unreachable_scheduler_is_a_clear_connection_error(monkeypatch):
    pytest.importorskip("dask.distributed")
    import socket

    import seqbook.parallel as par

    monkeypatch.setattr(par, "CONNECT_TIMEOUT", "1s")
    with socket.socket() as s:  # a loopback port that nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(
        ConnectionError, match=rf"cannot reach the Dask scheduler at 'tcp://127.0.0.1:{port}'"
    ):
        sweep(simulate, TASKS[:1], scheduler=f"tcp://127.0.0.1:{port}")


def test_a_local_cluster_listens_on_loopback_only():
    pytest.importorskip("dask.distributed")
    import seqbook.parallel as par

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        client, close = par._open_scheduler("local", 1)
    try:
        assert client.scheduler.address.startswith("tcp://127.0.0.1:")
        workers = client.scheduler_info()["workers"]
        assert workers and all(w.startswith("tcp://127.0.0.1:") for w in workers)
        http = client.cluster.scheduler.http_server  # health checks only, no dashboard
        assert http.address == "127.0.0.1"
    finally:
        close()


def test_an_entry_written_by_another_version_of_fn_is_recomputed(reference, tmp_path):
    cache, logs = tmp_path / "cache", tmp_path / "logs"
    logs.mkdir()
    tasks = [dict(t, log_dir=str(logs)) for t in TASKS[:2]]
    sweep(simulate, tasks, cache_dir=cache)
    path = cache / f"{task_key(simulate, tasks[1])}.npz"
    arrays, meta = sbio.load(path)
    for k in ("library_version", "format_version"):
        meta.pop(k)
    meta["fn_source_sha256"] = "0" * 16  # as if `simulate` had been edited since
    sbio.save(path, arrays, meta)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CorruptCacheWarning)  # stale is not corrupt
        _same(sweep(simulate, tasks, cache_dir=cache), reference[:2])
    assert len(_calls(logs)) == 3  # only the stale entry was recomputed
    assert sbio.load(path)[1]["fn_source_sha256"] != "0" * 16


# ---------------------------------------------------------------------------------------------
# reading an unfinished sweep


def test_cached_reads_finished_tasks_only_and_changes_nothing(reference, tmp_path):
    cache, logs = tmp_path / "cache", tmp_path / "logs"
    logs.mkdir()
    tasks = [dict(t, log_dir=str(logs)) for t in TASKS[:4]]
    sweep(simulate, tasks[:2], cache_dir=cache)  # an interrupted sweep: two of four done
    before = sorted(p.name for p in cache.iterdir())
    got = cached(simulate, tasks, cache)
    _same(got[:2], reference[:2])
    assert got[2:] == [None, None]
    assert len(_calls(logs)) == 2  # nothing computed
    # a damaged entry is reported and read as missing, but left in place (sweep sets it aside)
    path = cache / f"{task_key(simulate, tasks[1])}.npz"
    path.write_bytes(path.read_bytes()[:-40])
    with pytest.warns(CorruptCacheWarning, match=r"task 1 .*not usable"):
        got = cached(simulate, tasks, cache)
    assert got[1] is None and got[0] is not None
    assert sorted(p.name for p in cache.iterdir()) == before
    with pytest.raises(ValueError, match="not an existing folder"):
        cached(simulate, tasks, tmp_path / "nowhere")


# ---------------------------------------------------------------------------------------------
# the code version a cached entry is stored with
# ---------------------------------------------------------------------------------------------
def _module_fn(monkeypatch, tmp_path, name, source):
    """``name.f`` from a module file with ``source``, imported afresh (and registered, as an
    imported module is, until the test ends)."""
    import importlib.util
    import linecache

    path = tmp_path / f"{name}.py"
    path.write_text(source)
    linecache.checkcache(str(path))
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, name, mod)
    spec.loader.exec_module(mod)
    return mod.f


BASE = '''"""A module."""
SCALE = 2.0


def helper(x):
    return SCALE * x


def f(x):
    """Doubles."""
    return helper(x)  # a comment
'''


def test_the_source_hash_covers_the_module_constants_and_helpers_not_its_prose(
    monkeypatch, tmp_path
):
    from seqbook.parallel import source_hash

    h = source_hash(_module_fn(monkeypatch, tmp_path, "m_base", BASE))
    assert h is not None and len(h) == 16
    # prose and layout only: the same version
    prose = BASE.replace('"""Doubles."""', '"""Twice x,\n    as documented."""')
    prose = prose.replace("# a comment", "# another comment").replace('"""A module."""', "")
    assert source_hash(_module_fn(monkeypatch, tmp_path, "m_prose", prose)) == h
    # a module constant or a helper of the same module: another version
    assert (
        source_hash(_module_fn(monkeypatch, tmp_path, "m_const", BASE.replace("2.0", "3.00"))) != h
    )
    helper = BASE.replace("return SCALE * x", "return SCALE * x + 1")
    assert source_hash(_module_fn(monkeypatch, tmp_path, "m_helper", helper)) != h


def test_a_changed_module_constant_makes_the_cached_entries_stale(monkeypatch, tmp_path):
    cache = tmp_path / "cache"
    src = BASE.replace("def f(x):", "def f(x, log):").replace(
        "    return helper(x)  # a comment",
        "    open(log, 'a').write('x')\n    return helper(x)",
    )
    log = str(tmp_path / "calls")
    f1 = _module_fn(monkeypatch, tmp_path, "m_cached", src)
    assert sweep(f1, [dict(x=1.0, log=log)], cache_dir=cache) == [2.0]
    assert sweep(f1, [dict(x=1.0, log=log)], cache_dir=cache) == [2.0]  # loaded
    f2 = _module_fn(monkeypatch, tmp_path, "m_cached", src.replace("2.0", "3.00"))
    assert sweep(f2, [dict(x=1.0, log=log)], cache_dir=cache) == [3.0]  # recomputed
    assert open(log).read() == "xx"
