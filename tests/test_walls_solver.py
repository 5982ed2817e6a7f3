"""Walls in the flow solver: the wall flux (fvpm.fluxes.wall), the particle velocity limit
towards walls (Domain.limit_approach), the particle–wall surface-energy force, and the
conservation of mass and the closure of the momentum balance with the wall impulse."""

import math

import numpy as np
import pytest
from conftest import central_differences

from fvpm.config import build_config
from fvpm.domain import Domain, box_walls
from fvpm.fluxes import tait_pressure, tait_sound_speed
from fvpm.geometry import compute_geometry
from fvpm.options import SURFACE_ENERGIES, WETTING_ENERGIES
from fvpm.solver import Model, fluid_state, simulate
from fvpm.surface_tension import flat_face_excess, wall_surface_force

FLOOR = Domain.open().with_walls([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]])


def config(**numerics):
    return build_config("test", {}, {}, base={
        "fluid": {"sound_speed": 10.0, "gravity": [0.0, 0.0, -9.81], "viscosity": 0.0},
        "numerics": {"order": 1, **numerics},
        "run": {"t_end": 1e-3, "output_interval": 5e-4}})


def one_ball(h, velocity, density=1010.0, **numerics):
    """A ball of radius 1 mm at height h above the floor: model, state, its evaluation."""
    pos = np.array([[0.0, 0.0, h]])
    radii = np.array([1e-3])
    model = Model(config(**numerics), domain=FLOOR)
    state = fluid_state(pos, radii, density, np.array([velocity]), FLOOR)
    return model, state, model.evaluate(state)


@pytest.mark.parametrize("flux", ["rusanov", "ausm+up"])
def test_a_ball_at_rest_on_a_wall_feels_its_pressure_on_the_disc(flux):
    # at rest the mirror problem gives the particle's own pressure on its disc s = π(r² − h²)
    # (both fluxes: no velocity, no jump); B_i = E_i + W_i = 0 for one ball, so the force is
    # p s n_w + m g and no mass moves
    h = 0.4e-3
    model, state, ev = one_ball(h, [0.0, 0.0, 0.0], flux=flux)
    p = tait_pressure(1010.0, 1000.0, 10.0, 7.0)
    s = math.pi * (1e-6 - h * h)
    expected = p * s * np.array([0.0, 0.0, 1.0]) + state.mass[0] * np.array([0, 0, -9.81])
    # measured 1e-16 relative
    assert np.allclose(ev.rates.momentum[0], expected, rtol=1e-12, atol=1e-18)
    assert ev.rates.mass[0] == 0.0
    assert np.allclose(ev.rates.wall_force, p * s * np.array([0.0, 0.0, 1.0]), rtol=1e-12)


def test_rusanov_wall_pressure_closed_form_and_free_slip():
    # first order, Rusanov against the mirror: p_w = p + ρ u_n² + (|u_n| + c) ρ u_n with
    # u_n the speed towards the wall; the tangential velocity exerts nothing (free slip)
    h, un, ut = 0.5e-3, 0.3, 0.7
    model, state, ev = one_ball(h, [ut, 0.0, -un], flux="rusanov")
    rho = state.mass[0] / ev.geometry.volume[0]
    p = tait_pressure(rho, 1000.0, 10.0, 7.0)
    c = tait_sound_speed(rho, 1000.0, 10.0, 7.0)
    pw = p + rho * un * un + (un + c) * rho * un
    s = ev.geometry.wall_area[0, 0]
    force = ev.rates.momentum[0] - state.mass[0] * np.array([0, 0, -9.81])
    # measured 2e-16 relative
    assert force[2] == pytest.approx(pw * s, rel=1e-12)
    assert force[0] == 0.0 and force[1] == 0.0


def test_no_slip_wall_shear():
    h, ut, mu = 0.5e-3, 0.7, 0.01
    cfg = build_config("test", {}, {}, base={
        "fluid": {"sound_speed": 10.0, "viscosity": mu, "gravity": [0.0, 0.0, 0.0]},
        "numerics": {"order": 1}, "run": {"t_end": 1e-3}})
    slip = Domain.open().with_walls([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], no_slip=[True])
    state = fluid_state(np.array([[0.0, 0.0, h]]), np.array([1e-3]), 1000.0,
                        np.array([[ut, 0.0, 0.0]]), slip)
    ev = Model(cfg, domain=slip).evaluate(state)
    s = ev.geometry.wall_area[0, 0]
    # μ s C_t / h against the motion; measured 1e-16 relative
    assert ev.rates.momentum[0, 0] == pytest.approx(-mu * s * ut / h, rel=1e-12)


