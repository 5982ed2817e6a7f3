"""The run configuration: one frozen, typed object, loaded once from TOML and validated.

A configuration has four tables:

    [case]      name = "taylor-green" and the case's own parameters (resolution, sizes, …)
    [fluid]     physical inputs (SI units)
    [numerics]  scheme choices and safety factors
    [run]       end time and output intervals

A bundled case supplies its defaults (``fvpm.cases``); a TOML file or ``--set key=value``
overrides them. Every value is checked once here, with a message naming the source (file or
``--set``), the key and the allowed range; physics code receives the frozen object and never
looks anything up globally. ``Config.as_dict()`` is what every output file records.
"""

import copy
import difflib
import math
import re
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path
from types import MappingProxyType

from fvpm.options import FLUXES, GEOMETRY_UPDATES, INTEGRATORS, LIMITERS

__all__ = ["Config", "FluidConfig", "NumericsConfig", "RunConfig", "ConfigError",
           "build_config", "parse_override", "to_toml"]


class ConfigError(ValueError):
    """A configuration value is missing, of the wrong type or out of range."""


@dataclass(frozen=True)
class FluidConfig:
    """Physical inputs. density ρ0 [kg/m³], sound_speed a [m/s] (numerical, eq 2),
    tait_exponent γ [-], viscosity μ [Pa s], gravity g [m/s²], surface_tension γ_LA [N/m]."""

    density: float = 1000.0
    sound_speed: float = 10.0
    tait_exponent: float = 7.0
    viscosity: float = 1.0e-3
    gravity: tuple = (0.0, 0.0, 0.0)
    surface_tension: float = 0.0


@dataclass(frozen=True)
class NumericsConfig:
    """Scheme choices. flux: interface flux; order: 1 (piecewise constant) or 2 (limited
    reconstruction); limiter of the reconstruction; integrator: explicit SSP Runge–Kutta;
    cfl: acoustic Courant number; viscous_factor, capillary_factor: safety factors of the
    viscous and capillary time-step limits (NOTES §8); ale: strength of the particle-shifting
    velocity added to the fluid velocity (0 = Lagrangian); mach_cutoff: M_inf of AUSM+-up;
    surface_tension_correction: apply eq 29's factor (1 − 1/η²), η = (r_i + r_j)/d_ref;
    geometry_update: when the exact geometry is recomputed (fvpm.options.GEOMETRY_UPDATES)."""

    flux: str = "ausm+up"
    order: int = 2
    limiter: str = "van-albada"
    integrator: str = "ssp-rk3"
    cfl: float = 0.3
    viscous_factor: float = 0.125
    capillary_factor: float = 1.0
    ale: float = 0.0
    mach_cutoff: float = 0.1
    surface_tension_correction: bool = True
    geometry_update: str = "mid-step"


@dataclass(frozen=True)
class RunConfig:
    """t_end [s]; output_interval [s] between diagnostics rows; snapshot_interval [s] between
    particle snapshots (0 = first and last only); checkpoint_interval [s] of simulated time
    between checkpoints (0 = only at the end); max_steps: hard stop."""

    t_end: float = 1.0
    output_interval: float = 0.01
    snapshot_interval: float = 0.1
    checkpoint_interval: float = 0.0
    max_steps: int = 10_000_000


@dataclass(frozen=True)
class Config:
    """The resolved configuration of one run (frozen)."""

    case: str
    case_params: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    fluid: FluidConfig = FluidConfig()
    numerics: NumericsConfig = NumericsConfig()
    run: RunConfig = RunConfig()
    source: str = "defaults"

    def as_dict(self) -> dict:
        """Plain nested dict (JSON/TOML-serialisable) of every resolved input."""
        return {
            "case": {"name": self.case, **{k: _plain(v) for k, v in self.case_params.items()}},
            "fluid": {k: _plain(v) for k, v in asdict(self.fluid).items()},
            "numerics": asdict(self.numerics),
            "run": asdict(self.run),
        }

    def as_toml(self) -> str:
        """The resolved configuration as TOML text that ``fvpm run`` accepts unchanged."""
        return to_toml(self.as_dict())

    def param(self, key: str):
        """A case parameter (validated by the case's defaults)."""
        return self.case_params[key]


def _plain(v):
    return list(v) if isinstance(v, tuple) else v


