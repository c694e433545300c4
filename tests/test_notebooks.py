"""Every notebook in examples/ runs from top to bottom without an error
(nbclient with this environment's kernel), in a few minutes at most."""
from __future__ import annotations

import time
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.ipynb"))


def test_there_is_a_notebook_per_investigation():
    assert len(EXAMPLES) == 7, EXAMPLES


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_notebook_runs(path, tmp_path):
    nbformat = pytest.importorskip("nbformat", reason="the test extra installs nbformat")
    nbclient = pytest.importorskip("nbclient", reason="the test extra installs nbclient")
    nb = nbformat.read(path, as_version=4)
    t0 = time.perf_counter()
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
                            ).execute()
    wall = time.perf_counter() - t0
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors
    assert any(c.get("outputs") for c in nb.cells if c.cell_type == "code")  # it printed or drew something
    source = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    if "plt." in source or ".plot(" in source or "_figure(" in source:  # it promises a plot: one shows inline
        images = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
                  if "image/png" in o.get("data", {})]
        assert images, f"{path.name} draws a figure but no image appeared (a backend forced on import?)"
    print(f"{path.name}: {wall:.1f} s")
