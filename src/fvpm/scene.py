"""Scenes: a problem set up in TOML instead of Python.

A scene file holds the usual tables ([case], [fluid], [numerics], [run], validated by
fvpm.config) and the scene tables read here:

    [domain]    periodic = [Lx, Ly, Lz]        periods [m], 0 where an axis is not periodic
    [initial]   pressure = "zero" | "hydrostatic", surface_height (hydrostatic)
    [[body]]    one table per fluid body, in order: shape = "box" | "ball" | "cylinder" and
                its sizes; operation = "union" (add fluid) or "difference" (remove the
                fluid of the bodies before it); fill, spacing, kernel_ratio, seed; velocity
    [[wall]]    one table per solid wall: kind = "plane" (point, normal into the fluid) or
                "box" (lower, upper corners and its closed faces, normals into the box);
                contact_angle [deg] and slip = "free" | "no-slip"

The bodies are applied in order: a union body fills its shape with particles, except where
the fluid of the bodies before it already is (the earlier body keeps its particles there); a
difference body removes every particle whose centre lies inside its shape. Each particle
takes the initial velocity of the body that made it. Particles whose centres lie on or behind a
wall are removed (with a warning naming how many). Every key, its default and its allowed
range are in SCENE_KEYS (the reference page is generated from it); every error names the
file, the key (``body[2].radius``, ``wall[0].normal``) and the range.
"""

import logging
import math
import re
from dataclasses import asdict, dataclass, field, replace
from typing import Callable, NamedTuple

import numpy as np

from fvpm.config import Config, ConfigError, Rule, _coerce, build_config, parse_override
from fvpm.constants import WALL_PARALLEL_TOL
from fvpm.domain import BOX_FACES, Domain, box_walls
from fvpm.fluxes import density as tait_density
from fvpm.options import FLAT_FACE, PAPER, SURFACE_ENERGIES, WETTING_ENERGIES
from fvpm.particles import COVERING_RATIO, Ball, Box, Cylinder, fill_lattice, fill_random
from fvpm.solver import fluid_state

__all__ = ["Scene", "Body", "Wall", "Key", "REQUIRED", "SCENE_KEYS", "SCENE_TABLES",
           "CASE_KEYS", "scene_config", "scene_particles", "scene_state"]

log = logging.getLogger(__name__)

#: the top-level tables of a scene file that fvpm.config does not read
SCENE_TABLES = ("domain", "initial", "body", "wall")
REQUIRED = object()
_NAMED_VELOCITIES = ("rotation", "taylor-green")
_SHAPES = ("box", "ball", "cylinder")


class Key(NamedTuple):
    """One scene key: its Rule, its default (REQUIRED: must be given where it applies; a
    callable: computed from the body's other keys, described by default_text) and where it
    applies (``applies(body) -> bool`` on the keys resolved before it, ``where`` in words)."""

    rule: Rule
    default: object = REQUIRED
    where: str = ""
    applies: Callable = lambda body: True
    default_text: str = ""


def _nonzero(v):
    return math.hypot(*v) > 0.0


def _union(b):
    return b["operation"] == "union"


_RATIO_RANGE = (f"in [√3/2, 2] (√3/2 ≈ {COVERING_RATIO:.7f} is the covering ratio: below it "
                "the balls of a lattice leave holes and the particles do not cover the body)")

#: [case] keys of a scene file (besides name, the label of the run)
CASE_KEYS = {
    "description": Key(Rule(str, lambda v: "\n" not in v, "one line of text", "-",
                            "what the scene is, one line (shown by `fvpm cases`)"), ""),
}

