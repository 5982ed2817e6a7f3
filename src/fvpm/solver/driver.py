"""The time loop: steps, diagnostics rows, snapshots, checkpoints, crash safety, progress
(no printing: logging only).

Schedule: diagnostics rows at multiples of run.output_interval, snapshots at multiples of
run.snapshot_interval (and at the start and the end), checkpoints at the first step end at or
after each multiple of run.checkpoint_interval and at the end of every run. With the adaptive
step, the step is shortened to land exactly on the next row or snapshot time (and on t_end);
checkpoints never change the steps, so a run gives the same results whatever its checkpoint
interval. A checkpoint holds everything the next step depends on: the state in its current
(spatial) order with its particle ids, the step number, the next stable step (it comes from
the last stage of the step before, not from the state alone), the schedule counters, the
number of rows and the snapshots so far; a run resumed from it (``resume=``) continues bit
for bit as the uninterrupted run would have.

Crash safety: after every step the state is checked (finite positions, masses, momenta and
volumes, positive masses and densities) and the stable step against DT_COLLAPSE_FRACTION of
its initial value; a violation raises :class:`SimulationFailure` naming time, step, particle
(its index in the initial state) and quantity, after a snapshot of the last good state. The
Mach number and the density variation are watched (warnings, once each). A SIGINT/SIGTERM
under :class:`fvpm.run_control.StopRequest` ends the run after the current step, with a
checkpoint, by :class:`fvpm.run_control.RunInterrupted`.
"""

import logging
from dataclasses import asdict, dataclass, field

import numpy as np

from fvpm.constants import DENSITY_VARIATION_WARNING, DT_COLLAPSE_FRACTION, MACH_WARNING
from fvpm.output import Progress, RunOutput
from fvpm.output.checkpoint import Checkpoint
from fvpm.run_control import RunInterrupted, stop_requested
from fvpm.solver.integrator import Evaluation, Model
from fvpm.solver.state import State

__all__ = ["simulate", "diagnostics_row", "snapshot_fields", "state_arrays", "state_from",
           "SimulationFailure", "EXTRA_COLUMNS"]

log = logging.getLogger(__name__)

#: Columns after the required ones of diagnostics.csv.
EXTRA_COLUMNS = ("volume_eq4", "volume_mismatch_max", "wall_impulse_x", "wall_impulse_y",
                 "wall_impulse_z", "surface_energy", "elastic_energy", "potential_energy",
                 "mechanical_energy")


class SimulationFailure(FloatingPointError):
    """The state of a run became unphysical (non-finite, non-positive mass or density) or its
    time step collapsed; the message names the time, step, particle and quantity."""


def diagnostics_row(state: State, ev: Evaluation, step: int, dt: float, model: Model) -> dict:
    """One diagnostics.csv row (SI units). volume is Σ V_i of the exact geometry (eq 12),
    volume_eq4 Σ V_i integrated by eq 4, volume_mismatch_max max_i |V_i^eq4/V_i − 1|,
    wall_impulse_* [N s] the momentum the walls have given the fluid since t = 0 (zero
    without walls): momentum(t) − momentum(0) = g·mass·t + wall_impulse to round-off.
    surface_energy, elastic_energy, potential_energy [J]: :meth:`Model.energies`;
    mechanical_energy their sum with kinetic_energy, constant in an inviscid flow without
    dissipation (its loss is the viscous and the numerical dissipation; walls at rest do no
    work on a continuum, but the wall pressure on particles moving near a wall may)."""
    g = ev.geometry
    vel = state.velocity
    speed2 = np.einsum("ij,ij->i", vel, vel)
    mom = state.momentum.sum(axis=0)
    kinetic = float(0.5 * np.dot(state.mass, speed2))
    energies = model.energies(state, ev)
    return {
        "t": state.t, "step": step, "dt": dt,
        "mass": float(state.mass.sum()),
        "momentum_x": float(mom[0]), "momentum_y": float(mom[1]), "momentum_z": float(mom[2]),
        "kinetic_energy": kinetic,
        "volume": float(g.volume.sum()),
        "free_surface_area": float(g.exposed_area.sum()),
        "max_speed": float(np.sqrt(speed2.max())),
        "p_min": float(ev.pressure.min()), "p_max": float(ev.pressure.max()),
        "volume_eq4": float(state.volume.sum()),
        "volume_mismatch_max": float(np.max(np.abs(state.volume / g.volume - 1.0))),
        "wall_impulse_x": float(state.impulse[0]), "wall_impulse_y": float(state.impulse[1]),
        "wall_impulse_z": float(state.impulse[2]),
        **energies, "mechanical_energy": kinetic + sum(energies.values()),
    }


