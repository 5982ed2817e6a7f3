"""The pair data of one geometry: built once, read by every kernel of the time step.

One bundle (a NamedTuple of arrays, so that a numba kernel takes it as one argument) holds the
overlapping pairs, their displacement and exact interaction vectors, and a per-particle CSR of
the pairs with the particle's sign in each. Every pair is stored once; a kernel either loops
over pairs (one result per pair, no races) or over particles, reading each particle's pairs
through the CSR and applying the pair's result with the particle's sign, so that pair terms
enter the two particles with exactly opposite values (conservation to round-off).

Domain decomposition: rows 0..n_owned−1 are the particles a process owns, the rest halo
copies of its neighbours' particles; per-particle kernels loop over the owned rows and read
halo rows. Without decomposition (today) n_owned = N.
"""

from typing import NamedTuple

import numpy as np
from numba import njit, prange

__all__ = ["PairData", "pair_csr", "pair_partner", "add_half_moment", "empty_pair_arrays",
           "relabelled_pairs"]


class PairData(NamedTuple):
    """Pairs (i, j), i < j, of overlapping balls, in the order of the particles they were
    computed on (SI units).

    first, second:    (P,) int64 i and j.
    disp:             (P, 3) [m] x_j − x_i (minimum image along periodic axes).
    gamma_ij:         (P, 3) [m²] Γ_ij, on sphere j inside ball i (eq 14–16).
    gamma_ji:         (P, 3) [m²] Γ_ji, on sphere i inside ball j.
    delta:            (P, 3) [m²] Δ_ij = Γ_ij − Γ_ji (eq 5).
    area:             (P,) [m²] |Δ_ij|, the interface area.
    surface_gradient: (P, 3) [m] the pair's part of ∂A_free/∂x_i (eq 25–28); −it for x_j.
    start:            (N+1,) int64: the pairs of particle k are entries start[k]:start[k+1]
    pair:             (2P,) int64 of these two arrays: the pair index,
    sign:             (2P,) float64 and +1 where k is the pair's first particle, −1 where second.
    n_owned:          number of owned particles (the first rows), N without decomposition.
    """

    first: np.ndarray
    second: np.ndarray
    disp: np.ndarray
    gamma_ij: np.ndarray
    gamma_ji: np.ndarray
    delta: np.ndarray
    area: np.ndarray
    surface_gradient: np.ndarray
    start: np.ndarray
    pair: np.ndarray
    sign: np.ndarray
    n_owned: int


@njit(cache=True)
def pair_csr(first, second, n):
    """Per-particle CSR of pairs: start (n+1,), pair index (2P,), sign (+1: particle first).
    Each particle's entries are in increasing pair order."""
    start = np.zeros(n + 1, np.int64)
    for p in range(first.shape[0]):
        start[first[p] + 1] += 1
        start[second[p] + 1] += 1
    for i in range(n):
        start[i + 1] += start[i]
    fill = start[:-1].copy()
    index = np.empty(2 * first.shape[0], np.int64)
    sign = np.empty(2 * first.shape[0], np.float64)
    for p in range(first.shape[0]):
        i, j = first[p], second[p]
        index[fill[i]] = p
        sign[fill[i]] = 1.0
        fill[i] += 1
        index[fill[j]] = p
        sign[fill[j]] = -1.0
        fill[j] += 1
    return start, index, sign


@njit(cache=True, inline="always")
def pair_partner(pd, s):
    """The other particle of entry s of a particle's CSR of pairs (PairData start/pair/sign)."""
    p = pd.pair[s]
    return pd.second[p] if pd.sign[s] > 0.0 else pd.first[p]


@njit(cache=True, inline="always")
def add_half_moment(m, pd, p):
    """m (3, 3) += ½ Δ_ij ⊗ (x_j − x_i) of pair p: its part of the renormalisation matrix
    M_i = ½ Σ_j Δ_ij ⊗ (x_j − x_i), the same from both ends (both factors change sign)."""
    for r in range(3):
        dr = 0.5 * pd.delta[p, r]
        m[r, 0] += dr * pd.disp[p, 0]
        m[r, 1] += dr * pd.disp[p, 1]
        m[r, 2] += dr * pd.disp[p, 2]


@njit(cache=True)
def empty_pair_arrays(n_pairs):
    """The uninitialised pair arrays of a :class:`PairData` for n_pairs pairs: first, second,
    disp, gamma_ij, gamma_ji, delta, area, surface_gradient (shapes as there)."""
    return (np.empty(n_pairs, np.int64), np.empty(n_pairs, np.int64), np.empty((n_pairs, 3)),
            np.empty((n_pairs, 3)), np.empty((n_pairs, 3)), np.empty((n_pairs, 3)),
            np.empty(n_pairs), np.empty((n_pairs, 3)))


@njit(cache=True, parallel=True)
def relabelled_pairs(pd, perm):
    """The pair arrays of ``pd`` for the particles relabelled k → perm[k], pairs (i, j), i < j,
    in lexicographic order: (first, second, disp, gamma_ij, gamma_ji, delta, area,
    surface_gradient). A pair whose ends swap order has its antisymmetric vectors negated and
    Γ_ij, Γ_ji exchanged: no arithmetic but sign changes, so the values are exact.

    The order comes from a counting sort by i and an insertion sort by j within each i (a few
    tens of pairs), and the arrays are written in one pass: the relabelling of
    :func:`fvpm.geometry.compute_geometry` took 1.7–2.4 µs per ball against 6.8 with numpy's
    lexsort and fancy indexing (30³ jittered lattice, r/Δx = 1.0, one thread).
    """
    n_pairs = pd.first.shape[0]
    n = perm.shape[0]
    lo = np.empty(n_pairs, np.int64)
    hi = np.empty(n_pairs, np.int64)
    start = np.zeros(n + 1, np.int64)
    for p in range(n_pairs):
        a, b = perm[pd.first[p]], perm[pd.second[p]]
        lo[p] = min(a, b)
        hi[p] = max(a, b)
        start[lo[p] + 1] += 1
    for i in range(n):
        start[i + 1] += start[i]
    fill = start[:-1].copy()
    order = np.empty(n_pairs, np.int64)
    for p in range(n_pairs):
        order[fill[lo[p]]] = p
        fill[lo[p]] += 1
    for i in prange(n):
        for e in range(start[i] + 1, start[i + 1]):
            p = order[e]
            key = hi[p]
            f = e - 1
            while f >= start[i] and hi[order[f]] > key:
                order[f + 1] = order[f]
                f -= 1
            order[f + 1] = p
    first, second, disp, gamma_ij, gamma_ji, delta, area, grad = empty_pair_arrays(n_pairs)
    for q in prange(n_pairs):
        p = order[q]
        first[q] = lo[p]
        second[q] = hi[p]
        swap = perm[pd.first[p]] > perm[pd.second[p]]
        area[q] = pd.area[p]
        for x in range(3):
            if swap:
                disp[q, x] = -pd.disp[p, x]
                gamma_ij[q, x] = pd.gamma_ji[p, x]
                gamma_ji[q, x] = pd.gamma_ij[p, x]
                delta[q, x] = -pd.delta[p, x]
                grad[q, x] = -pd.surface_gradient[p, x]
            else:
                disp[q, x] = pd.disp[p, x]
                gamma_ij[q, x] = pd.gamma_ij[p, x]
                gamma_ji[q, x] = pd.gamma_ji[p, x]
                delta[q, x] = pd.delta[p, x]
                grad[q, x] = pd.surface_gradient[p, x]
    return first, second, disp, gamma_ij, gamma_ji, delta, area, grad
