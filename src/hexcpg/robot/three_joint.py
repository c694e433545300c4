"""A real hexapod: three revolute joints per leg (coxa, femur, tibia) with
a documented robot's dimensions, masses and servo limits, driven through
the seed robot's leg-space targets by an inverse kinematics in the C loop.

The geometry is the Trossen Robotics PhantomX Mark II (AX-12A servos):
see docs/three-joint.md for the sources of every figure and what is
estimated.  The joints are named hip_LEG (the coxa: a vertical hinge,
positive swings the foot forward on both sides, as the seed's hip),
femur_LEG and tibia_LEG (horizontal hinges; femur positive lifts the knee,
tibia 0 in line with the femur and negative bending the knee down); the
tibia's body is foot_LEG (it carries the tip site and the foot's sensors,
as the seed's foot body does).
"""
from __future__ import annotations

import ctypes as C
import math
from dataclasses import dataclass

import numpy as np

from ..core import native
from ..core.errors import HexcpgError
from ..core.lazy import lazy_import
from .parts import add_leg_sensors, position_servo

mujoco = lazy_import("mujoco")
G = lazy_import("mujoco", "mjtGeom")

JOINTS = ("hip", "femur", "tibia")


@dataclass(frozen=True)
class ThreeJointGeometry:
    """A three-joint hexapod.  Lengths [m], masses [kg], angles [rad].

    coxa_x, coxa_y: the coxa joints' positions from the front to the rear
    of a side (y of the left side; the right mirrors it); coxa_mount: the
    direction each coxa's zero points, from the outward normal (positive
    forward); stance_x: where a foot stands fore and aft of its coxa at the
    middle of its stride; the stance defaults (stride_length, lift_height, stance_width,
    hip_height) are the options' defaults for this body."""

    name: str
    torso_size: tuple[float, float, float]     # box length, width, height
    torso_mass: float
    middle_width: float                        # the plate's width at the middle coxae
    coxa_x: tuple[float, ...]
    coxa_y: tuple[float, ...]
    coxa_mount: tuple[float, ...]
    stance_x: tuple[float, ...]                # the stance foot's fore-aft offset from its coxa
    stance_inset: tuple[float, ...]            # how much nearer the midline than stance_width a foot stands
    coxa_length: float
    femur_length: float
    tibia_length: float
    coxa_mass: float
    femur_mass: float
    tibia_mass: float
    link_radius: float
    foot_radius: float
    coxa_limit: tuple[float, float]
    femur_limit: tuple[float, float]
    tibia_limit: tuple[float, float]
    servo_torque: float                        # stall torque [N m]
    servo_speed: float                         # no-load speed [rad/s]
    servo_kp: float                            # position gain [N m/rad]
    servo_kv: float                            # damping [N m s/rad]
    armature: float                            # reflected rotor inertia [kg m^2]
    stride_length: float
    lift_height: float
    stance_width: float
    hip_height: float

    #: per leg, in the body's leg order, where a model's legs differ (an MJCF robot's): else None
    per_leg: tuple["LegGeometry", ...] | None = None
    #: controller gains this body walks with unless they are given, each for the controller that owns it:
    #: (option, value) pairs
    controller_gains: tuple[tuple[str, float], ...] = ()
    #: gait values this body walks a gait with unless they are given, over the gait preset's (the leg
    #: neurons' thresh, the stepping freq and the mapping's options): (gait, ((option, value), ...)) pairs
    gait_values: tuple[tuple[str, tuple[tuple[str, float], ...]], ...] = ()

    def values_for(self, gait: str | None) -> dict[str, float]:
        """The gait values this body brings to ``gait`` (empty: the preset's as they are)."""
        return dict(next((pairs for g, pairs in self.gait_values if g == gait), ()))

    @property
    def limits(self) -> tuple[tuple[float, float], ...]:
        return (self.coxa_limit, self.femur_limit, self.tibia_limit)

    def leg(self, i: int, position: int) -> "LegGeometry":
        """Leg i's geometry (at ``position`` along its side)."""
        if self.per_leg is not None:
            return self.per_leg[i]
        return LegGeometry(self.coxa_x[position], self.coxa_y[position], self.coxa_mount[position],
                           self.stance_x[position], self.coxa_length, self.femur_length, self.tibia_length, 0.0,
                           (0.0, 0.0, 0.0), self.limits, self.stance_inset[position])

    @property
    def mass(self) -> float:
        return self.torso_mass + len(self.coxa_x) * 2 * (self.coxa_mass + self.femur_mass + self.tibia_mass)


