"""The subcommands ``book`` and ``check-exercises`` of ``python -m seqbook``.

``book [--scale quick|book|paper] [--out DIR] [--cache-dir DIR] [--chapters NN ...]``
    executes the chapters (an unchanged chapter comes from the cache) and writes the HTML book;
    exit 0 when every chapter ran without an error, 1 when a cell raised (the book is still
    written, the page shows the traceback), 2 on a usage error.
``check-exercises NOTEBOOK.ipynb [--scale quick|book|paper] [--json]``
    runs a student's notebook and prints, per exercise, passed / failed / not attempted with
    the check's message (see :mod:`seqbook.autograde` for the exit codes).
"""

from __future__ import annotations

import json
import sys

from seqbook import config

COMMANDS = ("book", "check-exercises")


def add_subcommands(sub) -> None:
    """Register ``book`` and ``check-exercises`` on an argparse subparsers object."""
    bp = sub.add_parser(
        "book", help="execute the chapters and build the static HTML book (reads offline)"
    )
    bp.add_argument(
        "--scale",
        choices=config.SCALES,
        default=None,
        help="quick | book | paper (default: $SEQBOOK_SCALE or book)",
    )
    bp.add_argument(
        "--out",
        default="build/book",
        metavar="DIR",
        help="output folder (default build/book); open DIR/index.html",
    )
    bp.add_argument(
        "--cache-dir",
        default=None,
        metavar="DIR",
        help="execution cache (default ~/.cache/seqbook/book)",
    )
    bp.add_argument(
        "--chapters",
        nargs="+",
        default=None,
        metavar="NN",
        help="build only these chapters (numbers like 03, or file stems)",
    )
    bp.add_argument(
        "--chapters-dir",
        default=None,
        metavar="DIR",
        help="folder of the chapter notebooks (default: the source tree's chapters/)",
    )
    bp.add_argument(
        "--timeout",
        type=int,
        default=3600,
        metavar="S",
        help="seconds one cell may run (default 3600)",
    )

    cp = sub.add_parser("check-exercises", help="run a student's notebook and grade its exercises")
    cp.add_argument("notebook", help="the student's .ipynb")
    cp.add_argument(
        "--scale",
        choices=config.SCALES,
        default=None,
        help="quick | book | paper (default: $SEQBOOK_SCALE or book)",
    )
    cp.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    cp.add_argument(
        "--timeout",
        type=int,
        default=1800,
        metavar="S",
        help="seconds one cell may run (default 1800)",
    )


def _scale(args) -> str:
    return args.scale or config.scale()


def run(args) -> int:
    """Run the parsed ``book`` or ``check-exercises`` command; returns the exit code."""
    try:
        scale = _scale(args)
    except ValueError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    if args.command == "book":
        return _cmd_book(args, scale)
    return _cmd_check(args, scale)


def _cmd_book(args, scale: str) -> int:
    from seqbook import book

    if args.timeout <= 0:
        print(
            f"--timeout must be a positive number of seconds, got {args.timeout}", file=sys.stderr
        )
        return 2
    try:
        report = book.build(
            args.out,
            scale=scale,
            chapters_dir=args.chapters_dir,
            cache_dir=args.cache_dir,
            only=args.chapters,
            timeout=args.timeout,
        )
    except ValueError as exc:
        print(str(exc), file=sys.stderr)
        return 2
    for c in report.chapters:
        how = "cached" if c["cached"] else f"ran {c['seconds']:.0f} s"
        flag = "" if not c["errors"] else f"  — {len(c['errors'])} cell(s) raised"
        print(f"{c['stem']}: {how}{flag}")
    print(f"open {(report.out / 'index.html').resolve().as_uri()}")
    return 0 if report.ok else 1


def _cmd_check(args, scale: str) -> int:
    from seqbook import autograde

    try:
        report = autograde.grade(args.notebook, scale=scale, timeout=args.timeout)
    except (ValueError, TypeError) as exc:
        print(str(exc), file=sys.stderr)
        return 2
    if args.json:
        sys.stdout.write(json.dumps(report.to_json_dict(), allow_nan=False) + "\n")
    else:
        print(report.text())
    return report.exit_code
