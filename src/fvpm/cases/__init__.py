"""Bundled cases. A case is a module with PARAMS (its own parameters: default, type, check,
allowed), BASE (its settings of [fluid], [numerics], [run]) and run(config, out_dir) → summary
dict; the CLI and the tests call the same function (PyClaw style)."""

from pathlib import Path

from fvpm.cases import (
    cube_drop,
    free_drop,
    oscillating_drop,
    rotating_ball,
    static_drop,
    taylor_green,
)
from fvpm.config import Config, ConfigError, _did_you_mean, build_config

__all__ = ["CASES", "load_case_config", "run_case"]

CASES = {m.NAME: m for m in (rotating_ball, taylor_green, free_drop, static_drop,
                                oscillating_drop, cube_drop, cube_drop.coarse)}


def load_case_config(case_or_file: str, overrides=()) -> Config:
    """Config of a bundled case name, or of a TOML file whose [case] table names one."""
    path = Path(case_or_file)
    if case_or_file in CASES:
        name, file = case_or_file, None
    elif path.suffix == ".toml" or path.exists():
        import tomllib
        try:
            with path.open("rb") as fh:
                name = tomllib.load(fh).get("case", {}).get("name")
        except OSError as exc:
            raise ConfigError(f"{path}: cannot be read ({exc.strerror})") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise ConfigError(f"{path}: not valid TOML ({exc})") from None
        if name not in CASES:
            raise ConfigError(f"{path}: case.name = {name!r}: must be one of {sorted(CASES)}"
                              + _did_you_mean(str(name), CASES))
        file = path
    else:
        raise ConfigError(f"case {case_or_file!r}: not a bundled case ({', '.join(sorted(CASES))}) "
                          "nor a TOML file" + _did_you_mean(case_or_file, CASES))
    mod = CASES[name]
    defaults = {k: v[0] for k, v in mod.PARAMS.items()}
    rules = {k: v[1:] for k, v in mod.PARAMS.items()}
    return build_config(name, defaults, rules, base=mod.BASE, file=file, overrides=overrides)


def run_case(case_or_file: str, out_dir, overrides=()) -> dict:
    """Run a case; returns its summary dict (also written to out_dir/summary.json)."""
    config = load_case_config(case_or_file, overrides)
    return CASES[config.case].run(config, Path(out_dir))
