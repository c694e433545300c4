"""Three-joint legs: the phantomx body (coxa, femur, tibia through inverse
kinematics) and a robot read from an MJCF file the test writes itself."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

import hexcpg
from hexcpg.core.errors import HexcpgError
from hexcpg.robot.three_joint import PHANTOMX

LEGS = [("LF", 1, 0.12), ("LM", 1, 0.0), ("LR", 1, -0.12), ("RF", -1, 0.12), ("RM", -1, 0.0), ("RR", -1, -0.12)]


def bug_mjcf(kind: str = "three_joint", flip: bool = False, extra_joint: bool = False, drop_site: str | None = None,
             tilt_femur: bool = False) -> str:
    """A hexapod unlike phantomx: legs straight out, a tibia that hangs down at its zero pose (offset -90 deg),
    every joint's axis reversed with ``flip``; or (``kind="seed"``) a hip hinge and a foot slide per leg."""
    out = ['<mujoco model="test bug"><compiler angle="radian"/>', "<worldbody>", '<body name="base" pos="0 0 0.3">',
           '<geom type="box" size="0.15 0.06 0.02" mass="1.2"/>']
    s = -1 if flip else 1
    for name, side, x in LEGS:
        n, y = name.lower(), side * 0.06
        if kind == "three_joint":
            femur_axis = f"{s * side} 0 {0.3 if tilt_femur else 0}"
            out += [f'<body name="coxa_{n}" pos="{x} {y} 0">',
                    f'<joint name="c_{n}" type="hinge" axis="0 0 {-s * side}" range="-1.2 1.2"/>',
                    f'<geom type="capsule" fromto="0 0 0 0 {side * 0.04} 0" size="0.01" mass="0.05"/>',
                    f'<body name="femur_{n}" pos="0 {side * 0.04} 0">',
                    f'<joint name="f_{n}" type="hinge" axis="{femur_axis}" range="-1.5 1.5"/>',
                    f'<geom type="capsule" fromto="0 0 0 0 {side * 0.08} 0" size="0.01" mass="0.06"/>',
                    f'<body name="tibia_{n}" pos="0 {side * 0.08} 0">',
                    f'<joint name="t_{n}" type="hinge" axis="{s * side} 0 0" range="-1.2 1.5"/>',
                    '<geom type="capsule" fromto="0 0 0 0 0 -0.11" size="0.008" mass="0.03"/>',
                    "" if drop_site == name else f'<site name="toe_{n}" pos="0 0 -0.12"/>',
                    "</body></body></body>"]
        else:
            out += [f'<body name="hipb_{n}" pos="{x} {y} 0">',
                    f'<joint name="h_{n}" type="hinge" axis="0 0 {-s * side}" range="-0.8 0.8"/>',
                    f'<geom type="capsule" fromto="0 0 0 0 {side * 0.1} 0" size="0.008" mass="0.05"/>',
                    f'<body name="footb_{n}" pos="0 {side * 0.1} 0">',
                    f'<joint name="s_{n}" type="slide" axis="0 0 {s}" range="-0.03 0.03"/>',
                    '<geom type="capsule" fromto="0 0 0 0 0 -0.06" size="0.01" mass="0.03"/>',
                    "" if drop_site == name else f'<site name="toe_{n}" pos="0 0 -0.06"/>',
                    "</body></body>"]
    if extra_joint:
        out.append('<body name="tail" pos="-0.15 0 0"><joint name="tail_joint" type="hinge" axis="0 1 0"/>'
                   '<geom type="sphere" size="0.01" mass="0.01"/></body>')
    out += ["</body>", "</worldbody>", '<actuator><motor joint="c_lf"/></actuator>' if kind == "three_joint" else "",
            "</mujoco>"]
    return "\n".join(out)


def bug_toml(kind: str = "three_joint", mjcf: str = "bug.xml", rename: dict | None = None, **stance) -> str:
    lines = [f'mjcf = "{mjcf}"', f'kind = "{kind}"', 'torso = "base"', "foot_radius = 0.01"]
    if kind == "three_joint":
        st = {"stride_length": 0.08, "lift_height": 0.03, "stance_width": 0.18, "hip_height": 0.11, **stance}
        lines += ["[stance]", *(f"{k} = {v}" for k, v in st.items())]
    roles = ("hip", "femur", "tibia") if kind == "three_joint" else ("hip", "foot")
    prefix = {"hip": "c" if kind == "three_joint" else "h", "femur": "f", "tibia": "t", "foot": "s"}
    for leg, _, _ in LEGS:
        n = leg.lower()
        lines.append(f"[legs.{leg}]")
        for role in roles:
            name = f"{prefix[role]}_{n}"
            lines.append(f'{role} = "{(rename or {}).get(name, name)}"')
        lines.append(f'foot_site = "toe_{n}"')
    return "\n".join(lines) + "\n"


