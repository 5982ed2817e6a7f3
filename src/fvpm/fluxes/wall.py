"""Wall boundary flux: the particle against its mirror state (paper eq 3 with the wall part of B_i).

Particle i wets wall w over its share s_iw of the wetted disc (:mod:`fvpm.geometry.walls`);
that face is part of its boundary, with outward normal n = −n_w, and it does not move. The
flux through it is the Riemann problem of the particle's state against its mirror image,
(ρ, C − 2(C·n)n), with face speed w = 0 (the usual reflecting-wall ghost state of finite
volumes, e.g. Toro, Riemann Solvers and Numerical Methods, 3rd ed., §6.3.3):

* mass: zero exactly (no penetration: the mirror makes the normal velocity at the face zero,
  and the wall carries no mass, so the mass flux is set to 0, not computed);
* momentum: the normal component of the numerical momentum flux, p_w n, with p_w the wall
  pressure the flux function returns (for Rusanov p + ρ u_n² + (|u_n| + c) ρ u_n with
  u_n = C·n, the velocity towards the wall; for AUSM+-up its interface pressure). A mirror
  flux has no tangential momentum: the wall is free-slip;
* no-slip walls add the wall shear stress μ C_t/h_iw on the share (C_t the velocity parallel to
  the wall, h_iw the particle's distance to the wall: the one-sided velocity gradient).

Second order: the density at the wall is the particle's extrapolated along the wall normal,
ρ_i − h_iw ∇ρ_i·n_w, with the increment bounded by the particle's largest difference to a
neighbour, max_j |ρ_j − ρ_i| (the neighbours lie at least as far as the wall, h_iw < r_i, so a
smooth profile is never clipped, while a jump is not amplified). Why not a MUSCL limiter
against the mirror: the mirror has the particle's density, so it would always clip to the
particle's value; nor the local-extremum bound of Barth & Jespersen (AIAA paper 89-0366,
1989): at the bottom of a resting column the particle itself is the largest density around,
and the bound would clip again. Clipped (first order), the column carries the bottom
particles' pressure to the wall, ρ g h_iw too low, and every particle's pressure is off by
that much (measured: the bottom layer of an 8-layer column 4.2 % of ρ g H too high, against
1.2 % with the extrapolation).

The force on each particle is written by that particle only (no races); its sum over the
particles is the force of the walls on the fluid, booked as wall impulse in the momentum
balance.
"""

import numpy as np
from numba import njit, prange

from fvpm.fluxes.eos import tait_pressure, tait_sound_speed
from fvpm.fluxes.riemann import ausm_up_flux, rusanov_flux
from fvpm.geometry.pairs import pair_partner
from fvpm.options import FLUXES

__all__ = ["wall_force"]

FLUX_RUSANOV = FLUXES["rusanov"]


@njit(cache=True)
def _density_spread(i, rho, pd):
    """max over the neighbours j of particle i of |ρ_j − ρ_i|."""
    spread = 0.0
    for s in range(pd.start[i], pd.start[i + 1]):
        j = pair_partner(pd, s)
        spread = max(spread, abs(rho[j] - rho[i]))
    return spread


@njit(cache=True, parallel=True)
def wall_force(shares, heights, normals, no_slip, rho, vel, grad, pd, scheme):
    """(N, 3) [N] force of the walls on each particle (module docstring).

    shares, heights: (N, W) [m², m] s_iw and h_iw; normals: (W, 3) n_w; no_slip: (W,) bool;
    rho (N,) [kg/m³], vel (N, 3) [m/s], grad (N, ≥1, 3) with ∇ρ in column 0 (order 2);
    pd: the pair data (for the neighbour densities); scheme: :class:`fvpm.solver.rhs.Scheme`.
    """
    order, _limiter, _kappa, flux_kind, mach_cutoff, kp, ku, mu, rho0, a0, gam = scheme
    n, n_walls = shares.shape
    force = np.zeros((n, 3))
    for i in prange(pd.n_owned):
        f0 = 0.0
        f1 = 0.0
        f2 = 0.0
        spread = -1.0              # max_j |ρ_j − ρ_i|, once per particle, when first needed
        for w in range(n_walls):
            s = shares[i, w]
            if s == 0.0:
                continue
            nwx, nwy, nwz = normals[w, 0], normals[w, 1], normals[w, 2]
            h = heights[i, w]
            r = rho[i]
            if order == 2:
                if spread < 0.0:
                    spread = _density_spread(i, rho, pd)
                r = r - h * (grad[i, 0, 0] * nwx + grad[i, 0, 1] * nwy + grad[i, 0, 2] * nwz)
                r = min(max(r, rho[i] - spread), rho[i] + spread)
            ux, uy, uz = vel[i, 0], vel[i, 1], vel[i, 2]
            un = -(ux * nwx + uy * nwy + uz * nwz)         # C·n with n = −n_w
            mx, my, mz = ux + 2.0 * un * nwx, uy + 2.0 * un * nwy, uz + 2.0 * un * nwz
            p = tait_pressure(r, rho0, a0, gam)
            c = tait_sound_speed(r, rho0, a0, gam)
            if flux_kind == FLUX_RUSANOV:
                _, g0, g1, g2 = rusanov_flux(-nwx, -nwy, -nwz, 0.0, r, ux, uy, uz, p, c,
                                             r, mx, my, mz, p, c)
            else:
                _, g0, g1, g2 = ausm_up_flux(-nwx, -nwy, -nwz, 0.0, r, ux, uy, uz, p, c,
                                             r, mx, my, mz, p, c, mach_cutoff, kp, ku)
            # the wall pressure: the normal part of the outflow momentum flux, F·n = −F·n_w
            pw = -(g0 * nwx + g1 * nwy + g2 * nwz)
            # outflow −(p_w n) s from the particle: a push p_w s n_w away from the wall
            f0 += pw * s * nwx
            f1 += pw * s * nwy
            f2 += pw * s * nwz
            if mu > 0.0 and no_slip[w]:
                vn = ux * nwx + uy * nwy + uz * nwz
                k = mu * s / h
                f0 -= k * (ux - vn * nwx)
                f1 -= k * (uy - vn * nwy)
                f2 -= k * (uz - vn * nwz)
        force[i, 0] = f0
        force[i, 1] = f1
        force[i, 2] = f2
    return force
