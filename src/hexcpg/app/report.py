"""`hexcpg analyze`: the gait analysis of a run folder, as files and a table."""
from __future__ import annotations

from pathlib import Path


from ..analysis.metrics import formatted, gait_document, leg_table, metric_values
from ..analysis.results import WalkAnalysis, analyze_walk
from ..core.errors import HexcpgError
from ..core.files import write_json
from ..core.folders import check_writable, rewriting
from ..core.trajectory import Trajectory
from .figures.gait import gait_figure, phases_figure
from .figures.pool import Drawing, draw
from .run_files import load_run


def write_gait_files(traj: Trajectory, a: WalkAnalysis, out: Path, summary: dict,
                     drawings: list[Drawing] | None = None) -> list[str]:
    """gait.json (from the metric registry), gait.png and phases.png for a
    walk with a gait analysis.  With ``drawings``, the figures may still be
    being drawn (figures_in_parallel) when this returns: their Drawing is
    appended there, to be waited for; without, they are written here."""
    res = a.gait
    p = summary["parameters"]
    targets = summary.get("target_phases_deg") or {}
    freq = summary.get("circuit_resolved", {}).get("freq")
    write_json(out / "gait.json", gait_document(a))
    period = 1.0 / freq if freq else res["stride_period_s"]
    sched = p.get("schedule") or []
    marks = [(f["time"], f["time"] + f["transition"]) for f in sched[1:]]
    pending = [draw(gait_figure, out / "gait.png", t=traj.t, contact=traj.contact, target_phases=targets,
                    target_duty=res["target_duty_factor"], period=period, measured_label=f"(class: {res['class']})",
                    schedule_marks=marks, window=traj.t[-1] - traj.t[0] if sched else 4.0,
                    classes=a.class_over_time if sched else None, legs=traj.legs),
               draw(phases_figure, out / "phases.png", measured={leg: res["legs"][leg]["phase_deg"] for leg in traj.legs},
                    target=targets, title=f"Measured phase behind LF [deg] (target); class {res['class']}")]
    if drawings is None:
        for d in pending:
            d.wait()
    else:
        drawings += pending
    return ["gait.json", "gait.png", "phases.png"]


def print_gait_table(a: WalkAnalysis) -> None:
    """The per-leg table and the headline gait metrics, formatted by the registry."""
    m, res = metric_values(a), a.gait
    print("\n".join(leg_table(a)))
    print(f"speed {formatted('speed', m['speed'])} ({formatted('speed_bl', m['speed_bl'])}), "
          f"no-slip {formatted('no_slip_speed', m['no_slip_speed'])}, slip ratio {formatted('slip', m['slip'])}, "
          f"cost of transport {formatted('cot', m['cot'])}")
    print(f"class {m['gait_class']} (distance {formatted('class_distance', m['class_distance'])}; "
          + ", ".join(f"{k} {v:.0f}" for k, v in res["class_distances_deg"].items()) + ")")


def analyze_folder(folder: Path) -> WalkAnalysis:
    """Re-analyse a run folder from its trajectory.csv and config.toml;
    rewrite its gait files and summary."""
    folder = Path(folder)
    summary, cfg, traj = load_run(folder, gait=False)  # gait.json is what it writes
    check_writable(folder, "the run folder")  # before the analysis, not after it
    a = analyze_walk(traj, cfg, summary.get("target_phases_deg") or {}, summary["robot_mass_kg"])
    if not a.gait:
        raise HexcpgError(a.gait_error)
    with rewriting(folder, ["summary.json"]) as rewritten:
        files = write_gait_files(traj, a, folder, summary)
        rewritten += files
        summary["gait"] = a.short()
        summary["metrics"] = metric_values(a)
        if a.climb:
            summary["climb"] = a.climb
        write_json(folder / "summary.json", summary)  # the trajectory and config are unchanged
    print_gait_table(a)
    print(f"wrote {folder}/: {', '.join(files)}")
    return a
