"""``hexcpg limit``: the steepest ramp or highest steps a walk climbs, by bisection."""
from __future__ import annotations

import argparse

from ..app.studies.limits import CLIMBS, climb_limit
from ..core.files import write_json
from ..core.folders import check_file_target
from ..core.layout import LEGS
from .commands import HELP
from .flags import add_option_flags, gather_options, out_folder


def _cmd_limit(a: argparse.Namespace) -> int:
    if a.out:
        check_file_target(a.out, "--json")  # before the bisection's walks, not after them
    opts = gather_options(a)
    opts.pop(a.parameter, None)
    bracket = (a.lo, a.hi) if a.lo is not None or a.hi is not None else None
    if bracket:
        d = CLIMBS[a.parameter]["bracket"]
        bracket = (d[0] if a.lo is None else a.lo, d[1] if a.hi is None else a.hi)
    res = climb_limit(a.parameter, tol=a.tol, bracket=bracket, **opts)
    unit = res["unit"]
    for x, ok in res["evaluations"]:
        print(f"  {a.parameter} {x:.4g} {unit}: {'climbs' if ok else 'fails'}")
    print(f"limit: {a.parameter} climbed up to {res['passed']:.4g} {unit}, fails at {res['failed']:.4g} {unit} "
          f"(bisection to {res['tolerance']:g} {unit})")
    if res["below_failures"]:
        print("  not monotone: fails also at " + ", ".join(f"{x:.4g}" for x in res["below_failures"]))
    for key, what in (("loads_passed", res["passed"]), ("loads_failed", res["failed"])):
        lo = res[key]
        print(f"  on the obstacle at {what:.4g} {unit}: forward swing with the foot loaded (drag fraction, "
              "mean load) | stance load")
        for leg in LEGS:
            v = lo[leg]
            frac = "-" if v["swing_contact_fraction"] is None else f"{v['swing_contact_fraction']:.2f}"
            stance = "-" if v["stance_load_N"] is None else f"{v['stance_load_N']:.2f} N"
            print(f"    {leg}: {frac}, {v['swing_load_N'] or 0:.2f} N | {stance}")
    if a.out:
        write_json(a.out, res)
        print(f"wrote {a.out}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("limit", allow_abbrev=False,
                       help=HELP["limit"],
                       description="Bisect the slope of a ramp or the height of 4 steps between a value the walk "
                                   "climbs and one it does not (success as in the ramp and steps experiments), "
                                   "then walk points below the limit again to check that success is monotone, "
                                   "and print each foot's drag in swing and its loads on the obstacle.")
    p.add_argument("parameter", choices=tuple(CLIMBS), help="slope [deg] or step_height [m]")
    p.add_argument("--tol", type=float, default=None, help="bisection tolerance (default 0.5 deg, 0.001 m)")
    p.add_argument("--lo", type=float, default=None, help="a value that climbs (default 2 deg, 0.002 m)")
    p.add_argument("--hi", type=float, default=None, help="a value that fails (default 30 deg, 0.06 m)")
    p.add_argument("--json", dest="out", type=out_folder, default=None, help="write the result as JSON here")
    add_option_flags(p, ("circuit", "mapping", "controller", "robot", "physics", "run"))
    p.set_defaults(func=_cmd_limit)
