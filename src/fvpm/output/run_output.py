"""Per-run output folder: diagnostics CSV, particle snapshots, summary JSON, progress logging.

Layout of ``out_dir``::

    diagnostics.csv            one row per diagnostics() call, flushed after every row
    snapshots/particles_{step:07d}.vtp
    particles.pvd              time series of all snapshots so far (open this in ParaView)
    checkpoints/checkpoint_{step:07d}.h5   the full state (fvpm.output.checkpoint), the
                               latest CHECKPOINTS_KEPT kept
    summary.json               status, inputs, results, references, warnings, version, timing
    run.log                    the log records of the run (fvpm's loggers, INFO and up)

``summary.json`` is written (atomically) when the run starts with status ``"running"``, so a
run killed hard still leaves its inputs and a status that says it never finished; it is
rewritten by :meth:`RunOutput.summary` and, in a ``with`` block, on exit. Statuses:

* ``"completed"``: reached the end time; ``"stopped"``: ended early on purpose (e.g. at
  ``run.max_steps``), with results from the last state and a ``message`` saying why;
* ``"interrupted"``: SIGINT/SIGTERM (:mod:`fvpm.run_control`), with the message;
* ``"failed"``: an exception, with its type, message and traceback under ``error``;
* ``"incomplete"``: the ``with`` block ended without ``summary()``;
* ``"running"``: the process was killed (SIGKILL, power loss) before any of the above.
"""

from __future__ import annotations

import csv
import importlib.metadata
import json
import logging
import math
import os
import sys
import time
import traceback
from collections.abc import Mapping
from datetime import datetime
from pathlib import Path

import numpy as np

from fvpm.config import to_toml
from fvpm.output.checkpoint import (
    CHECKPOINT_DIR,
    checkpoint_path,
    list_checkpoints,
    write_checkpoint,
)
from fvpm.output.vtk import atomic_write, write_pvd, write_vtp
from fvpm.run_control import is_interrupt

__all__ = ["RunOutput", "Progress", "DIAGNOSTICS_COLUMNS", "to_jsonable", "FILE_ONLY",
           "LOG_NAME"]

logger = logging.getLogger(__name__)

#: ``extra=`` of log records meant for run.log only (tracebacks, and the failure line that the
#: CLI prints itself): the CLI's console handler drops records that carry this attribute.
FILE_ONLY = {"fvpm_file_only": True}
#: Name of the log file in the output folder.
LOG_NAME = "run.log"
_LOG_FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"

#: Required columns of diagnostics.csv, in order (extra columns follow them).
DIAGNOSTICS_COLUMNS = ("t", "step", "dt", "mass", "momentum_x", "momentum_y", "momentum_z",
                       "kinetic_energy", "volume", "free_surface_area", "max_speed", "p_min",
                       "p_max")

_SNAPSHOT_DIR = "snapshots"
_SNAPSHOT_GLOB = "particles_*.vtp"
#: Number of checkpoints kept in a run folder (older ones are removed after each write; two,
#: so that one complete checkpoint remains while the next is being written or read).
CHECKPOINTS_KEPT = 2


# --------------------------------------------------------------------------- helpers


def _now_iso() -> str:
    return datetime.now().astimezone().isoformat(timespec="milliseconds")


def _fvpm_version() -> str:
    try:
        return importlib.metadata.version("fvpm")
    except importlib.metadata.PackageNotFoundError:
        return str(getattr(sys.modules.get("fvpm"), "__version__", "unknown"))


def to_jsonable(obj, _where: str = "$"):
    """Return a copy of ``obj`` made of plain JSON types.

    numpy scalars become Python numbers, arrays/tuples become lists, ``Path`` becomes str,
    non-str dict keys that are scalars become their ``str``; **NaN and ±inf become ``None``**
    (written as JSON ``null``). Anything else raises ``TypeError`` naming where it was.
    """
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, np.generic):
        value = obj.item()
        if not isinstance(value, (bool, int, float, str)):
            raise TypeError(f"{_where}: cannot write numpy {obj.dtype} value to JSON")
        return to_jsonable(value, _where)
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if isinstance(obj, np.ndarray):
        if np.iscomplexobj(obj):
            raise TypeError(f"{_where}: cannot write complex array to JSON")
        return to_jsonable(obj.tolist(), _where)
    if isinstance(obj, Mapping):
        out = {}
        for k, v in obj.items():
            if isinstance(k, np.generic):
                k = k.item()
            if not isinstance(k, (str, int, float, bool)) and k is not None:
                raise TypeError(f"{_where}: dict key {k!r} is not a JSON scalar")
            key = k if isinstance(k, str) else str(k)
            out[key] = to_jsonable(v, f"{_where}.{key}")
        return out
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v, f"{_where}[{i}]") for i, v in enumerate(obj)]
    raise TypeError(f"{_where}: cannot write {type(obj).__name__} to JSON")


