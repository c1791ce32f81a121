import numpy as np
import pytest

from seqbook import config


def test_scale_default_and_values(monkeypatch):
    monkeypatch.delenv("SEQBOOK_SCALE", raising=False)
    assert config.scale() == "book"
    for s in ("quick", "book", "paper"):
        monkeypatch.setenv("SEQBOOK_SCALE", s)
        assert config.scale() == s


def test_scale_rejects_unknown(monkeypatch):
    monkeypatch.setenv("SEQBOOK_SCALE", "fast")
    with pytest.raises(ValueError, match="'quick', 'book', 'paper'"):
        config.scale()


def test_by_scale(monkeypatch):
    monkeypatch.setenv("SEQBOOK_SCALE", "quick")
    assert config.by_scale(1, 2, 3) == 1
    assert config.by_scale(1, 2, 3, "paper") == 3
    with pytest.raises(ValueError, match="unknown scale"):
        config.by_scale(1, 2, 3, "huge")


def test_rng_is_deterministic_and_passes_generators_through():
    a = config.rng(7).normal(size=5)
    b = config.rng(7).normal(size=5)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, config.rng(8).normal(size=5))
    g = np.random.default_rng(1)
    assert config.rng(g) is g


@pytest.mark.parametrize("bad", [1.5, "3", -1, True])
def test_rng_rejects_bad_seeds(bad):
    with pytest.raises((TypeError, ValueError)):
        config.rng(bad)


def test_deprecation_warnings_from_seqbook_are_errors():
    import warnings

    with pytest.raises(DeprecationWarning):
        warnings.warn_explicit("old API", DeprecationWarning, "seqbook/x.py", 1, module="seqbook.x")


def test_spawn_seeds_are_deterministic_distinct_and_prefix_stable():
    a = config.spawn_seeds(0, 8)
    assert a == config.spawn_seeds(0, 8)
    assert len(set(a)) == 8
    assert all(isinstance(s, int) and 0 <= s < 2**63 for s in a)
    assert config.spawn_seeds(0, 3) == a[:3]  # adding tasks keeps the old tasks' seeds
    assert set(config.spawn_seeds(1, 8)).isdisjoint(a)
    assert config.spawn_seeds(5, 0) == []
    # the seeds are those of numpy's SeedSequence.spawn
    child = np.random.SeedSequence(0).spawn(2)[1]
    assert a[1] == int(child.generate_state(1, dtype=np.uint64)[0]) >> 1
    # and give independent generators
    x = config.rng(a[0]).normal(size=1000)
    y = config.rng(a[1]).normal(size=1000)
    assert abs(np.corrcoef(x, y)[0, 1]) < 0.15


@pytest.mark.parametrize(
    "seed, n, exc",
    [
        (-1, 3, ValueError),
        (1.0, 3, TypeError),
        (True, 3, TypeError),
        (0, -2, ValueError),
        (0, 2.0, TypeError),
    ],
)
def test_spawn_seeds_rejects_bad_input(seed, n, exc):
    with pytest.raises(exc):
        config.spawn_seeds(seed, n)


def test_one_blas_thread_limits_and_restores_the_blas_pool():
    threadpoolctl = pytest.importorskip("threadpoolctl")
    before = [p["num_threads"] for p in threadpoolctl.threadpool_info() if p["user_api"] == "blas"]
    with config.one_blas_thread():
        inside = [
            p["num_threads"] for p in threadpoolctl.threadpool_info() if p["user_api"] == "blas"
        ]
        assert inside and all(n == 1 for n in inside)
    after = [p["num_threads"] for p in threadpoolctl.threadpool_info() if p["user_api"] == "blas"]
    assert after == before


# ---------------------------------------------------------------------------------------------
# sweep options from the environment (SEQBOOK_JOBS / SEQBOOK_SCHEDULER / SEQBOOK_CACHE)


def test_sweep_settings_reads_only_what_is_set(monkeypatch, tmp_path):
    for var in (config.JOBS_VAR, config.SCHEDULER_VAR, config.CACHE_VAR):
        monkeypatch.delenv(var, raising=False)
    assert config.sweep_settings() == {}
    monkeypatch.setenv(config.JOBS_VAR, " 4 ")
    monkeypatch.setenv(config.SCHEDULER_VAR, "tcp://10.0.0.1:8786")
    monkeypatch.setenv(config.CACHE_VAR, str(tmp_path / "runs"))
    assert config.sweep_settings() == {
        "jobs": 4,
        "scheduler": "tcp://10.0.0.1:8786",
        "cache_root": str(tmp_path / "runs"),
    }
    monkeypatch.setenv(config.JOBS_VAR, "-1")
    assert config.sweep_settings()["jobs"] == -1


@pytest.mark.parametrize("jobs", ["0", "-2", "two", "1.5"])
def test_sweep_settings_refuses_bad_jobs(monkeypatch, jobs):
    monkeypatch.setenv(config.JOBS_VAR, jobs)
    with pytest.raises(ValueError, match="SEQBOOK_JOBS=.*expected a number of workers"):
        config.sweep_settings()


def test_sweep_settings_refuses_a_cache_that_is_a_file(monkeypatch, tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    monkeypatch.setenv(config.CACHE_VAR, str(f))
    with pytest.raises(ValueError, match="SEQBOOK_CACHE=.*not a folder"):
        config.sweep_settings()


def test_experiments_run_takes_sweep_options_from_the_environment(monkeypatch, tmp_path):
    from seqbook import experiments as E

    seen = {}

    def fake_run(scale="book", seed=0, progress=True, *, jobs=1, scheduler=None, cache_dir=None):
        seen.update(scale=scale, jobs=jobs, scheduler=scheduler, cache_dir=cache_dir)
        return E.Result()

    module = E.get("araujo2002")
    assert E.sweeps("araujo2002") and not E.sweeps("logistic_lyapunov")
    monkeypatch.setattr(module, "run", fake_run)
    monkeypatch.setenv(config.JOBS_VAR, "3")
    monkeypatch.setenv(config.CACHE_VAR, str(tmp_path))
    monkeypatch.delenv(config.SCHEDULER_VAR, raising=False)
    E.run("araujo2002", "quick")
    assert seen == dict(scale="quick", jobs=3, scheduler=None,
                        cache_dir=str(tmp_path / "araujo2002"))  # fmt: skip
    E.run("araujo2002", "quick", jobs=1, cache_dir=None)  # given options win
    assert seen["jobs"] == 1 and seen["cache_dir"] is None
    E.run("araujo2002", "quick", default_jobs=2)  # a chapter's default: SEQBOOK_JOBS still wins
    assert seen["jobs"] == 3
    monkeypatch.delenv(config.JOBS_VAR)
    E.run("araujo2002", "quick", default_jobs=2)
    assert seen["jobs"] == 2 and seen["cache_dir"] == str(tmp_path / "araujo2002")
    E.run("araujo2002", "quick")
    assert seen["jobs"] == 1  # the experiment's own default
    with pytest.raises(ValueError, match="does not run a sweep.*default_jobs=2"):
        E.run("logistic_lyapunov", "quick", default_jobs=2)
    # an experiment that does not sweep is not handed the options
    calls = []
    lyap = E.get("logistic_lyapunov")
    monkeypatch.setattr(
        lyap, "run", lambda scale, seed, progress: calls.append(scale) or E.Result()
    )
    E.run("logistic_lyapunov", "quick")
    assert calls == ["quick"]
