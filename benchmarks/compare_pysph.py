"""fvpm against PySPH's weakly compressible SPH (WCSPH), in one invocation, on this machine.

PySPH is installed into its own virtual environment (``--venv``, default ``.venv-pysph``;
``pip install pysph`` compiles for a few minutes the first time); it is never a dependency
of fvpm. The script then runs, one after the other and each in its own process (so that each
peak memory is its own):

1. PySPH's 3-D dam break (``pysph run dam_break_3d``: WCSPH scheme, Wendland quintic kernel,
   h = 1.3 Δx, EPEC integrator, fluid, boundary and obstacle particles) at spacing ``--dx``
   for ``--steps`` steps, output disabled; its own log gives the particle counts and the run
   time (setup and code generation excluded).
2. fvpm's time step on a block of water with as many particles as PySPH's fluid and the same
   neighbour count: kernel radius r = 1.3 Δx, so that balls overlap exactly when SPH
   particles are within the kernel support 2h = 2.6 Δx (the default fvpm scheme: mid-step
   exact geometry, second order, AUSM+-up, SSP-RK3), after a warm-up step (compilation
   excluded).

Both run on ``--threads`` cores (PySPH with --openmp when > 1, fvpm's numba threads). The
table gives particles, neighbours of an interior particle, steps, wall time, particle-steps
per second (PySPH counted over all its particles, and over the fluid alone), peak resident
memory and the ratio of the costs per particle-step.

Not compared yet: fvpm's own dam break needs solid walls (not in fvpm yet); and PySPH ships
surface-tension examples in 2-D only, so the 3-D drop comparison needs a PySPH setup written
for it. Compare numbers only within one run: the machine may be shared.

Run:  python benchmarks/compare_pysph.py [--dx 0.05] [--steps 20] [--threads 1]
                                         [--venv .venv-pysph]
"""

import argparse
import json
import re
import resource
import subprocess
import sys
import tempfile
import time
import venv
from pathlib import Path

SUPPORT = 2.6        # kernel support of PySPH's dam_break_3d in units of Δx (2h, h = 1.3 Δx)

SPACING = 2.5e-4     # particle spacing [m] of the water block


def interior_neighbours(reach: float) -> int:
    """Points of a cubic lattice (spacing 1) within distance < reach of a lattice point."""
    import numpy as np
    k = int(np.ceil(reach))
    g = np.arange(-k, k + 1)
    d2 = (g[:, None, None] ** 2 + g[None, :, None] ** 2 + g[None, None, :] ** 2).ravel()
    return int(np.count_nonzero((d2 > 0) & (d2 < reach * reach)))


def ensure_pysph(path: Path) -> Path:
    """The venv's python, with PySPH installed (installed now if missing)."""
    python = path / "bin" / "python"
    if not python.exists():
        print(f"creating {path} for PySPH", file=sys.stderr, flush=True)
        venv.create(path, with_pip=True)
    probe = subprocess.run([str(python), "-c", "import pysph"], capture_output=True)
    if probe.returncode != 0:
        print("installing PySPH (compiles for a few minutes)", file=sys.stderr, flush=True)
        subprocess.run([str(python), "-m", "pip", "install", "-q", "pysph"], check=True)
    return python


