"""First-order consistency of the pressure force: a conservative correction (docs/method.md §8).

For a linear pressure field p(x) = p_i + g·(x − x_i) the reconstructed interface pressure is
p at the pair's midpoint, and the pressure force on particle i is (rhs and wall fluxes)

    −Σ_j p(x_ij) Δ_ij + Σ_w p(x_i − h_iw n_w) s_iw n_w = p_i E_i − (M_i + H_i) g,

with M_i = ½ Σ_j Δ_ij ⊗ (x_j − x_i) (the renormalisation matrix of the gradients) and
H_i = Σ_w h_iw s_iw n_w ⊗ n_w. The exact force is −V_i g (the integral of −∇p over the
particle's volume), so the scheme is consistent for linear fields only where
D_i = V_i I − M_i − H_i vanishes. In the interior of a regular lattice it nearly does
(|D_i| ≲ 1 % of V_i), next to a wall it does not (D_zz = −0.09 V_i in the floor layer of a
cubic lattice at r/Δx = 1.2 in a box, +0.09 V_i in the next, +0.64 V_i in the top layer):
a column at rest settles there to a pressure that is not hydrostatic (1.5 % of ρ0 g H off
in the 8-layer `hydrostatic` case, 0.8 % with the correction).

Multiplying by a per-particle matrix (the renormalised pressure force of corrected SPH,
Bonet & Lok, Comput. Methods Appl. Mech. Engrg. 180 (1999) 97–115) would restore consistency
but not the antisymmetry of the pair fluxes, and with it momentum conservation.
Instead, a pair correction K_ij ḡ_ij is added to the momentum flux of each pair, with
antisymmetric tensors K_ji = −K_ij and ḡ_ij = ½(∇p_i + ∇p_j), such that Σ_j K_ij = D_i for
every particle that has neither a wall face nor an exposed surface. Then for a linear field
the force on such a particle is exactly −V_i g, and momentum is conserved pair by pair. Of
the many such K the one of least weighted norm Σ_ij |K_ij|²/w_ij is K_ij = w_ij (Φ_i − Φ_j),
with the (3×3) potentials Φ solving the graph-Laplacian system

    Σ_j w_ij (Φ_i − Φ_j) = D_i  (interior i),   Φ_i = 0  (particles at walls or the surface),

w_ij = |Δ_ij| |x_j − x_i| (the scale of the pair's part of M_i). A particle with a wall face
takes the rest of its defect, D_i − Σ_j K_ij, from the wall: the correction force
−(D_i − Σ_j K_ij) ∇p_i is added to its wall force (booked as momentum given by the wall). A
particle with an exposed surface keeps its rest: the pressure on the free surface is zero,
and its consistent force would need the moments of its exposed sphere part, which the scheme
does not have. Without any wall or exposed particle (a periodic box) the system is singular
and no correction is made.

The system (symmetric positive definite: every cluster of overlapping balls has a wall or a
surface particle) is solved by conjugate gradients (Hestenes & Stiefel, J. Res. Natl. Bur.
Stand. 49 (1952) 409–436; Saad, Iterative Methods for Sparse Linear Systems, 2nd ed., 2003,
Alg. 9.1) with a diagonal preconditioner (Jacobi), to a residual of CONSISTENCY_TOL relative to
the defect's largest component, from zero at every geometry (so a restarted run is bitwise the
run it continues: starting from the last step's Φ saved only 10 % of the iterations on the
oscillating drop, 11.5 against 12.7). Φ depends only on the geometry and the volumes, so it is
computed once per geometry (once per time step with ``numerics.geometry_update = "mid-step"``)
and every stage multiplies it by its own pressure gradients.
"""

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from fvpm.constants import CONSISTENCY_MAX_ITER, CONSISTENCY_TOL
from fvpm.geometry.pairs import add_half_moment, pair_partner

__all__ = ["Consistency", "consistency_defect", "consistency_of", "consistency_forces"]


class Consistency(NamedTuple):
    """The correction of one geometry: potentials phi (N, 3, 3) [-] (K_ij = w_ij (Φ_i − Φ_j),
    w_ij = |Δ_ij| |x_j − x_i| [m³]) and wall_rest (N, 3, 3) [m³], D_i − Σ_j K_ij for the
    particles with a wall face, zero for the others."""

    phi: np.ndarray
    wall_rest: np.ndarray


@njit(cache=True, parallel=True)
def consistency_defect(pd, volume, shares, heights, normals):
    """D_i = V_i I − M_i − H_i (N, 3, 3) [m³] (module docstring); shares, heights (N, W) of
    the walls with normals (W, 3)."""
    n = volume.shape[0]
    n_walls = shares.shape[1]
    out = np.zeros((n, 3, 3))
    for i in prange(pd.n_owned):
        m = np.zeros((3, 3))
        for s in range(pd.start[i], pd.start[i + 1]):
            add_half_moment(m, pd, pd.pair[s])
        for w in range(n_walls):
            hs = heights[i, w] * shares[i, w]
            if hs != 0.0:
                for r in range(3):
                    for c in range(3):
                        m[r, c] += hs * normals[w, r] * normals[w, c]
        for r in range(3):
            for c in range(3):
                out[i, r, c] = (volume[i] if r == c else 0.0) - m[r, c]
    return out


