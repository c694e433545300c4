"""Gait presets: the one place a gait name becomes circuit values (phase,
threshold, frequency) and a mapping.  Above the circuit and control
layers, which know no gaits.

Each preset walked the reference robot fastest under constraints (ripple
and tripod: a random search of 300 settings per gait; wave: an Optuna search
of 400, see the README): the foot-lift window
brackets the swing window, straight (heading < 2 deg in 14 s), classified as
that gait with every leg within 10 deg of its target phase, slip ratio
0.6-1.1 (no dragged feet), at least three feet down.  Without a gait, a
given phase runs on the seed study's common set (CircuitOptions' and
MappingConfig's defaults).
"""
from __future__ import annotations

from dataclasses import dataclass

from ..circuit import BUILT_IN, Circuit, make_circuit
from ..control.mapping import MappingConfig
from ..core.errors import HexcpgError
from ..core.options import Option


@dataclass(frozen=True)
class GaitPreset:
    """phase: lag between neighbouring left legs [degrees]; thresh: the leg
    neurons' threshold [state units] (sets the swing fraction); freq:
    stepping frequency [Hz]; mapping: hip_scale, hip_offset, foot_scale,
    foot_offset for this gait."""

    phase: float
    thresh: float
    freq: float
    mapping: dict
    description: str
    #: the hybrid's reflex gains for this gait where they differ from the defaults (tuned on the seed's
    #: robot; a walk of it takes them unless they are given)
    hybrid_gains: tuple[tuple[str, float], ...] = ()
    #: mapping values a hybrid walk of this gait takes on the seed's robot where they differ from
    #: ``mapping`` (given values win): the ripple's higher foot lift over the same lift window
    hybrid_mapping: tuple[tuple[str, float], ...] = ()


GAITS: dict[str, GaitPreset] = {
    # the wave: Optuna's best of 400 (scripts/tune_shared_mapping.py --patterns wave --thresh per-pattern
    # --trials 400 --seed 1); the earlier random-search preset broke the constraints over 14 s
    "wave": GaitPreset(60.0, 1.125, 2.138, {"hip_scale": 0.266, "hip_offset": 0.457, "foot_scale": 0.0470,
                                            "foot_offset": -0.0659}, "metachronal wave: left legs 60 degrees apart",
                       # its rear legs over a gap drop the tail and lift the front feet: the see-saw hold, and
                       # reflexes from Optuna's TPE within a twentieth of each range around a forward search
                       # (scripts/tune_hybrid.py --criterion end --gait wave --terrains gaps --seeds 30 --around
                       # 0.05, training fields 100-129; trial 35 of 40, to 3 significant figures, chosen on
                       # fields 130-189; docs/data/hybrid-gains-wave.json, docs/experiments.md)
                       hybrid_gains=(
                           ("load_feedback", -0.107), ("stumble_force", 0.665), ("stumble_lift", 0.0381),
                           ("stumble_retract", 0.00341), ("stumble_hold", 0.194), ("ground_load", 2.83),
                           ("search_delay", 0.0511), ("search_lift", 0.0275), ("search_retract", -0.695),
                           ("search_hold", 0.159), ("extend_tol", 0.00386), ("support_drop", 0.000149),
                           ("support_tilt", 1.79), ("reflex_tau", 0.0293), ("support_gating", 0.0861),
                           ("support_load", 1.73), ("tip_stumble", 4.35), ("climb_drop", 0.0135),
                           ("heading_gain", 0.979), ("line_gain", 3.9), ("seesaw_shift", 0.7))),
    # the ripple's reflexes: Optuna's TPE over 45 trials on training fields 100-109 (gaps and blocks, the far
    # end in 180 s: scripts/tune_hybrid.py --criterion end --gait ripple --around 0.25, started from a forward
    # search), its second best there taken for doing better on training fields 200-219; docs/data/
    # hybrid-gains-ripple.json
    "ripple": GaitPreset(90.0, 1.208, 1.41, {"hip_scale": 0.287, "hip_offset": 0.953, "foot_scale": 0.0423,
                                             "foot_offset": -0.0594}, "ripple: left legs 90 degrees apart",
                         hybrid_gains=(
                             ("load_feedback", -0.267), ("stumble_force", 0.417), ("stumble_lift", 0.0352),
                             ("stumble_retract", 0.0143), ("stumble_hold", 0.221), ("ground_load", 2.69),
                             ("search_delay", 0.057), ("search_lift", 0.0355), ("search_retract", -0.538),
                             ("search_hold", 0.233), ("extend_tol", 0.00205), ("support_drop", 0.000447),
                             ("support_tilt", 1.59), ("reflex_tau", 0.0264), ("support_gating", 0.145),
                             ("support_load", 0.118), ("tip_stumble", 3.18), ("climb_drop", 0.0156),
                             ("heading_gain", 1.24), ("line_gain", 3.15)),
                         # the foot target leaves the slide's bottom (-0.02 m) at the same output (0.931)
                         # and rises faster: 32 mm of lift, not 22 (docs/data/hybrid-gains-ripple.json)
                         hybrid_mapping=(("foot_scale", 0.06), ("foot_offset", -0.0759))),
    "tripod": GaitPreset(180.0, 0.548, 1.873, {"hip_scale": 0.477, "hip_offset": 1.690, "foot_scale": 0.0226,
                                               "foot_offset": -0.0197},
                         "alternating tripod {LF, LR, RM} / {LM, RR, RF}"),
}
DEFAULT_GAIT = "tripod"
#: The seed study's one mapping for all gaits.
COMMON_MAPPING = MappingConfig().as_dict()

