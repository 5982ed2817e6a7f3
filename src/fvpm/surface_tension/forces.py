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

from fvpm.options import FLAT_FACE, PAPER, WETTING_ENERGIES
from fvpm.surface_tension.area import flat_face_excess

__all__ = ["correction_factor", "surface_tension_flux", "wall_surface_force", "wetting_factor",
           "surface_energy"]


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


def _particle_factor(energy: str, radii, reference_spacing: float | None) -> np.ndarray:
    """(N,) c_i of the liquid–air energy ``energy`` for each particle and its mirror in a wall:
    eq 29's factor with η_i = 2 r_i/d_ref ("paper"), or 1 ("none")."""
    r = np.asarray(radii, dtype=np.float64)
    if energy != PAPER:
        return np.ones(len(r))
    own = np.arange(len(r))
    return correction_factor(own, own, r, reference_spacing)


def wetting_factor(wetting: str, energy: str, radii, reference_spacing: float | None = None):
    """(N,) s_i [-] of the wetting energy γ Σ_w cos θ_w Σ_i s_i s_iw (docs/method.md §7): 1 for
    "none"; for "flat-face" c_i k_flat(r_i/d_ref), c_i the liquid–air factor of ``energy``
    (eq 29's 1 − 1/η_i², η_i = 2 r_i/d_ref, or 1 for "none") and k_flat the area excess of a
    flat (100) face of the simple cubic lattice of that r/Δx
    (:func:`fvpm.surface_tension.flat_face_excess`).

    Why: the union's liquid–air energy γ c A_LA carries γ c k per unit area of the smooth
    surface it stands for (k its area excess), while the wetted discs are flat. Young's
    balance then sets c k cos θ_Y = cos θ (θ_Y ≈ 150° on a 140° wall). Giving the wetted area
    the liquid–air energy's factor per unit smooth area on the flat face removes that part of
    the bias. For equal radii s is one number, and the force stays the exact gradient of
    γ(c A_LA − s Σ_w cos θ_w A_LS,w).
    """
    r = np.asarray(radii, dtype=np.float64)
    if wetting not in WETTING_ENERGIES:
        raise ValueError(f"wetting: must be one of {WETTING_ENERGIES}, got {wetting!r}")
    if wetting != FLAT_FACE:
        return np.ones(len(r))
    if not (reference_spacing and reference_spacing > 0.0):
        raise ValueError(f"reference_spacing: the wetting energy {FLAT_FACE!r} needs d_ref > 0 "
                         "(the initial particle spacing)")
    ratios, inverse = np.unique(r / reference_spacing, return_inverse=True)
    excess = np.array([flat_face_excess(float(q)) for q in ratios])[inverse]
    return _particle_factor(energy, r, reference_spacing) * excess


def wall_surface_force(geometry, gamma: float, contact_angles, energy: str, radii=None,
                       reference_spacing: float | None = None, wetting=None) -> np.ndarray:
    """(N, 3) [N] the particle–wall part of the surface-energy force (eq 30–34):
    −γ c_i ∂A_LA/∂x_i|wall + γ s_i Σ_w cos θ_w ∂A_LS,w/∂x_i (c_i = 1 if ``energy`` is "none";
    s_i: ``wetting``, (N,) from :func:`wetting_factor`, or None for 1).

    The first term is the contact-line part of the liquid–air gradient (the free arcs on the
    wall circles, ``geometry.free_surface_wall_gradient``),
    the second the wetting force of the wetted discs (``geometry.wetted_area_gradient``);
    contact_angles (W,) [rad]. Both act between a particle and a wall: the solver books their
    sum as momentum given by the walls.
    "paper": eq 29's factor scales the liquid–air energy, so it scales its wall part too, with
    η_i = 2 r_i/d_ref (the particle and its mirror); for equal radii the force is then the
    exact gradient of γ(c A_LA − Σ cos θ_w A_LS,w). The wetted discs are flat: no factor
    unless ``wetting`` gives one.
    """
    cos = np.cos(np.asarray(contact_angles, dtype=np.float64))
    liquid_air = geometry.free_surface_wall_gradient
    if energy == PAPER:
        liquid_air = _particle_factor(energy, radii, reference_spacing)[:, None] * liquid_air
    wet = np.einsum("w,wik->ik", cos, geometry.wetted_area_gradient)
    if wetting is not None:
        wet = np.asarray(wetting, dtype=np.float64)[:, None] * wet
    return gamma * (wet - liquid_air)


def surface_energy(geometry, gamma: float, contact_angles, energy: str, radii,
                   reference_spacing: float | None = None, wetting=None) -> float:
    """[J] the surface energy whose negative gradient the surface forces are:
    γ (Σ_i c_i A_i − Σ_w cos θ_w Σ_i s_i s_iw), with A_i the exposed (liquid–air) area of
    particle i, s_iw its share of the wetted area of wall w, c_i the liquid–air factor of
    ``energy`` (eq 29's 1 − 1/η_i², η_i = 2 r_i/d_ref, or 1) and s_i ``wetting`` ((N,) from
    :func:`wetting_factor`, or None for 1); contact_angles (W,) [rad].

    For equal radii it is exactly the energy of :func:`surface_tension_flux` and
    :func:`wall_surface_force` (tests/test_walls_solver.py checks the forces against its
    central differences). With unequal radii eq 29's pair factor c_ij (η from r_i + r_j) is
    not the gradient of any energy; this sum is then the energy of the particle factors.
    """
    c = _particle_factor(energy, radii, reference_spacing)
    liquid_air = float(np.dot(c, geometry.exposed_area))
    shares = geometry.wall_area
    if shares.shape[1] == 0:
        return gamma * liquid_air
    if wetting is not None:
        shares = np.asarray(wetting, dtype=np.float64)[:, None] * shares
    cos = np.cos(np.asarray(contact_angles, dtype=np.float64))
    return gamma * (liquid_air - float(cos @ shares.sum(axis=0)))
