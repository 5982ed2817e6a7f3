"""Whether numba's on-disk cache already holds fvpm's kernels (so a run starts at once).

Why: the first run after an install or a source change compiles every ``@njit(cache=True)``
kernel, which takes about a minute on two cores with nothing printed meanwhile; the time
loop (fvpm.solver.simulate) says so before its first evaluation, after the inputs are checked. The check is cheap and honest rather than exact: for each of the
modules below (the heaviest kernels, used by every run) numba must have an index file
(``*.nbi``) newer than the source, in ``__pycache__`` beside it or under ``NUMBA_CACHE_DIR``.
A stale index of a changed function is not detected (numba then recompiles silently).
"""

from __future__ import annotations

from pathlib import Path

import numba

__all__ = ["kernels_cached", "KERNEL_MODULES"]

_PACKAGE = Path(__file__).resolve().parent
#: Modules (relative to the package) whose compiled kernels every run needs.
KERNEL_MODULES = ("geometry/sphere.py", "geometry/kernel.py", "solver/rhs.py")


def kernels_cached() -> bool:
    """True if every module of :data:`KERNEL_MODULES` has a numba index newer than itself."""
    custom = getattr(numba.config, "CACHE_DIR", "") or ""
    for rel in KERNEL_MODULES:
        source = _PACKAGE / rel
        if not source.exists():
            continue
        pattern = f"{source.stem}.*.nbi"
        found = list((source.parent / "__pycache__").glob(pattern))
        if custom:
            found += list(Path(custom).rglob(pattern))
        mtime = source.stat().st_mtime
        if not any(p.stat().st_mtime >= mtime for p in found):
            return False
    return True
