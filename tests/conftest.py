"""Shared helpers for the geometry tests: closed forms, configuration builders, comparisons.

Nothing here calls the code under test; the builders only make input arrays and the closed
forms are textbook formulas (spherical caps, the lens of two balls).
"""

import math
import os

import numba
import numpy as np
import pytest

PI = math.pi

#: Fields that compute_geometry and reference_geometry both return (besides ``pairs``).
FIELDS = ("gamma_ij", "gamma_ji", "delta", "boundary", "exposed_area", "exposed_vector",
          "volume")


# --------------------------------------------------------------------------- closed forms


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def w(n):
    """Top-hat weight 1/(n+1) − 1/n, n = number of OTHER balls covering a face."""
    return 1.0 / (n + 1) - 1.0 / n


def cos_cap(d, ri, rj):
    """cos of the angular radius of the cap of S_i inside B_j (centre distance d)."""
    return (d * d + (ri - rj) * (ri + rj)) / (2.0 * d * ri)


def cap_area(r, c):
    """Area of a cap of S (radius r) whose angular radius has cosine c."""
    return 2.0 * PI * r * r * (1.0 - c)


def cap_vector(r, c, u):
    """Area vector ∫ n̂ dA of that cap, axis u (unit)."""
    return PI * r * r * (1.0 - c * c) * np.asarray(u, dtype=float)


def circle_radius_sq(d, ri, rj):
    """Squared radius a² of the intersection circle of two spheres (Heron, no cancellation)."""
    return ((ri + rj + d) * (rj - ri + d) * (ri - rj + d) * (ri + rj - d)) / (4.0 * d * d)


def lens_volume(d, ri, rj):
    """Volume of B_i ∩ B_j for |ri − rj| < d < ri + rj: the two caps cut off by the plane of
    the intersection circle, heights t = r − h (h of each sphere without cancellation, so the
    formula stays accurate for d ≪ r)."""
    total = 0.0
    for a, b in ((ri, rj), (rj, ri)):
        t = a - (d * d + (a - b) * (a + b)) / (2.0 * d)
        total += PI * t * t * (3.0 * a - t) / 3.0
    return total


def ball_volume(r):
    return 4.0 / 3.0 * PI * np.asarray(r, dtype=float) ** 3


# --------------------------------------------------------------------------- builders


def lattice(n, ratio, jitter=0.0, seed=0, spacing=1.0):
    """n×n×n cubic lattice (spacing ``spacing``) of balls of radius ratio·spacing.

    ``jitter`` > 0 moves every centre by a uniform random offset in [−jitter, jitter]³
    (times the spacing), reproducibly from ``seed``. Centre index of a lattice point
    (a, b, c) is (a·n + b)·n + c.
    """
    ax = spacing * np.arange(n, dtype=np.float64)
    centres = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), axis=-1).reshape(-1, 3)
    centres = np.ascontiguousarray(centres)
    if jitter:
        rng = np.random.default_rng(seed)
        centres = centres + spacing * jitter * rng.uniform(-1.0, 1.0, centres.shape)
    return np.ascontiguousarray(centres), np.full(n ** 3, float(ratio) * spacing)


def lattice_index(n, a, b, c):
    return (a * n + b) * n + c


def random_cluster(n, seed, max_ratio=10.0, box=None, r_min=0.3):
    """n balls with log-uniform radii in [r_min, r_min·max_ratio], centres in a cube sized so
    that most balls overlap several others (reproducible from ``seed``)."""
    rng = np.random.default_rng(seed)
    radii = r_min * np.exp(rng.uniform(0.0, math.log(max_ratio), n))
    if box is None:
        box = 1.2 * float(np.cbrt(np.sum(radii ** 3)))
    centres = rng.uniform(0.0, box, (n, 3))
    return np.ascontiguousarray(centres), np.ascontiguousarray(radii)


def random_rotation(rng):
    """Proper rotation matrix (det +1), Haar-distributed."""
    q, rr = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(rr))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


# --------------------------------------------------------------------------- comparisons


def union_from_exposed(g, centres, radii):
    """⅓ Σ_i (r_i A_i + x_i·E_i): divergence theorem over the boundary of the union."""
    return float(np.sum(radii * g.exposed_area
                        + np.einsum("ij,ij->i", centres, g.exposed_vector)) / 3.0)


