"""Right-hand side of the semi-discrete FVPM (paper eq 3–7) on the exact geometry.

For particle i with neighbours j (interface area vector Δ_ij, unit normal n = Δ_ij/|Δ_ij|,
interface normal velocity w = ẋ_ij·n with ẋ_ij of eq 6, i.e. w = (ẋ_j·Γ_ij − ẋ_i·Γ_ji)/|Δ_ij|):

    d m_i/dt     = − Σ_j |Δ_ij| F_mass(i, j)                               (eq 3, mass)
    d (mC)_i/dt  = − Σ_j |Δ_ij| F_mom(i, j) + Σ_j s_ij·Δ_ij + m_i g          (eq 3, momentum)
    d V_i/dt     =   Σ_j (ẋ_j·Γ_ij − ẋ_i·Γ_ji) + ẋ_i·B_i                    (eq 4 with eq 6)

F is the inviscid flux through the moving interface (``fvpm.fluxes.riemann``), s_ij the
Newtonian deviatoric stress at the interface. With ``numerics.consistent_pressure`` each
pair's momentum flux also carries K_ij ḡ_ij, the antisymmetric correction that makes the
pressure force exact for linear pressure fields (:mod:`fvpm.solver.consistency`; its wall
part joins the wall force). Free surface (docs/method.md §8): zero gauge pressure and
a boundary moving with the fluid, so the boundary term of eq 3 carries nothing; the pressure of
a surface particle acts through Σ_j Δ_ij = −B_i.

Walls (docs/method.md §7): B_i = E_i + W_i. The wetted part W_i is a fixed face with the wall
flux of :mod:`fvpm.fluxes.wall` (no mass, the wall pressure, the no-slip shear), a force of the
wall on the particle; and since it does not move, eq 4's boundary term is ẋ_i·E_i (only the
liquid–air part of the sphere sweeps volume), computed as ẋ_i·(B_i − W_i), which is ẋ_i·B_i
bitwise where there are no walls.

Every pair is visited once (a parallel loop over pairs writes one flux per pair) and applied
with opposite signs by a per-particle gather over that particle's pairs, so the sums have no
races, are deterministic, and conserve mass and momentum to round-off. All kernels read the
pairs from one bundle built by the geometry (:class:`fvpm.geometry.PairData`): indices,
displacements, Γ_ij, Γ_ji, Δ_ij, |Δ_ij| and the per-particle CSR; per-particle loops run over
the owned particles only (``n_owned``), so a halo can be appended later.

:func:`right_hand_side` composes one evaluation of L(U) from these kernels: it is the only
place where the rates are assembled (the time integration lives in
:mod:`fvpm.solver.integrator`, the surface-energy forces in :mod:`fvpm.surface_tension`).

Second order: the renormalised FVPM gradient ∇φ_i = M_i⁻¹ ½ Σ_j (φ_j − φ_i) Δ_ij with
M_i = ½ Σ_j Δ_ij ⊗ (x_j − x_i), which is exact for linear fields (the plain FVPM gradient
(1/V_i) ½ Σ_j (φ_j − φ_i) Δ_ij follows from eq 3's discretisation of ∇ and Σ_j Δ_ij = −B_i,
and is only zeroth-order consistent on irregular particles). Interface states by the edge-based
MUSCL reconstruction (Löhner, Applied CFD Techniques, 2nd ed., 2008, §10.3): with δ = φ_j − φ_i
and d = x_j − x_i, φ_L = φ_i + ½ L(2∇φ_i·d − δ, δ), φ_R = φ_j − ½ L(2∇φ_j·d − δ, δ), L the van
Albada or minmod limiter, applied to ρ and C (p follows from the EOS). Without a limiter, L is
van Leer's κ-scheme blend L(a, b) = ½[(1 − κ) a + (1 + κ) b] of the upwind-side difference
a = 2∇φ_i·d − δ and the central one b = δ (van Leer, "Upwind-difference methods for
aerodynamic problems governed by the Euler equations", Lect. Appl. Math. 22, 1985): κ = 0
(default) is φ_L = φ_i + ½∇φ_i·d, κ = 1/3 is third order on a uniform 1-D grid, κ = 1/2
(QUICK) interpolates a parabola through φ_i, φ_j with the slope ∇φ_i. Where the gradients
are exact for quadratic fields the jump φ_R − φ_L vanishes for every κ; on irregular particles
the renormalised gradient is exact only for linear fields, and its error enters the jump with
weight (1 − κ)/2, which is what κ > 0 reduces.

Viscous stress at the interface: the mean of the particle velocity gradients, corrected along
d so that its directional derivative is the two-point difference (the usual face gradient of
unstructured finite volumes, e.g. Blazek, Computational Fluid Dynamics, 3rd ed., §5.4):
G_ij = Ḡ + ((C_j − C_i) − Ḡ d) ⊗ d/|d|², s = μ (G + Gᵀ − ⅔ tr G I).
"""

