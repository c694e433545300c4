"""Run folders are reproducible; both frictions act; the body's sizes are options."""
from __future__ import annotations

import numpy as np
import pytest

import hexcpg


@pytest.mark.parametrize("kw", [dict(gait="tripod"), dict(schedule="0:gait=wave;1.5:gait=tripod", transition=0.5),
                                dict(gait="ripple", terrain="ramp", slope=8.0, terrain_start=0.4)],
                         ids=["plain", "scheduled", "ramp"])
def test_config_toml_reproduces_the_trajectory_byte_for_byte(hexcpg_cli, tmp_path, kw):
    first = tmp_path / "first"
    hexcpg.walk(first, duration=3, video=False, **kw)
    text = (first / "config.toml").read_text()
    for name in ("hexcpg", "mujoco", "numpy", "python"):
        assert f"# {name}: " in text
    rc, so, se = hexcpg_cli("walk", "--config", first / "config.toml", "--out", tmp_path / "again")
    assert rc == 0, se
    assert (first / "trajectory.csv").read_bytes() == (tmp_path / "again" / "trajectory.csv").read_bytes()


def test_ground_and_feet_friction_each_change_a_walk():
    base = hexcpg.walk(gait="tripod", duration=4, video=False).summary["distance_m"]
    ground = hexcpg.walk(gait="tripod", duration=4, video=False, ground_friction=0.05).summary["distance_m"]
    feet = hexcpg.walk(gait="tripod", duration=4, video=False, friction=0.05).summary["distance_m"]
    # each one alone changes the walk (before, ground friction had no effect at all)
    assert abs(ground - base) > 0.01 * base and abs(feet - base) > 0.01 * base


def test_a_longer_legged_robot_walks():
    s = hexcpg.walk(gait="tripod", duration=6, video=False, femur_length=0.12, tibia_length=0.07).summary
    assert s["mean_forward_speed_m_s"] > 0.1 and not s["fell"]


def test_degenerate_circuit_file_fails_fast_with_one_line(hexcpg_cli, tmp_path):
    f = tmp_path / "stiff.toml"
    f.write_text('name = "stiff"\n[oscillator]\nfreq = 1.0\n'
                 '[[neuron]]\nname = "y2"\nkind = "phase_shift"\ntau = 1e-300\nk = 1.0\ninputs = { y0 = 1.0 }\n'
                 + "".join(f'[[neuron]]\nname = "l{leg}"\nkind = "threshold"\ninputs = {{ y0 = 1.0 }}\n'
                           for leg in hexcpg.LEGS)
                 + "[outputs]\n" + "".join(f'{leg} = "y0"\n' for leg in hexcpg.LEGS)
                 + "[legs]\n" + "".join(f'{leg} = "l{leg}"\n' for leg in hexcpg.LEGS))
    rc, so, se = hexcpg_cli("cpg", "--circuit", f, "--duration", "2", "--no-figures", "--out", tmp_path / "o",
                            timeout=60)
    assert rc == 2 and "Traceback" not in se and len(se.strip().splitlines()) == 1
    assert "circuit integration failed at t =" in se


def test_video_encoder_failure_surfaces_and_leaves_no_file(tmp_path):
    from hexcpg.app.video.render import render_video
    r = hexcpg.walk(gait="tripod", duration=1, video=False)
    target = tmp_path / "missing-folder" / "walk.mp4"  # ffmpeg cannot open it and dies
    with pytest.raises(hexcpg.HexcpgError, match="ffmpeg|video"):
        render_video(r.model, r.trajectory, target, fps=10)
    assert not target.exists() and not list(tmp_path.rglob("*.mp4"))


def test_mujoco_warnings_go_to_logging_not_to_the_working_folder(tmp_path, monkeypatch, caplog):
    monkeypatch.chdir(tmp_path)
    with caplog.at_level("WARNING", logger="hexcpg.mujoco"), pytest.raises(hexcpg.DivergenceError):
        hexcpg.walk(integrator="euler", timestep=0.02, solref=0.04, duration=3, video=False, mode="closed")
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert any("Time =" in r.getMessage() for r in caplog.records)  # MuJoCo's message, with simulated time


def test_a_closed_loop_walk_does_not_depend_on_how_often_it_is_recorded():
    """The recorder runs the C loop in chunks of one sample; the walk (circuit
    feedback included) must be the same at every sample rate, bit for bit."""
    from hexcpg.sim import resolve
    from hexcpg.sim.walk import simulate
    runs = {rate: simulate(resolve(gait="tripod", controller="hybrid", terrain="blocks", terrain_seed=1, duration=3.0,
                                   video=False, viewer=False, sample_rate=rate)).trajectory for rate in (100, 500)}
    assert np.array_equal(runs[100].qpos, runs[500].qpos[::5])
