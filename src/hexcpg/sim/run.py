"""The two run modes.

closed: the circuit advances with the physics, tick by tick (the C core's
        RKF45 between ticks, its step size kept across them).
open:   the circuit's targets for every physics step are computed first,
        then mujoco.rollout runs the physics in bulk.
Both record the same samples, so their trajectories agree to within the
circuit solver's tolerance (amplified by contact events).
"""
from __future__ import annotations

import ctypes as C
import math

import mujoco
import numpy as np
from mujoco import rollout

from .. import _core
from ..circuit.network import Circuit
from ..control.mapping import Controller
from ..errors import DivergenceError
from .physics import initial_data, mj_step_pointer, sensor_slices
from .record import make_trajectory
from .trajectory import Trajectory


def _circuit_failed(rc: int, when: float):
    raise DivergenceError(f"the circuit integration failed at t = {when:.4g} s: {_core.STATUS_MESSAGES[rc]}", when)


def _bar(total: float, enabled: bool):
    from tqdm import tqdm
    return tqdm(total=round(total, 3), unit="sim s", disable=not enabled, leave=False,
                bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]")


def _work_from(sensordata, sl, dt):
    power = np.abs(sensordata[:, sl["frc"]] * sensordata[:, sl["vel"]]).sum(axis=1)
    return np.cumsum(power) * dt


def _check_physics(model, time_col, qpos, t_expected):
    bad = ~np.all(np.isfinite(qpos), axis=1) | (np.abs(time_col - t_expected) > 0.5 * model.opt.timestep)
    if np.any(bad):
        k = int(np.argmax(bad))
        when = float(t_expected[max(k - 1, 0)])
        raise DivergenceError(
            f"the physics diverged at t = {when:.3f} s (MuJoCo's accelerations became unstable and it reset "
            f"the state); lower timestep (now {model.opt.timestep:g} s)", when)


def circuit_and_controls(circuit: Circuit, controller: Controller, y0: np.ndarray, n_steps: int, dt: float,
                         every: int, rtol: float, atol: float, updater=None) -> np.ndarray:
    """Controls for every physics tick k*dt, k = 0..n_steps.  With an updater
    (a schedule) the circuit and mapping change every ``every`` ticks, exactly
    as the closed loop does between its chunks: the values for ticks
    k0..k0+every-1 are set while the circuit stands at tick k0-1."""
    controller.reset()
    if updater is None:
        Y = circuit.integrate(n_steps * dt, rtol=rtol, atol=atol, sample_rate=1.0 / dt, y0=y0).y.T
        return controller.map(Y, dt)
    st = _Stepper(circuit, y0, rtol, atol)
    ctrl = np.zeros((n_steps + 1, 12))
    for k0 in range(0, n_steps + 1, every):
        if updater(k0 * dt, st.net, controller):
            _core.stepper_params_changed(st.ptr)
        k1 = min(k0 + every, n_steps + 1)
        Y = np.zeros((k1 - k0, circuit.n_states))
        ks = np.arange(max(k0, 1), k1)
        if k0 == 0:
            Y[0] = y0
        if ks.size:
            t_out = ks * dt
            out = np.zeros((len(t_out), circuit.n_states))
            rc = _core.stepper_advance(st.ptr, t_out[-1], _core.dptr(t_out), len(t_out), _core.dptr(out))
            if rc != 0:
                _circuit_failed(rc, st.stats()[1])
            Y[ks - k0] = out
        ctrl[k0:k1] = controller.map(Y, dt)
    return ctrl


def run_open_loop(model: mujoco.MjModel, circuit: Circuit, controller: Controller, y_start: np.ndarray,
                  duration: float, sample_rate: float, rtol: float, atol: float,
                  progress: bool = False, ground=None, updater=None) -> Trajectory:
    dt = model.opt.timestep
    n_steps = int(round(duration / dt))
    every = int(round(1.0 / (sample_rate * dt)))
    ctrl = circuit_and_controls(circuit, controller, y_start, n_steps, dt, every, rtol, atol, updater)

    d = initial_data(model, ctrl[0])
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state0 = np.zeros(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, d, state0, spec)
    sl = sensor_slices(model)
    states, sens = [], []
    chunk = max(every, int(round(1.0 / dt)))    # one simulated second per call, for the progress bar
    bar = _bar(n_steps * dt, progress)
    data = [mujoco.MjData(model)]
    warm = d.qacc_warmstart.copy()
    k = 0
    while k < n_steps:
        m = min(chunk, n_steps - k)
        # chunks continue exactly: full state plus the constraint solver's warm start
        st, sd = rollout.rollout(model, data, state0 if k == 0 else states[-1][-1], ctrl[k:k + m][None],
                                 nstep=m, initial_warmstart=warm[None])
        warm = data[0].qacc_warmstart.copy()
        states.append(st[0])
        sens.append(sd[0])
        k += m
        bar.update(round(m * dt, 3))
    bar.close()
    st, sd = np.concatenate(states), np.concatenate(sens)
    nq, nv = model.nq, model.nv
    time_col, qpos, qvel = st[:, 0], st[:, 1:1 + nq], st[:, 1 + nq:1 + nq + nv]
    _check_physics(model, time_col, qpos, dt * np.arange(1, n_steps + 1))
    work = _work_from(sd, sl, dt)
    idx = np.arange(every - 1, n_steps, every)   # samples after steps every-1, 2*every-1, ...
    mujoco.mj_forward(model, d)
    t = np.concatenate([[0.0], (idx + 1) * dt])
    qpos_s = np.vstack([d.qpos, qpos[idx]])
    qvel_s = np.vstack([d.qvel, qvel[idx]])
    sd0 = d.sensordata.copy()
    sens_s = np.vstack([sd0, sd[idx]])
    work_s = np.concatenate([[0.0], work[idx]])
    ctrl_s = np.vstack([ctrl[0], ctrl[idx]])
    return make_trajectory(t, qpos_s, qvel_s, sens_s, work_s, ctrl_s, sl, sample_rate, *(ground or (None, 0.0)))


