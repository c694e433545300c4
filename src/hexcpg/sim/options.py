"""Every option of a walk, in one table: CLI flags, TOML keys, keyword
arguments and sweep parameters all use these names."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..circuit.params import GAITS
from ..control.mapping import MappingConfig
from ..errors import HexcpgError, finite_number, positive
from ..robot.config import TERRAINS, PhysicsConfig, RobotConfig, TerrainConfig


@dataclass(frozen=True)
class Option:
    name: str
    type: type
    default: Any
    help: str
    choices: tuple | None = None
    group: str = "run"


CIRCUIT_OPTIONS = [
    Option("circuit", str, "reference", "reference, quadrature or FILE.toml", group="circuit"),
    Option("gait", str, None, "wave (60 deg), ripple (90 deg) or tripod (180 deg); default tripod",
           tuple(GAITS), group="circuit"),
    Option("phase", float, None, "lag between neighbouring left legs [degrees, 0 <= phase < 360]", group="circuit"),
    Option("alpha", float, None, "Hopf rate of approach to the limit cycle [1/s] (default 5)", group="circuit"),
    Option("mu", float, None, "Hopf squared limit-cycle radius (default 2.25)", group="circuit"),
    Option("freq", float, None, "stepping frequency [Hz] (default: the gait's preset)", group="circuit"),
    Option("omega", float, None, "oscillator angular frequency [rad/s] (instead of freq)", group="circuit"),
    Option("thresh", float, None, "leg-neuron threshold; sets the swing fraction (default: the gait's preset)",
           group="circuit"),
    Option("tau1", float, None, "leg-neuron time constant [s] (default 0.2)", group="circuit"),
    Option("turn", float, None, "steering command in [-1, 1]: 0 straight, > 0 turns left (counter-clockwise), "
           "< 0 right (default 0)", group="circuit"),
    Option("turn_mode", str, None, "amplitude (inner legs' strokes shrink) or reverse (inner legs step "
           "backwards beyond |turn| = 0.5) (default amplitude)", ("amplitude", "reverse"), group="circuit"),
    Option("schedule", dict, None, "gait changes while walking: TIME:key=value,...;TIME:... with keys gait, "
           "phase, freq, thresh, turn, hip_scale, hip_offset, foot_scale, foot_offset, transition "
           "(or [[schedule]] tables in a TOML config)", group="circuit"),
    Option("transition", float, 1.0, "default blend time of a schedule's keyframes [s]", group="circuit"),
    Option("retune", bool, True, "re-tune the chains' phase-shift neurons when a schedule changes freq", group="circuit"),
    Option("turn_schedule", list, None, "turn over time: TIME:VALUE pairs, e.g. 0:0,5:0.5,15:-0.5 "
           "(linear between points, held after the last) [s]", group="circuit"),
]
MAPPING_OPTIONS = [
    Option("hip_scale", float, None, "hip target = hip_scale * (y_leg - hip_offset) [rad per unit] "
           "(default: the gait's preset)", group="mapping"),
    Option("hip_offset", float, None, "leg-neuron level at the hip's centre", group="mapping"),
    Option("foot_scale", float, None, "foot target = foot_offset + foot_scale * y_out [m per unit]", group="mapping"),
    Option("foot_offset", float, None, "foot target offset [m] (+z lifts)", group="mapping"),
]
TERRAIN_OPTIONS = [
    Option("terrain", str, "flat", "flat, ramp or steps", TERRAINS, group="terrain"),
    Option("terrain_start", float, TerrainConfig.start, "x where the ramp or steps begin [m]", group="terrain"),
    Option("slope", float, TerrainConfig.slope, "ramp incline [degrees, 0 <= slope < 45]", group="terrain"),
    Option("ramp_length", float, TerrainConfig.ramp_length, "ramp length along the slope [m]", group="terrain"),
    Option("step_height", float, TerrainConfig.step_height, "height of each step [m]", group="terrain"),
    Option("step_depth", float, TerrainConfig.step_depth, "depth of each step [m]", group="terrain"),
    Option("steps", int, TerrainConfig.steps, "number of steps", group="terrain"),
    Option("ground_friction", float, TerrainConfig.friction, "friction of the ground and obstacles", group="terrain"),
]
PHYSICS_OPTIONS = [
    Option("timestep", float, PhysicsConfig.timestep, "physics timestep [s] (0 < dt <= 0.02)", group="physics"),
    Option("solref", float, PhysicsConfig.solref_timeconst, "contact stiffness time constant [s]", group="physics"),
    Option("friction", float, RobotConfig.friction, "friction of the feet", group="physics"),
    Option("integrator", str, PhysicsConfig.integrator, "MuJoCo integrator", ("implicitfast", "implicit", "euler", "rk4"),
           group="physics"),
]
RUN_OPTIONS = [
    Option("duration", float, 10.0, "simulated time [s]"),
    Option("warmup", float, 5.0, "circuit time before the physics starts, so its chains have settled [s]"),
    Option("settle", float, None, "time excluded from the mean speed and the gait analysis at the start "
           "[s] (default 2, or a quarter of a shorter run)"),
    Option("sample_rate", float, None, "trajectory samples per second [Hz] (default 100, or the physics rate if lower)"),
    Option("rtol", float, 1e-6, "circuit solver relative tolerance"),
    Option("atol", float, 1e-9, "circuit solver absolute tolerance"),
    Option("mode", str, "auto", "closed (co-simulate), open (targets first, then mujoco.rollout) or auto",
           ("auto", "open", "closed")),
    Option("seed", int, 0, "seed of the start-phase perturbation (0: none)"),
]
VIDEO_OPTIONS = [
    Option("video", bool, True, "write walk.mp4", group="video"),
    Option("fps", float, 30.0, "video frames per second", group="video"),
    Option("width", int, 640, "video width [pixels]", group="video"),
    Option("height", int, 480, "video height [pixels]", group="video"),
    Option("playback_speed", float, 1.0, "simulated seconds per video second", group="video"),
    Option("quality", str, "fast", "fast (no shadows, reflections or anti-aliasing) or high (MuJoCo's full look)",
           ("fast", "high"), group="video"),
]
ALL_OPTIONS = CIRCUIT_OPTIONS + MAPPING_OPTIONS + TERRAIN_OPTIONS + PHYSICS_OPTIONS + RUN_OPTIONS + VIDEO_OPTIONS
OPTIONS = {o.name: o for o in ALL_OPTIONS}


@dataclass(frozen=True, kw_only=True)
class RunConfig:
    """duration, warmup, settle [s]; sample_rate [Hz]; circuit solver tolerances;
    mode (auto/open/closed); seed of a start-phase perturbation (0 = none)."""

    duration: float = 10.0
    warmup: float = 5.0
    settle: float = 2.0
    sample_rate: float = 100.0
    rtol: float = 1e-6
    atol: float = 1e-9
    mode: str = "auto"
    seed: int = 0


@dataclass(frozen=True, kw_only=True)
class VideoConfig:
    video: bool = True
    fps: float = 30.0
    width: int = 640
    height: int = 480
    playback_speed: float = 1.0
    quality: str = "fast"


@dataclass(frozen=True)
class WalkConfig:
    """Everything a walk depends on, validated once."""

    circuit: dict
    mapping: MappingConfig
    robot: RobotConfig
    terrain: TerrainConfig
    physics: PhysicsConfig
    run: RunConfig
    video: VideoConfig
    turn_schedule: tuple | None = None
    schedule: tuple | None = None
    retune: bool = True

    def as_dict(self) -> dict:
        from dataclasses import asdict
        return {"circuit": dict(self.circuit), "mapping": asdict(self.mapping), "robot": asdict(self.robot),
                "terrain": asdict(self.terrain), "physics": asdict(self.physics), "run": asdict(self.run),
                "video": asdict(self.video),
                "turn_schedule": [list(p) for p in self.turn_schedule] if self.turn_schedule else None,
                "schedule": [{"time": f.time, "transition": f.transition, "gait": f.gait, **f.values}
                             for f in self.schedule] if self.schedule else None, "retune": self.retune}

    def turn_at(self, t):
        """The turn command at time(s) t: linear between schedule points, held outside."""
        import numpy as np
        if not self.turn_schedule:
            return np.full_like(np.asarray(t, dtype=float), float(self.circuit.get("turn", 0.0)))
        ts, vs = zip(*self.turn_schedule)
        return np.interp(t, ts, vs)


def parse_schedule(name: str, value) -> tuple[tuple[float, float], ...]:
    """[[t, v], ...] or "t:v,t:v" -> validated pairs: times increasing, values in [-1, 1]."""
    if isinstance(value, str):
        pairs = []
        for item in value.replace(" ", "").split(","):
            if item.count(":") != 1:
                raise HexcpgError(f"{name} must be TIME:VALUE pairs separated by commas, got {item!r}")
            pairs.append(item.split(":"))
        value = pairs
    if not isinstance(value, (list, tuple)) or not value:
        raise HexcpgError(f"{name} must be a non-empty list of [time, value] pairs")
    out = []
    for i, pair in enumerate(value):
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise HexcpgError(f"{name}[{i}] must be a [time, value] pair, got {pair!r}")
        t, v = finite_number(f"{name}[{i}] time", pair[0]), finite_number(f"{name}[{i}] value", pair[1])
        if t < 0:
            raise HexcpgError(f"{name}[{i}] time must be >= 0 s, got {t:g}")
        if out and t <= out[-1][0]:
            raise HexcpgError(f"{name} times must increase: {t:g} s follows {out[-1][0]:g} s")
        if not -1.0 <= v <= 1.0:
            raise HexcpgError(f"{name}[{i}] value must be in [-1, 1], got {v:g}")
        out.append((t, v))
    return tuple(out)


def _coerce(opt: Option, value):
    if value is None:
        return None
    if opt.type is dict:  # a schedule: checked against the circuit in resolve()
        return value
    if opt.type is list:
        return parse_schedule(opt.name, value)
    if opt.type is bool:
        if isinstance(value, bool):
            return value
        raise HexcpgError(f"{opt.name} must be true or false, got {value!r}")
    if opt.type is int:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or int(value) != value:
            raise HexcpgError(f"{opt.name} must be a whole number, got {value!r}")
        return int(value)
    if opt.type is float:
        return finite_number(opt.name, value)
    if not isinstance(value, str):
        raise HexcpgError(f"{opt.name} must be a string, got {value!r}")
    if opt.choices and value not in opt.choices:
        raise HexcpgError(f"{opt.name} must be one of {', '.join(opt.choices)}, got {value!r}")
    return value


def load_config_file(path: str | Path) -> dict:
    """Options from a TOML file: top-level keys, or tables whose keys are
    option names (e.g. [circuit], [mapping]); dashes or underscores."""
    from ..io import read_toml
    p = Path(path)
    data = read_toml(p, "config")
    flat: dict = {}
    for k, v in data.items():
        if isinstance(v, dict) and (k.replace("-", "_") not in OPTIONS or OPTIONS[k.replace("-", "_")].type is not dict):
            for k2, v2 in v.items():
                flat[k2.replace("-", "_")] = v2
        else:
            flat[k.replace("-", "_")] = v
    return flat


def resolve(**options) -> WalkConfig:
    """Validate flat options (names as in :data:`OPTIONS`) into a WalkConfig."""
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise HexcpgError(f"unknown option {unknown[0]!r}")
    v = {name: _coerce(OPTIONS[name], val) for name, val in options.items()}
    get = lambda name: v[name] if v.get(name) is not None else OPTIONS[name].default  # noqa: E731
    circuit = {o.name: v.get(o.name) for o in CIRCUIT_OPTIONS if v.get(o.name) is not None
               and o.name not in ("turn_schedule", "schedule", "transition", "retune")}
    schedule = v.get("turn_schedule")
    if schedule is not None and "turn" in circuit:
        raise HexcpgError("give turn or turn_schedule, not both")
    if schedule is not None:
        circuit["turn"] = schedule[0][1]
    circuit.setdefault("circuit", "reference")
    if circuit["circuit"] in ("reference", "quadrature") and "gait" not in circuit and "phase" not in circuit:
        circuit["gait"] = "tripod"
    # a gait preset carries its own mapping; explicit options win
    preset = GAITS.get(circuit.get("gait")) if circuit["circuit"] in ("reference", "quadrature") else None
    base = dict(preset.mapping) if preset else {}
    mapping = MappingConfig(**{**base, **{o.name: v[o.name] for o in MAPPING_OPTIONS if v.get(o.name) is not None}}
                            ).validated()
    frames = None
    if v.get("schedule") is not None:
        from dataclasses import asdict

        from .schedule import MAPPING_KEYS, resolve_schedule
        if schedule is not None:
            raise HexcpgError("give schedule or turn_schedule, not both (a schedule's keyframes may set turn)")
        frames = resolve_schedule(v["schedule"], circuit, asdict(mapping), get("transition"))
        first = frames[0].values
        circuit.update(phase=first["phase"], freq=first["freq"], thresh=first["thresh"], turn=first["turn"])
        if frames[0].gait:
            circuit["gait"] = frames[0].gait
        mapping = MappingConfig(**{k: first[k] for k in MAPPING_KEYS}).validated()
    robot = RobotConfig(friction=get("friction")).validated()
    terrain = TerrainConfig(kind=get("terrain"), start=get("terrain_start"), slope=get("slope"),
                            ramp_length=get("ramp_length"), step_height=get("step_height"),
                            step_depth=get("step_depth"), steps=get("steps"),
                            friction=get("ground_friction")).validated()
    physics = PhysicsConfig(timestep=get("timestep"), solref_timeconst=get("solref"),
                            integrator=get("integrator")).validated()
    run_kw = {o.name: get(o.name) for o in RUN_OPTIONS}
    if run_kw["settle"] is None:
        run_kw["settle"] = min(2.0, 0.25 * run_kw["duration"])
    if run_kw["sample_rate"] is None:
        run_kw["sample_rate"] = 1.0 / (max(1, round(0.01 / physics.timestep)) * physics.timestep)
    run = RunConfig(**run_kw)
    positive("duration", run.duration, "s")
    if run.warmup < 0 or run.settle < 0:
        raise HexcpgError("warmup and settle must be >= 0 s")
    if run.settle >= run.duration:
        raise HexcpgError(f"settle ({run.settle:g} s) must be shorter than duration ({run.duration:g} s)")
    positive("sample_rate", run.sample_rate, "Hz")
    steps_per_sample = 1.0 / (run.sample_rate * physics.timestep)
    if steps_per_sample < 1 - 1e-9 or abs(steps_per_sample - round(steps_per_sample)) > 1e-6:
        raise HexcpgError(f"sample_rate must divide the physics rate {1 / physics.timestep:g} Hz "
                          f"(e.g. {1 / physics.timestep / 5:g} Hz), got {run.sample_rate:g}")
    positive("rtol", run.rtol)
    positive("atol", run.atol)
    video = VideoConfig(**{o.name: get(o.name) for o in VIDEO_OPTIONS})
    positive("fps", video.fps)
    positive("playback_speed", video.playback_speed)
    for dim in ("width", "height"):
        val = getattr(video, dim)
        if not 16 <= val <= 1920 or val % 2:
            raise HexcpgError(f"{dim} must be an even number of pixels in [16, 1920], got {val}")
    # circuit options are validated by building the circuit once
    from ..circuit import make_circuit
    make_circuit(**circuit)
    return WalkConfig(circuit, mapping, robot, terrain, physics, run, video, schedule, frames, get("retune"))
