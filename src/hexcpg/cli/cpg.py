"""`hexcpg cpg` and `hexcpg compare-circuits`."""
from __future__ import annotations

import argparse
import csv
import io
import logging
import time
from pathlib import Path


from ..app.figures.circuits import lock_figure, mismatch_figure
from ..app.figures.cpg import CPG_FIGURES, write_cpg_figures
from ..app.studies.compare_circuits import compare_circuits
from ..circuit import BUILT_IN
from ..circuit.spec import silent_legs
from ..core.files import VECTOR_FORMATS, safe_name, save_figure, write_csv, write_json, write_text
from ..core.folders import check_writable, commit, locked, staged
from ..sim.config import OPTIONS
from ..sim.presets import GAITS, circuit_with_preset
from .commands import HELP
from .flags import add_flag, out_folder
from ..core.lazy import lazy_import

plt = lazy_import("matplotlib.pyplot")

#: The options of `hexcpg cpg`: the circuit's, and the run's that apply to it.
CPG_RUN = ("duration", "rtol", "atol")


def print_phase_table(rows: list[dict]) -> None:
    print(f"{'leg':<4}{'target [deg]':>14}{'measured [deg]':>16}{'error [deg]':>13}{'amplitude':>11}")
    for r in rows:
        tgt = "-" if r["target_deg"] is None else f"{r['target_deg']:.1f}"
        err = "-" if r["error_deg"] is None else f"{r['error_deg']:+.3f}"
        print(f"{r['leg']:<4}{tgt:>14}{r['measured_deg']:>16.3f}{err:>13}{r['amplitude']:>11.4f}")


def circuit_kwargs(a: argparse.Namespace) -> dict:
    return {o.name: getattr(a, o.name) for o in OPTIONS.values()
            if o.table == "circuit" and getattr(a, o.name, None) is not None}


def run_cpg(a: argparse.Namespace) -> int:
    for name in ("duration", "rtol", "atol", "sample_rate"):  # the ranges their declarations state
        OPTIONS[name].coerce(getattr(a, name), "--" + name.replace("_", "-"))
    kw = circuit_kwargs(a)
    circuit = circuit_with_preset(**kw)
    for w in silent_legs(circuit.spec):
        logging.getLogger("hexcpg").warning(w)
    out = a.out or Path("runs") / safe_name(f"cpg-{circuit.options.get('gait') or circuit.name}")
    out = check_writable(out)  # before the work
    t0 = time.perf_counter()
    sol = circuit.integrate(a.duration, rtol=a.rtol, atol=a.atol, sample_rate=a.sample_rate)
    wall = time.perf_counter() - t0
    phases = sol.phase_table
    summary = {
        "circuit": circuit.name,
        "parameters": {**circuit.options, "duration": a.duration, "rtol": a.rtol, "atol": a.atol,
                       "sample_rate": a.sample_rate},
        "n_states": circuit.n_states,
        "phase_measurement": "least-squares fit of c + A cos(omega t - lag) over the last half "
                             "of the run, trimmed to whole periods; lags relative to LF",
        "legs": {r["leg"]: {k: v for k, v in r.items() if k != "leg"} for r in phases},
        "solver": {"method": "rkf45 (C core, threshold switches located as events)",
                   **sol.stats.as_dict(), "wall_time_s": wall},
    }
    with staged(out) as staging:  # every file staged, then moved in as one run (stale figures removed)
        header, table = sol.columns()
        write_csv(staging / "neurons.csv", header, table)
        write_json(staging / "summary.json", summary)
        figures = [] if a.no_figures else [p.name for p in write_cpg_figures(sol, staging)]
        files = ["neurons.csv", "summary.json", *figures,
                 *(p.name for p in sorted(staging.iterdir()) if p.suffix.lstrip(".") in VECTOR_FORMATS)]
        known = ("neurons.csv", "summary.json", *CPG_FIGURES,
                 *(f.replace(".png", "." + e) for f in CPG_FIGURES for e in VECTOR_FORMATS))
        with locked(out):
            commit(staging, out, files, known)
    phase = f"phase {circuit.spec.phase:g} deg, " if circuit.spec.phase is not None else ""
    print(f"{circuit.name} circuit, {circuit.n_states} states, {phase}"
          f"{a.duration:g} s in {wall * 1e3:.1f} ms ({sol.stats.n_accepted} steps, "
          f"{sol.stats.n_rejected} rejected, {sol.stats.nfev} evaluations)")
    print_phase_table(phases)
    print(f"wrote {out}/neurons.csv, summary.json" + (f" and {len(figures)} figures" if figures else ""))
    return 0


