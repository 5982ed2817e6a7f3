"""Cubic lattices of equal balls, optionally jittered."""

import numpy as np

__all__ = ["cubic_lattice"]


def cubic_lattice(n: int, spacing: float = 1.0, ratio: float = 1.0, jitter: float = 0.0,
                  seed: int = 0):
    """Centres (n³, 3) [m] of an n×n×n cubic lattice and radii (n³,) [m] = ratio·spacing.

    jitter: each coordinate moved by a uniform random amount in ±jitter·spacing (seeded, so the
    same arguments give the same particles). Particles are ordered x-major (index = (x·n + y)·n
    + z). A lattice is fully covered (no holes between balls) only for ratio ≥ √3/2 (docs/method.md §8).
    """
    if n < 1:
        raise ValueError(f"n: must be >= 1, got {n}")
    if not spacing > 0.0:
        raise ValueError(f"spacing: must be > 0, got {spacing}")
    if not ratio > 0.0:
        raise ValueError(f"ratio: must be > 0, got {ratio}")
    if not 0.0 <= jitter < 0.5:
        raise ValueError(f"jitter: must be in [0, 0.5), got {jitter}")
    g = np.arange(n, dtype=np.float64) * spacing
    centres = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    if jitter > 0.0:
        rng = np.random.default_rng(seed)
        centres = centres + rng.uniform(-jitter * spacing, jitter * spacing, centres.shape)
    return np.ascontiguousarray(centres), np.full(n ** 3, ratio * spacing)
