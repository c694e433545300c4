"""A compiled circuit: flat arrays for the C core, integration and its result."""
from __future__ import annotations

import ctypes as C
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..core import native
from ..core.errors import DivergenceError, HexcpgError, positive
from .phases import phase_table
from .spec import CircuitSpec, PhaseShiftNeuron, ThresholdNeuron
from .turning import side_factors, swing_fraction


class FlatNetwork:
    """The C core's view of a circuit.  Parameters are structured arrays
    (``hopf_par['omega']``, ``thresh_par['gain']``, ...) that may be edited
    in place between closed-loop ticks (then call the stepper's
    params_changed)."""

    def __init__(self, spec: CircuitSpec):
        index = {nm: i for i, nm in enumerate(spec.state_names)}
        o = spec.oscillator
        self.n_states = len(index)
        self.hopf_idx = np.array([index[o.states[0]], index[o.states[1]]], dtype=np.intc)
        self.hopf_par = np.array([(o.alpha, o.mu, o.omega, *o.centre)], dtype=native.HOPF_PAR)
        shift = [n for n in spec.neurons if isinstance(n, PhaseShiftNeuron)]
        thresh = [n for n in spec.neurons if isinstance(n, ThresholdNeuron)]
        self.shift_names = [n.name for n in shift]
        self.thresh_names = [n.name for n in thresh]
        self.shift_idx = np.array([index[n.name] for n in shift] or [0], dtype=np.intc)
        self.shift_par = np.array([(n.tau, n.k) for n in shift] or [(0.0, 0.0)], dtype=native.SHIFT_PAR)
        self.thresh_idx = np.array([index[n.name] for n in thresh] or [0], dtype=np.intc)
        self.thresh_par = np.array([(n.tau, n.gain, n.thresh, n.bias) for n in thresh] or [(0.0,) * 4],
                                   dtype=native.THRESH_PAR)
        ptr, src, w = [0], [], []
        for n in shift + thresh:
            for s, wt in n.inputs:
                src.append(index[s])
                w.append(wt)
            ptr.append(len(src))
        self.in_ptr = np.array(ptr, dtype=np.intc)
        self.in_src = np.array(src or [0], dtype=np.intc)
        self.in_w = np.array(w or [0.0], dtype=float)
        self.n_shift, self.n_switch = len(shift), len(thresh)
        #: (row, side, base gain, base bias, swing fraction) of each leg neuron, for steering
        self.turn_rows: list[tuple] = []
        self.struct = native.Network(
            self.n_states, 1, native.iptr(self.hopf_idx), native.vptr(self.hopf_par),
            self.n_shift, native.iptr(self.shift_idx), native.vptr(self.shift_par),
            self.n_switch, native.iptr(self.thresh_idx), native.vptr(self.thresh_par),
            native.iptr(self.in_ptr), native.iptr(self.in_src), native.dptr(self.in_w))

    @cached_property
    def structure(self) -> bytes:
        """The network's wiring (sizes and every index array): networks with
        the same structure run in one batch."""
        sizes = np.array([self.n_states, self.n_shift, self.n_switch], dtype=np.intc)
        return b"|".join(a.tobytes() for a in (sizes, self.hopf_idx, self.shift_idx, self.thresh_idx,
                                                self.in_ptr, self.in_src))

    def set_turn(self, turn: float, mode: str = "amplitude") -> None:
        """Set the leg neurons' gain and bias in place for a new turn command
        (the same numbers, operation for operation, as a rebuild's)."""
        self.steer(turn=turn, mode=mode)

    def steer(self, *, omega: float | None = None, lags: tuple[np.ndarray, list] | None = None,
              turn: float | None = None, mode: str = "amplitude") -> None:
        """A new frequency and/or turn written into the parameters in place, in one C call (hx_steer; then
        tell the stepper: params_changed): ``omega`` [rad/s] the oscillator's; ``lags`` (which, constants):
        each phase-shift neuron's index into constants, each lag's (tau, k) at omega (None: not re-tuned);
        ``turn`` the leg neurons' steering command (side_factors; the same numbers, operation for
        operation, as a rebuild's: tested)."""
        steering, tk, tk_at = self._steering(None if lags is None else lags[0])
        tau_at = k_at = None
        if lags is not None:
            for i, (tau, k) in enumerate(lags[1]):
                tk[0, i], tk[1, i] = tau, k
            tau_at, k_at = tk_at
        f_left, f_right = (1.0, 1.0) if turn is None else side_factors(turn, mode)
        native.steer(steering, omega is not None, 0.0 if omega is None else omega, tau_at, k_at, turn is not None,
                     f_left, f_right)

    def _steering(self, which: np.ndarray | None):
        """The C view of where steering writes (hx_steering), made again when turn_rows is replaced or the
        phase-shift neurons' lags (``which``) change; with a buffer for the lags' constants."""
        cached = getattr(self, "_steering_cache", None)
        if cached is not None and cached[0] is self.turn_rows and cached[1] is which:
            return cached[2]
        rows = self.turn_rows
        legs = [np.array([r[0] for r in rows] or [0], dtype=np.intc),
                np.array([1 if r[1] == "L" else 2 if r[1] == "R" else 0 for r in rows] or [0], dtype=np.intc),
                *(np.array([r[i] for r in rows] or [0.0], dtype=float) for i in (2, 3, 4))]
        lag = None if which is None or not len(which) else np.ascontiguousarray(which, dtype=np.intc)
        tk = np.zeros((2, 1 if lag is None else int(lag.max()) + 1))
        steering = native.Steering(self.hopf_par.ctypes.data, self.shift_par.ctypes.data, self.n_shift,
                                   None if lag is None else native.iptr(lag), self.thresh_par.ctypes.data, len(rows),
                                   *(native.iptr(a) for a in legs[:2]), *(native.dptr(a) for a in legs[2:]))
        value = (C.addressof(steering), tk, (tk[0].ctypes.data, tk[1].ctypes.data))
        self._steering_cache = (rows, which, value, steering, legs, lag)   # (the arrays it points at stay alive)
        return value

    def copy_params_from(self, other: "FlatNetwork") -> None:
        """Take ``other``'s parameters (same structure) in place."""
        for name in ("hopf_par", "shift_par", "thresh_par", "in_w"):
            getattr(self, name)[:] = getattr(other, name)
        self.turn_rows = list(other.turn_rows)  # steering starts from the new base gains and biases

    def stepper(self, y0: np.ndarray, rtol: float, atol: float) -> native.Stepper:
        """A C stepper over this network (which it keeps alive)."""
        return native.Stepper(self.struct, self, y0, rtol, atol)


