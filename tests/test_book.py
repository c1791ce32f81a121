"""The HTML book: table of contents, execution cache, pages that read offline, and a real browser.

The build of the real chapters (00 and 03 at the quick scale) is made once per test session.
The browser tests drive the system's headless Chromium; without it they are skipped with the
line that installs it.
"""

from __future__ import annotations

import functools
import html
import html.parser
import http.server
import json
import os
import re
import secrets
import shutil
import socket
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import nbformat
import pytest

from seqbook import book, cli
from seqbook.book import browser, render, toc
from seqbook.book.execute import cache_key

REPO = Path(__file__).resolve().parents[1]
CHAPTERS = REPO / "chapters"
BUILT = ("00", "03")  # the preface (meshcat scenes, a display equation) and BPTT (display maths)


# ------------------------------------------------------------------------------ helpers
def _notebook(path: Path, *cells) -> Path:
    """Write a notebook whose cells are ("md"|"code", source) pairs."""
    nb = nbformat.v4.new_notebook()
    for kind, src in cells:
        nb.cells.append(
            nbformat.v4.new_markdown_cell(src) if kind == "md" else nbformat.v4.new_code_cell(src)
        )
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, path)
    return path


@pytest.fixture
def fixed_library(monkeypatch):
    """Hold the library's digest still: seven engineers edit the tree while the tests run."""
    monkeypatch.setattr("seqbook.book.execute.library_digest", lambda: "a fixed library")


#: seconds a cell of the tests' tiny notebooks may take: they run in about a second, so a kernel
#: that stops answering (seen once in CI, in the widget test) fails the test instead of holding CI
#: for the build's default hour
TINY_TIMEOUT = 300


@pytest.fixture(scope="session")
def built(tmp_path_factory):
    """The book of chapters 00 and 03 at the quick scale (built once per session)."""
    root = tmp_path_factory.mktemp("book")
    lines: list[str] = []
    report = book.build(
        root / "html",
        scale="quick",
        chapters_dir=CHAPTERS,
        cache_dir=root / "cache",
        only=BUILT,
        log=lines.append,
    )
    return report, root


@pytest.fixture(scope="session")
def server(built):
    """The built book served on 127.0.0.1 (an ephemeral port) for the session."""
    report, _ = built
    handler = functools.partial(_QuietHandler, directory=str(report.out))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


# ------------------------------------------------------------------------------ contents
def _book_md() -> Path | None:
    for base in (REPO.parent / "shared", REPO / ".." / "shared"):
        p = base / "design" / "BOOK.md"
        if p.is_file():
            return p
    return None


def test_plan_follows_the_design_table():
    path = _book_md()
    if path is None:
        pytest.skip("the design notes (../shared/design/BOOK.md) are not beside this clone")
    assert toc.parse_plan(path.read_text(encoding="utf-8")) == toc.PLAN


def test_parse_plan_reads_rows_and_refuses_text_without_a_table():
    text = (
        "| # | file | chapter | papers | sees |\n|---|---|---|---|---|\n"
        "| 00 | `00_a.ipynb` | Alpha | — | x |\n| 07 | `07_b.ipynb` | Beta | P 2001 §2 | y |\n"
    )
    assert toc.parse_plan(text) == (
        toc.Planned(0, "00_a.ipynb", "Alpha", "—"),
        toc.Planned(7, "07_b.ipynb", "Beta", "P 2001 §2"),
    )
    with pytest.raises(ValueError, match="no chapter rows"):
        toc.parse_plan("no table here")
    with pytest.raises(TypeError, match="markdown text"):
        toc.parse_plan(None)


def test_every_landed_chapter_is_in_the_contents_in_order():
    found = toc.landed(CHAPTERS)
    files = sorted(p.name for p in CHAPTERS.glob("[0-9][0-9]_*.ipynb"))
    assert [c.path.name for c in found] == files
    assert [c.number for c in found] == sorted(c.number for c in found)
    plan = {p.file: p.title for p in toc.PLAN}
    for c in found:
        assert c.planned == (c.path.name in plan)
        if c.planned:
            assert c.title == plan[c.path.name]


