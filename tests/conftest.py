"""Test-wide fixtures: the book must run offline, and notebooks run at the quick scale."""

from __future__ import annotations

import ipaddress
import os
import socket

import pytest

# The notebook kernels inherit this environment: chapters run at the quick scale under pytest
# unless the caller asks for another scale explicitly.
os.environ.setdefault("SEQBOOK_SCALE", "quick")
os.environ.setdefault("MPLBACKEND", "Agg")


def _is_loopback(address) -> bool:
    """True for addresses on this machine: 127.0.0.0/8, ::1, unix sockets, 'localhost'."""
    if not isinstance(address, tuple):  # AF_UNIX paths and the like
        return True
    host = address[0]
    if host in ("localhost", ""):
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False  # a host name other than localhost would need a DNS look-up


class NetworkAccessError(RuntimeError):
    """Raised when code under test tries to reach a non-loopback address."""


@pytest.fixture(autouse=True)
def _offline(monkeypatch):
    """Make any socket connection to a non-loopback address fail loudly."""
    real_connect = socket.socket.connect
    real_connect_ex = socket.socket.connect_ex

    def guarded(method):
        def inner(self, address, *args, **kwargs):
            if not _is_loopback(address):
                raise NetworkAccessError(
                    f"seqbook must run offline: a connection to {address!r} was attempted"
                )
            return method(self, address, *args, **kwargs)

        return inner

    monkeypatch.setattr(socket.socket, "connect", guarded(real_connect))
    monkeypatch.setattr(socket.socket, "connect_ex", guarded(real_connect_ex))

    real_getaddrinfo = socket.getaddrinfo

    def getaddrinfo(host, *args, **kwargs):
        if host not in (None, "localhost") and not _is_loopback((host, 0)):
            raise NetworkAccessError(f"seqbook must run offline: a DNS look-up of {host!r}")
        return real_getaddrinfo(host, *args, **kwargs)

    monkeypatch.setattr(socket, "getaddrinfo", getaddrinfo)
    yield
