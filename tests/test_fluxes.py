"""Tests of fvpm.fluxes: Tait EOS (paper eq 2) and the Rusanov / AUSM+-up interface fluxes.

Every tolerance states the error measured on this machine (numpy 2.4, numba 0.68, x86-64) and
the margin taken above it. References are independent of the code where possible: the physical
flux written out, closed-form properties of the split polynomials (M⁺ + M⁻ = M, P⁺ + P⁻ = 1),
finite differences, and, for the 1-D solver, linear acoustics and the exact Riemann solution of
the Tait system; only the low-Mach checks restate Liou's closed forms in their limits.
"""

import math

import numpy as np
import pytest
from numba import njit

from fvpm.config import NumericsConfig
from fvpm.fluxes import (
    ausm_up_flux,
    ausm_up_interface,
    density,
    elastic_energy,
    physical_flux,
    pressure,
    rusanov_flux,
    sound_speed,
    tait_density,
    tait_elastic_energy,
    tait_pressure,
    tait_sound_speed,
)
from fvpm.fluxes.eos import MAX_PRODUCT_POWER, power
from fvpm.fluxes.riemann import (
    AUSM_BETA,
    _m4_minus,
    _m4_plus,
    _p5_minus,
    _p5_plus,
)

#: water-like parameters of the brief: ρ0, numerical sound speed a, Tait exponent γ
RHO0, A, GAMMA = 1000.0, 10.0, 7.0
MACH_INF = 0.1
#: AUSM+-up's K_p and K_u at their defaults (Liou's recommended values)
KP, KU = NumericsConfig().pressure_diffusion, NumericsConfig().velocity_diffusion

EOS_CASES = [(1000.0, 10.0, 7.0), (1000.0, 1480.0, 7.0), (1.2, 340.0, 1.4)]


def ausm(*args):
    return ausm_up_flux(*args, MACH_INF, KP, KU)


FLUXES = {"rusanov": rusanov_flux, "ausm_up": ausm}


# --------------------------------------------------------------------------- EOS


@pytest.mark.parametrize("rho0,a,gamma", EOS_CASES)
def test_eos_reference_state_is_exact(rho0, a, gamma):
    # gauge pressure: p(ρ0) = 0 and ρ(0) = ρ0 are exact by construction (1^γ − 1 = 0).
    assert tait_pressure(rho0, rho0, a, gamma) == 0.0
    assert tait_density(0.0, rho0, a, gamma) == rho0
    assert tait_sound_speed(rho0, rho0, a, gamma) == a


@pytest.mark.parametrize("e", [1.0, 2.0, 3.0, 5.0, 7.0, 0.2, 1.4, 3.5, 8.0])
def test_power_against_extended_precision(e):
    """power(x, e) takes products for whole e ≤ MAX_PRODUCT_POWER and pow otherwise; both
    against numpy's 80-bit long double power on the weakly and strongly compressed range."""
    x = np.linspace(0.5, 2.0, 20001)
    fast = np.array([power(v, e) for v in x])
    exact = np.power(x.astype(np.longdouble), np.longdouble(e))
    ulps = np.abs((fast - exact) / np.spacing(fast)).astype(np.float64)
    # measured max 4.22 ulp for x⁷ (four products), 1.29 for x³, 0.5 for x² and x⁵ ≤ 2.7;
    # pow ≤ 0.7: 5 ulp. A wrong product (x⁶ for x⁷) would be off by ~1e15 ulp.
    assert ulps.max() < 5.0
    assert power(1.0, e) == 1.0     # hence p(ρ0) = 0 and c(ρ0) = a exactly
    if not (e <= MAX_PRODUCT_POWER and e == int(e)):
        # the pow branch is the formula itself (Python's float power: libm pow, as numba's)
        assert np.array_equal(fast, [v ** e for v in x])


@pytest.mark.parametrize("rho0,a,gamma", EOS_CASES)
def test_eos_round_trip(rho0, a, gamma):
    rho = np.linspace(0.5, 2.0, 2001) * rho0
    back = np.array([tait_density(tait_pressure(r, rho0, a, gamma), rho0, a, gamma)
                     for r in rho])
    # measured max relative error 3.3e-15 (a = 1480, where p ≫ ρ0 a²/γ·δ loses digits): 1e-13.
    np.testing.assert_allclose(back, rho, rtol=1e-13, atol=0)
    # ufuncs: same numbers as the scalar functions, and they broadcast
    p = pressure(rho, rho0, a, gamma)
    assert np.array_equal(p, [tait_pressure(r, rho0, a, gamma) for r in rho])
    assert np.array_equal(density(p, rho0, a, gamma), back)
    assert np.array_equal(sound_speed(rho, rho0, a, gamma),
                          [tait_sound_speed(r, rho0, a, gamma) for r in rho])
    assert pressure(rho.reshape(3, 667), rho0, a, gamma).shape == (3, 667)


@pytest.mark.parametrize("rho0,a,gamma", EOS_CASES)
def test_eos_sound_speed_is_sqrt_dp_drho(rho0, a, gamma):
    """c² = dp/dρ against Richardson-extrapolated central differences (O(h⁴))."""
    def d(r, h):
        return (tait_pressure(r + h, rho0, a, gamma)
                - tait_pressure(r - h, rho0, a, gamma)) / (2 * h)

    errs = []
    for r in np.linspace(0.5, 2.0, 31) * rho0:
        h = 1e-3 * r
        rich = (4.0 * d(r, h / 2) - d(r, h)) / 3.0
        errs.append(abs(rich / tait_sound_speed(r, rho0, a, gamma) ** 2 - 1.0))
    # measured ≤ 1.7e-12 with h = 1e-3 ρ: for γ = 7 the O(h⁴) truncation (it falls 16x from
    # h = 4e-3 ρ to 2e-3 ρ), for γ = 1.4 rounding (4e-13). 1e-10 leaves 60x.
    assert max(errs) < 1e-10
    # a wrong exponent (e.g. γ/2 instead of (γ−1)/2) would be off by O(1): the test is sharp.


