"""Benchmark of the FVPM flow solver: cost of a time step against one exact geometry.

A cubic block of water (n³ particles, spacing 0.25 mm, r/Δx = 1.2, jitter 0.05 Δx, free
surface all round, gravity, viscosity) is advanced by a fixed number of SSP-RK3 steps, the
way the time loop does it (step, wrap, time-step limit, spatial re-sort), after a warm-up step
(numba compilation excluded), once with each scheme: the mid-step geometry with each
``numerics.substeps`` of --substeps (one geometry per that many Runge–Kutta steps, the
acoustic sub-cycle) and the geometry at every stage. For each, the wall time per particle and
Runge–Kutta step is split into spatial sort, neighbour search, geometry (partition of
every sphere), assembly (pair bundle and particle arrays), fluxes (gradients, interface
fluxes, gathering), the surface-tension pair force of eq 29 (with --surface-tension; the
exact ∂A_free/∂x_i it uses is accumulated inside the geometry kernel and is part of
"geometry"), the pressure-consistency solve (numerics.consistent_pressure, once per
geometry; the block has no walls, so only with --set numerics.consistent_pressure=always),
integration (Runge–Kutta updates) and the rest. The last rows are the cost of a Runge–Kutta
step over the cost of one geometry evaluation of the same state (neighbours + geometry +
assembly, timed alone, best of three), and over one of the geometry evaluations inside the
steps themselves (the same work, timed in the same seconds, so less exposed to the noise of
a shared machine); the speed issue's target is ≤ 1.3. The machine is shared and noisy:
compare numbers only within one run.

Run:  python benchmarks/bench_solver.py [--n 16] [--steps 6] [--order 2] [--flux ausm+up]
                                        [--substeps 1 2 3] [--surface-tension 0.072]
                                        [--set KEY=VALUE ...]
"""

import argparse
import sys
import time

import numba
import numpy as np

from fvpm.cases import load_case_config
from fvpm.solver import fluid_state
from fvpm.geometry import geometry_in_order
from fvpm.options import FLUXES, GEOMETRY_UPDATES, INTEGRATORS
from fvpm.particles import cubic_lattice
from fvpm.solver import Model

GEOMETRY_PARTS = ("neighbours", "geometry", "assembly")
PARTS = ("sort", "neighbours", "geometry", "assembly", "fluxes", "surface_tension",
         "shifting", "consistency", "stability", "integration")

SPACING = 2.5e-4     # particle spacing [m] of the water block
KERNEL_RATIO = 1.2   # r/Δx: 56 neighbours in the bulk


def _run(config, state, steps, dx):
    model = Model(config, reference_spacing=dx)
    state = model.prepare(state)
    ev = model.evaluate(state)

    def one_step(state, ev):
        state, ev = model.advance(state, model.time_step(state, ev))
        return model.in_spatial_order(model.wrap(state)), ev

    state, ev = one_step(state, ev)                 # warm-up (compilation)
    best_geo = min(_time_geometry(model, state) for _ in range(3))
    model.timings.clear()
    start = time.perf_counter()
    for _ in range(steps):
        state, ev = one_step(state, ev)
    return time.perf_counter() - start, dict(model.timings), best_geo


def _time_geometry(model, state):
    clock = time.perf_counter()
    geometry_in_order(state.positions, state.radii, model.domain)
    return time.perf_counter() - clock


def _columns(substeps):
    """(label, numerics.geometry_update, numerics.substeps) of each benchmarked scheme."""
    out = [(GEOMETRY_UPDATES[0] if m == 1 else f"sub-cycle {m}", GEOMETRY_UPDATES[0], m)
           for m in substeps]
    return out + [(u, u, 1) for u in GEOMETRY_UPDATES[1:]]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=16, help="block of n³ particles (default 16)")
    p.add_argument("--steps", type=int, default=6,
                   help="timed Runge–Kutta steps, rounded up to whole sub-cycles (default 6)")
    p.add_argument("--order", type=int, default=2, choices=(1, 2))
    p.add_argument("--flux", default="ausm+up", choices=tuple(FLUXES))
    p.add_argument("--integrator", default="ssp-rk3", choices=INTEGRATORS)
    p.add_argument("--substeps", type=int, nargs="+", default=[1, 2, 3], metavar="M",
                   help="numerics.substeps of the mid-step columns (default 1 2 3)")
    p.add_argument("--surface-tension", type=float, default=0.0, metavar="GAMMA",
                   help="γ [N/m] of the eq 29 pair force (default 0: off)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="one more case-file override, as for fvpm run (repeatable)")
    args = p.parse_args(argv)
    columns = _columns(args.substeps)
    results, rk_steps = {}, {}
    for label, update, m in columns:
        config = load_case_config("free-drop", [f"numerics.order={args.order}",
                                                f"numerics.flux='{args.flux}'",
                                                f"numerics.integrator='{args.integrator}'",
                                                f"numerics.geometry_update='{update}'",
                                                f"numerics.substeps={m}",
                                                f"fluid.surface_tension={args.surface_tension}",
                                                *args.overrides])
        dx = SPACING
        centres, radii = cubic_lattice(args.n, dx, KERNEL_RATIO, jitter=0.05,
                                       seed=1)
        state = fluid_state(centres, radii, config.fluid.density, np.zeros_like(centres))
        steps = -(-args.steps // m)
        rk_steps[label] = steps * m
        results[label] = _run(config, state, steps, dx)
    labels = [c[0] for c in columns]
    n = args.n ** 3
    print(f"fvpm solver benchmark: {n} particles ({args.n}³ block, r/Δx = 1.2, "
          f"jitter 0.05 Δx), {args.integrator}, order {args.order}, flux {args.flux}, "
          f"γ = {args.surface_tension} N/m, {numba.get_num_threads()} numba threads; "
          "per particle and Runge–Kutta step")

    def row(name, values, fmt):
        print(f"{name:<22}" + "".join(f"{v:>{14}{fmt}}" for v in values))

    ps = {u: n * rk_steps[u] for u in labels}
    print(f"{'µs / particle-step':<22}" + "".join(f"{u:>14}" for u in labels))
    for part in PARTS:
        row(part, [results[u][1].get(part, 0.0) / ps[u] * 1e6 for u in labels], ".1f")
    row("other", [(results[u][0] - sum(results[u][1].values())) / ps[u] * 1e6 for u in labels],
        ".1f")
    row("step total", [results[u][0] / ps[u] * 1e6 for u in labels], ".1f")
    row("one geometry", [results[u][2] / n * 1e6 for u in labels], ".1f")
    row("step / geometry", [results[u][0] / rk_steps[u] / results[u][2] for u in labels], ".2f")
    # geometries per Runge–Kutta step: 1/m (mid-step, sub-cycle m), one per stage (every-stage)
    per_step = {label: (1.0 / m if update == GEOMETRY_UPDATES[0]
                        else (2 if args.integrator == "ssp-rk2" else 3))
                for label, update, m in columns}
    in_step = {u: sum(results[u][1].get(k, 0.0) for k in GEOMETRY_PARTS)
               / (rk_steps[u] * per_step[u]) for u in labels}
    row("step / one in-step geo", [results[u][0] / rk_steps[u] / in_step[u] for u in labels],
        ".2f")
    row("particle-steps / s", [ps[u] / results[u][0] for u in labels], ",.0f")
    return 0


if __name__ == "__main__":
    sys.exit(main())
