"""Branch-free polynomial atan2 for the geometry kernels (accurate to about an ulp).

The sphere partition spends most of its time in angle evaluations (two per crossing event:
its angle on the circle and the pole angle of the area 1-form). libm's atan2 is nearly
correctly rounded but is an opaque call with data-dependent paths; :func:`atan2` below is an
inlinable straight-line sequence (selects, one division, one polynomial) with a measured
maximum error of 2 ulp against libm over the whole finite range (tests/test_fastmath.py).
In the sphere partition, where atan2's inputs are random angles, it is also faster than libm
(libm's data-dependent branches mispredict there).

Method. With m = min(|x|, |y|) and M = max(|x|, |y|), the first-octant angle atan(m/M) is
reduced to |t| ≤ tan(π/8) by

    atan(m/M) = atan(t)            t = m/M                 where m ≤ tan(π/8)·M,
    atan(m/M) = π/4 + atan(t)      t = (m − M)/(m + M)     otherwise,

one division either way (m − M is exact by Sterbenz's lemma, or has a result ≥ M/2).
Then atan(t) = t + t z P(z), z = t², with P a degree-10 polynomial. The octant is restored by
adding a multiple of π/4 held as a two-double constant (hi + lo), so that the final rounding
is the only one of the order of the result. P is a weighted least-squares fit at 400
Chebyshev nodes on [0, tan²(π/8)] in 50-digit arithmetic (mpmath), weight z (the error of
atan relative to t is z·δP), rounded to double: max |z δP| = 6.0e-18 (0.11 ulp of atan(t)
at t = tan(π/8)), with the double coefficients. Rounding in the evaluation of t z P is
scaled by z/3 ≤ 0.06, so the error is dominated by the rounding of t and of the last sum.

Domain: finite x, y (±0 and subnormals included), with the signs of libm's atan2
(atan2(±0, +0) = ±0, atan2(±0, −0) = ±π). Infinities and NaN are not supported (the
geometry never produces them).
"""

import math

from numba import njit

__all__ = ["atan2"]

# P(z) = Σ _Pk z^k ≈ (atan(√z)/√z − 1)/z on [0, (√2 − 1)²] (see the module docstring)
_P0 = -0.33333333333333187
_P1 = 0.19999999999951815
_P2 = -0.14285714280044026
_P3 = 0.11111110776759447
_P4 = -0.09090897585414695
_P5 = 0.07692057439988456
_P6 = -0.06663075229586649
_P7 = 0.05847696323165607
_P8 = -0.05038499894536994
_P9 = 0.03804554892856584
_P10 = -0.017887779925664465

_TAN_PI_8 = 0.41421356237309503        # tan(π/8) rounded; only a switch point
# π/4 as hi + lo (hi = double nearest π/4, lo = π/4 − hi rounded); k·hi is exact for k = 0…4
_PI4_HI = 0.7853981633974483
_PI4_LO = 3.061616997868383e-17
_HUGE = 2.0 ** 1000                    # above this m + M could overflow: scale by 1/4


@njit(cache=True, inline='always')
def atan2(y, x):
    """atan2(y, x) for finite x, y; max error 2 ulp against libm (see the module docstring)."""
    ax = abs(x)
    ay = abs(y)
    mn = min(ax, ay)
    mx = max(ax, ay)
    # Only selects of constants below, and arithmetic: no data-dependent branches.
    sw = -1.0 if ay > ax else 1.0             # −1: angle is π/2 − atan(m/M)
    kb = 1.0 if mn > _TAN_PI_8 * mx else 0.0   # 1: reduced by π/4
    sc = 0.25 if mx > _HUGE else 1.0          # exact scaling keeps m + M finite
    mn *= sc
    mx *= sc
    num = mn - kb * mx                        # exact when kb = 0
    den = mx + kb * mn
    # den = 0 only for x = y = 0, where num = 0 too; 5e-324 is the least positive double
    t = num / max(den, 5e-324)
    z = t * t
    # Estrin's scheme: a dependency chain of ~6 operations instead of Horner's 20
    z2 = z * z
    z4 = z2 * z2
    z8 = z4 * z4
    p = (((_P0 + _P1 * z) + z2 * (_P2 + _P3 * z))
         + z4 * ((_P4 + _P5 * z) + z2 * (_P6 + _P7 * z))
         + z8 * ((_P8 + _P9 * z) + z2 * _P10))
    corr = t * z * p
    # first quadrant: k π/4 + sw (t + corr) with k = kb, or 2 − kb where swapped; then
    # x < 0 (or x = −0) reflects to π − angle: k → 4 − k, sign → −sign (all exact)
    sx = math.copysign(1.0, x)
    k = 2.0 - sx * (1.0 + sw * (1.0 - kb))
    sg = sw * sx
    r = k * _PI4_HI + (sg * t + (sg * corr + k * _PI4_LO))
    return math.copysign(r, y)
