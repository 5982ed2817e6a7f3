"""Inviscid numerical fluxes through a moving particle interface (ALE frame).

Frame
-----
FVPM (paper eq 3–6) exchanges fluxes between particles i and j through an interface with area
vector Δ_ij (eq 5), unit normal n = Δ_ij/|Δ_ij| pointing from i (left, L) to j (right, R), area
|Δ_ij|, which moves with the velocity ẋ_ij of eq 6. Only its normal speed w = ẋ_ij · n matters.
The semi-discrete balance of particle i (eq 3 with U = (ρ, ρC), eq 1) is

    d m_i/dt     = − Σ_j |Δ_ij| F_mass(L=i, R=j; n, w)
    d (m C)_i/dt = − Σ_j |Δ_ij| F_mom (L=i, R=j; n, w)      (+ viscous, gravity: elsewhere)

where F approximates the flux per unit area leaving L through the moving surface,

    F_phys(U; n, w) = [ ρ (C·n − w),   ρ C (C·n − w) + p n ]

i.e. eq 3's (U ⊗ ẋ_ij − F) · Δ_ij with the sign taken as "outflow". Only the *relative* normal
velocity C·n − w transports mass and momentum; the transported momentum density is the absolute
ρC (the conserved variable of the lab frame), and the pressure acts on the face whatever its
motion. For w = C·n (interface moving with the fluid, the Lagrangian limit) no mass crosses.

Conservation
------------
With eq 6, ẋ_ji = ẋ_ij while Δ_ji = −Δ_ij, so the pair (j, i) sees n → −n and w → −w. Pairwise
conservation of mass and momentum therefore needs

    F(L, R; n, w) = − F(R, L; −n, −w)

Both fluxes below satisfy this *bitwise* in IEEE arithmetic (not only to round-off): every
operation is written so that swapping the sides and negating (n, w) only flips signs and commutes
the operands of + and ×. Compiling them with ``fastmath`` would break that; do not.

Functions (``@njit(cache=True)``, scalars in, a tuple of 4 floats out, nothing allocated):

- ``physical_flux(nx, ny, nz, w, rho, ux, uy, uz, p)``  → F_phys above.
- ``rusanov_flux(nx, ny, nz, w, rhoL, uxL, uyL, uzL, pL, cL, rhoR, uxR, uyR, uzR, pR, cR)``
- ``ausm_up_flux(<same>, mach_inf, kp, ku)``
- ``ausm_up_interface(<same>, mach_inf, kp, ku)``  the scalar ingredients of AUSM+-up
  (diagnostics).
- ``ausm_up_diffusion_weights(first, second, area, sound_speed, mach_inf, kp)`` (numpy, per
  pair): AUSM+-up's pressure diffusion as a diffusion of density, for the time step.

K_p and K_u (``kp``, ``ku``) are the pressure- and velocity-diffusion coefficients of
Liou (2006) eq 73 and 75, 0 ≤ K ≤ 1; Liou recommends K_p = 1/4, K_u = 3/4, the defaults of
``numerics.pressure_diffusion`` and ``numerics.velocity_diffusion`` (fvpm.config).

Each flux returns (f_mass, f_mx, f_my, f_mz). c is the sound speed of each side, from the EOS
(``fvpm.fluxes.eos.tait_sound_speed``); it is an argument so that the flux stays EOS-agnostic
and the caller computes it once per particle, not once per pair.
"""

import math

import numpy as np
from numba import njit

__all__ = [
    "physical_flux",
    "rusanov_flux",
    "ausm_up_flux",
    "ausm_up_interface",
    "ausm_up_diffusion_weights",
    "AUSM_SIGMA",
    "AUSM_BETA",
]

#: σ of Liou (2006) eq 73: the pressure diffusion is switched off for M̄² ≥ 1/σ (σ = 1).
AUSM_SIGMA = 1.0
#: β of the 4th-degree Mach polynomial, Liou (2006) eq 20 / 76 (β = 1/8).
AUSM_BETA = 0.125


