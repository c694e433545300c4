"""One joint mapping for several walking patterns (the seed's investigation 1:
"values for scaling/H and offset/H that work for all gaits"), searched with
Optuna's TPE sampler under constraints.

A setting is (freq, thresh, hip_scale, hip_offset, foot_scale, foot_offset),
shared by every pattern; with --thresh per-pattern each pattern has its own
threshold (the seed's wiring sets the swing window, so the duty factor,
from the threshold alone).  Each pattern walks --duration seconds; a
pattern passes when it does not fall, is classified as itself (a named
gait) or, for a bare phase, keeps every leg within 10 degrees of its target
with one touchdown per cycle, has every leg within 10 degrees of target,
a slip ratio of 0.6-1.1, turns less than 2 degrees and drifts less than 4 %
of its distance.  The objective is the slowest pattern's speed.  Optuna is
a dependency of this script only (``pip install optuna``).

    .venv/bin/python scripts/tune_shared_mapping.py --trials 200 --seed 1 --out docs/data/shared-mapping.json
    .venv/bin/python scripts/tune_shared_mapping.py --patterns 30 --trials 80 --out docs/data/phase30.json
"""
from __future__ import annotations

import argparse
import json
import logging
import math
from pathlib import Path

import hexcpg
from hexcpg.analysis.gait import GAIT_TABLES
from hexcpg.core.errors import HexcpgError

CONSTRAINTS = ("fell", "class", "phase_error", "double_steps", "slip", "heading", "drift")
PHASE_OF = {"wave": 60.0, "ripple": 90.0, "tripod": 180.0}


def walk_pattern(pattern: str, params: dict, duration: float) -> dict:
    """One pattern's walk: speed and each constraint's violation (<= 0 passes)."""
    kw = {"gait": pattern} if pattern in GAIT_TABLES else {"phase": float(pattern)}
    try:
        r = hexcpg.walk(duration=duration, video=False, **kw, **params)
    except HexcpgError as e:
        return {"speed": 0.0, "error": str(e), **{c: 1.0 for c in CONSTRAINTS}}
    s, g = r.summary, r.analysis.gait
    if g is None:
        return {"speed": 0.0, "error": r.analysis.gait_error, **{c: 1.0 for c in CONSTRAINTS}}
    worst = max(abs(v["phase_error_deg"]) for v in g["legs"].values())
    slip = g["slip_ratio"] or 0.0
    dist = abs(g["distance_m"]) or 1e-9
    want = pattern if pattern in GAIT_TABLES else None
    return {"speed": float(s["mean_forward_speed_m_s"]), "class": float(want is not None and g["class"] != want),
            "fell": float(bool(s["fell"])), "phase_error": (worst - 10.0) / 10.0,
            "double_steps": float(len(g["multiple_touchdown_legs"])),
            "slip": max(0.6 - slip, slip - 1.1), "heading": (abs(s["heading_change_deg"]) - 2.0) / 2.0,
            "drift": abs(g["lateral_drift_m"]) / dist - 0.04, "gait_class": g["class"],
            "slip_ratio": slip, "worst_phase_error_deg": worst, "heading_change_deg": s["heading_change_deg"]}


