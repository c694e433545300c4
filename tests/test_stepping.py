"""The step API (hexcpg.Simulation): a schedule replayed through step() is
the schedule's walk bit for bit, a stepped walk writes hexcpg walk's run
folder, state is what the physics and the circuit hold, bad input is one line."""
from __future__ import annotations

import filecmp
import json
import math
import os

import numpy as np
import pytest

import hexcpg
from hexcpg.core.errors import HexcpgError
from hexcpg.sim import load_config_file, resolve, simulate
from hexcpg.sim.schedule import values_at

FIELDS = ("pos", "euler", "hip", "foot", "contact", "work", "hip_target", "foot_target", "grf")


def same(a, b) -> bool:
    return all(np.array_equal(getattr(a, f), getattr(b, f)) for f in FIELDS)


@pytest.mark.parametrize("schedule", [
    "0:gait=wave;1.5:gait=tripod,transition=1;3:turn=0.4,osc_shift=0.1",
    "0:gait=ripple,freq=1.2;1:freq=1.6,transition=0.5;2:thresh=0.7,hip_scale=0.4,turn=-0.3",
])
def test_a_schedule_replayed_through_step_is_the_schedules_walk(schedule):
    cfg = resolve(duration=3.5, schedule=schedule, mode="closed")
    reference = simulate(cfg).trajectory
    gait = cfg.schedule[0].gait
    sim = hexcpg.Simulation(duration=3.5, **({"gait": gait} if gait else {}),
                            freq=cfg.schedule[0].values["freq"])
    sim.reset()
    for _ in range(350):
        sim.step(values_at(cfg.schedule, sim.time))  # the values the schedule holds at this step
    assert same(sim.trajectory(), reference)


def test_commands_with_transitions_match_the_schedule_they_are_written_as(tmp_path):
    sim = hexcpg.Simulation(duration=3, video=False, viewer=False, control_period=0.05)
    sim.reset()
    for i in range(60):
        sim.step({"turn": 0.5, "transition": 0.5} if i == 10 else
                 {"gait": "wave", "transition": 1.0} if i == 30 else None)
    sim.write(tmp_path / "stepped")
    frames = load_config_file(tmp_path / "stepped" / "config.toml")["schedule"]
    assert [f["time"] for f in frames] == [0.0, 0.5, 1.5] and frames[2]["gait"] == "wave"
    log = json.loads((tmp_path / "stepped" / "commands.json").read_text())["commands"]
    assert [c["time"] for c in log] == [0.5, 1.5]
    hexcpg.walk(tmp_path / "again", **load_config_file(tmp_path / "stepped" / "config.toml"))
    assert filecmp.cmp(tmp_path / "stepped" / "trajectory.csv", tmp_path / "again" / "trajectory.csv", shallow=False)
    assert "commands.json" in (tmp_path / "stepped" / "MANIFEST.sha256").read_text()


def test_a_cut_short_transition_is_said_and_kept_in_commands_json(tmp_path):
    sim = hexcpg.Simulation(duration=2, video=False, viewer=False)
    sim.reset()
    sim.step({"turn": 0.5, "transition": 1.0})
    for _ in range(50):
        sim.step()
    sim.step({"turn": -0.5})   # half way through the blend
    for _ in range(60):
        sim.step()
    result = sim.write(tmp_path / "cut")
    assert "schedule" not in load_config_file(tmp_path / "cut" / "config.toml")
    assert any("cut a transition short" in w for w in result.summary["warnings"])
    assert len(json.loads((tmp_path / "cut" / "commands.json").read_text())["commands"]) == 2


def test_a_stepped_walk_writes_the_run_folder_hexcpg_walk_writes(tmp_path):
    sim = hexcpg.Simulation({"duration": 3, "video": False}, control_period=0.05)
    sim.reset()
    for _ in range(60):
        sim.step()
    sim.write(tmp_path / "stepped")
    hexcpg.walk(tmp_path / "walked", duration=3, video=False, mode="closed")
    names = sorted(os.listdir(tmp_path / "walked"))
    assert sorted(os.listdir(tmp_path / "stepped")) == names
    for name in ("trajectory.csv", "config.toml", "gait.json"):
        assert filecmp.cmp(tmp_path / "stepped" / name, tmp_path / "walked" / name, shallow=False), name
    with pytest.raises(HexcpgError, match="already holds a run"):
        sim.write(tmp_path / "stepped")


