"""Writing a walk's files: trajectory.csv, summary.json, path.png, walk.mp4."""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt

from ..io import write_json
from .walk import WalkResult


#: Body colour of each gait in a scheduled walk's video (blended through transitions).
GAIT_COLOURS = {"wave": (0.2, 0.45, 0.85, 1.0), "ripple": (0.2, 0.7, 0.35, 1.0), "tripod": (0.9, 0.5, 0.1, 1.0),
                None: (0.5, 0.5, 0.5, 1.0)}


def schedule_colours(frames):
    """t -> RGBA of the body: each keyframe's gait colour, blended over its transition."""
    import numpy as np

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


def write_outputs(result: WalkResult, out: Path, progress: bool = False) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    cfg = result.config
    result.trajectory.to_csv(out / "trajectory.csv")
    files = ["trajectory.csv", "summary.json", "path.png"]
    if cfg.video.video:
        from ..video import RenderSettings, render_video
        info = render_video(result.model, result.trajectory, out / "walk.mp4", fps=cfg.video.fps,
                            playback_speed=cfg.video.playback_speed,
                            settings=RenderSettings(cfg.video.width, cfg.video.height, cfg.video.quality),
                            ground_height=cfg.terrain.height_at, progress=progress,
                            body_rgba=schedule_colours(cfg.schedule) if cfg.schedule else None)
        result.summary["video"] = info
        files.append("walk.mp4")
    from ..analysis.report import analyze_run
    from ..errors import HexcpgError
    try:
        files += analyze_run(result.trajectory, out, result.summary, print_table=False)
    except HexcpgError as e:  # a walk that fell or is too short still keeps its files
        result.summary["gait"] = {"error": str(e)}
    from ..figures.path import path_figure
    gait = cfg.circuit.get("gait") or f"phase {cfg.circuit.get('phase', '?')}"
    turning = not cfg.turn_schedule and cfg.circuit.get("turn", 0) != 0  # one circle only for a constant turn
    circle = result.summary.get("gait", {}).get("circle") if turning else None
    fig = path_figure(result.trajectory, cfg.terrain, circle=circle,
                      title=f"{gait}: body path (pen) and foot marks, {result.summary['mean_forward_speed_m_s']:.3f} m/s")
    fig.savefig(out / "path.png", dpi=110)
    plt.close(fig)
    write_json(out / "summary.json", result.summary)
    result.summary["files"] = files
    return result.summary