def write_bug(folder, kind="three_joint", toml_text=None, **mjcf_kw):
    xml = folder / ("bug.xml" if kind == "three_joint" else "slide.xml")
    xml.write_text(bug_mjcf(kind, **mjcf_kw))
    robot = folder / "bug.toml"
    robot.write_text(toml_text if toml_text is not None else bug_toml(kind, xml.name))
    return robot


# -- phantomx ---------------------------------------------------------------

def test_the_model_puts_each_foot_tip_where_the_kinematics_says():
    import mujoco

    from hexcpg.robot.arenas import make_arena
    from hexcpg.robot.builder import build_model
    from hexcpg.robot.config import PhysicsConfig, RobotConfig
    from hexcpg.sim.physics import actuated_qpos

    robot = RobotConfig(body="phantomx").validated()
    kin, g = robot.kinematics(), robot.geometry
    model = build_model(robot, make_arena("flat"), PhysicsConfig())
    d = mujoco.MjData(model)
    rng = np.random.default_rng(4)
    for _ in range(5):
        theta, lift = rng.uniform(-robot.hip_range, robot.hip_range, 6), rng.uniform(-robot.foot_range,
                                                                                    robot.foot_range, 6)
        q, out = kin.solve(theta, lift)
        assert not out.any()
        d.qpos[:] = 0.0
        d.qpos[2], d.qpos[3] = 0.5, 1.0
        d.qpos[actuated_qpos(model)] = q.T.ravel()   # actuators: every coxa, every femur, every tibia
        mujoco.mj_kinematics(model, d)
        for i, leg in enumerate(robot.body_spec.legs):
            tip = kin.tip(theta[i], lift[i], i)   # the side's frame: x forward, y outward, from the coxa
            p = leg.position
            want = [g.coxa_x[p] + tip[0], leg.side * (g.coxa_y[p] + tip[1]), 0.5 + tip[2]]
            got = d.site_xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"tip_{leg.name}")]
            assert got == pytest.approx(want, abs=1e-12)
        # the measured leg space is the inverse: the pose reads back as the targets
        back_theta, back_lift = kin.leg_space(q.T.ravel())
        assert back_theta == pytest.approx(theta, abs=1e-12) and back_lift == pytest.approx(lift, abs=1e-12)


def test_the_servos_follow_at_their_speed_and_stop_at_their_limits():
    from hexcpg.robot.config import RobotConfig

    robot = RobotConfig(body="phantomx").validated()
    kin, g = robot.kinematics(), robot.geometry
    dt = 0.002
    rows = np.zeros((200, 12))
    rows[:, 6:] = -robot.foot_range
    rows[100:, :6] = robot.hip_range   # a step of the swing target
    q = kin.joint_targets(rows, dt)
    assert np.abs(np.diff(q, axis=0)).max() <= g.servo_speed * dt + 1e-12
    settled, _ = kin.solve(np.full(6, robot.hip_range), np.full(6, -robot.foot_range))
    assert q[-1] == pytest.approx(settled.T.ravel(), abs=1e-12)   # it gets there
    lo = np.array([lim[0] for lim in g.limits]).repeat(6)
    hi = np.array([lim[1] for lim in g.limits]).repeat(6)
    assert np.all(q >= lo - 1e-12) and np.all(q <= hi + 1e-12)


@pytest.mark.parametrize("gait", ["wave", "ripple", "tripod"])
def test_phantomx_walks_each_gait_by_its_phase_table(gait):
    from hexcpg.circuit.builders import target_phases
    from hexcpg.core.body import body_named

    r = hexcpg.walk(body="phantomx", gait=gait, duration=12, video=False)
    g = r.analysis.gait
    assert g["class"] == gait, g["class_distances_deg"]
    phase = {"wave": 60.0, "ripple": 90.0, "tripod": 180.0}[gait]
    expected = target_phases(phase, body_named("phantomx"))
    for leg, want in expected.items():
        got = g["legs"][leg]["phase_deg"]
        assert abs(math.remainder(got - want, 360.0)) < 25.0, (leg, got, want)
    assert r.summary["mean_forward_speed_m_s"] > 0.05
    # and by the support pattern: nearest to the gait's ideal pattern (its phase table with each foot down
    # for the gait's duty factor) within the classifier's distance
    support = g["support"]
    assert support["support_class"] == gait, support["support_distances"]