def test_state_is_what_the_physics_and_the_circuit_hold():
    sim = hexcpg.Simulation(duration=2, gait="tripod")
    s0 = sim.reset()
    assert s0.t == 0.0 and s0.legs == hexcpg.LEGS
    states = [sim.step() for _ in range(150)]
    traj = sim.trajectory()
    last = states[-1]
    assert last.t == pytest.approx(1.5) and len(traj.t) == 151
    np.testing.assert_array_equal(last.pos, traj.pos[-1])
    np.testing.assert_array_equal(last.hip, traj.hip[-1])
    np.testing.assert_array_equal(last.foot, traj.foot[-1])
    np.testing.assert_array_equal(last.foot_force, traj.grf[-1])
    assert math.isclose(last.heading, math.remainder(traj.euler[-1, 2], 2 * math.pi), abs_tol=1e-12)
    assert last["speed"] == last.speed and last.commands["freq"] == pytest.approx(1.873)
    # the oscillator turns at omega: its phase advances 2 pi f per second (mod 2 pi), counter-clockwise
    steps = np.unwrap([s.phase for s in states])
    rate = np.diff(steps).mean() / sim.control_period
    assert rate == pytest.approx(2 * math.pi * 1.873, rel=0.01)
    # contact: on the ground means loaded or within 3 mm of it
    assert last.contact.dtype == bool and last.contact.sum() >= 3
    assert set(last.circuit) == set(sim.sim.controller.circuit.state_names)
    with pytest.raises(KeyError, match="names: t, pos"):
        last["nothing"]


@pytest.mark.parametrize("options", [{}, {"terrain": "blocks", "terrain_seed": 3}, {"body": "phantomx"},
                                     {"controller": "rules"}])
def test_reading_the_body_in_one_call_gives_the_states_numbers_bit_for_bit(options):
    """Simulation.read_body (C, hx_read_body: the environment reads it every step) against a State (Python),
    as the walk turns and on rough ground, on both bodies, with and without a circuit."""
    from hexcpg.sim.record import CONTACT_FORCE
    sim = hexcpg.Simulation({"gait": "tripod", "duration": 5.0, **options}, control_period=0.05)
    sim.reset(seed=4)
    circuit = options.get("controller") != "rules"
    for k in range(60):
        s = sim.step({"turn": 0.5} if circuit and k == 10 else None)
        r, n = sim.read_body().copy(), len(s.legs)
        assert r[0:3].tolist() == s.pos.tolist() and r[3:6].tolist() == s.euler.tolist()
        assert r[6:9].tolist() == s.vel.tolist() and r[9:12].tolist() == s.ang_vel.tolist()
        assert (r[12] == s.phase) if circuit else (math.isnan(r[12]) and s.phase is None)
        assert bool(r[13] > CONTACT_FORCE) == s.body_contact
        assert r[14:14 + n].astype(bool).tolist() == s.contact.tolist()
        if options.get("body") != "phantomx":   # the seed's robot: its joints are its hips and feet
            assert r[14 + n:14 + 2 * n].tolist() == s.hip.tolist() and r[14 + 2 * n:].tolist() == s.foot.tolist()
    assert s.contact.any() and not s.contact.all() and abs(s.heading) > 0.05   # it walked, and it turned


def test_reset_reproduces_and_the_seed_moves_the_start():
    sim = hexcpg.Simulation(duration=1)
    a = [sim.reset(seed=3).phase] + [sim.step().pos.copy() for _ in range(30)][-1:]
    b = [sim.reset(seed=3).phase] + [sim.step().pos.copy() for _ in range(30)][-1:]
    c = sim.reset(seed=4).phase
    assert a[0] == b[0] and np.array_equal(a[1], b[1])
    assert abs(math.remainder(c - a[0], 2 * math.pi)) > 1e-3


def test_joint_targets_drive_the_joints_directly():
    sim = hexcpg.Simulation(duration=2)
    s = sim.reset()
    targets = np.concatenate([np.full(6, 0.2), np.full(6, 0.0)])
    for _ in range(100):
        s = sim.step(joints=targets)
    np.testing.assert_allclose(s.hip, 0.2, atol=0.02)   # the hips' position servos reach the held target
    assert abs(s.speed) < 0.02                          # nothing steps: the robot stands
    traj = sim.trajectory()
    np.testing.assert_array_equal(traj.hip_target[-1], targets[:6])
    with pytest.raises(HexcpgError, match="driven by joint targets since t = 0 s"):
        sim.step({"turn": 0.2})


