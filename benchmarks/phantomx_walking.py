"""How well the three-joint hexapod (phantomx) walks, on held-out start
phases and terrain seeds (HELD_OUT ..): nothing was tuned on them.

1. Flat ground: wave, ripple and tripod (cpg, each gait's preset) from
   SEEDS start phases: how many are classed as their gait (the phase-table
   classifier) and by the support pattern, and the speed in m/s and body
   lengths per second (mean, min, max).
2. Steps: the hybrid tripod's success rate against the step height over
   the same start phases, and its 50 % point by bisection on the rate (to
   1 mm), with the rate's Wilson interval at the values either side; the
   target is 0.6 of the standing hip height.  Twice: with phantomx's own
   stumbling lift (its default, 0.075 m of leg space: chosen on training
   start phases 1-12 at a 72 mm step, 0.07 8/12, 0.075 10/12, 0.08 9/12,
   0.085 7/12, 0.09 0/12), and with the seed robot's (SEED_LIFT, 0.0364:
   0/6 there).
3. Terrain: the crossing rate of cpg, hybrid and rules on gaps, blocks,
   mixed and rough fields, for phantomx and the seed's hexapod, terrain
   seeds HELD_OUT .. (start phase the same number), with Wilson intervals.

    .venv/bin/python benchmarks/phantomx_walking.py            # writes docs/data/phantomx-walking.json
    .venv/bin/python benchmarks/phantomx_walking.py --seeds 10 --out /tmp/w.json
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
from pathlib import Path

import hexcpg  # noqa: F401  (first: it selects MuJoCo's headless OpenGL backend before mujoco loads)

import numpy as np
from hexcpg.app.figures.sweep import wilson_interval
from hexcpg.app.studies.limits import climb_succeeds
from hexcpg.app.walk import walk
from hexcpg.sim.config import resolve

ROOT = Path(__file__).resolve().parents[1]
HELD_OUT = 1000
GAITS = ("wave", "ripple", "tripod")
TERRAINS = ("gaps", "blocks", "mixed", "rough")
CONTROLLERS = ("cpg", "hybrid", "rules")
#: The seed robot's stumbling lift [m of leg space] (the option's default; phantomx's own is 0.075).
SEED_LIFT = {"stumble_lift": 0.0364}


def flat(job):
    gait, seed = job
    r = walk(body="phantomx", gait=gait, seed=seed, duration=20.0, video=False)
    g = r.analysis.gait
    return {"gait": gait, "seed": seed, "class": g["class"], "support_class": (g.get("support") or {}).get("support_class"),
            "speed_m_s": r.summary["mean_forward_speed_m_s"],
            "speed_bl_s": g["mean_forward_speed_body_lengths_s"], "double_steps": g.get("multiple_touchdown_legs")}


def climb(job):
    height, seed, gains = job
    ok, _ = climb_succeeds("step_height", height, body="phantomx", controller="hybrid", gait="tripod", seed=seed,
                           duration=60.0, **gains)
    return height, seed, bool(ok)


def steps_fifty(pool, seeds: list[int], hip: float, gains: dict) -> dict:
    """The hybrid tripod's 50 % point on the steps by bisection on the success rate over ``seeds``."""
    done: dict[float, list[bool]] = {}

    def success(h: float) -> float:
        h = round(h, 4)
        if h not in done:
            done[h] = [ok for _, _, ok in pool.map(climb, [(h, s, gains) for s in seeds])]
        return sum(done[h]) / len(seeds)

    lo, hi = 0.03, 0.09
    if success(lo) < 0.5 or success(hi) >= 0.5:
        print(f"steps: no 50 % point in [{lo}, {hi}] m")
    while hi - lo > 0.001:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if success(mid) >= 0.5 else (lo, mid)
    res = {"controller": "hybrid", "gait": "tripod", "gains": gains, "standing_hip_height_m": hip,
           "target_m": 0.6 * hip, "fifty_percent_between_m": [round(lo, 4), round(hi, 4)],
           "rate_at_passed": rate(sum(done[round(lo, 4)]), len(seeds)),
           "rate_at_failed": rate(sum(done[round(hi, 4)]), len(seeds)),
           "rates": {str(h): rate(sum(v), len(v)) for h, v in sorted(done.items())}}
    print(f"steps (hybrid tripod{', ' + json.dumps(gains) if gains else ''}): 50 % point between {lo:.4f} and "
          f"{hi:.4f} m ({lo / hip:.2f}-{hi / hip:.2f} of the hip height {hip:g} m; target 0.6 = {0.6 * hip:.3f} m); "
          f"rate {res['rate_at_passed']['rate']:.0%} at {lo:.4f} m, {res['rate_at_failed']['rate']:.0%} at {hi:.4f} m")
    return res


