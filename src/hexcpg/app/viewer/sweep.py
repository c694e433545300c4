"""A sweep folder's page: its points as a sortable table and a scatter of
any two columns; each point whose trajectory was kept (--keep-trajectories)
gets its own replay page beside it, linked from the table."""
from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from ...analysis.metrics import BY_NAME
from ...core.errors import HexcpgError
from ...core.files import file_digest, write_json, write_text
from ...core.folders import check_inside, check_writable
from ...sim.config import resolve
from ..config_file import config_toml
from ..experiments.store import open_existing
from . import page, viewer_data


def sweep_data(folder: Path) -> dict:
    store = open_existing(folder)
    try:
        varied, rows = store.rows(with_ids=True)  # damaged rows are reported and left out
        full = store.full_metrics(with_ids=True)
        kept = {pid: m.get("trajectory_sha256") for pid, _p, m in full}
        params = {pid: p for pid, p, _m in full}
        stored = {pid: m for pid, _p, m in full}
        name = store.meta().get("name", folder.name)
    finally:
        store.close()
    metrics = ["status", "speed", "gait_class", "slip", "duty", "cot", "fell", "heading_change", "radius"]
    cols = ["point_id", *varied, *[m for m in metrics if m not in varied]]
    out_rows = []
    for r in rows:
        pid = r["point_id"]
        rec = {"point_id": pid, **{c: r.get(c) for c in cols if c != "point_id"}}
        csv = folder / "trajectories" / f"{pid}.csv"
        if kept.get(pid) and csv.exists():
            check_inside(folder, folder / "trajectories")
            check_inside(folder, csv)
            if file_digest(csv) != kept[pid]:
                raise HexcpgError(f"{csv} is not the trajectory the sweep recorded for point {pid} (its SHA-256 "
                                  "differs); rerun that point or remove the file")
            rec["replay"] = f"viewer-{pid}.html"
            rec["_params"] = params[pid]
            rec["_metrics"] = stored[pid]
        out_rows.append(rec)
    units = {c: BY_NAME[c].unit for c in cols if c in BY_NAME and BY_NAME[c].unit not in ("", "-")}
    numeric = [c for c in varied if any(isinstance(r.get(c), (int, float)) and not isinstance(r.get(c), bool)
                                        for r in out_rows)]
    return {"kind": "sweep", "title": f"hexcpg sweep {name}: {len(out_rows)} points", "columns": cols,
            "rows": out_rows, "units": units, "x": numeric[0] if numeric else None, "y": "speed"}


def write_sweep_viewer(folder: Path, out: Path | None = None) -> tuple[Path, int]:
    """sweep.html (default FOLDER/viewer.html) and a replay page per kept trajectory."""
    folder = Path(folder)
    data = sweep_data(folder)
    if out is None or any("_params" in r for r in data["rows"]):
        check_writable(folder, "the sweep folder")  # the page and the replays go there
    replays = 0
    for rec in data["rows"]:
        params, m = rec.pop("_params", None), rec.pop("_metrics", None) or {}
        if params is None:
            continue
        with tempfile.TemporaryDirectory() as tmp:  # a run folder for the point, from its stored options
            shutil.copy(folder / "trajectories" / f"{rec['point_id']}.csv", Path(tmp) / "trajectory.csv")
            write_text(Path(tmp) / "config.toml", config_toml(resolve(**params), {}))
            write_json(Path(tmp) / "gait.json", {"metrics": m})  # the page's results: the point's stored row
            summary = {"mean_forward_speed_m_s": m.get("speed"), "heading_change_deg": m.get("heading_change"),
                       "fell": m.get("fell")}
            write_text(folder / rec["replay"], page(viewer_data(Path(tmp), summary=summary)))  # checked above
            replays += 1
    target = Path(out) if out is not None else folder / "viewer.html"
    write_text(target, page(data))
    return target, replays
