"""The arcs of each circle on one sphere and their face sums (paper §III.A steps 3–4, eq 16, 21).

The events of a circle (where it enters and leaves the caps that cross it, from
:mod:`fvpm.geometry.crossings`) are sorted by angle; between two consecutive events lies an
arc, whose coverage m (the number of other caps over it) is read off the sweep. An arc of C_c
separates the face inside cap c (coverage m + 1) from the face outside (coverage m), so every
face sum is a sum over arcs of the difference of the two faces' weights times the arc's
integrals (½ ∫ x × dx for area vectors, the area 1-form for areas; :mod:`fvpm.geometry.arcs`).
Prefix sums along the circle then give each crossing cap the part of the circle inside it.
"""

import math

import numpy as np
from numba import njit

from fvpm.geometry.arcs import arc_pole_area, arc_vector_area, pole_angle, weight

__all__ = ["arc_sums", "weight_table"]


@njit(cache=True)
def weight_table(k):
    """w(n) of :func:`fvpm.geometry.arcs.weight` for n = 0 … k + 1 (a sphere with k circles)."""
    w = np.empty(k + 2)
    for n in range(k + 2):
        w[n] = weight(n)
    return w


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


@njit(cache=True, inline='always')
def arc_sums(nc, r, n_full, record, ws):
    """Face sums over the arcs of the nc circles of a sphere of radius r (module docstring).

    n_full: the neighbours whose balls contain the whole sphere (they cover every face).
    Adds to ws.acc the neighbour sums of the circles' own caps and of the caps crossing them
    or containing them; with record, fills ws.arc_rec and ws.arc_val with every arc.
    Returns (number of arcs, Σ_P A_P/(n_P+1) without the pole face, exposed area A_i and E_i
    without the pole face, the particle–wall part of ∂A_free/∂x_i (3 floats), and the sums
    (Γ, G: 4 floats) of every circle's whole length, which each full cover receives).
    """
    frame, circ_slot, inside, in_n = ws.frame, ws.circ_slot, ws.inside, ws.in_n
    ev, ev_q, ev_n, rank = ws.ev, ws.ev_q, ws.ev_n, ws.rank
    key, order, bucket, bins, trig, pref = ws.key, ws.order, ws.bucket, ws.bins, ws.trig, ws.pref
    acc, weights, arc_rec, arc_val = ws.acc, ws.weights, ws.arc_rec, ws.arc_val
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
    t0 = 0.0
    t1 = 0.0
    t2 = 0.0
    t3 = 0.0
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
        # running prefix sums in registers (stored for the distribution below): a sum read
        # back from pref would wait for the store of the previous arc at every arc
        p0 = 0.0
        p1 = 0.0
        p2 = 0.0
        p3 = 0.0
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
                o = order[a]
                rank[c, o] = a
                qq = ev_q[c, o]
                q = abs(qq) - 1
                step = 1 if qq > 0 else -1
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
                p0 += dw * lx
                p1 += dw * ly
                p2 += dw * lz
                p3 += dw * om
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
                p0 -= w_m * lx
                p1 -= w_m * ly
                p2 -= w_m * lz
                p3 -= w_m * om
                self_area -= om / (m + 1.0)
                if m == 0:
                    exp_area -= om
                    ex -= lx
                    ey -= ly
                    ez -= lz
                    wgx -= r * dt * ux     # r Δt n_w (module docstring), u = −n_w
                    wgy -= r * dt * uy
                    wgz -= r * dt * uz
            # (behind another wall both faces weigh 0: the sums do not change)
            pref[a + 1, 0] = p0
            pref[a + 1, 1] = p1
            pref[a + 1, 2] = p2
            pref[a + 1, 3] = p3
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
            a0 = rank[c, e]
            a1 = rank[c, e + 1]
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
        t0 += pref[n_seg, 0]
        t1 += pref[n_seg, 1]
        t2 += pref[n_seg, 2]
        t3 += pref[n_seg, 3]
    return (n_arcs, self_area, exp_area, ex, ey, ez, wgx, wgy, wgz, t0, t1, t2, t3)
