"""The book's notebooks: committed clean, importing only the installed package, all listed."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CHAPTERS = ROOT / "chapters"
NOTEBOOKS = sorted(CHAPTERS.rglob("*.ipynb"))
MAIN = [p for p in NOTEBOOKS if p.parent == CHAPTERS]
SOLUTIONS = [p for p in NOTEBOOKS if p.parent.name == "solutions"]


def _ids(paths):
    return [str(p.relative_to(ROOT)) for p in paths]


def _load(path: Path) -> dict:
    with path.open(encoding="utf-8") as fh:
        return json.load(fh)


def _code(nb: dict) -> list[str]:
    return ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]


def test_there_are_chapters():
    assert (CHAPTERS / "00_preface.ipynb") in MAIN


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_no_outputs_and_python3_kernel(path):
    nb = _load(path)
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] != "code":
            continue
        assert not cell.get("outputs"), f"{path.name}: cell {i} has stored outputs"
        assert cell.get("execution_count") is None, f"{path.name}: cell {i} has an execution count"
    ks = nb.get("metadata", {}).get("kernelspec", {})
    assert ks.get("name") == "python3", f"{path.name}: kernelspec {ks!r}, expected python3"


_FORBIDDEN = [
    (re.compile(r"sys\.path"), "edits sys.path"),
    (re.compile(r"^\s*%run\b", re.M), "uses %run"),
    (re.compile(r"^\s*(from|import)\s+\.", re.M), "imports a local module"),
    (re.compile(r"os\.chdir"), "changes the working directory"),
]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_ids(NOTEBOOKS))
def test_imports_only_the_installed_package(path):
    for src in _code(_load(path)):
        for pattern, what in _FORBIDDEN:
            assert not pattern.search(src), f"{path.name} {what}: {src[:200]!r}"


@pytest.mark.parametrize("path", MAIN, ids=_ids(MAIN))
def test_listed_in_readme(path):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert f"chapters/{path.name}" in readme, f"{path.name} is missing from the README's table"


@pytest.mark.parametrize("path", MAIN, ids=_ids(MAIN))
def test_exercises_have_solutions(path):
    """A chapter that calls check(...) has a solutions notebook that checks the same ids."""
    ids = set(re.findall(r"check\(\s*[\"'](\d\d\.\d+)[\"']", "\n".join(_code(_load(path)))))
    if not ids:
        return
    sol = CHAPTERS / "solutions" / (path.stem + "_solutions.ipynb")
    assert sol.exists(), f"{path.name} has exercises {sorted(ids)} but no {sol.name}"
    sol_ids = set(re.findall(r"check\(\s*[\"'](\d\d\.\d+)[\"']", "\n".join(_code(_load(sol)))))
    assert ids <= sol_ids, f"{sol.name} does not check {sorted(ids - sol_ids)}"


@pytest.mark.parametrize("path", SOLUTIONS, ids=_ids(SOLUTIONS))
def test_solutions_belong_to_a_chapter(path):
    chapter = CHAPTERS / (path.stem.removesuffix("_solutions") + ".ipynb")
    assert chapter.exists(), f"{path.name} has no chapter {chapter.name}"