def suggest(trial, patterns: list[str], per_pattern_thresh: bool) -> tuple[dict, dict]:
    # the foot: down (its target at the bottom of its +-0.02 m range) until the
    # chain output passes foot_lift_level, then lifted by up to foot_lift at
    # the output's peak sqrt(mu) = 1.5
    level = trial.suggest_float("foot_lift_level", -0.6, 1.3)
    lift = trial.suggest_float("foot_lift", 0.008, 0.04)
    scale = lift / (1.5 - level)
    common = {"freq": trial.suggest_float("freq", 0.8, 2.4),
              "hip_scale": trial.suggest_float("hip_scale", 0.15, 0.6),
              "hip_offset": trial.suggest_float("hip_offset", 0.3, 2.5),
              "foot_scale": scale, "foot_offset": -0.02 - scale * level}
    if per_pattern_thresh:
        thresh = {p: trial.suggest_float(f"thresh_{p}", -0.3, 1.4) for p in patterns}
    else:
        t = trial.suggest_float("thresh", -0.3, 1.4)
        thresh = {p: t for p in patterns}
    return common, thresh


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--patterns", nargs="+", default=["wave", "ripple", "tripod"],
                    help="gait names or bare phases in degrees")
    ap.add_argument("--thresh", choices=("shared", "per-pattern"), default="shared")
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--duration", type=float, default=14.0)
    ap.add_argument("--out", type=Path, help="write the study's result (JSON)")
    ap.add_argument("--start", type=Path, help="an earlier result (JSON) whose best setting is tried first")
    a = ap.parse_args()
    import optuna   # the tuning script's own dependency, not hexcpg's
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    logging.getLogger("hexcpg").setLevel(logging.ERROR)

    def objective(trial):
        common, thresh = suggest(trial, a.patterns, a.thresh == "per-pattern")
        res = {p: walk_pattern(p, {**common, "thresh": thresh[p]}, a.duration) for p in a.patterns}
        trial.set_user_attr("walks", res)
        trial.set_user_attr("mapping", {**common, "thresh": thresh})
        trial.set_user_attr("constraints", [max(res[p][c] for p in a.patterns) for c in CONSTRAINTS])
        for name, value in zip(CONSTRAINTS, trial.user_attrs["constraints"]):
            trial.set_constraint(name, value)
        return min(res[p]["speed"] for p in a.patterns)

    sampler = optuna.samplers.TPESampler(seed=a.seed, n_startup_trials=min(40, a.trials // 4))
    study = optuna.create_study(direction="maximize", sampler=sampler)
    # the first trial is the seed study's common set (hexcpg walk --phase P without a gait)
    seed_set = {"freq": 1.25, "hip_scale": 0.277, "hip_offset": 1.21, "foot_lift_level": 0.02 / 0.028,
                "foot_lift": 0.028 * (1.5 - 0.02 / 0.028)}
    thresh_keys = [f"thresh_{p}" for p in a.patterns] if a.thresh == "per-pattern" else ["thresh"]
    study.enqueue_trial({**seed_set, **{k: 1.22 for k in thresh_keys}})
    if a.start:
        study.enqueue_trial(json.loads(a.start.read_text())["best_params"])
    study.optimize(objective, n_trials=a.trials)
    trials = [t for t in study.trials if t.value is not None]
    feasible = [t for t in trials if all(c <= 0 for c in t.user_attrs["constraints"])]
    binding = {c: sum(1 for t in trials if t.user_attrs["constraints"][i] > 0) for i, c in enumerate(CONSTRAINTS)}

    def violation(t) -> float:
        return sum(max(0.0, c) for c in t.user_attrs["constraints"])
    best = max(feasible, key=lambda t: t.value) if feasible else min(trials, key=lambda t: (violation(t), -t.value))
    out = {"patterns": a.patterns, "thresh": a.thresh, "trials": len(trials), "seed": a.seed,
           "duration_s": a.duration, "optuna": optuna.__version__, "feasible_trials": len(feasible),
           "found": bool(feasible), "best_params": best.params, "best_mapping": best.user_attrs["mapping"], "best_slowest_speed_m_s": best.value,
           "best_walks": best.user_attrs["walks"], "best_violation": violation(best),
           "trials_failing_each_constraint": binding,
           # how close any trial came on each constraint (<= 0 passes; the scale is in walk_pattern)
           "closest_per_constraint": {c: min(t.user_attrs["constraints"][i] for t in trials)
                                      for i, c in enumerate(CONSTRAINTS)},
           "smallest_worst_phase_error_deg": min(
               (max(w.get("worst_phase_error_deg", float("inf")) for w in t.user_attrs["walks"].values())
                for t in trials), default=None)}
    # the constraints the best near-misses fail, when nothing passes
    if not feasible:
        near = sorted(trials, key=violation)[:10]
        out["near_misses_failing"] = {c: sum(1 for t in near if t.user_attrs["constraints"][i] > 0)
                                      for i, c in enumerate(CONSTRAINTS)}
    text = json.dumps(out, indent=1, default=lambda v: None if isinstance(v, float) and math.isnan(v) else v)
    if a.out:
        a.out.parent.mkdir(parents=True, exist_ok=True)
        a.out.write_text(text + "\n")
    print(f"{len(feasible)} of {len(trials)} trials pass for {', '.join(a.patterns)} (thresh {a.thresh})")
    print(f"best: slowest {best.value:.4f} m/s, " + ", ".join(f"{k}={v:.4g}" for k, v in best.params.items()))
    for p, w in best.user_attrs["walks"].items():
        print(f"  {p}: {w['speed']:.4f} m/s, class {w.get('gait_class')}, slip {w.get('slip_ratio', 0):.3f}, "
              f"worst phase error {w.get('worst_phase_error_deg', float('nan')):.1f} deg, "
              f"heading {w.get('heading_change_deg', float('nan')):+.2f} deg, double steps {w['double_steps']:g}")
    print("trials failing each constraint:", binding)


if __name__ == "__main__":
    main()
