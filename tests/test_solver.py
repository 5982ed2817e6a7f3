"""The weakly compressible FVPM solver: conservation, geometric conservation, cases, CLI.

Each case is run through the same function as `fvpm run` (fvpm.cases.run_case), shortened
with --set overrides so that the fast suite stays fast.
"""

import csv
import json

import numpy as np
import pytest

from fvpm.cases import load_case_config, run_case
from fvpm.cases.rotating_ball import eq4_rate
from fvpm.cli import main
from fvpm.config import ConfigError, build_config
from fvpm.geometry import compute_geometry
from fvpm.output.run_output import DIAGNOSTICS_COLUMNS
from fvpm.particles import cubic_lattice
from fvpm.solver import Model, fluid_state, simulate
from fvpm.solver.rhs import LIMITER_NONE, _muscl

# Targets of the flow-solver issue (mass drift, momentum drift normalised by M·|u|max).
# Measured: mass ≤ 7e-15, momentum ≤ 2e-15 in every case below.
MASS_DRIFT_MAX = 1e-12
MOMENTUM_DRIFT_MAX = 1e-10


def test_eq4_is_the_time_derivative_of_the_geometric_volume():
    """docs/method.md §3 item 5 (geometric conservation): with eq 6, eq 4 equals dV_i/dt of the exact
    volume of eq 12, along any motion. Central differences of V_i(x + s ẋ), Richardson
    extrapolated; measured agreement 3e-11 relative to max|V̇| (the difference error)."""
    rng = np.random.default_rng(4)
    centres, radii = cubic_lattice(4, 1.0, 1.1, jitter=0.2, seed=4)
    velocity = rng.normal(size=centres.shape)
    rate = eq4_rate(compute_geometry(centres, radii), velocity)

    def central(h):
        vp = compute_geometry(centres + h * velocity, radii).volume
        vm = compute_geometry(centres - h * velocity, radii).volume
        return (vp - vm) / (2 * h)

    h = 1e-4
    fd = (4 * central(h / 2) - central(h)) / 3
    assert np.abs(fd - rate).max() < 1e-8 * np.abs(rate).max()


def test_free_drop_momentum_gain_is_m_g_t(tmp_path):
    out = run_case("free-drop", tmp_path, ["run.t_end=6e-4", "run.output_interval=2e-4"])
    res, ref = out["results"], out["references"]
    assert res["mass_drift_relative"] < MASS_DRIFT_MAX
    assert res["momentum_drift_normalised"] < MOMENTUM_DRIFT_MAX
    assert np.allclose(res["momentum_final"], ref["momentum_final"], rtol=1e-12, atol=1e-30)
    # output files a person can open
    with open(tmp_path / "diagnostics.csv") as fh:
        header = next(csv.reader(fh))
    assert tuple(header[:len(DIAGNOSTICS_COLUMNS)]) == DIAGNOSTICS_COLUMNS
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["case"] == "free-drop"
    assert summary["inputs"]["run"]["t_end"] == 6e-4
    assert (tmp_path / "particles.pvd").exists()
    assert len(list((tmp_path / "snapshots").glob("*.vtp"))) >= 2


def test_energy_columns_of_a_ball_in_free_fall():
    """diagnostics.csv's energy budget on a motion that conserves it exactly: a lone ball
    (no neighbour, so no flux and no pressure force; no surface tension) thrown under gravity.
    SSP-RK3 integrates its quadratic path exactly, so kinetic + potential is constant to
    round-off, and the elastic energy of its compressed state (ρ = 1.01 ρ0) stays a²δ²/2-like
    and constant. A sign error in the potential energy would change the sum by M g Δz."""
    cfg = build_config("test", {}, {}, base={
        "fluid": {"gravity": [0.0, 0.0, -9.81], "sound_speed": 5.0, "viscosity": 0.0},
        "run": {"t_end": 2e-2, "output_interval": 5e-3}})
    pos = np.zeros((1, 3))
    state = fluid_state(pos, np.full(1, 1e-3), 1010.0, np.array([[0.1, 0.0, 0.2]]))
    model = Model(cfg)
    _, _, rows = simulate(model, model.prepare(state))
    e = np.array([r["mechanical_energy"] for r in rows])
    ke = np.array([r["kinetic_energy"] for r in rows])
    assert len(rows) == 5 and np.ptp(ke) > 0.1 * ke[0]       # it falls and slows
    for r in rows:
        assert r["mechanical_energy"] == (r["kinetic_energy"] + r["surface_energy"]
                                          + r["elastic_energy"] + r["potential_energy"])
    assert rows[0]["surface_energy"] == 0.0
    assert rows[0]["elastic_energy"] == pytest.approx(
        state.mass[0] * 25.0 / 7.0 * (1.01 ** 6 / 6 - 1 / 6 + 1 / 1.01 - 1), rel=1e-12)
    # measured max |E(t) − E(0)| / KE(0): 1.8e-14 (round-off over 221 steps)
    assert np.abs(e - e[0]).max() < 1e-12 * ke[0]


