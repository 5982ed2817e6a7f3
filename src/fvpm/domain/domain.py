"""The domain: where the fluid may be, as one object that neighbours, geometry and solver read.

Today a domain is open space with optional periodicity along any of the three axes (a
periodic box); solid walls will be added here. The compiled kernels receive only plain
arrays (``domain.periods``); everything else reads the Domain.
"""

from dataclasses import dataclass

import numpy as np

from fvpm.domain.periodic import check_periods

__all__ = ["Domain"]


@dataclass(frozen=True, eq=False)
class Domain:
    """Open space, periodic along the axes whose period is > 0.

    periods: (3,) float64 [m], the period of x, y, z; 0 for an axis that is not periodic.
    Distances along a periodic axis are minimum-image ones
    (:func:`fvpm.domain.periodic.min_image`), which needs every period ≥ 4·max(r): checked by
    :meth:`check`.
    """

    periods: np.ndarray

    @classmethod
    def open(cls) -> "Domain":
        """Unbounded, nowhere periodic."""
        return cls(np.zeros(3))

    @classmethod
    def from_box(cls, box) -> "Domain":
        """A periodic box (Lx, Ly, Lz) [m], 0 for a non-periodic axis; None: open space."""
        if box is None:
            return cls.open()
        arr = np.asarray(box, dtype=np.float64)
        if arr.shape != (3,):
            raise ValueError(f"box: shape must be (3,) (period of x, y, z, 0 = not periodic), "
                             f"got {arr.shape}")
        return cls(np.ascontiguousarray(arr))

    @property
    def is_periodic(self) -> bool:
        return bool(np.any(self.periods > 0.0))

    def check(self, radii: np.ndarray) -> "Domain":
        """Raise ValueError unless the periods suit balls of these radii; returns self."""
        check_periods(self.periods, radii)
        return self

    def wrap(self, positions: np.ndarray) -> np.ndarray:
        """Positions mapped into [0, L) along periodic axes (between time steps only)."""
        if not self.is_periodic:
            return positions
        periodic = self.periods > 0.0
        safe = np.where(periodic, self.periods, 1.0)
        return np.ascontiguousarray(
            np.where(periodic, positions - safe * np.floor(positions / safe), positions))
