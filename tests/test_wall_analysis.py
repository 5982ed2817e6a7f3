"""Analysis pieces of the wall cases (fvpm.cases.wall_analysis): spherical caps, contact
angles, hydrostatic and dam-break references. Pure numpy, no solver; every tolerance is set
from the error measured when the test was written (stated next to it)."""

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from fvpm.cases.wall_analysis import (
    cap_height,
    cap_surface_area,
    cap_volume,
    compare_front,
    contact_angle_from_cap,
    fit_sphere,
    fitted_contact_angle,
    hydrostatic_error,
    hydrostatic_pressure,
    martin_moyce_front,
    plot_front,
    segment_area,
    spherical_cap,
    sphere_contact_angle,
    surge_front,
    volume_matched_cap,
    volume_matched_segment,
    wetted_radius,
)

ANGLES_DEG = (30.0, 40.0, 90.0, 140.0, 150.0)
WALL_Z = 0.1


def _cap_points(theta, radius, m, rng, xy=(0.3e-3, -0.2e-3)):
    """m points drawn uniformly on the spherical cap of contact angle θ on z = WALL_Z:
    the sphere's centre is R cos θ below the wall and the cap's polar half-angle is θ."""
    cz = WALL_Z - radius * math.cos(theta)
    u = rng.uniform(math.cos(theta), 1.0, m)
    phi = rng.uniform(0.0, 2.0 * math.pi, m)
    s = np.sqrt(1.0 - u * u)
    return np.column_stack([xy[0] + radius * s * np.cos(phi), xy[1] + radius * s * np.sin(phi),
                            cz + radius * u])


@pytest.mark.parametrize("deg", ANGLES_DEG)
def test_spherical_cap_volume(deg):
    """R, H, a against two volume formulas the function does not use: V = πH²(3R − H)/3 and
    V = (πH/6)(3a² + H²). Measured: relative error ≤ 1.8e-15."""
    theta, volume = math.radians(deg), 2.0e-9
    radius, height, base = spherical_cap(volume, theta)
    assert math.pi * height ** 2 * (3.0 * radius - height) / 3.0 == pytest.approx(volume,
                                                                                   rel=1e-14)
    assert math.pi * height / 6.0 * (3.0 * base ** 2 + height ** 2) == pytest.approx(volume,
                                                                                     rel=1e-14)
    assert base == pytest.approx(math.sqrt(height * (2.0 * radius - height)), rel=1e-14)


def test_spherical_cap_hemisphere_and_bad_input():
    radius, height, base = spherical_cap(2.0 * math.pi / 3.0, math.pi / 2.0)
    assert (radius, height, base) == pytest.approx((1.0, 1.0, 1.0), rel=1e-15)
    with pytest.raises(ValueError, match="angle"):
        spherical_cap(1.0, math.pi)
    with pytest.raises(ValueError, match="volume"):
        spherical_cap(0.0, 1.0)


@pytest.mark.parametrize("deg", ANGLES_DEG)
def test_contact_angle_from_cap_exact(deg):
    """θ = 2 atan(H/a) on the exact cap; measured error ≤ 2.2e-16 rad."""
    theta = math.radians(deg)
    _, height, base = spherical_cap(1.0e-9, theta)
    assert contact_angle_from_cap(height, base) == pytest.approx(theta, abs=1e-14)


@pytest.mark.parametrize("deg", ANGLES_DEG)
def test_fitted_contact_angle_exact_points(deg):
    """Sphere fit to 200 random points of an exact cap (R = 2 mm). Measured over 20 seeds:
    error ≤ 3.5e-13 rad at 30° (the flattest cap, least well conditioned), ≤ 2.3e-14 rad
    otherwise; the fitted centre and radius to the same relative level."""
    theta, radius = math.radians(deg), 2.0e-3
    points = _cap_points(theta, radius, 200, np.random.default_rng(7))
    assert fitted_contact_angle(points, WALL_Z) == pytest.approx(theta, abs=1e-11)
    centre, r_fit = fit_sphere(points)
    assert r_fit == pytest.approx(radius, rel=1e-10)
    assert centre[2] == pytest.approx(WALL_Z - radius * math.cos(theta), abs=1e-10 * radius)


