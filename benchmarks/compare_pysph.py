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
3. fvpm's own dam break of the same problem: SPHERIC Test 2 as PySPH sets it up (a water
   column 1.228 × 1.0 × 0.55 m against the back wall of a 3.22 × 1.0 × 1.0 m tank, open at
   the top), the same spacing Δx, r = 1.3 Δx, the same sound speed c0 = 10 √(2 g 0.55) and
   hydrostatic start, written as a scene (``[[wall]] kind = "box"``) and stepped with the
   defaults of fvpm's wall cases (Rusanov flux). fvpm's walls are half-spaces, so PySPH's
   obstacle block (a non-convex solid) is left out: fvpm steps the fluid alone, PySPH its
   fluid among boundary and obstacle particles. Besides the cost per step, each code's
   first time step gives the steps and the time it needs to reach the same end time
   (``--t-end``): PySPH's Δt = 0.25 h/(1.1 c0) of ``dam_break_3d`` (its adaptive step
   starts there), fvpm's from its own CFL limit.

Both run on ``--threads`` cores (PySPH with --openmp when > 1, fvpm's numba threads). The
table gives particles, neighbours of an interior particle, steps, wall time, particle-steps
per second (PySPH counted over all its particles, and over the fluid alone), peak resident
memory and the ratio of the costs per particle-step.

With ``--drop`` the script runs, instead, the 3-D static drop of issue #8 (the time to a
Laplace pressure within 2 % of 2γ/R) at each of ``--drop-resolutions`` R/Δx (default 4 6),
each run in its own process on ``--threads`` cores:

* fvpm's ``static-drop`` case (``fvpm.cases.static_drop``, its default surface energy, one
  resolution; timed after a warm-up run of a few steps at the same resolution, so that kernel
  compilation and loading are excluded; its output and per-step measurements are included);