SCENE_KEYS = {
    "domain": {
        "periodic": Key(Rule("vec3", lambda v: all(x >= 0.0 for x in v),
                             "three numbers >= 0", "m",
                             "period of the domain along x, y, z, 0 where the axis is not "
                             "periodic; a periodic axis spans [0, L) (particle centres are "
                             "wrapped into it) and L must be >= 4 kernel radii"),
                        [0.0, 0.0, 0.0]),
    },
    "initial": {
        "pressure": Key(Rule(str, lambda v: v in ("zero", "hydrostatic"),
                             "one of 'zero', 'hydrostatic'", "-",
                             "initial gauge pressure: zero (density ρ0 everywhere) or "
                             "hydrostatic, p = ρ0 |g| (h − x·û) with û = −g/|g| the up "
                             "direction and h = surface_height (density from eq 2)"), "zero"),
        "surface_height": Key(Rule(float, lambda v: True, "a number", "m",
                                   "height h of the free surface along the up direction; "
                                   "no particle centre may lie above it"),
                              where="pressure = 'hydrostatic'",
                              applies=lambda t: t["pressure"] == "hydrostatic"),
    },
    "body": {
        "shape": Key(Rule(str, lambda v: v in _SHAPES, "one of 'box', 'ball', 'cylinder'", "-",
                          "shape of the body")),
        "operation": Key(Rule(str, lambda v: v in ("union", "difference"),
                              "one of 'union', 'difference'", "-",
                              "union: add fluid (not where earlier bodies put some); "
                              "difference: remove the particles of the earlier bodies "
                              "inside this shape"), "union"),
        "centre": Key(Rule("vec3", lambda v: True, "three numbers", "m",
                           "centre of the box or ball, midpoint of the cylinder's axis"),
                      [0.0, 0.0, 0.0]),
        "size": Key(Rule("vec3", lambda v: all(x > 0.0 for x in v), "three numbers > 0", "m",
                         "edges of the box along x, y, z"),
                    where="shape = 'box'", applies=lambda b: b["shape"] == "box"),
        "radius": Key(Rule(float, lambda v: v > 0.0, "> 0", "m", "radius of the ball or cylinder"),
                      where="shape = 'ball' or 'cylinder'",
                      applies=lambda b: b["shape"] in ("ball", "cylinder")),
        "length": Key(Rule(float, lambda v: v > 0.0, "> 0", "m", "length of the cylinder"),
                      where="shape = 'cylinder'", applies=lambda b: b["shape"] == "cylinder"),
        "axis": Key(Rule("vec3", _nonzero, "a non-zero vector", "-",
                         "direction of the cylinder's axis"),
                    [0.0, 0.0, 1.0], where="shape = 'cylinder'",
                    applies=lambda b: b["shape"] == "cylinder"),
        "fill": Key(Rule(str, lambda v: v in ("lattice", "random"),
                         "one of 'lattice', 'random'", "-",
                         "lattice: a cubic lattice (anchored at the centre of a ball or "
                         "cylinder, half a spacing in from the lower corner of a box); "
                         "random: round(volume/spacing³) centres drawn uniformly"),
                    "lattice", where="operation = 'union'", applies=_union),
        "spacing": Key(Rule(float, lambda v: v > 0.0, "> 0", "m",
                            "particle spacing Δx (lattice) or mean spacing (random)"),
                       where="operation = 'union'", applies=_union),
        "kernel_ratio": Key(Rule(float, lambda v: COVERING_RATIO <= v <= 2.0, _RATIO_RANGE, "-",
                                 "kernel radius over spacing, r/Δx"),
                            1.2, where="operation = 'union'", applies=_union),
        "seed": Key(Rule(int, lambda v: v >= 0, ">= 0", "-", "seed of the random packing"),
                    0, where="fill = 'random'",
                    applies=lambda b: _union(b) and b["fill"] == "random"),
        "velocity": Key(Rule("velocity", lambda v: True,
                             "three numbers, 'rotation' or 'taylor-green'", "m/s",
                             "initial velocity: a uniform vector; 'rotation', rigid rotation "
                             "ω â × (x − x0); 'taylor-green', u = U sin(kx) cos(ky), "
                             "v = −U cos(kx) sin(ky), w = 0, k = 2π/wavelength"),
                        [0.0, 0.0, 0.0], where="operation = 'union'", applies=_union),
        "angular_velocity": Key(Rule(float, lambda v: True, "a number", "rad/s",
                                     "angular velocity ω of the rotation"),
                                where="velocity = 'rotation'",
                                applies=lambda b: _union(b) and b["velocity"] == "rotation"),
        "rotation_axis": Key(Rule("vec3", _nonzero, "a non-zero vector", "-",
                                  "direction â of the rotation axis"),
                             [0.0, 0.0, 1.0], where="velocity = 'rotation'",
                             applies=lambda b: _union(b) and b["velocity"] == "rotation"),
        "rotation_centre": Key(Rule("vec3", lambda v: True, "three numbers", "m",
                                    "a point x0 of the rotation axis"),
                               lambda b: b["centre"], where="velocity = 'rotation'",
                               applies=lambda b: _union(b) and b["velocity"] == "rotation",
                               default_text="the body's centre"),
        "amplitude": Key(Rule(float, lambda v: v > 0.0, "> 0", "m/s",
                              "velocity amplitude U of the Taylor–Green field"),
                         where="velocity = 'taylor-green'",
                         applies=lambda b: _union(b) and b["velocity"] == "taylor-green"),
        "wavelength": Key(Rule(float, lambda v: v > 0.0, "> 0", "m",
                               "period L = 2π/k of the Taylor–Green field in x and y"),
                          where="velocity = 'taylor-green'",
                          applies=lambda b: _union(b) and b["velocity"] == "taylor-green"),
    },
    "wall": {
        "kind": Key(Rule(str, lambda v: v in ("plane", "box"), "one of 'plane', 'box'", "-",
                         "a plane wall, or the walls of an axis-aligned box")),
        "point": Key(Rule("vec3", lambda v: True, "three numbers", "m",
                          "a point of the plane"),
                     where="kind = 'plane'", applies=lambda w: w["kind"] == "plane"),
        "normal": Key(Rule("vec3", _nonzero, "a non-zero vector", "-",
                           "normal of the plane, pointing into the fluid (normalised)"),
                      where="kind = 'plane'", applies=lambda w: w["kind"] == "plane"),
        "lower": Key(Rule("vec3", lambda v: True, "three numbers", "m",
                          "lower corner of the box"),
                     where="kind = 'box'", applies=lambda w: w["kind"] == "box"),
        "upper": Key(Rule("vec3", lambda v: True, "three numbers", "m",
                          "upper corner of the box (each coordinate above the lower one's)"),
                     where="kind = 'box'", applies=lambda w: w["kind"] == "box"),
        "faces": Key(Rule(str, lambda v: len(v.split()) > 0 and len(set(v.split())) == len(
            v.split()) and all(f in BOX_FACES for f in v.split()),
            f"distinct names among {' '.join(BOX_FACES)}, separated by spaces", "-",
            "the closed faces of the box (\"-z\" is the floor z = lower_z); the others "
            "are open"), " ".join(BOX_FACES), where="kind = 'box'",
            applies=lambda w: w["kind"] == "box"),
        "contact_angle": Key(Rule(float, lambda v: 0.0 < v < 180.0, "in (0, 180)", "deg",
                                  "contact angle θ of the liquid on the wall, measured in "
                                  "the liquid (wetting energy −γ cos θ A_LS)"), 90.0),
        "slip": Key(Rule(str, lambda v: v in ("free", "no-slip"), "one of 'free', 'no-slip'",
                         "-", "free slip, or no slip (wall shear μ u_t/h)"), "free"),
    },
}


