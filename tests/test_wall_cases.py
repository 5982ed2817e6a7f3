"""Wall cases, shortened: plumbing, conservation with the wall impulse and the summary keys.

The physical targets (hydrostatic pressure, contact angles, surge front) need full-length runs;
they are in tests/test_validation_slow.py (`python -m pytest -m slow`).
"""

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from fvpm.cases import load_case_config, run_case
from fvpm.cases.sessile_drop import floor, initial_drop
from fvpm.cases.wall_analysis import spherical_cap, volume_matched_cap
from fvpm.cases.wall_drops import FLOOR, cap_angle_from_volume, tension_factor, young_angle
from fvpm.config import ConfigError
from fvpm.geometry import compute_geometry
from fvpm.output.checkpoint import latest_checkpoint, read_checkpoint
from fvpm.particles import Ball, fill_lattice
from fvpm.surface_tension import balance_angle, flat_face_excess, wall_mode_rates

MASS_DRIFT_MAX = 1e-12       # measured ≤ 3e-13 (drop impact, 4700 steps)
MOMENTUM_DRIFT_MAX = 1e-10   # measured ≤ 3e-13 (normalised by the impulses)


def _conserves(res):
    assert res["mass_drift_relative"] < MASS_DRIFT_MAX
    assert res["momentum_drift_normalised"] < MOMENTUM_DRIFT_MAX


def test_hydrostatic_short(tmp_path):
    res = run_case("hydrostatic", tmp_path, ["case.layers=3", "run.t_end=5e-3",
                                              "run.output_interval=2.5e-3"])["results"]
    _conserves(res)
    # the floor carries the weight: mean wall force ≈ M g (measured −0.35 % over 5 ms; the
    # start-up ringing is a few per cent of it)
    rows = np.genfromtxt(tmp_path / "diagnostics.csv", delimiter=",", names=True)
    weight = rows["mass"][0] * 9.81
    assert res["wall_force_z_N"] == pytest.approx(weight, rel=0.05)
    assert np.isfinite(res["pressure_error_max"]) and res["surface_height_m"] > 0.05
    assert (tmp_path / "pressure.png").exists()


def test_sessile_drop_short(tmp_path):
    out = run_case("sessile-drop", tmp_path, ["case.resolution=3", "case.contact_angles=[60, 120]",
                                               "run.t_end=1e-3", "case.average_from=0.5"])
    runs = out["results"]["runs"]
    assert [r["contact_angle_deg"] for r in runs] == [60, 120]
    for r in runs:
        _conserves(r)
        for key in ("measured_contact_angle_deg", "height_m", "base_radius_m",
                    "height_reference_m", "base_radius_reference_m", "balance_angle_deg"):
            assert np.isfinite(r[key])
        # the union of balls has more area than its smooth cap (measured k = 1.103, 1.105 here)
        assert 1.0 < r["area_excess"] < 1.4
        assert r["liquid_air_tension_factor"] == pytest.approx(
            (1.0 - 1.0 / 2.4 ** 2) * r["area_excess"], rel=1e-14)
        assert math.cos(math.radians(r["young_angle_deg"])) * r[
            "liquid_air_tension_factor"] == pytest.approx(math.cos(math.radians(
                r["contact_angle_deg"])), rel=1e-12)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert "contact_angle_error_max_deg" in summary["results"]
    assert (tmp_path / "drop.png").exists() and (tmp_path / "theta60" / "drop.png").exists()
    ball = run_case("sessile-drop", tmp_path / "ball", [
        "case.resolution=3", "case.contact_angles=[120]", "case.initial_shape=ball",
        "run.t_end=2e-4"])["results"]["runs"][0]
    _conserves(ball)
    # a resting ball of the hemisphere's volume is taller (2 × 0.79 R against R) at the start:
    # measured 1.65 × at R/Δx = 3 (top of the union)
    h_ball = np.genfromtxt(tmp_path / "ball" / "drop_shape.csv", delimiter=",", names=True)
    h_hemi = np.genfromtxt(tmp_path / "theta60" / "drop_shape.csv", delimiter=",", names=True)
    assert h_ball["height"][0] > 1.3 * h_hemi["height"][0]



