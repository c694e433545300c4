"""Stills of the hybrid controller's reflexes for docs/img, with its
default reflex gains (the circuit feedback off, so that the offsets against
the open-loop targets are the reflexes' own): a stumble corrected (the front shins strike a 5 cm step: the
foot lifts, and the rear legs in stance rise, the climbing posture) and a
leg retraction over a gap of the benchmark's width (a stance foot finds no
ground: it is held up and brought back).  Each still is the first sample at which the reflex acts (its
offset against the same walk's open-loop targets) and one 0.3 s later.

    .venv/bin/python scripts/controller_stills.py --out docs/img
"""
from __future__ import annotations

import argparse
from pathlib import Path

import hexcpg  # first: it selects MuJoCo's headless OpenGL backend before mujoco loads

import matplotlib
import mujoco
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from hexcpg.app.video.render import RenderSettings, make_renderer  # noqa: E402
from hexcpg.control.feedback import GAIN_OWNER  # noqa: E402
from hexcpg.core.layout import LEGS  # noqa: E402

BASE = dict(gait="tripod", video=False, viewer=False, warmup=2.0, load_feedback=0.0, support_gating=0.0)


def first_action(kw: dict, reflex: dict, which: str):
    h = hexcpg.walk(**BASE, controller="hybrid", **kw, **reflex)
    cpg = {k: v for k, v in {**BASE, **kw}.items() if k not in GAIN_OWNER}  # the cpg takes no hybrid gain
    c = hexcpg.walk(**cpg, mode="closed")
    d = (h.trajectory.foot_target - c.trajectory.foot_target) if which == "foot" else (
        h.trajectory.hip_target - c.trajectory.hip_target)
    k, leg = np.argwhere(np.abs(d) > 1e-3)[0]
    return h, int(k), LEGS[int(leg)]


def render(model, traj, k: int, settings: RenderSettings) -> np.ndarray:
    r = make_renderer(model, settings)
    d = mujoco.MjData(model)
    d.qpos[:] = traj.qpos[k]
    mujoco.mj_forward(model, d)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = [traj.pos[k, 0] + 0.1, traj.pos[k, 1], 0.03]
    cam.distance, cam.azimuth, cam.elevation = 0.8, 90.0, -12.0
    r.update_scene(d, camera=cam)
    settings.apply_scene(r.scene)
    img = r.render()
    r.close()
    return img


def still(path: Path, title: str, result, k: int, leg: str) -> None:
    settings = RenderSettings(800, 500, "high")
    tr = result.trajectory
    k2 = min(k + 30, len(tr.t) - 1)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    for ax, kk, label in ((axes[0], k, f"t = {tr.t[k]:.2f} s: the reflex starts ({leg})"),
                          (axes[1], k2, f"t = {tr.t[k2]:.2f} s")):
        ax.imshow(render(result.model, tr, kk, settings))
        ax.set_title(label, fontsize=10)
        ax.axis("off")
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=200)
    plt.close(fig)
    print("wrote", path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("docs/img"))
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    r, k, leg = first_action(dict(terrain="steps", terrain_start=0.3, step_height=0.05, steps=1, duration=4.0),
                             {}, "foot")
    still(a.out / "hybrid-stumble.png", "stumbling correction: a shin strikes the step, the foot lifts; the rear legs "
          "in stance rise (climbing posture)", r, k, leg)
    # only the retraction moves a foot here: no stumbling correction or climbing posture
    r, k, leg = first_action(dict(terrain="gaps", terrain_start=0.4, field_length=1.0, duration=5.0),
                             dict(stumble_lift=0.0, tip_stumble=0.0, climb_drop=0.0), "foot")
    still(a.out / "hybrid-gap.png", "leg retraction: a stance foot finds no ground over the gap; it is held up and "
          "brought back", r, k, leg)


if __name__ == "__main__":
    main()
