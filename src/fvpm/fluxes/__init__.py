"""Inviscid fluxes and equation of state of the weakly compressible FVPM (paper §II, docs/method.md §8).

- :mod:`fvpm.fluxes.eos`: Murnaghan–Tait equation of state (paper eq 2), gauge pressure,
  sound speed and its inverse, the elastic energy, as scalar ``@njit`` functions and numpy
  ufuncs.
- :mod:`fvpm.fluxes.riemann`: numerical fluxes through a moving interface (ALE): Rusanov and
  AUSM+-up (Liou 2006), scalar ``@njit`` functions returning (f_mass, f_mx, f_my, f_mz), the
  outflow from the left particle per unit interface area, with F(L,R;n,w) = −F(R,L;−n,−w)
  holding bitwise.
- :mod:`fvpm.fluxes.wall`: the wall boundary flux (the particle against its mirror state) and
  the no-slip wall shear stress.
"""

from fvpm.fluxes.eos import (
    density,
    elastic_energy,
    pressure,
    sound_speed,
    tait_density,
    tait_elastic_energy,
    tait_pressure,
    tait_sound_speed,
)
from fvpm.fluxes.riemann import (
    ausm_up_diffusion_weights,
    ausm_up_flux,
    ausm_up_interface,
    physical_flux,
    rusanov_flux,
)
from fvpm.fluxes.wall import wall_force

__all__ = [
    "tait_pressure",
    "tait_sound_speed",
    "tait_density",
    "pressure",
    "sound_speed",
    "density",
    "tait_elastic_energy",
    "elastic_energy",
    "physical_flux",
    "rusanov_flux",
    "ausm_up_flux",
    "ausm_up_interface",
    "ausm_up_diffusion_weights",
    "wall_force",
]
