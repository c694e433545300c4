"""What every figure shares, kept free of heavy imports (the figure server
preloads the figure modules while the walk runs)."""
from __future__ import annotations

from ...core.layout import LEGS

#: matplotlib's default colour cycle ("tab10"), one colour per leg in the body's order
_CYCLE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22",
          "#17becf")


def leg_colours(legs) -> dict[str, str]:
    """One colour per leg, in the body's order."""
    return {leg: _CYCLE[i % len(_CYCLE)] for i, leg in enumerate(legs)}


LEG_COLOURS: dict[str, str] = leg_colours(LEGS)  # the reference body's
