"""`cube-drop`: the levitating cubic drop of the paper's Fig. 2 (§V.A).

Water (γ = 0.072 N/m), particles of radius 0.183 mm placed uniformly at random in a cube of
2.75 mm, no gravity: surface tension alone must turn the cube into a sphere. Reported: the
final radius (radius of the sphere of the union volume Σ V_i; paper 1.73 mm), the mean
distance ⟨r⟩ of the free-surface particle centres to the centre of mass (the radius a picture
of particle centres such as Fig. 2 shows), the sphericity 1 − σ_r/⟨r⟩, and the pressure
jump between the drop's interior (particles within R/2 of the centre) and the outside (gauge
0), averaged over the last third of the run, against Young–Laplace 2γ/R (paper ≈ 83 Pa).
The number of particles is (cube / mean spacing)³ with mean spacing r/kernel_ratio. Every
step's measurements go to drop_history.csv as they are made.
`cube-drop-coarse` is the same case with 0.3 mm particles (about 1300), for tests.
"""

from pathlib import Path
from types import SimpleNamespace

import numpy as np

from fvpm.cases.common import (
    StepRecorder,
    conservation_results,
    drop_measurements,
    run_with_output,
)
from fvpm.constants import PLOT_UNIFORM_PRESSURE_SPAN
from fvpm.solver import fluid_state

NAME = "cube-drop"
DESCRIPTION = "the paper's Fig. 2: a random cubic drop becoming a sphere under surface tension"
#: the final radius the paper reports for Fig. 2 [m]
PAPER_RADIUS = 1.73e-3
_POS = (lambda v: v > 0.0, "> 0")
PARAMS = {
    "cube_size": (2.75e-3, float, *_POS, "m", "edge of the cube the centres are drawn in"),
    "particle_radius": (0.183e-3, float, *_POS, "m", "kernel radius of every particle"),
    "kernel_ratio": (1.2, float, lambda v: 0.87 <= v <= 2.0, "in [0.87, 2]", "-",
                     "kernel radius over mean spacing (sets the particle count)"),
    "seed": (1, int, lambda v: v >= 0, ">= 0", "-", "seed of the random centres"),
    "average_from": (2.0 / 3.0, float, lambda v: 0.0 <= v < 1.0, "in [0, 1)", "-",
                     "results are averaged from this fraction of t_end on"),
}
#: numerics.cfl = 0.5 (the global default is 0.3; AUSM+-up accepts up to 0.5): the step is
#: acoustic-limited (the capillary limit is about 4× larger), so this is 1.6× fewer steps.
#: Measured on cube-drop-coarse, back to back: 1335 → 840 steps, 3 min 8 s → 1 min 58 s;
#: pressure jump −6.16 → −6.27 % of 2γ/R, union radius unchanged to 1e-6, the eq-4 volume
#: mismatch 3.8e-4 → 1.2e-3 (a time error, ∝ Δt²). The time step now also keeps AUSM+-up's
#: pressure diffusion stable (docs/method.md §8), a limit that sits at a CFL number of about
#: 0.40–0.42 on this random packing, so most steps are that limit: cube-drop-coarse takes 954
#: steps instead of 830, Δp −6.25 % instead of −6.73 %, eq-4 mismatch 9.0e-4.
COARSE_BASE = {
    "fluid": {"surface_tension": 0.072, "viscosity": 1.0e-3, "sound_speed": 2.5},
    "numerics": {"cfl": 0.5},
    "run": {"t_end": 0.03, "output_interval": 5.0e-4, "snapshot_interval": 2.5e-3},
}
#: The full case takes the acoustic sub-cycle of 2 (docs/method.md §8): two Runge–Kutta steps
#: per geometry, half the geometries. Measured against m = 1 (2026-12-21): Δp −7.73 % against
#: −7.72 % of 2γ/R, radius +5.30 % both, final sphericity 0.969 against 0.970, in 827 steps
#: against 1598 and 7 min 42 s to 10 min 6 s on the 2-core machine (its speed varying; 8 min
#: 48 s for `fvpm run cube-drop`); the eq-4 volume mismatch, the time error of the frozen
#: geometry, is 1.5–2.0e-2 against 3.1e-3.
#: --set numerics.substeps=1 gives one geometry per step.
BASE = {**COARSE_BASE, "numerics": {**COARSE_BASE["numerics"], "substeps": 2}}


def initial_particles(config):
    """Uniform random centres in the cube (seeded) and equal radii."""
    size, r = config.param("cube_size"), config.param("particle_radius")
    spacing = r / config.param("kernel_ratio")
    n = int(round((size / spacing) ** 3))
    rng = np.random.default_rng(config.param("seed"))
    centres = rng.uniform(-0.5 * size, 0.5 * size, (n, 3))
    return np.ascontiguousarray(centres), np.full(n, r), spacing