def test_phantomx_walks_the_ripple_with_its_own_values_unless_they_are_given():
    from hexcpg.sim import resolve
    from hexcpg.sim.presets import GAITS

    preset = GAITS["ripple"]
    own = PHANTOMX.values_for("ripple")
    assert own and set(own) <= {"thresh", "freq", *preset.mapping}
    for controller in ("cpg", "hybrid", "rules"):
        cfg = resolve(body="phantomx", gait="ripple", controller=controller)
        walked = {**cfg.circuit, **cfg.mapping.as_dict()}
        assert {k: walked[k] for k in own} == own
    given = resolve(body="phantomx", gait="ripple", foot_offset=-0.05, freq=1.2)   # given values win
    assert (given.mapping.foot_offset, given.circuit["freq"]) == (-0.05, 1.2)
    for gait in ("wave", "tripod"):   # the other gaits keep their presets
        cfg = resolve(body="phantomx", gait=gait)
        assert cfg.mapping.as_dict() == {**cfg.mapping.as_dict(), **GAITS[gait].mapping}
        assert (cfg.circuit["thresh"], cfg.circuit["freq"]) == (GAITS[gait].thresh, GAITS[gait].freq)
    seed = resolve(gait="ripple")   # the seed's robot: the preset
    assert (seed.mapping.foot_offset, seed.circuit["freq"]) == (preset.mapping["foot_offset"], preset.freq)
    # a schedule's (and so a command's) gait brings the body's values too
    frames = resolve(body="phantomx", gait="tripod", schedule=[{"time": 0.0}, {"time": 2.0, "gait": "ripple"}]).schedule
    assert {k: frames[1].values[k] for k in own} == own
    frames = resolve(gait="tripod", schedule=[{"time": 0.0}, {"time": 2.0, "gait": "ripple"}]).schedule
    assert frames[1].values["freq"] == preset.freq
    sim = hexcpg.Simulation(body="phantomx", gait="tripod", duration=1.0)
    sim.reset()
    sim.step()
    sim.step({"gait": "ripple"})
    assert {k: sim.command_values()[k] for k in own} == own
    walked = sim.walked_config().schedule   # the walk saved as a schedule: the same values
    assert {k: walked[-1].values[k] for k in own} == own


def test_phantomx_walks_the_same_in_the_open_and_the_closed_loop():
    a = hexcpg.walk(body="phantomx", gait="tripod", duration=6, video=False, mode="open").trajectory
    b = hexcpg.walk(body="phantomx", gait="tripod", duration=6, video=False, mode="closed").trajectory
    assert np.abs(a.pos - b.pos).max() < 0.005   # the circuit's solver tolerance, amplified by contacts
    assert a.foot_target == pytest.approx(b.foot_target, abs=1e-3)


@pytest.mark.parametrize("controller", ["hybrid", "rules"])
def test_the_closed_loop_controllers_walk_phantomx(controller):
    r = hexcpg.walk(body="phantomx", gait="tripod", controller=controller, duration=6, video=False)
    assert r.trajectory.pos[-1, 0] - r.trajectory.pos[0, 0] > 0.5 and not r.summary["fell"]


def test_phantomx_s_hybrid_takes_its_own_stumbling_lift_unless_one_is_given(tmp_path):
    from hexcpg.control.feedback import ControllerConfig
    from hexcpg.sim import resolve
    from hexcpg.sim.config import load_config_file
    default = ControllerConfig().stumble_lift
    assert resolve(body="phantomx", controller="hybrid").controller.stumble_lift == 0.075 != default
    assert resolve(body="phantomx", controller="hybrid", stumble_lift=0.05).controller.stumble_lift == 0.05
    assert resolve(controller="hybrid").controller.stumble_lift == default      # the seed's robot: the default
    assert resolve(body="phantomx").controller.stumble_lift == default          # not the hybrid: no gain given
    # the saved config says what the walk used, and walks it again
    r = hexcpg.walk(body="phantomx", controller="hybrid", gait="tripod", duration=1.0, video=False, viewer=False,
                    out=tmp_path / "w")
    assert load_config_file(tmp_path / "w" / "config.toml")["stumble_lift"] == 0.075
    assert r.config.controller.stumble_lift == 0.075


