"""MkDocs hooks: pages generated from the code and the notebooks, so the
site cannot drift from them.

- ``<!-- hexcpg-cli-help -->``: every command's --help as hexcpg prints it.
- ``<!-- hexcpg-walk-options -->``: every walk option (flag, unit, default,
  range, help) from the one declaration each option has.
- ``examples/*.ipynb`` become pages under ``notebooks/`` (their markdown,
  code, printed output and images, as committed executed).
- A raw ``<img src="img/...">`` (kept in the pages so they also read on a
  repository page) becomes a Markdown image, so MkDocs checks and rewrites
  its path like any other link.
"""
from __future__ import annotations

import base64
import contextlib
import html
import io
import json
import re
from pathlib import Path

CLI_MARK = "<!-- hexcpg-cli-help -->"
OPTIONS_MARK = "<!-- hexcpg-walk-options -->"
ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
RAW_IMG = re.compile(r'<img src="([^":]+?)"(?: width="(\d+%)")?\s*/?>')


def _cli_help() -> str:
    from hexcpg.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    parts = []
    for name, cmd in sub.choices.items():
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            cmd.print_help()
        parts.append(f"## hexcpg {name}\n\n```text\n{buf.getvalue().rstrip()}\n```\n")
    return "\n".join(parts)


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _walk_options() -> str:
    from hexcpg.robot.arenas import DEFAULTS, OWNERS
    from hexcpg.sim.config import OPTIONS

    rows = ["| option (flag) | table | unit | default | range | what it is |", "| --- | --- | --- | --- | --- | --- |"]
    for o in OPTIONS.values():
        default = o.default_display()
        owners = OWNERS.get(o.name)
        if owners and len(DEFAULTS.get(o.name, {})) > 1:  # a terrain option with per-terrain defaults
            default = ", ".join(f"{t}: {v:g}" if isinstance(v, float) else f"{t}: {v}"
                                for t, v in DEFAULTS[o.name].items())
        rng = o.range_text() or ("time-value pairs" if o.type is list else "any")
        unit = "" if o.unit in ("", "-") else o.unit
        rows.append(f"| `{o.name}` (`{o.flag}`) | {o.table} | {_cell(unit)} | {_cell(default)} | {_cell(rng)} "
                    f"| {_cell(o.help)} |")
    return "\n".join(rows) + "\n"


def on_page_markdown(markdown: str, page, config, files) -> str:
    if CLI_MARK in markdown:
        markdown = markdown.replace(CLI_MARK, _cli_help())
    if OPTIONS_MARK in markdown:
        markdown = markdown.replace(OPTIONS_MARK, _walk_options())
    return RAW_IMG.sub(lambda m: f"![]({m.group(1)})" + (f'{{ width="{m.group(2)}" }}' if m.group(2) else ""),
                       markdown)


# -- notebooks -----------------------------------------------------------

def notebook_page(path: Path) -> tuple[str, dict[str, bytes]]:
    """(markdown, {image name: PNG bytes}) of one executed notebook."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    out, images = [], {}
    src_link = f"`examples/{path.name}` in the repository"
    for i, cell in enumerate(nb.get("cells", [])):
        source = "".join(cell.get("source", []))
        if cell.get("cell_type") == "markdown":
            out.append(source)
            if i == 0:
                out.append(f"*This page is the notebook {src_link}, executed as committed.*")
            continue
        if cell.get("cell_type") != "code":
            continue
        out.append(f"```python\n{source}\n```")
        for j, o in enumerate(cell.get("outputs", [])):
            kind = o.get("output_type")
            if kind == "stream":
                out.append("```text\n" + "".join(o.get("text", [])).rstrip() + "\n```")
            elif kind in ("execute_result", "display_data"):
                data = o.get("data", {})
                if "image/png" in data:
                    name = f"{path.stem}-{i}-{j}.png"
                    images[name] = base64.b64decode("".join(data["image/png"]))
                    out.append(f"![output of cell {i}]({name})")
                elif "text/plain" in data:
                    out.append("```text\n" + "".join(data["text/plain"]).rstrip() + "\n```")
            elif kind == "error":
                out.append("```text\n" + html.escape(o.get("ename", "") + ": " + o.get("evalue", "")) + "\n```")
    return "\n\n".join(out) + "\n", images


def on_files(files, config):
    from mkdocs.structure.files import File

    for path in sorted(EXAMPLES.glob("*.ipynb")):
        markdown, images = notebook_page(path)
        stand_in = files.get_file_from_path(f"notebooks/{path.stem}.md")  # the repository's pointer page
        if stand_in is not None:
            files.remove(stand_in)
        files.append(File.generated(config, f"notebooks/{path.stem}.md", content=markdown))
        for name, data in images.items():
            files.append(File.generated(config, f"notebooks/{name}", content=data))
    return files
