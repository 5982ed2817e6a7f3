"""`static-drop`: a spherical drop at rest, at three resolutions (paper §IV, docs/method.md §9).

A ball of water cut from a cubic lattice (R/Δx = 4, 6, 8 by default), no gravity, surface
tension γ. The interior pressure must settle at the Young–Laplace jump Δp = 2γ/R; the residual
velocities ("spurious currents") are reported as the capillary number Ca = μ |u|max / γ.
The drop starts from a lattice, not from equilibrium, so it rings; a viscosity larger than
water's (default μ = 0.05 Pa s: the n = 2 mode decays in R²/(5ν) = 4 ms for R = 1 mm) damps
the ringing without changing the equilibrium, which does not depend on μ. The numerical sound
speed a = 2.5 m/s keeps Δp/(ρ0 a²) ≈ 2 %. Δp, R and Ca are averaged over
the last third of the run. R is the radius of the sphere of the same volume as the union of
the balls (Σ V_i). Each resolution is run with each surface energy of
numerics.surface_tension_correction ("paper": eq 29's factor; "none"), the configured one
first.

Each run also reports the dilation stiffness S of its final arrangement
(:func:`fvpm.surface_tension.dilation_stiffness`: the union's dA/dV under a dilation of the
centres over a sphere's 2/R) and the Laplace error c S − 1 that the virial of a uniformly
pressurised drop predicts for the factor c used (1 for "none"): the difference from the
measured error is what the pressure field's non-uniformity and the averaging add.
"""

from pathlib import Path

import numpy as np

from fvpm.cases.common import (
    ENERGY_LABELS,
    StepRecorder,
    conservation_results,
    drop_measurements,
    rewrite_summary,
    run_with_output,
    with_correction,
)
from fvpm.options import PAPER, SURFACE_ENERGIES
from fvpm.particles import lattice_ball
from fvpm.solver import fluid_state
from fvpm.surface_tension import correction_factor, dilation_stiffness

NAME = "static-drop"
DESCRIPTION = "drop at rest at three resolutions: Laplace pressure 2γ/R, spurious currents"
_POS = (lambda v: v > 0.0, "> 0")
PARAMS = {
    "drop_radius": (1.0e-3, float, *_POS, "m", "radius R of the drop"),
    "resolutions": ([4, 6, 8], "intlist", lambda v: all(n >= 2 for n in v), "integers >= 2", "-",
                    "resolutions R/Δx, one run each"),
    "kernel_ratio": (1.2, float, lambda v: 0.87 <= v <= 2.0, "in [0.87, 2]", "-",
                     "kernel radius over lattice spacing, r/Δx"),
    "average_from": (2.0 / 3.0, float, lambda v: 0.0 <= v < 1.0, "in [0, 1)", "-",
                     "results are averaged from this fraction of t_end on"),
}
BASE = {
    "fluid": {"surface_tension": 0.072, "viscosity": 0.05, "sound_speed": 2.5},
    "run": {"t_end": 0.01, "output_interval": 5.0e-4, "snapshot_interval": 5.0e-3},
}


def _one(config, out_dir, n, correction, name):
    cfg = with_correction(config, correction)
    radius = config.param("drop_radius")
    dx = radius / n
    pos, radii = lattice_ball(radius, dx, config.param("kernel_ratio"))
    state = fluid_state(pos, radii, config.fluid.density, np.zeros_like(pos))
    gamma, mu = config.fluid.surface_tension, config.fluid.viscosity
    t_avg = config.param("average_from") * config.run.t_end
    recorder = StepRecorder(
        lambda s, ev, step: drop_measurements(s, ev, gamma) if s.t >= t_avg else None)

    def analyse(final, ev, rows, model):
        samples = recorder.rows
        dp = float(np.mean([x["pressure_jump"] for x in samples]))
        rad = float(np.mean([x["radius"] for x in samples]))
        laplace = 2.0 * gamma / rad
        # the Laplace error the surface energy must give on the final arrangement, by the
        # virial of a uniformly pressurised drop: Δp/(2γ/R) = c S (dilation_stiffness)
        stiffness = dilation_stiffness(final.positions, final.radii)
        first = np.zeros(1, dtype=np.int64)      # equal radii: one factor for every pair
        factor = (float(correction_factor(first, first, final.radii, dx)[0])
                  if correction == PAPER else 1.0)
        res = {"resolution": n, "particles": len(radii), "correction": correction,
               "pressure_jump_Pa": dp, "radius_m": rad, "young_laplace_Pa": laplace,
               "laplace_error": dp / laplace - 1.0,
               "dilation_stiffness": stiffness, "correction_factor": factor,
               "laplace_error_virial": factor * stiffness - 1.0,
               "capillary_number": float(mu * np.mean([x["max_speed"] for x in samples]) / gamma)}
        res.update(conservation_results(rows))
        return res, {"young_laplace_Pa": laplace}

    out = run_with_output(cfg, out_dir, state, analyse, name=name, reference_spacing=dx,
                          on_step=recorder)
    return out["results"]


def run(config, out_dir: Path) -> dict:
    out_dir = Path(out_dir)
    resolutions = sorted(config.param("resolutions"))
    default = config.numerics.surface_tension_correction
    energies = [default] + [e for e in SURFACE_ENERGIES if e != default]
    table = []
    for n in resolutions:
        for corr in energies:
            top = n == resolutions[-1] and corr == default
            folder = out_dir if top else out_dir / f"n{n}_{corr}"
            table.append(_one(config, folder, n, corr, f"{NAME} R/dx={n} ({corr})"))
    results = {"runs": table, "surface_energy": default}
    for corr in energies:
        rows = [r for r in table if r["correction"] == corr]
        errs = [abs(r["laplace_error"]) for r in rows]
        results[f"observed_orders_{corr}"] = [
            float(np.log(a / b) / np.log(rb["resolution"] / ra["resolution"]))
            for a, b, ra, rb in zip(errs[:-1], errs[1:], rows[:-1], rows[1:])]
    _plot(out_dir / "laplace_error.png", table)
    refs = {"laplace_error_finest_max": 0.01}
    rewrite_summary(out_dir, results, refs)
    return {"case": NAME, "results": results, "references": refs}


def _plot(path, table):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for corr, style in zip(SURFACE_ENERGIES, ("o-", "s--")):
        rows = [r for r in table if r["correction"] == corr]
        ax.loglog([r["resolution"] for r in rows],
                  [max(abs(r["laplace_error"]), 1e-6) for r in rows], style,
                  label=ENERGY_LABELS[corr])
    ax.set_xlabel("R / Δx")
    ax.set_ylabel("|Δp / (2γ/R) − 1|")
    ax.set_title("Static drop: Laplace pressure error")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
