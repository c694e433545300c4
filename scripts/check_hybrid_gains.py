"""How many gaps, blocks and mixed fields the hybrid crosses (the terrain
benchmark's criterion) for a grid of its gains, on a range of seeds: how the
hybrid's defaults were chosen (training seeds 100-119) and checked (seeds
200-229), away from the benchmark's seeds 0-19.

    .venv/bin/python scripts/check_hybrid_gains.py 100 120 '{"support_gating": [0.0, 0.1], "support_load": [15]}'
    .venv/bin/python scripts/check_hybrid_gains.py 200 230 '{"controller": ["cpg", "hybrid", "rules"]}'
    (a fourth argument names other terrains: gaps,blocks,mixed,rough)
    .venv/bin/python scripts/check_hybrid_gains.py 100 160 '{"seesaw_shift": [0.0, 0.7]}' gaps --gait wave --criterion end
    (a JSON list instead of a grid walks each set of gains in it, as given: '[{}, {"seesaw_shift": 0}]')

--gait walks another gait (its preset, and on the seed's robot its own hybrid gains unless the grid gives
them); --criterion end counts the benchmark's crossing (the far end within the gait's allowance, in the
corridor) rather than 2 m within 20 s.
"""
from __future__ import annotations

import argparse
import itertools
import json
import multiprocessing as mp
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from tune_hybrid import TERRAINS, crossed  # noqa: E402
from hexcpg.core.seeds import exit_if_held_out  # noqa: E402
from hexcpg.sim.presets import GAITS  # noqa: E402


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("first", type=int)
    p.add_argument("end", type=int, help="one past the last seed")
    p.add_argument("grid", type=json.loads, help="JSON: each gain's values, or a list of sets of gains")
    p.add_argument("terrains", nargs="?", default=",".join(TERRAINS))
    p.add_argument("--gait", default="tripod", choices=tuple(GAITS))
    p.add_argument("--criterion", default="2m", choices=("2m", "end"))
    a = p.parse_args()
    if isinstance(a.grid, list) and not all(isinstance(g, dict) for g in a.grid):
        p.error("grid: a list must hold sets of gains (JSON objects)")
    if isinstance(a.grid, dict) and not all(isinstance(v, list) for v in a.grid.values()):
        p.error("grid: each gain's values must be a JSON list")
    if not isinstance(a.grid, (list, dict)):
        p.error("grid: a JSON object of each gain's values, or a list of sets of gains")
    exit_if_held_out(range(a.first, a.end), "check_hybrid_gains")
    with mp.get_context("spawn").Pool(2) as pool:
        sets = a.grid if isinstance(a.grid, list) else [dict(zip(a.grid, values))
                                                         for values in itertools.product(*a.grid.values())]
        for gains in sets:
            got = {t: sum(pool.map(crossed, [(t, s, gains, a.criterion, a.gait) for s in range(a.first, a.end)]))
                   for t in a.terrains.split(",")}
            print(json.dumps({"gains": gains, "gait": a.gait, "criterion": a.criterion, "seeds": [a.first, a.end - 1],
                              "crossed": got, "total": sum(got.values())}), flush=True)


if __name__ == "__main__":
    main()
