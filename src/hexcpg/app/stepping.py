"""The step API: a walk advanced one control period at a time, its state
read by name, descending commands sent between steps.

    sim = hexcpg.Simulation({"gait": "tripod"}, control_period=0.05)
    state = sim.reset(seed=3)
    for _ in range(100):
        state = sim.step({"turn": 0.3})        # or sim.step(joints=targets)
    sim.write("runs/stepped")                   # the run folder hexcpg walk writes

A step runs the closed loop (`hexcpg.sim.closed_loop.ClosedLoopRun`, the
``closed`` backend of ``hexcpg walk``) for one control period; a command is
applied between samples exactly as a schedule's keyframe is, so replaying a
schedule through ``step`` gives the schedule's walk bit for bit.
"""
from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..circuit import BUILT_IN
from ..core import native
from ..core.errors import HexcpgError
from ..core.options import validate_fields
from ..sim.closed_loop import ClosedLoopRun, check_targets
from ..sim.config import WalkConfig, body_gait_values, load_config_file, resolve
from ..sim.physics import actuated_qpos, joint_qpos_index, leg_space_reader, model_legs, sensor_slices
from ..sim.schedule import CommandUpdater, resolve_schedule, start_values
from ..sim.walk import SimResult, make_schedule, make_simulation
from .run_folder import check_out, write_run
from .runs import WalkResult, analysed
from .state import State, StateLayout, body_reader, ground_is_level

__all__ = ["Simulation", "State"]


def _config_of(config, options: dict) -> WalkConfig:
    if isinstance(config, WalkConfig):
        if options:
            raise HexcpgError("give a WalkConfig or options, not both")
        return config
    if config is None:
        return resolve(**options)
    if isinstance(config, (str, Path)):
        return resolve(**{**load_config_file(config), **options})
    if isinstance(config, Mapping):
        return resolve(**{**config, **options})
    raise HexcpgError(f"config must be a WalkConfig, a mapping of options or a TOML file, got {type(config).__name__}")


