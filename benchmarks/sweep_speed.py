"""How a sweep scales: seqbook.parallel.sweep with 1 and 2 loky workers and through a LocalCluster.

The task is what a paper-scale protocol repeats: one seeded run of a leaky-tanh network (64 units,
a batch of 16, ``--steps`` Euler steps in one Python loop, numpy per step), about 1 s on a quiet
core. ``--tasks`` tasks (default 8) with seeds from ``seqbook.config.spawn_seeds``:

- ``1 job``: the plain loop in this process;
- ``2 loky jobs``: two local worker processes (joblib's default backend);
- ``LocalCluster, 2 workers``: a ``dask.distributed.LocalCluster`` on 127.0.0.1 (2 worker processes,
  1 thread each) through joblib's Dask backend; its start-up is timed apart;
- ``resume, all cached``: the 2-job sweep again over a full cache (the cost of a resume).

Every configuration must return bit-identical results (checked). Target: 2 workers at least 1.7×
the speed of 1 (the ideal is 2× on 2 free cores), through loky and through the cluster.

Run: ``python benchmarks/sweep_speed.py [--tasks 8] [--steps 25000]``
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from seqbook import config  # noqa: E402
from seqbook.parallel import sweep  # noqa: E402

TARGET = 1.7


def leaky_run(seed: int, steps: int) -> dict:
    """One seeded run: 64 leaky-tanh units, batch 16, ``steps`` Euler steps (τ = 4)."""
    r = config.rng(seed)
    W = r.normal(scale=1.5 / 8.0, size=(64, 64))
    x = r.normal(size=(16, 64))
    acc = np.zeros(64)
    for _ in range(steps):
        x += 0.25 * (np.tanh(x @ W) - x)
        acc += x[0]
    return {"final": x, "mean_unit0": acc / steps}


def _same(a: list, b: list) -> bool:
    return all(
        np.array_equal(x["final"], y["final"]) and np.array_equal(x["mean_unit0"], y["mean_unit0"])
        for x, y in zip(a, b)
    )


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", type=int, default=8)
    ap.add_argument("--steps", type=int, default=25000)
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args(argv)
    tasks = [{"seed": s, "steps": args.steps} for s in config.spawn_seeds(0, args.tasks)]
    rows = []

    t0 = time.perf_counter()
    ref = sweep(leaky_run, tasks)
    t1 = time.perf_counter() - t0
    rows.append({"config": "1 job (this process)", "seconds": t1, "speedup": 1.0, "same": True})

    sweep(leaky_run, tasks[:2], n_jobs=2)  # start the loky workers (they are reused)
    t0 = time.perf_counter()
    out = sweep(leaky_run, tasks, n_jobs=2)
    t2 = time.perf_counter() - t0
    rows.append(
        {
            "config": "2 loky jobs",
            "seconds": t2,
            "speedup": t1 / t2,
            "same": _same(ref, out),
            "target": TARGET,
        }
    )

    with tempfile.TemporaryDirectory() as cache:
        sweep(leaky_run, tasks, n_jobs=2, cache_dir=cache)
        t0 = time.perf_counter()
        out = sweep(leaky_run, tasks, n_jobs=2, cache_dir=cache)
        tr = time.perf_counter() - t0
    rows.append(
        {
            "config": "resume, all tasks cached",
            "seconds": tr,
            "speedup": t1 / tr,
            "same": _same(ref, out),
        }
    )

    if not args.no_dask:
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            print("dask.distributed not importable: no LocalCluster row")
        else:
            t0 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                cluster = LocalCluster(
                    n_workers=2,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    dashboard_address=None,
                    scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                )
                client = Client(cluster)
            start = time.perf_counter() - t0
            try:
                sweep(leaky_run, tasks[:2], scheduler=client)  # warm the workers
                t0 = time.perf_counter()
                out = sweep(leaky_run, tasks, scheduler=client)
                td = time.perf_counter() - t0
            finally:
                client.close()
                cluster.close()
            rows.append(
                {
                    "config": f"LocalCluster, 2 workers × 1 thread (start-up {start:.1f} s apart)",
                    "seconds": td,
                    "speedup": t1 / td,
                    "same": _same(ref, out),
                    "target": TARGET,
                }
            )
    print(f"{args.tasks} tasks of {args.steps} steps; {os.cpu_count()} CPUs")
    print(markdown(rows))
    return rows


def markdown(rows: list[dict]) -> str:
    """The README table of ``rows``."""
    lines = [
        "| configuration | seconds | speed vs 1 job | results identical | target |",
        "|---|---:|---:|---|---|",
    ]
    for r in rows:
        tgt = r.get("target")
        if tgt is None:
            mark = "–"
        else:
            mark = f"≥ {tgt}×, " + ("met" if r["speedup"] >= tgt else "missed")
        lines.append(
            f"| {r['config']} | {r['seconds']:.2f} | {r['speedup']:.2f}× | "
            f"{'yes' if r['same'] else 'NO'} | {mark} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
