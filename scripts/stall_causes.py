"""Where and how the hybrid stalls on the gaps and blocks fields (the wave
and the ripple, or the gaits given with --gait): for each terrain seed
(= start phase) it walks the gait for its allowance (terrain_heldout.py's:
FAR_END_ALLOWANCE) and, for a walk that does not reach
the far end, looks at its stall (from when the body centre first came
within 2 cm of the furthest it got, to the end; a walk that gained 2 cm in
its last 30 s, or a third of a shorter allowance, is "slow", not stalled):
on gaps, which feet hang in a gap (the tip over a gap and below the
ground's level, most of the stall) and where the body
centre is against the gap behind it; on blocks, the tallest riser within 3
cm ahead of each foot (the ground's rise from under the tip to ahead of it)
and the body box's clearance over the ground under its centre; on both, how
much of the stall the body rests on something (its touch sensor), its
height against its first 5 s, how many feet carry it (in contact), its
pitch, how much of the stall both front and both rear feet are off the
ground and where the middle feet stand against the body centre (a body
see-sawing on its middle legs), and whether and which way the body tipped
over (past 45 degrees).  --body walks
another body (its stall measures as above; the hips' geometry is the seed
robot's).

    .venv/bin/python scripts/stall_causes.py 0 20            # training seeds 0-19
    .venv/bin/python scripts/stall_causes.py 0 20 --gains '{"search_retract": -0.6, "search_delay": 0.05}'
    .venv/bin/python scripts/stall_causes.py 100 140 --gait tripod --terrain gaps
    .venv/bin/python scripts/stall_causes.py 100 110 --gait tripod --terrain gaps --body phantomx

With --gains (a trial of other reflex gains, so a search: held-out seeds are
refused) every walk takes them; with --defaults every walk takes the hybrid's
default gains and its gait's preset mapping, not the gait's own hybrid gains and
mapping (hexcpg.sim.presets: the ripple and the wave have their own).
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp

import hexcpg  # noqa: F401  (first: MuJoCo's headless OpenGL backend)

import numpy as np
from hexcpg.analysis.motion import FAR_END_ALLOWANCE
from hexcpg.core.seeds import exit_if_held_out

ALLOWANCE = FAR_END_ALLOWANCE   # s per gait: the benchmark's
GAITS = ("wave", "ripple")      # the gaits looked at unless --gait is given
TERRAINS = ("gaps", "blocks")
AHEAD = 0.03        # m: how far ahead of a foot a riser counts
TIPPED_DEG = 45.0   # degrees from upright past which the body has tipped over


def stall_time(gait: str) -> float:
    """How long a walk must go without gaining 2 cm to count as stalled [s]: 30 s, or a third of a shorter
    allowance (the tripod's 60 s: 20 s)."""
    return min(30.0, ALLOWANCE[gait] / 3.0)


def stall(job):
    from hexcpg.app.walk import walk
    body, gait, terrain, seed, gains = job
    r = walk(body=body, controller="hybrid", terrain=terrain, terrain_seed=seed, seed=seed, gait=gait,
             duration=ALLOWANCE[gait], video=False, **gains)
    tr, arena = r.trajectory, r.config.terrain
    x, dt = tr.pos[:, 0], tr.t[1] - tr.t[0]
    out = {"gait": gait, "terrain": terrain, "seed": seed, "crossed": bool(r.analysis.crossing["crossed_to_end"]),
           "furthest_m": float(x.max() - x[0])}
    if out["crossed"]:
        return out
    start = int(np.argmax(x >= x.max() - 0.02))
    roll, pitch = tr.euler[:, 0], tr.euler[:, 1]
    tilted = np.degrees(np.arccos(np.clip(np.cos(roll) * np.cos(pitch), -1.0, 1.0))) > TIPPED_DEG
    if tilted.any():   # when, where and which way the body first tipped over (pitch > 0: nose down)
        k = int(np.argmax(tilted))
        how = ("on its side" if abs(roll[k]) > abs(pitch[k]) else "nose down" if pitch[k] > 0 else "tail down")
        out["tipped"] = {"t_s": float(tr.t[k]), "x_m": float(x[k]), "how": how}
    out["stalled"] = bool(tr.t[-1] - tr.t[start] >= stall_time(gait))   # no 2 cm gained since
    tips = tr.foot_pos[start:]                       # (T, legs, 3)
    out.update(stall_x=float(x[start:].mean()), stall_from_s=float(tr.t[start]),
               body_rests=float(tr.body_contact[start:].mean()), height_m=float(tr.pos[start:, 2].mean()),
               start_height_m=float(tr.pos[: max(1, int(5 / dt)), 2].mean()),
               feet_down=float(np.median(tr.contact[start:].sum(axis=1))),
               two_or_fewer=float((tr.contact[start:].sum(axis=1) <= 2).mean()),
               yaw_deg=float(np.degrees(np.median(np.abs(np.angle(np.exp(1j * (tr.euler[start:, 2] - tr.euler[0, 2]))))))),
               roll_deg=float(np.degrees(np.median(np.abs(tr.euler[start:, 0])))))
    # the body as a see-saw on its middle legs: its pitch, which end's feet are both off the ground, and
    # where the middle feet stand along the heading against the body centre
    down = tr.contact[start:].astype(bool)
    ends = {end: [i for i, leg in enumerate(tr.legs) if leg.endswith(end)] for end in "FMR"}
    yaw = tr.euler[start:, 2]
    rel = tips[:, ends["M"], :2] - tr.pos[start:, None, :2]
    out.update(pitch_deg=float(np.degrees(np.median(pitch[start:]))),   # > 0: nose down
               front_off=float((~down[:, ends["F"]]).all(axis=1).mean()),
               rear_off=float((~down[:, ends["R"]]).all(axis=1).mean()),
               middle_ahead_m=float(np.median(rel[..., 0] * np.cos(yaw)[:, None] + rel[..., 1] * np.sin(yaw)[:, None])))
    if terrain == "gaps":
        over = np.zeros(tips.shape[:2], dtype=bool)
        for a, b in arena.gaps:
            over |= (tips[:, :, 0] >= a) & (tips[:, :, 0] < b)
        hanging = (over & (tips[:, :, 2] < -0.01)).mean(axis=0)   # the share of the stall each foot hangs
        behind = [b for a, b in arena.gaps if b <= out["stall_x"]]
        rear = out["stall_x"] - r.config.robot.hip_spacing   # the rear hips (the walks keep their heading)
        short = [b - rear for a, b in arena.gaps if a <= rear < b] if body == "hexapod" else []
        moved = np.percentile(tips[:, :, 0], 95, axis=0) - np.percentile(tips[:, :, 0], 5, axis=0)

        def spread(a):   # 5-95 % range over the stall, per leg
            return np.percentile(a[start:], 95, axis=0) - np.percentile(a[start:], 5, axis=0)
        # how much of its target's swing each hip makes (well under 1: the leg is held); none for a target
        # that hardly swings (under 0.05 rad)
        aimed = spread(tr.hip_target)
        follows = np.where(aimed > 0.05, spread(tr.hip) / np.maximum(aimed, 0.05), np.nan)
        out.update(hanging={leg: float(h) for leg, h in zip(tr.legs, hanging)},
                   moved_m={leg: float(m) for leg, m in zip(tr.legs, moved)},   # along the path, 5-95 %
                   follows={leg: float(f) for leg, f in zip(tr.legs, follows)},
                   target_swing={leg: float(w) for leg, w in zip(tr.legs, aimed)},
                   depth_m={leg: float(-np.median(tips[:, i, 2][over[:, i]])) if over[:, i].any() else 0.0
                            for i, leg in enumerate(tr.legs)},   # how far below the ground's level, over a gap
                   behind_m=out["stall_x"] - max(behind) if behind else float("nan"),
                   rear_short_m=short[0] if short else None)
    else:
        under = arena.height_at(tips[:, :, 0], tips[:, :, 1])
        ahead = arena.height_at(tips[:, :, 0] + AHEAD, tips[:, :, 1])
        riser = np.maximum(ahead - under, 0.0).max(axis=0)
        ground = arena.height_at(tr.pos[start:, 0], tr.pos[start:, 1])
        bottom = tr.pos[start:, 2] - 0.5 * r.config.robot.body_height
        out.update(riser={leg: float(h) for leg, h in zip(tr.legs, riser)},
                   clearance_m=float(np.median(bottom - ground)))
    return out


def reach() -> float:
    """How far fore and aft of its hip the seed robot's foot reaches [m] (femur x sin of the hip's range)."""
    from hexcpg.robot.config import RobotConfig
    body = RobotConfig()
    return float(body.femur_length * np.sin(body.hip_range))


def hanging_against_others(stalled: list[dict], legs: list[str], key: str, scale: float, unit: str,
                           others: bool = True) -> str:
    """A per-leg stall measure's median and quartiles over the hanging feet (and the other legs' median)."""
    hung = [r[key][leg] * scale for r in stalled for leg in legs if r["hanging"][leg] >= 0.5]
    other = [r[key][leg] * scale for r in stalled for leg in legs if r["hanging"][leg] < 0.5]
    if np.isnan(hung).all():
        return "none (their targets hardly swing)"
    q1, q2, q3 = np.nanpercentile(hung, [25, 50, 75])
    return (f"median {q2:.2f}{unit} (quartiles {q1:.2f}-{q3:.2f})"
            + (f"; the other legs' {np.nanmedian(other):.2f}{unit}" if others and not np.isnan(other).all() else ""))


def report(rows: list[dict], gait: str, terrain: str, body: str = "hexapod") -> None:
    mine = [r for r in rows if r["gait"] == gait and r["terrain"] == terrain]
    failed = [r for r in mine if not r["crossed"]]
    stalled = [r for r in failed if r["stalled"]]
    print(f"\n{gait} on {terrain}: {len(mine) - len(failed)} of {len(mine)} reached the far end in {ALLOWANCE[gait]:g} s "
          f"(furthest: median {np.median([r['furthest_m'] for r in mine]):.2f} m); {len(stalled)} stalled (no 2 cm "
          f"in their last {stall_time(gait):g} s or more), {len(failed) - len(stalled)} slow")
    for r in stalled:
        common = (f"seed {r['seed']:3d}: from {r['stall_from_s']:5.1f} s at x = {r['stall_x']:.2f} m; body resting "
                  f"{r['body_rests']:.0%}, height {r['height_m'] * 100:.1f} cm (first 5 s {r['start_height_m'] * 100:.1f}), "
                  f"{r['feet_down']:g} feet down (median; two or fewer {r['two_or_fewer']:.0%}), turned "
                  f"{r['yaw_deg']:.0f} deg, rolled {r['roll_deg']:.0f} deg (medians)")
        if "tipped" in r:
            common += f"; tipped over at {r['tipped']['t_s']:.1f} s ({r['tipped']['how']}, x = {r['tipped']['x_m']:.2f} m)"
        if terrain == "gaps":
            feet = ", ".join(f"{leg} {h:.0%}" for leg, h in r["hanging"].items() if h >= 0.5) or "none"
            moved = ", ".join(f"{leg} {r['moved_m'][leg] * 100:.1f}" for leg, h in r["hanging"].items() if h >= 0.5)
            where = (f"{r['behind_m'] * 100:.1f} cm past a gap's far edge" if np.isfinite(r["behind_m"])
                     else "not past a gap")
            print(f"  {common}; {where}; hanging in a gap: {feet}"
                  + (f" (each moving {moved} cm along the path, 5-95 %)" if moved else ""))
        else:
            feet = ", ".join(f"{leg} {h * 100:.1f}" for leg, h in r["riser"].items())
            print(f"  {common}; body clearance {r['clearance_m'] * 100:.1f} cm; tallest riser ahead [cm]: {feet}")
    if not stalled:
        return
    legs = list((stalled[0].get("hanging") or stalled[0].get("riser")).keys())
    if terrain == "gaps":
        short = [r["rear_short_m"] for r in stalled if r["rear_short_m"] is not None]
        if short:
            print(f"  the rear hips over a gap at the stall in {len(short)} of {len(stalled)}, "
                  f"{min(short) * 100:.1f}-{max(short) * 100:.1f} cm short of its far edge")
        counts = {leg: sum(r["hanging"][leg] >= 0.5 for r in stalled) for leg in legs}
        rear = sum(all(r["hanging"][leg] >= 0.5 for leg in legs if leg.endswith("R")) for r in stalled)
        front = sum(all(r["hanging"][leg] >= 0.5 for leg in legs if leg.endswith("F")) for r in stalled)
        hung = [r["moved_m"][leg] for r in stalled for leg in legs if r["hanging"][leg] >= 0.5]
        if hung:
            stroke = f"; its stroke spans {2 * reach() * 100:.1f} cm" if body == "hexapod" else ""
            print(f"  a hanging foot's travel along the path over the stall (5-95 %): median {np.median(hung) * 100:.1f} "
                  f"cm, at most {max(hung) * 100:.1f} cm{stroke}")
            for key, what, scale, unit in (("follows", "its hip's swing against its target's (5-95 %)", 1.0, ""),
                                           ("depth_m", "its tip below the ground's level while over a gap", 100.0, " cm"),
                                           ("target_swing", "its hip target's swing (5-95 %)", 1.0, " rad")):
                print(f"  {what}: " + hanging_against_others(stalled, legs, key, scale, unit, key != "depth_m"))
        side = sum(any(all(r["hanging"][leg] >= 0.5 for leg in legs if leg.startswith(s)) for s in "LR")
                   for r in stalled)
        print(f"  a foot hangs in a gap, stalls of {len(stalled)}: " + ", ".join(f"{k} {v}" for k, v in counts.items())
              + f"; both rear feet {rear}, both front feet {front}, every foot of one side {side}")
    else:
        tall = [max(r["riser"].values()) for r in stalled]
        print(f"  the tallest riser ahead of a foot: median {np.median(tall) * 100:.1f} cm (range "
              f"{min(tall) * 100:.1f}-{max(tall) * 100:.1f}); body clearance median "
              f"{np.median([r['clearance_m'] for r in stalled]) * 100:.1f} cm")
    print("  pitch (median over each stall, > 0 nose down): " + ", ".join(f"{r['pitch_deg']:.1f}" for r in stalled)
          + " deg; both front feet off the ground: " + ", ".join(f"{r['front_off']:.0%}" for r in stalled)
          + "; both rear feet: " + ", ".join(f"{r['rear_off']:.0%}" for r in stalled)
          + "; the middle feet ahead of the body centre (median): "
          + ", ".join(f"{r['middle_ahead_m'] * 100:.1f}" for r in stalled) + " cm")
    tipped = [r["tipped"]["how"] for r in failed if "tipped" in r]
    print(f"  tipped over (past {TIPPED_DEG:g} degrees) in {len(tipped)} of the {len(failed)} that failed"
          + (": " + ", ".join(f"{how} {tipped.count(how)}" for how in sorted(set(tipped))) if tipped else ""))
    yaws = ", ".join(f"{r['yaw_deg']:.0f}" for r in stalled)
    rolls = ", ".join(f"{r['roll_deg']:.0f}" for r in stalled)
    print(f"  turned from the start heading (median over the stall): {yaws} deg; rolled {rolls} deg")
    print(f"  the body rests on something over half the stall in {sum(r['body_rests'] > 0.5 for r in stalled)}; "
          f"feet down (median over the stall): median {np.median([r['feet_down'] for r in stalled]):g}, two or fewer "
          f"feet down over half the stall in {sum(r['two_or_fewer'] > 0.5 for r in stalled)}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("first", type=int)
    p.add_argument("end", type=int, help="one past the last seed")
    p.add_argument("--gains", type=json.loads, default={}, help="reflex gains (JSON) every walk takes")
    p.add_argument("--defaults", action="store_true", help="the hybrid's default gains and the preset mapping, not each gait's own")
    p.add_argument("--gait", action="append", choices=tuple(ALLOWANCE), help="a gait to look at (repeat; "
                   f"default {' and '.join(GAITS)})")
    p.add_argument("--terrain", action="append", choices=TERRAINS, help="a field to look at (repeat; default both)")
    p.add_argument("--body", default="hexapod", help="the body walked (the seed's robot unless given)")
    a = p.parse_args(argv)
    gaits, terrains = tuple(a.gait or GAITS), tuple(a.terrain or TERRAINS)
    if a.gains:
        exit_if_held_out(range(a.first, a.end), "stall_causes --gains")
    gains_of = {g: dict(a.gains) for g in gaits}
    if a.defaults:   # every gain a gait brings at the controller's default, its mapping at its preset's
        from hexcpg.control.feedback import ControllerConfig
        from hexcpg.sim.presets import GAITS as PRESETS
        own = {k for g in gaits for k, _ in PRESETS[g].hybrid_gains}
        for g in gaits:   # (given values still win)
            preset_lift = {k: PRESETS[g].mapping[k] for k, _ in PRESETS[g].hybrid_mapping}
            gains_of[g] = {**{k: getattr(ControllerConfig(), k) for k in sorted(own)}, **preset_lift, **a.gains}
    from hexcpg.core.errors import HexcpgError
    from hexcpg.robot.config import RobotConfig
    from hexcpg.sim import resolve
    try:   # a wrong body or gain is one line here, not a traceback from a worker
        for g in gaits:
            resolve(body=a.body, controller="hybrid", gait=g, terrain="gaps", terrain_seed=a.first, **gains_of[g])
    except HexcpgError as e:
        raise SystemExit(f"stall_causes: {e}") from None
    body = RobotConfig()
    print(f"body {a.body}" + (" (the geometry below is the seed robot's)" if a.body != "hexapod" else ""))
    widths = [b - a for s in range(a.first, a.end) for a, b in resolve(terrain="gaps", terrain_seed=s).terrain.gaps]
    print(f"seeds {a.first}-{a.end - 1}; gaps {min(widths) * 100:.1f}-{max(widths) * 100:.1f} cm wide; body "
          f"{body.body_length * 100:.0f} cm long, hips {body.hip_spacing * 100:.0f} cm apart, each foot's reach "
          f"+-{reach() * 100:.1f} cm fore and aft of its hip")
    for g in gaits:
        print(f"{g} gains: {json.dumps(gains_of[g]) if gains_of[g] else 'its own (the ripple, the wave), else the defaults'}")
    jobs = [(a.body, g, t, s, gains_of[g]) for g in gaits for t in terrains for s in range(a.first, a.end)]
    with mp.get_context("fork").Pool(2) as pool:
        rows = pool.map(stall, jobs, chunksize=1)
    for g in gaits:
        for t in terrains:
            report(rows, g, t, a.body)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