@pytest.mark.parametrize("rho0,a,gamma", EOS_CASES)
def test_elastic_energy_against_extended_precision(rho0, a, gamma):
    """e(ρ) = a²/γ [(x^(γ−1) − 1)/(γ − 1) + 1/x − 1] evaluated in 50-digit arithmetic
    (mpmath) from the very double ρ, and de/dρ = p/ρ² by central differences."""
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 50
    rho = np.concatenate([np.linspace(0.5, 2.0, 301), 1.0 + np.geomspace(1e-6, 1e-2, 9),
                          1.0 - np.geomspace(1e-6, 1e-2, 9)]) * rho0
    worst = 0.0
    for r in rho:
        x = mpmath.mpf(float(r)) / mpmath.mpf(rho0)
        exact = mpmath.mpf(a) ** 2 / gamma * ((x ** (gamma - 1) - 1) / (gamma - 1) + 1 / x - 1)
        got = tait_elastic_energy(r, rho0, a, gamma)
        assert got >= 0.0
        if exact == 0:
            assert got == 0.0
            continue
        # the conditioning of e ∝ δ² in ρ = ρ0(1 + δ): a relative error of about 2ε/|δ|
        # from the rounding of δ itself (measured 5e-11 at δ = 1e-6, 1e-13 at 1e-3)
        delta = abs(float(r) / rho0 - 1.0)
        worst = max(worst, float(abs(got / exact - 1)) * delta)
    # measured max of relative error × |δ|: 7.3e-16 to 8.8e-16 (4ε); x^(γ−1) − 1 without
    # expm1/log1p would give ~ε/δ² relative, i.e. 1e-10 here at δ = 1e-6: 4e-15 keeps 4.5x
    assert worst < 4e-15
    assert tait_elastic_energy(rho0, rho0, a, gamma) == 0.0
    for r in (0.8 * rho0, 1.01 * rho0, 1.5 * rho0):
        h = 1e-5 * r
        rate = (tait_elastic_energy(r + h, rho0, a, gamma)
                - tait_elastic_energy(r - h, rho0, a, gamma)) / (2 * h)
        # O(h²) truncation: measured ≤ 6.0e-9 relative (3.6e-7 at h = 1e-4 ρ); a wrong
        # exponent is off by O(1)
        assert rate == pytest.approx(tait_pressure(r, rho0, a, gamma) / r ** 2, rel=1e-7)
    assert np.array_equal(elastic_energy(rho, rho0, a, gamma),
                          [tait_elastic_energy(r, rho0, a, gamma) for r in rho])


def test_eos_domain_edge_is_nan_not_clamped():
    # below the Tait tension limit −ρ0 a²/γ there is no liquid state: NaN, not a clamp.
    assert math.isnan(tait_density(-1.01 * RHO0 * A * A / GAMMA, RHO0, A, GAMMA))


# --------------------------------------------------------------------------- random states


