"""The offline guard: any socket connection to a non-loopback address fails loudly.

Used twice: by the autouse fixture in ``conftest.py`` for the tests in this process, and as an
IPython start-up file for the notebook kernels that nbval starts (``conftest.py`` points
``IPYTHONDIR`` at a profile that runs :func:`install`), so the chapters are held to the same rule.
"""

from __future__ import annotations

import ipaddress
import socket


class NetworkAccessError(RuntimeError):
    """Raised when code tries to reach a non-loopback address."""


def is_loopback(address) -> bool:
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


def guarded_connect(method):
    def connect(self, address, *args, **kwargs):
        if not is_loopback(address):
            raise NetworkAccessError(
                f"seqbook must run offline: a connection to {address!r} was attempted"
            )
        return method(self, address, *args, **kwargs)

    return connect


def guarded_getaddrinfo(real):
    def getaddrinfo(host, *args, **kwargs):
        if host is not None and not is_loopback((host, 0)):
            raise NetworkAccessError(f"seqbook must run offline: a DNS look-up of {host!r}")
        return real(host, *args, **kwargs)

    return getaddrinfo


def install() -> None:
    """Patch ``socket`` in this process for good (used in notebook kernels)."""
    socket.socket.connect = guarded_connect(socket.socket.connect)
    socket.socket.connect_ex = guarded_connect(socket.socket.connect_ex)
    socket.getaddrinfo = guarded_getaddrinfo(socket.getaddrinfo)
