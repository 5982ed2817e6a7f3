"""The free-surface area of the union of balls and its exact gradient (eq 25–28).

A_free = Σ_i A_i is the area of the surface of the union of the balls (the parts of the spheres
inside no other ball). The surface energy is γ A_free, so the surface-tension force on
particle i is F_i = −γ ∂A_free/∂x_i (eq 25). The gradient is evaluated arc by arc: every arc
of the circle S_i ∩ S_j that separates exposed surface of S_i from exposed surface of S_j
contributes (r_j τ̂_nj − r_i τ̂_ni)/d_ij, with τ̂_ni = ∫ (x_j − x(t)) dt and
τ̂_nj = ∫ (x_i − x(t)) dt, t the angle around the circle's axis (eq 27–28; eq 26 carries a stray
factor γ, docs/method.md §6). The integrals are closed forms of the arc end points, computed in the
geometry kernel (:mod:`fvpm.geometry.sphere`) from the same arcs as the areas, so the
gradient is exact to round-off and each arc's contribution is applied with opposite signs to
the two particles (Σ_i ∂A/∂x_i = 0: momentum is conserved).
"""

import math
from functools import lru_cache

import numpy as np

from fvpm.geometry import compute_geometry

__all__ = ["free_surface_area", "free_surface_area_gradient", "dilation_stiffness",
           "flat_face_excess"]


def free_surface_area(centres, radii, box=None, walls=None) -> float:
    """A_free [m²]: total exposed (liquid–air) area of the union of balls (centres (N,3),
    radii (N,)), cut by the walls if given (inputs as in compute_geometry)."""
    return float(np.sum(compute_geometry(centres, radii, box, walls).exposed_area))


def free_surface_area_gradient(centres, radii, box=None, walls=None) -> np.ndarray:
    """(N, 3) [m] ∂A_LA/∂x_i for every ball centre, with the walls' cut (its contact-line part
    included); inputs as in compute_geometry."""
    return compute_geometry(centres, radii, box, walls).free_surface_gradient


def dilation_stiffness(centres, radii) -> float:
    """S = (R/2) (Σ_i x_i·∂A/∂x_i) / (Σ_i x_i·E_i) [-] of a free drop (no walls, no box):
    the dA/dV of the union of balls under a uniform dilation of the centres (radii fixed),
    over the 2/R of a sphere, R the radius of the sphere of the union volume Σ V_i.

    Why: in a drop at rest with a uniform pressure p the net pressure force on ball i is
    p B_i = p E_i (its interior faces; none acts on the free surface), and it balances the
    surface force γ c ∂A/∂x_i (c: eq 29's factor, or 1). Dotting with x_i and summing,
    p = γ c (Σ x_i·∂A/∂x_i)/(Σ x_i·E_i), i.e. Δp/(2γ/R) = c S exactly, whatever the
    arrangement. Both sums are d/dλ of A(λx) and V(λx) at λ = 1 (E_i = ∂V/∂x_i) and do not
    depend on the origin (Σ ∂A/∂x_i = Σ E_i = 0). S of a smooth sphere is 1; the union of
    balls is stiffer (S ≈ 1.18–1.20 for lattice drops relaxed at r/Δx = 1.2), so S says
    which Laplace error a surface-energy model with factor c must give on that arrangement.
    ValueError when Σ x_i·E_i is not positive (no free surface to dilate, e.g. one ball).
    """
    x = np.asarray(centres, dtype=np.float64)
    g = compute_geometry(x, radii)
    x = x - x.mean(axis=0)
    radius = (3.0 * g.volume.sum() / (4.0 * np.pi)) ** (1.0 / 3.0)
    area_rate = np.einsum("ij,ij->", x, g.free_surface_gradient)
    volume_rate = float(np.einsum("ij,ij->", x, g.exposed_vector))
    if not volume_rate > 0.0:
        raise ValueError(f"centres: the union has no free surface to dilate (Σ x_i·E_i = "
                         f"{volume_rate:.3g}); the dilation stiffness needs a drop")
    return float(0.5 * radius * area_rate / volume_rate)


@lru_cache(maxsize=16)
def flat_face_excess(ratio: float) -> float:
    """k_flat [-]: the exposed area of a top-layer ball of a flat (100) face of the simple
    cubic lattice, radius r = ratio·Δx, over the Δx² of face it covers (1.0663 at r/Δx = 1.2,
    1.0403 at 1.5): the union's area per unit smooth area on that face.

    By the exact geometry of a slab of n × n × 6 balls, periodic along the face with n ≥ 8
    and a period of at least 4 r (one top-layer ball's value: all are equal). Cached: the
    wetting energy's factor (:func:`fvpm.surface_tension.wetting_factor`) asks for it.
    """
    if not ratio > 0.0:
        raise ValueError(f"ratio: must be > 0, got {ratio!r}")
    n = max(8, math.ceil(4.0 * ratio) + 1)     # a period of at least 4 r
    grid = np.arange(n, dtype=np.float64)
    x, y, z = np.meshgrid(grid, grid, np.arange(6, dtype=np.float64), indexing="ij")
    centres = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    g = compute_geometry(centres, np.full(len(centres), float(ratio)), box=(n, n, 0.0))
    return float(g.exposed_area[np.argmax(centres[:, 2])])
