"""Partition of one sphere by its neighbours and the exact face sums it needs (paper §III).

For sphere S_i every neighbour j is one of: no effect (B_j inside B_i), a full cover (S_i inside
B_j), or a cap {x·u_j > h_j} bounded by a circle C_j. Circles are cut at their crossings into
arcs; an arc on C_c whose other covering caps number m separates the face inside cap c
(coverage m+1) from the face outside it (coverage m). Every face sum Σ_P f(P) X_P with X_P the
area vector S_P or the area A_P is therefore a sum over arcs of (f(inside) − f(outside)) times
the arc integral of X, because X_P is the sum over the boundary arcs of P (area vector:
½∮ x × dx, docs/method.md §4; area: the 1-form of :func:`fvpm.geometry.arcs.pole_frame`, plus 4π r²
for the face that holds the pole). No face has to be traced: this is the paper's set-operation
partition (eq 17–18) evaluated arc by arc, and it is the same for every configuration, whatever
its degeneracy:

* triple points (three circles through one point) give arcs of zero length, whose coverage is
  whatever the sweep says and whose integrals vanish;
* the coverage of an arc is read from the same sorted crossing angles that delimit it, so it
  is consistent by construction, never from a point-in-cap test near a circle;
* the two circles of a crossing pair are cut at the same two points, computed on the smaller
  circle and projected onto the other, with the crossing discriminant as a product on the
  smaller circle: nearly identical circles (cuts otherwise ~ε/s apart) and tiny caps from
  round-off overlaps (ρ ≪ r) keep closed faces;
* tangent circles (sin of the crossing half-angle on the smaller circle below TANGENT_TOL)
  are treated as not crossing;
* identical circles (IDENTICAL_CIRCLE_TOL) are ordered symbolically: of two coincident caps
  with the same orientation, the one with the larger index is taken as infinitesimally smaller;
  of two complementary caps, neither contains the other's circle. Results do not depend on the
  order, since the limit is continuous (the sliver between the circles has no area).

Weights, per face P of coverage n_P (docs/method.md §2, §3): Γ_ji: w(n_P) = 1/(n_P+1) − 1/n_P for the
faces inside B_j (eq 14–16); self term 1/(n_P+1) for the volume (docs/method.md §3 item 4); exposed
area and vector: [n_P = 0].

Plane walls (docs/method.md §7): a wall w with h = (x_i − p_w)·n_w < r cuts S_i along the circle
of the cap {x·u > h}, u = −n_w, the part of S_i behind the wall. Wall caps are circles like the
others (the same crossings, sort and sweep) but are counted apart: a face behind any wall
(wall coverage m_w > 0) is not part of the fluid and weighs 0 in every sum. An arc of a wall
circle with neighbour coverage m and no other wall over it therefore separates a face of weight 0
(inside, behind the wall) from one of coverage m (outside), and its arcs are free-surface arcs
(the contact line) where m = 0. Moving x_i along n_w by δ moves such an arc so that the exposed
area grows by r Δt δ (the fluid part of a sphere's azimuthal wedge of angle Δt is r(r + h)Δt):
the particle–wall part of ∂A_free/∂x_i, r Δt n_w per free wall arc.

:func:`partition_sphere` runs the stages in order: the caps and the reference point p̂ (here),
the circle pairs and their crossing events (:mod:`fvpm.geometry.crossings`), the arcs and their
face sums (:mod:`fvpm.geometry.sweep`), and the face that holds p̂ (here).
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from fvpm.constants import POLE_MARGIN_FALLBACK, POLE_MARGIN_GOOD, POLE_MARGIN_MIN
from fvpm.domain.periodic import min_image
from fvpm.geometry.arcs import pole_frame, weight
from fvpm.geometry.crossings import CROSS_BLOCK, N_CE, N_CF, N_PF, circle_crossings
from fvpm.geometry.sweep import arc_sums, weight_table

__all__ = ["Workspace", "workspace", "partition_sphere", "POLE_CANDIDATES", "NONE", "CIRCLE",
           "FULL", "STATUS_OK", "STATUS_DUPLICATE", "STATUS_POLE"]

NONE = 0      # neighbour ball lies inside B_i: no effect on S_i
CIRCLE = 1    # neighbour cuts S_i along a circle
FULL = 2      # S_i lies inside the neighbour ball

STATUS_OK = 0
STATUS_DUPLICATE = 1   # two identical balls (same centre and radius): Γ is undefined
STATUS_POLE = 2        # no reference point found far enough from every circle


def _fibonacci_sphere(n):
    """n well-spread unit vectors, slightly rotated off the axes that lattices favour."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = k * math.pi * (3.0 - math.sqrt(5.0)) + 0.3
    s = np.sqrt(1.0 - z * z)
    return np.ascontiguousarray(np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=1))


