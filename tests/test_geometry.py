"""Tests of the exact sphere geometry, fvpm.geometry.compute_geometry, and of the neighbour search.

Expected values come from closed forms (caps, two balls, nested balls, identical/complementary/
tangent circles), from exact identities (closure B_i = E_i, Σ E_i = 0, Σ V_i = union volume,
lattice cell volume Δx³, invariances) or from the independent slow quadrature
fvpm.geometry.reference — never from earlier output of compute_geometry.

Tolerances: every one is stated next to the error measured for it (numpy 2.4, numba 0.68,
x86-64; errors absolute in units of r_max² for areas and vectors, r_max³ for volumes). Where
the brief fixes a tolerance (1e-11 r² against the reference) that value is used; otherwise
the tolerance is ~100x the measured error. Measured values were collected with
``FVPM_MEASURE=1 python -m pytest tests/test_geometry.py -q`` (see conftest.assert_below).

The section "regressions" pins defects found while this suite was written (nearly coincident
balls, underflowing distances, nearly identical circles, tiny caps from round-off overlaps,
tangent circles through one point), each with a minimal input; all are fixed.
"""

import functools
import math

import numba
import numpy as np
import pytest
from conftest import (
    FIELDS,
    PI,
    assert_below,
    ball_volume,
    boundary_from_pairs,
    cap_area,
    cap_vector,
    circle_radius_sq,
    cos_cap,
    scaled_field_errors,
    lattice,
    lattice_index,
    lens_area,
    lens_volume,
    random_cluster,
    random_rotation,
    union_from_exposed,
    unit,
    w,
)

from fvpm.geometry import compute_geometry
from fvpm.geometry.reference import reference_geometry
from fvpm.neighbours import brute_force_pairs, find_neighbours


#: one numba thread for this module's many tiny calls (see conftest.one_numba_thread)
pytestmark = pytest.mark.usefixtures("one_numba_thread")


#: Against the reference, relative to r_max² (r_max³ for volumes); fixed by the brief.
#: Measured: ≤ 1.6e-14 on the exact configurations (lattices ≤ 1.2e-14, degenerate cases
#: ≤ 1.6e-14), ≤ 6.4e-13 on the near-degenerate perturbations (nearly identical circles
#: tilted by 1e-12: there the reference's own accuracy degrades to ~1e-13).
REF_TOL = 1e-11


def pair_row(g, i, j):
    """Row of the pair (min(i,j), max(i,j)) in g.pairs."""
    a, b = min(i, j), max(i, j)
    rows = np.flatnonzero((g.pairs[:, 0] == a) & (g.pairs[:, 1] == b))
    assert len(rows) == 1, f"pair ({a}, {b}) missing"
    return int(rows[0])


def identities(g, centres, radii):
    """Errors of the exact identities: per-particle ones relative to r_max², sums over all
    particles relative to their natural size (total sphere area, total volume)."""
    r2 = float(radii.max()) ** 2
    n = len(radii)
    return {
        "closure |B-E|": np.abs(g.boundary - g.exposed_vector).max(initial=0) / r2,
        "|sum E| / sum 4 pi r^2": np.abs(g.exposed_vector.sum(axis=0)).max()
        / np.sum(4 * PI * radii ** 2),
        "(sum V - union) / sum V": abs(g.volume.sum() - union_from_exposed(g, centres, radii))
        / g.volume.sum(),
        "B from pairs": np.abs(boundary_from_pairs(g, n) - g.boundary).max(initial=0) / r2,
    }


def assert_matches_reference(label, g, centres, radii, ref=None, tol=REF_TOL):
    ref = reference_geometry(centres, radii) if ref is None else ref
    errs = scaled_field_errors(g, ref, float(radii.max()))  # asserts identical pair lists
    for f in FIELDS:
        assert_below(f"{label} vs reference: {f}", errs[f], tol)


# =========================================================================== closed forms


TWO_BALLS = [
    (1.0, 1.0, 1.2),        # equal radii
    (1.0, 0.6, 1.1),
    (1.0, 2.0, 1.5),        # cap on S_i larger than a hemisphere
    (1.0, 0.1, 1.05),       # radius ratio 10, small neighbour
    (1.0, 10.0, 10.5),      # radius ratio 10, big neighbour, shallow cut
    (1.0, 10.0, 9.2),       # radius ratio 10, small ball almost inside
    (1.0, 1.0, 0.05),       # nearly coincident centres (d = r/20)
    (1.0, 0.5, 1.5 - 1e-9),  # almost externally tangent
    (1.0, 0.5, 0.5 + 1e-9),  # almost internally tangent
]


@pytest.mark.parametrize("swap", [False, True], ids=["i-first", "j-first"])
@pytest.mark.parametrize("ri, rj, d", TWO_BALLS)
def test_two_balls_closed_form(ri, rj, d, swap):
    """Δ_ij = π a² e_ij, Γ_ij = −Γ_ji = ½ π a² e_ij, E_i = −π a² e_ij, caps, V = ball − lens/2."""
    e = unit([0.3, -0.5, 0.8])
    x0 = np.array([0.2, -0.1, 0.4])
    radii = np.array([rj, ri] if swap else [ri, rj])
    centres = np.array([x0, x0 + d * e])
    d = float(np.linalg.norm(centres[1] - centres[0]))  # distance actually stored
    e = (centres[1] - centres[0]) / d
    r0, r1 = radii
    a2 = circle_radius_sq(d, r0, r1)
    c0, c1 = cos_cap(d, r0, r1), cos_cap(d, r1, r0)
    lens = lens_volume(d, r0, r1)
    g = compute_geometry(centres, radii)
    scale = float(radii.max()) ** 2
    # measured max over all cases: 2.7e-15 r_max² (A), 3.8e-16 (Δ, Γ, E, B), V 8.9e-16 r_max³
    tol = 1e-13
    assert g.pairs.tolist() == [[0, 1]]
    assert g.neighbour_count.tolist() == [1, 1]
    label = "two balls"
    assert_below(f"{label}: delta", np.abs(g.delta[0] - PI * a2 * e).max() / scale, tol)
    assert_below(f"{label}: gamma_ij", np.abs(g.gamma_ij[0] - 0.5 * PI * a2 * e).max() / scale, tol)
    assert_below(f"{label}: gamma_ji", np.abs(g.gamma_ji[0] + 0.5 * PI * a2 * e).max() / scale, tol)
    expected_e = np.array([-PI * a2 * e, PI * a2 * e])
    assert_below(f"{label}: E", np.abs(g.exposed_vector - expected_e).max() / scale, tol)
    assert_below(f"{label}: B", np.abs(g.boundary - expected_e).max() / scale, tol)
    expected_a = [cap_area(r0, -c0), cap_area(r1, -c1)]  # outside the cap = cap of cosine −c
    assert_below(f"{label}: A", np.abs(g.exposed_area - expected_a).max() / scale, tol)
    expected_v = ball_volume(radii) - 0.5 * lens
    assert_below(f"{label}: V", np.abs(g.volume - expected_v).max() / scale ** 1.5, tol)


