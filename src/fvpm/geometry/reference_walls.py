"""Slow, independent reference for the exact geometry with plane walls (docs/method.md §7).

The yardstick for the fast wall kernel, built like :mod:`fvpm.geometry.reference` and sharing
its sphere quadrature, but no code with the fast kernel. A wall w is a point p_w and a unit
normal n_w pointing into the fluid, H = ∩_w {x : (x − p_w)·n_w > 0}, and every centre lies
strictly inside H: h_iw = (x_i − p_w)·n_w > 0. The support of particle i is B_i ∩ H.

Sphere parts. On S_i the part behind wall w is the cap {n̂·(−n_w) > h_iw/r_i} (none if
h_iw ≥ r_i). Each such cap is one more exact φ-interval per latitude, and one more break
circle for the θ-panels (its extreme latitudes and its crossings with every other circle,
ball or wall); it does not count in n(p) (n counts other BALLS) and sets every integrand to 0
where it covers the point. Γ_ji, G_ji, the self area, A_i and E_i are therefore the integrals
of :mod:`fvpm.geometry.reference` over S_i ∩ H.

Wall shares. s_iw = ∫_{D_iw} 1/m dA over particle i's disc D_iw on plane w (radius
ρ_iw = √(r_i² − h_iw²) about the projection of x_i), m the number of discs of wall w covering
the point, each disc clipped by the other walls' closed half-spaces. The plane is
parameterised by (u, v) in an orthonormal frame of n_w:

1. v, exactly: on a line u = const every disc gives a chord, the other walls give one
   interval [L(u), U(u)] (an intersection of half-lines: the clipping region is convex); the
   clipped chord end points are sorted, m is constant between them, and each disc's share
   ∫ 1/m dv follows from one cumulative sum differenced at its own end points.
2. u, by panels: the line integrals are analytic in u except at the disc extremes
   (square roots), at the u of disc–disc, disc–line and line–line crossings (kinks) and at
   lines of constant u (jumps). [u_min, u_max] is split at all of them, graded and
   integrated with the cosine-mapped Gauss–Legendre panels of the sphere reference
   (the same helpers), in coordinates scaled by the largest disc radius.

Derived: W_i = −Σ_w n_w s_iw; the divergence theorem about x_i over B_i ∩ H gives
V_i = (the formula of docs/method.md §3 item 4 restricted to H) + ⅓ Σ_w h_iw s_iw, since on plane w
the outward normal is −n_w and (x − x_i)·(−n_w) = h_iw, and σ = m there.

Accuracy (measured, tests/test_reference_walls.py, default 24 nodes): closed forms (one ball
on a wall, a ball at an edge, discs in discs, lenses of discs, 3×3 discs at r/Δx = √3/2) to
≤ 3e-14 r²; A_i, E_i and Σ_i V_i against the wall-free reference of the balls and their mirror
images (box corners, a 60° wedge) to ≤ 1e-14; the identities B_i = E_i + W_i,
Σ_i (E_i + W_i) = 0 and Σ_i V_i = ⅓[Σ_i (r_i A_i + x_i·E_i) − Σ_w (p_w·n_w) A_LS,w] to
≤ 2e-14. Convergence, max |Q(nodes) − Q(48)| over every output (Γ_ij, Γ_ji, A_i, E_i, V_i,
s_iw; r ~ 1), in brackets the share of the wall planes alone:

    nodes                                4       8       12      16      24      32
    3×3×2 block on a floor, r/Δx = 1.2   9.6e-4  1.3e-8  1.7e-12 2.6e-14 1.7e-14 1.6e-14
      (wall planes)                      9.8e-5  5.4e-9  1.7e-12 1.2e-14 8.4e-15 8.9e-15
    same, jitter 0.1                     1.1e-3  3.1e-8  7.2e-12 6.2e-14 6.5e-14 9.0e-14
    3×3×2 at r/Δx = √3/2 (4 discs meet)  1.9e-3  7.3e-8  1.9e-11 3.1e-14 9.3e-15 1.2e-14
    3 balls in a box corner (3 walls)    5.9e-4  2.3e-8  2.1e-12 3.0e-14 1.8e-14 2.0e-14
    one ball on a floor, h = r/2         2.3e-1  2.0e-4  4.4e-8  4.2e-12 3.0e-14 3.0e-14

so 24 nodes reach round-off everywhere; 16 suffice where many circles make panels narrow,
but not on the ~2 rad wide panels of a sphere with a single wall circle. Cost at 24 nodes:
~1 s for the 18 balls of the 3×3×2 block at r/Δx = 1.2, ~3 s jittered.

Degenerate configurations need nothing beyond the sphere reference's handling (merged
coincident breaks, parallel circles skipped, generous tangency) plus: a wall with
h_iw ≥ r_i does not cut S_i (tangency is the exact limit s = 0); parallel walls have no line
crossing; a wall parallel to plane w either leaves it whole or removes it; two walls that
coincide (same plane, same side) would count one solid surface twice and raise ValueError.

Units: lengths as ``centres``/``radii``; areas in length², volumes in length³.
"""