#: Candidate reference points for the area 1-form (see fvpm.geometry.arcs.pole_frame): 64
#: tried first, 2048 more where none of those has POLE_MARGIN_FALLBACK (crowded spheres).
#: Passed to the kernels as one (3, 2112) argument (a row per coordinate, for the vectorised
#: search), since numba cannot cache functions that read large global arrays.
POLE_CANDIDATES = np.ascontiguousarray(
    np.concatenate([_fibonacci_sphere(64), _fibonacci_sphere(2048)]).T)
POLE_CANDIDATES.setflags(write=False)
N_POLES_FIRST = 64
#: candidates per block of the pole search (:func:`_best_pole`)
POLE_BLOCK = 64


class Workspace(NamedTuple):
    """Scratch arrays for partitioning one sphere at a time (:func:`workspace` allocates them;
    every sphere overwrites them). k is the largest number of circles (neighbours + walls),
    e = 2k the largest number of events on one circle.

    kind[s], slot_circ[s]: cap kind (NONE, CIRCLE, FULL) and circle (or −1) of neighbour slot s.
    frame[c]:   u (0–2), a (3–5), b (6–8), h (9), ρ (10), pole constants (11–15) of circle c,
                distance d_ij (16) and radius r_j (17) of its ball (unused for a wall circle).
    circ_slot[c]: neighbour slot of circle c, or −(w+1) for the circle of wall w.
    inside[c]:  the circles q with C_c entirely inside cap q (in_n[c] of them).
    ev[c, e]:   angle t in [0, 2π), cos t, sin t of the e-th crossing event on circle c;
    ev_q[c, e]: +(q+1) where C_c enters cap q, −(q+1) where it leaves it (entry, exit pairs);
                ev_n[c] events.
    rank[c, e]: sorted position of the e-th event of C_c.
    key, order: the sorted angles of the circle being summed and its events in that order.
    bucket, bins: counting-sort bins (2·n + 1) and the bin of each event (see fvpm.geometry.sweep).
    trig[:, a]: for the a-th event of the circle being summed, in angular order: t (0), sin t (1),
                cos t (2), pole angle (3); for the arc from event a to a+1: Δt (4),
                ½ ∫ x × dx (5–7), ∫ ω (8). Rows, not columns, so that the loops over events
                are contiguous and vectorise.
    pref[a]:    prefix sums over the arcs of the circle being summed (Γ, G).
    acc[s]:     the sums of neighbour slot s (see partition_sphere).
    slow[:], pair_f[:, x]: the circles q of the current circle's pairs that need the full test,
                and its results (rows PF_*, :mod:`fvpm.geometry.crossings`).
    cross_i[:, x], cross_f[:, x], cross_e[:, x]: the circles (p, o), inputs (rows CF_*) and
                events (rows of N_CE) of the x-th crossing pair of the current block.
    weights[n]: w(n) for n = 0 … k + 1.
    arc_rec, arc_val: per-arc records (circle, position, coverage; t0, t1, ½∫x × dx, ∫ω) when
                partition_sphere is asked to record (the inspection API), else one row.
    Indices are int32 (inside holds k² of them, rank and ev_q 2k² each): half the bytes of int64.
    """

    kind: np.ndarray
    slot_circ: np.ndarray
    circ_slot: np.ndarray
    frame: np.ndarray
    inside: np.ndarray
    in_n: np.ndarray
    ev: np.ndarray
    ev_q: np.ndarray
    ev_n: np.ndarray
    rank: np.ndarray
    key: np.ndarray
    order: np.ndarray
    bucket: np.ndarray
    bins: np.ndarray
    trig: np.ndarray
    pref: np.ndarray
    acc: np.ndarray
    slow: np.ndarray
    pair_f: np.ndarray
    cross_i: np.ndarray
    cross_f: np.ndarray
    cross_e: np.ndarray
    weights: np.ndarray
    arc_rec: np.ndarray
    arc_val: np.ndarray


