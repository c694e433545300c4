"""Recompute the findings that docs/experiments.md and the README publish,
from the shipped sweeps' stores and a few direct walks, and write them to
docs/data/findings.json (the numbers the docs quote, each with how it was
measured).  Run the sweeps first (docs/experiments.md lists the commands):

    for e in gait-speeds gait-ranking oscillator-speed phase-scan mapping turning-radius oscillator-turning terrain gait-transition; do
        hexcpg sweep $e --out runs/$e -q; done
    .venv/bin/python scripts/findings.py --runs runs --out docs/data/findings.json

An outside check can rerun exactly this and compare.
"""
from __future__ import annotations

import argparse
import json
import logging
import math
import sqlite3
from pathlib import Path

import numpy as np
from scipy import stats

import hexcpg
from hexcpg.app.figures.sweep import wilson_interval
from hexcpg.app.studies.limits import climb_limit, climb_succeeds
from hexcpg.core.layout import LEGS


def counts(values) -> dict:
    """How often each value occurs, by value (a gait class, "-" for none)."""
    values = [v or "-" for v in values]
    return {v: values.count(v) for v in sorted(set(values))}


def rows(runs: Path, name: str) -> list[dict]:
    db = sqlite3.connect(runs / name / "results.sqlite")
    db.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in db.execute("select * from runs")]
    finally:
        db.close()


def _preset_walk(job) -> dict:
    gait, duration, seed = job
    logging.getLogger("hexcpg").setLevel(logging.ERROR)
    r = hexcpg.walk(gait=gait, duration=duration, seed=seed, video=False)
    g = r.analysis.gait
    return {"seed": seed, "speed_m_s": r.summary["mean_forward_speed_m_s"], "slip": g["slip_ratio"],
            "class": g["class"], "cot": g["cost_of_transport"],
            "duty": [g["legs"][leg]["duty_factor"] for leg in LEGS],
            "phase_deg": [g["legs"][leg]["phase_deg"] for leg in LEGS],
            "worst_phase_error_deg": max(abs(g["legs"][leg]["phase_error_deg"]) for leg in LEGS),
            "heading_change_deg": r.summary["heading_change_deg"],
            "touchdowns_per_cycle": [g["legs"][leg]["touchdowns_per_cycle"] for leg in LEGS]}


def presets() -> dict:
    """The README's gait table: 14 s and 20 s preset walks (analysis from 2 s) from every start in
    LIMIT_STARTS; per gait and duration the means over the starts (phases: circular means), the
    speed's range, the worst phase error of any start and the class counts."""
    jobs = [(gait, duration, seed) for gait in ("wave", "ripple", "tripod") for duration in (14.0, 20.0)
            for seed in LIMIT_STARTS]
    with _pool() as pool:
        walks = pool.map(_preset_walk, jobs, chunksize=1)
    out = {}
    n = len(LIMIT_STARTS)
    for i in range(0, len(jobs), n):
        gait, duration, _ = jobs[i]
        per = walks[i:i + n]
        speed = np.array([w["speed_m_s"] for w in per])
        phases = np.radians([w["phase_deg"] for w in per])
        mean_phase = np.degrees(np.angle(np.exp(1j * phases).mean(axis=0))) % 360.0
        out[f"{gait}_{duration:g}s"] = {
            "starts": list(LIMIT_STARTS), "speed_m_s": float(speed.mean()), "speed_min_m_s": float(speed.min()),
            "speed_max_m_s": float(speed.max()), "slip": float(np.mean([w["slip"] for w in per])),
            "classes": counts(w["class"] for w in per),
            "cot": float(np.mean([w["cot"] for w in per])), "duty": np.mean([w["duty"] for w in per], axis=0).tolist(),
            "phase_deg": mean_phase.tolist(), "worst_phase_error_deg": max(w["worst_phase_error_deg"] for w in per),
            "heading_change_deg_max": max(abs(w["heading_change_deg"]) for w in per),
            "touchdowns_per_cycle_max": max(max(w["touchdowns_per_cycle"]) for w in per), "per_start": per}
    return out


