"""The pressure-force consistency correction (fvpm.solver.consistency): a linear pressure
field is balanced exactly, by antisymmetric pair terms and the walls, and nothing changes where
there is nothing to correct against."""

import numpy as np
import pytest

from fvpm.config import build_config
from fvpm.domain import Domain, box_walls
from fvpm.geometry import compute_geometry
from fvpm.solver import Model, fluid_state
from fvpm.solver.consistency import consistency_defect, consistency_of

DX = 1e-3
RHO0, A0 = 1000.0, 10.0
GRAD_RHO = np.array([3.0, -2.0, 10.0])     # [kg/m⁴]: ∇p = a² ∇ρ for the exponent-1 Tait liquid


def open_box_block(n=5, jitter=0.05, seed=3):
    """A jittered n³ lattice (spacing DX, r = 1.2 DX) in a box open at the top."""
    ax = (np.arange(n) + 0.5) * DX
    pos = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), -1).reshape(-1, 3)
    pos = pos + jitter * DX * np.random.default_rng(seed).uniform(-1, 1, pos.shape)
    pts, nrm = box_walls([0, 0, 0], [n * DX] * 3, faces=("-x", "+x", "-y", "+y", "-z"))
    return np.ascontiguousarray(pos), np.full(len(pos), 1.2 * DX), Domain.open().with_walls(pts, nrm)


def rates_of_a_linear_pressure(mode, flux, order=2):
    """Momentum rates of the block at rest, without gravity, with ρ (so p) linear in x."""
    pos, radii, dom = open_box_block()
    cfg = build_config("test", {}, {}, base={
        "fluid": {"sound_speed": A0, "tait_exponent": 1.0, "viscosity": 0.0},
        "numerics": {"order": order, "limiter": "none", "flux": flux,
                     "consistent_pressure": mode},
        "run": {"t_end": 1e-3, "output_interval": 1e-3}})
    rho = RHO0 + (pos - pos.mean(axis=0)) @ GRAD_RHO
    state = fluid_state(pos, radii, rho, np.zeros_like(pos), dom)
    ev = Model(cfg, domain=dom).evaluate(state)
    return ev, -ev.volume[:, None] * (A0 * A0 * GRAD_RHO)


@pytest.mark.parametrize("flux, order", [("ausm+up", 2), ("rusanov", 2), ("ausm+up", 1)])
def test_a_linear_pressure_is_balanced_exactly_next_to_walls(flux, order):
    # the exact force on a particle is −V_i ∇p; every particle without an exposed surface
    # (all but the top layer: 100 of 125, 73 of them with a wall face) must feel it. Order 1
    # has the midpoint pressure at the pairs too (the mean of a linear field) but the
    # particle's own at the walls (no extrapolation), so another defect
    ev, exact = rates_of_a_linear_pressure("walls", flux, order)
    inner = ev.geometry.exposed_area == 0.0
    assert inner.sum() == 100
    scale = np.abs(exact).max()
    err = np.abs(ev.rates.momentum - exact)[inner].max() / scale
    # measured 9.1e-11 with either flux at order 2: the round-off floor of the density field itself
    # (ρ ≈ 1000 against neighbour differences of ~0.01 puts 2e-10 into the gradient ∇ρ_i)
    assert err < 1e-9


def test_without_the_correction_the_wall_layers_are_out_of_balance():
    # the plain flux balance: the same field pushes the wall layers by several % of V ∇p
    ev, exact = rates_of_a_linear_pressure("off", "ausm+up")
    inner = ev.geometry.exposed_area == 0.0
    err = np.abs(ev.rates.momentum - exact)[inner].max() / np.abs(exact).max()
    assert err > 0.02                 # measured 0.13


def test_the_pair_terms_sum_to_the_defect_and_the_walls_take_the_rest():
    # Σ_j K_ij = D_i on the interior particles (exactly what makes the balance), and
    # Σ_j K_ij + wall_rest_i = D_i on the wall particles; K_ij = w_ij (Φ_i − Φ_j)
    pos, radii, dom = open_box_block()
    g = compute_geometry(pos, radii, walls=(dom.wall_points, dom.wall_normals))
    c = consistency_of(g, g.volume, dom.wall_normals)
    pd = g.pair_data
    w = pd.area * np.linalg.norm(pd.disp, axis=1)
    k = w[:, None, None] * (c.phi[pd.first] - c.phi[pd.second])
    total = np.zeros_like(c.phi)
    np.add.at(total, pd.first, k)
    np.subtract.at(total, pd.second, k)
    d = consistency_defect(pd, g.volume, g.wall_area, g.wall_height, dom.wall_normals)
    inner = g.exposed_area == 0.0
    walled = (g.wall_area > 0.0).any(axis=1) & inner
    scale = np.abs(d).max()
    # measured 3e-14 and 0 (the wall rest is D minus the same sum)
    assert np.abs(total - d)[inner & ~walled].max() < 1e-10 * scale
    assert np.abs(total + c.wall_rest - d)[walled].max() < 1e-12 * scale
    assert np.all(c.wall_rest[~walled] == 0.0)
    # the defect itself is large in the wall layers (measured max 0.16 V_i), so the sums
    # above are not trivially met by Φ = 0
    assert np.abs(d[walled]).max() > 0.05 * g.volume.max()


def test_a_periodic_box_without_surface_has_nothing_to_correct_against():
    n = 5
    ax = (np.arange(n) + 0.5) * DX
    pos = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), -1).reshape(-1, 3)
    g = compute_geometry(pos, np.full(len(pos), 1.2 * DX), box=[n * DX] * 3)
    assert consistency_of(g, g.volume, np.zeros((0, 3))) is None
