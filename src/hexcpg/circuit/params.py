"""Circuit options (what ``hexcpg cpg`` and ``hexcpg walk`` accept) and gait presets."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from ..errors import HexcpgError, finite_number, positive


@dataclass(frozen=True)
class GaitPreset:
    """phase: lag between neighbouring left legs [degrees]; thresh: the leg
    neurons' threshold [state units], which sets the swing fraction."""

    phase: float
    thresh: float
    description: str


#: The seed's three gaits.  One threshold for all: with mu = 2.25 (radius
#: 1.5) a threshold of 1.22 turns the drive on for acos(1.22/1.5)/pi = 20 %
#: of the cycle, the swing window the robot's defaults were tuned with.
GAITS: dict[str, GaitPreset] = {
    "wave": GaitPreset(60.0, 1.22, "metachronal wave: left legs 60 degrees apart"),
    "ripple": GaitPreset(90.0, 1.22, "ripple: left legs 90 degrees apart"),
    "tripod": GaitPreset(180.0, 1.22, "alternating tripod {LF, LR, RM} / {LM, RR, RF}"),
}


@dataclass(frozen=True)
class CpgOptions:
    """Options of the built-in circuits.

    gait: preset name (wave, ripple, tripod); phase: lag between neighbouring
    left legs [degrees, 0 <= phase < 360], overrides the gait's; alpha: rate
    of approach to the limit cycle [1/s]; mu: squared limit-cycle radius
    [state units^2]; freq: stepping frequency [Hz] (omega = 2 pi freq);
    thresh: leg-neuron threshold [state units] (default: the gait's);
    tau1: leg-neuron time constant [s]; gain: leg-neuron drive level [-].
    """

    gait: str | None = "tripod"
    phase: float | None = None
    alpha: float = 5.0
    mu: float = 2.25
    freq: float = 1.25
    thresh: float | None = None
    tau1: float = 0.2
    gain: float = 5.0

    @property
    def omega(self) -> float:
        return 2.0 * math.pi * self.freq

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
        return self.preset.thresh if self.preset else GAITS["tripod"].thresh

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
        kw = {k: v for k, v in kw.items() if v is not None or k in ("phase", "thresh", "gait")}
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
        positive("freq", self.freq, "Hz")
        positive("tau1", self.tau1, "s")
        finite_number("gain", self.gain)
        if self.thresh is not None:
            finite_number("thresh", self.thresh)
        return self
