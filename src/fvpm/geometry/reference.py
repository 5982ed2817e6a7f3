"""Slow, independent reference for the exact sphere geometry: latitude-by-latitude quadrature.

This module is the yardstick the fast arc kernel (:mod:`fvpm.geometry.sphere`) is tested
against. It shares no geometry code with it: no arcs, no Gauss–Bonnet, no area-vector line
integrals. Every quantity is a plain surface integral over the sphere S_i,

    Q = ∫_{S_i} f(n(p)) · [1 or n̂(p)] dA,

where n(p) is the number of balls OTHER than i whose open ball contains p (paper: σ⁺ = n,
σ⁻ = σ = n + 1, eq 15), and f is one of

* w(n)·1[p ∈ B_j] with w(n) = 1/(n+1) − 1/n = −1/(σ⁺σ⁻): the interaction vector Γ_ji
  (eq 14, equivalently eq 16 once its σ is read as n: the literal eq 16 weight
  1/(σ+1) − 1/σ with σ = n+1 is wrong, see docs/method.md §2) and its scalar analogue G_ji;
* 1/(n+1): the "self" area of eq 12 by the divergence theorem (docs/method.md §3 item 4);
* 1[n = 0]: the exposed (free-surface) area A_i and area vector E_i.

Because f(n) is piecewise constant on the elementary surfaces P, these integrals equal the
sums Σ_P f(n_P) [A_P or S_P] of eq 14/16 exactly; the quadrature below only has to cope with
the piecewise structure.

Method
------
S_i is parameterised by spherical angles (θ, φ) about an axis a (global z by default), with
n̂ = sinθ cosφ e1 + sinθ sinφ e2 + cosθ a and dA = r_i² sinθ dθ dφ.

1. φ, exactly. A neighbour j that cuts S_i covers the cap {n̂·u_j > cos α_j}. On a latitude θ
   that is the φ-interval |φ − ψ_j| < β_j(θ), with cos β_j = (cos α_j − cos θ_j cos θ) /
   (sin θ_j sin θ) (θ_j, ψ_j the polar angles of u_j), or the empty set, or the whole circle.
   All interval end points of a latitude are sorted; between them n(φ) is constant and
   ∫ f(n) [1, cos φ, sin φ] dφ is evaluated in closed form piece by piece. The per-neighbour
   integrals (f = w(n)·1[p ∈ B_j]) come from one cumulative sum over the sorted pieces,
   differenced at the interval's own end points.
2. θ, by panels. The latitude integral is analytic in θ except where the arrangement on the
   latitude changes: the extreme latitudes of every cap circle (square-root behaviour, end
   points appear or vanish) and the latitudes of every crossing of two cap circles (kinks, end
   points swap). [0, π] is split at all of them; each panel [a, b] uses Gauss–Legendre in s
   with θ = a + (b − a)(1 − cos πs)/2, which makes √(θ − a) and √(b − θ) analytic in s.
   A break point just outside a panel (at distance ε from its end) is a nearby singularity
   of the analytic continuation and would spoil the convergence of a panel much wider than
   ε; panels are therefore graded geometrically (factor 3) towards small neighbours, so that
   no panel is wider than 4× its distance to the next break point (the poles act as mirrors).

Plane walls (:mod:`fvpm.geometry.reference_walls`) add the caps of S_i behind each wall as
further φ-intervals: they are break circles like the others, do not count in n and set the
integrand to 0 where they cover (``n_walls`` of :func:`_latitude_integrals`).

Accuracy (measured, see tests/test_reference.py): with the default 24 nodes per panel, caps,
pairs, nested balls, tangent and identical circles agree with closed forms to ≤ 2.5e-14 r²,
and the identities Σ_i E_i = 0, B_i = E_i, Σ_i V_i = ⅓ Σ_i (r_i A_i + x_i·E_i) and
V_centre = Δx³ (3×3×3 lattice at r/Δx = 1, 5×5×5 at 1.2) hold to ≤ 3e-14. Convergence,
max |Q(nodes) − Q(48)| / r² over all quantities of the centre sphere:

    nodes                          4       8       12      16      24      32
    5×5×5, r/Δx = 1.2 (56 nbrs)    1.6e-6  1.8e-10 7.0e-14 7.1e-15 5.6e-15 5.2e-15
    same, jitter 1e-6              9.8e-6  1.4e-11 2.0e-15 7.4e-15 4.9e-15 4.6e-15
    5×5×5, r/Δx = 1.0 (26 nbrs)    4.9e-5  6.3e-10 1.7e-12 1.1e-14 9.3e-15 8.9e-15

so from 16 nodes on only round-off (~1e-14 r²) remains. One sphere with 56 neighbours takes
~0.1 s (unjittered lattice: symmetric, few distinct break latitudes) to ~2 s (jittered:
~1000 break latitudes, ~3500 graded panels, 84 000 latitudes) at 24 nodes.

Degenerate configurations need no special code beyond the following, all of which are exact
limits rather than perturbations:

* coincident break latitudes (triple points, identical circles, lattice symmetry) are merged
  when closer than ``_MERGE_TOL``, so no zero-width panels are integrated;
* circles with parallel axes (identical or nested circles, e.g. neighbours on one ray) have
  no crossing points and are skipped in the crossing search;
* cap circles tangent to each other give one (double) crossing point; near-tangency is
  accepted generously, because a superfluous break point only splits a panel;
* a cap centred on the axis is a latitude circle: the end-point test is written as a product
  of sines (no division by sin θ_j sin θ), so it degrades into the right step function;
* S_i inside B_j (d + r_i ≤ r_j, including concentric spheres) raises n everywhere;
  B_j inside B_i (d + r_j ≤ r_i) leaves S_i untouched; both stay in the neighbour list;
* two identical balls (same centre and radius) make n, Γ and V ill-defined and raise
  ValueError.

Units: lengths in the units of ``centres``/``radii``; areas and area vectors in length²;
volumes in length³.
"""

