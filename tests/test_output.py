"""Tests of fvpm.output: VTK writers, RunOutput (CSV, snapshots, summary) and Progress.

The .vtp files are checked by parsing the XML with xml.etree and decoding the base64 payload
with numpy (independent of the writer's code); vtk / meshio readers are used when importable.
"""

import base64
import csv
import json
import logging
import math
import os
import signal
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from fvpm.output import Progress, RunOutput, write_pvd, write_vtp
from fvpm.output import vtk as vtk_mod
from fvpm.run_control import RunInterrupted

HEADER = ("t,step,dt,mass,momentum_x,momentum_y,momentum_z,kinetic_energy,volume,"
          "free_surface_area,max_speed,p_min,p_max")
DTYPES = {"Float64": "<f8", "Int64": "<i8", "UInt64": "<u8", "UInt8": "u1"}


# --------------------------------------------------------------------------- helpers


def decode(el):
    """Values of a DataArray element (binary: one base64 stream, UInt64 byte count header)."""
    dtype = np.dtype(DTYPES[el.get("type")])
    if el.get("format") == "ascii":
        data = np.array([float(x) for x in (el.text or "").split()]).astype(dtype)
    else:
        assert el.get("format") == "binary"
        raw = base64.b64decode(el.text.strip(), validate=True)
        nbytes = int(np.frombuffer(raw[:8], dtype="<u8")[0])
        assert len(raw) == 8 + nbytes
        data = np.frombuffer(raw[8:], dtype=dtype)
    ncomp = int(el.get("NumberOfComponents", "1"))
    return data.reshape(-1, ncomp) if ncomp > 1 else data


def read_vtp(path):
    root = ET.parse(path).getroot()
    assert root.get("type") == "PolyData"
    assert root.get("byte_order") == "LittleEndian"
    assert root.get("header_type") == "UInt64"
    poly = root.find("PolyData")
    piece = poly.find("Piece")
    out = {
        "n": int(piece.get("NumberOfPoints")),
        "nverts": int(piece.get("NumberOfVerts")),
        "points": decode(piece.find("Points/DataArray")),
        "point_data": {el.get("Name"): decode(el) for el in piece.findall("PointData/DataArray")},
        "field_data": {el.get("Name"): decode(el) for el in poly.findall("FieldData/DataArray")},
        "verts": {el.get("Name"): decode(el) for el in piece.findall("Verts/DataArray")},
    }
    return out


def sample(n=7, seed=1):
    rng = np.random.default_rng(seed)
    pos = rng.normal(size=(n, 3))
    pd = {"pressure": rng.normal(size=n), "velocity": rng.normal(size=(n, 3)),
          "id": np.arange(n), "cell": rng.integers(-5, 5, size=(n, 3), dtype=np.int32),
          "free_surface": rng.random(n) < 0.5, "count": np.arange(n, dtype=np.uint16)}
    pd["pressure"][2] = np.nan
    pd["velocity"][3, 1] = np.inf
    return pos, pd


def diag_row(**over):
    row = {c: 0.0 for c in HEADER.split(",")}
    row["step"] = 0
    row.update(over)
    return row


def leftovers(folder):
    return [p for p in folder.rglob("*") if p.name.endswith(".tmp")]


# --------------------------------------------------------------------------- vtk


