"""Seeded rough arenas: gaps, blocks, mixed and rough ground (issue: rough ground)."""
import numpy as np
import pytest

import hexcpg
from hexcpg.core.errors import HexcpgError
from hexcpg.core.options import options_of
from hexcpg.robot.arenas import ARENAS, DEFAULTS, OWNERS, TERRAIN_OPTIONS, make_arena
from hexcpg.robot.arenas.field import PIT_DEPTH

#: The seeded arenas, from the registry: those that declare a terrain_seed.
TERRAINS = tuple(n for n, cls in ARENAS.items() if any(o.name == "terrain_seed" for o in options_of(cls, "terrain")))


def test_the_seeded_arenas_come_from_the_registry():
    assert set(TERRAINS) == {"gaps", "blocks", "mixed", "rough"}


@pytest.mark.parametrize("name", list(ARENAS))
def test_every_registered_arena_builds_with_its_own_defaults_and_declares_what_it_measures(name):
    cls = ARENAS[name]
    arena = make_arena(name)
    for o in options_of(cls, "terrain"):
        assert getattr(arena, o.name) == o.default == DEFAULTS[o.name][name]  # its own, not another arena's
        assert name in OWNERS[o.name] or not OWNERS[o.name]
    hexcpg.build_model(terrain=name)
    assert cls.measures <= {"crossing"}
    r = hexcpg.walk(terrain=name, duration=1.0, video=False, sample_rate=50.0)
    assert (r.analysis.crossing is not None) == ("crossing" in cls.measures)


def test_an_option_two_arenas_declare_shows_each_default():
    assert make_arena("mixed").block_height == 0.017 and make_arena("blocks").block_height == 0.057
    assert "default 0.057 (blocks), 0.017 (mixed)" in TERRAIN_OPTIONS["block_height"].help_line()
    assert "default 0.102 (gaps), 0.084 (mixed)" in TERRAIN_OPTIONS["gap_width"].help_line()
    with pytest.raises(HexcpgError, match="block_height is an option of terrain 'blocks' or 'mixed', not of 'ramp'"):
        make_arena("ramp", block_height=0.01)


def _geoms(model):
    return np.concatenate([model.geom_pos.ravel(), model.geom_size.ravel(), model.hfield_data.ravel()])


@pytest.mark.parametrize("terrain", TERRAINS)
def test_an_arena_is_the_same_for_a_seed_and_differs_between_seeds(terrain):
    a = hexcpg.build_model(terrain=terrain, terrain_seed=4)
    b = hexcpg.build_model(terrain=terrain, terrain_seed=4)
    c = hexcpg.build_model(terrain=terrain, terrain_seed=5)
    assert np.array_equal(_geoms(a), _geoms(b))
    assert a.ngeom != c.ngeom or not np.array_equal(_geoms(a), _geoms(c))
    arena = make_arena(terrain, terrain_seed=4)
    x = np.linspace(arena.terrain_start, arena.field_end, 500)
    y = np.linspace(-0.4, 0.4, 500)
    other = make_arena(terrain, terrain_seed=5)
    assert not np.array_equal(arena.height_at(x, y), other.height_at(x, y))
    assert np.all(arena.height_at(np.array([0.0, -1.0]), np.array([0.0, 0.0])) == 0.0)  # the run-up is flat


