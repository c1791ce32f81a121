"""The static HTML book: execute the chapters at a scale and render them with one navigation.

``python -m seqbook book [--scale quick|book|paper] [--out DIR]`` (see :func:`build`).

Why an nbconvert build (and not Sphinx + MyST-NB or Jupyter Book)
-----------------------------------------------------------------
The book is nothing but notebooks, and JupyterLab is already what a reader installs:
``nbclient`` (execution) and ``nbconvert`` (its JupyterLab HTML template) come with it, so the
build adds one package, ``jupyter-server-mathjax``, which ships MathJax 2.7 on PyPI. A page looks
exactly like the notebook in JupyterLab — figures, HTML animations and the meshcat scenes'
self-contained ``<iframe srcdoc>`` pages are passed through untouched. Sphinx + MyST-NB would add
a documentation tool chain (Sphinx, a theme, MyST parsers, jupyter-cache) whose defaults load
MathJax and fonts from the web, and Jupyter Book 2 builds with a Node.js tool that downloads its
theme at build time, which an offline machine cannot do. What the build needs beyond nbconvert is
small and lives here: the table of contents (:mod:`.toc`), the execution cache
(:mod:`.execute`), the page shell with previous/next links and the offline MathJax
(:mod:`.render`), and a headless-Chromium check of the result (:mod:`.browser`).

The result is a folder of plain files (``index.html``, ``NN_name.html``, ``_static/``) that
reads from ``file://`` and from any local web server with the network off; ``build.json``
records, per chapter, the seconds it ran at the scale, whether it came from the cache, and any
cell that raised.
"""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from seqbook import config
from seqbook.book import execute, render, toc

BOOK_TITLE = "seqbook"
BOOK_SUBTITLE = "Neural models of temporal sequence learning for robots"


def default_chapters_dir() -> Path:
    """``chapters/`` of the source tree this library was installed from, else of the cwd."""
    repo = Path(__file__).resolve().parents[2] / "chapters"
    return repo if repo.is_dir() else Path.cwd() / "chapters"


def default_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/seqbook/book`` (``~/.cache/seqbook/book``)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "seqbook" / "book"


@dataclass
class BuildReport:
    """What :func:`build` did: the output folder and one entry per chapter."""

    out: Path
    scale: str
    chapters: list[dict] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(not c["errors"] for c in self.chapters)

    @property
    def executed(self) -> list[str]:
        """Stems of the chapters that ran (not taken from the cache)."""
        return [c["stem"] for c in self.chapters if not c["cached"]]