def snapshot_fields(state: State, ev: Evaluation, model: Model) -> dict:
    """Point data of a particle snapshot: id (the particle's index in the initial state),
    radius, velocity, density, pressure, volume (geometric), mass, neighbour_count,
    free_surface_area, free_surface (1 where A_i > 0), wetted_area (Σ_w s_iw, the particle's
    share of the wetted wall area; 0 without walls) and surface_tension_force (eq 29's pair
    forces and, with walls, the contact-line and wetting forces; 0 without surface tension).
    ``ev`` must be the evaluation of ``state`` itself (:meth:`Model.evaluate`)."""
    g = ev.geometry
    return {"id": state.particle_ids, "radius": state.radii, "velocity": state.velocity,
            "density": ev.density, "pressure": ev.pressure, "volume": g.volume,
            "mass": state.mass, "neighbour_count": g.neighbour_count,
            "free_surface_area": g.exposed_area, "free_surface": g.exposed_area > 0.0,
            "wetted_area": g.wall_area.sum(axis=1),
            "surface_tension_force": model.surface_tension_force(state, g)}


def state_arrays(state: State) -> dict:
    """The arrays of a checkpoint (fvpm.output.checkpoint) of ``state``, in its order."""
    arrays = {"positions": state.positions, "radii": state.radii, "mass": state.mass,
              "momentum": state.momentum, "volume": state.volume, "ids": state.particle_ids,
              "wall_impulse": state.impulse}
    if state.shift is not None:
        arrays["shift"] = state.shift
    return arrays


def state_from(checkpoint: Checkpoint) -> State:
    """The State a checkpoint holds (inverse of :func:`state_arrays`)."""
    a = checkpoint.arrays
    return State(a["positions"], a["radii"], a["mass"], a["momentum"], a["volume"],
                 checkpoint.t, a.get("ids"), a.get("wall_impulse"), a.get("shift"))


@dataclass
class _Clock:
    """Where a run is: step, the next stable step (``limit``) and the step last taken, the
    initial stable step, the schedule counters (the next row is at out_k·output_interval,
    …), the rows and scheduled snapshots written so far, the warnings given."""

    step: int
    limit: float
    dt: float
    dt_initial: float
    out_k: int = 1
    snap_k: int = 1
    ckpt_k: int = 1
    rows: int = 0
    snapshots: list = field(default_factory=list)
    warned: list = field(default_factory=list)