@dataclass(frozen=True)
class Body:
    """One [[body]] table, resolved; keys that do not apply to it are None."""

    shape: str
    operation: str
    centre: tuple
    size: tuple | None = None
    radius: float | None = None
    length: float | None = None
    axis: tuple | None = None
    fill: str | None = None
    spacing: float | None = None
    kernel_ratio: float | None = None
    seed: int | None = None
    velocity: tuple | str | None = None
    angular_velocity: float | None = None
    rotation_axis: tuple | None = None
    rotation_centre: tuple | None = None
    amplitude: float | None = None
    wavelength: float | None = None

    def as_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v
                for k, v in asdict(self).items() if v is not None}

    def solid(self):
        """The shape as a fvpm.particles solid."""
        if self.shape == "box":
            return Box(self.centre, self.size)
        if self.shape == "ball":
            return Ball(self.centre, self.radius)
        return Cylinder(self.centre, self.radius, self.length, self.axis)


@dataclass(frozen=True)
class Wall:
    """One [[wall]] table, resolved; keys that do not apply to it are None."""

    kind: str
    contact_angle: float
    slip: str
    point: tuple | None = None
    normal: tuple | None = None
    lower: tuple | None = None
    upper: tuple | None = None
    faces: str | None = None

    def as_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v
                for k, v in asdict(self).items() if v is not None}

    def planes(self):
        """(points (W, 3), unit normals (W, 3)) of the wall planes this table makes."""
        if self.kind == "plane":
            n = np.asarray(self.normal, dtype=np.float64)
            return np.asarray([self.point], dtype=np.float64), (n / np.linalg.norm(n))[None]
        return box_walls(self.lower, self.upper, faces=tuple(self.faces.split()))


