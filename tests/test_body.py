"""The body model (core/body.py): legs, sides, order, neighbours and joints
as data, for the seed's hexapod and for bodies with other numbers of legs;
the layout every layer imports is read from it."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from hexcpg.core import layout
from hexcpg.core.body import HEXAPOD, Body, LegSpec, legged_body

PKG = Path(__file__).resolve().parents[1] / "src" / "hexcpg"


def test_the_seed_hexapod_as_the_seed_draws_it():
    assert HEXAPOD.leg_names == ("LF", "LM", "LR", "RF", "RM", "RR")
    assert layout.LEGS == HEXAPOD.leg_names and layout.N_CONTROLS == 12 and layout.JOINTS_PER_LEG == 2
    # each leg's neighbours: the legs before and behind it on its side and its partner across
    assert HEXAPOD.neighbours("LF") == ("LM", "RF")
    assert HEXAPOD.neighbours("LM") == ("LF", "LR", "RM")
    assert HEXAPOD.neighbours("RR") == ("LR", "RM")
    assert HEXAPOD.partner("LM") == "RM" and HEXAPOD.side_legs(-1) == ("RF", "RM", "RR")
    assert HEXAPOD.joint_names("hip") == tuple(f"hip_{leg}" for leg in layout.LEGS)
    assert len(HEXAPOD.sensors) == len(HEXAPOD.sensor_kinds) * 6 and layout.SENSORS == HEXAPOD.sensors


@pytest.mark.parametrize("pairs", [1, 2, 3, 4, 6])
def test_any_number_of_pairs_makes_a_consistent_body(pairs):
    b = legged_body(pairs)
    assert b.n_legs == 2 * pairs and b.n_controls == 4 * pairs
    for leg in b.leg_names:
        for other in b.neighbours(leg):
            assert leg in b.neighbours(other)  # neighbourhood is symmetric
        assert b.partner(b.partner(leg)) == leg
        ends = b.leg(leg).position in (0, pairs - 1)
        assert len(b.neighbours(leg)) == (1 if pairs == 1 else 2 if ends else 3)
    assert len(b.neighbour_pairs()) == 2 * (pairs - 1) + pairs
    xs = {b.plan_position(leg)[0] for leg in b.leg_names}
    assert xs == {-1.0, 1.0}


def test_a_malformed_body_is_refused_by_name():
    with pytest.raises(ValueError, match="unique"):
        Body("twins", (LegSpec("L1", 1, 0), LegSpec("L1", -1, 0)))
    with pytest.raises(ValueError, match="front to rear"):
        Body("jumbled", (LegSpec("L2", 1, 1), LegSpec("L1", 1, 0), LegSpec("R1", -1, 0), LegSpec("R2", -1, 1)))
    with pytest.raises(ValueError, match="partner"):
        Body("lopsided", (LegSpec("L1", 1, 0), LegSpec("L2", 1, 1), LegSpec("R1", -1, 0)))
    with pytest.raises(ValueError, match="1 to 12 pairs"):
        legged_body(0)
    with pytest.raises(KeyError, match="no leg 'XX'"):
        HEXAPOD.neighbours("XX")


ROOT = PKG.parents[1]
#: A six-legged body written into code: a leg count, a half or a leg's three coordinates of six legs, the
#: twelve controls, a hexapod leg's name.  (Rounding to 6 digits is not a leg count.)
SIX_LEGS = re.compile(r"range\(6\)|:\s*6\s*\]|\[\s*6\s*:|\(\s*\w+\s*,\s*6\s*[,)]|[=!]=\s*6\b(?!\.)|reshape\([^)]*\b18\)|"
                      r"\[:3\]\.mean|\[3:\]\.mean|\[:12\]|\bLEGS\s*=\s*\(")
ROUNDING = re.compile(r"round\([^()]*\)")
LEG_NAME = re.compile(r"""["'](LF|LM|LR|RF|RM|RR)["']""")


def _code_lines(path: Path):
    """(line number, code) of a source file, comments and docstring lines left out."""
    comment = "//" if path.suffix in (".js", ".c", ".h") else "#"
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        code = line.split(comment, 1)[0]
        if code.strip() and not code.strip().startswith(('"', "'", "*", "/*")):
            yield n, code


def test_no_module_lists_the_legs_or_counts_six_outside_the_body_model():
    # the Python layers, the viewer's script and the C core: a body is described in core/body.py only
    sources = [*PKG.rglob("*.py"), *(ROOT / "viewer" / "src").glob("*.js"), *(ROOT / "csrc").glob("*.[ch]")]
    found = []
    for path in sources:
        rel = path.relative_to(ROOT).as_posix()
        if rel in ("src/hexcpg/core/body.py", "src/hexcpg/core/layout.py"):
            continue
        for n, code in _code_lines(path):
            if LEG_NAME.search(code) or SIX_LEGS.search(ROUNDING.sub("", code)):
                found.append(f"{rel}:{n}: {code.strip()}")
    assert not found, "\n".join(found)


def test_the_leg_checks_see_a_six_legged_body_written_into_code():
    for bad in ("hip = qpos[:, 7:19:2][:, :6]", "tips.reshape(n, 6, 3)", "ctrl[6:]", "for i in range(6):",
                "LEGS = ('LF', 'LM')", "x = foot_pos.reshape(n, 18)", "left = stroke[:3].mean()", "if (L == 6)",
                "np.zeros((n, 6))"):
        assert LEG_NAME.search(bad) or SIX_LEGS.search(ROUNDING.sub("", bad)), bad
    for fine in ("round(t, 6)", "fontsize=6", "n_legs * 3", "x[:n]", "duration: float = 6.0", "2.6 * size",
                 "combine_m(6, out)"):
        assert not (LEG_NAME.search(fine) or SIX_LEGS.search(ROUNDING.sub("", fine))), fine


@pytest.mark.parametrize("pairs", [2, 4])
@pytest.mark.parametrize("phi", [60.0, 90.0, 180.0, 250.0])
def test_the_seed_rule_builds_circuits_for_other_bodies_that_meet_their_phase_tables(pairs, phi):
    from hexcpg.circuit.builders import quadrature_circuit, reference_circuit, target_phases

    body = legged_body(pairs)
    targets = target_phases(phi, body)
    # the seed's rule: down the left side phi apart, each right leg half a cycle from its partner
    for leg in body.legs:
        expected = (leg.position * phi + (0.0 if leg.side > 0 else 180.0)) % 360.0
        assert targets[leg.name] == pytest.approx(expected)
    for build, states in ((reference_circuit, 2 + 3 * (pairs - 1) + 3 * pairs + 2 * pairs),
                          (quadrature_circuit, 2 + 2 * pairs)):
        c = build(body=body, phase=phi, freq=1.5)
        assert c.n_states == states and c.spec.leg_names == body.leg_names
        sol = c.integrate(20.0)
        assert sol.outputs.shape[0] == 2 * pairs and sol.legs.shape[0] == 2 * pairs
        for row in sol.phase_table:  # against theory: the target table
            assert abs(row["error_deg"]) < 0.05, (build.__name__, row)
            assert row["amplitude"] == pytest.approx(1.5, rel=1e-3)  # sqrt(mu): the neurons keep the amplitude


def test_the_hexapod_reference_circuit_keeps_the_seed_numbering():
    from hexcpg.circuit.builders import reference_circuit

    spec = reference_circuit(phase=60.0).spec
    assert {leg: terms[0][0] for leg, terms in spec.outputs.items()} == {
        "LF": "y0", "LM": "y4", "LR": "y7", "RF": "y10", "RM": "y13", "RR": "y16"}
    assert list(spec.legs.values()) == [f"y{i}" for i in range(17, 23)]


def test_the_c_loop_reads_the_body_layout_it_is_given():
    from hexcpg.core import native

    layout, arrays = native.body_layout(HEXAPOD)
    side, ant, post, con = (list(a) for a in arrays)
    assert layout.n_legs == 6 and side == [1, 1, 1, -1, -1, -1]
    assert ant == [-1, 0, 1, -1, 3, 4] and post == [1, 2, -1, 4, 5, -1] and con == [3, 4, 5, 0, 1, 2]


@pytest.mark.parametrize("pairs", [2, 4])
def test_walknets_rules_step_every_leg_of_another_body_in_the_c_core(pairs):
    import ctypes as C

    import numpy as np

    import hexcpg
    from hexcpg.control.feedback import ControllerConfig
    from hexcpg.control.rules import rules_par
    from hexcpg.core import native

    body = legged_body(pairs)
    n = body.n_legs
    par = rules_par(hexcpg.reference_circuit(gait="tripod"), ControllerConfig())
    y0 = np.concatenate([np.linspace(par.y_pep, par.y_aep, n, endpoint=False), np.full(n, -par.foot_amp)])
    layout, keep = native.body_layout(body)
    ptr = native.rules_new(C.byref(layout), C.byref(par), native.dptr(y0), None)
    assert ptr
    try:
        ys = []
        for _ in range(5000):  # 10 s at 2 ms
            ys.append(np.ctypeslib.as_array(native.rules_step(ptr, 0.002), (2 * n,)).copy())
        ys = np.array(ys[1000:])
    finally:
        native.rules_free(ptr)
    swing_top = par.y_pep + 0.9 * (par.y_aep - par.y_pep)
    for i, leg in enumerate(body.leg_names):  # every leg swings and stands, again and again
        rises = np.count_nonzero(np.diff((ys[:, i] > swing_top).astype(int)) == 1)
        assert rises >= 3, (leg, rises)
    bad, _keep = native.body_layout(body)
    bad.n_legs = 0
    assert not native.rules_new(C.byref(bad), C.byref(par), native.dptr(y0), None)  # refused, not a crash


# --- bodies with other numbers of legs walk end to end (issue 25 point 2) ------------------------------

@pytest.fixture(scope="module", params=["quadruped", "octopod"])
def other_body_walk(request, tmp_path_factory):
    import hexcpg

    out = tmp_path_factory.mktemp(request.param)
    result = hexcpg.walk(out, body=request.param, gait="tripod", duration=6, video=True, width=320, height=240)
    return request.param, out, result


def test_another_body_walks_and_its_run_folder_is_that_body_s(other_body_walk):
    import json

    from hexcpg.circuit.builders import target_phases
    from hexcpg.core.body import body_named
    from hexcpg.core.trajectory import Trajectory

    name, out, result = other_body_walk
    body = body_named(name)
    for f in ("trajectory.csv", "gait.json", "gait.png", "phases.png", "path.png", "walk.mp4", "viewer.html"):
        assert (out / f).stat().st_size > 0, f
    traj = Trajectory.from_csv(out / "trajectory.csv")
    assert traj.legs == body.leg_names and traj.contact.shape[1] == body.n_legs  # the columns are the body's
    assert traj.foot_pos.shape[1:] == (body.n_legs, 3) and traj.hip_target.shape[1] == body.n_legs
    gait = json.loads((out / "gait.json").read_text())
    assert list(gait["legs"]) == list(body.leg_names)
    # the generalised circuit's targets: right legs 180 deg from their partners, 180 deg down each side
    expected = target_phases(180.0, body)
    assert {leg: gait["legs"][leg]["target_phase_deg"] for leg in body.leg_names} == pytest.approx(expected)
    assert traj.pos[-1, 0] - traj.pos[0, 0] > 0.3  # it walks forward
    assert set(gait["class_tables_deg"]) == {"wave", "ripple", "tripod"}  # the seed's gaits by the rule
    summary = json.loads((out / "summary.json").read_text())
    assert summary["video"]["frames"] > 0


def test_another_body_s_viewer_page_carries_its_legs(other_body_walk):
    import html
    import json
    import re as re_

    from hexcpg.core.body import body_named

    name, out, _ = other_body_walk
    page = (out / "viewer.html").read_text()
    data = json.loads(re_.search(r"<script id='hexcpg-data' type='application/json'>(.*?)</script>", page, re_.S)
                      .group(1))
    assert data["legs"] == list(body_named(name).leg_names)
    options = re_.findall(r"<option>([^<]*)</option>", page.split('<select id="leg">')[1].split("</select>")[0])
    assert [html.unescape(o) for o in options] == data["legs"]
    feet = {g["foot"] for g in data["geoms"] if g.get("foot") is not None}
    assert feet == set(range(len(data["legs"])))  # a foot geom for every leg


def test_the_octopod_keeps_each_seed_gait_s_phase_table():
    # the circuit's rule on eight legs: the robot follows the tables it is given (measured, not assumed)
    import hexcpg
    from hexcpg.analysis.gait import gait_tables
    from hexcpg.core.body import body_named

    body = body_named("octopod")
    for gait in ("ripple", "tripod"):
        r = hexcpg.walk(body="octopod", gait=gait, duration=8, video=False)  # no folder: nothing written
        assert r.analysis.gait["class"] == gait, (gait, r.analysis.gait["class_distances_deg"])
        assert len(gait_tables(body.leg_names)[gait]) == 8


@pytest.mark.parametrize("body", ["quadruped", "octopod"])
@pytest.mark.parametrize("controller", ["hybrid", "rules"])
def test_the_closed_loop_controllers_walk_another_body(body, controller):
    # their reflexes and rules read the body's neighbours from the body model, in the C core too
    import hexcpg

    r = hexcpg.walk(body=body, controller=controller, duration=6, video=False)
    assert r.trajectory.legs == hexcpg.core.body.body_named(body).leg_names
    assert r.summary["fell"] is False and r.trajectory.pos[-1, 0] - r.trajectory.pos[0, 0] > 0.5
    if controller == "hybrid":
        assert set(r.trajectory.meta["reflexes"]["stumble_corrections"]) == set(r.trajectory.legs)


def test_a_sweep_over_bodies_stores_each_body_s_legs(tmp_path):
    # the store's per-leg columns come from the body model: every built-in body's legs have theirs
    import sqlite3

    from hexcpg.app.experiments.runner import run_sweep
    from hexcpg.app.experiments.spec import load_experiment

    exp_file = tmp_path / "bodies.toml"
    exp_file.write_text('[experiment]\nname = "bodies"\n[base]\nduration = 4.0\nsettle = 1.5\ngait = "tripod"\n'
                        '[grid]\nbody = ["quadruped", "octopod"]\n')
    run_sweep(load_experiment(exp_file), tmp_path / "s", workers=1, progress=False)
    db = sqlite3.connect(tmp_path / "s" / "results.sqlite")
    rows = db.execute("SELECT p.params, r.status, r.phase_LR, r.phase_LM, r.phase_L2, r.duty_R4 FROM points p "
                      "JOIN results r USING (point_id) ORDER BY p.idx").fetchall()
    db.close()
    by_body = {("octopod" if "octopod" in params else "quadruped"): rest for params, *rest in rows}
    status, lr, lm, l2, r4 = by_body["quadruped"]
    assert status == "ok" and lr is not None and lm is None and l2 is None and r4 is None
    status, lr, lm, l2, r4 = by_body["octopod"]
    assert status == "ok" and l2 == pytest.approx(180.0, abs=30.0) and r4 is not None and lr is None


def test_a_schedule_and_a_turn_drive_another_body(tmp_path):
    # a schedule rebuilds the circuit for the walk's body (not the hexapod's) at every change
    import hexcpg

    r = hexcpg.walk(body="octopod", schedule="0:gait=ripple;3:gait=tripod", transition=1.0, duration=10,
                    video=False)
    assert r.trajectory.legs == hexcpg.core.body.body_named("octopod").leg_names
    classes = {c["class"] for c in r.analysis.class_over_time}
    assert {"ripple", "tripod"} <= classes, classes
    turned = hexcpg.walk(body="quadruped", turn=0.3, duration=6, video=False)
    assert turned.analysis.gait["turning"]["radius_m"] is not None
