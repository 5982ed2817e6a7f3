"""Contact angle of a ridge: is the sessile drop's angle bias a line tension?

A ridge is a drop that is a straight cylinder along the wall: a half-cylinder of radius R on
the floor z = 0, periodic along y (period `--cells` Δx), relaxing under surface tension and
wetting exactly as `sessile-drop` does (its settings, Rusanov, ν = 0.05 Pa s, no gravity).
Its contact lines are two straight lines of fixed length, so a line tension τ that does not
depend on the angle (an excess energy per unit length of contact line) cannot move its angle,
while it moves a drop's by cos θ_app − cos θ = −τ/(γ a), a the base radius. An excess energy
of the contact-line zone that depends on the angle moves both, by O(Δx/R). The ridge thus
tells the two apart: a ridge at θ under a biased drop would point to τ; a ridge biased like
the drop, to the zone's energy τ(θ) or to the effective tensions away from the line.

The angle is that of the macroscopic segment
(:func:`fvpm.cases.wall_analysis.volume_matched_segment`: circle fitted to the free-surface
centres clear of the wall, radius from the cross-section Σ V_i / L_y), measured every 5 steps
and averaged over the last third of the run (`drift`: that mean minus the mean over the
middle third; the angle of every fifth step is in OUT/R<res>_theta<θ>_<correction>/
ridge_angle.csv). The measure itself is checked on lattice-filled segments of the same angle
and resolution, whose macroscopic angle is known independently
(θ_body = arccos(−d/R_V), R_V from the union area of the uncut periodic lattice cylinder):
the `bias` column is measure − θ_body there, `θ − bias` the ridge angle corrected by it.
`c k` is the liquid–air energy per unit smooth area over γ (eq 29's factor c, or 1 with
`--correction none`, times the area excess k = A_LA/(2θ R_s L_y), last third) and θ_Y the
angle of Young's balance of the discrete energy, arccos(cos θ/(c k))
(:func:`fvpm.cases.wall_drops.young_angle`).

Run:  python benchmarks/sessile_ridge.py [--resolutions 8] [--angles 40 140] [--t-end 0.04]
      [--correction paper|none] [--out runs/ridge] [--threads N]

About 5 min for R/Δx = 6 (324 particles) and 9 min for R/Δx = 8 (588) per angle on one core.
"""

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from fvpm.cases import load_case_config
from fvpm.cases.common import StepRecorder, run_with_output
from fvpm.cases.wall_analysis import volume_matched_segment
from fvpm.cases.wall_drops import tension_factor, young_angle
from fvpm.domain import Domain
from fvpm.geometry import compute_geometry
from fvpm.options import PAPER, SURFACE_ENERGIES
from fvpm.solver import fluid_state

RADIUS = 1.0e-3     # m, the half-cylinder's radius (the sessile drop's R)
RATIO = 1.2         # r/Δx


def ridge_lattice(dx, cells, radius, centre_height=0.0, wall=True):
    """Cubic-lattice centres (x = kΔx, y = (j + ½)Δx, z = (m + ½)Δx, j < cells) inside the
    cylinder x² + (z − d)² < R² along y, above the floor z = 0 if wall, and radii r = 1.2 Δx."""
    n = int(math.ceil((radius + abs(centre_height)) / dx)) + 2
    k = np.arange(-n, n + 1)
    x, j, z = np.meshgrid(k * dx, (np.arange(cells) + 0.5) * dx, (k + 0.5) * dx, indexing="ij")
    pos = np.column_stack([x.ravel(), j.ravel(), z.ravel()])
    keep = pos[:, 0] ** 2 + (pos[:, 2] - centre_height) ** 2 < radius ** 2
    if wall:
        keep &= pos[:, 2] > 0.0
    pos = np.ascontiguousarray(pos[keep])
    return pos, np.full(len(pos), RATIO * dx)


def floor(dx, cells, angle_deg):
    return Domain(np.array([0.0, cells * dx, 0.0])).with_walls(
        [[0.0, 0.0, 0.0]], [[0.0, 0.0, 1.0]], contact_angles=[math.radians(angle_deg)])


def measure(positions, radii, geometry, length):
    """(θ [deg] of the macroscopic segment, area excess k = A_LA / (2θ R_s L_y))."""
    seg = volume_matched_segment(positions, radii, geometry.exposed_area,
                                 float(geometry.volume.sum()) / length, 0.0)
    smooth = 2.0 * seg["angle"] * seg["radius"] * length
    return math.degrees(seg["angle"]), float(geometry.exposed_area.sum()) / smooth