def simulate(model: Model, state: State, output: RunOutput | None = None,
             dt_fixed: float | None = None, on_step=None, resume: Checkpoint | None = None):
    """Advance ``state`` to config.run.t_end. Returns (final state, final evaluation, rows),
    the final state in the particle order of ``state`` and its evaluation on the exact
    geometry of its positions. A run that reaches run.max_steps first ends there (its final
    state gets a row, a snapshot and a checkpoint; the caller sees final.t < t_end).

    Each step evaluates the geometry once (``mid-step``) or at every stage; diagnostics rows
    and snapshots, at their output times, evaluate the exact geometry of the state itself.
    dt_fixed: use this step instead of the adaptive one (convergence studies); it is still
    checked against the stability limit, with a warning if larger, and is not shortened for
    output times (only for t_end). on_step(state, ev, step): optional callback after every
    step, with the state (in the solver's spatial order) and the evaluation of the step's
    last stage (geometry of the step's mid-step positions for ``mid-step``); if it has
    checkpoint_state() (JSON-able) and restore(data), its state goes into every checkpoint
    and comes back on resume (fvpm.cases.common.StepRecorder).
    resume: a checkpoint of this run to continue from (``state`` is then ignored); needs
    ``output`` opened with the checkpoint's ``resume`` data, whose history gives the rows.
    Raises SimulationFailure (a FloatingPointError) if the state becomes unphysical and
    RunInterrupted on SIGINT/SIGTERM under StopRequest (the RunOutput records both).
    """
    run = model.config.run
    eps = 1e-12 * run.t_end
    if resume is None:
        state = model.prepare(state)
        ev = model.evaluate(state)
        limit = model.time_step(state, ev)
        clock = _Clock(step=0, limit=limit, dt=limit if dt_fixed is None else dt_fixed,
                       dt_initial=limit)
        rows = []
    else:
        if output is None:
            raise ValueError("simulate(resume=...) needs the run's RunOutput")
        state = model.prepare(state_from(resume), sort=False)
        clock = _Clock(**{k: v for k, v in resume.extra["clock"].items()})
        rows = list(output.history)
        ev = None
        if on_step is not None and hasattr(on_step, "restore"):
            if "on_step" not in resume.extra:
                raise ValueError(f"{resume.path}: the checkpoint holds no per-step "
                                 "measurements to continue from")
            on_step.restore(resume.extra["on_step"])

    def write(obs, row: bool, snap: bool):
        """A diagnostics row and/or a snapshot of the current state (``obs`` its evaluation)."""
        if row:
            r = diagnostics_row(state, obs, clock.step, clock.dt, model)
            rows.append(r)
            if output is not None:
                output.diagnostics(r)
        if snap and output is not None:
            output.snapshot(clock.step, state.t, state.positions,
                            snapshot_fields(state, obs, model))

    def checkpoint():
        if output is not None:
            extra = {"clock": asdict(clock)}
            if on_step is not None and hasattr(on_step, "checkpoint_state"):
                extra["on_step"] = on_step.checkpoint_state()
            output.checkpoint(state_arrays(state), state.t, clock.step, extra)

    if resume is None:
        write(ev, row=True, snap=True)
        clock.rows, clock.snapshots = len(rows), [[0, state.t]]
    progress = Progress(run.t_end, logger=log, particles=len(state.radii))
    progress.update(state.t, clock.step, clock.dt)
    while state.t < run.t_end - eps:
        if clock.step >= run.max_steps:
            _stop_at_max_steps(run, state, clock, rows, checkpoint, write, model)
            break
        dt = clock.limit if dt_fixed is None else dt_fixed
        if dt_fixed is not None and dt_fixed > clock.limit * (1.0 + 1e-9):
            log.warning("fixed dt %.3e exceeds the stability limit %.3e", dt_fixed, clock.limit)
        target = run.t_end if dt_fixed is not None else _next_time(run, clock)
        dt = min(dt, target - state.t)
        good = state
        try:
            state, ev = model.advance(state, dt)
        except ValueError as exc:
            # the geometry refuses the step's positions: a centre on or behind a wall, or
            # two particles on top of each other (the message names the particle)
            _fail(str(exc), good.t + dt, clock.step, good, output, model)
        state = model.wrap(state)
        if abs(state.t - target) <= eps:
            state = state.with_(t=target)   # the output time itself, not t ± round-off
        clock.step += 1
        clock.dt = dt
        problem = _unphysical(state, ev, model.domain)
        limit = model.time_step(state, ev)
        if (problem is None and dt_fixed is None
                and not limit > DT_COLLAPSE_FRACTION * clock.dt_initial):
            problem = _collapse(state, ev, limit, clock.dt_initial)
        if problem is not None:
            _fail(problem, state.t, clock.step - 1, good, output, model)
        clock.limit = limit
        _watch(model, state, ev, clock, output)
        done = state.t >= run.t_end - eps
        row_due = state.t >= clock.out_k * run.output_interval - eps or done
        snap_due = (run.snapshot_interval > 0.0
                    and state.t >= clock.snap_k * run.snapshot_interval - eps) or done
        if row_due or snap_due:
            write(model.evaluate(state), row=row_due, snap=snap_due)
            if snap_due:
                clock.snapshots.append([clock.step, state.t])
            clock.rows = len(rows)
            while clock.out_k * run.output_interval <= state.t + eps:
                clock.out_k += 1
            while (run.snapshot_interval > 0.0
                   and clock.snap_k * run.snapshot_interval <= state.t + eps):
                clock.snap_k += 1
        if on_step is not None:
            on_step(state, ev, clock.step)
        state = model.in_spatial_order(state)
        ckpt_due = (run.checkpoint_interval > 0.0
                    and state.t >= clock.ckpt_k * run.checkpoint_interval - eps)
        if ckpt_due:
            while clock.ckpt_k * run.checkpoint_interval <= state.t + eps:
                clock.ckpt_k += 1
        if ckpt_due or done:
            checkpoint()
        signal_name = stop_requested()
        if signal_name is not None:
            if not (ckpt_due or done):
                checkpoint()
            raise RunInterrupted(signal_name, state.t, clock.step)
        progress.update(state.t, clock.step, dt)
    progress.finish()
    final = state.in_initial_order()
    return final, model.evaluate(final), rows


def _next_time(run, clock: _Clock) -> float:
    """The next time the adaptive step must land on: t_end, the next row, the next snapshot."""
    target = min(run.t_end, clock.out_k * run.output_interval)
    if run.snapshot_interval > 0.0:
        target = min(target, clock.snap_k * run.snapshot_interval)
    return target


def _stop_at_max_steps(run, state, clock, rows, checkpoint, write, model):
    """End a run at run.max_steps: checkpoint first (its row and snapshot counts are those of
    the regular schedule, so a restart drops what follows), then a row and a snapshot of this
    last state unless the step had them."""
    log.warning("stopped at run.max_steps = %d (t = %.6e s of t_end = %.6e s); the results "
                "are from this last state", run.max_steps, state.t, run.t_end)
    checkpoint()
    need_row = not rows or rows[-1]["step"] != clock.step
    need_snap = clock.snapshots[-1][0] != clock.step
    if need_row or need_snap:
        write(model.evaluate(state), row=need_row, snap=need_snap)