from dataclasses import dataclass
from typing import Callable, NamedTuple

import numpy as np
from numba import njit, prange

from fvpm.constants import GRADIENT_AMPLIFICATION_MAX, LIMITER_EPS
from fvpm.domain import Domain
from fvpm.fluxes import (
    ausm_up_flux,
    pressure,
    rusanov_flux,
    sound_speed,
    tait_pressure,
    tait_sound_speed,
    wall_force,
)
from fvpm.geometry.pairs import add_half_moment
from fvpm.options import FLUXES, LIMITERS, PRESSURE_CONSISTENCY, UNLIMITED
from fvpm.solver.consistency import consistency_forces
from fvpm.solver.state import Rates

__all__ = ["Scheme", "RhsParams", "StageResult", "Renormalisation", "right_hand_side",
           "renormalisation", "gradients",
           "pair_fluxes", "gather", "volume_rate"]

FLUX_RUSANOV = FLUXES["rusanov"]
LIMITER_MINMOD = LIMITERS["minmod"]
LIMITER_NONE = LIMITERS[UNLIMITED]
CONSISTENT_AT_WALLS, CONSISTENT_ALWAYS, _ = PRESSURE_CONSISTENCY


class Scheme(NamedTuple):
    """The scalars of the interface flux, passed to the kernels as one tuple: order (1, 2),
    limiter and flux codes (fvpm.options), κ of the unlimited reconstruction, AUSM+-up's
    M_inf, K_p and K_u, viscosity μ [Pa s], Tait ρ0 [kg/m³], a [m/s] and exponent."""

    order: int
    limiter: int
    kappa: float
    flux: int
    mach_cutoff: float
    pressure_diffusion: float
    velocity_diffusion: float
    viscosity: float
    density: float
    sound_speed: float
    tait_exponent: float


@dataclass(frozen=True)
class RhsParams:
    """Everything L(U) needs besides the state and the geometry, fixed for a run.

    scheme: the flux scalars; gravity (3,) [m/s²]; gradients: whether the reconstruction,
    the viscous stress or the pressure consistency needs particle gradients; domain: its
    walls (normals, no-slip flags, and the particle velocity limit towards them,
    :meth:`fvpm.domain.Domain.limit_approach`); prescribed_velocity: optional (positions, t) → (N, 3) particle velocity replacing the
    fluid velocity, with the fluid frozen (kinematic tests); consistent_pressure: whether the
    pressure-consistency correction applies (numerics.consistent_pressure "always", or
    "walls" in a domain with walls).
    """

    scheme: Scheme
    gravity: np.ndarray
    gradients: bool
    domain: Domain
    prescribed_velocity: Callable | None = None
    consistent_pressure: bool = False

    @classmethod
    def from_config(cls, config, domain, prescribed_velocity=None) -> "RhsParams":
        f, nm = config.fluid, config.numerics
        scheme = Scheme(nm.order, LIMITERS[nm.limiter], nm.kappa, FLUXES[nm.flux],
                        nm.mach_cutoff, nm.pressure_diffusion, nm.velocity_diffusion,
                        f.viscosity, f.density, f.sound_speed, f.tait_exponent)
        consistent = (nm.consistent_pressure == CONSISTENT_ALWAYS
                      or (nm.consistent_pressure == CONSISTENT_AT_WALLS and domain.n_walls > 0))
        return cls(scheme, np.asarray(f.gravity, dtype=np.float64),
                   nm.order == 2 or f.viscosity > 0.0 or consistent, domain,
                   prescribed_velocity, consistent)


class StageResult(NamedTuple):
    """Primitives and rates of one evaluation: density (N,) [kg/m³] = m_i/V_i, gauge pressure
    (N,) [Pa] (eq 2), sound speed (N,) [m/s], rates."""

    density: np.ndarray
    pressure: np.ndarray
    sound_speed: np.ndarray
    rates: Rates