def measure_bias(resolution, cells, angle_deg):
    """measure − θ_body on the lattice-filled segment of angle θ and area πR²/2 (docstring)."""
    dx, th = RADIUS / resolution, math.radians(angle_deg)
    r_c = RADIUS * math.sqrt(0.5 * math.pi / (th - math.sin(th) * math.cos(th)))
    d = -r_c * math.cos(th)
    pos, radii = ridge_lattice(dx, cells, r_c, d)
    g = compute_geometry(pos, radii, np.array([0.0, cells * dx, 0.0]),
                         walls=(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]])))
    full, fr = ridge_lattice(dx, cells, r_c, d, wall=False)
    gf = compute_geometry(full, fr, np.array([0.0, cells * dx, 0.0]))
    r_v = math.sqrt(float(gf.volume.sum()) / (cells * dx * math.pi))
    body = math.degrees(math.acos(max(-1.0, min(1.0, -d / r_v))))
    return measure(pos, radii, g, cells * dx)[0] - body


def run_ridge(resolution, cells, angle_deg, args):
    dx = RADIUS / resolution
    overrides = [f"run.t_end={args.t_end}", f"run.snapshot_interval={args.t_end}",
                 f"numerics.surface_tension_correction={args.correction}"]
    config = load_case_config("sessile-drop", overrides)
    pos, radii = ridge_lattice(dx, cells, RADIUS)
    domain = floor(dx, cells, angle_deg)
    state = fluid_state(pos, radii, config.fluid.density, np.zeros_like(pos), domain)
    length = cells * dx
    out = Path(args.out) / f"R{resolution}_theta{angle_deg}_{args.correction}"
    steps = [0]

    def every_fifth(s, ev, step):
        steps[0] = step
        if step % 5 == 0:
            angle, excess = measure(s.positions, s.radii, ev.geometry, length)
            return {"t": s.t, "angle": angle, "area_excess": excess}
        return None

    recorder = StepRecorder(every_fifth, csv=out / "ridge_angle.csv")

    def analyse(final, ev, rows, model):
        t = np.array([m["t"] for m in recorder.rows])
        ang = np.array([m["angle"] for m in recorder.rows])
        late = ang[t >= 2.0 / 3.0 * args.t_end]
        middle = ang[(t >= 1.0 / 3.0 * args.t_end) & (t < 2.0 / 3.0 * args.t_end)]
        excess = np.array([m["area_excess"] for m in recorder.rows])
        ck = tension_factor(args.correction, float(radii[0]), dx,
                            float(excess[t >= 2.0 / 3.0 * args.t_end].mean()))
        return {"angle_deg": float(late.mean()), "angle_min_deg": float(late.min()),
                "angle_max_deg": float(late.max()),
                "drift_deg": float(late.mean() - middle.mean()),
                "tension_factor": ck,
                "young_angle_deg": math.degrees(young_angle(math.radians(angle_deg), ck))}, {
            "angle_deg": angle_deg}

    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    try:
        res = run_with_output(config, out, state, analyse, domain=domain, reference_spacing=dx,
                              name=f"ridge R/dx={resolution} θ={angle_deg}°", on_step=recorder)
    finally:
        recorder.close()
    return len(radii), steps[0], time.perf_counter() - t0, res["results"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--resolutions", type=int, nargs="+", default=[8])
    ap.add_argument("--angles", type=int, nargs="+", default=[40, 140])
    ap.add_argument("--cells", type=int, default=6, help="period along y in Δx (>= 5)")
    ap.add_argument("--t-end", type=float, default=0.04)
    ap.add_argument("--correction", default=PAPER, choices=SURFACE_ENERGIES)
    ap.add_argument("--out", default="runs/ridge")
    ap.add_argument("--threads", type=int, default=None)
    args = ap.parse_args(argv)
    if args.cells < 5:
        ap.error(f"--cells: must be >= 5 (the period must be >= 4 r = 4.8 Δx), got {args.cells}")
    if args.threads:
        import numba
        numba.set_num_threads(args.threads)
    print(f"ridge, R = {RADIUS * 1e3} mm, r/Δx = {RATIO}, period {args.cells} Δx, "
          f"t_end = {args.t_end * 1e3:g} ms, correction {args.correction}")
    print("| R/Δx | θ | particles | steps | wall [s] | ridge θ (min … max) | drift | bias "
          "| θ − bias | c k | θ_Y |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for res in args.resolutions:
        for ang in args.angles:
            print(f"running R/Δx = {res}, θ = {ang}°", file=sys.stderr, flush=True)
            bias = measure_bias(res, args.cells, ang)
            n, steps, wall, r = run_ridge(res, args.cells, ang, args)
            print(f"| {res} | {ang}° | {n} | {steps} | {wall:.0f} | {r['angle_deg']:.2f}° "
                  f"({r['angle_min_deg']:.1f} … {r['angle_max_deg']:.1f}) | "
                  f"{r['drift_deg']:+.2f}° | {bias:+.2f}° | {r['angle_deg'] - bias:.2f}° | "
                  f"{r['tension_factor']:.3f} | {r['young_angle_deg']:.1f}° |", flush=True)


if __name__ == "__main__":
    main()