@njit(cache=True)
def workspace(kmax, n_walls, record_arcs):
    """A :class:`Workspace` for spheres with at most kmax neighbours and n_walls walls."""
    k = max(kmax + n_walls, 1)
    e = 2 * k
    n_arcs = k * e if record_arcs else 1
    return Workspace(
        np.empty(k, np.int32), np.empty(k, np.int32), np.empty(k, np.int32),
        np.empty((k, 18)), np.empty((k, k), np.int32), np.empty(k, np.int32),
        np.empty((k, e, 3)), np.empty((k, e), np.int32), np.empty(k, np.int32),
        np.empty((k, e), np.int32),
        np.empty(e), np.empty(e, np.int32), np.empty(2 * e + 1, np.int32), np.empty(e, np.int32),
        np.empty((9, e + 1)), np.empty((e + 1, 4)), np.empty((k, 7)),
        np.empty(k, np.int32), np.empty((N_PF, k)),
        np.empty((2, CROSS_BLOCK), np.int32), np.empty((N_CF, CROSS_BLOCK)),
        np.empty((N_CE, CROSS_BLOCK)), weight_table(k),
        np.empty((n_arcs, 3), np.int64), np.empty((n_arcs, 6)))


@njit(cache=True)
def _cap(ri, rj, d):
    """Kind, height h and circle radius ρ of the cap of S_i inside B_j (centre distance d).

    Nesting is tested as d ≤ r_j − r_i (not d + r_i ≤ r_j, which rounds to true for equal
    balls closer than ε r). h = (d² + (r_i − r_j)(r_i + r_j))/(2d) is the signed distance of
    the circle's plane from x_i, written so that it does not cancel when d ≪ r; ρ uses Heron's
    product, accurate even for tiny circles (near tangency), unlike sqrt(r² − h²).
    """
    if d <= rj - ri:
        return FULL, 0.0, 0.0
    if d <= ri - rj:
        return NONE, 0.0, 0.0
    f2 = rj - ri + d          # > 0 unless B_j ⊂ B_i (to rounding)
    f3 = ri - rj + d          # > 0 unless S_i ⊂ B_j
    f4 = ri + rj - d          # > 0 unless the balls only touch
    if f2 <= 0.0 or f4 <= 0.0:
        return NONE, 0.0, 0.0
    if f3 <= 0.0:
        return FULL, 0.0, 0.0
    h = (d * d + (ri - rj) * (ri + rj)) / (2.0 * d)
    # factor by factor: f2·f3 underflows for d ~ 1e-170
    rho = math.sqrt((ri + rj + d) * f4) * math.sqrt(f2) * math.sqrt(f3) / (2.0 * d)
    return CIRCLE, h, rho


@njit(cache=True)
def _length(dx, dy, dz):
    """|d| without underflow of the squares for tiny (subnormal-range) displacements."""
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    if d < 1e-140:
        m = max(abs(dx), abs(dy), abs(dz))
        if m > 0.0:
            d = m * math.sqrt((dx / m) ** 2 + (dy / m) ** 2 + (dz / m) ** 2)
    return d


@njit(cache=True)
def _basis(ux, uy, uz):
    """Unit vectors a, b with a × b = u (deterministic choice from u alone)."""
    ax_, ay_, az_ = abs(ux), abs(uy), abs(uz)
    if ax_ <= ay_ and ax_ <= az_:
        ex, ey, ez = 1.0, 0.0, 0.0
    elif ay_ <= az_:
        ex, ey, ez = 0.0, 1.0, 0.0
    else:
        ex, ey, ez = 0.0, 0.0, 1.0
    # a = u × e / |u × e|, b = u × a
    ax = uy * ez - uz * ey
    ay = uz * ex - ux * ez
    az = ux * ey - uy * ex
    na = math.sqrt(ax * ax + ay * ay + az * az)
    ax /= na
    ay /= na
    az /= na
    bx = uy * az - uz * ay
    by = uz * ax - ux * az
    bz = ux * ay - uy * ax
    return ax, ay, az, bx, by, bz