@njit(cache=True)
def physical_flux(nx, ny, nz, w, rho, ux, uy, uz, p):
    """Exact flux per unit area through a face with unit normal n moving at normal speed w.

        F = [ ρ v,  ρ C v + p n ],   v = C·n − w  (velocity relative to the moving face).

    Both numerical fluxes reduce to this when the left and right states coincide (consistency).
    """
    v = nx * ux + ny * uy + nz * uz - w
    return (rho * v,
            rho * ux * v + p * nx,
            rho * uy * v + p * ny,
            rho * uz * v + p * nz)


@njit(cache=True)
def rusanov_flux(nx, ny, nz, w, rhoL, uxL, uyL, uzL, pL, cL, rhoR, uxR, uyR, uzR, pR, cR):
    """Rusanov (local Lax–Friedrichs) flux through a moving face.

        F = ½ (F_phys(L) + F_phys(R)) − ½ λ (U_R − U_L),   U = (ρ, ρC),
        λ = max(|v_L| + c_L, |v_R| + c_R),                  v = C·n − w.

    Why: the flux Jacobian of F_phys(U; n, w) along n is A_n − w I, whose eigenvalues are
    v, v, v (shear / contact) and v ± c (acoustic), so λ bounds the local wave speeds seen by the
    moving face and the scheme is the simplest robust (monotone for scalar laws, positivity-
    preserving for ρ under a CFL ≤ ½ per face) baseline. In the Lagrangian limit w ≈ C·n the
    dissipation stays acoustic (λ ≈ c): Rusanov diffuses O(c Δx) even at low Mach number,
    which is why AUSM+-up is offered next to it.

    The dissipation acts on the conserved U of the lab frame; the moving face changes only the
    speeds (v instead of C·n), consistent with U ⊗ ẋ_ij in paper eq 3.
    """
    vL = nx * uxL + ny * uyL + nz * uzL - w
    vR = nx * uxR + ny * uyR + nz * uzR - w
    lam = max(abs(vL) + cL, abs(vR) + cR)
    h = 0.5 * lam
    fm = 0.5 * (rhoL * vL + rhoR * vR) - h * (rhoR - rhoL)
    fx = 0.5 * ((rhoL * uxL * vL + pL * nx) + (rhoR * uxR * vR + pR * nx)) \
        - h * (rhoR * uxR - rhoL * uxL)
    fy = 0.5 * ((rhoL * uyL * vL + pL * ny) + (rhoR * uyR * vR + pR * ny)) \
        - h * (rhoR * uyR - rhoL * uyL)
    fz = 0.5 * ((rhoL * uzL * vL + pL * nz) + (rhoR * uzR * vR + pR * nz)) \
        - h * (rhoR * uzR - rhoL * uzL)
    return fm, fx, fy, fz


# --------------------------------------------------------------------------- AUSM+-up
# Split Mach / pressure polynomials (Liou 2006 eq 18–20 and 24). The "minus" functions are
# defined through the "plus" ones, M⁻(M) = −M⁺(−M) and P⁻(M) = P⁺(−M), which is the symmetry
# Liou's formulas have; writing them this way makes the conservation identity bitwise.


@njit(cache=True)
def _m2_plus(m):
    """M⁺_(2)(M) = ¼ (M + 1)²  (Liou 2006 eq 18)."""
    return 0.25 * (m + 1.0) * (m + 1.0)


@njit(cache=True)
def _m2_minus(m):
    """M⁻_(2)(M) = −¼ (M − 1)²  (Liou 2006 eq 18)."""
    return -0.25 * (m - 1.0) * (m - 1.0)


@njit(cache=True)
def _m4_plus(m, beta):
    """M⁺_(4)(M) (Liou 2006 eq 19–20).

    |M| ≥ 1: M⁺_(1) = ½ (M + |M|);   |M| < 1: M⁺_(2) (1 − 16 β M⁻_(2)).
    """
    if abs(m) >= 1.0:
        return 0.5 * (m + abs(m))
    return _m2_plus(m) * (1.0 - 16.0 * beta * _m2_minus(m))


@njit(cache=True)
def _m4_minus(m, beta):
    """M⁻_(4)(M) = −M⁺_(4)(−M), i.e. ½(M − |M|) or M⁻_(2) (1 + 16 β M⁺_(2)) (eq 19–20)."""
    return -_m4_plus(-m, beta)


