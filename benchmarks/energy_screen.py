"""Static screen of liquid–air surface energies on relaxed drops (issues 9 and 10).

A surface energy F stands for the smooth surface the particles represent if, on every
arrangement, (a) its value per unit smooth area and (b) its response to the shape changes
that set a drop's pressure and angle are the smooth surface's. This script measures both on
saved states, for several candidate functionals F of the exact geometry, without their
gradients (central differences over the geometry):

* a free drop (no wall: `static-drop`, `oscillating-drop`, `cube-drop`): the energy per
  area k = F/(4π R²) and the dilation stiffness S = (R/2)(dF/dλ)/(dV/dλ) under the dilation
  x → λx of the centres, R the radius of the sphere of the union volume V
  (:func:`fvpm.surface_tension.dilation_stiffness` for the union's area). Δp/(2γ/R) = S at
  rest, so a model of the smooth surface has k = S = 1;
* a drop on the floor z = 0 (`sessile-drop`, the drop impacts): the angle of the
  arrangement's macroscopic cap (:func:`fvpm.cases.wall_analysis.volume_matched_cap`) and
  the balance angle θ_b at which the arrangement would be at rest under a uniform pressure
  with the energy γ(F − cos θ A_LS) (docs/method.md §7;
  :func:`fvpm.surface_tension.balance_angle`, with the exact rates of the volume and the
  wetted area, and the hydrostatic pressure where the run has gravity). A model of the smooth
  surface has θ_b equal to the macroscopic angle; the run's own energy has θ_b = θ of the run
  where the drop has reached its balance.

Both are necessary tests, not runs: a model that passes them still has to be run, since the
arrangement it relaxes to is its own.

Candidates (columns):

* `cA`: eq 29's factor c times the union's liquid–air area A_LA = Σ A_i (the default energy);
* `A`: A_LA alone (numerics.surface_tension_correction = "none");
* `P`: the projected area Σ_i |E_i| of the exposed vectors (exact on a flat face whatever
  the arrangement; rejected as an energy because it gives the surface layer no cohesion,
  docs/surface-tension.md);
* `A/k`: A_LA over the area excess k_flat of the flat (100) face of the simple cubic lattice
  of the checkpoint's r/Δx (:func:`fvpm.surface_tension.flat_face_excess`, from the exact
  geometry of a periodic slab): the constant factor that gives the union's *energy* per
  smooth area, where eq 29's factor comes close to its *stiffness* (k_flat = 1.066 and
  c = 0.826 at r/Δx = 1.2; the relaxed drops have k ≈ 1.07 and S ≈ 1.19). No constant
  factor can give both while S ≠ k; on the floor its balance is that of the flat-face
  wetting energy (numerics.wetting_correction = "flat-face") with eq 29's factor.

Run:  python benchmarks/energy_screen.py RUN/checkpoints/checkpoint_*.h5 ... [--step 1e-6]
      python benchmarks/energy_screen.py --faces 1.2     # k and S of inclined lattice faces

A checkpoint of `sessile-drop` or a drop impact is screened as a drop on the floor, any
other as a free drop. c is eq 29's factor for the checkpoint's radius with d_ref the initial
spacing r/kernel_ratio (the case's `kernel_ratio`; NaN for a case without one), or 1 for
"none". About a second per 1000 particles.
"""

import argparse
import math
import tomllib

import numpy as np

from fvpm.cases.wall_analysis import volume_matched_cap
from fvpm.cases.wall_drops import FLOOR, liquid_air_factor
from fvpm.geometry import compute_geometry
from fvpm.options import WETTING_ENERGIES
from fvpm.output.checkpoint import read_checkpoint
from fvpm.surface_tension import balance_angle, flat_face_excess, wall_mode_rates