def field_errors(g, ref):
    """Max absolute difference per field between two geometry results (same pairs)."""
    assert g.pairs.tolist() == ref.pairs.tolist()
    return {f: float(np.abs(np.asarray(getattr(g, f)) - np.asarray(getattr(ref, f))).max(
        initial=0.0)) for f in FIELDS}


def scaled_field_errors(g, ref, r_max):
    """field_errors relative to r_max² (areas, area vectors) and r_max³ (volume)."""
    errs = field_errors(g, ref)
    return {f: e / r_max ** (3 if f == "volume" else 2) for f, e in errs.items()}


def max_field_error(g, ref):
    return max(field_errors(g, ref).values())


def boundary_from_pairs(g, n):
    """B_i = −Σ_j Δ_ij with Δ_ji = −Δ_ij, summed from the pair list (independent of g.boundary)."""
    b = np.zeros((n, 3))
    np.subtract.at(b, g.pairs[:, 0], g.delta)
    np.add.at(b, g.pairs[:, 1], g.delta)
    return b


def lens_area(a1, a2, g):
    """Area of the intersection of two caps (angular radii a1, a2, axes at angle g) on the unit
    sphere, by Gauss–Bonnet / spherical trigonometry (for crossing circles)."""
    tau1 = math.acos((math.cos(a2) - math.cos(a1) * math.cos(g)) / (math.sin(a1) * math.sin(g)))
    tau2 = math.acos((math.cos(a1) - math.cos(a2) * math.cos(g)) / (math.sin(a2) * math.sin(g)))
    kappa = math.acos((math.cos(g) - math.cos(a1) * math.cos(a2)) / (math.sin(a1) * math.sin(a2)))
    return 2 * PI - 2 * tau1 * math.cos(a1) - 2 * tau2 * math.cos(a2) - 2 * kappa


# --------------------------------------------------------------------------- walls: closed forms


def segment_area(rho, d):
    """Area of the part of a disc (radius rho) beyond a chord at distance d (|d| < rho) from
    its centre, on the side away from the centre for d > 0."""
    return rho * rho * math.acos(d / rho) - d * math.sqrt((rho - d) * (rho + d))


def disc_lens_area(d, r1, r2):
    """Area of the intersection of two discs (radii r1, r2, centre distance d)."""
    if d >= r1 + r2:
        return 0.0
    if d <= abs(r1 - r2):
        return PI * min(r1, r2) ** 2
    x1 = (d * d + (r1 - r2) * (r1 + r2)) / (2.0 * d)  # signed distance of the chord from c1
    return segment_area(r1, x1) + segment_area(r2, d - x1)


def disc_union_area(centres, radii):
    """Area of the union of discs, by Green's theorem over the arcs of each circle that lie in
    no other disc: ½ ∮ (x dy − y dx) = ½ Σ_arcs [ρ² Δt + ρ (c_x Δsin t − c_y Δcos t)].
    The covered angular intervals of circle k are exact (law of cosines); no quadrature."""
    centres = np.asarray(centres, dtype=float)
    total = 0.0
    for k, (ck, rk) in enumerate(zip(centres, radii)):
        covered = []
        for j, (cj, rj) in enumerate(zip(centres, radii)):
            if j == k:
                continue
            d = float(np.hypot(*(cj - ck)))
            if d + rk <= rj:
                covered = [(0.0, 2 * PI)]
                break
            if d >= rk + rj or d + rj <= rk:
                continue
            beta = math.acos((rk * rk + d * d - rj * rj) / (2.0 * rk * d))
            psi = math.atan2(cj[1] - ck[1], cj[0] - ck[0]) % (2 * PI)
            lo, hi = psi - beta, psi + beta
            for shift in (-2 * PI, 0.0, 2 * PI):
                a, b = max(lo + shift, 0.0), min(hi + shift, 2 * PI)
                if b > a:
                    covered.append((a, b))
        covered.sort()
        free, t = [], 0.0
        for a, b in covered:
            if a > t:
                free.append((t, a))
            t = max(t, b)
        if t < 2 * PI:
            free.append((t, 2 * PI))
        for t0, t1 in free:
            total += 0.5 * (rk * rk * (t1 - t0) + rk * (ck[0] * (math.sin(t1) - math.sin(t0))
                                                        - ck[1] * (math.cos(t1) - math.cos(t0))))
    return total


