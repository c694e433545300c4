"""Every option of a walk, gathered from the layers that declare them, and
the one place flat options become a validated `WalkConfig`.

Tables: [circuit] (hexcpg.circuit.options and the gait preset),
[mapping] and [controller] (hexcpg.control), [robot] and [physics] (hexcpg.robot.config),
[terrain] (each arena's fields), [run] and [video] (here).  A TOML config
may give an option at the top level or in its own table; anything else is
refused with one line.
"""
from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

from ..circuit import BUILT_IN, make_circuit
from ..circuit.options import OPTIONS as CIRCUIT_OPTIONS
from ..control.mapping import OPTIONS as MAPPING_OPTIONS
from ..control.mapping import MappingConfig
from ..control.feedback import OPTIONS as CONTROLLER_OPTIONS
from ..control.feedback import GAIN_OWNER, ControllerConfig
from ..core.errors import HexcpgError, did_you_mean, finite_number
from ..core.files import read_toml
from ..core.options import TABLES, Option, option, options_of, validate_fields
from ..robot.arenas import TERRAIN_OPTIONS, Arena, make_arena
from ..robot.config import PHYSICS_OPTIONS, ROBOT_OPTIONS, PhysicsConfig, RobotConfig
from ..robot.three_joint import GEOMETRIES
from .presets import GAIT, GAITS, gait_of, preset_circuit_values, preset_mapping
from .schedule import CIRCUIT_KEYS, Keyframe, check_length, resolve_schedule

#: Largest number of physics steps and of trajectory values a walk may
#: need; beyond these it is refused before anything is allocated.
MAX_PHYSICS_STEPS = 5_000_000
MAX_TRAJECTORY_VALUES = 200_000_000


@dataclass(frozen=True, kw_only=True)
class RunConfig:
    """How long and how finely a walk runs and is recorded."""

    duration: float = option(10.0, unit="s", help="simulated time", low=0.0, low_open=True, high=1e5,
                             affects="run")
    warmup: float = option(5.0, unit="s", help="circuit time before the physics starts, so its chains have "
                           "settled", low=0.0, high=1e4, affects="run")
    settle: float | None = option(None, unit="s", help="time excluded from the mean speed and the gait "
                                  "analysis at the start", low=0.0, high=1e5, affects="output",
                                  default_text="2, or a quarter of a shorter run")
    sample_rate: float | None = option(None, unit="Hz", help="trajectory samples per second (must divide "
                                       "the physics rate)", low=0.0, low_open=True, high=1e4, affects="run",
                                       default_text="100, or the physics rate if lower")
    rtol: float = option(1e-6, unit="-", help="circuit solver relative tolerance", low=0.0, low_open=True,
                         high=0.1, affects="run")
    atol: float = option(1e-9, unit="-", help="circuit solver absolute tolerance", low=0.0, low_open=True,
                         high=1.0, affects="run")
    mode: str = option("auto", help="closed (co-simulate), open (targets first, then mujoco.rollout) or auto",
                       choices=("auto", "open", "closed"), affects="output")
    seed: int = option(0, unit="-", help="seed of the start-phase perturbation (0: none)", low=0, high=2**31 - 1,
                       affects="run")
    transition: float = option(1.0, unit="s", help="default blend time of a schedule's keyframes", low=0.0,
                               high=1e4, affects="run", sweep=False)
    retune: bool = option(True, help="re-tune the chains' phase-shift neurons when a schedule changes freq",
                          affects="run", sweep=False)
    turn_schedule: list | None = option(None, unit="s, -", help="turn over time: TIME:VALUE pairs, e.g. "
                                        "0:0,5:0.5,15:-0.5 (linear between points, held after the last)",
                                        affects="run")
    schedule: list | None = option(None, help="gait changes while walking: TIME:key=value,...;TIME:... with "
                                   "keys gait, transition and " + ", ".join(
                                       o.name for o in (*CIRCUIT_OPTIONS.values(), *MAPPING_OPTIONS.values())
                                       if o.schedule) + " (or [[schedule]] tables in a TOML config)",
                                   affects="run")


