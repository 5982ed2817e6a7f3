"""Plane walls in the exact geometry: input checks and the wall shares on the wall planes."""

from fvpm.geometry.walls.checks import check_walls
from fvpm.geometry.walls.shares import wall_shares, wall_shares_checked, wetted_area

__all__ = ["check_walls", "wall_shares", "wall_shares_checked", "wetted_area"]