def random_states(n, seed, vmax=5.0, wmax=3.0, rho_span=(700.0, 1300.0), eos=True):
    """n random (normal, w, left, right) cases; c from the Tait EOS (p too if ``eos``)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        nv = rng.normal(size=3)
        nv /= np.linalg.norm(nv)
        w = rng.uniform(-wmax, wmax)
        sides = []
        for _side in range(2):
            rho = rng.uniform(*rho_span)
            u = rng.uniform(-vmax, vmax, size=3)
            p = tait_pressure(rho, RHO0, A, GAMMA) if eos else rng.uniform(-3e3, 3e3)
            c = tait_sound_speed(rho, RHO0, A, GAMMA)
            sides.append((rho, u[0], u[1], u[2], p, c))
        out.append((nv[0], nv[1], nv[2], w, sides[0], sides[1]))
    return out


def call(flux, nx, ny, nz, w, left, right):
    return np.array(flux(nx, ny, nz, w, *left, *right))


def phys(nx, ny, nz, w, state):
    rho, ux, uy, uz, p, _c = state
    return np.array(physical_flux(nx, ny, nz, w, rho, ux, uy, uz, p))


def flux_scale(nx, ny, nz, w, state):
    """|ρ v| + |ρ C v| + |p| + ρ c |C|: the size of the terms that are summed (for rtol)."""
    rho, ux, uy, uz, p, c = state
    v = nx * ux + ny * uy + nz * uz - w
    s = math.sqrt(ux * ux + uy * uy + uz * uz)
    return rho * abs(v) * (1 + s) + abs(p) + rho * c * (1 + s)


# --------------------------------------------------------------------------- flux properties


def test_physical_flux_definition():
    # independent statement of the target: ρ(C·n − w), ρ C (C·n − w) + p n
    n = np.array([0.6, 0.0, 0.8])
    w, rho, C, p = 0.7, 1010.0, np.array([1.0, -2.0, 3.0]), 55.0
    v = C @ n - w
    ref = np.concatenate([[rho * v], rho * C * v + p * n])
    np.testing.assert_allclose(physical_flux(*n, w, rho, *C, p), ref, rtol=1e-15, atol=1e-12)


@pytest.mark.parametrize("name", FLUXES)
@pytest.mark.parametrize("eos", [True, False])
def test_consistency_equal_states_give_physical_flux(name, eos):
    flux = FLUXES[name]
    worst = 0.0
    for nx, ny, nz, w, left, _right in random_states(2000, seed=1, vmax=30.0, eos=eos):
        f = call(flux, nx, ny, nz, w, left, left)
        ref = phys(nx, ny, nz, w, left)
        worst = max(worst, np.max(np.abs(f - ref)) / flux_scale(nx, ny, nz, w, left))
    # measured, relative to the flux scale: exactly 0 (Rusanov: ½(F + F) − ½λ·0) and 3.2e-16
    # (AUSM+-up: a_½ (v/a_½) ρ rounds; M⁺_(4) + M⁻_(4) = M and P⁺_(5) + P⁻_(5) = 1 to
    # round-off); 1e-14 is 30x that. vmax = 30 ≫ c covers sub- and supersonic faces.
    assert worst < 1e-14


@pytest.mark.parametrize("name", FLUXES)
@pytest.mark.parametrize("vmax", [3.0, 30.0])
@pytest.mark.parametrize("eos", [True, False])
def test_conservation_identity_is_bitwise(name, vmax, eos):
    """F(L, R; n, w) = −F(R, L; −n, −w) exactly: pairwise conservation of mass and momentum."""
    flux = FLUXES[name]
    for nx, ny, nz, w, left, right in random_states(3000, seed=2, vmax=vmax, eos=eos):
        f = call(flux, nx, ny, nz, w, left, right)
        g = call(flux, -nx, -ny, -nz, -w, right, left)
        assert np.array_equal(f, -g), (f, g)


@pytest.mark.parametrize("name", FLUXES)
def test_conservation_identity_at_exact_ties(name):
    # M_½ = 0 exactly (upwind switch), |M| = 1 exactly (polynomial branch), equal states.
    flux = FLUXES[name]
    s = (RHO0, 0.0, 1.0, 0.0, 0.0, A)
    cases = [
        (1.0, 0.0, 0.0, 0.0, s, s),
        (1.0, 0.0, 0.0, 0.0, (RHO0, A, 0.0, 0.0, 0.0, A), (900.0, A, 2.0, 0.0, 0.0, A)),
        (1.0, 0.0, 0.0, 0.0, (RHO0, -A, 0.0, 0.0, 0.0, A), (RHO0, A, 0.0, 0.0, 0.0, A)),
        (0.0, 1.0, 0.0, 1.0, (RHO0, 0.0, 1.0, 0.0, 5.0, A), (1100.0, 0.0, 1.0, 0.0, 5.0, A)),
    ]
    for nx, ny, nz, w, left, right in cases:
        f = call(flux, nx, ny, nz, w, left, right)
        g = call(flux, -nx, -ny, -nz, -w, right, left)
        assert np.array_equal(f, -g)


@pytest.mark.parametrize("name", FLUXES)
def test_uniform_state_moving_with_interface(name):
    """Galilean-type check: w = C·n ⇒ no mass crosses and the flux is the pressure force p n."""
    flux = FLUXES[name]
    for nx, ny, nz, _w, left, _right in random_states(1000, seed=3, vmax=20.0):
        _rho, ux, uy, uz, p, _c = left
        w = nx * ux + ny * uy + nz * uz       # same expression as the fluxes: v = 0 exactly
        f = call(flux, nx, ny, nz, w, left, left)
        # exact: v = 0 ⇒ Rusanov has ρ·0 and a zero jump; AUSM+-up has M⁺(0) + M⁻(0) = 0
        # (0.375 − 0.375) and P⁺(0) + P⁻(0) = 0.5 + 0.5, no rounding anywhere.
        assert f[0] == 0.0
        np.testing.assert_array_equal(f[1:], p * np.array([nx, ny, nz]))


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_ausm_up_is_exactly_upwind_for_supersonic_faces(sign):
    """|M_L|, |M_R| > 1 with the same sign (Mach numbers relative to the face, on a_½)."""
    rng = np.random.default_rng(4)
    worst = 0.0
    rus_gap = np.inf
    for _ in range(2000):
        nv = rng.normal(size=3)
        nv /= np.linalg.norm(nv)
        w = rng.uniform(-5, 5)
        sides = []
        for _side in range(2):
            rho = rng.uniform(800, 1200)
            c = tait_sound_speed(rho, RHO0, A, GAMMA)
            vrel = sign * rng.uniform(1.3, 4.0) * 1.2 * A   # |v| > 1.3·1.2·a > a_½ (c < 1.2 a)
            t = rng.normal(size=3)
            t -= (t @ nv) * nv                               # arbitrary tangential velocity
            u = (vrel + w) * nv + t
            sides.append((rho, u[0], u[1], u[2], tait_pressure(rho, RHO0, A, GAMMA), c))
        left, right = sides
        up = left if sign > 0 else right
        f = call(ausm, *nv, w, left, right)
        ref = phys(*nv, w, up)
        worst = max(worst, np.max(np.abs(f - ref)) / flux_scale(*nv, w, up))
        g = call(rusanov_flux, *nv, w, left, right)
        rus_gap = min(rus_gap, np.max(np.abs(g - ref)) / flux_scale(*nv, w, up))
    # measured 3.1e-16: M_½ = M_L exactly (M⁻_(1)(M_R) = 0, max(1 − σM̄², 0) = 0), P⁺ = 1,
    # P⁻ = 0, p_u = 0; only ṁ = a_½ (v_L/a_½) ρ_L rounds. 1e-14 = 30x.
    assert worst < 1e-14
    # Rusanov is *not* upwind here (its ½λ ΔU ≠ 0): it deviates in every case, by at least
    # 5.2e-4 of the flux scale (measured); documented, not a defect.
    assert rus_gap > 1e-4


def test_rusanov_mass_flux_positivity_bound():
    """−λ ρ_R ≤ f_mass ≤ λ ρ_L: the outflow from a side is bounded by its own mass times λ.

    (f = ½ρ_L(v_L + λ) + ½ρ_R(v_R − λ) with λ ≥ |v|: the basis of the CFL ≤ ½ positivity
    argument for ρ.)
    """
    for nx, ny, nz, w, left, right in random_states(3000, seed=5, vmax=30.0):
        f = rusanov_flux(nx, ny, nz, w, *left, *right)[0]
        vl = nx * left[1] + ny * left[2] + nz * left[3] - w
        vr = nx * right[1] + ny * right[2] + nz * right[3] - w
        lam = max(abs(vl) + left[5], abs(vr) + right[5])
        tol = 1e-12 * lam * (left[0] + right[0])   # round-off only (bound attained at v = ±λ)
        assert -lam * right[0] - tol <= f <= lam * left[0] + tol


def test_ausm_up_mass_flux_takes_upwind_density():
    """ṁ = a_½ M_½ ρ_upwind: sign(ṁ) = sign(M_½), and ṁ/ρ_up does not depend on which side."""
    for nx, ny, nz, w, left, right in random_states(3000, seed=6, vmax=15.0):
        f = ausm(nx, ny, nz, w, *left, *right)
        a_half, m_half, *_ = ausm_up_interface(nx, ny, nz, w, *left, *right, MACH_INF, KP, KU)
        rho_up = left[0] if m_half > 0 else right[0]
        assert f[0] == a_half * m_half * rho_up
        assert f[0] * m_half >= 0.0


# --------------------------------------------------------------------------- AUSM+-up details


def test_split_polynomials_closed_form_properties():
    """M⁺ + M⁻ = M, P⁺ + P⁻ = 1 (consistency), supersonic limits, continuity at |M| = 1."""
    # identities: measured ≤ 2.2e-16 (one rounding at |M| ≤ 3), tolerance 1e-15. Continuity:
    # the jump over [1 − 1e-9, 1 + 1e-9] is slope × 2e-9, measured 2.0e-9 (slope 1: both
    # branches also match in slope), tolerance 1e-8 (a true jump would be O(0.01..1)).
    alpha = 0.1875 * (-4.0 + 5.0 * 1.0)   # f_a = 1
    for alpha_ in (alpha, 0.1875 * (-4.0 + 5.0 * 0.19 ** 2), -0.75):
        for m in np.linspace(-3, 3, 601):
            assert abs(_m4_plus(m, AUSM_BETA) + _m4_minus(m, AUSM_BETA) - m) < 1e-15
            assert abs(_p5_plus(m, alpha_) + _p5_minus(m, alpha_) - 1.0) < 1e-15
        for m in (1.0, -1.0):
            e = 1e-9
            assert abs(_m4_plus(m - e, AUSM_BETA) - _m4_plus(m + e, AUSM_BETA)) < 1e-8
            assert abs(_p5_plus(m - e, alpha_) - _p5_plus(m + e, alpha_)) < 1e-8
    assert _m4_plus(2.0, AUSM_BETA) == 2.0 and _m4_minus(2.0, AUSM_BETA) == 0.0
    assert _p5_plus(2.0, alpha) == 1.0 and _p5_minus(2.0, alpha) == 0.0
    # values at M = 0: M⁺(0) = ¼(1 + 16β/4) = 0.375, P⁺(0) = ½
    assert _m4_plus(0.0, AUSM_BETA) == 0.375 and _p5_plus(0.0, alpha) == 0.5
    # monotone: dM⁺/dM ≥ 0, dP⁺/dM ≥ 0 for the recommended β = 1/8, α = 3/16
    m = np.linspace(-1, 1, 401)
    assert np.all(np.diff([_m4_plus(x, AUSM_BETA) for x in m]) >= 0)
    assert np.all(np.diff([_p5_plus(x, alpha) for x in m]) >= 0)


def test_ausm_up_diffusion_terms_vanish_without_jumps():
    """p_L = p_R and C_L·n = C_R·n ⇒ M_p = 0 and p_u = 0 exactly (any ρ, tangential C, w).

    Then the flux is the pure upwind transport [ρ_up v, ρ_up C_up v + p n]. Axis normals make
    the equality of the normal velocities exact (C·n = ±C_k with no rounding).
    """
    rng = np.random.default_rng(7)
    worst = 0.0
    for k in range(1200):
        nv = np.zeros(3)
        nv[k % 3] = 1.0 if (k // 3) % 2 == 0 else -1.0
        w = rng.uniform(-1, 1)
        un = rng.uniform(-2, 2)
        p = rng.uniform(-500, 500)
        sides = []
        for _side in range(2):
            u = rng.uniform(-3, 3, size=3)
            u[k % 3] = un * nv[k % 3]
            rho = rng.uniform(900, 1100)
            sides.append((rho, u[0], u[1], u[2], p, tait_sound_speed(rho, RHO0, A, GAMMA)))
        left, right = sides
        _a, m_half, mach_p, _p_half, p_u = ausm_up_interface(*nv, w, *left, *right, MACH_INF,
                                                             KP, KU)
        assert mach_p == 0.0
        assert p_u == 0.0
        up = left if m_half > 0 else right
        rho_up, ux, uy, uz = up[:4]
        v = un - w
        ref = np.array([rho_up * v, rho_up * ux * v + p * nv[0], rho_up * uy * v + p * nv[1],
                        rho_up * uz * v + p * nv[2]])
        f = call(ausm, *nv, w, left, right)
        worst = max(worst, np.max(np.abs(f - ref)) / flux_scale(*nv, w, up))
    # measured 9.0e-17 (M⁺ + M⁻ = M and P⁺ + P⁻ = 1 to round-off); 1e-14.
    assert worst < 1e-14


def test_ausm_up_low_mach_scaling():
    """At rest: M_p = −K_p/f_a Δp/(ρ_½ a²) with f_a = M∞(2 − M∞); p_u ∝ f_a Δu."""
    left = (RHO0, 0.0, 0.0, 0.0, 0.0, A)
    right = (RHO0, 0.0, 0.0, 0.0, 1.0, A)
    mp = {}
    for minf in (0.01, 0.1):
        mp[minf] = ausm_up_interface(1.0, 0.0, 0.0, 0.0, *left, *right, minf, KP, KU)[2]
        fa = minf * (2 - minf)
        assert mp[minf] == pytest.approx(-KP / fa * 1.0 / (RHO0 * A * A), rel=1e-14)
    # the pressure-driven mass flux grows like 1/M∞ as M∞ → 0: the "-up" low-Mach coupling
    assert mp[0.01] / mp[0.1] == pytest.approx((0.1 * 1.9) / (0.01 * 1.99), rel=1e-14)
    # velocity diffusion in p_½: an infinitesimal normal velocity jump at rest, M∞ controls f_a
    du = 1e-6
    for minf in (0.01, 0.1):
        lft = (RHO0, -du, 0.0, 0.0, 0.0, A)
        rgt = (RHO0, du, 0.0, 0.0, 0.0, A)
        p_u = ausm_up_interface(1.0, 0.0, 0.0, 0.0, *lft, *rgt, minf, KP, KU)[4]
        fa = minf * (2 - minf)
        # P⁺(0) P⁻(0) = ¼, ρ_L + ρ_R = 2ρ0: p_u → −K_u ¼ 2ρ0 f_a a (2 du); M = 1e-7 shifts
        # P± by O(M²) and f_a by O(M̄) through M_o: measured relative deviation 1.4e-8
        # (M∞ = 0.1) and 1.5e-10 (M∞ = 0.01), tolerance 1e-6.
        assert p_u == pytest.approx(-KU * 0.25 * 2 * RHO0 * fa * A * 2 * du, rel=1e-6)
    # supersonic mean Mach: the pressure diffusion switches off (max(1 − σM̄², 0) = 0)
    lft = (RHO0, 15.0, 0.0, 0.0, 0.0, A)
    rgt = (RHO0, 15.0, 0.0, 0.0, 100.0, A)
    assert ausm_up_interface(1.0, 0.0, 0.0, 0.0, *lft, *rgt, MACH_INF, KP, KU)[2] == 0.0


@pytest.mark.parametrize("kp,ku", [(0.0, 0.0), (0.5, 1.0), (1.0, 0.25)])
def test_ausm_up_diffusion_terms_are_linear_in_their_coefficients(kp, ku):
    """numerics.pressure_diffusion and velocity_diffusion (K_p, K_u) scale the pressure
    diffusion M_p and the velocity diffusion p_u linearly and touch nothing else: M_½ − M_p
    and p_½ − p_u are those of the defaults, M_p and p_u the defaults' times K/K_0 (to
    round-off: measured at most 2 ulp of the largest operand, for p_u at K_u = 1 against
    p_u(0.75)·1/0.75; tolerance 4 ulp)."""
    left = (RHO0 * 1.001, 0.3, 0.1, 0.0, 20.0, A * 1.002)
    right = (RHO0, -0.2, 0.0, 0.1, 0.0, A)
    nv = (0.6, 0.8, 0.0, 0.05)
    a0, m0, mp0, ph0, pu0 = ausm_up_interface(*nv, *left, *right, MACH_INF, KP, KU)
    a1, m1, mp1, ph1, pu1 = ausm_up_interface(*nv, *left, *right, MACH_INF, kp, ku)

    def ulps(x, y, *operands):
        return abs(x - y) / np.spacing(max(abs(v) for v in operands))

    assert a1 == a0
    assert ulps(m1 - mp1, m0 - mp0, m0, mp0, m1, mp1) <= 4.0
    assert ulps(ph1 - pu1, ph0 - pu0, ph0, pu0, ph1, pu1) <= 4.0
    assert ulps(mp1, mp0 * kp / KP, mp0) <= 4.0
    assert ulps(pu1, pu0 * ku / KU, pu0) <= 4.0
    assert mp0 != 0.0 and pu0 != 0.0


# --------------------------------------------------------------------------- 1-D solver


@njit(cache=True)
def _rhs(rho, mx, my, scheme, w, rho0, a, gamma, minf, drho, dmx, dmy):
    """FVPM-style 1-D right-hand side on a periodic row of unit-area, unit-spacing cells.

    Each cell sums over its two neighbours j with n = ±e_x and w_ij = ±w, exactly as a
    particle does with Δ_ij; conservation then rests on the identity F(L,R;n,w) = −F(R,L;−n,−w).
    Returns per-cell d(m)/dt, d(m u)/dt divided by the (constant) cell volume dx = 1.
    """
    n = rho.shape[0]
    for i in range(n):
        drho[i] = 0.0
        dmx[i] = 0.0
        dmy[i] = 0.0
    for i in range(n):
        rl = rho[i]
        uxl = mx[i] / rl
        uyl = my[i] / rl
        pl = tait_pressure(rl, rho0, a, gamma)
        cl = tait_sound_speed(rl, rho0, a, gamma)
        for s in (-1, 1):
            j = (i + s) % n
            rr = rho[j]
            uxr = mx[j] / rr
            uyr = my[j] / rr
            pr = tait_pressure(rr, rho0, a, gamma)
            cr = tait_sound_speed(rr, rho0, a, gamma)
            nx = float(s)
            ww = s * w
            if scheme == 0:
                f = rusanov_flux(nx, 0.0, 0.0, ww, rl, uxl, uyl, 0.0, pl, cl,
                                 rr, uxr, uyr, 0.0, pr, cr)
            else:
                f = ausm_up_flux(nx, 0.0, 0.0, ww, rl, uxl, uyl, 0.0, pl, cl,
                                 rr, uxr, uyr, 0.0, pr, cr, minf, KP, KU)
            drho[i] -= f[0]
            dmx[i] -= f[1]
            dmy[i] -= f[2]


@njit(cache=True)
def _run(rho, mx, my, scheme, w, rho0, a, gamma, minf, cfl, t_end, max_steps):
    """SSP-RK2 (Heun) in time, Δt = cfl Δx / max(|u − w| + c) recomputed every step (Δx = 1).

    The cells move rigidly with speed w (volumes constant). Stops early on a non-finite state
    or after max_steps (a run-away would otherwise shrink Δt forever). Returns the step count.
    """
    n = rho.shape[0]
    k1r = np.empty(n)
    k1x = np.empty(n)
    k1y = np.empty(n)
    k2r = np.empty(n)
    k2x = np.empty(n)
    k2y = np.empty(n)
    r1 = np.empty(n)
    x1 = np.empty(n)
    y1 = np.empty(n)
    t = 0.0
    steps = 0
    while t < t_end and steps < max_steps:
        smax = 0.0
        for i in range(n):
            smax = max(smax, abs(mx[i] / rho[i] - w) + tait_sound_speed(rho[i], rho0, a, gamma))
        dt = min(cfl / smax, t_end - t)
        _rhs(rho, mx, my, scheme, w, rho0, a, gamma, minf, k1r, k1x, k1y)
        for i in range(n):
            r1[i] = rho[i] + dt * k1r[i]
            x1[i] = mx[i] + dt * k1x[i]
            y1[i] = my[i] + dt * k1y[i]
        _rhs(r1, x1, y1, scheme, w, rho0, a, gamma, minf, k2r, k2x, k2y)
        for i in range(n):
            rho[i] = 0.5 * (rho[i] + r1[i] + dt * k2r[i])
            mx[i] = 0.5 * (mx[i] + x1[i] + dt * k2x[i])
            my[i] = 0.5 * (my[i] + y1[i] + dt * k2y[i])
        t += dt
        steps += 1
        if not math.isfinite(rho[0]):
            break
    return steps


def run_1d(rho, u, scheme, t_end, w=0.0, cfl=0.25, uy=None, minf=MACH_INF):
    rho = np.array(rho, dtype=float)
    mx = rho * np.asarray(u, dtype=float)
    my = rho * (np.zeros_like(rho) if uy is None else np.asarray(uy, dtype=float))
    smax0 = np.max(np.abs(mx / rho - w) + sound_speed(rho, RHO0, A, GAMMA))
    max_steps = 10 * int(math.ceil(t_end * smax0 / cfl)) + 100
    _run(rho, mx, my, scheme, w, RHO0, A, GAMMA, minf, cfl, t_end, max_steps)
    return rho, mx / rho, my / rho


SCHEMES = {"rusanov": 0, "ausm_up": 1}

# CFL = max(|u − w| + c) Δt/Δx = 0.25 for both schemes: Rusanov is stable up to ≈ 1 with RK2;
# AUSM+-up with M∞ = 0.1 only up to f_a/(2 K_p) = 0.38 (test_ausm_up_explicit_stability_limit).


@pytest.mark.parametrize("name", SCHEMES)
@pytest.mark.parametrize("u0,w", [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)])
def test_1d_acoustic_pulse_splits_into_two_waves_at_sound_speed(name, u0, w):
    """Weak Gaussian density pulse at rest relative to the fluid (ρ0 = 1000, a = 10, γ = 7).

    Linear acoustics: it splits into two pulses of half the amplitude moving at u0 ± c0 in the
    lab frame, each with ρ0 u' = ±c0 ρ'. With cells moving at w (ALE, rigid translation) the
    pulses move at u0 − w ± c0 relative to the cells. Measured on centroids of ρ' on each
    side (robust to the O(Δx) numerical diffusion of the first-order scheme).
    Grid: 600 cells of unit size, pulse σ = 12 cells, t = 20 (each pulse travels 200 cells).
    """
    ncell, x0, sig, eps, t_end = 600, 300.0, 12.0, 1e-3, 20.0
    x = np.arange(ncell) + 0.5
    rho = RHO0 * (1.0 + eps * np.exp(-0.5 * ((x - x0) / sig) ** 2))
    u = np.full(ncell, u0)
    uy = np.full(ncell, 0.3)                  # passive tangential velocity: must stay uniform
    mass0 = rho.sum()
    mom0 = (rho * u).sum()
    rho_t, u_t, uy_t = run_1d(rho, u, SCHEMES[name], t_end, w=w, uy=uy)

    # exact conservation (periodic row): pairwise identity + summation round-off only;
    # measured |Δm|/m ≤ 5.8e-16 and |Δ(mu)|/m ≤ 7.8e-16 over all 6 cases, tolerance 1e-13.
    assert abs(rho_t.sum() - mass0) / mass0 < 1e-13
    assert abs((rho_t * u_t).sum() - mom0) / mass0 < 1e-13
    # a uniform tangential velocity is advected unchanged (measured ≤ 1.2e-14 relative)
    np.testing.assert_allclose(uy_t, 0.3, rtol=1e-12)

    c0 = A
    shift = (u0 - w) * t_end                  # pulse centre in cell coordinates
    xc = x0 + shift
    drho = rho_t - RHO0
    right = x > xc
    left = ~right
    total = drho.sum()
    xr = (x[right] * drho[right]).sum() / drho[right].sum()
    xl = (x[left] * drho[left]).sum() / drho[left].sum()
    speed_r = (xr - xc) / t_end
    speed_l = (xc - xl) / t_end
    # measured relative errors of the centroid speeds: Rusanov ≤ 0.15 %, AUSM+-up ≤ 0.37 %
    # (more diffusive for acoustics at M∞ = 0.1: peak amplitude 0.29 ε vs 0.32 ε, exact 0.5 ε),
    # from the nonlinear speed-up ((γ+1)/2 · ρ'/ρ0 ≈ 0.2 % at the peak) and the diffused tails
    # crossing the split point. Tolerance 2 % ("a few percent"): 5x the worst case.
    assert speed_r == pytest.approx(c0, rel=0.02)
    assert speed_l == pytest.approx(c0, rel=0.02)
    # each wave carries half of the excess mass (measured within 0.06 %; tolerance 1 %)
    assert drho[right].sum() / total == pytest.approx(0.5, abs=0.01)
    # right-going wave: ρ0 (u − u0) = +c0 ρ'; left-going: −c0 ρ' (impedance; measured
    # ≤ 0.22 %; tolerance 2 %)
    imp_r = (RHO0 * (u_t[right] - u0)).sum() / (c0 * drho[right].sum())
    imp_l = (RHO0 * (u_t[left] - u0)).sum() / (c0 * drho[left].sum())
    assert imp_r == pytest.approx(1.0, rel=0.02)
    assert imp_l == pytest.approx(-1.0, rel=0.02)
    # peaks (argmax) also travel at c0 (measured ≤ 0.25 %, half a cell in 200; tolerance 2 %)
    pr = x[right][np.argmax(drho[right])]
    pl = x[left][np.argmax(drho[left])]
    assert (pr - xc) / t_end == pytest.approx(c0, rel=0.02)
    assert (xc - pl) / t_end == pytest.approx(c0, rel=0.02)


@pytest.mark.parametrize("name", SCHEMES)
def test_1d_ale_cells_moving_with_the_fluid_see_the_fluid_at_rest(name):
    """ALE frame: fluid at u0 on cells moving at w = u0 ≡ fluid at rest on fixed cells.

    Only v = u − w enters the mass flux and the wave speeds, and the momentum flux carries the
    absolute C: the two runs must agree in ρ and in u − u0 to round-off.
    """
    ncell, x0, sig, eps, t_end, u0 = 300, 150.0, 12.0, 1e-3, 10.0, 2.0
    x = np.arange(ncell) + 0.5
    rho = RHO0 * (1.0 + eps * np.exp(-0.5 * ((x - x0) / sig) ** 2))
    r_rest, u_rest, _ = run_1d(rho, np.zeros(ncell), SCHEMES[name], t_end)
    r_ale, u_ale, _ = run_1d(rho, np.full(ncell, u0), SCHEMES[name], t_end, w=u0)
    # measured max |Δρ| = 6.8e-16 ρ0 and |Δu| = 5.6e-16 a (v = u − w rounds differently from
    # u); tolerance 1e-13 ρ0 and 1e-13 a.
    np.testing.assert_allclose(r_ale, r_rest, rtol=0, atol=1e-13 * RHO0)
    np.testing.assert_allclose(u_ale - u0, u_rest, rtol=0, atol=1e-13 * A)


def _tait_rarefaction_star(u0):
    """Exact star state of the symmetric Riemann problem u = ∓u0 (two rarefactions).

    Riemann invariants of the barotropic Tait system: u ± 2c/(γ−1) along C±; by symmetry
    u* = 0 so c* = a − (γ−1)/2 · u0 and ρ* = ρ0 (c*/a)^(2/(γ−1)).
    """
    cstar = A - 0.5 * (GAMMA - 1.0) * u0
    return RHO0 * (cstar / A) ** (2.0 / (GAMMA - 1.0))


def _double_rarefaction(name, u0, t_end=15.0, ncell=1600):
    """Periodic row pulled apart: cells in (400, 1200) move at −u0, the others at +u0.

    x = 400 is a collision (two shocks), x = 1200 a symmetric double rarefaction whose exact
    star state is u* = 0, ρ* = ρ0 (c*/a)^(2/(γ−1)), c* = a − (γ−1)/2 u0.
    """
    x = np.arange(ncell) + 0.5
    u = np.where((x > 400) & (x < 1200), -u0, u0)
    rho_t, u_t, _ = run_1d(np.full(ncell, RHO0), u, SCHEMES[name], t_end)
    return x, rho_t, u_t


@pytest.mark.parametrize("name,u0", [("rusanov", 1.0), ("ausm_up", 1.0), ("rusanov", 2.5)])
def test_1d_strong_rarefaction_positivity(name, u0):
    """Positivity-ish sanity: fluid pulled apart at ±u0 from ρ0 (u0 = 1: velocity jump 0.2 a,
    the largest of the paper's regime |C| ≤ a/10; u0 = 2.5: ρ* = 0.63 ρ0, p* ≈ −0.98 ρ0 a²/γ,
    deep in tension). The solution must stay positive and finite, its minimum and the star
    plateau must match the exact Riemann solution, and the far field must be untouched.
    """
    x, rho_t, u_t = _double_rarefaction(name, u0)
    rstar = _tait_rarefaction_star(u0)
    assert np.all(np.isfinite(rho_t)) and np.all(np.isfinite(u_t))
    assert rho_t.min() > 0.0
    # minimum vs ρ*: measured −0.06 % (u0 = 1, both fluxes) and −1.5 % (Rusanov, u0 = 2.5),
    # the start-up error of the discontinuous data; tolerance 3 %.
    assert rho_t.min() == pytest.approx(rstar, rel=0.03)
    # star plateau |x − 1200| < c* t (≥ 37 cells); its core, 15 cells: measured ≤ 0.05 %
    # (u0 = 1) and 1.2 % (u0 = 2.5) in ρ, |u| ≤ 0.0012 a; tolerance 3 % and 0.03 a.
    plateau = np.abs(x - 1200) < 15
    np.testing.assert_allclose(rho_t[plateau], rstar, rtol=0.03)
    np.testing.assert_allclose(u_t[plateau], 0.0, atol=0.03 * A)
    # far field, ≥ 200 cells from every wave: unchanged (measured: bitwise unchanged)
    assert rho_t[800] == pytest.approx(RHO0, rel=1e-9)
    np.testing.assert_allclose(u_t[760:840], -u0, rtol=1e-9)


@pytest.mark.xfail(strict=True, raises=(AssertionError, ZeroDivisionError),
                   reason="known limitation: AUSM-family + Tait EOS, strong symmetric expansion")
def test_1d_ausm_up_fails_on_very_strong_double_rarefaction():
    """Documented limitation (measured): with a velocity jump ≥ 0.3–0.4 a across a symmetric
    expansion (u0 ≥ 1.5–2 here), the two cells next to the stagnation face empty out and reach
    ρ = 0 within t ≈ 1 (AUSM+-up with M∞ = 0.1 survives u0 = 1.5, fails at 2; plain AUSM+,
    K_p = K_u = 0 and f_a = 1, already fails at 1.5; a_½ = max(c_L, c_R) instead of the mean
    changes nothing). Mechanism: ṁ = 0 on the stagnation face by symmetry, the Tait pressure
    saturates at −ρ0 a²/γ while c ∝ ρ³ collapses, so the neighbouring faces turn supersonic
    (M_p switched off) and keep draining the cell. Rusanov, which diffuses ρ with λ ≥ c,
    survives u0 = 2.5 (test above). Outside the weakly compressible regime (|ΔC| ≤ 0.2 a).
    """
    _x, rho_t, u_t = _double_rarefaction("ausm_up", 2.0)
    assert np.all(np.isfinite(rho_t)) and rho_t.min() > 0.5 * _tait_rarefaction_star(2.0)


@pytest.mark.parametrize("minf", [0.05, 0.1, 0.2])
def test_ausm_up_explicit_stability_limit(minf):
    """The low-Mach pressure diffusion makes explicit steps stiff: a Δt/Δx ≤ f_a/(2 K_p).

    ṁ_p ≈ −(K_p a/f_a)(ρ_R − ρ_L) is a diffusion of ρ with coefficient K_p a Δx/f_a; forward
    Euler / RK2 on it need a Δt/Δx ≤ f_a/(2 K_p) (1-D; ausm_up_flux docstring for FVPM).
    Measured thresholds (bisection, pulse test, t = 20): 1.02, 1.04, 1.06 × the bound for
    M∞ = 0.05, 0.1, 0.2. Checked: stable at 0.9 × bound, blown up at 1.3 × (c stays ≈ a here,
    so the adaptive Δt is in effect fixed).
    """
    fa = minf * (2.0 - minf)
    bound = fa / (2.0 * KP)
    ncell, x0, sig, eps = 300, 150.0, 12.0, 1e-3
    x = np.arange(ncell) + 0.5
    rho = RHO0 * (1.0 + eps * np.exp(-0.5 * ((x - x0) / sig) ** 2))
    u = np.zeros(ncell)
    ok, _, _ = run_1d(rho, u, SCHEMES["ausm_up"], 20.0, cfl=0.9 * bound, minf=minf)
    assert np.all(np.isfinite(ok)) and np.max(np.abs(ok - RHO0)) < eps * RHO0
    with np.errstate(all="ignore"):
        bad, _, _ = run_1d(rho, u, SCHEMES["ausm_up"], 20.0, cfl=1.3 * bound, minf=minf)
    assert not (np.all(np.isfinite(bad)) and np.max(np.abs(bad - RHO0)) < eps * RHO0)
