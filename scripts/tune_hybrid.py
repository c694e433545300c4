"""Gains of the hybrid controller's reflexes, searched with Optuna's TPE
sampler: the objective is how many walks cross their field on gaps, blocks
and mixed fields at their default difficulty, over TRAINING seeds that the
benchmark (seeds 0-19) does not use, plus flat ground, which must still be
crossed.  ``--criterion 2m`` (the old one): 2 m in 20 s, no fall;
``--criterion end`` (the held-out benchmark's): the field's far end within
END_ALLOWANCE seconds without leaving the 0.6 m corridor or falling first
(`crossed_to_end`).  Held-out seeds (hexcpg.core.seeds) are refused.
Optuna is a dependency of this script only (the ``[tune]`` extra).

    .venv/bin/python scripts/tune_hybrid.py --trials 120 --seeds 10 --out docs/data/hybrid-gains.json
    .venv/bin/python scripts/tune_hybrid.py --criterion end --trials 60 --seeds 8 --out /tmp/gains-end.json
    .venv/bin/python scripts/tune_hybrid.py --criterion end --gait ripple --trials 60 --out /tmp/ripple.json
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
from pathlib import Path

from hexcpg.analysis.motion import FAR_END_ALLOWANCE
from hexcpg.core.seeds import exit_if_held_out

TERRAINS = ("gaps", "blocks", "mixed")
#: Reported too, not in the objective.
#: The training seeds start here, away from the benchmark's 0-19.
FIRST_SEED = 100
#: (low, high) of each gain searched.
SPACE = {"load_feedback": (-1.0, 0.0), "stumble_force": (0.2, 10.0), "stumble_lift": (0.0, 0.04),
         "stumble_retract": (0.0, 0.4), "stumble_hold": (0.02, 0.4), "ground_load": (0.2, 3.0),
         "search_delay": (0.005, 0.2), "search_lift": (0.0, 0.04), "search_retract": (-0.4, 0.4),
         "search_hold": (0.05, 0.4), "extend_tol": (0.001, 0.01), "support_drop": (0.0, 0.06),
         "support_tilt": (0.0, 15.0), "reflex_tau": (0.005, 0.05),
         "support_gating": (0.0, 1.0), "support_load": (0.0, 30.0), "tip_stumble": (0.0, 20.0),
         "climb_drop": (0.0, 0.04), "heading_gain": (0.0, 4.0), "line_gain": (0.0, 8.0)}
#: How long a walk of each gait has to reach the far end by --criterion end [s] (the benchmark's).
END_ALLOWANCE = FAR_END_ALLOWANCE
#: Where a gait's space differs: the wave and ripple may search forward (a negative retraction) to the
#: hip's range, 0.7 rad: their steps are shorter than the gaps (docs/experiments.md, scripts/stall_causes.py).
GAIT_SPACE = {"wave": {"search_retract": (-0.7, 0.4)}, "ripple": {"search_retract": (-0.7, 0.4)}}
#: The fields each gait is tuned on (the findings issue's targets: the tripod's gaps, blocks and mixed;
#: the wave's and the ripple's gaps and blocks).
GAIT_TERRAINS = {"tripod": TERRAINS, "wave": ("gaps", "blocks"), "ripple": ("gaps", "blocks")}


def crossed(args) -> bool:
    """(terrain, seed, gains[, criterion[, gait]]): whether that walk crosses (criterion "2m" or "end"; gait
    tripod unless given, walked for its END_ALLOWANCE by the end criterion)."""
    terrain, seed, gains, *rest = args
    criterion = rest[0] if rest else "2m"
    gait = rest[1] if len(rest) > 1 else "tripod"
    from hexcpg.analysis.motion import crossing_metrics
    from hexcpg.core.errors import HexcpgError
    from hexcpg.sim import resolve
    from hexcpg.sim.walk import simulate
    try:
        field = {} if terrain == "flat" else {"terrain_seed": seed}
        options = {"controller": "hybrid", **gains}   # gains may name another controller
        # 2 m within 20 s (the tripod walks ~6 m in that), 40 s for the wave and ripple (~4 m)
        within = 20.0 if gait == "tripod" else 40.0
        duration = within if criterion == "2m" or terrain == "flat" else END_ALLOWANCE[gait]
        cfg = resolve(gait=gait, terrain=terrain, seed=seed, duration=duration, video=False, viewer=False,
                      **field, **options)
        traj = simulate(cfg).trajectory
    except HexcpgError:
        return False
    c = crossing_metrics(traj, cfg.terrain.height_at, field_end=getattr(cfg.terrain, "field_end", None),
                         within=within)
    return bool(c["crossed"] if criterion == "2m" or terrain == "flat" else c["crossed_to_end"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=120)
    ap.add_argument("--seeds", type=int, default=10, help="training seeds per terrain")
    ap.add_argument("--sampler-seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--criterion", choices=("2m", "end"), default="2m",
                    help="what crossing means: 2 m in 20 s, or the far end in a 0.6 m corridor")
    ap.add_argument("--around", type=float, default=None, metavar="F",
                    help="search near the start instead of the whole space: each gain within F x its range "
                         "either side of the --start gains (or the defaults)")
    ap.add_argument("--start", type=Path, help="a JSON file of gains to try first too (an earlier --out, or a "
                    "record such as docs/data/hybrid-gains-ripple.json)")
    ap.add_argument("--gait", choices=tuple(END_ALLOWANCE), default="tripod",
                    help="the gait whose reflexes are tuned (on its fields, GAIT_TERRAINS)")
    ap.add_argument("--terrains", help="comma-separated fields to tune on instead of the gait's own (GAIT_TERRAINS)")
    a = ap.parse_args()
    terrains = tuple(a.terrains.split(",")) if a.terrains else GAIT_TERRAINS[a.gait]
    unknown = sorted(set(terrains) - set(TERRAINS))
    if unknown:
        ap.error(f"--terrains: unknown field {unknown[0]!r} (allowed: {', '.join(TERRAINS)})")
    seeds = range(FIRST_SEED, FIRST_SEED + a.seeds)
    exit_if_held_out(seeds, "tune_hybrid")
    import optuna   # the script's own dependency (pip install optuna), after the arguments are checked
    pool = mp.get_context("spawn").Pool(a.workers)

    from hexcpg.control.feedback import ControllerConfig
    start = {k: getattr(ControllerConfig(), k) for k in SPACE}
    if a.start:
        earlier = json.loads(a.start.read_text())
        # an earlier --out (best_params), a gains record (docs/data/hybrid-gains-ripple.json: gains), or plain gains
        given = earlier.get("best_params") or earlier.get("gains") or earlier
        start.update({k: v for k, v in given.items() if k in SPACE})
    whole = {**SPACE, **GAIT_SPACE.get(a.gait, {})}
    space = dict(whole)
    if a.around is not None:   # a box around the start, inside the whole space
        space = {k: (max(lo, start[k] - a.around * (hi - lo)), min(hi, start[k] + a.around * (hi - lo)))
                 for k, (lo, hi) in whole.items()}

    def objective(trial: optuna.Trial) -> float:
        gains = {k: trial.suggest_float(k, lo, hi, log=(k == "stumble_force" and a.around is None))
                 for k, (lo, hi) in space.items()}
        jobs = [("flat", 0, gains, a.criterion, a.gait)] + [(t, s, gains, a.criterion, a.gait)
                                                            for t in terrains for s in seeds]
        ok = pool.map(crossed, jobs)
        per = {t: sum(ok[1 + i * a.seeds:1 + (i + 1) * a.seeds]) for i, t in enumerate(terrains)}
        trial.set_user_attr("crossed", per)
        trial.set_user_attr("flat", ok[0])
        return sum(per.values()) if ok[0] else -1.0

    study = optuna.create_study(direction="maximize", sampler=optuna.samplers.TPESampler(seed=a.sampler_seed))
    study.enqueue_trial(start)   # the start: the defaults, or --start's gains over them
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    for _ in range(a.trials):
        study.optimize(objective, n_trials=1)
        t = [x for x in study.trials if x.state.is_finished()][-1]   # (enqueued ones wait at the end)
        print(f"trial {t.number}: {t.value:g} {t.user_attrs.get('crossed')} best {study.best_value:g} "
              f"{json.dumps(t.params)}", flush=True)
        best = study.best_trial
        a.out.write_text(json.dumps({"objective": f"{a.gait} walks crossed ({a.criterion}) on training seeds "
                                     f"{FIRST_SEED}-{FIRST_SEED + a.seeds - 1} of {', '.join(terrains)} (flat must cross)",
                                     "trials": len(study.trials), "best_value": best.value,
                                     "best_crossed": best.user_attrs.get("crossed"), "best_params": best.params},
                                    indent=2) + "\n")
    pool.close()


if __name__ == "__main__":
    main()
