"""Full validation runs of the bundled cases (slow: `python -m pytest -m slow`)."""

import pytest

from fvpm.cases import run_case

pytestmark = pytest.mark.slow


def test_taylor_green_full(tmp_path):
    """Second-order scheme: the error of the energy decay rate converges at order ≥ 1.5."""
    out = run_case("taylor-green", tmp_path)
    assert min(out["results"]["observed_orders"]) >= 1.5
    for row in out["results"]["resolutions"]:
        assert row["mass_drift_relative"] < 1e-12
        assert row["momentum_drift_normalised"] < 1e-10


def test_rotating_ball_full(tmp_path):
    res = run_case("rotating-ball", tmp_path)["results"]
    assert res["kinematic"]["volume_change_relative_max"] < 1e-12
    assert res["kinematic"]["eq4_rate_relative_max"] < 1e-12
    assert 2.5 < res["volume_mismatch_order_in_dt"] < 3.5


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
    corr = sorted((r for r in static_drop_runs if r["correction"]),
                  key=lambda r: r["resolution"])
    errors = [abs(r["laplace_error"]) for r in corr]
    assert errors[-1] < 0.01 and errors == sorted(errors, reverse=True)


def test_static_drop_correction_factor(static_drop_runs):
    """With (1 − 1/η²) the Laplace error is a few per cent (measured −0.9 to −2.0 %); without it
    the excess area of the bumpy union surface shows (+18 to +21 %)."""
    for r in static_drop_runs:
        if r["correction"]:
            assert abs(r["laplace_error"]) < 0.03
        else:
            assert 0.1 < r["laplace_error"] < 0.3
        assert r["mass_drift_relative"] < 1e-12


@pytest.fixture(scope="module")
def oscillating_drop_runs(tmp_path_factory):
    return run_case("oscillating-drop", tmp_path_factory.mktemp("osc"))["results"]["runs"]


@pytest.mark.xfail(strict=True, reason="period +2.3 % at R/Δx = 5 (+1.9 % at R/Δx = 8)")
def test_oscillating_drop_period_target(oscillating_drop_runs):
    """Issue target: period within 2 % of Rayleigh's."""
    assert abs(oscillating_drop_runs[0]["period_error"]) < 0.02


def test_oscillating_drop_brackets_rayleigh(oscillating_drop_runs):
    """The runs with and without the correction bracket Rayleigh's period (measured +2.3 % and
    −6.8 %), each within 8 %."""
    with_c = [r for r in oscillating_drop_runs if r["correction"]][0]
    without = [r for r in oscillating_drop_runs if not r["correction"]][0]
    assert 0.0 < with_c["period_error"] < 0.08
    assert -0.08 < without["period_error"] < 0.0


@pytest.fixture(scope="module")
def cube_drop_coarse(tmp_path_factory):
    return run_case("cube-drop-coarse", tmp_path_factory.mktemp("cube"))["results"]


@pytest.mark.xfail(strict=True, reason="union-volume radius 1.894 mm (+9.5 %), Δp −6.2 %")
def test_cube_drop_coarse_targets(cube_drop_coarse):
    """Issue targets (coarse): radius within 2 % of 1.73 mm, Δp within 5 % of 2γ/R."""
    assert abs(cube_drop_coarse["final_radius_error"]) < 0.02
    assert abs(cube_drop_coarse["pressure_jump_error"]) < 0.05


def test_cube_drop_coarse_becomes_a_sphere(cube_drop_coarse):
    """Sphericity rises from 0.79 to above 0.9 (measured 0.94) and Δp is within 10 % of
    Young–Laplace (measured −6.2 %); mass and momentum are conserved to round-off."""
    assert cube_drop_coarse["sphericity_initial"] < 0.8
    assert cube_drop_coarse["sphericity"] > 0.9
    assert abs(cube_drop_coarse["pressure_jump_error"]) < 0.10
    assert cube_drop_coarse["mass_drift_relative"] < 1e-12
    assert cube_drop_coarse["momentum_drift_normalised"] < 1e-10
