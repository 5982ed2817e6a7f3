"""Periodic boxes: minimum-image neighbour search and geometry (exact identities)."""

import numpy as np
import pytest

from fvpm.domain import Domain
from fvpm.geometry import compute_geometry
from fvpm.neighbours import brute_force_pairs, find_neighbours
from fvpm.particles import cubic_lattice

# Round-off of sums of ~60 area vectors of size ~r² and of volumes: measured ≤ 2e-15 (V_i, B_i)
# and ≤ 6e-14 (Σ V_i over 125 balls); tolerances are ~100× that.
TOL_LOCAL = 1e-13
TOL_SUM = 1e-11


@pytest.mark.parametrize("ratio", [0.9, 1.0, 1.2])
def test_periodic_lattice_is_exactly_uniform(ratio):
    """A periodic cubic lattice covers space: every V_i = Δx³, B_i = 0, no free surface."""
    centres, radii = cubic_lattice(5, 1.0, ratio)
    g = compute_geometry(centres, radii, box=(5.0, 5.0, 5.0))
    assert np.abs(g.volume - 1.0).max() < TOL_LOCAL
    assert np.abs(g.boundary).max() < TOL_LOCAL
    assert np.abs(g.exposed_area).max() == 0.0
    assert len(set(g.neighbour_count)) == 1     # every ball sees the same neighbourhood


@pytest.mark.parametrize("ratio", [1.0, 1.2])
def test_periodic_jittered_box_conserves_volume(ratio):
    """Σ V_i = box volume when the balls cover the periodic box (jitter 0.1 Δx keeps it covered)."""
    centres, radii = cubic_lattice(5, 1.0, ratio, jitter=0.1, seed=3)
    centres = centres + 0.37        # not aligned with the box origin
    g = compute_geometry(centres, radii, box=(5.0, 5.0, 5.0))
    assert abs(g.volume.sum() - 125.0) < TOL_SUM
    assert np.abs(g.boundary).max() < TOL_LOCAL


def test_periodic_matches_explicit_images():
    """Geometry of the central copy in a periodic box = that of the same balls surrounded by
    explicit image copies (an independent construction of periodicity)."""
    centres, radii = cubic_lattice(5, 1.0, 1.1, jitter=0.15, seed=5)
    box = 5.0
    g = compute_geometry(centres, radii, box=(box, box, box))
    shifts = np.array([(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1)])
    big = np.concatenate([centres + box * s for s in shifts])
    big_r = np.tile(radii, len(shifts))
    gb = compute_geometry(big, big_r)
    core = 13 * len(radii)           # shift (0, 0, 0) is the 14th
    sl = slice(core, core + len(radii))
    # measured: 4e-16 (V), 1e-15 (B)
    assert np.abs(gb.volume[sl] - g.volume).max() < TOL_LOCAL
    assert np.abs(gb.boundary[sl] - g.boundary).max() < TOL_LOCAL


def test_slab_periodic_in_two_axes():
    """Periodic in x, y only: closure B_i = E_i and Σ E_i = 0 still hold (free surfaces in z)."""
    centres, radii = cubic_lattice(5, 1.0, 1.2, jitter=0.2, seed=1)
    g = compute_geometry(centres, radii, box=(5.0, 5.0, 0.0))
    assert np.abs(g.boundary - g.exposed_vector).max() < TOL_LOCAL
    assert np.abs(g.exposed_vector.sum(axis=0)).max() < TOL_SUM
    assert np.abs(g.exposed_vector[:, :2].sum(axis=0)).max() < TOL_SUM


@pytest.mark.parametrize("box", [(5.0, 5.0, 5.0), (5.0, 0.0, 5.0), (0.0, 0.0, 7.0)])
def test_periodic_neighbours_match_brute_force(box):
    rng = np.random.default_rng(2)
    centres = rng.uniform(0.0, 5.0, (300, 3))
    radii = rng.uniform(0.1, 1.2, 300)
    domain = Domain.from_box(box)
    assert np.array_equal(find_neighbours(centres, radii, domain).pairs,
                          brute_force_pairs(centres, radii, domain))


def test_small_periodic_box_has_no_duplicate_pairs():
    """With fewer than 3 cells along a periodic axis, wrapped cells must not be visited twice."""
    centres, radii = cubic_lattice(4, 1.0, 1.0, jitter=0.1, seed=0)
    domain = Domain.from_box([4.0, 4.0, 4.0])
    nb = find_neighbours(centres, radii, domain)
    assert np.array_equal(nb.pairs, np.unique(nb.pairs, axis=0))
    assert np.array_equal(nb.pairs, brute_force_pairs(centres, radii, domain))


@pytest.mark.parametrize("box, match", [
    ((10.0, 10.0), "shape"), ((10.0, -1.0, 10.0), "axis 1"), ((10.0, np.nan, 10.0), "axis 1"),
    ((3.0, 10.0, 10.0), "at least 4"),
])
def test_bad_box_is_rejected(box, match):
    centres, radii = cubic_lattice(2, 1.0, 1.0)
    with pytest.raises(ValueError, match=match):
        compute_geometry(centres, radii, box=box)
