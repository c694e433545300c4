"""Circuits as TOML files: a user's own circuit, and the shipped ones written out.

    name = "my-circuit"
    [oscillator]                 # the Hopf pair
    states = ["y0", "y1"]
    alpha = 5.0                  # 1/s
    # centre = [0.0, 0.0]        # the limit cycle's centre (y0, y1); optional
    mu = 2.25                    # squared radius
    freq = 1.25                  # Hz (or omega in rad/s)
    [[neuron]]
    name = "y2"
    kind = "phase_shift"         # dy/dt = (-y + k*I)/tau
    phase = 20.0                 # degrees (0, 90), tuned at the oscillator's omega
    inputs = { y0 = 1.0 }        # or tau = ..., k = ... instead of phase
    [[neuron]]
    name = "y3"
    kind = "threshold"           # dy/dt = (-y + gain*[I > thresh])/tau
    tau = 0.2                    # s
    gain = 5.0
    thresh = 1.22
    inputs = { y0 = 1.0 }
    [outputs]                    # per leg: the sum that drives its foot
    LF = { y0 = 1.0 }            # (or just "y0")
    [legs]                       # per leg: its leg (hip) neuron
    LF = "y3"
    [targets]                    # optional: intended lag relative to LF, degrees
    LF = 0.0
"""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

from ..core.errors import HexcpgError
from ..core.files import read_toml
from ..core.layout import LEGS
from .network import Circuit
from .neurons import phase_shift_constants
from .turning import spec_with_oscillator_shift, spec_with_turn
from .options import OPTIONS, TURN_MODES
from .spec import CircuitSpec, Oscillator, PhaseShiftNeuron, ThresholdNeuron

_NEURON_KEYS = {"phase_shift": {"name", "kind", "inputs", "phase", "tau", "k"},
                "threshold": {"name", "kind", "inputs", "tau", "gain", "thresh", "bias"}}


