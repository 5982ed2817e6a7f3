"""O(N²) reference for the neighbour search, used by the tests."""

import numpy as np

from fvpm.domain import Domain

__all__ = ["brute_force_pairs"]


def brute_force_pairs(centres: np.ndarray, radii: np.ndarray, domain: Domain | None = None
                      ) -> np.ndarray:
    """All unordered pairs (i < j) with |x_i − x_j| < r_i + r_j, sorted lexicographically.

    centres: (N, 3) float64; radii: (N,) float64; domain: None (open space) or a Domain.
    Returns (P, 2) int64. Uses the same squared comparison as the cell list, so that the two
    agree on ties; periodic distances are minimum-image ones.
    """
    diff = centres[:, None, :] - centres[None, :, :]
    if domain is not None:
        box = domain.periods
        periodic = box > 0.0
        safe = np.where(periodic, box, 1.0)
        diff = np.where(periodic, diff - safe * np.floor(diff / safe + 0.5), diff)
    # same operations in the same order as the cell list ((dx² + dy²) + dz²), so that exactly
    # tangent pairs (lattices at 2r = √5 Δx, …) are decided identically
    d2 = diff[..., 0] * diff[..., 0] + diff[..., 1] * diff[..., 1] + diff[..., 2] * diff[..., 2]
    reach = radii[:, None] + radii[None, :]
    close = d2 < reach * reach
    i, j = np.nonzero(np.triu(close, k=1))
    return np.stack([i, j], axis=1).astype(np.int64)