from dataclasses import dataclass

import numpy as np

from fvpm.validation import check_centres_radii

__all__ = [
    "SphereReference",
    "ReferenceGeometry",
    "sphere_reference",
    "reference_geometry",
    "union_volume_reference",
]

_TWO_PI = 2.0 * np.pi

#: Break latitudes closer than this (radians) are merged. Merging moves a singularity of the
#: θ-integrand by at most this much inside a panel; the quadrature error that causes is
#: ~_MERGE_TOL^1.5 ≈ 1e-18 (relative to r²).
_MERGE_TOL = 1e-12

#: Smallest neighbour width (radians) that panel grading reacts to. A square-root singularity
#: at distance ε outside a panel costs at most ~ε^1.5 if not graded for, i.e. 1e-15 here.
_GRADING_FLOOR = 1e-10

#: Geometric grading factor: distances from the neighbouring break point grow by this factor.
_GRADING_GROWTH = 3.0

#: Two cap axes with |u_j × u_k|² below this are treated as parallel: their circles are
#: identical, nested or disjoint and have no isolated crossing to add as a break point.
_PARALLEL_TOL = 1e-28

#: Crossings of two cap circles are searched with 1 − |p0|² > −this (p0 the point of the line
#: of intersection of the two circle planes closest to the centre), so that tangent circles are
#: never missed through round-off. An extra break point is harmless.
_TANGENT_SLACK = 1e-9

#: Maximum number of (latitude × piece) entries processed at once (memory ~ 200 bytes each).
_CHUNK_ENTRIES = 400_000


@dataclass(frozen=True)
class SphereReference:
    """Reference surface integrals over one sphere S_i.

    Attributes
    ----------
    neighbours : (K,) int64
        Sorted indices j ≠ i with |x_i − x_j| < r_i + r_j.
    gamma : (K, 3) float
        Γ_ji = Σ_{P ⊂ S_i ∩ B_j} w(n_P) S_P (length²), row k for ``neighbours[k]``.
    area : (K,) float
        G_ji = Σ_{P ⊂ S_i ∩ B_j} w(n_P) A_P (length²).
    self_area : float
        Σ_{P ⊂ S_i} A_P / (n_P + 1) (length²).
    exposed_area : float
        A_i = Σ_{P: n_P = 0} A_P (length²).
    exposed_vector : (3,) float
        E_i = Σ_{P: n_P = 0} S_P (length²).
    """

    neighbours: np.ndarray
    gamma: np.ndarray
    area: np.ndarray
    self_area: float
    exposed_area: float
    exposed_vector: np.ndarray


