"""Checkpoints in runs, `fvpm restart`, and crash safety of the time loop.

The reference is one uninterrupted free-drop run on a coarse lattice (81 particles, 27 steps,
a second or two); the restarted runs must reproduce its diagnostics, snapshots and final state
bit for bit.
"""

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import fvpm
from fvpm.cases import SCENES, load_case_config, run_case
from fvpm.cli import main
from fvpm.config import ConfigError
from fvpm.output.checkpoint import latest_checkpoint, list_checkpoints, read_checkpoint
from fvpm.solver.driver import SimulationFailure
from fvpm.solver.integrator import Model

CASE = ["run.t_end=1.5e-3", "run.checkpoint_interval=3e-4", "run.snapshot_interval=5e-4"]


def cli_set(overrides):
    return [a for o in overrides for a in ("--set", o)]


@pytest.fixture(scope="module")
def drop(tmp_path_factory):
    """The bundled free-drop scene on a coarser lattice (81 particles instead of 251)."""
    text = SCENES["free-drop"].read_text()
    assert text.count("spacing = 2.5e-4") == 1
    path = tmp_path_factory.mktemp("scene") / "coarse-drop.toml"
    path.write_text(text.replace("spacing = 2.5e-4", "spacing = 4.0e-4"))
    return str(path)


@pytest.fixture(scope="module")
def reference(tmp_path_factory, drop):
    out = tmp_path_factory.mktemp("reference")
    run_case(drop, out, CASE)
    return out


def assert_same_run(a: Path, b: Path):
    """Same diagnostics, snapshots, .pvd and final checkpoint state, byte for byte."""
    assert (a / "diagnostics.csv").read_bytes() == (b / "diagnostics.csv").read_bytes()
    assert (a / "particles.pvd").read_bytes() == (b / "particles.pvd").read_bytes()
    snaps = sorted(p.name for p in (a / "snapshots").iterdir())
    assert snaps == sorted(p.name for p in (b / "snapshots").iterdir())
    for name in snaps:
        assert (a / "snapshots" / name).read_bytes() == (b / "snapshots" / name).read_bytes()
    ca, cb = read_checkpoint(latest_checkpoint(a)), read_checkpoint(latest_checkpoint(b))
    assert (ca.t, ca.step) == (cb.t, cb.step)
    assert set(ca.arrays) == set(cb.arrays)
    for name in ca.arrays:
        np.testing.assert_array_equal(ca.arrays[name], cb.arrays[name])
    assert ca.extra == cb.extra
    sa, sb = (json.loads((p / "summary.json").read_text()) for p in (a, b))
    assert sb["status"] == "completed" and sa["results"] == sb["results"]


def test_reference_run_layout(reference):
    """Checkpoints at the interval and at the end (the latest two kept); snapshots exactly at
    their times, the step shortened to land on them (not 5.51 ms for 5 ms)."""
    ck = list_checkpoints(reference)
    assert len(ck) == 2
    final = read_checkpoint(ck[-1])
    assert final.t == 1.5e-3 and final.extra["clock"]["ckpt_k"] >= 5   # 4 × 0.3 ms passed
    assert "run.checkpoint_interval = 0.0003" not in final.config_toml  # TOML, not a dump
    assert "checkpoint_interval = 0.0003" in final.config_toml
    times = [float(d.get("timestep"))
             for d in ET.parse(reference / "particles.pvd").getroot().iter("DataSet")]
    assert times == [0.0, 5e-4, 2 * 5e-4, 1.5e-3]
    rows = (reference / "diagnostics.csv").read_text().splitlines()[1:]
    assert [float(r.split(",")[0]) for r in rows] == [0.0, 5e-4, 2 * 5e-4, 1.5e-3]


def test_restart_after_max_steps_stop_is_bit_identical(reference, drop, tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", drop, "--out", str(out), "-q",
                 *cli_set(CASE + ["run.max_steps=13"])]) == 0
    stopped = json.loads((out / "summary.json").read_text())
    assert stopped["status"] == "stopped"
    assert read_checkpoint(latest_checkpoint(out)).step == 13
    assert main(["restart", str(out), "-q", "--set", "run.max_steps=10000000"]) == 0
    assert_same_run(reference, out)