@pytest.mark.parametrize("binary", [True, False])
def test_vtp_round_trip_exact(tmp_path, binary):
    pos, pd = sample()
    path = write_vtp(tmp_path / "a.vtp", pos, pd, {"energy": 1.0 / 3.0}, time=0.1 + 0.2,
                     binary=binary)
    got = read_vtp(path)
    assert got["n"] == got["nverts"] == 7
    np.testing.assert_array_equal(got["points"], pos)
    np.testing.assert_array_equal(got["point_data"]["pressure"], pd["pressure"])
    np.testing.assert_array_equal(got["point_data"]["velocity"], pd["velocity"])
    assert got["point_data"]["id"].dtype == np.int64
    np.testing.assert_array_equal(got["point_data"]["id"], np.arange(7))
    assert got["point_data"]["cell"].dtype == np.int64 and got["point_data"]["cell"].shape == (7, 3)
    np.testing.assert_array_equal(got["point_data"]["cell"], pd["cell"])
    assert got["point_data"]["free_surface"].dtype == np.uint8
    np.testing.assert_array_equal(got["point_data"]["free_surface"], pd["free_surface"])
    assert got["point_data"]["count"].dtype == np.uint64
    np.testing.assert_array_equal(got["point_data"]["count"], pd["count"])
    assert got["field_data"]["TimeValue"].tolist() == [0.1 + 0.2]
    assert got["field_data"]["energy"].tolist() == [1.0 / 3.0]
    np.testing.assert_array_equal(got["verts"]["connectivity"], np.arange(7))
    np.testing.assert_array_equal(got["verts"]["offsets"], np.arange(1, 8))
    root = ET.parse(path).getroot()
    vel = [e for e in root.iter("DataArray") if e.get("Name") == "velocity"][0]
    assert vel.get("NumberOfComponents") == "3" and vel.get("type") == "Float64"
    assert not leftovers(tmp_path)


def test_vtp_no_time_no_field_data_and_empty(tmp_path):
    got = read_vtp(write_vtp(tmp_path / "e.vtp", np.zeros((0, 3)), {"p": np.zeros(0)}))
    assert got["n"] == 0 and got["points"].shape == (0, 3) and got["field_data"] == {}
    assert got["point_data"]["p"].shape == (0,)


@pytest.mark.parametrize("bad", [
    dict(positions=np.zeros((4, 2))),
    dict(point_data={"p": np.zeros(3)}),
    dict(point_data={"v": np.zeros((4, 2))}),
    dict(point_data={"c": np.zeros(4, dtype=complex)}),
    dict(point_data={"": np.zeros(4)}),
    dict(field_data={"TimeValue": 1.0}, time=2.0),
    dict(field_data={"f": [1.0, 2.0]}),
])
def test_vtp_rejects_bad_input_without_writing(tmp_path, bad):
    args = dict(positions=np.zeros((4, 3)), point_data={})
    args.update(bad)
    with pytest.raises(ValueError):
        write_vtp(tmp_path / "bad.vtp", **args)
    assert list(tmp_path.iterdir()) == []


def test_pvd_listing(tmp_path):
    path = write_pvd(tmp_path / "s.pvd", [(0.0, "snap/a.vtp"), (2.5e-3, "snap/b.vtp")])
    root = ET.parse(path).getroot()
    assert root.get("type") == "Collection"
    ds = root.findall("Collection/DataSet")
    assert [(float(d.get("timestep")), d.get("file")) for d in ds] == [
        (0.0, "snap/a.vtp"), (2.5e-3, "snap/b.vtp")]
    with pytest.raises(ValueError):
        write_pvd(tmp_path / "n.pvd", [(math.nan, "a.vtp")])


def test_atomic_write_failure_keeps_old_file_and_no_temp(tmp_path, monkeypatch):
    pos, pd = sample()
    path = write_vtp(tmp_path / "a.vtp", pos, pd)
    before = path.read_bytes()

    def boom(src, dst):
        raise OSError("disk full (simulated)")

    monkeypatch.setattr(vtk_mod.os, "replace", boom)
    with pytest.raises(OSError, match="simulated"):
        write_vtp(path, pos * 2, pd)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["a.vtp"]


def test_atomic_write_respects_umask(tmp_path):
    path = vtk_mod.atomic_write(tmp_path / "x.txt", "hello")
    old = os.umask(0o022)
    os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o666 & ~old
    assert path.read_text() == "hello"


