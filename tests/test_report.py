"""`fvpm report DIR` and fvpm.output.report.write_report, on run folders written here with
RunOutput (no solver run needed)."""

import numpy as np
import pytest

from fvpm.cli import main
from fvpm.output import RunOutput
from fvpm.output.report import ReportError, write_report
from fvpm.output.run_output import DIAGNOSTICS_COLUMNS

PNG = b"\x89PNG\r\n\x1a\n"


ENERGIES = ("surface_energy", "elastic_energy", "potential_energy", "mechanical_energy")


def fake_run(folder, gamma=0.0, status="completed", rows=4, energies=True):
    """A run folder as a run leaves it: diagnostics rows, two snapshots, a summary
    (``energies=False``: the diagnostics of a run before the energy columns)."""
    inputs = {"case": {"name": "fake"}, "fluid": {"surface_tension": gamma,
                                                  "gravity": [0.0, 0.0, -9.81]},
              "run": {"t_end": 1e-3}}
    rng = np.random.default_rng(0)
    pos = rng.uniform(-1e-3, 1e-3, (50, 3))
    extra = ("volume_eq4",) + (ENERGIES if energies else ())
    with RunOutput(folder, "fake", inputs, extra_columns=extra) as out:
        for k in range(rows):
            t = 1e-3 * k / max(rows - 1, 1)
            row = {c: 1.0 for c in DIAGNOSTICS_COLUMNS}
            row.update(t=t, step=k, dt=1e-4 * (1 + k), momentum_x=0.0, momentum_y=0.0,
                       momentum_z=-9.81 * t, volume_eq4=1.0, kinetic_energy=0.5 * k)
            if energies:
                row.update(surface_energy=2.0 - 0.4 * k, elastic_energy=0.0,
                           potential_energy=0.1 * k, mechanical_energy=2.0 + 0.2 * k)
            out.diagnostics(row)
        for step, t in ((0, 0.0), (rows, 1e-3)):
            out.snapshot(step, t, pos, {"pressure": pos[:, 2] * 1e5, "radius": np.full(50, 3e-4),
                                        "mass": np.ones(50)})
        if status == "completed":
            out.summary({"particles": 50, "drift": 1e-16, "nested": {"a": 1.5},
                         "table": [{"n": 8, "err": 0.1}, {"n": 12, "err": 0.05}]},
                        {"drift_max": 1e-12, "nested": {"a": 1.0}, "paper_value": 83.0})
        else:
            raise RuntimeError("blew up at step 3")


def test_report_of_a_run(tmp_path, capsys):
    fake_run(tmp_path, gamma=0.072)
    assert main(["report", str(tmp_path)]) == 0
    assert str(tmp_path / "report" / "report.md") in capsys.readouterr().out
    for name in ("energy", "surface", "conservation", "volume", "dt", "particles"):
        assert (tmp_path / "report" / f"{name}.png").read_bytes()[:8] == PNG, name
    md = (tmp_path / "report" / "report.md").read_text()
    assert "Status **completed**" in md
    assert "| drift | 1e-16 | < 1e-12 |" in md
    assert "| nested.a | 1.5 | 1 |" in md
    assert "| n | err |" in md and "| 12 | 0.05 |" in md
    assert "paper_value = 83" in md
    assert "![particles](particles.png)" in md and "particles_0000004.vtp" in md
    assert '[case]\nname = "fake"' in md


def test_report_without_surface_tension_or_snapshots(tmp_path):
    fake_run(tmp_path, energies=False)
    (tmp_path / "particles.pvd").unlink()
    write_report(tmp_path)
    files = {p.name for p in (tmp_path / "report").iterdir()}
    assert "surface.png" not in files and "particles.png" not in files
    assert "energy.png" in files


def test_report_of_a_failed_run(tmp_path):
    with pytest.raises(RuntimeError):
        fake_run(tmp_path, status="failed")
    md = write_report(tmp_path).read_text()
    assert "Status **failed**" in md and "blew up at step 3" in md
    assert "No results" in md


def test_report_of_a_run_with_no_rows_yet(tmp_path):
    fake_run(tmp_path, rows=0)
    md = write_report(tmp_path).read_text()
    assert "Diagnostics over time" not in md


def test_report_of_a_folder_that_is_not_a_run(tmp_path, capsys):
    with pytest.raises(ReportError, match=r"summary\.json: not found"):
        write_report(tmp_path)
    assert main(["report", str(tmp_path / "nowhere")]) == 2
    assert "summary.json: not found" in capsys.readouterr().err
    (tmp_path / "summary.json").write_text("{broken")
    with pytest.raises(ReportError, match="not valid JSON"):
        write_report(tmp_path)