def test_a_stance_out_of_reach_is_one_line_naming_the_leg(hexcpg_run, tmp_path):
    rc, out, err = hexcpg_run("walk", "--body", "phantomx", "--stance-width", "0.5", "--no-video", "--duration", "1",
                              "--out", tmp_path / "a")
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert "leg LF" in err and "out of reach" in err and "Traceback" not in err
    rc, out, err = hexcpg_run("walk", "--body", "phantomx", "--hip-height", "0.03", "--no-video", "--duration", "1",
                              "--out", tmp_path / "b")
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "outside its limits" in err, err


def test_the_stance_options_are_refused_for_the_seed_robot():
    with pytest.raises(HexcpgError, match="stride_length is an option of three-joint bodies"):
        hexcpg.walk(stride_length=0.1, duration=1, video=False)


def test_the_step_api_reads_phantomx_s_joints_and_legs():
    sim = hexcpg.Simulation({"body": "phantomx", "gait": "tripod"}, control_period=0.05)
    sim.reset(seed=2)
    for _ in range(40):
        state = sim.step()
    assert state.joints.shape == (18,) and state.foot_vel is None
    traj = sim.trajectory()
    assert state.hip == pytest.approx(traj.hip[-1]) and state.foot == pytest.approx(traj.foot[-1])
    # the servos track the leg-space targets (the swing within 0.25 rad, the lift within 1 cm)
    assert np.abs(traj.hip - traj.hip_target)[50:].max() < 0.25
    assert np.abs(traj.foot - traj.foot_target)[50:].max() < 0.01


# -- your own robot ------------------------------------------------------------

def test_a_robot_written_as_mjcf_walks_and_its_viewer_poses_it(tmp_path):
    import mujoco

    from hexcpg.app.viewer import body_poses
    from hexcpg.sim.config import resolve
    from hexcpg.sim.simulation import cached_model

    robot = write_bug(tmp_path, flip=True)   # every axis reversed: the loader turns them to the convention
    out = tmp_path / "run"
    r = hexcpg.walk(out, body=str(robot), gait="tripod", duration=8, video=True, width=320, height=240)
    assert r.analysis.gait["class"] == "tripod", r.analysis.gait["class_distances_deg"]
    assert r.trajectory.pos[-1, 0] - r.trajectory.pos[0, 0] > 0.5
    for f in ("trajectory.csv", "gait.png", "walk.mp4", "viewer.html"):
        assert (out / f).stat().st_size > 0, f
    cfg = resolve(body=str(robot), gait="tripod")
    model = cached_model(cfg.robot, cfg.terrain, cfg.physics)
    assert model.nu == 18 and {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt)} >= {
        "root", "hip_LF", "femur_RR", "tibia_LM"}
    # the viewer's poses (from the recorded swing and lift, by the inverse kinematics) are the walk's own, to
    # a millimetre (the swing and lift carry no lateral reach: the stance's is taken)
    traj = r.trajectory
    frames = np.arange(0, len(traj.t), 97)
    poses = body_poses(model, traj, frames, cfg.robot.kinematics())
    d = mujoco.MjData(model)
    for n, i in enumerate(frames):
        d.qpos[:] = traj.qpos[i]
        mujoco.mj_kinematics(model, d)
        assert poses[n, :, :3] == pytest.approx(d.xpos[1:], abs=1e-3)


def test_a_seed_kind_mjcf_robot_walks(tmp_path):
    robot = write_bug(tmp_path, kind="seed")
    r = hexcpg.walk(body=str(robot), gait="tripod", duration=8, video=False)
    assert r.trajectory.pos[-1, 0] - r.trajectory.pos[0, 0] > 0.5 and not r.summary["fell"]