@pytest.mark.parametrize("binary", [True, False])
def test_vtp_with_vtk_reader(tmp_path, binary):
    """VTK's own XML reader (what ParaView uses), when the vtk package is importable.

    (meshio is not used: it reads VTK XML UnstructuredGrid .vtu, not PolyData .vtp.)"""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    pos, pd = sample()
    if not binary:  # VTK's ASCII parser does not accept nan/inf tokens
        pd = {k: np.nan_to_num(v, nan=0.0, posinf=1.0) if v.dtype.kind == "f" else v
              for k, v in pd.items()}
    path = write_vtp(tmp_path / "a.vtp", pos, pd, time=1.5, binary=binary)
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    poly = reader.GetOutput()
    assert poly.GetNumberOfPoints() == 7 and poly.GetNumberOfVerts() == 7
    np.testing.assert_array_equal(vtk_to_numpy(poly.GetPoints().GetData()), pos)
    kinds = {"pressure": "f", "velocity": "f", "id": "i", "cell": "i", "free_surface": "u",
             "count": "u"}
    for name in pd:
        got = vtk_to_numpy(poly.GetPointData().GetArray(name))
        assert got.dtype.kind == kinds[name], name
        np.testing.assert_array_equal(got, pd[name])
    assert vtk_to_numpy(poly.GetFieldData().GetArray("TimeValue")).tolist() == [1.5]


def test_pvd_series_with_vtk_reader(tmp_path):
    """A RunOutput's particles.pvd lists its snapshots with their times (parsed as XML: the
    vtk wheel has no vtkPVDReader), and each listed file opens in vtkXMLPolyDataReader."""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    pos, pd = sample()
    with RunOutput(tmp_path, "case", {}) as out:
        for step, t in ((0, 0.0), (10, 2.5e-3), (20, 5e-3)):
            out.snapshot(step, t, pos + t, pd)
        out.summary({})
    entries = ET.parse(tmp_path / "particles.pvd").getroot().findall("Collection/DataSet")
    assert [float(e.get("timestep")) for e in entries] == [0.0, 2.5e-3, 5e-3]
    for e in entries:
        reader = vtk.vtkXMLPolyDataReader()
        reader.SetFileName(str(tmp_path / e.get("file")))
        reader.Update()
        poly = reader.GetOutput()
        t = float(e.get("timestep"))
        np.testing.assert_array_equal(vtk_to_numpy(poly.GetPoints().GetData()), pos + t)
        assert vtk_to_numpy(poly.GetFieldData().GetArray("TimeValue")).tolist() == [t]


# --------------------------------------------------------------------------- diagnostics


def test_diagnostics_header_exact_and_rows_flushed(tmp_path):
    with RunOutput(tmp_path / "a" / "b", "case", {"n": 1}, extra_columns=("cfl", "note")) as out:
        path = tmp_path / "a" / "b" / "diagnostics.csv"
        assert path.read_text() == HEADER + ",cfl,note\n"
        out.diagnostics(diag_row(t=0.1, step=np.int64(12), dt=np.float64(1e-6),
                                 mass=np.float32(0.1), p_min=math.nan, cfl=2.0 / 3.0,
                                 note="a,b"))
        # read while the RunOutput is still open: the row must be on disk already
        rows = list(csv.reader(path.open()))
        assert len(rows) == 2
        rec = dict(zip(rows[0], rows[1]))
        assert rec["t"] == "0.1" and rec["step"] == "12" and rec["dt"] == "1e-06"
        assert float(rec["mass"]) == float(np.float32(0.1))
        assert math.isnan(float(rec["p_min"]))
        assert float(rec["cfl"]) == 2.0 / 3.0 and rec["note"] == "a,b"
        out.diagnostics(diag_row(step=13, cfl=0.5, note=""))
        assert len(path.read_text().splitlines()) == 3
        out.summary({})


