"""The registry of a walk's metrics: each declared once with its unit, its
store column and how it reads from a :class:`WalkAnalysis`.  Sweep rows,
the results store's columns, printed tables and plot axis labels all come
from here.

Adding a metric: one Metric line below (and, if it needs new maths, a pure
function in this package that WalkAnalysis calls).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from ..core.layout import LEGS
from .results import WalkAnalysis


@dataclass(frozen=True)
class Metric:
    name: str
    unit: str
    column: str            # SQL type of its store column: REAL, INTEGER or TEXT
    label: str
    get: Callable[[WalkAnalysis], Any]
    fmt: str = ".4g"

    def axis_label(self) -> str:
        return f"{self.label} [{self.unit}]" if self.unit and self.unit != "-" else self.label


def _g(*keys):
    def get(a: WalkAnalysis):
        v = a.gait
        for k in keys:
            if not v:
                return None
            v = v.get(k)
        return v
    return get


def _c(key):
    return lambda a: None if not a.climb else (int(a.climb[key]) if isinstance(a.climb[key], bool) else a.climb[key])


METRICS: list[Metric] = [
    Metric("speed", "m/s", "REAL", "mean forward speed", lambda a: a.motion["mean_forward_speed_m_s"]),
    Metric("speed_bl", "BL/s", "REAL", "mean forward speed", lambda a: a.motion["mean_forward_speed_body_lengths_s"]),
    Metric("distance", "m", "REAL", "distance", lambda a: a.motion["distance_m"]),
    Metric("drift", "m", "REAL", "lateral drift", lambda a: a.motion["lateral_drift_m"]),
    Metric("heading_change", "deg", "REAL", "heading change", lambda a: a.motion["heading_change_deg"]),
    Metric("fell", "-", "INTEGER", "fell", lambda a: int(bool(a.fell)), "d"),
    Metric("fall_time", "s", "REAL", "fall time", lambda a: a.fall_time_s),
    Metric("body_height_min", "m", "REAL", "lowest body height", lambda a: a.motion["body_height_m"]["min"]),
    Metric("gait_class", "", "TEXT", "gait class", _g("class"), "s"),
    Metric("class_distance", "deg", "REAL", "distance to the class's table", _g("class_distance_deg"), ".1f"),
    Metric("slip", "-", "REAL", "slip ratio", _g("slip_ratio"), ".3f"),
    Metric("duty", "-", "REAL", "mean duty factor", _g("duty_factor_mean"), ".3f"),
    Metric("cot", "-", "REAL", "cost of transport", _g("cost_of_transport"), ".3f"),
    *[Metric(f"phase_{leg}", "deg", "REAL", f"phase of {leg} behind LF", _g("legs", leg, "phase_deg")) for leg in LEGS],
    *[Metric(f"duty_{leg}", "-", "REAL", f"duty factor of {leg}", _g("legs", leg, "duty_factor")) for leg in LEGS],
    Metric("radius", "m", "REAL", "turning radius", _g("turning", "radius_m")),
    Metric("predicted_radius", "m", "REAL", "differential-drive radius", _g("turning", "predicted_radius_m")),
    Metric("yaw_rate", "deg/s", "REAL", "yaw rate", _g("turning", "yaw_rate_deg_s")),
    Metric("circle_residual", "m", "REAL", "circle fit residual", _g("turning", "circle", "residual_rms")),
    Metric("reached_top", "-", "INTEGER", "reached the top", _c("reached_top"), "d"),
    Metric("time_to_top", "s", "REAL", "time to the top", _c("time_to_top_s")),
    Metric("incline_speed", "m/s", "REAL", "speed on the obstacle", _c("incline_speed_m_s")),
]
#: Recorded with every sweep point beside the metrics (not a function of the trajectory).
WALL = Metric("wall_s", "s", "REAL", "wall time per point", lambda a: None)
BY_NAME: dict[str, Metric] = {m.name: m for m in [*METRICS, WALL]}


def metric_values(a: WalkAnalysis) -> dict:
    """Every registered metric of one walk."""
    return {m.name: m.get(a) for m in METRICS}


def formatted(name: str, value) -> str:
    """A metric's value as printed: its format and unit ('-' when missing)."""
    m = BY_NAME[name]
    if value is None or (isinstance(value, float) and value != value):
        return "-"
    text = f"{value:{m.fmt}}" if m.fmt != "s" else str(value)
    return f"{text} {m.unit}" if m.unit and m.unit != "-" else text


def axis_label(name: str) -> str:
    """A plot label with units for a metric or, failing that, the name itself."""
    m = BY_NAME.get(name)
    return m.axis_label() if m else name
