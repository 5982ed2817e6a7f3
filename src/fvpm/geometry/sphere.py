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
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from fvpm.constants import (
    CROSSING_BAND,
    IDENTICAL_CIRCLE_TOL,
    POLE_MARGIN_FALLBACK,
    POLE_MARGIN_GOOD,
    POLE_MARGIN_MIN,
    TANGENT_TOL,
)
from fvpm.domain.periodic import min_image
from fvpm.geometry.arcs import arc_pole_area, arc_vector_area, pole_angle, pole_frame, weight
from fvpm.geometry.fastmath import atan2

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
#: Passed to the kernels as one (2112, 3) argument, since numba cannot cache functions that
#: read large global arrays.
POLE_CANDIDATES = np.concatenate([_fibonacci_sphere(64), _fibonacci_sphere(2048)])
POLE_CANDIDATES.setflags(write=False)
N_POLES_FIRST = 64


@njit(cache=True)
def weight_table(k):
    """w(n) of :func:`fvpm.geometry.arcs.weight` for n = 0 … k + 1 (a sphere with k circles)."""
    w = np.empty(k + 2)
    for n in range(k + 2):
        w[n] = weight(n)
    return w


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
    pos_in/pos_out[c, q]: sorted position of the entry/exit event of q on C_c.
    key, order: the sorted angles of the circle being summed and its events in that order.
    bucket, bins: counting-sort bins (2·n + 1) and the bin of each event (see _sort_events).
    trig[:, a]: for the a-th event of the circle being summed, in angular order: t (0), sin t (1),
                cos t (2), pole angle (3); for the arc from event a to a+1: Δt (4),
                ½ ∫ x × dx (5–7), ∫ ω (8). Rows, not columns, so that the loops over events
                are contiguous and vectorise.
    pref[a]:    prefix sums over the arcs of the circle being summed (Γ, G).
    acc[s]:     the sums of neighbour slot s (see partition_sphere).
    slow[:], pair_f[:, x]: the circles q of the current circle's pairs that need the full test,
                and its results (rows PF_*, :func:`_circle_pairs`).
    cross_i[:, x], cross_f[:, x], cross_e[:, x]: the circles (p, o), inputs (rows CF_*) and
                events (rows of N_CE) of the x-th crossing pair of the current block.
    weights[n]: w(n) for n = 0 … k + 1.
    arc_rec, arc_val: per-arc records (circle, position, coverage; t0, t1, ½∫x × dx, ∫ω) when
                partition_sphere is asked to record (the inspection API), else one row.
    Indices are int32 (inside, pos_in and pos_out hold k² of them): half the bytes of int64.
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
    pos_in: np.ndarray
    pos_out: np.ndarray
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
        np.empty((k, k), np.int32), np.empty((k, k), np.int32),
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


#: Rows of Workspace.pair_f, one column per listed circle pair (c, q): u_q, h_q and ρ_q
#: gathered from the frame (0–4); the relation (0 = not crossing, 1 = crossing, 2 = identical
#: with the same orientation, 3 = identical with the opposite one), g_cq, g_qc and sq of
#: :func:`_circle_pairs` (5–8).
PF_Q = 0
PF_REL = 5
PF_GCQ = 6
PF_GQC = 7
PF_SQ = 8
N_PF = 9