def test_restart_with_particle_shifting_is_bit_identical(drop, tmp_path):
    """With ALE shifting the state carries the last step's shift velocity (it predicts the
    next mid-step geometry): the checkpoint keeps it, and a run stopped after step 13 and
    restarted ends exactly as the uninterrupted one."""
    case = CASE + ["numerics.ale=0.05"]
    full, out = tmp_path / "full", tmp_path / "run"
    run_case(drop, full, case)
    assert "shift" in read_checkpoint(latest_checkpoint(full)).arrays
    assert main(["run", drop, "--out", str(out), "-q",
                 *cli_set(case + ["run.max_steps=13"])]) == 0
    assert main(["restart", str(out), "-q", "--set", "run.max_steps=10000000"]) == 0
    assert_same_run(full, out)


def test_restart_with_the_sub_cycle_is_bit_identical(drop, tmp_path):
    """With numerics.substeps = 2 a step is two Runge–Kutta steps on one geometry and the
    next stable step is twice one (from the checkpoint's clock): a run stopped after step 5
    and restarted ends exactly as the uninterrupted one."""
    case = CASE + ["numerics.substeps=2"]
    full, out = tmp_path / "full", tmp_path / "run"
    run_case(drop, full, case)
    assert main(["run", drop, "--out", str(out), "-q",
                 *cli_set(case + ["run.max_steps=5"])]) == 0
    assert main(["restart", str(out), "-q", "--set", "run.max_steps=10000000"]) == 0
    assert_same_run(full, out)


