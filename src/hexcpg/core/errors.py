"""The one exception type users see: a clear, one-line message."""
from __future__ import annotations

import difflib
import errno


class HexcpgError(ValueError):
    """Bad input or a failed run; the message names the field and the limit."""


class DivergenceError(HexcpgError):
    """A simulation left the finite numbers; the message says when and why."""

    def __init__(self, message: str, time: float):
        super().__init__(message)
        self.time = time


def require(condition: bool, message: str) -> None:
    if not condition:
        raise HexcpgError(message)


def finite_number(name: str, value: object) -> float:
    """``value`` as a float, or an error naming ``name`` (booleans and
    strings are refused: a number must be written as a number)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        if type(value).__module__ == "numpy" and hasattr(value, "item"):
            value = value.item()  # numpy scalars
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise HexcpgError(f"{name} must be a number, got {value!r}")
    value = float(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise HexcpgError(f"{name} must be finite, got {value}")
    return value


def positive(name: str, value: object, unit: str = "") -> float:
    v = finite_number(name, value)
    if v <= 0:
        raise HexcpgError(f"{name} must be > 0{(' ' + unit) if unit else ''}, got {v:g}")
    return v


def did_you_mean(word: object, candidates) -> str:
    """' (did you mean 'x'?)' for the closest candidate to a misspelled word, or ''."""
    close = difflib.get_close_matches(str(word), [str(c) for c in candidates], n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def os_cause(e: OSError) -> str:
    """What an OSError means, in words (without its path)."""
    cause = e.strerror or str(e) or type(e).__name__
    if e.errno == errno.EFBIG:
        cause += " (the file size limit, ulimit -f, was reached)"
    return cause


def describe_os_error(e: OSError) -> str:
    """An OSError as 'PATH: cause' (the path when the error names one)."""
    name = e.filename if e.filename is not None else ""
    return f"{name}: {os_cause(e)}" if name else os_cause(e)