@njit(cache=True, error_model='numpy')
def _circle_pairs(r, frame, c, slow, n, pf):
    """Relations of circle c with the n circles q = slow[0:n] on a sphere of radius r.

    Circle c has axis u_c, height h_c, radius ρ_c (frame[c]); so has each q. With
    cu = u_c·u_q and s = |u_c × u_q|, C_c satisfies x·u_q = cu h_c + ρ_c s cos(t − t_q), so C_c
    is inside cap q where cos(t − t_q) > g_cq/(ρ_c s), g_cq = h_q − cu h_c; the half-width φ_c
    of that interval has tan φ_c = sq/g_cq with sq² = Q = r² s² − (h_c² + h_q² − 2 cu h_c h_q),
    the same Q seen from either circle (evaluated as a product on the smaller circle: no
    cancellation against r² when that circle is tiny). 1 − cu and 1 + cu come from
    |u_c ∓ u_q|² to keep the accuracy of nearly (anti)parallel axes. Identical circles
    (IDENTICAL_CIRCLE_TOL) are told apart from crossing ones; tangent circles (sin φ on the
    smaller circle below TANGENT_TOL) count as not crossing.

    Results in pf[PF_*, 0:n]. Both branches of each case are computed and one is selected:
    the outcomes (cu ≥ 0, which circle is smaller) are random, so branches would mispredict,
    and a loop of selects vectorises (no division here; hence the numpy error model).
    """
    ucx, ucy, ucz, hc, rc = frame[c, 0], frame[c, 1], frame[c, 2], frame[c, 9], frame[c, 10]
    # gathered into rows first: LLVM does not vectorise the loop below with gathers
    for e in range(n):
        q = slow[e]
        pf[PF_Q, e] = frame[q, 0]
        pf[PF_Q + 1, e] = frame[q, 1]
        pf[PF_Q + 2, e] = frame[q, 2]
        pf[PF_Q + 3, e] = frame[q, 9]
        pf[PF_Q + 4, e] = frame[q, 10]
    for e in range(n):
        uqx, uqy, uqz = pf[PF_Q, e], pf[PF_Q + 1, e], pf[PF_Q + 2, e]
        hq, rq = pf[PF_Q + 3, e], pf[PF_Q + 4, e]
        cu = ucx * uqx + ucy * uqy + ucz * uqz
        wx = ucy * uqz - ucz * uqy
        wy = ucz * uqx - ucx * uqz
        wz = ucx * uqy - ucy * uqx
        s = math.sqrt(wx * wx + wy * wy + wz * wz)
        same = cu >= 0.0
        dx, dy, dz = ucx - uqx, ucy - uqy, ucz - uqz
        omc = 0.5 * (dx * dx + dy * dy + dz * dz)          # 1 − cu
        dx, dy, dz = ucx + uqx, ucy + uqy, ucz + uqz
        opc = 0.5 * (dx * dx + dy * dy + dz * dz)          # 1 + cu
        g_cq = ((hq - hc) + omc * hc) if same else ((hq + hc) - opc * hc)
        g_qc = ((hc - hq) + omc * hq) if same else ((hc + hq) - opc * hq)
        offset = abs(hc - hq) if same else abs(hc + hq)
        ident = (s <= IDENTICAL_CIRCLE_TOL) & (offset <= IDENTICAL_CIRCLE_TOL * r)
        # Q = ρ_c² s² − g_cq² = ρ_q² s² − g_qc², as a product on the smaller circle
        small = rc <= rq
        rs = (rc if small else rq) * s
        g = g_cq if small else g_qc
        qq = (rs - g) * (rs + g)
        sq = math.sqrt(qq) if qq > 0.0 else 0.0
        cross = sq > TANGENT_TOL * s * (rc if small else rq)   # sin φ on the smaller circle
        pf[PF_REL, e] = (2.0 if cu > 0.0 else 3.0) if ident else (1.0 if cross else 0.0)
        pf[PF_GCQ, e] = g_cq
        pf[PF_GQC, e] = g_qc
        pf[PF_SQ, e] = 0.0 if ident else sq


@njit(cache=True)
def _best_pole(nc, uh, poles, best, bx, by, bz):
    """Improve (best, p̂) over the candidates: max over p̂ of min_c |p̂·u_c − h_c/r|.

    uh[:, c] = (u_c, h_c/r), packed by :func:`_choose_pole`. The first candidate with the
    largest margin wins; the search stops at one with POLE_MARGIN_GOOD. The minimum over the
    circles is taken in full, without an early exit: the same choice, and about 3 % faster
    over the whole kernel than a loop that branches on every circle (mispredicted). It stays
    scalar: LLVM vectorises a floating-point min reduction only under fast-math.
    """
    for k in range(poles.shape[0]):
        px, py, pz = poles[k, 0], poles[k, 1], poles[k, 2]
        margin = 2.0
        for c in range(nc):
            margin = min(margin, abs(px * uh[0, c] + py * uh[1, c] + pz * uh[2, c] - uh[3, c]))
        if margin > best:
            best = margin
            bx, by, bz = px, py, pz
            if best >= POLE_MARGIN_GOOD:
                break
    return bx, by, bz, best


