"""The command line: `fvpm geometry`, `fvpm partition`, the partition inspection, and the
errors, flags, output folder and statuses of `fvpm run`."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import fvpm

from fvpm.cli import main
from fvpm.geometry import compute_geometry
from fvpm.geometry.partition import sphere_partition
from fvpm.particles import cubic_lattice


def test_geometry_command_prints_identities(capsys):
    assert main(["geometry", "--n", "4", "--ratio", "1.0", "--jitter", "0.1"]) == 0
    out = capsys.readouterr().out
    assert "union volume" in out and "closure" in out


def test_partition_command_writes_png(tmp_path, capsys):
    png = tmp_path / "p.png"
    assert main(["partition", "--n", "3", "--ratio", "1.2", "--png", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "elementary surfaces" in capsys.readouterr().out


def test_bad_lattice_argument_is_reported(capsys):
    assert main(["geometry", "--n", "0"]) == 2
    assert "n: must be >= 1" in capsys.readouterr().err


def test_partition_surfaces_reproduce_the_face_sums():
    """The listed elementary surfaces are the partition behind compute_geometry: their areas
    add up to 4πr², their area vectors to 0, the n = 0 ones to A_i and E_i, and the weighted
    sums over the surfaces inside B_j to Γ_ji (eq 16). Measured agreement ≤ 2e-15."""
    centres, radii = cubic_lattice(3, 1.0, 1.2, jitter=0.15, seed=4)
    i = 13
    part = sphere_partition(i, centres, radii)
    g = compute_geometry(centres, radii)
    r = radii[i]
    assert abs(sum(s.area for s in part.surfaces) - 4 * np.pi * r * r) < 1e-12
    assert np.abs(sum(s.vector for s in part.surfaces)).max() < 1e-12
    exposed = [s for s in part.surfaces if s.n == 0]
    assert abs(sum(s.area for s in exposed) - g.exposed_area[i]) < 1e-12
    for row, (a, b) in enumerate(g.pairs):
        if i not in (a, b):
            continue
        j = b if a == i else a
        gamma_ji = g.gamma_ji[row] if a == i else g.gamma_ij[row]
        w = [(1.0 / (s.n + 1) - 1.0 / s.n) * s.vector for s in part.surfaces if j in s.covered_by]
        assert np.abs(sum(w) - gamma_ji).max() < 1e-12


# --------------------------------------------------------------------------- bad input


def _toml(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text) if isinstance(text, str) else path.write_bytes(text)
    return str(path)


BAD_INPUTS = [
    # (arguments; {tmp} is the test's folder), the one line expected on stderr
    (["run", "free-drop", "--set", "fluid.viscosty=1"],
     "fvpm run: error: --set fluid.viscosty=1: unknown key 'fluid.viscosty' (did you mean "
     "'fluid.viscosity'?) (known: density, gravity, sound_speed, surface_tension, "
     "tait_exponent, viscosity)"),
    (["run", "free-drop", "--set", "run.t_end=abc"],
     "fvpm run: error: --set run.t_end=abc: run.t_end = 'abc': must be a number"),
    (["run", "free-drop", "--set", "run.t_end=-1"],
     "fvpm run: error: --set run.t_end=-1: run.t_end = -1.0: must be > 0"),
    (["run", "free-drop", "--set", "numerics.cfl=2"],
     "fvpm run: error: --set numerics.cfl=2: numerics.cfl = 2.0: must be in (0, 1], and <= "
     "0.5 with flux 'ausm+up'"),
    (["run", "free-drop", "--set", "run.checkpoint_interval=-1e-3"],
     "fvpm run: error: --set run.checkpoint_interval=-1e-3: run.checkpoint_interval = "
     "-0.001: must be >= 0"),
    (["run", "free-drop", "--set", "case.name=taylor-green"],
     "fvpm run: error: --set 'case.name=taylor-green': the case is chosen by the positional "
     "argument (fvpm run CASE), not by case.name"),
    (["run", "free-drop", "--set", "nokey"],
     "fvpm run: error: --set 'nokey': expected key=value, e.g. numerics.order=1"),
    (["run", "free-dorp"],
     "fvpm run: error: case 'free-dorp': not a bundled case (cube-drop, cube-drop-coarse, "
     "dam-break, drop-impact-hydrophilic, drop-impact-hydrophobic, free-drop, hydrostatic, "
     "oscillating-drop, rotating-ball, sessile-drop, static-drop, taylor-green) nor a TOML file "
     "(did you mean 'free-drop'?)"),
    (["run", "{tmp}/missing.toml"],
     "fvpm run: error: {tmp}/missing.toml: cannot be read (No such file or directory)"),
    (["run", "{tmp}"], "fvpm run: error: {tmp}: cannot be read (Is a directory)"),
    (["run", ("bad.toml", '[case]\nname = "free-drop"\n[run\nt_end = 1\n')],
     "fvpm run: error: {tmp}/bad.toml: not valid TOML (Expected ']' at the end of a table "
     "declaration (at line 3, column 5))"),
    (["run", ("binary.toml", b"\xd7\x00\xff")],
     "fvpm run: error: {tmp}/binary.toml: not valid TOML ('utf-8' codec can't decode byte "
     "0xd7 in position 0: invalid continuation byte)"),
    (["run", ("table.toml", '[case]\nname = "free-drop"\n[fluids]\nviscosity = 1\n')],
     "fvpm run: error: {tmp}/table.toml: unknown table [fluids] (did you mean 'fluid'?) "
     "(tables: case, fluid, numerics, run)"),
    (["run", ("type.toml", '[case]\nname = "free-drop"\n[numerics]\norder = "two"\n')],
     "fvpm run: error: {tmp}/type.toml: numerics.order = 'two': must be an integer"),
    (["run", "free-drop", "--out", ""],
     "fvpm run: error: --out is empty: give a folder, e.g. --out runs/mine"),
    (["run", "free-drop", "--out", "{tmp}/file"],
     "fvpm run: error: --out {tmp}/file: exists and is not a folder"),
    (["run", "free-drop", "--out", "{tmp}/file/sub"],
     "fvpm run: error: --out {tmp}/file/sub: cannot write there (Not a directory)"),
    (["run", "free-drop", "--out", "{tmp}/used"],
     "fvpm run: error: --out {tmp}/used: holds an earlier run (summary.json); choose another "
     "folder or give --overwrite to replace it"),
    (["run", "free-drop", "--threads", "0"],
     "fvpm run: error: --threads 0: must be between 1 and {threads} (NUMBA_NUM_THREADS)"),
    (["--threads", "{threads_plus}", "run", "free-drop"],
     "fvpm run: error: --threads {threads_plus}: must be between 1 and {threads} "
     "(NUMBA_NUM_THREADS)"),
]


@pytest.mark.parametrize("argv, expected", BAD_INPUTS)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, expected):
    import numba

    (tmp_path / "file").write_text("x")
    (tmp_path / "used").mkdir()
    (tmp_path / "used" / "summary.json").write_text("{}")
    fill = {"tmp": str(tmp_path), "threads": numba.config.NUMBA_NUM_THREADS,
            "threads_plus": numba.config.NUMBA_NUM_THREADS + 1}
    args = [_toml(tmp_path, *a) if isinstance(a, tuple) else a.format(**fill) for a in argv]
    assert main(args) == 2
    captured = capsys.readouterr()
    assert captured.err == expected.format(**fill) + "\n"
    assert (tmp_path / "used" / "summary.json").read_text() == "{}"


@pytest.mark.parametrize("argv, start", [
    (["run"], "fvpm run: error: the following arguments are required: case"),
    (["run", "free-drop", "--bogus"], "fvpm: error: unrecognized arguments: --bogus"),
    (["--threads", "x", "geometry"], "fvpm: error: argument --threads: invalid int value"),
])
def test_argument_errors_are_one_line(capsys, argv, start):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(start) and err.count("\n") == 1


def test_version(capsys):
    from fvpm import __version__

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out == f"fvpm {__version__}\n"


def test_threads_sets_numba(capsys):
    import numba

    before = numba.get_num_threads()
    try:
        assert main(["geometry", "--n", "2", "--threads", "1"]) == 0
        assert numba.get_num_threads() == 1
    finally:
        numba.set_num_threads(before)


def test_internal_failure_is_one_line_with_log_hint(tmp_path, capsys, monkeypatch):
    """A run that fails (here: the state turns non-finite) exits 1 with one line naming the
    error and the log file; the traceback is in run.log, not on the terminal."""
    from fvpm.solver.integrator import Model

    original = Model.advance

    def bad_step(self, state, dt):
        new, ev = original(self, state, dt)
        return new.with_(momentum=np.full_like(new.momentum, np.nan)), ev

    monkeypatch.setattr(Model, "advance", bad_step)
    out = tmp_path / "run"
    assert main(["run", "free-drop", "--out", str(out), "--set", "run.t_end=2e-4"]) == 1
    err = capsys.readouterr().err
    last = err.splitlines()[-1]
    assert last.startswith("fvpm run: failed: SimulationFailure: t = ")
    assert last.endswith(f"(traceback in {out / 'run.log'})")
    assert "Traceback" not in err
    assert "Traceback (most recent call last)" in (out / "run.log").read_text()


# --------------------------------------------------------------------------- runs


SHORT = ["--set", "run.t_end=2e-4", "--set", "numerics.order=1"]


def test_used_folder_refused_then_overwritten_cleanly(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "free-drop", "--out", str(out), "-q", *SHORT]) == 0
    (out / "stray.txt").write_text("left by hand")
    (out / "snapshots" / "particles_9999999.vtp").write_text("old")
    assert main(["run", "free-drop", "--out", str(out), "-q", *SHORT]) == 2
    assert (out / "stray.txt").exists()
    assert main(["run", "free-drop", "--out", str(out), "-q", "--overwrite", *SHORT]) == 0
    assert not (out / "stray.txt").exists()
    assert not (out / "snapshots" / "particles_9999999.vtp").exists()
    assert json.loads((out / "summary.json").read_text())["status"] == "completed"


def test_quiet_prints_nothing_and_log_file_has_the_run(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "free-drop", "--out", str(out), "-q", *SHORT]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
    text = (out / "run.log").read_text()
    assert "run 'free-drop': writing output to" in text and "finished: t = 2.000e-04 s" in text


def test_max_steps_stop_is_stopped_with_results_of_the_last_state(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "free-drop", "--out", str(out), "--set", "run.max_steps=2"]) == 0
    doc = json.loads((out / "summary.json").read_text())
    assert doc["status"] == "stopped" and "run.max_steps = 2" in doc["message"]
    rows = list(csv.DictReader((out / "diagnostics.csv").open()))
    assert [r["step"] for r in rows] == ["0", "2"]
    assert doc["results"]["steps"] == 2
    assert doc["results"]["momentum_final"][2] == float(rows[-1]["momentum_z"]) != 0.0
    assert (out / "snapshots" / "particles_0000002.vtp").exists()
    assert "stopped at run.max_steps = 2" in capsys.readouterr().err


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_stops_cleanly_after_the_current_step(tmp_path, sig):
    """Ctrl-C (SIGINT) and SIGTERM: the run ends after its current step with status
    'interrupted', exit status 130 and one line, no (numba SystemError) traceback."""
    out = tmp_path / "run"
    env = dict(os.environ, PYTHONPATH=str(Path(fvpm.__file__).parents[1]))
    proc = subprocess.Popen([sys.executable, "-m", "fvpm", "run", "free-drop", "--out",
                             str(out), "--set", "run.t_end=5e-3"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    csv_path = out / "diagnostics.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if csv_path.exists() and len(csv_path.read_text().splitlines()) >= 2:
            break
        time.sleep(0.1)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "SystemError" not in err
    name = signal.Signals(sig).name
    assert err.splitlines()[-1].startswith(f"fvpm: interrupted: {name} received: stopped "
                                           "after step ")
    doc = json.loads((out / "summary.json").read_text())
    assert doc["status"] == "interrupted" and doc["message"].startswith(f"{name} received")


def test_kernels_cached_follows_numba_index_files(tmp_path, monkeypatch):
    """The 'compiling numba kernels' line is logged when an index (*.nbi) newer than the
    source is missing for one of the kernel modules."""
    from fvpm import compile_cache

    monkeypatch.setattr(compile_cache, "_PACKAGE", tmp_path)
    monkeypatch.setattr(compile_cache.numba.config, "CACHE_DIR", "")
    sources = [tmp_path / rel for rel in compile_cache.KERNEL_MODULES]
    for src in sources:
        src.parent.mkdir(parents=True, exist_ok=True)
        src.write_text("")
        os.utime(src, (1000.0, 1000.0))
    assert not compile_cache.kernels_cached()
    for src in sources:
        (src.parent / "__pycache__").mkdir(exist_ok=True)
        index = src.parent / "__pycache__" / f"{src.stem}.f-10.py311.nbi"
        index.write_text("")
        os.utime(index, (2000.0, 2000.0))
    assert compile_cache.kernels_cached()
    os.utime(sources[0], (3000.0, 3000.0))  # edited after the last compilation
    assert not compile_cache.kernels_cached()