WALL_CASES = ("sessile-drop", "drop-impact-hydrophobic", "drop-impact-hydrophilic")
CANDIDATES = {
    "A": lambda g: g.exposed_area.sum(),
    "P": lambda g: np.linalg.norm(g.exposed_vector, axis=1).sum(),
}
NAMES = ("cA", *CANDIDATES, "A/k")
#: (h, l) of the (h 0 l) faces of --faces: inclinations 0 … 45° (the rest by the cubic
#: symmetry, k(90° − φ) = k(φ))
FACES = ((0, 1), (1, 6), (1, 5), (1, 4), (1, 3), (2, 5), (1, 2), (3, 5), (2, 3), (3, 4),
         (4, 5), (1, 1))


def face_excess(ratio: float, h: int, l: int, dilation: float = 0.0) -> float:
    """k [-] of the (h 0 l) face of the simple cubic lattice (Δx = 1, radius r = ratio): the
    exposed area per unit face area, the face inclined at φ = atan(h/l) from (100) about the
    y axis ((0 0 1) is :func:`fvpm.surface_tension.flat_face_excess`'s face); with
    ``dilation`` λ, of the lattice whose every spacing is stretched by 1 + λ (r kept).

    The lattice sites p with −D ≤ p·n < 0, n = (h, 0, l)/L, L = √(h² + l²), in coordinates
    (t, y, s) = (p·(l, 0, −h)/L, p_y, p·n): periodic along t with a period of a whole number
    of the lattice vector (l, 0, −h) (length L) and along y, open along s, D = 8 r + 2; the
    exposed area of the balls with s > −D/2 (every ball of the surface, none of the bottom's,
    which lies within 2 r of s = −D) over the periodic face area. Exact geometry.
    """
    L = math.hypot(h, l)
    normal = np.array([h, 0.0, l]) / L
    along = np.array([l, 0.0, -h]) / L
    depth = 8.0 * ratio + 2.0
    # periods longer than 4 r, with room for the dilation's −λ of face_stiffness
    n_t = max(1, math.floor(4.0 * ratio / L) + 1)
    n_y = max(8, math.ceil(4.0 * ratio) + 1)
    span = int(math.ceil(depth + n_t * L)) + 2
    i, k = np.meshgrid(np.arange(-span, span + 1), np.arange(-span, span + 1), indexing="ij")
    p = np.column_stack([i.ravel(), np.zeros(i.size), k.ravel()]).astype(np.float64)
    s, t = p @ normal, p @ along
    keep = (s >= -depth) & (s < 0.0) & (t >= -1e-9) & (t < n_t * L - 1e-9)
    s, t = s[keep], t[keep]
    y = np.arange(n_y, dtype=np.float64)
    centres = np.column_stack([np.repeat(t, n_y), np.tile(y, len(t)), np.repeat(s, n_y)])
    top = centres[:, 2] > -0.5 * depth
    scale = 1.0 + dilation
    g = compute_geometry(centres * scale, np.full(len(centres), float(ratio)),
                         box=(n_t * L * scale, n_y * scale, 0.0))
    return float(g.exposed_area[top].sum() / (n_t * L * n_y * scale * scale))


def face_stiffness(ratio: float, h: int, l: int, step: float = 1e-5) -> float:
    """S [-] of the (h 0 l) face (:func:`face_excess`): its dilation stiffness, the limit of a
    drop's S (:func:`fvpm.surface_tension.dilation_stiffness`) for R → ∞ on that face.

    Under x → (1 + λ) x a face of smooth area a_s carries the union area k(λ) (1 + λ)² a_s and
    takes the volume (d/dλ) V = 3V of a smooth shape (R → ∞: the overhang of the union over
    the centres does not count), so (R/2)(dA/dλ)/(dV/dλ) → k + ½ dk/dλ; dk/dλ by central
    differences of ``step`` (k is exact to round-off, so the difference is good to about
    1e-13/step).
    """
    up = face_excess(ratio, h, l, step)
    down = face_excess(ratio, h, l, -step)
    return face_excess(ratio, h, l) + 0.25 * (up - down) / step


