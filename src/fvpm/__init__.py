"""fvpm — Finite Volume Particle Method on spherical top-hat kernels."""

import os

# The parallel kernels run on numba's OpenMP threading layer. By default its idle threads
# spin-wait between parallel regions, which on a machine shared with other processes turns
# every region into a wait for a descheduled thread: a step of a 251-particle drop measured
# 320 ms with 2 spinning threads against 52 ms on one thread and 60 ms with 2 passive
# threads (2 cores, load 5). Passive waiting costs a wake-up of a few µs per region on an
# idle machine. A value the user has set is kept; it must be set before numba starts its
# threads, hence here.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

from fvpm.geometry import Geometry, compute_geometry  # noqa: E402 (after the setting above)

__version__ = "0.1.0"

__all__ = ["Geometry", "compute_geometry", "__version__"]
