"""Surface-energy forces as pair fluxes of momentum (paper eq 29, docs/method.md §6).

The liquid–air energy is one of fvpm.options.SURFACE_ENERGIES:

* "paper": γ c A. The force on particle i from the free-surface arcs it shares with j is
  F_i = −γ c_ij ∂A_free/∂x_i|_(ij) and F_j = −F_i (the pair terms of the exact gradient,
  :class:`fvpm.geometry.PairData` ``surface_gradient``). c_ij is eq 29's correction factor
  1 − 1/η², η = (r_i + r_j)/d_ref, "compensating for the artificially larger surface area due
  to the use of spherical particles to represent a flat surface"; d_ref is a reference
  spacing the paper does not define (here: the initial particle spacing, an explicit input).
* "none": γ A, c_ij = 1.

Both are the exact negative gradient of their energy (for equal radii, with the factor),
applied pairwise: momentum is conserved to round-off.
"""

import numpy as np

from fvpm.options import PAPER

__all__ = ["correction_factor", "surface_tension_flux", "wall_surface_force"]


def correction_factor(first, second, radii, reference_spacing: float) -> np.ndarray:
    """(P,) eq 29's 1 − 1/η² with η = (r_i + r_j)/d_ref for the pairs (first, second)."""
    eta = (radii[first] + radii[second]) / reference_spacing
    return 1.0 - 1.0 / (eta * eta)


def surface_tension_flux(pair_data, radii, gamma: float, energy: str,
                         reference_spacing: float | None = None) -> np.ndarray:
    """(P, 3) [N] momentum flux from i to j of the surface energy ``energy`` (the solver
    subtracts it from i and adds it to j): γ c_ij ∂A_free/∂x_i|_(ij) (eq 29; c_ij = 1 for
    "none"). reference_spacing: d_ref of "paper"."""
    if energy == PAPER:
        c = correction_factor(pair_data.first, pair_data.second, radii, reference_spacing)
        return gamma * c[:, None] * pair_data.surface_gradient
    return gamma * pair_data.surface_gradient


def wall_surface_force(geometry, gamma: float, contact_angles, energy: str, radii=None,
                       reference_spacing: float | None = None) -> np.ndarray:
    """(N, 3) [N] the particle–wall part of the surface-energy force (eq 30–34):
    −γ c_i ∂A_LA/∂x_i|wall + γ Σ_w cos θ_w ∂A_LS,w/∂x_i (c_i = 1 if ``energy`` is "none").

    The first term is the contact-line part of the liquid–air gradient (the free arcs on the
    wall circles, ``geometry.free_surface_wall_gradient``),
    the second the wetting force of the wetted discs (``geometry.wetted_area_gradient``);
    contact_angles (W,) [rad]. Both act between a particle and a wall: the solver books their
    sum as momentum given by the walls.
    "paper": eq 29's factor scales the liquid–air energy, so it scales its wall part too, with
    η_i = 2 r_i/d_ref (the particle and its mirror); for equal radii the force is then the
    exact gradient of γ(c A_LA − Σ cos θ_w A_LS,w). The wetted discs are flat: no factor.
    """
    cos = np.cos(np.asarray(contact_angles, dtype=np.float64))
    liquid_air = geometry.free_surface_wall_gradient
    if energy == PAPER:
        eta = 2.0 * np.asarray(radii, dtype=np.float64) / reference_spacing
        liquid_air = (1.0 - 1.0 / (eta * eta))[:, None] * liquid_air
    return gamma * (np.einsum("w,wik->ik", cos, geometry.wetted_area_gradient) - liquid_air)