def run_pysph(python: Path, dx: float, steps: int, threads: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [str(python), "-m", "pysph.tools.cli", "run", "dam_break_3d", "--dx", str(dx),
               "--max-steps", str(steps), "--disable-output", "-d", tmp,
               "--openmp" if threads > 1 else "--no-openmp"]
        env = {"OMP_NUM_THREADS": str(threads), "PATH": str(python.parent) + ":/usr/bin:/bin"}
        out = subprocess.run(cmd, capture_output=True, text=True, env=env)
        if out.returncode != 0:
            raise RuntimeError(f"PySPH failed:\n{out.stdout[-2000:]}\n{out.stderr[-2000:]}")
    text = out.stdout
    run = float(re.search(r"Run took: ([0-9.eE+-]+) secs", text).group(1))
    total = int(re.search(r"Total: (\d+)", text).group(1))
    fluid = int(re.search(r"fluid: (\d+)", text).group(1))
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    return {"particles": total, "fluid": fluid, "wall": run, "peak_mb": peak}


def fvpm_child(n: int, steps: int, threads: int) -> dict:
    import numba
    import numpy as np

    from fvpm.cases import load_case_config
    from fvpm.solver import fluid_state
    from fvpm.particles import cubic_lattice
    from fvpm.solver import Model

    numba.set_num_threads(threads)
    config = load_case_config("free-drop")
    dx = SPACING
    centres, radii = cubic_lattice(n, dx, SUPPORT / 2.0, jitter=0.05, seed=1)
    model = Model(config, reference_spacing=dx)
    state = model.prepare(fluid_state(centres, radii, config.fluid.density,
                                      np.zeros_like(centres)))
    ev = model.evaluate(state)
    state, ev = model.advance(state, model.time_step(state, ev))      # warm-up
    clock = time.perf_counter()
    for _ in range(steps):
        state, ev = model.advance(state, model.time_step(state, ev))
        state = model.in_spatial_order(model.wrap(state))
    wall = time.perf_counter() - clock
    return {"particles": len(radii), "wall": wall,
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dx", type=float, default=0.05, help="PySPH spacing [m] (default 0.05)")
    p.add_argument("--steps", type=int, default=20, help="timed steps of each code")
    p.add_argument("--threads", type=int, default=1, help="cores for each code (default 1)")
    p.add_argument("--venv", default=".venv-pysph", help="PySPH's virtual environment")
    p.add_argument("--fvpm-child", type=int, default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.fvpm_child is not None:
        print(json.dumps(fvpm_child(args.fvpm_child, args.steps, args.threads)))
        return 0
    python = ensure_pysph(Path(args.venv).absolute())
    sph = run_pysph(python, args.dx, args.steps, args.threads)
    n = max(2, round(sph["fluid"] ** (1.0 / 3.0)))
    out = subprocess.run([sys.executable, __file__, "--fvpm-child", str(n), "--steps",
                          str(args.steps), "--threads", str(args.threads)],
                         capture_output=True, text=True, check=True)
    fv = json.loads(out.stdout.strip().splitlines()[-1])
    nb = interior_neighbours(SUPPORT)
    rows = [
        ("PySPH dam_break_3d (all)", sph["particles"], sph["wall"], sph["peak_mb"]),
        ("PySPH dam_break_3d (fluid)", sph["fluid"], sph["wall"], sph["peak_mb"]),
        ("fvpm block, r = 1.3 dx", fv["particles"], fv["wall"], fv["peak_mb"]),
    ]
    print(f"{args.threads} thread(s), {args.steps} steps each, interior neighbours {nb} "
          f"(support {SUPPORT} dx)")
    print(f"{'code / problem':<30}{'particles':>10}{'wall [s]':>10}{'p-steps/s':>12}"
          f"{'µs/p-step':>11}{'peak MB':>9}")
    cost = {}
    for name, count, wall, peak in rows:
        rate = count * args.steps / wall
        cost[name] = 1e6 / rate
        print(f"{name:<30}{count:>10}{wall:>10.2f}{rate:>12,.0f}{cost[name]:>11.1f}{peak:>9.0f}")
    f = cost["fvpm block, r = 1.3 dx"]
    print(f"fvpm / PySPH cost per particle-step: {f / cost['PySPH dam_break_3d (all)']:.1f} "
          f"(all PySPH particles), {f / cost['PySPH dam_break_3d (fluid)']:.1f} (fluid only)")
    print("dam break with fvpm: needs solid walls (not yet in fvpm); 3-D drop: PySPH ships "
          "2-D surface-tension examples only")
    return 0


if __name__ == "__main__":
    sys.exit(main())
