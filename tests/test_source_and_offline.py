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
