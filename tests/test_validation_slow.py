"""Full validation runs of the bundled cases (slow: `python -m pytest -m slow`)."""

import math

import pytest

from fvpm.cases import load_case_config, oscillating_drop, run_case
from test_wall_cases import _benchmark

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def taylor_green_runs(tmp_path_factory):
    """The validation's Taylor–Green study: n = 16, 24, 32 to t = 1 L/U with ALE shifting
    (about 35 minutes on two cores)."""
    return run_case("taylor-green", tmp_path_factory.mktemp("tg"),
                    ["case.resolutions=[16, 24, 32]"])["results"]


def test_taylor_green_full(taylor_green_runs):
    """Issue targets met: the vortex runs to t = 1 L/U without a hole at every resolution,
    the decay-rate error converges at order ≥ 2 (measured 3.08 and 3.24), mass and momentum
    to round-off, and the eq-4 volume follows the geometric one (measured 8.2e-5 at most)."""
    res = taylor_green_runs
    assert res["t_end"] == 1.0
    assert min(res["observed_orders"]) >= 2.0
    for row in res["resolutions"]:
        assert row["free_surface_area_max"] == 0.0 and row["first_hole_time"] is None
        assert row["mass_drift_relative"] < 1e-12
        assert row["momentum_drift_normalised"] < 1e-10
        assert row["volume_mismatch_eq4_max"] < 2e-4


def test_taylor_green_decay_rate_target(taylor_green_runs):
    """Issue target: decay-rate error below 2 % at n = 32 (measured 1.60 % with κ = 1/2 and
    ale = 0.15; 3.38 % with κ = 0 and ale = 0.1, the case's set-up before)."""
    finest = taylor_green_runs["resolutions"][-1]
    assert finest["n"] == 32 and finest["decay_rate_error"] < 0.02


def test_inviscid_taylor_green_keeps_its_energy(tmp_path):
    """Issue target (numerical dissipation): without viscosity the vortex at n = 32 keeps its
    kinetic energy within 1 % to t = 0.1 L/U (measured 0.45 % lost, 3 min on one thread)."""
    out = run_case("taylor-green", tmp_path, ["case.resolutions=[32]", "run.t_end=0.1",
                                              "fluid.viscosity=0.0"])
    row = out["results"]["resolutions"][0]         # λ = −ln(E(t_end)/E(0))/t_end
    assert out["results"]["t_end"] == 0.1 and row["free_surface_area_max"] == 0.0
    assert 1.0 - math.exp(-row["decay_rate"] * 0.1) < 0.01


def test_rotating_ball_full(tmp_path):
    res = run_case("rotating-ball", tmp_path)["results"]
    assert res["kinematic"]["volume_change_relative_max"] < 1e-12
    assert res["kinematic"]["eq4_rate_relative_max"] < 1e-12
    # the default mid-step geometry is a midpoint rule in time: second order (measured 2.00;
    # 1.93–1.99 with the sub-cycle, docs/method.md §8). This bound was 2.5–3.5 while the
    # geometry was recomputed at every stage of SSP-RK3 (third order, "every-stage").
    assert 1.8 < res["volume_mismatch_order_in_dt"] < 2.3


def test_free_drop_full(tmp_path):
    res = run_case("free-drop", tmp_path)["results"]
    assert res["mass_drift_relative"] < 1e-12
    assert res["momentum_drift_normalised"] < 1e-10


# The surface-tension targets that the present scheme misses are strict xfails, each
# with the measured value (closing note of issue 4): they fail loudly once a change meets them.
# Beside each, a test of what is met, with its tolerance set from the same measurement.


@pytest.fixture(scope="module")
def static_drop_runs(tmp_path_factory):
    return run_case("static-drop", tmp_path_factory.mktemp("static"))["results"]["runs"]


@pytest.mark.xfail(strict=True, reason="measured −2.04 % at R/Δx = 8, growing with resolution")
def test_static_drop_laplace_target(static_drop_runs):
    """Issue target: Laplace error below 1 % at the finest resolution, decreasing."""
    corr = sorted((r for r in static_drop_runs if r["correction"] == "paper"),
                  key=lambda r: r["resolution"])
    errors = [abs(r["laplace_error"]) for r in corr]
    assert errors[-1] < 0.01 and errors == sorted(errors, reverse=True)


