"""`hydrostatic`: a water column at rest in an open box under gravity (docs/method.md §9).

A cubic lattice of n_z layers (spacing Δx = H/n_z) fills the square box of side `width` to
the height H, with free-slip walls on the floor and the four sides and an open top. Gravity is
along −z. The pressure must settle at p = ρ0 g (z_s − z) and the velocity at zero.

Where the free surface is: the fluid is the union of the balls cut by the walls, whose bumpy
top reaches above the top layer of centres; its volume Σ V_i exceeds width² H by about
0.6 Δx × width². The reference surface height z_s is that of the fluid the particles
represent, z_s = Σ V_i / width² (the column of the same volume), and the initial pressure is
hydrostatic from it (through the Tait equation of state), so the run starts near equilibrium.
A viscosity larger than water's (default 1 Pa s) damps what rings. The pressures of the
particles are averaged over the last third of the run; the error is
max |⟨p_i⟩ − ρ0 g (z_s − z_i)| / (ρ0 g z_s) over the particles below the top layer (summary
key pressure_error_max; target < 1 %), with the mean and maximum residual speed;
pressure.png plots the averaged pressures against height with the reference line.

The weakly compressible liquid is denser at depth, so its exact column (Tait, see
:func:`fvpm.cases.wall_analysis.hydrostatic_pressure`) lies above ρ0 g (z_s − z) by about
g z_s/(2 a²) of ρ0 g z_s at the floor: 0.49 % at the default a = 7 m/s. The summary key
pressure_error_max_compressible is the error against that column, i.e. the scheme's own.
Measured at n_z = 8 (`fvpm run hydrostatic`): 0.80 % against ρ0 g (z_s − z) and 0.83 %
against the Tait column, with the consistent pressure force (numerics.consistent_pressure =
"walls", the default; docs/method.md §8). Against the Tait column the error is then nearly the same
at every depth, an offset of the whole column by −0.8 % of ρ0 g z_s (about 0.07 Δx of
height), presumably from the top layer, whose particles stick out of the liquid and keep
their part of the defect (the correction has nothing to anchor them to). Without it
(`--set numerics.consistent_pressure=off`): 1.49 % and 1.02 %, the error growing over the
lowest two layers (time-averaged, +0.9 % in the second layer, +1.0 to +1.5 % in the floor
layer), where M_i + H_i (M_i = ½ Σ_j Δ_ij ⊗ (x_j − x_i), H_i its wall part) is furthest from
V_i I, so that the plain scheme's discrete hydrostatic state is not the linear one there.

Flux: Rusanov by default. Measured on this case at n_z = 8 (t = 0.1 s): AUSM+-up keeps
spurious currents of 1e-2 m/s (1.5 % of √(gH)), Rusanov 1e-3 m/s, with the same pressures.
"""

from pathlib import Path

import numpy as np

from fvpm.cases.common import conservation_results, downward_gravity, run_with_output
from fvpm.cases.wall_analysis import hydrostatic_error
from fvpm.domain import Domain, box_walls
from fvpm.fluxes import density as tait_density
from fvpm.geometry import compute_geometry
from fvpm.solver import fluid_state

NAME = "hydrostatic"
DESCRIPTION = "water column at rest in an open box under gravity: pressure against ρ0 g (z_s − z)"
_POS = (lambda v: v > 0.0, "> 0")
PARAMS = {
    "height": (0.05, float, *_POS, "m", "height H of the lattice column (n_z layers of Δx)"),
    "width": (0.05, float, *_POS, "m", "side of the square box"),
    "layers": (8, int, lambda v: v >= 3, ">= 3", "-", "number n_z of particle layers"),
    "kernel_ratio": (1.2, float, lambda v: 0.87 <= v <= 2.0, "in [0.87, 2]", "-",
                     "kernel radius over lattice spacing, r/Δx"),
    "average_from": (2.0 / 3.0, float, lambda v: 0.0 <= v < 1.0, "in [0, 1)", "-",
                     "results are averaged from this fraction of t_end on"),
}
BASE = {
    "fluid": {"viscosity": 1.0, "sound_speed": 7.0, "gravity": [0.0, 0.0, -9.81]},
    "numerics": {"flux": "rusanov"},
    "run": {"t_end": 0.2, "output_interval": 5.0e-3, "snapshot_interval": 0.05},
}


