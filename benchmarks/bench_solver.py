"""Benchmark of the FVPM flow solver: particle-steps per second on a 20³ block of water.

A 20³ cubic block (spacing 0.25 mm, r/Δx = 1.2, free surface all round, gravity, viscosity)
is advanced by a fixed number of SSP-RK3 steps after a warm-up step (numba compilation
excluded). The table splits the wall time per particle-step into neighbour search (spatial
sort + cell list), geometry (partition of every sphere), assembly (pair and particle arrays),
fluxes (gradients, interface fluxes, gathering), the surface-tension pair force of eq 29 (with
--surface-tension; the exact ∂A_free/∂x_i it uses is accumulated inside the geometry kernel,
from the free-surface arcs already built, and is part of "geometry") and integration
(Runge–Kutta updates). One
step evaluates the right-hand side three times. The machine is shared and noisy: compare
numbers only within one run.

Run:  python benchmarks/bench_solver.py [--n 20] [--steps 5] [--order 2] [--flux ausm+up]
                                        [--surface-tension 0.072]
"""

import argparse
import sys
import time

import numba
import numpy as np

from fvpm.cases import load_case_config
from fvpm.cases.common import fluid_state
from fvpm.particles import cubic_lattice
from fvpm.solver import Model


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=20, help="block of n³ particles (default 20)")
    p.add_argument("--steps", type=int, default=5, help="timed steps (default 5)")
    p.add_argument("--order", type=int, default=2, choices=(1, 2))
    p.add_argument("--flux", default="ausm+up", choices=("ausm+up", "rusanov"))
    p.add_argument("--surface-tension", type=float, default=0.0, metavar="GAMMA",
                   help="γ [N/m] of the eq 29 pair force (default 0: off)")
    args = p.parse_args(argv)
    config = load_case_config("free-drop", [f"numerics.order={args.order}",
                                            f"numerics.flux='{args.flux}'",
                                            f"fluid.surface_tension={args.surface_tension}"])
    dx = config.param("spacing")
    centres, radii = cubic_lattice(args.n, dx, config.param("kernel_ratio"), jitter=0.05, seed=1)
    state = fluid_state(centres, radii, config.fluid.density, np.zeros_like(centres))
    model = Model(config, reference_spacing=dx)
    ev = model.evaluate(state)
    state = model.step(state, model.time_step(state, ev), first=ev)   # warm-up (compilation)
    ev = model.evaluate(state)
    model.timings.clear()
    start = time.perf_counter()
    for _ in range(args.steps):
        state = model.step(state, model.time_step(state, ev), first=ev)
        ev = model.evaluate(state)
    wall = time.perf_counter() - start
    n = len(radii)
    ps = n * args.steps
    t = model.timings
    rows = [("neighbour search", t.get("sort", 0.0) + t.get("neighbours", 0.0)),
            ("geometry", t.get("geometry", 0.0)), ("assembly", t.get("assembly", 0.0)),
            ("fluxes", t.get("fluxes", 0.0)),
            ("surface tension (eq 29)", t.get("surface_tension", 0.0)),
            ("integration", t.get("integration", 0.0))]
    other = wall - sum(v for _, v in rows)
    rows.append(("other (time step, checks)", other))
    print(f"fvpm solver benchmark: {n} particles ({args.n}³ block, r/Δx = 1.2, jitter 0.05 Δx), "
          f"{args.steps} SSP-RK3 steps, order {args.order}, flux {args.flux}, "
          f"γ = {args.surface_tension} N/m, "
          f"{numba.get_num_threads()} numba threads")
    print(f"particle-steps per second: {ps / wall:,.0f}   (wall {wall:.2f} s)")
    print(f"{'part':<28}{'µs / particle-step':>20}{'share':>9}")
    for name, sec in rows:
        print(f"{name:<28}{sec / ps * 1e6:>20.1f}{sec / wall:>9.1%}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
