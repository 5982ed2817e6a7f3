"""Weakly compressible FVPM flow solver (paper §II, eq 1–7) on the exact spherical geometry."""

from fvpm.solver.driver import SimulationFailure, diagnostics_row, simulate
from fvpm.solver.initial import fluid_state
from fvpm.solver.integrator import Evaluation, Model
from fvpm.solver.state import Rates, State

__all__ = ["fluid_state", "State", "Rates", "Model", "Evaluation", "simulate", "diagnostics_row",
           "SimulationFailure"]