def _parse_float(text: str):
    """A diagnostics value read back: float (exact, written with repr) or the text itself."""
    try:
        return float(text)
    except ValueError:
        return text


def _format_value(name: str, value) -> str:
    """CSV text of one diagnostics value: ints as ints, floats with repr (exact round-trip)."""
    if isinstance(value, np.ndarray) and value.size == 1:
        value = value.reshape(())[()]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, str):
        return value
    raise TypeError(f"diagnostics column {name!r}: expected a real number or str, "
                    f"got {type(value).__name__}")


# --------------------------------------------------------------------------- RunOutput


class RunOutput:
    """Output folder of one simulation run (see the module docstring for the layout).

    Parameters
    ----------
    out_dir : folder to write into; created with its parents. If it already holds a previous
        run's files (diagnostics.csv, summary.json, particles.pvd, snapshots/particles_*.vtp)
        a warning is logged and those files are removed/overwritten (other files are kept).
    case_name : name of the case, written to summary.json.
    inputs : the resolved configuration (nested dict of JSON-able values); copied now.
    extra_columns : diagnostics columns after the required :data:`DIAGNOSTICS_COLUMNS`.
    binary_vtk : write snapshots as base64 binary (True) or ASCII (False).
    log_file : copy the records of the ``fvpm`` loggers into ``out_dir/run.log`` while the
        RunOutput is open (if ``fvpm``'s level is unset it is set to INFO meanwhile, so the
        file has the progress lines even where nothing is printed).
    resume : continue the run already in ``out_dir`` (a restart) instead of replacing it: a
        mapping with ``rows`` (how many diagnostics rows to keep), ``snapshots`` (the
        ``[step, t]`` of the snapshots to keep) and ``warnings`` (those of the run so far),
        as a checkpoint records them. Rows and snapshots written after that checkpoint (as
        a killed run leaves them) are removed; the kept rows are in :attr:`history`, parsed
        back exactly (``step`` as int, the other columns as float).

    Use as a context manager so that an exception (or a missing ``summary()`` call) is still
    recorded in summary.json; :meth:`close` closes the diagnostics and log files.
    """

    def __init__(self, out_dir: str | os.PathLike, case_name: str, inputs: Mapping, *,
                 extra_columns: tuple[str, ...] = (), binary_vtk: bool = True,
                 log_file: bool = True, resume: Mapping | None = None):
        self.out_dir = Path(out_dir)
        self.case_name = str(case_name)
        self.inputs = to_jsonable(dict(inputs))
        self.columns = DIAGNOSTICS_COLUMNS + self._check_extra(extra_columns)
        self.binary_vtk = bool(binary_vtk)
        self.started = _now_iso()
        self._t0 = time.perf_counter()
        self._snapshots: dict[int, tuple[float, str]] = {}
        self._summary_written = False
        self._last: dict = {"results": {}, "references": {}}
        self.warnings: list[str] = list(resume["warnings"]) if resume else []
        self.history: list[dict] = []
        self._log_handler: logging.Handler | None = None
        self._log_level: int | None = None

        self.diagnostics_path = self.out_dir / "diagnostics.csv"
        self.summary_path = self.out_dir / "summary.json"
        self.pvd_path = self.out_dir / "particles.pvd"
        self.out_dir.mkdir(parents=True, exist_ok=True)
        if log_file:
            self._open_log(append=resume is not None)
        try:
            if resume is None:
                self._clear_previous_run()
            (self.out_dir / _SNAPSHOT_DIR).mkdir(exist_ok=True)
            if resume is None:
                self._csv_file = open(self.diagnostics_path, "w", newline="", encoding="utf-8")
                self._csv = csv.writer(self._csv_file, lineterminator="\n")
                self._csv.writerow(self.columns)
                self._csv_file.flush()
            else:
                self._resume(int(resume["rows"]), resume["snapshots"])
            self._write_summary("running", finished=None)
        except BaseException:
            if hasattr(self, "_csv_file"):
                self._csv_file.close()
            self._close_log()
            raise
        logger.info("run %r: writing output to %s", self.case_name, self.out_dir)

    # ---------------------------------------------------------------- setup

    def _open_log(self, append: bool = False) -> None:
        handler = logging.FileHandler(self.out_dir / LOG_NAME, mode="a" if append else "w",
                                      encoding="utf-8")
        handler.setFormatter(logging.Formatter(_LOG_FORMAT))
        package = logging.getLogger("fvpm")
        if package.level == logging.NOTSET:
            self._log_level = package.level
            package.setLevel(logging.INFO)
        package.addHandler(handler)
        self._log_handler = handler

    def _close_log(self) -> None:
        if self._log_handler is None:
            return
        package = logging.getLogger("fvpm")
        package.removeHandler(self._log_handler)
        self._log_handler.close()
        self._log_handler = None
        if self._log_level is not None:
            package.setLevel(self._log_level)
            self._log_level = None

    @staticmethod
    def _check_extra(extra_columns) -> tuple[str, ...]:
        extra = tuple(extra_columns)
        for name in extra:
            if not isinstance(name, str) or not name or any(c in name for c in ',"\r\n'):
                raise ValueError(f"extra column name {name!r} must be a non-empty str without "
                                 "commas, quotes or newlines")
            if name in DIAGNOSTICS_COLUMNS:
                raise ValueError(f"extra column {name!r} is already a required column")
        if len(set(extra)) != len(extra):
            raise ValueError(f"duplicate extra columns in {extra!r}")
        return extra

    def _clear_previous_run(self) -> None:
        old = [self.out_dir / n for n in ("diagnostics.csv", "summary.json", "particles.pvd")]
        old = [p for p in old if p.exists()]
        old += sorted((self.out_dir / _SNAPSHOT_DIR).glob(_SNAPSHOT_GLOB))
        old += sorted((self.out_dir / CHECKPOINT_DIR).glob("checkpoint_*.h5"))
        if not old:
            return
        logger.warning("%s holds output of a previous run (%d files); overwriting it",
                       self.out_dir, len(old))
        for p in old:
            # stale snapshots would not be overwritten otherwise, and a restart would take a
            # stale checkpoint of a later step for the latest
            if p.suffix in (".vtp", ".h5"):
                p.unlink()

    def _resume(self, keep_rows: int, snapshots) -> None:
        """Keep the first ``keep_rows`` diagnostics rows and the listed snapshots, drop the
        rest, and reopen diagnostics.csv for appending."""
        try:
            lines = self.diagnostics_path.read_text(encoding="utf-8").splitlines(keepends=True)
        except OSError as exc:
            raise ValueError(f"{self.diagnostics_path}: cannot be read for the restart "
                             f"({exc.strerror})") from None
        header = ",".join(self.columns) + "\n"
        if not lines or lines[0] != header:
            raise ValueError(f"{self.diagnostics_path}: its header is not {header.strip()!r}; "
                             "not the diagnostics of this run")
        if len(lines) - 1 < keep_rows:
            raise ValueError(f"{self.diagnostics_path}: has {len(lines) - 1} rows, the "
                             f"checkpoint needs the first {keep_rows}")
        kept = lines[:1 + keep_rows]
        atomic_write(self.diagnostics_path, "".join(kept))
        for values in csv.reader(kept[1:]):
            self.history.append({c: (int(v) if c == "step" else _parse_float(v))
                                 for c, v in zip(self.columns, values)})
        self._snapshots = {int(step): (float(t), f"{_SNAPSHOT_DIR}/particles_{int(step):07d}.vtp")
                           for step, t in snapshots}
        keep = {self.out_dir / rel for _, rel in self._snapshots.values()}
        for p in (self.out_dir / _SNAPSHOT_DIR).glob(_SNAPSHOT_GLOB):
            if p not in keep:
                p.unlink()
        missing = [rel for _, rel in self._snapshots.values() if not (self.out_dir / rel).exists()]
        if missing:
            logger.warning("restart: snapshot(s) %s of the run are missing", ", ".join(missing))
        write_pvd(self.pvd_path, [self._snapshots[s] for s in sorted(self._snapshots)])
        self._csv_file = open(self.diagnostics_path, "a", newline="", encoding="utf-8")
        self._csv = csv.writer(self._csv_file, lineterminator="\n")
        logger.info("run %r: restarting in %s after row %d of diagnostics.csv", self.case_name,
                    self.out_dir, keep_rows)

    # ---------------------------------------------------------------- checkpoints

    def checkpoint(self, state_arrays: Mapping, t: float, step: int, extra: Mapping) -> Path:
        """Write checkpoints/checkpoint_{step:07d}.h5 (atomically, with the inputs as TOML
        and ``extra`` plus this run's warnings) and remove all but the latest
        :data:`CHECKPOINTS_KEPT`. Returns its path."""
        folder = self.out_dir / CHECKPOINT_DIR
        folder.mkdir(exist_ok=True)
        path = write_checkpoint(checkpoint_path(self.out_dir, step), dict(state_arrays), t,
                                step, to_toml(self.inputs),
                                {**dict(extra), "warnings": list(self.warnings)})
        for p in list_checkpoints(self.out_dir)[:-CHECKPOINTS_KEPT]:
            p.unlink()
        logger.info("checkpoint at t = %.6e s, step %d: %s", t, step, path)
        return path

    # ---------------------------------------------------------------- diagnostics

    def diagnostics(self, row: Mapping) -> None:
        """Append one row to diagnostics.csv and flush it to the OS.

        ``row`` must have exactly the required columns plus the extra columns (``ValueError``
        names missing or unknown keys). Floats are written with ``repr`` (≤ 17 significant
        digits, round-trips exactly; NaN/inf as ``nan``/``inf``), ints as ints.
        """
        if self._csv_file.closed:
            raise RuntimeError("RunOutput is closed; cannot write diagnostics")
        missing = [c for c in self.columns if c not in row]
        if missing:
            raise ValueError(f"diagnostics row is missing column(s): {', '.join(missing)}")
        unknown = [str(k) for k in row if k not in self.columns]
        if unknown:
            raise ValueError(f"diagnostics row has unknown column(s): {', '.join(unknown)} "
                             "(declare them in extra_columns)")
        self._csv.writerow([_format_value(c, row[c]) for c in self.columns])
        self._csv_file.flush()

    # ---------------------------------------------------------------- snapshots

    def snapshot(self, step: int, t: float, positions, point_data: Mapping,
                 field_data: Mapping | None = None) -> Path:
        """Write snapshots/particles_{step:07d}.vtp (time ``t``) and rewrite particles.pvd.

        A repeated ``step`` overwrites its earlier snapshot. Returns the .vtp path.
        """
        step = int(step)
        if step < 0:
            raise ValueError(f"snapshot step must be >= 0, got {step}")
        rel = f"{_SNAPSHOT_DIR}/particles_{step:07d}.vtp"
        path = write_vtp(self.out_dir / rel, positions, point_data, field_data, time=float(t),
                         binary=self.binary_vtk)
        self._snapshots[step] = (float(t), rel)
        write_pvd(self.pvd_path, [self._snapshots[s] for s in sorted(self._snapshots)])
        return path

    # ---------------------------------------------------------------- summary

    def warn(self, message: str) -> None:
        """Log a warning and keep it for summary.json's ``warnings`` list (each text once)."""
        message = str(message)
        logger.warning("%s", message)
        if message not in self.warnings:
            self.warnings.append(message)

    def summary(self, results: Mapping, references: Mapping | None = None,
                status: str = "completed", message: str | None = None) -> Path:
        """Write summary.json atomically and return its path.

        Content: ``case, status, inputs, results, references, warnings, fvpm_version,
        started, finished, wall_time_s`` (ISO-8601 local times with offset), and ``message``
        when given (why a run "stopped"). numpy scalars and arrays are converted to Python
        numbers and lists; **NaN and ±inf are written as ``null``** so the file is strict
        JSON. ``TypeError`` if something is not JSON-able.
        """
        self._last = {"results": to_jsonable(dict(results), "$.results"),
                      "references": to_jsonable(dict(references or {}), "$.references")}
        path = self._write_summary(str(status), message=message)
        self._summary_written = True
        return path

    def _write_summary(self, status: str, error: dict | None = None,
                       finished: str | None | bool = True, message: str | None = None) -> Path:
        doc = {"case": self.case_name, "status": status, "inputs": self.inputs,
               "results": self._last["results"], "references": self._last["references"],
               "warnings": list(self.warnings),
               "fvpm_version": _fvpm_version(), "started": self.started,
               "finished": _now_iso() if finished is True else finished,
               "wall_time_s": time.perf_counter() - self._t0}
        if message is not None:
            doc["message"] = str(message)
        if error is not None:
            doc["error"] = error
        text = json.dumps(doc, indent=2, allow_nan=False, ensure_ascii=False) + "\n"
        return atomic_write(self.summary_path, text)

    # ---------------------------------------------------------------- lifetime

    def close(self) -> None:
        """Close diagnostics.csv and run.log (idempotent)."""
        if not self._csv_file.closed:
            self._csv_file.close()
        self._close_log()

    def __enter__(self) -> "RunOutput":
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        try:
            if exc is not None and is_interrupt(exc):
                text = str(exc) if str(exc) else "interrupted (KeyboardInterrupt)"
                self._write_summary("interrupted", message=text)
                logger.warning("run %r interrupted: %s", self.case_name, text, extra=FILE_ONLY)
            elif exc is not None:
                trace = "".join(traceback.format_exception(exc_type, exc, tb))
                error = {"type": exc_type.__name__, "message": str(exc), "traceback": trace}
                self._write_summary("failed", error=error)
                logger.error("run %r failed: %s: %s", self.case_name, exc_type.__name__, exc,
                             extra=FILE_ONLY)
                logger.error("%s", trace.rstrip(), extra=FILE_ONLY)
            elif not self._summary_written:
                self._write_summary("incomplete")
                logger.warning("run %r ended without summary(); status 'incomplete'",
                               self.case_name)
        except Exception:
            if exc is None:
                raise
            logger.exception("could not write summary.json for the failed run %r",
                             self.case_name)
        finally:
            self.close()
        return False


