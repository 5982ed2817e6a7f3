"""The run configuration: one frozen, typed object, loaded once from TOML and validated.

A configuration has four tables:

    [case]      name = "taylor-green" and the case's own parameters (resolution, sizes, …)
    [fluid]     physical inputs (SI units)
    [numerics]  scheme choices and safety factors
    [run]       end time and output intervals

and, for a scene (a problem set up in TOML, fvpm.scene), the scene tables [domain],
[initial] and [[body]], validated there and carried as ``Config.scene``.

A bundled case supplies its defaults (``fvpm.cases``); a TOML file or ``--set key=value``
overrides them. Every value is checked once here, with a message naming the source (file or
``--set``), the key and the allowed range; physics code receives the frozen object and never
looks anything up globally. ``Config.as_dict()`` is what every output file records, and
``config_to_toml`` writes it as a file that reads back to the same configuration. The Rule
table below also carries each key's unit and meaning: the reference page
(docs/case-file-reference.md) is generated from it.
"""

import copy
import difflib
import json
import math
import re
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Callable, NamedTuple

from fvpm.constants import CFL_MAX, SUBSTEPS_MAX
from fvpm.options import (
    FLUXES,
    GEOMETRY_UPDATES,
    INTEGRATORS,
    LIMITERS,
    PRESSURE_CONSISTENCY,
    SURFACE_ENERGIES,
    UNLIMITED,
    WETTING_ENERGIES,
)

