"""The closed loop: controller and physics advanced together, one sample at
a time, in the C co-simulation loop (no Python per physics step).

`ClosedLoopRun` is the loop as an object that can be advanced and read at
any time: `ClosedLoop` (the ``closed`` backend of a CoSimulation) advances it
to the end in one call, the step API (`hexcpg.Simulation`) one control
period per ``step``; both run the same code, so their trajectories are
bit-identical.  Between samples a schedule (or a step's command) may change
the circuit and mapping, exactly as ``ctl.apply`` does for a schedule.
"""
from __future__ import annotations

import ctypes as C

import numpy as np

from ..control.cpg import circuit_failed
from ..core import native
from ..core.errors import DivergenceError, HexcpgError
from ..core.progress import bar_disabled
from ..core.trajectory import Trajectory
from ..core.lazy import lazy_import
from .physics import actuated_qpos, initial_data, mj_step_pointer, report_warnings, sensor_pointers, take_instability_time

mujoco = lazy_import("mujoco")


def progress_bar(total: float, enabled: bool):
    from tqdm import tqdm
    return tqdm(total=round(total, 3), unit="sim s", disable=bar_disabled(enabled), leave=False,
                bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]")


def diverged(when: float, dt: float) -> DivergenceError:
    return DivergenceError(f"the physics diverged at t = {when:.3f} s (MuJoCo's accelerations became unstable and "
                           f"it reset the state); lower timestep (now {dt:g} s)", when)


