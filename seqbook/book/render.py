"""Rendering executed chapters to HTML pages with one shared navigation.

Each chapter goes through nbconvert's JupyterLab template (so every output looks as it does in
JupyterLab: PNG figures, HTML animations, the meshcat scenes' ``<iframe srcdoc>`` pages) with the
blocks that load code from the web replaced: MathJax comes from ``_static/mathjax`` (copied from
the ``jupyter-server-mathjax`` package), require.js, the widget manager and mermaid are left out
(a widget shows the figure its Output captured at the starting values, see :func:`static_widgets`).
"""

from __future__ import annotations

import html
import json
import shutil
from pathlib import Path

import jinja2

STATIC = "_static"

CHAPTER_TEMPLATE = r"""{%- extends 'index.html.j2' -%}
{%- block html_head_js_requirejs -%}{%- endblock html_head_js_requirejs -%}
{% block jupyter_widgets %}{% endblock jupyter_widgets %}
{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}
{%- block html_head_js_mathjax -%}{{ resources.seqbook.mathjax }}{%- endblock html_head_js_mathjax -%}
{% block extra_css %}<link rel="icon" href="data:,"><link rel="stylesheet" href="_static/book.css">{% endblock extra_css %}
{%- block body_header -%}
<body class="jp-Notebook seqbook-page" data-jp-theme-light="true" data-jp-theme-name="JupyterLab Light">
{{ resources.seqbook.sidebar }}
<main class="seqbook-main">
{{ resources.seqbook.navbar }}
{{ resources.seqbook.banner }}
{%- endblock body_header -%}
{% block body_footer %}
{{ resources.seqbook.navbar }}
</main>
</body>
{% endblock body_footer %}
"""

