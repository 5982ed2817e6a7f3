"""`drop-impact-hydrophobic` and `drop-impact-hydrophilic`: the paper's Figs. 3 and 4.

A water drop of radius 1.2 mm (a lattice ball, R/Δx = `resolution`) falls onto the floor
z = 0 with contact angle 140° (Fig. 3) or 40° (Fig. 4), under gravity, with water's surface
tension and viscosity. The paper gives neither the impact speed nor the resolution: here the
drop starts just above the wall (its lowest balls 0.1 Δx clear of it) moving down at
`impact_speed` (default 0.3 m/s, our choice: Weber number ρ U² R/γ ≈ 1.5, so the drop
deforms without splashing), with a sound speed of 8 m/s (the impact's density change
U/a stays below 3 %; the final angles depend on it at this resolution: 49.7°, 53.6°, 54.5° at
a = 4, 6, 8 m/s for 40°), and the coarse default R/Δx = 4 runs in four minutes; a finer
resolution is `case.resolution` (the paper does not state its own). Written: pictures at 1.2 ms (impact_early.png,
drawn when that time is reached) and at the end, 100 ms after impact (impact_final.png), like
the paper's (slice coloured by pressure, arrows of −γ∂A_LA/∂x and of the wetting force),
drop_shape.csv (every step: volume, wetted area, base radius, height, contact
angles; :mod:`fvpm.cases.wall_drops`) and, in summary.json, the final contact angle, spread
(base) radius and height against the spherical cap of the drop's volume, averaged over the
last `average_window` of the run, with the area excess, Young's angle of the discrete
energy and the balance angle (as in `sessile-drop`, with the hydrostatic pressure: ρ g H is
10–25 Pa against 2γ/R ≈ 120 Pa). At 100 ms the drop need not have come to rest (the
viscous time R²/ν is 1.4 s): the mean speed is reported with it.
"""

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from fvpm.cases.common import StepRecorder, conservation_results, run_with_output
from fvpm.cases.wall_analysis import spherical_cap
from fvpm.cases.wall_drops import (CAP_METHOD, FLOOR, drop_on_wall, liquid_air_factor,
                                   slice_picture, tension_factor, young_angle)
from fvpm.domain import Domain
from fvpm.particles import lattice_ball
from fvpm.solver import fluid_state

_POS = (lambda v: v > 0.0, "> 0")
PARAMS = {
    "drop_radius": (1.2e-3, float, *_POS, "m", "radius R of the drop (paper: 1.2 mm)"),
    "resolution": (4, int, lambda v: v >= 3, ">= 3", "-", "R/Δx of the lattice drop"),
    "kernel_ratio": (1.2, float, lambda v: 0.87 <= v <= 2.0, "in [0.87, 2]", "-",
                     "kernel radius over lattice spacing, r/Δx"),
    "impact_speed": (0.3, float, lambda v: v >= 0.0, ">= 0", "m/s",
                     "speed of the drop towards the wall at the start"),
    "contact_angle": (140.0, float, lambda v: 10.0 <= v <= 170.0, "in [10, 170]", "deg",
                      "contact angle θ of the floor"),
    "picture_time": (1.2e-3, float, *_POS, "s", "time after impact of the first picture"),
    "average_window": (0.01, float, *_POS, "s", "results are averaged over this last part "
                       "of the run"),
}
BASE = {
    "fluid": {"surface_tension": 0.072, "viscosity": 1.0e-3, "sound_speed": 8.0,
              "gravity": [0.0, 0.0, -9.81]},
    "numerics": {"flux": "rusanov"},
    "run": {"t_end": 0.1, "output_interval": 1.0e-3, "snapshot_interval": 5.0e-3},
}


def initial_state(config, domain):
    radius = config.param("drop_radius")
    dx = radius / config.param("resolution")
    pos, radii = lattice_ball(radius, dx, config.param("kernel_ratio"))
    pos = pos + [0.0, 0.0, float(np.max(radii - pos[:, 2])) + 0.1 * dx]
    velocity = np.zeros_like(pos)
    velocity[:, 2] = -config.param("impact_speed")
    return fluid_state(pos, radii, config.fluid.density, velocity, domain), dx