@njit(cache=True)
def _p5_plus(m, alpha):
    """P⁺_(5)(M) (Liou 2006 eq 24).

    |M| ≥ 1: M⁺_(1)/M (= 1 for M ≥ 1, 0 for M ≤ −1);
    |M| < 1: M⁺_(2) [(2 − M) − 16 α M M⁻_(2)].
    """
    if m >= 1.0:
        return 1.0
    if m <= -1.0:
        return 0.0
    return _m2_plus(m) * ((2.0 - m) - 16.0 * alpha * m * _m2_minus(m))


@njit(cache=True)
def _p5_minus(m, alpha):
    """P⁻_(5)(M) = P⁺_(5)(−M), i.e. M⁻_(2) [(−2 − M) + 16 α M M⁺_(2)] for |M| < 1 (eq 24)."""
    return _p5_plus(-m, alpha)


@njit(cache=True)
def ausm_up_interface(nx, ny, nz, w, rhoL, uxL, uyL, uzL, pL, cL, rhoR, uxR, uyR, uzR, pR, cR,
                      mach_inf, kp, ku):
    """Scalar ingredients of AUSM+-up: (a_½, M_½, M_p, p_½, p_u).

    M_p is the pressure-diffusion part of M_½ and p_u the velocity-diffusion part of p_½; the
    formulas are in :func:`ausm_up_flux`. Exposed for tests and diagnostics.
    """
    vL = nx * uxL + ny * uyL + nz * uzL - w
    vR = nx * uxR + ny * uyR + nz * uzR - w
    # interface sound speed: arithmetic mean (see ausm_up_flux for why)
    a_half = 0.5 * (cL + cR)
    mL = vL / a_half                                   # eq 69
    mR = vR / a_half
    mbar2 = (vL * vL + vR * vR) / (2.0 * a_half * a_half)   # eq 70
    mo2 = min(1.0, max(mbar2, mach_inf * mach_inf))    # eq 71
    mo = math.sqrt(mo2)
    fa = mo * (2.0 - mo)                               # eq 72
    alpha = 0.1875 * (-4.0 + 5.0 * fa * fa)            # eq 76
    rho_half = 0.5 * (rhoL + rhoR)
    # eq 73: pressure diffusion (the "p" of "-up") in the interface Mach number
    mach_p = -(kp / fa) * max(1.0 - AUSM_SIGMA * mbar2, 0.0) \
        * (pR - pL) / (rho_half * a_half * a_half)
    m_half = (_m4_plus(mL, AUSM_BETA) + _m4_minus(mR, AUSM_BETA)) + mach_p
    # eq 75: velocity diffusion (the "u") in the interface pressure
    p5p = _p5_plus(mL, alpha)
    p5m = _p5_minus(mR, alpha)
    uLn = nx * uxL + ny * uyL + nz * uzL
    uRn = nx * uxR + ny * uyR + nz * uzR
    p_u = -ku * (p5p * p5m) * (rhoL + rhoR) * (fa * a_half) * (uRn - uLn)
    p_half = (p5p * pL + p5m * pR) + p_u
    return a_half, m_half, mach_p, p_half, p_u


