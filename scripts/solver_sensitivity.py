"""How much the rough-ground benchmark's counts depend on the circuit solver's
rounding: the hybrid's 80 rough-field points of the shipped `terrain`
experiment (gaps, blocks, mixed, rough; seeds 0-19) re-run at nearby
tolerances, crossed of 20 per terrain and tolerance.

A tolerance 5-10 % off the default changes the circuit's state by about its
own error (1e-6), as a change of the solver's arithmetic does; through the
contacts that is enough to decide some walks the other way.

    .venv/bin/python scripts/solver_sensitivity.py [--rtol 0.9e-6 0.95e-6 1e-6 1.05e-6 1.1e-6] [--out DIR]
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tomllib
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "src/hexcpg/app/experiments/shipped/terrain.toml"


def experiment_text(rtol: float) -> str:
    points = [p for p in tomllib.loads(SHIPPED.read_text())["points"]
              if p["controller"] == "hybrid" and p["terrain"] != "flat"]
    lines = ["[experiment]", f'name = "hybrid-rtol-{rtol:g}"',
             'description = "the hybrid on the rough fields at one solver tolerance"', "",
             "[base]", "duration = 20.0", 'gait = "tripod"', f"rtol = {rtol!r}", ""]
    for p in points:
        lines.append("[[points]]")
        lines += [f"{k} = {v!r}".replace("'", '"') for k, v in p.items()]
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtol", type=float, nargs="+", default=[0.9e-6, 0.95e-6, 1e-6, 1.05e-6, 1.1e-6])
    ap.add_argument("--out", type=Path, default=ROOT / "runs/solver-sensitivity")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    hexcpg = [sys.executable, "-m", "hexcpg.cli"]
    rows = []
    for rtol in a.rtol:
        exp = a.out / f"hybrid-rtol-{rtol:g}.toml"
        exp.write_text(experiment_text(rtol))
        run = a.out / f"hybrid-rtol-{rtol:g}"
        subprocess.run(hexcpg + ["sweep", str(exp), "--out", str(run), "-q"], check=True)
        subprocess.run(hexcpg + ["results", str(run), "--csv", str(run / "results.csv"), "-q"], check=True)
        counts = pd.read_csv(run / "results.csv").groupby("terrain").crossed.sum()
        rows.append({"rtol": rtol, **{t: int(counts.get(t, 0)) for t in ("gaps", "blocks", "mixed", "rough")}})
        print(rows[-1], flush=True)
    table = pd.DataFrame(rows)
    print(table.to_string(index=False))
    print("total crossed of", 20 * len(rows), "per terrain:", table[["gaps", "blocks", "mixed", "rough"]].sum().to_dict())


if __name__ == "__main__":
    main()
