"""The configuration as TOML text (what checkpoints and `fvpm show` record) and back."""

import math
import tomllib

import pytest

from fvpm.cases import CASES, SCENES, load_case_config
from fvpm.config import ConfigError, config_to_toml, to_toml


@pytest.mark.parametrize("case", sorted([*CASES, *SCENES]))
def test_every_bundled_config_round_trips_through_toml(tmp_path, case):
    """config_to_toml (what checkpoints record) is a case file that `fvpm run` accepts and
    that resolves to the same configuration, floats bit for bit."""
    config = load_case_config(case, ["numerics.cfl=0.1234567890123456789",
                                      "run.checkpoint_interval=1e-3"])
    path = tmp_path / "case.toml"
    path.write_text(config_to_toml(config))
    again = load_case_config(str(path))
    assert again.as_dict() == config.as_dict()
    assert again.numerics.cfl == 0.1234567890123456789 and again.run.checkpoint_interval == 1e-3


def test_to_toml_values_and_escapes():
    tree = {"case": {"name": "x", "text": 'quote " backslash \\ tab \t newline \n del \x7f '
                                          "nul \x00 é 😀", "flag": True, "n": -3,
                     "list": [1, 2.5, "a"], "empty": [], "tiny": 5e-324, "big": 1e300,
                     "inf": math.inf, "ninf": -math.inf, "whole": 2.0},
            "odd key": {"a.b": 1, "sub": {"deep": False}}}
    back = tomllib.loads(to_toml(tree))
    assert back == tree
    assert math.isnan(tomllib.loads(to_toml({"t": {"v": math.nan}}))["t"]["v"])


def test_to_toml_rejects_what_toml_cannot_hold():
    with pytest.raises(TypeError, match="t.v"):
        to_toml({"t": {"v": object()}})


def test_checkpoint_interval_is_validated():
    assert load_case_config("free-drop").run.checkpoint_interval == 0.0
    with pytest.raises(ConfigError, match=r"run\.checkpoint_interval = -1\.0: must be >= 0"):
        load_case_config("free-drop", ["run.checkpoint_interval=-1"])


def test_surface_energies_are_named_and_a_boolean_says_the_names():
    """numerics.surface_tension_correction ("paper", "none") and numerics.wetting_correction
    ("none", "flat-face") name their values; anything else is refused with the key and the
    names, and the boolean of older case files with the names the key takes now."""
    for key, case, default, other, bad, names in (
            ("surface_tension_correction", "static-drop", "paper", "none", "projected",
             "'paper', 'none'"),
            ("wetting_correction", "sessile-drop", "none", "flat-face", "flat",
             "'none', 'flat-face'")):
        assert getattr(load_case_config(case).numerics, key) == default
        cfg = load_case_config(case, [f"numerics.{key}='{other}'"])
        assert getattr(cfg.numerics, key) == other
        with pytest.raises(ConfigError, match=rf"numerics\.{key} = '{bad}': must be one of "
                                              rf"{names}"):
            load_case_config(case, [f"numerics.{key}={bad}"])
    with pytest.raises(ConfigError, match=r"numerics\.surface_tension_correction = True: must "
                                          r"be a string, one of 'paper', 'none'"):
        load_case_config("static-drop", ["numerics.surface_tension_correction=true"])