def test_height_at_matches_the_built_geometry():
    """Where height_at says a gap or a block is, MuJoCo's ground is there:
    a ray cast straight down from above finds the surface at that height."""
    import mujoco
    for terrain in TERRAINS:
        arena = make_arena(terrain, terrain_seed=2)
        model = hexcpg.build_model(terrain=terrain, terrain_seed=2)
        data = mujoco.MjData(model)
        mujoco.mj_forward(model, data)
        rng = np.random.default_rng(0)
        geomid = np.zeros(1, dtype=np.int32)
        for _ in range(60):
            x = rng.uniform(arena.terrain_start + 0.05, arena.field_end - 0.05)
            y = rng.uniform(-0.4, 0.4)
            # the robot stands at x = 0, away from these rays
            d = mujoco.mj_ray(model, data, np.array([x, y, 1.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geomid)
            want = float(arena.height_at(np.array([x]), np.array([y]))[0])
            assert 1.0 - d == pytest.approx(want, abs=2e-3 if terrain == "rough" else 1e-6), (terrain, x, y)
    assert make_arena("gaps").height_at(np.array([make_arena("gaps").gaps[0][0] + 1e-3]))[0] == -PIT_DEPTH


def test_a_walk_on_rough_ground_replays_identically(tmp_path):
    r1 = hexcpg.walk(gait="tripod", terrain="mixed", terrain_seed=7, duration=6, video=False)
    r2 = hexcpg.walk(gait="tripod", terrain="mixed", terrain_seed=7, duration=6, video=False)
    assert np.array_equal(r1.trajectory.pos, r2.trajectory.pos)
    r3 = hexcpg.walk(gait="tripod", terrain="mixed", terrain_seed=8, duration=6, video=False)
    assert not np.array_equal(r1.trajectory.pos, r3.trajectory.pos)


@pytest.mark.parametrize("options,match", [
    (dict(terrain="gaps", gap_width=-0.1), "gap_width must satisfy 0 < gap_width"),
    (dict(terrain="blocks", block_height=-0.01), "block_height must satisfy"),
    (dict(terrain="rough", terrain_seed=-1), "terrain_seed must satisfy"),
    (dict(terrain="flat", gap_width=0.1), "gap_width is an option of terrain"),
    (dict(terrain="gaps", gap_width=0.3, gap_spacing=0.5), "gap_width must be at most 0.4 x gap_spacing"),
    (dict(terrain="lava"), "terrain must be one of"),
])
def test_bad_terrain_options_get_one_line_errors(options, match):
    with pytest.raises(HexcpgError, match=match) as e:
        hexcpg.walk(duration=1, video=False, **options)
    assert "\n" not in str(e.value)


def test_sensing_records_a_stumble_on_a_step_and_none_on_flat_ground(tmp_path):
    """The shins' touch sensors: a tripod walked into a 4.5 cm step strikes
    the riser with its front shins (the step is above its 3.4 cm foot
    lift); on flat ground no shin is ever touched.  The sensing columns
    survive the CSV round trip, and they leave the physics as it was."""
    from hexcpg.core.trajectory import Trajectory
    flat = hexcpg.walk(tmp_path / "flat", gait="tripod", duration=6, video=False, viewer=False)
    assert flat.trajectory.stumble.max() == 0.0
    assert np.abs(flat.trajectory.hip_vel).max() <= 5.0 + 0.1     # the hips' rate limit, with servo overshoot
    step = hexcpg.walk(gait="tripod", duration=15, video=False, terrain="steps", step_height=0.045,
                       terrain_start=0.6)
    hits = (step.trajectory.stumble > 0.05).any(axis=0)
    assert hits[0] and hits[3]   # LF and RF
    back = Trajectory.from_csv(tmp_path / "flat" / "trajectory.csv")
    assert np.allclose(back.foot_below_body, flat.trajectory.foot_below_body, atol=1e-6)
    assert np.allclose(back.hip_vel, flat.trajectory.hip_vel, atol=1e-6)


def test_the_crossing_criterion_and_stuck_detection_on_a_synthetic_and_a_failing_walk():
    """Synthetic: a body that walks 0.1 m/s for 8 s, stands 5 s, then walks
    on: not crossed within 20 s, stuck where it stopped.  Real: a tripod
    that meets 22 cm gaps fails (falls in or stalls), one on low blocks crosses."""
    from hexcpg.analysis.motion import crossing_metrics
    from tests.test_gait_analysis import synthetic
    tr = synthetic((0, 180, 0, 180, 0, 180), 0.5, duration=22.0)
    t = tr.t
    tr.pos[:, 0] = np.where(t < 8, 0.1 * t, np.where(t < 13, 0.8, 0.8 + 0.1 * (t - 13)))
    c = crossing_metrics(tr)
    assert not c["crossed"] and c["stuck"] and 7.4 <= c["stuck_time_s"] <= 8.1   # the 3 s window that stalls
    assert c["stuck_x_m"] == pytest.approx(0.78, abs=0.04)
    tr.pos[:, 0] = 0.15 * t
    c = crossing_metrics(tr)
    assert c["crossed"] and c["crossing_time_s"] == pytest.approx(2.0 / 0.15, abs=0.02) and not c["stuck"]
    fail = hexcpg.walk(gait="tripod", terrain="gaps", gap_width=0.22, gap_spacing=0.6, duration=20, video=False)
    assert fail.analysis.crossing["crossed"] is False
    assert fail.analysis.crossing["fell"] or fail.analysis.crossing["stuck"]
    ok = hexcpg.walk(gait="tripod", terrain="blocks", block_height=0.005, duration=20, video=False)
    assert ok.analysis.crossing["crossed"] is True
    from hexcpg.analysis.metrics import metric_values
    assert metric_values(ok.analysis)["crossed"] == 1 and metric_values(fail.analysis)["crossed"] == 0


def _circuit_with_load_input(tmp_path, weight, sensor="sensor.load_LF"):
    import dataclasses
    from hexcpg.circuit import spec_to_toml
    spec = hexcpg.reference_circuit(gait="tripod", freq=1.873, thresh=0.548).spec
    lf = spec.legs["LF"]
    neurons = tuple(dataclasses.replace(n, inputs=n.inputs + ((sensor, weight),)) if n.name == lf else n
                    for n in spec.neurons)
    path = tmp_path / f"load{weight:g}.toml"
    path.write_text(spec_to_toml(dataclasses.replace(spec, neurons=neurons)))
    return path


def _rises(x, t):
    mid = 0.5 * (x.max() + x.min())
    i = np.flatnonzero((x[:-1] < mid) & (x[1:] >= mid))
    return t[i]


def test_a_sensor_input_in_a_circuit_file_shifts_its_legs_swing(tmp_path):
    """Load on LF's foot exciting LF's leg neuron (weight 0.1 per N, in the
    circuit file as data): LF's swing command starts earlier than that of
    RM, its tripod partner, by tens of milliseconds; with weight 0 they start
    together.  A circuit that reads sensors runs closed loop by itself."""
    from hexcpg.sim.presets import GAITS
    shifts = {}
    for w in (0.0, 0.1):
        r = hexcpg.walk(circuit=str(_circuit_with_load_input(tmp_path, w)), duration=12, video=False,
                        sample_rate=500, **GAITS["tripod"].mapping)
        assert r.summary["run"]["mode"] == "closed"   # the input is there even at weight 0
        tr = r.trajectory
        m = tr.t > 3
        a, b = _rises(tr.hip_target[m, 0], tr.t[m]), _rises(tr.hip_target[m, 4], tr.t[m])
        shifts[w] = float(np.median([x - b[np.argmin(np.abs(b - x))] for x in a]))
    assert abs(shifts[0.0]) < 0.005
    assert shifts[0.1] < -0.02   # advanced


def test_a_sensor_that_does_not_exist_is_refused(tmp_path):
    path = _circuit_with_load_input(tmp_path, 0.1, sensor="sensor.pressure_LF")
    with pytest.raises(HexcpgError, match="'sensor.pressure_LF' is not a sensor") as e:
        hexcpg.walk(circuit=str(path), duration=1, video=False)
    assert "\n" not in str(e.value)
    with pytest.raises(HexcpgError, match="mode open needs a controller that reads no sensors"):
        hexcpg.walk(circuit=str(_circuit_with_load_input(tmp_path, 0.1)), duration=1, video=False, mode="open")


def test_the_stricter_criterion_needs_the_far_end_inside_the_corridor():
    """Synthetic: a body at 0.1 m/s reaches a far end 3 m on at 30 s; swerving 0.4 m to the side on the way
    leaves the 0.6 m corridor; without a field there is no far end to reach."""
    from hexcpg.analysis.motion import crossing_metrics
    from tests.test_gait_analysis import synthetic
    tr = synthetic((0, 180, 0, 180, 0, 180), 0.5, duration=40.0)
    t = tr.t
    tr.pos[:, 0] = 0.1 * t
    c = crossing_metrics(tr, field_end=3.0)
    assert c["reached_end"] and c["crossed_to_end"] and not c["left_corridor"]
    assert c["end_time_s"] == pytest.approx(30.0, abs=0.01)
    assert c["crossed"]   # the old criterion too: 2 m by 20 s
    tr.pos[:, 1] = np.where((t > 10) & (t < 15), 0.4, 0.0)   # around something, then back
    c = crossing_metrics(tr, field_end=3.0)
    assert c["reached_end"] and c["left_corridor"] and not c["crossed_to_end"]
    tr.pos[:, 1] = 0.0
    assert not crossing_metrics(tr, field_end=5.0)["reached_end"]   # 4 m in 40 s: not there
    assert crossing_metrics(tr)["crossed_to_end"] is None
    walked = hexcpg.walk(gait="tripod", terrain="blocks", block_height=0.005, field_length=1.0, duration=12,
                         video=False)
    from hexcpg.analysis.metrics import metric_values
    assert walked.analysis.crossing["crossed_to_end"] is True and metric_values(walked.analysis)["crossed_to_end"] == 1


def test_the_tuning_scripts_refuse_the_held_out_seeds(hexcpg_cli):
    import subprocess
    import sys

    from hexcpg.core.seeds import HELD_OUT, held_out_seeds, refuse_held_out
    from tests.conftest import ROOT
    assert list(held_out_seeds(3)) == [HELD_OUT, HELD_OUT + 1, HELD_OUT + 2]
    refuse_held_out(range(0, HELD_OUT), "tuning")   # below: allowed
    with pytest.raises(HexcpgError, match=f"seed {HELD_OUT} is held out for evaluation"):
        refuse_held_out(range(HELD_OUT - 2, HELD_OUT + 2), "tuning")
    for script, args in (("check_hybrid_gains.py", [str(HELD_OUT - 5), str(HELD_OUT + 5), '{"tip_stumble": [0.0]}']),
                         ("tune_hybrid.py", ["--seeds", str(HELD_OUT), "--trials", "1", "--out", "/dev/null"]),
                         ("calibrate_terrain.py", ["--seeds", str(HELD_OUT + 1)]),
                         ("gap_strips.py", [str(HELD_OUT), str(HELD_OUT + 2), "--try", '[{"climb_drop": 0.03}]']),
                         ("stall_causes.py", [str(HELD_OUT), str(HELD_OUT + 2), "--gains", '{"search_delay": 0.05}']),
                         ("tune_body_gait.py", ["--starts", f"1,{HELD_OUT + 3}", "--trials", "1", "--out", "/dev/null"])):
        p = subprocess.run([sys.executable, str(ROOT / "scripts" / script), *args], capture_output=True, text=True,
                           timeout=120)
        assert p.returncode == 1 and "is held out for evaluation" in p.stderr, (script, p.stderr)
        assert len(p.stderr.strip().splitlines()) == 1


def test_stall_causes_says_a_wrong_body_or_gain_in_one_line():
    import subprocess
    import sys

    from tests.conftest import ROOT
    for args, says in ((["--body", "nosuch"], "body must be one of"),
                       (["--gait", "tripod", "--gains", '{"search_delay": -1}'], "search_delay must satisfy")):
        p = subprocess.run([sys.executable, str(ROOT / "scripts" / "stall_causes.py"), "0", "1", *args],
                           capture_output=True, text=True, timeout=120)
        assert p.returncode == 1 and says in p.stderr, (args, p.stderr)
        assert len(p.stderr.strip().splitlines()) == 1