@pytest.mark.parametrize("offset", [
    [0.0, 0.0, 0.0],      # coincident centres, different radii
    [0.2, -0.3, 0.1],     # strictly inside, off centre
    [0.0, 0.0, 1.0],      # internal tangency d = r_big − r_small exactly
    [-1.0, 0.0, 0.0],     # internal tangency, other side
])
@pytest.mark.parametrize("r_big, r_small", [(1.5, 0.5), (10.0, 1.0)])
@pytest.mark.parametrize("big_first", [True, False], ids=["big-first", "small-first"])
def test_ball_inside_ball_closed_form(offset, r_big, r_small, big_first):
    """Lone nested pair: a pair, Γ = 0 both ways (Σ S_P over a whole sphere is 0), S_small
    fully covered (A = 0, E = 0), S_big untouched, V_small = ½ ball, V_big = ball − ½ small."""
    offset = np.asarray(offset) * (r_big - r_small)
    x0 = np.array([0.25, 0.5, -0.125])  # dyadic: x0 + offset and the distance stay exact
    big, small = (0, 1) if big_first else (1, 0)
    centres = np.empty((2, 3))
    centres[big], centres[small] = x0, x0 + offset
    radii = np.empty(2)
    radii[big], radii[small] = r_big, r_small
    g = compute_geometry(centres, radii)
    s2 = r_big ** 2
    # measured: Γ, Δ, B, E, A exactly 0 (relative errors); V 5.3e-16 r_big³
    tol = 1e-13
    assert g.pairs.tolist() == [[0, 1]]
    label = "nested pair"
    for f in ("gamma_ij", "gamma_ji", "delta", "boundary", "exposed_vector"):
        assert_below(f"{label}: {f} = 0", np.abs(getattr(g, f)).max() / s2, tol)
    assert_below(f"{label}: A_big", abs(g.exposed_area[big] - 4 * PI * r_big ** 2) / s2, tol)
    assert_below(f"{label}: A_small", abs(g.exposed_area[small]) / s2, tol)
    vb, vs = ball_volume(r_big), ball_volume(r_small)
    assert_below(f"{label}: V_small", abs(g.volume[small] - 0.5 * vs) / r_big ** 3, tol)
    assert_below(f"{label}: V_big", abs(g.volume[big] - (vb - 0.5 * vs)) / r_big ** 3, tol)


def sphere_inside_ball_with_cutter():
    # S_0 lies inside B_1 (n ≥ 1 everywhere on it); B_2 cuts a cap off S_0 (n = 2 there).
    # B_2 is itself inside B_1, and B_0 cuts S_2.
    centres = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.0, 1.2]])
    radii = np.array([1.0, 3.0, 0.9])
    return centres, radii


def test_sphere_inside_ball_cut_by_third_ball_closed_form():
    """Nested pair made non-trivial by a third ball: Γ_10 (S_0 inside B_1) = Σ_P w(n_P) S_P =
    w(1)(−S_cap) + w(2) S_cap, Γ_20 = w(2) S_cap, A_0 = 0 (S_0 fully covered)."""
    centres, radii = sphere_inside_ball_with_cutter()
    g = compute_geometry(centres, radii)
    c = cos_cap(1.2, 1.0, 0.9)
    cap_vec = cap_vector(1.0, c, [0.0, 0.0, 1.0])
    assert g.pairs.tolist() == [[0, 1], [0, 2], [1, 2]]
    # measured: 2.2e-16 (Γ), 0 (A, E)
    tol = 1e-13
    label = "sphere inside ball + cutter"
    assert np.abs(cap_vec).max() > 0.1  # the expected Γ is far from zero
    assert_below(f"{label}: Gamma_10", np.abs(g.gamma_ji[pair_row(g, 0, 1)]
                                             - (w(2) - w(1)) * cap_vec).max(), tol)
    assert_below(f"{label}: Gamma_20", np.abs(g.gamma_ji[pair_row(g, 0, 2)]
                                             - w(2) * cap_vec).max(), tol)
    assert_below(f"{label}: A_0", abs(g.exposed_area[0]), tol)
    assert_below(f"{label}: E_0", np.abs(g.exposed_vector[0]).max(), tol)


@pytest.mark.parametrize("case", ["sphere inside ball + cutter", "ratio 10 nested + cutter"])
def test_nested_with_cutter_matches_reference(case):
    if case == "sphere inside ball + cutter":
        centres, radii = sphere_inside_ball_with_cutter()
    else:
        # B_1 (r = 1) deep inside B_0 (r = 10); B_2 (r = 0.5) cuts S_1 and lies inside B_0
        centres = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 5.0], [3.5, 4.0, 5.8]])
        radii = np.array([10.0, 1.0, 0.5])
    g = compute_geometry(centres, radii)
    # measured max over fields: 9.5e-15 (sphere inside ball), 9.1e-15 (ratio 10), both on A
    assert_matches_reference(case, g, centres, radii)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_externally_tangent_balls_are_not_a_pair(axis):
    """d = r_i + r_j exactly (representable): no pair, whole spheres exposed, whole balls."""
    centres = np.zeros((2, 3))
    centres[1, axis] = 1.5
    radii = np.array([1.0, 0.5])
    g = compute_geometry(centres, radii)
    assert g.pairs.shape == (0, 2)
    assert g.neighbour_count.tolist() == [0, 0]
    # measured 0 (single sphere: closed form evaluated directly)
    np.testing.assert_allclose(g.exposed_area, 4 * PI * radii ** 2, rtol=1e-14, atol=0)
    np.testing.assert_allclose(g.volume, ball_volume(radii), rtol=1e-14, atol=0)
    assert np.abs(g.exposed_vector).max() < 1e-14


