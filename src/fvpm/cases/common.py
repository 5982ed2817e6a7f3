"""Helpers shared by the bundled cases: the standard run wrapper, conservation results, drop
measurements, restarts from a checkpoint."""

import contextlib
import contextvars
import logging
from pathlib import Path

import numpy as np

from fvpm.config import ConfigError
from fvpm.output import Checkpoint, RunOutput
from fvpm.solver import Model, simulate
from fvpm.solver.driver import EXTRA_COLUMNS

__all__ = ["run_with_output", "resuming", "conservation_results", "drop_measurements",
           "rewrite_summary", "with_correction", "CsvLog", "StepRecorder", "downward_gravity"]

log = logging.getLogger(__name__)


def conservation_results(rows, external_force=(0.0, 0.0, 0.0), total_mass=None) -> dict:
    """Mass drift (relative) and momentum drift against the impulse of the external force
    (an acceleration: gravity) and of the walls (diagnostics wall_impulse_*), normalised by
    the largest of total mass × max speed (the targets of the flow-solver issue) and the two
    impulses (a column at rest takes M g t from gravity and gives it to its floor while its
    speed stays ~0). energy_dissipated_J: the mechanical energy lost from the first row to
    the last (diagnostics mechanical_energy: viscous and numerical dissipation)."""
    first, last = rows[0], rows[-1]
    mass0 = first["mass"] if total_mass is None else total_mass
    p0 = np.array([first["momentum_x"], first["momentum_y"], first["momentum_z"]])
    p1 = np.array([last["momentum_x"], last["momentum_y"], last["momentum_z"]])
    external = mass0 * np.asarray(external_force) * (last["t"] - first["t"])
    walls = np.array([last.get(f"wall_impulse_{a}", 0.0) - first.get(f"wall_impulse_{a}", 0.0)
                      for a in "xyz"])
    impulse = external + walls
    vmax = max(r["max_speed"] for r in rows)
    drift_p = np.abs(p1 - p0 - impulse).max()
    scale = max(mass0 * vmax, float(np.abs(external).max()), float(np.abs(walls).max()))
    return {
        "mass_drift_relative": abs(last["mass"] - first["mass"]) / first["mass"],
        "momentum_drift_normalised": float(drift_p / scale) if scale > 0 else float(drift_p),
        "volume_mismatch_eq4_max": max(r["volume_mismatch_max"] for r in rows),
        "energy_dissipated_J": first["mechanical_energy"] - last["mechanical_energy"],
        "steps": last["step"],
    }


@contextlib.contextmanager
def resuming(checkpoint: Checkpoint):
    """Within this block, :func:`run_with_output` continues the run whose folder holds
    ``checkpoint`` from it instead of starting afresh (``fvpm restart``). Why a context and
    not an argument: a case's run() builds its initial state and calls run_with_output, and
    need not know about restarts; a run into another folder (a case's sub-runs) starts
    afresh."""
    token = _RESUME.set(checkpoint)
    try:
        yield
    finally:
        _RESUME.reset(token)


_RESUME: contextvars.ContextVar = contextvars.ContextVar("fvpm_resume", default=None)


def run_with_output(config, out_dir, state, analyse, domain=None, dt_fixed=None, name=None,
                    reference_spacing=None, on_step=None):
    """simulate() inside a RunOutput; ``analyse(final_state, final_eval, rows, model)`` returns
    (results, references) for summary.json. Returns {"results", "references", "rows", …}.

    reference_spacing: d_ref of the surface-tension correction (the initial spacing).
    on_step(state, evaluation, step): called after every step (case measurements; see
    :func:`fvpm.solver.simulate` for what the evaluation holds); a :class:`StepRecorder` (or
    anything with its checkpoint_state/restore) keeps its measurements across a restart.
    On an exception the RunOutput records status "failed" with the error, and re-raises;
    a SIGINT/SIGTERM under fvpm.run_control.StopRequest ends the run after the current step
    (RunInterrupted, status "interrupted"). A run that ends before t_end (run.max_steps) is
    "stopped", with the results of its last state. Under :func:`resuming` the run continues
    from the checkpoint when ``out_dir`` is the checkpoint's run folder.
    """
    model = Model(config, domain=domain, reference_spacing=reference_spacing)
    resume = _RESUME.get()
    if resume is not None and Path(out_dir).resolve() != resume.path.parent.parent.resolve():
        resume = None
    if resume is not None and on_step is not None and not hasattr(on_step, "restore"):
        raise ConfigError(f"case {config.case!r} measures every step with a callback that "
                          "cannot be restored (not a StepRecorder); its runs cannot be "
                          "restarted from a checkpoint")
    with RunOutput(out_dir, name or config.case, config.as_dict(), extra_columns=EXTRA_COLUMNS,
                   resume=None if resume is None else {**resume.extra["clock"],
                                                       "warnings": resume.extra["warnings"]}
                   ) as out:
        if resume is not None:
            log.info("restarting from %s (t = %.6e s, step %d)", resume.path, resume.t,
                     resume.step)
        final, ev, rows = simulate(model, state, out, dt_fixed=dt_fixed, on_step=on_step,
                                   resume=resume)
        status, message = "completed", None
        if final.t < config.run.t_end * (1.0 - 1e-12):
            status = "stopped"
            message = (f"stopped at run.max_steps = {config.run.max_steps} (t = {final.t:.6e} s "
                       f"of t_end = {config.run.t_end:.6e} s); results are from this last state")
        results, references = analyse(final, ev, rows, model)
        out.summary(results, references, status=status, message=message)
    return {"case": name or config.case, "status": status, "results": results,
            "references": references, "rows": rows, "final": final, "evaluation": ev}