def crossing(job):
    body, controller, terrain, seed = job
    r = walk(body=body, controller=controller, terrain=terrain, terrain_seed=seed, seed=seed, gait="tripod",
             duration=20.0, video=False)
    c = r.analysis.crossing or {}
    return body, controller, terrain, seed, bool(c.get("crossed")), c.get("progress_m")


def rate(k: int, n: int) -> dict:
    lo, hi = wilson_interval(k, n)
    return {"successes": k, "n": n, "rate": k / n if n else None, "wilson95": [lo, hi]}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", type=int, default=10)
    p.add_argument("--out", type=Path, default=ROOT / "docs" / "data" / "phantomx-walking.json")
    a = p.parse_args(argv)
    seeds = list(range(HELD_OUT, HELD_OUT + a.seeds))
    pool = multiprocessing.get_context("fork").Pool(2)
    out: dict = {"held_out_seeds": [seeds[0], seeds[-1]], "command": "benchmarks/phantomx_walking.py"}

    rows = pool.map(flat, [(g, s) for g in GAITS for s in seeds])
    out["flat"] = {}
    for gait in GAITS:
        here = [r for r in rows if r["gait"] == gait]
        sp, bl = np.array([r["speed_m_s"] for r in here]), np.array([r["speed_bl_s"] for r in here])
        out["flat"][gait] = {"classed_as_gait": rate(sum(r["class"] == gait for r in here), len(here)),
                             "support_classed_as_gait": rate(sum(r["support_class"] == gait for r in here), len(here)),
                             "classes": [r["class"] for r in here], "support_classes": [r["support_class"] for r in here],
                             "speed_m_s": {"mean": sp.mean(), "min": sp.min(), "max": sp.max()},
                             "speed_bl_s": {"mean": bl.mean(), "min": bl.min(), "max": bl.max()}}
        f = out["flat"][gait]
        print(f"flat {gait}: classed {f['classed_as_gait']['successes']}/{len(here)} by phases, "
              f"{f['support_classed_as_gait']['successes']}/{len(here)} by support; speed {sp.mean():.3f} m/s "
              f"({sp.min():.3f}-{sp.max():.3f}), {bl.mean():.2f} BL/s ({bl.min():.2f}-{bl.max():.2f})")

    hip = resolve(body="phantomx").robot.stance().hip_height
    out["steps"] = steps_fifty(pool, seeds, hip, {})
    out["steps_seed_lift"] = steps_fifty(pool, seeds, hip, SEED_LIFT)

    jobs = [(b, c, t, sd) for b in ("phantomx", "hexapod") for c in CONTROLLERS for t in TERRAINS for sd in seeds]
    res = pool.map(crossing, jobs, chunksize=2)
    out["terrain"] = {}
    for b in ("phantomx", "hexapod"):
        for c in CONTROLLERS:
            for t in TERRAINS:
                here = [r for r in res if r[:3] == (b, c, t)]
                k = sum(r[4] for r in here)
                progress = [r[5] for r in here if r[5] is not None]
                out["terrain"][f"{b}/{c}/{t}"] = {**rate(k, len(here)), "progress_m_median": float(np.median(progress))}
                w = out["terrain"][f"{b}/{c}/{t}"]
                print(f"terrain {b:8s} {c:6s} {t:6s}: crossed {k}/{len(here)} (Wilson 95 % "
                      f"{w['wilson95'][0]:.0%}-{w['wilson95'][1]:.0%}), median progress {w['progress_m_median']:.2f} m")
    pool.close()
    a.out.parent.mkdir(parents=True, exist_ok=True)
    a.out.write_text(json.dumps(out, indent=1, default=float) + "\n")
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