def test_time_step_resolves_the_no_slip_damping():
    # a particle close to a no-slip wall: the shear damps its tangential velocity at the rate
    # k = μ s/(h m); the step is limited to 1/k (the other limits are far larger here)
    mu, h = 5.0, 0.05e-3
    cfg = build_config("test", {}, {}, base={
        "fluid": {"sound_speed": 10.0, "viscosity": mu, "gravity": [0.0, 0.0, 0.0]},
        "numerics": {"order": 1}, "run": {"t_end": 1e-3}})
    slip = Domain.open().with_walls([[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], no_slip=[True])
    state = fluid_state(np.array([[0.0, 0.0, h]]), np.array([1e-3]), 1000.0,
                        np.array([[0.1, 0.0, 0.0]]), slip)
    model = Model(cfg, domain=slip)
    ev = model.evaluate(state)
    k = mu * ev.geometry.wall_area[0, 0] / (h * state.mass[0])
    assert model.time_step(state, ev) == pytest.approx(1.0 / k, rel=1e-12)
    free = Model(cfg, domain=FLOOR)
    assert free.time_step(state, free.evaluate(state)) > 3.0 / k


def test_particles_are_slowed_towards_a_wall_and_never_cross_it():
    pos = np.array([[0.0, 0.0, 0.5], [0.0, 0.0, 0.9], [0.0, 0.0, 2.0], [0.0, 0.0, 0.5]])
    radii = np.ones(4)
    xdot = np.array([[1.0, 0.0, -2.0], [0.0, 0.0, -1.0], [0.0, 0.0, -1.0], [0.0, 0.0, 1.0]])
    out = FLOOR.limit_approach(pos, radii, xdot)
    # towards the wall within reach (h < r): scaled by h/r; beyond reach or away: unchanged
    assert out.tolist() == [[1.0, 0.0, -1.0], [0.0, 0.0, -0.9], [0.0, 0.0, -1.0],
                            [0.0, 0.0, 1.0]]
    # forward Euler with any step below r/|u_n|: h_{n+1} = h_n (1 − |u_n| Δt / r) > 0
    z = np.array([[0.0, 0.0, 0.3]])
    for _ in range(200):
        z = z + 0.9 * FLOOR.limit_approach(z, np.ones(1), np.array([[0.0, 0.0, -1.0]]))
    assert 0.0 < z[0, 2] < 1e-6


def test_one_ball_wetting_force_closed_form():
    # ∂A_LA/∂x = 2πr n_w and ∂A_LS/∂x = −2πh n_w (docs/method.md §7): the particle–wall force
    # is γ(cos θ (−2πh) − 2πr) n_w
    r, h, gamma, theta = 1.0, 0.3, 0.072, math.radians(40.0)
    g = compute_geometry(np.array([[0.2, 0.1, h]]), np.array([r]),
                         walls=(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]])))
    f = wall_surface_force(g, gamma, [theta], "none")
    # measured 0 (x, y) and 1e-16 relative (z)
    assert f[0, 2] == pytest.approx(gamma * (math.cos(theta) * (-2 * math.pi * h)
                                             - 2 * math.pi * r), rel=1e-12)
    assert abs(f[0, 0]) < 1e-15 and abs(f[0, 1]) < 1e-15


@pytest.mark.parametrize("geometry_update", ["mid-step", "every-stage"])
def test_column_in_a_box_conserves_mass_and_closes_the_momentum_balance(geometry_update):
    # a 3×3×3 block in an open box under gravity, second order, with surface tension and a
    # contact angle: every wall force (pressure, wetting, contact line) goes into the wall
    # impulse, so P(t) − P(0) − M g t − I_wall = 0 to round-off
    dx = 1e-3
    ax = (np.arange(3) + 0.5) * dx
    pos = np.ascontiguousarray(np.stack(np.meshgrid(ax, ax, ax, indexing="ij"),
                                        -1).reshape(-1, 3))
    radii = np.full(27, 1.2 * dx)
    pts, nrm = box_walls([0, 0, 0], [3 * dx, 3 * dx, 3 * dx], faces=("-x", "+x", "-y", "+y", "-z"))
    dom = Domain.open().with_walls(pts, nrm, contact_angles=np.radians([60, 60, 60, 60, 120]))
    cfg = build_config("test", {}, {}, base={
        "fluid": {"sound_speed": 5.0, "gravity": [0.0, 0.0, -9.81], "viscosity": 1e-3,
                  "surface_tension": 0.072},
        "numerics": {"order": 2, "geometry_update": geometry_update},
        "run": {"t_end": 2e-3, "output_interval": 1e-3}})
    state = fluid_state(pos, radii, 1000.0, np.zeros_like(pos), dom)
    model = Model(cfg, domain=dom, reference_spacing=dx)
    final, _, rows = simulate(model, model.prepare(state))
    m = state.mass.sum()
    balance = (final.momentum.sum(axis=0) - m * np.array([0, 0, -9.81]) * final.t
               - final.impulse)
    assert rows[-1]["step"] > 10
    # measured 7.4e-22 kg m/s against M g t = 6.4e-7 (1e-15 relative)
    assert np.abs(balance).max() < 1e-13 * m * 9.81 * final.t
    assert abs(final.mass.sum() / m - 1.0) < 1e-13            # measured 2.2e-15
    assert np.abs(final.impulse).max() > 0.5 * m * 9.81 * final.t   # the floor holds it