def test_a_new_chapter_appears_by_itself(tmp_path):
    _notebook(tmp_path / "05_goals_in_the_initial_state.ipynb", ("md", "# anything"))
    _notebook(tmp_path / "14_an_unplanned_chapter.ipynb", ("md", "intro"), ("md", "# Robots dream"))
    _notebook(tmp_path / "00_preface.ipynb", ("md", "# Preface"))
    (tmp_path / "notes.ipynb").write_text("{}")  # not a chapter file name
    found = toc.landed(tmp_path)
    assert [(c.number, c.title, c.planned) for c in found] == [
        (0, "Preface and how to use this book", True),
        (5, "Goals in the initial state", True),
        (14, "Robots dream", False),
    ]
    with pytest.raises(ValueError, match="folder of chapter notebooks"):
        toc.landed(tmp_path / "missing")


# ------------------------------------------------------------------------------ cache
def test_cache_key_follows_code_and_scale_not_prose():
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("# T"), nbformat.v4.new_code_cell("x = 1")]
    k = cache_key(nb, "quick", "lib")
    nb.cells[0].source = "# T, reworded"
    assert cache_key(nb, "quick", "lib") == k
    assert cache_key(nb, "book", "lib") != k
    assert cache_key(nb, "quick", "lib2") != k
    nb.cells[1].source = "x = 2"
    assert cache_key(nb, "quick", "lib") != k
    with pytest.raises(ValueError, match="unknown scale"):
        cache_key(nb, "huge", "lib")


def test_an_unchanged_chapter_is_not_run_again(fixed_library, tmp_path):
    chapters = tmp_path / "chapters"
    chapters.mkdir()
    a = _notebook(
        chapters / "00_a.ipynb",
        ("md", "# A\n\nFirst words."),
        ("code", "import os\nprint('scale is', os.environ['SEQBOOK_SCALE'])"),
    )
    _notebook(chapters / "01_b.ipynb", ("md", "# B"), ("code", "print(6 * 7)"))
    kw = dict(scale="quick", chapters_dir=chapters, cache_dir=tmp_path / "cache", log=None,
              timeout=TINY_TIMEOUT)  # fmt: skip
    first = book.build(tmp_path / "out", **kw)
    assert first.ok and first.executed == ["00_a", "01_b"]
    page = (tmp_path / "out" / "00_a.html").read_text()
    assert "scale is quick" in page and "42" in (tmp_path / "out" / "01_b.html").read_text()

    again = book.build(tmp_path / "out", **kw)
    assert again.executed == []
    assert all(c["cached"] for c in again.chapters)

    nb = nbformat.read(a, as_version=4)  # prose only: still cached, the new words are shown
    nb.cells[0].source = "# A\n\nSecond words."
    nbformat.write(nb, a)
    prose = book.build(tmp_path / "out", **kw)
    assert prose.executed == []
    page = (tmp_path / "out" / "00_a.html").read_text()
    assert "Second words." in page and "First words." not in page and "scale is quick" in page

    nb.cells[1].source = "print('changed code')"  # code: this chapter runs again, the other not
    nbformat.write(nb, a)
    code = book.build(tmp_path / "out", **kw)
    assert code.executed == ["00_a"]
    assert "changed code" in (tmp_path / "out" / "00_a.html").read_text()


def test_a_chapter_that_raises_is_shown_and_not_cached(fixed_library, tmp_path):
    chapters = tmp_path / "chapters"
    chapters.mkdir()
    _notebook(
        chapters / "00_bad.ipynb",
        ("md", "# Bad"),
        ("code", "raise RuntimeError('deliberately broken')"),
        ("code", "print('after the error')"),
    )
    kw = dict(scale="quick", chapters_dir=chapters, cache_dir=tmp_path / "cache", log=None,
              timeout=TINY_TIMEOUT)  # fmt: skip
    report = book.build(tmp_path / "out", **kw)
    assert not report.ok
    assert report.chapters[0]["errors"][0]["ename"] == "RuntimeError"
    page = (tmp_path / "out" / "00_bad.html").read_text()
    assert "deliberately broken" in page and "A cell raised" in page and "after the error" in page
    assert book.build(tmp_path / "out", **kw).executed == ["00_bad"]  # not taken from the cache


