"""`hexcpg view`: a walk's (or a sweep's) page for the browser."""
from __future__ import annotations

import argparse
import os
from pathlib import Path

from ..app.experiments.store import ResultStore
from ..app.viewer import write_viewer
from ..app.viewer.sweep import write_sweep_viewer
from ..core.errors import HexcpgError
from .commands import HELP


def _cmd_view(a: argparse.Namespace) -> int:
    folder = a.run
    if not folder.is_dir():
        raise HexcpgError(f"{folder} is not a folder (give a folder written by hexcpg walk or hexcpg sweep)")
    if (folder / ResultStore.FILE).exists() and not (folder / "trajectory.csv").exists():
        path, replays = write_sweep_viewer(folder, a.out)
        print(f"wrote {path} ({os.path.getsize(path) / 1e6:.2f} MB; {replays} point replays beside it)")
    else:
        path = write_viewer(folder, a.out)
        print(f"wrote {path} ({os.path.getsize(path) / 1e6:.2f} MB); open it in a browser, no network needed")
    return 0


def register(sub) -> None:
    v = sub.add_parser("view", help=HELP["view"],
                       description="Write RUN/viewer.html: the walk in 3D from the model's geometry with the body "
                                   "and foot pens, the footfall diagram, circuit traces and joint targets on one "
                                   "clock. On a sweep folder: a sortable table and a scatter of its points, and a "
                                   "replay page for each point whose trajectory was kept.", allow_abbrev=False)
    v.add_argument("run", type=Path, help="a folder written by hexcpg walk or hexcpg sweep")
    v.add_argument("--out", type=Path, help="the page to write (default RUN/viewer.html)")
    v.set_defaults(func=_cmd_view)
