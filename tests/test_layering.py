"""The house drawn from the imports has no arrow running up (a static scan of every import).

``nn`` knows no robot, ``robots`` no network, ``tasks`` (the tutors) no network and no loop;
``loop`` sits above all three; ``viz`` is drawn from, never drawn on: no library layer imports it
(an experiment may, lazily, to *display* its claims table). The scan reads the source with
:mod:`ast`, so an import hidden in a function counts too; the one tolerated exception is the
documented re-export stub ``seqbook.robots.mobile_objects.__getattr__`` (``tutor`` moved to
``seqbook.tasks.objects``), and only because it imports lazily, inside that function.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "seqbook"

#: layer -> the seqbook packages it must never import
FORBIDDEN: dict[str, set[str]] = {
    "nn": {"robots", "tasks", "loop", "viz", "experiments", "exercises", "dynamics", "selforg"},
    "robots": {"nn", "tasks", "loop", "viz", "experiments", "exercises"},
    "tasks": {"nn", "loop", "viz", "experiments", "exercises"},
    "loop": {"viz", "experiments", "exercises"},
    "analysis": {"nn", "robots", "tasks", "loop", "viz", "experiments", "exercises"},
    "dynamics": {"robots", "tasks", "loop", "viz", "experiments", "exercises"},
    "selforg": {"nn", "robots", "tasks", "loop", "viz", "experiments", "exercises"},
    "evolve": {"nn", "tasks", "loop", "viz", "experiments", "exercises"},
    "compare": {"viz", "experiments", "exercises"},
}
#: modules at the bottom that no layer file may pull upward from
SHARED_BOTTOM = ("_checks.py", "config.py", "io.py", "parallel.py", "_source.py")
#: (file, function, imported package): imports tolerated because they are lazy re-export stubs
LAZY_STUBS = {("robots/mobile_objects.py", "__getattr__", "tasks")}


def _imports(path: Path, root: Path = ROOT):
    """``(imported seqbook package, enclosing function or None, line)`` for every import."""
    tree = ast.parse(path.read_text(), filename=str(path))
    found = []

    def visit(node, func):
        for child in ast.iter_child_nodes(node):
            inner = (
                child.name if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)) else func
            )
            names = []
            if isinstance(child, ast.Import):
                names = [a.name for a in child.names]
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    pkg = path.relative_to(root).parts[: -child.level]
                    base = ".".join(("seqbook", *pkg, *([child.module] if child.module else [])))
                    names = [base] if child.module else [f"{base}.{a.name}" for a in child.names]
                elif child.module == "seqbook":
                    names = [f"seqbook.{a.name}" for a in child.names]
                elif child.module:
                    names = [child.module]
            for n in names:
                parts = n.split(".")
                if parts[0] == "seqbook" and len(parts) > 1:
                    found.append((parts[1], func, child.lineno))
            visit(child, inner)

    visit(tree, None)
    return found


def _violations(layer: str, root: Path = ROOT) -> list[str]:
    bad = []
    for path in sorted((root / layer).rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        for pkg, func, line in _imports(path, root):
            if pkg in FORBIDDEN[layer] and (rel, func, pkg) not in LAZY_STUBS:
                where = f" (inside {func}())" if func else ""
                bad.append(f"{rel}:{line} imports seqbook.{pkg}{where}")
    return bad


@pytest.mark.parametrize("layer", sorted(FORBIDDEN))
def test_no_import_runs_up_the_house(layer):
    assert (ROOT / layer).is_dir()
    bad = _violations(layer)
    assert not bad, f"seqbook.{layer} imports a layer above it:\n" + "\n".join(bad)


def test_the_bottom_modules_import_no_layer():
    layers = set(FORBIDDEN) | {"viz", "experiments", "exercises", "book"}
    bad = []
    for name in SHARED_BOTTOM:
        for pkg, _, line in _imports(ROOT / name):
            if pkg in layers:
                bad.append(f"{name}:{line} imports seqbook.{pkg}")
    assert not bad, bad


def test_viz_is_imported_only_lazily_by_experiments_and_not_at_all_below():
    """``viz`` computes nothing a test needs: nothing but the chapters' display code reaches it."""
    bad = []
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        top = rel.split("/")[0].removesuffix(".py")
        if top in ("viz", "exercises", "book", "cli", "autograde", "__init__", "__main__"):
            continue
        for pkg, func, line in _imports(path):
            if pkg == "viz" and not (top == "experiments" and func is not None):
                bad.append(f"{rel}:{line}")
    assert not bad, f"imports of seqbook.viz outside a display function: {bad}"


def test_the_tolerated_stub_is_lazy_and_the_scan_sees_it():
    """The one tolerated arrow is inside a function; moved to module level it would be caught."""
    path = ROOT / "robots" / "mobile_objects.py"
    found = [(pkg, func) for pkg, func, _ in _imports(path) if pkg == "tasks"]
    assert found == [("tasks", "__getattr__")], found


def test_the_scan_catches_an_upward_import(tmp_path):
    fake = tmp_path / "seqbook"
    (fake / "nn").mkdir(parents=True)
    (fake / "nn" / "bad.py").write_text(
        "import numpy as np\n"
        "from seqbook.robots.humanoid import HumanoidWorld\n"
        "def f():\n    from seqbook import loop\n"
        "from .. import tasks\n"
    )
    bad = _violations("nn", root=fake)
    assert len(bad) == 3, bad
    assert "imports seqbook.robots" in bad[0] and "inside f()" in bad[1] and "tasks" in bad[2]