def right_hand_side(state, geometry, volume, params: RhsParams, surface_flux=None,
                    surface_wall_force=None, shift=None, consistency=None,
                    renorm=None) -> StageResult:
    """L(U) of eq 3–7 at ``state`` on ``geometry`` (its pair data, B_i and wall shares), with
    the particle volumes ``volume`` (N,) [m³] that define the density ρ_i = m_i/V_i.

    surface_flux: optional (P, 3) [N] momentum flux from i to j of the surface-energy forces
    (:mod:`fvpm.surface_tension`), added to the pressure and viscous fluxes;
    surface_wall_force: optional (N, 3) [N] their particle–wall part (contact line, wetting),
    added to the wall force; shift: optional (N, 3) [m/s] particle-shifting velocity
    (:mod:`fvpm.solver.shifting`) added to the fluid velocity to give ẋ (ALE);
    consistency: optional :class:`fvpm.solver.consistency.Consistency` of this geometry, the
    pressure-force correction (its wall part is added to the wall force); renorm: the
    :class:`Renormalisation` of this geometry where the caller keeps it for several stages
    (None: computed here when gradients are needed).
    """
    pd = geometry.pair_data
    sc = params.scheme
    rho = state.mass / volume
    vel = state.velocity
    p = pressure(rho, sc.density, sc.sound_speed, sc.tait_exponent)
    c = sound_speed(rho, sc.density, sc.sound_speed, sc.tait_exponent)
    n = len(rho)
    prescribed = params.prescribed_velocity is not None
    xdot = (np.ascontiguousarray(params.prescribed_velocity(state.positions, state.t))
            if prescribed else vel)
    if params.gradients:
        if renorm is None:
            renorm = renormalisation(pd, n)
        grad = gradients(np.column_stack([rho, vel]), pd, volume, renorm)
    else:
        grad = np.zeros((n, 4, 3))
    exposed = geometry.boundary - geometry.wall_vector     # E_i (module docstring)
    if shift is not None and not prescribed:
        xdot = vel + shift
    if params.domain.n_walls and not prescribed:
        xdot = params.domain.limit_approach(state.positions, state.radii, xdot)
    fm, fmom, q = pair_fluxes(pd, xdot, rho, vel, grad, sc)
    if surface_flux is not None:
        fmom += surface_flux
    consistent_wall = None
    if consistency is not None:
        # ∇p_i = a_i² ∇ρ_i (the equation of state's slope c² times the density gradient)
        grad_p = grad[:, 0, :] * (c * c)[:, None]
        consistent_wall = consistency_forces(consistency, pd, grad_p, fmom)
    dm, dmom, dv = gather(fm, fmom, q, pd, xdot, exposed, state.mass, params.gravity)
    total = None
    if geometry.wall_area.shape[1]:
        force = wall_force(geometry.wall_area, geometry.wall_height,
                           params.domain.wall_normals, params.domain.no_slip, rho, vel, grad,
                           pd, sc)
        if surface_wall_force is not None:
            force += surface_wall_force
        if consistent_wall is not None:
            force += consistent_wall
        dmom += force
        total = force.sum(axis=0)
    if prescribed:
        dm = np.zeros(n)
        dmom = np.zeros((n, 3))
        total = None if total is None else np.zeros(3)
    return StageResult(rho, p, c, Rates(xdot, dm, dmom, dv, total))


@njit(cache=True)
def _first_cofactors(m):
    """det m and the cofactors of its first row (3×3), for the inverse by cofactors."""
    c00 = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
    c01 = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
    c02 = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
    det = m[0, 0] * c00 + m[0, 1] * c01 + m[0, 2] * c02
    return det, c00, c01, c02


class Renormalisation(NamedTuple):
    """M_i⁻¹ of one geometry, shared by every stage on it: inverse (N, 3, 3) [1/m³] of
    M_i = ½ Σ_j Δ_ij ⊗ (x_j − x_i) and its Frobenius norm inverse_norm (N,) [1/m³], both zero
    where det M_i = 0."""

    inverse: np.ndarray
    inverse_norm: np.ndarray