@dataclass(frozen=True, kw_only=True)
class VideoConfig:
    """The walk's video (output only: it never changes the walk)."""

    video: bool = option(True, help="write walk.mp4", affects="output", sweep=False)
    viewer: bool = option(True, help="write viewer.html (the replay in a browser)", affects="output", sweep=False)
    fps: float = option(30.0, unit="Hz", help="video frames per second", low=0.0, low_open=True, high=240.0,
                        affects="output", sweep=False)
    width: int = option(640, unit="px", help="video width (even)", low=16, high=1920, affects="output",
                        sweep=False)
    height: int = option(480, unit="px", help="video height (even)", low=16, high=1920, affects="output",
                         sweep=False)
    playback_speed: float = option(1.0, unit="-", help="simulated seconds per video second", low=0.01,
                                   high=100.0, affects="output", sweep=False)
    quality: str = option("fast", help="fast (no shadows, reflections or anti-aliasing) or high (MuJoCo's "
                          "full look)", choices=("fast", "high"), affects="output", sweep=False)


RUN_OPTIONS = {o.name: o for o in options_of(RunConfig, "run")}
VIDEO_OPTIONS = {o.name: o for o in options_of(VideoConfig, "video")}
#: Every option of a walk, by name (the registry flags, files, sweeps and
#: schedules are checked against).
OPTIONS: dict[str, Option] = {"gait": GAIT, **CIRCUIT_OPTIONS, **MAPPING_OPTIONS, **CONTROLLER_OPTIONS,
                              **ROBOT_OPTIONS, **TERRAIN_OPTIONS, **PHYSICS_OPTIONS, **RUN_OPTIONS, **VIDEO_OPTIONS}
assert len(OPTIONS) == 1 + len(CIRCUIT_OPTIONS) + len(MAPPING_OPTIONS) + len(CONTROLLER_OPTIONS) + len(ROBOT_OPTIONS) + len(
    TERRAIN_OPTIONS) + len(PHYSICS_OPTIONS) + len(RUN_OPTIONS) + len(VIDEO_OPTIONS), "an option is declared twice"
#: The options a schedule keyframe may set.
SCHEDULE_KEYS = tuple(o.name for o in OPTIONS.values() if o.schedule and o.name != "gait")


def unknown_option(name: str, where: str = "") -> HexcpgError:
    return HexcpgError(f"unknown option {name!r}{' in ' + where if where else ''}{did_you_mean(name, OPTIONS)}")