def test_static_drop_correction_factor(static_drop_runs):
    """With (1 − 1/η²) the Laplace error is a few per cent (measured −0.9 to −2.0 %); without it
    the excess area of the bumpy union surface shows (+18 to +21 %)."""
    for r in static_drop_runs:
        if r["correction"] == "paper":
            assert abs(r["laplace_error"]) < 0.03
        else:
            assert 0.1 < r["laplace_error"] < 0.3
        assert r["mass_drift_relative"] < 1e-12


def test_static_drop_laplace_error_is_the_dilation_stiffness(static_drop_runs):
    """The Laplace error is set by the arrangement the drop relaxes to: Δp/(2γ/R) = c S, S
    the dilation stiffness of the final state (virial of a drop at uniform pressure; exact
    for a uniform pressure). Measured apart by 0.07–0.86 % over R/Δx = 4, 6, 8 with and
    without the factor (S = 1.197, 1.187, 1.184 with it), the residual being the non-uniform
    pressure near the surface and the averaging over the last third of the run."""
    for r in static_drop_runs:
        assert abs(r["laplace_error"] - r["laplace_error_virial"]) < 0.015
        assert 1.1 < r["dilation_stiffness"] < 1.3


@pytest.fixture(scope="module")
def oscillating_drop_runs(tmp_path_factory):
    return run_case("oscillating-drop", tmp_path_factory.mktemp("osc"))["results"]["runs"]


def test_oscillating_drop_period_target(oscillating_drop_runs):
    """Issue target: period within 2 % of Rayleigh's. Met since the case runs at a = 5 m/s
    without a limiter: measured +0.83 % at the case's amplitude U0 = 0.025 m/s (+1.65 % at
    the former 0.05 m/s, whose nonlinear frequency shift is about 1.2 %; +1.86 % from the
    lattice, +2.56 % at a = 2.5 m/s), from a deterministic run."""
    assert abs(oscillating_drop_runs[0]["period_error"]) < 0.02


def test_oscillating_drop_brackets_rayleigh(oscillating_drop_runs):
    """The runs with and without the correction bracket Rayleigh's period (measured +0.83 % and
    −8.32 % at U0 = 0.025 m/s; +1.65 % and −7.53 % at the former 0.05 m/s, whose nonlinear
    shift lengthens both periods by about 1.2 %), each within 10 %."""
    with_c = [r for r in oscillating_drop_runs if r["correction"] == "paper"][0]
    without = [r for r in oscillating_drop_runs if r["correction"] == "none"][0]
    assert 0.0 < with_c["period_error"] < 0.10
    assert -0.10 < without["period_error"] < 0.0


def _drop_decay(out, viscosity, settings=()):
    """(amplitude lost per period, decay time [s], R²/(5ν) [s] or inf) of the oscillating drop
    with the case's defaults, the given viscosity [Pa s] and ``settings`` (KEY=VALUE strings;
    benchmarks/dissipation_scan.py)."""
    config = load_case_config("oscillating-drop",
                              [f"fluid.viscosity={viscosity!r}", *settings])
    r = oscillating_drop.run_one(config, out, config.numerics.surface_tension_correction,
                                 "slow test")["results"]
    nu = viscosity / config.fluid.density
    reference = r["radius_m"] ** 2 / (5.0 * nu) if nu > 0.0 else math.inf
    return r["amplitude_loss_per_period"], r["decay_time_s"], reference


@pytest.fixture(scope="module")
def inviscid_drop_r8(tmp_path_factory):
    """The inviscid oscillating drop at R/Δx = 8 with the case's defaults otherwise (about
    27 minutes on one thread with its relaxation)."""
    config = load_case_config("oscillating-drop", ["fluid.viscosity=0.0", "case.resolution=8"])
    return oscillating_drop.run_one(config, tmp_path_factory.mktemp("osc8"),
                                    config.numerics.surface_tension_correction,
                                    "slow test")["results"]


@pytest.mark.xfail(strict=True, reason="inviscid drop at R/Δx = 8 loses 18.3 % of its amplitude "
                   "per period: the surface energy's corrugation")
def test_inviscid_drop_damping_target(inviscid_drop_r8):
    """Issue target: an inviscid oscillating drop at R/Δx = 8 loses less than 5 % of its
    amplitude per period. Missed at the case's defaults: measured 18.3 % (20.5 % at the
    former amplitude U0 = 0.05 m/s, docs/surface-tension.md)."""
    assert inviscid_drop_r8["amplitude_loss_per_period"] < 0.05


def test_oscillating_drop_period_target_at_r8(inviscid_drop_r8):
    """Issue target: the period within 1 % of Rayleigh's at R/Δx = 8. Met at the case's
    defaults (inviscid): measured +0.20 % (+1.19 % at the former amplitude U0 = 0.05 m/s,
    whose nonlinear frequency shift is about 1.2 %)."""
    assert abs(inviscid_drop_r8["period_error"]) < 0.01


