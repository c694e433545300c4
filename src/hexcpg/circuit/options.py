"""The circuit's options (what ``hexcpg cpg`` and ``hexcpg walk`` accept in
the [circuit] table), declared once here.

The circuit layer knows no gaits: a gait preset (``hexcpg.sim.presets``)
fills in phase, freq and thresh before a circuit is built.  Without them the
circuit's own defaults apply: the tripod's lag (180 degrees) at the seed
study's common settings (COMMON_FREQ, COMMON_THRESH).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from ..core.errors import HexcpgError
from ..core.options import Option, option, options_of, validate_fields

#: The seed study's settings shared by all gaits (used when a phase is given
#: without a gait, e.g. a phase scan).
COMMON_FREQ, COMMON_THRESH, DEFAULT_PHASE = 1.25, 1.22, 180.0
TURN_MODES = ("amplitude", "reverse")
#: Highest stepping frequency [Hz] and rate of approach [1/s] accepted: the
#: robot's hips (5 rad/s) cannot follow faster, and a stiffer oscillator
#: only costs solver steps.
MAX_FREQ, MAX_ALPHA, MAX_MU, MAX_SHIFT = 20.0, 1000.0, 100.0, 10.0
#: Lowest stepping frequency [Hz]: a 100 s stride; slower only freezes the
#: legs for the whole walk (a frequency of 1e-300 Hz was accepted before).
MIN_FREQ = 0.01


@dataclass(frozen=True, kw_only=True)
class CircuitOptions:
    """Options of the built-in circuits (a circuit file takes the
    oscillator and leg-neuron ones as overrides)."""

    circuit: str = option("reference", help="reference (the seed's 23-state circuit), quadrature "
                          "(investigation 6: phases as weighted sums of y0 and y1) or FILE.toml", affects="circuit",
                          sweep=True)
    phase: float | None = option(None, unit="deg", help="lag between neighbouring left legs", low=0.0,
                                 high=360.0, high_open=True, affects="circuit", schedule=True,
                                 default_text="the gait's, else 180")
    alpha: float = option(5.0, unit="1/s", help="Hopf rate of approach to the limit cycle", low=0.0,
                          low_open=True, high=MAX_ALPHA, affects="circuit")
    mu: float = option(2.25, unit="unit^2", help="Hopf squared limit-cycle radius", low=0.0, low_open=True,
                       high=MAX_MU, affects="circuit")
    osc_shift: float = option(0.0, unit="unit", help="steering by the oscillator: moves the Hopf limit "
                              "cycle's centre by this much away from the left legs' mean phase (quadrature "
                              "circuit; the side it turns to depends on the gait, see the turning docs)", low=-MAX_SHIFT, high=MAX_SHIFT, affects="circuit")
    freq: float | None = option(None, unit="Hz", help="stepping frequency (omega = 2 pi freq)", low=MIN_FREQ,
                                high=MAX_FREQ, affects="circuit", schedule=True,
                                default_text=f"the gait's, else {COMMON_FREQ:g}")
    omega: float | None = option(None, unit="rad/s", help="oscillator angular frequency (instead of freq)",
                                 low=2 * math.pi * MIN_FREQ, high=2 * math.pi * MAX_FREQ, affects="circuit",
                                 default_text="2 pi freq")
    thresh: float | None = option(None, unit="unit", help="leg-neuron threshold; sets the swing fraction",
                                  low=-100.0, high=100.0, affects="circuit", schedule=True,
                                  default_text=f"the gait's, else {COMMON_THRESH:g}")
    tau1: float = option(0.2, unit="s", help="leg-neuron time constant", low=0.0, low_open=True, high=100.0,
                         affects="circuit")
    gain: float = option(5.0, unit="-", help="leg-neuron drive level (5 in the seed)", low=0.0, low_open=True,
                         high=1000.0, affects="circuit")
    turn: float = option(0.0, unit="-", help="steering by the leg neurons (the inner side's "
                         "drive is scaled; the oscillator is untouched): 0 straight, > 0 turns left "
                         "(counter-clockwise), < 0 right", low=-1.0, high=1.0, affects="circuit", schedule=True)
    turn_mode: str = option("amplitude", help="amplitude (inner legs' strokes shrink) or reverse (inner legs "
                            "step backwards beyond |turn| = 0.5)", choices=TURN_MODES, affects="circuit")
    #: not options: the preset's name (a label) and the frequency the chains
    #: are tuned for (schedules that keep the first tuning)
    gait: str | None = option(None, flag=False)
    tuning_freq: float | None = option(None, flag=False)

    @property
    def frequency(self) -> float:
        """Stepping frequency used [Hz]: freq, else COMMON_FREQ."""
        return self.freq if self.freq is not None else COMMON_FREQ

    @property
    def omega_used(self) -> float:
        return 2.0 * math.pi * self.frequency

    @property
    def tuning_omega(self) -> float:
        return 2.0 * math.pi * (self.tuning_freq if self.tuning_freq is not None else self.frequency)

    @property
    def lag(self) -> float:
        """The phase between neighbouring left legs actually used [degrees]."""
        return self.phase if self.phase is not None else DEFAULT_PHASE

    @property
    def threshold(self) -> float:
        return self.thresh if self.thresh is not None else COMMON_THRESH

    @classmethod
    def from_kwargs(cls, **kw) -> "CircuitOptions":
        """Validated options; ``omega`` [rad/s] is accepted instead of ``freq``."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(kw) - known)
        if unknown:
            raise HexcpgError(f"unknown circuit option {unknown[0]!r} (known: {', '.join(sorted(known))})")
        kw = {k: v for k, v in kw.items() if v is not None}
        if "omega" in kw:
            if "freq" in kw:
                raise HexcpgError("give freq or omega, not both")
            omega = OPTIONS["omega"].coerce(kw.pop("omega"))
            kw["freq"] = omega / (2.0 * math.pi)
        opts = cls(**kw)
        validate_fields(opts, "circuit")
        if opts.tuning_freq is not None:
            OPTIONS["freq"].coerce(opts.tuning_freq, "tuning_freq")
        return opts

    def resolved(self) -> dict:
        """Every value used, for the record of a run."""
        return {"gait": self.gait, "phase": self.lag, "alpha": self.alpha, "mu": self.mu,
                "osc_shift": self.osc_shift,
                "freq": self.frequency, "omega": self.omega_used, "thresh": self.threshold, "tau1": self.tau1,
                "gain": self.gain, "turn": self.turn, "turn_mode": self.turn_mode}


OPTIONS: dict[str, Option] = {o.name: o for o in options_of(CircuitOptions, "circuit")}