def test_a_widget_shows_what_it_drew_at_its_starting_values(fixed_library, tmp_path):
    chapters = tmp_path / "chapters"
    chapters.mkdir()
    _notebook(
        chapters / "00_w.ipynb",
        ("md", "# W"),
        (
            "code",
            "import ipywidgets as widgets\n"
            "widgets.interact(lambda x: print('twice is', 2 * x), "
            "x=widgets.IntSlider(value=21, min=0, max=50))",
        ),
        ("code", "out = widgets.Output()\nwith out:\n    print('captured by an Output')\nout"),
    )
    report = book.build(
        tmp_path / "out",
        scale="quick",
        chapters_dir=chapters,
        cache_dir=tmp_path / "cache",
        log=None,
        timeout=TINY_TIMEOUT,
    )
    assert report.ok, report.chapters
    page = (tmp_path / "out" / "00_w.html").read_text()
    assert "twice is 42" in page and "captured by an Output" in page
    assert page.count('class="seqbook-widget-note"') == 2
    assert render.WIDGET_VIEW not in page


def test_static_widgets_follows_children_to_the_output():
    nb = nbformat.v4.new_notebook()
    view = {
        render.WIDGET_VIEW: {"model_id": "box", "version_major": 2, "version_minor": 0},
        "text/plain": "interactive(...)",
    }
    nb.cells = [
        nbformat.v4.new_code_cell(
            "w",
            outputs=[
                nbformat.v4.new_output("display_data", data=view),
                nbformat.v4.new_output("stream", name="stdout", text="after\n"),
            ],
        )
    ]
    shown = nbformat.v4.new_output("stream", name="stdout", text="drawn at the start\n")
    nb.metadata["widgets"] = {
        render.WIDGET_STATE: {
            "state": {
                "box": {
                    "model_name": "VBoxModel",
                    "state": {"children": ["IPY_MODEL_s", "IPY_MODEL_o"]},
                },
                "s": {"model_name": "IntSliderModel", "state": {"value": 3}},
                "o": {"model_name": "OutputModel", "state": {"outputs": [shown]}},
            }
        }
    }
    out = render.static_widgets(nb)
    texts = [o.get("text") or o["data"].get("text/html") for o in out.cells[0].outputs]
    assert texts == ["drawn at the start\n", render.WIDGET_NOTE, "after\n"]
    assert "widgets" not in out.metadata and "widgets" in nb.metadata  # the input is untouched


def test_build_refuses_bad_requests(tmp_path):
    with pytest.raises(ValueError, match="unknown scale"):
        book.build(tmp_path / "out", scale="huge", chapters_dir=CHAPTERS)
    with pytest.raises(ValueError, match="no chapter 99"):
        book.build(tmp_path / "out", scale="quick", chapters_dir=CHAPTERS, only=["99"])
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="no chapter notebooks"):
        book.build(tmp_path / "out", scale="quick", chapters_dir=tmp_path / "empty")


def test_cli_book(fixed_library, tmp_path, capsys):
    chapters = tmp_path / "chapters"
    chapters.mkdir()
    _notebook(chapters / "00_a.ipynb", ("md", "# A"), ("code", "print('hello')"))
    args = [
        "book",
        "--scale",
        "quick",
        "--out",
        str(tmp_path / "out"),
        "--chapters-dir",
        str(chapters),
        "--cache-dir",
        str(tmp_path / "cache"),
    ]
    assert cli.main(args) == 0
    out = capsys.readouterr().out
    assert "00_a: ran" in out and (tmp_path / "out" / "index.html").as_uri() in out
    assert cli.main(args) == 0
    assert "00_a: cached" in capsys.readouterr().out
    assert cli.main(args + ["--chapters", "07"]) == 2
    assert "no chapter 07" in capsys.readouterr().err
    assert cli.main(["book", "--scale", "huge"]) == 2
    _notebook(chapters / "01_b.ipynb", ("md", "# B"), ("code", "1 / 0"))
    assert cli.main(args) == 1
    assert "01_b: ran" in capsys.readouterr().out


# ------------------------------------------------------------------------------ the pages
_EXTERNAL = re.compile(
    r"<(?:script|link|img|iframe|source|video|audio)\b[^>]*?\b(?:src|href)\s*=\s*[\"']?"
    r"(?:https?:)?//",
    re.I,
)


