"""The walking robot: gaits walk, runs are deterministic, modes agree, video, terrains, errors."""
import json

import mujoco
import numpy as np
import pytest

import hexcpg
from hexcpg.core.errors import DivergenceError, HexcpgError
from hexcpg.core.files import read_csv


@pytest.mark.parametrize("gait", ["wave", "ripple", "tripod"])
def test_default_gaits_walk_forward_straight(gait):
    s = hexcpg.walk(gait=gait, duration=20, video=False).summary
    assert s["mean_forward_speed_m_s"] >= 0.08
    assert abs(s["heading_change_deg"]) < 5.0
    assert abs(s["lateral_drift_m"]) < 0.10 * s["distance_m"]
    assert not s["fell"]
    bh = s["body_height_m"]
    assert 0.07 <= bh["min"] and bh["max"] <= 0.10  # stated band: 7 to 10 cm


def test_run_is_deterministic(tmp_path):
    for d in ("a", "b"):
        hexcpg.walk(tmp_path / d, gait="ripple", duration=4, video=False)
    assert (tmp_path / "a" / "trajectory.csv").read_bytes() == (tmp_path / "b" / "trajectory.csv").read_bytes()


def test_open_and_closed_loop_agree():
    # Same circuit, same physics: they differ only by the circuit solver's
    # tolerance (dense output vs steps landing on each tick), which the
    # contacts amplify a little over a run.
    kw = dict(gait="tripod", duration=6, video=False, rtol=1e-8, atol=1e-11)
    a = hexcpg.walk(mode="open", **kw).trajectory
    b = hexcpg.walk(mode="closed", **kw).trajectory
    assert np.max(np.abs(a.pos - b.pos)) < 1e-3
    assert np.max(np.abs(a.hip_target - b.hip_target)) < 1e-3
    assert np.max(np.abs(a.hip - b.hip)) < 5e-3


def test_video_has_requested_frames_and_is_not_blank(tmp_path):
    import imageio.v2 as iio
    r = hexcpg.walk(tmp_path, gait="tripod", duration=2, fps=10, width=160, height=120, playback_speed=1.0)
    assert r.summary["video"]["frames"] == 21
    reader = iio.get_reader(tmp_path / "walk.mp4")
    frames = [f for f in reader]
    assert len(frames) == 21
    assert frames[0].shape == (120, 160, 3)
    for f in (frames[0], frames[-1]):
        assert f.std() > 10  # not a flat image
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).mean() > 1  # the scene moves


def test_walk_cli_writes_everything(hexcpg_cli, tmp_path):
    out = tmp_path / "run"
    rc, so, se = hexcpg_cli("walk", "--gait", "tripod", "--duration", "4", "--fps", "10", "--width", "160",
                            "--height", "120", "--out", out)
    assert rc == 0, se
    for f in ("trajectory.csv", "config.toml", "summary.json", "path.png", "walk.mp4", "gait.json", "gait.png",
              "phases.png", "viewer.html"):
        assert (out / f).exists(), f
    header, d = read_csv(out / "trajectory.csv")
    assert header[:10] == ["t", "x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz"]
    legs = ("LF", "LM", "LR", "RF", "RM", "RR")
    for prefix in ("hip", "foot", "contact"):
        assert [f"{prefix}_{l}" for l in legs] == header[header.index(f"{prefix}_LF"):header.index(f"{prefix}_LF") + 6]
    assert all(f"tip_{a}_{l}" in header for l in legs for a in "xyz")
    assert d.shape[0] == 4 * 100 + 1 and np.all(np.isfinite(d))
    s = json.loads((out / "summary.json").read_text())
    for key in ("mean_forward_speed_m_s", "distance_m", "lateral_drift_m", "final_heading_deg", "fell",
                "settle_time_s"):
        assert key in s
    assert s["parameters"]["physics"]["timestep"] == 0.002 and s["parameters"]["mapping"]["hip_scale"] > 0
    assert "mean forward speed" in so


