"""The report of a run folder: plots of its diagnostics and one Markdown page.

``write_report(out_dir)`` reads ``out_dir/summary.json`` and ``out_dir/diagnostics.csv``
(the layout of fvpm.output.run_output) and writes ``out_dir/report/``:

    energy.png        kinetic energy; with surface tension also γA and their sum
    surface.png       free-surface area (surface tension only)
    conservation.png  mass drift (M − M0)/M0 and momentum drift |P − P0 − M g t| / (M |u|max)
    volume.png        Σ V_i of the exact geometry and of eq 4
    dt.png            time step over time
    particles.png     the last snapshot: the slice through the centre of mass one kernel
                      radius thick, coloured by pressure (if there is a snapshot)
    report.md         status, the measured results beside their references, the plots, the
                      resolved inputs as TOML

It needs nothing but the files (no solver, no VTK), so it works on any finished, failed or
still running folder, and the end of a run can call it.
"""

import csv
import json
import logging
import math
from pathlib import Path

import numpy as np

from fvpm.config import to_toml
from fvpm.constants import PLOT_UNIFORM_PRESSURE_SPAN
from fvpm.output.vtk import atomic_write, read_pvd, read_vtp

__all__ = ["write_report", "ReportError"]

log = logging.getLogger(__name__)


class ReportError(ValueError):
    """The folder is not the output folder of a run (or its files cannot be read)."""


def write_report(out_dir) -> Path:
    """Write out_dir/report/*.png and out_dir/report/report.md; returns the .md path."""
    out = Path(out_dir)
    summary = _read_summary(out / "summary.json")
    columns = _read_diagnostics(out / "diagnostics.csv")
    folder = out / "report"
    try:
        folder.mkdir(exist_ok=True)
        return _write(out, folder, summary, columns)
    except OSError as exc:
        raise ReportError(f"{folder}: cannot be written ({exc.strerror or exc})") from None


def _write(out: Path, folder: Path, summary: dict, columns: dict) -> Path:
    inputs = summary.get("inputs", {})
    fluid = inputs.get("fluid", {})
    gamma = float(fluid.get("surface_tension") or 0.0)
    gravity = np.asarray(fluid.get("gravity") or (0.0, 0.0, 0.0), dtype=float)
    figures = []
    if len(columns.get("t", ())):
        figures += _plot_diagnostics(folder, columns, gamma, gravity)
    else:
        log.warning("%s has no rows: no diagnostics plots", out / "diagnostics.csv")
    picture = _plot_particles(folder, out / "particles.pvd")
    text = _markdown(summary, figures, picture)
    path = atomic_write(folder / "report.md", text)
    log.info("wrote %s", path)
    return path


# --------------------------------------------------------------------------- reading