def test_inviscid_drop_damping_at_the_case_resolution(tmp_path):
    """At the case's R/Δx = 5 the inviscid drop loses less than 5 % of its amplitude per
    period: measured 3.6 % (6.3 % at the former amplitude U0 = 0.05 m/s). The loss grows with
    resolution at these settings (the xfail above at R/Δx = 8)."""
    loss, _, _ = _drop_decay(tmp_path, 0.0)
    assert loss < 0.05


def test_inviscid_drop_damping_target_at_kernel_ratio_1_5(tmp_path):
    """Issue target (an inviscid drop loses less than 5 % of its amplitude per period) where
    it is met: at r/Δx = 1.5 with the consistent pressure force. Measured at the case's
    R/Δx = 5: no decay the fit can resolve (loss 0; 0.93 % at the former amplitude
    U0 = 0.05 m/s); at R/Δx = 8, the target's resolution, 3.8 % with the period +0.83 %
    (a 60-minute run with its relaxation, docs/surface-tension.md)."""
    loss, _, _ = _drop_decay(tmp_path, 0.0, ["case.kernel_ratio=1.5",
                                             "numerics.consistent_pressure=always"])
    assert loss < 0.05


def test_oscillating_drop_targets_at_r8_with_kernel_ratio_1_5(tmp_path):
    """Issue targets at their resolution R/Δx = 8, inviscid: less than 5 % of the amplitude
    lost per period and the period within 1 % of Rayleigh's. Met at r/Δx = 1.5 with the
    consistent pressure force: measured 3.8 % and +0.83 % (an hour on one thread with its
    relaxation; at the defaults 18.3 % and +0.20 %, the two tests of inviscid_drop_r8
    above)."""
    config = load_case_config("oscillating-drop", ["fluid.viscosity=0.0", "case.resolution=8",
                                                   "case.kernel_ratio=1.5",
                                                   "numerics.consistent_pressure=always"])
    r = oscillating_drop.run_one(config, tmp_path, config.numerics.surface_tension_correction,
                                 "slow test")["results"]
    assert r["amplitude_loss_per_period"] < 0.05
    assert abs(r["period_error"]) < 0.01


def test_viscous_drop_decay_target_at_the_case_resolution(tmp_path):
    """Issue target: with the viscosity that makes R²/(5ν) three Rayleigh periods, the fitted
    decay time within 15 % of R²/(5ν). Met at the case's R/Δx = 5: μ = 8.5 mPa s, measured
    31.76 ms against 29.39 ms (+8.0 %; −5.0 % at the former amplitude U0 = 0.05 m/s, where
    the scheme's own damping is larger); missed at R/Δx = 8 with the defaults (−20.8 %:
    `python benchmarks/dissipation_scan.py --resolution 8 --schemes ausm+up/none/2
    --viscous`, about 50 minutes for its two runs), met there with r/Δx = 1.5 and the
    consistent pressure force (+0.1 %, docs/surface-tension.md)."""
    config = load_case_config("oscillating-drop")
    radius, period = oscillating_drop.rayleigh_period(oscillating_drop.initial_state(config)[0],
                                                      config.fluid)
    nu = radius ** 2 / (5.0 * 3.0 * period)
    _, tau, reference = _drop_decay(tmp_path, nu * config.fluid.density)
    assert abs(tau / reference - 1.0) < 0.15


@pytest.fixture(scope="module")
def cube_drop_coarse(tmp_path_factory):
    return run_case("cube-drop-coarse", tmp_path_factory.mktemp("cube"))["results"]


@pytest.mark.xfail(strict=True, reason="union-volume radius 1.894 mm (+9.5 %), Δp −6.25 %")
def test_cube_drop_coarse_targets(cube_drop_coarse):
    """Issue targets (coarse): radius within 2 % of 1.73 mm, Δp within 5 % of 2γ/R."""
    assert abs(cube_drop_coarse["final_radius_error"]) < 0.02
    assert abs(cube_drop_coarse["pressure_jump_error"]) < 0.05


def test_cube_drop_coarse_becomes_a_sphere(cube_drop_coarse):
    """Sphericity rises from 0.79 to above 0.9 (measured 0.970; 0.945 before the time step
    kept the pressure diffusion stable) and Δp is within 10 % of Young–Laplace (measured
    −6.25 %); mass and momentum are conserved to round-off."""
    assert cube_drop_coarse["sphericity_initial"] < 0.8
    assert cube_drop_coarse["sphericity"] > 0.9
    assert abs(cube_drop_coarse["pressure_jump_error"]) < 0.10
    assert cube_drop_coarse["mass_drift_relative"] < 1e-12
    assert cube_drop_coarse["momentum_drift_normalised"] < 1e-10


