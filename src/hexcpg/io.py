"""Writing results: CSV tables and JSON summaries (atomic, never half-written)."""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from .errors import HexcpgError


def _atomic_write(path: Path, write) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="") as fh:
        write(fh)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def write_csv(path: Path, header: list[str], table: np.ndarray) -> None:
    if not np.all(np.isfinite(table)):
        raise ValueError(f"refusing to write non-finite values to {path}")
    _atomic_write(path, lambda fh: np.savetxt(fh, table, delimiter=",", header=",".join(header),
                                              comments="", fmt="%.10g"))


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path) as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return header, data


def read_toml(path, what: str) -> dict:
    """A TOML file as a dict, or a one-line error naming the file (``what``: its role)."""
    import tomllib

    p = Path(path)
    try:
        return tomllib.loads(p.read_text())
    except FileNotFoundError:
        raise HexcpgError(f"{what} file {str(p)!r} does not exist") from None
    except tomllib.TOMLDecodeError as e:
        raise HexcpgError(f"{what} file {str(p)!r} is not valid TOML: {e}") from None


def _clean(obj):
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json(path: Path, data: dict) -> None:
    _atomic_write(path, lambda fh: json.dump(_clean(data), fh, indent=2))