@pytest.mark.parametrize("deg", ANGLES_DEG)
def test_fitted_contact_angle_noisy_points(deg):
    """Gaussian noise σ = 1e-3 R on every coordinate of 200 cap points. Measured over 20
    seeds: error ≤ 1.75e-3 rad at 30°, ≤ 1.3e-3 at 40°, ≤ 4.4e-4 at 90°–150° (the flat caps
    fix the centre's height worst); tolerance 3e-3 rad, under twice the worst seed."""
    theta, radius = math.radians(deg), 2.0e-3
    rng = np.random.default_rng(3)
    points = _cap_points(theta, radius, 200, rng)
    points += rng.normal(0.0, 1.0e-3 * radius, points.shape)
    assert fitted_contact_angle(points, WALL_Z) == pytest.approx(theta, abs=3e-3)


def test_sphere_contact_angle_sign_convention():
    """A centre below the wall is a cap smaller than a half ball: θ < 90° (exact: the
    centre R/2 below gives cos θ = 1/2, θ = 60°); above it θ > 90°; a miss raises."""
    assert sphere_contact_angle((0.0, 0.0, WALL_Z - 0.5), 1.0, WALL_Z) == pytest.approx(
        math.pi / 3.0, abs=1e-15)
    assert sphere_contact_angle((0.0, 0.0, WALL_Z + 0.5), 1.0, WALL_Z) == pytest.approx(
        2.0 * math.pi / 3.0, abs=1e-15)
    with pytest.raises(ValueError, match="does not meet"):
        sphere_contact_angle((0.0, 0.0, WALL_Z + 2.0), 1.0, WALL_Z)


def test_fit_sphere_needs_a_sphere():
    circle = np.array([[math.cos(a), math.sin(a), 0.0] for a in np.linspace(0.0, 6.0, 12)])
    with pytest.raises(ValueError, match="plane or circle"):
        fit_sphere(circle)
    with pytest.raises(ValueError, match="M >= 4"):
        fit_sphere(circle[:3])


def test_cap_height_and_wetted_radius_of_known_balls():
    """Hand-computed: a ball at height 0.3 with r = 0.5 wets a disc of radius 0.4 (3-4-5);
    the one above the wall reaches nothing; the free-surface mask picks the top."""
    pos = np.array([[1.0, 0.0, WALL_Z + 0.3], [0.0, 0.0, WALL_Z + 2.0], [-0.2, 0.0, WALL_Z + 0.1]])
    r = np.array([0.5, 0.5, 0.5])
    assert wetted_radius(pos, r, WALL_Z, axis=(0.0, 0.0)) == pytest.approx(1.4, abs=1e-15)
    assert cap_height(pos, r, WALL_Z) == pytest.approx(2.5, abs=1e-15)
    assert cap_height(pos, r, WALL_Z, free_surface=np.array([1.0, 0.0, 2.0])) == \
        pytest.approx(0.8, abs=1e-15)
    assert cap_height(pos, r, WALL_Z, free_surface=np.array([True, False, False])) == \
        pytest.approx(0.8, abs=1e-15)
    with pytest.raises(ValueError, match="meets the wall"):
        wetted_radius(pos[1:2], r[1:2], WALL_Z)


def _lattice_cap(theta, r_over_dx, ratio=1.2):
    """The cubic-lattice particles (Δx = 1, first layer Δx/2 above the wall z = 0, drop axis
    through a lattice column) whose centres lie inside the cap of sphere radius r_over_dx."""
    n = int(r_over_dx) + 2
    g = np.arange(-n, n + 1, dtype=np.float64)
    x, y, z = np.meshgrid(g, g, np.arange(2 * n + 2) + 0.5, indexing="ij")
    p = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    p = p[np.linalg.norm(p - [0.0, 0.0, -r_over_dx * math.cos(theta)], axis=1) < r_over_dx]
    return p, np.full(len(p), ratio)


@pytest.mark.parametrize("deg, da_range", [(40.0, (0.09, 0.43)), (90.0, (0.83, 1.0)),
                                          (140.0, (1.36, 1.64))])
def test_lattice_cap_bias(deg, da_range):
    """The biases stated in the docstrings of cap_height and wetted_radius, on lattice caps
    R/Δx = 6, 8, 8.5, 10 at r/Δx = 1.2. Measured: H − R(1 − cos θ) in [0.200, 1.104] Δx,
    a − R sin θ in [0.099, 0.421] (40°), [0.837, 0.990] (90°), [1.371, 1.627] (140°). Without the
    ball radius the biases would be negative; the bounds are the measured ones rounded out."""
    theta = math.radians(deg)
    for r_dx in (6.0, 8.0, 8.5, 10.0):
        p, r = _lattice_cap(theta, r_dx)
        dh = cap_height(p, r, 0.0) - r_dx * (1.0 - math.cos(theta))
        da = wetted_radius(p, r, 0.0, axis=(0.0, 0.0)) - r_dx * math.sin(theta)
        assert 0.19 <= dh <= 1.11, (r_dx, dh)
        assert da_range[0] <= da <= da_range[1], (r_dx, da)