def gait_speeds(runs: Path) -> dict:
    out = {}
    for gait in ("wave", "ripple", "tripod"):
        v = np.array([r["speed"] for r in rows(runs, "gait-speeds") if r["gait"] == gait])
        cls = sorted({r["gait_class"] for r in rows(runs, "gait-speeds") if r["gait"] == gait})
        out[gait] = {"mean_m_s": float(v.mean()), "spread_m_s": float(v.max() - v.min()), "n": int(v.size),
                     "classes": cls}
    return out


def gait_ranking(runs: Path) -> list[dict]:
    """Mean speed over seeds of each (phase, settings) point."""
    cells: dict = {}
    for r in rows(runs, "gait-ranking"):
        key = (r["phase"], r["freq"], r["thresh"], r["hip_scale"])
        cells.setdefault(key, []).append(r)
    out = []
    for (phase, freq, thresh, hip_scale), rs in sorted(cells.items()):
        out.append({"phase": phase, "freq": freq, "thresh": thresh, "hip_scale": hip_scale,
                    "speed_m_s": float(np.mean([r["speed"] for r in rs])),
                    "classes": sorted({r["gait_class"] or "-" for r in rs}), "n": len(rs)})
    return out


#: Bootstrap resamples of the start phases behind a fit over per-point means.
BOOTSTRAP = 2000


def per_point(rs: list[dict], key: str, value: str = "radius") -> list[dict]:
    """The rows grouped by ``key``'s value (the start phases of one point):
    the point's mean, min and max of ``value`` over the starts that gave one,
    and the values themselves (for the bootstrap)."""
    by: dict[float, list[dict]] = {}
    for r in rs:
        by.setdefault(r[key], []).append(r)
    out = []
    for x in sorted(by):
        vals = [r[value] for r in by[x] if r[value]]
        out.append({key: x, "n": len(by[x]), "values": vals, "mean": float(np.mean(vals)) if vals else None,
                    "min": float(min(vals)) if vals else None, "max": float(max(vals)) if vals else None,
                    "rows": by[x]})
    return out


def power_fit(xs, pts: list[dict], seed: int = 0) -> dict:
    """log-log slope of the per-point means against x, with its 95 % interval
    by bootstrap over the start phases (each point's starts resampled with
    replacement, its mean refitted) and the regression's own interval (how
    far the points are from one power law), the slope without the first
    point, and the local slopes between neighbouring points' means."""
    xs = np.log(np.asarray(xs, dtype=float))
    means = np.log([p["mean"] for p in pts])
    fit = stats.linregress(xs, means)
    slope = float(fit.slope)
    half = float(stats.t.ppf(0.975, len(xs) - 2) * fit.stderr)   # the power law's misfit, not the starts' spread
    rng = np.random.default_rng(seed)
    boot = []
    for _ in range(BOOTSTRAP):
        m = [np.mean(rng.choice(p["values"], len(p["values"]))) for p in pts]
        boot.append(stats.linregress(xs, np.log(m)).slope)
    lo, hi = np.percentile(boot, [2.5, 97.5])
    return {"slope": slope, "slope_95_bootstrap": [float(lo), float(hi)],
            "slope_95_regression": [slope - half, slope + half],
            "slope_without_first_point": float(stats.linregress(xs[1:], means[1:]).slope),
            "local_slopes": (np.diff(means) / np.diff(xs)).tolist()}


def radius_law(runs: Path) -> dict:
    """Radius against the command per gait (amplitude mechanism), 5 start
    phases per point: each point's mean and spread, the log-log fit over the
    per-point means with a bootstrap interval over the starts, the local
    slopes; the hip-stroke ratios and the prediction from the achieved hip
    strokes (means over the starts)."""
    out = {}
    rs = [r for r in rows(runs, "turning-radius") if r["turn_mode"] == "amplitude"]
    for gait in ("wave", "ripple", "tripod"):
        pts = [p for p in per_point([r for r in rs if r["gait"] == gait], "turn") if p["mean"]]
        T = np.array([p["turn"] for p in pts])
        mean_of = lambda k: [float(np.mean([r[k] for r in p["rows"] if r[k] is not None])) for p in pts]  # noqa: E731
        hip_pred = mean_of("predicted_radius_hip")
        out[gait] = {"turn": T.tolist(), "starts": [p["n"] for p in pts],
                     "radius_m": [p["mean"] for p in pts], "radius_min_m": [p["min"] for p in pts],
                     "radius_max_m": [p["max"] for p in pts], **power_fit(T, pts),
                     "commanded_ratio": (1 - T).tolist(), "ctrl_ratio": mean_of("ctrl_stroke_ratio"),
                     "hip_ratio": mean_of("hip_stroke_ratio"), "predicted_hip_m": hip_pred,
                     "predicted_stance_m": mean_of("predicted_radius"),
                     "ratio_to_hip_prediction": [p["mean"] / h if h else None for p, h in zip(pts, hip_pred)]}
    rev = per_point([r for r in rows(runs, "turning-radius") if r["turn_mode"] == "reverse"], "turn")
    out["tripod_reverse"] = [{"turn": p["turn"], "radius_m": p["mean"], "radius_min_m": p["min"], "radius_max_m": p["max"],
                              "yaw_rate": float(np.mean([r["yaw_rate"] for r in p["rows"]]))} for p in rev]
    return out