@dataclass(frozen=True)
class ReferenceGeometry:
    """Reference geometry of N balls, shaped like the public geometry result.

    Attributes
    ----------
    pairs : (P, 2) int64
        All (i, j), i < j, with |x_i − x_j| < r_i + r_j, sorted lexicographically.
    gamma_ij : (P, 3) float
        Γ_ij: on S_j inside B_i (length²).
    gamma_ji : (P, 3) float
        Γ_ji: on S_i inside B_j (length²).
    delta : (P, 3) float
        Δ_ij = Γ_ij − Γ_ji (eq 5), antisymmetric: Δ_ji = −Δ_ij.
    boundary : (N, 3) float
        B_i = −Σ_j Δ_ij (eq 7); equals ``exposed_vector`` without walls.
    exposed_area : (N,) float
        A_i (length²).
    exposed_vector : (N, 3) float
        E_i (length²).
    volume : (N,) float
        V_i of eq 12 (length³); Σ_i V_i is the volume of the union of the balls.
    """

    pairs: np.ndarray
    gamma_ij: np.ndarray
    gamma_ji: np.ndarray
    delta: np.ndarray
    boundary: np.ndarray
    exposed_area: np.ndarray
    exposed_vector: np.ndarray
    volume: np.ndarray


# --------------------------------------------------------------------------- input checks


def _check_index(i, n):
    """i as a Python int in [0, n); ValueError naming ``i`` otherwise."""
    if isinstance(i, bool) or not isinstance(i, (int, np.integer)):
        raise ValueError(f"i: must be an integer, got {type(i).__name__}")
    if not 0 <= int(i) < n:
        raise ValueError(f"i: must be in [0, {n}), got {int(i)}")
    return int(i)


def _check_nodes(nodes):
    """Number of Gauss nodes per panel as a Python int >= 2."""
    if isinstance(nodes, bool) or not isinstance(nodes, (int, np.integer)):
        raise ValueError(f"nodes: must be an integer, got {type(nodes).__name__}")
    if int(nodes) < 2:
        raise ValueError(f"nodes: must be >= 2, got {int(nodes)}")
    return int(nodes)