@dataclass(frozen=True)
class LegGeometry:
    """One leg: its coxa joint (x, y from the midline), mount angle and
    stance foot's fore-aft offset, segment lengths, the femur joint's height
    above the coxa's and the joints' zero-pose offsets (0 for the built-in
    bodies; an MJCF robot's own, see hx_ik.h), and the joints' limits."""

    coxa_x: float
    coxa_y: float
    mount: float
    stance_x: float
    coxa_length: float
    femur_length: float
    tibia_length: float
    femur_z: float
    offset: tuple[float, float, float]
    limits: tuple[tuple[float, float], ...]
    stance_inset: float = 0.0


_DEG = math.pi / 180.0
#: The PhantomX Mark II: 18 ROBOTIS AX-12A servos (stall torque 1.5 N m and
#: no-load speed 59 rpm at 12 V, ROBOTIS e-Manual); segments and coxa
#: positions as measured in open models of the kit; masses estimated (see
#: docs/three-joint.md).
PHANTOMX = ThreeJointGeometry(
    name="phantomx", torso_size=(0.26, 0.124, 0.04), torso_mass=0.90, middle_width=0.16,
    coxa_x=(0.1248, 0.0, -0.1248), coxa_y=(0.0616, 0.1034, 0.0616), coxa_mount=(45 * _DEG, 0.0, -45 * _DEG),
    stance_x=(0.06, 0.0, -0.06), stance_inset=(0.04, 0.0, 0.04),
    coxa_length=0.052, femur_length=0.066, tibia_length=0.133,
    coxa_mass=0.070, femur_mass=0.075, tibia_mass=0.030, link_radius=0.012, foot_radius=0.01,
    coxa_limit=(-81 * _DEG, 81 * _DEG), femur_limit=(-105 * _DEG, 99 * _DEG), tibia_limit=(-145 * _DEG, 25.5 * _DEG),
    servo_torque=1.5, servo_speed=59 * 2 * math.pi / 60, servo_kp=15.0, servo_kv=0.3, armature=0.002,
    stride_length=0.10, lift_height=0.035, stance_width=0.26, hip_height=0.12,
    # the stumbling correction's lift in leg space: the seed robot's 0.0364 (its slide's top) lifts this foot
    # 32 mm; 0.075 was the best of 0.07-0.09 at a 72 mm step over training start phases 1-12 (docs/three-joint.md)
    controller_gains=(("stumble_lift", 0.075),),
    # the ripple preset (the seed robot's: 1.41 Hz, its lift window) leaves this body on four or five feet,
    # never three: by the support pattern a "mixed" gait, not a ripple.  A faster ripple whose foot lifts
    # earlier and steeper is one by the support pattern and the phase table both, with the cpg and with the
    # hybrid; chosen on training start phases 1, 5 and 9 by scripts/tune_body_gait.py --controllers
    # cpg,hybrid (its best, rounded), then checked on 1-12 (docs/three-joint.md)
    gait_values=(("ripple", (("thresh", 1.26), ("freq", 2.45), ("hip_scale", 0.36), ("hip_offset", 0.75),
                             ("foot_scale", 0.1), ("foot_offset", -0.1))),))

#: The three-joint bodies by name (core.body.BODIES names them too).
GEOMETRIES: dict[str, ThreeJointGeometry] = {"phantomx": PHANTOMX}


@dataclass(frozen=True)
class Stance:
    """How leg space maps to the feet: the options of a three-joint body."""

    stride_length: float
    lift_height: float
    stance_width: float
    hip_height: float
    hip_range: float      # the leg-space swing's range +- [rad]
    foot_range: float     # the leg-space lift's range +- [m] (the gait's: lift_height spans it)


