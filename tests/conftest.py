"""Test-wide set-up: the book must run offline, and notebooks run at the quick scale."""

from __future__ import annotations

import atexit
import os
import shutil
import socket
import tempfile
from pathlib import Path

import pytest
from offline_guard import NetworkAccessError, guarded_connect, guarded_getaddrinfo

__all__ = ["NetworkAccessError"]

# The notebook kernels inherit this environment: chapters run at the quick scale under pytest
# unless the caller asks for another scale explicitly.
os.environ.setdefault("SEQBOOK_SCALE", "quick")
os.environ.setdefault("MPLBACKEND", "Agg")


def _kernel_profile() -> str:
    """An IPython directory whose start-up file installs the offline guard in every kernel."""
    ipdir = Path(tempfile.mkdtemp(prefix="seqbook-ipython-"))
    atexit.register(shutil.rmtree, ipdir, ignore_errors=True)
    startup = ipdir / "profile_default" / "startup"
    startup.mkdir(parents=True)
    guard = Path(__file__).with_name("offline_guard.py").resolve()
    (startup / "00-seqbook-offline.py").write_text(
        "import importlib.util as _u\n"
        f"_s = _u.spec_from_file_location('seqbook_offline_guard', {str(guard)!r})\n"
        "_m = _u.module_from_spec(_s)\n"
        "_s.loader.exec_module(_m)\n"
        "_m.install()\n"
        "del _u, _s, _m\n"
    )
    return str(ipdir)


os.environ["IPYTHONDIR"] = _kernel_profile()


@pytest.fixture(autouse=True)
def _offline(monkeypatch):
    """Make any socket connection to a non-loopback address fail loudly."""
    monkeypatch.setattr(socket.socket, "connect", guarded_connect(socket.socket.connect))
    monkeypatch.setattr(socket.socket, "connect_ex", guarded_connect(socket.socket.connect_ex))
    monkeypatch.setattr(socket, "getaddrinfo", guarded_getaddrinfo(socket.getaddrinfo))
    yield
