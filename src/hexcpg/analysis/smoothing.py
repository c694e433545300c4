"""Savitzky-Golay smoothing in numpy.

scipy.signal.savgol_filter computes the same thing (the test suite checks
this module against it), but importing scipy.signal costs 1-2 s, paid by
every walk for one smoothing of its path; this is the least-squares
polynomial fit it performs, with its default edge mode ("interp": the
first and last half-windows take the polynomial fitted to the first and
last whole windows)."""
from __future__ import annotations

import numpy as np


def savgol(x: np.ndarray, window: int, order: int) -> np.ndarray:
    """``x`` smoothed by a polynomial of degree ``order`` fitted in a
    sliding ``window`` (odd, > order, <= len(x)) of samples."""
    x = np.asarray(x, dtype=float)
    if window % 2 == 0 or not order < window <= len(x):
        raise ValueError(f"savgol: window must be odd, > order and <= len(x), got {window} (order {order}, "
                         f"{len(x)} samples)")
    half = window // 2
    offsets = np.arange(-half, half + 1, dtype=float)
    # row 0 of the pseudo-inverse: the fitted polynomial's value at the window's centre
    centre = np.linalg.pinv(np.vander(offsets, order + 1, increasing=True))[0]
    out = np.empty_like(x)
    out[half:len(x) - half] = np.correlate(x, centre, mode="valid")
    ends = np.vander(np.arange(window, dtype=float), order + 1, increasing=True)
    fit = np.linalg.pinv(ends)
    out[:half] = (ends @ (fit @ x[:window]))[:half]
    out[len(x) - half:] = (ends @ (fit @ x[-window:]))[window - half:]
    return out