class ClosedLoopRun:
    """One walk in the closed loop, from t = 0, recorded every sample.

    ``sim`` is a `hexcpg.sim.simulation.CoSimulation`; ``capacity`` the
    samples to make room for (more are added when the walk goes on)."""

    def __init__(self, sim, capacity: int = 1, progress: bool = False):
        model, dt = sim.model, sim.dt
        self.sim, self.model, self.dt = sim, model, dt
        self.every = int(round(1.0 / (sim.sample_rate * dt)))
        ctl = self.controller = sim.controller
        y0 = ctl.warm_start(sim.warmup, sim.seed)
        ctrl0 = ctl.first_targets(y0, dt)
        kin = self.kinematics = getattr(sim, "kinematics", None)
        d = self.data = initial_data(model, ctrl0 if kin is None else kin.joint_targets(ctrl0[None], dt)[0])
        measured = None if kin is None else kin.measured
        self.loop = ctl.closed_loop(y0, lambda names: sensor_pointers(model, d, names, measured))
        # the controller's targets: the physics' controls, or for a three-joint body what the inverse
        # kinematics (the loop's last stage) turns into them; its first stage measures the legs' swing
        # and lift from the joints, for the sensors that read them
        self.targets = d.ctrl if kin is None else ctrl0.astype(float).copy()
        if kin is not None:
            ik = kin.stage(d.ctrl, d.qpos, actuated_qpos(model))
            ik_ptr = C.cast(C.pointer(ik), C.c_void_p)
            self.loop.stages.insert(0, native.Stage(native.STAGE_LEG_SENSE, ik_ptr))
            self.loop.add(native.STAGE_IK, ik_ptr, keep=[ik, kin])
        capacity = max(int(capacity), 2)
        self.qpos = np.zeros((capacity, model.nq))
        self.qvel = np.zeros((capacity, model.nv))
        self.sens = np.zeros((capacity, model.nsensordata))
        self.ctrl = np.zeros((capacity, ctl.n_controls))
        self.work_s = np.zeros(capacity)
        self.qpos[0], self.qvel[0], self.sens[0], self.ctrl[0] = d.qpos, d.qvel, d.sensordata, ctrl0
        self.n = 1                      # samples recorded (the first is t = 0)
        self.work, self.t_fail = C.c_double(0.0), C.c_double(0.0)
        self.stages = self.loop.stage_array()
        self.args = (self.stages, len(self.stages), C.c_void_p(mj_step_pointer()), C.c_void_p(model._address),
                     C.c_void_p(d._address), native.dptr(self.targets), native.dptr(d.actuator_force),
                     native.dptr(d.actuator_velocity), model.nu, native.dptr(d.qpos), model.nq)
        self.seen: dict[str, int] = {}
        self.warnings: list[dict] = []
        self.per_update = max(1, int(round(1.0 / (dt * self.every))))
        self._addresses()
        n_states = getattr(getattr(ctl, "circuit", None), "n_states", 0)
        st = self.loop.stepper   # the solver's state vector stays where it is for the stepper's life
        self._y = (np.ctypeslib.as_array(native.stepper_state(st.ptr), (n_states,)) if st is not None and n_states
                   else None)
        self.bar = progress_bar(0.0, progress) if progress else None
        take_instability_time()  # forget an earlier run's

    @property
    def time(self) -> float:
        """Simulated time of the latest sample [s]."""
        return (self.n - 1) * self.every * self.dt

    def _room(self, extra: int) -> None:
        need = self.n + extra
        if need <= len(self.qpos):
            return
        size = max(need, 2 * len(self.qpos))
        for name in ("qpos", "qvel", "sens", "ctrl", "work_s"):
            old = getattr(self, name)
            new = np.zeros((size, *old.shape[1:]))
            new[:self.n] = old[:self.n]
            setattr(self, name, new)
        self._addresses()

    def _check_reset(self, k0: int) -> None:
        d, dt, every = self.data, self.dt, self.every
        if abs(d.time - (k0 + every) * dt) >= 0.5 * dt:  # MuJoCo reset the state within this chunk
            when = take_instability_time()  # its message names the step
            ok = when is not None and k0 * dt - 0.5 * dt <= when <= (k0 + every) * dt + 0.5 * dt
            raise diverged(when if ok else k0 * dt, dt)

    def advance(self, samples: int, schedule=None) -> None:
        """Advance ``samples`` samples; ``schedule`` (t, network, targets ->
        changed) may change the controller before each of them.  While it
        has nothing to change (none, or its ``idle(t)`` says so) the samples
        are run and recorded in C, up to a simulated second per call."""
        self._room(samples)
        dt, every, per_update = self.dt, self.every, self.per_update
        idle = None if schedule is None else getattr(schedule, "idle", None)
        one = None   # what stepping one sample at a time needs, made at the first such sample
        j, end = self.n, self.n + samples
        while j < end:
            k0 = (j - 1) * every
            t = k0 * dt
            applied = idle is not None and not idle(t)
            if applied:  # take what changed now; then, settled, this sample can join the run recorded in C
                self.controller.apply(schedule, t, self.loop.stepper, self.loop.net)
            if schedule is None or (idle is not None and (not applied or idle(t))):
                m = min(end - j, per_update - (j - 1) % per_update)   # up to the next whole second
                self._recorded(j, m, k0)
                j += m
                continue
            if one is None:
                one = self._one_sample()
            one(j, k0, None if applied else schedule)
            j += 1
        self.n = end

    def _one_sample(self):
        """A function (j, k0, schedule) that applies ``schedule`` (None: nothing), steps sample j from
        step k0 and records it; its Python (about 5 us a sample) is part of a scheduled walk's cost, so
        what it reads is looked up once."""
        d, dt, every, per_update, bar = self.data, self.dt, self.every, self.per_update, self.bar
        ctl, loop, args = self.controller, self.loop, self.args
        qpos, qvel, sens, ctrl, work_s = self.qpos, self.qvel, self.sens, self.ctrl, self.work_s
        work, t_fail = self.work, self.t_fail
        out = (C.byref(work), C.byref(t_fail))
        views = (d.qpos, d.qvel, d.sensordata, self.targets)   # views of the buffers: they follow every step
        step = native.closed_loop_stages

        def one(j: int, k0: int, schedule) -> None:
            if schedule is not None:
                ctl.apply(schedule, k0 * dt, loop.stepper, loop.net)
            rc = step(*args, k0 * dt, dt, every, *out)
            if rc == native.ERR_NONFINITE and not np.all(np.isfinite(d.qpos)):
                raise diverged(t_fail.value, dt)
            if rc != 0:
                raise circuit_failed(rc, t_fail.value)
            if abs(d.time - (k0 + every) * dt) >= 0.5 * dt:
                self._check_reset(k0)
            qpos[j], qvel[j], sens[j], ctrl[j] = views
            work_s[j] = work.value
            if j % per_update == 0:  # once per simulated second: cheap
                self._second(j, bar)
        return one

    def _second(self, j: int, bar) -> None:
        report_warnings(self.data, self.seen, j * self.every * self.dt, self.warnings)
        if bar is not None:
            bar.update(round(self.per_update * self.every * self.dt, 3))

    def _recorded(self, j: int, m: int, k0: int) -> None:
        """Samples j .. j + m - 1 in one C call (hx_closed_loop_recorded, its arguments kept in a
        hx_recorder: converting them on every call would cost more than the call)."""
        d, dt, every = self.data, self.dt, self.every
        rc = native.recorder_run(self._recorder_at, k0 * dt, j, m)
        if rc == native.ERR_NONFINITE and not np.all(np.isfinite(d.qpos)):
            raise diverged(self.t_fail.value, dt)
        if rc != 0:
            raise circuit_failed(rc, self.t_fail.value)
        k_end = k0 + m * every
        if abs(d.time - k_end * dt) >= 0.5 * dt:  # MuJoCo reset the state within these samples
            when = take_instability_time()
            raise diverged(when if when is not None and k0 * dt - 0.5 * dt <= when <= k_end * dt + 0.5 * dt
                           else k0 * dt, dt)
        if (j + m - 1) // self.per_update > (j - 1) // self.per_update:
            self._second(j + m - 1, self.bar)

    def _addresses(self) -> None:
        """The recorder: what it reads and steps, and where it writes (the recording arrays, made again
        when the walk outgrows them)."""
        d, model, a = self.data, self.model, self.args
        self._recorder = native.Recorder(
            self.stages, a[1], a[2], a[3], a[4], a[5], len(self.targets), a[6], a[7], a[8], a[9], a[10],
            native.dptr(d.qvel), model.nv, native.dptr(d.sensordata), model.nsensordata, self.dt, self.every,
            C.pointer(self.work), C.pointer(self.t_fail), *(native.dptr(x) for x in (self.qpos, self.qvel, self.sens,
                                                                                   self.ctrl, self.work_s)), 0)
        self._recorder_at = C.addressof(self._recorder)

    def advance_joints(self, samples: int, targets: np.ndarray) -> None:
        """Advance ``samples`` samples with the joints' targets held at
        ``targets`` (the controller does not run meanwhile)."""
        self._room(samples)
        model, d, dt, every = self.model, self.data, self.dt, self.every
        targets = np.asarray(targets, dtype=float)
        # what is recorded as the controls' targets: for a three-joint body, the swing and lift the joint
        # targets would make (their forward kinematics)
        recorded = targets if self.kinematics is None else np.concatenate(self.kinematics.leg_space(targets))
        for j in range(self.n, self.n + samples):
            k0 = (j - 1) * every
            for _ in range(every):
                d.ctrl[:] = targets
                mujoco.mj_step(model, d)
                # work as the C loop counts it: |force x velocity| of every actuator over the step
                self.work.value += float(np.abs(d.actuator_force * d.actuator_velocity).sum()) * dt
            if not np.all(np.isfinite(d.qpos)):
                raise diverged((k0 + every) * dt, dt)
            self._check_reset(k0)
            self.qpos[j], self.qvel[j], self.sens[j], self.ctrl[j] = d.qpos, d.qvel, d.sensordata, recorded
            self.work_s[j] = self.work.value
            if j % self.per_update == 0:
                report_warnings(d, self.seen, (k0 + every) * dt, self.warnings)
        self.n += samples

    def trajectory(self) -> Trajectory:
        """What has been walked so far, as a Trajectory."""
        n = self.n
        report_warnings(self.data, self.seen, self.time, self.warnings)
        if self.bar is not None:
            self.bar.close()
        # controls are recorded as applied during the step that ends at each sample
        t = np.arange(n) * self.every * self.dt
        traj = self.sim.record(t, self.qpos[:n], self.qvel[:n], self.sens[:n], self.work_s[:n], self.ctrl[:n])
        traj.meta["mujoco_warnings"] = list(self.warnings)
        if self.loop.stats() is not None:
            traj.meta["circuit_solver"] = self.loop.stats()
        reflexes = getattr(self.controller, "reflexes", None)
        if reflexes is not None:
            traj.meta["reflexes"] = reflexes.counts()
        return traj

    def circuit_state(self) -> np.ndarray | None:
        """The circuit's state now (None for a controller without one)."""
        return None if self._y is None else self._y.copy()

    def circuit_view(self) -> np.ndarray | None:
        """The circuit's state as the solver holds it (a view: it follows the walk; do not write it)."""
        return self._y


class ClosedLoop:
    """The ``closed`` backend: a ClosedLoopRun advanced to the end."""

    name = "closed"

    def run(self, sim, duration: float, schedule, progress: bool) -> Trajectory:
        n_steps, every = sim.samples(duration)
        n_samples = n_steps // every + 1
        run = ClosedLoopRun(sim, n_samples, progress)
        if run.bar is not None:
            run.bar.total = round(n_steps * sim.dt, 3)
        run.advance(n_samples - 1, schedule)
        return run.trajectory()


def check_targets(targets, n: int) -> np.ndarray:
    """Joint targets given by a caller: n finite numbers, refused in one line."""
    try:
        a = np.asarray(targets, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise HexcpgError(f"joint targets must be {n} numbers, got {type(targets).__name__}") from None
    if a.size != n:
        raise HexcpgError(f"joint targets must be {n} numbers (one per actuator), got {a.size}")
    if not np.all(np.isfinite(a)):
        raise HexcpgError("joint targets must be finite numbers")
    return a
