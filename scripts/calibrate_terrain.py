"""Set each rough terrain's default difficulty: the difficulty at which the
open-loop tripod (the `cpg` controller with the tripod preset) crosses on
half of 20 seeds, found by bisection on the success rate.

For each terrain one parameter sets the difficulty (gaps: gap_width, blocks:
block_height, mixed: block_height with 2.2 cm gaps, rough:
amplitude).  A seed i walks terrain_seed i from start phase i; success is
the crossing criterion (2 m forward within 20 s, no fall).  Prints, per
terrain, the parameter's bracket and the success rates walked.

    .venv/bin/python scripts/calibrate_terrain.py --seeds 20
"""
from __future__ import annotations

import argparse
import logging

import hexcpg
from hexcpg.app.studies.limits import bisect_limit

KNOBS = {"gaps": ("gap_width", 0.01, 0.2, 0.005), "blocks": ("block_height", 0.002, 0.1, 0.002),
         "mixed": ("block_height", 0.002, 0.1, 0.002), "rough": ("amplitude", 0.002, 0.15, 0.002)}
#: Held fixed while the knob moves: the mixed field's gaps at a width the tripod crosses on 90 % of seeds alone.
FIXED = {"mixed": {"gap_width": 0.022}}


def success_rate(terrain: str, knob: str, value: float, seeds: int) -> float:
    ok = 0
    for i in range(seeds):
        r = hexcpg.walk(gait="tripod", terrain=terrain, terrain_seed=i, seed=i, duration=20.0, video=False,
                        **FIXED.get(terrain, {}), **{knob: value})
        ok += bool(r.analysis.crossing["crossed"])
    return ok / seeds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--terrains", nargs="+", default=list(KNOBS))
    a = ap.parse_args()
    logging.getLogger("hexcpg").setLevel(logging.ERROR)
    for terrain in a.terrains:
        knob, lo, hi, tol = KNOBS[terrain]
        rates = {}

        def more_than_half(v):
            rates[v] = success_rate(terrain, knob, v, a.seeds)
            print(f"  {terrain} {knob} {v:.4g}: {rates[v]:.0%}", flush=True)
            return rates[v] > 0.5
        lim = bisect_limit(more_than_half, lo, hi, tol)
        print(f"{terrain}: the tripod crosses on more than half the seeds up to {knob} {lim.passed:.4g} "
              f"({rates[lim.passed]:.0%}) and on half or fewer from {lim.failed:.4g} ({rates[lim.failed]:.0%})",
              flush=True)


if __name__ == "__main__":
    main()
