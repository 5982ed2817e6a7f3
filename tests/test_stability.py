"""The time-step limit on AUSM+-up's pressure diffusion (fvpm.solver.stability).

The diffusion weights against the flux function itself, the spectral radius against dense
eigenvalues and a closed form, and the solver's step against the growth or decay of a small
density perturbation of fluid at rest in a periodic box.
"""

import numpy as np
import pytest

from fvpm.cases import load_case_config
from fvpm.domain import Domain
from fvpm.fluxes import ausm_up_flux, sound_speed, tait_pressure, tait_sound_speed
from fvpm.fluxes.riemann import ausm_up_diffusion_weights
from fvpm.geometry import compute_geometry
from fvpm.geometry.pairs import PairData, pair_csr
from fvpm.options import INTEGRATORS
from fvpm.particles import cubic_lattice
from fvpm.solver import Model, fluid_state
from fvpm.solver.stability import diffusion_spectral_radius, diffusion_time_step

RHO0, A, GAMMA = 1000.0, 2.5, 7.0


def _dense_radius(first, second, weights, volume):
    """λ_max of V^(−½) L V^(−½) by numpy's dense symmetric eigensolver (the reference)."""
    n = len(volume)
    lap = np.zeros((n, n))
    np.add.at(lap, (first, second), -weights)
    np.add.at(lap, (second, first), -weights)
    np.add.at(lap, (first, first), weights)
    np.add.at(lap, (second, second), weights)
    s = 1.0 / np.sqrt(volume)
    return float(np.linalg.eigvalsh(s[:, None] * lap * s[None, :])[-1])


@pytest.mark.parametrize("minf", [0.05, 0.1, 0.3])
@pytest.mark.parametrize("kp", [0.25, 1.0])
def test_weights_are_the_mass_flux_of_a_small_density_jump_at_rest(minf, kp):
    """ausm_up_flux at rest with ρ_i,j = ρ0(1 ± δ): its mass flux per unit area is k(ρ_i − ρ_j)
    to O(δ) relative (the secant slope against c², the upwind density against the mean);
    measured 5.0e-6 relative at δ = 1e-6 for every M∞, hence 1e-5."""
    delta = 1e-6
    ri, rj = RHO0 * (1.0 + delta), RHO0 * (1.0 - delta)
    ci, cj = tait_sound_speed(ri, RHO0, A, GAMMA), tait_sound_speed(rj, RHO0, A, GAMMA)
    flux = ausm_up_flux(1.0, 0.0, 0.0, 0.0, ri, 0.0, 0.0, 0.0, tait_pressure(ri, RHO0, A, GAMMA),
                        ci, rj, 0.0, 0.0, 0.0, tait_pressure(rj, RHO0, A, GAMMA), cj, minf, kp,
                        0.75)[0]
    k = ausm_up_diffusion_weights(np.array([0]), np.array([1]), np.array([1.0]),
                                  np.array([ci, cj]), minf, kp)[0]
    assert flux == pytest.approx(k * (ri - rj), rel=1e-5)


@pytest.mark.parametrize("name", INTEGRATORS)
def test_stability_interval_of_each_integrator(name):
    """INTEGRATORS[name] = s, the end of the stability interval on the negative real axis:
    |R(−x)| ≤ 1 on [0, s] and > 1 just beyond, R the growth factor of one step on y' = λy
    computed here by taking that step (no closed form assumed)."""
    def growth(x):                      # one step of the scheme on y' = −x y, y(0) = 1, Δt = 1
        u1 = 1.0 - x
        if name == "ssp-rk2":
            return 0.5 + 0.5 * (u1 - x * u1)
        u2 = 0.75 + 0.25 * (u1 - x * u1)
        return 1.0 / 3.0 + 2.0 / 3.0 * (u2 - x * u2)

    s = INTEGRATORS[name]
    inside = np.linspace(0.0, s, 2001)
    assert max(abs(growth(x)) for x in inside) <= 1.0 + 1e-12
    assert abs(growth(s * (1.0 + 1e-6))) > 1.0


def test_spectral_radius_of_a_chain_is_the_closed_form():
    """A chain of n equal particles (a path graph, bipartite): λ_max = (k/V)(2 + 2 cos(π/n)),
    Gershgorin's bound 4k/V approached as n grows; with n ≤ LANCZOS_ITERATIONS the Krylov space
    is the whole space and the estimate exact (measured 2e-16 relative)."""
    n, k, vol = 12, 3.0, 0.5
    first, second = np.arange(n - 1), np.arange(1, n)
    start, pair, sign = pair_csr(first, second, n)
    empty = np.zeros((n - 1, 3))
    pd = PairData(first, second, empty, empty, empty, empty, np.ones(n - 1), empty, start,
                  pair, sign, n)
    lam = diffusion_spectral_radius(pd, np.full(n - 1, k), np.full(n, vol))
    assert lam == pytest.approx(k / vol * (2.0 + 2.0 * np.cos(np.pi / n)), rel=1e-12)