GAIT = Option("gait", "circuit", str, None, help="gait preset: " + ", ".join(
    f"{n} ({p.phase:g} deg)" for n, p in GAITS.items()) + "; brings its phase, thresh, freq and mapping (a "
    "built-in body may bring its own thresh, freq and mapping for a gait: phantomx's ripple)",
    choices=tuple(GAITS), affects="circuit", schedule=True,
    default_text=f"{DEFAULT_GAIT} for the built-in circuits unless a phase is given")


def preset_circuit_values(options: dict, body_values: dict | None = None) -> dict:
    """Circuit options with a gait's values filled in: the gait is
    ``options['gait']``, or tripod for a built-in circuit given neither gait
    nor phase; ``body_values``: the walk's body's own values for that gait
    (a three-joint body's gait_values: thresh, freq) over the preset's.
    Explicit values win; a phase other than the gait's drops the gait's
    label (the circuit is then that phase, not the named gait)."""
    out = {k: v for k, v in options.items() if v is not None}
    kind = out.get("circuit", "reference")
    gait = out.get("gait")
    if gait is None and "phase" not in out and kind in BUILT_IN:
        gait = DEFAULT_GAIT
    if gait is None:
        return out
    if gait not in GAITS:
        raise HexcpgError(f"gait must be one of {', '.join(GAITS)}, got {gait!r}")
    if kind not in BUILT_IN:
        raise HexcpgError("gait applies to the built-in circuits; a circuit file sets its own wiring")
    p, own = GAITS[gait], body_values or {}
    label = gait if out.get("phase", p.phase) == p.phase else None
    out.update(gait=label, phase=out.get("phase", p.phase), thresh=out.get("thresh", own.get("thresh", p.thresh)))
    if "freq" not in out and "omega" not in out:
        out["freq"] = own.get("freq", p.freq)
    return out


def preset_mapping(options: dict, gait: str | None, *, hybrid_on_seed_robot: bool = False,
                   body_values: dict | None = None) -> MappingConfig:
    """The mapping: the gait's preset (else the common set), for a hybrid walk of the seed's robot
    changed by the gait's hybrid_mapping, then by the body's own values for the gait (``body_values``:
    a three-joint body's gait_values, its mapping options), with explicit values winning."""
    base = dict(GAITS[gait].mapping) if gait in GAITS else dict(COMMON_MAPPING)
    if hybrid_on_seed_robot and gait in GAITS:
        base.update(GAITS[gait].hybrid_mapping)
    if gait in GAITS:
        base.update({k: v for k, v in (body_values or {}).items() if k in base})
    given = {k: v for k, v in options.items() if k in COMMON_MAPPING and v is not None}
    return MappingConfig(**{**base, **given}).validated()


def gait_of(options: dict) -> str | None:
    """The gait whose preset a walk uses (tripod by default for built-in circuits)."""
    if options.get("gait") is not None:
        return options["gait"]
    if options.get("phase") is None and options.get("circuit", "reference") in BUILT_IN:
        return DEFAULT_GAIT
    return None


def circuit_with_preset(circuit: str = "reference", **options) -> Circuit:
    """A circuit with its gait preset applied (``gait="wave"``, or tripod by default)."""
    return make_circuit(**preset_circuit_values({"circuit": circuit, **options}))


def reference_circuit(**options) -> Circuit:
    """The seed's circuit; options as `hexcpg.circuit.CircuitOptions`
    plus ``gait`` (wave, ripple, tripod; tripod when neither gait nor phase is given)."""
    return circuit_with_preset("reference", **options)


def quadrature_circuit(**options) -> Circuit:
    """The quadrature circuit (investigation 6); options as `reference_circuit`."""
    return circuit_with_preset("quadrature", **options)
