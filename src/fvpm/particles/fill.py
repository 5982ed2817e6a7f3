"""Filling a shape with particles: a cubic lattice, or a seeded random packing.

Both return centres (N, 3) [m] and kernel radii (N,) [m] = ratio · spacing. A lattice is
fully covered by its balls (no holes between them) only for ratio ≥ √3/2 (COVERING_RATIO,
the half-diagonal of the lattice cube); a random packing has no such guarantee, which is why
it needs a larger ratio (the cube drop uses 1.2).
"""

import math

import numpy as np

__all__ = ["COVERING_RATIO", "fill_lattice", "fill_random"]

#: r/Δx at which the balls of a cubic lattice just cover space (half the cube diagonal).
COVERING_RATIO = math.sqrt(3.0) / 2.0


def _check(spacing, ratio):
    if not spacing > 0.0:
        raise ValueError(f"spacing: must be > 0, got {spacing!r}")
    if not ratio > 0.0:
        raise ValueError(f"ratio: must be > 0, got {ratio!r}")


def fill_lattice(shape, spacing: float, ratio: float, origin=None):
    """The points of the cubic lattice of spacing Δx through ``origin`` (default the shape's
    lattice_origin) strictly inside the shape, ordered x-major; radii ratio·Δx.

    The coordinates relative to the origin are computed as i·Δx − k·Δx (i = 0 … n−1) over the
    index range of the bounding box, so a ball centred at the origin gets exactly the
    lattice of the earlier ``lattice_ball`` (same numbers, same order).
    """
    _check(spacing, ratio)
    origin = shape.lattice_origin(spacing) if origin is None else np.asarray(origin, float)
    lo, hi = shape.bounds()
    axes = []
    for a in range(3):
        i_lo = math.floor((lo[a] - origin[a]) / spacing)
        i_hi = math.ceil((hi[a] - origin[a]) / spacing)
        axes.append(np.arange(i_hi - i_lo + 1, dtype=np.float64) * spacing - (-i_lo) * spacing)
    rel = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    points = rel + origin
    points = np.ascontiguousarray(points[shape.contains(points)])
    return points, np.full(len(points), ratio * spacing)


def fill_random(shape, spacing: float, ratio: float, seed: int = 0):
    """round(V / Δx³) centres drawn uniformly inside the shape (volume V), reproducibly from
    ``seed``: uniform draws in the bounding box, those inside kept, until there are enough.
    For a box every draw is kept, so a box gets exactly ``rng.uniform(lo, hi, (n, 3))``."""
    _check(spacing, ratio)
    n = int(round(shape.volume() / spacing ** 3))
    rng = np.random.default_rng(seed)
    lo, hi = shape.bounds()
    kept, count = [], 0
    while count < n:
        draw = rng.uniform(lo, hi, (n - count, 3))
        draw = draw[shape.contains(draw)]
        kept.append(draw)
        count += len(draw)
    points = np.concatenate(kept)[:n] if kept else np.zeros((0, 3))
    return np.ascontiguousarray(points), np.full(len(points), ratio * spacing)
