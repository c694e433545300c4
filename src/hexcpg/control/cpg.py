"""The CPG controller: a circuit whose outputs become joint targets.

A controller is what a :class:`hexcpg.sim.Simulation` drives the robot's
joints with.  Its interface (duck-typed, so a new controller needs no base
class from here):

- ``n_controls``: the number of joint targets it writes per tick;
- ``reads_sensors``: False when its targets do not depend on the physics
  (then it can run open loop: all targets first, physics in bulk);
- ``warm_start(warmup, seed)``: its state when the physics starts;
- ``open_loop_controls(y0, n_steps, dt, every, schedule)``: the targets for
  ticks 0..n_steps (only when ``reads_sensors`` is False);
- ``closed_loop(y0)``: the C handles the co-simulation loop steps with
  (a stepper and a controller), and ``apply(schedule, t, stepper)`` to let a
  schedule change it between chunks.
"""
from __future__ import annotations

import math

import numpy as np

from ..circuit.network import Circuit
from ..core import native
from ..core.errors import DivergenceError
from ..core.layout import N_CONTROLS
from .mapping import Controller, JointLimits, MappingConfig


def circuit_failed(rc: int, when: float) -> DivergenceError:
    return DivergenceError(f"the circuit integration failed at t = {when:.4g} s: {native.STATUS_MESSAGES[rc]}", when)


class CpgController:
    """The seed's controller: circuit -> mapping -> joint targets; open loop
    unless the circuit reads sensors (``sensor.*`` inputs)."""

    n_controls = N_CONTROLS

    @property
    def reads_sensors(self) -> bool:
        return bool(self.circuit.spec.sensors)

    def __init__(self, circuit: Circuit, mapping: MappingConfig, limits: JointLimits, *, rtol: float = 1e-6,
                 atol: float = 1e-9):
        self.circuit, self.mapping, self.limits = circuit, mapping, limits
        self.rtol, self.atol = rtol, atol
        self.targets = Controller(circuit, mapping, limits)

    def warm_start(self, warmup: float, seed: int = 0) -> np.ndarray:
        """Circuit state when the physics starts: after ``warmup`` seconds
        from near rest (with ``seed``, the oscillator starts at a random phase)."""
        c = self.circuit
        y0 = c.initial_state()
        if seed:
            rng = np.random.default_rng(seed)
            ang = rng.uniform(0, 2 * math.pi)
            ix = c.state_names.index(c.spec.oscillator.states[0])
            iy = c.state_names.index(c.spec.oscillator.states[1])
            r = y0[ix]
            y0[ix], y0[iy] = r * math.cos(ang), r * math.sin(ang)
        if warmup <= 0:
            return y0
        sol = c.integrate(warmup, rtol=self.rtol, atol=self.atol, sample_rate=1.0 / warmup, y0=y0)
        return sol.y[:, -1].copy()

    def first_targets(self, y0: np.ndarray, dt: float) -> np.ndarray:
        """The targets at t = 0 (the joints start there)."""
        self.targets.reset()
        ctrl = self.targets.map(np.asarray(y0)[None], dt)[0]
        self.targets.reset()
        return ctrl

    def open_loop_controls(self, y0: np.ndarray, n_steps: int, dt: float, every: int, schedule=None) -> np.ndarray:
        """Targets for every physics tick k*dt, k = 0..n_steps.  With a
        schedule the circuit and mapping change every ``every`` ticks, exactly
        as the closed loop does between its chunks: the values for ticks
        k0..k0+every-1 are set while the circuit stands at tick k0-1."""
        self.targets.reset()
        if schedule is None:
            Y = self.circuit.integrate(n_steps * dt, rtol=self.rtol, atol=self.atol, sample_rate=1.0 / dt, y0=y0).y.T
            return self.targets.map(Y, dt)
        net = self.circuit.network()
        st = net.stepper(y0, self.rtol, self.atol)
        ctrl = np.zeros((n_steps + 1, self.n_controls))
        for k0 in range(0, n_steps + 1, every):
            self.apply(schedule, k0 * dt, st, net)
            k1 = min(k0 + every, n_steps + 1)
            Y = np.zeros((k1 - k0, self.circuit.n_states))
            ks = np.arange(max(k0, 1), k1)
            if k0 == 0:
                Y[0] = y0
            if ks.size:
                t_out = ks * dt
                out = np.zeros((len(t_out), self.circuit.n_states))
                rc = native.stepper_advance(st.ptr, t_out[-1], native.dptr(t_out), len(t_out), native.dptr(out))
                if rc != 0:
                    raise circuit_failed(rc, st.stats().t_fail)
                Y[ks - k0] = out
            ctrl[k0:k1] = self.targets.map(Y, dt)
        return ctrl

    def closed_loop(self, y0: np.ndarray):
        """(network, stepper, controller handle) for the co-simulation loop."""
        net = self.circuit.network()
        st = net.stepper(y0, self.rtol, self.atol)
        self.targets.reset()
        return net, st, self.targets.ptr

    def apply(self, schedule, t: float, stepper: native.Stepper, net) -> None:
        """Let a schedule change the running circuit and mapping at time t."""
        if schedule is not None and schedule(t, net, self.targets):
            native.stepper_params_changed(stepper.ptr)
