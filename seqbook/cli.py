"""The command line: ``python -m seqbook list`` and ``python -m seqbook reproduce NAME``.

``reproduce NAME [--scale quick|book|paper] [--seed N] [--json]`` runs
``seqbook.experiments.NAME.run(scale, seed)``. Without ``--json`` it prints the metrics and the
paper-vs-ours claims as text; with ``--json`` it prints exactly one JSON object on stdout::

    {"experiment": NAME, "scale": ..., "seed": ..., "seconds": ..., "metrics": {...}, "claims": [...]}

An experiment that sweeps many independent runs (its ``run`` takes ``jobs``, ``scheduler`` and
``cache_dir``, see :mod:`seqbook.parallel`) also accepts

``--jobs N``
    run the sweep's tasks on ``N`` local worker processes (``-1``: one per core; default 1);
``--scheduler ADDRESS``
    run them on the Dask cluster whose scheduler listens at ``ADDRESS`` (``tcp://host:8786``), or
    on a new local one bound to 127.0.0.1 with ``--scheduler local`` (``--jobs`` workers);
``--cache DIR``
    write each finished task's result to ``DIR`` as it completes; the same command run again
    (after Ctrl-C, a killed worker, a reboot) loads them and computes only the rest.

Giving one of these to an experiment that does not sweep is a usage error.

Progress bars (over the sweep's tasks) go to stderr. Exit codes: 0 success, 1 the run failed
(a task raised, or the sweep was interrupted: rerun with the same ``--cache`` to resume),
2 usage error or unknown experiment, 130 interrupted by Ctrl-C.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from seqbook import config, experiments
from seqbook.book import commands as book_commands
from seqbook.parallel import SweepError, SweepInterrupted


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m seqbook",
        description="seqbook: run the book's reproduced experiments from the command line.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the experiments with one-line descriptions")
    book_commands.add_subcommands(sub)  # book, check-exercises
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
    rp.add_argument(
        "--jobs",
        type=int,
        default=None,
        metavar="N",
        help="sweeping experiments: N local worker processes (-1: one per core; default 1)",
    )
    rp.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="sweeping experiments: a Dask scheduler address (tcp://host:8786), or 'local'",
    )
    rp.add_argument(
        "--cache",
        default=None,
        metavar="DIR",
        help="sweeping experiments: keep finished tasks in DIR; rerunning resumes",
    )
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


#: the CLI flag of each of :data:`seqbook.experiments.SWEEP_OPTIONS`
_SWEEP_FLAGS = {"jobs": "--jobs", "scheduler": "--scheduler", "cache_dir": "--cache"}


def _sweep_kwargs(args) -> dict:
    """``jobs``/``scheduler``/``cache_dir`` for ``module.run``; ``ValueError`` on a misuse."""
    given = {
        "jobs": args.jobs,
        "scheduler": args.scheduler,
        "cache_dir": args.cache,
    }
    given = {k: v for k, v in given.items() if v is not None}
    if not given:
        return {}
    if not experiments.sweeps(args.name):
        flags = ", ".join(_SWEEP_FLAGS[k] for k in given)
        raise ValueError(
            f"{args.name} does not run a sweep (its run() takes no jobs/scheduler/cache_dir), "
            f"so {flags} would do nothing; drop {flags}"
        )
    jobs = given.get("jobs")
    if jobs is not None and jobs < 1 and jobs != -1:
        raise ValueError(f"--jobs must be >= 1, or -1 for one per core, got {jobs}")
    if "scheduler" in given and not given["scheduler"].strip():
        raise ValueError("--scheduler needs an address such as tcp://127.0.0.1:8786, or 'local'")
    cache = given.get("cache_dir")
    if cache is not None and Path(cache).exists() and not Path(cache).is_dir():
        raise ValueError(f"--cache {cache}: exists and is not a folder")
    return given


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
    try:
        sweep_kwargs = _sweep_kwargs(args)
    except ValueError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    try:
        result = module.run(scale=scale, seed=args.seed, progress=True, **sweep_kwargs)
    except ConnectionError as exc:
        print(f"{args.name}: {exc}", file=sys.stderr)
        return 1
    except (SweepError, SweepInterrupted) as exc:
        print(f"{args.name}: {exc}", file=sys.stderr)
        if "cache_dir" in sweep_kwargs:
            print(
                f"finished tasks are kept in {sweep_kwargs['cache_dir']}; run the same command "
                f"again to compute only the rest",
                file=sys.stderr,
            )
        return 1
    except KeyboardInterrupt:
        hint = (
            "; run the same command again to resume"
            if "cache_dir" in sweep_kwargs
            else " (with --cache DIR a rerun resumes)"
            if experiments.sweeps(args.name)
            else ""
        )
        print(f"{args.name}: interrupted{hint}", file=sys.stderr)
        return 130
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
    if args.command in book_commands.COMMANDS:
        return book_commands.run(args)
    return _cmd_reproduce(args)


if __name__ == "__main__":
    raise SystemExit(main())
