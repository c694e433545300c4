"""Changing the gait while walking: keyframes of circuit and mapping values.

    [[schedule]]              # in a walk's TOML config
    time = 0.0                # s; the first keyframe is at 0 and sets the start
    gait = "wave"             # a gait brings its preset (phase, thresh, freq, mapping)
    freq = 1.2                # explicit values win over the preset
    [[schedule]]
    time = 10.0
    gait = "tripod"
    transition = 3.0          # s to blend from the previous keyframe's values

On the command line: ``--schedule "0:gait=wave,freq=1.2;10:gait=tripod"``
with ``--transition S`` as the default blend.  Values blend linearly over
each transition; every 10 ms the circuit is rebuilt from the blended values
and its parameters are copied into the running network (same structure, new
numbers), so the oscillator's state carries over.  With ``retune`` false the
chains' phase-shift neurons stay tuned for the first keyframe's frequency.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..circuit import BUILT_IN, make_circuit
from ..circuit.neurons import shift_constants
from ..circuit.spec import PhaseShiftNeuron
from ..circuit.options import OPTIONS as CIRCUIT_OPTIONS
from ..circuit.options import CircuitOptions
from ..control.mapping import KEYS as MAPPING_KEYS
from ..control.mapping import MappingConfig
from ..core.body import Body
from ..core.errors import HexcpgError, finite_number
from ..core.layout import BODY
from .presets import GAITS

#: What a keyframe may set (each declared with schedule=True).
KEYS = ("phase", "freq", "thresh", "turn", "osc_shift", *MAPPING_KEYS)
#: The circuit options among them (the rest are the mapping's).
CIRCUIT_KEYS = ("phase", "freq", "thresh", "turn", "osc_shift")
#: The values a steering or speed controller sends every control period (set in place, not by a rebuild).
STEERING = frozenset(("turn", "freq"))
KEY_INDEX = {k: i for i, k in enumerate(KEYS)}
STEERING_NAMES = {k: f"command.{k}" for k in STEERING}
#: the open interval inside each one's declared range (a value there passes its check)
STEERING_INSIDE = {k: (-math.inf if CIRCUIT_OPTIONS[k].low is None else CIRCUIT_OPTIONS[k].low,
                       math.inf if CIRCUIT_OPTIONS[k].high is None else CIRCUIT_OPTIONS[k].high) for k in STEERING}


@dataclass(frozen=True)
class Keyframe:
    time: float
    transition: float
    values: dict          # resolved: every key in KEYS
    gait: str | None


#: Most keyframes a schedule may hold, and most characters of its text form:
#: checked before anything is parsed (a 50 MB --schedule grew to 1.9 GB).
MAX_KEYFRAMES, MAX_SCHEDULE_CHARS = 1000, 100_000


def check_length(name: str, value) -> None:
    """A schedule's text or list refused by its length, before it is parsed."""
    if isinstance(value, str) and len(value) > MAX_SCHEDULE_CHARS:
        raise HexcpgError(f"{name} is {len(value)} characters long; at most {MAX_SCHEDULE_CHARS}")
    if isinstance(value, (list, tuple)) and len(value) > MAX_KEYFRAMES:
        raise HexcpgError(f"{name} has {len(value)} entries; at most {MAX_KEYFRAMES}")


def parse_schedule_string(text: str, default_transition: float) -> list[dict]:
    check_length("schedule", text)
    frames = []
    for part in [p for p in text.split(";") if p.strip()]:
        if ":" not in part:
            raise HexcpgError(f"schedule entries are TIME:key=value,... separated by ';', got {part!r}")
        t, rest = part.split(":", 1)
        try:
            frame = {"time": float(t), "transition": default_transition}
        except ValueError:
            raise HexcpgError(f"schedule time {t.strip()!r} must be a number of seconds") from None
        for kv in [x for x in rest.split(",") if x.strip()]:
            if "=" not in kv:
                raise HexcpgError(f"schedule values are key=value, got {kv!r}")
            k, v = (x.strip() for x in kv.split("=", 1))
            if k in frame and k != "transition":
                raise HexcpgError(f"schedule entry {part.strip()!r}: {k} is given twice")
            if k != "gait":
                try:
                    v = float(v)
                except ValueError:
                    raise HexcpgError(f"schedule value {k}={v!r} must be a number") from None
            frame[k] = v
        frames.append(frame)
    return frames


