"""The time loop: steps, diagnostics rows, snapshots, progress (no printing: logging only)."""

import logging
import math

import numpy as np

from fvpm.output import Progress, RunOutput
from fvpm.solver.integrator import Evaluation, Model
from fvpm.solver.state import State

__all__ = ["simulate", "diagnostics_row", "EXTRA_COLUMNS"]

log = logging.getLogger(__name__)

#: Columns after the required ones of diagnostics.csv.
EXTRA_COLUMNS = ("volume_eq4", "volume_mismatch_max")


def diagnostics_row(state: State, ev: Evaluation, step: int, dt: float) -> dict:
    """One diagnostics.csv row (SI units). volume is Σ V_i of the exact geometry (eq 12),
    volume_eq4 Σ V_i integrated by eq 4, volume_mismatch_max max_i |V_i^eq4/V_i − 1|."""
    g = ev.geometry
    vel = state.velocity
    speed2 = np.einsum("ij,ij->i", vel, vel)
    mom = state.momentum.sum(axis=0)
    return {
        "t": state.t, "step": step, "dt": dt,
        "mass": float(state.mass.sum()),
        "momentum_x": float(mom[0]), "momentum_y": float(mom[1]), "momentum_z": float(mom[2]),
        "kinetic_energy": float(0.5 * np.dot(state.mass, speed2)),
        "volume": float(g.volume.sum()),
        "free_surface_area": float(g.exposed_area.sum()),
        "max_speed": float(np.sqrt(speed2.max())),
        "p_min": float(ev.pressure.min()), "p_max": float(ev.pressure.max()),
        "volume_eq4": float(state.volume.sum()),
        "volume_mismatch_max": float(np.max(np.abs(state.volume / g.volume - 1.0))),
    }


def snapshot_fields(state: State, ev: Evaluation) -> dict:
    """Point data of a particle snapshot (id: the particle's index in the initial state)."""
    return {"id": state.particle_ids, "radius": state.radii, "velocity": state.velocity,
            "density": ev.density, "pressure": ev.pressure, "volume": ev.geometry.volume,
            "free_surface_area": ev.geometry.exposed_area, "mass": state.mass}


def simulate(model: Model, state: State, output: RunOutput | None = None,
             dt_fixed: float | None = None, on_step=None):
    """Advance ``state`` to config.run.t_end. Returns (final state, final evaluation, rows),
    the final state in the particle order of ``state`` and its evaluation on the exact
    geometry of its positions.

    Each step evaluates the geometry once (``mid-step``) or at every stage; diagnostics rows
    and snapshots, at their output times, evaluate the exact geometry of the state itself.
    dt_fixed: use this step instead of the adaptive one (convergence studies); it is still
    checked against the stability limit, with a warning if larger. on_step(state, ev, step):
    optional callback after every step, with the state (in the solver's spatial order) and
    the evaluation of the step's last stage (geometry of the step's mid-step positions for
    ``mid-step``). Raises FloatingPointError if the state stops being finite (the RunOutput
    context records the failure).
    """
    run = model.config.run
    state = model.prepare(state)
    ev = model.evaluate(state)
    rows = []
    step = 0
    limit = model.time_step(state, ev)
    dt = limit if dt_fixed is None else dt_fixed

    def record(obs, force_snapshot=False):
        row = diagnostics_row(state, obs, step, dt)
        rows.append(row)
        if output is not None:
            output.diagnostics(row)
            if force_snapshot or _due(state.t, run.snapshot_interval, last_snap[0]):
                output.snapshot(step, state.t, state.positions, snapshot_fields(state, obs))
                last_snap[0] = state.t

    last_snap = [-math.inf]
    record(ev, force_snapshot=True)
    next_out = run.output_interval
    progress = Progress(run.t_end, logger=log)
    eps = 1e-12 * run.t_end
    while state.t < run.t_end - eps:
        if step >= run.max_steps:
            log.warning("stopped at run.max_steps = %d before t_end", run.max_steps)
            break
        if dt_fixed is None:
            dt = limit
        elif dt_fixed > limit * (1.0 + 1e-9):
            log.warning("fixed dt %.3e exceeds the stability limit %.3e", dt_fixed, limit)
        dt = min(dt, run.t_end - state.t)
        state, ev = model.advance(state, dt)
        state = model.wrap(state)
        step += 1
        if not (np.all(np.isfinite(state.momentum)) and np.all(np.isfinite(state.mass))
                and np.all(ev.density > 0.0)):
            raise FloatingPointError(f"state not finite or density not positive at step {step}, "
                                     f"t = {state.t:.6e} s")
        limit = model.time_step(state, ev)
        done = state.t >= run.t_end - eps
        if state.t >= next_out - eps or done:
            record(model.evaluate(state), force_snapshot=done)
            while next_out <= state.t + eps:
                next_out += run.output_interval
        if on_step is not None:
            on_step(state, ev, step)
        state = model.in_spatial_order(state)
        progress.update(state.t, step, dt)
    progress.finish()
    final = state.in_initial_order()
    return final, model.evaluate(final), rows


def _due(t, interval, last):
    return interval > 0.0 and t >= last + interval * (1.0 - 1e-9)