# =========================================================================== degenerate circles

U = unit([1.0, -1.0, 0.5])
PERP = unit(np.cross(U, [0.0, 0.0, 1.0]))
ROT = random_rotation(np.random.default_rng(5))


def identical_circles(direction=U, tilt=0.0):
    """S_0 (r = 1) and two neighbours on one ray whose caps share the circle h = 0.5:
    ball 1 at distance 1 (r = 1), ball 2 at distance 1.5 with (1.5² + 1 − r²)/3 = 0.5.
    ``tilt`` moves ball 2 off the ray (perpendicular), making the circles nearly identical."""
    direction = unit(direction)
    perp = unit(np.cross(direction, [0.3, 0.2, 1.0]))
    centres = np.array([[0.0, 0.0, 0.0], direction, 1.5 * direction + tilt * perp])
    return centres, np.array([1.0, 1.0, math.sqrt(1.75)])


def complementary_circles(direction=U, d=0.8, tilt=0.0):
    """Neighbours at ±d along one axis with r² = d² + 1: both cut the great circle h = 0."""
    direction = unit(direction)
    perp = unit(np.cross(direction, [0.3, 0.2, 1.0]))
    rj = math.sqrt(d * d + 1.0)
    centres = np.array([[0.0, 0.0, 0.0], d * direction, -d * direction + tilt * perp])
    return centres, np.array([1.0, rj, rj])


def triple_point_circles():
    """Three caps of cos α = 1/√3 on orthogonal axes: their circles all pass through the point
    (1, 1, 1)/√3 (rotated); equal radii 1 so d = 2 cos α."""
    d = 2.0 / math.sqrt(3.0)
    centres = np.array([[0.0, 0.0, 0.0], [d, 0.0, 0.0], [0.0, d, 0.0], [0.0, 0.0, d]]) @ ROT.T
    return np.ascontiguousarray(centres), np.ones(4)


def tangent_circles(d=1.0):
    """Three 45° caps on orthogonal axes (rotated): pairwise tangent circles on S_0. Neighbour
    radius from cos α = (d² + 1 − r²)/(2d) = √½; the neighbours overlap each other."""
    rj = math.sqrt(d * d + 1.0 - 2.0 * d * math.sqrt(0.5))
    centres = np.array([[0.0, 0.0, 0.0], [d, 0.0, 0.0], [0.0, d, 0.0], [0.0, 0.0, d]]) @ ROT.T
    return np.ascontiguousarray(centres), np.array([1.0, rj, rj, rj])


@pytest.mark.parametrize("direction", [[0.0, 0.0, 1.0], U], ids=["axis", "oblique"])
def test_identical_circles_closed_form(direction):
    """Two caps on one circle: n = 2 on the cap, so Γ_10 = Γ_20 = w(2) S_cap and
    A_0 = 4π − cap, E_0 = −S_cap."""
    centres, radii = identical_circles(direction)
    u = unit(direction)
    g = compute_geometry(centres, radii)
    cap_vec = cap_vector(1.0, 0.5, u)
    # measured: 3.9e-16 (Γ), 0 (A), 4.4e-16 (E)
    tol = 1e-13
    label = "identical circles"
    for j in (1, 2):
        assert_below(f"{label}: Gamma_j0", np.abs(g.gamma_ji[pair_row(g, 0, j)]
                                                  - w(2) * cap_vec).max(), tol)
    assert_below(f"{label}: A_0", abs(g.exposed_area[0] - (4 * PI - cap_area(1.0, 0.5))), tol)
    assert_below(f"{label}: E_0", np.abs(g.exposed_vector[0] + cap_vec).max(), tol)


@pytest.mark.parametrize("direction", [[1.0, 0.0, 0.0], U], ids=["axis", "oblique"])
def test_complementary_circles_closed_form(direction):
    """Two complementary hemispheres: n = 1 everywhere on S_0, Γ_j0 = w(1) S_hemisphere(±u),
    nothing exposed."""
    centres, radii = complementary_circles(direction)
    u = unit(direction)
    g = compute_geometry(centres, radii)
    hemi = cap_vector(1.0, 0.0, u)  # π u
    # measured: 2.2e-16 (Γ), 0 (A, E)
    tol = 1e-13
    label = "complementary circles"
    gamma_10 = g.gamma_ji[pair_row(g, 0, 1)]   # on S_0 inside B_1
    gamma_20 = g.gamma_ji[pair_row(g, 0, 2)]
    assert_below(f"{label}: Gamma_10", np.abs(gamma_10 - w(1) * hemi).max(), tol)
    assert_below(f"{label}: Gamma_20", np.abs(gamma_20 + w(1) * hemi).max(), tol)
    assert_below(f"{label}: A_0", abs(g.exposed_area[0]), tol)
    assert_below(f"{label}: E_0", np.abs(g.exposed_vector[0]).max(), tol)