class CircuitChoice(Mapping):
    """The circuit a walk uses: which one (``circuit``: reference,
    quadrature or a circuit file) and the circuit options given for it, the
    gait preset applied, each validated by its declaration.  An option not
    given is absent and takes the circuit's own default.  Immutable; reads
    as a mapping of option name to value (what ``make_circuit`` takes)."""

    __slots__ = ("_values",)

    def __init__(self, values: Mapping[str, Any]):
        unknown = sorted(set(values) - set(CHOICE_KEYS))
        if unknown:
            raise HexcpgError(f"circuit choice: {unknown[0]!r} is not a circuit option "
                              f"(options: {', '.join(CHOICE_KEYS)})")
        object.__setattr__(self, "_values", {k: v for k, v in values.items() if v is not None})

    def __setattr__(self, name, value):
        raise AttributeError("a CircuitChoice is immutable: make a new one with with_values()")

    def __getitem__(self, key: str) -> Any:
        return self._values[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return f"CircuitChoice({self._values!r})"

    @property
    def kind(self) -> str:
        """reference, quadrature or the circuit file's path."""
        return self._values.get("circuit", "reference")

    @property
    def turn(self) -> float:
        return float(self._values.get("turn", 0.0))

    @property
    def turn_mode(self) -> str:
        return self._values.get("turn_mode", "amplitude")

    def with_values(self, **values) -> "CircuitChoice":
        """A copy with ``values`` set (None removes an option)."""
        return CircuitChoice({**self._values, **values})


#: What a circuit choice may hold: the circuit and the gait, then every circuit option.
CHOICE_KEYS: tuple[str, ...] = ("circuit", "gait", *(k for k in CIRCUIT_OPTIONS if k != "circuit"))


@dataclass(frozen=True)
class WalkConfig:
    """Everything a walk depends on, validated once."""

    circuit: CircuitChoice  # which circuit, and its options (preset applied)
    gait: str | None        # the preset in use (None: common set or a file circuit)
    mapping: MappingConfig
    controller: ControllerConfig
    robot: RobotConfig
    terrain: Arena
    physics: PhysicsConfig
    run: RunConfig
    video: VideoConfig
    schedule: tuple[Keyframe, ...] | None = None

    @property
    def turn_schedule(self):
        return self.run.turn_schedule

    @property
    def retune(self) -> bool:
        return self.run.retune

    def turn_at(self, t):
        """The turn command at time(s) t: linear between schedule points, held outside."""
        if not self.turn_schedule:
            return np.full_like(np.asarray(t, dtype=float), self.circuit.turn)
        ts, vs = zip(*self.turn_schedule)
        return np.interp(t, ts, vs)

    def tables(self) -> dict[str, dict]:
        """The resolved configuration, table by table (what config.toml holds):
        every option's value, so that it reproduces the walk exactly."""
        circ = {"circuit": self.circuit.kind}
        if self.gait is not None and self.circuit.kind in BUILT_IN:
            circ["gait"] = self.gait
        circ.update({k: v for k, v in self.circuit.items() if k in CIRCUIT_OPTIONS and k not in ("circuit", "omega")
                     and v is not None and not (k == "turn" and self.turn_schedule)})
        terrain = {"terrain": self.terrain.name, **asdict(self.terrain)}
        run = {k: v for k, v in asdict(self.run).items() if v is not None and k != "schedule"}
        if self.turn_schedule:
            run["turn_schedule"] = [list(p) for p in self.turn_schedule]
        out = {"circuit": circ, "mapping": self.mapping.as_dict(), "controller": self.controller.as_dict(),
               "robot": asdict(self.robot),
               "terrain": terrain, "physics": asdict(self.physics), "run": run, "video": asdict(self.video)}
        if self.schedule:
            out["schedule"] = [{"time": f.time, "transition": f.transition,
                                **({"gait": f.gait} if f.gait else {}), **f.values} for f in self.schedule]
        return out


def parse_turn_schedule(name: str, value) -> tuple[tuple[float, float], ...]:
    """[[t, v], ...] or "t:v,t:v" -> validated pairs: times increasing, values in [-1, 1]."""
    check_length(name, value)
    if isinstance(value, str):
        pairs = []
        for item in value.replace(" ", "").split(","):
            if item.count(":") != 1:
                raise HexcpgError(f"{name} must be TIME:VALUE pairs separated by commas, got {item!r}")
            try:
                pairs.append([float(x) for x in item.split(":")])
            except ValueError:
                raise HexcpgError(f"{name} must be TIME:VALUE pairs of numbers, got {item!r}") from None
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


def load_config_file(path: str | Path) -> dict:
    """Options from a TOML file: top-level option names, tables named as in
    TABLES holding their own options, and [[schedule]].  A key in the wrong
    table, or given twice, is a one-line error naming both places."""
    p = Path(path)
    data = read_toml(p, "config")
    flat: dict = {}
    where: dict[str, str] = {}

    def put(key: str, value, place: str) -> None:
        name = key.replace("-", "_")
        if name not in OPTIONS:
            raise unknown_option(key, f"{p} {place}")
        if name in flat:
            raise HexcpgError(f"{p}: option {name!r} is given twice ({where[name]} and {place})")
        flat[name], where[name] = value, place

    for key, value in data.items():
        if key in TABLES and isinstance(value, dict):
            for k2, v2 in value.items():
                name = k2.replace("-", "_")
                if name in OPTIONS and OPTIONS[name].table != key:
                    raise HexcpgError(f"{p}: option {name!r} belongs in [{OPTIONS[name].table}], not in [{key}]")
                put(k2, v2, f"[{key}]")
        elif key in TABLES:
            raise HexcpgError(f"{p}: {key} must be a table ([{key}])")
        else:
            put(key, value, "at the top level")
    return flat


def _get(v: dict, name: str):
    return v[name] if v.get(name) is not None else OPTIONS[name].default


def on_seed_robot(body: str | None) -> bool:
    """Whether a walk's body is the seed's robot (the default), whose gait presets bring their own hybrid
    gains and mapping."""
    return (body or "hexapod") == "hexapod"


def own_gains(gait: str | None, body: str | None, controller: str) -> dict[str, float]:
    """The gains of ``controller`` a walk takes unless they are given: its gait's on the seed's robot
    (hexcpg.sim.presets: a preset's hybrid_gains, tuned on that robot), then its built-in body's
    (hexcpg.robot.three_joint: a geometry's controller_gains)."""
    geometry = GEOMETRIES.get(body or "")
    pairs = ((GAITS[gait].hybrid_gains if on_seed_robot(body) and gait in GAITS else ()) +
             (geometry.controller_gains if geometry is not None else ()))
    return {k: v for k, v in pairs if GAIN_OWNER[k] == controller}


def body_gait_values(gait: str | None, body: str | None) -> dict[str, float]:
    """The gait values (thresh, freq, mapping options) a built-in body brings to a gait over its preset's
    (hexcpg.robot.three_joint: a geometry's gait_values); none for the seed's robot."""
    geometry = GEOMETRIES.get(body or "")
    return geometry.values_for(gait) if geometry is not None else {}


def resolve(**options) -> WalkConfig:
    """Validate flat options (names as in `OPTIONS`) into a WalkConfig."""
    for name in options:
        if name not in OPTIONS:
            raise unknown_option(name)
    v = {name: OPTIONS[name].coerce(val) for name, val in options.items()}
    circuit_in = {k: v.get(k) for k in ("gait", *CIRCUIT_OPTIONS) if v.get(k) is not None}
    turn_schedule = None
    if v.get("turn_schedule") is not None:
        turn_schedule = parse_turn_schedule("turn_schedule", v["turn_schedule"])
        if "turn" in circuit_in:
            raise HexcpgError("give turn or turn_schedule, not both")
        circuit_in["turn"] = turn_schedule[0][1]
    gait = gait_of(circuit_in)
    own = body_gait_values(gait, v.get("body"))   # a built-in body's own values for its gait
    circuit = preset_circuit_values(circuit_in, own)
    if gait is not None and circuit.get("circuit", "reference") not in BUILT_IN:
        raise HexcpgError("gait applies to the built-in circuits; a circuit file sets its own wiring")
    controller_in = {k: v[k] for k in CONTROLLER_OPTIONS if v.get(k) is not None}
    driver = controller_in.get("controller", "cpg")
    mapping = preset_mapping({k: v.get(k) for k in MAPPING_OPTIONS}, gait,
                             hybrid_on_seed_robot=driver == "hybrid" and on_seed_robot(v.get("body")),
                             body_values=own)
    frames = None
    if v.get("schedule") is not None:
        if turn_schedule is not None:
            raise HexcpgError("give schedule or turn_schedule, not both (a schedule's keyframes may set turn)")
        frames = resolve_schedule(v["schedule"], circuit, mapping.as_dict(), _get(v, "transition"),
                                  body_values=lambda g: body_gait_values(g, v.get("body")))
        first = frames[0].values
        circuit.update({k: first[k] for k in CIRCUIT_KEYS if k != "osc_shift" or first[k] or "osc_shift" in circuit})
        circuit["gait"] = frames[0].gait
        if frames[0].gait:
            gait = frames[0].gait
        mapping = MappingConfig(**{k: first[k] for k in MAPPING_OPTIONS}).validated()
    # a gait's and a body's own gains for the controller that drives it, where they are not given
    controller_in = {**own_gains(gait, v.get("body"), driver), **controller_in}
    controller = ControllerConfig(**controller_in).validated()
    if controller.controller != "cpg" and (frames is not None or turn_schedule is not None):
        raise HexcpgError(f"schedule and turn_schedule need controller cpg, got controller {controller.controller!r}")
    robot = RobotConfig(**{k: v[k] for k in ROBOT_OPTIONS if v.get(k) is not None}).validated()
    terrain_kw = {k: v[k] for k in TERRAIN_OPTIONS if k != "terrain" and v.get(k) is not None}
    terrain = make_arena(_get(v, "terrain"), **terrain_kw)
    physics = PhysicsConfig(**{k: v[k] for k in PHYSICS_OPTIONS if v.get(k) is not None}).validated()
    run = _run_config(v, physics, turn_schedule, frames)
    video = VideoConfig(**{k: v[k] for k in VIDEO_OPTIONS if v.get(k) is not None})
    validate_fields(video, "video")
    for dim in ("width", "height"):
        if getattr(video, dim) % 2:
            raise HexcpgError(f"{dim} must be an even number of pixels, got {getattr(video, dim)}")
    circuit = CircuitChoice(circuit)
    make_circuit(**circuit)  # circuit options are validated by building the circuit once
    return WalkConfig(circuit=circuit, gait=gait, mapping=mapping, controller=controller, robot=robot, terrain=terrain, physics=physics,
                      run=run, video=video, schedule=frames)


def _run_config(v: dict, physics: PhysicsConfig, turn_schedule, frames) -> RunConfig:
    kw = {f.name: _get(v, f.name) for f in fields(RunConfig)}
    kw["turn_schedule"], kw["schedule"] = turn_schedule, None
    if kw["settle"] is None:
        kw["settle"] = min(2.0, 0.25 * kw["duration"])
    if kw["sample_rate"] is None:
        kw["sample_rate"] = 1.0 / (max(1, round(0.01 / physics.timestep)) * physics.timestep)
    run = RunConfig(**kw)
    if frames and frames[-1].time >= run.duration:
        raise HexcpgError(f"schedule keyframe at {frames[-1].time:g} s is not before the walk's end "
                          f"(duration {run.duration:g} s): it would never take effect")
    if run.settle >= run.duration:
        raise HexcpgError(f"settle ({run.settle:g} s) must be shorter than duration ({run.duration:g} s)")
    steps_per_sample = 1.0 / (run.sample_rate * physics.timestep)
    if steps_per_sample < 1 - 1e-9 or abs(steps_per_sample - round(steps_per_sample)) > 1e-6:
        raise HexcpgError(f"sample_rate must divide the physics rate {1 / physics.timestep:g} Hz "
                          f"(e.g. {1 / physics.timestep / 5:g} Hz), got {run.sample_rate:g}")
    n_steps = run.duration / physics.timestep
    if n_steps > MAX_PHYSICS_STEPS:
        raise HexcpgError(f"duration / timestep = {n_steps:.3g} physics steps; at most {MAX_PHYSICS_STEPS:.0e} "
                          f"(shorten duration or lengthen timestep)")
    values = run.duration * run.sample_rate * 100
    if values > MAX_TRAJECTORY_VALUES:
        raise HexcpgError(f"the trajectory would hold {values:.3g} values ({values * 8 / 2**30:.1f} GiB); at most "
                          f"{MAX_TRAJECTORY_VALUES:.0e}: lower sample_rate or duration")
    return run