@njit(cache=True)
def _choose_pole(nc, r, frame, poles, poles_dense):
    """Reference point p̂ far from every circle; the dense candidate set only where needed."""
    # u_c and h_c/r packed once per sphere, one row each: the candidate loops (64 × nc) then
    # read contiguous doubles and divide nothing (same values, same choice)
    uh = np.empty((4, max(nc, 1)))
    for c in range(nc):
        uh[0, c] = frame[c, 0]
        uh[1, c] = frame[c, 1]
        uh[2, c] = frame[c, 2]
        uh[3, c] = frame[c, 9] / r
    bx, by, bz, best = _best_pole(nc, uh, poles, -1.0, 0.0, 0.0, 1.0)
    if best < POLE_MARGIN_FALLBACK:
        bx, by, bz, best = _best_pole(nc, uh, poles_dense, best, bx, by, bz)
    return bx, by, bz, best


@njit(cache=True, inline='always')
def _wrap_angle(t):
    """t ∈ (−2π, 4π) mapped to [0, 2π)."""
    two_pi = 2.0 * math.pi
    # selects, not branches: the sign of t is random and mispredicted branches cost more
    t = t + (two_pi if t < 0.0 else 0.0)
    t = t - (two_pi if t >= two_pi else 0.0)   # (−0 becomes +0)
    return 0.0 if t >= two_pi else t           # −tiny + 2π rounds to 2π


@njit(cache=True, inline='always')
def _angle_on(x, y, z, ux, uy, uz, ax, ay, az, bx, by, bz, h):
    """Angle, cos and sin of the point (x, y, z) (on the sphere, near the circle) on the circle
    with axis u, basis (a, b) and height h."""
    px = x - h * ux
    py = y - h * uy
    pz = z - h * uz
    ya = px * ax + py * ay + pz * az
    yb = px * bx + py * by + pz * bz
    nrm = 1.0 / math.sqrt(ya * ya + yb * yb)
    return _wrap_angle(atan2(yb, ya)), ya * nrm, yb * nrm


#: Rows of Workspace.cross_f, one column per crossing pair: frame columns 0–10 of the primary
#: circle p (u, a, b, h, ρ; see Workspace), columns 0–9 of the other circle o (v, va, vb, hv),
#: and sq, g of :func:`_circle_pairs` on circle p.
CF_P = 0
CF_O = 11
CF_SQ = 21
CF_G = 22
N_CF = 23
#: Rows of Workspace.cross_e: (t, cos t, sin t) of the entry into cap o (0–2) and the exit from
#: it (3–5) on circle p, of the entry into cap p (6–8) and the exit (9–11) on circle o; rows
#: 12–17 hold the two crossing points (x, y, z of the exit from cap o, then of the entry).
N_CE = 18
#: Crossing pairs computed together (see _flush_crossings).
CROSS_BLOCK = 64