def _pages(report):
    return {p.name: p.read_text(encoding="utf-8") for p in report.out.glob("*.html")}


class _Navs(html.parser.HTMLParser):
    """The links (attribute dicts) inside each <nav class=...> of a page, by class."""

    def __init__(self, page: str):
        super().__init__()
        self.links: dict[str, list[dict]] = {}
        self._in: str | None = None
        self.feed(page)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "nav":
            self._in = a.get("class", "")
            self.links.setdefault(self._in, [])
        elif tag == "a" and self._in is not None:
            self.links[self._in].append(a)

    def handle_endtag(self, tag):
        if tag == "nav":
            self._in = None


def test_the_book_has_contents_navigation_and_chapters(built):
    report, _ = built
    pages = _pages(report)
    names = [c["html"] for c in report.chapters]
    assert [c["stem"][:2] for c in report.chapters] == list(BUILT)
    assert set(pages) == {"index.html", *names}
    for name in ("index.html", *names):
        side = _Navs(pages[name]).links["seqbook-sidebar"]
        assert [a["href"] for a in side] == ["index.html", *names]
    for i, name in enumerate(names):
        nav = {a["rel"]: a["href"] for a in _Navs(pages[name]).links["seqbook-prevnext"]}
        expected = {"prev": names[i - 1] if i else "index.html"}
        if i + 1 < len(names):
            expected["next"] = names[i + 1]
        assert nav == expected
    for c in report.chapters:
        assert f'href="{c["html"]}">{html.escape(c["title"])}</a>' in pages["index.html"]
    meta = json.loads((report.out / "build.json").read_text())
    assert meta["scale"] == "quick" and [c["stem"] for c in meta["chapters"]] == [
        c["stem"] for c in report.chapters
    ]


def test_pages_load_nothing_from_the_web(built):
    report, _ = built
    for name, page in _pages(report).items():
        assert not _EXTERNAL.search(page), name
        # the meshcat scenes are whole pages inside srcdoc="..."
        for doc in re.findall(r'srcdoc="([^"]*)"', page):
            assert not _EXTERNAL.search(html.unescape(doc)), f"{name}: an iframe loads from the web"
        assert '<script src="_static/mathjax/MathJax.js?config=' in page or name == "index.html"
    assert (report.out / "_static" / "mathjax" / "MathJax.js").is_file()
    assert (
        report.out / "_static" / "mathjax" / "config" / "TeX-AMS-MML_HTMLorMML-full.js"
    ).is_file()


def test_pages_keep_figures_scenes_and_claims_tables(built):
    report, _ = built
    pages = _pages(report)
    chapter_pages = [pages[c["html"]] for c in report.chapters]
    assert all(re.search(r'<img[^>]*src="data:image/png;base64,', p) for p in chapter_pages)
    assert any(re.search(r"<iframe[^>]*srcdoc=", p) and "MeshCat" in p for p in chapter_pages)
    for p in chapter_pages:  # every built chapter shows a paper-vs-ours table
        heads = [
            re.findall(r"<th[^>]*>([^<]*)</th>", t)
            for t in re.findall(r"<table[^>]*>.*?</table>", p, re.S)
        ]
        assert any({"paper", "ours", "holds"} <= set(h) for h in heads)


def test_the_mathjax_shipped_with_the_package_is_complete():
    src = render.mathjax_source()
    for rel in (
        "MathJax.js",
        "config/TeX-AMS-MML_HTMLorMML-full.js",
        "jax/output/HTML-CSS/fonts/STIX-Web/fontdata.js",
        "extensions/TeX/AMSmath.js",
    ):
        assert (src / rel).is_file(), rel


# ------------------------------------------------------------------------------ a real browser
needs_chromium = pytest.mark.skipif(
    browser.find_chromium() is None,
    reason=f"needs Debian's chromium for the real-browser test: {browser.INSTALL_HINT}",
)

_MATH = """JSON.stringify({
  typeset: document.querySelectorAll('.MathJax, .MathJax_Display').length,
  display: document.querySelectorAll('.MathJax_Display').length,
  errors: document.querySelectorAll('.MathJax_Error, .noError, merror').length,
  raw: Array.from(document.querySelectorAll('.jp-MarkdownCell')).map(e => e.innerText).join('\\n')
         .split('$$').length - 1,
  sources: document.querySelectorAll('script[type^="math/tex"]').length
})"""