def test_young_angle():
    """c k cos θ_Y = cos θ: the identity at c k = 1, 90° kept, |cos θ| amplified by c k < 1
    (θ = 140° → 150.6° at c k = 0.879) and NaN where no angle balances."""
    for deg in (40.0, 90.0, 140.0):
        assert young_angle(math.radians(deg), 1.0) == pytest.approx(math.radians(deg), abs=1e-15)
    assert math.degrees(young_angle(math.pi / 2, 0.7)) == pytest.approx(90.0, abs=1e-12)
    th = young_angle(math.radians(140.0), 0.879)
    assert 0.879 * math.cos(th) == pytest.approx(math.cos(math.radians(140.0)), rel=1e-14)
    assert math.degrees(th) > 150.0
    assert math.isnan(young_angle(math.radians(20.0), 0.9))
    # c k: eq 29's factor 1 − 1/η², η = 2r/d_ref, times k; k alone without the factor
    assert tension_factor("paper", 1.2e-4, 1e-4, 1.07) == pytest.approx(
        (1.0 - 1.0 / 2.4 ** 2) * 1.07, rel=1e-15)
    assert tension_factor("none", 1.2e-4, 1e-4, 1.07) == 1.07
    # with the flat-face wetting energy (factor s = c k_flat) the balance's factor is c/s:
    # 1/k_flat for either liquid–air energy, so that Young's balance has θ_Y = θ at k = k_flat
    k_flat = flat_face_excess(1.2)
    for energy in ("paper", "none"):
        assert tension_factor(energy, 1.2e-4, 1e-4, k_flat, "flat-face") == pytest.approx(
            1.0, rel=1e-14)


def test_sessile_cap_start_is_the_cap_of_each_angle():
    """initial_shape = "cap": the lattice centres inside the spherical cap of the nominal
    volume ⅔πR³ at the run's contact angle, so the start already has roughly that angle
    (measured from the exact volume and wetted area at R/Δx = 6: 54.4°, 93.4°, 128.3° for
    40°, 90°, 140°: the union of balls overhangs the cap by up to r)."""
    config = load_case_config("sessile-drop", ['case.initial_shape="cap"'])
    measured = []
    for deg in (40, 90, 140):
        pos, radii, dx = initial_drop(config, deg)
        volume = 2.0 / 3.0 * math.pi * config.param("drop_radius") ** 3
        r_cap, height, _ = spherical_cap(volume, math.radians(deg))
        centre = np.array([0.0, 0.0, height - r_cap])
        assert np.all(pos[:, 2] > 0.0)
        assert np.all(np.linalg.norm(pos - centre, axis=1) <= r_cap * (1.0 + 1e-12))
        wall = floor(deg)
        g = compute_geometry(pos, radii, walls=(wall.wall_points, wall.wall_normals))
        base = math.sqrt(g.wall_area.sum() / math.pi)
        measured.append(math.degrees(cap_angle_from_volume(g.volume.sum(), base)))
    assert measured == sorted(measured)
    assert all(abs(m - deg) < 15.0 for m, deg in zip(measured, (40, 90, 140)))


def test_sessile_cap_angle_sets_the_start_and_needs_the_cap_start(tmp_path):
    """case.cap_angle: the start is the cap of that angle whatever the wall's (the receding and
    advancing starts of benchmarks/contact_angle_hysteresis.py); 0 is the run's own angle;
    with another start it is a ConfigError naming the key, not silently ignored."""
    own = load_case_config("sessile-drop", ['case.initial_shape="cap"'])
    other = load_case_config("sessile-drop", ['case.initial_shape="cap"', "case.cap_angle=20"])
    for a, b in ((initial_drop(other, 40), initial_drop(own, 20)),
                 (initial_drop(other, 140), initial_drop(own, 20))):
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]) and a[2] == b[2]
    assert len(initial_drop(own, 40)[0]) != len(initial_drop(own, 20)[0])
    with pytest.raises(ConfigError, match=r"case\.cap_angle = 20: .*initial_shape = 'cap'"):
        run_case("sessile-drop", tmp_path, ["case.cap_angle=20"])
    with pytest.raises(ConfigError, match=r"case\.cap_angle = 5: must be 0 or an integer in "
                                          r"\[10, 170\]"):
        load_case_config("sessile-drop", ["case.cap_angle=5"])


#: |macroscopic cap − body angle| on lattice-filled caps, R/Δx = 8, 10, θ = 40°, 90°, 140°:
#: measured 0.84, 0.82, 0.06 and 0.84, 0.85, 0.57 degrees
CAP_FIT_BIAS_MAX_DEG = 1.0


