"""What decides a gaps field for the hybrid tripod: the narrowest strip of
ground between two of its gaps.  For a range of terrain seeds (terrain seed
= start phase = seed, the gaps field at its default difficulty) it walks the
defaults for END_ALLOWANCE seconds and tabulates crossings to the far end
(`crossed_to_end`, tune_hybrid.py's --criterion end) against the narrowest
strip; with --try it also walks each given change of options on the fields
whose narrowest strip is below --below (a search, so held-out seeds are
refused then).

    .venv/bin/python scripts/gap_strips.py 0 40
    .venv/bin/python scripts/gap_strips.py 1000 1020          # evaluation only: held-out seeds allowed
    .venv/bin/python scripts/gap_strips.py 0 40 --try '[{"search_retract": 0.0}, {"climb_drop": 0.03}]'
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from tune_hybrid import crossed  # noqa: E402
from hexcpg.core.seeds import exit_if_held_out  # noqa: E402

#: Bins of the narrowest strip [m] the crossings are counted in.
BINS = (0.0, 0.19, 0.27, 10.0)


def narrowest_strip(seed: int) -> float:
    """The shortest stretch of ground between two neighbouring gaps of the gaps field ``seed`` [m]."""
    from hexcpg.sim import resolve
    gaps = resolve(terrain="gaps", terrain_seed=seed, controller="hybrid").terrain.gaps
    return min(b[0] - a[1] for a, b in zip(gaps, gaps[1:]))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("first", type=int)
    p.add_argument("end", type=int, help="one past the last seed")
    p.add_argument("--try", dest="changes", type=json.loads, default=[],
                   help="a JSON list of option changes to walk on the narrow fields")
    p.add_argument("--below", type=float, default=0.27, help="narrow: the narrowest strip below this [m]")
    a = p.parse_args(argv)
    seeds = range(a.first, a.end)
    if a.changes:
        exit_if_held_out(seeds, "gap_strips --try")
    strips = {s: narrowest_strip(s) for s in seeds}
    narrow = [s for s in seeds if strips[s] < a.below]
    jobs = [("gaps", s, {}, "end") for s in seeds] + [("gaps", s, c, "end") for c in a.changes for s in narrow]
    with mp.get_context("fork").Pool(2) as pool:
        ok = pool.map(crossed, jobs, chunksize=1)
    base = dict(zip(seeds, ok[:len(seeds)]))
    print(f"seeds {a.first}-{a.end - 1}, hybrid tripod on gaps, the far end within 60 s: crossed of walks by the "
          "narrowest strip between gaps")
    for lo, hi in zip(BINS, BINS[1:]):
        here = [s for s in seeds if lo <= strips[s] < hi]
        print(f"  {lo:.2f}-{hi:.2f} m: {sum(base[s] for s in here)} of {len(here)}")
    for i, change in enumerate(a.changes):
        got = ok[len(seeds) + i * len(narrow):len(seeds) + (i + 1) * len(narrow)]
        print(f"  {json.dumps(change)} on the {len(narrow)} fields below {a.below:g} m: {sum(got)} "
              f"(defaults {sum(base[s] for s in narrow)})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