from dataclasses import dataclass

import numpy as np

from fvpm.geometry.reference import (
    ReferenceGeometry,
    SphereReference,
    _assemble,
    _check_axis,
    _check_index,
    _check_nodes,
    _graded_panels,
    _panel_nodes,
    _sphere,
)
from fvpm.geometry.walls.checks import check_walls  # input checks only, no geometry
from fvpm.validation import check_centres_radii

__all__ = [
    "ReferenceWallGeometry",
    "reference_geometry_walls",
    "sphere_reference_walls",
    "wall_shares_reference",
]

#: Another wall whose normal makes |sin| below this with n_w is parallel to plane w: it either
#: leaves the plane whole or removes it (its line on the plane would lie beyond 1e12 radii).
_PARALLEL_WALL_TOL = 1e-12

#: A line of another wall with |b| ≤ this·|(a, b)| in a u + b v + c ≥ 0 is treated as the
#: line u = −c/a (a jump of the u-integrand, added as a break abscissa).
_VERTICAL_TOL = 1e-12

#: Break abscissae closer than this (relative to the largest disc radius) are merged.
_MERGE_TOL = 1e-12

#: Crossings are searched with this slack (relative) so that tangent circles and lines are
#: never missed through round-off; a superfluous break point only splits a panel.
_TANGENT_SLACK = 1e-9

#: Maximum number of (line × disc) entries processed at once.
_CHUNK_ENTRIES = 400_000


@dataclass(frozen=True)
class ReferenceWallGeometry(ReferenceGeometry):
    """Reference geometry with walls: the ReferenceGeometry fields plus the wall shares.

    ``pairs`` still lists every overlapping pair, also one whose overlap lies wholly behind
    walls (its Γ are then 0). ``exposed_area``/``exposed_vector`` are the liquid–air part on
    S_i ∩ H, ``boundary`` = −Σ_j Δ_ij (= E_i + W_i), ``volume`` = ∫_{B_i ∩ H} 1/σ dV.

    Attributes
    ----------
    wall_area : (N, W) float
        s_iw (length²); ``wall_area.sum(axis=0)`` is the wetted area A_LS,w of each wall.
    wall_vector : (N, 3) float
        W_i = −Σ_w n_w s_iw (length²).
    """

    wall_area: np.ndarray
    wall_vector: np.ndarray


# --------------------------------------------------------------------------- sphere parts


def _wall_caps(h_i, r_i, normals):
    """Caps of S_i behind the walls that cut it: (u (L, 3), cos α (L,), α (L,))."""
    cut = h_i < r_i
    h = h_i[cut]
    sin_r = np.sqrt((r_i - h) * (r_i + h))  # r sin α, factored: no cancellation near h = r
    return -normals[cut], h / r_i, np.arctan2(sin_r, h)


# --------------------------------------------------------------------------- wall plane


def _plane_lines(w, points, normals):
    """Other walls on plane w as half-planes a u + b v + c ≥ 0 in the frame of n_w.

    Returns (frame (3, 3), lines (Q, 3) of non-parallel walls, removed: bool) where
    ``removed`` says that a parallel wall leaves no part of plane w in H's closure.
    """
    frame = _check_axis(normals[w])
    others = np.array([v for v in range(len(normals)) if v != w], dtype=np.int64)
    a = normals[others] @ frame[0]
    b = normals[others] @ frame[1]
    c = np.einsum("vk,vk->v", points[w] - points[others], normals[others])
    parallel = np.hypot(a, b) <= _PARALLEL_WALL_TOL
    removed = bool(np.any(parallel & (c < 0.0)))
    return frame, np.stack([a, b, c], axis=1)[~parallel], removed


def _circle_crossings_u(cu, cv, rho, slack):
    """u of the crossing points of every pair of circles (tangent pairs included)."""
    if cu.size < 2:
        return np.empty(0)
    i, j = np.triu_indices(cu.size, 1)
    du, dv = cu[j] - cu[i], cv[j] - cv[i]
    d = np.hypot(du, dv)
    ok = ((d > 0.0) & (d <= rho[i] + rho[j] + slack)
          & (d >= np.abs(rho[i] - rho[j]) - slack))
    i, j, du, dv, d = i[ok], j[ok], du[ok], dv[ok], d[ok]
    along = (d * d + (rho[i] - rho[j]) * (rho[i] + rho[j])) / (2.0 * d)
    across = np.sqrt(np.maximum((rho[i] - along) * (rho[i] + along), 0.0))
    base = cu[i] + along * du / d
    return np.concatenate([base + across * dv / d, base - across * dv / d])