# allowed values: (type, check, description)
_POSITIVE = (lambda v: v > 0.0, "> 0")
_NONNEG = (lambda v: v >= 0.0, ">= 0")
def _one_of(names):
    """(check, description) of a value that must be one of ``names``."""
    return (lambda v: v in names, "one of " + ", ".join(repr(n) for n in names))


_RULES = {
    "fluid": {
        "density": (float, *_POSITIVE),
        "sound_speed": (float, *_POSITIVE),
        "tait_exponent": (float, lambda v: v >= 1.0, ">= 1"),
        "viscosity": (float, *_NONNEG),
        "gravity": ("vec3", lambda v: True, "three numbers"),
        "surface_tension": (float, *_NONNEG),
    },
    "numerics": {
        "flux": (str, *_one_of(tuple(FLUXES))),
        "order": (int, lambda v: v in (1, 2), "1 or 2"),
        "limiter": (str, *_one_of(tuple(LIMITERS))),
        "integrator": (str, *_one_of(INTEGRATORS)),
        "cfl": (float, lambda v: 0.0 < v <= 1.0, "in (0, 1]"),
        "viscous_factor": (float, lambda v: 0.0 < v <= 0.5, "in (0, 0.5]"),
        "capillary_factor": (float, lambda v: 0.0 < v <= 1.0, "in (0, 1]"),
        "ale": (float, lambda v: 0.0 <= v <= 1.0, "in [0, 1]"),
        "mach_cutoff": (float, lambda v: 0.0 < v <= 1.0, "in (0, 1]"),
        "surface_tension_correction": (bool, lambda v: True, "true or false"),
        "geometry_update": (str, *_one_of(GEOMETRY_UPDATES)),
    },
    "run": {
        "t_end": (float, *_POSITIVE),
        "output_interval": (float, *_POSITIVE),
        "snapshot_interval": (float, *_NONNEG),
        "checkpoint_interval": (float, *_NONNEG),
        "max_steps": (int, lambda v: v >= 1, ">= 1"),
    },
}


def _coerce(source, key, value, kind):
    where = f"{source}: {key} = {value!r}"
    if kind == "vec3":
        if (not isinstance(value, (list, tuple)) or len(value) != 3
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in value)):
            raise ConfigError(f"{where}: must be a list of three numbers")
        out = tuple(float(x) for x in value)
        if not all(math.isfinite(x) for x in out):
            raise ConfigError(f"{where}: must be finite")
        return out
    if kind == "intlist":
        if (not isinstance(value, (list, tuple)) or not value
                or not all(isinstance(x, int) and not isinstance(x, bool) for x in value)):
            raise ConfigError(f"{where}: must be a non-empty list of integers")
        return tuple(value)
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: must be a number")
        if not math.isfinite(value):
            raise ConfigError(f"{where}: must be finite")
        return float(value)
    if kind is int:
        if isinstance(value, bool) or not (isinstance(value, int)
                                           or (isinstance(value, float) and value.is_integer())):
            raise ConfigError(f"{where}: must be an integer")
        return int(value)
    if kind is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: must be a string")
        return value
    if kind is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: must be true or false")
        return value
    raise TypeError(kind)


def _did_you_mean(word: str, candidates, prefix: str = "") -> str:
    """' (did you mean 'x'?)' for the nearest candidate by difflib's ratio, or ''."""
    close = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return f" (did you mean {prefix + close[0]!r}?)" if close else ""


def _merge(base: dict, update: dict, source: str, sources: dict, prefix=""):
    for key, value in update.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            if key not in base or not isinstance(base[key], dict):
                tables = [k for k in base if isinstance(base[k], dict)]
                raise ConfigError(f"{source}: unknown table [{name}]"
                                  + _did_you_mean(key, tables, prefix)
                                  + f" (tables: {', '.join(sorted(tables))})")
            _merge(base[key], value, source, sources, prefix=f"{name}.")
        else:
            if key not in base or isinstance(base[key], dict):
                keys = [k for k in base if not isinstance(base[k], dict)]
                raise ConfigError(f"{source}: unknown key {name!r}"
                                  + _did_you_mean(key, keys, prefix)
                                  + f" (known: {', '.join(sorted(keys))})")
            base[key] = value
            sources[name] = source


