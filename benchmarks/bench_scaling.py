"""Scaling of the FVPM time step with the number of particles: time per particle-step and peak
memory per particle at N ≈ 10³, 10⁴, 10⁵.

Each size runs in its own process (so that its peak resident memory is its own): a cubic
block of n³ water particles (spacing 0.25 mm, r/Δx = 1.2, jitter 0.05 Δx: 56 neighbours in
the bulk), compiled and warmed up by one step, then ``--steps`` time steps exactly as the time
loop takes them (step, wrap, time-step limit, spatial re-sort), with the default scheme
(mid-step geometry, order 2, AUSM+-up, SSP-RK3). Printed per size: particles, mean
neighbours, µs per particle-step, peak resident memory of the process, and the memory above
the same process's resident memory before the particles were made, per particle. A flat µs
column means O(N). The machine is shared and noisy: compare numbers only within one run.

Run:  python benchmarks/bench_scaling.py [--sizes 10 22 46] [--steps 2]
"""

import argparse
import json
import resource
import subprocess
import sys
import time

SPACING = 2.5e-4     # particle spacing [m] of the water block


def _rss_mb() -> float:
    """Peak resident memory of this process so far [MB] (Linux reports kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _current_rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        pages = int(fh.read().split()[1])
    return pages * resource.getpagesize() / 2 ** 20


def child(n: int, steps: int) -> dict:
    import numpy as np

    from fvpm.cases import load_case_config
    from fvpm.solver import fluid_state
    from fvpm.particles import cubic_lattice
    from fvpm.solver import Model

    config = load_case_config("free-drop")
    dx = SPACING
    small = cubic_lattice(4, dx, 1.2, jitter=0.05, seed=1)      # compile before measuring
    model = Model(config, reference_spacing=dx)
    s = model.prepare(fluid_state(*small, config.fluid.density, np.zeros_like(small[0])))
    model.advance(s, model.time_step(s, model.evaluate(s)))
    base = _current_rss_mb()
    centres, radii = cubic_lattice(n, dx, 1.2, jitter=0.05, seed=1)
    state = model.prepare(fluid_state(centres, radii, config.fluid.density,
                                      np.zeros_like(centres)))
    ev = model.evaluate(state)
    neighbours = float(ev.geometry.neighbour_count.mean())
    state, ev = model.advance(state, model.time_step(state, ev))
    clock = time.perf_counter()
    for _ in range(steps):
        state, ev = model.advance(state, model.time_step(state, ev))
        state = model.in_spatial_order(model.wrap(state))
    wall = time.perf_counter() - clock
    peak = _rss_mb()
    return {"particles": len(radii), "neighbours": neighbours,
            "us_per_particle_step": wall / (steps * len(radii)) * 1e6,
            "peak_rss_mb": peak, "kb_per_particle": (peak - base) * 1024.0 / len(radii)}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[10, 22, 46],
                   help="block edges n (N = n³), default 10 22 46")
    p.add_argument("--steps", type=int, default=2, help="timed steps per size (default 2)")
    p.add_argument("--child", type=int, default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child is not None:
        print(json.dumps(child(args.child, args.steps)))
        return 0
    print(f"{'particles':>10}{'neighbours':>12}{'µs/particle-step':>18}{'peak RSS [MB]':>15}"
          f"{'kB/particle':>13}")
    for n in args.sizes:
        out = subprocess.run([sys.executable, __file__, "--child", str(n), "--steps",
                              str(args.steps)], capture_output=True, text=True, check=True)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"{r['particles']:>10}{r['neighbours']:>12.1f}{r['us_per_particle_step']:>18.1f}"
              f"{r['peak_rss_mb']:>15.0f}{r['kb_per_particle']:>13.1f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
