"""`sessile-drop`: a drop relaxing on a plane wall without gravity, one run per contact angle.

A hemisphere of radius R on the floor z = 0 (a cubic lattice, R/Δx = `resolution`, the lowest
layer at Δx/2) — or, with `initial_shape = "ball"`, a lattice ball of the same volume resting
on the floor (its lowest balls cut 0.3 Δx deep), so that a contact angle above 90° is
approached from above instead of from below (contact-angle hysteresis), or with
`initial_shape = "cap"` the spherical cap of that volume at the run's own contact angle (the
drop then only corrects its discretisation, and cannot gather the momentum with which a
retracting hemisphere leaves a 140° wall at R/Δx = 10; at 40° and R/Δx = 10 the thin lens
fails at 17 ms, its contact-line particles pressed onto the wall), or at `cap_angle`: a
flatter cap than the wall's angle recedes to it, a steeper one advances (the rest angles
from both sides bracket the hysteresis of the discrete contact line) — relaxes under
surface tension and wetting (energy γ(A_LA − cos θ A_LS),
docs/method.md §7) to the spherical cap of its volume at the contact angle θ. The viscosity
(default 0.05 Pa s) damps the relaxation; gravity is off (Bond number 0). Measured over the
last third of each run (:mod:`fvpm.cases.wall_drops`): the contact angle, height and base
radius of the macroscopic cap (the sphere fitted to the free surface clear of the wall, with
the drop's volume), against the spherical cap of the drop's own volume at θ (summary.json
`runs`); also the angles from the volume and the exact wetted area and from the union's
height and the wetted radius, which carry the contact-line zone with them; and the area excess
k of the union over the cap, with the angle θ_Y = arccos(cos θ/(c k)) of Young's balance of
the discrete energy (c: eq 29's factor, over the wetting energy's factor s with
numerics.wetting_correction = "flat-face"; :func:`fvpm.cases.wall_drops.young_angle`; null in
summary.json where |cos θ| > c k: no angle balances, the drop would spread or dewet), and the
balance angle θ_b at which the drop's arrangement is in balance with its discrete energy
(:func:`fvpm.surface_tension.balance_angle`: a macroscopic angle off θ with θ_b = θ is a bias
of the energy, with θ_b ≠ θ a drop held off its balance).
Targets: angle within 2° of the input, height and base radius within 2 %.
"""

import math
from pathlib import Path

import numpy as np

from fvpm.cases.common import StepRecorder, conservation_results, rewrite_summary, run_with_output
from fvpm.cases.wall_analysis import spherical_cap
from fvpm.cases.wall_drops import (CAP_METHOD, FLOOR, drop_on_wall, liquid_air_factor,
                                   slice_picture, tension_factor, young_angle)
from fvpm.config import ConfigError
from fvpm.domain import Domain
from fvpm.particles import Ball, fill_lattice, lattice_ball
from fvpm.solver import fluid_state

NAME = "sessile-drop"
DESCRIPTION = "drop relaxing on a wall without gravity: contact angle, height, base radius"
_POS = (lambda v: v > 0.0, "> 0")
PARAMS = {
    "drop_radius": (1.0e-3, float, *_POS, "m", "radius R of the initial hemisphere"),
    "resolution": (6, int, lambda v: v >= 3, ">= 3", "-", "R/Δx of the initial hemisphere"),
    "kernel_ratio": (1.2, float, lambda v: 0.87 <= v <= 2.0, "in [0.87, 2]", "-",
                     "kernel radius over lattice spacing, r/Δx"),
    "initial_shape": ("hemisphere", str, lambda v: v in ("hemisphere", "ball", "cap"),
                      "one of 'hemisphere', 'ball', 'cap'", "-",
                      "the drop at t = 0: a hemisphere of radius R, a resting ball of the "
                      "same volume, or the spherical cap of that volume at the run's contact "
                      "angle"),
    "cap_angle": (0, int, lambda v: v == 0 or 10 <= v <= 170, "0 or an integer in [10, 170]",
                  "deg", "angle of the initial cap with initial_shape = 'cap' (0: the run's "
                  "contact angle); a cap flatter than the wall's angle recedes to its rest, "
                  "a steeper one advances"),
    "contact_angles": ([40, 90, 140], "intlist", lambda v: len(v) > 0 and all(
        10 <= a <= 170 for a in v), "integers in [10, 170]", "deg",
        "contact angles θ of the wall, one run each"),
    "average_from": (2.0 / 3.0, float, lambda v: 0.0 <= v < 1.0, "in [0, 1)", "-",
                     "results are averaged from this fraction of t_end on"),
}
BASE = {
    "fluid": {"surface_tension": 0.072, "viscosity": 0.05, "sound_speed": 2.5},
    "numerics": {"flux": "rusanov"},
    "run": {"t_end": 0.03, "output_interval": 5.0e-4, "snapshot_interval": 5.0e-3},
}