def _select(chapters: list[toc.Chapter], only) -> list[toc.Chapter]:
    if only is None:
        return chapters
    wanted = set()
    for item in only:
        s = str(item)
        wanted.add(f"{int(s):02d}" if s.isdigit() else s)
    chosen = [c for c in chapters if f"{c.number:02d}" in wanted or c.stem in wanted]
    found = {f"{c.number:02d}" for c in chosen} | {c.stem for c in chosen}
    missing = sorted(wanted - found)
    if missing:
        raise ValueError(
            f"no chapter {', '.join(missing)}; the landed chapters are: "
            + ", ".join(c.stem for c in chapters)
        )
    return chosen


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def build(
    out,
    *,
    scale: str = "book",
    chapters_dir=None,
    cache_dir=None,
    only=None,
    timeout: int = 3600,
    log=_stderr,
) -> BuildReport:
    """Execute the chapters at ``scale`` (reusing the cache) and write the HTML book to ``out``.

    Parameters
    ----------
    out : path-like
        Output folder (created); ``out/index.html`` is the first page.
    scale : {"quick", "book", "paper"}
    chapters_dir : path-like, optional
        Folder of ``NN_name.ipynb`` chapters (default: the source tree's ``chapters/``).
    cache_dir : path-like, optional
        Execution cache (default :func:`default_cache_dir`).
    only : iterable of str or int, optional
        Build these chapters only (numbers like ``"03"`` or stems); default: every landed chapter.
    timeout : int
        Seconds one cell may run.
    log : callable or None
        Receives one progress line per step (default: stderr).

    Returns
    -------
    BuildReport
        ``.ok`` is False when a cell of some chapter raised (its page shows the traceback).
    """
    config.check_scale(scale)
    out = Path(out)
    chapters_dir = Path(chapters_dir) if chapters_dir is not None else default_chapters_dir()
    cache_dir = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    chapters = _select(toc.landed(chapters_dir), only)
    if not chapters:
        raise ValueError(f"no chapter notebooks NN_name.ipynb in {str(chapters_dir)!r}")
    log = log or (lambda line: None)
    out.mkdir(parents=True, exist_ok=True)
    render.write_static(out)

    report = BuildReport(out, scale)
    executed = []
    for ch in chapters:
        executed.append(
            execute.execute(ch.path, scale=scale, cache_dir=cache_dir, timeout=timeout, log=log)
        )

    entries = [(c.number, c.title, c.html_name) for c in chapters]
    stamp = time.strftime("%Y-%m-%d", time.gmtime())
    for i, (ch, ex) in enumerate(zip(chapters, executed)):
        prev = (
            (f"{chapters[i - 1].number:02d} {chapters[i - 1].title}", chapters[i - 1].html_name)
            if i > 0
            else ("Contents", "index.html")
        )
        nxt = (
            (f"{chapters[i + 1].number:02d} {chapters[i + 1].title}", chapters[i + 1].html_name)
            if i + 1 < len(chapters)
            else None
        )
        banner = (
            f'<div class="seqbook-banner">Chapter {ch.number:02d} · executed at scale '
            f"<b>{scale}</b> (its cells ran {ex.seconds:.0f} s) · built {stamp} · the notebook: "
            f"<code>chapters/{ch.path.name}</code></div>"
        )
        if ex.errors:
            cells = ", ".join(f"cell {e['cell']} ({e['ename']})" for e in ex.errors)
            banner += f'<div class="seqbook-banner error">A cell raised: {cells}.</div>'
        page = render.chapter_html(
            ex.nb,
            sidebar_html=render.sidebar(entries, ch.html_name, BOOK_TITLE),
            navbar_html=render.prevnext(prev, nxt),
            banner_html=banner,
            title=f"{ch.number:02d} {ch.title} · {BOOK_TITLE}",
        )
        (out / ch.html_name).write_text(page, encoding="utf-8")
        report.chapters.append(
            {
                "stem": ch.stem,
                "number": ch.number,
                "title": ch.title,
                "html": ch.html_name,
                "seconds": round(ex.seconds, 2),
                "cached": ex.cached,
                "errors": ex.errors,
            }
        )

    n_plan = len(toc.PLAN)
    n_landed = sum(c.planned for c in toc.landed(chapters_dir))
    index = render.INDEX_TEMPLATE.render(
        title=BOOK_TITLE,
        subtitle=BOOK_SUBTITLE,
        scale=scale,
        sidebar=render.sidebar(entries, "index.html", BOOK_TITLE),
        navbar=render.prevnext(
            None, (f"{chapters[0].number:02d} {chapters[0].title}", chapters[0].html_name)
        ),
        chapters=[
            {
                "number": f"{c.number:02d}",
                "title": c.title,
                "href": c.html_name,
                "papers": c.papers,
                "ran": f"{r['seconds'] / 60:.1f} min",
            }
            for c, r in zip(chapters, report.chapters)
        ],
        landed_note=f"{n_landed} of the {n_plan} planned chapters have landed; the others appear "
        "here as soon as their notebooks are in chapters/.",
    )
    # the sidebar and navigation are trusted HTML built above
    (out / "index.html").write_text(index, encoding="utf-8")
    (out / "build.json").write_text(
        json.dumps({"scale": scale, "built": stamp, "chapters": report.chapters}, indent=1)
    )
    log(f"book: {out / 'index.html'} ({len(chapters)} chapters, scale {scale})")
    return report


__all__ = ["build", "BuildReport", "default_cache_dir", "default_chapters_dir", "toc"]