@njit(cache=True, inline="always")
def _weight(pd, p):
    """w_ij = |Δ_ij| |x_j − x_i| of pair p."""
    d0, d1, d2 = pd.disp[p, 0], pd.disp[p, 1], pd.disp[p, 2]
    return pd.area[p] * np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True, parallel=True)
def _operator(pd, free):
    """The graph Laplacian on the free particles as CSR entries: the neighbour (2P,), its
    weight where it is free (0 where it is not: Φ = 0 there), and the diagonal Σ_j w_ij (N,)
    (1 on the other particles, which keep Φ = 0)."""
    n = free.shape[0]
    nbr = np.empty(pd.pair.shape[0], np.int64)
    off = np.zeros(pd.pair.shape[0])
    diag = np.ones(n)
    for i in prange(pd.n_owned):
        a = 0.0
        for s in range(pd.start[i], pd.start[i + 1]):
            j = pair_partner(pd, s)
            w = _weight(pd, pd.pair[s])
            nbr[s] = j
            off[s] = w if free[j] else 0.0
            a += w
        if free[i] and a > 0.0:
            diag[i] = a
    return nbr, off, diag


@njit(cache=True, parallel=True)
def _apply(pd, free, nbr, off, diag, x, y):
    """y = L x on the free particles, 0 elsewhere; x and y (N, 9)."""
    for i in prange(pd.n_owned):
        y0 = y1 = y2 = y3 = y4 = y5 = y6 = y7 = y8 = 0.0
        if free[i]:
            d = diag[i]
            y0, y1, y2 = d * x[i, 0], d * x[i, 1], d * x[i, 2]
            y3, y4, y5 = d * x[i, 3], d * x[i, 4], d * x[i, 5]
            y6, y7, y8 = d * x[i, 6], d * x[i, 7], d * x[i, 8]
            for s in range(pd.start[i], pd.start[i + 1]):
                w = off[s]
                if w != 0.0:
                    j = nbr[s]
                    y0 -= w * x[j, 0]
                    y1 -= w * x[j, 1]
                    y2 -= w * x[j, 2]
                    y3 -= w * x[j, 3]
                    y4 -= w * x[j, 4]
                    y5 -= w * x[j, 5]
                    y6 -= w * x[j, 6]
                    y7 -= w * x[j, 7]
                    y8 -= w * x[j, 8]
        y[i, 0], y[i, 1], y[i, 2] = y0, y1, y2
        y[i, 3], y[i, 4], y[i, 5] = y3, y4, y5
        y[i, 6], y[i, 7], y[i, 8] = y6, y7, y8


@njit(cache=True)
def _dots(a, b, out):
    """Column dot products Σ_i a_ik b_ik into out (K,), in a fixed order (deterministic)."""
    k = a.shape[1]
    for c in range(k):
        out[c] = 0.0
    for i in range(a.shape[0]):
        for c in range(k):
            out[c] += a[i, c] * b[i, c]


@njit(cache=True)
def _cg(pd, free, b):
    """Jacobi-preconditioned conjugate gradients for L Φ = b (N, 9) on the free particles,
    the 9 columns side by side, from Φ = 0. Returns (Φ, iterations), iterations −1 if
    CONSISTENCY_TOL (relative to the largest column of b) was not reached in
    CONSISTENCY_MAX_ITER (a status, not an exception, inside the kernel)."""
    n, k = b.shape
    nbr, off, diag = _operator(pd, free)
    x = np.zeros((n, k))
    r = np.zeros((n, k))                   # the residual b − L·0: b on the free particles
    for i in range(n):
        if free[i]:
            for c in range(k):
                r[i, c] = b[i, c]
    z = np.empty((n, k))
    for i in range(n):
        for c in range(k):
            z[i, c] = r[i, c] / diag[i]
    d = z.copy()
    q = np.zeros((n, k))
    rz = np.zeros(k)
    rr = np.zeros(k)
    dq = np.zeros(k)
    alpha = np.zeros(k)
    beta = np.zeros(k)
    target = np.zeros(k)
    _dots(r, z, rz)
    _dots(r, r, rr)
    # every column to CONSISTENCY_TOL of the largest one (the defect's scale, ~V_i): a column
    # that is zero up to round-off (an off-diagonal entry on a lattice) is not chased further
    scale = 0.0
    for c in range(k):
        scale = max(scale, rr[c])
    for c in range(k):
        target[c] = CONSISTENCY_TOL * CONSISTENCY_TOL * scale
    for it in range(CONSISTENCY_MAX_ITER + 1):
        done = True
        for c in range(k):
            if rr[c] > target[c]:
                done = False
        if done:
            return x, it
        if it == CONSISTENCY_MAX_ITER:
            break
        _apply(pd, free, nbr, off, diag, d, q)
        _dots(d, q, dq)
        for c in range(k):
            alpha[c] = rz[c] / dq[c] if dq[c] > 0.0 else 0.0
        for i in range(n):
            for c in range(k):
                x[i, c] += alpha[c] * d[i, c]
                r[i, c] -= alpha[c] * q[i, c]
                z[i, c] = r[i, c] / diag[i]
        rz_old = rz.copy()
        _dots(r, z, rz)
        _dots(r, r, rr)
        for c in range(k):
            beta[c] = rz[c] / rz_old[c] if rz_old[c] > 0.0 else 0.0
        for i in range(n):
            for c in range(k):
                d[i, c] = z[i, c] + beta[c] * d[i, c]
    return x, -1