def parse_override(text: str) -> dict:
    """``"numerics.order=1"`` → {"numerics": {"order": 1}}; the value is read as TOML."""
    if "=" not in text:
        raise ConfigError(f"--set {text!r}: expected key=value, e.g. numerics.order=1")
    key, raw = (s.strip() for s in text.split("=", 1))
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw   # a bare word: a string
    parts = key.split(".")
    if len(parts) != 2 or not all(parts):
        raise ConfigError(f"--set {text!r}: the key must be table.key, e.g. numerics.order")
    if parts == ["case", "name"]:
        raise ConfigError(f"--set {text!r}: the case is chosen by the positional argument "
                          "(fvpm run CASE), not by case.name")
    return {parts[0]: {parts[1]: value}}


def build_config(case: str, case_defaults: dict, case_rules: dict, base: dict | None = None,
                 file: str | Path | None = None, overrides: list[str] = ()) -> Config:
    """Resolve defaults ← case ``base`` settings ← TOML ``file`` ← ``overrides``; validate.

    case_defaults: the case's own parameters and defaults; case_rules: their (type, check,
    description) as in _RULES; base: the case's settings of the other tables (fluid, …).
    """
    tree = {
        "case": {"name": case, **copy.deepcopy(case_defaults)},
        "fluid": {k: _plain(v) for k, v in asdict(FluidConfig()).items()},
        "numerics": asdict(NumericsConfig()),
        "run": asdict(RunConfig()),
    }
    sources: dict = {}
    if base:
        _merge(tree, base, f"case {case!r}", sources)
    if file is not None:
        path = Path(file)
        try:
            with path.open("rb") as fh:
                data = tomllib.load(fh)
        except OSError as exc:
            raise ConfigError(f"{path}: cannot be read ({exc.strerror})") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise ConfigError(f"{path}: not valid TOML ({exc})") from None
        data.get("case", {}).pop("name", None)
        _merge(tree, data, str(path), sources)
    for text in overrides:
        _merge(tree, parse_override(text), f"--set {text}", sources)

    def check(table, rules):
        out = {}
        for key, (kind, ok, allowed) in rules.items():
            src = sources.get(f"{table}.{key}", "defaults")
            value = _coerce(src, f"{table}.{key}", tree[table][key], kind)
            if not ok(value):
                raise ConfigError(f"{src}: {table}.{key} = {value!r}: must be {allowed}")
            out[key] = value
        return out

    params = check("case", case_rules)
    return Config(
        case=case,
        case_params=MappingProxyType(params),
        fluid=FluidConfig(**check("fluid", _RULES["fluid"])),
        numerics=NumericsConfig(**check("numerics", _RULES["numerics"])),
        run=RunConfig(**check("run", _RULES["run"])),
        source=str(file) if file is not None else "defaults",
    )


# --------------------------------------------------------------------------- TOML output

_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")


def _toml_key(key: str) -> str:
    return key if _BARE_KEY.fullmatch(key) else _toml_string(key)


def _toml_string(text: str) -> str:
    """A TOML basic string: backslash, quote and the control characters (U+0000–U+001F,
    U+007F, which TOML forbids raw) escaped; everything else as is."""
    out = []
    for ch in text:
        if ch in _TOML_ESCAPES:
            out.append(_TOML_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


_TOML_ESCAPES = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\t": "\\t", "\r": "\\r",
                 "\b": "\\b", "\f": "\\f"}


def _toml_value(value, where: str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        text = repr(value)   # shortest round-trip form; TOML needs a '.' or an exponent
        return text if any(c in text for c in ".eE") else text + ".0"
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v, f"{where}[{i}]") for i, v in enumerate(value)) + "]"
    raise TypeError(f"{where}: cannot write {type(value).__name__} as TOML")


def to_toml(tree: dict) -> str:
    """TOML text of a nested dict of tables (str keys; values bool, int, float, str, lists of
    them, or sub-tables). ``tomllib.loads(to_toml(d)) == d`` for every such ``d`` (floats
    exactly: they are written with ``repr``). Why not a library: the standard library reads
    TOML but does not write it, and the configuration needs only this subset."""
    lines: list[str] = []

    def table(name: str, body: dict) -> None:
        plain = [(k, v) for k, v in body.items() if not isinstance(v, dict)]
        subs = [(k, v) for k, v in body.items() if isinstance(v, dict)]
        if name and (plain or not subs):
            if lines:
                lines.append("")
            lines.append(f"[{name}]")
        for k, v in plain:
            lines.append(f"{_toml_key(str(k))} = {_toml_value(v, f'{name}.{k}' if name else k)}")
        for k, v in subs:
            table(f"{name}.{_toml_key(str(k))}" if name else _toml_key(str(k)), v)

    table("", tree)
    return "\n".join(lines) + "\n"
