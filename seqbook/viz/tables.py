"""Tables for notebooks: the "paper vs. ours" table of an experiment's claims.

Values are shown as numbers: floats with four significant digits, lists and dicts of numbers
as bracketed numbers (never as quoted strings), booleans as yes / no.
"""

from __future__ import annotations

import html
import math
from numbers import Integral, Real

import numpy as np


def _fmt(v) -> str:
    """A cell's text: numbers formatted, containers recursively, strings as they are."""
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, Integral):
        return str(int(v))
    if isinstance(v, Real):
        f = float(v)
        if math.isnan(f):
            return "nan"
        if f != 0 and (abs(f) < 1e-3 or abs(f) >= 1e5):
            return f"{f:.3e}"
        return f"{f:.4g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_fmt(x)}" for k, x in v.items()) + "}"
    if v is None:
        return "—"
    return str(v)


class Table:
    """A small table that renders as HTML in a notebook and as aligned text elsewhere."""

    def __init__(self, header: list[str], rows: list[list]):
        self.header = list(header)
        self.rows = [[_fmt(c) for c in r] for r in rows]
        for r in self.rows:
            if len(r) != len(self.header):
                raise ValueError(f"a row has {len(r)} cells, the header {len(self.header)}")

    def _repr_html_(self) -> str:
        head = "".join(f"<th style='text-align:left'>{html.escape(h)}</th>" for h in self.header)
        body = "".join(
            "<tr>"
            + "".join(f"<td style='text-align:left'>{html.escape(c)}</td>" for c in r)
            + "</tr>"
            for r in self.rows
        )
        return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"

    def __str__(self) -> str:
        cols = [self.header] + self.rows
        widths = [max(len(r[i]) for r in cols) for i in range(len(self.header))]
        lines = ["  ".join(h.ljust(w) for h, w in zip(self.header, widths))]
        lines.append("  ".join("-" * w for w in widths))
        lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths)) for r in self.rows]
        return "\n".join(lines)

    __repr__ = __str__


#: the claims table's columns
CLAIM_COLUMNS = ("id", "claim", "paper", "ours", "holds", "source", "criterion")


def claims_table(claims: list[dict]) -> Table:
    """The table of ``Result.claims``: id, claim, paper, ours, holds (✓ / ✗), source, criterion.

    A claim without ``id``, ``source`` or ``criterion`` shows "—" there.
    """
    rows = []
    for c in claims:
        for k in ("claim", "paper", "ours", "holds"):
            if k not in c:
                raise ValueError(f"a claim needs the key {k!r}; got keys {sorted(c)}")
        rows.append(
            [
                c.get("id"),
                c["claim"],
                c["paper"],
                c["ours"],
                "✓" if c["holds"] else "✗",
                c.get("source"),
                c.get("criterion"),
            ]
        )
    return Table(list(CLAIM_COLUMNS), rows)
