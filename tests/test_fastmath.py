"""Tests of the polynomial atan2 of fvpm.geometry.fastmath against libm (math.atan2).

Errors are in ulp of the libm result (libm's atan2 is itself within ~0.5 ulp of the true
value). Measured with this file's samples (numpy 2.4, numba 0.68, x86-64): max 2.0 ulp over
every range below (mean ≤ 0.33 ulp, the largest mean next to the tan(π/8) switch point),
1.0 ulp on the subnormal range; special values (±0, axes, diagonals) agree exactly.
"""

import math

import numpy as np
import pytest
from numba import njit

from fvpm.geometry.fastmath import atan2 as fast_atan2

#: max error in ulp of libm's result; measured 2.0 (see the module docstring)
ULP_TOL = 2.0

N = 400_000


@njit(cache=True)
def _fast(y, x):
    out = np.empty(y.shape[0])
    for i in range(y.shape[0]):
        out[i] = fast_atan2(y[i], x[i])
    return out


@njit(cache=True)
def _libm(y, x):
    out = np.empty(y.shape[0])
    for i in range(y.shape[0]):
        out[i] = math.atan2(y[i], x[i])
    return out


def _ulp_error(y, x):
    a = _fast(y, x)
    b = _libm(y, x)
    assert np.all(np.isfinite(a))
    return np.abs(a - b) / np.spacing(np.abs(b))


def _signs(rng, n):
    return rng.choice([-1.0, 1.0], n)


def _samples():
    rng = np.random.default_rng(20240601)
    th = rng.uniform(-np.pi, np.pi, N)
    s = _signs(rng, N)
    tan8 = math.tan(math.pi / 8)
    cases = {
        # (sin, cos) of random angles: how the geometry calls it
        "unit circle": (np.sin(th), np.cos(th)),
        # magnitudes over the whole finite range, every quadrant
        "log-uniform": (_signs(rng, N) * 10.0 ** rng.uniform(-307, 307, N),
                        _signs(rng, N) * 10.0 ** rng.uniform(-307, 307, N)),
        "square": (rng.uniform(-2, 2, N), rng.uniform(-2, 2, N)),
        # octant boundaries: the diagonals |y| = |x| and the axes, approached closely
        "diagonals": (s * (1.0 + rng.uniform(-1e-9, 1e-9, N)), _signs(rng, N) * np.ones(N)),
        "near axes": (_signs(rng, N) * 10.0 ** rng.uniform(-30, -1, N), _signs(rng, N)
                      * rng.uniform(0.5, 2.0, N)),
        "near y axis": (_signs(rng, N) * rng.uniform(0.5, 2.0, N),
                        _signs(rng, N) * 10.0 ** rng.uniform(-30, -1, N)),
        # the switch of the argument reduction at |y/x| = tan(π/8), both sides
        "tan(pi/8) switch": (s * tan8 * (1.0 + rng.uniform(-1e-6, 1e-6, N)), np.ones(N)),
        "subnormal": (rng.uniform(-1, 1, N) * 1e-310, rng.uniform(-1, 1, N) * 1e-310),
        "huge": (rng.uniform(-1, 1, N) * 1.7e308, rng.uniform(-1, 1, N) * 1.7e308),
        "tiny over huge": (_signs(rng, N) * 1e-300, _signs(rng, N) * 1e300),
    }
    return cases


@pytest.mark.parametrize("name", list(_samples()))
def test_atan2_within_ulps_of_libm(name):
    y, x = _samples()[name]
    err = _ulp_error(y, x)
    assert err.max() <= ULP_TOL, (name, err.max())


def test_atan2_consecutive_doubles_at_the_switch_point():
    """Every double in a window of ±2000 ulp around tan(π/8) (x = 1) and around the diagonal."""
    k = np.arange(-2000, 2001)
    for centre in (math.tan(math.pi / 8), 1.0):
        y = centre + k * np.spacing(centre)
        for sy in (1.0, -1.0):
            for x0 in (1.0, -1.0):
                err = _ulp_error(sy * y, np.full(len(y), x0))
                assert err.max() <= ULP_TOL


SPECIAL = [
    (0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0),
    (0.0, 1.0), (-0.0, 1.0), (0.0, -1.0), (-0.0, -1.0),
    (1.0, 0.0), (1.0, -0.0), (-1.0, 0.0), (-1.0, -0.0),
    (1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0),
    (5e-324, 1.0), (-5e-324, -1.0), (1.0, 5e-324), (5e-324, -5e-324),
    (1.7976931348623157e308, 1.7976931348623157e308), (-1e308, -1.7e308),
    (1e-320, 1e300), (3.0, -1e-300),
]


@pytest.mark.parametrize("y, x", SPECIAL)
def test_atan2_special_values_exact(y, x):
    """±0 (with libm's signs: atan2(±0, −0) = ±π), axes, diagonals, extremes: same double."""
    a = _fast(np.array([y]), np.array([x]))[0]
    b = math.atan2(y, x)
    assert a == b and math.copysign(1.0, a) == math.copysign(1.0, b), (y, x, a, b)


def test_atan2_is_odd_in_y_and_bounded():
    rng = np.random.default_rng(7)
    y = rng.uniform(-3, 3, N)
    x = rng.uniform(-3, 3, N)
    a = _fast(y, x)
    assert np.array_equal(_fast(-y, x), -a)
    assert np.all(np.abs(a) <= math.pi)