@njit(cache=True, parallel=True)
def renormalisation(pd, n):
    """The :class:`Renormalisation` of the pairs ``pd`` of n particles. M_i depends on the
    geometry only, so a step that keeps one geometry for its stages (mid-step, sub-cycle)
    computes it once; the stages then sum only the field differences (:func:`gradients`)."""
    inverse = np.zeros((n, 3, 3))
    norm = np.zeros(n)
    for i in prange(pd.n_owned):
        m = np.zeros((3, 3))
        for s in range(pd.start[i], pd.start[i + 1]):
            # the pair's ½ Δ_ac ⊗ d_ac is the same for a and c (both factors change sign), so
            # the sign of the entry is not needed
            add_half_moment(m, pd, pd.pair[s])
        d, c00, c01, c02 = _first_cofactors(m)
        if d != 0.0:
            # inverse of m by cofactors
            inverse[i, 0, 0] = c00 / d
            inverse[i, 1, 0] = c01 / d
            inverse[i, 2, 0] = c02 / d
            inverse[i, 0, 1] = (m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]) / d
            inverse[i, 1, 1] = (m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]) / d
            inverse[i, 2, 1] = (m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]) / d
            inverse[i, 0, 2] = (m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]) / d
            inverse[i, 1, 2] = (m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]) / d
            inverse[i, 2, 2] = (m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]) / d
            f2 = 0.0
            for r in range(3):
                for c in range(3):
                    f2 += inverse[i, r, c] * inverse[i, r, c]
            norm[i] = np.sqrt(f2)
    return Renormalisation(inverse, norm)


@njit(cache=True, parallel=True)
def gradients(fields, pd, volume, renorm):
    """Renormalised FVPM gradients of the columns of ``fields`` (N, K): returns (N, K, 3).

    renorm: the :class:`Renormalisation` of ``pd``. Falls back to the plain FVPM gradient
    (1/V_i)·b_i where M_i is singular or ill-conditioned, V_i‖M_i⁻¹‖_F above
    GRADIENT_AMPLIFICATION_MAX, with V_i = volume[i] (the stage's volume).

    Why the amplification and not det M_i: the renormalised gradient multiplies whatever part
    of b_i is not the linear field's by M_i⁻¹. A particle pressed onto a wall at a contact
    line had det M_i = 4.5e-5 V_i³ (above any small det threshold) with singular values 0.75,
    0.60 and 1.0e-4 V_i (amplification 1.0e4): its gradients, and with them its viscous
    stress, came out 10² to 10⁴ times too large, and a 40° sessile drop blew up after 0.24 s
    (docs/method.md §8).
    """
    n, nf = fields.shape
    out = np.zeros((n, nf, 3))
    inv = renorm.inverse
    for i in prange(pd.n_owned):
        b = np.zeros((nf, 3))
        for s in range(pd.start[i], pd.start[i + 1]):
            p = pd.pair[s]
            a, c = pd.first[p], pd.second[p]
            # ½ (φ_c − φ_a) Δ_ac is the same for a and c (both factors change sign)
            for k in range(nf):
                df = 0.5 * (fields[c, k] - fields[a, k])
                for r in range(3):
                    b[k, r] += df * pd.delta[p, r]
        v = volume[i]
        amplification = v * renorm.inverse_norm[i]
        if 0.0 < amplification <= GRADIENT_AMPLIFICATION_MAX:
            for k in range(nf):
                for r in range(3):
                    out[i, k, r] = (inv[i, r, 0] * b[k, 0] + inv[i, r, 1] * b[k, 1]
                                    + inv[i, r, 2] * b[k, 2])
        else:
            for k in range(nf):
                for r in range(3):
                    out[i, k, r] = b[k, r] / v
    return out


@njit(cache=True)
def _limit(a, b, kind, kappa):
    """Slope limiter L(a, b): van Albada (smooth) or minmod, 0 at extrema (a b ≤ 0); or none:
    the unlimited κ-scheme blend ½[(1 − κ) a + (1 + κ) b] (smooth flows; κ = 0: ½(a + b),
    i.e. φ_L = φ_i + ∇φ_i·d/2)."""
    if kind == LIMITER_NONE:
        return 0.5 * ((1.0 - kappa) * a + (1.0 + kappa) * b)
    if a * b <= 0.0:
        return 0.0
    if kind == LIMITER_MINMOD:
        return a if abs(a) < abs(b) else b
    eps = LIMITER_EPS * (a * a + b * b) + 1e-300
    return ((b * b + eps) * a + (a * a + eps) * b) / (a * a + b * b + 2.0 * eps)


