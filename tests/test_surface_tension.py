"""Exact gradient of the free-surface area (eq 25–28, docs/method.md §6) against finite differences."""

import math

import numpy as np
import pytest
from conftest import central_differences

from fvpm.geometry import compute_geometry
from fvpm.particles import cubic_lattice, lattice_ball
from fvpm.surface_tension import (
    dilation_stiffness,
    free_surface_area,
    free_surface_area_gradient,
)


def richardson_gradient(centres, radii, h):
    """Central differences of the exact A_free at h and h/2, Richardson-extrapolated: error
    O(h⁴) where A_free is smooth (it is piecewise smooth: no neighbour change within ±h)."""
    def central(step):
        return central_differences(lambda c: free_surface_area(c, radii), centres, step)
    return (4 * central(h / 2) - central(h)) / 3


@pytest.mark.parametrize("ri, rj, d", [(1.0, 0.8, 1.2), (1.0, 1.0, 0.3), (1.0, 0.1, 0.95)])
def test_two_balls_closed_form(ri, rj, d):
    """A = 2π(r_i² + r_j² + r_i h_i + r_j h_j): dA/dd = π (r_i + r_j)(d² − (r_i − r_j)²)/d²."""
    g = free_surface_area_gradient(np.array([[0.0, 0.0, 0.0], [d, 0.0, 0.0]]),
                                   np.array([ri, rj]))
    expected = math.pi * (ri + rj) * (d * d - (ri - rj) ** 2) / (d * d)
    # measured 0 to 9e-16 relative
    assert abs(g[1, 0] - expected) < 1e-13 * expected
    assert abs(g[0, 0] + expected) < 1e-13 * expected
    assert np.abs(g[:, 1:]).max() < 1e-13 * expected


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_cluster_matches_finite_differences(seed):
    rng = np.random.default_rng(seed)
    centres = rng.uniform(0.0, 2.5, (20, 3))
    radii = rng.uniform(0.4, 0.9, 20)
    g = free_surface_area_gradient(centres, radii)
    fd = richardson_gradient(centres, radii, 1e-4)
    # measured 1.6e-10 (the finite-difference round-off ε A/h ~ 1e-11 and O(h⁴) truncation)
    assert np.abs(g - fd).max() < 2e-9 * np.abs(g).max()


def test_jittered_lattice_matches_finite_differences():
    centres, radii = cubic_lattice(3, 1.0, 1.2, jitter=0.1, seed=2)
    g = free_surface_area_gradient(centres, radii)
    fd = richardson_gradient(centres, radii, 1e-4)
    # measured 4e-10
    assert np.abs(g - fd).max() < 2e-9 * np.abs(g).max()


@pytest.mark.parametrize("ratio", [1.0, 1.2])
def test_momentum_and_angular_momentum_balance(ratio):
    """Σ_i ∂A/∂x_i = 0 (translation invariance) and Σ_i x_i × ∂A/∂x_i = 0 (rotation)."""
    centres, radii = cubic_lattice(4, 1.0, ratio, jitter=0.15, seed=7)
    g = free_surface_area_gradient(centres, radii)
    scale = np.abs(g).max()
    # measured 1e-15 and 4e-15 relative
    assert np.abs(g.sum(axis=0)).max() < 1e-12 * scale
    assert np.abs(np.cross(centres, g).sum(axis=0)).max() < 1e-12 * scale * 4.0


def test_fully_covered_particles_feel_nothing():
    centres, radii = cubic_lattice(5, 1.0, 1.2)
    g = free_surface_area_gradient(centres, radii)
    inner = np.all((centres > 1.5) & (centres < 2.5), axis=1)
    assert np.abs(g[inner]).max() == 0.0


def test_dilation_stiffness_is_the_dilation_derivative_of_area_over_volume():
    """S = (R/2)(dA/dλ)/(dV/dλ) for centres λx (radii fixed), against central differences in
    λ of the exact union area Σ A_i and volume Σ V_i of a jittered lattice ball (an
    independent path: no gradient, no exposed vector), and independent of the origin."""
    centres, radii = lattice_ball(1.0, 0.25, 1.2)
    centres = centres + np.random.default_rng(3).uniform(-0.02, 0.02, centres.shape)

    def sums(lam):
        g = compute_geometry(lam * centres, radii)
        return g.exposed_area.sum(), g.volume.sum()

    h = 1e-5
    (a_up, v_up), (a_dn, v_dn) = sums(1.0 + h), sums(1.0 - h)
    radius = (3.0 * sums(1.0)[1] / (4.0 * np.pi)) ** (1.0 / 3.0)
    fd = 0.5 * radius * (a_up - a_dn) / (v_up - v_dn)
    s = dilation_stiffness(centres, radii)
    # measured 2.3e-11 relative (1.9e-9 at h = 1e-4: the O(h²) truncation; 2.2e-11 at 1e-6)
    assert abs(s / fd - 1.0) < 1e-9
    assert abs(dilation_stiffness(centres + [5.0, -3.0, 2.0], radii) / s - 1.0) < 1e-12
    # a lattice ball's union is stiffer than a sphere (measured 1.293 here)
    assert 1.1 < s < 1.5
    with pytest.raises(ValueError, match="no free surface"):
        dilation_stiffness(np.zeros((1, 3)), np.ones(1))     # one ball: both sums vanish
