"""Circuit options (what ``hexcpg cpg`` and ``hexcpg walk`` accept) and gait presets."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from ..errors import HexcpgError, finite_number, positive


@dataclass(frozen=True)
class GaitPreset:
    """phase: lag between neighbouring left legs [degrees]; thresh: the leg
    neurons' threshold [state units] (sets the swing fraction); freq:
    stepping frequency [Hz]; mapping: the robot's joint mapping for this gait
    (hip_scale, hip_offset, foot_scale, foot_offset; see hexcpg.control)."""

    phase: float
    thresh: float
    freq: float
    mapping: dict
    description: str


#: The seed's three gaits, each with the frequency, threshold and mapping
#: that walked the reference robot fastest under constraints (a random
#: search of 300 settings per gait, see the README): the foot-lift window
#: brackets the swing window, straight (heading < 2 deg in 14 s), classified
#: as that gait with every leg within 10 deg of its target phase, slip ratio
#: 0.6-1.1 (no dragged feet), at least three feet down.  The seed's study
#: set, one mapping for all gaits, is COMMON_MAPPING with thresh 1.22 and
#: freq 1.25 (used when a phase is given without a gait).
COMMON_MAPPING = {"hip_scale": 0.277, "hip_offset": 1.21, "foot_scale": 0.028, "foot_offset": -0.040}
#: Used when a phase is given without a gait (e.g. a phase scan).
COMMON_FREQ, COMMON_THRESH = 1.25, 1.22
GAITS: dict[str, GaitPreset] = {
    "wave": GaitPreset(60.0, 1.227, 1.919, {"hip_scale": 0.326, "hip_offset": 0.683, "foot_scale": 0.0366,
                                            "foot_offset": -0.0549}, "metachronal wave: left legs 60 degrees apart"),
    "ripple": GaitPreset(90.0, 1.208, 1.41, {"hip_scale": 0.287, "hip_offset": 0.953, "foot_scale": 0.0423,
                                             "foot_offset": -0.0594}, "ripple: left legs 90 degrees apart"),
    "tripod": GaitPreset(180.0, 0.548, 1.873, {"hip_scale": 0.477, "hip_offset": 1.690, "foot_scale": 0.0226,
                                               "foot_offset": -0.0197},
                         "alternating tripod {LF, LR, RM} / {LM, RR, RF}"),
}


@dataclass(frozen=True)
class CpgOptions:
    """Options of the built-in circuits.

    With neither gait nor phase the gait is tripod; with a phase and no gait
    the common settings (COMMON_FREQ, COMMON_THRESH) apply.
    gait: preset name (wave, ripple, tripod); phase: lag between neighbouring
    left legs [degrees, 0 <= phase < 360], overrides the gait's; alpha: rate
    of approach to the limit cycle [1/s]; mu: squared limit-cycle radius
    [state units^2]; freq: stepping frequency [Hz] (omega = 2 pi freq;
    default: the gait's); thresh: leg-neuron threshold [state units]
    (default: the gait's);
    tau1: leg-neuron time constant [s]; gain: leg-neuron drive level [-];
    turn: steering command in [-1, 1] (positive turns left, counter-clockwise
    seen from above); turn_mode: how the inner side's leg neurons see their
    drive, see :mod:`hexcpg.circuit.turning`; tuning_freq: the frequency the
    phase-shift neurons are tuned for [Hz] (default: freq; a chain tuned for
    another frequency lags by other than its target).
    """

    gait: str | None = None
    phase: float | None = None
    alpha: float = 5.0
    mu: float = 2.25
    freq: float | None = None
    thresh: float | None = None
    tau1: float = 0.2
    gain: float = 5.0
    turn: float = 0.0
    turn_mode: str = "amplitude"
    tuning_freq: float | None = None

    @property
    def frequency(self) -> float:
        """Stepping frequency used [Hz]: freq, else the gait's, else tripod's."""
        if self.freq is not None:
            return self.freq
        return self.preset.freq if self.preset else COMMON_FREQ

    @property
    def omega(self) -> float:
        return 2.0 * math.pi * self.frequency

    @property
    def tuning_omega(self) -> float:
        return 2.0 * math.pi * (self.tuning_freq if self.tuning_freq is not None else self.frequency)

    @property
    def preset(self) -> GaitPreset | None:
        return GAITS.get(self.gait) if self.gait else None

    @property
    def lag(self) -> float:
        """The phase between neighbouring left legs actually used [degrees]."""
        if self.phase is not None:
            return self.phase
        return self.preset.phase if self.preset else GAITS["tripod"].phase

    @property
    def threshold(self) -> float:
        if self.thresh is not None:
            return self.thresh
        return self.preset.thresh if self.preset else COMMON_THRESH

    @classmethod
    def from_kwargs(cls, **kw) -> "CpgOptions":
        """Validated options; ``omega`` [rad/s] is accepted instead of ``freq``."""
        known = {f.name for f in fields(cls)}
        if "omega" in kw:
            omega = kw.pop("omega")
            if omega is not None:
                if kw.get("freq") is not None:
                    raise HexcpgError("give freq or omega, not both")
                kw["freq"] = positive("omega", omega, "rad/s") / (2.0 * math.pi)
        unknown = sorted(set(kw) - known)
        if unknown:
            raise HexcpgError(f"unknown circuit option {unknown[0]!r} (known: {', '.join(sorted(known | {'omega'}))})")
        kw = {k: v for k, v in kw.items() if v is not None or k in ("phase", "thresh", "gait", "freq", "tuning_freq")}
        if kw.get("gait") is None and kw.get("phase") is None:
            kw["gait"] = "tripod"  # the default gait
        opts = cls(**kw)
        return opts.validated()

    def validated(self) -> "CpgOptions":
        if self.gait is not None and self.gait not in GAITS:
            raise HexcpgError(f"gait must be one of {', '.join(GAITS)}, got {self.gait!r}")
        if self.phase is not None:
            p = finite_number("phase", self.phase)
            if not 0.0 <= p < 360.0:
                raise HexcpgError(f"phase must be in [0, 360) degrees, got {p:g}")
        positive("alpha", self.alpha)
        positive("mu", self.mu)
        if self.freq is not None:
            positive("freq", self.freq, "Hz")
        if self.tuning_freq is not None:
            positive("tuning_freq", self.tuning_freq, "Hz")
        positive("tau1", self.tau1, "s")
        finite_number("gain", self.gain)
        if self.thresh is not None:
            finite_number("thresh", self.thresh)
        t = finite_number("turn", self.turn)
        if not -1.0 <= t <= 1.0:
            raise HexcpgError(f"turn must be in [-1, 1] (positive turns left), got {t:g}")
        from .turning import TURN_MODES
        if self.turn_mode not in TURN_MODES:
            raise HexcpgError(f"turn_mode must be one of {', '.join(TURN_MODES)}, got {self.turn_mode!r}")
        return self