class Simulation:
    """A walk advanced step by step.  ``config``: a `WalkConfig`, a mapping
    of walk options (those of ``hexcpg walk``), a TOML config file or None,
    with further ``options`` on top; ``control_period`` [s]: how far one
    ``step`` advances (a whole number of trajectory samples; default one
    sample, 1/sample_rate)."""

    def __init__(self, config=None, /, *, control_period: float | None = None, **options):
        self.config = _config_of(config, options)
        period = 1.0 / self.config.run.sample_rate
        control_period = period if control_period is None else control_period
        if not (isinstance(control_period, (int, float)) and math.isfinite(control_period) and control_period > 0):
            raise HexcpgError(f"control_period must be a positive number of seconds, got {control_period!r}")
        samples = control_period / period
        if abs(samples - round(samples)) > 1e-6 or round(samples) < 1:
            raise HexcpgError(f"control_period must be a whole number of trajectory samples ({period:g} s at "
                              f"sample_rate {self.config.run.sample_rate:g} Hz), got {control_period:g} s")
        self.samples_per_step = int(round(samples))
        self.control_period = self.samples_per_step * period
        self._run: ClosedLoopRun | None = None

    # -- the walk -------------------------------------------------------
    def reset(self, seed: int | None = None) -> State:
        """Start again at t = 0; ``seed`` the start-phase perturbation (None:
        the config's run.seed; 0: none)."""
        cfg = self.config
        if seed is not None:
            cfg = resolve_run(cfg, seed=int(seed))
            self.config = cfg
        self._t_wall = time.perf_counter()
        self.sim, self.circuit = make_simulation(cfg)
        self._run = ClosedLoopRun(self.sim, int(round(cfg.run.duration * cfg.run.sample_rate)) + 1)
        self._schedule = make_schedule(cfg)
        self._commands: CommandUpdater | None = None
        self._joints_since: float | None = None
        model = self.sim.model
        sl = sensor_slices(model)
        c = getattr(self.sim.controller, "circuit", None)
        has_circuit = self._run.loop.stepper is not None and c is not None
        names = tuple(c.state_names) if has_circuit else ()
        self._layout = StateLayout(model_legs(model), leg_space_reader(model, self._run.kinematics), actuated_qpos(model),
                               sl["vel"], sl["touch"], sl["tippos"],
                               cfg.robot.tip_radius, cfg.terrain.height_at, names,
                               (names.index(c.spec.oscillator.states[0]), names.index(c.spec.oscillator.states[1]))
                               if has_circuit else None, int(sl["torso_touch"][0]), ground_is_level(cfg.terrain),
                               None if self._run.kinematics is not None else np.concatenate(joint_qpos_index(model)))
        self._start_values = start_values(dict(cfg.circuit), cfg.mapping.as_dict()) if has_circuit else None
        self._reader = body_reader(self._run, self._layout)
        return self.state

    def _running(self) -> ClosedLoopRun:
        if self._run is None:
            raise HexcpgError("call reset() before step() or state")
        return self._run

    def step(self, command: Mapping | None = None, *, joints=None) -> State:
        """Advance one control period.  ``command``: descending commands
        (freq, phase, thresh, turn, osc_shift, the mapping's options, gait,
        transition [s]) in force from now on; ``joints``: targets for every
        actuator (hips [rad] then feet [m]) held for the period instead of
        the controller's."""
        self.advance(command, joints=joints)
        return self.state

    def advance(self, command: Mapping | None = None, *, joints=None) -> None:
        """`step` without making a State: for a caller that reads the walk
        from `data` itself (the Gymnasium environment, every control period)."""
        run = self._running()
        if joints is not None:
            if command:
                raise HexcpgError("give a command or joint targets, not both")
            targets = check_targets(joints, run.model.nu)
            if self._joints_since is None:
                self._joints_since = run.time
            run.advance_joints(self.samples_per_step, targets)
            return
        if self._joints_since is not None:
            raise HexcpgError(f"this walk is driven by joint targets since t = {self._joints_since:g} s; its "
                              "circuit stopped then (reset() to walk with the controller again)")
        if command:
            self._command(run, command if type(command) is dict else dict(command))
        run.advance(self.samples_per_step, self._commands if self._commands is not None else self._schedule)

    def _command(self, run: ClosedLoopRun, command: dict) -> None:
        if self._commands is not None:   # the walk's checks below passed at its first command
            self._commands.command(run.time, command)
            return
        cfg = self.config
        if run.loop.stepper is None:
            raise HexcpgError(f"the {cfg.controller.controller} controller has no circuit for commands to change")
        if self._schedule is not None:
            raise HexcpgError("this walk follows its own schedule (schedule or turn_schedule); commands are for a "
                              "walk without one")
        if cfg.controller.controller != "cpg" or cfg.circuit.kind not in BUILT_IN:
            raise HexcpgError("commands need controller cpg and a built-in circuit (reference, quadrature), as "
                              f"schedules do; this walk has controller {cfg.controller.controller!r}, circuit "
                              f"{cfg.circuit.kind!r}")
        self._commands = CommandUpdater(self._start_values, cfg.circuit.kind, cfg.circuit, cfg.retune, cfg.robot.body_spec,
                                        body_values=lambda g: body_gait_values(g, cfg.robot.body))
        self._commands.command(run.time, command)

    def command_values(self) -> Mapping | None:
        """The descending command values in force (None: no circuit)."""
        run = self._running()
        if run.loop.stepper is None:
            return None
        values = self._commands.values(run.time) if self._commands is not None else self._start_values
        return MappingProxyType(values)   # a read-only view: the walk's own values, not a copy

    # -- reading --------------------------------------------------------
    @property
    def time(self) -> float:
        return self._running().time

    @property
    def model(self):
        """The MuJoCo model (read only)."""
        return self._running().model

    @property
    def data(self):
        """The MuJoCo data of the walk now (read only: writing it changes the walk)."""
        return self._running().data

    @property
    def state(self) -> State:
        run = self._running()
        d = run.data
        y = run.circuit_state()
        return State(run.time, d.qpos.copy(), d.qvel.copy(), d.sensordata.copy(), y, self._centre(run, y),
                     self.command_values(), self._layout)

    def _centre(self, run: ClosedLoopRun, y) -> tuple[float, float] | None:
        if y is None or self._layout.oscillator is None:
            return None
        hopf = run.loop.net.hopf_par
        return float(hopf["cx"][0]), float(hopf["cy"][0])

    @property
    def layout(self) -> StateLayout:
        """Where a State finds its fields in `data` (for a caller that reads them itself, with
        `foot_contact`)."""
        self._running()
        return self._layout

    def read_body(self) -> np.ndarray:
        """The body now, in one C call (hx_read_body), in a buffer the next call overwrites: x, y, z
        [m]; roll, pitch, yaw [rad] (a State's euler); vx, vy, vz [m/s] (world); wx, wy, wz [rad/s]
        (body frame); the oscillator's phase [rad] (nan: no circuit); the body's touch force [N]; then
        per leg its contact (1/0, a State's); then the seed's robot's hips [rad] and feet [m] (a
        three-joint body: zeros, see State.hip)."""
        self._running()
        lay, (reader, out, out_at, _) = self._layout, self._reader
        if lay.flat:
            native.read_body(reader, None, out_at)
        else:   # the ground's height under each tip, asked for first
            tips = self.data.sensordata[lay.tippos].reshape(len(lay.legs), 3)
            ground = np.ascontiguousarray(lay.ground(tips[:, 0], tips[:, 1]), dtype=float)
            native.read_body(reader, ground.ctypes.data, out_at)
        return out

    def trajectory(self):
        """What has been walked since reset(), as a Trajectory."""
        return self._running().trajectory()

    # -- recording ------------------------------------------------------
    def walked_config(self) -> WalkConfig:
        """The configuration that reproduces what was walked: its duration,
        the closed loop, and the commands as a schedule where they form one."""
        run = self._running()
        cfg, t = self.config, run.time
        if t <= 0:
            raise HexcpgError("nothing has been walked yet: step() first")
        settle = cfg.run.settle if cfg.run.settle < t else 0.25 * t
        rc = dataclasses.replace(cfg.run, duration=t, mode="closed", settle=settle)
        frames = cfg.schedule
        if self._commands is not None and self._commands.log:
            raw = self._commands.as_schedule()
            frames = None if raw is None else resolve_schedule(raw, dict(cfg.circuit), cfg.mapping.as_dict(),
                                                               body_values=self._commands.body_values)
        return dataclasses.replace(cfg, run=rc, schedule=frames)

    def result(self) -> WalkResult:
        """What was walked, analysed as ``hexcpg walk`` analyses a walk."""
        run = self._running()
        cfg = self.walked_config()
        targets = getattr(self.sim.controller, "target_phases", self.circuit.targets)
        r = SimResult(run.trajectory(), cfg, run.model, self.circuit, "closed",
                      time.perf_counter() - self._t_wall, targets)
        result = analysed(r)
        if self._commands is not None and self._commands.log and cfg.schedule is None:
            result.summary["warnings"].append("a command cut a transition short: config.toml holds no schedule "
                                              "for the commands; commands.json lists them")
        return result

    def write(self, out: str | Path, *, overwrite: bool = False, progress: bool = False) -> WalkResult:
        """Write the run folder of what was walked (the files of ``hexcpg
        walk``; with commands, also commands.json)."""
        out = check_out(Path(out), overwrite)
        result = self.result()
        extra = {"commands.json": {"commands": self._commands.log}} if self._commands and self._commands.log else None
        write_run(result, out, progress=progress, overwrite=overwrite, extra_json=extra)
        result.folder = out
        return result


def resolve_run(cfg: WalkConfig, **run_values) -> WalkConfig:
    """``cfg`` with run options changed (checked as the option declares)."""
    rc = dataclasses.replace(cfg.run, **run_values)
    validate_fields(rc, "run")
    return dataclasses.replace(cfg, run=rc)
