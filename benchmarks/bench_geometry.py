"""Benchmark of :func:`fvpm.geometry.compute_geometry` on cubic lattices of equal balls.

What is measured
----------------
For each lattice kind (exact cubic lattice of spacing Δx = 1, and the same lattice with a
uniform jitter of ±0.1·Δx per coordinate, fixed seed), each size n³ and each ratio r/Δx, the
wall-clock time of one ``compute_geometry`` call, divided by the number of balls N, in µs per
particle.  The total is split with the ``timings`` dict that ``compute_geometry`` fills:
spatial sort + neighbour search, per-sphere geometry, and assembly of the pair/particle
arrays.  The total also contains input validation, so the parts add up to slightly less.
Numba compilation is excluded by a warm-up call on a small lattice; each row reports the
fastest of ``--repeat`` runs (the machine may be shared and noisy; the minimum is the least
disturbed estimate).

If the optional package ``voronotalt`` (Voronota-LT) is importable and ``--no-voronota`` is
not given, the construction of ``voronotalt.RadicalTessellation(balls, probe=0.0)`` on the same
balls is timed too (building the Ball objects is not timed), and the ratio fvpm/Voronota-LT
of the totals per ball is printed.

How to read the ratios
----------------------
Voronota-LT computes only the exposed areas and volumes of the union of balls (through the
radical tessellation); fvpm computes in addition the interaction vectors Γ_ij, Γ_ji of every
overlapping pair, the boundary vectors and the exposed vectors.  The ratio is therefore an
indication of cost, not a like-for-like comparison.  Timings depend on the machine, its load
and the thread counts: compare numbers only within one run of this script.

With ``--arcs`` each row also gives the size of the arrangement the kernel builds on a sphere:
the mean number of cap circles and of arcs (the crossing events along the circles) on the
ARC_SAMPLE spheres nearest the lattice's centre (:func:`fvpm.geometry.partition.sphere_partition`),
and the geometry's time per arc. The arcs grow about as (r/Δx)⁶ (the circles as (r/Δx)³, their
crossings as the square of that).

Run:  python benchmarks/bench_geometry.py [--sizes 10 20 40] [--ratios 1.0 1.2] [--repeat 3]
                                          [--threads N] [--no-voronota] [--quick] [--arcs]
"""

import argparse
import os
import platform
import sys
import time

import numba
import numpy as np

from fvpm.geometry import compute_geometry
from fvpm.geometry.partition import sphere_partition
from fvpm.particles import cubic_lattice

JITTER = 0.1          # uniform jitter amplitude, in units of the lattice spacing
SEED = 20240601       # fixed seed of the jitter
SPACING = 1.0
TIMING_KEYS = ("sort", "neighbours", "geometry", "assembly")
ARC_SAMPLE = 8        # spheres sampled by --arcs


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 40],
                   help="lattice edge n (N = n³), default 10 20 40")
    p.add_argument("--ratios", type=float, nargs="+", default=[1.0, 1.2],
                   help="radius over lattice spacing r/Δx, default 1.0 1.2")
    p.add_argument("--repeat", type=int, default=3, help="runs per row, the minimum is kept")
    p.add_argument("--threads", type=int, default=None, help="numba threads (default: numba's)")
    p.add_argument("--no-voronota", action="store_true", help="do not time Voronota-LT")
    p.add_argument("--quick", action="store_true", help="sizes 10 20 only, repeat 1")
    p.add_argument("--arcs", action="store_true",
                   help="also the circles and arcs per sphere and the time per arc")
    args = p.parse_args(argv)
    if args.quick:
        args.sizes, args.repeat = [10, 20], 1
    if args.repeat < 1:
        p.error("--repeat must be at least 1")
    if args.threads is not None and not 1 <= args.threads <= numba.config.NUMBA_NUM_THREADS:
        p.error(f"--threads must be between 1 and {numba.config.NUMBA_NUM_THREADS}")
    return args


def lattice(n, jittered):
    """Centres of an n×n×n cubic lattice of spacing SPACING, optionally jittered."""
    return cubic_lattice(n, SPACING, 1.0, JITTER if jittered else 0.0, SEED)[0]


def import_voronota(disabled):
    if disabled:
        return None
    try:
        import voronotalt
    except ImportError:
        return None
    return voronotalt


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def warm_up():
    """Compile the numba kernels on a small lattice so that no row pays for compilation."""
    for jittered in (False, True):
        centres = lattice(4, jittered)
        compute_geometry(centres, np.full(len(centres), 1.2 * SPACING))


def time_fvpm(centres, radii, repeat):
    """Fastest of `repeat` calls: dict with 'total' and the timing keys [s], and mean neighbours."""
    best = None
    for _ in range(repeat):
        parts = {}
        t0 = time.perf_counter()
        geo = compute_geometry(centres, radii, timings=parts)
        parts["total"] = time.perf_counter() - t0
        if best is None or parts["total"] < best["total"]:
            best = parts
        mean_nb = float(geo.neighbour_count.mean())
        del geo
    return best, mean_nb


def voronota_balls(voronotalt, centres, radii):
    balls = [voronotalt.Ball(float(x), float(y), float(z), float(r))
             for (x, y, z), r in zip(centres, radii)]
    vector = getattr(voronotalt, "VectorBall", None)   # pre-convert: not part of the timing
    return vector(balls) if vector is not None else balls


def time_voronota(voronotalt, centres, radii, repeat):
    """Fastest of `repeat` RadicalTessellation constructions [s]."""
    balls = voronota_balls(voronotalt, centres, radii)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        tessellation = voronotalt.RadicalTessellation(balls, probe=0.0)
        best = min(best, time.perf_counter() - t0)
        del tessellation
    return best


