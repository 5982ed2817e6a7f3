"""Largest stable acoustic CFL number of each interface flux and order, by bisection.

For each combination of numerics.flux, numerics.order and numerics.geometry_update, the case
(default free-drop: a 1 mm water ball falling under gravity, 251 particles, 5 ms) is run at
trial CFL numbers; a run is stable when it reaches t_end with a finite state and a maximum
speed below --speed-factor times the largest speed of a reference run at CFL 0.1 (a blow-up
grows the speed by orders of magnitude within a few steps, so the verdict is not sensitive to
the factor). Bisection between a stable and an unstable CFL until they differ by --tol. The
same scan with ``--set numerics.cfl=…`` replaced by ``numerics.capillary_factor`` (--key)
checks the capillary limit on a case with surface tension.

Run:  python benchmarks/stability_scan.py [--case free-drop] [--t-end 5e-3] [--tol 0.02]
                                          [--key numerics.cfl] [--set KEY=VALUE ...]
"""

import argparse
import itertools
import logging
import sys
import tempfile

from fvpm.cases import run_case
from fvpm.options import FLUXES, GEOMETRY_UPDATES


def _max_speed(case, overrides):
    """Largest max_speed over the run, or None if the run failed (non-finite state)."""
    with tempfile.TemporaryDirectory() as tmp:
        try:
            out = run_case(case, tmp, overrides)
        except FloatingPointError:
            return None
    return max(r["max_speed"] for r in out["rows"])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--case", default="free-drop")
    p.add_argument("--t-end", type=float, default=5e-3)
    p.add_argument("--tol", type=float, default=0.02)
    p.add_argument("--key", default="numerics.cfl", help="the factor to scan")
    p.add_argument("--hi", type=float, default=1.0, help="largest value tried")
    p.add_argument("--speed-factor", type=float, default=3.0)
    p.add_argument("--set", dest="overrides", action="append", default=[])
    p.add_argument("--orders", type=int, nargs="+", default=[1, 2])
    args = p.parse_args(argv)
    logging.disable(logging.WARNING)
    base = args.overrides + [f"run.t_end={args.t_end}", f"run.output_interval={args.t_end / 10}",
                             "run.snapshot_interval=0.0"]
    print(f"case {args.case}, t_end {args.t_end} s, scanning {args.key}", flush=True)
    print(f"{'flux':<10}{'order':>6}{'geometry':>13}{'stable':>9}{'unstable':>10}", flush=True)
    for flux, order, update in itertools.product(FLUXES, args.orders, GEOMETRY_UPDATES):
        opts = base + [f"numerics.flux='{flux}'", f"numerics.order={order}",
                       f"numerics.geometry_update='{update}'"]
        ref = _max_speed(args.case, opts + [f"{args.key}=0.1"])
        limit = args.speed_factor * ref

        def stable(value):
            speed = _max_speed(args.case, opts + [f"{args.key}={value}"])
            return speed is not None and speed < limit

        lo, hi = 0.1, args.hi
        if stable(hi):
            lo = hi
        while hi - lo > args.tol and lo < hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if stable(mid) else (lo, mid)
        print(f"{flux:<10}{order:>6}{update:>13}{lo:>9.3f}"
              f"{(hi if hi > lo else float('nan')):>10.3f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