@njit(cache=True)
def ausm_up_flux(nx, ny, nz, w, rhoL, uxL, uyL, uzL, pL, cL, rhoR, uxR, uyR, uzR, pR, cR,
                 mach_inf, kp, ku):
    """AUSM+-up flux of Liou (J. Comput. Phys. 214 (2006) 137–170) through a moving face.

    All Mach numbers use the velocity relative to the face, v = C·n − w, and one interface sound
    speed a_½:

        M_L = v_L/a_½,  M_R = v_R/a_½                                   (eq 69)
        M̄² = (v_L² + v_R²) / (2 a_½²)                                   (eq 70)
        M_o² = min(1, max(M̄², M_inf²)),  f_a = M_o (2 − M_o)            (eq 71, 72)
        α = 3/16 (−4 + 5 f_a²),  β = 1/8                                 (eq 76)
        M_½ = M⁺_(4)(M_L) + M⁻_(4)(M_R)
              − (K_p/f_a) max(1 − σ M̄², 0) (p_R − p_L)/(ρ_½ a_½²),  ρ_½ = ½(ρ_L + ρ_R)  (eq 73)
        ṁ = a_½ M_½ · (ρ_L if M_½ > 0 else ρ_R)                          (eq 74)
        p_½ = P⁺_(5)(M_L) p_L + P⁻_(5)(M_R) p_R
              − K_u P⁺_(5)(M_L) P⁻_(5)(M_R) (ρ_L + ρ_R) (f_a a_½) (u_R,n − u_L,n)      (eq 75)
        F = [ ṁ,  ṁ C_up + p_½ n ],   C_up = C_L if M_½ > 0 else C_R.

    with the polynomials M±_(1) = ½(M ± |M|), M±_(2) = ±¼(M ± 1)² (eq 18),
    M±_(4) = M±_(1) for |M| ≥ 1, M±_(2)(1 ∓ 16β M∓_(2)) otherwise (eq 19–20), and
    P±_(5) = M±_(1)/M for |M| ≥ 1, M±_(2)[(±2 − M) ∓ 16α M M∓_(2)] otherwise (eq 24).
    K_p = ``kp``, K_u = ``ku`` (by default Liou's recommended 0.25 and 0.75), σ = 1. (Equation
    numbers as in Liou 2006; they were recalled and cross-checked against the comments of a
    public implementation, not against the paper's text itself.)

    Choices and why:

    - a_½ = ½ (c_L + c_R). Liou's eq 28–30 build a_½ from the critical sound speed a*, which
      comes from the total enthalpy of an ideal gas (energy equation, normal-shock relation);
      a barotropic Tait liquid has neither, so that construction does not apply. The mean is
      the common simple alternative (reportedly suggested by Liou himself below eq 69), is
      symmetric in L/R (needed for the bitwise conservation identity), gives a_½ = c for equal
      states (so ṁ = ρ v: consistency), and in weakly compressible flow c_L, c_R differ from a
      only by O(Ma²), so any reasonable average gives the same scheme to that order.
    - Relative velocity only in the normal mass transport: the face moves, so what crosses it
      is ρ v with v = C·n − w (M_L, M_R, M̄² use v). The momentum carried by that mass is the
      full absolute velocity vector C_up of the upwind side (the conserved variable is ρC in
      the lab frame), and the pressure p_½ n acts whatever the face's motion. In the velocity
      diffusion term w cancels (v_R − v_L = u_R,n − u_L,n), so the absolute normal velocities
      are used there (identical in exact arithmetic, one rounding less).
    - M̄² uses the normal (relative) velocities, as in Liou's 1-D derivation, rather than the
      full speed: tangential motion does not carry acoustic information across the face.
    - M_inf (``mach_inf``) is the cut-off/reference Mach number of eq 71, e.g. U_max/a (0.1 in
      the paper's weakly compressible setting). It must be > 0: for M_inf = 0 and a fluid at
      rest f_a = 0 and the pressure-diffusion term raises ZeroDivisionError (numba's default
      error model; so does c_L = c_R = 0).
    - Why "-up" at all: at Ma ≪ 1 plain AUSM+ couples pressure and velocity weakly (checker-
      board); K_p's term makes the mass flux respond to pressure jumps with the low-Mach scaling
      1/f_a, K_u's term adds velocity diffusion to the pressure. Both vanish when p_L = p_R and
      C_L·n = C_R·n, and both vanish for supersonic faces (|M_L|, |M_R| ≥ 1, same sign), where
      the flux is exactly the upwind physical flux.

    Consequences for the caller (measured in tests/test_fluxes.py):

    - Explicit time step. The pressure diffusion is a diffusion of ρ, ṁ_p ≈ −(K_p a/f_a) Δρ,
      stiff when f_a is small. With forward Euler / RK2 it needs, on top of the acoustic CFL,
      Δt ≤ f_a V_i / (K_p a Σ_j |Δ_ij|)  (in 1-D, V = Δx, Σ|Δ| = 2:  a Δt/Δx ≤ f_a/(2 K_p),
      0.38 for M∞ = 0.1; measured thresholds 2–6 % above this bound for M∞ = 0.05–0.2). In
      FVPM Σ_j |Δ_ij| is about 4 h_i² (h_i = V_i^(1/3)), so this bound, attained on a chain,
      is a Δt/h ≈ 0.2 in 3-D; the limit itself, for SSP-RK3 on 3-D packings, is a Δt/h ≈
      0.35–0.45, below the acoustic CFL of 0.5 the configuration accepts. The solver
      enforces it (:func:`ausm_up_diffusion_weights`, fvpm.solver.stability).
    - Acoustic damping grows as M∞ decreases: a weak Gaussian pulse (σ = 12 Δx), first order,
      after travelling 200 Δx keeps 0.58 of its linear peak amplitude at M∞ = 0.1, 0.73 at
      M∞ = 1 (Rusanov: 0.65). Wave speeds are unaffected (≤ 0.4 % error).
    - Strong symmetric expansions: with a normal velocity jump ≳ 0.3–0.4 a (beyond the
      weakly compressible regime |C| ≤ a/10) the cells next to the stagnation face drain to
      ρ = 0 (ṁ = 0 there by symmetry, the Tait pressure saturates at −ρ0 a²/γ while c ∝ ρ³
      collapses, the neighbouring faces turn supersonic and M_p switches off). Plain AUSM+
      fails even earlier; Rusanov does not fail. Use Rusanov for violent flows.
    """
    a_half, m_half, mach_p, p_half, p_u = ausm_up_interface(
        nx, ny, nz, w, rhoL, uxL, uyL, uzL, pL, cL, rhoR, uxR, uyR, uzR, pR, cR, mach_inf, kp, ku)
    if m_half > 0.0:
        mdot = a_half * m_half * rhoL
        return (mdot,
                mdot * uxL + p_half * nx,
                mdot * uyL + p_half * ny,
                mdot * uzL + p_half * nz)
    mdot = a_half * m_half * rhoR
    return (mdot,
            mdot * uxR + p_half * nx,
            mdot * uyR + p_half * ny,
            mdot * uzR + p_half * nz)