def lateral_stiffness(ratio: float, step: float = 1e-3, axis: int = 0) -> float:
    """K [-]: d²A/dδ² of the union's area A as one top-layer ball of the (100) face of the
    simple cubic lattice (Δx = 1, r = ratio) moves by δ along the face (along x, or y for
    ``axis`` 1), by central differences of ``step`` (A(−δ) = A(δ) by symmetry). The smooth
    surface the balls represent keeps its area: K is the corrugation that a surface ball
    sliding along the surface feels, γK δ²/2 of surface energy (a slab of 8 layers, periodic
    along the face). The step's truncation error is about 1e-4 of K (1.1e-4 at r/Δx = 1.2).
    """
    n = max(8, math.floor(4.0 * ratio) + 1)
    grid = np.arange(n, dtype=np.float64)
    x, y, z = np.meshgrid(grid, grid, np.arange(8, dtype=np.float64), indexing="ij")
    centres = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    moved = int(np.flatnonzero(centres[:, 2] == 7.0)[0])
    radii = np.full(len(centres), float(ratio))
    areas = []
    for d in (step, 0.0, -step):
        c = centres.copy()
        c[moved, axis] += d
        areas.append(compute_geometry(c, radii, box=(n, n, 0.0)).exposed_area.sum())
    return float((areas[0] - 2.0 * areas[1] + areas[2]) / step ** 2)


def _rates_fd(x, r, modes, step, walls):
    """{name: [dF/ds for each mode]} of the CANDIDATES and of the volume 'V' by central
    differences of x + s·mode."""
    out = {name: [] for name in (*CANDIDATES, "V")}
    for mode in modes:
        values = []
        for s in (step, -step):
            g = compute_geometry(x + s * mode, r, walls=walls)
            values.append({"V": g.volume.sum(),
                           **{name: f(g) for name, f in CANDIDATES.items()}})
        for name in out:
            out[name].append((values[0][name] - values[1][name]) / (2.0 * step))
    return out


def wall_row(x, r, c, step, gravity=None, density_over_tension=0.0, flat=math.nan):
    """Macroscopic cap angle and θ_b of each candidate [deg] of a drop on the floor, with the
    hydrostatic pressure of gravity (3,) [m/s²] and ρ/γ [s²/m³] if given; c: the run's factor,
    flat: k_flat of the A/k column."""
    g = compute_geometry(x, r, walls=FLOOR)
    cap = volume_matched_cap(x, r, g.exposed_area, g.volume.sum(), 0.0)
    exact = wall_mode_rates(x, r, FLOOR, geometry=g, gravity=gravity)
    h = x[:, 2:3] * FLOOR[1]
    fd = _rates_fd(x, r, (x - FLOOR[0] - h, h), step, FLOOR)
    row = {"cA": balance_angle(exact, c, density_over_tension)[0],
           "A/k": balance_angle(exact, 1.0 / flat, density_over_tension)[0]}
    for name in CANDIDATES:
        rates = [exact[0], fd[name], exact[2], exact[3]]
        row[name] = balance_angle(rates, 1.0, density_over_tension)[0]
    return math.degrees(cap["angle"]), {k: math.degrees(v) for k, v in row.items()}


def free_row(x, r, c, step, flat=math.nan):
    """{name: (k, S)} of each candidate for a free drop (c, flat as in :func:`wall_row`)."""
    x = x - x.mean(axis=0)
    g = compute_geometry(x, r)
    radius = (3.0 * g.volume.sum() / (4.0 * math.pi)) ** (1.0 / 3.0)
    fd = _rates_fd(x, r, (x,), step, None)
    sphere = 4.0 * math.pi * radius ** 2
    row = {name: (f(g) / sphere, 0.5 * radius * fd[name][0] / fd["V"][0])
           for name, f in CANDIDATES.items()}
    row["cA"] = (c * row["A"][0], c * row["A"][1])
    row["A/k"] = (row["A"][0] / flat, row["A"][1] / flat)
    return row