@pytest.mark.parametrize("wetting", WETTING_ENERGIES)
@pytest.mark.parametrize("correction", SURFACE_ENERGIES)
def test_surface_forces_are_the_exact_gradient_of_the_surface_energy(correction, wetting):
    # equal radii: the pair forces (eq 29, factor c) and the particle–wall forces (contact
    # line, wetting) together are −∇ γ(c A_LA − s Σ_w cos θ_w A_LS,w) (Model.energies), with
    # c = 1 − 1/η², η = 2r/d_ref ("paper"; c = 1 for "none") and s = 1 ("none") or c k_flat(r/d_ref)
    # ("flat-face"), also when walls cut the balls; checked by central differences of the
    # exact areas on a cluster at a box edge (two walls, two contact angles)
    rng = np.random.default_rng(4)
    pos = np.column_stack([rng.uniform(0.1, 1.4, 7), rng.uniform(-0.7, 0.7, 7),
                           rng.uniform(0.1, 1.2, 7)]) * 1e-3
    radii = np.full(7, 0.6e-3)
    pts, nrm = box_walls([0, -1, 0], [1, 1, 1], faces=("-x", "-z"))
    angles = np.radians([60.0, 130.0])
    dom = Domain.open().with_walls(pts, nrm, contact_angles=angles)
    d_ref = 0.5e-3
    cfg = build_config("test", {}, {}, base={
        "fluid": {"surface_tension": 0.072, "sound_speed": 5.0},
        "numerics": {"surface_tension_correction": correction, "wetting_correction": wetting},
        "run": {"t_end": 1e-3}})
    model = Model(cfg, domain=dom, reference_spacing=d_ref)
    state = fluid_state(pos, radii, 1000.0, np.zeros_like(pos), dom)
    force = model.surface_tension_force(state, model.evaluate(state).geometry)
    c = 1.0 - (d_ref / (2 * radii[0])) ** 2 if correction == "paper" else 1.0
    s = c * flat_face_excess(radii[0] / d_ref) if wetting == "flat-face" else 1.0

    def energy(p):
        g = compute_geometry(p, radii, walls=(pts, nrm))
        return 0.072 * (c * g.exposed_area.sum()
                        - s * np.cos(angles) @ g.wall_area.sum(axis=0))

    def model_energy(p):
        # the surface energy that diagnostics.csv writes (Model.energies)
        st = fluid_state(p, radii, 1000.0, np.zeros_like(p), dom)
        return model.energies(st, model.evaluate(st))["surface_energy"]

    # the same sums, in another order: measured 1e-16 relative
    assert model_energy(pos) == pytest.approx(energy(pos), rel=1e-14)
    fd = -central_differences(model_energy, pos, 1e-8)
    # central differences of areas ~1e-6 m² with step 1e-8 m (round-off ~ eps A/step): measured
    # 5.6e-10 to 6.3e-10 of the largest force for the four energies; with eq 29's factor on the
    # pair terms only it is 0.19
    assert np.abs(force - fd).max() < 1e-8 * np.abs(fd).max()


def test_flat_face_wetting_needs_a_reference_spacing():
    # the "flat-face" wetting energy's factor is taken at r/d_ref: without d_ref a model with
    # walls and surface tension is refused, naming the argument
    cfg = build_config("test", {}, {}, base={
        "fluid": {"surface_tension": 0.072},
        "numerics": {"surface_tension_correction": "none", "wetting_correction": "flat-face"},
        "run": {"t_end": 1e-3}})
    with pytest.raises(ValueError, match="reference_spacing"):
        Model(cfg, domain=FLOOR)
    Model(cfg)                      # no wall: no wetting energy, nothing to refuse