def setup(config):
    """(state, domain, surface height z_s [m], spacing Δx [m])."""
    height, width = config.param("height"), config.param("width")
    dx = height / config.param("layers")
    nxy = max(1, int(round(width / dx)))
    ax = (np.arange(nxy) + 0.5) * (width / nxy)
    az = (np.arange(config.param("layers")) + 0.5) * dx
    pos = np.stack(np.meshgrid(ax, ax, az, indexing="ij"), axis=-1).reshape(-1, 3)
    pos = np.ascontiguousarray(pos)
    radii = np.full(len(pos), config.param("kernel_ratio") * dx)
    points, normals = box_walls([0.0, 0.0, 0.0], [width, width, height],
                                faces=("-x", "+x", "-y", "+y", "-z"))
    domain = Domain.open().with_walls(points, normals)
    surface = compute_geometry(pos, radii, walls=(points, normals)).volume.sum() / width ** 2
    f = config.fluid
    g = -f.gravity[2]
    rho = tait_density(f.density * g * (surface - pos[:, 2]), f.density, f.sound_speed,
                       f.tait_exponent)
    return fluid_state(pos, radii, rho, np.zeros_like(pos), domain), domain, surface, dx


def run(config, out_dir: Path) -> dict:
    out_dir = Path(out_dir)
    f = config.fluid
    g = downward_gravity(config, "the hydrostatic case")
    state, domain, surface, dx = setup(config)
    acc = _PressureAverage(config.param("average_from") * config.run.t_end)

    def analyse(final, ev, rows, model):
        fin = final.in_initial_order()
        z = fin.positions[:, 2]
        p_mean = (acc.p / acc.n if acc.n else ev.pressure[np.argsort(final.particle_ids)])
        top = z.max() - 0.5 * dx
        err = hydrostatic_error(z, p_mean, surface, surface, f.density, g, below=top)
        # the same against the column of the Tait liquid the scheme solves: what remains is
        # the discretisation's error, the difference is the liquid's compressibility
        err_tait = hydrostatic_error(z, p_mean, surface, surface, f.density, g, below=top,
                                     eos=(f.sound_speed, f.tait_exponent))
        speed = np.linalg.norm(fin.velocity, axis=1)
        res = {"particles": len(z), "layers": config.param("layers"), "spacing_m": dx,
               "surface_height_m": surface, "pressure_error_max": err,
               "pressure_error_max_compressible": err_tait,
               "residual_speed_max_m_s": float(speed.max()),
               "residual_speed_mean_m_s": float(speed.mean()),
               "residual_speed_max_averaged_m_s": float(np.mean(acc.speed))
               if acc.speed else float(speed.max()),
               "froude_residual": float(speed.max() / np.sqrt(g * surface)),
               "wall_force_z_N": float(rows[-1]["wall_impulse_z"] / max(final.t, 1e-300))}
        res.update(conservation_results(rows, external_force=f.gravity))
        _plot(out_dir / "pressure.png", z, p_mean, surface, f.density * g, top)
        return res, {"pressure_error_max": 0.01}

    out = run_with_output(config, out_dir, state, analyse, domain=domain, on_step=acc)
    return {"case": NAME, "results": out["results"], "references": out["references"]}



class _PressureAverage:
    """Sum of each particle's pressure (initial order) and the largest speed, every step from
    t_avg on; kept in the checkpoints (checkpoint_state/restore, as a StepRecorder), so a
    restarted run averages the same samples."""

    def __init__(self, t_avg):
        self.t_avg, self.n, self.p, self.speed = t_avg, 0, None, []

    def __call__(self, s, ev, step):
        if s.t >= self.t_avg:
            p = ev.pressure[np.argsort(s.particle_ids)]
            self.p = p if self.p is None else self.p + p
            self.n += 1
            self.speed.append(float(np.linalg.norm(s.velocity, axis=1).max()))

    def checkpoint_state(self) -> dict:
        return {"n": self.n, "p": None if self.p is None else self.p.tolist(),
                "speed": self.speed}

    def restore(self, data: dict) -> None:
        self.n, self.speed = data["n"], list(data["speed"])
        self.p = None if data["p"] is None else np.array(data["p"], dtype=np.float64)


def _plot(path, z, p, surface, rho_g, top):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 4))
    zz = np.linspace(0.0, surface, 50)
    a1.plot(p, z * 1e3, ".", ms=3, label="particles (time-averaged)")
    a1.plot(rho_g * (surface - zz), zz * 1e3, "k-", label="ρ0 g (z_s − z)")
    a1.set_xlabel("p [Pa]")
    a1.set_ylabel("z [mm]")
    a1.legend(fontsize=8)
    below = z < top
    a2.plot((p - rho_g * (surface - z))[below] / (rho_g * surface), z[below] * 1e3, ".", ms=3)
    a2.axvline(0.0, color="k", lw=0.8)
    a2.set_xlabel("(p − ρ0 g (z_s − z)) / (ρ0 g z_s)")
    a2.set_title("below the top layer", fontsize=9)
    fig.suptitle("Hydrostatic column: pressure against height")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
