"""The rough-ground benchmark by the stricter criterion, on held-out seeds:
each controller (cpg, hybrid, rules; tripod preset) on the gaps, blocks,
mixed and rough fields at their default difficulty, and the hybrid with the
wave and ripple presets on gaps and blocks, terrain seeds and start phases
hexcpg.core.seeds.held_out_seeds(N) (never used for tuning: the tuning
scripts refuse them), each walked for its gait's ALLOWANCE: 60 s for the
tripod, 180 s for the wave and the ripple (about three times what each
takes on flat ground from the start to the field's far end, 5 m: tripod
17 s at 0.29 m/s, wave 53 s at 0.095, ripple 46 s at 0.108).

Crossed (strict): the body centre reaches the field's far end within the
walk, never more than 0.3 m off the start's line before then (a 0.6 m
corridor), without a fall before it (`crossed_to_end`).  Printed per cell:
the strict rate with its 95 % Wilson interval, the old criterion's rate
(2 m within 20 s) on the same walks, how many left the corridor, and the
progress distribution (furthest forward within 20 s: quartiles).  Targets
(the findings issue): hybrid tripod >= 95 % on gaps, blocks and mixed; hybrid
wave and ripple >= 80 % on gaps and blocks.

    .venv/bin/python benchmarks/terrain_heldout.py            # writes docs/data/terrain-heldout.json
    .venv/bin/python benchmarks/terrain_heldout.py --seeds 10 --body phantomx --out /tmp/t.json
    .venv/bin/python benchmarks/terrain_heldout.py --body phantomx --seeds 10 --hybrid-only \
        --gains '{"stumble_lift": 0.075}' --out /tmp/t.json      # the hybrid's cells with other gains
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
from pathlib import Path

import hexcpg  # noqa: F401  (first: it selects MuJoCo's headless OpenGL backend before mujoco loads)

import numpy as np
from hexcpg.app.figures.sweep import wilson_interval
from hexcpg.analysis.motion import FAR_END_ALLOWANCE
from hexcpg.app.walk import walk
from hexcpg.core.seeds import held_out_seeds

ROOT = Path(__file__).resolve().parents[1]
#: How long each gait's walks have to reach the far end [s].
ALLOWANCE = FAR_END_ALLOWANCE
TERRAINS = ("gaps", "blocks", "mixed", "rough")
CONTROLLERS = ("cpg", "hybrid", "rules")
#: (controller, gait, terrains) of every cell: the tripod for each controller, the hybrid's other gaits.
CELLS = tuple((c, "tripod", TERRAINS) for c in CONTROLLERS) + tuple(
    ("hybrid", g, ("gaps", "blocks")) for g in ("wave", "ripple"))


def one(job):
    body, controller, gait, terrain, seed, gains = job
    r = walk(body=body, controller=controller, terrain=terrain, terrain_seed=seed, seed=seed, gait=gait,
             duration=ALLOWANCE[gait], video=False, **(gains if controller == "hybrid" else {}))
    c = r.analysis.crossing
    far = float(r.trajectory.pos[:, 0].max() - r.trajectory.pos[0, 0])
    return {"body": body, "controller": controller, "gait": gait, "terrain": terrain, "seed": seed,
            "crossed_to_end": c["crossed_to_end"], "reached_end": c["reached_end"], "left_corridor": c["left_corridor"],
            "end_time_s": c["end_time_s"], "crossed_20s_2m": c["crossed"], "progress_20s_m": c["progress_m"],
            "furthest_m": far}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", type=int, default=20)
    p.add_argument("--body", default="hexapod")
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "data" / "terrain-heldout.json")
    p.add_argument("--gains", type=json.loads, default={}, help="JSON options for the hybrid's walks")
    p.add_argument("--hybrid-only", action="store_true", help="only the hybrid's cells")
    a = p.parse_args(argv)
    cells_run = [cell for cell in CELLS if cell[0] == "hybrid" or not a.hybrid_only]
    seeds = held_out_seeds(a.seeds)
    jobs = [(a.body, c, g, t, s, a.gains) for c, g, terrains in cells_run for t in terrains for s in seeds]
    with multiprocessing.get_context("fork").Pool(2) as pool:
        rows = pool.map(one, jobs, chunksize=2)
    cells = {}
    print(f"{a.body}, {ALLOWANCE['tripod']:g} s (wave, ripple {ALLOWANCE['wave']:g} s), held-out seeds {seeds[0]}-{seeds[-1]}: crossed to the far end in a "
          "0.6 m corridor (Wilson 95 %) | old criterion | left the corridor | furthest forward in 20 s, quartiles")
    for c, g, terrains in cells_run:
        for t in terrains:
            here = [r for r in rows if r["controller"] == c and r["gait"] == g and r["terrain"] == t]
            k, n = sum(r["crossed_to_end"] for r in here), len(here)
            lo, hi = wilson_interval(k, n)
            q = np.percentile([r["progress_20s_m"] for r in here], [25, 50, 75])
            name = f"{c}/{t}" if g == "tripod" else f"{c}-{g}/{t}"
            cells[name] = {"crossed_to_end": k, "n": n, "wilson95": [lo, hi],
                                 "crossed_old_criterion": sum(r["crossed_20s_2m"] for r in here),
                                 "left_corridor": sum(r["left_corridor"] for r in here),
                                 "reached_end": sum(r["reached_end"] for r in here),
                                 "progress_20s_quartiles_m": q.tolist()}
            w = cells[name]
            print(f"  {c + ('' if g == 'tripod' else ' ' + g):13s} {t:6s}: {k:2d}/{n} ({100 * lo:3.0f}-{100 * hi:3.0f} %) | {w['crossed_old_criterion']:2d}/{n} | "
                  f"{w['left_corridor']:2d} | {q[0]:.2f} / {q[1]:.2f} / {q[2]:.2f} m")
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps({"command": "benchmarks/terrain_heldout.py", "body": a.body, "hybrid_gains": a.gains, "allowance_s": ALLOWANCE,
                                 "seeds": [seeds[0], seeds[-1]], "cells": cells, "walks": rows}, indent=1) + "\n")
    print("wrote", a.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
