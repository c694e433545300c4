"""Writing and reading files: CSV tables, JSON, TOML, text (atomic: a file
is either complete or absent, never half-written)."""
from __future__ import annotations

import hashlib
import json
import math
import os
import re
import tomllib
from pathlib import Path
from typing import Callable

from .errors import HexcpgError, os_cause
from .lazy import lazy_import

np = lazy_import("numpy")  # loaded by the first table written or read: the figure server imports this module early


def atomic_write(path: Path, write: Callable, mode: str = "w") -> None:
    """Call ``write(fh)`` on a temporary file beside ``path``, then move it
    into place; on any failure the temporary file is removed."""
    path = Path(path)
    if path.is_dir():
        raise HexcpgError(f"{path} is a folder; a file is meant here")
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW | os.O_CLOEXEC
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            fd = os.open(tmp, flags, 0o644)
        except FileExistsError:  # left by a killed process of the same pid, or planted: never followed
            tmp.unlink()
            fd = os.open(tmp, flags, 0o644)
    except OSError as e:
        raise HexcpgError(f"cannot write {path}: {os_cause(e)}") from None
    try:
        with open(fd, mode, **({"newline": "", "encoding": "utf-8"} if "b" not in mode else {})) as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as e:  # a full disk, the file size limit, a folder gone read-only
        tmp.unlink(missing_ok=True)
        raise HexcpgError(f"cannot write {path}: {os_cause(e)}") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: Path, text: str) -> None:
    atomic_write(path, lambda fh: fh.write(text))


def write_csv(path: Path, header: list[str], table: np.ndarray, comment: str | None = None) -> None:
    """``table`` under ``header``; ``comment`` (one line) goes first, after '# '."""
    if not np.all(np.isfinite(table)):
        raise HexcpgError(f"refusing to write non-finite values to {path}")

    def write(fh):
        if comment:
            fh.write(f"# {comment}\n")
        np.savetxt(fh, table, delimiter=",", header=",".join(header), comments="", fmt="%.10g")

    atomic_write(path, write)


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    """(header, rows) of a CSV written by `write_csv` (comment lines skipped)."""
    with open(path, encoding="utf-8") as fh:
        line = fh.readline()
        skip = 1
        while line.startswith("#"):
            line = fh.readline()
            skip += 1
        header = line.strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=skip, ndmin=2)
    return header, data


#: Largest TOML file read (a 100000-point experiment of [[points]] is ~6 MB).
MAX_TOML_BYTES = 16 * 2**20


def read_toml(path, what: str) -> dict:
    """A TOML file as a dict, or a one-line error naming the file (``what``:
    its role).  Its size is checked before it is read, its nesting while
    it is parsed (tomllib recurses: 3000 levels overflowed the stack)."""
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > MAX_TOML_BYTES:
            raise HexcpgError(f"{what} file {str(p)!r} is {size / 2**20:.1f} MiB; at most "
                              f"{MAX_TOML_BYTES // 2**20} MiB")
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except RecursionError:
        raise HexcpgError(f"{what} file {str(p)!r} is nested too deeply to be a hexcpg file") from None
    except FileNotFoundError:
        raise HexcpgError(f"{what} file {str(p)!r} does not exist") from None
    except IsADirectoryError:
        raise HexcpgError(f"{what} file {str(p)!r} is a folder, not a file") from None
    except UnicodeDecodeError:
        raise HexcpgError(f"{what} file {str(p)!r} is not UTF-8 text") from None
    except tomllib.TOMLDecodeError as e:
        raise HexcpgError(f"{what} file {str(p)!r} is not valid TOML: {e}") from None
    except OSError as e:
        raise HexcpgError(f"{what} file {str(p)!r} cannot be read: {e.strerror or e}") from None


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
    atomic_write(path, lambda fh: json.dump(_clean(data), fh, indent=2))


#: Vector formats written beside every PNG figure (the CLI's --format).
VECTOR_FORMATS = ("pdf", "svg")
_extra_formats: list[str] = []


def set_figure_format(fmt: str) -> None:
    """'png' (the default) or also a vector copy of every figure: 'pdf' or 'svg'."""
    if fmt not in ("png", *VECTOR_FORMATS):
        raise HexcpgError(f"--format must be png, pdf or svg, got {fmt!r}")
    _extra_formats[:] = [] if fmt == "png" else [fmt]


def extra_figure_formats() -> list[str]:
    """The vector formats written beside every PNG (set_figure_format)."""
    return list(_extra_formats)


def save_figure(fig, path: Path, dpi: int = 200) -> list[Path]:
    """A matplotlib figure written atomically; the format follows the suffix.
    A PNG gets a vector copy beside it when set_figure_format asked for one.
    Returns every path written."""
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    atomic_write(path, lambda fh: fig.savefig(fh, format=fmt, dpi=dpi), mode="wb")
    written = [path]
    if fmt == "png":
        for extra in _extra_formats:
            vector = path.with_suffix("." + extra)
            atomic_write(vector, lambda fh, e=extra: fig.savefig(fh, format=e), mode="wb")
            written.append(vector)
    return written


def safe_name(name: str, fallback: str = "run") -> str:
    """``name`` as one safe folder name: letters, digits, '.', '_' and '-'
    only, never '..' or a path."""
    cleaned = re.sub(r"[^A-Za-z0-9._-]+", "-", str(name)).strip(".-")
    return cleaned[:100] or fallback


def file_digest(path: Path) -> str:
    """SHA-256 of a file's bytes (hex)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