def test_tangent_circles_closed_form():
    """Three pairwise tangent 45° caps: disjoint, n = 1 on each, Γ_j0 = w(1) S_cap_j,
    A_0 = 4π − 3 cap."""
    centres, radii = tangent_circles()
    g = compute_geometry(centres, radii)
    c = math.sqrt(0.5)
    # measured: 1.1e-16 (Γ), 1.8e-15 (A), 4.4e-16 (E)
    tol = 1e-13
    label = "tangent circles"
    e_sum = np.zeros(3)
    for j in (1, 2, 3):
        cap_vec = cap_vector(1.0, c, unit(centres[j]))
        e_sum += cap_vec
        assert_below(f"{label}: Gamma_j0", np.abs(g.gamma_ji[pair_row(g, 0, j)]
                                                  - w(1) * cap_vec).max(), tol)
    assert_below(f"{label}: A_0", abs(g.exposed_area[0] - (4 * PI - 3 * cap_area(1.0, c))), tol)
    assert_below(f"{label}: E_0", np.abs(g.exposed_vector[0] + e_sum).max(), tol)


def test_triple_point_circles_exposed_area_closed_form():
    """Three caps whose circles meet in one point: the triple overlap has zero area, so
    A_0 = 4π − 3 cap + 3 lens (lens of two caps, spherical trigonometry)."""
    centres, radii = triple_point_circles()
    g = compute_geometry(centres, radii)
    alpha = math.acos(1.0 / math.sqrt(3.0))
    expected = 4 * PI - 3 * cap_area(1.0, math.cos(alpha)) + 3 * lens_area(alpha, alpha, PI / 2)
    # measured 0 (to the last bit)
    assert_below("triple point: A_0", abs(g.exposed_area[0] - expected), 1e-13)


DEGENERATE = {
    "identical (axis)": lambda: identical_circles([0.0, 0.0, 1.0]),
    "identical (oblique)": lambda: identical_circles(U),
    "complementary (axis)": lambda: complementary_circles([1.0, 0.0, 0.0]),
    "complementary (oblique)": lambda: complementary_circles(U),
    "triple point": triple_point_circles,
    "tangent": tangent_circles,
    "triple points (2x2x2 lattice r=1)": lambda: lattice(2, 1.0),
}

#: The degenerate configurations plus a bigger lattice (triple points, no tangent pairs),
#: for the perturbation tests.
PERTURBATION_CASES = DEGENERATE | {"lattice 3x3x3 r=0.9": lambda: lattice(3, 0.9)}


@functools.lru_cache(maxsize=None)
def _reference(case, eps, seed):
    centres, radii = _perturbed(case, eps, seed)
    return reference_geometry(centres, radii)


def _perturbed(case, eps, seed):
    centres, radii = PERTURBATION_CASES[case]()
    if eps:
        centres = centres + eps * np.random.default_rng(seed).uniform(-1.0, 1.0, centres.shape)
    return np.ascontiguousarray(centres), radii


@pytest.mark.parametrize("case", list(DEGENERATE))
def test_degenerate_configuration_matches_reference(case):
    centres, radii = _perturbed(case, 0.0, 0)
    g = compute_geometry(centres, radii)
    # measured max over fields and cases: 1.6e-14 r² (exposed area of the triple point)
    assert_matches_reference(f"degenerate {case}", g, centres, radii, _reference(case, 0.0, 0))


# --------------------------------------------------------------------------- perturbations

PERTURBED = []
for _case in PERTURBATION_CASES:
    for _eps in (1e-9, 1e-12):
        PERTURBED.append(pytest.param(_case, _eps))


@pytest.mark.parametrize("case, eps", PERTURBED)
def test_near_degenerate_perturbation_is_accurate_and_continuous(case, eps):
    """Jitter every centre by ≤ eps: the result must (a) still match the reference to 1e-11 r²
    and (b) differ from the unperturbed result by O(eps) (degeneracies are exact limits)."""
    seed = 3
    centres0, radii = _perturbed(case, 0.0, 0)
    centres, _ = _perturbed(case, eps, seed)
    g0 = compute_geometry(centres0, radii)
    g = compute_geometry(centres, radii)
    # (a) measured ≤ 6.4e-13 r² (identical circles, oblique, tilt 1e-12); ≤ 2.6e-13 otherwise
    assert_matches_reference(f"perturbed {case} {eps:g}", g, centres, radii,
                             _reference(case, eps, seed))
    # (b) measured |g − g0| / eps ≤ 6.1 (the reference gives ≤ 18 on similar cases); bound 1e3
    assert g.pairs.tolist() == g0.pairs.tolist()
    jump = max(float(np.abs(getattr(g, f) - getattr(g0, f)).max()) for f in FIELDS)
    assert_below(f"perturbed {case} {eps:g}: |g - g0| / eps", jump / eps, 1e3)


# =========================================================================== lattices


@pytest.mark.parametrize("ratio", [0.9, 1.0, 1.2])
def test_lattice_3x3x3_matches_reference(ratio):
    centres, radii = lattice(3, ratio)
    g = compute_geometry(centres, radii)
    # measured max over fields: 1.1e-14 (0.9), 6.7e-15 (1.0), 8.6e-15 (1.2)
    assert_matches_reference(f"lattice 3x3x3 r={ratio}", g, centres, radii)


def test_jittered_lattice_with_variable_radii_matches_reference():
    centres, radii = lattice(3, 1.0, jitter=0.15, seed=7)
    radii = np.random.default_rng(7).uniform(0.9, 1.3, len(radii))
    g = compute_geometry(centres, radii)
    # measured max over fields: 1.2e-14 r_max²
    assert_matches_reference("jittered lattice", g, centres, radii)


