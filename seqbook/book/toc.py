"""The book's table of contents: the chapter plan and the chapters that have landed.

The plan mirrors the project's chapter table (``BOOK.md`` of the design notes); it is kept here
as data so that a fresh clone builds without the design folder, and :func:`parse_plan` reads the
table itself so that a test can hold the two together. A chapter file ``chapters/NN_name.ipynb``
that is not in the plan still appears in the book, in the order of its number.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import nbformat


@dataclass(frozen=True)
class Planned:
    """One row of the chapter plan."""

    number: int
    file: str
    title: str
    papers: str


PLAN: tuple[Planned, ...] = (
    Planned(0, "00_preface.ipynb", "Preface and how to use this book", "—"),
    Planned(
        1,
        "01_sequences_and_context.ipynb",
        "Sequences, ambiguity and context",
        "Araújo & Barreto 2002 §II",
    ),
    Planned(
        2,
        "02_self_organizing_sequence_memory.ipynb",
        "A self-organising sequence memory for a robot arm",
        "Araújo & Barreto 2002",
    ),
    Planned(
        3,
        "03_bptt_from_scratch.ipynb",
        "Recurrent networks and BPTT from scratch",
        "Tani 2008 §3.1, Tani 2014 Eq. 6-8",
    ),
    Planned(
        4,
        "04_attractors_bifurcations_chaos.ipynb",
        "Attractors, bifurcations and chaos",
        "Tani 2008 §6.1, Tani 2014 appendix",
    ),
    Planned(
        5, "05_goals_in_the_initial_state.ipynb", "Goals in the initial state", "Tani 2008 exp. 1"
    ),
    Planned(
        6,
        "06_experts_and_gates.ipynb",
        "Behaviour primitives from competing experts",
        "Tani 2008 exp. 2",
    ),
    Planned(
        7,
        "07_evolving_a_hierarchy.ipynb",
        "Evolving a hierarchy",
        "Tani 2008 exp. 3 (Paine & Tani 2005)",
    ),
    Planned(
        8,
        "08_intentions_as_parametric_bias.ipynb",
        "Intentions as parametric bias",
        "Tani 2014 §II-A, III-A",
    ),
    Planned(9, "09_words_and_actions.ipynb", "Binding words and actions", "Tani 2014 §III-B"),
    Planned(
        10,
        "10_multiple_timescales.ipynb",
        "Functional hierarchy from multiple timescales",
        "Tani 2014 §II-B, III-C",
    ),
    Planned(
        11, "11_chaos_and_spontaneity.ipynb", "Spontaneity from chaos", "Tani 2014 §III-D, appendix"
    ),
    Planned(
        12,
        "12_gated_networks_for_actions.ipynb",
        "A repertoire of actions from gated networks",
        "Droniou et al. 2014",
    ),
    Planned(13, "13_models_side_by_side.ipynb", "The models side by side", "all"),
)

_ROW = re.compile(r"^\|\s*(\d\d)\s*\|\s*`([^`]+)`\s*\|\s*([^|]+?)\s*\|\s*([^|]+?)\s*\|")
_CHAPTER_FILE = re.compile(r"^(\d\d)_[A-Za-z0-9_]+\.ipynb$")


def parse_plan(markdown: str) -> tuple[Planned, ...]:
    """The chapter rows of a markdown table ``| NN | `file` | title | papers | ... |``."""
    if not isinstance(markdown, str):
        raise TypeError(f"expected the plan as markdown text, got {type(markdown).__name__}")
    rows = []
    for line in markdown.splitlines():
        m = _ROW.match(line.strip())
        if m:
            rows.append(Planned(int(m[1]), m[2], m[3], m[4]))
    if not rows:
        raise ValueError(
            "no chapter rows like '| 00 | `00_preface.ipynb` | title | papers |' found"
        )
    return tuple(rows)


@dataclass(frozen=True)
class Chapter:
    """A chapter that has landed: its notebook, its number, title and the papers it follows."""

    number: int
    path: Path
    title: str
    papers: str
    planned: bool

    @property
    def stem(self) -> str:
        return self.path.stem

    @property
    def html_name(self) -> str:
        return self.path.stem + ".html"


def notebook_title(nb) -> str | None:
    """The text of the first level-1 heading of the notebook's first markdown cells."""
    for cell in nb.cells:
        if cell.cell_type != "markdown":
            continue
        for line in cell.source.splitlines():
            if line.startswith("# "):
                return line[2:].strip()
    return None


def landed(chapters_dir, plan: tuple[Planned, ...] = PLAN) -> list[Chapter]:
    """The chapters found in ``chapters_dir`` (files ``NN_name.ipynb``), in the order of their number.

    A chapter of the plan keeps the plan's title and papers; any other chapter takes the title of
    its first ``# heading``.
    """
    chapters_dir = Path(chapters_dir)
    if not chapters_dir.is_dir():
        raise ValueError(f"expected a folder of chapter notebooks, got {str(chapters_dir)!r}")
    by_file = {p.file: p for p in plan}
    out = []
    for path in sorted(chapters_dir.glob("[0-9][0-9]_*.ipynb")):
        m = _CHAPTER_FILE.match(path.name)
        if not m:
            continue
        p = by_file.get(path.name)
        if p is not None:
            out.append(Chapter(p.number, path, p.title, p.papers, True))
        else:
            nb = nbformat.read(path, as_version=4)
            title = notebook_title(nb) or path.stem[3:].replace("_", " ").capitalize()
            out.append(Chapter(int(m[1]), path, title, "", False))
    out.sort(key=lambda c: (c.number, c.path.name))
    return out