@dataclass(frozen=True)
class Scene:
    """The scene tables of one configuration (frozen, the Config's ``scene``)."""

    bodies: tuple
    periodic: tuple = (0.0, 0.0, 0.0)
    pressure: str = "zero"
    surface_height: float | None = None
    walls: tuple = ()
    source: str = field(default="", compare=False)   # the file of the bodies (for errors)

    def as_dict(self) -> dict:
        initial = {"pressure": self.pressure}
        if self.surface_height is not None:
            initial["surface_height"] = self.surface_height
        out = {"domain": {"periodic": list(self.periodic)}, "initial": initial,
               "body": [b.as_dict() for b in self.bodies]}
        if self.walls:
            out["wall"] = [w.as_dict() for w in self.walls]
        return out

    @property
    def domain(self) -> Domain:
        domain = Domain.from_box(self.periodic)
        if not self.walls:
            return domain
        points, normals, angles, no_slip = [], [], [], []
        for w in self.walls:
            p, n = w.planes()
            points.append(p)
            normals.append(n)
            angles += [math.radians(w.contact_angle)] * len(p)
            no_slip += [w.slip == "no-slip"] * len(p)
        return domain.with_walls(np.concatenate(points), np.concatenate(normals), angles,
                                 no_slip)


# --------------------------------------------------------------------------- reading


def _coerce_key(source, name, value, kind):
    if kind == "velocity":
        if isinstance(value, str):
            if value not in _NAMED_VELOCITIES:
                raise ConfigError(f"{source}: {name} = {value!r}: must be three numbers or one "
                                  f"of {', '.join(repr(v) for v in _NAMED_VELOCITIES)}")
            return value
        return _coerce(source, name, value, "vec3")
    return _coerce(source, name, value, kind)


def _resolve(table: dict, source, keys: dict, prefix: str, fallback: str = "") -> dict:
    """Check one table against its Keys: unknown keys, keys that do not apply, missing
    required keys, types and ranges. Returns the resolved values of the keys that apply.

    source: the file the table comes from, or a dict key → source (tables merged from
    several layers); a missing key is reported against ``fallback`` (default: source)."""
    def src(k):
        return source.get(k, fallback) if isinstance(source, dict) else source

    for k in table:
        if k not in keys:
            raise ConfigError(f"{src(k)}: unknown key {prefix + k!r} "
                              f"(known: {', '.join(keys)})")
    out = {}
    for k, key in keys.items():
        name = f"{prefix}{k}"
        if not key.applies(out):
            if k in table:
                raise ConfigError(f"{src(k)}: {name}: does not apply here (only where "
                                  f"{key.where})")
            continue
        if k in table:
            value = table[k]
        elif key.default is REQUIRED:
            raise ConfigError(f"{src(k) or fallback}: {name}: missing (required"
                              f"{' where ' + key.where if key.where else ''}: "
                              f"{key.rule.doc})")
        elif callable(key.default):
            value = key.default(out)
        else:
            value = key.default
        value = _coerce_key(src(k) or "defaults", name, value, key.rule.kind)
        if not key.rule.check(value):
            raise ConfigError(f"{src(k) or 'defaults'}: {name} = {value!r}: must be "
                              f"{key.rule.allowed}")
        out[k] = value
    return out