def test_sigkill_then_restart_is_bit_identical(reference, drop, tmp_path):
    """A run killed by SIGKILL right after its first checkpoint keeps status 'running'; the
    rows and snapshots it wrote after that checkpoint are replaced by the restart."""
    out = tmp_path / "run"
    env = dict(os.environ, PYTHONPATH=str(Path(fvpm.__file__).parents[1]))
    proc = subprocess.Popen([sys.executable, "-m", "fvpm", "run", drop, "--out",
                             str(out), "-q", *cli_set(CASE)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None and not list_checkpoints(out):
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert json.loads((out / "summary.json").read_text())["status"] == "running"
    killed_at = read_checkpoint(latest_checkpoint(out)).step
    assert killed_at < read_checkpoint(latest_checkpoint(reference)).step
    assert main(["restart", str(out), "-q"]) == 0
    assert_same_run(reference, out)


def test_interrupt_leaves_a_checkpoint_to_restart_from(reference, drop, tmp_path, monkeypatch):
    """SIGTERM/Ctrl-C (here: the StopRequest flag raised after step 8) stops after that step
    with a checkpoint of it; the restart completes the run bit for bit."""
    from fvpm import run_control

    out = tmp_path / "run"
    original = Model.advance
    calls = {"n": 0}

    def advance(self, state, dt):
        calls["n"] += 1
        if calls["n"] == 8:
            run_control._active[-1].requested = "SIGTERM"
        return original(self, state, dt)

    monkeypatch.setattr(Model, "advance", advance)
    with run_control.StopRequest():
        with pytest.raises(run_control.RunInterrupted, match="SIGTERM received: stopped after "
                                                             "step 8"):
            run_case(drop, out, CASE)
    monkeypatch.setattr(Model, "advance", original)
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    assert read_checkpoint(latest_checkpoint(out)).step == 8
    assert main(["restart", str(out), "-q"]) == 0
    assert_same_run(reference, out)


@pytest.mark.parametrize("argv, expected", [
    (["restart", "{tmp}/none"], "fvpm restart: error: {tmp}/none: no such run folder"),
    (["restart", "{tmp}/empty"],
     "fvpm restart: error: {tmp}/empty: no checkpoint in {tmp}/empty/checkpoints (a run "
     "writes one at the end and every run.checkpoint_interval seconds)"),
    (["restart", "{tmp}/corrupt"],
     "fvpm restart: error: {tmp}/corrupt/checkpoints/checkpoint_0000004.h5: not a readable "
     "HDF5 checkpoint ("),
    (["restart", "{tmp}/empty", "--set", "numerics.cfl=0.1"],
     "fvpm restart: error: --set numerics.cfl=0.1: a restart continues the same run; only "
     "run.t_end, run.max_steps, run.checkpoint_interval can change"),
])
def test_restart_errors_are_one_line(tmp_path, capsys, monkeypatch, argv, expected):
    """Also on a first run, when the kernels are not compiled yet: the compile notice comes
    only after the inputs are known to be good."""
    monkeypatch.setattr("fvpm.cases.kernels_cached", lambda: False)
    (tmp_path / "empty").mkdir()
    (tmp_path / "corrupt" / "checkpoints").mkdir(parents=True)
    (tmp_path / "corrupt" / "checkpoints" / "checkpoint_0000004.h5").write_bytes(b"junk")
    assert main([a.format(tmp=tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith(expected.format(tmp=tmp_path)) and err.count("\n") == 1


# --------------------------------------------------------------------------- crash safety


def _sabotage(monkeypatch, at_call, change):
    original = Model.advance
    calls = {"n": 0}

    def advance(self, state, dt):
        new, ev = original(self, state, dt)
        calls["n"] += 1
        return change(new, ev) if calls["n"] == at_call else (new, ev)

    monkeypatch.setattr(Model, "advance", advance)


@pytest.mark.parametrize("change, message", [
    (lambda s, ev: (s.with_(mass=np.where(s.particle_ids == 17, -1.0, s.mass)), ev),
     "mass of particle 17 is not positive (-1 kg)"),
    (lambda s, ev: (s.with_(positions=np.where((s.particle_ids == 3)[:, None], np.inf,
                                               s.positions)), ev),
     "position of particle 3 is not finite ([inf, inf, inf] m)"),
    (lambda s, ev: (s, dataclasses.replace(ev, density=np.where(s.particle_ids == 5, -2.5,
                                                                ev.density))),
     "density of particle 5 is not positive (-2.5 kg/m³)"),
])
def test_unphysical_state_fails_naming_time_step_particle_quantity(tmp_path, monkeypatch, drop,
                                                                  change, message):
    _sabotage(monkeypatch, 9, change)
    with pytest.raises(SimulationFailure) as info:
        run_case(drop, tmp_path, CASE)
    text = str(info.value)
    assert text.startswith("t = ") and text.endswith(f", step 9: {message}")
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["status"] == "failed" and doc["error"]["message"] == text
    assert (tmp_path / "snapshots" / "particles_0000008.vtp").exists()   # last good state
    assert read_checkpoint(latest_checkpoint(tmp_path)).step == 6        # kept


def test_collapsing_time_step_fails(tmp_path, monkeypatch, drop):
    original = Model.time_step
    calls = {"n": 0}

    def time_step(self, state, ev):
        calls["n"] += 1
        dt = original(self, state, ev)
        return dt * 1e-4 if calls["n"] == 4 else dt

    monkeypatch.setattr(Model, "time_step", time_step)
    with pytest.raises(SimulationFailure, match=r"step 3: time step of particle \d+: the "
                                                r"stable step .* fell below 0.001 × its initial"):
        run_case(drop, tmp_path, CASE)


def test_blow_up_at_cfl_1_is_caught_with_a_warning_first(tmp_path, drop, monkeypatch):
    """free-drop at numerics.cfl = 1 goes unstable: the density warning comes first, then the
    run fails naming the particle (measured: step 18, a negative mass). The configuration
    refuses such a CFL number for AUSM+-up (constants.CFL_MAX), and the time step's
    pressure-diffusion limit alone would keep the run stable (it cuts the step to a CFL number
    of about 0.4), so both are lifted here to exercise the crash detection on a genuine
    blow-up."""
    import fvpm.config
    from fvpm.solver import Model
    monkeypatch.setitem(fvpm.config.CFL_MAX, "ausm+up", 1.0)
    monkeypatch.setattr(Model, "_diffusion_limit", lambda self, ev, cap: np.inf)
    with pytest.raises(SimulationFailure, match=r"step \d+: \w+ of particle \d+ is not"):
        run_case(drop, tmp_path, ["numerics.cfl=1.0", "run.t_end=5e-3"])
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["status"] == "failed"
    assert any(w.startswith("density variation") for w in doc["warnings"])


def test_cfl_above_the_measured_stability_limit_is_refused(drop):
    with pytest.raises(ConfigError, match=r"numerics\.cfl = 0\.7: must be <= 0\.5 with "
                                          r"numerics\.flux = 'ausm\+up'"):
        load_case_config(drop, ["numerics.cfl=0.7"])
    assert load_case_config(drop, ["numerics.cfl=0.9", "numerics.flux='rusanov'"]).numerics.cfl \
        == 0.9


def test_mach_warning(tmp_path, drop):
    out = run_case(drop, tmp_path, ["fluid.sound_speed=1e-3", "run.t_end=4e-4"])
    assert out["status"] == "completed"
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert len(doc["warnings"]) >= 1 and doc["warnings"][0].startswith("Mach number ")
    assert "fluid.sound_speed" in doc["warnings"][0]
    assert "Mach number" in (tmp_path / "run.log").read_text()


def test_snapshot_fields(tmp_path, drop):
    """Every field a user inspects, with its type; the surface-tension forces sum to zero
    (pairwise, eq 29: measured |Σ F| / Σ|F| ≈ 1e-17) and pull the surface inwards."""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    run_case(drop, tmp_path, ["run.t_end=1e-4", "fluid.surface_tension=0.072"])
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(tmp_path / "snapshots" / "particles_0000000.vtp"))
    reader.Update()
    poly = reader.GetOutput()
    pd = poly.GetPointData()
    fields = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i))
              for i in range(pd.GetNumberOfArrays())}
    assert set(fields) == {"id", "radius", "velocity", "density", "pressure", "volume", "mass",
                           "neighbour_count", "free_surface_area", "free_surface",
                           "wetted_area", "surface_tension_force"}
    assert fields["neighbour_count"].dtype.kind == "i" and fields["neighbour_count"].min() > 0
    assert fields["free_surface"].dtype == np.uint8
    np.testing.assert_array_equal(fields["free_surface"], fields["free_surface_area"] > 0)
    force = fields["surface_tension_force"]
    assert force.shape == (81, 3)
    assert np.abs(force.sum(axis=0)).max() < 1e-12 * np.abs(force).sum()
    pos = vtk_to_numpy(poly.GetPoints().GetData())
    surface = fields["free_surface"] == 1
    outward = pos[surface] - pos.mean(axis=0)
    assert np.einsum("ij,ij->i", force[surface], outward).sum() < 0.0


@pytest.mark.parametrize("case, extra, files", [
    ("dam-break", ["case.columns=2", "run.output_interval=2e-3"], ["surge_front.csv"]),
    ("drop-impact-hydrophobic", ["case.resolution=3", "case.picture_time=2e-4",
                                 "case.average_window=5e-4"], ["drop_shape.csv"]),
])
def test_cases_that_measure_every_step_restart_bit_identically(tmp_path, case, extra, files):
    """The per-step measurements (StepRecorder) go into every checkpoint: a run stopped at
    run.max_steps and restarted ends with the rows, results and CSV files of an uninterrupted
    run, the rows written after the checkpoint replaced."""
    overrides = ["run.t_end=1e-2", "run.checkpoint_interval=2e-3", *extra]
    ref = tmp_path / "ref"
    run_case(case, ref, overrides)
    out = tmp_path / "run"
    assert main(["run", case, "--out", str(out), "-q",
                 *cli_set(overrides + ["run.max_steps=25"])]) == 0
    with open(out / files[0], "a", encoding="utf-8") as fh:   # as a killed run leaves it
        fh.write("1e9,1e9\n")
    assert main(["restart", str(out), "-q", "--set", "run.max_steps=10000000"]) == 0
    for name in ["diagnostics.csv", *files]:
        assert (ref / name).read_bytes() == (out / name).read_bytes(), name
    sa, sb = (json.loads((p / "summary.json").read_text()) for p in (ref, out))
    assert sb["status"] == "completed" and sa["results"] == sb["results"]


def test_a_particle_behind_a_wall_fails_naming_it(tmp_path, monkeypatch):
    """A step that leaves a centre behind the floor (here: put there after step 5; the
    approach limit keeps it from happening in a run) fails with the time, the step, the
    particle and the wall, after a snapshot of the last good state; so does a step whose
    mid-step positions the geometry refuses (the ValueError of the geometry's check)."""
    def below(s, ev):
        pos = s.positions.copy()
        pos[s.particle_ids == 2, 2] = -1e-5
        return s.with_(positions=pos), ev

    _sabotage(monkeypatch, 5, below)
    with pytest.raises(SimulationFailure, match=r"^t = .* s, step 5: particle 2 crossed wall "
                                                r"0 \(its centre at \(x − p_w\)·n_w = -1e-05 m\)"):
        run_case("drop-impact-hydrophobic", tmp_path, ["case.resolution=3", "run.t_end=1e-3"])
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["status"] == "failed"
    assert (tmp_path / "snapshots" / "particles_0000004.vtp").exists()   # last good state

    monkeypatch.undo()
    from fvpm.domain import Domain
    original = Domain.check_inside

    def refuse(self, centres, labels=None):
        if refuse.calls == 3:
            raise ValueError("centres: particle 7 lies on or behind wall 0 ((x_i − p_w)·n_w = "
                             "-1e-06, must be > 0)")
        refuse.calls += 1
        return original(self, centres, labels)

    refuse.calls = 0
    monkeypatch.setattr(Domain, "check_inside", refuse)
    with pytest.raises(SimulationFailure, match=r"^t = .* s, step \d: centres: particle 7 lies "
                                                r"on or behind wall 0"):
        run_case("drop-impact-hydrophobic", tmp_path / "b", ["case.resolution=3",
                                                              "run.t_end=1e-3"])