def _read_summary(path: Path) -> dict:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ReportError(f"{path}: not found (is {path.parent} the output folder of a "
                          "run?)") from None
    except OSError as exc:
        raise ReportError(f"{path}: cannot be read ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise ReportError(f"{path}: not valid JSON ({exc})") from None


def _read_diagnostics(path: Path) -> dict:
    """Columns of diagnostics.csv as float arrays (a partly written last row is dropped: a
    run killed while writing leaves one)."""
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            reader = csv.reader(fh)
            header = next(reader, None)
            rows = [r for r in reader if header and len(r) == len(header)]
    except FileNotFoundError:
        raise ReportError(f"{path}: not found (is {path.parent} the output folder of a "
                          "run?)") from None
    except OSError as exc:
        raise ReportError(f"{path}: cannot be read ({exc.strerror})") from None
    if not header:
        raise ReportError(f"{path}: empty (no header)")
    try:
        data = np.array(rows, dtype=float).reshape(len(rows), len(header))
    except ValueError as exc:
        raise ReportError(f"{path}: not a table of numbers ({exc})") from None
    return {name: data[:, k] for k, name in enumerate(header)}


# --------------------------------------------------------------------------- plots


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    _pyplot().close(fig)


def _plot_diagnostics(folder: Path, c: dict, gamma: float, gravity: np.ndarray) -> list:
    plt = _pyplot()
    t = c["t"]
    figures = []

    fig, ax = plt.subplots(figsize=(6, 4))
    if "mechanical_energy" in c:
        # changes since t = 0 (the surface and potential energies are large constants plus
        # the small part that moves)
        for name, label in (("kinetic_energy", "kinetic"), ("surface_energy", "surface"),
                            ("elastic_energy", "elastic"), ("potential_energy", "gravity")):
            if np.any(c[name] != 0.0):
                ax.plot(t, c[name] - c[name][0], label=label)
        ax.plot(t, c["mechanical_energy"] - c["mechanical_energy"][0], "k--",
                label="mechanical (the sum; its fall is dissipation)")
        ax.set_ylabel("energy − its value at t = 0 [J]")
        ax.set_title("Energy budget")
    else:
        # diagnostics of a run before the energy columns
        ax.plot(t, c["kinetic_energy"], label="kinetic")
        if gamma > 0.0:
            surface = gamma * c["free_surface_area"]
            ax.plot(t, surface, label="surface γA")
            ax.plot(t, c["kinetic_energy"] + surface, "k--", label="kinetic + surface")
        ax.set_ylabel("energy [J]")
        ax.set_title("Energy (no gravitational or elastic energy)" if gamma > 0.0
                     else "Kinetic energy")
    ax.set_xlabel("t [s]")
    ax.legend()
    _save(fig, folder / "energy.png")
    figures.append(("Energy", "energy.png"))

    if gamma > 0.0:
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.plot(t, c["free_surface_area"])
        ax.set_xlabel("t [s]")
        ax.set_ylabel("free-surface area Σ A_i [m²]")
        ax.set_title("Free-surface area")
        _save(fig, folder / "surface.png")
        figures.append(("Free-surface area", "surface.png"))

    mass = c["mass"]
    mom = np.stack([c["momentum_x"], c["momentum_y"], c["momentum_z"]], axis=1)
    expected = mom[0] + mass[0] * gravity[None, :] * (t - t[0])[:, None]
    vmax = float(c["max_speed"].max())
    scale = mass[0] * vmax if vmax > 0.0 else 1.0
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 5.5), sharex=True)
    a1.plot(t, (mass - mass[0]) / mass[0])
    a1.set_ylabel("(M − M0)/M0")
    a1.set_title("Conservation")
    a2.plot(t, np.abs(mom - expected).max(axis=1) / scale)
    a2.set_ylabel("|P − P0 − M g t|∞ / (M |u|max)" if vmax > 0.0
                  else "|P − P0 − M g t|∞ [kg m/s]")
    a2.set_xlabel("t [s]")
    for a in (a1, a2):
        a.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    _save(fig, folder / "conservation.png")
    figures.append(("Mass and momentum drift", "conservation.png"))

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(t, c["volume"], label="Σ V_i (exact geometry, eq 12)")
    if "volume_eq4" in c:
        ax.plot(t, c["volume_eq4"], "--", label="Σ V_i (eq 4)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("volume [m³]")
    ax.legend()
    ax.set_title("Volume")
    _save(fig, folder / "volume.png")
    figures.append(("Volume", "volume.png"))

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(t, c["dt"], ".-")
    if np.all(c["dt"] > 0.0):
        ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("Δt [s]")
    ax.set_title("Time step")
    _save(fig, folder / "dt.png")
    figures.append(("Time step", "dt.png"))
    return figures


def _plot_particles(folder: Path, pvd: Path):
    """particles.png from the last snapshot; (file, caption) or None without snapshots."""
    if not pvd.exists():
        return None
    try:
        entries = read_pvd(pvd)
        if not entries:
            return None
        t, vtp = entries[-1]
        pos, data = read_vtp(vtp)
    except (OSError, ValueError, AttributeError) as exc:   # ElementTree.ParseError: ValueError
        log.warning("no particle picture: %s cannot be read (%s)", pvd, exc)
        return None
    if len(pos) == 0:
        return None
    radius = float(np.max(data.get("radius", np.zeros(1))))
    centre = np.average(pos, axis=0, weights=data.get("mass"))
    sl = np.abs(pos[:, 1] - centre[1]) < radius if radius > 0.0 else np.ones(len(pos), bool)
    if not sl.any():
        sl[:] = True
    p = data.get("pressure", np.zeros(len(pos)))[sl]
    lo, hi = float(p.min()), float(p.max())
    if hi - lo < PLOT_UNIFORM_PRESSURE_SPAN:     # uniform to round-off: one colour
        mid = 0.5 * (lo + hi)
        lo, hi = mid - 0.5 * PLOT_UNIFORM_PRESSURE_SPAN, mid + 0.5 * PLOT_UNIFORM_PRESSURE_SPAN
    extent = float(np.ptp(pos, axis=0).max())
    unit, scale = ("mm", 1e3) if extent < 0.1 else ("m", 1.0)
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 5))
    sc = ax.scatter(pos[sl, 0] * scale, pos[sl, 2] * scale, c=p, s=float(np.clip(2.0e4 / sl.sum(), 2, 80)),
                    cmap="viridis", vmin=lo, vmax=hi)
    fig.colorbar(sc, ax=ax, label="pressure [Pa]")
    ax.set_aspect("equal")
    ax.set_xlabel(f"x [{unit}]")
    ax.set_ylabel(f"z [{unit}]")
    ax.set_title(f"t = {t:.6g} s: slice |y − y_c| < r ({int(sl.sum())} of {len(pos)})")
    _save(fig, folder / "particles.png")
    return "particles.png", (f"Particles of the last snapshot (t = {t:.6g} s, "
                             f"`{vtp.relative_to(pvd.parent).as_posix()}`), the slice through "
                             "the centre of mass one kernel radius thick, coloured by pressure.")


