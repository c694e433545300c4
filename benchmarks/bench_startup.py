"""Start-up costs, measured side by side in one run (issue 28's targets):
`import hexcpg` beyond a bare interpreter (target <= 0.3 s), `hexcpg --help`
(target <= 0.4 s), and a walk's fixed cost through the CLI with --no-video:
the command's wall time minus the simulation's own wall time from its
summary.json (target <= 1.5 s). Medians of --repeats runs; this 2-core
machine is noisy, so read the spread too.

    .venv/bin/python benchmarks/bench_startup.py [--repeats 5]
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    py = sys.executable
    rows: dict[str, list[float]] = {"bare interpreter": [], "import hexcpg": [], "hexcpg --help": [],
                                    "walk 10 s --no-video (CLI total)": [], "  its simulation": [],
                                    "  fixed cost (total - simulation)": []}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(a.repeats):  # interleaved: each repeat measures every row once
            rows["bare interpreter"].append(wall([py, "-c", "pass"]))
            rows["import hexcpg"].append(wall([py, "-c", "import hexcpg"]))
            rows["hexcpg --help"].append(wall([py, "-m", "hexcpg", "--help"]))
            out = Path(tmp) / f"w{i}"
            total = wall([py, "-m", "hexcpg", "walk", "--duration", "10", "--no-video", "--out", str(out)])
            sim = json.loads((out / "summary.json").read_text())["run"]["wall_time_s"]
            rows["walk 10 s --no-video (CLI total)"].append(total)
            rows["  its simulation"].append(sim)
            rows["  fixed cost (total - simulation)"].append(total - sim)
    med = {k: statistics.median(v) for k, v in rows.items()}
    print(f"{'':38}{'median [s]':>12}{'min':>8}{'max':>8}   ({a.repeats} runs, interleaved)")
    for k, v in rows.items():
        print(f"{k:38}{med[k]:>12.3f}{min(v):>8.3f}{max(v):>8.3f}")
    print(f"import hexcpg beyond the interpreter: {med['import hexcpg'] - med['bare interpreter']:.3f} s "
          f"(target <= 0.3); --help {med['hexcpg --help']:.3f} s (target <= 0.4); walk fixed cost "
          f"{med['  fixed cost (total - simulation)']:.3f} s (target <= 1.5)")


if __name__ == "__main__":
    main()
