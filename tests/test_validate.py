"""`fvpm validate`: the checks read from the cases' own results, and the table it writes."""

import json

import numpy as np

from fvpm.cli import main
from fvpm.validate import checks_of, markdown_table


def test_checks_compare_with_the_targets():
    """A missed target shows as missed with its measured value (here a made-up static drop
    with a 2 % error at R/Δx = 8, where the target applies), a reported quantity has no
    verdict."""
    results = {"runs": [
        {"resolution": 4, "correction": True, "laplace_error": -0.009},
        {"resolution": 8, "correction": True, "laplace_error": np.float64(-0.02)},
        {"resolution": 8, "correction": False, "laplace_error": 0.18}]}
    checks = checks_of("static-drop", results, {})
    assert [c.met for c in checks] == [None, False]
    assert checks[1].met is False          # a plain bool, also from numpy values (counted)
    assert checks[1].measured == -0.02 and "R/Δx = 8" in checks[1].quantity
    table = markdown_table(checks)
    assert "| static-drop | Laplace error, R/Δx = 8 (finest) | -0.02 |" in table
    assert "**no**" in table


def test_validate_command_runs_a_case_and_writes_the_table(tmp_path, capsys):
    out = tmp_path / "val"
    assert main(["validate", "--quick", "--cases", "rotating-ball", "--out", str(out)]) == 0
    doc = json.loads((out / "validation.json").read_text())
    assert doc["quick"] is True and {c["case"] for c in doc["checks"]} == {"rotating-ball"}
    # the geometry identities and conservation hold in this case (measured 1e-14, 2e-15,
    # order 2.00 with the mid-step geometry): every target with a verdict is met
    assert all(c["met"] for c in doc["checks"] if c["met"] is not None)
    assert "| rotating-ball |" in (out / "validation.md").read_text()
    assert (out / "rotating-ball" / "summary.json").exists()
    assert "0 targets missed" in capsys.readouterr().out
    assert main(["validate", "--quick", "--cases", "rotating-ball", "--out", str(out)]) == 2