* PySPH's ``benchmarks/pysph_drop.py``: the same drop in an outer phase of equal density and
  viscosity filling a periodic box of side ``--drop-box`` × R (PySPH's surface-tension models
  need the outer phase, fvpm's free surface does not), with the surface-tension model
  ``--drop-scheme`` (default ``adami``: Adami, Hu & Adams 2010, the smallest error of
  PySPH's 3-D models at R/Δx = 6, though with the largest spurious currents; ``tvf``,
  Morris' CSF in the transport-velocity formulation, has the smallest currents); its time
  loop is timed, set-up and code generation excluded.

The table gives particles (PySPH: drop/total), steps, wall time, µs per particle-step, peak
memory, the Laplace error Δp/(2γ/R) − 1 and the capillary number of the spurious currents,
both averaged over the last third of the run; each code's time to answer is the wall time of
its coarsest resolution with |error| < 2 %, and their ratio when both reach it. On one core
the default 4 6 takes about 9 minutes (PySPH's R/Δx = 6 run about 5 of them); R/Δx = 8 would
add about 20 (estimated: both codes' cost grows as (R/Δx)⁴, particles times steps).

Compare numbers only within one run: the machine may be shared.

Run:  python benchmarks/compare_pysph.py [--dx 0.05] [--steps 20] [--threads 1]
                                         [--t-end 1.0] [--venv .venv-pysph]
      python benchmarks/compare_pysph.py --drop [--drop-resolutions 4 6]
                                         [--drop-scheme adami] [--drop-box 4] [--threads 1]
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

#: SPHERIC Test 2 as PySPH's dam_break_3d builds it (pysph.examples._db_geometry): tank and
#: water column [m], gravity [m/s²]; its sound speed is 10 × the largest speed √(2 g H).
TANK = (3.22, 1.0, 1.0)
COLUMN = (1.228, 1.0, 0.55)
GRAVITY = 9.81
SOUND_SPEED = 10.0 * (2.0 * GRAVITY * COLUMN[2]) ** 0.5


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


def pysph_time_step(dx: float) -> float:
    """The first (and largest) time step of PySPH's dam_break_3d: 0.25 h0/(1.1 c0)."""
    return 0.25 * (SUPPORT / 2.0) * dx / (1.1 * SOUND_SPEED)


DAM_BREAK_SCENE = """
[case]
name = "spheric-dam-break"
[fluid]
density = 1000.0
sound_speed = {c0!r}
viscosity = 1.0e-3
gravity = [0.0, 0.0, {gz!r}]
[numerics]
flux = "rusanov"
[run]
t_end = 1.0
[initial]
pressure = "hydrostatic"
surface_height = {height!r}
[[body]]
shape = "box"
centre = {centre!r}
size = {size!r}
spacing = {dx!r}
kernel_ratio = {ratio!r}
[[wall]]
kind = "box"
lower = [0.0, 0.0, 0.0]
upper = {tank!r}
faces = "-x +x -y +y -z"
contact_angle = 90.0
slip = "free"
"""


def _timed_steps(model, state, steps: int):
    """Wall time of ``steps`` steps after one warm-up step, and the first step's Δt."""
    ev = model.evaluate(state)
    dt0 = model.time_step(state, ev)
    state, ev = model.advance(state, dt0)                              # warm-up
    clock = time.perf_counter()
    for _ in range(steps):
        state, ev = model.advance(state, model.time_step(state, ev))
        state = model.in_spatial_order(model.wrap(state))
    return time.perf_counter() - clock, dt0


def fvpm_dam_break_child(dx: float, steps: int, threads: int) -> dict:
    import numba

    from fvpm.cases import load_case_config
    from fvpm.scene import scene_state
    from fvpm.solver import Model

    numba.set_num_threads(threads)
    # the box body is filled on fvpm's own lattice at spacing Δx (5500 particles at
    # Δx = 0.05 m, against PySPH's 5016 fluid particles; the table shows both counts)
    text = DAM_BREAK_SCENE.format(
        c0=SOUND_SPEED, gz=-GRAVITY, height=COLUMN[2], dx=dx, ratio=SUPPORT / 2.0,
        centre=[0.5 * c for c in COLUMN], size=list(COLUMN), tank=list(TANK))
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "spheric-dam-break.toml"
        path.write_text(text, encoding="utf-8")
        config = load_case_config(str(path))
    state, domain, spacing = scene_state(config)
    model = Model(config, domain, reference_spacing=spacing)
    wall, dt0 = _timed_steps(model, model.prepare(state), steps)
    return {"particles": len(state.radii), "wall": wall, "dt": dt0,
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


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
    wall, _ = _timed_steps(model, state, steps)
    return {"particles": len(radii), "wall": wall,
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def fvpm_drop_child(n: int, threads: int) -> dict:
    """fvpm's static-drop case at R/Δx = n, default surface energy, timed: the case's own
    run of one resolution (fvpm.cases.static_drop), after a warm-up run of a few steps at the
    same resolution (kernel compilation and cache loading excluded)."""
    import numba

    from fvpm.cases import load_case_config, static_drop

    numba.set_num_threads(threads)
    config = load_case_config(static_drop.NAME, [f"case.resolutions=[{n}]"])
    energy = config.numerics.surface_tension_correction
    warm = load_case_config(static_drop.NAME, [f"case.resolutions=[{n}]", "run.t_end=2.0e-5",
                                               "case.average_from=0.0"])
    with tempfile.TemporaryDirectory() as tmp:
        static_drop._one(warm, Path(tmp) / "warm", n, energy, "warm-up")
        clock = time.perf_counter()
        res = static_drop._one(config, Path(tmp) / "run", n, energy,
                               f"{static_drop.NAME} R/dx={n} ({energy})")
        wall = time.perf_counter() - clock
        rows = (Path(tmp) / "run" / "diagnostics.csv").read_text().splitlines()
    header = rows[0].split(",")
    steps = int(float(rows[-1].split(",")[header.index("step")]))
    return {"code": "fvpm", "resolution": n, "particles": res["particles"], "steps": steps,
            "wall": wall, "laplace_error": res["laplace_error"],
            "pressure_jump": res["pressure_jump_Pa"], "radius": res["radius_m"],
            "capillary_number": res["capillary_number"], "energy": energy,
            "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def _child(args, kind: str, value) -> dict:
    out = subprocess.run([sys.executable, __file__, kind, str(value), "--steps",
                          str(args.steps), "--threads", str(args.threads)],
                         capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"fvpm child {kind} failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


TARGET = 0.02        # |Laplace error| of the drop's "time to answer"


def _drop_env(threads: int, path: str) -> dict:
    return {"OMP_NUM_THREADS": str(threads), "NUMBA_NUM_THREADS": str(threads),
            "PATH": path + ":/usr/bin:/bin"}


def run_pysph_drop(python: Path, n: int, scheme: str, box: float, threads: int) -> dict:
    """benchmarks/pysph_drop.py at R/Δx = n in PySPH's venv; its last stdout line."""
    cmd = [str(python), str(Path(__file__).with_name("pysph_drop.py")), "--resolution",
           str(n), "--scheme", scheme, "--box", str(box), "--threads", str(threads)]
    out = subprocess.run(cmd, capture_output=True, text=True,
                         env=_drop_env(threads, str(python.parent)))
    if out.returncode != 0:
        raise RuntimeError(f"PySPH drop failed:\n{out.stdout[-2000:]}\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def run_fvpm_drop(n: int, threads: int) -> dict:
    import os
    out = subprocess.run([sys.executable, __file__, "--fvpm-drop-child", str(n), "--threads",
                          str(threads)], capture_output=True, text=True,
                         env={**os.environ, **_drop_env(threads, os.environ.get("PATH", ""))})
    if out.returncode != 0:
        raise RuntimeError(f"fvpm drop child failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def drop_comparison(args) -> int:
    python = ensure_pysph(Path(args.venv).absolute())
    resolutions = sorted(args.drop_resolutions)
    runs = {"fvpm": [], "PySPH": []}
    for n in resolutions:
        for code in runs:
            print(f"running {code} drop at R/dx = {n}", file=sys.stderr, flush=True)
            runs[code].append(run_fvpm_drop(n, args.threads) if code == "fvpm" else
                              run_pysph_drop(python, n, args.drop_scheme, args.drop_box,
                                             args.threads))
    print(f"3-D static drop, R = 1 mm, γ = 0.072 N/m, t_end = 10 ms, {args.threads} thread(s); "
          f"fvpm: static-drop case, surface energy '{runs['fvpm'][0]['energy']}', free surface; "
          f"PySPH: scheme '{args.drop_scheme}', outer phase of equal density and viscosity "
          f"in a periodic box of side {args.drop_box:g} R")
    print(f"{'code':<7}{'R/dx':>5}{'particles':>14}{'steps':>7}{'wall [s]':>10}"
          f"{'µs/p-step':>11}{'peak MB':>9}{'Laplace err':>13}{'Ca':>9}")
    answer = {}
    for code, rows in runs.items():
        for r in rows:
            part = r["particles"]
            count = part["total"] if isinstance(part, dict) else part
            shown = f"{part['drop']}/{part['total']}" if isinstance(part, dict) else str(part)
            print(f"{code:<7}{r['resolution']:>5}{shown:>14}{r['steps']:>7}{r['wall']:>10.1f}"
                  f"{1e6 * r['wall'] / (count * r['steps']):>11.1f}{r['peak_mb']:>9.0f}"
                  f"{100 * r['laplace_error']:>12.2f}%{r['capillary_number']:>9.1e}")
        hit = [r for r in rows if abs(r["laplace_error"]) < TARGET]
        answer[code] = hit[0] if hit else None
    print("(PySPH particles: drop/total; µs per particle-step over all particles; "
          "Ca = μ max|u| / γ)")
    for code, r in answer.items():
        if r is None:
            errs = ", ".join(f"{100 * x['laplace_error']:+.1f} % at {x['resolution']}"
                             for x in runs[code])
            print(f"{code}: |Laplace error| < {100 * TARGET:g} % not reached up to R/dx = "
                  f"{resolutions[-1]} ({errs})")
        else:
            print(f"{code}: time to answer {r['wall']:.1f} s (R/dx = {r['resolution']}, "
                  f"error {100 * r['laplace_error']:+.2f} %)")
    if answer["fvpm"] is not None and answer["PySPH"] is not None:
        print(f"time to answer, fvpm / PySPH: {answer['fvpm']['wall'] / answer['PySPH']['wall']:.2f}")
    elif answer["fvpm"] is not None:
        last = runs["PySPH"][-1]
        print(f"time to answer, fvpm / PySPH < {answer['fvpm']['wall'] / last['wall']:.3f} "
              f"(fvpm's against PySPH's wall at R/dx = {last['resolution']}, which does not "
              "reach it)")
    return 0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dx", type=float, default=0.05, help="PySPH spacing [m] (default 0.05)")
    p.add_argument("--steps", type=int, default=20, help="timed steps of each code")
    p.add_argument("--threads", type=int, default=1, help="cores for each code (default 1)")
    p.add_argument("--t-end", type=float, default=1.0,
                   help="end time [s] of the time-to-solution column (default 1)")
    p.add_argument("--venv", default=".venv-pysph", help="PySPH's virtual environment")
    p.add_argument("--drop", action="store_true",
                   help="run the 3-D static-drop comparison instead of the dam break")
    p.add_argument("--drop-resolutions", type=int, nargs="+", default=[4, 6],
                   help="R/dx of the drop runs (default 4 6)")
    p.add_argument("--drop-scheme", default="adami",
                   choices=("morris", "tvf", "adami", "shadloo"),
                   help="PySPH's surface-tension model for the drop (default adami)")
    p.add_argument("--drop-box", type=float, default=4.0,
                   help="side of PySPH's periodic box over R (default 4)")
    p.add_argument("--fvpm-child", type=int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--fvpm-drop-child", type=int, default=None, help=argparse.SUPPRESS)
    p.add_argument("--fvpm-dam-break-child", type=float, default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.fvpm_child is not None:
        print(json.dumps(fvpm_child(args.fvpm_child, args.steps, args.threads)))
        return 0
    if args.fvpm_dam_break_child is not None:
        print(json.dumps(fvpm_dam_break_child(args.fvpm_dam_break_child, args.steps,
                                              args.threads)))
        return 0
    if args.fvpm_drop_child is not None:
        print(json.dumps(fvpm_drop_child(args.fvpm_drop_child, args.threads)))
        return 0
    if args.drop:
        return drop_comparison(args)
    python = ensure_pysph(Path(args.venv).absolute())
    sph = run_pysph(python, args.dx, args.steps, args.threads)
    n = max(2, round(sph["fluid"] ** (1.0 / 3.0)))
    block = _child(args, "--fvpm-child", n)
    dam = _child(args, "--fvpm-dam-break-child", args.dx)
    nb = interior_neighbours(SUPPORT)
    dt_sph = pysph_time_step(args.dx)
    rows = [
        ("PySPH dam_break_3d (all)", sph["particles"], sph["wall"], sph["peak_mb"], dt_sph),
        ("PySPH dam_break_3d (fluid)", sph["fluid"], sph["wall"], sph["peak_mb"], dt_sph),
        ("fvpm block, r = 1.3 dx", block["particles"], block["wall"], block["peak_mb"], None),
        ("fvpm dam break, r = 1.3 dx", dam["particles"], dam["wall"], dam["peak_mb"],
         dam["dt"]),
    ]
    print(f"{args.threads} thread(s), {args.steps} steps each, dx = {args.dx} m, c0 = "
          f"{SOUND_SPEED:.2f} m/s, interior neighbours {nb} (support {SUPPORT} dx)")
    print(f"{'code / problem':<30}{'particles':>10}{'wall [s]':>10}{'p-steps/s':>12}"
          f"{'µs/p-step':>11}{'peak MB':>9}{'dt [s]':>10}{'steps':>8}{'to t_end [s]':>14}")
    cost, finish = {}, {}
    for name, count, wall, peak, dt in rows:
        rate = count * args.steps / wall
        cost[name] = 1e6 / rate
        line = f"{name:<30}{count:>10}{wall:>10.2f}{rate:>12,.0f}{cost[name]:>11.1f}{peak:>9.0f}"
        if dt is not None:
            n_steps = args.t_end / dt
            finish[name] = n_steps * wall / args.steps
            line += f"{dt:>10.2e}{n_steps:>8.0f}{finish[name]:>14.0f}"
        print(line)
    for name in ("fvpm block, r = 1.3 dx", "fvpm dam break, r = 1.3 dx"):
        f = cost[name]
        print(f"{name}: fvpm / PySPH cost per particle-step "
              f"{f / cost['PySPH dam_break_3d (all)']:.1f} (all PySPH particles), "
              f"{f / cost['PySPH dam_break_3d (fluid)']:.1f} (fluid only)")
    print(f"time to t = {args.t_end} s of the dam break (first-step Δt, no output), fvpm / "
          f"PySPH: {finish['fvpm dam break, r = 1.3 dx'] / finish['PySPH dam_break_3d (all)']:.1f}"
          " (fvpm without PySPH's obstacle)")
    print("3-D drop: run with --drop (fvpm's static drop against PySPH's benchmarks/"
          "pysph_drop.py, the time to a Laplace pressure within 2 %)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