def run_compare(a: argparse.Namespace) -> int:
    kinds = list(BUILT_IN) + [str(p) for p in a.circuits]
    out = check_writable(a.out)
    cols = ("circuit", "gait", "neurons", "lock_time_s", "first_crossings_s", "steady_error_deg", "error_at_0.5x_deg",
            "error_at_2x_deg", "walk_speed_m_s", "walk_class")
    print("  ".join(f"{c:>16}" for c in cols))
    res = compare_circuits(kinds, tuple(a.gaits), a.walk_duration,
                           progress=lambda r: print("  ".join(f"{str(r[c]):>16}" for c in cols)))
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(res["rows"][0]))
    w.writeheader()
    w.writerows(res["rows"])
    write_text(out / "circuits.csv", buf.getvalue())
    write_json(out / "circuits.json", {"rows": res["rows"],
                                       "lock_rule": "per leg, its first upward zero crossing after the last one "
                                                    "whose lag behind LF's latest crossing was off its target by 2 "
                                                    "degrees or more; the latest over the legs (zero crossings do "
                                                    "not move with the amplitude)"})
    for name, fig in (("lock_in.png", lock_figure(res["curves"])), ("frequency_mismatch.png",
                                                                      mismatch_figure(res["curves"]))):
        save_figure(fig, out / name)
        plt.close(fig)
    print(f"wrote {out}/circuits.csv, circuits.json, lock_in.png, frequency_mismatch.png")
    return 0


def register(sub) -> None:
    c = sub.add_parser("cpg", help=HELP["cpg"],
                       description="Integrate a CPG circuit with the C core's RKF45 and write "
                                   "neurons.csv (t [s], every state, the six outputs and six leg "
                                   "neurons), summary.json (parameters, target vs measured phase per "
                                   "leg, solver statistics) and the seed's figures as PNG.", allow_abbrev=False)
    g = c.add_argument_group("circuit")
    for o in OPTIONS.values():
        if o.table == "circuit":
            add_flag(g, o)
    r = c.add_argument_group("run")
    r.add_argument("--duration", type=float, default=20.0, help="simulated time [s] (default 20)")
    for name in ("rtol", "atol"):
        o = OPTIONS[name]
        r.add_argument(o.flag, type=float, default=o.default, help=o.help_line())
    r.add_argument("--sample-rate", type=float, default=200.0, help="output samples per second [Hz] (default 200)")
    r.add_argument("--out", type=out_folder, default=None, help="output folder (default runs/cpg-GAIT)")
    r.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    c.set_defaults(func=run_cpg)
    c = sub.add_parser("compare-circuits", help=HELP["compare-circuits"], allow_abbrev=False,
                       description="Run the reference and quadrature circuits (and any circuit files) on the "
                                   "gaits: time to lock within 2 degrees from rest, steady phase error, phase "
                                   "error at 0.5x-2x the tuned frequency, walking speed and class; write "
                                   "circuits.csv, circuits.json, lock_in.png and frequency_mismatch.png.")
    c.add_argument("circuits", nargs="*", type=Path, help="extra circuit files (TOML)")
    c.add_argument("--gaits", nargs="+", default=list(GAITS), choices=tuple(GAITS),
                   help="gaits of the built-in circuits (default all)")
    c.add_argument("--walk-duration", type=float, default=20.0, help="length of each walk [s] (default 20)")
    c.add_argument("--out", type=out_folder, default=Path("runs/circuits"), help="output folder (default runs/circuits)")
    c.set_defaults(func=run_compare)
