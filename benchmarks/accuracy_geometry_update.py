"""Accuracy of the geometry updates side by side (numerics.geometry_update, numerics.substeps).

Runs the validation cases that the time integration affects with the geometry at the
predicted mid-step positions (one geometry per step, the default), with the acoustic
sub-cycle (one mid-step geometry per m Runge–Kutta steps, for each m of --substeps) and with
the geometry at every Runge–Kutta stage (the exact-in-time reference), at the same
resolution, and prints one table: Taylor–Green decay-rate error and observed order, the
rotating ball's eq-4 / geometric volume mismatch and its order in Δt, the oscillating drop's
period against Rayleigh's, the static drop's Laplace pressure error, and wall times.

The defaults are reduced so that the comparison takes about a quarter of an hour per scheme
on two cores (Taylor–Green n = 8, 12, 16 to t = 0.05 L/U; static drop R/Δx = 4, 6;
oscillating drop R/Δx = 5 over 18 ms); --full uses each case's own defaults. Output folders
go under --out.

Run:  python benchmarks/accuracy_geometry_update.py [--out runs/accuracy] [--full]
                                                    [--substeps 2 ...] [--cases ...]
"""

import argparse
import sys
import time
from pathlib import Path

from fvpm.cases import run_case
from fvpm.options import GEOMETRY_UPDATES

QUICK = {
    "taylor-green": ["case.resolutions=[8, 12, 16]", "run.t_end=0.05"],
    "rotating-ball": [],
    "oscillating-drop": [],
    "static-drop": ["case.resolutions=[4, 6]"],
}


def _rows(case, res):
    """(label, value) rows of one case's summary results."""
    if case == "taylor-green":
        rows = [(f"decay-rate error n={r['n']}", r["decay_rate_error"])
                for r in res["resolutions"]]
        rows += [(f"observed order {k + 1}", o) for k, o in enumerate(res["observed_orders"])]
        return rows
    if case == "rotating-ball":
        return [("eq-4 volume mismatch", res["volume_mismatch_eq4_final"]),
                ("its order in dt", res["volume_mismatch_order_in_dt"])]
    if case == "oscillating-drop":
        return [(f"period error ({'corr' if r['correction'] else 'no corr'})", r["period_error"])
                for r in res["runs"]]
    return [(f"Laplace error R/dx={r['resolution']} ({'corr' if r['correction'] else 'no corr'})",
             r["laplace_error"]) for r in res["runs"]]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="runs/accuracy", help="output root (default runs/accuracy)")
    p.add_argument("--full", action="store_true", help="the cases' own default resolutions")
    p.add_argument("--cases", nargs="+", default=list(QUICK), choices=list(QUICK))
    p.add_argument("--substeps", type=int, nargs="*", default=[2], metavar="M",
                   help="numerics.substeps of the sub-cycle columns (default 2; none: leave "
                        "them out)")
    args = p.parse_args(argv)
    schemes = {GEOMETRY_UPDATES[0]: [f"numerics.geometry_update='{GEOMETRY_UPDATES[0]}'"]}
    for m in args.substeps:
        schemes[f"sub-cycle {m}"] = [f"numerics.geometry_update='{GEOMETRY_UPDATES[0]}'",
                                     f"numerics.substeps={m}"]
    for update in GEOMETRY_UPDATES[1:]:
        schemes[update] = [f"numerics.geometry_update='{update}'"]
    table = {}
    for case in args.cases:
        for name, scheme in schemes.items():
            over = ([] if args.full else QUICK[case]) + scheme
            clock = time.perf_counter()
            out = run_case(case, Path(args.out) / case / name.replace(" ", "-"), over)
            wall = time.perf_counter() - clock
            for label, value in _rows(case, out["results"]):
                table.setdefault((case, label), {})[name] = value
            table.setdefault((case, "wall time [s]"), {})[name] = wall
            print(f"done {case} {name} in {wall:.0f} s", file=sys.stderr, flush=True)
    print(f"{'case':<18}{'quantity':<36}" + "".join(f"{u:>14}" for u in schemes))
    for (case, label), vals in table.items():
        print(f"{case:<18}{label:<36}" + "".join(
            f"{vals.get(u, float('nan')):>14.4g}" for u in schemes))
    return 0


if __name__ == "__main__":
    sys.exit(main())