@pytest.mark.parametrize("call, message", [
    (lambda s: s.step({"speed": 1}), "command: unknown key 'speed' (allowed: gait, transition, phase"),
    (lambda s: s.step({"freq": -1}), "command: freq must satisfy 0.01 <= freq <= 20 Hz, got -1"),
    (lambda s: s.step({"gait": "gallop"}), "command.gait must be one of wave, ripple, tripod"),
    (lambda s: s.step({"transition": -1, "turn": 0.1}), "command.transition must be >= 0 s"),
    (lambda s: s.step({"turn": float("nan")}), "command.turn"),
    (lambda s: s.step(joints=[0.0] * 5), "joint targets must be 12 numbers"),
    (lambda s: s.step({"turn": 0.1}, joints=[0.0] * 12), "not both"),
])
def test_bad_commands_are_one_line(call, message):
    sim = hexcpg.Simulation(duration=1)
    sim.reset()
    with pytest.raises(HexcpgError, match=message.replace("(", r"\(").replace(")", r"\)")) as e:
        call(sim)
    assert "\n" not in str(e.value)


def test_what_a_simulation_refuses():
    with pytest.raises(HexcpgError, match="control_period must be a whole number of trajectory samples"):
        hexcpg.Simulation(control_period=0.015)
    with pytest.raises(HexcpgError, match="call reset"):
        hexcpg.Simulation().step()
    with pytest.raises(HexcpgError, match="omega|freq"):
        hexcpg.Simulation(freq=-1)
    rules = hexcpg.Simulation(controller="rules", duration=1)
    rules.reset()
    rules.step()
    with pytest.raises(HexcpgError, match="rules controller has no circuit for commands"):
        rules.step({"turn": 0.3})
    hybrid = hexcpg.Simulation(controller="hybrid", duration=1)
    hybrid.reset()
    with pytest.raises(HexcpgError, match="commands need controller cpg and a built-in circuit"):
        hybrid.step({"turn": 0.3})
    scheduled = hexcpg.Simulation(schedule="0:gait=wave,transition=0;0.5:gait=tripod", duration=1)
    scheduled.reset()
    with pytest.raises(HexcpgError, match="follows its own schedule"):
        scheduled.step({"turn": 0.3})
    with pytest.raises(HexcpgError, match="nothing has been walked"):
        scheduled.write("unused")


def test_a_schedule_keeps_the_walks_osc_shift():
    """Before osc_shift was a schedule key, a schedule rebuilt the circuit
    without it: the walk stopped steering at the first keyframe."""
    cfg = resolve(circuit="quadrature", gait="tripod", osc_shift=0.2, schedule="0:freq=1.873;1:freq=1.9",
                  duration=2, mode="closed")
    assert all(f.values["osc_shift"] == 0.2 for f in cfg.schedule)
    plain = simulate(resolve(circuit="quadrature", gait="tripod", osc_shift=0.2, duration=2, mode="closed"))
    scheduled = simulate(resolve(circuit="quadrature", gait="tripod", osc_shift=0.2, duration=2, mode="closed",
                                 schedule="0:freq=1.873"))
    assert same(plain.trajectory, scheduled.trajectory)


@pytest.mark.parametrize("kind", ["reference", "quadrature"])
@pytest.mark.parametrize("mode", ["amplitude", "reverse"])
@pytest.mark.parametrize("retune", [True, False])
def test_a_change_of_turn_or_freq_in_place_is_a_rebuild_bit_for_bit(kind, mode, retune):
    """The schedule's fast path (turn and freq written into the running
    network) against rebuilding the circuit for the same values, for every
    built-in body, between changes of other values that do rebuild."""
    from hexcpg.core.body import BODIES
    from hexcpg.sim.schedule import Keyframe, ScheduleUpdater, start_values

    rng = np.random.default_rng(hash((kind, mode, retune)) % 2**32)
    mapping = {"hip_scale": 0.4, "hip_offset": 1.0, "foot_scale": 0.02, "foot_offset": -0.02}
    for body in BODIES.values():
        base = {"circuit": kind, "turn_mode": mode, "phase": 180.0, "osc_shift": 0.1}
        vals = start_values(base, mapping)
        updater = ScheduleUpdater((Keyframe(0.0, 0.0, vals, None),), kind, base, retune, body)
        in_place, used = updater.in_place, []
        updater.in_place = lambda *a: used.append(1) or in_place(*a)
        net = updater.circuit_for(vals).network()
        for _ in range(25):
            if rng.random() < 0.3:   # a change that rebuilds
                vals = dict(vals, thresh=float(rng.uniform(0.3, 0.9)),
                            **({"phase": float(rng.uniform(30, 300))} if kind == "reference" else {}))
            vals = dict(vals, turn=float(rng.uniform(-1, 1)))
            if rng.random() < 0.5:
                vals["freq"] = float(rng.uniform(0.8, 2.5))
            updater.set_values(vals, net, None)
            rebuilt = updater.circuit_for(vals).network()
            for name in ("hopf_par", "shift_par", "thresh_par", "in_w"):
                assert np.array_equal(getattr(net, name), getattr(rebuilt, name)), (body.name, name)
        assert len(used) >= 10   # the fast path ran (not only rebuilds)