def _factor(config, radius):
    """c of the run's energy: eq 29's factor with d_ref the initial spacing r/kernel_ratio
    (NaN for a case without a kernel ratio), or 1 for "none"; over the wetting energy's
    factor s where the run has numerics.wetting_correction = "flat-face" (c/s of
    :func:`fvpm.cases.wall_drops.liquid_air_factor`)."""
    ratio = config["case"].get("kernel_ratio")
    if not ratio:
        return math.nan
    numerics = config["numerics"]
    return liquid_air_factor(numerics["surface_tension_correction"], radius, radius / ratio,
                             numerics.get("wetting_correction", WETTING_ENERGIES[0]))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoints", nargs="*", help="checkpoint files of relaxed drops")
    p.add_argument("--step", type=float, default=1e-6,
                   help="step of the central differences, relative to the scaling (default "
                        "1e-6)")
    p.add_argument("--faces", type=float, metavar="RATIO",
                   help="print k and S of the (h 0 l) faces of the simple cubic lattice at "
                        "r/Δx = RATIO (FACES), then the checkpoints' table")
    args = p.parse_args(argv)
    if args.faces is not None:
        print(f"(h 0 l) faces of the simple cubic lattice at r/Δx = {args.faces:g}: "
              "inclination φ from (100) [deg], area excess k, dilation stiffness S "
              f"(eq 29's factor: 1/c = {1.0 / (1.0 - 0.25 / args.faces ** 2):.4f})")
        for h, l in FACES:
            print(f"  ({h} 0 {l})  φ = {math.degrees(math.atan2(h, l)):5.2f}  "
                  f"k = {face_excess(args.faces, h, l):.4f}  "
                  f"S = {face_stiffness(args.faces, h, l):.4f}")
        print("lateral stiffness of one top ball of the (0 0 1) face (smooth surface: 0): "
              f"K = {lateral_stiffness(args.faces):.4f}")
    if not args.checkpoints:
        return
    wall, free = [], []
    for path in args.checkpoints:
        cp = read_checkpoint(path)
        x, r = cp.arrays["positions"], cp.arrays["radii"]
        config = tomllib.loads(cp.config_toml)
        c = _factor(config, float(r[0]))
        ratio = config["case"].get("kernel_ratio")
        flat = flat_face_excess(ratio) if ratio else math.nan      # cached per ratio
        head = (str(path)[-56:], len(r), cp.t * 1e3, c)
        if config["case"]["name"] in WALL_CASES:
            fluid = config["fluid"]
            wall.append((head, wall_row(x, r, c, args.step, fluid["gravity"],
                                        fluid["density"] / fluid["surface_tension"],
                                        flat)))
        else:
            free.append((head, free_row(x, r, c, args.step, flat)))
    cols = f"{'checkpoint':56s} {'N':>5s} {'t [ms]':>7s} {'c':>6s}"
    if free:
        print("free drops: energy per area k and dilation stiffness S (smooth surface: 1, 1)")
        print(cols + "".join(f" {n + ' k':>7s} {n + ' S':>7s}" for n in NAMES))
        for (name, n, t, c), row in free:
            print(f"{name:56s} {n:5d} {t:7.2f} {c:6.4f}"
                  + "".join(f" {row[k][0]:7.4f} {row[k][1]:7.4f}" for k in NAMES))
    if wall:
        print("drops on the floor: balance angle θ_b [deg] of each energy against the "
              "macroscopic angle")
        print(cols + f" {'macro':>7s}" + "".join(f" {n:>7s}" for n in NAMES))
        for (name, n, t, c), (macro, row) in wall:
            print(f"{name:56s} {n:5d} {t:7.2f} {c:6.4f} {macro:7.2f}"
                  + "".join(f" {row[k]:7.2f}" for k in NAMES))


if __name__ == "__main__":
    main()
