"""The command line: ``python -m seqbook list`` and ``python -m seqbook reproduce NAME``.

``reproduce NAME [--scale quick|book|paper] [--seed N] [--json]`` runs
``seqbook.experiments.NAME.run(scale, seed)``. Without ``--json`` it prints the metrics and the
paper-vs-ours claims as text; with ``--json`` it prints exactly one JSON object on stdout::

    {"experiment": NAME, "scale": ..., "seed": ..., "seconds": ..., "metrics": {...}, "claims": [...]}

Progress bars go to stderr. Exit codes: 0 success, 2 usage error or unknown experiment.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from seqbook import config, experiments


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m seqbook",
        description="seqbook: run the book's reproduced experiments from the command line.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the experiments with one-line descriptions")
    rp = sub.add_parser("reproduce", help="run one experiment and print its metrics and claims")
    rp.add_argument("name", help="experiment name (see `list`)")
    rp.add_argument(
        "--scale",
        choices=config.SCALES,
        default=None,
        help="quick | book | paper (default: $SEQBOOK_SCALE or book)",
    )
    rp.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    rp.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    return p


def _describe(name: str) -> str:
    try:
        return getattr(experiments.get(name), "DESCRIPTION", "")
    except ImportError as exc:  # an experiment whose optional dependency is missing
        return f"(unavailable: {exc})"


def _cmd_list() -> int:
    width = max(len(n) for n in experiments.EXPERIMENTS)
    for name in experiments.EXPERIMENTS:
        print(f"{name.ljust(width)}  {_describe(name)}")
    return 0


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _cmd_reproduce(args) -> int:
    if args.name not in experiments.EXPERIMENTS:
        print(
            f"unknown experiment {args.name!r}; the experiments are:\n  "
            + "\n  ".join(experiments.EXPERIMENTS),
            file=sys.stderr,
        )
        return 2
    if args.seed < 0:
        print(f"--seed must be a non-negative integer, got {args.seed}", file=sys.stderr)
        return 2
    try:
        scale = args.scale or config.scale()
    except ValueError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    module = experiments.get(args.name)
    t0 = time.perf_counter()
    result = module.run(scale=scale, seed=args.seed, progress=True)
    seconds = time.perf_counter() - t0
    payload = {
        "experiment": args.name,
        "scale": scale,
        "seed": args.seed,
        "seconds": round(seconds, 3),
        **result.to_json_dict(),
    }
    if args.json:
        sys.stdout.write(json.dumps(payload, allow_nan=False) + "\n")
        return 0
    print(f"{args.name}  (scale {scale}, seed {args.seed}, {seconds:.1f} s)")
    print("\nmetrics")
    width = max((len(k) for k in result.metrics), default=0)
    for k, v in payload["metrics"].items():
        print(f"  {k.ljust(width)}  {_fmt(v)}")
    print("\nclaims (paper vs. ours)")
    print(result.claims_table())
    n_hold = sum(c["holds"] for c in result.claims)
    print(f"\n{n_hold} of {len(result.claims)} claims hold")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse exits 2 on usage errors, 0 on --help
        return int(exc.code or 0)
    if args.command == "list":
        return _cmd_list()
    return _cmd_reproduce(args)


if __name__ == "__main__":
    raise SystemExit(main())
