"""One recorded walk: every sampled quantity as arrays, and its CSV form."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .layout import LEGS
from .files import read_csv, write_csv

#: The first line of every trajectory.csv.
CSV_COMMENT = ("hexcpg trajectory: one row per sample; every column (unit, frame) is described in "
               "docs/trajectory.md of hexcpg")


@dataclass
class Trajectory:
    """Samples at times ``t`` [s] of a body with legs ``legs`` (L of them,
    the order of every per-leg column).  World frame: x is the initial
    heading, z up.

    pos (T,3) body centre [m]; euler (T,3) roll, pitch, yaw [rad] (yaw
    unwrapped); vel (T,3) body velocity in the world frame [m/s]; hip (T,L)
    [rad]; foot (T,L) slide [m, +z lifted]; contact (T,L) debounced foot
    contact flags; foot_pos (T,L,3) foot tip positions [m] (columns tip_x_LF
    ...); grf (T,L) normal force on each foot [N]; body_contact (T,) torso
    touching anything; work (T,) cumulative mechanical work of the actuators
    sum |f v| dt [J]; hip_target, foot_target (T,L) the controls; qpos
    (T,nq) for replay.  Sensing: stumble (T,L) normal force on each shin
    (the tibia above the foot's tip) [N], > 0 when a leg strikes something
    other than with its foot; hip_vel, foot_vel (T,L) joint velocities
    [rad/s, m/s]; foot_below_body (T,L) the body centre's height above each
    foot tip [m].
    """

    t: np.ndarray
    pos: np.ndarray
    euler: np.ndarray
    vel: np.ndarray
    hip: np.ndarray
    foot: np.ndarray
    contact: np.ndarray
    foot_pos: np.ndarray
    grf: np.ndarray
    body_contact: np.ndarray
    work: np.ndarray
    hip_target: np.ndarray
    foot_target: np.ndarray
    qpos: np.ndarray | None = None
    stumble: np.ndarray | None = None
    hip_vel: np.ndarray | None = None
    foot_vel: np.ndarray | None = None
    meta: dict = field(default_factory=dict)
    legs: tuple[str, ...] = LEGS

    @property
    def foot_below_body(self) -> np.ndarray:
        """The body centre's height above each foot tip [m] (T, L)."""
        return self.pos[:, 2:3] - self.foot_pos[:, :, 2]

    def _sensing(self) -> list[np.ndarray]:
        n = len(self.t)
        return [np.zeros((n, len(self.legs))) if a is None else a for a in (self.stumble, self.hip_vel, self.foot_vel)]

    def columns(self) -> tuple[list[str], np.ndarray]:
        legs = self.legs
        header = ["t", "x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz"]
        header += [f"hip_{l}" for l in legs] + [f"foot_{l}" for l in legs] + [f"contact_{l}" for l in legs]
        header += [f"tip_{a}_{l}" for l in legs for a in "xyz"]
        header += [f"grf_{l}" for l in legs] + ["body_contact", "work"]
        header += [f"hip_target_{l}" for l in legs] + [f"foot_target_{l}" for l in legs]
        header += [f"{k}_{l}" for k in ("stumble", "hip_vel", "foot_vel", "foot_below_body") for l in legs]
        table = np.column_stack([self.t, self.pos, self.euler, self.vel, self.hip, self.foot, self.contact,
                                 self.foot_pos.reshape(len(self.t), 3 * len(legs)), self.grf, self.body_contact,
                                 self.work, self.hip_target, self.foot_target, *self._sensing(),
                                 self.foot_below_body])
        return header, table

    def to_dataframe(self):
        """The trajectory as a pandas DataFrame with trajectory.csv's columns
        (pip install 'hexcpg[notebook]' for pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_dataframe needs pandas: pip install 'hexcpg[notebook]'") from None
        header, table = self.columns()
        return pd.DataFrame(table, columns=header)

    def to_csv(self, path: Path) -> None:
        header, table = self.columns()
        write_csv(path, header, table, comment=CSV_COMMENT)

    @classmethod
    def from_csv(cls, path: Path) -> "Trajectory":
        header, d = read_csv(path)
        col = {h: i for i, h in enumerate(header)}
        legs = tuple(h[len("contact_"):] for h in header if h.startswith("contact_"))  # the body's, in its order
        g = lambda names: d[:, [col[n] for n in names]]  # noqa: E731
        tip = "tip_{a}_{l}" if f"tip_x_{legs[0]}" in col else "f{a}_{l}"  # f?_ : files written before 0.2
        fp = np.stack([g([tip.format(a=a, l=l) for a in "xyz"]) for l in legs], axis=1)
        opt = lambda prefix: (g([f"{prefix}_{l}" for l in legs]) if f"{prefix}_{legs[0]}" in col  # noqa: E731
                              else np.zeros((len(d), len(legs))))
        return cls(t=d[:, 0], pos=g(["x", "y", "z"]), euler=g(["roll", "pitch", "yaw"]), vel=g(["vx", "vy", "vz"]),
                   hip=g([f"hip_{l}" for l in legs]), foot=g([f"foot_{l}" for l in legs]),
                   contact=g([f"contact_{l}" for l in legs]), foot_pos=fp, grf=opt("grf"),
                   body_contact=d[:, col["body_contact"]] if "body_contact" in col else np.zeros(len(d)),
                   work=d[:, col["work"]] if "work" in col else np.zeros(len(d)),
                   hip_target=opt("hip_target"), foot_target=opt("foot_target"), stumble=opt("stumble"),
                   hip_vel=opt("hip_vel"), foot_vel=opt("foot_vel"), legs=legs)
