"""Neighbour search for balls of variable radius (cell list on spatially sorted particles)."""

from fvpm.neighbours.cell_list import NeighbourList, cell_ids, find_neighbours, spatial_order
from fvpm.neighbours.brute_force import brute_force_pairs

__all__ = ["NeighbourList", "cell_ids", "find_neighbours", "spatial_order", "brute_force_pairs"]
