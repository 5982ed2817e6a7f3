"""Particle set generators (initial conditions): lattices, shapes, fills."""

from fvpm.particles.fill import COVERING_RATIO, fill_lattice, fill_random
from fvpm.particles.lattice import cubic_lattice
from fvpm.particles.shapes import Ball, Box, Cylinder, lattice_ball

__all__ = ["COVERING_RATIO", "Ball", "Box", "Cylinder", "cubic_lattice", "fill_lattice",
           "fill_random", "lattice_ball"]
