"""`rotating-ball`: the paper's argument for spherical kernels (section I).

1. Kinematic: a ball of particles turned rigidly (exact rotation of the positions, no time
   integration). Spherical supports have no directionality, so every geometric V_i (eq 12)
   must stay constant, and eq 4 with the interface velocity of eq 6 must give dV_i/dt = 0,
   both to round-off (cubic supports fail this, which is what motivated the paper).
2. Fluid: the same ball of fluid set in rigid rotation (free surface, no gravity, no
   viscosity) and integrated in time; the volumes carried by eq 4 must stay equal to the
   geometric ones to the time-integration error. Run at Δt and Δt/2 to measure the order.
   The default end time is ω t = 0.2 rad: the free ball deforms as it turns (nothing holds it
   round), surface particles change neighbours, and V_i(t) is then only piecewise smooth, so
   the observed order falls from 2.9 (SSP-RK3) at ω t = 0.2 to 1.7 at ω t = 0.5 (measured).
"""

from pathlib import Path

import numpy as np

from fvpm.cases.common import conservation_results, run_with_output
from fvpm.geometry import compute_geometry
from fvpm.particles import lattice_ball
from fvpm.solver import fluid_state

NAME = "rotating-ball"
DESCRIPTION = "rigid rotation keeps every exact V_i; eq-4 volumes follow them at Δt and Δt/2"
_POS = (lambda v: v > 0.0, "> 0")
PARAMS = {
    "ball_radius": (1.0e-3, float, *_POS, "m", "radius of the ball"),
    "spacing": (2.5e-4, float, *_POS, "m", "lattice spacing Δx"),
    "kernel_ratio": (1.2, float, lambda v: 0.87 <= v <= 2.0, "in [0.87, 2]", "-",
                     "kernel radius over lattice spacing, r/Δx"),
    "omega": (100.0, float, *_POS, "rad/s", "angular velocity of the rotation"),
    "axis": ([1.0, 2.0, 3.0], "vec3", lambda v: np.linalg.norm(v) > 0.0, "a non-zero vector",
             "-", "axis of the rotation"),
    "kinematic_samples": (12, int, lambda v: v >= 2, ">= 2", "-",
                          "rotation angles sampled by the kinematic check"),
}
BASE = {
    "fluid": {"sound_speed": 1.0, "viscosity": 0.0},
    "run": {"t_end": 2.0e-3, "output_interval": 2.5e-4, "snapshot_interval": 1.0e-3},
}


def _rotation(axis, angle):
    """Rotation matrix about a unit axis (Rodrigues)."""
    k = np.asarray(axis) / np.linalg.norm(axis)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * kx + (1.0 - np.cos(angle)) * kx @ kx


def eq4_rate(g, velocity) -> np.ndarray:
    """dV_i/dt of eq 4 with eq 6: Σ_j (ẋ_j·Γ_ij − ẋ_i·Γ_ji) + ẋ_i·B_i, from a Geometry."""
    i, j = g.pairs[:, 0], g.pairs[:, 1]
    q = (np.einsum("ij,ij->i", velocity[j], g.gamma_ij)
         - np.einsum("ij,ij->i", velocity[i], g.gamma_ji))
    rate = np.einsum("ij,ij->i", velocity, g.boundary)
    np.add.at(rate, i, q)
    np.add.at(rate, j, -q)
    return rate


def kinematic_check(pos, radii, omega, axis, samples) -> dict:
    """Max relative change of V_i under exact rigid rotations, and max |dV_i/dt| / (ω V_i)."""
    k = np.asarray(axis) / np.linalg.norm(axis)
    g0 = compute_geometry(pos, radii)
    dv = 0.0
    rate = 0.0
    for angle in np.linspace(0.0, 2.0 * np.pi, samples, endpoint=False)[1:]:
        x = pos @ _rotation(k, angle).T
        g = compute_geometry(x, radii)
        dv = max(dv, float(np.max(np.abs(g.volume / g0.volume - 1.0))))
        vel = omega * np.cross(k, x)
        rate = max(rate, float(np.max(np.abs(eq4_rate(g, vel)) / (omega * g.volume))))
    return {"volume_change_relative_max": dv, "eq4_rate_relative_max": rate,
            "rotations_sampled": samples - 1}


def run(config, out_dir: Path) -> dict:
    out_dir = Path(out_dir)
    pos, radii = lattice_ball(config.param("ball_radius"), config.param("spacing"),
                              config.param("kernel_ratio"))
    omega, axis = config.param("omega"), np.asarray(config.param("axis"))
    kin = kinematic_check(pos, radii, omega, axis, config.param("kinematic_samples"))
    k = axis / np.linalg.norm(axis)
    state = fluid_state(pos, radii, config.fluid.density, omega * np.cross(k, pos))

    def analyse_half(final, ev, rows, model):
        return {"volume_mismatch_eq4_final": rows[-1]["volume_mismatch_max"]}, {}

    # the same run with half the time step, fixed steps for a clean order estimate
    dt0 = _first_dt(config, state)
    half = run_with_output(config, out_dir / "half_dt", state, analyse_half,
                           dt_fixed=0.5 * dt0, name=f"{NAME} (dt/2)")

    def analyse(final, ev, rows, model):
        res = conservation_results(rows)
        e1 = rows[-1]["volume_mismatch_max"]
        e2 = half["rows"][-1]["volume_mismatch_max"]
        res.update({"particles": len(radii), "kinematic": kin,
                    "dt": dt0, "volume_mismatch_eq4_final": e1,
                    "volume_mismatch_eq4_final_half_dt": e2,
                    "volume_mismatch_order_in_dt": float(np.log2(e1 / e2)) if e2 > 0 else None})
        refs = {"kinematic": {"volume_change_relative_max": 1e-12, "eq4_rate_relative_max": 1e-12},
                "volume_mismatch_order_in_dt": expected_order(config)}
        return res, refs

    return run_with_output(config, out_dir, state, analyse, dt_fixed=dt0)


def expected_order(config) -> float:
    """Order in Δt of the eq-4/geometric volume mismatch: that of SSP-RK3 (3) or SSP-RK2 (2)
    with the geometry at every stage; 2 with the mid-step geometry (a midpoint rule)."""
    if config.numerics.geometry_update == "every-stage" and config.numerics.integrator == "ssp-rk3":
        return 3.0
    return 2.0


def _first_dt(config, state):
    from fvpm.solver import Model
    model = Model(config)
    return model.time_step(state, model.evaluate(state))
