"""Every declared option, table-driven: a flag of each command it applies
to (with unit and default in --help), accepted in TOML under its own table
and refused under another, in the run's resolved configuration, and (unless
it is purely about output) changing the walk."""
from __future__ import annotations

import io
from contextlib import redirect_stdout

import numpy as np
import pytest

import hexcpg
from hexcpg.cli import build_parser
from hexcpg.core.errors import HexcpgError
from hexcpg.control.feedback import OPTIONS as CONTROLLER_OPTIONS
from hexcpg.core.options import TABLES
from hexcpg.robot.arenas import OWNER
from hexcpg.sim.config import OPTIONS, load_config_file, resolve

#: Values that differ from the default and fit the option's range, where the
#: generic rule (below) does not give one.
CHANGED = {"circuit": "quadrature", "gait": "wave", "phase": 150.0, "freq": 1.5, "omega": 9.0, "thresh": 0.9,
           "turn": 0.3, "turn_mode": "reverse", "terrain": "steps", "terrain_start": 0.35, "landing": 0.05,
           "slope": 14.0, "step_height": 0.03, "steps": 2, "settle": 0.5, "sample_rate": 50.0, "seed": 3,
           "schedule": "0:gait=tripod;1.05:gait=ripple", "turn_schedule": "0:0,0.5:0.6", "transition": 0.05,
           "width": 320, "height": 240, "hip_torque": 0.5, "ramp_length": 0.05, "step_depth": 0.2,
           "integrator": "rk4", "mode": "closed", "quality": "high", "spawn_clearance": 0.02,
           # gains whose 20 % change acts on no decision in a short walk: off, or well past it
           "stumble_force": 30.0, "load_feedback": 0.1, "ground_load": 10.0, "rule2": 0.0, "rule3": 0.0,
           "touch_load": 0.0, "extend_tol": 0.001, "support_tilt": 45.0, "body": "quadruped",
           # a three-joint body's stance (with body phantomx, below)
           "stride_length": 0.09, "lift_height": 0.03, "stance_width": 0.21, "hip_height": 0.115}
#: Options that act only together with another (given in both runs).
CONTEXT = {"transition": {"schedule": "0:gait=tripod;1.05:gait=ripple"}, "terrain": {"terrain_start": 0.3},
           **{n: {"body": "phantomx"} for n in ("stride_length", "lift_height", "stance_width", "hip_height")},
           "terrain_start": {"terrain": "steps"}, "steps": {"step_depth": 0.05},
           "landing": {"terrain": "steps", "steps": 1, "terrain_start": 0.3, "step_depth": 0.05},
           "retune": {"schedule": "0:gait=tripod,freq=1.6;1.05:freq=2.2"}, "turn_mode": {"turn": 0.6},
           "hip_max_speed": {"gait": "wave"},
           # the rough heightfield's every height depends on the field's size
           "field_length": {"terrain": "rough", "terrain_start": 0.3},
           "field_width": {"terrain": "rough", "terrain_start": 0.3},
           "gap_width": {"terrain": "gaps", "terrain_start": 0.3, "gap_spacing": 0.3},
           # a controller's gains act with that controller; the reflexes act where the ground is rough
           **{n: ({"controller": "rules"} if o.help.startswith("rules:") else
                  {"controller": "hybrid", "terrain": "mixed", "terrain_start": 0.3})
              for n, o in CONTROLLER_OPTIONS.items() if n != "controller"},
           # the front shins (and tips) strike a 5 cm step within the walk
           **{n: {"controller": "hybrid", "load_feedback": 0.0, "gait": "tripod", "terrain": "steps", "terrain_start": 0.3,
                  "step_height": 0.05, "steps": 1} for n in CONTROLLER_OPTIONS
              if n.startswith("stumble_") or n in ("tip_stumble", "climb_drop")},
           # a leg finds no ground over a gap: the retraction and support act (their movement and the
           # support's tilt gate on, the circuit feedback and the heading hold off so the legs reach the
           # gaps in step)
           **{n: {"controller": "hybrid", "gait": "tripod", "terrain": "gaps", "terrain_start": 0.3,
                  "gap_width": 0.06, "gap_spacing": 0.3, "field_length": 1.0, "search_lift": 0.02,
                  "search_retract": 0.2, "support_tilt": 0.0, "support_drop": 0.03, "support_gating": 0.0, "load_feedback": 0.0,
                  "heading_gain": 0.0}
              for n in ("ground_load", "search_delay", "extend_tol", "search_hold", "support_drop", "support_tilt",
                        "reflex_tau", "search_lift", "search_retract")},
           # the body pitches tail down past the see-saw hold's tilt as its front climbs a 4 cm step (the wave:
           # its preset turns the hold on)
           **{n: {"controller": "hybrid", "gait": "wave", "terrain": "steps", "terrain_start": 0.3,
                  "step_height": 0.04, "steps": 2} for n in ("seesaw_tilt", "seesaw_shift")},
           # a swing that lands early: on a step's top
           "touch_load": {"controller": "rules", "gait": "tripod", "terrain": "steps", "terrain_start": 0.3,
                          "step_height": 0.03, "steps": 1}}
SHORT = dict(duration=1.2, warmup=0.5, video=False)


def changed_value(name: str):
    o = OPTIONS[name]
    if name in CHANGED:
        return CHANGED[name]
    if o.type is bool:
        return not o.default
    if o.type is str and o.choices:
        return next(c for c in o.choices if c != o.default)
    if o.type is int:
        return o.default + 1
    v = o.default * 0.8 if o.default else 0.1
    o.coerce(v)
    return v


