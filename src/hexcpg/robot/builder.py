"""The robot and its terrains built in code with mujoco.MjSpec.

Names: joints hip_LF..hip_RR (hinges about a vertical axis, positive swings
the foot forward on both sides) and foot_LF..foot_RR (vertical slides, +z
lifts); actuators with the same names (hips first); sites tip_LF..; sensors
touch_LF.. (foot contact), tippos_LF.. (foot world position), and
actuatorfrc/actuatorvel per actuator (for the mechanical work).
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from ..circuit.spec import LEGS
from .config import PhysicsConfig, RobotConfig, TerrainConfig

_INTEGRATORS = {"euler": mujoco.mjtIntegrator.mjINT_EULER, "rk4": mujoco.mjtIntegrator.mjINT_RK4,
                "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
                "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST}
G = mujoco.mjtGeom


def _axis_quat(axis, angle) -> list[float]:
    q = np.zeros(4)
    mujoco.mju_axisAngle2Quat(q, np.asarray(axis, dtype=float), angle)
    return list(q)


def add_terrain(spec: mujoco.MjSpec, terrain: TerrainConfig) -> None:
    """The ground and the obstacle: a separate part of the world."""
    wb = spec.worldbody
    friction = [terrain.friction, 0.005, 0.0001]
    wb.add_geom(name="floor", type=G.mjGEOM_PLANE, size=[0, 0, 0.05], friction=friction,
                material="grid", rgba=[1, 1, 1, 1])
    colour = [0.55, 0.5, 0.45, 1]
    if terrain.kind == "ramp" and terrain.slope > 0:
        th, L, thick = math.radians(terrain.slope), terrain.ramp_length, 0.05
        # top surface from (start, 0) to the top edge; the box hangs below it
        cx = terrain.start + 0.5 * L * math.cos(th) + 0.5 * thick * math.sin(th)
        cz = 0.5 * L * math.sin(th) - 0.5 * thick * math.cos(th)
        wb.add_geom(name="ramp", type=G.mjGEOM_BOX, size=[0.5 * L, 5.0, 0.5 * thick], pos=[cx, 0, cz],
                    quat=_axis_quat([0, 1, 0], -th), friction=friction, rgba=colour)
        h = terrain.top_height
        wb.add_geom(name="ramp_top", type=G.mjGEOM_BOX, size=[0.5 * terrain.landing, 5.0, 0.5 * h],
                    pos=[terrain.top_start + 0.5 * terrain.landing, 0, 0.5 * h], friction=friction, rgba=colour)
    elif terrain.kind == "steps" and terrain.step_height > 0:
        for i in range(terrain.steps):
            top = (i + 1) * terrain.step_height
            depth = terrain.step_depth + (terrain.landing if i == terrain.steps - 1 else 0.0)
            x0 = terrain.start + i * terrain.step_depth
            shade = [0.62, 0.56, 0.5, 1] if i % 2 else colour  # alternate, so each step shows
            wb.add_geom(name=f"step{i}", type=G.mjGEOM_BOX, size=[0.5 * depth, 5.0, 0.5 * top],
                        pos=[x0 + 0.5 * depth, 0, 0.5 * top], friction=friction, rgba=shade)


def _position_servo(spec: mujoco.MjSpec, joint: str, kp: float, kv: float, span: float, force: float) -> None:
    """A position actuator named after its joint, controls and force limited."""
    a = spec.add_actuator(name=joint, target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    a.set_to_position(kp=kp, kv=kv)
    a.ctrlrange = [-span, span]
    a.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    a.forcerange = [-force, force]
    a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE


def add_robot(spec: mujoco.MjSpec, robot: RobotConfig, spawn_z: float) -> None:
    r = robot
    body = spec.worldbody.add_body(name="torso", pos=[0, 0, spawn_z])
    body.add_freejoint(name="root")
    body.add_geom(name="torso", type=G.mjGEOM_BOX,
                  size=[r.body_length / 2, r.body_width / 2, r.body_height / 2],
                  density=r.density, rgba=[0.2, 0.35, 0.6, 1])
    body.add_site(name="torso_touch", type=G.mjGEOM_BOX,
                  size=[r.body_length / 2 + 0.002, r.body_width / 2 + 0.002, r.body_height / 2 + 0.002],
                  rgba=[0, 0, 0, 0])
    body.add_site(name="pen", pos=[0, 0, 0], size=[0.005, 0.005, 0.005], rgba=[1, 0, 0, 1])
    body.add_camera(name="track", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM, pos=[-0.9, -1.1, 0.7],
                    xyaxes=[0.77, -0.63, 0, 0.3, 0.37, 0.88])
    for leg in LEGS:
        side = 1.0 if leg[0] == "L" else -1.0
        x = r.hip_x["FMR".index(leg[1])]
        hip = body.add_body(name=f"leg_{leg}", pos=[x, side * r.hip_y, 0])
        # Mirrored axes: positive hip angle swings the foot forward on both sides.
        hip.add_joint(name=f"hip_{leg}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, -side],
                      range=[-r.hip_range, r.hip_range], limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                      armature=0.001, damping=0.01)
        hip.add_geom(name=f"femur_{leg}", type=G.mjGEOM_CAPSULE, size=[r.femur_radius, 0, 0],
                     fromto=[0, 0, 0, 0, side * r.femur_length, 0], density=r.density,
                     contype=0, conaffinity=0, rgba=[0.8, 0.6, 0.2, 1])
        foot = hip.add_body(name=f"foot_{leg}", pos=[0, side * r.femur_length, 0])
        foot.add_joint(name=f"foot_{leg}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1],
                       range=[-r.foot_range, r.foot_range], limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                       armature=r.foot_armature, damping=0.1)
        foot.add_geom(name=f"tibia_{leg}", type=G.mjGEOM_CAPSULE, size=[r.tibia_radius, 0, 0],
                      fromto=[0, 0, 0, 0, 0, -r.tibia_length], density=r.density,
                      friction=[r.friction, 0.005, 0.0001], rgba=[0.85, 0.85, 0.85, 1])
        foot.add_site(name=f"tip_{leg}", type=G.mjGEOM_SPHERE, size=[r.tibia_radius * 1.3, 0, 0],
                      pos=[0, 0, -r.tibia_length], rgba=[0, 0, 0, 0])
    for leg in LEGS:
        _position_servo(spec, f"hip_{leg}", r.hip_kp, r.hip_kv, r.hip_range, r.hip_torque)
    for leg in LEGS:
        _position_servo(spec, f"foot_{leg}", r.foot_kp, r.foot_kv, r.foot_range, r.foot_force)
    S, O = mujoco.mjtSensor, mujoco.mjtObj
    for leg in LEGS:
        spec.add_sensor(name=f"touch_{leg}", type=S.mjSENS_TOUCH, objtype=O.mjOBJ_SITE, objname=f"tip_{leg}")
    for leg in LEGS:
        spec.add_sensor(name=f"tippos_{leg}", type=S.mjSENS_FRAMEPOS, objtype=O.mjOBJ_SITE, objname=f"tip_{leg}")
    spec.add_sensor(name="torso_touch", type=S.mjSENS_TOUCH, objtype=O.mjOBJ_SITE, objname="torso_touch")
    for kind in ("hip", "foot"):
        for leg in LEGS:
            spec.add_sensor(name=f"frc_{kind}_{leg}", type=S.mjSENS_ACTUATORFRC, objtype=O.mjOBJ_ACTUATOR,
                            objname=f"{kind}_{leg}")
    for kind in ("hip", "foot"):
        for leg in LEGS:
            spec.add_sensor(name=f"vel_{kind}_{leg}", type=S.mjSENS_ACTUATORVEL, objtype=O.mjOBJ_ACTUATOR,
                            objname=f"{kind}_{leg}")


def build_spec(robot: RobotConfig, terrain: TerrainConfig, physics: PhysicsConfig) -> mujoco.MjSpec:
    spec = mujoco.MjSpec()
    spec.modelname = "hexcpg_hexapod"
    spec.option.timestep = physics.timestep
    spec.option.integrator = _INTEGRATORS[physics.integrator]
    spec.option.cone = mujoco.mjtCone.mjCONE_PYRAMIDAL
    spec.option.o_solref = [physics.solref_timeconst, physics.solref_dampratio]
    spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_OVERRIDE
    spec.option.o_margin = 0.0
    spec.option.o_solimp = [0.9, 0.95, 0.001, 0.5, 2]
    spec.option.o_friction = [robot.friction, robot.friction, 0.005, 0.0001, 0.0001]
    spec.compiler.degree = False
    tex = spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                           builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=256, height=256,
                           rgb1=[0.85, 0.85, 0.82], rgb2=[0.7, 0.72, 0.7])
    mat = spec.add_material(name="grid", texrepeat=[8, 8], reflectance=0.1)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    del tex
    spec.visual.headlight.ambient = [0.4, 0.4, 0.4]
    spec.visual.headlight.diffuse = [0.6, 0.6, 0.6]
    spec.visual.global_.offwidth = 1920
    spec.visual.global_.offheight = 1080
    spec.worldbody.add_light(name="sun", pos=[0, 0, 3], dir=[0, 0, -1],
                             mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM, diffuse=[0.5, 0.5, 0.5])
    add_terrain(spec, terrain)
    add_robot(spec, robot, robot.stand_height + robot.spawn_clearance)
    return spec


def build_model(robot: RobotConfig | None = None, terrain: TerrainConfig | None = None,
                physics: PhysicsConfig | None = None) -> mujoco.MjModel:
    """The compiled model of the robot on its terrain."""
    robot = (robot or RobotConfig()).validated()
    terrain = (terrain or TerrainConfig()).validated()
    physics = (physics or PhysicsConfig()).validated()
    return build_spec(robot, terrain, physics).compile()