def test_diagnostics_missing_and_unknown_keys(tmp_path):
    with RunOutput(tmp_path, "case", {}) as out:
        row = diag_row()
        del row["kinetic_energy"]
        with pytest.raises(ValueError, match="kinetic_energy"):
            out.diagnostics(row)
        with pytest.raises(ValueError, match="bogus"):
            out.diagnostics(diag_row(bogus=1.0))
        with pytest.raises(TypeError):
            out.diagnostics(diag_row(mass=[1.0, 2.0]))
        out.summary({})
    assert (tmp_path / "diagnostics.csv").read_text() == HEADER + "\n"
    with pytest.raises(RuntimeError):
        out.diagnostics(diag_row())


def test_bad_extra_columns(tmp_path):
    for bad in (("mass",), ("a", "a"), ("a,b",), ("",)):
        with pytest.raises(ValueError):
            RunOutput(tmp_path, "case", {}, extra_columns=bad)


# --------------------------------------------------------------------------- summary


def test_summary_content_nan_and_numpy(tmp_path):
    inputs = {"dx": np.float64(0.01), "n": np.int32(3), "box": np.array([1.0, 2.0]),
              "nested": {"flag": np.bool_(True), "path": tmp_path}}
    with RunOutput(tmp_path, "dam_break", inputs) as out:
        assert json.loads((tmp_path / "summary.json").read_text())["status"] == "running"
        out.summary({"err": np.float32(0.5), "nan": math.nan, "inf": np.inf,
                     "arr": np.array([1.0, np.nan, -np.inf]), "tup": (1, 2), "n": np.int64(4)},
                    references={"paper": "Doe 2020"})
    text = (tmp_path / "summary.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    doc = json.loads(text)
    assert list(doc) == ["case", "status", "inputs", "results", "references", "warnings",
                         "fvpm_version", "started", "finished", "wall_time_s"]
    assert doc["warnings"] == []
    assert doc["case"] == "dam_break" and doc["status"] == "completed"
    assert doc["inputs"] == {"dx": 0.01, "n": 3, "box": [1.0, 2.0],
                             "nested": {"flag": True, "path": str(tmp_path)}}
    assert doc["results"] == {"err": 0.5, "nan": None, "inf": None, "arr": [1.0, None, None],
                              "tup": [1, 2], "n": 4}
    assert doc["references"] == {"paper": "Doe 2020"}
    assert isinstance(doc["fvpm_version"], str) and doc["fvpm_version"]
    assert doc["started"] <= doc["finished"]
    assert isinstance(doc["wall_time_s"], float) and doc["wall_time_s"] >= 0
    assert not leftovers(tmp_path)


def test_summary_rejects_non_json(tmp_path):
    with RunOutput(tmp_path, "case", {}) as out:
        with pytest.raises(TypeError, match="obj"):
            out.summary({"obj": object()})
        out.summary({"ok": 1})
    assert json.loads((tmp_path / "summary.json").read_text())["results"] == {"ok": 1}


def test_failure_writes_failed_and_reraises(tmp_path):
    with pytest.raises(ZeroDivisionError):
        with RunOutput(tmp_path, "case", {"a": 1}) as out:
            out.diagnostics(diag_row())
            1 / 0
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["status"] == "failed" and doc["inputs"] == {"a": 1}
    assert doc["error"]["type"] == "ZeroDivisionError"
    assert "division by zero" in doc["error"]["message"]
    assert "ZeroDivisionError" in doc["error"]["traceback"]
    assert len((tmp_path / "diagnostics.csv").read_text().splitlines()) == 2


def test_failure_after_summary_keeps_results(tmp_path):
    with pytest.raises(RuntimeError, match="late"):
        with RunOutput(tmp_path, "case", {}) as out:
            out.summary({"x": 1.0})
            raise RuntimeError("late")
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["status"] == "failed" and doc["results"] == {"x": 1.0}


def test_incomplete_without_summary(tmp_path, caplog):
    with caplog.at_level(logging.WARNING):
        with RunOutput(tmp_path, "case", {}):
            pass
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == "incomplete"
    assert "incomplete" in caplog.text


def test_existing_run_is_overwritten_with_warning(tmp_path, caplog):
    pos, pd = sample()
    with RunOutput(tmp_path, "old", {}) as out:
        out.diagnostics(diag_row())
        out.snapshot(5, 0.5, pos, pd)
        out.summary({})
    (tmp_path / "keep.txt").write_text("mine")
    with caplog.at_level(logging.WARNING):
        with RunOutput(tmp_path, "new", {}) as out:
            assert "previous run" in caplog.text
            assert not (tmp_path / "snapshots" / "particles_0000005.vtp").exists()
            out.summary({})
    assert (tmp_path / "diagnostics.csv").read_text() == HEADER + "\n"
    assert json.loads((tmp_path / "summary.json").read_text())["case"] == "new"
    assert (tmp_path / "keep.txt").read_text() == "mine"


def test_fresh_dir_logs_no_warning(tmp_path, caplog):
    with caplog.at_level(logging.WARNING):
        with RunOutput(tmp_path / "new", "c", {}) as out:
            out.summary({})
    assert not caplog.records


# --------------------------------------------------------------------------- snapshots


def test_snapshots_and_pvd(tmp_path):
    pos, pd = sample()
    with RunOutput(tmp_path, "case", {}) as out:
        p0 = out.snapshot(0, 0.0, pos, pd)
        p1 = out.snapshot(1200, 1.25e-3, pos + 1, pd)
        assert p0 == tmp_path / "snapshots" / "particles_0000000.vtp"
        assert p1.name == "particles_0001200.vtp"
        out.summary({})
    root = ET.parse(tmp_path / "particles.pvd").getroot()
    ds = [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]
    assert ds == [(0.0, "snapshots/particles_0000000.vtp"),
                  (1.25e-3, "snapshots/particles_0001200.vtp")]
    got = read_vtp(p1)
    np.testing.assert_array_equal(got["points"], pos + 1)
    assert got["field_data"]["TimeValue"].tolist() == [1.25e-3]
    assert not leftovers(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "diagnostics.csv", "particles.pvd", "run.log", "snapshots", "summary.json"]


# --------------------------------------------------------------------------- progress


class FakeClock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_progress_rate_limited_and_format(caplog):
    clock = FakeClock()
    log = logging.getLogger("test_progress")
    prog = Progress(5e-3, every_s=2.0, logger=log, clock=clock)
    with caplog.at_level(logging.INFO, logger="test_progress"):
        assert not prog.update(0.0, 0, 1e-6)
        clock.now += 1.0
        assert not prog.update(1e-3, 600, 1e-6)
        clock.now += 1.5
        assert prog.update(1.234e-3, 1200, 1e-6, extra="p_max 3.0")
        clock.now += 0.5
        assert not prog.update(1.3e-3, 1300, 1e-6)
        clock.now += 10.0
        prog.finish()
    lines = [r.getMessage() for r in caplog.records]
    assert len(lines) == 2
    assert lines[0] == ("t = 1.234e-03 / 5.000e-03 s (24.7 %), step 1200, dt 1.0e-06 s, "
                        "480.0 steps/s, ETA 8 s, p_max 3.0")
    assert lines[1].startswith("finished: t = 1.300e-03 s, step 1300, 1300 steps in 13.0 s")
    assert all(r.levelno == logging.INFO for r in caplog.records)


def test_progress_particle_steps_per_second(caplog):
    clock = FakeClock()
    log = logging.getLogger("test_progress")
    prog = Progress(1.0, every_s=1.0, logger=log, clock=clock, particles=250)
    with caplog.at_level(logging.INFO, logger="test_progress"):
        prog.update(0.0, 0, 1e-3)
        clock.now += 4.0
        prog.update(0.5, 40, 1e-3)
    (line,) = [r.getMessage() for r in caplog.records]
    assert line == ("t = 5.000e-01 / 1.000e+00 s (50.0 %), step 40, dt 1.0e-03 s, "
                    "10.0 steps/s, 2.50e+03 particle-steps/s, ETA 4 s")
    assert "\r" not in line and "\n" not in line
    with pytest.raises(ValueError):
        Progress(1.0, particles=-1)


def test_progress_validation():
    with pytest.raises(ValueError):
        Progress(0.0)
    with pytest.raises(ValueError):
        Progress(math.inf)
    Progress(1.0).finish()  # no update: no crash


def test_ascii_non_finite_warns(tmp_path, caplog):
    with caplog.at_level(logging.WARNING, logger="fvpm.output.vtk"):
        write_vtp(tmp_path / "a.vtp", np.zeros((2, 3)), {"p": [1.0, math.nan]}, binary=False)
    assert "'p'" in caplog.text and "binary=True" in caplog.text


# --------------------------------------------------------------------------- statuses, log file


def test_run_log_has_the_records_and_handler_is_removed(tmp_path):
    package = logging.getLogger("fvpm")
    before = list(package.handlers), package.level
    with RunOutput(tmp_path, "case", {}) as out:
        logging.getLogger("fvpm.solver.driver").info("progress line %d", 7)
        out.warn("Mach number 0.5 above 0.3")
        out.warn("Mach number 0.5 above 0.3")
        out.summary({})
    logging.getLogger("fvpm.solver.driver").info("after the run")
    text = (tmp_path / "run.log").read_text()
    assert "INFO fvpm.solver.driver: progress line 7" in text
    assert "WARNING fvpm.output.run_output: Mach number 0.5 above 0.3" in text
    assert "after the run" not in text
    assert (list(package.handlers), package.level) == before
    assert json.loads((tmp_path / "summary.json").read_text())["warnings"] == [
        "Mach number 0.5 above 0.3"]


def test_stopped_status_and_message(tmp_path):
    with RunOutput(tmp_path, "case", {}) as out:
        out.summary({"x": 1}, status="stopped", message="run.max_steps = 3 reached")
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["status"] == "stopped" and doc["message"] == "run.max_steps = 3 reached"


@pytest.mark.parametrize("make", [
    lambda: KeyboardInterrupt(),
    lambda: RunInterrupted("SIGTERM", 1e-3, 12),
])
def test_interrupt_is_recorded_as_interrupted_without_traceback(tmp_path, make):
    with pytest.raises(BaseException):
        with RunOutput(tmp_path, "case", {}):
            raise make()
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["status"] == "interrupted" and "error" not in doc
    assert doc["message"] in ("interrupted (KeyboardInterrupt)",
                              "SIGTERM received: stopped after step 12, t = 1.000000e-03 s")


def test_numba_systemerror_over_keyboardinterrupt_counts_as_interrupt(tmp_path):
    """What a Ctrl-C inside a numba kernel's return path raises: a SystemError whose context
    is the KeyboardInterrupt."""
    with pytest.raises(SystemError):
        with RunOutput(tmp_path, "case", {}):
            try:
                raise KeyboardInterrupt
            except KeyboardInterrupt:
                raise SystemError("CPUDispatcher(...) returned a result with an exception set")
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == "interrupted"


def test_failure_traceback_goes_to_run_log(tmp_path):
    with pytest.raises(ZeroDivisionError):
        with RunOutput(tmp_path, "case", {}):
            1 / 0
    text = (tmp_path / "run.log").read_text()
    assert "run 'case' failed: ZeroDivisionError: division by zero" in text
    assert "Traceback (most recent call last)" in text


def test_stop_request_flags_first_signal_and_second_ctrl_c_raises():
    from fvpm.run_control import StopRequest, stop_requested

    before = signal.getsignal(signal.SIGINT)
    with StopRequest() as stop:
        os.kill(os.getpid(), signal.SIGTERM)
        assert stop.requested == "SIGTERM" and stop_requested() == "SIGTERM"
        with pytest.raises(KeyboardInterrupt):
            os.kill(os.getpid(), signal.SIGINT)
    assert stop_requested() is None and signal.getsignal(signal.SIGINT) is before
