"""Entry points of the geometry: :func:`compute_geometry` (public, any particle order, inputs
checked) and :func:`geometry_in_order` (the solver's: particles already in spatial order and
checked once per run, results in that order)."""

import logging
import time
from dataclasses import dataclass

import numba
import numpy as np

from fvpm.domain import Domain
from fvpm.geometry.kernel import all_spheres, assemble
from fvpm.geometry.pairs import PairData, pair_csr, relabelled_pairs
from fvpm.geometry.sphere import POLE_CANDIDATES, STATUS_DUPLICATE, STATUS_OK, STATUS_POLE
from fvpm.geometry.walls import check_walls, wall_planes_checked
from fvpm.neighbours import find_neighbours, spatial_order
from fvpm.validation import check_centres_radii

__all__ = ["Geometry", "compute_geometry", "geometry_in_order"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Geometry:
    """Exact geometry of N overlapping balls (top-hat spherical kernels), SI units.

    With walls (docs/method.md §7) every sphere and volume integral is over the fluid side H
    of the walls only.

    boundary:       (N, 3) [m²] B_i = −Σ_j Δ_ij (eq 7); with walls B_i = E_i + W_i.
    exposed_area:   (N,) [m²] A_i, area of the part of sphere i inside no other ball and on the
                    fluid side of every wall (the liquid–air part).
    exposed_vector: (N, 3) [m²] E_i = ∫ n̂ dA over that part (equals B_i without walls).
    volume:         (N,) [m³] V_i = ∫_{B_i ∩ H} W_i/σ dV (eq 12); Σ_i V_i is the fluid volume.
    neighbour_count:(N,) int64, number of overlapping neighbours of each ball.
    free_surface_gradient: (N, 3) [m] ∂A_free/∂x_i, A_free = Σ_i A_i (eq 25–28, docs/method.md §6),
                    the pair parts plus the particle–wall part below.
    wall_area:      (N, W) [m²] s_iw, particle i's share of its disc on wall w (1/m weighted);
                    wall_area.sum(axis=0) is each wall's wetted area A_LS,w.
    wall_vector:    (N, 3) [m²] W_i = −Σ_w n_w s_iw.
    wall_height:    (N, W) [m] h_iw = (x_i − p_w)·n_w, the distance of each centre to each wall.
    wetted_area_gradient: (W, N, 3) [m] ∂A_LS,w/∂x_i, the exact gradient of each wall's wetted
                    area (from the free arcs of the wetted discs, :mod:`fvpm.geometry.walls`).
    free_surface_wall_gradient: (N, 3) [m] the part of ∂A_free/∂x_i from the contact-line arcs
                    (the free-surface arcs on the wall circles): r_i Δt n_w per arc; a force
                    between the particle and the wall, not between particles.
    pair_data:      the pairs and their vectors (:class:`fvpm.geometry.pairs.PairData`); the
                    properties below are views of it:
    pairs (P, 2) int64 (i < j, sorted), gamma_ij (P, 3) Γ_ij (on sphere j inside ball i,
    eq 14–16), gamma_ji (P, 3) Γ_ji, delta (P, 3) Δ_ij = Γ_ij − Γ_ji (eq 5),
    free_surface_gradient_pairs (P, 3) the part of ∂A_free/∂x_i due to the free-surface arcs
    of pair (i, j) (the same with the opposite sign for x_j).
    """

    boundary: np.ndarray
    exposed_area: np.ndarray
    exposed_vector: np.ndarray
    volume: np.ndarray
    neighbour_count: np.ndarray
    free_surface_gradient: np.ndarray
    pair_data: PairData
    wall_area: np.ndarray
    wall_vector: np.ndarray
    wall_height: np.ndarray
    free_surface_wall_gradient: np.ndarray
    wetted_area_gradient: np.ndarray

    @property
    def pairs(self) -> np.ndarray:
        return np.stack([self.pair_data.first, self.pair_data.second], axis=1)

    @property
    def gamma_ij(self) -> np.ndarray:
        return self.pair_data.gamma_ij

    @property
    def gamma_ji(self) -> np.ndarray:
        return self.pair_data.gamma_ji

    @property
    def delta(self) -> np.ndarray:
        return self.pair_data.delta

    @property
    def free_surface_gradient_pairs(self) -> np.ndarray:
        return self.pair_data.surface_gradient


def compute_geometry(centres, radii, box=None, walls=None,
                     timings: dict | None = None) -> Geometry:
    """Exact interaction vectors, boundary vectors, exposed areas and volumes of N balls.

    centres: (N, 3) float64 [m]; radii: (N,) float64 [m], positive and finite.
    box: periods (Lx, Ly, Lz) [m] of a periodic box, 0 for an axis that is not periodic; None
    (default) for no periodicity. Each period must be at least 4·max(radii).
    walls: None (default) or plane walls (points (W, 3), unit normals (W, 3) into the fluid);
    every centre strictly on the fluid side (docs/method.md §7). With a box, every periodic
    axis must be parallel to every wall (a channel, a slab periodic along the walls).
    timings: if a dict is given, the seconds spent in 'sort', 'neighbours', 'geometry' and
    'assembly' are added to it.

    Results are in the caller's order, pairs (i, j) with i < j sorted lexicographically (the
    balls are sorted spatially inside, for speed). Raises ValueError on bad input (naming the
    argument and the first offending index) and on two identical balls (same centre and
    radius), for which Γ is undefined.
    """
    centres, radii = check_centres_radii(centres, radii)
    domain = Domain.from_box(box)
    if walls is not None:
        points, normals, _ = check_walls(walls, centres, radii)
        domain = domain.with_walls(points, normals)
    domain.check(radii)
    clock = time.perf_counter()
    perm = spatial_order(centres, radii, domain) if len(radii) else np.empty(0, np.int64)
    c_sorted = np.ascontiguousarray(centres[perm])
    r_sorted = np.ascontiguousarray(radii[perm])
    if timings is not None:
        timings["sort"] = timings.get("sort", 0.0) + time.perf_counter() - clock
    g = geometry_in_order(c_sorted, r_sorted, domain, timings, perm)
    return _permuted(g, perm)


def geometry_in_order(centres, radii, domain: Domain, timings: dict | None = None,
                      labels=None) -> Geometry:
    """The geometry of balls given in (preferably spatial) order, results in that order.

    centres (N, 3), radii (N,): contiguous float64, already checked (finite, r > 0), as the
    solver does once per run; domain: checked. labels: (N,) int64 index to report for each
    ball in errors (default: its position). Raises as :func:`compute_geometry`, and ValueError
    for a centre on or behind a wall.
    """
    clock = time.perf_counter()
    labels = np.arange(len(radii)) if labels is None else labels
    heights = domain.check_inside(centres, labels) if domain.n_walls else None
    nb = find_neighbours(centres, radii, domain)
    t_nb = time.perf_counter()
    n = len(radii)
    kmax = int(nb.counts.max()) if n else 0
    (slot_gamma, slot_area, slot_grad, self_area, exp_area, exp_vec, status, margin,
     wall_grad) = all_spheres(centres, radii, domain.periods, domain.wall_points,
                              domain.wall_normals, nb.start, nb.index, kmax, POLE_CANDIDATES,
                              max(1, min(n, 16 * numba.get_num_threads())))
    t_geo = time.perf_counter()
    _raise_on_status(status, margin, labels, nb, centres, radii)
    (first, second, disp, gamma_ij, gamma_ji, delta, area, sgrad, pair, sign, boundary, volume,
     grad) = assemble(centres, radii, domain.periods, nb.start, nb.index, nb.reverse,
                      slot_gamma, slot_area, slot_grad, self_area)
    pd = PairData(first, second, disp, gamma_ij, gamma_ji, delta, area, sgrad, nb.start, pair,
                  sign, n)
    if heights is None:
        heights = np.zeros((n, 0))
        shares = np.zeros((n, 0))
        wetted_grad = np.zeros((0, n, 3))
        wall_vector = np.zeros((n, 3))
    else:
        # the wetted discs close the fluid part of each ball: V_i gains ⅓ Σ_w h_iw s_iw
        # (divergence theorem over B_i ∩ H, docs/method.md §7)
        shares, wetted_grad = wall_planes_checked(centres, radii, domain.wall_points,
                                                  domain.wall_normals, heights, domain.periods)
        volume += np.einsum("iw,iw->i", heights, shares) / 3.0
        wall_vector = -(shares @ domain.wall_normals)
        grad += wall_grad
    g = Geometry(boundary=boundary, exposed_area=exp_area, exposed_vector=exp_vec,
                 volume=volume, neighbour_count=nb.counts, free_surface_gradient=grad,
                 pair_data=pd, wall_area=shares, wall_vector=wall_vector, wall_height=heights,
                 free_surface_wall_gradient=wall_grad, wetted_area_gradient=wetted_grad)
    if timings is not None:
        for key, dt in (("neighbours", t_nb - clock), ("geometry", t_geo - t_nb),
                        ("assembly", time.perf_counter() - t_geo)):
            timings[key] = timings.get(key, 0.0) + dt
    return g


def _permuted(g: Geometry, perm: np.ndarray) -> Geometry:
    """The geometry of the spatially sorted balls (sorted k = caller's perm[k]) in the
    caller's order. A pair whose ends swap order has its antisymmetric quantities negated and
    Γ_ij, Γ_ji exchanged (exact: no arithmetic but sign changes)."""
    n = len(perm)

    def particles(a):
        out = np.empty_like(a)
        out[perm] = a
        return out

    first, second, disp, gamma_ij, gamma_ji, delta, area, grad = relabelled_pairs(
        g.pair_data, perm)
    start, pair, sign = pair_csr(first, second, n)
    new = PairData(first, second, disp, gamma_ij, gamma_ji, delta, area, grad, start, pair,
                   sign, n)
    return Geometry(
        boundary=particles(g.boundary), exposed_area=particles(g.exposed_area),
        exposed_vector=particles(g.exposed_vector), volume=particles(g.volume),
        neighbour_count=particles(g.neighbour_count),
        free_surface_gradient=particles(g.free_surface_gradient), pair_data=new,
        wall_area=particles(g.wall_area), wall_vector=particles(g.wall_vector),
        wall_height=particles(g.wall_height),
        wetted_area_gradient=np.ascontiguousarray(
            particles(g.wetted_area_gradient.transpose(1, 0, 2)).transpose(1, 0, 2)),
        free_surface_wall_gradient=particles(g.free_surface_wall_gradient))


def _raise_on_status(status, margin, labels, nb, centres, radii):
    bad = np.flatnonzero(status != STATUS_OK)
    if len(bad) == 0:
        return
    k = int(bad[0])
    i = int(labels[k])
    if status[k] == STATUS_DUPLICATE:
        for s in range(nb.start[k], nb.start[k + 1]):
            j = nb.index[s]
            if np.array_equal(centres[j], centres[k]) and radii[j] == radii[k]:
                a, b = sorted((i, int(labels[j])))
                raise ValueError(
                    f"centres/radii: balls {a} and {b} are identical (same centre and radius); "
                    "their interaction vector is undefined. Remove the duplicate.")
    if status[k] == STATUS_POLE:
        raise RuntimeError(
            f"geometry of ball {i}: no reference point at a distance of at least "
            f"the pole margin from all cap circles (best {margin[k]:.3g}); please report this "
            "configuration")
    raise RuntimeError(f"geometry of ball {i}: status {int(status[k])}")