def _layer_tables(layers, overrides):
    """Merge [domain] and [initial] over the layers (later wins, key by key) and take the
    [[body]] list of the last layer that has one; ``--set`` overrides of domain.* and
    initial.* come last. Returns ({table: (values, sources)}, bodies, body source, walls,
    wall source)."""
    merged = {t: ({}, {}) for t in ("domain", "initial")}
    bodies, body_source = None, None
    walls, wall_source = [], None
    for source, data in layers:
        for t in merged:
            part = data.get(t, {})
            if not isinstance(part, dict):
                raise ConfigError(f"{source}: [{t}] must be a table")
            for k, v in part.items():
                merged[t][0][k] = v
                merged[t][1][k] = source
        if "body" in data:
            bodies, body_source = data["body"], source
        if "wall" in data:
            walls, wall_source = data["wall"], source
    for text in overrides:
        (t, kv), = parse_override(text).items()
        if t == "body":
            raise ConfigError(f"--set {text}: body keys cannot be set from the command line; "
                              "edit the scene file")
        if t == "wall":
            raise ConfigError(f"--set {text}: wall keys cannot be set from the command line; "
                              "edit the scene file")
        (k, v), = kv.items()
        merged[t][0][k] = v
        merged[t][1][k] = f"--set {text}"
    return merged, bodies, body_source, walls, wall_source