def block_on_floor(nx, ny, nz, ratio, jitter=0.0, seed=0):
    """nx×ny×nz lattice (spacing 1) of balls of radius ``ratio`` resting on the floor z = 0:
    the lowest row at h = Δx/2. Returns centres, radii and the floor as walls."""
    ax = [np.arange(k, dtype=float) for k in (nx, ny, nz)]
    centres = np.stack(np.meshgrid(*ax, indexing="ij"), axis=-1).reshape(-1, 3) + [0, 0, 0.5]
    if jitter:
        centres = centres + jitter * np.random.default_rng(seed).uniform(-1, 1, centres.shape)
    floor = (np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]))
    return np.ascontiguousarray(centres), np.full(len(centres), float(ratio)), floor


def mirror_images(centres, radii, walls, max_images=64):
    """The balls and all their images under the reflection group generated by the walls
    (orthogonal walls of a box corner, or a wedge of angle π/k). Returns (centres, radii,
    group order) with the original balls first, in their order.

    For walls bounding a chamber of such a group, |x − y| ≤ |x − g y| for x, y in the
    chamber, hence: the union of all images, cut by H, is the union of the balls cut by H,
    its volume is the images' union volume divided by the group order, and the exposed part
    of sphere i among the images is exactly the exposed part of S_i ∩ H among the balls."""
    points, normals = (np.asarray(a, dtype=float) for a in walls)
    maps = [(np.eye(3), np.zeros(3))]             # x -> M x + t
    frontier = list(maps)
    while frontier:
        new = []
        for m, t in frontier:
            for p, n in zip(points, normals):
                r = np.eye(3) - 2.0 * np.outer(n, n)
                cand = (r @ m, r @ t + 2.0 * np.dot(p, n) * n)
                if not any(np.allclose(cand[0], q[0], atol=1e-9)
                           and np.allclose(cand[1], q[1], atol=1e-9) for q in maps):
                    maps.append(cand)
                    new.append(cand)
        frontier = new
        assert len(maps) <= max_images, "walls do not generate a finite reflection group"
    c = np.concatenate([centres @ m.T + t for m, t in maps])
    return np.ascontiguousarray(c), np.tile(radii, len(maps)), len(maps)


# --------------------------------------------------------------------------- error bookkeeping
#
# ``assert_below(label, err, tol)`` asserts err < tol and, when the environment variable
# FVPM_MEASURE is set, keeps the largest err per label and prints the table at the end of the
# session (``FVPM_MEASURE=1 python -m pytest tests/test_geometry.py -q``). This is how the
# measured errors quoted next to every tolerance were obtained.

_MEASURED = {}
_RECORD = {"on": True}


@pytest.fixture(autouse=True)
def _skip_recording_in_xfail_tests(request):
    """Errors of known-defect (xfail) tests are not mixed into the measured table."""
    _RECORD["on"] = request.node.get_closest_marker("xfail") is None
    yield
    _RECORD["on"] = True


def assert_below(label, err, tol):
    err = float(err)
    if os.environ.get("FVPM_MEASURE") and _RECORD["on"]:
        old = _MEASURED.get(label)
        _MEASURED[label] = (max(err, old[0]) if old else err, tol)
    assert err < tol, f"{label}: error {err:.3g} >= tolerance {tol:.3g}"


def pytest_terminal_summary(terminalreporter):
    if _MEASURED:
        terminalreporter.write_line("measured errors (max over cases) / tolerance:")
        for label in sorted(_MEASURED):
            err, tol = _MEASURED[label]
            terminalreporter.write_line(f"  {label:60s} {err:9.2e} / {tol:8.1e}")


@pytest.fixture(scope="module")
def one_numba_thread():
    """Run a module's kernels on one numba thread. Results do not depend on the thread count
    (test_results_bitwise_independent_of_thread_count checks 1 vs several threads bitwise),
    and on a loaded machine the OpenMP parallel regions of many tiny calls cost ~20-70 ms
    each instead of ~1 ms, which would dominate the runtime."""
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(before)


# CI runs with CI=true: hypothesis then draws the same examples every run (derandomized), so a
# submission's result does not depend on luck; local runs keep exploring new examples.
from hypothesis import settings as _hyp_settings  # noqa: E402
from hypothesis import strategies as _st  # noqa: E402