def test_hydrostatic_error():
    """Exact pressures give 0; one particle off by δ gives δ/(ρ0 g H) (to round-off, ~1e-16),
    unless ``below`` leaves it out."""
    rho, g, zs, depth = 1000.0, 9.81, 0.5, 0.4
    z = np.linspace(0.11, 0.49, 20)
    p = hydrostatic_pressure(z, zs, rho, g)
    assert p[0] == pytest.approx(rho * g * (zs - 0.11), rel=1e-15)
    assert hydrostatic_error(z, p, zs, depth, rho, g) == pytest.approx(0.0, abs=1e-15)
    p[-1] += 7.0
    assert hydrostatic_error(z, p, zs, depth, rho, g) == pytest.approx(7.0 / (rho * g * depth),
                                                                       rel=1e-12)
    assert hydrostatic_error(z, p, zs, depth, rho, g, below=0.45) == pytest.approx(0.0,
                                                                                   abs=1e-15)
    with pytest.raises(ValueError, match="below"):
        hydrostatic_error(z, p, zs, depth, rho, g, below=0.0)


def test_tait_hydrostatic_pressure_solves_the_column_equation():
    """The closed form of the Tait column against an RK4 integration of dp/dz = −ρ(p) g
    from the surface (step 1e-4 m, error ~1e-13 relative), and its incompressible limit."""
    rho0, g, zs, a, n = 1000.0, 9.81, 0.05, 7.0, 7.0
    z = np.linspace(zs, 0.0, 501)
    closed = hydrostatic_pressure(z, zs, rho0, g, eos=(a, n))

    def rate(p):     # dp/d(depth) = ρ(p) g
        return rho0 * (1.0 + n * p / (rho0 * a * a)) ** (1.0 / n) * g

    p, h, numeric = 0.0, z[0] - z[1], [0.0]
    for _ in range(len(z) - 1):
        k1 = rate(p)
        k2 = rate(p + 0.5 * h * k1)
        k3 = rate(p + 0.5 * h * k2)
        k4 = rate(p + h * k3)
        p += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
        numeric.append(p)
    # measured 4e-15 of the floor pressure
    assert np.abs(closed - numeric).max() < 1e-12 * closed[-1]
    # denser at depth: above ρ0 g z_s at the floor by the fraction ε/2 − (n − 2) ε²/6 + O(ε³),
    # ε = g z_s/a² (series of the closed form): measured 0.49238 % against 0.49216 %
    excess = closed[-1] / (rho0 * g * zs) - 1.0
    eps = g * zs / (a * a)
    assert excess == pytest.approx(eps / 2 - (n - 2) * eps ** 2 / 6, rel=1e-3)
    stiff = hydrostatic_pressure(z, zs, rho0, g, eos=(1e5, n))
    assert np.abs(stiff - hydrostatic_pressure(z, zs, rho0, g)).max() < 1e-8 * closed[-1]


