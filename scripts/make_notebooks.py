"""Write examples/*.ipynb, one notebook per investigation of the seed's
worksheet, from their sources in examples/source/*.md, and execute them so
they are committed with their outputs (printed tables and inline plots).

A source is Markdown: each fenced ```python block is a code cell, the text
between blocks a markdown cell.  Edit the source, rerun, commit both:

    .venv/bin/python scripts/make_notebooks.py            # write and execute every notebook
    .venv/bin/python scripts/make_notebooks.py 03         # only those whose name starts with 03
    .venv/bin/python scripts/make_notebooks.py --check    # exit 1 if a notebook's cells differ from its source
"""
from __future__ import annotations

import re
import sys
import tempfile
import time
from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ROOT / "examples" / "source"
#: Each notebook's page on the docs site is generated from the executed notebook when the site is built
#: (docs/hooks.py); the file kept here stands in for it in the repository, so links to it resolve there too.
PAGES = ROOT / "docs" / "notebooks"
FENCE = re.compile(r"^```python\n(.*?)^```\s*$", re.S | re.M)
KERNEL = {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}}


def cells_of(text: str) -> list[tuple[str, str]]:
    """[(kind, source)] of a notebook source, in order."""
    cells, pos = [], 0
    for m in FENCE.finditer(text):
        prose = text[pos:m.start()].strip()
        if prose:
            cells.append(("markdown", prose))
        cells.append(("code", m.group(1).rstrip()))
        pos = m.end()
    if text[pos:].strip():
        cells.append(("markdown", text[pos:].strip()))
    return cells


def build(source: Path) -> nbformat.NotebookNode:
    nb = new_notebook(cells=[new_markdown_cell(s) if k == "markdown" else new_code_cell(s)
                             for k, s in cells_of(source.read_text(encoding="utf-8"))], metadata=dict(KERNEL))
    for i, cell in enumerate(nb.cells):  # stable ids, so a rerun changes only what changed
        cell["id"] = f"{source.stem[:2]}-cell-{i:02d}"
    return nb


def execute(nb: nbformat.NotebookNode) -> float:
    import nbclient

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as work:  # a notebook's files land here, not in the repository
        nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                resources={"metadata": {"path": work}}).execute()
    for cell in nb.cells:  # outputs only: no execution timestamps in the committed file
        cell.get("metadata", {}).pop("execution", None)
    return time.perf_counter() - t0


def main(argv: list[str]) -> int:
    check = "--check" in argv
    wanted = [a for a in argv if not a.startswith("--")]
    bad = 0
    for source in sorted(SOURCES.glob("*.md")):
        if wanted and not any(source.stem.startswith(w) for w in wanted):
            continue
        target = ROOT / "examples" / f"{source.stem}.ipynb"
        nb = build(source)
        stub = PAGES / f"{source.stem}.md"
        stub_text = (f"# {nb.cells[0].source.splitlines()[0].lstrip('# ')}\n\nThis page is the notebook "
                     f"`examples/{target.name}` as executed; the documentation site shows it here in full (its text, "
                     f"code, printed output and plots) when it is built (`mkdocs build`).\n")
        if check:
            if not stub.exists() or stub.read_text(encoding="utf-8") != stub_text:
                print(f"docs/notebooks/{stub.name} is missing or stale: rerun scripts/make_notebooks.py")
                bad = 1
            old = nbformat.read(target, as_version=4) if target.exists() else None
            same = old is not None and [(c.cell_type, c.source) for c in old.cells] == \
                [(c.cell_type, c.source) for c in nb.cells]
            if not same:
                print(f"examples/{target.name} differs from its source: rerun scripts/make_notebooks.py")
                bad = 1
            continue
        try:
            wall = execute(nb)
        except Exception as e:  # a failing cell: its error in one line, the notebook not written
            print(f"examples/{target.name}: {type(e).__name__}: {str(e).strip().splitlines()[-1]}")
            bad = 1
            continue
        nbformat.write(nb, target)
        PAGES.mkdir(exist_ok=True)
        stub.write_text(stub_text, encoding="utf-8")
        print(f"wrote examples/{target.name} (executed in {wall:.1f} s)")
    return bad


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