@njit(cache=True)
def _best_pole(nc, uh, poles, first, last, best, bx, by, bz, margin):
    """Improve (best, p̂) over the candidates: max over p̂ of min_c |p̂·u_c − h_c/r|.

    uh[:, c] = (u_c, h_c/r), packed by :func:`_choose_pole`; poles (3, K) the candidates, one
    row per coordinate, of which first … last − 1 are tried; margin: scratch for POLE_BLOCK
    of them. The first candidate with the largest margin wins; the search stops at one with
    POLE_MARGIN_GOOD. The candidates are
    taken in blocks of POLE_BLOCK: each circle updates the running minimum of every candidate
    of the block (independent lanes, a loop LLVM vectorises; one minimum per candidate would
    be a floating-point min reduction, which it vectorises only under fast-math), then the
    block is scanned in order. The minima are exact and the scan is the same, so the choice is
    that of taking one candidate at a time, bit for bit, at about a third of its cost (2.2
    against 6.1 µs per sphere of a jittered lattice at r/Δx = 1.2, 49 circles, one thread).
    """
    for k0 in range(first, last, POLE_BLOCK):
        nk = min(POLE_BLOCK, last - k0)
        for k in range(nk):
            margin[k] = 2.0
        for c in range(nc):
            ux, uy, uz, hc = uh[0, c], uh[1, c], uh[2, c], uh[3, c]
            for k in range(nk):
                margin[k] = min(margin[k], abs(poles[0, k0 + k] * ux + poles[1, k0 + k] * uy
                                               + poles[2, k0 + k] * uz - hc))
        for k in range(nk):
            if margin[k] > best:
                best = margin[k]
                bx, by, bz = poles[0, k0 + k], poles[1, k0 + k], poles[2, k0 + k]
                if best >= POLE_MARGIN_GOOD:
                    return bx, by, bz, best
    return bx, by, bz, best


@njit(cache=True)
def _choose_pole(nc, r, frame, poles):
    """Reference point p̂ far from every circle, from the first N_POLES_FIRST candidates of
    poles (3, K); the dense set (the others) only where needed."""
    # u_c and h_c/r packed once per sphere, one row each: the candidate loops (64 × nc) then
    # read contiguous doubles and divide nothing (same values, same choice)
    uh = np.empty((4, max(nc, 1)))
    for c in range(nc):
        uh[0, c] = frame[c, 0]
        uh[1, c] = frame[c, 1]
        uh[2, c] = frame[c, 2]
        uh[3, c] = frame[c, 9] / r
    margin = np.empty(POLE_BLOCK)
    bx, by, bz, best = _best_pole(nc, uh, poles, 0, N_POLES_FIRST, -1.0, 0.0, 0.0, 1.0, margin)
    if best < POLE_MARGIN_FALLBACK:
        bx, by, bz, best = _best_pole(nc, uh, poles, N_POLES_FIRST, poles.shape[1], best, bx,
                                      by, bz, margin)
    return bx, by, bz, best