_CANVASES = """(() => { let n = 0; for (const f of document.querySelectorAll('iframe')) {
  try { if (f.contentDocument.querySelector('canvas')) n++; } catch (e) {} } return n; })()"""

_FRAME_RECT = """(() => { const f = document.querySelectorAll('iframe')[%d]; f.scrollIntoView();
  const r = f.getBoundingClientRect();
  return {x: r.left + window.scrollX, y: r.top + window.scrollY, width: r.width, height: r.height}; })()"""


def _drawn(png: bytes) -> dict:
    """How much a screenshot shows, and the share of grey (unsaturated) pixels: the robot's links."""
    import numpy as np

    img = browser.png_pixels(png)[..., :3]
    hi, lo = img.max(axis=-1), img.min(axis=-1)
    grey = (hi - lo < 0.08) & (hi > 0.25) & (hi < 0.95)
    return {**browser.blankness(png), "grey_share": float(np.mean(grey))}


def _scene_is_drawn(stats: dict) -> bool:
    return (
        stats["n_colours"] >= 50 and stats["off_mode_share"] > 0.3 and stats["grey_share"] > 0.002
    )


@pytest.fixture(scope="module")
def chromium():
    if browser.find_chromium() is None:
        pytest.skip(f"needs Debian's chromium for the real-browser test: {browser.INSTALL_HINT}")
    with browser.Chromium() as b:
        yield b


def _open_chapter(chromium, url):
    page = chromium.new_page()
    page.goto(url)
    page.wait_for("document.documentElement.getAttribute('data-mathjax') === 'done'", timeout=120)
    return page


@needs_chromium
@pytest.mark.parametrize("via", ["server", "file"])
def test_browser_meshcat_scene_is_drawn_and_maths_typeset(built, server, chromium, via):
    report, _ = built
    name = next(c["html"] for c in report.chapters if c["stem"].startswith("00"))
    url = f"{server}/{name}" if via == "server" else (report.out / name).as_uri()
    page = _open_chapter(chromium, url)
    n = page.wait_for(_CANVASES, timeout=120)
    assert n == page.evaluate("document.querySelectorAll('iframe').length") >= 1
    page.evaluate(_FRAME_RECT % 0)
    time.sleep(2.0)  # let the scene render a few frames
    stats = _drawn(page.screenshot(page.evaluate(_FRAME_RECT % 0)))
    assert _scene_is_drawn(stats), stats
    math = json.loads(page.evaluate(_MATH))
    assert math["raw"] == 0 and math["errors"] == 0 and math["typeset"] > 0, math
    assert page.errors() == []


@needs_chromium
def test_browser_display_maths_of_chapter_03(built, server, chromium):
    report, _ = built
    name = next(c["html"] for c in report.chapters if c["stem"].startswith("03"))
    source = (report.out / name).read_text()
    assert "$$" in source  # the page holds display maths in TeX for MathJax to typeset
    page = _open_chapter(chromium, f"{server}/{name}")
    math = json.loads(page.evaluate(_MATH))
    assert math["raw"] == 0, math
    assert math["errors"] == 0, math
    assert math["display"] >= 1 and math["sources"] >= math["display"], math
    assert page.errors() == []
    index = chromium.new_page()
    index.goto(f"{server}/index.html")
    assert index.evaluate("document.querySelectorAll('table.seqbook-toc a').length") == len(BUILT)
    assert index.errors() == []


#: per row of the first markdown table (chapter 03's notation): the widths of its two cells and
#: the row's height in ems
_NOTATION_ROWS = """JSON.stringify(Array.from(document.querySelector('.jp-RenderedMarkdown table')
  .querySelectorAll('tbody tr')).map(tr => { const td = tr.querySelectorAll('td');
  const fs = parseFloat(getComputedStyle(tr).fontSize);
  return [td[0].getBoundingClientRect().width, td[1].getBoundingClientRect().width,
          tr.getBoundingClientRect().height / fs]; }))"""