# --------------------------------------------------------------------------- walls
# Targets of the walls issue. Met: the surge front, the hydrostatic pressure to 1 %; missed
# (strict xfails with the measured value, beside a test of what is met): the contact angles.


@pytest.fixture(scope="module")
def hydrostatic_run(tmp_path_factory):
    return run_case("hydrostatic", tmp_path_factory.mktemp("hydrostatic"))["results"]


@pytest.fixture(scope="module")
def hydrostatic_plain_run(tmp_path_factory):
    return run_case("hydrostatic", tmp_path_factory.mktemp("hydrostatic_plain"),
                    ["numerics.consistent_pressure='off'"])["results"]


def test_hydrostatic_pressure_target(hydrostatic_run):
    # measured 0.80 % at the default 8 layers with the consistent pressure force (the same
    # against the Tait column, 0.83 %: what remains is an offset of the whole column, the
    # free-surface layer's, not the walls')
    assert hydrostatic_run["pressure_error_max"] < 0.01


def test_hydrostatic_pressure_and_rest(hydrostatic_run):
    # residual speed measured 0.11 % of √(g z_s) (Rusanov)
    assert hydrostatic_run["froude_residual"] < 0.005
    assert hydrostatic_run["mass_drift_relative"] < 1e-12
    assert hydrostatic_run["momentum_drift_normalised"] < 1e-10


def test_hydrostatic_without_the_consistent_pressure_misses_the_target(hydrostatic_plain_run):
    # the plain flux balance: measured 1.49 % (1.02 % against the Tait column), the lowest two
    # layers off by O(ρ g Δx) where M_i + H_i is furthest from V_i I (docs/method.md §8)
    assert hydrostatic_plain_run["pressure_error_max"] > 0.012
    assert hydrostatic_plain_run["momentum_drift_normalised"] < 1e-10


@pytest.fixture(scope="module")
def sessile_runs(tmp_path_factory):
    return run_case("sessile-drop", tmp_path_factory.mktemp("sessile"))["results"]["runs"]


@pytest.mark.xfail(strict=True, reason="measured at R/Δx = 6 (macroscopic cap): 40° → 44.2° "
                   "(height +7.2 %, base radius −3.9 %), 140° → 150.3° (base radius −23.7 %)")
def test_sessile_contact_angle_target(sessile_runs):
    for r in sessile_runs:
        assert abs(r["contact_angle_error_deg"]) < 2.0
        assert abs(r["height_error"]) < 0.02 and abs(r["base_radius_error"]) < 0.02


def test_sessile_contact_angles_ordered_and_near(sessile_runs):
    # what is met: the wetting energy alone orders and places the angles (measured errors
    # +4.2°, −0.3°, +10.3°), 90° within the targets (height −0.24 %, base radius +0.24 %),
    # and the mass and momentum are conserved
    measured = [r["measured_contact_angle_deg"] for r in sessile_runs]
    assert measured == sorted(measured)
    for r in sessile_runs:
        assert abs(r["contact_angle_error_deg"]) < 12.0
        assert r["mass_drift_relative"] < 1e-12
        assert r["momentum_drift_normalised"] < 1e-10
        if r["contact_angle_deg"] == 90:
            assert abs(r["contact_angle_error_deg"]) < 2.0
            assert abs(r["height_error"]) < 0.02 and abs(r["base_radius_error"]) < 0.02
        if r["contact_angle_deg"] == 140:
            # the bias at 140° is Young's balance of the discrete energy, c k cos θ_Y = cos θ
            # (docs/walls.md): measured 150.33° against θ_Y = 150.44° (c k = 0.881)
            assert abs(r["measured_contact_angle_deg"] - r["young_angle_deg"]) < 1.0
        # the drops are at rest in balance with their discrete energy (the virial of the
        # spreading and stretching modes, fvpm.surface_tension.balance_angle): measured
        # θ_b = 39.60° and 89.85°; 141.87° at 140°, that drop still moving (3.8 mm/s). A
        # condition of rest, not of the angle: 40° drops resting at 41–51° from other starts
        # all have θ_b = 37.9–39.8° (docs/walls.md, the hysteresis paragraph)
        tol = 3.0 if r["contact_angle_deg"] == 140 else 1.0
        assert abs(r["balance_angle_deg"] - r["contact_angle_deg"]) < tol