def resolve_schedule(raw, base_circuit: dict, base_mapping: dict, default_transition: float = 1.0,
                     body_values=None) -> tuple[Keyframe, ...]:
    """Validate keyframes (times increasing from 0, transitions fitting before the
    next keyframe, values in range) and fill in every value; ``body_values(gait)``: the gait values
    the walk's body brings to a keyframe's gait over its preset's (None: none)."""
    if isinstance(raw, str):
        raw = parse_schedule_string(raw, default_transition)
    check_length("schedule", raw)
    if not isinstance(raw, list) or not raw:
        raise HexcpgError("schedule must be a non-empty list of keyframes")
    if base_circuit.get("circuit", "reference") not in BUILT_IN:
        raise HexcpgError("schedule works with the built-in circuits (reference, quadrature)")

    frames: list[Keyframe] = []
    current = None
    for i, f in enumerate(raw):
        where = f"schedule[{i}]"
        if not isinstance(f, dict):
            raise HexcpgError(f"{where} must be a table of time and values")
        unknown = set(f) - set(KEYS) - {"time", "transition", "gait"}
        if unknown:
            raise HexcpgError(f"{where}: unknown key {sorted(unknown)[0]!r} (allowed: time, transition, gait, "
                              f"{', '.join(KEYS)})")
        if "time" not in f:
            raise HexcpgError(f"{where}: time is missing")
        t = finite_number(f"{where}.time", f["time"])
        tr = finite_number(f"{where}.transition", f.get("transition", default_transition))
        if tr < 0:
            raise HexcpgError(f"{where}.transition must be >= 0 s, got {tr:g}")
        if i == 0 and t != 0:
            raise HexcpgError(f"{where}.time must be 0: the first keyframe sets the start")
        if frames and t <= frames[-1].time:
            raise HexcpgError(f"schedule times must increase: {t:g} s follows {frames[-1].time:g} s")
        if frames and frames[-1].time + frames[-1].transition > t + 1e-9:
            raise HexcpgError(f"schedule[{i - 1}].transition ({frames[-1].transition:g} s) runs past the next "
                              f"keyframe at {t:g} s")
        gait = f.get("gait")
        if gait is not None and gait not in GAITS:
            raise HexcpgError(f"{where}.gait must be one of {', '.join(GAITS)}, got {gait!r}")
        if current is None:  # the walk's own start
            current = start_values(base_circuit, base_mapping)
        vals = merged_values(where, current, f, gait, body_values(gait) if body_values and gait else None)
        frames.append(Keyframe(t, tr, vals, gait))
        current = vals
    return tuple(frames)


def start_values(base_circuit: dict, base_mapping: dict) -> dict:
    """Every key's value at a walk's start, from its circuit and mapping options."""
    opts = CircuitOptions.from_kwargs(**{k: v for k, v in base_circuit.items()
                                         if k in ("phase", "freq", "omega", "thresh", "turn", "osc_shift")})
    return {"phase": opts.lag, "freq": opts.frequency, "thresh": opts.threshold, "turn": opts.turn,
            "osc_shift": opts.osc_shift, **base_mapping}


def merged_values(where: str, current: dict, given: dict, gait: str | None, body_values: dict | None = None) -> dict:
    """``current`` changed by a gait's preset (and the body's own values for it, ``body_values``),
    then by the values ``given`` (each checked as the option that declares it checks it)."""
    vals = dict(current)
    if gait is not None:
        p = GAITS[gait]
        vals.update(phase=p.phase, thresh=p.thresh, freq=p.freq, **p.mapping)
        vals.update({k: v for k, v in (body_values or {}).items() if k in KEYS})
    for k in KEYS:
        if k in given:
            vals[k] = finite_number(f"{where}.{k}", given[k])
    try:  # the parts that changed; turn and freq alone by their declared ranges (a command every control period)
        if gait is None and set(given) - {"transition"} <= {"turn", "freq"}:
            for k in given.keys() & {"turn", "freq"}:
                CIRCUIT_OPTIONS[k].check_range(vals[k])
        elif gait is not None or any(k in given for k in CIRCUIT_KEYS):
            CircuitOptions.from_kwargs(**{k: vals[k] for k in CIRCUIT_KEYS})
        if gait is not None or any(k in given for k in MAPPING_KEYS):
            MappingConfig(**{k: vals[k] for k in MAPPING_KEYS}).validated()
    except HexcpgError as e:
        raise HexcpgError(f"{where}: {e}") from None
    return vals


def values_at(frames: tuple[Keyframe, ...], t: float) -> dict:
    """Blended values at time t."""
    prev = frames[0].values
    out = dict(prev)
    for k in frames[1:]:
        if t < k.time:
            break
        a = 1.0 if k.transition <= 0 else min(1.0, (t - k.time) / k.transition)
        out = {key: (1 - a) * prev[key] + a * k.values[key] for key in KEYS}
        prev = k.values
    return out


