"""The docstring examples of seqbook.robots and seqbook.tasks run (none is skipped)."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import seqbook.robots
import seqbook.tasks


def _modules():
    out = []
    for pkg in (seqbook.robots, seqbook.tasks):
        for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
            out.append(info.name)
    return sorted(out)


MODULES = _modules()


def test_every_module_is_found():
    assert "seqbook.robots.humanoid.world" in MODULES and "seqbook.tasks.tutor" in MODULES


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    assert module.__doc__ and ">>>" in module.__doc__, f"{name}: no example in the module docstring"
    tests = doctest.DocTestFinder().find(module)
    text = "".join(t.docstring or "" for t in tests)
    assert "+SKIP" not in text, f"{name}: a skipped example"
    res = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS)
    assert res.attempted > 0 and res.failed == 0, f"{name}: {res}"
