"""Surface tension from the exact free-surface area (paper §IV, eq 22–29, docs/method.md §6)."""

from fvpm.surface_tension.area import (
    dilation_stiffness,
    flat_face_excess,
    free_surface_area,
    free_surface_area_gradient,
)
from fvpm.surface_tension.forces import (
    correction_factor,
    surface_energy,
    surface_tension_flux,
    wall_surface_force,
    wetting_factor,
)
from fvpm.surface_tension.wetting import balance_angle, wall_mode_rates, wetted_area_gradient

__all__ = ["dilation_stiffness", "flat_face_excess", "free_surface_area",
           "free_surface_area_gradient", "correction_factor", "surface_energy",
           "surface_tension_flux", "wall_surface_force", "wetting_factor",
           "wetted_area_gradient", "wall_mode_rates", "balance_angle"]
