"""`hexcpg walk`, `hexcpg model` and `hexcpg analyze`."""
from __future__ import annotations

import argparse
from pathlib import Path

from ..analysis.gait import irregular_reason
from ..analysis.metrics import BUILT_IN, BY_NAME, formatted, metric_values
from ..app.runs import WalkResult
from ..app.report import analyze_folder
from ..app.walk import walk
from ..core.files import safe_name, write_text
from ..core.folders import check_file_target
from ..robot.builder import build_spec
from ..sim.config import resolve
from .commands import HELP
from .flags import add_option_flags, gather_options, out_folder

WALK_TABLES = ("circuit", "mapping", "controller", "robot", "terrain", "physics", "run", "video")


def print_summary(r: WalkResult, out: Path) -> None:
    """The walk's one-screen summary; every measured value through the metric registry."""
    s, m = r.summary, metric_values(r.analysis)
    p = s["parameters"]
    c = s["circuit_resolved"]
    phase = f"phase {c['phase']:g} deg, " if c.get("phase") is not None else ""
    print(f"hexcpg walk: {s['circuit_name']} circuit, gait {c.get('gait') or '-'}, "
          f"{phase}{c.get('freq'):.3g} Hz, terrain {p['terrain']['terrain']}, "
          f"{p['run']['duration']:g} s ({s['run']['mode']} loop, {s['run']['real_time_factor']}x real time)")
    print(f"  mean forward speed  {formatted('speed', m['speed'])} "
          f"({formatted('speed_bl', m['speed_bl'])}, after {s['settle_time_s']:g} s)")
    print(f"  distance            {formatted('distance', m['distance'])}, lateral drift "
          f"{formatted('drift', m['drift'])}, heading change {formatted('heading_change', m['heading_change'])}")
    if m["radius"] is not None:
        print(f"  turning             radius {formatted('radius', m['radius'])}, yaw rate "
              f"{formatted('yaw_rate', m['yaw_rate'])}, speed along the path {formatted('path_speed', m['path_speed'])}")
    bh = s.get("body_height_above_ground_m") or s["body_height_m"]
    where = "above the ground" if s.get("body_height_above_ground_m") else "(world z)"
    print(f"  body height         {bh['mean']:.4f} m {where} (min {bh['min']:.4f}, max {bh['max']:.4f}, "
          f"after {s['settle_time_s']:g} s)")
    print(f"  fell                {'yes at %.2f s (%s)' % (s['fall_time_s'], s['fall_reason']) if s['fell'] else 'no'}")
    climb = r.analysis.climb
    if climb:
        top = (f"reached the top at {climb['time_to_top_s']:.2f} s" if climb["reached_top"] else
               "did not reach the top")
        print(f"  obstacle            {top} ({climb['criterion']}); speed on it "
              f"{formatted('incline_speed', climb['incline_speed_m_s'])}")
    if r.analysis.gait is None:
        print(f"  gait analysis       none: {r.analysis.gait_error}")
    else:
        basis = " (along the path)" if m["radius"] is not None else ""
        print(f"  gait class          {m['gait_class']} (distance {formatted('class_distance', m['class_distance'])}), "
              f"slip ratio{basis} {formatted('slip', m['slip'])}, cost of transport {formatted('cot', m['cot'])}")
        why = irregular_reason(r.analysis.gait)
        if why:
            print(f"                      {why}")
        if m["slip"] is None and r.analysis.gait.get("slip_basis", "").startswith("none"):
            print(f"                      slip and cost: {r.analysis.gait['slip_basis']}")
    extra = [n for n in BY_NAME if n not in BUILT_IN]  # metrics registered from outside hexcpg
    if extra:
        print("  more metrics        " + ", ".join(f"{n} {formatted(n, m.get(n))}" for n in extra))
    if "video" in s:
        v = s["video"]
        print(f"  video               {v['frames']} frames {v['width']}x{v['height']}, "
              f"{v['render_ms_per_frame']:.1f} ms/frame ({v['quality']})")
    print(f"  wrote {out}/: {', '.join(s.get('files', []))}")


def default_out(opts: dict) -> Path:
    """runs/walk-WHAT: named after what was asked (gait or phase or circuit
    file, then turn and terrain when given)."""
    if opts.get("circuit") and str(opts["circuit"]).endswith(".toml"):
        what = Path(str(opts["circuit"])).stem
    elif opts.get("phase") is not None:
        what = f"phase{opts['phase']:g}"
    else:
        what = opts.get("gait") or "tripod"
    if opts.get("circuit") == "quadrature":
        what += "-quadrature"
    if opts.get("turn") or opts.get("turn_schedule"):
        what += f"-turn{opts['turn']:g}" if opts.get("turn") else "-turning"
    if opts.get("schedule"):
        what += "-scheduled"
    if opts.get("terrain") and opts["terrain"] != "flat":
        what += f"-{opts['terrain']}"
    return Path("runs") / safe_name(f"walk-{what}")


def _cmd_walk(a: argparse.Namespace) -> int:
    opts = gather_options(a)
    out = a.out or default_out(opts)
    r = walk(out, progress=True, overwrite=a.overwrite, **opts)
    print_summary(r, out)
    return 0


def _cmd_model(a: argparse.Namespace) -> int:
    check_file_target(a.out)
    cfg = resolve(**gather_options(a))
    spec = build_spec(cfg.robot, cfg.terrain, cfg.physics)
    spec.compile()
    write_text(a.out, spec.to_xml())
    print(f"wrote {a.out} (open it with: python -m mujoco.viewer --mjcf {a.out})")
    return 0


def _cmd_analyze(a: argparse.Namespace) -> int:
    analyze_folder(a.run)
    return 0


def register(sub) -> None:
    w = sub.add_parser("walk", help=HELP["walk"], description="Simulate the reference robot driven by a CPG circuit in MuJoCo and "
                       "write trajectory.csv, config.toml (reproduces the run), summary.json, path.png, the gait "
                       "analysis and walk.mp4. Units: s, m, rad unless a flag says degrees or Hz.",
                       allow_abbrev=False)
    add_option_flags(w, WALK_TABLES)
    w.add_argument("--out", type=out_folder, help="output folder (default runs/walk-WHAT, named after what was asked: "
                   "the gait, phase or circuit file, turn and terrain)")
    w.add_argument("--overwrite", action="store_true", help="replace a run already in --out (files that are not "
                   "hexcpg's are kept)")
    w.set_defaults(func=_cmd_walk)
    m = sub.add_parser("model", help=HELP["model"],
                       description="Build the robot on the terrain with these options and save the compiled "
                                   "MuJoCo model as MJCF XML (open it with python -m mujoco.viewer --mjcf FILE).",
                       allow_abbrev=False)
    add_option_flags(m, ("robot", "terrain", "physics"))
    m.add_argument("--out", type=Path, required=True, help="FILE.xml to write")
    m.set_defaults(func=_cmd_model)
    an = sub.add_parser("analyze", help=HELP["analyze"],
                        description="Read RUN/trajectory.csv, RUN/config.toml and RUN/summary.json; write the "
                                    "footfall diagram (gait.png), the phase picture (phases.png) and gait.json, "
                                    "and print the table.", allow_abbrev=False)
    an.add_argument("run", type=Path, help="a folder written by hexcpg walk")
    an.set_defaults(func=_cmd_analyze)