@needs_chromium
def test_browser_notation_table_gives_the_words_the_room(built, server, chromium):
    """A symbol column of short formulas stays narrow and the meanings get the width. With
    MathJax's automatic line breaks each formula was broken to a container width not known yet
    in a table cell: the symbol column took most of the page and every meaning was squeezed into
    a column a word wide, 5-13 lines tall (seen in chapter 08's built page)."""
    report, _ = built
    name = next(c["html"] for c in report.chapters if c["stem"].startswith("03"))
    page = _open_chapter(chromium, f"{server}/{name}")
    rows = json.loads(page.evaluate(_NOTATION_ROWS))
    assert len(rows) >= 5, rows
    assert all(w_meaning > w_symbol for w_symbol, w_meaning, _ in rows), rows
    assert max(h for *_, h in rows) < 4.0, rows  # no meaning wrapped over many lines


@needs_chromium
def test_browser_blank_canvas_is_detected(chromium):
    """The check of the 3-D scene can fail: a flat page and a background without a robot fail it."""
    page = chromium.new_page()
    page.goto("data:text/html,<body style='margin:0;background:%23336'></body>")
    flat = _drawn(page.screenshot({"x": 0, "y": 0, "width": 400, "height": 300}))
    assert not _scene_is_drawn(flat)
    page.goto(
        "data:text/html,<body style='margin:0'><div style='width:400px;height:300px;"
        "background:linear-gradient(%23acf,%23126)'></div></body>"
    )
    gradient = _drawn(page.screenshot({"x": 0, "y": 0, "width": 400, "height": 300}))
    assert not _scene_is_drawn(gradient), gradient


@needs_chromium
def test_the_test_browser_has_no_network(chromium):
    page = chromium.new_page()
    page.goto("about:blank")
    got = page.evaluate(
        "fetch('http://example.org/').then(() => 'reached', () => 'blocked')", await_promise=True
    )
    assert got == "blocked"


# the notebook panel of the chapter among JupyterLab's main-area widgets (a headless window has
# no focus, so shell.currentWidget stays empty)
_LAB_PANEL = (
    "Array.from(jupyterapp.shell.widgets('main'))"
    ".find(w => w.context && w.context.path === '00_preface.ipynb' && w.sessionContext)"
)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@needs_chromium
def test_jupyterlab_opens_a_chapter_with_a_live_kernel(tmp_path, chromium):
    root = tmp_path / "lab"
    root.mkdir()
    shutil.copy(CHAPTERS / "00_preface.ipynb", root / "00_preface.ipynb")
    port, token = _free_port(), secrets.token_hex(16)
    env = {
        **os.environ,
        "JUPYTER_CONFIG_DIR": str(tmp_path / "cfg"),
        "JUPYTER_RUNTIME_DIR": str(tmp_path / "rt"),
    }
    lab = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "jupyterlab",
            "--no-browser",
            "--allow-root",
            "--ServerApp.ip=127.0.0.1",
            f"--ServerApp.port={port}",
            "--ServerApp.port_retries=0",
            f"--IdentityProvider.token={token}",
            f"--ServerApp.root_dir={root}",
            "--LabApp.expose_app_in_browser=True",
            "--LabApp.news_url=",
            "--ServerApp.terminals_enabled=False",
        ],
        stdout=subprocess.DEVNULL,
        stderr=open(tmp_path / "lab.log", "wb"),
        env=env,  # noqa: SIM115
    )
    try:
        base = f"http://127.0.0.1:{port}"
        t_end = time.monotonic() + 120
        while True:
            try:
                with urllib.request.urlopen(f"{base}/api/status?token={token}", timeout=5):
                    break
            except OSError:
                if lab.poll() is not None or time.monotonic() > t_end:
                    raise AssertionError((tmp_path / "lab.log").read_text()[-3000:]) from None
                time.sleep(0.5)
        page = chromium.new_page()
        page.goto(f"{base}/lab/tree/00_preface.ipynb?token={token}", timeout=120)
        page.wait_for(
            f"window.jupyterapp && ({_LAB_PANEL}) && ({_LAB_PANEL}).sessionContext.session && "
            f"({_LAB_PANEL}).sessionContext.session.kernel && "
            f"({_LAB_PANEL}).sessionContext.session.kernel.status === 'idle'",
            timeout=180,
        )
        n_cells = len(nbformat.read(root / "00_preface.ipynb", as_version=4).cells)
        assert page.evaluate(f"({_LAB_PANEL}).content.widgets.length") == n_cells
        shown = page.evaluate(f"({_LAB_PANEL}).node.querySelectorAll('.jp-Cell').length")
        assert shown >= 1  # JupyterLab draws the cells in view
        reply = json.loads(
            page.evaluate(
                f"""(async () => {{
                 const k = ({_LAB_PANEL}).sessionContext.session.kernel;
                 let text = '';
                 const f = k.requestExecute({{code: 'import seqbook; print(seqbook.__version__)'}});
                 f.onIOPub = m => {{ if (m.header.msg_type === 'stream') text += m.content.text; }};
                 const r = await f.done;
                 return JSON.stringify({{status: r.content.status, text: text}});
               }})()""",
                await_promise=True,
                timeout=120,
            )
        )
        import seqbook

        assert reply == {"status": "ok", "text": seqbook.__version__ + "\n"}
        with urllib.request.urlopen(f"{base}/api/sessions?token={token}", timeout=10) as r:
            sessions = json.loads(r.read())
        assert [s["path"] for s in sessions] == ["00_preface.ipynb"]
        assert sessions[0]["kernel"]["execution_state"] in ("idle", "busy")
    finally:
        lab.terminate()
        try:
            lab.wait(30)
        except subprocess.TimeoutExpired:
            lab.kill()
            lab.wait(10)