@pytest.mark.parametrize("r_dx", [8, 10])
def test_volume_matched_cap_on_lattice_bodies(r_dx):
    """The macroscopic angle of a lattice-filled cap is known independently: away from the
    wall its union of balls is that of the uncut lattice ball (centre d from the wall), whose
    smooth radius R_V is the radius of the sphere of its union volume, so θ_body =
    arccos(−d/R_V). volume_matched_cap finds it from the cut drop alone; the angle from the
    volume and the wetted area does not (measured +8.9° and +7.0° at 40°, +3.3° and +2.6° at
    90°, R/Δx = 8 and 10: the contact-line zone)."""
    wall = floor(90)
    for deg in (40, 90, 140):
        th = math.radians(deg)
        dx = 1.0 / r_dx
        r_cap, _, _ = spherical_cap(2.0 / 3.0 * math.pi, th)
        d = -r_cap * math.cos(th)
        pos, radii = fill_lattice(Ball((0.0, 0.0, d), r_cap), dx, 1.2, origin=(0.0, 0.0, 0.5 * dx))
        whole = compute_geometry(pos, radii)
        r_v = (3.0 * whole.volume.sum() / (4.0 * math.pi)) ** (1.0 / 3.0)
        body = math.degrees(math.acos(-d / r_v))
        keep = pos[:, 2] > 0.0
        p, r = np.ascontiguousarray(pos[keep]), np.ascontiguousarray(radii[keep])
        g = compute_geometry(p, r, walls=(wall.wall_points, wall.wall_normals))
        cap = volume_matched_cap(p, r, g.exposed_area, g.volume.sum(), 0.0)
        assert abs(math.degrees(cap["angle"]) - body) < CAP_FIT_BIAS_MAX_DEG, deg
        base = math.sqrt(g.wall_area.sum() / math.pi)
        if deg == 40:
            assert math.degrees(cap_angle_from_volume(g.volume.sum(), base)) - body > 5.0


def test_drop_impact_short(tmp_path):
    res = run_case("drop-impact-hydrophilic", tmp_path, [
        "case.resolution=3", "run.t_end=2e-3", "case.picture_time=5e-4",
        "case.average_window=5e-4"])["results"]
    _conserves(res)
    assert 0.0 < res["impact_time_s"] < 1e-3 and res["contact_angle_deg"] == 40.0
    assert (tmp_path / "impact_early.png").exists() and (tmp_path / "drop_shape.csv").exists()
    assert (tmp_path / "impact_final.png").exists()
    # the lattice ball just after impact: measured k = 1.18, θ_Y = 38.3°
    assert 1.0 < res["final_area_excess"] < 1.4 and np.isfinite(res["final_young_angle_deg"])
    # the rows before the impact have no wetted area, hence no balance angle (NaN); the last
    # ones, after it, have one
    rows = np.genfromtxt(tmp_path / "drop_shape.csv", delimiter=",", names=True)
    assert np.isnan(rows["balance_angle_deg"][0]) and np.isfinite(res["final_balance_angle_deg"])


def test_dam_break_short(tmp_path):
    res = run_case("dam-break", tmp_path, ["case.columns=2", "run.t_end=0.02",
                                            "run.output_interval=5e-3"])["results"]
    _conserves(res)
    # too short for the data (from T = 0.83): said so instead of a comparison on no points
    assert res["front_error_max"] is None and "covers" in res["front_comparison"]
    t, x = np.loadtxt(tmp_path / "surge_front.csv", delimiter=",", skiprows=1).T
    assert np.allclose(t, [0.0, 5e-3, 1e-2, 1.5e-2, 2e-2]) and np.all(np.diff(x) >= 0.0)
    # n² of the represented column: measured 2.15 at n_x = 2 (2.04 at the default 8)
    assert 1.9 < res["n_squared"] < 2.2 and (tmp_path / "surge_front.png").exists()


@pytest.mark.parametrize("deg", [30.0, 90.0, 140.0])
def test_cap_angle_from_volume_inverts_the_cap(deg):
    th = math.radians(deg)
    a = 0.7
    c, s = math.cos(th), math.sin(th)
    volume = math.pi * a ** 3 * (2 - 3 * c + c ** 3) / (3 * s ** 3)
    # bisection to the last bit of the bracket: measured 2e-16 rad
    assert cap_angle_from_volume(volume, a) == pytest.approx(th, abs=1e-12)


