"""Search a body's own values for a gait (thresh, freq and the mapping) so
that it is that gait by both of our criteria on flat ground: the phase
table (every leg near its target phase) and the support pattern (the share
of time on each number of feet near the ideal gait's).

Each trial walks each controller given (--controllers, the cpg by default)
on flat ground for --duration s from every training start phase given
(--starts; held-out start phases are refused) and scores the worst walk:
max(support distance from the gait's ideal pattern / SUPPORT_TV, largest
leg phase error / IRREGULAR_DEG), plus 1 if the phase table names another
class and 20 x the shortfall below --min-speed m/s.  Below 1 both criteria
hold for every walk.  Optuna's TPE sampler (the optional "tune" extra).
phantomx's ripple values are this run's best trial, rounded
(docs/three-joint.md; robot/three_joint.py's gait_values):

    .venv/bin/python scripts/tune_body_gait.py --body phantomx --gait ripple --controllers cpg,hybrid --trials 300 --sampler-seed 7 --out /tmp/ripple.json

Prints the best five and writes every trial to --out (JSON); with the
same --sampler-seed and --workers the same trials come out.
"""
from __future__ import annotations

import argparse
import json
import math
import multiprocessing
from pathlib import Path

import hexcpg  # noqa: F401  (first: it selects MuJoCo's headless OpenGL backend before mujoco loads)

from hexcpg.analysis.gait import IRREGULAR_DEG
from hexcpg.analysis.support import SUPPORT_TV
from hexcpg.app.walk import walk
from hexcpg.circuit.builders import target_phases
from hexcpg.core.body import body_named
from hexcpg.core.seeds import exit_if_held_out
from hexcpg.sim.presets import GAITS


def score_trial(job) -> tuple[float, dict]:
    """A trial's score: the worst over its controllers and start phases, and what each walk measured."""
    body, gait, controllers, starts, duration, min_speed, values = job
    runs = [(c, s) for c in controllers for s in starts]
    results = [score_one(body, gait, c, s, duration, min_speed, values) for c, s in runs]
    return max(r[0] for r in results), {f"{c} {s}": r[1] for (c, s), r in zip(runs, results)}


def score_one(body: str, gait: str, controller: str, start: int, duration: float, min_speed: float,
              values: dict) -> tuple[float, dict]:
    try:
        r = walk(body=body, gait=gait, controller=controller, seed=start, duration=duration, video=False, **values)
    except hexcpg.HexcpgError as e:   # a setting that cannot walk (a leg neuron that never steps)
        return 9.0, {"error": str(e)}
    g = r.analysis.gait or {}
    legs, support = g.get("legs") or {}, g.get("support")
    phases = {leg: (v or {}).get("phase_deg") for leg, v in legs.items()}
    if not support or not phases or any(p is None for p in phases.values()):
        return 9.0, {"class": g.get("class")}
    want = target_phases(GAITS[gait].phase, body_named(body))
    err = max(abs(math.remainder(phases[leg] - want[leg], 360.0)) for leg in want)
    dist = support["support_distances"][gait]
    speed = r.summary["mean_forward_speed_m_s"]
    score = (max(dist / SUPPORT_TV, err / IRREGULAR_DEG) + (0.0 if g["class"] == gait else 1.0)
             + 20.0 * max(0.0, min_speed - speed))
    return score, {"class": g["class"], "support_class": support["support_class"], "support_distance": dist,
                   "largest_phase_error_deg": round(err, 1), "speed_m_s": round(speed, 4)}


def suggest(trial) -> dict:
    foot_scale = trial.suggest_float("foot_scale", 0.02, 0.1)
    lift_start = trial.suggest_float("y0", 0.05, 1.5)   # the leg output where the foot target leaves -0.02 m
    values = {"foot_scale": round(foot_scale, 4), "foot_offset": round(-0.02 - foot_scale * lift_start, 4),
              "hip_scale": round(trial.suggest_float("hip_scale", 0.15, 0.5), 3),
              "hip_offset": round(trial.suggest_float("hip_offset", 0.3, 2.0), 3)}
    values["thresh"] = round(trial.suggest_float("thresh", 0.6, 1.45), 3)
    values["freq"] = round(trial.suggest_float("freq", 0.8, 2.5), 3)
    return values


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--body", default="phantomx")
    ap.add_argument("--gait", choices=tuple(GAITS), default="ripple")
    ap.add_argument("--trials", type=int, default=300)
    ap.add_argument("--starts", default="1,5,9", help="training start phases, comma-separated")
    ap.add_argument("--controllers", default="cpg", help="the controllers each trial walks (comma-separated; "
                    "the score is the worst walk's)")
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--min-speed", type=float, default=0.08, help="m/s")
    ap.add_argument("--sampler-seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, required=True)
    a = ap.parse_args()
    starts = [int(s) for s in a.starts.split(",")]
    controllers = a.controllers.split(",")
    exit_if_held_out(starts, "tune_body_gait")
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(sampler=optuna.samplers.TPESampler(seed=a.sampler_seed))
    rows = []
    with multiprocessing.Pool(a.workers) as pool:
        while len(rows) < a.trials:   # a batch of --workers trials at a time, each walked by one worker
            trials = [study.ask() for _ in range(min(a.workers, a.trials - len(rows)))]
            values = [suggest(t) for t in trials]
            results = pool.map(score_trial, [(a.body, a.gait, controllers, starts, a.duration, a.min_speed, v)
                                             for v in values])
            for trial, v, (score, per_start) in zip(trials, values, results):
                study.tell(trial, score)
                rows.append({"score": round(score, 4), "values": v, "starts": per_start})
    rows.sort(key=lambda r: r["score"])
    for r in rows[:5]:
        print(json.dumps(r))
    a.out.write_text(json.dumps({"body": a.body, "gait": a.gait, "controllers": controllers, "starts": starts,
                                 "trials": rows}, indent=1) + "\n")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