@njit(cache=True, inline="always")
def _muscl(a, b, grad, i, j, k, d0, d1, d2, limiter, kappa):
    """Edge-based MUSCL interface states of field k between particles i (value a) and j
    (value b), d = x_j − x_i: φ_L = a + ½ L(2∇φ_i·d − δ, δ), φ_R = b − ½ L(2∇φ_j·d − δ, δ)."""
    dlt = b - a
    gi = grad[i, k, 0] * d0 + grad[i, k, 1] * d1 + grad[i, k, 2] * d2
    gj = grad[j, k, 0] * d0 + grad[j, k, 1] * d1 + grad[j, k, 2] * d2
    return (a + 0.5 * _limit(2.0 * gi - dlt, dlt, limiter, kappa),
            b - 0.5 * _limit(2.0 * gj - dlt, dlt, limiter, kappa))


@njit(cache=True, parallel=True)
def pair_fluxes(pd, xdot, rho, vel, grad, scheme):
    """Per pair p = (i, j): total mass and momentum flux from i to j, and the volume flux.

    grad: (N, ≥4, 3) gradients of (ρ, Cx, Cy, Cz) (used for order 2 and for viscosity);
    scheme: a :class:`Scheme`.
    Returns fm (P,), fmom (P, 3) [already × |Δ|, viscous traction included] and q (P,):
    q = ẋ_j·Γ_ij − ẋ_i·Γ_ji, the contribution of the pair to dV_i/dt (−q to dV_j/dt).
    """
    order, limiter, kappa, flux_kind, mach_cutoff, kp, ku, mu, rho0, a0, gam = scheme
    gamma_ij, gamma_ji, delta = pd.gamma_ij, pd.gamma_ji, pd.delta
    n_pairs = pd.first.shape[0]
    fm = np.zeros(n_pairs)
    fmom = np.zeros((n_pairs, 3))
    q = np.zeros(n_pairs)
    for p in prange(n_pairs):
        i, j = pd.first[p], pd.second[p]
        qq = 0.0
        for r in range(3):
            qq += xdot[j, r] * gamma_ij[p, r] - xdot[i, r] * gamma_ji[p, r]
        q[p] = qq
        area = pd.area[p]
        if area == 0.0:
            continue
        nx, ny, nz = delta[p, 0] / area, delta[p, 1] / area, delta[p, 2] / area
        w = qq / area
        d0 = pd.disp[p, 0]
        d1 = pd.disp[p, 1]
        d2 = pd.disp[p, 2]
        # left/right states ρ, C (scalars: no allocation per pair)
        rl, rr = rho[i], rho[j]
        ul0, ur0 = vel[i, 0], vel[j, 0]
        ul1, ur1 = vel[i, 1], vel[j, 1]
        ul2, ur2 = vel[i, 2], vel[j, 2]
        if order == 2:
            rl, rr = _muscl(rl, rr, grad, i, j, 0, d0, d1, d2, limiter, kappa)
            ul0, ur0 = _muscl(ul0, ur0, grad, i, j, 1, d0, d1, d2, limiter, kappa)
            ul1, ur1 = _muscl(ul1, ur1, grad, i, j, 2, d0, d1, d2, limiter, kappa)
            ul2, ur2 = _muscl(ul2, ur2, grad, i, j, 3, d0, d1, d2, limiter, kappa)
        pl = tait_pressure(rl, rho0, a0, gam)
        pr = tait_pressure(rr, rho0, a0, gam)
        cl = tait_sound_speed(rl, rho0, a0, gam)
        cr = tait_sound_speed(rr, rho0, a0, gam)
        if flux_kind == FLUX_RUSANOV:
            f0, f1, f2, f3 = rusanov_flux(nx, ny, nz, w, rl, ul0, ul1, ul2, pl, cl,
                                          rr, ur0, ur1, ur2, pr, cr)
        else:
            f0, f1, f2, f3 = ausm_up_flux(nx, ny, nz, w, rl, ul0, ul1, ul2, pl, cl,
                                          rr, ur0, ur1, ur2, pr, cr, mach_cutoff, kp, ku)
        fm[p] = area * f0
        fmom[p, 0] = area * f1
        fmom[p, 1] = area * f2
        fmom[p, 2] = area * f3
        if mu > 0.0:
            dd = d0 * d0 + d1 * d1 + d2 * d2
            # g_ab = ∂C_a/∂x_b at the interface (scalars: nothing allocated per pair)
            g00, g01, g02 = _interface_velocity_gradient(vel, grad, i, j, 0, d0, d1, d2, dd)
            g10, g11, g12 = _interface_velocity_gradient(vel, grad, i, j, 1, d0, d1, d2, dd)
            g20, g21, g22 = _interface_velocity_gradient(vel, grad, i, j, 2, d0, d1, d2, dd)
            div = g00 + g11 + g22
            iso = mu * (2.0 / 3.0) * div
            dx_, dy_, dz_ = delta[p, 0], delta[p, 1], delta[p, 2]
            # traction s·Δ_ij, s = μ(g + gᵀ) − ⅔ μ (∇·C) I, acts on i, its opposite on j
            fmom[p, 0] -= ((mu * (g00 + g00) - iso) * dx_ + mu * (g01 + g10) * dy_
                           + mu * (g02 + g20) * dz_)
            fmom[p, 1] -= (mu * (g10 + g01) * dx_ + (mu * (g11 + g11) - iso) * dy_
                           + mu * (g12 + g21) * dz_)
            fmom[p, 2] -= (mu * (g20 + g02) * dx_ + mu * (g21 + g12) * dy_
                           + (mu * (g22 + g22) - iso) * dz_)
    return fm, fmom, q


