"""Tests of the balance angle of a drop on a wall (fvpm.surface_tension.wall_mode_rates,
balance_angle; the virial of the spreading and stretching modes, module docstring of
fvpm.surface_tension.wetting).

The rates are dot products of the modes with the exact gradients (E_i, ∂A_LA/∂x_i,
∂A_LS/∂x_i); they are checked against central differences of the exact totals (Σ V_i,
Σ A_i, Σ s_i) when the centres' offsets from the wall are scaled along and normal to the wall:
an independent path, with no gradient. The solver is checked against the closed form of the
smooth spherical cap (the two modes are Young–Laplace there), and the rates for invariance
under moving and rotating the drop and the wall together.
"""

import math

import numpy as np
import pytest

from fvpm.geometry import compute_geometry
from fvpm.surface_tension import balance_angle, wall_mode_rates

#: one numba thread for this module's small calls (see conftest.one_numba_thread)
pytestmark = pytest.mark.usefixtures("one_numba_thread")

FLOOR = (np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]))


def hemisphere(radius=1.0, dx=0.25, ratio=1.2, jitter=0.02, seed=5):
    """Lattice centres of a hemisphere on the floor z = 0 (lowest layer at Δx/2), jittered."""
    n = int(radius / dx) + 1
    g = (np.arange(-n, n + 1) + 0.5) * dx
    x = np.stack(np.meshgrid(g, g, g[g > 0.0], indexing="ij"), axis=-1).reshape(-1, 3)
    x = x[np.linalg.norm(x, axis=1) <= radius]
    x = x + np.random.default_rng(seed).uniform(-jitter, jitter, x.shape)
    return np.ascontiguousarray(x), np.full(len(x), ratio * dx)


def scaled_totals(x, r, walls, along, normal):
    """Σ V_i, Σ A_i, Σ s_i with the offsets from the wall point scaled by ``along`` in the wall
    plane and by ``normal`` normal to it."""
    p, n = walls[0][0], walls[1][0]
    y = x - p
    h = y @ n
    y = along * (y - np.outer(h, n)) + normal * np.outer(h, n)
    g = compute_geometry(p + y, r, walls=walls)
    return np.array([g.volume.sum(), g.exposed_area.sum(), g.wall_area[:, 0].sum()])


def rotation(seed):
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def test_mode_rates_are_the_scaling_derivatives_of_the_exact_totals():
    x, r = hemisphere()
    rates = wall_mode_rates(x, r, FLOOR)
    assert np.array_equal(rates[3], [0.0, 0.0])     # no gravity, no hydrostatic work
    rates = rates[:3]
    s = 1e-5
    fd = np.stack([(scaled_totals(x, r, FLOOR, 1 + s, 1.0)
                    - scaled_totals(x, r, FLOOR, 1 - s, 1.0)) / (2 * s),
                   (scaled_totals(x, r, FLOOR, 1.0, 1 + s)
                    - scaled_totals(x, r, FLOOR, 1.0, 1 - s)) / (2 * s)], axis=1)
    # measured 2.0e-11 of the largest rate (truncation s²/6 and round-off ε/s)
    assert np.abs(rates - fd).max() < 1e-9 * np.abs(rates).max()


def test_rates_are_invariant_under_moving_and_rotating_drop_and_wall():
    x, r = hemisphere()
    gravity = np.array([0.4, 0.0, -9.81])
    rates = wall_mode_rates(x, r, FLOOR, gravity=gravity)
    q = rotation(11)
    shift = np.array([0.3, -1.7, 2.2])
    walls = (shift[None, :], (q @ FLOOR[1][0])[None, :])
    moved = wall_mode_rates(x @ q.T + shift, r, walls, gravity=q @ gravity)
    # measured 2.3e-16 of the largest rate
    assert np.abs(moved - rates).max() < 1e-13 * np.abs(rates).max()
    # the wall point may be anywhere on the wall plane: the spreading rates do not depend on
    # the in-plane origin (Σ_i of the in-plane gradients vanishes on an infinite wall);
    # measured 3.1e-16
    walls = (FLOOR[0] + [0.4, -0.9, 0.0], FLOOR[1])
    rates = rates[:3]
    assert np.abs(wall_mode_rates(x, r, walls)[:3] - rates).max() < 1e-13 * np.abs(rates).max()