@dataclass
class SolverStats:
    nfev: int
    n_accepted: int
    n_rejected: int
    n_switches: int

    @classmethod
    def of(cls, s: native.Stats) -> "SolverStats":
        return cls(int(s.nfev), int(s.n_accepted), int(s.n_rejected), int(s.n_switches))

    def as_dict(self) -> dict:
        return {"steps_accepted": self.n_accepted, "steps_rejected": self.n_rejected,
                "rhs_evaluations": self.nfev, "threshold_switches": self.n_switches}


class Circuit:
    """A validated, compiled circuit.  Build one with
    `hexcpg.reference_circuit`, `hexcpg.quadrature_circuit` or
    `hexcpg.load_circuit`."""

    def __init__(self, spec: CircuitSpec, options: dict | None = None, base_spec: CircuitSpec | None = None):
        self.spec = spec.validate()
        self.base_spec = base_spec or spec   # the same circuit with no turn command
        self.options = dict(options or {})

    def __repr__(self) -> str:
        o = self.spec.oscillator
        phase = f", phase {self.spec.phase:g} deg" if self.spec.phase is not None else ""
        gait = f", gait {self.spec.gait}" if self.spec.gait else ""
        return (f"Circuit({self.name!r}, {self.n_states} states{gait}{phase}, "
                f"{o.omega / (2 * math.pi):.3g} Hz, mu {o.mu:g}, alpha {o.alpha:g})")

    # -- structure ---------------------------------------------------------
    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def state_names(self) -> tuple[str, ...]:
        return self.spec.state_names

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @property
    def n_neurons(self) -> int:
        return self.n_states

    @property
    def omega(self) -> float:
        return self.spec.oscillator.omega

    @cached_property
    def output_matrix(self) -> np.ndarray:
        """(legs, n_states): row i gives leg i's foot-driving output as a sum of states."""
        index = {nm: i for i, nm in enumerate(self.state_names)}
        m = np.zeros((len(self.spec.leg_names), self.n_states))
        for r, leg in enumerate(self.spec.leg_names):
            for s, w in self.spec.outputs[leg]:
                m[r, index[s]] += w
        return m

    @cached_property
    def leg_index(self) -> np.ndarray:
        index = {nm: i for i, nm in enumerate(self.state_names)}
        return np.array([index[self.spec.legs[leg]] for leg in self.spec.leg_names])

    @property
    def targets(self) -> dict[str, float]:
        return dict(self.spec.targets)

    def network(self) -> FlatNetwork:
        """A fresh network of this circuit: its parameters may be edited in
        place (turning, schedules) without touching the circuit."""
        net = FlatNetwork(self.spec)
        side_of = {name: leg[0] for leg, name in self.spec.legs.items()}
        base = {n.name: n for n in self.base_spec.neurons if isinstance(n, ThresholdNeuron)}
        net.turn_rows = [(r, side_of.get(name), base[name].gain, base[name].bias,
                          swing_fraction(base[name], self.spec.oscillator.mu))
                         for r, name in enumerate(net.thresh_names) if name in base]
        return net

    def __getstate__(self) -> dict:
        # the cached network holds C pointers: a copy (pickle, a worker
        # process, Dask) builds its own when it first integrates
        state = self.__dict__.copy()
        state.pop("_solve_network", None)
        return state

    @cached_property
    def _solve_network(self) -> FlatNetwork:
        """The network `integrate` runs, built once per circuit and never
        handed out (so never edited)."""
        return self.network()

    def python_rhs(self):
        """The same right-hand side in numpy, ``f(t, y) -> dydt``: the scipy
        reference path (the drive is read from the sign, with no events)."""
        net = self.network()
        n = net.n_states
        rows = np.zeros((net.n_shift + net.n_switch, n))
        for r in range(rows.shape[0]):
            for p in range(net.in_ptr[r], net.in_ptr[r + 1]):
                rows[r, net.in_src[p]] += net.in_w[p]
        ix, iy = net.hopf_idx
        alpha, mu, omega, cx, cy = (float(net.hopf_par[0][k]) for k in ("alpha", "mu", "omega", "cx", "cy"))
        si = net.shift_idx[:net.n_shift]
        tau_s, k_s = net.shift_par["tau"][:net.n_shift], net.shift_par["k"][:net.n_shift]
        ti = net.thresh_idx[:net.n_switch]
        tp = net.thresh_par[:net.n_switch]
        w_shift, w_thr = rows[:net.n_shift], rows[net.n_shift:]

        def f(t, y):
            d = np.zeros_like(y)
            u, v = y[ix] - cx, y[iy] - cy
            rad = alpha * (mu - (u ** 2 + v ** 2))
            d[ix] = rad * u - omega * v
            d[iy] = omega * u + rad * v
            if net.n_shift:
                d[si] = (-y[si] + k_s * (w_shift @ y)) / tau_s
            if net.n_switch:
                drive = (w_thr @ y > tp["thresh"]).astype(float)
                d[ti] = (-y[ti] + tp["gain"] * drive + tp["bias"]) / tp["tau"]
            return d

        return f

    def initial_state(self) -> np.ndarray:
        """Near rest: the oscillator at 10 % of its limit-cycle radius from
        its centre, all else 0."""
        return self._initial_state.copy()

    @cached_property
    def _initial_state(self) -> np.ndarray:
        o = self.spec.oscillator
        names = self.state_names
        y0 = np.zeros(len(names))
        y0[names.index(o.states[0])] = o.centre[0] + 0.1 * math.sqrt(o.mu)
        y0[names.index(o.states[1])] = o.centre[1]
        return y0

    # -- running -----------------------------------------------------------
    def integrate(self, duration: float, *, rtol: float = 1e-6, atol: float = 1e-9,
                  sample_rate: float = 200.0, y0=None, t0: float = 0.0) -> "CircuitSolution":
        """Integrate for ``duration`` seconds with the C core's RKF45; samples
        every 1/``sample_rate`` s from t0 (inclusive) to t0 + duration."""
        duration = positive("duration", duration, "s")
        sample_rate = positive("sample_rate", sample_rate, "Hz")
        rtol, atol = positive("rtol", rtol), positive("atol", atol)
        if rtol >= 1:
            raise HexcpgError(f"rtol must be in (0, 1), got {rtol:g}")
        y_init = self.initial_state() if y0 is None else np.array(y0, dtype=float).reshape(-1)
        if y_init.size != self.n_states:
            raise HexcpgError(f"y0 has {y_init.size} states, the circuit has {self.n_states}")
        n_out = int(math.floor(duration * sample_rate + 1e-9)) + 1
        t = t0 + np.arange(n_out) / sample_rate
        net = self._solve_network
        y = np.zeros((n_out, self.n_states))
        stats = native.Stats()
        rc = native.network_integrate(C.byref(net.struct), native.dptr(y_init), t0, t0 + duration,
                                      native.dptr(t), n_out, rtol, atol, native.dptr(y), C.byref(stats))
        if rc == native.ERR_NO_MEMORY:
            raise MemoryError(native.STATUS_MESSAGES[rc])
        if rc != 0:
            raise DivergenceError(f"circuit integration failed at t = {stats.t_fail:.6g} s: "
                                  f"{native.STATUS_MESSAGES[rc]}", stats.t_fail)
        return CircuitSolution(self, t, y.T.copy(), SolverStats.of(stats),
                               check=not stats.sample_absmax <= STATE_LIMIT)

    def integrate_batch(self, variants: list["Circuit"], duration: float, *, rtol: float = 1e-6,
                        atol: float = 1e-9, sample_rate: float = 200.0,
                        threads: int | None = None) -> list["CircuitSolution"]:
        """Integrate circuits of this one's structure (different parameters) in
        one C call, on ``threads`` threads (default: one per core).  Each
        circuit's result is the same, bit for bit, whatever the thread count."""
        if threads is not None and (isinstance(threads, bool) or not isinstance(threads, (int, np.integer))
                                    or threads < 1):
            raise HexcpgError(f"threads must be a whole number >= 1, got {threads!r}")
        nets = [c._solve_network for c in variants]
        shape = nets[0] if nets else self._solve_network
        for c, n in zip(variants, nets):
            if n.structure != shape.structure:
                raise HexcpgError(f"circuit {c.name!r} differs in structure from the batch")
        b = len(nets)
        if b == 0:
            return []
        n_out = int(math.floor(duration * sample_rate + 1e-9)) + 1
        t = np.arange(n_out) / sample_rate
        stack = lambda attr: np.ascontiguousarray(np.concatenate([getattr(n, attr) for n in nets]))
        hopf, shift, thr, w = (stack(a) for a in ("hopf_par", "shift_par", "thresh_par", "in_w"))
        y0 = np.ascontiguousarray(np.concatenate([c.initial_state() for c in variants]))
        y = np.empty((b, n_out, shape.n_states))  # the C core writes every sample of a run that succeeds
        stats = (native.Stats * b)()
        status = np.zeros(b, dtype=np.intc)
        rc = native.network_integrate_batch(C.byref(shape.struct), b, native.vptr(hopf), native.vptr(shift),
                                            native.vptr(thr), native.dptr(w), native.dptr(y0), 0.0, duration,
                                            native.dptr(t), n_out, rtol, atol, native.dptr(y),
                                            C.cast(stats, C.c_void_p), native.iptr(status), int(threads or 0))
        if rc == native.ERR_NO_MEMORY:
            raise MemoryError(native.STATUS_MESSAGES[rc])
        out = []
        for i, c in enumerate(variants):
            if status[i] != 0:
                raise DivergenceError(f"circuit {i} of the batch failed at t = {stats[i].t_fail:.6g} s: "
                                      f"{native.STATUS_MESSAGES[int(status[i])]}", float(stats[i].t_fail))
            # y[i].T: a view of the batch's array
            out.append(CircuitSolution(c, t, y[i].T, SolverStats.of(stats[i]),
                                       check=not stats[i].sample_absmax <= STATE_LIMIT))
        return out