@njit(cache=True, inline="always")
def _interface_velocity_gradient(vel, grad, i, j, a, d0, d1, d2, dd):
    """Row a of ∇C at the interface of i and j, d = x_j − x_i, dd = |d|²: the mean of the two
    particles' gradients with its component along d replaced by the difference quotient,
    ḡ + ((C_j − C_i)_a − ḡ·d) d/|d|² (so that it is consistent with the jump along the pair)."""
    g0 = 0.5 * (grad[i, a + 1, 0] + grad[j, a + 1, 0])
    g1 = 0.5 * (grad[i, a + 1, 1] + grad[j, a + 1, 1])
    g2 = 0.5 * (grad[i, a + 1, 2] + grad[j, a + 1, 2])
    corr = ((vel[j, a] - vel[i, a]) - (g0 * d0 + g1 * d1 + g2 * d2)) / dd
    return g0 + corr * d0, g1 + corr * d1, g2 + corr * d2


@njit(cache=True, parallel=True)
def gather(fm, fmom, q, pd, xdot, boundary, mass, gravity):
    """Per-particle sums of the pair fluxes with their signs (no races), plus gravity and ẋ·B
    (``boundary``: the moving part of B_i, E_i; see the module docstring)."""
    n = mass.shape[0]
    dm = np.zeros(n)
    dmom = np.zeros((n, 3))
    dv = np.zeros(n)
    for i in prange(pd.n_owned):
        a = 0.0
        b0 = 0.0
        b1 = 0.0
        b2 = 0.0
        c = 0.0
        for s in range(pd.start[i], pd.start[i + 1]):
            p = pd.pair[s]
            sg = pd.sign[s]
            a -= sg * fm[p]
            b0 -= sg * fmom[p, 0]
            b1 -= sg * fmom[p, 1]
            b2 -= sg * fmom[p, 2]
            c += sg * q[p]
        dm[i] = a
        dmom[i, 0] = b0 + mass[i] * gravity[0]
        dmom[i, 1] = b1 + mass[i] * gravity[1]
        dmom[i, 2] = b2 + mass[i] * gravity[2]
        dv[i] = c + (xdot[i, 0] * boundary[i, 0] + xdot[i, 1] * boundary[i, 1]
                     + xdot[i, 2] * boundary[i, 2])
    return dm, dmom, dv


@njit(cache=True, parallel=True)
def volume_rate(pd, xdot, boundary):
    """dV_i/dt of eq 4 with eq 6: Σ_j (ẋ_j·Γ_ij − ẋ_i·Γ_ji) + ẋ_i·B_i (N,) [m³/s]
    (``boundary``: the moving part of B_i, E_i = B_i − W_i with walls). Each pair term is
    computed identically from both ends, so it enters them with exactly opposite values."""
    n = boundary.shape[0]
    dv = np.zeros(n)
    for i in prange(pd.n_owned):
        c = 0.0
        for s in range(pd.start[i], pd.start[i + 1]):
            p = pd.pair[s]
            a, b = pd.first[p], pd.second[p]
            qq = 0.0
            for r in range(3):
                qq += xdot[b, r] * pd.gamma_ij[p, r] - xdot[a, r] * pd.gamma_ji[p, r]
            c += pd.sign[s] * qq
        dv[i] = c + (xdot[i, 0] * boundary[i, 0] + xdot[i, 1] * boundary[i, 1]
                     + xdot[i, 2] * boundary[i, 2])
    return dv
