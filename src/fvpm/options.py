"""The names of the scheme options, spelled once.

The configuration (:mod:`fvpm.config`) validates user input against these tables, and the
compiled kernels receive the integer codes, so a name is never repeated as a string literal
elsewhere.
"""

__all__ = ["FLUXES", "AUSM_UP", "LIMITERS", "UNLIMITED", "INTEGRATORS", "SSP_RK2",
           "GEOMETRY_UPDATES", "SURFACE_ENERGIES", "PAPER", "WETTING_ENERGIES", "FLAT_FACE",
           "PRESSURE_CONSISTENCY"]

#: Interface flux (numerics.flux) → kernel code: AUSM+-up (Liou 2006) or Rusanov.
FLUXES = {"ausm+up": 0, "rusanov": 1}
AUSM_UP = tuple(FLUXES)[0]

#: Slope limiter of the second-order reconstruction (numerics.limiter) → kernel code.
LIMITERS = {"van-albada": 0, "minmod": 1, "none": 2}
#: The unlimited reconstruction, the only one numerics.kappa blends.
UNLIMITED = tuple(LIMITERS)[2]

#: Explicit SSP Runge–Kutta scheme (numerics.integrator) → the length s of its stability
#: interval on the negative real axis: |R(−x)| ≤ 1 for 0 ≤ x ≤ s, with R the growth factor
#: of one step on dy/dt = λy, x = −λΔt. SSP-RK3: R(z) = 1 + z + z²/2 + z³/6, s the real root
#: of R(−s) = −1; SSP-RK2: R(z) = 1 + z + z²/2, R(−2) = 1. The time step uses s for the
#: stiff pressure diffusion of AUSM+-up (fvpm.solver.stability).
INTEGRATORS = {"ssp-rk3": 2.5127453266183286, "ssp-rk2": 2.0}
SSP_RK2 = tuple(INTEGRATORS)[1]

#: When the exact geometry is recomputed within a time step (numerics.geometry_update):
#: once per step at the predicted mid-step positions, reused by every stage (default), or
#: at every Runge–Kutta stage (the exact-in-time reference, three times the cost).
GEOMETRY_UPDATES = ("mid-step", "every-stage")

#: The liquid–air surface energy (numerics.surface_tension_correction), docs/method.md §6:
#: "paper": γ c A with eq 29's factor c = 1 − 1/η² (η = (r_i + r_j)/d_ref, d_ref the initial
#: spacing); "none": γ A, the exact area of the union of balls.
SURFACE_ENERGIES = ("paper", "none")
PAPER = SURFACE_ENERGIES[0]

#: The wetting energy (numerics.wetting_correction), docs/method.md §7: "none": γ cos θ_w A_LS,w
#: of eq 30–34, the exact area of the wetted discs; "flat-face": γ s cos θ_w A_LS,w with
#: s = c k_flat, the liquid–air energy's own factor per unit smooth area on a flat (100) face
#: of the simple cubic lattice at r/d_ref (c of numerics.surface_tension_correction, k_flat
#: that face's area excess), so that Young's balance weighs both surfaces alike.
WETTING_ENERGIES = ("none", "flat-face")
FLAT_FACE = WETTING_ENERGIES[1]


#: Where the pressure force is made consistent for linear pressure fields
#: (numerics.consistent_pressure, fvpm.solver.consistency): "walls" (default) in every domain
#: with a wall; "always", also in free-surface flows without walls; "off", the plain FVPM flux
#: balance. "walls" because the defect it removes is large only next to walls; in free drops
#: the correction lowers the stability limit (the 5864-particle cube drop failed at CFL 0.5).
PRESSURE_CONSISTENCY = ("walls", "always", "off")
