"""The names of the scheme options, spelled once.

The configuration (:mod:`fvpm.config`) validates user input against these tables, and the
compiled kernels receive the integer codes, so a name is never repeated as a string literal
elsewhere.
"""

__all__ = ["FLUXES", "LIMITERS", "UNLIMITED", "INTEGRATORS", "GEOMETRY_UPDATES",
           "SURFACE_ENERGIES", "PAPER", "PRESSURE_CONSISTENCY"]

#: Interface flux (numerics.flux) → kernel code: AUSM+-up (Liou 2006) or Rusanov.
FLUXES = {"ausm+up": 0, "rusanov": 1}

#: Slope limiter of the second-order reconstruction (numerics.limiter) → kernel code.
LIMITERS = {"van-albada": 0, "minmod": 1, "none": 2}
#: The unlimited reconstruction, the only one numerics.kappa blends.
UNLIMITED = tuple(LIMITERS)[2]

#: Explicit SSP Runge–Kutta scheme (numerics.integrator).
INTEGRATORS = ("ssp-rk3", "ssp-rk2")

#: When the exact geometry is recomputed within a time step (numerics.geometry_update):
#: once per step at the predicted mid-step positions, reused by every stage (default), or
#: at every Runge–Kutta stage (the exact-in-time reference, three times the cost).
GEOMETRY_UPDATES = ("mid-step", "every-stage")

#: The liquid–air surface energy (numerics.surface_tension_correction), docs/method.md §6:
#: "paper": γ c A with eq 29's factor c = 1 − 1/η² (η = (r_i + r_j)/d_ref, d_ref the initial
#: spacing); "none": γ A, the exact area of the union of balls.
SURFACE_ENERGIES = ("paper", "none")
PAPER = SURFACE_ENERGIES[0]


#: Where the pressure force is made consistent for linear pressure fields
#: (numerics.consistent_pressure, fvpm.solver.consistency): "walls" (default) in every domain
#: with a wall; "always", also in free-surface flows without walls; "off", the plain FVPM flux
#: balance. "walls" because the defect it removes is large only next to walls; in free drops
#: the correction lowers the stability limit (the 5864-particle cube drop failed at CFL 0.5).
PRESSURE_CONSISTENCY = ("walls", "always", "off")