_hyp_settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    _hyp_settings.load_profile("ci")


def bad_wall_inputs():
    """Two balls, two walls and the bad wall inputs with the message each must raise
    (argument, wall, particle named), shared by the reference and the kernel tests."""
    centres = np.array([[0.0, 0.0, 0.5], [1.0, 0.0, 0.8]])
    radii = np.array([1.0, 1.0])
    n2 = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    p2 = np.array([[0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    cases = [
        ((centres, radii, (p2, n2[:, :2])), "walls: normals must have shape"),
        ((centres, radii, (p2[:1], n2)), "walls: 1 points but 2 normals"),
        ((centres, radii, p2), "walls: must be a pair"),
        ((centres, radii, (p2, [[0, 0, 1.0], [0, 0, 0]])), "normal of wall 1 has length 0.0"),
        ((centres, radii, (p2, [[0, 0, 1.0 + 1e-9], [1.0, 0, 0]])), "normal of wall 0"),
        ((centres, radii, (p2, [[0, 0, 1.0], [np.nan, 0, 0]])), "normals of wall 1 is not fin"),
        ((centres, radii, ([[0, 0, 0], [0, np.inf, 0]], n2)), "points of wall 1 is not finite"),
        ((centres, radii, ([[0, 0, 0], [0.5, 0, 0]], n2)), "particle 0 lies on or behind wall 1"),
        ((centres, radii, ([[0, 0, 0.6], [-1, 0, 0]], [[0, 0, -1.0], [1.0, 0, 0]])),
         "particle 1 lies on or behind wall 0"),
        ((centres, radii, ([[0, 0, 0], [0, 0, 0]], [[0, 0, 1.0], [0, 0, 1.0]])), "walls 0 and 1 "),
        ((np.array([[0.0, np.nan, 0.5], [1.0, 0, 0.8]]), radii, (p2, n2)), "centres: non-fin"),
        ((centres, np.array([1.0, -1.0]), (p2, n2)), "radii: must be > 0"),
    ]
    return centres, radii, p2, n2, cases


@_st.composite
def balls_and_walls(draw, max_balls=4):
    """2–max_balls balls and 1–3 walls of random orientation, each wall at a random height
    below the lowest centre (so every centre is inside H and most balls are cut). A wall
    facing the way of an earlier one is dropped: two drawn normals can coincide (both
    defaulted to +z, or equal floats), and the same plane given twice is refused as input."""
    n = draw(_st.integers(2, max_balls))
    coords = _st.floats(-0.6, 0.6, allow_nan=False)
    centres = np.array([[draw(coords) for _ in range(3)] for _ in range(n)])
    radii = np.array([draw(_st.floats(0.5, 1.0)) for _ in range(n)])
    normals, points = [], []
    for _ in range(draw(_st.integers(1, 3))):
        v = np.array([draw(_st.floats(-1.0, 1.0)) for _ in range(3)])
        if np.linalg.norm(v) < 0.1:
            v = np.array([0.0, 0.0, 1.0])
        v = v / np.linalg.norm(v)
        if any(np.dot(v, u) > 1 - 1e-9 for u in normals):
            continue
        points.append((np.min(centres @ v) - draw(_st.floats(0.02, 0.8))) * v)
        normals.append(v)
    return centres, radii, (np.array(points), np.array(normals))


def one_and_two_threads(compute):
    """(compute() on one numba thread, compute() on two), the thread count restored after:
    for the tests that results do not depend on the number of threads."""
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = compute()
        numba.set_num_threads(min(numba.config.NUMBA_NUM_THREADS, 2))
        two = compute()
    finally:
        numba.set_num_threads(before)
    return one, two


def central_differences(fun, x, step):
    """∂fun/∂x by central differences in every coordinate of x (N, 3): fun returns a scalar
    or an array, the result has shape fun's shape + (N, 3)."""
    out = None
    for i in range(x.shape[0]):
        for k in range(x.shape[1]):
            up, down = x.copy(), x.copy()
            up[i, k] += step
            down[i, k] -= step
            d = (np.asarray(fun(up)) - np.asarray(fun(down))) / (2.0 * step)
            if out is None:
                out = np.zeros(d.shape + x.shape)
            out[..., i, k] = d
    return out
