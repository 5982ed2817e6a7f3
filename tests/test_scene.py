"""Scenes in TOML (fvpm.scene, fvpm.particles fills), `fvpm cases`, `fvpm show` and the
case-file reference page."""

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from fvpm.case_reference import reference_markdown
from fvpm.cases import CASES, SCENES, load_case_config
from fvpm.cli import main
from fvpm.config import ConfigError, config_to_toml, to_toml
from fvpm.particles import (
    COVERING_RATIO,
    Ball,
    Box,
    Cylinder,
    cubic_lattice,
    fill_lattice,
    fill_random,
)
from fvpm.scene import scene_particles, scene_state

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "colliding-drops.toml"
TANK = ROOT / "examples" / "water-in-a-tank.toml"

BASE = """
[run]
t_end = 1e-4
output_interval = 5e-5
snapshot_interval = 5e-5
"""


def scene_file(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(BASE + text)
    return path


# --------------------------------------------------------------------------- particles


def old_lattice_ball(radius, spacing, ratio):
    """lattice_ball as it was before scenes (free_drop.py's particles), kept as the
    reference the TOML free-drop must reproduce bit for bit."""
    n = 2 * int(np.ceil(radius / spacing)) + 1
    c, r = cubic_lattice(n, spacing, ratio)
    c = c - spacing * (n // 2)
    keep = np.einsum("ij,ij->i", c, c) < radius * radius
    return np.ascontiguousarray(c[keep]), r[keep]


def test_free_drop_scene_has_the_particles_of_the_python_case():
    config = load_case_config("free-drop")
    pos, radii, vel, _ = scene_particles(config.scene)
    ref_pos, ref_r = old_lattice_ball(1.0e-3, 2.5e-4, 1.2)
    assert len(radii) == 251
    assert np.array_equal(pos, ref_pos) and np.array_equal(radii, ref_r)
    assert not vel.any()
    assert config.fluid.gravity == (0.0, 0.0, -9.81) and config.run.t_end == 0.01


def test_box_lattice_holds_whole_layers():
    """A box whose edges are multiples of Δx holds (edge/Δx) points per axis, half a spacing
    in from its faces."""
    pos, r = fill_lattice(Box((0.5, 1.0, 0.25), (1.0, 2.0, 0.5)), 0.1, 1.0)
    assert len(pos) == 10 * 20 * 5
    assert np.allclose(pos.min(axis=0), [0.05, 0.05, 0.05], atol=1e-12)
    assert np.allclose(pos.max(axis=0), [0.95, 1.95, 0.45], atol=1e-12)
    assert np.all(r == 0.1)


def test_cylinder_lattice_and_containment():
    cyl = Cylinder((0.0, 0.0, 0.0), 1.0, 4.0, axis=(1.0, 1.0, 0.0))
    pos, _ = fill_lattice(cyl, 0.2, 1.0)
    k = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    along = pos @ k
    radial = np.linalg.norm(pos - along[:, None] * k, axis=1)
    assert np.all(np.abs(along) < 2.0) and np.all(radial < 1.0)
    # lattice count ≈ volume / Δx³ (the boundary layer: measured −1.1 % at R/Δx = 5)
    assert abs(len(pos) * 0.2 ** 3 / cyl.volume() - 1.0) < 0.03


@pytest.mark.parametrize("shape", [Box((0.0, 0.0, 0.0), (1.0, 0.5, 0.5)),
                                   Ball((1.0, 2.0, 3.0), 0.5),
                                   Cylinder((0.0, 0.0, 0.0), 0.3, 1.0)])
def test_random_fill_is_seeded_inside_and_counted(shape):
    a, ra = fill_random(shape, 0.05, 1.2, seed=3)
    b, _ = fill_random(shape, 0.05, 1.2, seed=3)
    c, _ = fill_random(shape, 0.05, 1.2, seed=4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert len(a) == round(shape.volume() / 0.05 ** 3)
    assert shape.contains(a).all()
    assert np.all(ra == 0.06)


def test_random_box_is_one_uniform_draw():
    """For a box every draw is kept: the same numbers as one rng.uniform call (what the cube
    drop uses)."""
    box = Box((0.0, 0.0, 0.0), (2.0, 2.0, 2.0))
    pos, _ = fill_random(box, 0.25, 1.2, seed=1)
    ref = np.random.default_rng(1).uniform(-1.0, 1.0, (512, 3))
    assert np.array_equal(pos, ref)


# --------------------------------------------------------------------------- scenes


def test_union_and_difference(tmp_path):
    """A box with a ball taken out, then a second ball overlapping the box: no centre in the
    hole except the second ball's, none twice, each with its body's velocity."""
    path = scene_file(tmp_path, """
[[body]]
shape = "box"
size = [2e-3, 2e-3, 2e-3]
spacing = 2.5e-4
velocity = [1.0, 0.0, 0.0]
[[body]]
shape = "ball"
operation = "difference"
radius = 6e-4
[[body]]
shape = "ball"
centre = [1e-3, 0.0, 0.0]
radius = 5e-4
spacing = 2.5e-4
velocity = [0.0, 0.0, -1.0]
""")
    config = load_case_config(str(path))
    pos, radii, vel, body = scene_particles(config.scene)
    assert len(np.unique(pos, axis=0)) == len(pos)
    dist0 = np.linalg.norm(pos, axis=1)
    assert not np.any((dist0 < 6e-4) & (body == 0))
    assert set(np.unique(body)) == {0, 2}
    in_second = np.linalg.norm(pos - [1e-3, 0.0, 0.0], axis=1) < 5e-4
    box_part = np.all(np.abs(pos) < 1e-3, axis=1)
    # the box keeps its particles where the second ball overlaps it
    assert np.all(body[in_second & box_part] == 0)
    assert np.all(body[in_second & ~box_part] == 2) and np.any(in_second & ~box_part)
    assert np.all(vel[body == 0] == [1.0, 0.0, 0.0]) and np.all(vel[body == 2] == [0, 0, -1.0])


def test_rotation_velocity(tmp_path):
    path = scene_file(tmp_path, """
[[body]]
shape = "cylinder"
centre = [0.0, 0.0, 1e-3]
radius = 1e-3
length = 1e-3
spacing = 2.5e-4
velocity = "rotation"
angular_velocity = 50.0
rotation_axis = [0.0, 0.0, 2.0]
""")
    pos, _, vel, _ = scene_particles(load_case_config(str(path)).scene)
    rel = pos - [0.0, 0.0, 1e-3]
    expected = 50.0 * np.stack([-rel[:, 1], rel[:, 0], np.zeros(len(rel))], axis=1)
    assert np.allclose(vel, expected, rtol=0, atol=1e-15)


def test_hydrostatic_pressure(tmp_path):
    """p = ρ0 g (h − z) at every particle, as the solver reads it back from m/V (the mass is
    made from that density and the exact volume). Measured error 2e-11 Pa of 8.6 Pa."""
    from fvpm.solver import Model
    path = scene_file(tmp_path, """
[fluid]
gravity = [0.0, 0.0, -9.81]
[initial]
pressure = "hydrostatic"
surface_height = 1e-3
[[body]]
shape = "box"
centre = [0.0, 0.0, 5e-4]
size = [1e-3, 1e-3, 1e-3]
spacing = 2.5e-4
""")
    config = load_case_config(str(path))
    state, _, _ = scene_state(config)
    p = Model(config).evaluate(state).pressure
    expected = 1000.0 * 9.81 * (1e-3 - state.positions[:, 2])
    assert np.abs(p - expected).max() < 1e-9 * expected.max()


def test_periodic_taylor_green_scene_matches_the_python_case(tmp_path):
    """The Taylor–Green setup written as a scene (periodic box, named velocity field) gives
    the particles and velocities of the taylor-green case on its unjittered lattice
    (measured: the same positions, velocities within 6e-17 m/s)."""
    from fvpm.cases.taylor_green import initial_state
    n, layers = 8, 5
    dx = 1.0 / n
    path = scene_file(tmp_path, f"""
[domain]
periodic = [1.0, 1.0, {layers * dx!r}]
[[body]]
shape = "box"
centre = [0.5, 0.5, {layers * dx / 2!r}]
size = [1.0, 1.0, {layers * dx!r}]
spacing = {dx!r}
kernel_ratio = 1.0
velocity = "taylor-green"
amplitude = 1.0
wavelength = 1.0
""")
    state, domain, _ = scene_state(load_case_config(str(path)))
    ref, ref_domain = initial_state(load_case_config(
        "taylor-green", ["case.layers=5", "case.jitter=0.0", "case.kernel_ratio=1.0"]), n)
    assert np.array_equal(domain.periods, ref_domain.periods)
    order = np.lexsort(state.positions.T)
    ref_order = np.lexsort(ref.positions.T)
    assert np.allclose(state.positions[order], ref.positions[ref_order], rtol=0, atol=1e-14)
    assert np.allclose(state.velocity[order], ref.velocity[ref_order], rtol=0, atol=1e-14)


BAD = [
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\nkernel_ratio = 0.8\n',
     r"body\[0\]\.kernel_ratio = 0\.8: must be in \[√3/2, 2\].*do not cover"),
    ('[[body]]\nshape = "ball"\nspacing = 2.5e-4\n', r"body\[0\]\.radius: missing"),
    ('[[body]]\nshape = "box"\nsize = [1e-3, 1e-3, 1e-3]\nradius = 1.0\nspacing = 2.5e-4\n',
     r"body\[0\]\.radius: does not apply here \(only where shape = 'ball' or 'cylinder'\)"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n'
     '[[body]]\nshape = "ball"\nradiu = 1e-3\n', r"unknown key 'body\[1\]\.radiu'"),
    ('[[body]]\nshape = "cone"\n', r"body\[0\]\.shape = 'cone': must be one of"),
    ('[[body]]\nshape = "ball"\nradius = -1.0\nspacing = 2.5e-4\n',
     r"body\[0\]\.radius = -1\.0: must be > 0"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\nvelocity = "swirl"\n',
     r"body\[0\]\.velocity = 'swirl': must be three numbers or one of"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\nvelocity = "rotation"\n',
     r"body\[0\]\.angular_velocity: missing \(required where velocity = 'rotation'"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\noperation = "difference"\n',
     r"body\[0\]\.operation = 'difference': the first body must add fluid"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n[[wall]]\nshape = "plane"\n',
     r"unknown key 'wall\[0\]\.shape' \(known: kind, point"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n[[wall]]\nkind = "plane"\n'
     'point = [0, 0, 0]\n', r"wall\[0\]\.normal: missing \(required where kind = 'plane'"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n[[wall]]\nkind = "box"\n'
     'lower = [0, 0, 0]\nupper = [1, 1, 1]\nfaces = "-z -w"\n',
     r"wall\[0\]\.faces = '-z -w': must be distinct names among"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n[[wall]]\nkind = "plane"\n'
     'point = [0, 0, 0]\nnormal = [0, 0, 1]\ncontact_angle = 180\n',
     r"wall\[0\]\.contact_angle = 180\.0: must be in \(0, 180\)"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n[[wall]]\nkind = "box"\n'
     'lower = [0, 0, 0]\nupper = [1, -1, 1]\n', r"wall\[0\]\.upper = \[1\.0, -1\.0, 1\.0\]: must lie"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n[domain]\n'
     'periodic = [0.0, 0.0, 0.01]\n[[wall]]\nkind = "plane"\npoint = [0, 0, 0]\n'
     'normal = [0, 0, 1]\n', r"wall\[0\] is not parallel to the periodic axis z"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n[initial]\n'
     'pressure = "hydrostatic"\nsurface_height = 0.0\n',
     r"initial\.pressure = 'hydrostatic': needs a non-zero fluid\.gravity"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n[initial]\n'
     'pressure = "hydrostatic"\n', r"initial\.surface_height: missing"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n[domain]\nperiodc = 1\n',
     r"unknown key 'domain\.periodc'"),
    ('[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n[domain]\n'
     'periodic = [1.0, -1.0, 0.0]\n', r"domain\.periodic = .*: must be three numbers >= 0"),
    ('[[body]]\nshape = "box"\nsize = [1e-3, 1e-3, 1e-3]\nspacing = 1e-2\n',
     r"body\[0\]: no particle centre falls inside it"),
    ('[fluid]\nviscosity = -1.0\n[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n',
     r"fluid\.viscosity = -1\.0: must be >= 0"),
    ('[case]\nspacing = 1.0\n[[body]]\nshape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n',
     r"unknown key 'case\.spacing'"),
    ('[fluid]\nsurface_tension = 0.072\n[numerics]\nsurface_tension_correction = "none"\n'
     'wetting_correction = "flat-face"\n[[body]]\nshape = "ball"\nradius = 1e-3\n'
     'spacing = 2.5e-4\n[[body]]\nshape = "ball"\ncentre = [3e-3, 0, 0]\nradius = 1e-3\n'
     'spacing = 2e-4\n[[wall]]\nkind = "plane"\npoint = [0, 0, -1.5e-3]\nnormal = [0, 0, 1]\n',
     r"body\[\*\]\.spacing: the wetting energy numerics\.wetting_correction = 'flat-face' "
     r"needs one spacing"),
]


@pytest.mark.parametrize("text, match", BAD)
def test_bad_scene_names_file_and_key(tmp_path, text, match):
    path = scene_file(tmp_path, text)
    with pytest.raises(ConfigError, match=match) as err:
        state_of(path)
    assert str(err.value).startswith(f"{path}: ")


def state_of(path):
    return scene_state(load_case_config(str(path)))


def test_scene_errors_at_build_time(tmp_path):
    """Errors that need the particles: the fluid above the free surface, a period shorter
    than 4 kernel radii, and a bad one through the CLI (exit 2, one line)."""
    above = scene_file(tmp_path, '[fluid]\ngravity = [0.0, 0.0, -9.81]\n[initial]\n'
                       'pressure = "hydrostatic"\nsurface_height = 0.0\n[[body]]\n'
                       'shape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n', "a.toml")
    with pytest.raises(ConfigError, match=r"initial\.surface_height = 0\.0: \d+ particle "
                                          r"centres lie above it"):
        state_of(above)
    short = scene_file(tmp_path, '[domain]\nperiodic = [1e-3, 0.0, 0.0]\n[[body]]\n'
                       'shape = "ball"\nradius = 1e-3\nspacing = 2.5e-4\n', "b.toml")
    with pytest.raises(ConfigError, match=r"the period along x must be >= 4"):
        state_of(short)


def test_bad_scene_through_the_cli(tmp_path, capsys):
    path = scene_file(tmp_path, BAD[0][0])
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "body[0].kernel_ratio" in err


def test_user_file_over_a_bundled_scene(tmp_path):
    """A file without bodies that names a bundled scene changes its settings; `--set` works
    on [initial] and [domain] too, and not on body keys."""
    path = tmp_path / "mine.toml"
    path.write_text('[case]\nname = "free-drop"\n[run]\nt_end = 2e-3\n')
    config = load_case_config(str(path), ["domain.periodic=[0.0, 0.0, 0.0]"])
    assert config.run.t_end == 2e-3 and config.scene.bodies[0].radius == 1e-3
    with pytest.raises(ConfigError, match="body keys cannot be set"):
        load_case_config("free-drop", ["body.radius=1.0"])
    with pytest.raises(ConfigError, match="wall keys cannot be set"):
        load_case_config("free-drop", ["wall.angle=1.0"])
    named = tmp_path / "named.toml"
    named.write_text('[case]\nname = 5\n[[body]]\nshape = "ball"\nradius = 1.0\n'
                     'spacing = 0.5\n')
    with pytest.raises(ConfigError, match=rf"{named}: case\.name = 5: must be a name"):
        load_case_config(str(named))
    with pytest.raises(ConfigError, match=r"--set initial\.pressure=hot: initial\.pressure"):
        load_case_config("free-drop", ["initial.pressure=hot"])


def test_scene_runs_and_reports(tmp_path, capsys):
    """The shipped example, a few steps: the usual outputs, conservation results beside their
    references (measured drifts 1e-15), and the report."""
    out = tmp_path / "run"
    assert main(["run", str(EXAMPLE), "--out", str(out), "--set", "run.t_end=1e-4",
                 "--set", "run.output_interval=5e-5"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["case"] == "colliding-drops"
    res, ref = summary["results"], summary["references"]
    assert res["particles"] == 502
    assert res["mass_drift_relative"] < ref["mass_drift_relative_max"]
    assert res["momentum_drift_normalised"] < ref["momentum_drift_normalised_max"]
    assert summary["inputs"]["body"][1]["velocity"] == [-0.1, 0.0, 0.0]
    assert (out / "report" / "report.md").exists() and (out / "report" / "surface.png").exists()


# --------------------------------------------------------------------------- cases, show


def test_cases_lists_every_bundled_case(capsys):
    assert main(["cases"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    names = [line.split()[0] for line in lines]
    assert sorted(names) == sorted([*CASES, *SCENES])
    assert all(len(line.split(None, 1)) == 2 for line in lines)   # each has a description


@pytest.mark.parametrize("case", sorted([*CASES, *SCENES]) + [str(EXAMPLE)])
def test_show_round_trip(tmp_path, capsys, case):
    """`fvpm show CASE` → file → `fvpm run FILE` reads the same configuration."""
    assert main(["show", case, "--set", "run.t_end=0.5"]) == 0
    path = tmp_path / "shown.toml"
    path.write_text(capsys.readouterr().out)
    original = load_case_config(case, ["run.t_end=0.5"])
    again = load_case_config(str(path))
    assert again.as_dict() == original.as_dict()
    assert again.case == original.case and (again.scene is None) == (original.scene is None)


def test_toml_writer_round_trips_values():
    tree = {"a": {"s": 'quote " back \\ tab\t é ∂ \x7f', "f": [1.0 / 3.0, 5e-324, 1e300, -0.0],
                  "i": -7, "b": True, "inf": math.inf, "empty": []},
            "t": [{"x": 1}, {"x": 2, "y": "z"}], "key with space": {"k": 1}}
    back = tomllib.loads(to_toml(tree))
    assert back == tree
    assert math.copysign(1.0, back["a"]["f"][3]) == -1.0
    with pytest.raises(TypeError, match=r"a\.n"):
        to_toml({"a": {"n": None}})
    assert tomllib.loads(config_to_toml(load_case_config("taylor-green")))["case"][
        "resolutions"] == [12, 16, 24]


def test_reference_page_is_generated():
    """docs/case-file-reference.md is the text `fvpm show --reference` generates (regenerate
    it with `fvpm show --reference > docs/case-file-reference.md`)."""
    committed = (ROOT / "docs" / "case-file-reference.md").read_text(encoding="utf-8")
    assert committed == reference_markdown()
    for key in ("`surface_tension`", "`kernel_ratio`", "`periodic`", "`angular_velocity`",
                "`resolutions`"):
        assert key in committed


def test_every_key_is_documented():
    from fvpm.config import _RULES
    from fvpm.scene import SCENE_KEYS
    rules = [r for t in _RULES.values() for r in t.values()]
    rules += [k.rule for t in SCENE_KEYS.values() for k in t.values()]
    assert all(r.doc and r.unit and r.allowed for r in rules)
    for mod in CASES.values():
        assert all(len(v) == 6 and v[4] and v[5] for v in mod.PARAMS.values()), mod.NAME


@pytest.mark.parametrize("factor, covered", [(0.99, False), (1.01, True)])
def test_covering_ratio(factor, covered):
    """Below the covering ratio the balls of a lattice leave holes: the central ball of a 5³
    block then has exposed (free-surface) area inside the block; just above it, none."""
    from fvpm.geometry import compute_geometry
    pos, radii = cubic_lattice(5, 1.0, factor * COVERING_RATIO)
    g = compute_geometry(pos, radii)
    assert (g.exposed_area[62] == 0.0) == covered


def test_scene_with_walls_runs_and_books_the_wall_impulse(tmp_path):
    """The tank example, shortened: its [[wall]] box becomes five walls of the domain, the
    fluid stays on their side, mass is exact and the momentum balance closes with the wall
    impulse (conservation_results), to round-off."""
    from fvpm.cases import run_case
    config = load_case_config(str(TANK))
    domain = config.scene.domain
    assert domain.n_walls == 5 and np.allclose(domain.contact_angles, np.pi / 2)
    assert "wall" in config.as_dict() and config.as_dict()["wall"][0]["kind"] == "box"
    summary = run_case(str(TANK), tmp_path / "tank", ["run.t_end=5e-3",
                                                       "run.output_interval=2.5e-3"])
    res = summary["results"]
    # measured 4e-14 and 1e-15
    assert res["mass_drift_relative"] < 1e-12
    assert res["momentum_drift_normalised"] < 1e-10
