"""Speed of the subnetwork MLE at the paper's protocol (Tani 2014, appendix).

100 random initial states x 100 000 closed-loop steps of a 60-unit two-timescale network
(30 slow units, tau = 100; 30 fast units, tau = 20, the sizes of Tani 2014 §III-D), one
renormalised perturbed copy per sample, separation measured on the slow subnetwork. The
reference and perturbed trajectories are stacked into one (200, 60) batch, so every step is one
matmul; the separation is renormalised every 10 steps. Target: <= 15 s on a 2-core machine.

Run: ``python benchmarks/mle_speed.py [--steps 100000] [--samples 100]``.
"""

from __future__ import annotations

import argparse
import os
import time

# one BLAS thread: a (200, 60) x (60, 60) product is too small to gain from threads, and spinning
# threads cost more than they give on a busy 2-core machine
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from seqbook.dynamics import network_mle  # noqa: E402
from seqbook.dynamics.systems import slow_fast_network  # noqa: E402

TARGET_S = 15.0


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=100_000)
    ap.add_argument("--samples", type=int, default=100)
    ap.add_argument("--renorm-every", type=int, default=10)
    args = ap.parse_args(argv)
    cl = slow_fast_network(30, 30, tau_slow=100.0, tau_fast=20.0, rng=np.random.default_rng(0))
    network_mle(cl, "slow", steps=200, n_samples=args.samples)
    print(
        f"{args.samples} samples x {args.steps} steps, {cl.n} units, renorm every "
        f"{args.renorm_every}"
    )
    print(
        f"{'method':<12} {'subnet':<6} {'seconds':>8} {'us/step':>8} {'mean MLE':>10} {'% > 0':>6}"
    )
    rows = []
    x = cl.sample_state(2 * args.samples, np.random.default_rng(2))
    t0 = time.perf_counter()
    for _ in range(args.steps):
        x = cl.step(x)
    sec = time.perf_counter() - t0
    print(f"{'bare loop':<12} {'-':<6} {sec:8.2f} {1e6 * sec / args.steps:8.1f}")
    rows.append({"run": "bare closed loop, no MLE (the floor)", "seconds": sec})
    for method in ("projection", "conditional"):
        for sub in ("slow", "fast"):
            t0 = time.perf_counter()
            r = network_mle(
                cl,
                sub,
                method=method,
                steps=args.steps,
                n_samples=args.samples,
                renorm_every=args.renorm_every,
                rng=np.random.default_rng(1),
            )
            sec = time.perf_counter() - t0
            print(
                f"{method:<12} {sub:<6} {sec:8.2f} {1e6 * sec / args.steps:8.1f} "
                f"{r.mean:+10.6f} {100 * r.fraction_positive:6.0f}"
            )
            rows.append(
                {
                    "run": f"{method} reading, {sub} subnetwork",
                    "seconds": sec,
                    "mle": r.mean,
                    "positive": 100 * r.fraction_positive,
                }
            )
    print()
    print(markdown(rows))
    return rows


def markdown(rows: list[dict]) -> str:
    """The README table of ``rows``."""
    lines = [
        "| run | seconds | mean MLE | % > 0 | target ≤ 15 s |",
        "|---|---:|---:|---:|---|",
    ]
    for r in rows:
        mle = f"{r['mle']:+.6f}".replace("-", "−") if "mle" in r else "–"
        pos = f"{r['positive']:.0f}" if "positive" in r else "–"
        mark = ("met" if r["seconds"] <= TARGET_S else "missed") if "mle" in r else "–"
        lines.append(f"| {r['run']} | {r['seconds']:.1f} | {mle} | {pos} | {mark} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