INDEX_TEMPLATE = jinja2.Template(
    r"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1.0">
<title>{{ title }}</title>
<link rel="icon" href="data:,">
<link rel="stylesheet" href="_static/book.css">
</head>
<body class="seqbook-page seqbook-index">
{{ sidebar|safe }}
<main class="seqbook-main">
{{ navbar|safe }}
<h1>{{ title }}</h1>
<p class="seqbook-subtitle">{{ subtitle }}</p>
<p>Every chapter is a Jupyter notebook, executed here at the <b>{{ scale }}</b> scale with its
figures, animations, 3-D scenes and paper-vs-ours tables. The notebooks themselves are in the
folder <code>chapters/</code> (<code>jupyter lab chapters/</code>); this copy reads without a
kernel and without a network.</p>
<h2>Contents</h2>
<table class="seqbook-toc">
<thead><tr><th>#</th><th>chapter</th><th>papers</th><th>ran ({{ scale }})</th></tr></thead>
<tbody>
{% for c in chapters %}<tr><td>{{ c.number }}</td><td><a href="{{ c.href }}">{{ c.title }}</a></td>
<td>{{ c.papers }}</td><td>{{ c.ran }}</td></tr>
{% endfor %}</tbody>
</table>
<p>{{ landed_note }}</p>
</main>
</body>
</html>
""",
    autoescape=True,
)

BOOK_CSS = """
:root { --seqbook-side: 17rem; }
body.seqbook-page { margin: 0; padding: 0; font-family: system-ui, -apple-system, "Segoe UI",
  Roboto, "Helvetica Neue", Arial, sans-serif; line-height: 1.5; color: #1f2328; }
nav.seqbook-sidebar { position: fixed; top: 0; left: 0; bottom: 0; width: var(--seqbook-side);
  overflow-y: auto; background: #f6f8fa; border-right: 1px solid #d0d7de; padding: 1rem 0.8rem;
  box-sizing: border-box; font-size: 0.92rem; }
nav.seqbook-sidebar .seqbook-booktitle { font-weight: 700; display: block; margin-bottom: 0.8rem;
  color: #1f2328; text-decoration: none; }
nav.seqbook-sidebar ol { list-style: none; padding: 0; margin: 0; }
nav.seqbook-sidebar li { margin: 0.15rem 0; }
nav.seqbook-sidebar li a { display: block; padding: 0.2rem 0.4rem; border-radius: 4px;
  color: #0969da; text-decoration: none; }
nav.seqbook-sidebar li a:hover { background: #eaeef2; }
nav.seqbook-sidebar li.current a { background: #ddf4ff; color: #1f2328; font-weight: 600; }
nav.seqbook-sidebar .num { display: inline-block; width: 1.7rem; color: #57606a; }
main.seqbook-main { margin-left: var(--seqbook-side); padding: 1rem 2rem 3rem 2rem;
  max-width: 76rem; box-sizing: border-box; }
nav.seqbook-prevnext { display: flex; justify-content: space-between; gap: 1rem;
  margin: 0.5rem 0 1rem 0; padding: 0.5rem 0; border-top: 1px solid #d0d7de;
  border-bottom: 1px solid #d0d7de; font-size: 0.92rem; }
nav.seqbook-prevnext a { color: #0969da; text-decoration: none; }
nav.seqbook-prevnext .next { text-align: right; margin-left: auto; }
.seqbook-banner { font-size: 0.85rem; color: #57606a; margin-bottom: 0.5rem; }
.seqbook-banner.error { color: #cf222e; font-weight: 600; }
table.seqbook-toc { border-collapse: collapse; }
table.seqbook-toc td, table.seqbook-toc th { padding: 0.3rem 0.7rem; border-bottom: 1px solid #d0d7de;
  text-align: left; vertical-align: top; }
.seqbook-subtitle { font-size: 1.1rem; color: #57606a; }
.jp-OutputArea-output iframe { max-width: 100%; }
/* wide outputs (the paper-vs-ours tables) scroll sideways instead of being cut off */
.jp-OutputArea-output.jp-RenderedHTMLCommon { overflow-x: auto; }
.jp-OutputArea-output.jp-RenderedHTMLCommon table { font-size: 0.85em; }
.jp-OutputArea-output.jp-RenderedHTMLCommon td { min-width: 6rem; }
.seqbook-widget-note { font-size: 0.85rem; color: #57606a; font-style: italic; }
@media (max-width: 60rem) {
  nav.seqbook-sidebar { position: static; width: auto; border-right: none;
    border-bottom: 1px solid #d0d7de; }
  main.seqbook-main { margin-left: 0; padding: 1rem; }
}
"""

MATHJAX = r"""<script type="text/x-mathjax-config">
MathJax.Hub.Config({
  tex2jax: {inlineMath: [['$', '$'], ['\\(', '\\)']], displayMath: [['$$', '$$'], ['\\[', '\\]']],
            processEscapes: true, processEnvironments: true},
  displayAlign: 'center',
  messageStyle: 'none',
  // MathJax's blank test font is loaded from about:blank, which Chromium reports as a blocked
  // load (a console error); a local() source that names no installed font is silent
  'HTML-CSS': {availableFonts: [], webFont: 'STIX-Web', imageFont: null, preferredFont: null,
               styles: {'@font-face': {'font-family': 'MathJax_Blank',
                                       src: "local('MathJax_Blank_none')"}},
               // no automatic line breaks: MathJax would break each formula to the width of
               // its container, which in a table cell is not known yet, and every notation
               // table came out with its symbol column wide and its text squeezed into a
               // column a word wide; a long displayed equation scrolls instead (the style below)
               linebreaks: {automatic: false}},
  TeX: {extensions: ['AMSmath.js', 'AMSsymbols.js']}
});
MathJax.Hub.Queue(function () { document.documentElement.setAttribute('data-mathjax', 'done'); });
</script>
<script src="_static/mathjax/MathJax.js?config=TeX-AMS-MML_HTMLorMML-full"></script>
<style>
/* The hidden MathML that MathJax adds for screen readers asks for TeX web fonts (script,
   fraktur, double-struck) that this MathJax copy does not ship (it renders with STIX-Web);
   a screen reader needs no font, and no failed font load is left in the console. */
.MJX_Assistive_MathML, .MJX_Assistive_MathML * { font-family: serif !important; }
.MathJax_Display { overflow-x: auto; overflow-y: hidden; }
</style>
"""


def mathjax_source() -> Path:
    """The MathJax 2.7 folder shipped by the ``jupyter-server-mathjax`` package."""
    try:
        import jupyter_server_mathjax
    except ImportError as exc:  # pragma: no cover - listed in environment.txt
        raise ImportError(
            "the book renders its maths with the MathJax copy of the PyPI package "
            "'jupyter-server-mathjax': pip install jupyter-server-mathjax"
        ) from exc
    src = Path(jupyter_server_mathjax.__file__).parent / "static"
    if not (src / "MathJax.js").is_file():
        raise FileNotFoundError(f"MathJax.js is missing from {src}")
    return src


def write_static(out: Path) -> None:
    """``_static/book.css`` and ``_static/mathjax/`` (copied once; ~8 MB, no localisations)."""
    static = out / STATIC
    static.mkdir(parents=True, exist_ok=True)
    (static / "book.css").write_text(BOOK_CSS, encoding="utf-8")
    src = mathjax_source()
    dst = static / "mathjax"
    stamp = dst / ".source"
    if stamp.is_file() and stamp.read_text() == str(src):
        return
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns("localization", "*.py", "__pycache__"))
    stamp.write_text(str(src))


def sidebar(entries, current: str | None, book_title: str) -> str:
    """The fixed table of contents: ``entries`` are ``(number, title, href)``."""
    items = []
    for number, title, href in entries:
        cls = ' class="current"' if href == current else ""
        items.append(
            f'<li{cls}><a href="{html.escape(href)}"><span class="num">{number:02d}</span>'
            f"{html.escape(title)}</a></li>"
        )
    return (
        '<nav class="seqbook-sidebar" aria-label="table of contents">'
        f'<a class="seqbook-booktitle" href="index.html">{html.escape(book_title)}</a>'
        f"<ol>{''.join(items)}</ol></nav>"
    )


def prevnext(prev, nxt) -> str:
    """Previous / next links; ``prev`` and ``nxt`` are ``(label, href)`` or ``None``."""
    parts = []
    if prev is not None:
        parts.append(
            f'<a class="prev" rel="prev" href="{html.escape(prev[1])}">← {html.escape(prev[0])}</a>'
        )
    if nxt is not None:
        parts.append(
            f'<a class="next" rel="next" href="{html.escape(nxt[1])}">{html.escape(nxt[0])} →</a>'
        )
    return f'<nav class="seqbook-prevnext" aria-label="previous and next">{"".join(parts)}</nav>'


WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
WIDGET_NOTE = (
    '<div class="seqbook-widget-note">The sliders of this figure move when the notebook runs in '
    "JupyterLab; the book shows the figure at their starting values.</div>"
)


def _widget_outputs(model_id: str, state: dict, seen: set) -> list:
    """The outputs captured by the Output widgets reachable from ``model_id`` (children first)."""
    if model_id in seen or model_id not in state:
        return []
    seen.add(model_id)
    model = state[model_id].get("state", {})
    outs = (
        list(model.get("outputs", [])) if state[model_id].get("model_name") == "OutputModel" else []
    )
    for child in model.get("children", []):
        if isinstance(child, str) and child.startswith("IPY_MODEL_"):
            outs += _widget_outputs(child[len("IPY_MODEL_") :], state, seen)
    return outs


def static_widgets(nb):
    """``nb`` with every widget view replaced by what its Output widgets captured, and a note.

    A page without a kernel cannot move a slider; what the reader sees is the figure the widget
    drew at its starting values (the widget state that the execution stored), never a blank.
    """
    import nbformat

    nb = nbformat.from_dict(json.loads(json.dumps(nb)))
    state = nb.metadata.get("widgets", {}).get(WIDGET_STATE, {}).get("state", {})
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        outputs = []
        for out in cell.get("outputs", []):
            view = out.get("data", {}).get(WIDGET_VIEW) if "data" in out else None
            if view is None:
                outputs.append(out)
                continue
            captured = _widget_outputs(view.get("model_id", ""), state, set())
            outputs += [nbformat.from_dict(o) for o in captured]
            outputs.append(nbformat.v4.new_output("display_data", data={"text/html": WIDGET_NOTE}))
        cell.outputs = outputs
    nb.metadata.pop("widgets", None)
    return nb


def chapter_html(nb, *, sidebar_html: str, navbar_html: str, banner_html: str, title: str) -> str:
    """One chapter page: nbconvert's lab template with the book's head, sidebar and navigation."""
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(
        template_name="lab",
        extra_loaders=[jinja2.DictLoader({"seqbook_chapter.html.j2": CHAPTER_TEMPLATE})],
        exclude_input_prompt=True,
        exclude_output_prompt=True,
    )
    exporter.template_file = "seqbook_chapter.html.j2"
    nb = static_widgets(nb)
    nb.metadata["title"] = title
    body, _ = exporter.from_notebook_node(
        nb,
        resources={
            "seqbook": {
                "sidebar": sidebar_html,
                "navbar": navbar_html,
                "banner": banner_html,
                "mathjax": MATHJAX,
            }
        },
    )
    return body