def downward_gravity(config, what: str) -> float:
    """g > 0 [m/s²] of fluid.gravity = [0, 0, −g]; ConfigError naming the key otherwise (the
    wall cases stand on a floor z = 0)."""
    gx, gy, gz = config.fluid.gravity
    if gx != 0.0 or gy != 0.0 or gz >= 0.0:
        raise ConfigError(f"fluid.gravity = {list(config.fluid.gravity)}: {what} needs gravity "
                          "along −z, [0, 0, -g] with g > 0")
    return -gz


def drop_measurements(state, ev, gamma) -> dict:
    """Drop diagnostics: equivalent radius R = (3 Σ V_i / 4π)^(1/3) of the union volume,
    mean gauge pressure of the particles within R/2 of the centre of mass (the pressure jump,
    the outside being at 0), Young–Laplace 2γ/R, and, over the free-surface particles
    (A_i > 0), their mean centre distance ⟨r⟩ to the centre of mass (the radius a picture of
    particle centres shows; it lies inside R, since the union overhangs the centres) and the
    sphericity 1 − σ_r/⟨r⟩."""
    g = ev.geometry
    com = np.average(state.positions, axis=0, weights=state.mass)
    dist = np.linalg.norm(state.positions - com, axis=1)
    radius = float((3.0 * g.volume.sum() / (4.0 * np.pi)) ** (1.0 / 3.0))
    inner = dist < 0.5 * radius
    surf = dist[g.exposed_area > 0.0]
    return {"t": state.t, "radius": radius,
            "surface_centre_radius": float(surf.mean()) if surf.size else float("nan"),
            "pressure_jump": float(ev.pressure[inner].mean()) if inner.any() else float("nan"),
            "young_laplace": 2.0 * gamma / radius,
            "sphericity": float(1.0 - surf.std() / surf.mean()) if surf.size else float("nan"),
            "max_speed": float(np.linalg.norm(state.velocity, axis=1).max())}


def rewrite_summary(out_dir, results, references):
    """Put a multi-run case's results into the top-level summary.json (written by its main
    run, whose own results are kept under "main_run")."""
    import json
    from fvpm.output.run_output import to_jsonable
    from fvpm.output.vtk import atomic_write
    path = Path(out_dir) / "summary.json"
    data = json.loads(path.read_text())
    data["main_run"] = data.get("results")
    data["results"] = to_jsonable(results)
    data["references"] = to_jsonable(references)
    atomic_write(path, json.dumps(data, indent=2, allow_nan=False))


#: plot labels of the surface energies (fvpm.options.SURFACE_ENERGIES)
ENERGY_LABELS = {"paper": "with (1 − 1/η²)", "none": "without correction"}


def with_correction(config, correction: str):
    """The configuration with the surface energy ``correction``
    (numerics.surface_tension_correction, one of fvpm.options.SURFACE_ENERGIES)."""
    from dataclasses import replace
    return replace(config, numerics=replace(config.numerics,
                                            surface_tension_correction=correction))


class CsvLog:
    """A CSV file written row by row and flushed after each, so a long run that is killed
    keeps its history. The header is the keys of the first row."""

    def __init__(self, path):
        self.path, self._file, self._keys = path, None, None

    def write(self, row: dict) -> None:
        if self._file is None:
            self._keys = list(row)
            Path(self.path).parent.mkdir(parents=True, exist_ok=True)
            self._file = open(self.path, "w", encoding="utf-8")
            self._file.write(",".join(self._keys) + "\n")
        self._file.write(",".join(repr(float(row[k])) for k in self._keys) + "\n")
        self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


class StepRecorder:
    """Per-step measurements of a case that survive a restart.

    measure(state, evaluation, step) returns a row (a dict of numbers) or None (nothing this
    step). The rows are kept in order, written to the CSV file ``csv`` (if given) as they
    come, flushed, and saved in every checkpoint of the run (:func:`fvpm.solver.simulate`
    calls :meth:`checkpoint_state`); a restart restores them (:meth:`restore`) and rewrites
    the CSV file from them, so the rows a killed run wrote after its last checkpoint do not
    stay, and the resumed run ends with the rows of an uninterrupted one. ``initial``: rows
    known before the first step (e.g. t = 0).
    """

    def __init__(self, measure, csv=None, initial=()):
        self.measure = measure
        self.rows = []
        self._csv = csv
        self._log = None
        self._reset(list(initial))

    def _reset(self, rows):
        self.close()
        self.rows = []
        self._log = None if self._csv is None else CsvLog(self._csv)
        for row in rows:
            self._add(row)

    def _add(self, row):
        self.rows.append(row)
        if self._log is not None:
            self._log.write(row)

    def __call__(self, state, ev, step) -> None:
        row = self.measure(state, ev, step)
        if row is not None:
            self._add(row)

    def checkpoint_state(self) -> dict:
        """What a checkpoint keeps (JSON: floats round-trip exactly)."""
        return {"rows": self.rows}

    def restore(self, data: dict) -> None:
        """The rows of a checkpoint (:meth:`checkpoint_state`), the CSV file rewritten."""
        self._reset([dict(r) for r in data["rows"]])

    def close(self) -> None:
        if self._log is not None:
            self._log.close()
