"""Writing a walk's run folder: trajectory.csv, config.toml, summary.json,
path.png, gait.json, gait.png, phases.png and walk.mp4."""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from ..core.files import save_figure, write_json, write_text
from .config_file import config_toml
from .figures.path import path_figure
from .report import write_gait_files
from .versions import software_versions
from .video import RenderSettings, render_video
from .runs import WalkResult

#: Body colour of each gait in a scheduled walk's video (blended through transitions).
GAIT_COLOURS = {"wave": (0.2, 0.45, 0.85, 1.0), "ripple": (0.2, 0.7, 0.35, 1.0), "tripod": (0.9, 0.5, 0.1, 1.0),
                None: (0.5, 0.5, 0.5, 1.0)}
CONFIG_FILE = "config.toml"


def schedule_colours(frames):
    """t -> RGBA of the body: each keyframe's gait colour, blended over its transition."""
    cols = [np.array(GAIT_COLOURS.get(f.gait, GAIT_COLOURS[None])) for f in frames]

    def at(t: float):
        c = cols[0]
        for f, col in zip(frames[1:], cols[1:]):
            if t < f.time:
                break
            a = 1.0 if f.transition <= 0 else min(1.0, (t - f.time) / f.transition)
            c = (1 - a) * c + a * col
        return c

    return at


def write_run(result: WalkResult, out: Path, progress: bool = False) -> dict:
    """Write every file of the run into ``out``; returns the summary (with
    the list of files written)."""
    out.mkdir(parents=True, exist_ok=True)
    cfg, summary = result.config, result.summary
    result.trajectory.to_csv(out / "trajectory.csv")
    write_text(out / CONFIG_FILE, config_toml(cfg, {"written by": "hexcpg walk; hexcpg walk --config "
                                                                  "THIS_FILE reproduces the run",
                                                    **software_versions()}))
    files = ["trajectory.csv", CONFIG_FILE, "summary.json", "path.png"]
    if cfg.video.video:
        v = cfg.video
        summary["video"] = render_video(result.model, result.trajectory, out / "walk.mp4", fps=v.fps,
                                        playback_speed=v.playback_speed,
                                        settings=RenderSettings(v.width, v.height, v.quality),
                                        ground_height=cfg.terrain.height_at, progress=progress,
                                        body_rgba=schedule_colours(cfg.schedule) if cfg.schedule else None)
        files.append("walk.mp4")
    if result.analysis.gait:
        files += write_gait_files(result.trajectory, result.analysis.gait, out, summary)
    gait = cfg.gait or f"phase {cfg.circuit.get('phase', '?')}"
    turning = not cfg.turn_schedule and cfg.circuit.get("turn", 0) != 0  # one circle only for a constant turn
    circle = summary["gait"].get("circle") if turning else None
    fig = path_figure(result.trajectory, cfg.terrain, circle=circle,
                      title=f"{gait}: body path (pen) and foot marks, {summary['mean_forward_speed_m_s']:.3f} m/s")
    save_figure(fig, out / "path.png")
    plt.close(fig)
    write_json(out / "summary.json", summary)
    summary["files"] = files
    return summary