def context(name: str) -> dict:
    owner = OWNER.get(name)
    return {**({"terrain": owner, "terrain_start": 0.3} if owner else {}), **CONTEXT.get(name, {})}


def help_of(command: str) -> str:
    buf = io.StringIO()
    with redirect_stdout(buf), pytest.raises(SystemExit):
        build_parser().parse_args([command, "--help"])
    return " ".join(buf.getvalue().split())


COMMANDS = {"walk": TABLES, "model": ("robot", "terrain", "physics"), "cpg": ("circuit",)}


@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_option_is_a_flag_with_unit_and_default(command):
    text = help_of(command)
    for o in OPTIONS.values():
        if o.table not in COMMANDS[command] or (command == "cpg" and o.type in (list, dict)):
            continue
        flag = o.flag if not (o.type is bool and o.default) else "--no-" + o.flag[2:]
        assert flag in text, f"{command} lacks {flag}"
        if o.unit:
            assert f"[{o.unit}]" in text, f"{command} --help shows no unit for {o.name}"
        assert f"(default {' '.join(o.default_display().split())})" in text, f"{command}: {o.name}'s default"


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    return repr(v)


@pytest.mark.parametrize("name", [n for n, o in OPTIONS.items() if o.type not in (list, dict)])
def test_toml_tables_are_respected(tmp_path, name):
    o = OPTIONS[name]
    v = changed_value(name)
    good = tmp_path / "good.toml"
    good.write_text(f"[{o.table}]\n{name} = {_toml_value(v)}\n")
    assert load_config_file(good) == {name: v}
    other = next(t for t in TABLES if t != o.table)
    bad = tmp_path / "bad.toml"
    bad.write_text(f"[{other}]\n{name} = {_toml_value(v)}\n")
    with pytest.raises(HexcpgError, match=rf"{name}' belongs in \[{o.table}\], not in \[{other}\]"):
        load_config_file(bad)
    twice = tmp_path / "twice.toml"
    first = name.replace("_", "-") if "_" in name else name
    if name in TABLES:  # a top-level key named like its table is TOML's own conflict
        return
    twice.write_text(f"{first} = {_toml_value(v)}\n[{o.table}]\n{name} = {_toml_value(v)}\n")
    with pytest.raises(HexcpgError, match="given twice"):
        load_config_file(twice)


@pytest.mark.parametrize("name", list(OPTIONS))
def test_option_is_in_the_resolved_configuration(name):
    if name == "omega":
        pytest.skip("omega is recorded as freq (omega = 2 pi freq)")
    cfg = resolve(**{**context(name), name: changed_value(name)})
    tables = cfg.tables()
    if name == "schedule":
        assert tables["schedule"][1]["gait"] == "ripple"
        return
    assert name in tables[OPTIONS[name].table], f"{name} missing from [{OPTIONS[name].table}]"


_BASE: dict = {}


def _walk(**kw):
    key = tuple(sorted((k, str(v)) for k, v in kw.items()))
    if key not in _BASE:
        _BASE[key] = hexcpg.walk(**{**SHORT, **kw}).trajectory
    return _BASE[key]


@pytest.mark.parametrize("name", [n for n, o in OPTIONS.items() if o.affects != "output"])
def test_option_changes_the_walk(name):
    ctx = context(name)
    if OPTIONS[name].table in ("terrain", "controller"):  # the robot must reach the obstacle
        ctx = {**ctx, "duration": 3.0}
    a = _walk(**ctx)
    b = _walk(**{**ctx, name: changed_value(name)})
    if a.qpos.shape != b.qpos.shape:
        return  # duration or sample rate: a different recording
    assert not np.array_equal(a.qpos, b.qpos), f"{name} = {changed_value(name)!r} did not change the walk"


def test_unknown_option_suggests_the_near_one():
    with pytest.raises(HexcpgError, match=r"unknown option 'duraton'.*did you mean 'duration'"):
        resolve(duraton=2)


def test_abbreviated_flags_are_refused(hexcpg_run):
    rc, so, se = hexcpg_run("walk", "--dur", "1", "--no-video")
    assert rc == 2 and "unrecognized arguments: --dur" in se


def test_plot_axis_labels_carry_units_from_the_declarations():
    from hexcpg.app.figures.sweep import axis_label
    assert axis_label("speed") == "speed: mean forward speed [m/s]"
    assert axis_label("freq") == "freq [Hz]" and axis_label("step_height") == "step_height [m]"
    assert axis_label("gait") == "gait"


def test_the_walks_circuit_choice_is_typed_validated_and_immutable():
    from hexcpg.core.errors import HexcpgError
    from hexcpg.sim.config import CHOICE_KEYS, CircuitChoice, resolve

    c = resolve(gait="ripple", turn=0.3, turn_mode="reverse").circuit
    assert isinstance(c, CircuitChoice) and set(c) <= set(CHOICE_KEYS)
    assert c.kind == "reference" and c.turn == 0.3 and c.turn_mode == "reverse" and c["phase"] == 90.0
    with pytest.raises(AttributeError, match="immutable"):
        c.turn = 0.5
    with pytest.raises(TypeError):
        c["turn"] = 0.5  # a Mapping, not a dict: no item assignment
    assert c.with_values(turn=None).turn == 0.0 and c.turn == 0.3
    with pytest.raises(HexcpgError, match="'hip_scale' is not a circuit option"):
        CircuitChoice({"hip_scale": 0.3})
    assert dict(resolve(circuit="quadrature", phase=45.0).circuit) == {"circuit": "quadrature", "phase": 45.0}
