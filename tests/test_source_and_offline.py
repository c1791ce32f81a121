import socket

import pytest

import seqbook
from seqbook.experiments import logistic_lyapunov


def test_show_source_prints_plain_text_outside_a_notebook(capsys):
    src = seqbook.show_source(logistic_lyapunov.lyapunov_logistic)
    out = capsys.readouterr().out
    assert "def lyapunov_logistic" in src.text and "def lyapunov_logistic" in out
    assert str(src) == src.text and "def lyapunov_logistic" in src
    part = seqbook.show_source(logistic_lyapunov.lyapunov_logistic, lines=(1, 2))
    assert part.text.count("\n") == 2
    html = part._repr_html_()
    assert "lyapunov_logistic" in html and "<div" in html
    capsys.readouterr()
    part._ipython_display_()  # shown already: IPython's display of the cell's value adds nothing
    assert capsys.readouterr().out == ""


def test_a_cell_ending_in_show_source_has_exactly_one_output():
    """Run a small notebook in a real kernel: one rich output per show_source, none duplicated."""
    from nbclient import NotebookClient
    from nbformat.v4 import new_code_cell, new_notebook

    nb = new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nb.cells = [
        new_code_cell(
            "import seqbook as sb\nfrom seqbook.experiments import logistic_lyapunov as L"
        ),
        new_code_cell("sb.show_source(L.lyapunov_logistic)"),
        new_code_cell("src = sb.show_source(L.lyapunov_logistic, lines=(1, 3))"),
        new_code_cell("sb.show_source(L.run)\nsb.show_source(L.lyapunov_logistic)"),
    ]
    NotebookClient(nb, timeout=120, kernel_name="python3").execute()
    counts = [len(c.outputs) for c in nb.cells[1:]]
    assert counts == [1, 1, 2], [c.outputs for c in nb.cells[1:]]
    for cell in nb.cells[1:]:
        for out in cell.outputs:
            assert out.output_type == "display_data", out
            assert "text/html" in out.data and "def " in out.data["text/plain"]


def test_show_source_errors():
    with pytest.raises(TypeError, match="show_source expects"):
        seqbook.show_source(3)
    with pytest.raises(ValueError, match="lines must satisfy"):
        seqbook.show_source(logistic_lyapunov.run, lines=(5, 2))


def test_network_is_blocked_but_loopback_is_not():
    from offline_guard import NetworkAccessError

    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        with pytest.raises(NetworkAccessError, match="offline"):
            s.connect(("93.184.216.34", 80))
    finally:
        s.close()
    with pytest.raises(NetworkAccessError):
        socket.getaddrinfo("example.org", 80)
    server = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    client = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        client.connect(server.getsockname())  # loopback is allowed
    finally:
        client.close()
        server.close()


def test_notebook_kernels_are_offline_too(tmp_path):
    """nbval's kernels load the guard from the IPython profile that conftest.py sets up."""
    from nbclient import NotebookClient
    from nbformat.v4 import new_code_cell, new_notebook

    nb = new_notebook()
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nb.cells = [
        new_code_cell(
            "import socket\n"
            "try:\n"
            "    socket.create_connection(('93.184.216.34', 80), timeout=1)\n"
            "    print('CONNECTED')\n"
            "except Exception as e:\n"
            "    print(type(e).__name__)"
        )
    ]
    NotebookClient(nb, timeout=60, kernel_name="python3").execute()
    text = "".join(o.get("text", "") for o in nb.cells[0].outputs)
    assert text.strip() == "NetworkAccessError", text


# ------------------------------------------------------- what the chapters show is public API
CHAPTERS = __import__("pathlib").Path(__file__).resolve().parents[1] / "chapters"
#: notebooks that still show a private function (their owner replaces it; strict: a fix fails
#: the xfail and removes the entry)
_KNOWN_PRIVATE: dict[str, str] = {}


def _notebooks():
    return sorted(CHAPTERS.glob("*.ipynb")) + sorted((CHAPTERS / "solutions").glob("*.ipynb"))


def _shown(path):
    """(namespace built from the notebook's imports, [expressions passed to show_source])."""
    import json
    import re

    nb = json.loads(path.read_text())
    code = ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]
    imports, exprs = [], []
    for src in code:
        lines = src.splitlines()
        for k, line in enumerate(lines):
            if re.match(r"\s*(import|from)\s+\S+", line) and not line.startswith(" "):
                stmt = line
                while stmt.rstrip().endswith(("(", ",")) and k + 1 < len(lines):
                    k += 1
                    stmt += "\n" + lines[k]
                imports.append(stmt)
        exprs += re.findall(r"show_source\(\s*([A-Za-z_][\w.]*)", src)
    ns: dict = {}
    for stmt in imports:
        try:
            exec(stmt, ns)  # noqa: S102 - the book's own import lines
        except Exception:  # noqa: BLE001, S112 - a line that needs earlier cells is not needed here
            continue
    return ns, exprs


@pytest.mark.parametrize(
    "path",
    [
        pytest.param(
            p,
            marks=pytest.mark.xfail(strict=True, reason=f"shows {_KNOWN_PRIVATE[p.name]}"),
            id=p.name,
        )
        if p.name in _KNOWN_PRIVATE
        else pytest.param(p, id=p.name)
        for p in _notebooks()
    ],
)
def test_notebooks_show_only_public_code(path):
    ns, exprs = _shown(path)
    for expr in exprs:
        private = _private_parts(expr, ns)
        assert not private, f"{path.name} shows {expr}: private part {private}"


def _private_parts(expr: str, ns: dict) -> list[str]:
    """The private names on the way to what a notebook shows: in the dotted path it writes, and
    in the object's qualified name. (A public method inherited from a class in a private module,
    ``JordanCTRNN.step`` defined in ``nn._jordan``, is public API: the module is not checked.)"""
    obj = eval(expr, ns)  # noqa: S307 - a dotted name from the book's notebooks
    parts = expr.split(".")[1:] + getattr(obj, "__qualname__", "").split(".")
    return [p for p in parts if p.startswith("_") and p != "__init__"]


def test_the_public_check_sees_what_the_chapters_show():
    ns, exprs = _shown(CHAPTERS / "03_bptt_from_scratch.ipynb")
    assert "ref.euler_step_backward" in exprs and "ref.ctrnn_loss_and_grad" in exprs
    ns, exprs = _shown(CHAPTERS / "04_attractors_bifurcations_chaos.ipynb")
    assert "D.renormalised_growth" in exprs and "D.network_mle" in exprs
    # and it would catch a private one: the old chapter 04 showed D.lyapunov._benettin
    assert _private_parts("D.lyapunov._benettin", ns) == ["_benettin"]
    assert _private_parts("D.renormalised_growth", ns) == []
