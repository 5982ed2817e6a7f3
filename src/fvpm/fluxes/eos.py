"""Murnaghan–Tait equation of state of the weakly compressible liquid (paper eq 2).

    p(ρ) = ρ0 a² / γ · ((ρ/ρ0)^γ − 1)

p is the *gauge* pressure: p(ρ0) = 0, so the free-surface boundary condition is simply p_b = 0
(docs/method.md §8) and a liquid at rest without gravity carries no pressure force. a is the numerical
speed of sound at the reference density ρ0 (paper: ten times the largest flow speed), γ = 7 for
water. The state is barotropic (isothermal model, no energy equation), so ρ alone fixes p and c.

Functions (all ``@njit(cache=True)``, scalar float64 in, float64 out, nothing allocated):

- ``power(x, e)``                            x^e, by products for whole e (γ = 7 of water).
- ``tait_pressure(rho, rho0, a, gamma)``     p(ρ), eq 2.
- ``tait_sound_speed(rho, rho0, a, gamma)``  c(ρ) = sqrt(dp/dρ) = a (ρ/ρ0)^((γ−1)/2).
- ``tait_density(p, rho0, a, gamma)``        the inverse ρ(p) = ρ0 (1 + γ p / (ρ0 a²))^(1/γ),
  used to build boundary states from a prescribed pressure.
- ``tait_elastic_energy(rho, rho0, a, gamma)``  the specific elastic energy e(ρ) [J/kg] of
  the compressed liquid, de/dρ = p/ρ², e(ρ0) = 0: with it the kinetic, elastic and surface
  energies add up to what an inviscid flow conserves (the energy budget of diagnostics.csv).

``pressure``, ``sound_speed``, ``density`` and ``elastic_energy`` are the same formulas as
numba ufuncs (they broadcast over numpy arrays; they call the scalar functions above, so there
is one formula).

Domain: ρ > 0, and p > −ρ0 a²/γ (the Tait "cavitation" limit where ρ(p) → 0). Outside it the
powers of negative numbers give NaN; nothing is clamped silently.
"""

import math

from numba import njit, vectorize

#: the largest whole exponent that :func:`power` evaluates by products
MAX_PRODUCT_POWER = 7.0

__all__ = [
    "power",
    "tait_pressure",
    "tait_sound_speed",
    "tait_density",
    "pressure",
    "sound_speed",
    "density",
    "tait_elastic_energy",
    "elastic_energy",
]


@njit(cache=True, inline="always")
def power(x, e):
    """x^e (x > 0). For a whole e in 1 … MAX_PRODUCT_POWER (water's γ = 7 and its
    (γ − 1)/2 = 3) by binary exponentiation: four products for x⁷, two for x³, within 5 ulp
    of the exact power (measured 4.2 for x⁷ and 1.3 for x³ on [0.5, 2], tests/test_fluxes.py;
    pow: 0.7), where the libm pow took about a quarter of the interface flux's time (four calls
    per pair). Other exponents: pow."""
    if 1.0 <= e <= MAX_PRODUCT_POWER and e == math.floor(e):
        n = int(e)
        out = 1.0
        base = x
        while True:
            if n & 1:
                out *= base
            n >>= 1
            if n == 0:
                return out
            base *= base
    return x ** e


@njit(cache=True)
def tait_pressure(rho, rho0, a, gamma):
    """Gauge pressure p = ρ0 a²/γ ((ρ/ρ0)^γ − 1) (paper eq 2); p(ρ0) = 0 exactly.

    Near ρ0 the bracket loses relative precision (it is ≈ γ δ for ρ = ρ0(1+δ)): the absolute
    error of p stays at ~ ρ0 a² · 1e-16, i.e. far below any pressure that matters.
    """
    return rho0 * a * a / gamma * (power(rho / rho0, gamma) - 1.0)


@njit(cache=True)
def tait_sound_speed(rho, rho0, a, gamma):
    """Sound speed c = sqrt(dp/dρ) = a (ρ/ρ0)^((γ−1)/2); c(ρ0) = a.

    dp/dρ = ρ0 a²/γ · γ ρ^(γ−1)/ρ0^γ = a² (ρ/ρ0)^(γ−1).
    """
    return a * power(rho / rho0, 0.5 * (gamma - 1.0))


@njit(cache=True)
def tait_density(p, rho0, a, gamma):
    """Inverse of eq 2: ρ(p) = ρ0 (1 + γ p/(ρ0 a²))^(1/γ); ρ(0) = ρ0 exactly.

    Used for boundary states (e.g. a free surface at p = 0, or a prescribed-pressure inlet).
    NaN for p < −ρ0 a²/γ (no liquid state exists there).
    """
    return rho0 * (1.0 + gamma * p / (rho0 * a * a)) ** (1.0 / gamma)


@njit(cache=True)
def tait_elastic_energy(rho, rho0, a, gamma):
    """Specific elastic energy e(ρ) = ∫_ρ0^ρ p(ρ')/ρ'² dρ' [J/kg] of eq 2's liquid; e(ρ0) = 0.

    A unit mass compressed from ρ0 to ρ stores the work −∫ p dv = ∫ p/ρ² dρ (v = 1/ρ): with
    x = ρ/ρ0, e = a²/γ [ (x^(γ−1) − 1)/(γ − 1) + 1/x − 1 ] ≥ 0 (for γ > 1), ≈ a² δ²/2 for
    x = 1 + δ. Written with expm1/log1p of δ, so that the two terms (each ~δ, their sum
    ~γδ²/2) carry no rounding of x^(γ−1) − 1 ~ ε: the relative error is that of δ itself,
    about ε/|δ| (tests/test_fluxes.py).
    """
    d = (rho - rho0) / rho0
    return a * a / gamma * (math.expm1((gamma - 1.0) * math.log1p(d)) / (gamma - 1.0)
                            - d / (1.0 + d))


_SIG = ["float64(float64, float64, float64, float64)"]


@vectorize(_SIG, cache=True)
def pressure(rho, rho0, a, gamma):
    """Array version of :func:`tait_pressure` (numpy ufunc, broadcasts)."""
    return tait_pressure(rho, rho0, a, gamma)


@vectorize(_SIG, cache=True)
def sound_speed(rho, rho0, a, gamma):
    """Array version of :func:`tait_sound_speed` (numpy ufunc, broadcasts)."""
    return tait_sound_speed(rho, rho0, a, gamma)


@vectorize(_SIG, cache=True)
def density(p, rho0, a, gamma):
    """Array version of :func:`tait_density` (numpy ufunc, broadcasts)."""
    return tait_density(p, rho0, a, gamma)


@vectorize(_SIG, cache=True)
def elastic_energy(rho, rho0, a, gamma):
    """Array version of :func:`tait_elastic_energy` (numpy ufunc, broadcasts)."""
    return tait_elastic_energy(rho, rho0, a, gamma)