def test_smooth_cap_rates_give_young_laplace():
    """The module docstring's rates of a smooth spherical cap: the balance is its own angle
    arccos(−d/R) and the Laplace pressure 2/R (in units of γ), for any c (the pressure
    scales with it)."""
    for big_r, d in ((1.0, 0.0), (2.0, 1.3), (0.7, -0.45)):
        area = 2 * math.pi * big_r * (big_r + d)
        moment = 2 * math.pi * (big_r ** 3 + d ** 3) / (3 * big_r)
        base = math.pi * (big_r ** 2 - d ** 2)
        volume = math.pi * (big_r + d) ** 2 * (2 * big_r - d) / 3
        rates = [[2 * volume, volume], [area + moment, area - moment], [2 * base, 0.0]]
        theta, p = balance_angle(rates, 1.0)
        assert theta == pytest.approx(math.acos(-d / big_r), abs=1e-13)
        assert p == pytest.approx(2.0 / big_r, rel=1e-13)
        theta_c, p_c = balance_angle(rates, 0.8)
        assert p_c == pytest.approx(0.8 * p, rel=1e-13)
        assert math.cos(theta_c) == pytest.approx(0.8 * math.cos(theta), abs=1e-13)


def test_balance_solves_both_mode_equations_of_a_lattice_drop():
    """(p_0/γ) V_m + (ρ/γ) G_m = c A_LA,m − cos θ_b A_LS,m for both modes, with and without
    the hydrostatic term (gravity along −n_w, ρ/γ for a Bond number ρ g R²/γ of 0.3)."""
    x, r = hemisphere()
    c = 0.83
    rates = wall_mode_rates(x, r, FLOOR, gravity=[0.0, 0.0, -9.81])
    for rho_gamma in (0.0, 0.3 / 9.81):
        theta, p = balance_angle(rates, c, rho_gamma)
        for (v, a, s, g) in rates.T:
            assert p * v + rho_gamma * g == pytest.approx(c * a - math.cos(theta) * s,
                                                          rel=1e-12)
    # the hydrostatic term moves the balance: measured 94.44° against 90.29° without it
    # (0.072 rad; the bound is an eighth of that)
    assert abs(balance_angle(rates, c, 0.3 / 9.81)[0] - balance_angle(rates, c)[0]) > 0.01
    # the geometry of the call may be passed in (the cases reuse the step's)
    g = compute_geometry(x, r, walls=FLOOR)
    assert np.array_equal(wall_mode_rates(x, r, FLOOR, geometry=g, gravity=[0.0, 0.0, -9.81]),
                          rates)


def test_undetermined_balance_and_bad_walls_raise():
    one = (np.array([[0.0, 0.0, 0.5]]), np.array([1.0]))
    with pytest.raises(ValueError, match="do not determine"):      # one ball: no spreading
        balance_angle(wall_mode_rates(*one, FLOOR))
    above = (np.array([[0.0, 0.0, 1.5], [0.8, 0.0, 1.5]]), np.ones(2))
    with pytest.raises(ValueError, match="do not determine"):      # nothing wetted
        balance_angle(wall_mode_rates(*above, FLOOR))
    two = (np.zeros((2, 3)), np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="exactly one wall"):
        wall_mode_rates(np.array([[0.5, 0.5, 0.5]]), np.ones(1), two)
    with pytest.raises(ValueError, match="exactly one wall"):
        wall_mode_rates(np.array([[0.5, 0.5, 0.5]]), np.ones(1), None)