def _benchmark(name):
    """The module benchmarks/NAME.py (the benchmarks are scripts, not a package)."""
    spec = importlib.util.spec_from_file_location(
        name, Path(__file__).parents[1] / "benchmarks" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_hysteresis_script_reads_drift_energy_and_starts(tmp_path):
    """benchmarks/contact_angle_hysteresis.py: the drift is the mean angle over the last third
    of drop_shape.csv minus the mean over the middle third (an angle rising as 0.5°/ms,
    sampled at 0.25, 0.75, … 29.75 ms: thirds of 20 samples whose mean times are 10 ms apart,
    so 5°), the energy the last diagnostics row over γ V^⅔, and a start is a cap of that
    angle or the case's hemisphere; a bad start is refused before any run."""
    hyst = _benchmark("contact_angle_hysteresis")
    t = (np.arange(60) + 0.5) * 5.0e-4
    rows = "\n".join(f"{float(ti)!r},{40.0 + 500.0 * float(ti)!r}" for ti in t)
    (tmp_path / "drop_shape.csv").write_text("t,angle_cap_deg\n" + rows + "\n")
    assert hyst._angle_drift(tmp_path) == pytest.approx(5.0, rel=1e-12)
    (tmp_path / "diagnostics.csv").write_text("t,surface_energy\n0,1.0\n0.03,2.0e-7\n")
    assert hyst._final_energy(tmp_path, 0.072, 8.0e-9) == pytest.approx(
        2.0e-7 / (0.072 * 4.0e-6), rel=1e-12)
    assert hyst._start_overrides("30") == ["case.initial_shape=cap", "case.cap_angle=30"]
    assert hyst._start_overrides("hemisphere") == ["case.initial_shape=hemisphere"]
    with pytest.raises(SystemExit):
        hyst.main(["--starts", "5", "--out", str(tmp_path / "none")])
    assert not (tmp_path / "none").exists()


def _column_excess(ratio, scale=1.0):
    """k of the (100) face of the simple cubic lattice of spacing ``scale`` with balls of radius
    ``ratio``, by quadrature over the top ball's Voronoi column (see
    test_flat_face_excess_against_quadrature)."""
    nodes, weights = np.polynomial.legendre.leggauss(40)
    a = 0.5 * scale
    x = a * nodes
    area = 2.0 * ratio * a * np.sum(weights * np.arcsin(a / np.sqrt(ratio ** 2 - x * x)))
    return area / scale ** 2


def test_energy_screen_on_a_sessile_checkpoint(tmp_path):
    """benchmarks/energy_screen.py's finite-difference rates give the exact balance: on a saved
    sessile state its `A` column (rates of Σ A_i by central differences) equals the balance
    angle from the exact rates with c = 1, and its `cA` column is that exact balance."""
    run_case("sessile-drop", tmp_path, ["case.resolution=3", "case.contact_angles=[60]",
                                        "run.t_end=2e-4"])
    screen = _benchmark("energy_screen")
    cp = read_checkpoint(latest_checkpoint(tmp_path))
    x, r = cp.arrays["positions"], cp.arrays["radii"]
    macro, row = screen.wall_row(x, r, 1.0, 1e-6)
    exact = math.degrees(balance_angle(wall_mode_rates(x, r, FLOOR), 1.0)[0])
    assert row["cA"] == exact
    # measured 1.7e-8 degrees apart (the central differences' round-off)
    assert abs(row["A"] - exact) < 1e-6
    assert 0.0 < macro < 180.0 and np.isfinite(row["P"])


def test_flat_face_excess_against_quadrature():
    """fvpm.surface_tension.flat_face_excess against an independent integral: the top ball of
    a flat (100) face of the simple cubic lattice (Δx = 1, a = ½) is exposed exactly over its
    Voronoi column |x|, |y| < a (equal balls: the radical planes are the mid-planes), and for
    r > √3 a that part of its sphere is the graph over the square, A = ∫∫ r/√(r² − ρ²) dA
    = 2 r ∫_{−a}^{a} asin(a/√(r² − x²)) dx, a smooth integrand (Gauss–Legendre, 40 nodes)."""
    for ratio in (0.9, 1.2, 1.5, 2.0):
        reference = _column_excess(ratio)
        # measured: 4.4e-16 to 3.8e-15 relative (round-off of the geometry and the sum)
        assert abs(flat_face_excess(ratio) / reference - 1.0) < 1e-13


def test_energy_screen_face_excess_symmetry():
    """k of inclined faces (benchmarks/energy_screen.py's face_excess) against two exact
    relations of the lattice: (0 0 1) is the (100) face of flat_face_excess, built as a
    different slab; and (h 0 l) and (l 0 h) are the same face turned by 90° about y (a
    symmetry of the cubic lattice), built as different slabs."""
    screen = _benchmark("energy_screen")
    for ratio in (0.9, 1.2):
        # measured: 1.3e-15 and 3e-16 relative (round-off of the geometry and the sums)
        assert screen.face_excess(ratio, 0, 1) == pytest.approx(flat_face_excess(ratio),
                                                                rel=1e-13)
        assert screen.face_excess(ratio, 1, 2) == pytest.approx(screen.face_excess(ratio, 2, 1),
                                                                rel=1e-13)
    # an inclined face has more excess than the (100) face it is cut from (1.178 against
    # 1.066 at r/Δx = 1.2, benchmarks/README.md)
    assert screen.face_excess(1.2, 1, 2) > flat_face_excess(1.2) + 0.1


def test_energy_screen_face_stiffness_against_quadrature():
    """S = k + ½ dk/dλ of the (100) face (benchmarks/energy_screen.py's face_stiffness, from
    the exact geometry of dilated slabs) against the same derivative of the quadrature of
    test_flat_face_excess_against_quadrature: dilating the lattice by 1 + λ makes the Voronoi
    column's half-width a = (1 + λ)/2 and the face area (1 + λ)², the radius staying r."""
    screen = _benchmark("energy_screen")
    step = 1e-5
    for ratio in (0.9, 1.2, 1.5):
        reference = _column_excess(ratio) + 0.25 * (_column_excess(ratio, 1.0 + step)
                                                    - _column_excess(ratio, 1.0 - step)) / step
        # measured: 3e-11 to 2.2e-10 relative (both central differences' round-off, about
        # 1e-15/step); the stretch roughens the face: S = 1.143 against k = 1.066 at 1.2
        assert screen.face_stiffness(ratio, 0, 1) == pytest.approx(reference, rel=2e-9)
    assert screen.face_stiffness(1.2, 0, 1) > flat_face_excess(1.2) + 0.05


def test_energy_screen_lateral_stiffness_symmetry():
    """The corrugation K of benchmarks/energy_screen.py's lateral_stiffness: a top ball of the
    (100) face moved along x and along y (a symmetry of the lattice, different geometries)
    feels the same K, and a doubled step changes it only by its truncation error."""
    screen = _benchmark("energy_screen")
    for ratio in (1.2, 1.5):
        k = screen.lateral_stiffness(ratio)
        # measured: 0 and 1.5e-7 relative (round-off of the areas over step², 1e-13/1e-6)
        assert screen.lateral_stiffness(ratio, axis=1) == pytest.approx(k, rel=1e-6)
        # measured: 3.3e-4 and 2.9e-4 relative (the O(step²) truncation, three times that at
        # step 1e-3); K = 0.330 and 0.184 (benchmarks/README.md), the smooth surface's 0
        assert screen.lateral_stiffness(ratio, step=2e-3) == pytest.approx(k, rel=1e-3)
        assert k > 0.1


def test_contact_line_ring_forces_on_one_ball():
    """benchmarks/contact_line_ring.py's wall-normal forces against the closed forms of one
    ball at height h above the floor: A_LA = 2πr(r + h), A_LS = π(r² − h²), so the liquid–air
    force is −2πγ c r, all of it from the contact line (no neighbour), and the wetting force
    γ cos θ ∂A_LS/∂z = −2πγ h cos θ."""
    ring = _benchmark("contact_line_ring")
    r, h, gamma, c, angle = 1.2, 0.45, 0.072, 0.826, math.radians(40.0)
    g = compute_geometry(np.array([[0.3, -0.2, h]]), np.array([r]), walls=ring.FLOOR)
    liquid_air, contact_line, wetting = ring.ring_forces(g, np.array([True]), c, gamma, angle)
    # measured: exact here (0 relative error at h = 0.45, 0.9 and 0.01 r); 1e-12 allows
    # the round-off of the arc integrals
    assert liquid_air == pytest.approx(-2.0 * math.pi * gamma * c * r, rel=1e-12)
    assert contact_line == pytest.approx(liquid_air, rel=1e-12)
    assert wetting == pytest.approx(-2.0 * math.pi * gamma * h * math.cos(angle), rel=1e-12)


def test_contact_line_ring_mask():
    """The ring is the wetted balls within one spacing of the largest distance of a wetted
    centre from the wetted balls' axis: here the axis is x = y = 0 (a symmetric set), the
    largest wetted distance 3.5, so the wetted balls at 3 and 3.5 are the ring and the dry
    ball at 4 is not."""
    ring = _benchmark("contact_line_ring")
    d = np.array([0.0, 1.0, 2.0, 3.0, 3.5, 4.0])
    x = np.concatenate([np.column_stack([d, np.zeros(6), np.full(6, 0.5)]),
                        np.column_stack([-d, np.zeros(6), np.full(6, 0.5)])])
    wetted = np.tile([True, True, True, True, True, False], 2)
    expected = np.tile([False, False, False, True, True, False], 2)
    np.testing.assert_array_equal(ring.ring_mask(x, wetted, 1.0), expected)