@pytest.mark.parametrize("mistake, message", [
    ("missing joint", r"leg LM: joint 'f_lm_typo' \(femur\) is not in bug.xml"),
    ("extra joint", r"joint 'tail_joint' is not mapped to a leg"),
    ("no foot site", r"leg RM has no foot site: site 'toe_rm' is not in bug.xml"),
    ("tilted axis", r"joint 'f_lf': its axis must be horizontal, across the leg"),
    ("unreachable", r"leg LF: .*out of reach"),
    ("bad toml", r"not valid TOML"),
    ("no mjcf", r"cannot load missing.xml"),
])
def test_mjcf_robot_mistakes_are_one_line(tmp_path, hexcpg_run, mistake, message):
    kw, text = {}, bug_toml()
    if mistake == "missing joint":
        text = bug_toml(rename={"f_lm": "f_lm_typo"})
    elif mistake == "extra joint":
        kw = {"extra_joint": True}
    elif mistake == "no foot site":
        kw = {"drop_site": "RM"}
    elif mistake == "tilted axis":
        kw = {"tilt_femur": True}
    elif mistake == "unreachable":
        text = bug_toml(stance_width=0.5)
    elif mistake == "bad toml":
        text = "mjcf = bug.xml\n"
    elif mistake == "no mjcf":
        text = bug_toml(mjcf="missing.xml")
    robot = write_bug(tmp_path, toml_text=text, **kw)
    rc, out, err = hexcpg_run("walk", "--body", robot, "--no-video", "--duration", "1", "--out", tmp_path / "run")
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    import re
    assert re.search(message, err), err
    with pytest.raises(HexcpgError):
        hexcpg.walk(body=str(robot), duration=1, video=False)


def test_the_run_folder_of_an_mjcf_robot_names_its_file(tmp_path):
    robot = write_bug(tmp_path)
    out = tmp_path / "run"
    hexcpg.walk(out, body=str(robot), gait="wave", duration=3, video=False)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["parameters"]["robot"]["body"] == str(robot)
    # the folder's config.toml walks it again (the same file)
    from hexcpg.sim.config import load_config_file

    again = hexcpg.walk(**{**load_config_file(out / "config.toml"), "video": False})
    assert again.trajectory.pos[-1] == pytest.approx(hexcpg.walk(body=str(robot), gait="wave", duration=3,
                                                                 video=False).trajectory.pos[-1])


@pytest.mark.parametrize("action", ["commands", "joints"])
def test_the_environment_drives_phantomx(action):
    gym = pytest.importorskip("gymnasium")
    from gymnasium.utils.env_checker import check_env

    import hexcpg.envs  # noqa: F401  (registers the environment)

    env = gym.make("hexcpg/Hexapod-v0", task="goal", body="phantomx", action=action)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=3)
    assert env.action_space.shape == ((2,) if action == "commands" else (18,))
    for _ in range(5):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert np.all(np.isfinite(obs))
    env.close()


def test_phantomx_turns_by_the_leg_neurons_and_changes_gait_by_schedule():
    left = hexcpg.walk(body="phantomx", gait="tripod", turn=0.4, duration=15, video=False)
    right = hexcpg.walk(body="phantomx", gait="tripod", turn=-0.4, duration=15, video=False)
    yaw_l = left.trajectory.euler[-1, 2] - left.trajectory.euler[0, 2]
    yaw_r = right.trajectory.euler[-1, 2] - right.trajectory.euler[0, 2]
    assert yaw_l > 0.5 and yaw_r < -0.5   # T > 0 turns left, as on the seed's robot
    r = hexcpg.walk(body="phantomx", schedule=[{"time": 0.0, "gait": "wave"}, {"time": 6.0, "gait": "tripod",
                                                                               "transition": 1.0}],
                    duration=14, settle=8.0, video=False)
    assert r.analysis.gait["class"] == "tripod"   # after the transition


def test_a_sweep_and_a_limit_walk_phantomx(tmp_path):
    import sqlite3

    from hexcpg.app.studies.limits import climb_limit

    exp = tmp_path / "px.toml"
    exp.write_text('[experiment]\nname = "px"\n[base]\nbody = "phantomx"\ngait = "tripod"\nduration = 5.0\n'
                   '[grid]\nstride_length = [0.07, 0.1]\n')
    from hexcpg.cli import main
    assert main(["sweep", str(exp), "--out", str(tmp_path / "sw"), "--workers", "1", "-q"]) == 0
    with sqlite3.connect(tmp_path / "sw" / "results.sqlite") as db:
        rows = db.execute("select p.params, r.speed from points p join results r using (point_id)").fetchall()
    speeds = {json.loads(params)["stride_length"]: speed for params, speed in rows}
    assert speeds[0.1] > speeds[0.07] > 0.1   # a longer stride walks faster
    lim = climb_limit("step_height", bracket=(0.01, 0.09), tol=0.005, check_below=0, body="phantomx", gait="tripod",
                      duration=25.0)
    assert 0.01 <= lim["passed"] < lim["failed"] <= 0.09 and lim["failed"] - lim["passed"] <= 0.005