@njit(cache=True, error_model='numpy')
def _crossing_events(cf, ce, n):
    """Entry/exit events of n crossing pairs on both circles, from ONE pair of crossing points.

    Circle p (the primary, the smaller one) has axis u, basis (a, b), height h, radius ρ; the
    other circle o has axis v, basis (va, vb), height hv. On circle p the interval inside cap o
    is centred on t_o = atan2(v·b, v·a) with half-width φ = atan2(sq, g) (see
    :func:`_circle_pairs`); cos and sin of t_o ∓ φ follow by the angle-sum formulas. The two
    crossing points X_in, X_out are then located on circle o by projection, so that both
    circles are cut at the same points: computing the angles on each circle separately would
    place the cuts of nearly identical circles (axes at angle s) apart by ~ε/s and break the
    closure of the faces. Where C_p enters cap o, C_o leaves cap p (two positively oriented
    boundaries cross in opposite senses), so X_out is the entry and X_in the exit on circle o.

    cf: (N_CF, ≥ n) inputs, ce: (N_CE, ≥ n) results (rows CF_*, and the comment on N_CE).
    Why three loops over the pairs instead of one: each is straight-line code on rows
    (polynomial atan2, selects), which LLVM vectorises (8 pairs per instruction with AVX-512),
    but only while its loads × stores stay within LLVM's limit of runtime alias checks (128);
    the single loop (23 input and 12 output rows) ran scalar, at 3.6× the time. The division
    by zero check of numba's default error model would also keep them scalar; no division
    here can be by zero (sq² + g² > 0 and qa² + qb² > 0 for crossing circles).
    """
    # on circle p: centre angle t_o and half-width φ of the interval inside cap o
    for x in range(n):
        vx, vy, vz = cf[CF_O, x], cf[CF_O + 1, x], cf[CF_O + 2, x]
        qa = vx * cf[CF_P + 3, x] + vy * cf[CF_P + 4, x] + vz * cf[CF_P + 5, x]
        qb = vx * cf[CF_P + 6, x] + vy * cf[CF_P + 7, x] + vz * cf[CF_P + 8, x]
        nq = 1.0 / math.sqrt(qa * qa + qb * qb)   # sqrt, not hypot: no overflow possible
        ct, st = qa * nq, qb * nq
        sq = cf[CF_SQ, x]
        g = cf[CF_G, x]
        nf = 1.0 / math.sqrt(sq * sq + g * g)
        cs, ss = g * nf, sq * nf
        tq = atan2(qb, qa)      # polynomial atan2 of fvpm.geometry.fastmath (≤ 2 ulp)
        phi = atan2(sq, g)
        ce[0, x] = _wrap_angle(tq - phi)
        ce[1, x] = ct * cs + st * ss
        ce[2, x] = st * cs - ct * ss
        ce[3, x] = _wrap_angle(tq + phi)
        ce[4, x] = ct * cs - st * ss
        ce[5, x] = st * cs + ct * ss
    # the two crossing points, on circle p
    for x in range(n):
        h = cf[CF_P + 9, x]
        rho = cf[CF_P + 10, x]
        c_in, s_in, c_out, s_out = ce[1, x], ce[2, x], ce[4, x], ce[5, x]
        for d in range(3):
            hu = h * cf[CF_P + d, x]
            ce[12 + d, x] = hu + rho * (c_out * cf[CF_P + 3 + d, x] + s_out * cf[CF_P + 6 + d, x])
            ce[15 + d, x] = hu + rho * (c_in * cf[CF_P + 3 + d, x] + s_in * cf[CF_P + 6 + d, x])
    # their angles on circle o
    for x in range(n):
        vx, vy, vz = cf[CF_O, x], cf[CF_O + 1, x], cf[CF_O + 2, x]
        vax, vay, vaz = cf[CF_O + 3, x], cf[CF_O + 4, x], cf[CF_O + 5, x]
        vbx, vby, vbz = cf[CF_O + 6, x], cf[CF_O + 7, x], cf[CF_O + 8, x]
        hv = cf[CF_O + 9, x]
        ce[6, x], ce[7, x], ce[8, x] = _angle_on(ce[12, x], ce[13, x], ce[14, x], vx, vy, vz,
                                                 vax, vay, vaz, vbx, vby, vbz, hv)
        ce[9, x], ce[10, x], ce[11, x] = _angle_on(ce[15, x], ce[16, x], ce[17, x], vx, vy, vz,
                                                   vax, vay, vaz, vbx, vby, vbz, hv)


@njit(cache=True)
def _flush_crossings(n_cross, cross_i, cross_f, cross_e, ev, ev_q, ev_n):
    """Events of the n_cross crossing pairs listed in cross_i, cross_f, appended to both circles.

    The pairs come in blocks of at most CROSS_BLOCK (in the order they were found, so the
    event order on each circle, which breaks ties of the sort, is that of the pairs): the rows
    of one block stay in the L1 cache, and :func:`_crossing_events` runs on them vectorised.
    """
    _crossing_events(cross_f, cross_e, n_cross)
    for x in range(n_cross):
        for side in range(2):     # circle p (rows 0–5 of cross_e), then circle o (6–11)
            c = cross_i[side, x]
            q = cross_i[1 - side, x]
            n = ev_n[c]
            for j in range(2):
                for d in range(3):
                    ev[c, n + j, d] = cross_e[6 * side + 3 * j + d, x]
            ev_q[c, n] = q + 1
            ev_q[c, n + 1] = -(q + 1)
            ev_n[c] = n + 2