@pytest.mark.parametrize("ratio, n", [(0.9, 3), (1.0, 3), (1.2, 5)])
def test_lattice_centre_volume_is_cell_volume(ratio, n):
    """Every ball covering B_centre is within 2r of it and present in the n^3 lattice, so the
    centre particle is that of the infinite lattice: V = Δx³ = 1, fully covered (A = 0, E = 0)."""
    centres, radii = lattice(n, ratio)
    g = compute_geometry(centres, radii)
    k = lattice_index(n, n // 2, n // 2, n // 2)
    # measured |V − 1| ≤ 1.3e-15; A, E exactly 0
    assert_below("lattice centre: V - 1", abs(g.volume[k] - 1.0), 1e-13)
    assert_below("lattice centre: A", abs(g.exposed_area[k]), 1e-13)
    assert_below("lattice centre: E", np.abs(g.exposed_vector[k]).max(), 1e-13)
    assert g.neighbour_count[k] == {0.9: 26, 1.0: 26, 1.2: 56}[ratio]


@pytest.mark.parametrize("ratio", [0.9, 1.0, 1.2])
def test_lattice_10x10x10_identities(ratio):
    n = 10
    centres, radii = lattice(n, ratio)
    g = compute_geometry(centres, radii)
    # measured: closure 1.5e-15, |Σ E| 2.4e-18 (of Σ 4πr²), ΣV − union 7.3e-16 (of ΣV),
    # B from pairs 9.3e-16; interior |V − 1| 1.6e-15, interior A, E exactly 0
    for name, err in identities(g, centres, radii).items():
        assert_below(f"lattice 10^3: {name}", err, 1e-12)
    interior = np.zeros((n, n, n), bool)
    interior[2:-2, 2:-2, 2:-2] = True  # all lattice points within 2r ≤ 2.4 present
    interior = interior.ravel()
    assert_below("lattice 10^3: interior V - 1", np.abs(g.volume[interior] - 1.0).max(), 1e-13)
    assert_below("lattice 10^3: interior A", np.abs(g.exposed_area[interior]).max(), 1e-13)
    assert_below("lattice 10^3: interior E", np.abs(g.exposed_vector[interior]).max(), 1e-13)
    assert np.all(g.neighbour_count[interior] == {0.9: 26, 1.0: 26, 1.2: 56}[ratio])
    assert np.array_equal(np.bincount(g.pairs.ravel(), minlength=n ** 3), g.neighbour_count)
    assert np.all(g.volume > 0)


# =========================================================================== invariances


def nested_cluster():
    """Random cluster plus balls nested in others and a coincident centre (different radius)."""
    centres, radii = random_cluster(30, seed=11, max_ratio=10.0)
    big = int(np.argmax(radii))
    extra_c = [centres[big], centres[big] + 0.3 * radii[big] * unit([1.0, 2.0, 3.0])]
    extra_r = [0.5 * radii[big], 0.2 * radii[big]]
    return (np.ascontiguousarray(np.vstack([centres, extra_c])),
            np.ascontiguousarray(np.concatenate([radii, extra_r])))


INVARIANCE_CASES = {
    "random cluster": lambda: random_cluster(40, seed=2, max_ratio=10.0),
    "nested cluster": nested_cluster,
    "lattice r=0.9": lambda: lattice(5, 0.9),
    "lattice r=1.2": lambda: lattice(5, 1.2),
    "lattice r=1.0": lambda: lattice(5, 1.0),
}

def assert_same_geometry(label, g0, g1, rot=np.eye(3), tol=1e-12, r_max=1.0):
    """g1 = g0 rotated by rot: particle quantities first, then the pair list and pair vectors;
    tol relative to r_max² (r_max³ for volumes)."""
    scale = r_max ** 2
    for f in ("boundary", "exposed_vector"):
        assert_below(f"{label}: {f}", np.abs(getattr(g1, f) - getattr(g0, f) @ rot.T).max()
                     / scale, tol)
    assert_below(f"{label}: exposed_area", np.abs(g1.exposed_area - g0.exposed_area).max()
                 / scale, tol)
    assert_below(f"{label}: volume", np.abs(g1.volume - g0.volume).max() / scale / r_max, tol)
    # exactly tangent balls may become a pair (or stop being one) by round-off; such a pair
    # must carry no interaction, the others must match
    rows0 = {tuple(p): k for k, p in enumerate(g0.pairs.tolist())}
    rows1 = {tuple(p): k for k, p in enumerate(g1.pairs.tolist())}
    for only, g in ((set(rows0) - set(rows1), g0), (set(rows1) - set(rows0), g1)):
        rows = rows0 if g is g0 else rows1
        for p in only:
            assert_below(f"{label}: tangent pair {p}", np.abs(g.delta[rows[p]]).max()
                         / scale, tol)
    common = sorted(set(rows0) & set(rows1))
    k0 = [rows0[p] for p in common]
    k1 = [rows1[p] for p in common]
    for f in ("gamma_ij", "gamma_ji", "delta"):
        assert_below(f"{label}: {f}", np.abs(getattr(g1, f)[k1] - getattr(g0, f)[k0] @ rot.T
                                             ).max(initial=0) / scale, tol)


@pytest.mark.parametrize("case", [c for c in INVARIANCE_CASES if c != "lattice r=1.0"])
def test_translation_invariance(case):
    centres, radii = INVARIANCE_CASES[case]()
    g0 = compute_geometry(centres, radii)
    g1 = compute_geometry(centres + np.array([3.7, -12.1, 0.35]), radii)
    # measured 5.2e-15 r_max² (max over cases)
    assert_same_geometry("translation", g0, g1, r_max=float(radii.max()))


@pytest.mark.parametrize("case", list(INVARIANCE_CASES))
def test_rotation_invariance(case):
    centres, radii = INVARIANCE_CASES[case]()
    rot = random_rotation(np.random.default_rng(42))
    g0 = compute_geometry(centres, radii)
    g1 = compute_geometry(np.ascontiguousarray(centres @ rot.T), radii)
    # measured 1.2e-14 r_max² (max over the cases; the r = Δx lattice, whose balls 2Δx apart
    # are exactly tangent and overlap by round-off after the rotation, included)
    assert_same_geometry("rotation", g0, g1, rot, r_max=float(radii.max()))


@pytest.mark.parametrize("case", list(INVARIANCE_CASES))
def test_permutation_invariance(case):
    """Relabelling the balls relabels the result (pairs re-sorted, Γ_ij/Γ_ji swapped when the
    order of a pair flips, Δ changes sign)."""
    centres, radii = INVARIANCE_CASES[case]()
    n = len(radii)
    perm = np.random.default_rng(9).permutation(n)   # new ball k is old ball perm[k]
    g0 = compute_geometry(centres, radii)
    g1 = compute_geometry(np.ascontiguousarray(centres[perm]), np.ascontiguousarray(radii[perm]))
    r_max = float(radii.max())
    scale = r_max ** 2
    # measured 5.9e-15 r_max² (r_max³ for volumes)
    tol = 1e-12
    for f in ("boundary", "exposed_vector", "exposed_area", "volume"):
        assert_below(f"permutation: {f}", np.abs(getattr(g1, f) - getattr(g0, f)[perm]).max()
                     / scale / (r_max if f == "volume" else 1.0), tol)
    assert np.array_equal(g1.neighbour_count, g0.neighbour_count[perm])
    old_pairs = np.sort(perm[g1.pairs], axis=1)
    assert sorted(map(tuple, old_pairs.tolist())) == [tuple(p) for p in g0.pairs.tolist()]
    row0 = {tuple(p): k for k, p in enumerate(g0.pairs.tolist())}
    worst = 0.0
    for k, (a, b) in enumerate(perm[g1.pairs].tolist()):
        if a < b:
            r = row0[(a, b)]
            exp_ij, exp_ji, exp_d = g0.gamma_ij[r], g0.gamma_ji[r], g0.delta[r]
        else:
            r = row0[(b, a)]
            exp_ij, exp_ji, exp_d = g0.gamma_ji[r], g0.gamma_ij[r], -g0.delta[r]
        worst = max(worst, np.abs(g1.gamma_ij[k] - exp_ij).max(),
                    np.abs(g1.gamma_ji[k] - exp_ji).max(), np.abs(g1.delta[k] - exp_d).max())
    assert_below("permutation: pair vectors", worst / scale, tol)


def test_results_bitwise_independent_of_thread_count():
    available = numba.config.NUMBA_NUM_THREADS
    if available < 2:
        pytest.skip("numba has a single thread on this machine")
    centres, radii = lattice(8, 1.0, jitter=0.05, seed=3)
    radii = radii * np.random.default_rng(0).uniform(0.9, 1.3, len(radii))
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        g1 = compute_geometry(centres, radii)
        numba.set_num_threads(min(available, 4))
        g2 = compute_geometry(centres, radii)
    finally:
        numba.set_num_threads(before)
    for f in FIELDS + ("pairs", "neighbour_count"):
        np.testing.assert_array_equal(getattr(g1, f), getattr(g2, f), err_msg=f)


def test_non_contiguous_input_gives_the_same_result():
    centres, radii = random_cluster(20, seed=4, max_ratio=10.0)
    big_c = np.zeros((20, 6))
    big_c[:, ::2] = centres
    big_r = np.repeat(radii, 2)
    g0 = compute_geometry(centres, radii)
    g1 = compute_geometry(big_c[:, ::2], big_r[::2])
    for f in FIELDS + ("pairs",):
        np.testing.assert_array_equal(getattr(g1, f), getattr(g0, f), err_msg=f)


# =========================================================================== input validation


@pytest.mark.parametrize("centres, radii, match", [
    (np.array([[0.0, 0, 0], [1, 0, 0], [2, np.nan, 0]]), np.ones(3),
     r"centres.*index 2"),
    (np.array([[0.0, 0, 0], [np.inf, 0, 0], [2, 0, 0]]), np.ones(3),
     r"centres.*index 1"),
    (np.zeros((3, 3)) + [[0], [1], [2]], np.array([1.0, np.nan, np.inf]),
     r"radii.*index 1"),
    (np.zeros((3, 3)) + [[0], [1], [2]], np.array([1.0, 1.0, 0.0]),
     r"radii.*index 2"),
    (np.zeros((3, 3)) + [[0], [1], [2]], np.array([-1.0, 1.0, 0.0]),
     r"radii.*index 0"),
    (np.zeros((3, 2)), np.ones(3), r"centres.*shape"),
    (np.zeros(3), np.ones(1), r"centres.*shape"),
    (np.zeros((3, 3)), np.ones((3, 1)), r"radii.*shape"),
    (np.zeros((3, 3)) + [[0], [1], [2]], np.ones(2), r"radii.*length"),
    (np.zeros((3, 3), np.float32), np.ones(3), r"centres.*float64"),
    (np.zeros((3, 3)), np.ones(3, np.int64), r"radii.*float64"),
    ([["a", "b", "c"]], [1.0], r"centres"),
])
def test_bad_input_raises_value_error_naming_argument_and_index(centres, radii, match):
    with pytest.raises(ValueError, match=match):
        compute_geometry(centres, radii)


def test_identical_balls_raise_value_error_naming_both_indices():
    centres = np.array([[0.0, 0, 0], [1, 0, 0], [5, 5, 5], [1, 0, 0], [0.5, 0, 0]])
    radii = np.array([1.0, 1.0, 1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match=r"\b1\b.*\b3\b.*identical"):
        compute_geometry(centres, radii)
    radii[3] = 1.1  # same centre, different radius: nested, fine
    g = compute_geometry(centres, radii)
    assert g.pairs.shape[0] > 0


def test_empty_and_single_ball():
    g = compute_geometry(np.zeros((0, 3)), np.zeros(0))
    assert g.pairs.shape == (0, 2) and g.gamma_ij.shape == (0, 3) and g.volume.shape == (0,)
    assert g.boundary.shape == (0, 3) and g.neighbour_count.shape == (0,)
    g = compute_geometry(np.array([[1.0, 2.0, 3.0]]), np.array([2.0]))
    assert g.pairs.shape == (0, 2) and g.neighbour_count.tolist() == [0]
    np.testing.assert_allclose(g.exposed_area, [16 * PI], rtol=1e-15)
    np.testing.assert_allclose(g.volume, [32 * PI / 3], rtol=1e-15)
    assert np.all(g.exposed_vector == 0) and np.all(g.boundary == 0)


# =========================================================================== regressions
# Each test below failed before the fix it documents, with a minimal input.


def test_nearly_coincident_equal_balls_closed_form():
    d = 1e-6
    centres = np.array([[0.0, 0.0, 0.0], [d, 0.0, 0.0]])
    radii = np.array([1.0, 1.0])
    g = compute_geometry(centres, radii)
    # the reference gets 7e-15 here (tests/test_reference.py covers d = 1e-9)
    expected_a = cap_area(1.0, -d / 2)   # h = d/2 exactly for equal radii
    assert np.abs(g.exposed_area - expected_a).max() < 1e-12
    expected_v = ball_volume(1.0) - 0.5 * lens_volume(d, 1.0, 1.0)
    assert np.abs(g.volume - expected_v).max() < 1e-12


def test_equal_balls_a_rounding_error_apart_keep_their_volume():
    centres = np.array([[0.0, 0.0, 0.0], [1e-17, 0.0, 0.0]])
    radii = np.array([1.0, 1.0])
    g = compute_geometry(centres, radii)
    # limit d → 0+: each sphere half exposed, each particle half the (common) ball
    np.testing.assert_allclose(g.exposed_area, [2 * PI, 2 * PI], rtol=1e-12)
    np.testing.assert_allclose(g.volume, [2 * PI / 3, 2 * PI / 3], rtol=1e-12)


def test_balls_closer_than_underflow_give_result_or_value_error():
    centres = np.array([[0.0, 0.0, 0.0], [1e-170, 0.0, 0.0]])
    radii = np.array([1.0, 1.0])
    try:
        g = compute_geometry(centres, radii)
    except ValueError:
        return
    np.testing.assert_allclose(g.volume.sum(), 4 * PI / 3, rtol=1e-12)


@pytest.mark.parametrize("builder", [identical_circles, complementary_circles],
                         ids=["identical", "complementary"])
def test_nearly_identical_circles_keep_closure(builder):
    # measured for the exact case (tilt 0): closure 4.4e-16; tilted: 1.1e-5 (tilt 2e-12)
    for tilt in (2e-12, 1e-11, 1e-10, 1e-9):
        centres, radii = builder(tilt=tilt)
        g = compute_geometry(centres, radii)
        g0 = compute_geometry(*builder())
        assert np.abs(g.boundary - g.exposed_vector).max() < 1e-12
        # continuity: a tilt moves the balls by `tilt`, the result must move by O(tilt)
        assert max(np.abs(getattr(g, f) - getattr(g0, f)).max() for f in FIELDS) < 1e3 * tilt


def test_rounding_overlap_tiny_cap_keeps_closure():
    r = np.nextafter(1.0, 2.0)   # balls 0 and 1 (2 apart) overlap by 4.4e-16
    centres = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    radii = np.full(3, r)
    g = compute_geometry(centres, radii)
    assert g.pairs.tolist() == [[0, 1], [0, 2], [1, 2]]
    # the reference keeps closure to 3.6e-15 here
    assert np.abs(g.boundary - g.exposed_vector).max() < 1e-12


def test_jittered_lattice_at_tangent_spacing_keeps_closure():
    centres, radii = lattice(6, 1.0, jitter=1e-12, seed=0)
    g = compute_geometry(centres, radii)
    assert np.abs(g.boundary - g.exposed_vector).max() < 1e-12


def test_tangent_circles_through_a_triple_point_keep_closure():
    centres = np.array([[1.5, 0.0, 2.0], [0.5, 0.0, 0.0], [2.5, 0.0, 0.0], [0.0, 0.0, 1.5]])
    radii = np.array([2.5, 0.5, 2.5, 1.5])
    g = compute_geometry(centres, radii)
    assert np.abs(g.boundary - g.exposed_vector).max() < 1e-12 * 2.5 ** 2


# =========================================================================== neighbour search


def _owner(nb):
    return np.repeat(np.arange(len(nb.start) - 1), np.diff(nb.start))


def _check_neighbour_list(nb, centres, radii):
    expected = brute_force_pairs(centres, radii).reshape(-1, 2)
    assert nb.pairs.tolist() == expected.tolist()
    owner = _owner(nb)
    assert len(nb.index) == 2 * len(nb.pairs)
    assert np.array_equal(nb.index[nb.reverse], owner)          # the entry j→i points back to i
    assert np.array_equal(nb.reverse[nb.reverse], np.arange(len(nb.index)))
    assert np.all(nb.index != owner)
    for i in range(len(radii)):                                 # each list sorted and complete
        row = nb.index[nb.start[i]:nb.start[i + 1]]
        assert np.all(np.diff(row) > 0)
        mine = expected[(expected[:, 0] == i) | (expected[:, 1] == i)]
        assert row.tolist() == sorted(mine.sum(axis=1) - i)


@pytest.mark.parametrize("seed", range(8))
def test_find_neighbours_matches_brute_force_random(seed):
    n = [2, 5, 30, 100, 300, 60, 150, 17][seed]
    centres, radii = random_cluster(n, seed=100 + seed, max_ratio=10.0)
    _check_neighbour_list(find_neighbours(centres, radii), centres, radii)


def test_find_neighbours_in_several_chunks():
    """The single-pass search fills its scratch in chunks of at most _CHUNK_ENTRIES candidate
    slots; a jittered 20³ lattice at r/Δx = 1.2 needs more than twice that, and its lists are
    those of the brute force, row by row."""
    from fvpm.neighbours import cell_list
    from fvpm.particles import cubic_lattice

    centres, radii = cubic_lattice(20, 1.0, 1.2, jitter=0.1, seed=9)
    box = np.zeros(3)
    origin, edges, dims = cell_list._grid(centres, radii, box)
    ids = cell_list._cell_ids(centres, origin, edges, dims, box)
    cell_start = np.concatenate([[0], np.cumsum(np.bincount(ids, minlength=int(np.prod(dims))))])
    slots = sum(cell_list._bound(i, centres, origin, edges, dims, box, cell_start)
                for i in range(len(radii)))
    assert slots > 2 * cell_list._CHUNK_ENTRIES
    nb = find_neighbours(centres, radii)
    assert np.array_equal(nb.index[nb.reverse], _owner(nb))
    for lo in range(0, len(radii), 200):
        d = centres[lo:lo + 200, None, :] - centres[None, :, :]
        near = np.einsum("abk,abk->ab", d, d) < (radii[lo:lo + 200, None] + radii[None, :]) ** 2
        near[np.arange(near.shape[0]), np.arange(lo, lo + near.shape[0])] = False
        for a in range(near.shape[0]):
            i = lo + a
            assert np.array_equal(nb.index[nb.start[i]:nb.start[i + 1]], np.flatnonzero(near[a]))


def test_find_neighbours_nested_and_coincident_centres():
    centres, radii = random_cluster(50, seed=5, max_ratio=10.0)
    centres[10:20] = centres[0]                         # coincident centres
    radii[10:20] = radii[0] * np.linspace(0.05, 3.0, 10)  # different radii: nested
    _check_neighbour_list(find_neighbours(centres, radii), centres, radii)


def test_find_neighbours_exact_tangency_and_integer_ties():
    # integer lattice, r = 1: neighbours at distance 2 are tangent (not pairs), < 2 are pairs
    centres, radii = lattice(5, 1.0)
    nb = find_neighbours(centres, radii)
    _check_neighbour_list(nb, centres, radii)
    assert np.diff(nb.start).max() == 26


def test_find_neighbours_sparse_and_far_apart():
    centres = np.array([[0.0, 0, 0], [1e6, 0, 0], [1e6 + 1, 0, 0], [-3e5, 2e5, 7.0]])
    radii = np.array([1.0, 1.0, 0.2, 5.0])
    nb = find_neighbours(centres, radii)
    assert nb.pairs.tolist() == [[1, 2]]
    _check_neighbour_list(nb, centres, radii)


@pytest.mark.parametrize("n", [0, 1])
def test_find_neighbours_empty_and_single(n):
    centres, radii = np.zeros((n, 3)), np.ones(n)
    nb = find_neighbours(centres, radii)
    assert nb.start.tolist() == [0] * (n + 1)
    assert nb.index.shape == (0,) and nb.reverse.shape == (0,) and nb.pairs.shape == (0, 2)
    assert nb.counts.tolist() == [0] * n


# --------------------------------------------------------------------------- reference point


def _pole_reference(u, h_over_r):
    """The documented rule of the pole search, one candidate at a time in numpy: the first
    candidate with the largest margin min_c |p̂·u_c − h_c/r|, stopping at the first with
    POLE_MARGIN_GOOD; the dense set only where the first set's best is below
    POLE_MARGIN_FALLBACK."""
    from fvpm.constants import POLE_MARGIN_FALLBACK, POLE_MARGIN_GOOD
    from fvpm.geometry.sphere import N_POLES_FIRST, POLE_CANDIDATES

    best, choice = -1.0, np.array([0.0, 0.0, 1.0])
    for lo, hi in ((0, N_POLES_FIRST), (N_POLES_FIRST, POLE_CANDIDATES.shape[1])):
        if lo > 0 and best >= POLE_MARGIN_FALLBACK:
            break
        for k in range(lo, hi):
            p = POLE_CANDIDATES[:, k]
            margin = np.abs(p[0] * u[:, 0] + p[1] * u[:, 1] + p[2] * u[:, 2] - h_over_r).min()
            margin = min(margin, 2.0)
            if margin > best:
                best, choice = margin, p
                if best >= POLE_MARGIN_GOOD:
                    return choice, best
    return choice, best


@pytest.mark.parametrize("nc,seed", [(3, 0), (12, 1), (56, 2), (56, 3), (400, 4), (1500, 5)])
def test_pole_search_is_the_one_candidate_at_a_time_rule(nc, seed):
    """The blocked, vectorised search (fvpm.geometry.sphere._best_pole) chooses bit for bit
    what the rule gives: few circles (a good candidate early), a lattice-like 56, and crowded
    spheres that fall back to the dense set."""
    from fvpm.geometry.sphere import POLE_CANDIDATES, _choose_pole

    rng = np.random.default_rng(seed)
    u = rng.normal(size=(nc, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    r = 1.3
    h = r * rng.uniform(-0.2, 0.9, nc)
    frame = np.zeros((nc, 18))
    frame[:, 0:3] = u
    frame[:, 9] = h
    px, py, pz, margin = _choose_pole(nc, r, frame, POLE_CANDIDATES)
    choice, best = _pole_reference(u, h / r)
    assert (px, py, pz) == tuple(choice) and margin == best


def test_relabelled_pairs_are_the_lexsorted_pairs_bit_for_bit():
    """fvpm.geometry.pairs.relabelled_pairs (compute_geometry's return to the caller's order)
    against a numpy reference of the same rule: the pairs (min, max) of the new labels in
    lexicographic order, the vectors of swapped pairs exchanged (Γ) or negated (d, Δ, the
    surface gradient), with the signs of zeros kept."""
    from fvpm.domain import Domain
    from fvpm.geometry import geometry_in_order
    from fvpm.geometry.pairs import relabelled_pairs
    from fvpm.particles import cubic_lattice

    rng = np.random.default_rng(8)
    centres, radii = cubic_lattice(6, 1.0, 1.2, jitter=0.2, seed=8)
    radii = radii * (1.0 + 0.1 * rng.uniform(size=len(radii)))
    g = geometry_in_order(centres, radii, Domain.open())
    pd = g.pair_data
    perm = rng.permutation(len(radii))
    a, b = perm[pd.first], perm[pd.second]
    swap = a > b
    i, j = np.minimum(a, b), np.maximum(a, b)
    order = np.lexsort((j, i))
    sw = swap[order, None]
    sgn = np.where(sw, -1.0, 1.0)
    ref = (i[order], j[order], sgn * pd.disp[order],
           np.where(sw, pd.gamma_ji[order], pd.gamma_ij[order]),
           np.where(sw, pd.gamma_ij[order], pd.gamma_ji[order]), sgn * pd.delta[order],
           pd.area[order], sgn * pd.surface_gradient[order])
    for got, want in zip(relabelled_pairs(pd, perm), ref):
        assert np.array_equal(got, want) and np.array_equal(np.signbit(got), np.signbit(want))