def arrangement_size(centres, radii):
    """Mean (circles, arcs) per sphere over the ARC_SAMPLE spheres nearest the centroid."""
    middle = np.argsort(np.linalg.norm(centres - centres.mean(axis=0), axis=1))[:ARC_SAMPLE]
    parts = [sphere_partition(int(i), centres, radii) for i in middle]
    return (float(np.mean([len(p.circles) for p in parts])),
            float(np.mean([len(p.arcs) for p in parts])))


def bench_row(kind, n, ratio, repeat, voronotalt, arcs=False):
    centres = lattice(n, kind == "jittered")
    radii = np.full(len(centres), ratio * SPACING)
    parts, mean_nb = time_fvpm(centres, radii, repeat)
    us = 1e6 / len(centres)
    row = {
        "kind": kind, "n": n, "ratio": ratio, "N": len(centres), "mean_nb": mean_nb,
        "total": parts["total"] * us,
        "search": (parts["sort"] + parts["neighbours"]) * us,
        "geometry": parts["geometry"] * us,
        "assembly": parts["assembly"] * us,
    }
    if voronotalt is not None:
        row["voronota"] = time_voronota(voronotalt, centres, radii, repeat) * us
        row["ratio_fv"] = row["total"] / row["voronota"]
    if arcs:
        row["circles"], row["arcs"] = arrangement_size(centres, radii)
        # the sampled spheres are interior ones: the time per arc of an interior sphere,
        # overestimated where the block's surface spheres (fewer arcs) weigh much
        row["ns_arc"] = 1e3 * row["geometry"] / row["arcs"]
    return row


COLUMNS = [  # (header, key, format)
    ("lattice", "kind", "{}"), ("n", "n", "{}"), ("r/dx", "ratio", "{:.2f}"),
    ("N", "N", "{}"), ("mean nb", "mean_nb", "{:.2f}"), ("total", "total", "{:.2f}"),
    ("sort+nb", "search", "{:.2f}"), ("geometry", "geometry", "{:.2f}"),
    ("assembly", "assembly", "{:.2f}"), ("voronota", "voronota", "{:.2f}"),
    ("fvpm/vor", "ratio_fv", "{:.2f}"), ("circles", "circles", "{:.1f}"),
    ("arcs", "arcs", "{:.0f}"), ("ns/arc", "ns_arc", "{:.1f}"),
]


def format_table(rows, with_voronota):
    cols = [c for c in COLUMNS if (with_voronota or c[1] not in ("voronota", "ratio_fv"))
            and c[1] in rows[0]]
    cells = [[fmt.format(r[key]) for _, key, fmt in cols] for r in rows]
    widths = [max(len(h), *(len(c[i]) for c in cells)) for i, (h, _, _) in enumerate(cols)]
    left = {"kind"}

    def line(values):
        return "  ".join(v.ljust(w) if cols[i][1] in left else v.rjust(w)
                         for i, (v, w) in enumerate(zip(values, widths)))

    out = [line([h for h, _, _ in cols]), line(["-" * w for w in widths])]
    out += [line(c) for c in cells]
    return "\n".join(out)


def load_average():
    """1-minute load average of the machine, or None where the OS does not give it."""
    try:
        return os.getloadavg()[0]
    except (AttributeError, OSError):
        return None


def header(args, voronotalt, loads):
    vor = "not used" if voronotalt is None else getattr(voronotalt, "__version__", "installed")
    if voronotalt is not None and vor == "installed":
        try:
            from importlib.metadata import version
            vor = version("voronotalt")
        except Exception:
            pass
    return "\n".join([
        "fvpm geometry benchmark: cubic lattices, spacing 1, equal radii r",
        f"CPU: {cpu_model()}  |  numba threads: {numba.get_num_threads()}  |  "
        f"python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__}, "
        f"voronotalt {vor}",
        f"jittered: uniform ±{JITTER}·dx, seed {SEED}  |  each row: minimum of {args.repeat} "
        "run(s) (shared, noisy machine)",
        f"1-min load average at start / end: {_fmt_load(loads[0])} / {_fmt_load(loads[1])} "
        f"on {os.cpu_count()} logical CPUs (other processes slow the parallel parts)",
        "times in µs per particle (wall clock); total = whole compute_geometry call, of which "
        "sort+nb, geometry, assembly;",
        "voronota = Voronota-LT RadicalTessellation (exposed areas and volumes only), "
        "fvpm/vor = total / voronota. Compare only within one run.",
    ])


def _fmt_load(load):
    return "n/a" if load is None else f"{load:.2f}"


def main(argv=None):
    args = parse_args(argv)
    if args.threads is not None:
        numba.set_num_threads(args.threads)
    voronotalt = import_voronota(args.no_voronota)
    print("warming up (numba compilation)...", file=sys.stderr, flush=True)
    warm_up()
    rows = []
    load_start = load_average()
    start = time.perf_counter()
    for kind in ("exact", "jittered"):
        for n in args.sizes:
            for ratio in args.ratios:
                print(f"  {kind:8s} n={n:3d} r/dx={ratio:.2f} ...", end="", file=sys.stderr,
                      flush=True)
                t0 = time.perf_counter()
                rows.append(bench_row(kind, n, ratio, args.repeat, voronotalt, args.arcs))
                print(f" {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
    print(header(args, voronotalt, (load_start, load_average())))
    print()
    print(format_table(rows, voronotalt is not None))
    print(f"\n(benchmark time without warm-up: {time.perf_counter() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
