"""The example notebooks (notebooks/*.ipynb) are stored without outputs: no
outputs, no execution counts, no widget state, so a diff shows only what a person
changed and the repository holds no stale results. CI executes them
(``python -m pytest --nbmake notebooks`` in .ci/run); clear a notebook before
committing it (``jupyter nbconvert --clear-output --inplace notebooks/*.ipynb``)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 3, NOTEBOOKS


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_is_stripped(path: Path):
    nb = json.loads(path.read_text(encoding="utf-8"))
    assert nb["nbformat"] == 4
    dirty = []
    for k, cell in enumerate(nb["cells"]):
        if cell["cell_type"] != "code":
            continue
        if cell.get("outputs"):
            dirty.append(f"cell {k}: {len(cell['outputs'])} outputs")
        if cell.get("execution_count") is not None:
            dirty.append(f"cell {k}: execution_count {cell['execution_count']}")
    assert not dirty, f"{path.name} is not stripped: {dirty}"
    assert "widgets" not in nb.get("metadata", {}), f"{path.name} holds widget state"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_is_valid_and_runs_on_the_python_kernel(path: Path):
    nbformat = pytest.importorskip("nbformat")
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    assert nb.metadata["kernelspec"]["name"] == "python3"


def test_notebooks_are_listed_in_the_docs():
    index = (ROOT / "docs" / "index.md").read_text(encoding="utf-8")
    for path in NOTEBOOKS:
        assert path.name in index, f"docs/index.md does not list {path.name}"