class ScheduleUpdater:
    """Applies a schedule to a running network and controller every update."""

    def __init__(self, frames, circuit_kind: str, base_circuit: dict, retune: bool = True, body: Body = BODY):
        self.frames, self.kind, self.retune, self.body = frames, circuit_kind, retune, body
        self.base = {k: v for k, v in base_circuit.items() if k in ("alpha", "mu", "tau1", "turn_mode")}
        self.tuning_freq = frames[0].values["freq"]
        self.last = None
        self.shift_phases = (None, None)   # the latest rebuild's phase-shift lags (see set_values)

    def circuit_for(self, vals: dict):
        kw = dict(self.base, **{k: vals[k] for k in CIRCUIT_KEYS})
        if not self.retune:
            kw["tuning_freq"] = self.tuning_freq
        return make_circuit(self.kind, body=self.body, **kw)

    def __call__(self, t: float, net, controller) -> bool:
        return self.set_values(values_at(self.frames, t), net, controller)

    def set_values(self, vals: dict, net, controller, only: set | None = None) -> bool:
        """Take ``vals`` into the running network (and the mapping); False
        when nothing changed.  A change of turn or freq alone is made in
        place (`in_place`); anything else rebuilds the circuit for ``vals``
        and copies its parameters in.  ``only``: the keys that can differ
        from the values last taken (the rest are not compared again)."""
        last = self.last
        if only is not None and last is not None:
            key = list(last)
            for k in only:
                key[KEY_INDEX[k]] = round(vals[k], 12)
            key = tuple(key)
        else:
            key = tuple([round(vals[k], 12) for k in KEYS])
        if key == last:
            return False
        self.last = key
        if last is not None:
            changed = ({k for k in only if key[KEY_INDEX[k]] != last[KEY_INDEX[k]]} if only is not None
                       else {k for k, a, b in zip(KEYS, key, last) if a != b})
            if changed <= STEERING and self.in_place(vals, changed, net):
                return True
        circuit = self.circuit_for(vals)
        shift = [n.phase for n in circuit.base_spec.neurons if isinstance(n, PhaseShiftNeuron)]
        if any(p is None for p in shift):
            self.shift_phases = (None, None)
        else:  # each phase-shift neuron's lag: the distinct ones, and which one each neuron has
            phases = sorted(set(shift))
            self.shift_phases = (phases, np.array([phases.index(p) for p in shift], dtype=int))
        net.copy_params_from(circuit.network())
        if controller is not None:
            controller.set_mapping({k: vals[k] for k in MAPPING_KEYS}, new_outputs=circuit.output_matrix)
        return True

    def in_place(self, vals: dict, changed: set, net) -> bool:
        """A new turn or freq written into the network's parameters as a
        rebuild would write them, bit for bit (tested), in a fraction of its
        time (a steering or speed command every control period): the Hopf
        omega and, re-tuning, each phase-shift neuron's tau and k from the
        lag it was tuned for; the leg neurons' gain and bias (set_turn)."""
        omega = lags = turn = None
        if "freq" in changed:
            phases, which = self.shift_phases
            if phases is None:
                return False
            omega = 2.0 * math.pi * vals["freq"]
            if which.size and self.retune:   # (the lags were checked when the circuit was built)
                lags = (which, [shift_constants(p, omega) for p in phases])
        if "turn" in changed:
            turn = vals["turn"]
        net.steer(omega=omega, lags=lags, turn=turn, mode=self.base.get("turn_mode", "amplitude"))
        return True


class TurnUpdater:
    """A turn schedule: re-weights the leg neurons in place (cheaper than a rebuild)."""

    def __init__(self, turn_at, mode: str):
        self.turn_at, self.mode, self.last = turn_at, mode, None

    def __call__(self, t: float, net, controller) -> bool:
        v = float(self.turn_at(t))
        if v == self.last:
            return False
        self.last = v
        net.set_turn(v, self.mode)
        return True


#: What a descending command may carry besides KEYS.
COMMAND_EXTRAS = ("gait", "transition")


