"""Output of simulation runs: VTK particle snapshots, diagnostics CSV, summary JSON, progress.

* :func:`write_vtp` / :func:`write_pvd` — ParaView files (see :mod:`fvpm.output.vtk`).
* :class:`RunOutput` — one run's output folder (see :mod:`fvpm.output.run_output`).
* :class:`Progress` — rate-limited progress lines through :mod:`logging`.
* :func:`write_checkpoint` / :func:`read_checkpoint` / :func:`latest_checkpoint` — HDF5
  checkpoints of the full state (see :mod:`fvpm.output.checkpoint`).
* :func:`write_report` — plots and a Markdown page of a run folder (:mod:`fvpm.output.report`).
"""

from fvpm.output.checkpoint import (
    Checkpoint,
    CheckpointError,
    latest_checkpoint,
    read_checkpoint,
    write_checkpoint,
)
from fvpm.output.report import write_report
from fvpm.output.run_output import Progress, RunOutput
from fvpm.output.vtk import write_pvd, write_vtp

__all__ = ["RunOutput", "Progress", "write_vtp", "write_pvd", "write_report", "Checkpoint",
           "CheckpointError", "write_checkpoint", "read_checkpoint", "latest_checkpoint"]
