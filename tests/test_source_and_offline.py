import socket

import pytest

import seqbook
from seqbook.experiments import logistic_lyapunov


def test_show_source_prints_plain_text_outside_a_notebook(capsys):
    src = seqbook.show_source(logistic_lyapunov.lyapunov_logistic)
    out = capsys.readouterr().out
    assert "def lyapunov_logistic" in src and "def lyapunov_logistic" in out
    part = seqbook.show_source(logistic_lyapunov.lyapunov_logistic, lines=(1, 2))
    assert part.count("\n") == 2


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
