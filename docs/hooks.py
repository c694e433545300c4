"""MkDocs hook: the command-line page shows every command's --help as the
installed hexcpg prints it, so the page cannot drift from the code."""
from __future__ import annotations

import contextlib
import io

MARK = "<!-- hexcpg-cli-help -->"


def on_page_markdown(markdown: str, page, config, files) -> str:
    if MARK not in markdown:
        return markdown
    from hexcpg.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    parts = []
    for name, cmd in sub.choices.items():
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            cmd.print_help()
        parts.append(f"## hexcpg {name}\n\n```text\n{buf.getvalue().rstrip()}\n```\n")
    return markdown.replace(MARK, "\n".join(parts))