def _check_axis(axis):
    """(3, 3) orthonormal frame, rows (e1, e2, a), for the parameterisation axis ``axis``.

    ``None`` gives the global frame exactly (no rounding), so the default results do not
    depend on a chosen helper vector.
    """
    if axis is None:
        return np.eye(3)
    try:
        a = np.asarray(axis, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"axis: cannot be read as a float64 array ({exc})") from None
    if a.shape != (3,):
        raise ValueError(f"axis: shape must be (3,), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("axis: must be finite")
    norm = np.linalg.norm(a)
    if norm == 0.0:
        raise ValueError("axis: must be a non-zero vector")
    a = a / norm
    # Helper: the global axis least aligned with a, so that e1 is well conditioned.
    helper = np.zeros(3)
    helper[int(np.argmin(np.abs(a)))] = 1.0
    e1 = helper - np.dot(helper, a) * a
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    return np.stack([e1, e2, a])


# --------------------------------------------------------------------------- neighbours


def _neighbour_caps(i, centres, radii):
    """Classify every ball j ≠ i that overlaps B_i.

    Returns
    -------
    neighbours : (K,) int64, sorted
    kind : (K,) int8
        0: B_j inside B_i (S_i untouched); 1: cap; 2: S_i inside B_j (covered everywhere).
    u : (K, 3) float
        Unit vector from x_i to x_j (only meaningful for caps).
    cos_alpha, alpha : (K,) float
        Angular radius α_j of the cap seen from x_i (only meaningful for caps).
    """
    xi, ri = centres[i], radii[i]
    diff = centres - xi
    d = np.sqrt(np.einsum("ij,ij->i", diff, diff))
    overlap = d < ri + radii
    overlap[i] = False
    nb = np.flatnonzero(overlap).astype(np.int64)
    d, rj, diff = d[nb], radii[nb], diff[nb]

    same = (d == 0.0) & (rj == ri)
    if same.any():
        raise ValueError(
            f"centres: balls {i} and {int(nb[same][0])} are identical (same centre and "
            "radius); their coverage, interaction vectors and volumes are undefined"
        )

    kind = np.ones(len(nb), dtype=np.int8)
    kind[d + ri <= rj] = 2
    kind[d + rj <= ri] = 0
    cap = kind == 1

    u = np.zeros((len(nb), 3))
    u[cap] = diff[cap] / d[cap, None]
    # cos α = (d² + r_i² − r_j²)/(2 d r_i); sin α from the product form of Heron's formula,
    # which stays accurate for tiny caps where 1 − cos²α would cancel.
    dc, rc = d[cap], rj[cap]
    num = dc * dc + (ri - rc) * (ri + rc)  # factored: exact for ri = rj even when d << r
    heron = (dc + ri + rc) * (-dc + ri + rc) * (dc - ri + rc) * (dc + ri - rc)
    cos_alpha = np.zeros(len(nb))
    alpha = np.zeros(len(nb))
    cos_alpha[cap] = num / (2.0 * dc * ri)
    alpha[cap] = np.arctan2(np.sqrt(np.maximum(heron, 0.0)), num)
    return nb, kind, u, cos_alpha, alpha


# --------------------------------------------------------------------------- break latitudes


def _polar_angles(v):
    """Polar angle θ ∈ [0, π] and azimuth ψ ∈ (−π, π] of frame-coordinate vectors v (M, 3).

    atan2 keeps θ accurate near the poles, where arccos(v_z) would lose half the digits.
    """
    rho = np.hypot(v[:, 0], v[:, 1])
    return np.arctan2(rho, v[:, 2]), np.arctan2(v[:, 1], v[:, 0])


def _cap_extreme_latitudes(theta_c, alpha):
    """Smallest and largest θ reached by each cap circle (centre θ_c, radius α): (2K,)."""
    lo = np.abs(theta_c - alpha)
    hi = np.pi - np.abs(np.pi - theta_c - alpha)
    return np.concatenate([lo, hi])


def _crossing_latitudes(u, cos_alpha):
    """Latitudes of all crossing points of pairs of cap circles (frame coordinates).

    Circle k is {p : |p| = 1, p·u_k = c_k}. The two planes meet in the line
    p = p0 + t (u_j × u_k) with p0 in span(u_j, u_k); the crossings are where that line meets
    the unit sphere: t² = (1 − |p0|²) / |u_j × u_k|².
    """
    k = len(cos_alpha)
    if k < 2:
        return np.empty(0)
    jj, kk = np.triu_indices(k, 1)
    uj, uk = u[jj], u[kk]
    cj, ck = cos_alpha[jj], cos_alpha[kk]
    w = np.cross(uj, uk)
    ww = np.einsum("ij,ij->i", w, w)
    g = np.einsum("ij,ij->i", uj, uk)
    ok = ww > _PARALLEL_TOL
    uj, uk, w, ww, g, cj, ck = uj[ok], uk[ok], w[ok], ww[ok], g[ok], cj[ok], ck[ok]
    p0 = ((cj - g * ck) / ww)[:, None] * uj + ((ck - g * cj) / ww)[:, None] * uk
    rem = 1.0 - np.einsum("ij,ij->i", p0, p0)
    hit = rem > -_TANGENT_SLACK
    t = np.sqrt(np.maximum(rem[hit], 0.0) / ww[hit])[:, None]
    points = np.concatenate([p0[hit] + t * w[hit], p0[hit] - t * w[hit]])
    return _polar_angles(points)[0]


def _merge_breaks(breaks):
    """Sorted break latitudes in [0, π] with 0 and π included and near-duplicates merged."""
    pts = np.sort(np.clip(breaks, 0.0, np.pi))
    pts = pts[(pts > _MERGE_TOL) & (pts < np.pi - _MERGE_TOL)]
    kept = [0.0]
    for p in pts:
        if p - kept[-1] > _MERGE_TOL:
            kept.append(float(p))
    kept.append(np.pi)
    return np.asarray(kept)


def _graded_panels(breaks):
    """Panel end points: the breaks plus geometric grading towards small neighbouring panels.

    The integrand on a panel [a, b] continues analytically beyond a and b up to the next
    break points, a − w_l and b + w_r (w_l, w_r the neighbours' widths; at the poles the
    neighbour is the mirror image of the panel itself). Gauss–Legendre converges fast only
    if those are not much closer than the panel is wide, hence the grading.
    """
    widths = np.diff(breaks)
    out = [breaks[:1]]
    for p, (a, b) in enumerate(zip(breaks[:-1], breaks[1:])):
        width = b - a
        wl = max(widths[p - 1] if p > 0 else width, _GRADING_FLOOR)
        wr = max(widths[p + 1] if p + 1 < len(widths) else width, _GRADING_FLOOR)
        mid = a + 0.5 * width
        left, dist = [], wl * _GRADING_GROWTH
        while a - wl + dist < mid:
            left.append(a - wl + dist)
            dist *= _GRADING_GROWTH
        right, dist = [], wr * _GRADING_GROWTH
        while b + wr - dist > mid:
            right.append(b + wr - dist)
            dist *= _GRADING_GROWTH
        out.append(np.asarray(left + right[::-1] + [b]))
    return np.concatenate(out)


def _panel_nodes(ends, nodes):
    """Latitudes θ (M,) and weights dθ (M,) of the panel rule on panels ``ends`` (Q+1,).

    θ = a + (b − a)(1 − cos πs)/2 on s ∈ [0, 1] with Gauss–Legendre in s: the map has zero
    derivative at both ends, which removes the √ end-point behaviour of the integrand.
    """
    x, wx = np.polynomial.legendre.leggauss(nodes)
    s, ws = 0.5 * (x + 1.0), 0.5 * wx
    a, b = ends[:-1, None], ends[1:, None]
    theta = a + (b - a) * 0.5 * (1.0 - np.cos(np.pi * s))
    weight = (b - a) * 0.5 * np.pi * np.sin(np.pi * s) * ws
    return theta.ravel(), weight.ravel()


# --------------------------------------------------------------------------- one latitude


def _weight_tables(n_max):
    """Tables over n = 0..n_max of w(n) (0 at n = 0, never used there), 1/(n+1) and [n = 0]."""
    n = np.arange(n_max + 1, dtype=np.float64)
    w = np.zeros(n_max + 1)
    w[1:] = -1.0 / (n[1:] * (n[1:] + 1.0))  # = 1/(n+1) − 1/n without cancellation
    return w, 1.0 / (n + 1.0), (n == 0).astype(np.float64)


def _latitude_integrals(theta, theta_c, alpha, psi, n_full, tables, n_walls=0):
    """φ-integrals on latitudes θ (M,) for K caps, in closed form.

    Parameters
    ----------
    theta : (M,) latitudes.
    theta_c, alpha, psi : (K,) cap centre polar angle, angular radius, centre azimuth.
    n_full : number of neighbours covering all of S_i.
    tables : output of :func:`_weight_tables` with n_max >= K + n_full.
    n_walls : the last ``n_walls`` caps are the parts of S_i behind plane walls
        (:mod:`fvpm.geometry.reference_walls`): they do not count in n, and every integrand
        is 0 where at least one of them covers the point (the support is B_i ∩ H).

    Returns
    -------
    cap : (M, K, 3)  ∫ w(n) 1[cap k] [1, cos φ, sin φ] dφ (wall columns: ignore)
    total_w : (M, 3) ∫ w(n) [1, cos φ, sin φ] dφ over the whole latitude
    self0 : (M,)     ∫ 1/(n+1) dφ
    exposed : (M, 3) ∫ [n = 0] [1, cos φ, sin φ] dφ
    """
    w_tab, self_tab, exp_tab = tables
    m, k = theta.size, theta_c.size
    ball = np.arange(k) < k - n_walls
    th = theta[:, None]
    # den ∓ num of cos β = num/den (den = sinθ_c sinθ, num = cosα − cosθ_c cosθ), as
    # products of sines: exact signs at the extreme latitudes and no division by den.
    d_minus = 2.0 * np.sin(0.5 * (th - theta_c + alpha)) * np.sin(0.5 * (theta_c + alpha - th))
    d_plus = 2.0 * np.sin(0.5 * (th + theta_c + alpha)) * np.sin(0.5 * (th + theta_c - alpha))
    empty = d_minus <= 0.0          # cos β >= 1
    full = ~empty & (d_plus <= 0.0)  # cos β <= −1
    part = ~empty & ~full
    beta = np.where(
        part,
        2.0 * np.arctan2(np.sqrt(np.where(part, d_minus, 0.0)),
                         np.sqrt(np.where(part, d_plus, 1.0))),
        0.0,
    )
    start = np.mod(psi - beta, _TWO_PI)
    end = start + 2.0 * beta
    # An interval that wraps past 2π is the whole circle minus [end − 2π, start]: count it in
    # the base coverage and let its "end" event (−1) come before its "start" event (+1).
    wrap = part & (end > _TWO_PI)
    end = np.where(wrap, end - _TWO_PI, end)
    start = np.where(part, start, 0.0)
    end = np.where(part, end, 0.0)
    base_k = (full | wrap).astype(np.int64)
    base = n_full + base_k[:, ball].sum(axis=1)
    base_wall = base_k[:, ~ball].sum(axis=1)

    events = np.concatenate([start, end], axis=1)                  # (M, 2K)
    step = np.concatenate([np.ones(k, np.int64), -np.ones(k, np.int64)])
    is_ball = np.concatenate([ball, ball])
    # Stable sort with all +1 events first: at coincident end points the running count never
    # dips below its value on either side, so zero-width pieces stay within the tables.
    order = np.argsort(events, axis=1, kind="stable")
    sorted_events = np.take_along_axis(events, order, axis=1)
    zero = np.zeros((m, 1), np.int64)
    n_piece = base[:, None] + np.concatenate(
        [zero, np.cumsum(np.where(is_ball, step, 0)[order], axis=1)], axis=1)
    n_piece = np.clip(n_piece, 0, len(w_tab) - 1)                  # (M, 2K+1)
    fluid = (base_wall[:, None] + np.concatenate(
        [zero, np.cumsum(np.where(is_ball, 0, step)[order], axis=1)], axis=1)) <= 0

    bounds = np.concatenate(
        [np.zeros((m, 1)), sorted_events, np.full((m, 1), _TWO_PI)], axis=1)
    basis = np.stack(
        [np.diff(bounds, axis=1), np.diff(np.sin(bounds), axis=1),
         -np.diff(np.cos(bounds), axis=1)], axis=2)                # (M, 2K+1, 3)

    basis = basis * fluid[:, :, None]                                # nothing behind a wall
    weighted = w_tab[n_piece][:, :, None] * basis
    total_w = weighted.sum(axis=1)
    # cumulative integral from φ = 0 up to each sorted event, then back to event order
    upto = np.cumsum(weighted[:, :-1], axis=1)
    upto_event = np.empty_like(upto)
    np.put_along_axis(upto_event, order[:, :, None], upto, axis=1)
    cap = (base_k[:, :, None] * total_w[:, None, :]
           + upto_event[:, k:] - upto_event[:, :k])

    self0 = (self_tab[n_piece] * basis[:, :, 0]).sum(axis=1)
    exposed = (exp_tab[n_piece][:, :, None] * basis).sum(axis=1)
    return cap, total_w, self0, exposed


# --------------------------------------------------------------------------- one sphere


def _surface_sums(theta, dtheta, phi_integrals):
    """θ-quadrature of φ-integrals, per unit r²: (area-type (...), vector-type (..., 3)).

    ``phi_integrals`` (M, ..., 3) holds [∫g dφ, ∫g cosφ dφ, ∫g sinφ dφ] per latitude; with
    dA = r² sinθ dθ dφ and n̂ = (sinθ cosφ, sinθ sinφ, cosθ) in the frame, the area is
    Σ dθ sinθ ∫g and the vector Σ dθ sinθ (sinθ ∫g cos, sinθ ∫g sin, cosθ ∫g).
    """
    wa = dtheta * np.sin(theta)
    ws = wa * np.sin(theta)
    area = np.einsum("m,m...->...", wa, phi_integrals[..., 0])
    vector = np.stack([
        np.einsum("m,m...->...", ws, phi_integrals[..., 1]),
        np.einsum("m,m...->...", ws, phi_integrals[..., 2]),
        np.einsum("m,m...->...", wa * np.cos(theta), phi_integrals[..., 0]),
    ], axis=-1)
    return area, vector


def _sphere(i, centres, radii, nodes, frame, wall_caps=None):
    """:func:`sphere_reference` on validated input; ``frame`` rows (e1, e2, axis).

    ``wall_caps`` = (u (L, 3), cos α (L,), α (L,)): the caps of S_i behind the L walls that cut
    it (:mod:`fvpm.geometry.reference_walls`); they carry no weight and are break circles.
    """
    ri = radii[i]
    nb, kind, u, cos_alpha, alpha = _neighbour_caps(i, centres, radii)
    cap_idx = np.flatnonzero(kind == 1)
    n_full = int(np.count_nonzero(kind == 2))
    u_caps, cos_caps, alpha_c = u[cap_idx], cos_alpha[cap_idx], alpha[cap_idx]
    n_walls = 0
    if wall_caps is not None:
        n_walls = len(wall_caps[1])
        u_caps = np.concatenate([u_caps, wall_caps[0]])
        cos_caps = np.concatenate([cos_caps, wall_caps[1]])
        alpha_c = np.concatenate([alpha_c, wall_caps[2]])
    u_frame = u_caps @ frame.T
    theta_c, psi = _polar_angles(u_frame)

    breaks = np.concatenate([
        _cap_extreme_latitudes(theta_c, alpha_c),
        _crossing_latitudes(u_frame, cos_caps),
    ])
    theta, dtheta = _panel_nodes(_graded_panels(_merge_breaks(breaks)), nodes)

    k = cap_idx.size
    tables = _weight_tables(k + n_full)
    cap_area, cap_vec = np.zeros(k + n_walls), np.zeros((k + n_walls, 3))
    tot_area, tot_vec = 0.0, np.zeros(3)
    exp_area, exp_vec = 0.0, np.zeros(3)
    self_area = 0.0
    chunk = max(1, _CHUNK_ENTRIES // (2 * (k + n_walls) + 1))
    for lo in range(0, theta.size, chunk):
        th, dth = theta[lo:lo + chunk], dtheta[lo:lo + chunk]
        cap, total_w, self0, exposed = _latitude_integrals(
            th, theta_c, alpha_c, psi, n_full, tables, n_walls)
        a, v = _surface_sums(th, dth, cap)
        cap_area += a
        cap_vec += v
        a, v = _surface_sums(th, dth, total_w)
        tot_area += a
        tot_vec += v
        a, v = _surface_sums(th, dth, exposed)
        exp_area += a
        exp_vec += v
        self_area += np.dot(dth * np.sin(th), self0)

    r2 = ri * ri
    gamma = np.zeros((len(nb), 3))
    area = np.zeros(len(nb))
    # frame components back to global ones: v = v1 e1 + v2 e2 + v3 a
    gamma[cap_idx] = r2 * cap_vec[:k] @ frame
    area[cap_idx] = r2 * cap_area[:k]
    full = kind == 2
    gamma[full] = r2 * tot_vec @ frame
    area[full] = r2 * tot_area
    return SphereReference(
        neighbours=nb,
        gamma=gamma,
        area=area,
        self_area=float(r2 * self_area),
        exposed_area=float(r2 * exp_area),
        exposed_vector=r2 * exp_vec @ frame,
    )


def sphere_reference(i: int, centres: np.ndarray, radii: np.ndarray, nodes: int = 24,
                     axis=None) -> SphereReference:
    """Reference integrals over sphere S_i by (θ, φ) quadrature (see module docstring).

    Parameters
    ----------
    i : index of the sphere.
    centres : (N, 3) float64 ball centres.
    radii : (N,) float64 ball radii, > 0.
    nodes : Gauss–Legendre nodes per θ-panel (>= 2). 8 give ~1e-9 r², 16 or more reach
        round-off, ~1e-14 r² (module docstring).
    axis : optional (3,) polar axis of the parameterisation (default: global z). Results
        do not depend on it beyond quadrature/round-off error; tests use it for that check.

    Returns
    -------
    SphereReference with Γ_ji, G_ji for every overlapping j, the self area, A_i and E_i.

    Raises
    ------
    ValueError for bad shapes, non-finite values, radii <= 0, an index out of range, bad
    ``nodes``/``axis``, or a ball identical to ball i.
    """
    centres, radii = check_centres_radii(centres, radii)
    i = _check_index(i, len(radii))
    return _sphere(i, centres, radii, _check_nodes(nodes), _check_axis(axis))


# --------------------------------------------------------------------------- all spheres


def _overlapping_pairs(centres, radii):
    """(P, 2) int64, i < j, |x_i − x_j| < r_i + r_j, lexicographic (brute force O(N²))."""
    diff = centres[:, None, :] - centres[None, :, :]
    d = np.sqrt(np.einsum("ijk,ijk->ij", diff, diff))
    ii, jj = np.nonzero(np.triu(d < radii[:, None] + radii[None, :], k=1))
    return np.stack([ii, jj], axis=1).astype(np.int64).reshape(-1, 2)


def _lookup(sphere, j):
    """Row of neighbour j in a SphereReference (j must be a neighbour)."""
    return int(np.searchsorted(sphere.neighbours, j))


def reference_geometry(centres, radii, nodes: int = 24) -> ReferenceGeometry:
    """Reference pair geometry, boundary vectors and volumes of N balls.

    Parameters
    ----------
    centres : (N, 3) float64; radii : (N,) float64 > 0; nodes : Gauss nodes per panel.

    Returns
    -------
    ReferenceGeometry (shapes in its docstring). Volumes follow eq 12 by the divergence
    theorem about x_i (docs/method.md §3 item 4):
    V_i = ⅓ [ r_i self_area_i + Σ_k ( r_k G_ik + (x_k − x_i)·Γ_ik ) ], Γ_ik, G_ik on S_k.
    """
    centres, radii = check_centres_radii(centres, radii)
    nodes = _check_nodes(nodes)
    frame = np.eye(3)
    spheres = [_sphere(i, centres, radii, nodes, frame) for i in range(len(radii))]
    return _assemble(centres, radii, spheres)


def _assemble(centres, radii, spheres):
    """ReferenceGeometry from the SphereReference of every ball (the volume without any
    wall term; :mod:`fvpm.geometry.reference_walls` adds ⅓ Σ_w h_iw s_iw)."""
    n = len(radii)
    pairs = _overlapping_pairs(centres, radii)
    gamma_ij = np.zeros((len(pairs), 3))
    gamma_ji = np.zeros((len(pairs), 3))
    for p, (i, j) in enumerate(pairs):
        gamma_ij[p] = spheres[j].gamma[_lookup(spheres[j], i)]
        gamma_ji[p] = spheres[i].gamma[_lookup(spheres[i], j)]
    delta = gamma_ij - gamma_ji
    boundary = np.zeros((n, 3))
    np.subtract.at(boundary, pairs[:, 0], delta)
    np.add.at(boundary, pairs[:, 1], delta)

    volume = np.empty(n)
    for i, s in enumerate(spheres):
        total = radii[i] * s.self_area
        for k in s.neighbours:
            row = _lookup(spheres[k], i)
            total += (radii[k] * spheres[k].area[row]
                      + np.dot(centres[k] - centres[i], spheres[k].gamma[row]))
        volume[i] = total / 3.0

    return ReferenceGeometry(
        pairs=pairs,
        gamma_ij=gamma_ij,
        gamma_ji=gamma_ji,
        delta=delta,
        boundary=boundary,
        exposed_area=np.array([s.exposed_area for s in spheres]),
        exposed_vector=np.array([s.exposed_vector for s in spheres]).reshape(n, 3),
        volume=volume,
    )


def union_volume_reference(centres, radii) -> float:
    """Volume of the union of the balls, ⅓ Σ_i (r_i A_i + x_i·E_i), from reference A_i, E_i.

    This is the divergence theorem over the boundary of the union (the exposed surfaces),
    with the position vector written as x_i + r_i n̂ on S_i. Uses the default 24 nodes.
    """
    centres, radii = check_centres_radii(centres, radii)
    frame = np.eye(3)
    total = 0.0
    for i in range(len(radii)):
        s = _sphere(i, centres, radii, 24, frame)
        total += radii[i] * s.exposed_area + np.dot(centres[i], s.exposed_vector)
    return float(total / 3.0)
