"""Circle crossings on one sphere (paper §III.A step 2): which caps contain which circles, and
the entry and exit angles where two circles cross.

Every function here works on the circles of the sphere being partitioned, held in a
:class:`fvpm.geometry.sphere.Workspace` (``frame`` rows: axis u, in-plane basis (a, b),
height h, radius ρ; see there). For each pair of circles either one lies inside the other's
cap (recorded in ``inside``) or they cross at two points, which become entry/exit events on
both circles (``ev``, ``ev_q``). The events are computed in blocks of CROSS_BLOCK pairs by
straight-line loops that LLVM vectorises; :mod:`fvpm.geometry.sweep` then sorts them along
each circle.
"""

import math

from numba import njit

from fvpm.constants import CROSSING_BAND, IDENTICAL_CIRCLE_TOL, TANGENT_TOL
from fvpm.geometry.fastmath import atan2

__all__ = ["circle_crossings", "CROSS_BLOCK", "N_CE", "N_CF", "N_PF"]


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
    and a loop of selects vectorises (checked in the assembly: vsqrtpd on zmm). The numpy
    error model because numba's default one checks math.sqrt's argument, which keeps a loop
    scalar; every square root here is of a non-negative number.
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
def circle_crossings(nc, r, ws):
    """Relations of all pairs of the nc circles on a sphere of radius r (module docstring).

    On return ws.inside[c, 0:ws.in_n[c]] are the circles whose caps contain C_c, and
    ws.ev[c, 0:ws.ev_n[c]] with ws.ev_q the entry/exit events of the caps crossing C_c, in
    the order the pairs were found (which breaks ties of the sort along the circle).
    """
    frame, inside, in_n, slow, pair_f = ws.frame, ws.inside, ws.in_n, ws.slow, ws.pair_f
    cross_i, cross_f, cross_e, ev, ev_q, ev_n = (ws.cross_i, ws.cross_f, ws.cross_e, ws.ev,
                                                 ws.ev_q, ws.ev_n)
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