def run(config, out_dir: Path) -> dict:
    out_dir = Path(out_dir)
    pos, radii, spacing = initial_particles(config)
    state = fluid_state(pos, radii, config.fluid.density, np.zeros_like(pos))
    gamma = config.fluid.surface_tension
    t_avg = config.param("average_from") * config.run.t_end
    recorder = StepRecorder(lambda s, ev, step: drop_measurements(s, ev, gamma),
                            csv=out_dir / "drop_history.csv")

    def analyse(final, ev, rows, model):
        history = recorder.rows
        late = [h for h in history if h["t"] >= t_avg]
        radius = float(np.mean([h["radius"] for h in late]))
        centre_radius = float(np.mean([h["surface_centre_radius"] for h in late]))
        dp = float(np.mean([h["pressure_jump"] for h in late]))
        res = {"particles": len(radii), "final_radius_m": radius,
               "final_radius_error": radius / PAPER_RADIUS - 1.0,
               "surface_centre_radius_m": centre_radius,
               "surface_centre_radius_error": centre_radius / PAPER_RADIUS - 1.0,
               "sphericity": history[-1]["sphericity"],
               "sphericity_initial": drop_measurements(state, model.evaluate(state),
                                                       gamma)["sphericity"],
               "pressure_jump_Pa": dp, "young_laplace_Pa": 2.0 * gamma / radius,
               "pressure_jump_error": dp / (2.0 * gamma / radius) - 1.0}
        res.update(conservation_results(rows))
        return res, {"final_radius_m": PAPER_RADIUS, "young_laplace_Pa": 2.0 * gamma / radius,
                     "paper_pressure_jump_Pa": 83.0}

    try:
        out = run_with_output(config, out_dir, state, analyse, reference_spacing=spacing,
                              on_step=recorder)
    finally:
        recorder.close()
    _plot_history(out_dir / "drop_history.png", recorder.rows, gamma)
    _plot_particles(out_dir / "particles.png", [("t = 0", state, None),
                                                (f"t = {out['final'].t * 1e3:.1f} ms",
                                                 out["final"], out["evaluation"])], config)
    return {"case": config.case, "results": out["results"], "references": out["references"]}


def _plot_history(path, history, gamma):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = np.array([h["t"] for h in history]) * 1e3
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6.5, 6), sharex=True)
    a1.plot(t, [h["radius"] * 1e3 for h in history], label="union-volume radius")
    a1.plot(t, [h["surface_centre_radius"] * 1e3 for h in history],
            label="mean surface-centre radius")
    a1.axhline(PAPER_RADIUS * 1e3, color="k", ls=":", label="paper: 1.73 mm")
    a1.set_ylabel("R [mm]")
    a1.legend()
    a2.plot(t, [h["pressure_jump"] for h in history], label="interior pressure")
    a2.plot(t, [h["young_laplace"] for h in history], "k--", label="2γ/R")
    a2.set_ylabel("Δp [Pa]")
    a2.set_xlabel("t [ms]")
    a2.legend()
    fig.suptitle("Cubic drop under surface tension")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _plot_particles(path, frames, config):
    """Particles of the slice |y| < r coloured by pressure, with −γ ∂A/∂x_i as arrows (Fig. 2)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fvpm.solver import Model
    fig, axes = plt.subplots(1, len(frames), figsize=(5.5 * len(frames), 5))
    for ax, (label, s, ev) in zip(np.atleast_1d(axes), frames):
        if ev is None:
            spacing = config.param("particle_radius") / config.param("kernel_ratio")
            ev = Model(config, reference_spacing=spacing).evaluate(s)
        force = -config.fluid.surface_tension * ev.geometry.free_surface_gradient
        com = np.average(s.positions, axis=0, weights=s.mass)
        rel = (s.positions - com) * 1e3
        sl = np.abs(rel[:, 1]) < s.radii[0] * 1e3
        p = ev.pressure[sl]
        lo, hi = float(p.min()), float(p.max())
        if hi - lo < PLOT_UNIFORM_PRESSURE_SPAN:     # uniform to round-off: one colour
            mid, half = 0.5 * (lo + hi), 0.5 * PLOT_UNIFORM_PRESSURE_SPAN
            lo, hi = mid - half, mid + half
        sc = ax.scatter(rel[sl, 0], rel[sl, 2], c=p, s=30, cmap="coolwarm", vmin=lo, vmax=hi)
        ax.quiver(rel[sl, 0], rel[sl, 2], force[sl, 0], force[sl, 2], color="k", width=0.004)
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("z [mm]")
        ax.set_title(f"{label}: slice |y| < r, arrows −γ∂A/∂x_i")
        fig.colorbar(sc, ax=ax, label="p [Pa]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


#: the coarse variant used by the tests (about 1300 particles)
coarse = SimpleNamespace(
    NAME="cube-drop-coarse",
    DESCRIPTION="cube-drop with 0.3 mm particles (about 1300), for tests",
    PARAMS={**PARAMS, "particle_radius": (0.3e-3, *PARAMS["particle_radius"][1:])},
    BASE=COARSE_BASE,
    run=run,
)
