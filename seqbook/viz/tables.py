"""Tables for notebooks: the "paper vs. ours" table of an experiment's claims."""

from __future__ import annotations

import html


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


class Table:
    """A small table that renders as HTML in a notebook and as aligned text elsewhere."""

    def __init__(self, header: list[str], rows: list[list]):
        self.header = list(header)
        self.rows = [[_fmt(c) for c in r] for r in rows]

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


def claims_table(claims: list[dict]) -> Table:
    """The table of ``Result.claims``: claim, paper, ours, holds (✓ / ✗)."""
    rows = [[c["claim"], c["paper"], c["ours"], "✓" if c["holds"] else "✗"] for c in claims]
    return Table(["claim", "paper", "ours", "holds"], rows)