@pytest.mark.parametrize("update, substeps, order", [("mid-step", 1, 2.0), ("mid-step", 2, 2.0),
                                                     ("every-stage", 1, 3.0)])
def test_rotating_ball_volumes(tmp_path, update, substeps, order):
    """Rigid rotation keeps every V_i to round-off (spherical kernels have no directionality);
    in the fluid run the eq-4 volumes follow the geometric ones to the time error: of the
    midpoint rule with the mid-step geometry (also over the two steps of the sub-cycle), of
    SSP-RK3 with the geometry at every stage. Measured: 1e-14 (volumes), 2e-15 (eq-4 rate),
    order 2.00 (mid-step), 1.93 (sub-cycle of 2) and 2.9 (every stage) in Δt."""
    out = run_case("rotating-ball", tmp_path, ["run.t_end=1.5e-3", "case.kinematic_samples=5",
                                               f"numerics.geometry_update='{update}'",
                                               f"numerics.substeps={substeps}"])
    res = out["results"]
    assert out["references"]["volume_mismatch_order_in_dt"] == order
    assert res["kinematic"]["volume_change_relative_max"] < 1e-12
    assert res["kinematic"]["eq4_rate_relative_max"] < 1e-12
    assert res["mass_drift_relative"] < MASS_DRIFT_MAX
    assert res["momentum_drift_normalised"] < MOMENTUM_DRIFT_MAX
    assert order - 0.5 < res["volume_mismatch_order_in_dt"] < order + 0.5
    assert (tmp_path / "half_dt" / "diagnostics.csv").exists()


def test_taylor_green_coarse_conserves_and_converges(tmp_path):
    """Coarse version of the Taylor–Green study (the case's ALE set-up): conservation to
    round-off, and the error of the energy decay rate falls with resolution (measured order
    2.5 between n = 8 and 12 at t_end = 0.02; the validation runs 16/24/32 to t = 1)."""
    out = run_case("taylor-green", tmp_path,
                   ["case.resolutions=[8, 12]", "run.t_end=0.02", "run.output_interval=0.01"])
    table = out["results"]["resolutions"]
    for row in table:
        assert row["mass_drift_relative"] < MASS_DRIFT_MAX
        assert row["momentum_drift_normalised"] < MOMENTUM_DRIFT_MAX
    assert table[1]["decay_rate_error"] < table[0]["decay_rate_error"]
    assert out["results"]["observed_orders"][0] > 1.5
    assert (tmp_path / "energy_decay.png").exists()


def test_cli_run_writes_outputs(tmp_path, capsys):
    code = main(["run", "free-drop", "--out", str(tmp_path), "--set", "run.t_end=2e-4",
                 "--set", "numerics.order=1"])
    assert code == 0
    assert "mass_drift_relative" in capsys.readouterr().out
    assert json.loads((tmp_path / "summary.json").read_text())["inputs"]["numerics"]["order"] == 1


