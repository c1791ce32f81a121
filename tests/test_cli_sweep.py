"""`python -m seqbook reproduce NAME --jobs N --scheduler ADDRESS --cache DIR` for sweeping experiments."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import types
import uuid
from pathlib import Path

import numpy as np
import pytest

from seqbook import cli, config, experiments
from seqbook.experiments import Result
from seqbook.parallel import sweep


def one_seed(seed, log_dir, pause=0.0):
    """A sweep task: count the call, return a seeded number."""
    Path(log_dir, f"{os.getpid()}-{uuid.uuid4().hex}").touch()
    time.sleep(pause)
    if Path(log_dir, f"fail-{seed}").exists():
        raise RuntimeError("simulated crash")
    return {"mean": float(config.rng(seed).normal(size=200).mean())}


def _fake_experiment(log_dir: Path, calls: list, n_tasks: int = 4, pause: float = 0.0):
    def run(scale="book", seed=0, progress=True, *, jobs=1, scheduler=None, cache_dir=None):
        calls.append({"jobs": jobs, "scheduler": scheduler, "cache_dir": cache_dir})
        tasks = [
            {"seed": s, "log_dir": str(log_dir), "pause": pause}
            for s in config.spawn_seeds(seed, n_tasks)
        ]
        out = sweep(
            one_seed,
            tasks,
            n_jobs=jobs,
            scheduler=scheduler,
            cache_dir=cache_dir,
            progress=progress,
            desc="seeds",
        )
        res = Result()
        res.metrics = {"mean_of_means": float(np.mean([o["mean"] for o in out]))}
        res.add_claim(
            "the means are small",
            "≈ 0",
            res.metrics["mean_of_means"],
            abs(res.metrics["mean_of_means"]) < 0.5,
            id="small",
            source=experiments.OURS,
            criterion="|mean| < 0.5",
        )
        return res

    return types.SimpleNamespace(
        run=run, DESCRIPTION="a fake sweep", METRICS=("mean_of_means",), CLAIMS=("small",)
    )


def _plain_experiment():
    def run(scale="book", seed=0, progress=True):
        raise AssertionError("must not run")

    return types.SimpleNamespace(run=run, DESCRIPTION="no sweep", METRICS=(), CLAIMS=())


@pytest.fixture
def fake(monkeypatch, tmp_path):
    logs = tmp_path / "logs"
    logs.mkdir()
    calls: list = []
    modules = {"fake_sweep": _fake_experiment(logs, calls), "fake_plain": _plain_experiment()}
    real_get = experiments.get
    monkeypatch.setattr(
        experiments, "EXPERIMENTS", experiments.EXPERIMENTS + ("fake_sweep", "fake_plain")
    )
    monkeypatch.setattr(
        experiments, "get", lambda name: modules[name] if name in modules else real_get(name)
    )
    return types.SimpleNamespace(logs=logs, calls=calls)


def _n_calls(logs):
    return sum(1 for p in logs.iterdir() if not p.name.startswith("fail-"))


def test_jobs_scheduler_cache_reach_the_experiment_and_json_keeps_six_keys(fake, tmp_path, capsys):
    cache = tmp_path / "cache"
    argv = ["reproduce", "fake_sweep", "--scale", "paper", "--jobs", "2", "--cache", str(cache)]
    assert cli.main(argv + ["--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    assert set(payload) == {"experiment", "scale", "seed", "seconds", "metrics", "claims"}
    assert fake.calls[-1] == {"jobs": 2, "scheduler": None, "cache_dir": str(cache)}
    assert _n_calls(fake.logs) == 4 and len(list(cache.glob("*.npz"))) == 4
    # the same command again: everything from the cache, the same numbers
    assert cli.main(argv + ["--json"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["metrics"] == payload["metrics"]
    assert _n_calls(fake.logs) == 4
    # without flags the experiment gets its defaults
    assert cli.main(["reproduce", "fake_sweep", "--scale", "quick"]) == 0
    assert fake.calls[-1] == {"jobs": 1, "scheduler": None, "cache_dir": None}
    assert "1 of 1 claims hold" in capsys.readouterr().out


def test_a_failed_task_exits_1_and_a_rerun_resumes(fake, tmp_path, capsys):
    cache = tmp_path / "cache"
    victim = config.spawn_seeds(0, 4)[2]
    (fake.logs / f"fail-{victim}").touch()
    argv = ["reproduce", "fake_sweep", "--scale", "paper", "--cache", str(cache)]
    assert cli.main(argv) == 1
    err = capsys.readouterr().err
    assert f"seed={victim}" in err and "simulated crash" in err
    assert "run the same command again" in err
    assert _n_calls(fake.logs) == 4
    (fake.logs / f"fail-{victim}").unlink()
    assert cli.main(argv) == 0
    assert _n_calls(fake.logs) == 5  # only the failed task ran again


def test_sweep_flags_on_an_experiment_that_does_not_sweep_are_a_usage_error(fake, capsys):
    assert cli.main(["reproduce", "fake_plain", "--jobs", "2"]) == 2
    err = capsys.readouterr().err
    assert "does not run a sweep" in err and "--jobs" in err
    assert cli.main(["reproduce", "logistic_lyapunov", "--cache", "x", "--scale", "quick"]) == 2
    assert "--cache" in capsys.readouterr().err


@pytest.mark.parametrize(
    "flags, message",
    [(["--jobs", "0"], "--jobs must be >= 1"), (["--scheduler", " "], "--scheduler needs")],
)
def test_bad_sweep_flags_are_usage_errors(fake, flags, message, capsys):
    assert cli.main(["reproduce", "fake_sweep", *flags]) == 2
    assert message in capsys.readouterr().err


def test_cache_that_is_a_file_is_a_usage_error(fake, tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert cli.main(["reproduce", "fake_sweep", "--cache", str(f)]) == 2
    assert "is not a folder" in capsys.readouterr().err


def test_scheduler_local_runs_on_a_loopback_dask_cluster(fake, tmp_path, capsys):
    pytest.importorskip("dask.distributed")
    argv = ["reproduce", "fake_sweep", "--scale", "quick", "--json"]
    assert cli.main(argv) == 0
    plain = json.loads(capsys.readouterr().out)["metrics"]
    assert cli.main(argv + ["--scheduler", "local", "--jobs", "2"]) == 0
    assert json.loads(capsys.readouterr().out)["metrics"] == plain
    assert fake.calls[-1]["scheduler"] == "local"


def test_unreachable_scheduler_exits_1_with_a_clear_message(fake, monkeypatch, capsys):
    pytest.importorskip("dask.distributed")
    import socket

    import seqbook.parallel as par

    monkeypatch.setattr(par, "CONNECT_TIMEOUT", "1s")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    argv = ["reproduce", "fake_sweep", "--scale", "quick", "--scheduler", f"tcp://127.0.0.1:{port}"]
    assert cli.main(argv) == 1
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err


_SCRIPT = """
import sys, types
sys.path.insert(0, {tests!r})
from pathlib import Path
from seqbook import cli, experiments
import test_cli_sweep as t
module = t._fake_experiment(Path({logs!r}), [], n_tasks=10, pause=0.4)
experiments.EXPERIMENTS = experiments.EXPERIMENTS + ("fake_sweep",)
real_get = experiments.get
experiments.get = lambda name: module if name == "fake_sweep" else real_get(name)
raise SystemExit(cli.main(sys.argv[1:]))
"""


def test_ctrl_c_in_a_cli_sweep_then_the_same_command_resumes(tmp_path):
    logs, cache = tmp_path / "logs", tmp_path / "cache"
    logs.mkdir()
    script = tmp_path / "run_fake.py"
    script.write_text(_SCRIPT.format(tests=str(Path(__file__).parent), logs=str(logs)))
    cmd = [sys.executable, str(script), "reproduce", "fake_sweep", "--scale", "paper"]
    cmd += ["--jobs", "2", "--cache", str(cache), "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while len(list(cache.glob("*.npz"))) < 3 and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)  # Ctrl-C
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err[-2000:]
    assert "interrupted; run the same command again to resume" in err
    assert out == ""  # no half result on stdout
    cached = len(list(cache.glob("*.npz")))
    assert 3 <= cached < 10
    calls_before = _n_calls(logs)
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, again.stderr[-2000:]
    payload = json.loads(again.stdout)
    assert set(payload) == {"experiment", "scale", "seed", "seconds", "metrics", "claims"}
    assert _n_calls(logs) - calls_before == 10 - cached  # only the unfinished tasks ran


def test_the_cli_has_one_flag_for_each_sweep_option():
    assert tuple(cli._SWEEP_FLAGS) == experiments.SWEEP_OPTIONS