def test_sessile_40_degrees_with_the_ale_shift_meets_the_targets(tmp_path):
    """With the ALE shift (numerics.ale = 0.1, not the case's default) the 40° drop from the
    hemisphere does not keep its rough, metastable arrangement and meets the issue's targets
    at R/Δx = 6: measured 41.09° (height +1.9 %, base radius −1.1 %, k = 1.022 against 1.056
    without the shift), in balance with its energy (θ_b = 39.96°). docs/walls.md."""
    r = run_case("sessile-drop", tmp_path, ["case.contact_angles=[40]",
                                            "numerics.ale=0.1"])["results"]["runs"][0]
    assert abs(r["contact_angle_error_deg"]) < 2.0
    assert abs(r["height_error"]) < 0.02 and abs(r["base_radius_error"]) < 0.02
    assert abs(r["balance_angle_deg"] - 40.0) < 1.0
    assert r["mass_drift_relative"] < 1e-12 and r["momentum_drift_normalised"] < 1e-10


def _sessile_rest_angle(folder, angle, start, *settings):
    """Rest angle [deg] of one sessile-drop run at the wall angle from a start: the cap of
    that angle, or "hemisphere" (the starts of benchmarks/contact_angle_hysteresis.py)."""
    shape = _benchmark("contact_angle_hysteresis")._start_overrides(str(start))
    r = run_case("sessile-drop", folder, [f"case.contact_angles=[{angle}]", *shape,
                                          *settings])["results"]["runs"][0]
    assert r["mass_drift_relative"] < 1e-12 and r["momentum_drift_normalised"] < 1e-10
    return r["measured_contact_angle_deg"]


@pytest.mark.xfail(strict=True, reason="measured with the flat-face energy at R/Δx = 8: "
                   "42.67° from a 20° cap, 49.69° from the hemisphere (7.0° apart; 9.4° at "
                   "R/Δx = 6, 5.8° at 12): contact-angle hysteresis, docs/walls.md")
def test_sessile_40_degrees_rest_angle_does_not_depend_on_the_start(tmp_path):
    """An ideal wall has one rest angle whatever the drop's history: the 40° drop receding
    from a flatter cap and advancing from the hemisphere must rest at the same angle (2°,
    the issue's tolerance on the angle)."""
    settings = ("numerics.wetting_correction=flat-face", "case.resolution=8")
    low = _sessile_rest_angle(tmp_path / "cap20", 40, 20, *settings)
    high = _sessile_rest_angle(tmp_path / "hemisphere", 40, "hemisphere", *settings)
    assert abs(high - low) < 2.0


def test_sessile_140_degrees_rest_angle_from_both_sides(tmp_path):
    """What is met at 140°: with the flat-face energy the drop advancing from a 155° cap and
    receding from a 120° cap rests at one angle, within 2° of the input (measured 138.41° and
    138.69° at R/Δx = 6, and 138.59° from the hemisphere; benchmarks/README.md)."""
    angles = [_sessile_rest_angle(tmp_path / f"cap{a}", 140, a,
                                  "numerics.wetting_correction=flat-face") for a in (120, 155)]
    # measured 0.28° apart (the runs are deterministic); 1°, half the tolerance
    assert abs(angles[0] - angles[1]) < 1.0
    assert all(abs(a - 140.0) < 2.0 for a in angles)


def test_dam_break_front(tmp_path):
    # measured 2.6 % (272 particles)
    res = run_case("dam-break", tmp_path)["results"]
    assert res["front_error_max"] < 0.10
    assert res["mass_drift_relative"] < 1e-12 and res["momentum_drift_normalised"] < 1e-10


@pytest.mark.parametrize("case", ["drop-impact-hydrophobic", "drop-impact-hydrophilic"])
def test_drop_impacts(tmp_path, case):
    # measured final angles 129.4° (140°) and 48.0° (40°) at R/Δx = 4 (macroscopic cap; 136.9°
    # and 55.5° from the volume and the wetted area): reported, no target in the issue beyond
    # the pictures; the drop has come to rest (mean speed 3.9e-4 and 8.1e-4 m/s)
    res = run_case(case, tmp_path)["results"]
    assert res["impact_time_s"] is not None and res["mean_speed_m_s"] < 0.01
    assert (tmp_path / "impact_early.png").exists() and (tmp_path / "impact_final.png").exists()
    assert res["mass_drift_relative"] < 1e-12 and res["momentum_drift_normalised"] < 1e-10
