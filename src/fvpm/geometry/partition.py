"""Inspection of one sphere's partition into elementary surfaces (paper §III.A, Fig. 1).

The fast kernel never builds the elementary surfaces: it sums arc integrals directly into the
face sums (see :mod:`fvpm.geometry.sphere`). This module runs the same kernel on one sphere
with arc recording switched on and regroups the arcs into the elementary surfaces of the
paper's set-operation partition (eq 17–18): an elementary surface is the set of points of S_i
covered by one fixed set of other balls. It may be disconnected (the paper's definition, not
connected components). For each one: n_P, A_P, S_P and its bounding arcs with orientation.

Where two cap circles coincide, the symbolic order of the kernel makes a zero-area surface
between them appear; it is listed (area 0 to round-off) and carries no weight in any sum.
"""

from dataclasses import dataclass

import numpy as np

from fvpm.constants import EMPTY_SURFACE_TOL
from fvpm.geometry.sphere import (FULL, POLE_CANDIDATES, STATUS_OK,
                                  _choose_pole, partition_sphere, workspace)
from fvpm.domain import Domain
from fvpm.validation import check_centres_radii

__all__ = ["Arc", "ElementarySurface", "SpherePartition", "sphere_partition"]


@dataclass(frozen=True)
class Arc:
    """One arc of a cap circle on S_i, counter-clockwise about the circle's axis u.

    neighbour: index j of the ball whose cap circle carries the arc.
    t0, t1: angles [rad] on the circle x(t) = x_i + h u + ρ (cos t a + sin t b).
    inner, outer: indices (into SpherePartition.surfaces) of the surface on the cap side
    (left of the arc seen from outside) and of the one on the other side.
    vector: ½ ∫ x × dx [m²] (origin x_i); pole_area: ∫ ω [m²] (see fvpm.geometry.arcs).
    start, end: (3,) end points [m].
    """

    neighbour: int
    t0: float
    t1: float
    inner: int
    outer: int
    vector: np.ndarray
    pole_area: float
    start: np.ndarray
    end: np.ndarray


@dataclass(frozen=True)
class ElementarySurface:
    """Points of S_i inside exactly the balls ``covered_by`` (indices of the caller's balls).

    n: number of covering balls (n_P; the paper's σ⁺, σ⁻ = n + 1); area A_P [m²]; vector
    S_P = ∫ n̂ dA [m²]; arcs: (arc index, +1 if the surface is on the arc's left, −1 if not);
    degenerate: zero area (|A_P| ≤ EMPTY_SURFACE_TOL r²), made by triple points or
    coincident circles.
    """

    covered_by: tuple
    n: int
    area: float
    vector: np.ndarray
    arcs: tuple
    degenerate: bool


@dataclass(frozen=True)
class SpherePartition:
    """Partition of sphere ``index`` (centre, radius) by its neighbours."""

    index: int
    centre: np.ndarray
    radius: float
    neighbours: np.ndarray
    circles: dict          # neighbour j -> (u, a, b, h, rho)
    full_covers: tuple     # neighbours whose ball contains all of S_i
    arcs: tuple
    surfaces: tuple
    pole: np.ndarray

    def table(self) -> str:
        """The non-degenerate surfaces as a text table (n_P, A_P, S_P, arcs, covering balls)."""
        real = [s for s in self.surfaces if not s.degenerate]
        lines = [f"sphere {self.index}: r = {self.radius:.6g}, {len(self.neighbours)} neighbours, "
                 f"{len(self.circles)} circles, {len(self.arcs)} arcs, "
                 f"{len(real)} elementary surfaces (+{len(self.surfaces) - len(real)} of zero "
                 "area at triple points or coincident circles)",
                 f"{'n_P':>4} {'A_P':>14} {'S_P':>44}  arcs  covered by"]
        for s in sorted(real, key=lambda s: (s.n, s.covered_by)):
            vec = " ".join(f"{v:14.6e}" for v in s.vector)
            cov = ",".join(str(c) for c in s.covered_by) or "-"
            lines.append(f"{s.n:>4} {s.area:14.6e} {vec}  {len(s.arcs):>4}  {cov}")
        return "\n".join(lines)


