"""Cell-list neighbour search for balls of variable radius.

Every unordered pair with |x_i − x_j| < r_i + r_j is found exactly once (nested balls and
coincident centres included). The cell edge is 2·max(r), so a pair is always in the same or an
adjacent cell. Particles are visited in cell order; the result is a CSR list of full (both
directions) neighbour lists, each sorted by index, plus the unordered pair list and, for every
entry i→j, the position of the entry j→i (to read the partner's result without searching).
"""

from dataclasses import dataclass

import math

import numpy as np
from numba import njit, prange
from numba.typed import List

from fvpm.domain import Domain, min_image

__all__ = ["NeighbourList", "find_neighbours", "spatial_order"]

#: Upper bound on the number of cells relative to the number of particles; a sparser grid
#: would waste memory on empty cells, so the cell edge is enlarged instead.
_MAX_CELLS_PER_PARTICLE = 8

#: Scratch entries of one chunk of the single-pass search (8 MB): a chunk is as many balls as
#: their candidate bounds fit in.
_CHUNK_ENTRIES = 1 << 20


@dataclass(frozen=True)
class NeighbourList:
    """Neighbours of N balls, in the order of the arrays they were computed from.

    start:   (N+1,) int64, the neighbours of i are index[start[i]:start[i+1]], sorted.
    index:   (M,) int64, neighbour indices (M = 2P entries, both directions).
    reverse: (M,) int64, reverse[s] is the entry of the opposite direction of entry s.
    """

    start: np.ndarray
    index: np.ndarray
    reverse: np.ndarray

    @property
    def counts(self) -> np.ndarray:
        """(N,) int64: number of neighbours of each ball."""
        return np.diff(self.start)

    @property
    def pairs(self) -> np.ndarray:
        """(P, 2) int64: all unordered overlapping pairs, i < j, in lexicographic order. Built
        on demand: the geometry reads the rows, not this list."""
        return _pairs_from_csr(self.start, self.index)


def _grid(centres: np.ndarray, radii: np.ndarray, box: np.ndarray):
    """Origin, per-axis cell edges (each ≥ 2·max(r)) and dimensions of the cell grid.

    Along a periodic axis the grid spans exactly one period [0, L), so cells wrap around.
    """
    n = len(radii)
    lo = centres.min(axis=0)
    extent = centres.max(axis=0) - lo
    periodic = box > 0.0
    lo = np.where(periodic, 0.0, lo)
    extent = np.where(periodic, box, extent)
    edge = 2.0 * float(radii.max())
    while True:
        dims = np.where(periodic, np.floor(extent / edge), np.floor(extent / edge) + 1)
        dims = np.maximum(dims, 1).astype(np.int64)
        if int(np.prod(dims)) <= max(_MAX_CELLS_PER_PARTICLE * n, 27):
            break
        edge *= 1.5
    edges = np.where(periodic, extent / dims, edge)
    return lo, edges, dims


@njit(cache=True)
def _cell_coord(x, origin, edge, dim, length):
    if length > 0.0:
        x = x - length * math.floor((x - origin) / length)
    return min(max(int((x - origin) / edge), 0), dim - 1)


@njit(cache=True)
def _cell_ids(centres, origin, edges, dims, box):
    n = centres.shape[0]
    ids = np.empty(n, dtype=np.int64)
    for i in range(n):
        cx = _cell_coord(centres[i, 0], origin[0], edges[0], dims[0], box[0])
        cy = _cell_coord(centres[i, 1], origin[1], edges[1], dims[1], box[1])
        cz = _cell_coord(centres[i, 2], origin[2], edges[2], dims[2], box[2])
        ids[i] = (cz * dims[1] + cy) * dims[0] + cx
    return ids


def cell_ids(centres: np.ndarray, radii: np.ndarray, domain: Domain | None = None) -> np.ndarray:
    """(N,) int64 cell of each ball on the neighbour-search grid (x fastest)."""
    box = Domain.open().periods if domain is None else domain.periods
    origin, edges, dims = _grid(centres, radii, box)
    return _cell_ids(centres, origin, edges, dims, box)