# ------------------------------------------------------------------------------ the guide
GUIDE = CHAPTERS / "INSTRUCTORS.md"


def _guide_sections() -> dict[int, str]:
    text = GUIDE.read_text(encoding="utf-8")
    parts = re.split(r"^### (\d\d) · ", text, flags=re.M)
    return {int(n): body for n, body in zip(parts[1::2], parts[2::2])}


@pytest.mark.parametrize("chapter", toc.landed(CHAPTERS), ids=lambda c: c.stem)
def test_the_instructors_guide_covers_each_landed_chapter(chapter):
    from seqbook import exercises

    sections = _guide_sections()
    if chapter.number not in sections:
        pytest.skip(f"chapter {chapter.number:02d} has landed; INSTRUCTORS.md has no section yet")
    body = sections[chapter.number]
    for part in ("**Goals.**", "**Prerequisites.**", "**Exercises.**"):
        assert part in body, f"section {chapter.number:02d} lacks {part}"
    listed = set(re.findall(r"^\| (\d\d\.\d+) \|", body, flags=re.M))
    missing = sorted(set(exercises.registered(chapter.number)) - listed)
    assert not missing, f"INSTRUCTORS.md, chapter {chapter.number:02d}: add exercises {missing}"
    times = re.search(
        rf"^\| {chapter.number:02d} \| [^|]+ \| ([\d.]+) \| ([^|]+) \|",
        GUIDE.read_text(encoding="utf-8"),
        flags=re.M,
    )
    assert times, f"INSTRUCTORS.md: no measured quick minutes for chapter {chapter.number:02d}"


def test_the_course_plan_has_twelve_weeks_and_marks_the_landed_chapters():
    text = GUIDE.read_text(encoding="utf-8")
    plan = text[text.index("## A 12-week course") :]
    weeks = re.findall(
        r"^\| (\d+) \| ([\d, ]+?)(?: §[^|]*)? \| .* \| (landed|planned|partly landed \([\d, ]+\)) \|$",
        plan,
        flags=re.M,
    )
    assert [int(w) for w, _, _ in weeks] == list(range(1, 13))
    covered = {int(c) for _, chs, _ in weeks for c in chs.split(",")}
    assert covered == {p.number for p in toc.PLAN}
    landed = {c.number for c in toc.landed(CHAPTERS)}
    for _, chs, status in weeks:
        nums = {int(c) for c in chs.split(",")}
        if status.startswith("partly"):
            nums = {int(c) for c in re.findall(r"\d+", status)}
        if status != "planned":
            assert nums <= landed, f"the plan marks {sorted(nums)} landed; landed: {sorted(landed)}"