# --------------------------------------------------------------------------- markdown


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}" if math.isfinite(v) else str(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    if v is None:
        return "null"
    return str(v)


def _result_rows(results: dict, references: dict, prefix=""):
    """(key, measured, reference) rows: a reference with the result's key, or its key with
    _max / _min (a bound: shown as < / >); nested dicts become dotted keys, lists of dicts
    are returned apart as tables."""
    rows, tables = [], []
    refs = references if isinstance(references, dict) else {}
    for key, value in results.items():
        name = prefix + key
        if isinstance(value, dict):
            r, t = _result_rows(value, refs.get(key, {}), name + ".")
            rows += r
            tables += t
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            tables.append((name, value))
        else:
            if key in refs and not isinstance(refs[key], dict):
                ref = _fmt(refs[key])
            elif f"{key}_max" in refs:
                ref = f"< {_fmt(refs[key + '_max'])}"
            elif f"{key}_min" in refs:
                ref = f"> {_fmt(refs[key + '_min'])}"
            else:
                ref = ""
            rows.append((name, _fmt(value), ref))
    return rows, tables


def _markdown(summary: dict, figures: list, picture) -> str:
    case = summary.get("case", "?")
    lines = [f"# fvpm report: {case}", ""]
    lines.append(f"Status **{summary.get('status', '?')}**; fvpm {summary.get('fvpm_version', '?')}"
                 f"; started {summary.get('started', '?')}, finished "
                 f"{summary.get('finished') or '—'}; wall time "
                 f"{_fmt(float(summary.get('wall_time_s') or 0.0))} s.")
    lines.append("Written by `fvpm report` from summary.json and diagnostics.csv.")
    error = summary.get("error")
    if error:
        lines += ["", "## Error", "", f"`{error.get('type', '')}`: {error.get('message', '')}"]
    lines += ["", "## Results", ""]
    rows, tables = _result_rows(summary.get("results") or {}, summary.get("references") or {})
    refs = summary.get("references") or {}
    shown = {r[0] for r in rows}
    if rows:
        lines += ["| quantity | measured | reference |", "|---|---|---|"]
        lines += [f"| {k} | {m} | {r} |" for k, m, r in rows]
        rest = [(k, v) for k, v in refs.items() if not isinstance(v, dict) and k not in shown
                and k.removesuffix("_max").removesuffix("_min") not in shown]
        if rest:
            lines += ["", "Other references: " + "; ".join(f"{k} = {_fmt(v)}" for k, v in rest)
                      + "."]
    else:
        lines.append("No results (the run did not finish its analysis).")
    for name, items in tables:
        keys = list(dict.fromkeys(k for item in items for k in item))
        lines += ["", f"{name}:", "", "| " + " | ".join(keys) + " |",
                  "|" + "---|" * len(keys)]
        lines += ["| " + " | ".join(_fmt(item.get(k, "")) for k in keys) + " |"
                  for item in items]
    if figures:
        lines += ["", "## Diagnostics over time", ""]
        for title, file in figures:
            lines += [f"![{title}]({file})", ""]
    if picture:
        file, caption = picture
        lines += ["## Particles", "", f"![particles]({file})", "", caption, ""]
    inputs = summary.get("inputs")
    if inputs:
        try:
            text, lang = to_toml(inputs).rstrip("\n"), "toml"
            intro = "The resolved configuration (`fvpm run` accepts it as a file):"
        except TypeError:    # a null (a non-finite input written to JSON): not TOML
            text, lang = json.dumps(inputs, indent=2, ensure_ascii=False), "json"
            intro = "The resolved configuration:"
        lines += ["## Inputs", "", intro, "", f"```{lang}", text, "```"]
    return "\n".join(lines).rstrip("\n") + "\n"