def spatial_order(centres: np.ndarray, radii: np.ndarray, domain: Domain | None = None
                  ) -> np.ndarray:
    """(N,) int64 permutation that sorts the balls by cell (x fastest), stable in index.

    Sorting particles this way keeps neighbours close in memory, which is what makes the
    per-particle loops of the geometry kernel cache-friendly.
    """
    return np.argsort(cell_ids(centres, radii, domain), kind="stable").astype(np.int64)


@njit(cache=True)
def _axis_cells(c, dim, periodic, out):
    """Distinct cells c−1, c, c+1 along one axis (wrapped if periodic); returns how many."""
    n = 0
    for o in range(-1, 2):
        x = c + o
        if periodic:
            x = x % dim
        elif x < 0 or x >= dim:
            continue
        dup = False
        for k in range(n):
            if out[k] == x:
                dup = True
        if not dup:
            out[n] = x
            n += 1
    return n


@njit(cache=True)
def _searched_cells(i, centres, origin, edges, dims, box, cells):
    """Fill cells (≥ 27,) with the distinct cells around ball i's (wrapped where periodic),
    z slowest and x fastest; returns how many."""
    cx = _cell_coord(centres[i, 0], origin[0], edges[0], dims[0], box[0])
    cy = _cell_coord(centres[i, 1], origin[1], edges[1], dims[1], box[1])
    cz = _cell_coord(centres[i, 2], origin[2], edges[2], dims[2], box[2])
    xs = np.empty(3, np.int64)
    ys = np.empty(3, np.int64)
    zs = np.empty(3, np.int64)
    nx = _axis_cells(cx, dims[0], box[0] > 0.0, xs)
    ny = _axis_cells(cy, dims[1], box[1] > 0.0, ys)
    nz = _axis_cells(cz, dims[2], box[2] > 0.0, zs)
    n = 0
    for a in range(nz):
        for b in range(ny):
            for e in range(nx):
                cells[n] = (zs[a] * dims[1] + ys[b]) * dims[0] + xs[e]
                n += 1
    return n


@njit(cache=True)
def _visit(i, centres, radii, origin, edges, dims, box, cell_start, cell_members, out):
    """Write the neighbours of i into out (room for :func:`_bound` of them); returns how
    many."""
    cells = np.empty(27, np.int64)
    count = 0
    for q in range(_searched_cells(i, centres, origin, edges, dims, box, cells)):
        c = cells[q]
        for k in range(cell_start[c], cell_start[c + 1]):
            j = cell_members[k]
            if j == i:
                continue
            dx = min_image(centres[j, 0] - centres[i, 0], box[0])
            dy = min_image(centres[j, 1] - centres[i, 1], box[1])
            dz = min_image(centres[j, 2] - centres[i, 2], box[2])
            reach = radii[i] + radii[j]
            if dx * dx + dy * dy + dz * dz < reach * reach:
                out[count] = j
                count += 1
    return count


@njit(cache=True)
def _bound(i, centres, origin, edges, dims, box, cell_start):
    """The number of balls in the cells that _visit searches for i: a bound on its
    neighbours (itself included)."""
    cells = np.empty(27, np.int64)
    total = 0
    for q in range(_searched_cells(i, centres, origin, edges, dims, box, cells)):
        total += cell_start[cells[q] + 1] - cell_start[cells[q]]
    return total


