"""Write examples/*.ipynb, one notebook per investigation of the seed's
worksheet, from the cells below (this script is their source: edit here,
rerun, commit both).  The test suite executes every notebook.

    .venv/bin/python scripts/make_notebooks.py
"""
from __future__ import annotations

from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

SETUP = """import hexcpg
import matplotlib.pyplot as plt
import numpy as np"""

NOTEBOOKS = {
    "01-reproduce-the-gaits": [
        "# 1. Reproduce the gaits\nThe seed's circuit drives the robot in the wave, ripple and tripod gaits. Each walk "
        "is analysed: its measured phases against the circuit's target table, and the gait class.",
        SETUP,
        """walks = {g: hexcpg.walk(gait=g, duration=10, video=False) for g in ("wave", "ripple", "tripod")}
for g, r in walks.items():
    legs = r.analysis.gait["legs"]
    print(g, "->", r.analysis.gait_class, {leg: round(v["phase_deg"]) for leg, v in legs.items()})""",
        "MD A walk shows itself in the notebook (its summary numbers; written walks also show figures and video):",
        """walks["tripod"]""",
        """fig, ax = plt.subplots(figsize=(6, 2.5))
tr = walks["tripod"].trajectory
m = tr.t < 3
for i, leg in enumerate(["LF", "LM", "LR", "RF", "RM", "RR"]):
    ax.fill_between(tr.t[m], i, i + 0.8, where=tr.contact[m, i] < 0.5, color="k", step="post")
ax.set(yticks=np.arange(6) + 0.4, yticklabels=["LF", "LM", "LR", "RF", "RM", "RR"], xlabel="time [s]",
       title="tripod footfalls (black = foot raised)");""",
    ],
    "02-gait-speeds": [
        "# 2. Gait speeds\nThe speed of each gait with its preset, and with one shared mapping, frequency and "
        "threshold (`--phase` without `--gait`).",
        SETUP,
        """preset = {g: hexcpg.walk(gait=g, duration=12, video=False).analysis.motion["mean_forward_speed_m_s"]
          for g in ("wave", "ripple", "tripod")}
shared = {g: hexcpg.walk(phase=p, duration=12, video=False).analysis.motion["mean_forward_speed_m_s"]
          for g, p in (("wave", 60.0), ("ripple", 90.0), ("tripod", 180.0))}
print("presets:", {k: round(v, 3) for k, v in preset.items()})
print("shared set:", {k: round(v, 3) for k, v in shared.items()})""",
        """x = np.arange(3)
fig, ax = plt.subplots(figsize=(5, 3))
ax.bar(x - 0.2, list(preset.values()), 0.4, label="presets")
ax.bar(x + 0.2, list(shared.values()), 0.4, label="shared set")
ax.set(xticks=x, xticklabels=list(preset), ylabel="speed [m/s]"); ax.legend();""",
    ],
    "03-oscillator-parameters": [
        "# 3. The oscillator's parameters\nHow the stepping frequency (omega = 2 pi freq), the limit cycle's "
        "radius (mu) and its rate of approach (alpha) change the tripod's speed.",
        SETUP,
        """def speed(**kw):
    return hexcpg.walk(gait="tripod", duration=8, video=False, **kw).analysis.motion["mean_forward_speed_m_s"]

freqs = [1.0, 1.5, 1.87, 2.2]
mus = [1.8, 2.25, 3.0]
alphas = [1.0, 5.0, 20.0]
rows = {"freq [Hz]": [(f, speed(freq=f)) for f in freqs], "mu": [(m, speed(mu=m)) for m in mus],
        "alpha": [(a, speed(alpha=a)) for a in alphas]}
for name, vals in rows.items():
    print(name, [(v, round(s, 3)) for v, s in vals])""",
        """fig, axes = plt.subplots(1, 3, figsize=(10, 3), sharey=True)
for ax, (name, vals) in zip(axes, rows.items()):
    ax.plot(*zip(*vals), "o-"); ax.set(xlabel=name)
axes[0].set_ylabel("speed [m/s]");""",
    ],
    "04-novel-phases": [
        "# 4. Novel phase shifts\nPhases between the classic ones, with the shared set: which gait does each "
        "become, and how fast?",
        SETUP,
        """for phase in (30.0, 45.0, 120.0, 150.0, 240.0):
    r = hexcpg.walk(phase=phase, duration=12, video=False)
    a = r.analysis
    print(f"{phase:5.0f} deg: {a.motion['mean_forward_speed_m_s']:.3f} m/s, class {a.gait_class or a.gait_error}")""",
    ],
    "05-ramps-and-steps": [
        "# 5. Ramps and steps\nThe tripod on a ramp and over a step; whether it reaches the top, and when.",
        SETUP,
        """for terrain in ({"terrain": "ramp", "slope": 8.0}, {"terrain": "steps", "step_height": 0.02}):
    r = hexcpg.walk(gait="tripod", duration=15, video=False, terrain_start=0.5, **terrain)
    c = r.analysis.climb
    print(terrain, "reached the top" if c["reached_top"] else "did not reach the top", c["time_to_top_s"])""",
    ],
    "06-quadrature-circuit": [
        "# 6. The quadrature circuit\nThe alternative circuit builds every leg's signal from the oscillator's two "
        "90-degree states (cos theta y0 + sin theta y1) instead of chains of phase-shift neurons.",
        SETUP,
        """for name in ("reference", "quadrature"):
    c = hexcpg.reference_circuit(gait="tripod") if name == "reference" else hexcpg.quadrature_circuit(gait="tripod")
    sol = c.integrate(10.0)
    print(c)
    print({row["leg"]: round(row["measured_deg"], 1) % 360 for row in sol.phase_table})""",
        """r = hexcpg.walk(gait="tripod", circuit="quadrature", duration=10, video=False)
r""",
    ],
    "07-turning": [
        "# 7. Turning\nThe seed asks for turning by modifying the oscillator. `osc_shift` moves the Hopf limit "
        "cycle's centre (the quadrature circuit's legs read the oscillator directly); the radius of the circular "
        "track falls as the shift grows. The ripple turns left, the tripod right.",
        SETUP,
        """shifts = [0.1, 0.2, 0.25]
osc = []
for s in shifts:
    a = hexcpg.walk(gait="ripple", circuit="quadrature", osc_shift=s, duration=15, video=False).analysis
    osc.append((s, a.gait["turning"]["radius_m"]))
    print(f"shift {s}: radius {osc[-1][1]:.2f} m, class {a.gait_class}, yaw rate {a.gait['turning']['yaw_rate_deg_s']:+.2f} deg/s")""",
        "MD The leg-neuron mechanism (`turn`) shrinks the inner side's strokes instead, leaving the oscillator alone.",
        """turns = [0.2, 0.4, 0.6]
res = []
for turn in turns:
    a = hexcpg.walk(gait="tripod", turn=turn, duration=15, video=False).analysis
    res.append((turn, a.gait["turning"]["radius_m"], a.gait["path_speed_m_s"]))
    print(f"turn {turn}: radius {res[-1][1]:.2f} m, speed along the path {res[-1][2]:.3f} m/s")""",
        """fig, (a1, a2) = plt.subplots(1, 2, figsize=(8, 3))
a1.plot([s for s, _ in osc], [r for _, r in osc], "o-")
a1.set(xlabel="oscillator shift (ripple)", ylabel="radius [m]", yscale="log")
a2.plot([t for t, _, _ in res], [r for _, r, _ in res], "o-")
a2.set(xlabel="turn command (tripod)", ylabel="radius [m]", yscale="log");""",
    ],
}


def main() -> None:
    out = Path(__file__).resolve().parents[1] / "examples"
    out.mkdir(exist_ok=True)
    for name, cells in NOTEBOOKS.items():
        # a cell is markdown when it starts with "# " (a heading) or "MD " (prose), else code
        nb = new_notebook(cells=[new_markdown_cell(c.removeprefix("MD ")) if c.startswith(("# ", "MD "))
                                 else new_code_cell(c) for c in cells],
                          metadata={"kernelspec": {"name": "python3", "display_name": "Python 3",
                                                   "language": "python"}})
        for i, cell in enumerate(nb.cells):  # stable ids, so a rerun changes only what changed
            cell["id"] = f"{name[:2]}-cell-{i:02d}"
        nbformat.write(nb, out / f"{name}.ipynb")
        print(f"wrote examples/{name}.ipynb")


if __name__ == "__main__":
    main()
