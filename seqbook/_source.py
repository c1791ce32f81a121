"""``show_source``: display the source of a library object, highlighted in a notebook."""

from __future__ import annotations

import html
import inspect
import textwrap


def _in_notebook() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and shell.__class__.__name__ == "ZMQInteractiveShell"


def source_of(obj) -> str:
    """The dedented source code of a function, class, method or module."""
    try:
        src = inspect.getsource(obj)
    except (TypeError, OSError) as exc:
        raise TypeError(
            f"show_source expects a function, class, method or module defined in Python source, "
            f"got {obj!r} ({exc})"
        ) from None
    return textwrap.dedent(src)


class SourceCode:
    """The source of a library object, as a display object.

    In a notebook it renders as syntax-highlighted HTML, exactly once: :func:`show_source`
    displays it at once, and a cell that ends with ``show_source(...)`` does not show it a
    second time. ``str(code)`` (or ``code.text``) is the plain source text.
    """

    def __init__(self, text: str, header: str):
        self.text = text
        self.header = header
        self._shown = False

    def __str__(self) -> str:
        return self.text

    def __repr__(self) -> str:
        n = self.text.count("\n")
        return f"<SourceCode {self.header.lstrip('# ')}: {n} lines>"

    def __contains__(self, item: str) -> bool:
        return item in self.text

    def _repr_html_(self) -> str:
        try:
            from pygments import highlight
            from pygments.formatters import HtmlFormatter
            from pygments.lexers import PythonLexer
        except ImportError:  # pragma: no cover - pygments comes with IPython
            body = f"<pre>{html.escape(self.header + chr(10) + self.text)}</pre>"
        else:
            formatter = HtmlFormatter(noclasses=True, style="default")
            body = highlight(self.header + "\n" + self.text, PythonLexer(), formatter)
        return f'<div style="max-height:40em;overflow:auto">{body}</div>'

    def _mimebundle(self) -> dict[str, str]:
        return {"text/plain": self.header + "\n" + self.text, "text/html": self._repr_html_()}

    def _ipython_display_(self) -> None:
        if self._shown:
            return
        from IPython.display import display

        display(self._mimebundle(), raw=True)
        self._shown = True


def show_source(obj, *, lines: tuple[int, int] | None = None) -> SourceCode:
    """Show the source code of ``obj``.

    In a Jupyter notebook the code is rendered as syntax-highlighted HTML (one output, also when
    the call ends the cell); elsewhere it is printed as plain text.

    Parameters
    ----------
    obj : function, class, method or module
    lines : (first, last), optional
        Show only these lines (1-based, inclusive) of the object's source.

    Returns
    -------
    SourceCode
        The shown source (``str(...)`` gives the text); displaying it again shows nothing new.
    """
    src = source_of(obj)
    if lines is not None:
        first, last = lines
        all_lines = src.splitlines()
        if not (1 <= first <= last <= len(all_lines)):
            raise ValueError(
                f"lines must satisfy 1 <= first <= last <= {len(all_lines)}, got {lines}"
            )
        src = "\n".join(all_lines[first - 1 : last]) + "\n"
    name = getattr(obj, "__qualname__", getattr(obj, "__name__", repr(obj)))
    module = getattr(obj, "__module__", None) or getattr(obj, "__name__", "")
    header = f"# {module}.{name}" if module and module != name else f"# {name}"
    code = SourceCode(src, header)
    if _in_notebook():
        code._ipython_display_()
    else:
        print(header)
        print(src)
        code._shown = True
    return code
