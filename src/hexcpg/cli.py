"""Command-line interface: a thin layer that parses, calls the library, prints."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import HexcpgError


def add_circuit_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("circuit")
    g.add_argument("--circuit", default="reference",
                   help="reference (the seed's 23-state circuit), quadrature (investigation 6: "
                        "phases as weighted sums of y0 and y1), or FILE.toml (your own)")
    g.add_argument("--gait", choices=("wave", "ripple", "tripod"), default=None,
                   help="gait preset: wave (60 deg), ripple (90 deg), tripod (180 deg); default tripod")
    g.add_argument("--phase", type=float, help="lag between neighbouring left legs [degrees, 0 <= phase < 360]; overrides --gait")
    g.add_argument("--alpha", type=float, help="Hopf rate of approach to the limit cycle [1/s] (default 5)")
    g.add_argument("--mu", type=float, help="Hopf squared limit-cycle radius [state units^2] (default 2.25)")
    fq = g.add_mutually_exclusive_group()
    fq.add_argument("--freq", type=float, help="stepping frequency [Hz] (default: the gait's preset)")
    fq.add_argument("--omega", type=float, help="oscillator angular frequency [rad/s] (= 2 pi freq)")
    g.add_argument("--thresh", type=float, help="leg-neuron threshold [state units]; sets the swing fraction (default: the gait's preset)")
    g.add_argument("--tau1", type=float, help="leg-neuron time constant [s] (default 0.2)")


def circuit_kwargs(a: argparse.Namespace) -> dict:
    kw = {k: getattr(a, k) for k in ("gait", "phase", "alpha", "mu", "freq", "omega", "thresh", "tau1")}
    kw = {k: v for k, v in kw.items() if v is not None}
    if a.circuit in ("reference", "quadrature") and "gait" not in kw and "phase" not in kw:
        kw["gait"] = "tripod"
    return kw


def _cmd_cpg(a: argparse.Namespace) -> int:
    from .commands import run_cpg
    return run_cpg(a)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="hexcpg",
        description="Hexapod robots driven by a Central Pattern Generator (CPG). "
                    "Units are SI: seconds, metres, radians unless a flag says degrees or Hz.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    c = sub.add_parser("cpg", help="integrate a circuit; write neurons.csv, summary.json and figures",
                       description="Integrate a CPG circuit with the C core's RKF45 and write "
                                   "neurons.csv (t [s], every state, the six outputs and six leg "
                                   "neurons), summary.json (parameters, target vs measured phase per "
                                   "leg, solver statistics) and the seed's figures as PNG.")
    add_circuit_options(c)
    r = c.add_argument_group("run")
    r.add_argument("--duration", type=float, default=20.0, help="simulated time [s] (default 20)")
    r.add_argument("--rtol", type=float, default=1e-6, help="relative error tolerance (default 1e-6)")
    r.add_argument("--atol", type=float, default=1e-9, help="absolute error tolerance (default 1e-9)")
    r.add_argument("--sample-rate", type=float, default=200.0, help="output samples per second [Hz] (default 200)")
    r.add_argument("--out", type=Path, default=None, help="output folder (default runs/cpg-GAIT)")
    r.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    c.set_defaults(func=_cmd_cpg)
    from .commands import register_more
    register_more(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    a = parser.parse_args(argv)
    if not getattr(a, "func", None):
        parser.print_help()
        return 0
    try:
        return int(a.func(a) or 0)
    except HexcpgError as e:
        print(f"hexcpg: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("hexcpg: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