__all__ = ["Config", "FluidConfig", "NumericsConfig", "RunConfig", "ConfigError", "Rule",
           "build_config", "parse_override", "config_to_toml", "to_toml"]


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
    reconstruction); limiter of the reconstruction; kappa: κ of the unlimited
    reconstruction (limiter "none"; fvpm.solver.rhs); integrator: explicit SSP Runge–Kutta;
    cfl: acoustic Courant number; viscous_factor, capillary_factor, diffusion_factor: safety
    factors of the viscous, capillary and pressure-diffusion time-step limits
    (docs/method.md §8); ale: strength of the particle-shifting
    velocity added to the fluid velocity (0 = Lagrangian); mach_cutoff, pressure_diffusion,
    velocity_diffusion: M_inf, K_p and K_u of AUSM+-up (Liou 2006 eq 71, 73, 75);
    surface_tension_correction: the liquid–air surface energy (fvpm.options.SURFACE_ENERGIES);
    wetting_correction: the wetting energy of the walls (fvpm.options.WETTING_ENERGIES);
    geometry_update: when the exact geometry is recomputed (fvpm.options.GEOMETRY_UPDATES);
    substeps: Runge–Kutta steps taken on one mid-step geometry (an acoustic sub-cycle; the
    time step of the run is substeps times the stable step of each);
    consistent_pressure: where the conservative correction makes the pressure force exact for
    linear pressure fields (fvpm.options.PRESSURE_CONSISTENCY, fvpm.solver.consistency)."""

    flux: str = "ausm+up"
    order: int = 2
    limiter: str = "van-albada"
    kappa: float = 0.0
    integrator: str = "ssp-rk3"
    cfl: float = 0.3
    viscous_factor: float = 0.125
    capillary_factor: float = 1.0
    diffusion_factor: float = 0.9
    ale: float = 0.0
    mach_cutoff: float = 0.1
    pressure_diffusion: float = 0.25
    velocity_diffusion: float = 0.75
    surface_tension_correction: str = "paper"
    wetting_correction: str = "none"
    geometry_update: str = "mid-step"
    substeps: int = 1
    consistent_pressure: str = "walls"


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
    #: the scene tables ([domain], [initial], [[body]]) of a scene file (fvpm.scene.Scene),
    #: None for a case set up in Python
    scene: object = None

    def as_dict(self) -> dict:
        """Plain nested dict (JSON/TOML-serialisable) of every resolved input."""
        out = {
            "case": {"name": self.case, **{k: _plain(v) for k, v in self.case_params.items()}},
            "fluid": {k: _plain(v) for k, v in asdict(self.fluid).items()},
            "numerics": asdict(self.numerics),
            "run": asdict(self.run),
        }
        if self.scene is not None:
            out.update(self.scene.as_dict())
        return out

    def param(self, key: str):
        """A case parameter (validated by the case's defaults)."""
        return self.case_params[key]


def _plain(v):
    return list(v) if isinstance(v, tuple) else v


class Rule(NamedTuple):
    """How one key is checked and documented. The validation reads kind, check and allowed;
    the reference page (fvpm.reference, docs/case-file-reference.md) is generated from the
    same entries, so the documented range is the enforced one."""

    kind: object          # float, int, str, bool, "vec3" or "intlist"
    check: Callable       # value -> bool, after coercion to kind
    allowed: str          # the allowed range, as the error message and the reference say it
    unit: str = "-"       # SI unit, "-" if dimensionless
    doc: str = ""         # meaning, one sentence


_POSITIVE = (lambda v: v > 0.0, "> 0")
_NONNEG = (lambda v: v >= 0.0, ">= 0")
def _one_of(names):
    """(check, description) of a value that must be one of ``names``."""
    return (lambda v: v in names, "one of " + ", ".join(repr(n) for n in names))


_RULES = {
    "fluid": {
        "density": Rule(float, *_POSITIVE, "kg/m³",
                        "reference density ρ0 of the Tait equation of state (eq 2); the fluid "
                        "starts at it unless the initial pressure is hydrostatic"),
        "sound_speed": Rule(float, *_POSITIVE, "m/s",
                            "numerical speed of sound a at ρ0 (eq 2); about ten times the "
                            "largest flow speed keeps density variations near 1 %"),
        "tait_exponent": Rule(float, lambda v: v >= 1.0, ">= 1", "-",
                              "exponent of the Tait equation of state (7 for water)"),
        "viscosity": Rule(float, *_NONNEG, "Pa s", "dynamic viscosity μ"),
        "gravity": Rule("vec3", lambda v: True, "three numbers", "m/s²",
                        "gravitational acceleration g, a vector"),
        "surface_tension": Rule(float, *_NONNEG, "N/m",
                                "surface tension γ of the free surface (0: none)"),
    },
    "numerics": {
        "flux": Rule(str, *_one_of(tuple(FLUXES)), "-",
                     "interface flux: AUSM+-up (Liou 2006) or Rusanov"),
        "order": Rule(int, lambda v: v in (1, 2), "1 or 2", "-",
                      "1: piecewise-constant interface states; 2: limited linear reconstruction"),
        "limiter": Rule(str, *_one_of(tuple(LIMITERS)), "-",
                        "slope limiter of the second-order reconstruction"),
        "kappa": Rule(float, lambda v: -1.0 <= v < 1.0,
                      "in [-1, 1), and 0 unless numerics.limiter = 'none'", "-",
                      "κ of van Leer's κ-scheme for the unlimited reconstruction: 0 extrapolates "
                      "with the gradient to the midpoint, 1/3 is third order on a uniform 1-D "
                      "grid, 1/2 QUICK (less dissipation on smooth flows)"),
        "integrator": Rule(str, *_one_of(INTEGRATORS), "-",
                           "explicit strong-stability-preserving Runge–Kutta scheme"),
        "cfl": Rule(float, lambda v: 0.0 < v <= 1.0,
                    f"in (0, 1], and <= {CFL_MAX['ausm+up']} with flux 'ausm+up'", "-",
                    "acoustic Courant number of the adaptive time step"),
        "viscous_factor": Rule(float, lambda v: 0.0 < v <= 0.5, "in (0, 0.5]", "-",
                               "safety factor of the viscous time-step limit"),
        "capillary_factor": Rule(float, lambda v: 0.0 < v <= 1.0, "in (0, 1]", "-",
                                 "safety factor of the capillary time-step limit"),
        "diffusion_factor": Rule(float, lambda v: 0.0 < v <= 1.0, "in (0, 1]", "-",
                                 "safety factor of the time-step limit of AUSM+-up's pressure "
                                 "diffusion, s/λ_max (1: the linear stability limit of that "
                                 "term alone, λ_max estimated from below)"),
        "ale": Rule(float, lambda v: 0.0 <= v <= 1.0, "in [0, 1]", "-",
                    "strength of the particle-shifting (ALE) velocity added to the fluid "
                    "velocity: ale · a times the pair-overlap repulsion (docs/method.md §8; "
                    "0: Lagrangian particles)"),
        "mach_cutoff": Rule(float, lambda v: 0.0 < v <= 1.0, "in (0, 1]", "-",
                            "cut-off Mach number M_inf of AUSM+-up"),
        "pressure_diffusion": Rule(float, lambda v: 0.0 <= v <= 1.0, "in [0, 1]", "-",
                                   "K_p of AUSM+-up (Liou 2006 eq 73): the pressure diffusion "
                                   "of its mass flux, which couples pressure and velocity at "
                                   "low Mach; the time step resolves it (Liou's value 0.25)"),
        "velocity_diffusion": Rule(float, lambda v: 0.0 <= v <= 1.0, "in [0, 1]", "-",
                                   "K_u of AUSM+-up (Liou 2006 eq 75): the velocity diffusion "
                                   "of its interface pressure (Liou's value 0.75)"),
        "surface_tension_correction": Rule(
            str, *_one_of(SURFACE_ENERGIES), "-",
            "the liquid–air surface energy: 'paper' γ c A with eq 29's factor c = 1 − 1/η², "
            "η = (r_i + r_j)/d_ref, d_ref = the initial particle spacing; 'none' γ A, the "
            "exact area of the union of balls (docs/method.md §6)"),
        "wetting_correction": Rule(
            str, *_one_of(WETTING_ENERGIES), "-",
            "the wetting energy of the walls: 'none' γ cos θ A_LS, the exact area of the "
            "wetted discs (eq 30–34); 'flat-face' γ c k_flat cos θ A_LS, the liquid–air "
            "energy's factor per unit smooth area on a flat (100) lattice face at r/d_ref, "
            "so that Young's balance weighs both surfaces alike (docs/method.md §7)"),
        "geometry_update": Rule(
            str, *_one_of(GEOMETRY_UPDATES), "-",
            "when the exact geometry is recomputed: once per step at the predicted mid-step "
            "positions (second order in time), or at every Runge–Kutta stage (three times "
            "the cost)"),
        "substeps": Rule(
            int, lambda v: 1 <= v <= SUBSTEPS_MAX,
            f"in [1, {SUBSTEPS_MAX}], and 1 with numerics.geometry_update = 'every-stage' or "
            "numerics.ale > 0", "-",
            "Runge–Kutta steps taken on one exact geometry, computed at the predicted midpoint "
            "of all of them (an acoustic sub-cycle: each step is acoustically stable, the "
            "geometry is evaluated once per that many steps; docs/method.md §8)"),
        "consistent_pressure": Rule(
            str, *_one_of(PRESSURE_CONSISTENCY), "-",
            "where the pressure force is made exact for linear pressure fields (a hydrostatic "
            "column) by antisymmetric pair corrections from a graph-Laplacian solve once per "
            "geometry: 'walls' in domains with walls, 'always' also in free-surface flows, "
            "'off' the plain FVPM flux balance (docs/method.md §8)"),
    },
    "run": {
        "t_end": Rule(float, *_POSITIVE, "s", "simulated end time"),
        "output_interval": Rule(float, *_POSITIVE, "s",
                                "simulated time between rows of diagnostics.csv"),
        "snapshot_interval": Rule(float, *_NONNEG, "s",
                                  "simulated time between particle snapshots (0: first and "
                                  "last only)"),
        "checkpoint_interval": Rule(float, *_NONNEG, "s",
                                    "simulated time between checkpoints (0: only at the end "
                                    "of the run)"),
        "max_steps": Rule(int, lambda v: v >= 1, ">= 1", "-", "hard stop after this many steps"),
    },
}


def _coerce(source, key, value, kind, allowed=""):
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
            raise ConfigError(f"{where}: must be a string" + (f", {allowed}" if allowed else ""))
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
                 file: str | Path | None = None, overrides: list[str] = (),
                 tables: dict | None = None) -> Config:
    """Resolve defaults ← case ``base`` settings ← TOML ``file`` ← ``overrides``; validate.

    case_defaults: the case's own parameters and defaults; case_rules: their Rule (as in
    _RULES); base: the case's settings of the other tables (fluid, …); tables: the content
    of ``file`` when the caller has read it already (a scene file, whose scene tables it has
    taken out), so the file is not read twice.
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
    if file is not None and tables is not None:
        data = copy.deepcopy(tables)
        data.get("case", {}).pop("name", None)
        _merge(tree, data, str(file), sources)
    elif file is not None:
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
        for key, rule in rules.items():
            src = sources.get(f"{table}.{key}", "defaults")
            value = _coerce(src, f"{table}.{key}", tree[table][key], rule.kind, rule.allowed)
            if not rule.check(value):
                raise ConfigError(f"{src}: {table}.{key} = {value!r}: must be {rule.allowed}")
            out[key] = value
        return out

    params = check("case", case_rules)
    numerics = NumericsConfig(**check("numerics", _RULES["numerics"]))
    if numerics.cfl > CFL_MAX[numerics.flux]:
        src = sources.get("numerics.cfl", "defaults")
        raise ConfigError(f"{src}: numerics.cfl = {numerics.cfl!r}: must be <= "
                          f"{CFL_MAX[numerics.flux]} with numerics.flux = {numerics.flux!r} "
                          "(its measured stability limit, see fvpm.constants.CFL_MAX)")
    if numerics.substeps != 1 and numerics.geometry_update != GEOMETRY_UPDATES[0]:
        src = sources.get("numerics.substeps", "defaults")
        raise ConfigError(f"{src}: numerics.substeps = {numerics.substeps!r}: must be 1 with "
                          f"numerics.geometry_update = {numerics.geometry_update!r} (the "
                          f"sub-cycle shares one {GEOMETRY_UPDATES[0]!r} geometry)")
    if numerics.substeps != 1 and numerics.ale > 0.0:
        src = sources.get("numerics.substeps", "defaults")
        raise ConfigError(f"{src}: numerics.substeps = {numerics.substeps!r}: must be 1 with "
                          f"numerics.ale = {numerics.ale!r} (the shift is one gradient-descent "
                          "step of the overlap energy per geometry: over a sub-cycle of 2 it "
                          "is unstable at the taylor-green case's ale = 0.15)")
    if numerics.kappa != 0.0 and numerics.limiter != UNLIMITED:
        src = sources.get("numerics.kappa", "defaults")
        raise ConfigError(f"{src}: numerics.kappa = {numerics.kappa!r}: must be 0 with "
                          f"numerics.limiter = {numerics.limiter!r} (κ blends the unlimited "
                          f"reconstruction only: set numerics.limiter = {UNLIMITED!r})")
    return Config(
        case=case,
        case_params=MappingProxyType(params),
        fluid=FluidConfig(**check("fluid", _RULES["fluid"])),
        numerics=numerics,
        run=RunConfig(**check("run", _RULES["run"])),
        source=str(file) if file is not None else "defaults",
    )


# --------------------------------------------------------------------------- TOML writer

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def config_to_toml(config: Config) -> str:
    """The resolved configuration as TOML text that `fvpm run` reads back to the same
    configuration (``fvpm show``; the inputs of a run as a user would write them)."""
    return (f"# fvpm configuration of {config.case!r} (resolved: every key, defaults included)\n"
            + to_toml(config.as_dict()))


def to_toml(tree: dict) -> str:
    """TOML text of a nested dict of str, bool, int, float and lists of them; dicts become
    tables and lists of dicts arrays of tables. tomllib.loads gives the dict back (floats are
    written with repr, so they round-trip exactly). Written here because the standard
    library reads TOML but does not write it."""
    return "\n".join(_toml_lines(tree, "")).lstrip("\n") + "\n"


def _toml_lines(tree: dict, prefix: str) -> list:
    lines, tables, arrays = [], [], []
    for key, value in tree.items():
        if isinstance(value, dict):
            tables.append((key, value))
        elif isinstance(value, (list, tuple)) and value and all(isinstance(v, dict) for v in value):
            arrays.append((key, value))
        else:
            lines.append(f"{_toml_key(key)} = {_toml_value(value, prefix + str(key))}")
    for key, value in tables:
        name = prefix + _toml_key(key)
        lines += ["", f"[{name}]"] + _toml_lines(value, name + ".")
    for key, items in arrays:
        name = prefix + _toml_key(key)
        for item in items:
            lines += ["", f"[[{name}]]"] + _toml_lines(item, name + ".")
    return lines


def _toml_key(key) -> str:
    key = str(key)
    return key if _BARE_KEY.match(key) else _toml_string(key)


def _toml_string(text: str) -> str:
    # JSON's escapes are TOML basic-string escapes; TOML also wants DEL escaped
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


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
        return repr(value)
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v, f"{where}[{i}]") for i, v in enumerate(value)) + "]"
    raise TypeError(f"{where}: cannot write {type(value).__name__} to TOML")
