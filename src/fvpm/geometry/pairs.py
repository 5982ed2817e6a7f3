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
from numba import njit

__all__ = ["PairData", "pair_csr", "pair_partner", "add_half_moment"]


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