def _line_crossings_u(lines, cu, cv, rho, slack):
    """u of the crossings of the lines with the circles, with each other, and of the lines
    of constant u."""
    out = []
    norm = np.hypot(lines[:, 0], lines[:, 1])
    nu, nv, off = lines[:, 0] / norm, lines[:, 1] / norm, lines[:, 2] / norm
    # line–circle: signed distance s of the centre, foot c − s n̂, chord along (−n_v, n_u)
    s = nu[:, None] * cu[None, :] + nv[:, None] * cv[None, :] + off[:, None]
    hit = np.abs(s) <= rho[None, :] + slack
    half = np.sqrt(np.maximum((rho[None, :] - s) * (rho[None, :] + s), 0.0))
    foot = cu[None, :] - s * nu[:, None]
    out += [(foot - half * nv[:, None])[hit], (foot + half * nv[:, None])[hit]]
    # line–line
    if len(lines) > 1:
        p, q = np.triu_indices(len(lines), 1)
        det = nu[p] * nv[q] - nv[p] * nu[q]
        ok = np.abs(det) > _PARALLEL_WALL_TOL
        out.append((nv[p] * off[q] - nv[q] * off[p])[ok] / det[ok])
    vertical = np.abs(nv) <= _VERTICAL_TOL
    out.append(-off[vertical] / nu[vertical])
    return np.concatenate(out) if out else np.empty(0)


def _merge_abscissae(pts, lo, hi):
    """Sorted break abscissae in [lo, hi], both included, near-duplicates merged."""
    pts = np.sort(pts[(pts > lo + _MERGE_TOL) & (pts < hi - _MERGE_TOL)])
    kept = [lo]
    for p in pts:
        if p - kept[-1] > _MERGE_TOL:
            kept.append(float(p))
    kept.append(hi)
    return np.asarray(kept)


def _clip_interval(u, lines):
    """[L(u), U(u)] (M,) each: the part of the line u = const in the other walls' closure."""
    lower = np.full(u.shape, -np.inf)
    upper = np.full(u.shape, np.inf)
    for a, b, c in lines:
        if abs(b) <= _VERTICAL_TOL * np.hypot(a, b):
            lower = np.where(a * u + c < 0.0, np.inf, lower)
            continue
        t = -(c + a * u) / b
        if b > 0.0:
            lower = np.maximum(lower, t)
        else:
            upper = np.minimum(upper, t)
    return lower, upper


def _line_shares(u, cu, cv, rho, lines):
    """∫ 1/m dv over each clipped chord on the lines u (M,): (M, D)."""
    m, k = u.size, cu.size
    du = u[:, None] - cu[None, :]
    q = (rho[None, :] - du) * (rho[None, :] + du)
    half = np.sqrt(np.maximum(q, 0.0))
    lower, upper = _clip_interval(u, lines)
    lo = np.maximum(cv[None, :] - half, lower[:, None])
    hi = np.minimum(cv[None, :] + half, upper[:, None])
    valid = (q > 0.0) & (hi > lo)
    lo, hi = np.where(valid, lo, 0.0), np.where(valid, hi, 0.0)

    events = np.concatenate([lo, hi], axis=1)                       # (M, 2D)
    step = np.concatenate([np.ones(k, np.int64), -np.ones(k, np.int64)])
    # stable sort, starts first at ties: the count never dips on zero-width pieces
    order = np.argsort(events, axis=1, kind="stable")
    sorted_events = np.take_along_axis(events, order, axis=1)
    count = np.cumsum(step[order], axis=1)[:, :-1]                  # on each piece
    inv = np.where(count > 0, 1.0 / np.maximum(count, 1), 0.0)
    weighted = inv * np.diff(sorted_events, axis=1)
    upto = np.concatenate([np.zeros((m, 1)), np.cumsum(weighted, axis=1)], axis=1)
    upto_event = np.empty_like(upto)
    np.put_along_axis(upto_event, order, upto, axis=1)
    return upto_event[:, k:] - upto_event[:, :k]


