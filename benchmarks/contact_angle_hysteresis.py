"""Contact-angle hysteresis of the discrete contact line: `sessile-drop` from several starts.

A liquid on an ideal (flat, homogeneous) wall has one rest angle whatever its history. This
script runs `sessile-drop` at one wall angle θ from starts on both sides of it: spherical caps
of the drop's volume at flatter angles (`case.initial_shape = "cap"`, `case.cap_angle`), whose
contact line recedes to its rest, and steeper ones or the case's hemisphere, whose contact
line advances. Rest angles that depend on the start are hysteresis: the drop stops wherever
the force that drives its contact line falls below what holds it, and the spread of the rest
angles bounds the angle that the discrete energy alone would select.

Per start it prints the particles, the macroscopic angle (the case's volume-matched cap,
averaged over the last third of the run) and its drift (last third minus middle third), the
height and base radius against the cap of θ, the wetted radius over the cap's base radius
a_w/a (the union of the wetted discs against the macroscopic base), the area excess k of the
union over the cap, the mean particle speed, the surface energy at the end over γ V^⅔ (the
arrangement the start leaves, not only its shape, sets it), and the wall time.

Run:  python benchmarks/contact_angle_hysteresis.py [--angle 40] [--starts 20 30 40 hemisphere]
      [--resolutions 6 8] [--set KEY=VALUE ...] [--out runs/hysteresis] [--threads N]

About 1 min per start at R/Δx = 6, 2–4 min at 8 and 18–24 min at 12 on one core beside
another run (cost ∝ (R/Δx)⁴).
"""

import argparse
import csv
import json
import sys
import time
from pathlib import Path

import numpy as np

from fvpm.cases import run_case


def _start_overrides(start: str) -> list[str]:
    if start == "hemisphere":
        return ["case.initial_shape=hemisphere"]
    return ["case.initial_shape=cap", f"case.cap_angle={int(start)}"]


def _angle_drift(folder: Path) -> float:
    """Mean of the macroscopic angle over the last third of drop_shape.csv minus that over the
    middle third [deg]."""
    with open(folder / "drop_shape.csv", newline="") as f:
        rows = [(float(r["t"]), float(r["angle_cap_deg"])) for r in csv.DictReader(f)]
    t = np.array([r[0] for r in rows])
    a = np.array([r[1] for r in rows])
    t_end = t[-1]
    last = a[t >= 2.0 * t_end / 3.0]
    middle = a[(t >= t_end / 3.0) & (t < 2.0 * t_end / 3.0)]
    return float(last.mean() - middle.mean())


def _final_energy(folder: Path, gamma: float, volume: float) -> float:
    """The surface energy of diagnostics.csv's last row over γ V^⅔."""
    with open(folder / "diagnostics.csv", newline="") as f:
        last = list(csv.DictReader(f))[-1]
    return float(last["surface_energy"]) / (gamma * volume ** (2.0 / 3.0))


def run_start(angle: int, resolution: int, start: str, overrides, out: Path) -> dict:
    folder = out / f"R{resolution}_theta{angle}_start_{start}"
    sets = [f"case.contact_angles=[{angle}]", f"case.resolution={resolution}",
            *_start_overrides(start), *overrides]
    t0 = time.perf_counter()
    summary = run_case("sessile-drop", folder, sets)
    wall = time.perf_counter() - t0
    r = summary["results"]["runs"][0]
    gamma = json.loads((folder / "summary.json").read_text())["inputs"]["fluid"][
        "surface_tension"]
    return {**r, "wall_s": wall, "drift_deg": _angle_drift(folder),
            "wetted_over_base": r["wetted_radius_m"] / r["base_radius_m"],
            "energy": _final_energy(folder, gamma, r["volume_m3"])}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--angle", type=int, default=40, help="the wall's contact angle [deg]")
    ap.add_argument("--starts", nargs="+", default=["20", "30", "40", "hemisphere"],
                    help="cap angles [deg] of the starts, or 'hemisphere'")
    ap.add_argument("--resolutions", type=int, nargs="+", default=[6, 8])
    ap.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE",
                    help="any setting of sessile-drop, as for fvpm run (repeatable)")
    ap.add_argument("--out", default="runs/hysteresis")
    ap.add_argument("--threads", type=int, default=None)
    args = ap.parse_args(argv)
    for s in args.starts:
        if s != "hemisphere" and not (s.isdigit() and 10 <= int(s) <= 170):
            ap.error(f"--starts: {s!r} is neither 'hemisphere' nor an angle in [10, 170]")
    if args.threads:
        import numba
        numba.set_num_threads(args.threads)
    out = Path(args.out)
    print(f"sessile-drop, wall angle {args.angle}°, settings {args.sets or 'the defaults'}")
    print("| R/Δx | start | particles | angle | drift | height | base radius | a_w/a | k "
          "| mean speed [mm/s] | E/(γV^⅔) | wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for res in args.resolutions:
        angles = []
        for start in args.starts:
            print(f"running R/Δx = {res}, start {start}", file=sys.stderr, flush=True)
            r = run_start(args.angle, res, start, args.sets, out)
            angles.append(r["measured_contact_angle_deg"])
            label = "hemisphere" if start == "hemisphere" else f"cap {start}°"
            print(f"| {res} | {label} | {r['particles']} | "
                  f"{r['measured_contact_angle_deg']:.2f}° | {r['drift_deg']:+.2f}° | "
                  f"{100 * r['height_error']:+.1f} % | {100 * r['base_radius_error']:+.1f} % | "
                  f"{r['wetted_over_base']:.3f} | {r['area_excess']:.3f} | "
                  f"{1e3 * r['mean_speed_m_s']:.2f} | {r['energy']:.4f} | {r['wall_s']:.0f} |",
                  flush=True)
        print(f"| {res} | spread | | {max(angles) - min(angles):.2f}° "
              f"({min(angles):.2f} … {max(angles):.2f}) | | | | | | | | |", flush=True)


if __name__ == "__main__":
    main()