class LegKinematics:
    """The legs' inverse kinematics (C, hx_ik.h) for one body and stance:
    leg-space targets (swing angle, lift per leg) -> joint targets, the
    measured leg-space of joint angles, and the stage for the C loop."""

    def __init__(self, geometry: ThreeJointGeometry, stance: Stance, legs, sides, check: bool = True):
        self.geometry, self.stance = geometry, stance
        self.legs, self.n = tuple(legs), len(legs)
        g, s = geometry, stance
        arr = (native.LegIK * self.n)()
        positions = max(1, self.n // 2)
        self.leg_geometry = tuple(g.leg(i, i % positions) for i in range(self.n))
        for i, lg in enumerate(self.leg_geometry):
            lateral = s.stance_width - lg.stance_inset - lg.coxa_y
            if lateral <= 0:
                raise HexcpgError(f"stance_width ({s.stance_width:g} m) must reach past leg {self.legs[i]}'s coxa "
                                  f"({lg.coxa_y:g} m from the midline)")
            leg = arr[i]
            leg.coxa_length, leg.femur_length, leg.tibia_length = lg.coxa_length, lg.femur_length, lg.tibia_length
            leg.stance_width = lateral
            leg.body_height = s.hip_height - g.foot_radius
            leg.stride_gain = s.stride_length / (2.0 * s.hip_range)
            leg.lift_gain = s.lift_height / (2.0 * s.foot_range)
            leg.foot_lo = -s.foot_range
            leg.mount, leg.x0, leg.femur_z = lg.mount, lg.stance_x, lg.femur_z
            for j, (lo, hi) in enumerate(lg.limits):
                leg.lo[j], leg.hi[j] = lo, hi
                leg.offset[j] = lg.offset[j]
        self._fk = {name: np.array([getattr(lg, name) for lg in self.leg_geometry])
                    for name in ("mount", "stance_x", "coxa_length", "femur_length", "tibia_length", "femur_z")}
        self._offset = np.array([lg.offset for lg in self.leg_geometry])
        self.legs_c = arr
        self._prev = np.zeros(3 * self.n)
        #: the legs' swing and lift measured from the joints' pose, every physics step (the sensors that
        #: read a leg's hip or foot read here)
        self.measured = np.zeros(2 * self.n)
        self.stage_c = native.IKStage(self.n, C.cast(arr, C.POINTER(native.LegIK)), g.servo_speed, None,
                                      native.dptr(self._prev), 1, None, None, native.dptr(self.measured))
        if check:
            self.check_reach()

    # -- checks -----------------------------------------------------------
    def check_reach(self) -> None:
        """Refuse a stance whose gait's targets leave a leg's workspace or its joints' limits (named)."""
        s = self.stance
        for f in (-s.foot_range, s.foot_range):
            problem = self._problem(f)
            if problem:
                raise HexcpgError(problem + "; change stride_length, lift_height, stance_width or hip_height")

    def _problem(self, f: float) -> str | None:
        """What is wrong with the leg-space lift ``f`` over the whole swing (None: every leg reaches it)."""
        s = self.stance
        for theta in (-s.hip_range, 0.0, s.hip_range):
            q, out = self.solve(np.full(self.n, theta), np.full(self.n, f))
            for i in range(self.n):
                lg = self.leg_geometry[i]
                tip = tuple(round(v, 3) for v in self.tip(theta, f, i))
                if out[i]:
                    return (f"leg {self.legs[i]}: the foot target {tip} m (coxa frame) is out of reach (femur + "
                            f"tibia reach {abs(lg.femur_length - lg.tibia_length):.3f} to "
                            f"{lg.femur_length + lg.tibia_length:.3f} m from the femur joint)")
                for j, (lo, hi) in enumerate(lg.limits):
                    if not lo - 1e-9 <= q[i, j] <= hi + 1e-9:
                        return (f"leg {self.legs[i]}: reaching {tip} m needs {JOINTS[j]} at "
                                f"{math.degrees(q[i, j]):.1f} deg, outside its limits {math.degrees(lo):.1f} to "
                                f"{math.degrees(hi):.1f} deg")
        return None

    @property
    def reflex_foot(self) -> tuple[float, float]:
        """How far the reflexes may take the leg-space lift: as far as every leg reaches over its whole swing,
        up to half a lift_height below the stance (a search) and three lift_heights above it (a stumble's
        lift); the gait itself spans -foot_range .. +foot_range, one lift_height.  Found by bisection (to 0.1 mm
        of leg space)."""
        if getattr(self, "_reflex_foot", None) is None:
            s = self.stance
            lo = self._furthest(-s.foot_range, -2.0 * s.foot_range)
            hi = self._furthest(s.foot_range, 5.0 * s.foot_range)
            self._reflex_foot = (lo, hi)
        return self._reflex_foot

    def _furthest(self, ok: float, want: float) -> float:
        """The furthest lift from ``ok`` (reachable) towards ``want`` that every leg still reaches."""
        if self._problem(want) is None:
            return want
        bad = want
        while abs(bad - ok) > 1e-4:
            mid = 0.5 * (ok + bad)
            ok, bad = (mid, bad) if self._problem(mid) is None else (ok, mid)
        return ok

    def tip(self, theta: float, f: float, i: int) -> tuple[float, float, float]:
        """Leg i's tip for a leg-space target, in its side's frame (x forward, y outward, z up from the coxa)."""
        leg = self.legs_c[i]
        return (leg.x0 + leg.stride_gain * theta, leg.stance_width, -leg.body_height + leg.lift_gain * (f - leg.foot_lo))

    # -- kinematics ---------------------------------------------------------
    def solve(self, theta: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles (n, 3) for one leg-space target per leg, and which legs were out of reach."""
        q = np.zeros((self.n, 3))
        out = np.zeros(self.n, dtype=bool)
        tip, qi = np.zeros(3), np.zeros(3)
        for i in range(self.n):
            tip[:] = self.tip(float(theta[i]), float(f[i]), i)
            out[i] = bool(native.ik_solve(C.byref(self.legs_c[i]), native.dptr(tip), native.dptr(qi)))
            q[i] = qi
        return q, out

    def joint_targets(self, leg_ctrl: np.ndarray, dt: float, reset: bool = True) -> np.ndarray:
        """(T, 2n) leg-space targets, one per physics step dt apart -> (T, 3n) joint targets as the C
        stage makes them (limits, servo speed)."""
        leg_ctrl = np.ascontiguousarray(leg_ctrl, dtype=float).reshape(-1, 2 * self.n)
        out = np.zeros((len(leg_ctrl), 3 * self.n))
        if reset:
            self.stage_c.first = 1
        native.ik_map(C.byref(self.stage_c), len(leg_ctrl), native.dptr(leg_ctrl), dt, native.dptr(out))
        return out

    def leg_space(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles (..., 3n: coxa, femur, tibia blocks) -> the measured swing angle and lift (..., n):
        the inverse of the leg-space-to-tip map applied to the tip (forward kinematics)."""
        n, k = self.n, self._fk
        q = np.asarray(q, dtype=float)
        coxa, femur, tibia = (q[..., j * n:(j + 1) * n] + self._offset[:, j] for j in range(3))
        r = k["coxa_length"] + k["femur_length"] * np.cos(femur) + k["tibia_length"] * np.cos(femur + tibia)
        z = k["femur_z"] + k["femur_length"] * np.sin(femur) + k["tibia_length"] * np.sin(femur + tibia)
        x = r * np.sin(coxa + k["mount"])
        gain = np.array([leg.stride_gain for leg in self.legs_c])
        lift_gain = np.array([leg.lift_gain for leg in self.legs_c])
        height = np.array([leg.body_height for leg in self.legs_c])
        return (x - k["stance_x"]) / gain, -self.stance.foot_range + (z + height) / lift_gain

    def stage(self, out_ctrl: np.ndarray, qpos: np.ndarray, joint_qpos: np.ndarray) -> "native.IKStage":
        """The C stages' data (hx_ik_stage): the inverse kinematics writes the joint targets into
        ``out_ctrl`` (the physics' controls), the leg sense reads the joints from ``qpos`` at
        ``joint_qpos`` (each actuator's joint column, in the actuators' order) into ``measured``."""
        self._q_adr = np.ascontiguousarray(joint_qpos, dtype=np.intc)
        self.stage_c.out = native.dptr(out_ctrl)
        self.stage_c.qpos = native.dptr(qpos)
        self.stage_c.q_adr = native.iptr(self._q_adr)
        self.stage_c.first = 1
        return self.stage_c


def add_three_joint_robot(spec, robot, geometry: ThreeJointGeometry, spawn_z: float, contact: dict) -> None:
    """The robot on ``spec``: a torso box, three hinged links per leg, the
    tip site and the sensors the seed's robot has (so every layer above
    reads it by the same names)."""
    g = geometry
    body = spec.worldbody.add_body(name="torso", pos=[0, 0, spawn_z])
    body.add_freejoint(name="root")
    lx, wy, hz = g.torso_size
    # the plates' mass spread over the box and the middle bulge by volume
    v_main, v_mid = lx * wy * hz, 0.06 * g.middle_width * hz
    rho = g.torso_mass / (v_main + v_mid)
    body.add_geom(name="torso", type=G.mjGEOM_BOX, size=[lx / 2, wy / 2, hz / 2], density=rho,
                  rgba=[0.15, 0.15, 0.17, 1], **contact)
    body.add_geom(name="torso_middle", type=G.mjGEOM_BOX, size=[0.03, g.middle_width / 2, hz / 2], density=rho,
                  rgba=[0.15, 0.15, 0.17, 1], **contact)
    body.add_site(name="torso_touch", type=G.mjGEOM_BOX, size=[lx / 2 + 0.002, g.middle_width / 2 + 0.002,
                                                              hz / 2 + 0.002], rgba=[0, 0, 0, 0])
    body.add_site(name="pen", pos=[0, 0, 0], size=[0.005, 0.005, 0.005], rgba=[1, 0, 0, 1])
    body.add_camera(name="track", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM, pos=[-0.6, -0.75, 0.45],
                    xyaxes=[0.77, -0.63, 0, 0.3, 0.37, 0.88])
    body_spec = robot.body_spec
    r = g.link_radius
    for i, leg_spec in enumerate(body_spec.legs):
        leg, side = leg_spec.name, float(leg_spec.side)
        p = leg_spec.position
        mount = g.coxa_mount[p]
        # the coxa's zero direction, outward and turned forward by its mount angle
        ux, uy = math.sin(mount), side * math.cos(mount)
        coxa = body.add_body(name=f"leg_{leg}", pos=[g.coxa_x[p], side * g.coxa_y[p], 0])
        coxa.add_joint(name=f"hip_{leg}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, -side],
                       range=list(g.coxa_limit), limited=mujoco.mjtLimited.mjLIMITED_TRUE, armature=g.armature,
                       damping=0.01)
        coxa.add_geom(name=f"coxa_{leg}", type=G.mjGEOM_CAPSULE, size=[r, 0, 0],
                      fromto=[0, 0, 0, ux * g.coxa_length, uy * g.coxa_length, 0], mass=g.coxa_mass,
                      contype=0, conaffinity=0, rgba=[0.25, 0.25, 0.28, 1])
        # the femur and tibia hinges turn about the horizontal normal of the leg's plane: positive lifts
        axis = _lift_axis(ux, uy)
        thigh = coxa.add_body(name=f"thigh_{leg}", pos=[ux * g.coxa_length, uy * g.coxa_length, 0])
        thigh.add_joint(name=f"femur_{leg}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis,
                        range=list(g.femur_limit), limited=mujoco.mjtLimited.mjLIMITED_TRUE, armature=g.armature,
                        damping=0.01)
        thigh.add_geom(name=f"femur_{leg}", type=G.mjGEOM_CAPSULE, size=[r, 0, 0],
                       fromto=[0, 0, 0, ux * g.femur_length, uy * g.femur_length, 0], mass=g.femur_mass,
                       contype=0, conaffinity=0, rgba=[0.8, 0.6, 0.2, 1])
        shank = thigh.add_body(name=f"foot_{leg}", pos=[ux * g.femur_length, uy * g.femur_length, 0])
        shank.add_joint(name=f"tibia_{leg}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis,
                        range=list(g.tibia_limit), limited=mujoco.mjtLimited.mjLIMITED_TRUE, armature=g.armature,
                        damping=0.01)
        tl = g.tibia_length
        shank.add_geom(name=f"tibia_{leg}", type=G.mjGEOM_CAPSULE, size=[0.8 * r, 0, 0],
                       fromto=[0, 0, 0, ux * (tl - g.foot_radius), uy * (tl - g.foot_radius), 0], mass=g.tibia_mass,
                       rgba=[0.85, 0.85, 0.85, 1], **contact)
        shank.add_geom(name=f"toe_{leg}", type=G.mjGEOM_SPHERE, size=[g.foot_radius, 0, 0],
                       pos=[ux * tl, uy * tl, 0], mass=0.005, rgba=[0.1, 0.1, 0.1, 1], **contact)
        shank.add_site(name=f"tip_{leg}", type=G.mjGEOM_SPHERE, size=[g.foot_radius * 1.3, 0, 0],
                       pos=[ux * tl, uy * tl, 0], rgba=[0, 0, 0, 0])
        # the shin: the tibia short of the toe; a contact here is a stumble
        mid = 0.5 * (tl - 2.3 * g.foot_radius)
        shank.add_site(name=f"shin_{leg}", type=G.mjGEOM_CAPSULE, size=[1.5 * r, mid, 0],
                       fromto=[0, 0, 0, ux * 2 * mid, uy * 2 * mid, 0], rgba=[0, 0, 0, 0])
    legs = body_spec.leg_names
    for kind, (lo, hi) in zip(JOINTS, g.limits):
        for leg in legs:
            position_servo(spec, f"{kind}_{leg}", g.servo_kp, g.servo_kv, lo, hi, g.servo_torque)
    add_leg_sensors(spec, legs, JOINTS)


def _lift_axis(ux: float, uy: float) -> list[float]:
    """The hinge axis along which a positive turn lifts a link pointing along (ux, uy, 0): u x z."""
    return [uy, -ux, 0.0]