def ausm_up_diffusion_weights(first, second, area, sound_speed, mach_inf, kp):
    """(P,) [m³/s] k_ij: AUSM+-up's pressure diffusion (eq 73) as a diffusion of density,
    ṁ_p,ij ≤ k_ij (ρ_i − ρ_j) for the mass flux from i to j, linearised about the current
    state. The time step must resolve it (fvpm.solver.stability).

    first, second, area: (P,) the pairs (i, j) and their interface areas |Δ_ij| [m²];
    sound_speed: (N,) [m/s] c_i; mach_inf: M∞ of eq 71; kp: K_p of eq 73.

    The pressure-diffusion part of the mass flux (ausm_up_flux: a_½ M_p ρ_upwind |Δ_ij|) is

        ṁ_p,ij = (K_p/f_a) max(1 − σM̄², 0) (ρ_upwind/ρ_½) (p_i − p_j)/a_½ |Δ_ij|,

    and k_ij = (K_p/f_a(M∞)) |Δ_ij| max(c_i, c_j)²/a_½ bounds it: f_a ≥ f_a(M∞) (M_o ≥ M∞
    in eq 71), the switch is ≤ 1, ρ_upwind/ρ_½ = 1 to the density variation of the weakly
    compressible regime, and the secant slope (p_i − p_j)/(ρ_i − ρ_j) of the convex Tait
    law lies between c_i² and c_j² (a_½ = ½(c_i + c_j), as in ausm_up_flux). At rest and
    uniform density the bound is attained: k_ij = (K_p/f_a(M∞)) a |Δ_ij|.
    """
    c = np.asarray(sound_speed, dtype=float)
    ci, cj = c[first], c[second]
    mo = min(1.0, float(mach_inf))
    fa = mo * (2.0 - mo)
    return (kp / fa) * np.asarray(area, dtype=float) * np.maximum(ci, cj) ** 2 \
        / (0.5 * (ci + cj))