def run(config, out_dir: Path) -> dict:
    out_dir = Path(out_dir)
    angle = config.param("contact_angle")
    domain = Domain.open().with_walls(*FLOOR, contact_angles=[math.radians(angle)])
    state, dx = initial_state(config, domain)
    c = liquid_air_factor(config.numerics.surface_tension_correction, float(state.radii[0]),
                          dx, config.numerics.wetting_correction)
    t_avg = config.run.t_end - config.param("average_window")
    gamma = config.fluid.surface_tension
    t_pic = config.param("picture_time")

    def impact_time():
        """The first time a ball touched the wall (from the rows: they survive a restart)."""
        return next((m["t"] for m in recorder.rows if m["wetted_area"] > 0.0), None)

    def measure(s, ev, step):
        m = drop_on_wall(s, ev, c, config.fluid)
        impact = impact_time() if m["wetted_area"] > 0.0 else None
        if impact is not None and s.t >= impact + t_pic and not any(
                r["t"] >= impact + t_pic for r in recorder.rows):
            slice_picture(out_dir / "impact_early.png",
                          [(f"{(s.t - impact) * 1e3:.1f} ms after impact", s, ev)], gamma,
                          domain.contact_angles)
        return m

    recorder = StepRecorder(measure, csv=out_dir / "drop_shape.csv")

    def analyse(final, ev, rows, model):
        late = ([m for m in recorder.rows if m["t"] >= t_avg]
                or [drop_on_wall(final, ev, c, config.fluid)])
        mean = {k: float(np.mean([x[k] for x in late])) for k in late[0]}
        _, h_ref, a_ref = spherical_cap(mean["volume"], math.radians(angle))
        ck = tension_factor(config.numerics.surface_tension_correction,
                            float(state.radii[0]), dx, mean["area_excess"],
                            config.numerics.wetting_correction)
        impact = impact_time()
        res = {"contact_angle_deg": angle, "particles": len(state.radii),
               "resolution_R_dx": config.param("resolution"),
               "impact_time_s": impact, "final_time_after_impact_s":
                   None if impact is None else final.t - impact,
               "final_contact_angle_deg": mean["angle_cap_deg"],
               "contact_angle_method": CAP_METHOD,
               "final_contact_angle_from_wetted_area_deg": mean["angle_volume_deg"],
               "final_contact_angle_from_height_deg": mean["angle_height_deg"],
               "final_area_excess": mean["area_excess"],
               "final_young_angle_deg": math.degrees(young_angle(math.radians(angle), ck)),
               "final_balance_angle_deg": mean["balance_angle_deg"],
               "spread_radius_m": mean["base_radius"], "spread_radius_reference_m": a_ref,
               "height_m": mean["height"], "height_reference_m": h_ref,
               "mean_speed_m_s": mean["mean_speed"]}
        res.update(conservation_results(rows, external_force=config.fluid.gravity))
        slice_picture(out_dir / "impact_final.png",
                      [(f"{(final.t - (impact or 0.0)) * 1e3:.1f} ms after impact", final, ev)],
                      gamma, domain.contact_angles)
        return res, {"contact_angle_deg": angle, "spread_radius_m": a_ref, "height_m": h_ref}

    try:
        out = run_with_output(config, out_dir, state, analyse, domain=domain,
                              reference_spacing=dx, on_step=recorder)
    finally:
        recorder.close()
    return {"case": config.case, "results": out["results"], "references": out["references"]}


def _variant(name, description, angle):
    params = {**PARAMS, "contact_angle": (angle, *PARAMS["contact_angle"][1:])}
    return SimpleNamespace(NAME=name, DESCRIPTION=description, PARAMS=params, BASE=BASE,
                           run=run)


hydrophobic = _variant("drop-impact-hydrophobic",
                       "the paper's Fig. 3: a 1.2 mm water drop falling onto a plane, θ = 140°",
                       140.0)
hydrophilic = _variant("drop-impact-hydrophilic",
                       "the paper's Fig. 4: a 1.2 mm water drop falling onto a plane, θ = 40°",
                       40.0)