def _num(where: str, v, *, positive: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise HexcpgError(f"{where} must be a finite number, got {v!r}")
    if positive and v <= 0:
        raise HexcpgError(f"{where} must be > 0, got {v!r}")
    return float(v)


def _declared(option: str, where: str, v) -> float:
    """A circuit-file value held to the range its option declares (the same
    range and error as the flag and the TOML config)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise HexcpgError(f"{where} must be a finite number, got {v!r}")
    return float(OPTIONS[option].coerce(v, where))


def _terms(where: str, v) -> tuple[tuple[str, float], ...]:
    if isinstance(v, str):
        return ((v, 1.0),)
    if not isinstance(v, dict) or not v:
        raise HexcpgError(f"{where} must be a state name or a table of state = weight")
    return tuple((str(k), _num(f"{where}.{k}", w)) for k, w in v.items())


def spec_from_dict(data: dict, source: str = "circuit") -> CircuitSpec:
    if not isinstance(data, dict):
        raise HexcpgError(f"{source}: not a table")
    unknown = set(data) - {"name", "oscillator", "neuron", "outputs", "legs", "targets"}
    if unknown:
        raise HexcpgError(f"{source}: unknown field {sorted(unknown)[0]!r}")
    osc = data.get("oscillator")
    if not isinstance(osc, dict):
        raise HexcpgError(f"{source}: [oscillator] table is missing")
    bad = set(osc) - {"states", "alpha", "mu", "freq", "omega", "centre"}
    if bad:
        raise HexcpgError(f"oscillator: unknown field {sorted(bad)[0]!r}")
    states = osc.get("states", ["y0", "y1"])
    if not (isinstance(states, list) and len(states) == 2 and all(isinstance(s, str) for s in states)):
        raise HexcpgError("oscillator.states must be a list of two names")
    if "omega" in osc and "freq" in osc:
        raise HexcpgError("oscillator: give freq or omega, not both")
    if "omega" in osc:
        omega = _declared("omega", "oscillator.omega", osc["omega"])
    else:
        omega = 2 * math.pi * _declared("freq", "oscillator.freq", osc.get("freq", 1.25))
    oscillator = Oscillator((states[0], states[1]), _declared("alpha", "oscillator.alpha", osc.get("alpha", 5.0)),
                            _declared("mu", "oscillator.mu", osc.get("mu", 2.25)), omega,
                            _centre(osc.get("centre", [0.0, 0.0])))
    neurons = []
    raw = data.get("neuron", [])
    if not isinstance(raw, list):
        raise HexcpgError(f"{source}: neuron must be an array of tables ([[neuron]])")
    for i, n in enumerate(raw):
        if not isinstance(n, dict):
            raise HexcpgError(f"neuron #{i + 1} must be a table")
        name = n.get("name")
        if not isinstance(name, str) or not name:
            raise HexcpgError(f"neuron #{i + 1}: name is missing")
        where = f"neuron {name!r}"
        kind = n.get("kind")
        if kind not in _NEURON_KEYS:
            raise HexcpgError(f"{where}: kind must be one of {', '.join(_NEURON_KEYS)}, got {kind!r}")
        extra = set(n) - _NEURON_KEYS[kind]
        if extra:
            raise HexcpgError(f"{where}: unknown field {sorted(extra)[0]!r} for kind {kind}")
        inputs = _terms(f"{where}: inputs", n.get("inputs"))
        if kind == "phase_shift":
            if "phase" in n:
                if "tau" in n or "k" in n:
                    raise HexcpgError(f"{where}: give phase or tau and k, not both")
                phase = _num(f"{where}: phase", n["phase"])
                try:
                    tau, k = phase_shift_constants(phase, omega)
                except HexcpgError as e:
                    raise HexcpgError(f"{where}: {e}") from None
                neurons.append(PhaseShiftNeuron(name, inputs, tau, k, phase))
            else:
                if "tau" not in n or "k" not in n:
                    raise HexcpgError(f"{where}: needs phase (degrees) or both tau and k")
                neurons.append(PhaseShiftNeuron(name, inputs, _declared("tau1", f"{where}: tau", n["tau"]),
                                                _num(f"{where}: k", n["k"])))
        else:
            neurons.append(ThresholdNeuron(name, inputs, _declared("tau1", f"{where}: tau", n.get("tau", 0.2)),
                                           _num(f"{where}: gain", n.get("gain", 5.0)),
                                           _declared("thresh", f"{where}: thresh", n.get("thresh", 0.0)),
                                           _num(f"{where}: bias", n.get("bias", 0.0))))
    outputs_raw = data.get("outputs")
    if not isinstance(outputs_raw, dict):
        raise HexcpgError(f"{source}: [outputs] table is missing")
    outputs = {str(leg): _terms(f"outputs.{leg}", v) for leg, v in outputs_raw.items()}
    legs_raw = data.get("legs")
    if not isinstance(legs_raw, dict):
        raise HexcpgError(f"{source}: [legs] table is missing")
    legs = {}
    for leg, v in legs_raw.items():
        if leg not in LEGS:
            raise HexcpgError(f"legs: unknown leg {leg!r} (legs are {', '.join(LEGS)})")
        if not isinstance(v, str):
            raise HexcpgError(f"legs.{leg} must name a threshold neuron")
        legs[leg] = v
    targets_raw = data.get("targets", {})
    if not isinstance(targets_raw, dict):
        raise HexcpgError(f"{source}: [targets] must be a table of leg = degrees")
    bad_legs = sorted(set(targets_raw) - set(LEGS))
    if bad_legs:
        raise HexcpgError(f"targets: unknown leg {bad_legs[0]!r} (legs are {', '.join(LEGS)})")
    targets = {str(k): _num(f"targets.{k}", v) % 360.0 for k, v in targets_raw.items()}
    return CircuitSpec(str(data.get("name", source)), oscillator, tuple(neurons), outputs, legs,
                       targets).validate()


def _centre(v) -> tuple[float, float]:
    if not (isinstance(v, list) and len(v) == 2):
        raise HexcpgError(f"oscillator.centre must be a list of two numbers [y0, y1], got {v!r}")
    return (_num("oscillator.centre", v[0]), _num("oscillator.centre", v[1]))


def apply_overrides(spec: CircuitSpec, **options) -> CircuitSpec:
    """Override oscillator and leg-neuron parameters of a file circuit."""
    for key in ("gait", "phase"):
        if options.get(key) is not None:
            raise HexcpgError(f"{key} applies to the built-in circuits; a circuit file sets its own wiring")
    allowed = {"alpha", "mu", "osc_shift", "freq", "omega", "thresh", "tau1", "gain", "gait", "phase", "turn", "turn_mode"}
    unknown = sorted(k for k, v in options.items() if k not in allowed and v is not None)
    if unknown:
        raise HexcpgError(f"unknown circuit option {unknown[0]!r}")
    o = spec.oscillator
    if options.get("freq") is not None and options.get("omega") is not None:
        raise HexcpgError("give freq or omega, not both")
    omega = options.get("omega")
    if options.get("freq") is not None:
        omega = 2 * math.pi * _declared("freq", "freq", options["freq"])
    if omega is not None:
        spec = spec.retuned(_declared("omega", "omega", omega))
    if any(options.get(k) is not None for k in ("alpha", "mu")):
        spec = replace(spec, oscillator=replace(
            spec.oscillator,
            alpha=_declared("alpha", "alpha", o.alpha if options.get("alpha") is None else options["alpha"]),
            mu=_declared("mu", "mu", o.mu if options.get("mu") is None else options["mu"])))
    if options.get("osc_shift"):
        spec = spec_with_oscillator_shift(spec, _declared("osc_shift", "osc_shift", options["osc_shift"]))
    new = []
    for n in spec.neurons:
        if isinstance(n, ThresholdNeuron):
            given = {field: _declared(name, name, options[name]) for field, name in
                     (("tau", "tau1"), ("gain", "gain"), ("thresh", "thresh")) if options.get(name) is not None}
            n = replace(n, **given)
        new.append(n)
    return replace(spec, neurons=tuple(new)).validate()


def load_circuit(path: str | Path, **options) -> Circuit:
    """A circuit from a TOML file; options (alpha, mu, freq/omega, thresh,
    tau1, gain) override the file's values."""
    p = Path(path)
    data = read_toml(p, "circuit")
    turn, mode = options.pop("turn", None), options.pop("turn_mode", None)
    turn = 0.0 if turn is None else turn
    mode = "amplitude" if mode is None else mode
    if not -1.0 <= _num("turn", turn) <= 1.0:
        raise HexcpgError(f"turn must be in [-1, 1] (positive turns left), got {turn:g}")
    if mode not in TURN_MODES:
        raise HexcpgError(f"turn_mode must be one of {', '.join(TURN_MODES)}, got {mode!r}")
    base = apply_overrides(spec_from_dict(data, p.stem), **options)
    spec = spec_with_turn(base, turn, mode)
    o = spec.oscillator
    thr = [n for n in spec.neurons if isinstance(n, ThresholdNeuron)]
    return Circuit(spec, {"circuit": str(p), "alpha": o.alpha, "mu": o.mu, "centre": list(o.centre), "omega": o.omega,
                          "freq": o.omega / (2 * math.pi), "turn": turn, "turn_mode": mode,
                          "thresh": thr[0].thresh if thr else None, "tau1": thr[0].tau if thr else None},
                   base_spec=base)


def _fmt(v) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    return repr(float(v))


def _terms_toml(terms) -> str:
    return "{ " + ", ".join(f"{_key(s)} = {_fmt(w)}" for s, w in terms) + " }"


def _key(s: str) -> str:
    return s if s.replace("_", "").replace("-", "").isalnum() else _fmt(s)


def spec_to_toml(spec: CircuitSpec) -> str:
    """The circuit as a TOML file that `load_circuit` reads back."""
    o = spec.oscillator
    lines = [f"name = {_fmt(spec.name)}", "", "[oscillator]",
             f"states = [{_fmt(o.states[0])}, {_fmt(o.states[1])}]",
             f"alpha = {_fmt(o.alpha)}", f"mu = {_fmt(o.mu)}", f"omega = {_fmt(o.omega)}"]
    lines += ([f"centre = [{_fmt(o.centre[0])}, {_fmt(o.centre[1])}]"] if any(o.centre) else []) + [""]
    for n in spec.neurons:
        lines += ["[[neuron]]", f"name = {_fmt(n.name)}"]
        if isinstance(n, PhaseShiftNeuron):
            lines.append('kind = "phase_shift"')
            lines += [f"phase = {_fmt(n.phase)}"] if n.phase is not None else \
                     [f"tau = {_fmt(n.tau)}", f"k = {_fmt(n.k)}"]
        else:
            lines += ['kind = "threshold"', f"tau = {_fmt(n.tau)}", f"gain = {_fmt(n.gain)}",
                      f"thresh = {_fmt(n.thresh)}"] + ([f"bias = {_fmt(n.bias)}"] if n.bias else [])
        lines += [f"inputs = {_terms_toml(n.inputs)}", ""]
    lines.append("[outputs]")
    lines += [f"{leg} = {_terms_toml(spec.outputs[leg])}" for leg in LEGS]
    lines += ["", "[legs]"] + [f"{leg} = {_fmt(spec.legs[leg])}" for leg in LEGS]
    if spec.targets:
        lines += ["", "[targets]"] + [f"{leg} = {_fmt(spec.targets[leg])}" for leg in LEGS if leg in spec.targets]
    return "\n".join(lines) + "\n"