def test_surge_front():
    """The front is the reach x + r of the exposed balls only (the interior ball at x = 3
    is further but not on the free surface, by the mask)."""
    pos = np.array([[1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    r = np.array([0.5, 0.25, 0.5])
    assert surge_front(pos, r, np.array([1e-3, 2e-4, 0.0]), x0=0.5) == pytest.approx(1.75)
    assert surge_front(pos, r, np.array([True, False, True]), x0=0.5) == pytest.approx(3.0)
    with pytest.raises(ValueError, match="no particle"):
        surge_front(pos, r, np.zeros(3, dtype=bool))


def test_martin_moyce_data_and_packaging():
    """The two n² = 2 series of the data file (10 and 15 points), fronts that start near
    Z = 1.2 and advance; a size not in the file is refused; the file is package data."""
    for size, count in ((1.125, 10), (2.25, 15)):
        t, z = martin_moyce_front(size)
        assert len(t) == len(z) == count
        assert np.all(np.diff(t) > 0.0) and np.all(np.diff(z) > 0.0)
        assert 1.2 <= z[0] <= 1.25 and 0.83 <= t[0] <= 0.85
    with pytest.raises(ValueError, match="column_width_in"):
        martin_moyce_front(3.0)
    pyproject = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
    assert "data/*.csv" in pyproject["tool"]["setuptools"]["package-data"]["fvpm.cases"]


def _data_as_simulation(a, g, scale=1.0):
    """The 2.25 in data as a simulated run in metres and seconds (front × scale), with the
    data times among the simulation times, preceded by the start (t = 0, Z = 1)."""
    t_data, z_data = martin_moyce_front(2.25)
    t = np.concatenate([[0.0], t_data]) / math.sqrt(2.0 * g / a)
    return t, scale * np.concatenate([[1.0], z_data]) * a


def test_compare_front():
    """The data compared with themselves: error 0 to round-off (measured 2.2e-16); a front
    10 % ahead: exactly 0.1 (measured 1e-16 off); points T ≤ 3 only (4 of the 2.25 in set);
    a run that stops too early is refused."""
    a, g = 0.05715, 9.81
    t, front = _data_as_simulation(a, g)
    res = compare_front(t, front, a, g)
    assert res["max_relative_error"] == pytest.approx(0.0, abs=1e-14)
    assert [row["T"] for row in res["table"]] == [0.832, 1.219, 1.997, 2.547]
    t, front = _data_as_simulation(a, g, scale=1.1)
    assert compare_front(t, front, a, g)["max_relative_error"] == pytest.approx(0.1, rel=1e-12)
    with pytest.raises(ValueError, match="covers"):
        compare_front(t[:3], front[:3], a, g)


def test_plot_front(tmp_path):
    a, g = 0.05715, 9.81
    t, front = _data_as_simulation(a, g)
    path = tmp_path / "front.png"
    plot_front(path, t, front, a, g)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("deg, lo, hi", [(90.0, 90.9, 93.3), (140.0, 143.4, 145.8)])
def test_lattice_cap_sphere_fit_bias(deg, lo, hi):
    """The bias stated in fitted_contact_angle: the fit to the centres of the surface
    particles (a face neighbour missing, the wall side not counted) more than Δx above the
    wall of lattice caps R/Δx = 6, 8, 10. Measured: 91.0° … 93.3° for 90°, 143.5° … 145.7°
    for 140° (away from 90°, as the centre depth ~Δx/2 predicts); bounds rounded out."""
    theta = math.radians(deg)
    for r_dx in (6.0, 8.0, 10.0):
        p, _ = _lattice_cap(theta, r_dx)
        cells = {tuple(c) for c in np.floor(p).astype(int).tolist()}
        steps = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
        surface = [any(tuple(np.add(c, s)) not in cells for s in steps
                       if c[2] + s[2] >= 0) for c in np.floor(p).astype(int).tolist()]
        points = p[np.array(surface) & (p[:, 2] > 1.0)]
        assert lo <= math.degrees(fitted_contact_angle(points, 0.0)) <= hi, r_dx


def test_cap_volume_closed_forms():
    r = 0.7
    assert cap_volume(r, -r) == 0.0
    assert cap_volume(r, 0.0) == pytest.approx(2.0 / 3.0 * math.pi * r ** 3, rel=1e-15)
    assert cap_volume(r, r) == pytest.approx(4.0 / 3.0 * math.pi * r ** 3, rel=1e-15)
    for deg in ANGLES_DEG:
        th = math.radians(deg)
        rc, _, _ = spherical_cap(0.3, th)
        assert cap_volume(rc, -rc * math.cos(th)) == pytest.approx(0.3, rel=1e-13)


@pytest.mark.parametrize("deg", ANGLES_DEG)
def test_volume_matched_cap_exact(deg):
    """Centres on a sphere δ inside the surface of a cap of angle θ, and that cap's volume:
    the centre from the fit, the radius from the volume, so θ, H and a come out exact
    (measured ≤ 9e-15 rad and 2.2e-14 relative). Points within r of the wall are left out."""
    th = math.radians(deg)
    radius, delta, r = 1.3e-3, 0.1e-3, 0.02e-3
    rng = np.random.default_rng(7)
    p = _cap_points(th, radius - delta, 400, rng)
    p[:, 2] -= delta * math.cos(th)        # the centre of the cap of radius R
    d = -radius * math.cos(th)
    keep = p[:, 2] > WALL_Z
    p = p[keep]
    volume = cap_volume(radius, d)
    radii = np.full(len(p), r)
    cap = volume_matched_cap(p, radii, np.ones(len(p)), volume, WALL_Z)
    assert cap["angle"] == pytest.approx(th, abs=1e-12)
    assert cap["radius"] == pytest.approx(radius, rel=1e-12)
    assert cap["height"] == pytest.approx(radius * (1.0 - math.cos(th)), rel=1e-12)
    assert cap["base_radius"] == pytest.approx(radius * math.sin(th), rel=1e-12)
    # free_surface as exposed areas: zero areas are left out
    areas = np.where(np.arange(len(p)) % 2 == 0, 1.0, 0.0)
    moved = p.copy()
    moved[areas == 0.0] += 1e-4                        # off the sphere, but not picked
    again = volume_matched_cap(moved, radii, areas, volume, WALL_Z)
    assert again["angle"] == pytest.approx(th, abs=1e-12)


def test_volume_matched_cap_drop_off_the_wall_and_too_few_points():
    rng = np.random.default_rng(3)
    u = rng.normal(size=(50, 3))
    p = 0.5e-3 * u / np.linalg.norm(u, axis=1)[:, None] + [0.0, 0.0, WALL_Z + 2e-3]
    volume = 4.0 / 3.0 * math.pi * 0.6e-3 ** 3
    cap = volume_matched_cap(p, np.full(50, 0.1e-3), np.ones(50), volume, WALL_Z)
    assert cap["angle"] == math.pi and cap["base_radius"] == 0.0
    assert cap["radius"] == pytest.approx(0.6e-3, rel=1e-12)
    with pytest.raises(ValueError, match="points"):
        volume_matched_cap(p[:3], np.full(3, 0.1e-3), np.ones(3), volume, WALL_Z)


@pytest.mark.parametrize("deg", ANGLES_DEG)
def test_segment_area_against_quadrature(deg):
    """segment_area against the midpoint rule of ∫ 2√(R² − (z − d)²) dz over the part above the
    wall (measured ≤ 1.7e-9 relative with 200,000 strips, the rule's error; the closed form
    R²(θ − sin θ cos θ) within 2.3e-15)."""
    th, radius = math.radians(deg), 1.0e-3
    d = -radius * math.cos(th)
    n = 200_000
    z0 = max(d - radius, 0.0)
    z = z0 + (np.arange(n) + 0.5) * (d + radius - z0) / n
    quad = np.sum(2.0 * np.sqrt(np.maximum(radius ** 2 - (z - d) ** 2, 0.0))) * (
        d + radius - z0) / n
    assert segment_area(radius, d) == pytest.approx(quad, rel=1e-8)
    assert segment_area(radius, d) == pytest.approx(radius ** 2 * (th - math.sin(th) * math.cos(
        th)), rel=1e-14)


@pytest.mark.parametrize("deg", ANGLES_DEG)
def test_volume_matched_segment_exact(deg):
    """Centres of a ridge on a circle δ inside the surface of a segment of angle θ (any y), and
    that segment's area: θ and R come out exact (measured ≤ 1.1e-14 rad, 8e-15 relative);
    points within r of the wall and points with zero exposed area are left out."""
    th, radius, delta, r = math.radians(deg), 1.3e-3, 0.1e-3, 0.02e-3
    d = -radius * math.cos(th)
    rng = np.random.default_rng(11)
    phi = rng.uniform(0.0, 2.0 * math.pi, 300)
    p = np.column_stack([(radius - delta) * np.cos(phi), rng.uniform(0.0, 1e-3, 300),
                         WALL_Z + d + (radius - delta) * np.sin(phi)])
    p = p[p[:, 2] > WALL_Z]
    areas = np.where(np.arange(len(p)) % 3 == 0, 0.0, 1.0)
    p[areas == 0.0, 0] += 2e-4                          # off the circle, but not picked
    seg = volume_matched_segment(p, np.full(len(p), r), areas, segment_area(radius, d), WALL_Z)
    assert seg["angle"] == pytest.approx(th, abs=1e-12)
    assert seg["radius"] == pytest.approx(radius, rel=1e-12)
    with pytest.raises(ValueError, match="need >= 3"):
        volume_matched_segment(p[:2], np.full(2, r), np.ones(2), 1e-6, WALL_Z)


@pytest.mark.parametrize("deg", ANGLES_DEG)
def test_cap_surface_area_against_quadrature(deg):
    """2πRH against the midpoint rule of ∫ 2πR² sin φ dφ from the top (φ = 0) to the wall
    (cos φ = −d/R) (measured ≤ 2.9e-11 relative with 100,000 strips); a sphere above the wall
    counts whole."""
    th, radius = math.radians(deg), 1.0e-3
    d = -radius * math.cos(th)
    n = 100_000
    phi = (np.arange(n) + 0.5) * th / n
    quad = np.sum(2.0 * math.pi * radius ** 2 * np.sin(phi)) * th / n
    assert cap_surface_area(radius, d) == pytest.approx(quad, rel=1e-10)
    assert cap_surface_area(radius, 1.5 * radius) == pytest.approx(4.0 * math.pi * radius ** 2,
                                                                    rel=1e-15)