def _wall_shares(w, centres, radii, points, normals, h, nodes):
    """s_iw (N,) for wall w by the (u, v) quadrature of the module docstring."""
    shares = np.zeros(len(radii))
    cut = np.flatnonzero(h[:, w] < radii)
    frame, lines, removed = _plane_lines(w, points, normals)
    if cut.size == 0 or removed:
        return shares
    r, hw = radii[cut], h[cut, w]
    rho = np.sqrt((r - hw) * (r + hw))
    scale = float(rho.max())
    rel = (centres[cut] - points[w]) / scale
    cu, cv, rho = rel @ frame[0], rel @ frame[1], rho / scale
    lines = lines / np.array([1.0, 1.0, scale])   # c is a length: scaled coordinates

    lo, hi = float(np.min(cu - rho)), float(np.max(cu + rho))
    breaks = np.concatenate([
        cu - rho, cu + rho,
        _circle_crossings_u(cu, cv, rho, _TANGENT_SLACK),
        _line_crossings_u(lines, cu, cv, rho, _TANGENT_SLACK) if len(lines) else np.empty(0),
    ])
    u, du = _panel_nodes(_graded_panels(_merge_abscissae(breaks, lo, hi)), nodes)
    total = np.zeros(cut.size)
    chunk = max(1, _CHUNK_ENTRIES // (2 * cut.size))
    for start in range(0, u.size, chunk):
        total += du[start:start + chunk] @ _line_shares(
            u[start:start + chunk], cu, cv, rho, lines)
    shares[cut] = total * scale * scale
    return shares


# --------------------------------------------------------------------------- public


def sphere_reference_walls(i: int, centres, radii, walls, nodes: int = 24,
                           axis=None) -> SphereReference:
    """:func:`fvpm.geometry.reference.sphere_reference` over S_i ∩ H.

    ``walls`` = (points (W, 3), normals (W, 3)); the other arguments as there. Γ_ji, G_ji,
    the self area, A_i and E_i integrate only over the part of S_i on the fluid side.
    """
    centres, radii = check_centres_radii(centres, radii)
    i = _check_index(i, len(radii))
    nodes = _check_nodes(nodes)
    _, normals, h = check_walls(walls, centres, radii)
    return _sphere(i, centres, radii, nodes, _check_axis(axis),
                   _wall_caps(h[i], radii[i], normals))


def wall_shares_reference(centres, radii, walls, nodes: int = 24) -> np.ndarray:
    """s_iw (N, W): particle i's share of its disc on wall w (module docstring, step 1–2)."""
    centres, radii = check_centres_radii(centres, radii)
    nodes = _check_nodes(nodes)
    points, normals, h = check_walls(walls, centres, radii)
    return _all_shares(centres, radii, points, normals, h, nodes)


def _all_shares(centres, radii, points, normals, h, nodes):
    shares = [_wall_shares(w, centres, radii, points, normals, h, nodes)
              for w in range(len(points))]
    return np.stack(shares, axis=1) if shares else np.zeros((len(radii), 0))


def reference_geometry_walls(centres, radii, walls, nodes: int = 24) -> ReferenceWallGeometry:
    """Reference geometry of N balls in the fluid region H of plane walls.

    Parameters
    ----------
    centres : (N, 3) float64; radii : (N,) float64 > 0.
    walls : (points (W, 3), normals (W, 3)); unit normals into the fluid; W may be 0
        (then every field equals :func:`fvpm.geometry.reference.reference_geometry`).
    nodes : Gauss–Legendre nodes per panel, on the spheres and on the wall planes.

    Returns
    -------
    ReferenceWallGeometry; V_i = ⅓ [ r_i self_i + Σ_k (r_k G_ik + (x_k − x_i)·Γ_ik)
    + Σ_w h_iw s_iw ] with all sphere integrals over S ∩ H.

    Raises
    ------
    ValueError naming the argument, the particle and the wall: bad shapes, NaN, radii ≤ 0,
    a normal that is not a unit vector, a centre on or behind a wall, a wall given twice.
    """
    centres, radii = check_centres_radii(centres, radii)
    nodes = _check_nodes(nodes)
    points, normals, h = check_walls(walls, centres, radii)
    frame = np.eye(3)
    spheres = [_sphere(i, centres, radii, nodes, frame, _wall_caps(h[i], radii[i], normals))
               for i in range(len(radii))]
    base = _assemble(centres, radii, spheres)
    shares = _all_shares(centres, radii, points, normals, h, nodes)
    fields = {f: getattr(base, f) for f in ReferenceGeometry.__dataclass_fields__}
    fields["volume"] = base.volume + np.einsum("iw,iw->i", h, shares) / 3.0
    return ReferenceWallGeometry(**fields, wall_area=shares,
                                 wall_vector=-(shares @ normals).reshape(len(radii), 3))