@njit(cache=True, parallel=True)
def _csr(centres, radii, origin, edges, dims, box, cell_start, cell_members):
    """Start, index and reverse of the full neighbour lists (module docstring), in one pass.

    Each ball's candidates are tested once: its neighbours go to scratch slots sized by
    :func:`_bound`, for chunks of balls whose bounds add up to at most _CHUNK_ENTRIES (the
    scratch stays small at any N), are sorted there and then packed into the index. (A count
    pass and a fill pass took 1.3–1.45 times as long: 5.35 against 3.7 µs per ball at
    r/Δx = 1.0, 11.3 against 8.6 at 1.2, on a jittered 30³ lattice, one thread.)
    """
    n = centres.shape[0]
    bound = np.empty(n, dtype=np.int64)
    for i in prange(n):
        bound[i] = _bound(i, centres, origin, edges, dims, box, cell_start)
    counts = np.zeros(n, dtype=np.int64)
    parts = List()
    lo = 0
    while lo < n:
        hi = lo
        size = 0
        while hi < n and (hi == lo or size + bound[hi] <= _CHUNK_ENTRIES):
            size += bound[hi]
            hi += 1
        offset = np.empty(hi - lo + 1, dtype=np.int64)
        offset[0] = 0
        for i in range(lo, hi):
            offset[i - lo + 1] = offset[i - lo] + bound[i]
        scratch = np.empty(size, dtype=np.int64)
        for i in prange(lo, hi):
            seg = scratch[offset[i - lo]:offset[i - lo + 1]]
            c = _visit(i, centres, radii, origin, edges, dims, box, cell_start, cell_members,
                       seg)
            seg[:c].sort()  # deterministic order, independent of the cells
            counts[i] = c
        found = 0
        for i in range(lo, hi):
            found += counts[i]
        packed = np.empty(found, dtype=np.int64)
        k = 0
        for i in range(lo, hi):
            for s in range(offset[i - lo], offset[i - lo] + counts[i]):
                packed[k] = scratch[s]
                k += 1
        parts.append(packed)
        lo = hi
    start = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        start[i + 1] = start[i] + counts[i]
    index = np.empty(start[n], dtype=np.int64)
    k = 0
    for packed in parts:
        for s in range(packed.shape[0]):
            index[k] = packed[s]
            k += 1
    reverse = np.empty(start[n], dtype=np.int64)
    for i in prange(n):
        for s in range(start[i], start[i + 1]):
            j = index[s]
            lo_ = start[j]
            hi_ = start[j + 1]
            while lo_ < hi_:  # binary search of i in the sorted list of j
                mid = (lo_ + hi_) // 2
                if index[mid] < i:
                    lo_ = mid + 1
                else:
                    hi_ = mid
            reverse[s] = lo_
    return start, index, reverse


@njit(cache=True)
def _pairs_from_csr(start, index):
    n = start.shape[0] - 1
    total = 0
    for i in range(n):
        for s in range(start[i], start[i + 1]):
            if index[s] > i:
                total += 1
    pairs = np.empty((total, 2), dtype=np.int64)
    p = 0
    for i in range(n):
        for s in range(start[i], start[i + 1]):
            if index[s] > i:
                pairs[p, 0] = i
                pairs[p, 1] = index[s]
                p += 1
    return pairs


def find_neighbours(centres: np.ndarray, radii: np.ndarray, domain: Domain | None = None
                    ) -> NeighbourList:
    """All overlapping pairs |x_i − x_j| < r_i + r_j of N balls, as a :class:`NeighbourList`.

    centres: (N, 3) float64 [m]; radii: (N,) float64 [m], assumed validated by the caller
    (finite, positive). domain: a checked :class:`fvpm.domain.Domain` (None: open space);
    along its periodic axes distances are minimum-image ones.
    Works in the given order; sort with :func:`spatial_order` first for speed.
    """
    n = len(radii)
    box = Domain.open().periods if domain is None else domain.periods
    if n == 0:
        empty = np.empty(0, dtype=np.int64)
        return NeighbourList(np.zeros(1, np.int64), empty, empty)
    origin, edges, dims = _grid(centres, radii, box)
    ids = _cell_ids(centres, origin, edges, dims, box)
    members = np.argsort(ids, kind="stable").astype(np.int64)
    ncell = int(np.prod(dims))
    cell_start = np.zeros(ncell + 1, dtype=np.int64)
    np.add.at(cell_start, ids + 1, 1)
    cell_start = np.cumsum(cell_start)
    start, index, reverse = _csr(centres, radii, origin, edges, dims, box, cell_start, members)
    return NeighbourList(start, index, reverse)