def test_config_file_and_flags_win(hexcpg_run, tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('gait = "ripple"\nduration = 3.0\n[video]\nvideo = false\n')
    rc, so, se = hexcpg_run("walk", "--config", cfg, "--duration", "2.5", "--out", tmp_path / "r")
    assert rc == 0, se
    s = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert s["parameters"]["run"]["duration"] == 2.5 and s["parameters"]["circuit"]["gait"] == "ripple"
    assert not (tmp_path / "r" / "walk.mp4").exists()


@pytest.mark.parametrize("terrain,extra", [("ramp", {"slope": 8.0}), ("steps", {"step_height": 0.015})])
def test_terrains_build_spawn_flat_and_are_reached(terrain, extra):
    m = hexcpg.build_model(terrain=terrain, terrain_start=0.6, **extra)
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ramp" if terrain == "ramp" else "step0") >= 0
    r = hexcpg.walk(gait="tripod", terrain=terrain, terrain_start=0.6, duration=10, video=False, **extra)
    tr = r.trajectory
    assert abs(tr.pos[0, 2] - hexcpg.walk(gait="tripod", duration=0.5, video=False).trajectory.pos[0, 2]) < 1e-9
    front = tr.pos[:, 0] + 0.24
    assert front.max() > 0.6  # the body's front got to the obstacle
    assert tr.foot_pos[:, :2, 2].max() > 0.01 + 0.01  # front feet stepped up onto it


def test_model_command_saves_loadable_xml(hexcpg_run, tmp_path):
    rc, so, se = hexcpg_run("model", "--terrain", "steps", "--out", tmp_path / "m.xml")
    assert rc == 0, se
    m = mujoco.MjModel.from_xml_path(str(tmp_path / "m.xml"))
    assert m.nu == 12
    assert {m.actuator(i).name for i in range(m.nu)} >= {"hip_LF", "foot_RR"}


@pytest.mark.parametrize("kwargs,match", [
    ({"terrain": "hills"}, "terrain must be one of flat, ramp, steps"),
    ({"terrain": "ramp", "slope": -5.0}, r"slope must satisfy 0 <= slope < 45 deg, got -5"),
    ({"terrain": "steps", "step_height": -0.01}, r"step_height must satisfy 0 <= step_height <= 0.2 m, got -0.01"),
    ({"timestep": 0.5}, r"timestep must satisfy 0 < timestep <= 0.02 s, got 0.5"),
    ({"duration": -1.0}, r"duration must satisfy 0 < duration <= 100000 s, got -1"),
    ({"hip_scale": float("nan")}, "hip_scale must be finite"),
    ({"walk_speed": 1.0}, "unknown option 'walk_speed'"),
])
def test_bad_walk_inputs(kwargs, match):
    with pytest.raises(HexcpgError, match=match):
        hexcpg.walk(video=False, **kwargs)


def test_unstable_physics_is_reported_with_its_time(tmp_path):
    with pytest.raises(DivergenceError, match=r"the physics diverged at t = \d+\.\d+ s") as e:
        hexcpg.walk(tmp_path, integrator="euler", timestep=0.02, solref=0.04, duration=5, video=False)
    assert 0 <= e.value.time <= 5
    assert not (tmp_path / "trajectory.csv").exists()


@pytest.mark.parametrize("mode", ["open", "closed"])
def test_divergence_time_is_the_step_mujoco_names(mode, caplog):
    # the closed loop reads the state once per sample (here every 10 physics steps):
    # the time it reports must still be the step at which MuJoCo found the instability
    import re
    with caplog.at_level("WARNING", logger="hexcpg.mujoco"), pytest.raises(DivergenceError) as e:
        hexcpg.walk(integrator="euler", timestep=0.02, solref=0.04, duration=5, video=False, mode=mode,
                    sample_rate=5)
    named = [float(m) for m in re.findall(r"unstable\. Time = (\d+\.\d+)", caplog.text)]
    assert named, caplog.text
    assert e.value.time == pytest.approx(named[0], abs=1e-9)


def test_cli_divergence_is_one_line(hexcpg_run, tmp_path):
    rc, so, se = hexcpg_run("walk", "--integrator", "euler", "--timestep", "0.02", "--solref", "0.04", "--duration", "5",
                            "--no-video", "--out", tmp_path)
    assert rc == 2 and "physics diverged at t =" in se and "Traceback" not in se
