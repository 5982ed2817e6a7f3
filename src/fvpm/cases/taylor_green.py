"""`taylor-green`: the 2-D Taylor–Green vortex in a periodic box, at three resolutions.

u = U sin(kx) cos(ky), v = −U cos(kx) sin(ky), w = 0, p = ρ0 U²/4 (cos 2kx + cos 2ky), k = 2π/L,
is an exact solution of the incompressible Navier–Stokes equations whose kinetic energy decays
as E(t) = E(0) exp(−4 ν k² t) (velocity ∝ exp(−2νk²t), since ∇²u = −2k² u). The box is periodic
in x and y (period L) and in z (a slab of ``layers`` particle layers, the flow being 2-D).
The measured decay rate λ = −ln(E(t_end)/E(0))/t_end is compared with 4νk² at each
resolution, and the observed order of convergence of its relative error is reported. The
weakly compressible scheme adds an O(Ma²) error (Ma = U/a), which bounds the convergence from
below: keep it well under the spatial error of the finest resolution.

Particles: ALE shifting (numerics.ale = 0.15, :mod:`fvpm.solver.shifting`) on a lattice jittered
by 5 % of Δx, r/Δx = 1.1, to t = 1 L/U. Lagrangian particles (ale = 0) are stretched at the
hyperbolic points of the vortex array until holes open between the balls, at t ≈ 0.09 L/U for
r/Δx = 1 and 0.135 L/U for 1.2 (measured at n = 16): free surface appears inside the periodic
box, the pressure jumps and the energy then decays several times too fast. The shift keeps the
particles regular; it needs a seed to rearrange a perfect lattice (without the jitter holes
still open at n = 24, t ≈ 0.14–0.28 L/U), and a coverage margin (at r/Δx = 1 the shifted,
disordered particles open small holes). Each resolution reports the time of its first hole
(null if none) and the largest free-surface area in the box.

Limiter: none (numerics.limiter = "none", the unlimited reconstruction). The flow is smooth,
and a limiter only clips its extrema: measured at n = 16, 24, 32 on the earlier Lagrangian
set-up (r/Δx = 1, t_end = 0.08 L/U; `--set numerics.ale=0 --set case.jitter=0 --set
case.kernel_ratio=1 --set run.t_end=0.08`, with and without `--set
numerics.limiter=van-albada`), the decay-rate error is 22.9, 6.5, 2.5 % without a limiter
against 46.1, 14.4, 6.0 % with van Albada (orders 3.1–3.3 and 2.9–3.0), and the inviscid
kinetic energy lost to t = 0.08 at n = 32 is 0.41 % against 0.85 % (benchmarks/
dissipation_scan.py as it was then). With the ALE set-up the inviscid vortex at n = 32 loses
0.45 % to t = 0.1 L/U (0.74 % with κ = 0 and ale = 0.1).

Reconstruction: κ = 1/2 (numerics.kappa, the unlimited κ-scheme, fvpm.solver.rhs), which halves
the decay-rate error against κ = 0. Measured to t = 1 L/U at n = 16, 24, 32: 28.4, 8.32, 3.38 %
with κ = 0 and ale = 0.1 (the case's set-up before), 13.8, 3.90, 1.54 % with κ = 1/2 and the
same shift, but with holes (largest free-surface area 7e-6, 5e-9, 1.5e-8 L², first at t = 0.54,
0.42, 0.24 L/U: the less damped particles are less regular); κ = 1/3 gave 18.6 and 5.35 % at
n = 16, 24, with a hole at n = 24. With ale = 0.15 and κ = 1/2 (the defaults): 14.2, 4.06,
1.60 % (orders 3.08, 3.24), no hole at any resolution, the eq-4 volume within 8.2e-5 of the
geometric one (`fvpm run taylor-green --set "case.resolutions=[16,24,32]"`).
"""

from pathlib import Path

import numpy as np

from fvpm.cases.common import (
    conservation_results,
    rewrite_summary,
    run_with_output,
)
from fvpm.domain import Domain
from fvpm.fluxes import density as tait_density
from fvpm.particles import cubic_lattice
from fvpm.solver import fluid_state

