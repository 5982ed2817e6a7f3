"""Solid shapes a fluid body is cut from: box, ball, cylinder.

Each shape answers what the particle fills need: whether points lie strictly inside it, its
axis-aligned bounding box, its volume (the particle count of a random packing) and the point
a lattice is anchored at. Points on the surface count as outside, so two bodies that touch
do not both take the lattice points of their common face.
"""

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Ball", "Box", "Cylinder", "lattice_ball"]


def _vec(v, name) -> np.ndarray:
    a = np.asarray(v, dtype=np.float64)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: must be three finite numbers, got {v!r}")
    return a


@dataclass(frozen=True)
class Box:
    """Axis-aligned box of edges ``size`` [m] about ``centre`` [m]."""

    centre: tuple
    size: tuple

    def __post_init__(self):
        if not np.all(_vec(self.size, "size") > 0.0):
            raise ValueError(f"size: every edge must be > 0, got {self.size!r}")
        _vec(self.centre, "centre")

    def bounds(self):
        half = 0.5 * np.asarray(self.size, dtype=np.float64)
        c = np.asarray(self.centre, dtype=np.float64)
        return c - half, c + half

    def contains(self, points) -> np.ndarray:
        lo, hi = self.bounds()
        return np.all((points > lo) & (points < hi), axis=1)

    def volume(self) -> float:
        return float(np.prod(self.size))

    def lattice_origin(self, spacing) -> np.ndarray:
        """Half a spacing in from the lower corner: a box whose edges are multiples of the
        spacing holds whole layers, and boxes that share a face continue one lattice (a
        periodic box of period = edge closes on itself)."""
        return self.bounds()[0] + 0.5 * spacing


@dataclass(frozen=True)
class Ball:
    """Ball of ``radius`` [m] about ``centre`` [m]."""

    centre: tuple
    radius: float

    def __post_init__(self):
        if not self.radius > 0.0:
            raise ValueError(f"radius: must be > 0, got {self.radius!r}")
        _vec(self.centre, "centre")

    def bounds(self):
        c = np.asarray(self.centre, dtype=np.float64)
        return c - self.radius, c + self.radius

    def contains(self, points) -> np.ndarray:
        d = points - np.asarray(self.centre, dtype=np.float64)
        return np.einsum("ij,ij->i", d, d) < self.radius * self.radius

    def volume(self) -> float:
        return 4.0 / 3.0 * math.pi * self.radius ** 3

    def lattice_origin(self, spacing) -> np.ndarray:
        """The centre: the lattice is symmetric about it."""
        return np.asarray(self.centre, dtype=np.float64)


@dataclass(frozen=True)
class Cylinder:
    """Solid circular cylinder of ``radius`` and ``length`` [m], axis direction ``axis``
    (any non-zero vector), ``centre`` [m] the midpoint of its axis."""

    centre: tuple
    radius: float
    length: float
    axis: tuple = (0.0, 0.0, 1.0)

    def __post_init__(self):
        if not (self.radius > 0.0 and self.length > 0.0):
            raise ValueError(f"radius, length: must be > 0, got {self.radius!r}, {self.length!r}")
        if not np.linalg.norm(_vec(self.axis, "axis")) > 0.0:
            raise ValueError(f"axis: must be a non-zero vector, got {self.axis!r}")
        _vec(self.centre, "centre")

    def _unit_axis(self) -> np.ndarray:
        k = np.asarray(self.axis, dtype=np.float64)
        return k / np.linalg.norm(k)

    def bounds(self):
        k = self._unit_axis()
        half = 0.5 * self.length * np.abs(k) + self.radius * np.sqrt(np.maximum(0.0, 1.0 - k * k))
        c = np.asarray(self.centre, dtype=np.float64)
        return c - half, c + half

    def contains(self, points) -> np.ndarray:
        k = self._unit_axis()
        d = points - np.asarray(self.centre, dtype=np.float64)
        along = d @ k
        radial = d - along[:, None] * k
        return (np.abs(along) < 0.5 * self.length) & \
            (np.einsum("ij,ij->i", radial, radial) < self.radius * self.radius)

    def volume(self) -> float:
        return math.pi * self.radius ** 2 * self.length

    def lattice_origin(self, spacing) -> np.ndarray:
        """The centre: the lattice is symmetric about the midpoint of the axis."""
        return np.asarray(self.centre, dtype=np.float64)


def lattice_ball(radius: float, spacing: float, ratio: float, centre=(0.0, 0.0, 0.0)):
    """Centres (N,3) [m] and radii (N,) [m] of the lattice points (spacing Δx, one of them at
    ``centre``) strictly inside a sphere of the given radius; kernel radius = ratio·Δx."""
    from fvpm.particles.fill import fill_lattice
    return fill_lattice(Ball(tuple(centre), radius), spacing, ratio)