class _Stepper:
    def __init__(self, circuit: Circuit, y0: np.ndarray, rtol: float, atol: float):
        self.net = circuit.network()
        self.ptr = _core.stepper_new(C.byref(self.net.struct), _core.dptr(np.ascontiguousarray(y0)), 0.0, rtol, atol)
        if not self.ptr:
            raise MemoryError("could not create the circuit stepper")

    def stats(self):
        s = np.zeros(4, dtype=np.int_)
        tf = C.c_double()
        _core.stepper_stats(self.ptr, _core.lptr(s), C.byref(tf))
        return s, tf.value

    def __del__(self):
        if getattr(self, "ptr", None):
            _core.stepper_free(self.ptr)
            self.ptr = None


def run_closed_loop(model: mujoco.MjModel, circuit: Circuit, controller: Controller, y_start: np.ndarray,
                    duration: float, sample_rate: float, rtol: float, atol: float,
                    progress: bool = False, ground=None, updater=None) -> Trajectory:
    dt = model.opt.timestep
    n_steps = int(round(duration / dt))
    every = int(round(1.0 / (sample_rate * dt)))
    stepper = _Stepper(circuit, y_start, rtol, atol)
    controller.reset()
    ctrl0 = np.zeros(12)
    _core.lib.hx_controller_map(C.byref(controller.struct), 1, _core.dptr(np.ascontiguousarray(y_start)), dt,
                                _core.dptr(ctrl0))
    controller.reset()
    d = initial_data(model, ctrl0)
    sl = sensor_slices(model)
    n_samples = n_steps // every + 1
    qpos = np.zeros((n_samples, model.nq))
    qvel = np.zeros((n_samples, model.nv))
    sens = np.zeros((n_samples, model.nsensordata))
    ctrl = np.zeros((n_samples, 12))
    work_s = np.zeros(n_samples)
    qpos[0], qvel[0], sens[0], ctrl[0] = d.qpos, d.qvel, d.sensordata, ctrl0
    work = C.c_double(0.0)
    t_fail = C.c_double(0.0)
    step_fn = mj_step_pointer()
    args = (C.c_void_p(stepper.ptr), C.byref(controller.struct), C.c_void_p(step_fn), C.c_void_p(model._address),
            C.c_void_p(d._address), _core.dptr(d.ctrl), _core.dptr(d.actuator_force),
            _core.dptr(d.actuator_velocity), model.nu)
    bar = _bar(n_steps * dt, progress)
    per_update = max(1, int(round(1.0 / (dt * every))))
    for j in range(1, n_samples):
        k0 = (j - 1) * every
        if updater is not None and updater(k0 * dt, stepper.net, controller):
            _core.stepper_params_changed(stepper.ptr)
        rc = _core.lib.hx_closed_loop(*args, k0 * dt, dt, every, C.byref(work), C.byref(t_fail))
        if rc != 0:
            _circuit_failed(rc, t_fail.value)
        if not (math.isfinite(d.qpos[0]) and abs(d.time - (k0 + every) * dt) < 0.5 * dt):
            when = k0 * dt
            raise DivergenceError(f"the physics diverged at t = {when:.3f} s (MuJoCo's accelerations became "
                                  f"unstable and it reset the state); lower timestep (now {dt:g} s)", when)
        qpos[j], qvel[j], sens[j], ctrl[j], work_s[j] = d.qpos, d.qvel, d.sensordata, d.ctrl, work.value
        if j % per_update == 0:
            bar.update(round(per_update * every * dt, 3))
    bar.close()
    # controls are recorded as applied during the step that ends at each sample
    t = np.arange(n_samples) * every * dt
    traj = make_trajectory(t, qpos, qvel, sens, work_s, ctrl, sl, sample_rate, *(ground or (None, 0.0)))
    s, _ = stepper.stats()
    traj.meta["circuit_solver"] = {"rhs_evaluations": int(s[0]), "steps_accepted": int(s[1]),
                                   "steps_rejected": int(s[2]), "threshold_switches": int(s[3])}
    return traj
