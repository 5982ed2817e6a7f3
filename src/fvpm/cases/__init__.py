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

__all__ = ["CASES", "load_case_config", "run_case", "restart_case", "RESTART_KEYS"]

#: The inputs a restart may change (--set): the run continues with the same physics and
#: numerics, so everything else comes from the checkpoint.
RESTART_KEYS = ("run.t_end", "run.max_steps", "run.checkpoint_interval")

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


def restart_case(run_dir, overrides=()) -> dict:
    """Continue the run in ``run_dir`` from its latest checkpoint, in the same folder, with
    the configuration the checkpoint holds (``overrides`` may change only RESTART_KEYS).
    Returns the summary dict. ConfigError (one line) when there is no usable checkpoint."""
    import tempfile

    from fvpm.cases.common import resuming
    from fvpm.config import parse_override
    from fvpm.output.checkpoint import CheckpointError, latest_checkpoint, read_checkpoint

    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ConfigError(f"{run_dir}: no such run folder")
    for text in overrides:
        (table, body), = parse_override(text).items()
        key = f"{table}.{next(iter(body))}"
        if key not in RESTART_KEYS:
            raise ConfigError(f"--set {text}: a restart continues the same run; only "
                              f"{', '.join(RESTART_KEYS)} can change")
    path = latest_checkpoint(run_dir)
    if path is None:
        raise ConfigError(f"{run_dir}: no checkpoint in {run_dir / 'checkpoints'} (a run writes "
                          "one at the end and every run.checkpoint_interval seconds)")
    try:
        checkpoint = read_checkpoint(path)
    except CheckpointError as exc:
        raise ConfigError(str(exc)) from None
    with tempfile.TemporaryDirectory() as tmp:
        toml = Path(tmp) / f"{path.stem}.toml"
        toml.write_text(checkpoint.config_toml, encoding="utf-8")
        config = load_case_config(str(toml), overrides)
    with resuming(checkpoint):
        return CASES[config.case].run(config, run_dir)