def scene_config(name: str, layers: list, overrides=()) -> Config:
    """The Config of a scene: ``layers`` is [(source, TOML dict), …], later layers override
    earlier ones (a bundled scene, then a user file that names it); ``overrides`` are
    ``--set`` texts. Raises ConfigError naming the source, the key and the allowed range."""
    if not (isinstance(name, str) and re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", name)):
        raise ConfigError(f"{layers[-1][0]}: case.name = {name!r}: must be a name of letters, "
                          "digits, '-', '_' and '.' (it names the output folder)")
    std_overrides = [o for o in overrides
                     if parse_override(o).keys().isdisjoint(SCENE_TABLES)]
    scene_overrides = [o for o in overrides if o not in std_overrides]
    std = [(src, {k: v for k, v in data.items() if k not in SCENE_TABLES})
           for src, data in layers]
    defaults = {k: key.default for k, key in CASE_KEYS.items()}
    rules = {k: key.rule for k, key in CASE_KEYS.items()}
    base = None
    if len(std) > 1:
        base = {k: v for k, v in std[0][1].items()}
        base["case"] = {k: v for k, v in base.get("case", {}).items() if k != "name"}
    config = build_config(name, defaults, rules, base=base, file=std[-1][0],
                          overrides=std_overrides, tables=std[-1][1])
    merged, bodies, body_source, walls, wall_source = _layer_tables(layers, scene_overrides)
    file = layers[-1][0]
    domain, initial = (_resolve(*merged[t], SCENE_KEYS[t], f"{t}.", fallback=file)
                       for t in ("domain", "initial"))
    if body_source is None:
        raise ConfigError(f"{layers[-1][0]}: no [[body]] table: a scene needs at least one "
                          "fluid body")
    if not isinstance(bodies, list) or not all(isinstance(b, dict) for b in bodies):
        raise ConfigError(f"{body_source}: body must be an array of tables ([[body]])")
    resolved = tuple(Body(**_resolve(b, body_source, SCENE_KEYS["body"], f"body[{i}]."))
                     for i, b in enumerate(bodies))
    if resolved[0].operation != "union":
        raise ConfigError(f"{body_source}: body[0].operation = 'difference': the first body "
                          "must add fluid (union); a difference removes fluid of earlier bodies")
    if not isinstance(walls, list) or not all(isinstance(w, dict) for w in walls):
        raise ConfigError(f"{wall_source}: wall must be an array of tables ([[wall]])")
    resolved_walls = tuple(Wall(**_resolve(w, wall_source, SCENE_KEYS["wall"], f"wall[{i}]."))
                           for i, w in enumerate(walls))
    for i, w in enumerate(resolved_walls):
        if w.kind == "box" and not all(u > lo for lo, u in zip(w.lower, w.upper)):
            raise ConfigError(f"{wall_source}: wall[{i}].upper = {list(w.upper)}: must lie "
                              f"above wall[{i}].lower = {list(w.lower)} in every coordinate")
    for i, w in enumerate(resolved_walls):
        _, normals = w.planes()
        for a, length in enumerate(domain["periodic"]):
            if length > 0.0 and np.any(np.abs(normals[:, a]) > WALL_PARALLEL_TOL):
                raise ConfigError(f"{wall_source}: wall[{i}] is not parallel to the periodic "
                                  f"axis {'xyz'[a]} (domain.periodic = "
                                  f"{list(domain['periodic'])}): a periodic axis must lie in "
                                  "every wall plane")
    scene = Scene(resolved, tuple(domain["periodic"]), initial["pressure"],
                  initial.get("surface_height"), resolved_walls, source=body_source)
    _check_physics(config, scene, merged)
    return replace(config, scene=scene)


def _check_physics(config, scene, merged):
    g = np.asarray(config.fluid.gravity)
    if scene.pressure == "hydrostatic" and not np.any(g != 0.0):
        src = merged["initial"][1].get("pressure", scene.source)
        raise ConfigError(f"{src}: initial.pressure = 'hydrostatic': needs a non-zero "
                          "fluid.gravity")
    spacings = {b.spacing for b in scene.bodies if b.operation == "union"}
    if (config.fluid.surface_tension > 0.0
            and config.numerics.surface_tension_correction == PAPER and len(spacings) > 1):
        raise ConfigError(f"{scene.source}: body[*].spacing: the surface-tension correction "
                          f"numerics.surface_tension_correction = {PAPER!r} needs one spacing "
                          "for all bodies (its d_ref); use one spacing or another surface "
                          f"energy ({', '.join(repr(e) for e in SURFACE_ENERGIES[1:])})")
    if (config.fluid.surface_tension > 0.0 and scene.walls
            and config.numerics.wetting_correction == FLAT_FACE and len(spacings) > 1):
        raise ConfigError(f"{scene.source}: body[*].spacing: the wetting energy "
                          f"numerics.wetting_correction = {FLAT_FACE!r} needs one spacing for "
                          "all bodies (its d_ref); use one spacing or the wetting energy "
                          f"{WETTING_ENERGIES[0]!r}")


# --------------------------------------------------------------------------- particles


def _velocity(body: Body, points: np.ndarray) -> np.ndarray:
    if body.velocity == "rotation":
        k = np.asarray(body.rotation_axis) / np.linalg.norm(body.rotation_axis)
        return body.angular_velocity * np.cross(k, points - np.asarray(body.rotation_centre))
    if body.velocity == "taylor-green":
        k = 2.0 * np.pi / body.wavelength
        x, y = points[:, 0], points[:, 1]
        u = body.amplitude
        return np.stack([u * np.sin(k * x) * np.cos(k * y), -u * np.cos(k * x) * np.sin(k * y),
                         np.zeros_like(x)], axis=1)
    return np.broadcast_to(np.asarray(body.velocity, dtype=np.float64), points.shape).copy()


def scene_particles(scene: Scene):
    """Centres (N,3), radii (N,), velocities (N,3) and body index (N,) of the particles the
    bodies make, in order (see the module docstring). Raises ConfigError for a union body
    with no lattice point or sample inside it, or a scene left without particles."""
    pos, rad, vel, idx = np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)), np.zeros(0, int)
    solids = []
    for i, body in enumerate(scene.bodies):
        solid = body.solid()
        if body.operation == "union":
            if body.fill == "lattice":
                p, r = fill_lattice(solid, body.spacing, body.kernel_ratio)
            else:
                p, r = fill_random(solid, body.spacing, body.kernel_ratio, body.seed)
            if len(p) == 0:
                raise ConfigError(f"{scene.source}: body[{i}]: no particle centre falls inside "
                                  f"it (body[{i}].spacing = {body.spacing!r} is too large for "
                                  "its size)")
            taken = _inside(solids, p)
            if taken.all():
                log.warning("body[%d] lies entirely in the fluid of the bodies before it: it "
                            "adds no particles", i)
            p, r = p[~taken], r[~taken]
            pos, rad = np.concatenate([pos, p]), np.concatenate([rad, r])
            vel = np.concatenate([vel, _velocity(body, p)])
            idx = np.concatenate([idx, np.full(len(p), i)])
        else:
            keep = ~solid.contains(pos)
            pos, rad, vel, idx = pos[keep], rad[keep], vel[keep], idx[keep]
        solids.append((body.operation, solid))
    if len(pos) == 0:
        raise ConfigError(f"{scene.source}: the bodies leave no particles (the differences "
                          "remove all the fluid)")
    return (np.ascontiguousarray(pos), np.ascontiguousarray(rad), np.ascontiguousarray(vel),
            idx)


