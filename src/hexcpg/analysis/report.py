"""`hexcpg analyze`: the gait analysis of a run folder, as files and a table."""
from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib.pyplot as plt

from ..circuit.spec import LEGS
from ..errors import HexcpgError
from ..io import write_json
from .gait import analyze, commanded_duty


def climb_result(traj, summary: dict) -> dict | None:
    """The climbing result for a ramp or steps walk (None on flat ground)."""
    from ..robot.config import TerrainConfig
    from .turning import climb_metrics
    p = summary["parameters"]
    return climb_metrics(traj, TerrainConfig(**p["terrain"]), p["robot"]["body_length"])


def gait_results(traj, summary: dict):
    """(gait.json's content, the GaitAnalysis) for a walk, from its summary's
    parameters: the metrics, turning, climbing, class over time and target
    duty.  Pure: the one place both ``hexcpg analyze`` and sweeps get them."""
    from .gait import class_over_time
    from .turning import turning_metrics
    p = summary["parameters"]
    targets = summary.get("target_phases_deg") or {}
    ga = analyze(traj, settle=p["run"]["settle"], mass=summary["robot_mass_kg"],
                 body_length=p["robot"]["body_length"], target_phases=targets)
    res = ga.as_dict()
    res["turning"] = turning_metrics(traj, p["run"]["settle"], ga.body["stride_period_s"], ga.per_leg)
    climb = climb_result(traj, summary)
    if climb:
        res["climb"] = climb
    res["class_over_time"] = class_over_time(traj, window=max(3.0, 3.0 * ga.body["stride_period_s"]), step=0.5)
    amp = math.sqrt(p.get("circuit_resolved", {}).get("mu") or 2.25)
    res["target_duty_factor"] = round(commanded_duty(p["mapping"]["foot_offset"], p["mapping"]["foot_scale"],
                                                     p["robot"]["foot_range"], amp), 4)
    res["target_duty_rule"] = "fraction of the cycle the foot is commanded fully down"
    return res, ga


def analyze_run(traj, out: Path, summary: dict, print_table: bool = True) -> list[str]:
    """Analyse ``traj`` with the parameters in ``summary``; write gait.json,
    gait.png and phases.png into ``out``; add the key figures to summary."""
    p = summary["parameters"]
    targets = summary.get("target_phases_deg") or {}
    circ = p.get("circuit_resolved", {})
    res, ga = gait_results(traj, summary)
    tduty = res["target_duty_factor"]
    climb = res.get("climb")
    write_json(out / "gait.json", res)
    from ..figures.gait import gait_figure, phases_figure
    period = 1.0 / circ["freq"] if circ.get("freq") else ga.body["stride_period_s"]
    sched = p.get("schedule") or []
    marks = [(f["time"], f["time"] + f["transition"]) for f in sched[1:]]
    fig = gait_figure(traj.t, traj.contact, targets, tduty, period,
                      measured_label=f"(class: {ga.gait_class})", schedule_marks=marks,
                      window=traj.t[-1] - traj.t[0] if sched else 4.0, classes=res["class_over_time"] if sched else None)
    fig.savefig(out / "gait.png", dpi=110)
    plt.close(fig)
    fig = phases_figure({l: ga.per_leg[l]["phase_deg"] for l in LEGS}, targets,
                        title=f"Measured phase behind LF [deg] (target); class {ga.gait_class}")
    fig.savefig(out / "phases.png", dpi=110)
    plt.close(fig)
    summary["gait"] = {"class": ga.gait_class, "class_distance_deg": round(ga.class_distance, 2),
                       "slip_ratio": res["slip_ratio"], "cost_of_transport": res["cost_of_transport"],
                       "duty_factor_mean": res["duty_factor_mean"], "radius_m": res["turning"]["radius_m"],
                       "yaw_rate_deg_s": res["turning"]["yaw_rate_deg_s"],
                       "circle": res["turning"]["circle"] if res["turning"]["radius_m"] else None}
    if climb:
        summary["climb"] = climb
    if print_table:
        print_gait_table(res)
    return ["gait.json", "gait.png", "phases.png"]


def print_gait_table(res: dict) -> None:
    print(f"{'leg':<4}{'freq [Hz]':>10}{'duty':>7}{'phase':>8}{'target':>8}{'error':>8}{'spread':>8}"
          f"{'stroke [m]':>11}{'strides':>8}")
    for leg in LEGS:
        r = res["legs"][leg]
        tgt = "-" if r["target_phase_deg"] is None else f"{r['target_phase_deg']:.0f}"
        err = "-" if r["phase_error_deg"] is None else f"{r['phase_error_deg']:+.1f}"
        print(f"{leg:<4}{r['stride_frequency_hz']:>10.3f}{r['duty_factor']:>7.3f}{r['phase_deg']:>8.1f}{tgt:>8}"
              f"{err:>8}{r['phase_spread_deg']:>8.1f}{r['stance_stroke_m']:>11.4f}{r['strides']:>8d}")
    print(f"speed {res['mean_forward_speed_m_s']:.4f} m/s ({res['mean_forward_speed_body_lengths_s']:.3f} BL/s), "
          f"no-slip {res['kinematic_speed_m_s']:.4f} m/s, slip ratio {res['slip_ratio']}, "
          f"cost of transport {res['cost_of_transport']}")
    print(f"class {res['class']} (distance {res['class_distance_deg']:.1f} deg; "
          + ", ".join(f"{k} {v:.0f}" for k, v in res["class_distances_deg"].items()) + ")")


def analyze_folder(folder: Path) -> dict:
    from ..sim.trajectory import Trajectory
    folder = Path(folder)
    if not (folder / "trajectory.csv").exists():
        raise HexcpgError(f"{folder} has no trajectory.csv (run hexcpg walk --out {folder} first)")
    try:
        summary = json.loads((folder / "summary.json").read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        raise HexcpgError(f"{folder}/summary.json is missing or not valid JSON") from None
    traj = Trajectory.from_csv(folder / "trajectory.csv")
    files = analyze_run(traj, folder, summary, print_table=True)
    write_json(folder / "summary.json", summary)
    print(f"wrote {folder}/: {', '.join(files)}")
    return summary
