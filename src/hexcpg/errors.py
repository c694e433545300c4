"""The one exception type users see: a clear, one-line message."""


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
    """``value`` as a float, or an error naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:
            value = float(value)  # numpy scalars, numeric strings from the CLI
        except (TypeError, ValueError):
            raise HexcpgError(f"{name} must be a number, got {value!r}") from None
    value = float(value)
    if value != value or value in (float("inf"), float("-inf")):
        raise HexcpgError(f"{name} must be finite, got {value}")
    return value


def positive(name: str, value: object, unit: str = "") -> float:
    v = finite_number(name, value)
    if v <= 0:
        raise HexcpgError(f"{name} must be > 0{(' ' + unit) if unit else ''}, got {v:g}")
    return v