def initial_drop(config, angle_deg: float):
    """Lattice centres and radii of the initial drop (module docstring) for the contact angle
    θ of the run (the cap start at case.cap_angle instead where that is set), and Δx."""
    radius = config.param("drop_radius")
    dx = radius / config.param("resolution")
    ratio = config.param("kernel_ratio")
    if config.param("initial_shape") == "cap":
        # the equilibrium shape of the nominal volume ⅔πR³ at the cap's angle: a ball of
        # radius R_c whose centre lies R_c cos θ below the floor, cut by it
        cap = math.radians(config.param("cap_angle") or angle_deg)
        r_cap, _, _ = spherical_cap(2.0 / 3.0 * math.pi * radius ** 3, cap)
        centre = (0.0, 0.0, -r_cap * math.cos(cap))
        pos, radii = fill_lattice(Ball(centre, r_cap), dx, ratio, origin=(0.0, 0.0, 0.5 * dx))
        keep = pos[:, 2] > 0.0
        return np.ascontiguousarray(pos[keep]), np.ascontiguousarray(radii[keep]), dx
    if config.param("initial_shape") == "ball":
        pos, radii = lattice_ball(radius * 0.5 ** (1.0 / 3.0), dx, ratio)
        pos = pos + [0.0, 0.0, float(np.max(radii - pos[:, 2])) - 0.3 * dx]
        return np.ascontiguousarray(pos), radii, dx
    pos, radii = fill_lattice(Ball((0.0, 0.0, 0.0), radius), dx, ratio,
                              origin=(0.0, 0.0, 0.5 * dx))
    keep = pos[:, 2] > 0.0
    return np.ascontiguousarray(pos[keep]), np.ascontiguousarray(radii[keep]), dx


def floor(angle_deg: float) -> Domain:
    """The floor z = 0 with contact angle θ (free slip)."""
    return Domain.open().with_walls(*FLOOR, contact_angles=[math.radians(angle_deg)])


def _one(config, out_dir, angle, name):
    pos, radii, dx = initial_drop(config, angle)
    domain = floor(angle)
    state = fluid_state(pos, radii, config.fluid.density, np.zeros_like(pos), domain)
    t_avg = config.param("average_from") * config.run.t_end
    c = liquid_air_factor(config.numerics.surface_tension_correction, float(radii[0]), dx,
                          config.numerics.wetting_correction)
    recorder = StepRecorder(lambda s, ev, step: drop_on_wall(s, ev, c, config.fluid),
                            csv=Path(out_dir) / "drop_shape.csv")

    def analyse(final, ev, rows, model):
        late = ([m for m in recorder.rows if m["t"] >= t_avg]
                or [drop_on_wall(final, ev, c, config.fluid)])
        mean = {k: float(np.mean([x[k] for x in late])) for k in late[0]}
        _, h_ref, a_ref = spherical_cap(mean["volume"], math.radians(angle))
        ck = tension_factor(config.numerics.surface_tension_correction, float(radii[0]), dx,
                            mean["area_excess"], config.numerics.wetting_correction)
        res = {"contact_angle_deg": angle, "particles": len(radii), "resolution_R_dx":
               config.param("resolution"),
               "measured_contact_angle_deg": mean["angle_cap_deg"],
               "contact_angle_method": CAP_METHOD,
               "contact_angle_error_deg": mean["angle_cap_deg"] - angle,
               "contact_angle_from_wetted_area_deg": mean["angle_volume_deg"],
               "contact_angle_from_height_deg": mean["angle_height_deg"],
               "height_m": mean["cap_height"], "height_reference_m": h_ref,
               "height_error": mean["cap_height"] / h_ref - 1.0,
               "base_radius_m": mean["cap_base_radius"], "base_radius_reference_m": a_ref,
               "base_radius_error": mean["cap_base_radius"] / a_ref - 1.0,
               "area_excess": mean["area_excess"], "liquid_air_tension_factor": ck,
               "young_angle_deg": math.degrees(young_angle(math.radians(angle), ck)),
               "balance_angle_deg": mean["balance_angle_deg"],
               "union_top_height_m": mean["height"], "wetted_radius_m": mean["base_radius"],
               "volume_m3": mean["volume"], "mean_speed_m_s": mean["mean_speed"]}
        res.update(conservation_results(rows))
        slice_picture(Path(out_dir) / "drop.png",
                      [(f"θ = {angle}°, t = {final.t * 1e3:.1f} ms", final, ev)],
                      config.fluid.surface_tension, domain.contact_angles)
        return res, {"contact_angle_deg": angle, "height_m": h_ref, "base_radius_m": a_ref}

    try:
        out = run_with_output(config, out_dir, state, analyse, domain=domain, name=name,
                              reference_spacing=dx, on_step=recorder)
    finally:
        recorder.close()
    return out["results"]


def run(config, out_dir: Path) -> dict:
    if config.param("cap_angle") and config.param("initial_shape") != "cap":
        raise ConfigError(f"case.cap_angle = {config.param('cap_angle')}: the angle of the "
                          f"initial cap needs case.initial_shape = 'cap' (it is "
                          f"{config.param('initial_shape')!r})")
    out_dir = Path(out_dir)
    angles = list(config.param("contact_angles"))
    table = []
    for k, angle in enumerate(angles):
        folder = out_dir if k == len(angles) - 1 else out_dir / f"theta{angle}"
        table.append(_one(config, folder, angle, f"{NAME} θ={angle}°"))
    results = {"runs": table,
               "contact_angle_error_max_deg": max(abs(r["contact_angle_error_deg"])
                                                  for r in table),
               "height_error_max": max(abs(r["height_error"]) for r in table),
               "base_radius_error_max": max(abs(r["base_radius_error"]) for r in table)}
    refs = {"contact_angle_error_max_deg": 2.0, "height_error_max": 0.02,
            "base_radius_error_max": 0.02}
    rewrite_summary(out_dir, results, refs)
    return {"case": NAME, "results": results, "references": refs}
