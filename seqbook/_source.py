"""``show_source``: display the source of a library object, highlighted in a notebook."""

from __future__ import annotations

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


def show_source(obj, *, lines: tuple[int, int] | None = None) -> str:
    """Show the source code of ``obj``.

    In a Jupyter notebook the code is rendered as syntax-highlighted HTML (pygments); elsewhere
    it is printed as plain text.

    Parameters
    ----------
    obj : function, class, method or module
    lines : (first, last), optional
        Show only these lines (1-based, inclusive) of the object's source.

    Returns
    -------
    str
        The source text that was shown.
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
    if _in_notebook():
        from IPython.display import HTML, display
        from pygments import highlight
        from pygments.formatters import HtmlFormatter
        from pygments.lexers import PythonLexer

        formatter = HtmlFormatter(noclasses=True, style="default")
        html = highlight(header + "\n" + src, PythonLexer(), formatter)
        display(HTML(f'<div style="max-height:40em;overflow:auto">{html}</div>'))
    else:
        print(header)
        print(src)
    return src
