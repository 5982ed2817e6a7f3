"""Periodic axes: minimum-image displacements (the box may be periodic along any axes)."""

import math

import numpy as np
from numba import njit

__all__ = ["check_periods", "min_image"]


def check_periods(periods: np.ndarray, radii: np.ndarray) -> None:
    """Raise ValueError unless every period is finite, ≥ 0 and, where > 0, ≥ 4·max(r).

    The minimum-image convention needs every period ≥ 4·max(r), so that a ball overlaps at most
    one image of any other ball and none of its own images.
    """
    for k, length in enumerate(periods.tolist()):
        if not np.isfinite(length) or length < 0.0:
            raise ValueError(f"box: period of axis {k} must be finite and >= 0, got {length!r}")
        if 0.0 < length < 4.0 * float(radii.max(initial=0.0)):
            raise ValueError(f"box: period of axis {k} ({length!r}) must be at least 4·max(radii) "
                             f"= {4.0 * float(radii.max())!r} for the minimum-image convention")


@njit(cache=True)
def min_image(d, length):
    """Displacement d along an axis of period ``length`` (0: not periodic), mapped to [−L/2, L/2]."""
    if length > 0.0:
        return d - length * math.floor(d / length + 0.5)
    return d
