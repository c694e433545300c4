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
    """Samples at times ``t`` [s].  World frame: x is the initial heading, z up.

    pos (T,3) body centre [m]; euler (T,3) roll, pitch, yaw [rad] (yaw
    unwrapped); vel (T,3) body velocity in the world frame [m/s]; hip (T,6)
    [rad]; foot (T,6) slide [m, +z lifted]; contact (T,6) debounced foot
    contact flags; foot_pos (T,6,3) foot tip positions [m] (columns tip_x_LF ...);
    grf (T,6) normal force
    on each foot [N]; body_contact (T,) torso touching anything; work (T,)
    cumulative mechanical work of the actuators sum |f v| dt [J]; hip_target,
    foot_target (T,6) the controls; qpos (T,nq) for replay.  Sensing:
    stumble (T,6) normal force on each shin (the tibia above the foot's
    tip) [N], > 0 when a leg strikes something other than with its foot;
    hip_vel, foot_vel (T,6) joint velocities [rad/s, m/s]; foot_below_body
    (T,6) the body centre's height above each foot tip [m].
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

    @property
    def foot_below_body(self) -> np.ndarray:
        """The body centre's height above each foot tip [m] (T, 6)."""
        return self.pos[:, 2:3] - self.foot_pos[:, :, 2]

    def _sensing(self) -> list[np.ndarray]:
        n = len(self.t)
        return [np.zeros((n, 6)) if a is None else a for a in (self.stumble, self.hip_vel, self.foot_vel)]

    def columns(self) -> tuple[list[str], np.ndarray]:
        header = ["t", "x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz"]
        header += [f"hip_{l}" for l in LEGS] + [f"foot_{l}" for l in LEGS] + [f"contact_{l}" for l in LEGS]
        header += [f"tip_{a}_{l}" for l in LEGS for a in "xyz"]
        header += [f"grf_{l}" for l in LEGS] + ["body_contact", "work"]
        header += [f"hip_target_{l}" for l in LEGS] + [f"foot_target_{l}" for l in LEGS]
        header += [f"{k}_{l}" for k in ("stumble", "hip_vel", "foot_vel", "foot_below_body") for l in LEGS]
        table = np.column_stack([self.t, self.pos, self.euler, self.vel, self.hip, self.foot, self.contact,
                                 self.foot_pos.reshape(len(self.t), 18), self.grf, self.body_contact,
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
        g = lambda names: d[:, [col[n] for n in names]]  # noqa: E731
        tip = "tip_{a}_{l}" if "tip_x_LF" in col else "f{a}_{l}"  # f?_ : files written before 0.2
        fp = np.stack([g([tip.format(a=a, l=l) for a in "xyz"]) for l in LEGS], axis=1)
        opt = lambda prefix: g([f"{prefix}_{l}" for l in LEGS]) if f"{prefix}_LF" in col else np.zeros((len(d), 6))  # noqa: E731
        return cls(t=d[:, 0], pos=g(["x", "y", "z"]), euler=g(["roll", "pitch", "yaw"]), vel=g(["vx", "vy", "vz"]),
                   hip=g([f"hip_{l}" for l in LEGS]), foot=g([f"foot_{l}" for l in LEGS]),
                   contact=g([f"contact_{l}" for l in LEGS]), foot_pos=fp, grf=opt("grf"),
                   body_contact=d[:, col["body_contact"]] if "body_contact" in col else np.zeros(len(d)),
                   work=d[:, col["work"]] if "work" in col else np.zeros(len(d)),
                   hip_target=opt("hip_target"), foot_target=opt("foot_target"), stumble=opt("stumble"),
                   hip_vel=opt("hip_vel"), foot_vel=opt("foot_vel"))
