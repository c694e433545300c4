"""``hexcpg.walk``: simulate, analyse and (with ``out``) write a run folder."""
from __future__ import annotations

from pathlib import Path

from ..sim.config import resolve
from .run_folder import check_out, write_run
from .runs import WalkResult, run_walk

__all__ = ["WalkResult", "walk"]


def walk(out: str | Path | None = None, *, progress: bool = False, overwrite: bool = False,
         **options) -> WalkResult:
    """Simulate the robot walking and analyse it; with ``out``, also write
    the run folder (trajectory.csv, config.toml, summary.json, path.png, the
    gait analysis, viewer.html and, unless video=False, walk.mp4).  A folder
    that already holds a run is refused unless ``overwrite``.  Options are
    those of ``hexcpg walk`` (see `hexcpg.sim.config.OPTIONS`)."""
    cfg = resolve(**options)
    if out is not None:
        out = check_out(out, overwrite)  # before the walk, not after it
    result = run_walk(cfg, progress=progress)
    if out is not None:
        write_run(result, Path(out), progress=progress, overwrite=overwrite)
        result.folder = Path(out)
    return result