def sphere_partition(i: int, centres, radii, box=None) -> SpherePartition:
    """Elementary surfaces of sphere i of the balls (centres (N,3), radii (N,), float64).

    box: periods of a periodic box as in :func:`fvpm.geometry.compute_geometry`.
    """
    centres, radii = check_centres_radii(centres, radii)
    box = Domain.from_box(box).check(radii).periods
    n = len(radii)
    if not 0 <= i < n:
        raise ValueError(f"i: particle index {i} outside 0..{n - 1}")
    diff = centres - centres[i]
    periodic = box > 0.0
    safe = np.where(periodic, box, 1.0)
    diff = np.where(periodic, diff - safe * np.floor(diff / safe + 0.5), diff)
    d2 = np.sum(diff ** 2, axis=1)
    reach = radii + radii[i]
    nbrs = np.flatnonzero(d2 < reach * reach)
    nbrs = nbrs[nbrs != i].astype(np.int64)
    start = np.zeros(n + 1, np.int64)
    start[i + 1:] = len(nbrs)
    ws = workspace(len(nbrs), 0, True)
    no_walls = np.zeros((0, 3))
    out = partition_sphere(i, centres, radii, box, no_walls, no_walls, start, nbrs,
                           POLE_CANDIDATES, True, ws)
    status, nc, n_arcs = out[0], out[1], out[2]
    if status != STATUS_OK:
        raise ValueError(f"centres/radii: sphere {i} cannot be partitioned (status {status})")
    return _regroup(i, centres[i].copy(), float(radii[i]), nbrs, ws, nc, n_arcs)


def _arc_cover(ws, c, pos, nbrs, full):
    """Indices of the balls (other than the arc's own) that contain the arc at position pos."""
    cover = set(full)
    for e in range(ws.in_n[c]):
        cover.add(int(nbrs[ws.circ_slot[ws.inside[c, e]]]))
    for e in range(0, ws.ev_n[c], 2):
        q = ws.ev_q[c, e] - 1
        a0, a1 = ws.rank[c, e], ws.rank[c, e + 1]
        if (a0 <= pos < a1) if a0 <= a1 else (pos >= a0 or pos < a1):
            cover.add(int(nbrs[ws.circ_slot[q]]))
    return cover


def _regroup(i, centre, r, nbrs, ws, nc, n_arcs):
    full = tuple(int(nbrs[s]) for s in range(len(nbrs)) if ws.kind[s] == FULL)
    circles = {}
    for c in range(nc):
        f = ws.frame[c]
        circles[int(nbrs[ws.circ_slot[c]])] = (f[0:3].copy(), f[3:6].copy(), f[6:9].copy(),
                                               float(f[9]), float(f[10]))
    keys = {}
    surf_arcs = []

    def surface(key):
        if key not in keys:
            keys[key] = len(keys)
            surf_arcs.append([])
        return keys[key]

    arcs = []
    for k in range(n_arcs):
        c, pos, _m = (int(v) for v in ws.arc_rec[k])
        t0, t1, lx, ly, lz, om = ws.arc_val[k]
        own = int(nbrs[ws.circ_slot[c]])
        cover = _arc_cover(ws, c, pos, nbrs, full)
        inner = surface(tuple(sorted(cover | {own})))
        outer = surface(tuple(sorted(cover)))
        u, a, b, h, rho = circles[own]
        p0 = centre + h * u + rho * (np.cos(t0) * a + np.sin(t0) * b)
        p1 = centre + h * u + rho * (np.cos(t1) * a + np.sin(t1) * b)
        arcs.append(Arc(own, float(t0), float(t1), inner, outer, np.array([lx, ly, lz]),
                        float(om), p0, p1))
        surf_arcs[inner].append((k, 1))
        surf_arcs[outer].append((k, -1))
    # the surface that holds the reference point p̂ gets the 4π r² of A_P = ∮ ω + 4π r² [p̂ ∈ P]
    pole = _pole_of(ws, nc, r)
    pole_key = tuple(sorted(set(full) | {int(nbrs[ws.circ_slot[c]]) for c in range(nc)
                                         if ws.frame[c, 14] > 0.0}))
    pole_index = surface(pole_key)
    surfaces = []
    for key, idx in sorted(keys.items(), key=lambda kv: kv[1]):
        vec = np.zeros(3)
        area = 4.0 * np.pi * r * r if idx == pole_index else 0.0
        for k, sign in surf_arcs[idx]:
            vec += sign * arcs[k].vector
            area += sign * arcs[k].pole_area
        surfaces.append(ElementarySurface(key, len(key), float(area), vec, tuple(surf_arcs[idx]),
                                          abs(area) <= EMPTY_SURFACE_TOL * r * r))
    return SpherePartition(i, centre, r, nbrs, circles, full, tuple(arcs), tuple(surfaces), pole)


def _pole_of(ws, nc, r):
    """The reference point the kernel chose: the same selection, on the same circles."""
    px, py, pz, _ = _choose_pole(nc, r, ws.frame, POLE_CANDIDATES)
    return np.array([px, py, pz])