# --------------------------------------------------------------------------- Progress


def _format_eta(seconds: float) -> str:
    if not math.isfinite(seconds) or seconds < 0:
        return "?"
    s = int(round(seconds))
    if s < 120:
        return f"{s} s"
    if s < 7200:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


class Progress:
    """Rate-limited progress logging for a time-stepping loop.

    ``update(t, step, dt)`` logs at INFO at most once every ``every_s`` wall seconds (the
    first call only starts the clock; the first line comes ``every_s`` after it), e.g.
    ``t = 1.234e-03 / 5.000e-03 s (24.7 %), step 1200, dt 1.0e-06 s, 3.2 steps/s,
    8.0e+02 particle-steps/s, ETA 12 s`` (particle-steps/s only when ``particles`` is given).
    Each line is one plain log record (no carriage returns), so a CI log stays readable.
    Steps/s and ETA use the interval since the previous line (so they follow changes of dt).
    ``clock`` (monotonic seconds) can be replaced in tests.
    """

    def __init__(self, total_time: float, every_s: float = 2.0,
                 logger: logging.Logger | None = None, clock=time.monotonic,
                 particles: int | None = None):
        total_time = float(total_time)
        if not (math.isfinite(total_time) and total_time > 0):
            raise ValueError(f"total_time must be finite and > 0, got {total_time!r}")
        if not every_s >= 0:
            raise ValueError(f"every_s must be >= 0, got {every_s!r}")
        if particles is not None and not (isinstance(particles, (int, np.integer))
                                          and particles >= 0):
            raise ValueError(f"particles must be an integer >= 0, got {particles!r}")
        self.particles = None if particles is None else int(particles)
        self.total_time = total_time
        self.every_s = float(every_s)
        self.logger = logger if logger is not None else logging.getLogger(__name__)
        self._clock = clock
        self._wall0 = self._last_wall = 0.0
        self._first_step: int | None = None
        self._last_step: int | None = None
        self._last_t: float | None = None
        self._state = (0.0, 0, float("nan"))

    def update(self, t: float, step: int, dt: float, extra: str = "") -> bool:
        """Record the current state; log a line if ``every_s`` has passed. Returns whether
        it logged."""
        now = self._clock()
        t, step, dt = float(t), int(step), float(dt)
        self._state = (t, step, dt)
        if self._first_step is None:
            self._first_step = self._last_step = step
            self._last_t = t
            self._wall0 = self._last_wall = now
            return False
        elapsed = now - self._last_wall
        if elapsed < self.every_s:
            return False
        rate = (step - self._last_step) / elapsed if elapsed > 0 else float("nan")
        sim_rate = (t - self._last_t) / elapsed if elapsed > 0 else float("nan")
        eta = (self.total_time - t) / sim_rate if sim_rate > 0 else float("nan")
        line = (f"t = {t:.3e} / {self.total_time:.3e} s ({100.0 * t / self.total_time:.1f} %), "
                f"step {step}, dt {dt:.1e} s, {rate:.1f} steps/s, ")
        if self.particles is not None:
            line += f"{rate * self.particles:.2e} particle-steps/s, "
        line += f"ETA {_format_eta(eta)}"
        if extra:
            line += f", {extra}"
        self.logger.info("%s", line)
        self._last_wall, self._last_step, self._last_t = now, step, t
        return True

    def finish(self) -> None:
        """Log a closing line: final time, steps done and the mean rate."""
        wall = self._clock() - self._wall0 if self._first_step is not None else 0.0
        t, step, _ = self._state
        steps = step - (self._first_step if self._first_step is not None else step)
        rate = steps / wall if wall > 0 else float("nan")
        self.logger.info("finished: t = %.3e s, step %d, %d steps in %.1f s (%.1f steps/s)",
                         t, step, steps, wall, rate)