@pytest.mark.parametrize("ratio", [1.0, 1.2])
def test_spectral_radius_of_a_packing(ratio):
    """Jittered 6³ lattice, the weights of the real geometry with the sound speeds of a
    density field varying by ±3 %: the estimate is a lower bound of the dense eigenvalue, and
    close to it (measured 0.9985 and 0.9845 of it at r/Δx = 1.0 and 1.2; 0.988–0.999 over 24
    other 6³ and 10³ packings; hence 0.98); the eigenvalue lies between the rigorous bounds
    max r_i and 2 max r_i, near the lower one (measured 1.11 and 1.06 max r_i)."""
    centres, radii = cubic_lattice(6, 1e-4, ratio, jitter=0.1, seed=5)
    g = compute_geometry(centres, radii)
    pd = g.pair_data
    rho = RHO0 * (1.0 + 0.03 * np.random.default_rng(1).uniform(-1.0, 1.0, len(radii)))
    k = ausm_up_diffusion_weights(pd.first, pd.second, pd.area,
                                  sound_speed(rho, RHO0, A, GAMMA), 0.1, 0.25)
    lam = diffusion_spectral_radius(pd, k, g.volume)
    exact = _dense_radius(pd.first, pd.second, k, g.volume)
    assert 0.98 * exact <= lam <= exact * (1.0 + 1e-12)
    n = len(radii)
    rate = (np.bincount(pd.first, k, n) + np.bincount(pd.second, k, n)) / g.volume
    assert rate.max() <= exact <= 2.0 * rate.max()


def test_step_limit_skips_the_iterations_only_where_it_cannot_bind():
    """diffusion_time_step is factor·s/λ_max, and inf when a shorter step is already set (cap)
    and Gershgorin's bound proves the limit above it."""
    centres, radii = cubic_lattice(5, 1e-4, 1.2, jitter=0.1, seed=2)
    g = compute_geometry(centres, radii)
    pd = g.pair_data
    k = ausm_up_diffusion_weights(pd.first, pd.second, pd.area, np.full(len(radii), A), 0.1, 0.25)
    s = INTEGRATORS["ssp-rk3"]
    full = diffusion_time_step(pd, k, g.volume, s, 0.9)
    assert full == 0.9 * s / diffusion_spectral_radius(pd, k, g.volume)
    n = len(radii)
    rate = (np.bincount(pd.first, k, n) + np.bincount(pd.second, k, n)) / g.volume
    proven = 0.9 * s / (2.0 * rate.max())
    assert proven < full
    assert diffusion_time_step(pd, k, g.volume, s, 0.9, cap=0.999 * proven) == np.inf
    assert diffusion_time_step(pd, k, g.volume, s, 0.9, cap=1.001 * proven) == full


def _periodic_block(n, ratio, jitter):
    spacing = 1e-4
    line = (np.arange(n) + 0.5) * spacing
    centres = np.stack(np.meshgrid(line, line, line, indexing="ij"), -1).reshape(-1, 3)
    centres += jitter * spacing * np.random.default_rng(3).uniform(-1.0, 1.0, centres.shape)
    return centres, np.full(n ** 3, ratio * spacing), Domain.from_box([n * spacing] * 3)


def test_time_step_keeps_the_pressure_diffusion_stable():
    """Fluid at rest in a periodic box (jittered 6³ lattice, r/Δx = 1.0), densities perturbed
    by 1e-7 (largest |ρ/ρ0 − 1| about 3e-7): at CFL 0.5 the acoustic limit alone would be
    1.12 times the pressure diffusion's linear stability limit s/λ_max, and a fixed step
    1.1 times that limit grows the perturbation past 1e-4 (measured: within 20 steps); the
    solver's step, 0.9 s/λ_max with λ_max estimated, lets it decay (measured 1.3e-8 after
    150 steps)."""
    centres, radii, domain = _periodic_block(6, 1.0, 0.1)
    config = load_case_config("free-drop", ["fluid.gravity=[0.0, 0.0, 0.0]",
                                            "fluid.viscosity=0.0", "numerics.cfl=0.5"])
    model = Model(config, domain=domain)
    rho0, a = config.fluid.density, config.fluid.sound_speed
    state = model.prepare(fluid_state(centres, radii, rho0, np.zeros_like(centres), domain))
    ev = model.evaluate(state)
    pd = ev.geometry.pair_data
    k = ausm_up_diffusion_weights(pd.first, pd.second, pd.area, ev.sound_speed,
                                  config.numerics.mach_cutoff,
                                  config.numerics.pressure_diffusion)
    limit = INTEGRATORS[config.numerics.integrator] / _dense_radius(pd.first, pd.second, k,
                                                                     ev.volume)
    dt = model.time_step(state, ev)
    acoustic = config.numerics.cfl * float(np.cbrt(ev.volume).min()) / a
    assert 0.9 * limit <= dt <= 0.9 * limit / 0.98 and dt < acoustic
    rng = np.random.default_rng(7)
    perturbed = state.with_(mass=state.mass * (1.0 + 1e-7 * rng.standard_normal(len(radii))))

    def amplitude_after(step, count=150):
        u = perturbed
        for _ in range(count):
            u, e = model.advance(u, step)
            amplitude = float(np.abs(e.density / rho0 - 1.0).max())
            if amplitude > 1e-4:       # grown a thousandfold: stop before it blows up
                break
        return amplitude

    assert amplitude_after(dt) < 0.5e-7
    assert amplitude_after(1.1 * limit) > 1e-4