@njit(cache=True)
def partition_sphere(i, centres, radii, box, wall_points, wall_normals, start, index, poles,
                     record, ws):
    """Face sums of sphere i (see module docstring).

    box: (3,) periods (0 = not periodic); displacements are minimum-image ones.
    wall_points, wall_normals: (W, 3) plane walls (unit normals into the fluid; W may be 0),
    every centre on the fluid side of each (checked by the caller).
    ws: a :class:`Workspace` with room for the neighbours and walls; record: also fill
    ws.arc_rec and ws.arc_val (sized for it by :func:`workspace`) with every arc.
    On return ws.acc[s] = (Γ_ji, G_ji, F_ij) for the s-th neighbour j of i: Γ_ji = Σ_{P⊂S_i∩B_j}
    w S_P, G_ji = Σ_{P⊂S_i∩B_j} w A_P, and F_ij (3) the part of ∂A_free/∂x_i due to the
    free-surface arcs shared by S_i and S_j. Returns (status, number of circles, number of arcs,
    Σ_P A_P/(n_P+1), exposed area A_i, E_i (3 floats), pole margin, the particle–wall part of
    ∂A_free/∂x_i (3 floats)); all sums over the fluid side of the walls only.
    Vectors are relative to the centre x_i.
    """
    kind, slot_circ, circ_slot, frame = ws.kind, ws.slot_circ, ws.circ_slot, ws.frame
    in_n, ev_n, acc = ws.in_n, ws.ev_n, ws.acc
    xi, yi, zi = centres[i, 0], centres[i, 1], centres[i, 2]
    r = radii[i]
    s0 = start[i]
    k = start[i + 1] - s0
    n_full = 0
    nc = 0
    # 1. caps (paper §III.A step 1)
    for s in range(k):
        j = index[s0 + s]
        for x in range(7):
            acc[s, x] = 0.0
        slot_circ[s] = -1
        dx = min_image(centres[j, 0] - xi, box[0])
        dy = min_image(centres[j, 1] - yi, box[1])
        dz = min_image(centres[j, 2] - zi, box[2])
        d = _length(dx, dy, dz)
        if d == 0.0 and radii[j] == r:
            return STATUS_DUPLICATE, 0, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        kd, h, rho = _cap(r, radii[j], d)
        kind[s] = kd
        if kd == FULL:
            n_full += 1
        elif kd == CIRCLE:
            ux, uy, uz = dx / d, dy / d, dz / d
            ax, ay, az, bx, by, bz = _basis(ux, uy, uz)
            frame[nc, 0], frame[nc, 1], frame[nc, 2] = ux, uy, uz
            frame[nc, 3], frame[nc, 4], frame[nc, 5] = ax, ay, az
            frame[nc, 6], frame[nc, 7], frame[nc, 8] = bx, by, bz
            frame[nc, 9], frame[nc, 10] = h, rho
            frame[nc, 16], frame[nc, 17] = d, radii[j]
            slot_circ[s] = nc
            circ_slot[nc] = s
            ev_n[nc] = 0
            in_n[nc] = 0
            nc += 1
    # 1b. wall caps: circles after the neighbours' (so an identical neighbour circle is taken
    # as the larger cap, see fvpm.geometry.crossings), marked by a negative slot
    for w in range(wall_points.shape[0]):
        ux, uy, uz = -wall_normals[w, 0], -wall_normals[w, 1], -wall_normals[w, 2]
        h = -((xi - wall_points[w, 0]) * ux + (yi - wall_points[w, 1]) * uy
              + (zi - wall_points[w, 2]) * uz)
        if h >= r:
            continue
        ax, ay, az, bx, by, bz = _basis(ux, uy, uz)
        frame[nc, 0], frame[nc, 1], frame[nc, 2] = ux, uy, uz
        frame[nc, 3], frame[nc, 4], frame[nc, 5] = ax, ay, az
        frame[nc, 6], frame[nc, 7], frame[nc, 8] = bx, by, bz
        frame[nc, 9], frame[nc, 10] = h, math.sqrt((r - h) * (r + h))
        frame[nc, 16], frame[nc, 17] = h, 0.0
        circ_slot[nc] = -(w + 1)
        ev_n[nc] = 0
        in_n[nc] = 0
        nc += 1
    # 2. reference point of the area 1-form, and the coverage n(p̂) of its face
    px, py, pz, margin = _choose_pole(nc, r, frame, poles)
    if nc > 0 and margin < POLE_MARGIN_MIN:
        return STATUS_POLE, nc, 0, 0.0, 0.0, 0.0, 0.0, 0.0, margin, 0.0, 0.0, 0.0
    n_pole = n_full
    w_pole = 0    # walls with p̂ behind them
    for c in range(nc):
        ea, eb, dk, sg, kk = pole_frame(r, frame[c, 9], frame[c, 10], frame[c, 0], frame[c, 1],
                                        frame[c, 2], frame[c, 3], frame[c, 4], frame[c, 5],
                                        frame[c, 6], frame[c, 7], frame[c, 8], px, py, pz)
        frame[c, 11], frame[c, 12], frame[c, 13], frame[c, 14], frame[c, 15] = ea, eb, dk, sg, kk
        if sg > 0.0:
            if circ_slot[c] < 0:
                w_pole += 1
            else:
                n_pole += 1
    # 3. circle crossings (paper §III.A step 2): events on both circles of each crossing pair
    circle_crossings(nc, r, ws)
    # 4. arcs of each circle (step 3) and their face sums (step 4, eq 16, 21); the full
    # covers get the whole of every circle's sums, added here in the same order
    (n_arcs, self_area, exp_area, ex, ey, ez, wgx, wgy, wgz, t0, t1, t2,
     t3) = arc_sums(nc, r, n_full, record, ws)
    if n_full > 0:
        for s in range(k):
            if kind[s] == FULL:
                acc[s, 0] += t0
                acc[s, 1] += t1
                acc[s, 2] += t2
                acc[s, 3] += t3
    # 5. the face that holds the pole: + 4π r² f(face), A_P = ∮ ω + 4π r² [p̂ ∈ P]; nothing
    # when that face lies behind a wall
    if w_pole == 0:
        sphere = 4.0 * math.pi * r * r
        self_area += sphere / (n_pole + 1.0)
        if n_pole == 0:
            exp_area += sphere
        wp = sphere * weight(n_pole)
        for s in range(k):
            if kind[s] == FULL:
                acc[s, 3] += wp
            elif kind[s] == CIRCLE and frame[slot_circ[s], 14] > 0.0:
                acc[s, 3] += wp
    return (STATUS_OK, nc, n_arcs, self_area, exp_area, ex, ey, ez, margin, wgx, wgy, wgz)
