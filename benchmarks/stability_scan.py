"""Largest stable time-step factor of each interface flux and order, by bisection.

For each combination of numerics.flux, numerics.order and numerics.geometry_update, the case
(default free-drop: a 1 mm water ball falling under gravity, 251 particles, 5 ms) is run at
trial values of one time-step factor (--key: numerics.cfl by default, or
numerics.viscous_factor, numerics.capillary_factor); a run is stable when it reaches t_end
with a finite state and a maximum speed below --speed-factor times the largest speed of a
reference run at the factor 0.1 (a blow-up grows the speed by orders of magnitude within a
few steps, so the verdict is not sensitive to the factor). Bisection between a stable and an
unstable value until they differ by --tol.

The scan goes past the range the input check accepts (numerics.cfl <= CFL_MAX of the flux,
viscous_factor <= 0.5, capillary_factor <= 1): finding where the scheme blows up is its
purpose, so the accepted range of the scanned key is lifted up to --hi for this process only.
The factor only matters where its limit is the smallest of the time-step limits, so a scan of
the viscous or capillary factor needs --set values that make that limit bind. The column
"binds" says whether it does: the first Δt of a run at factor 0.2 over that at 0.1 (2 where
the scanned limit binds, 1 where another one does). A run lands its steps on its diagnostics
rows (every t_end/10), so --t-end must be long enough for the step at --hi to fit (checked).

With AUSM+-up the time step also keeps the linear stability limit of its pressure diffusion
(fvpm.solver.stability), which on the free-drop scene caps the step at a CFL number of about
0.41, so a scan of numerics.cfl above that finds the run stable: --without-diffusion-limit
lifts it, to find the acoustic factor's own threshold (the values in docs/method.md §8 were
measured before the limit existed). The runs start from a uniform density, where that
instability has only round-off to grow from (docs/method.md §8).

Run:  python benchmarks/stability_scan.py [--case free-drop] [--t-end 5e-3] [--tol 0.02]
          [--key numerics.cfl] [--hi 1.0] [--fluxes ausm+up rusanov] [--orders 1 2]
          [--updates mid-step every-stage] [--without-diffusion-limit] [--set KEY=VALUE ...]
"""

import argparse
import itertools
import logging
import sys
import tempfile

import fvpm.config
from fvpm.cases import run_case
from fvpm.options import FLUXES, GEOMETRY_UPDATES
from fvpm.solver import Model


def _run(case, overrides):
    """(largest max_speed over the run, first Δt), or (None, None) if the run failed
    (non-finite state)."""
    with tempfile.TemporaryDirectory() as tmp:
        try:
            out = run_case(case, tmp, overrides)
        except FloatingPointError:
            return None, None
    rows = out["rows"]
    return max(r["max_speed"] for r in rows), next(r["dt"] for r in rows if r["dt"] > 0.0)


def _lift_accepted_range(key: str, hi: float) -> None:
    """Accept values of ``key`` (table.name) up to ``hi`` in this process (module docstring)."""
    table, name = key.split(".")
    rule = fvpm.config._RULES[table][name]
    fvpm.config._RULES[table][name] = rule._replace(
        check=lambda v: 0.0 < v <= hi, allowed=f"in (0, {hi}] (stability scan)")
    if key == "numerics.cfl":
        for flux in fvpm.config.CFL_MAX:
            fvpm.config.CFL_MAX[flux] = hi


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
    p.add_argument("--fluxes", nargs="+", default=list(FLUXES), choices=list(FLUXES))
    p.add_argument("--updates", nargs="+", default=list(GEOMETRY_UPDATES),
                   choices=list(GEOMETRY_UPDATES))
    p.add_argument("--without-diffusion-limit", action="store_true",
                   help="lift the pressure-diffusion limit of the time step (module docstring)")
    args = p.parse_args(argv)
    logging.disable(logging.WARNING)
    _lift_accepted_range(args.key, args.hi)
    if args.without_diffusion_limit:
        Model._diffusion_limit = lambda self, ev, cap: float("inf")
    base = args.overrides + [f"run.t_end={args.t_end}", f"run.output_interval={args.t_end / 10}",
                             "run.snapshot_interval=0.0"]
    print(f"case {args.case}, t_end {args.t_end} s, scanning {args.key}", flush=True)
    print(f"{'flux':<10}{'order':>6}{'geometry':>13}{'binds':>7}{'stable':>9}{'unstable':>10}",
          flush=True)
    for flux, order, update in itertools.product(args.fluxes, args.orders, args.updates):
        opts = base + [f"numerics.flux='{flux}'", f"numerics.order={order}",
                       f"numerics.geometry_update='{update}'"]
        ref, dt_ref = _run(args.case, opts + [f"{args.key}=0.1"])
        if ref is None:
            raise SystemExit(f"{flux}/{order}/{update}: the reference run at {args.key} = 0.1 "
                             "failed; lower --t-end or change the --set values")
        limit = args.speed_factor * ref
        if dt_ref * args.hi / 0.1 > args.t_end / 10:
            # the run ends its steps on the diagnostics rows (every t_end/10), which would cap
            # the step below the one under test
            raise SystemExit(f"{flux}/{order}/{update}: at {args.key} = {args.hi} the step "
                             f"would be {dt_ref * args.hi / 0.1:.3g} s, longer than the rows' "
                             f"interval t_end/10 = {args.t_end / 10:.3g} s that caps it: raise "
                             "--t-end or lower --hi")
        binds = _run(args.case, opts + [f"{args.key}=0.2"])[1]
        binds = float("nan") if binds is None else binds / dt_ref

        def stable(value):
            speed = _run(args.case, opts + [f"{args.key}={value}"])[0]
            return speed is not None and speed < limit

        lo, hi = 0.1, args.hi
        if stable(hi):
            lo = hi
        while hi - lo > args.tol and lo < hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if stable(mid) else (lo, mid)
        print(f"{flux:<10}{order:>6}{update:>13}{binds:>7.2f}{lo:>9.3f}"
              f"{(hi if hi > lo else float('nan')):>10.3f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
