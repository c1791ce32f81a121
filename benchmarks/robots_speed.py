"""PUMA 560 speed: batched forward kinematics and inverse dynamics vs a per-configuration loop.

The peer is the same library function called once per configuration in a Python loop, measured
in the same process, so the ratio says what batching buys on this machine. Targets: forward
kinematics >= 1e5 configurations/s and inverse dynamics (RNE, with friction and motor inertia)
>= 1e4 configurations/s, batched.

Run: ``python benchmarks/robots_speed.py [--batch 10000] [--loop 500] [--repeats 5]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from seqbook.robots import puma560 as P


def _best_rate(fn, n_configs: int, repeats: int) -> float:
    """Configurations per second of the fastest of ``repeats`` runs of ``fn``."""
    fn()  # warm-up
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return n_configs / best


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=10000, help="configurations per batched call")
    ap.add_argument("--loop", type=int, default=500, help="configurations in the Python loop")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)

    rng = np.random.default_rng(0)
    lo, hi = P.QLIM[:, 0], P.QLIM[:, 1]
    q = lo + (hi - lo) * rng.random((args.batch, 6))
    qd, qdd = rng.normal(size=(2, args.batch, 6))
    m = args.loop

    cases = {
        "fkine": (lambda: P.fkine(q), lambda: [P.fkine(x) for x in q[:m]]),
        "jacobian": (lambda: P.jacobian(q), lambda: [P.jacobian(x) for x in q[:m]]),
        "rne (inverse dynamics)": (
            lambda: P.rne(q, qd, qdd),
            lambda: [P.rne(a, b, c) for a, b, c in zip(q[:m], qd[:m], qdd[:m])],
        ),
        "gravload": (lambda: P.gravload(q), lambda: [P.gravload(x) for x in q[:m]]),
        "inertia M(q)": (lambda: P.inertia(q), lambda: [P.inertia(x) for x in q[:m]]),
    }
    targets = {"fkine": 1e5, "rne (inverse dynamics)": 1e4}
    rows = []
    for name, (batched, looped) in cases.items():
        rb = _best_rate(batched, args.batch, args.repeats)
        rl = _best_rate(looped, m, args.repeats)
        rows.append({"function": name, "batched": rb, "loop": rl, "target": targets.get(name)})

    print(f"PUMA 560, batch of {args.batch} configurations vs a Python loop over {m}")
    print(
        f"{'function':<24} {'batched [conf/s]':>17} {'loop [conf/s]':>14} {'ratio':>7} {'target':>8}"
    )
    for r in rows:
        tgt = "" if r["target"] is None else f"{r['target']:.0e}"
        ok = "" if r["target"] is None else (" ok" if r["batched"] >= r["target"] else " MISSED")
        print(
            f"{r['function']:<24} {r['batched']:>17.3g} {r['loop']:>14.3g} "
            f"{r['batched'] / r['loop']:>7.1f} {tgt:>8}{ok}"
        )
    print()
    print(markdown(rows))
    return rows


def _e(x: float) -> str:
    """``4.6e5`` style."""
    mant, exp = f"{x:.1e}".split("e")
    return f"{mant}e{int(exp)}"


def markdown(rows: list[dict]) -> str:
    """The README table of ``rows``."""
    lines = [
        "| function | batched [conf/s] | per-config loop [conf/s] | ratio | target |",
        "|---|---:|---:|---:|---|",
    ]
    for r in rows:
        if r["target"] is None:
            mark = "–"
        else:
            mark = f"≥ {_e(r['target'])}, " + ("met" if r["batched"] >= r["target"] else "missed")
        lines.append(
            f"| {r['function']} | {_e(r['batched'])} | {_e(r['loop'])} | "
            f"{r['batched'] / r['loop']:.0f} | {mark} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