@pytest.mark.parametrize("overrides, match", [
    (["fluid.viscosity=-1"], r"fluid\.viscosity = -1\.0: must be >= 0"),
    (["numerics.flux='roe'"], r"numerics\.flux.*one of"),
    (["fluid.viscosty=1"], r"unknown key 'fluid\.viscosty'"),
    (["nokey"], r"expected key=value"),
    (["case.ball_radius=0"], r"case\.ball_radius = 0\.0: must be > 0"),
    (["numerics.kappa=0.5"], r"numerics\.kappa = 0\.5: must be 0 with numerics\.limiter = "
                             r"'van-albada'"),
    (["numerics.kappa=1", "numerics.limiter='none'"], r"numerics\.kappa = 1\.0: must be in "
                                                      r"\[-1, 1\)"),
    (["numerics.substeps=2", "numerics.geometry_update='every-stage'"],
     r"numerics\.substeps = 2: must be 1 with numerics\.geometry_update = 'every-stage'"),
    (["numerics.substeps=0"], r"numerics\.substeps = 0: must be in \[1, 4\]"),
    (["numerics.substeps=2", "numerics.ale=0.1"],
     r"numerics\.substeps = 2: must be 1 with numerics\.ale = 0\.1"),
])
def test_bad_inputs_name_the_key(overrides, match):
    with pytest.raises(ConfigError, match=match):
        load_case_config("rotating-ball", overrides)


@pytest.mark.parametrize("kappa", [-1.0, 0.0, 1.0 / 3.0, 0.5])
def test_kappa_reconstruction_closed_forms(kappa):
    """The unlimited κ-scheme on one edge of a 1-D quadratic φ = a + b x + c x²/2 (i at 0,
    j at d) with exact gradients: both sides give a + b d/2 + κ c d²/4 (no jump; κ = 1/2 is the
    parabola's midpoint value), a linear field its midpoint value for every κ, and an error ε
    in ∇φ_i·d moves φ_L by (1 − κ) ε/2 (module docstring of fvpm.solver.rhs)."""
    a, b, c, d = 0.7, -1.3, 2.9, 0.25
    grad = np.zeros((2, 4, 3))
    grad[0, 2, 0], grad[1, 2, 0] = b, b + c * d
    phi_j = a + b * d + 0.5 * c * d * d
    left, right = _muscl(a, phi_j, grad, 0, 1, 2, d, 0.0, 0.0, LIMITER_NONE, kappa)
    expected = a + 0.5 * b * d + 0.25 * kappa * c * d * d
    # exact to rounding: measured at most 1.1e-16 over the four κ (the values are O(1))
    assert abs(left - expected) < 1e-15 and abs(right - expected) < 1e-15
    grad[1, 2, 0] = b
    left, right = _muscl(a, a + b * d, grad, 0, 1, 2, d, 0.0, 0.0, LIMITER_NONE, kappa)
    assert abs(left - (a + 0.5 * b * d)) < 1e-15 and abs(right - (a + 0.5 * b * d)) < 1e-15
    eps = 1e-3
    grad[0, 2, 0] = b + eps / d
    shifted, _ = _muscl(a, a + b * d, grad, 0, 1, 2, d, 0.0, 0.0, LIMITER_NONE, kappa)
    assert abs((shifted - left) - 0.5 * (1.0 - kappa) * eps) < 1e-15


def test_kappa_scheme_conserves(tmp_path):
    """κ = 1/3 changes only the interface states: mass and momentum still to round-off."""
    out = run_case("free-drop", tmp_path, ["run.t_end=6e-4", "numerics.limiter='none'",
                                           "numerics.kappa=0.3333333333333333"])
    res = out["results"]
    assert res["mass_drift_relative"] < MASS_DRIFT_MAX
    assert res["momentum_drift_normalised"] < MOMENTUM_DRIFT_MAX