@njit(cache=True, parallel=True)
def _wall_rest(pd, phi, defect, walled):
    """(N, 3, 3) D_i − Σ_j K_ij for the particles with a wall face, zero elsewhere."""
    n = defect.shape[0]
    out = np.zeros((n, 3, 3))
    for i in prange(pd.n_owned):
        if not walled[i]:
            continue
        for r in range(3):
            for c in range(3):
                out[i, r, c] = defect[i, r, c]
        for s in range(pd.start[i], pd.start[i + 1]):
            j = pair_partner(pd, s)
            w = _weight(pd, pd.pair[s])
            for r in range(3):
                for c in range(3):
                    out[i, r, c] -= w * (phi[i, r, c] - phi[j, r, c])
    return out


def consistency_of(geometry, volume, normals, wall_extrapolation=True) -> Consistency | None:
    """The correction of ``geometry`` (:class:`fvpm.geometry.Geometry`) with the particle
    volumes ``volume`` (N,) [m³] and the wall normals (W, 3); wall_extrapolation: whether the
    wall pressure is extrapolated to the wall (order 2: H_i as above) or the particle's own
    (order 1: H_i = 0, :mod:`fvpm.fluxes.wall`). None when no particle has a
    wall face or an exposed surface (the system would be singular: a periodic box), or every
    particle has one (nothing to correct).
    RuntimeError if conjugate gradients do not converge (a disconnected cluster of interior
    particles cannot: every cluster of overlapping balls has a surface or a wall)."""
    pd = geometry.pair_data
    surface = geometry.exposed_area > 0.0
    walled = (geometry.wall_area > 0.0).any(axis=1) & ~surface
    free = ~(walled | surface)
    if free.all() or not free.any():
        return None
    n = len(volume)
    normals = np.ascontiguousarray(normals, dtype=np.float64).reshape(-1, 3)
    heights = geometry.wall_height if wall_extrapolation else np.zeros_like(geometry.wall_height)
    defect = consistency_defect(pd, np.ascontiguousarray(volume, dtype=np.float64),
                                geometry.wall_area, heights, normals)
    phi, iterations = _cg(pd, free, defect.reshape(n, 9))
    if iterations < 0:
        raise RuntimeError(f"pressure consistency: conjugate gradients did not reach "
                           f"{CONSISTENCY_TOL:g} in {CONSISTENCY_MAX_ITER} iterations "
                           f"({n} particles)")
    phi = np.ascontiguousarray(phi.reshape(n, 3, 3))
    return Consistency(phi, _wall_rest(pd, phi, defect, walled))


@njit(cache=True, parallel=True)
def _pair_flux(pd, phi, gp, out):
    """out[p] += K_ij ḡ_ij for every pair (i, j), ḡ_ij = ½(∇p_i + ∇p_j)."""
    for p in prange(pd.first.shape[0]):
        a, b = pd.first[p], pd.second[p]
        w = _weight(pd, p)
        g0 = 0.5 * (gp[a, 0] + gp[b, 0])
        g1 = 0.5 * (gp[a, 1] + gp[b, 1])
        g2 = 0.5 * (gp[a, 2] + gp[b, 2])
        for r in range(3):
            out[p, r] += w * ((phi[a, r, 0] - phi[b, r, 0]) * g0
                              + (phi[a, r, 1] - phi[b, r, 1]) * g1
                              + (phi[a, r, 2] - phi[b, r, 2]) * g2)


def consistency_forces(consistency: Consistency, pd, pressure_gradient, fmom):
    """Add the pair correction K_ij ḡ_ij to the momentum fluxes ``fmom`` (P, 3) [N] (in place)
    and return the wall part −(D_i − Σ_j K_ij) ∇p_i (N, 3) [N]; pressure_gradient (N, 3)
    [Pa/m]."""
    _pair_flux(pd, consistency.phi, pressure_gradient, fmom)
    return -np.einsum("irc,ic->ir", consistency.wall_rest, pressure_gradient)