def _unphysical(state: State, ev: Evaluation, domain) -> str | None:
    """What is wrong with a state just computed (None: nothing): the first particle whose
    position, mass, momentum or eq-4 volume is not finite, whose mass or density (of the
    step's last stage) is not positive, or whose centre lies on or behind a wall."""
    ids = state.particle_ids
    for name, arr, unit in (("position", state.positions, "m"), ("mass", state.mass, "kg"),
                            ("momentum", state.momentum, "kg m/s"),
                            ("volume", state.volume, "m³")):
        bad = ~np.isfinite(arr)
        if bad.ndim == 2:
            bad = bad.any(axis=1)
        if bad.any():
            k = int(np.argmax(bad))
            return f"{name} of particle {ids[k]} is not finite ({_fmt(arr[k])} {unit})"
    for name, arr, unit in (("mass", state.mass, "kg"), ("density", ev.density, "kg/m³")):
        bad = ~(arr > 0.0)
        if bad.any():
            k = int(np.argmax(bad))
            return f"{name} of particle {ids[k]} is not positive ({_fmt(arr[k])} {unit})"
    if domain.n_walls:
        h = domain.wall_heights(state.positions)
        if not (h > 0.0).all():
            k, w = (int(x) for x in np.argwhere(~(h > 0.0))[0])
            return (f"particle {ids[k]} crossed wall {w} (its centre at (x − p_w)·n_w = "
                    f"{_fmt(h[k, w])} m)")
    return None


def _collapse(state: State, ev: Evaluation, limit: float, dt_initial: float) -> str:
    """The message of a collapsed time step, naming the particle with the smallest acoustic
    limit h/(c + |ẋ|) and its speed and sound speed."""
    h = np.cbrt(ev.volume)
    speed = np.linalg.norm(ev.rates.velocity, axis=1)
    k = int(np.argmin(h / (ev.sound_speed + speed)))
    return (f"time step of particle {state.particle_ids[k]}: the stable step {limit:.3e} s "
            f"fell below {DT_COLLAPSE_FRACTION:g} × its initial {dt_initial:.3e} s "
            f"(speed {speed[k]:.3e} m/s, sound speed {ev.sound_speed[k]:.3e} m/s)")


def _fmt(value) -> str:
    arr = np.asarray(value)
    return f"{float(arr):.6g}" if arr.ndim == 0 else "[" + ", ".join(
        f"{float(x):.6g}" for x in arr) + "]"


def _fail(problem: str, t: float, good_step: int, good: State, output, model: Model):
    """Snapshot the last good state (if it can be evaluated), then raise SimulationFailure."""
    message = f"t = {t:.6e} s, step {good_step + 1}: {problem}"
    if output is not None:
        try:
            obs = model.evaluate(good)
            path = output.snapshot(good_step, good.t, good.positions,
                                   snapshot_fields(good, obs, model))
            log.error("snapshot of the last good state (t = %.6e s, step %d): %s", good.t,
                      good_step, path)
        except Exception as exc:  # noqa: BLE001 - the failure itself is what must be raised
            log.error("could not write a snapshot of the last good state: %s", exc)
    raise SimulationFailure(message)


def _watch(model: Model, state: State, ev: Evaluation, clock: _Clock, output) -> None:
    """Warn (once per run each) when the Mach number or the density variation leaves the
    range of the weakly compressible model."""
    f = model.config.fluid
    checks = []
    if "mach" not in clock.warned:
        speed = np.linalg.norm(state.velocity, axis=1)
        k = int(np.argmax(speed))
        mach = speed[k] / f.sound_speed
        if mach > MACH_WARNING:
            checks.append(("mach", f"Mach number {mach:.3g} above {MACH_WARNING:g} at "
                                   f"t = {state.t:.6e} s, step {clock.step} (particle "
                                   f"{state.particle_ids[k]}): beyond the weakly compressible "
                                   "model; raise fluid.sound_speed"))
    if "density" not in clock.warned:
        variation = np.abs(ev.density / f.density - 1.0)
        k = int(np.argmax(variation))
        if variation[k] > DENSITY_VARIATION_WARNING:
            checks.append(("density", f"density variation {variation[k]:.3g} above "
                                      f"{DENSITY_VARIATION_WARNING:g} at t = {state.t:.6e} s, "
                                      f"step {clock.step} (particle {state.particle_ids[k]}): "
                                      "beyond the weakly compressible model; raise "
                                      "fluid.sound_speed, or lower numerics.cfl if it keeps "
                                      "growing (an instability)"))
    for kind, text in checks:
        clock.warned.append(kind)
        if output is not None:
            output.warn(text)
        else:
            log.warning("%s", text)