class CommandUpdater:
    """Descending commands given while walking (the step API's), applied
    between samples exactly as a schedule is: every sample the values now in
    force are blended, the circuit rebuilt from them when they changed and
    its parameters copied into the running network (`ScheduleUpdater`).

    A command at time t sets a new target: a gait's preset, then the values
    it gives; with ``transition`` [s] the values blend linearly from those
    in force at t to the target (without one, over what remains of a
    running transition, else at once).  A command that changes no target
    value leaves a running transition alone."""

    def __init__(self, start: dict, circuit_kind: str, base_circuit: dict, retune: bool = True, body: Body = BODY,
                 body_values=None):
        #: the gait values the walk's body brings to a commanded gait over its preset's (None: none)
        self.body_values = body_values
        self.updater = ScheduleUpdater((Keyframe(0.0, 0.0, dict(start), None),), circuit_kind, base_circuit,
                                       retune, body)
        self.t0, self.transition, self.start, self.target = 0.0, 0.0, dict(start), dict(start)
        self.settled = False  # True once the target is in force and taken into the network
        #: the keys steering commands changed since the values were last taken (None: any may have)
        self._steered: set | None = None
        self.log: list[dict] = []   # every command that changed the target: time, transition, gait, values

    def values(self, t: float) -> dict:
        """The values in force at time t."""
        if self.transition <= 0 or t >= self.t0 + self.transition:
            return self.target
        a = (t - self.t0) / self.transition
        return {k: (1 - a) * self.start[k] + a * self.target[k] for k in KEYS}

    def command(self, t: float, given: dict) -> bool:
        """Take a command at time t; False when it changes nothing."""
        if given.keys() <= STEERING and t >= self.t0 + self.transition:
            return self._steer(t, given)
        unknown = sorted(set(given) - set(KEYS) - set(COMMAND_EXTRAS))
        if unknown:
            raise HexcpgError(f"command: unknown key {unknown[0]!r} (allowed: {', '.join((*COMMAND_EXTRAS, *KEYS))})")
        gait = given.get("gait")
        if gait is not None and gait not in GAITS:
            raise HexcpgError(f"command.gait must be one of {', '.join(GAITS)}, got {gait!r}")
        # without a transition of its own a command joins a running one (same end), else takes effect at once
        remaining = max(0.0, self.t0 + self.transition - t)
        tr = finite_number("command.transition", given.get("transition", remaining))
        if tr < 0:
            raise HexcpgError(f"command.transition must be >= 0 s, got {tr:g}")
        target = merged_values("command", self.target, given, gait,
                               self.body_values(gait) if self.body_values and gait else None)
        if target == self.target:
            return False
        start = self.values(t) if tr > 0 else None   # a blend's start (none without a transition)
        self.start, self.target, self.t0, self.transition = start, target, t, tr
        self.settled = False
        self._steered = None   # anything may have changed: compare every key
        self.log.append({"time": t, "transition": tr, "gait": gait, "values": target})  # targets are never mutated
        return True

    def _steer(self, t: float, given: dict) -> bool:
        """`command` for turn and freq alone with no transition running (a steering or speed command every
        control period): the same target, checks and log entry, without the general path's cost."""
        target = None
        for k, v in given.items():
            if type(v) is not float or v - v != 0.0:   # (a finite float passes as it is: v - v is 0)
                v = finite_number(STEERING_NAMES[k], v)
            lo, hi = STEERING_INSIDE[k]
            if not lo < v < hi:   # on or past a bound: the option's own check, and its message
                try:
                    CIRCUIT_OPTIONS[k].check_range(v)
                except HexcpgError as e:
                    raise HexcpgError(f"command: {e}") from None
            if v != self.target[k]:
                if target is None:
                    target = dict(self.target)
                target[k] = v
        if target is None:
            return False
        self.start, self.target, self.t0, self.transition = None, target, t, 0.0
        self.settled = False
        if self._steered is not None:
            self._steered.update(given)
        self.log.append({"time": t, "transition": 0.0, "gait": None, "values": target})
        return True

    def idle(self, t: float) -> bool:
        """Whether calling it at t (or later, until the next command) changes nothing."""
        return self.settled and t >= self.t0 + self.transition

    def __call__(self, t: float, net, controller) -> bool:
        if self.settled and t >= self.t0 + self.transition:
            return False   # nothing new since the values were last taken (a sample's check, kept cheap)
        self.settled = t >= self.t0 + self.transition
        # after steering commands alone (no blend), only the keys they changed can differ from those taken
        only = self._steered if self.settled else None
        self._steered = set() if self.settled else None   # (a blend's next value differs in any key)
        return self.updater.set_values(self.values(t), net, controller, only)

    def as_schedule(self) -> list[dict] | None:
        """The commands as a walk's [[schedule]] (keyframes from t = 0), or
        None where one transition was cut short by the next command (a
        schedule blends from the previous keyframe's values, not from a
        blend's middle)."""
        frames = [{"time": 0.0, "transition": 0.0, **self.updater.frames[0].values}]
        for c in self.log:
            prev = frames[-1]
            if c["time"] < prev["time"] + prev["transition"] - 1e-12:
                return None
            frame = {"time": c["time"], "transition": c["transition"], **({"gait": c["gait"]} if c["gait"] else {}),
                     **c["values"]}
            if c["time"] <= prev["time"]:   # a command at t = 0 replaces the start
                frames[-1] = frame
            else:
                frames.append(frame)
        return frames