#: The shifts the slope is fitted over: where the ripple and the tripod keep their class, the wave where it turns
#: (a wave up to 0.1, docs/experiments.md).
OSC_RANGE = {"wave": 0.25, "ripple": 0.25, "tripod": 0.35}


def oscillator_turning(runs: Path) -> dict:
    """Radius against the oscillator's centre shift per gait, 5 start phases
    per point (mean, spread, classes over the starts), and the log-log slope
    over the per-point means (bootstrap interval over the starts) within the
    range the gait keeps its class."""
    out = {}
    for gait in ("wave", "ripple", "tripod"):
        pts_all = per_point([r for r in rows(runs, "oscillator-turning") if r["gait"] == gait], "osc_shift")
        pts = [{"osc_shift": p["osc_shift"], "starts": p["n"], "radius_m": p["mean"], "radius_min_m": p["min"],
                "radius_max_m": p["max"],
                "yaw_rate_deg_s": float(np.mean([r["yaw_rate"] for r in p["rows"] if r["yaw_rate"] is not None]))
                if any(r["yaw_rate"] is not None for r in p["rows"]) else None,
                "classes": sorted({r["gait_class"] or "-" for r in p["rows"]}),
                "speed_m_s": float(np.mean([r["path_speed"] for r in p["rows"]])),
                "double_steps": sorted({r["multiple_touchdowns"] or "" for r in p["rows"]})} for p in pts_all]
        fit = [p for p in pts_all if p["mean"] and p["osc_shift"] <= OSC_RANGE[gait]]
        out[gait] = {"points": pts, "fit_range": [fit[0]["osc_shift"], fit[-1]["osc_shift"]],
                     **power_fit([p["osc_shift"] for p in fit], fit)}
    return out


def phase_scan(runs: Path) -> list[dict]:
    g = sorted(rows(runs, "phase-scan"), key=lambda r: r["phase"])
    by: dict = {}
    for r in g:
        by.setdefault(r["phase"], []).append(r)
    return [{"phase": p, "starts": len(rs), "speed_m_s": float(np.mean([r["speed"] for r in rs])),
             "speed_min_m_s": float(min(r["speed"] for r in rs)), "speed_max_m_s": float(max(r["speed"] for r in rs)),
             "classes": sorted({r["gait_class"] or "-" for r in rs}),
             "class_counts": counts(r["gait_class"] for r in rs),
             "double_steps": sorted({r["multiple_touchdowns"] or "" for r in rs})} for p, rs in by.items()]


def mapping(runs: Path) -> dict:
    """Classes over every walk of the grid (points x start phases), and per
    gait the grid points at which every start, and at which none, keeps the
    gait's own class."""
    rs = rows(runs, "mapping")
    cls, own = {}, {}
    for gait in ("wave", "ripple", "tripod"):
        g = [r for r in rs if r["gait"] == gait]
        cls[gait] = counts(r["gait_class"] for r in g)
        by: dict = {}
        for r in g:
            by.setdefault((r["hip_scale"], r["hip_offset"]), []).append(r["gait_class"] == gait)
        own[gait] = {"grid_points": len(by), "every_start": sum(all(v) for v in by.values()),
                     "no_start": sum(not any(v) for v in by.values())}
    return {"classes_per_gait": cls, "points": len(rs), "own_class_per_grid_point": own}