#: A state beyond this is a circuit running away (a loop with gain above
#: one), not an oscillation: the built-in circuits stay within sqrt(mu) and
#: the leg neurons within their gain.
STATE_LIMIT = 1e9


class CircuitSolution:
    """Samples of a circuit run: ``t`` [s], ``y`` (n_states x len(t)) as in scipy."""

    def __init__(self, circuit: Circuit, t: np.ndarray, y: np.ndarray, stats: SolverStats, *,
                 check: bool = True):
        self.circuit, self.t, self.y, self.stats = circuit, t, y, stats
        # check=False: the solver reported every sample within the limit
        if check and y.size and (y.max() > STATE_LIMIT or y.min() < -STATE_LIMIT):
            big = np.abs(y) > STATE_LIMIT
            j = int(np.argmax(big.any(axis=0)))
            i = int(np.argmax(np.abs(y[:, j])))
            raise DivergenceError(f"the circuit is unstable: state {circuit.state_names[i]!r} reached "
                                  f"{y[i, j]:.3g} by t = {t[j]:.3g} s (above {STATE_LIMIT:.0e}; a loop of "
                                  "neurons with gain above 1?), so its outputs mean nothing", float(t[j]))

    @property
    def outputs(self) -> np.ndarray:
        """(legs, T): the chain outputs that drive the feet, in the body's leg order."""
        return self.circuit.output_matrix @ self.y

    @property
    def legs(self) -> np.ndarray:
        """(legs, T): the leg neurons that drive the hips."""
        return self.y[self.circuit.leg_index]

    @cached_property
    def phase_table(self) -> list[dict]:
        return phase_table(self.t, self.outputs, self.circuit.omega, self.circuit.targets,
                           legs=self.circuit.spec.leg_names)

    def columns(self) -> tuple[list[str], np.ndarray]:
        """Header and (T, columns) table as written to neurons.csv."""
        header = ["t"] + [f"y{i}" for i in range(self.circuit.n_states)] + \
                 [f"out_{leg}" for leg in self.circuit.spec.leg_names] + \
                 [f"leg_{leg}" for leg in self.circuit.spec.leg_names]
        table = np.column_stack([self.t, self.y.T, self.outputs.T, self.legs.T])
        return header, table