@njit(cache=True, inline='always')
def _sort_events(ev, c, ne, key, order, bucket, bins):
    """order[0:ne] = events of circle c sorted by angle, key = their angles.

    A counting sort into 2·ne equal angular bins (bucket needs 2·ne + 1 entries, bins ne)
    followed by an insertion sort, which then only moves the few events that share a bin:
    linear in the number of events rather than quadratic, and with few mispredicted branches
    (with a fixed 64 bins, crowded circles spent most of the sort in the insertion sort).
    Ties keep their event order, so the result is deterministic.
    """
    nb = 2 * ne
    scale = nb / (2.0 * math.pi)
    for b in range(nb + 1):
        bucket[b] = 0
    for e in range(ne):
        # clamped at both ends: a NaN angle (int(NaN) is the most negative integer) must not
        # index outside bucket
        b = min(max(int(ev[c, e, 0] * scale), 0), nb - 1)
        bins[e] = b
        bucket[b + 1] += 1
    total = 0
    for b in range(nb + 1):
        total += bucket[b]
        bucket[b] = total
    for e in range(ne):
        b = bins[e]
        pos = bucket[b]
        order[pos] = e
        key[pos] = ev[c, e, 0]
        bucket[b] = pos + 1
    for e in range(1, ne):
        tt = key[e]
        if key[e - 1] > tt:
            o = order[e]
            b = e - 1
            while b >= 0 and key[b] > tt:
                key[b + 1] = key[b]
                order[b + 1] = order[b]
                b -= 1
            key[b + 1] = tt
            order[b + 1] = o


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
    (kind, slot_circ, circ_slot, frame, inside, in_n, ev, ev_q, ev_n, pos_in, pos_out, key,
     order, bucket, bins, trig, pref, acc, slow, pair_f, cross_i, cross_f, cross_e, weights,
     arc_rec, arc_val) = ws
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
    # as the larger cap, see _circle_pairs), marked by a negative slot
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
    px, py, pz, margin = _choose_pole(nc, r, frame, poles[:N_POLES_FIRST],
                                      poles[N_POLES_FIRST:])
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
    r2 = r * r
    n_cross = 0
    for c in range(nc):
        # scalars, not row views: a view costs an atomic incref/decref pair per pair (c, q)
        ucx, ucy, ucz, hc, rc = frame[c, 0], frame[c, 1], frame[c, 2], frame[c, 9], frame[c, 10]
        # fast path, without branches (its outcomes are random, mispredicted branches cost
        # more than the stores): circles clearly outside the crossing band
        # cos(α_c+α_q) < cu < cos(α_c−α_q) only record which one lies inside the other's cap
        # (always stored, counted where true); the others are listed for the slow path
        n_slow = 0
        nic = in_n[c]
        for q in range(c + 1, nc):
            cu = ucx * frame[q, 0] + ucy * frame[q, 1] + ucz * frame[q, 2]
            hq = frame[q, 9]
            hh = hc * hq
            rr = rc * frame[q, 10]
            far = ((abs(cu) < 1.0 - CROSSING_BAND)
                   & ((cu * r2 < hh - rr - CROSSING_BAND * r2)
                      | (cu * r2 > hh + rr + CROSSING_BAND * r2)))
            inside[c, nic] = q
            nic += 1 if far & (hq - cu * hc < 0.0) else 0
            niq = in_n[q]
            inside[q, niq] = c
            in_n[q] = niq + (1 if far & (hc - cu * hq < 0.0) else 0)
            slow[n_slow] = q
            n_slow += 0 if far else 1
        in_n[c] = nic
        _circle_pairs(r, frame, c, slow, n_slow, pair_f)
        for e in range(n_slow):
            q = slow[e]
            rel = pair_f[PF_REL, e]
            if rel == 1.0:     # cut both circles at the same two points (smaller one first)
                small = rc <= frame[q, 10]
                p = c if small else q
                o = q if small else c
                cross_i[0, n_cross] = p
                cross_i[1, n_cross] = o
                for x in range(11):
                    cross_f[CF_P + x, n_cross] = frame[p, x]
                for x in range(10):
                    cross_f[CF_O + x, n_cross] = frame[o, x]
                cross_f[CF_SQ, n_cross] = pair_f[PF_SQ, e]
                cross_f[CF_G, n_cross] = pair_f[PF_GCQ, e] if small else pair_f[PF_GQC, e]
                n_cross += 1
                if n_cross == CROSS_BLOCK:
                    _flush_crossings(n_cross, cross_i, cross_f, cross_e, ev, ev_q, ev_n)
                    n_cross = 0
            elif rel == 2.0:       # same circle, same side: the later cap is the smaller one
                inside[q, in_n[q]] = c
                in_n[q] += 1
            elif rel == 0.0:
                if pair_f[PF_GCQ, e] < 0.0:
                    inside[c, in_n[c]] = q
                    in_n[c] += 1
                if pair_f[PF_GQC, e] < 0.0:
                    inside[q, in_n[q]] = c
                    in_n[q] += 1
            # rel == 3: same circle, complementary caps: neither contains the other's circle
    _flush_crossings(n_cross, cross_i, cross_f, cross_e, ev, ev_q, ev_n)
    # 4. arcs of each circle (step 3) and their face sums (step 4, eq 16, 21)
    two_pi = 2.0 * math.pi
    self_area = 0.0
    exp_area = 0.0
    ex = 0.0
    ey = 0.0
    ez = 0.0
    wgx = 0.0
    wgy = 0.0
    wgz = 0.0
    n_arcs = 0
    for c in range(nc):
        ux, uy, uz = frame[c, 0], frame[c, 1], frame[c, 2]
        ax, ay, az = frame[c, 3], frame[c, 4], frame[c, 5]
        bx, by, bz = frame[c, 6], frame[c, 7], frame[c, 8]
        h, rho = frame[c, 9], frame[c, 10]
        ea, eb, dk, sg = frame[c, 11], frame[c, 12], frame[c, 13], frame[c, 14]
        dd, rj = frame[c, 16], frame[c, 17]
        sc = circ_slot[c]
        on_wall = sc < 0
        ne = ev_n[c]
        # coverage at t = 0, by neighbours (m) and by walls (mw): full covers, caps containing
        # the whole circle, and crossing caps whose interval wraps through t = 0 (entry angle
        # after exit angle)
        m = n_full
        mw = 0
        for e in range(in_n[c]):
            if circ_slot[inside[c, e]] < 0:
                mw += 1
            else:
                m += 1
        for e in range(0, ne, 2):
            if ev[c, e, 0] > ev[c, e + 1, 0]:
                if circ_slot[ev_q[c, e] - 1] < 0:
                    mw += 1
                else:
                    m += 1
        _sort_events(ev, c, ne, key, order, bucket, bins)
        if ne == 0:
            n_seg = 1
            trig[0, 0] = 0.0
            trig[1, 0] = 0.0
            trig[2, 0] = 1.0
        else:
            n_seg = ne
            for a in range(ne):
                o = order[a]
                trig[0, a] = key[a]
                trig[1, a] = ev[c, o, 2]
                trig[2, a] = ev[c, o, 1]
        # straight-line loops over rows of trig: LLVM vectorises them (polynomial atan2)
        for a in range(n_seg):
            trig[3, a] = pole_angle(trig[2, a], trig[1, a], ea, eb, dk)
        trig[0, n_seg] = trig[0, 0] + two_pi   # the last arc ends where the first starts
        trig[1, n_seg] = trig[1, 0]
        trig[2, n_seg] = trig[2, 0]
        trig[3, n_seg] = trig[3, 0]
        for a in range(n_seg):
            dt = trig[0, a + 1] - trig[0, a]
            lx, ly, lz = arc_vector_area(h, rho, ux, uy, uz, ax, ay, az, bx, by, bz, dt,
                                         trig[1, a], trig[2, a], trig[1, a + 1], trig[2, a + 1])
            trig[4, a] = dt
            trig[5, a] = lx
            trig[6, a] = ly
            trig[7, a] = lz
            trig[8, a] = arc_pole_area(r, h, sg, dt, trig[3, a], trig[3, a + 1])
        pref[0, 0] = 0.0
        pref[0, 1] = 0.0
        pref[0, 2] = 0.0
        pref[0, 3] = 0.0
        own0 = 0.0
        own1 = 0.0
        own2 = 0.0
        own3 = 0.0
        # weights of the faces outside (coverage m) and inside (m + 1) cap c, read from the
        # table as m steps by ±1 (no division); the event loop has no branch on whether an
        # event enters or leaves a cap (their order is random: mispredicted branches)
        w_m = weights[m]
        wo = weights[m + 1]
        for a in range(n_seg):
            if ne > 0:
                qq = ev_q[c, order[a]]
                enter = qq > 0
                q = abs(qq) - 1
                pos_in[c, q] = a if enter else pos_in[c, q]
                pos_out[c, q] = pos_out[c, q] if enter else a
                step = 1 if enter else -1
                q_wall = circ_slot[q] < 0
                mw += step if q_wall else 0
                m += 0 if q_wall else step
                w_m = weights[m]
                wo = weights[m + 1]
            dt = trig[4, a]
            lx = trig[5, a]
            ly = trig[6, a]
            lz = trig[7, a]
            om = trig[8, a]
            if mw == 0 and not on_wall:
                # faces: inside cap c has coverage m+1, outside m
                dw = wo - w_m
                pref[a + 1, 0] = pref[a, 0] + dw * lx
                pref[a + 1, 1] = pref[a, 1] + dw * ly
                pref[a + 1, 2] = pref[a, 2] + dw * lz
                pref[a + 1, 3] = pref[a, 3] + dw * om
                own0 += wo * lx
                own1 += wo * ly
                own2 += wo * lz
                own3 += wo * om
                self_area += wo * om      # 1/(m+2) − 1/(m+1) = w(m+1), bitwise
                if m == 0:
                    exp_area -= om
                    ex -= lx
                    ey -= ly
                    ez -= lz
                    # free-surface arc between S_i and S_j: its part of ∂A_free/∂x_i (eq 27–28,
                    # docs/method.md §6), (r_j τ̂_nj − r_i τ̂_ni)/d with τ̂_ni = ∫ (x_j − x) dt and
                    # τ̂_nj = ∫ (x_i − x) dt; with I = ∫ (x − x_i) dt this is
                    # ((r_i − r_j) I − r_i d Δt u)/d
                    ds = trig[1, a + 1] - trig[1, a]
                    dc = trig[2, a + 1] - trig[2, a]
                    cf = (r - rj) / dd
                    acc[sc, 4] += cf * (h * dt * ux + rho * (ds * ax - dc * bx)) - r * dt * ux
                    acc[sc, 5] += cf * (h * dt * uy + rho * (ds * ay - dc * by)) - r * dt * uy
                    acc[sc, 6] += cf * (h * dt * uz + rho * (ds * az - dc * bz)) - r * dt * uz
            elif mw == 0:
                # wall arc: the face inside (behind the wall) weighs 0, the one outside has
                # coverage m: weights 0 − w(m) for Γ, 0 − 1/(m+1) for the self term
                pref[a + 1, 0] = pref[a, 0] - w_m * lx
                pref[a + 1, 1] = pref[a, 1] - w_m * ly
                pref[a + 1, 2] = pref[a, 2] - w_m * lz
                pref[a + 1, 3] = pref[a, 3] - w_m * om
                self_area -= om / (m + 1.0)
                if m == 0:
                    exp_area -= om
                    ex -= lx
                    ey -= ly
                    ez -= lz
                    wgx -= r * dt * ux     # r Δt n_w (module docstring), u = −n_w
                    wgy -= r * dt * uy
                    wgz -= r * dt * uz
            else:
                # behind another wall: both faces weigh 0
                for x in range(4):
                    pref[a + 1, x] = pref[a, x]
            if record:
                arc_rec[n_arcs, 0] = c
                arc_rec[n_arcs, 1] = a
                arc_rec[n_arcs, 2] = m if mw == 0 else -1
                arc_val[n_arcs, 0] = trig[0, a]
                arc_val[n_arcs, 1] = trig[0, a + 1]
                arc_val[n_arcs, 2] = lx
                arc_val[n_arcs, 3] = ly
                arc_val[n_arcs, 4] = lz
                arc_val[n_arcs, 5] = om
            n_arcs += 1
        # arcs of C_c inside other caps go to those caps' Γ and G (caps of walls have none)
        if not on_wall:
            acc[sc, 0] += own0
            acc[sc, 1] += own1
            acc[sc, 2] += own2
            acc[sc, 3] += own3
        for e in range(0, ne, 2):
            q = ev_q[c, e] - 1
            sq_ = circ_slot[q]
            if sq_ < 0:
                continue
            a0 = pos_in[c, q]
            a1 = pos_out[c, q]
            # the arcs from a0 to a1, through t = 0 where a0 > a1 (a select: wrapping
            # intervals are random); (0 − p0) + p1 is p1 − p0 bit for bit
            wrap = a0 > a1
            for x in range(4):
                acc[sq_, x] += ((pref[n_seg, x] if wrap else 0.0) - pref[a0, x]) + pref[a1, x]
        for e in range(in_n[c]):
            sq_ = circ_slot[inside[c, e]]
            if sq_ < 0:
                continue
            for x in range(4):
                acc[sq_, x] += pref[n_seg, x]
        if n_full > 0:
            for s in range(k):
                if kind[s] == FULL:
                    for x in range(4):
                        acc[s, x] += pref[n_seg, x]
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