NAME = "taylor-green"
DESCRIPTION = "2-D Taylor–Green vortex in a periodic box: energy decay rate and its order"
_POS = (lambda v: v > 0.0, "> 0")
PARAMS = {
    "length": (1.0, float, *_POS, "m", "period L of the vortex array and of the box"),
    "velocity": (1.0, float, *_POS, "m/s", "velocity amplitude U"),
    "resolutions": ([12, 16, 24], "intlist", lambda v: all(n >= 4 for n in v),
                    "integers >= 4", "-", "particles per period L, one run each"),
    "layers": (5, int, lambda v: v >= 5, ">= 5 (the z period must be >= 4 kernel radii)",
               "-", "particle layers of the periodic slab in z"),
    "kernel_ratio": (1.1, float, lambda v: 0.87 <= v <= 1.25, "in [0.87, 1.25]", "-",
                     "kernel radius over lattice spacing, r/Δx"),
    "jitter": (0.05, float, lambda v: 0.0 <= v <= 0.15, "in [0, 0.15]", "-",
               "random displacement of the lattice points, a fraction of Δx in each "
               "coordinate (seeded)"),
}
BASE = {
    "fluid": {"density": 1000.0, "sound_speed": 20.0, "viscosity": 10.0},
    "numerics": {"limiter": "none", "kappa": 0.5, "ale": 0.15},
    "run": {"t_end": 1.0, "output_interval": 0.02, "snapshot_interval": 0.25},
}


def initial_state(config, n):
    """Particles of resolution n (Δx = L/n) with the exact Taylor–Green fields."""
    length, u0 = config.param("length"), config.param("velocity")
    layers = config.param("layers")
    dx = length / n
    c, r = cubic_lattice(max(n, layers), dx, config.param("kernel_ratio"),
                         jitter=config.param("jitter"))
    keep = (c[:, 0] < length - 0.5 * dx) & (c[:, 1] < length - 0.5 * dx) & \
           (c[:, 2] < layers * dx - 0.5 * dx)
    c, r = c[keep] + 0.5 * dx, r[keep]
    k = 2.0 * np.pi / length
    x, y = c[:, 0], c[:, 1]
    vel = np.stack([u0 * np.sin(k * x) * np.cos(k * y), -u0 * np.cos(k * x) * np.sin(k * y),
                    np.zeros_like(x)], axis=1)
    f = config.fluid
    p = 0.25 * f.density * u0 * u0 * (np.cos(2 * k * x) + np.cos(2 * k * y))
    rho = tait_density(p, f.density, f.sound_speed, f.tait_exponent)
    domain = Domain.from_box([length, length, layers * dx])
    return fluid_state(c, r, rho, vel, domain), domain


def run(config, out_dir: Path) -> dict:
    out_dir = Path(out_dir)
    length = config.param("length")
    nu = config.fluid.viscosity / config.fluid.density
    rate = 4.0 * nu * (2.0 * np.pi / length) ** 2
    resolutions = sorted(config.param("resolutions"))
    table = []
    energy_curves = {}
    for n in resolutions:
        state, domain = initial_state(config, n)
        folder = out_dir if n == resolutions[-1] else out_dir / f"n{n}"

        def analyse(final, ev, rows, model, n=n):
            e0, e1 = rows[0]["kinetic_energy"], rows[-1]["kinetic_energy"]
            lam = -np.log(e1 / e0) / final.t
            holes = [r["t"] for r in rows if r["free_surface_area"] > 0.0]
            hole_area = max(r["free_surface_area"] for r in rows)
            row = {"n": n, "particles": len(state.radii), "dx": length / n,
                   "decay_rate": lam,
                   # an inviscid run (ν = 0, benchmarks/dissipation_scan.py) has no reference
                   "decay_rate_error": abs(lam / rate - 1.0) if rate > 0.0 else None,
                   "first_hole_time": holes[0] if holes else None,
                   "free_surface_area_max": hole_area}
            row.update(conservation_results(rows))
            return row, {"decay_rate": rate}

        out = run_with_output(config, folder, state, analyse, domain=domain,
                              name=f"{NAME} n={n}")
        table.append(out["results"])
        energy_curves[n] = [(r["t"], r["kinetic_energy"]) for r in out["rows"]]
    orders = []
    pairs = zip(table[:-1], table[1:]) if rate > 0.0 else ()     # no order without viscosity
    for a, b in pairs:
        orders.append(float(np.log(a["decay_rate_error"] / b["decay_rate_error"])
                            / np.log(b["n"] / a["n"])))
    results = {"resolutions": table, "observed_orders": orders, "t_end": config.run.t_end,
               "mach_number": config.param("velocity") / config.fluid.sound_speed}
    refs = {"decay_rate": rate, "order_min": 1.5 if config.numerics.order == 2 else 0.8,
            "length": length, "velocity": config.param("velocity")}
    _plot(out_dir / "energy_decay.png", energy_curves, rate)
    rewrite_summary(out_dir, results, refs)
    return {"case": NAME, "results": results, "references": refs}


def _plot(path, curves, rate):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for n, pts in curves.items():
        t, e = np.array(pts).T
        ax.plot(t, e / e[0], label=f"FVPM n = {n}")
    t = np.array(next(iter(curves.values())))[:, 0]
    ax.plot(t, np.exp(-rate * t), "k--", label="exact exp(−4νk²t)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("E(t)/E(0)")
    ax.legend()
    ax.set_title("Taylor–Green vortex: kinetic energy")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
