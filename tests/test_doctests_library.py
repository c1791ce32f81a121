"""No docstring example of the library is skipped (the one exception launches a browser)."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import seqbook

#: examples that need something a test machine may not have, with the reason
ALLOWED_SKIPS = {"seqbook.book.browser": "starts a headless Chromium"}


def _modules():
    names = []
    for info in pkgutil.walk_packages(seqbook.__path__, "seqbook."):
        if info.name != "seqbook.__main__":
            names.append(info.name)
    return sorted(names)


MODULES = _modules()


def test_the_walk_finds_the_library():
    for name in ("seqbook.nn.reference", "seqbook.loop.hooks", "seqbook.analysis.probes"):
        assert name in MODULES


@pytest.mark.parametrize("name", MODULES)
def test_no_example_is_skipped(name):
    module = importlib.import_module(name)
    skipped = [
        f"{t.name}:{ex.lineno}"
        for t in doctest.DocTestFinder().find(module)
        for ex in t.examples
        if ex.options.get(doctest.SKIP)
    ]
    if name in ALLOWED_SKIPS:  # the scan sees a skip where there is one (and the list is not stale)
        assert skipped, f"{name} no longer skips an example: drop it from ALLOWED_SKIPS"
        return
    assert not skipped, f"{name} skips examples {skipped}; make them run (or name the reason here)"


@pytest.mark.parametrize("package", ["nn", "loop", "analysis", "selforg", "dynamics"])
def test_every_package_has_runnable_examples(package):
    names = [n for n in MODULES if n == f"seqbook.{package}" or n.startswith(f"seqbook.{package}.")]
    n_examples = sum(
        len(t.examples)
        for n in names
        for t in doctest.DocTestFinder().find(importlib.import_module(n))
    )
    assert n_examples >= 3, f"seqbook.{package}: {n_examples} examples"