def _inside(solids, points) -> np.ndarray:
    """Whether points lie in the fluid region of the bodies so far (unions and differences
    applied in order)."""
    inside = np.zeros(len(points), dtype=bool)
    for op, solid in solids:
        if op == "union":
            inside |= solid.contains(points)
        else:
            inside &= ~solid.contains(points)
    return inside


def scene_state(config: Config):
    """Initial State of a scene configuration, its domain and the reference spacing
    d_ref of eq 29 (the smallest spacing; all are equal when the correction is on)."""
    scene = config.scene
    pos, radii, vel, _ = scene_particles(scene)
    domain = scene.domain
    box = domain.periods
    periodic = box > 0.0
    for a in np.flatnonzero(periodic):
        if box[a] < 4.0 * radii.max():
            raise ConfigError(f"{scene.source}: domain.periodic = {list(scene.periodic)}: the "
                              f"period along {'xyz'[a]} must be >= 4 × the largest kernel "
                              f"radius = {4.0 * radii.max():.6g} m")
    pos = domain.wrap(pos)
    if domain.n_walls:
        inside = np.all(domain.wall_heights(pos) > 0.0, axis=1)
        if not inside.any():
            raise ConfigError(f"{scene.source}: every particle centre lies on or behind a "
                              "wall ([[wall]]): the fluid bodies must lie on the fluid side")
        if not inside.all():
            log.warning("%d particle centres on or behind the walls removed",
                        int((~inside).sum()))
        pos, radii, vel = pos[inside], radii[inside], vel[inside]
    f = config.fluid
    rho = f.density
    if scene.pressure == "hydrostatic":
        g = np.asarray(f.gravity)
        up = -g / np.linalg.norm(g)
        depth = scene.surface_height - pos @ up
        if depth.min() < 0.0:
            raise ConfigError(f"{scene.source}: initial.surface_height = "
                              f"{scene.surface_height!r}: {int((depth < 0).sum())} particle "
                              f"centres lie above it (the highest at {float((pos @ up).max()):.6g}"
                              " m): it must be at or above the top of the fluid")
        rho = tait_density(f.density * np.linalg.norm(g) * depth, f.density, f.sound_speed,
                           f.tait_exponent)
    spacing = min(b.spacing for b in scene.bodies if b.operation == "union")
    return fluid_state(pos, radii, rho, vel, domain), domain, spacing