def gait_transition(runs: Path) -> dict:
    """Cost of transport of each gait across frequencies (the sweep's grid, every start): per gait
    and frequency the mean cot and speed over the starts with their ranges and the class counts,
    and per gait the frequency of the lowest mean cot."""
    out: dict = {}
    for r in rows(runs, "gait-transition"):
        if r.get("schedule") or r["gait"] is None:   # the scheduled walk is a picture, not a grid point
            continue
        out.setdefault(r["gait"], {}).setdefault(round(r["freq"], 4), []).append(r)
    res = {}
    for gait, per in out.items():
        pts = []
        for freq, rs in sorted(per.items()):
            cot, speed = np.array([r["cot"] for r in rs]), np.array([r["speed"] for r in rs])
            pts.append({"freq": freq, "starts": len(rs), "cot": float(cot.mean()), "cot_min": float(cot.min()),
                        "cot_max": float(cot.max()), "speed_m_s": float(speed.mean()),
                        "speed_min_m_s": float(speed.min()), "speed_max_m_s": float(speed.max()),
                        "class_counts": counts(r["gait_class"] for r in rs)})
        best = min(pts, key=lambda q: q["cot"])
        res[gait] = {"points": pts, "lowest_cot": best}
    return res


def _field_counts(rs: list[dict]) -> dict:
    """The stricter criterion's counts (the far end within the walk, in the corridor), with the
    Wilson interval of its rate; None on flat ground (no field)."""
    if any(r.get("crossed_to_end") is None for r in rs):
        return {"crossed_to_end": None}
    k = sum(r["crossed_to_end"] for r in rs)
    return {"crossed_to_end": k, "wilson95": list(wilson_interval(k, len(rs))),
            "reached_end": sum(r["reached_end"] for r in rs), "left_corridor": sum(r["left_corridor"] for r in rs)}


def terrain(runs: Path) -> dict:
    """Per controller and terrain of the rough-ground benchmark: crossings to the field's far end
    (with their Wilson interval), by the old 2 m in 20 s criterion, falls, stuck runs, progress,
    speed, slip."""
    out: dict = {}
    for r in rows(runs, "terrain"):
        out.setdefault(r.get("controller") or "cpg", {}).setdefault(r["terrain"], []).append(r)
    return {c: {t: {"n": len(rs), **_field_counts(rs), "crossed": sum(r["crossed"] or 0 for r in rs),
                    "fell": sum(r["fell"] or 0 for r in rs),
                    "touched": sum((r.get("body_touch") or 0) > 0 for r in rs),
                    "body_touch_s": float(np.mean([r.get("body_touch") or 0.0 for r in rs])),
                    "stuck": sum(r["stuck"] or 0 for r in rs), "progress_m": float(np.mean([r["progress"] for r in rs])),
                    "speed_m_s": float(np.mean([r["speed"] for r in rs])),
                    "slip": float(np.mean([r["slip"] for r in rs if r["slip"] is not None] or [float("nan")]))}
                for t, rs in per.items()} for c, per in out.items()}


#: The start phases (run seeds) every limit is found from, one bisection each.
LIMIT_STARTS = (1, 2, 3, 4, 5)


def _one_limit(job) -> dict:
    param, seed, options = job
    logging.getLogger("hexcpg").setLevel(logging.ERROR)
    res = climb_limit(param, seed=seed, **options)
    res.pop("evaluations")
    return {"seed": seed, **res}


def _pool():
    import multiprocessing
    return multiprocessing.get_context("fork").Pool(2)


def limits_over_starts(jobs: list[tuple[str, dict]]) -> list[dict]:
    """For each (parameter, walk options): the limit by bisection from every
    start in LIMIT_STARTS, and over the starts the mean, min and max of the
    highest value climbed (``passed``) and of the lowest that failed."""
    flat = [(param, seed, options) for param, options in jobs for seed in LIMIT_STARTS]
    with _pool() as pool:
        done = pool.map(_one_limit, flat, chunksize=1)
    out = []
    for i, (param, _) in enumerate(jobs):
        per = done[i * len(LIMIT_STARTS):(i + 1) * len(LIMIT_STARTS)]
        passed, failed = np.array([r["passed"] for r in per]), np.array([r["failed"] for r in per])
        out.append({"parameter": param, "unit": per[0]["unit"], "tolerance": per[0]["tolerance"],
                    "starts": list(LIMIT_STARTS), "passed_mean": float(passed.mean()),
                    "passed_min": float(passed.min()), "passed_max": float(passed.max()),
                    "failed_mean": float(failed.mean()), "failed_min": float(failed.min()),
                    "failed_max": float(failed.max()),
                    "below_failures": sorted({x for r in per for x in r["below_failures"]}), "per_start": per})
    return out