def test_bad_toml_file_names_the_file(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text('[case]\nname = "free-drop"\n[run]\nt_end = "soon"\n')
    with pytest.raises(ConfigError, match=rf"{path}: run\.t_end = 'soon': must be a number"):
        load_case_config(str(path))
    assert main(["run", str(path)]) == 2


def test_failed_run_is_recorded(tmp_path, monkeypatch):
    """A run whose state stops being finite raises, and leaves summary.json with status
    'failed' and the error (the diagnostics written so far stay on disk)."""
    from fvpm.solver.integrator import Model

    original = Model.advance

    def bad_step(self, state, dt):
        new, ev = original(self, state, dt)
        return new.with_(momentum=np.full_like(new.momentum, np.nan)), ev

    monkeypatch.setattr(Model, "advance", bad_step)
    with pytest.raises(FloatingPointError, match="not finite"):
        run_case("free-drop", tmp_path, ["run.t_end=1e-3", "numerics.order=1"])
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "failed"
    assert "not finite" in summary["error"]["message"]
    assert len((tmp_path / "diagnostics.csv").read_text().splitlines()) == 2  # header + t = 0


def test_ale_correction_keeps_conservation(tmp_path):
    """With the particle-shifting velocity (ẋ ≠ C, mass crosses the interfaces) the scheme
    still conserves mass and momentum to round-off (eq 3–6 hold for any ẋ), and the eq-4
    volumes still follow the geometric ones to the time error: measured max mismatch 1.1e-3
    at cfl 0.3 and 1.1e-4 at cfl 0.15 (the largest is one surface particle that changes
    neighbours, where V_i is only piecewise smooth in time)."""
    mismatch = []
    for cfl in (0.3, 0.15):
        out = run_case("free-drop", tmp_path / str(cfl),
                       ["run.t_end=6e-4", "numerics.ale=0.05", "fluid.gravity=[0.0, 0.0, 0.0]",
                        "run.output_interval=2e-4", f"numerics.cfl={cfl}"])
        res = out["results"]
        assert res["mass_drift_relative"] < MASS_DRIFT_MAX
        rows = out["rows"]
        mom = np.array([[r[f"momentum_{k}"] for k in "xyz"] for r in rows])
        speed = max(r["max_speed"] for r in rows)
        assert speed > 0.0                        # the shifting did move mass around
        assert np.abs(mom).max() < MOMENTUM_DRIFT_MAX * rows[0]["mass"] * speed
        mismatch.append(res["volume_mismatch_eq4_max"])
    assert mismatch[0] < 3e-3 and mismatch[1] < 3e-4
    assert mismatch[1] < 0.5 * mismatch[0]        # at least first order in Δt (measured 10×)


def test_surface_tension_force_conserves_momentum(tmp_path):
    """The pairwise surface-tension force of eq 29 (with its correction factor) is internal:
    momentum still grows exactly as M g t; measured drift 2e-15 (normalised)."""
    out = run_case("free-drop", tmp_path, ["run.t_end=4e-4", "fluid.surface_tension=0.072",
                                            "run.output_interval=2e-4"])
    res, ref = out["results"], out["references"]
    assert res["mass_drift_relative"] < MASS_DRIFT_MAX
    assert res["momentum_drift_normalised"] < MOMENTUM_DRIFT_MAX
    assert max(r["max_speed"] for r in out["rows"]) > abs(ref["centre_of_mass_velocity"][2])


def test_sub_cycle_takes_m_stable_steps_and_conserves(tmp_path):
    """numerics.substeps = m: the step of the run is m times the stable step of one
    Runge–Kutta step (exactly: the same limit, scaled) unless the particles would move more
    than GEOMETRY_CHANGE_MAX of their size over it, and the m steps on one geometry keep
    mass exact and momentum growing as M g t (measured: mass 1.3e-15, momentum 3e-17); the
    diagnostics rows land on the output times as before."""
    from fvpm.constants import GEOMETRY_CHANGE_MAX
    from fvpm.solver import Model, fluid_state
    centres, radii = cubic_lattice(5, 2.5e-4, 1.2, jitter=0.05, seed=2)
    state = fluid_state(centres, radii, 1000.0, np.zeros_like(centres))
    steps = {}
    for m in (1, 3):
        config = load_case_config("free-drop", [f"numerics.substeps={m}",
                                                "fluid.surface_tension=0.072"])
        model = Model(config, reference_spacing=2.5e-4)
        steps[m] = model.time_step(state, model.evaluate(state))
    assert steps[3] == 3.0 * steps[1]
    # a block moving at a quarter of the sound speed: 3 steps at CFL 0.3 would carry it 0.18 of
    # its size h = V^(1/3) from where it was; the step is cut so that it moves
    # GEOMETRY_CHANGE_MAX of it. At the sound speed that cut would be shorter than one stable
    # step, which is then taken (as 3 Runge–Kutta steps).
    a = config.fluid.sound_speed
    for speed, expected in ((0.25 * a, None), (a, "one step")):
        moving = fluid_state(centres, radii, 1000.0,
                             np.tile([speed, 0.0, 0.0], (len(radii), 1)))
        ev = model.evaluate(moving)
        h = np.cbrt(ev.volume).min()
        want = (GEOMETRY_CHANGE_MAX * h / speed if expected is None
                else config.numerics.cfl * h / (a + speed))
        assert model.time_step(moving, ev) == pytest.approx(want, rel=1e-12)
    out = run_case("free-drop", tmp_path, ["run.t_end=6e-4", "fluid.surface_tension=0.072",
                                            "run.output_interval=2e-4", "numerics.substeps=3"])
    res, ref = out["results"], out["references"]
    assert res["mass_drift_relative"] < MASS_DRIFT_MAX
    assert res["momentum_drift_normalised"] < MOMENTUM_DRIFT_MAX
    scale = np.abs(ref["momentum_final"]).max()   # the surface tension leaves x, y at 1e-23
    assert np.allclose(res["momentum_final"], ref["momentum_final"], rtol=0, atol=1e-12 * scale)
    assert [r["t"] for r in out["rows"]] == pytest.approx([0.0, 2e-4, 4e-4, 6e-4], abs=1e-15)


def test_surface_tension_needs_a_reference_spacing():
    from fvpm.solver import Model
    with pytest.raises(ValueError, match="reference_spacing"):
        Model(load_case_config("free-drop", ["fluid.surface_tension=0.072"]))


def test_solver_pair_data_matches_the_public_geometry():
    """The solver's geometry (in its own order, pairs numbered from the neighbour rows) holds
    the same pairs and vectors as compute_geometry (caller order, pairs sorted), and its CSR
    lists every pair exactly twice, once with +1 at its first particle and once with −1 at
    its second. The two differ only in the order of each sphere's neighbours (compute_geometry
    sorts spatially first): measured ≤ 4.5e-16 on vectors of size ~1, hence 1e-14."""
    from fvpm.domain import Domain
    from fvpm.geometry import geometry_in_order

    centres, radii = cubic_lattice(4, 1.0, 1.2, jitter=0.1, seed=3)
    g = geometry_in_order(centres, radii, Domain.open())
    ref = compute_geometry(centres, radii)
    pd = g.pair_data
    assert np.array_equal(g.pairs, ref.pairs)       # both sorted: the same order
    for name in ("gamma_ij", "gamma_ji", "delta", "disp", "area", "surface_gradient"):
        assert np.abs(getattr(pd, name) - getattr(ref.pair_data, name)).max() < 1e-14, name
    assert np.array_equal(pd.disp, centres[pd.second] - centres[pd.first])
    counts = np.zeros(len(pd.first), int)
    for k in range(len(radii)):
        for s in range(pd.start[k], pd.start[k + 1]):
            p = pd.pair[s]
            counts[p] += 1
            assert (pd.first[p] if pd.sign[s] > 0 else pd.second[p]) == k
    assert np.all(counts == 2)


def test_volume_rate_kernel_is_eq4():
    """The compiled eq-4 rate of the mid-step scheme equals the plain-numpy eq4_rate (whose
    agreement with finite differences of the exact volume is tested above) to round-off
    (measured 3e-16 of max|V̇|), and its pair terms cancel in the sum (measured 7e-16:
    the sum of the ẋ·B terms in another order)."""
    from fvpm.solver.rhs import volume_rate

    rng = np.random.default_rng(5)
    centres, radii = cubic_lattice(4, 1.0, 1.1, jitter=0.2, seed=4)
    velocity = rng.normal(size=centres.shape)
    g = compute_geometry(centres, radii)
    rate = volume_rate(g.pair_data, velocity, g.boundary)
    ref = eq4_rate(g, velocity)
    assert np.abs(rate - ref).max() < 1e-13 * np.abs(ref).max()
    total = np.einsum("ij,ij->", velocity, g.boundary)
    assert abs(rate.sum() - total) < 1e-13 * np.abs(ref).max()


def test_renormalised_gradients_are_exact_for_linear_fields():
    """∇φ_i = M_i⁻¹ ½ Σ_j (φ_j − φ_i) Δ_ij with M_i = ½ Σ_j Δ_ij ⊗ (x_j − x_i) is exact for
    linear fields at every particle, surface ones included, whatever the packing (the sum is
    M_i times the gradient, term by term): measured 8.9e-16 relative. Where M_i is singular
    (two balls: M_i = ½ Δ ⊗ d has rank 1) the plain FVPM gradient b_i/V_i is taken."""
    from fvpm.solver.rhs import gradients, renormalisation

    centres, radii = cubic_lattice(5, 1.0, 1.2, jitter=0.15, seed=6)
    g = compute_geometry(centres, radii)
    slopes = np.array([[0.3, -1.2, 2.0], [1.5, 0.25, -0.7]])
    fields = np.ascontiguousarray(centres @ slopes.T + np.array([4.0, -2.0]))
    renorm = renormalisation(g.pair_data, len(radii))
    grad = gradients(fields, g.pair_data, g.volume, renorm)
    err = np.abs(grad - slopes[None, :, :]).max() / np.abs(slopes).max()
    assert err < 1e-13
    # the renormalisation of one geometry serves any field on it (the stages of a step)
    twice = gradients(2.0 * fields, g.pair_data, g.volume, renorm)
    assert np.array_equal(twice, 2.0 * grad)

    pair = np.array([[0.0, 0.0, 0.0], [1.0, 0.5, 0.0]])
    g2 = compute_geometry(pair, np.array([1.0, 1.0]))
    phi = np.array([[1.0], [3.0]])
    ren2 = renormalisation(g2.pair_data, 2)
    assert np.all(ren2.inverse_norm == 0.0)      # det M_i = 0: no inverse
    plain = gradients(phi, g2.pair_data, g2.volume, ren2)
    delta = g2.pair_data.delta[0]
    b = 0.5 * (phi[1, 0] - phi[0, 0]) * delta       # the same for both particles
    assert np.allclose(plain[:, 0, :], b[None, :] / g2.volume[:, None], rtol=1e-15, atol=0)


#: A contact-line particle (row 0) and its 8 neighbours, in units of Δx (r = 1.2 Δx, the floor
#: z = 0): a 40° sessile drop at R/Δx = 6 (flat-face wetting energy, ALE 0.1) at t = 0.2434 s,
#: the step before its viscous stress blew the run up (docs/method.md §8).
PRESSED_CONTACT_LINE = np.array([
    [0.000000, 0.000000, 0.012104],
    [-1.023539, -1.408891, 1.18954],
    [-1.737033, -0.380051, 1.20576],
    [-0.366631, -0.824823, 0.59739],
    [0.052010, -1.885265, 0.66844],
    [0.684400, -1.183638, 1.82e-07],
    [-0.908159, -0.000858, 0.601015],
    [-1.790276, 0.806251, 0.695483],
    [-0.791569, 1.075584, 2.16e-08],
])


def test_ill_conditioned_renormalisation_falls_back_to_the_plain_gradient():
    """The pressed contact-line particle has det M_i = 4.5e-5 V_i³, far above the former
    threshold (1e-6 V_i³), yet singular values 0.75, 0.60 and 1.0e-4 times V_i: its
    amplification V_i‖M_i⁻¹‖_F is 1.0e4 (measured) against GRADIENT_AMPLIFICATION_MAX = 20.
    On a field that is not linear its renormalised gradient is 165 times the plain one
    (measured on this seed); it must take the plain gradient b_i/V_i, to round-off."""
    from fvpm.constants import GRADIENT_AMPLIFICATION_MAX
    from fvpm.solver.rhs import gradients, renormalisation

    centres = PRESSED_CONTACT_LINE
    radii = np.full(len(centres), 1.2)
    floor = (np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]))
    g = compute_geometry(centres, radii, walls=floor)
    pd = g.pair_data
    renorm = renormalisation(pd, len(radii))
    amplification = g.volume[0] * renorm.inverse_norm[0]
    assert 5e3 < amplification and amplification > GRADIENT_AMPLIFICATION_MAX
    phi = np.random.default_rng(3).normal(size=(len(radii), 1))
    grad = gradients(phi, pd, g.volume, renorm)
    b = np.zeros(3)
    for p in range(len(pd.first)):
        a, c = pd.first[p], pd.second[p]
        if 0 in (a, c):
            b += 0.5 * (phi[c, 0] - phi[a, 0]) * pd.delta[p]
    assert np.allclose(grad[0, 0], b / g.volume[0], rtol=1e-14, atol=0)
    renormalised = renorm.inverse[0] @ b
    assert np.linalg.norm(renormalised) > 100.0 * np.linalg.norm(b / g.volume[0])