def limits() -> dict:
    """The cpg presets' steepest ramp and highest steps, each from every start."""
    keys = [(gait, param) for gait in ("wave", "ripple", "tripod") for param in ("slope", "step_height")]
    found = limits_over_starts([(param, {"gait": gait}) for gait, param in keys])
    out = {f"{gait}_{param}": res for (gait, param), res in zip(keys, found)}
    flat = hexcpg.walk(gait="tripod", duration=20, video=False).analysis.gait["legs"]
    out["tripod_flat_loads"] = {leg: {k: flat[leg][k] for k in ("swing_contact_fraction", "swing_load_N",
                                                                  "stance_load_N")} for leg in LEGS}
    return out


def _grid_climb(job) -> bool:
    height, seed = job
    logging.getLogger("hexcpg").setLevel(logging.ERROR)
    return climb_succeeds("step_height", height, gait="tripod", controller="hybrid", seed=seed)[0]


def controller_limits() -> dict:
    """Highest step and steepest ramp of the tripod preset per controller (bisection from every
    start), the hybrid's highest step with the wave and ripple presets (their feet lift less), and
    the hybrid tripod's climbs on a grid of step heights (40-60 mm every 0.5 mm) from every start."""
    runs = [(c, "tripod", p) for c in ("cpg", "hybrid", "rules") for p in ("step_height", "slope")]
    runs += [("hybrid", g, "step_height") for g in ("wave", "ripple")]
    found = limits_over_starts([(param, {"gait": gait, "controller": controller}) for controller, gait, param in runs])
    out = {}
    for (controller, gait, param), res in zip(runs, found):
        key = f"{controller}_{param}" if gait == "tripod" else f"{controller}_{gait}_{param}"
        res["per_start"] = [{k: r[k] for k in ("seed", "passed", "failed", "below_failures")} for r in res["per_start"]]
        out[key] = res
    # success is not monotonic in the step's height: the hybrid tripod on a 0.5 mm grid as well
    heights = [round(0.040 + 0.0005 * i, 4) for i in range(41)]
    with _pool() as pool:
        ok = pool.map(_grid_climb, [(h, s) for h in heights for s in LIMIT_STARTS], chunksize=2)
    n = len(LIMIT_STARTS)
    climbed = [sum(ok[i * n:(i + 1) * n]) for i in range(len(heights))]
    out["hybrid_step_height_grid"] = {"heights_m": heights, "starts": list(LIMIT_STARTS), "climbed_of_starts": climbed,
                                      "highest_all_climbed": max((h for h, k in zip(heights, climbed) if k == n),
                                                                 default=None),
                                      "highest_any_climbed": max((h for h, k in zip(heights, climbed) if k), default=None),
                                      "unit": "m"}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=Path, default=Path("runs"))
    ap.add_argument("--out", type=Path, default=Path("docs/data/findings.json"))
    ap.add_argument("--only", nargs="*", help="recompute only these parts (the rest is kept from --out)")
    a = ap.parse_args()
    logging.getLogger("hexcpg").setLevel(logging.ERROR)
    parts = {"presets": presets, "gait_speeds": lambda: gait_speeds(a.runs), "gait_ranking": lambda: gait_ranking(a.runs),
             "radius_law": lambda: radius_law(a.runs), "oscillator_turning": lambda: oscillator_turning(a.runs),
             "phase_scan": lambda: phase_scan(a.runs), "mapping": lambda: mapping(a.runs), "limits": limits,
             "terrain": lambda: terrain(a.runs), "controller_limits": controller_limits,
             "gait_transition": lambda: gait_transition(a.runs)}
    old = json.loads(a.out.read_text()) if a.out.exists() else {}
    res = dict(old)
    for name, fn in parts.items():
        if a.only and name not in a.only:
            continue
        try:
            res[name] = fn()
        except (sqlite3.OperationalError, FileNotFoundError) as e:
            print(f"{name}: skipped ({e})")
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(res, indent=1, default=lambda v: None if isinstance(v, float) and math.isnan(v) else v)
                     + "\n")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
