"""Measurements and pictures of drops on a wall, shared by `sessile-drop` and the drop impacts.

The drop rests on the floor z = 0 (normal +z, wall 0 of its domain). Its shape is measured on
the exact geometry, not on particle centres:

* volume V = Σ V_i (the fluid the particles represent, eq 12 with the walls);
* base radius a = √(A_LS/π), A_LS = Σ_i s_i the exact wetted area (the union of the discs);
* height H = max over free-surface particles of z_i + r_i (the top of the union);
* contact angle, height and base radius of the macroscopic cap (the primary measure): the
  sphere fitted to the free-surface centres that the wall does not cut, with the radius that
  gives the cap the volume V (:func:`fvpm.cases.wall_analysis.volume_matched_cap`). It leaves
  out the contact-line zone, where no union of balls follows a wedge;
* θ_Va: the spherical cap of volume V and base radius a, solved for θ
  (V = π a³ (2 − 3 cos θ + cos³ θ)/(3 sin³ θ), monotonic in θ), and θ_Ha = 2 atan(H/a). Both
  carry the contact-line zone through a (the wetted discs end short of where the macroscopic
  cap meets the wall) and θ_Ha the bumps of the top balls through H: on lattice-filled caps
  of known macroscopic angle θ_Va is 6 … 9° too large at 40° and 3° at 90° (R/Δx = 8 … 12),
  the macroscopic cap within 0.9°;
* area excess k = A_LA/(2π R_s H): the union's liquid–air area over the smooth cap's. The
  energy γ c A_LA then carries γ c k per unit area of the smooth surface, while the wetted
  discs are flat (their energy per unit base area is exactly γ cos θ), so Young's balance of
  the discrete energy gives cos θ_Y = cos θ / (c k) (:func:`young_angle`); with the
  flat-face wetting energy γ s cos θ A_LS (numerics.wetting_correction) c/s takes c's place
  (:func:`liquid_air_factor`);
* balance angle θ_b: the contact angle at which the arrangement is in balance with its
  discrete energy γ(c A_LA − cos θ A_LS) under a uniform (or, with gravity, hydrostatic)
  pressure, for the spreading and the stretching of the drop
  (:func:`fvpm.surface_tension.balance_angle`). Where θ_b = θ the drop has reached that
  balance, and its macroscopic angle differs from θ because the discrete energy's rates
  differ from the smooth cap's; where θ_b ≠ θ the drop is held off it (moving, or pinned).
"""

import math

import numpy as np

from fvpm.cases.wall_analysis import cap_surface_area, volume_matched_cap
from fvpm.constants import PLOT_UNIFORM_PRESSURE_SPAN
from fvpm.options import PAPER, WETTING_ENERGIES
from fvpm.surface_tension import balance_angle, correction_factor, wall_mode_rates, wetting_factor

__all__ = ["drop_on_wall", "cap_angle_from_volume", "young_angle", "liquid_air_factor",
           "tension_factor", "slice_picture", "CAP_METHOD"]

#: the floor z = 0 that the drops rest on (wall 0 of their domains), as (points, normals)
FLOOR = (np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]))

#: how the cases' contact angle, height and base radius are measured (summary.json)
CAP_METHOD = ("macroscopic spherical cap: sphere fitted to the centres of the free-surface "
              "particles clear of the wall (z_i > r_i), radius matched to the drop volume Σ V_i")


def cap_angle_from_volume(volume: float, base_radius: float) -> float:
    """θ [rad] of the spherical cap of volume V [m³] on a base of radius a [m] (bisection;
    V/a³ grows monotonically from 0 at θ → 0 to ∞ at θ → π)."""
    target = volume / (math.pi * base_radius ** 3)

    def f(t):
        c, s = math.cos(t), math.sin(t)
        return (2.0 - 3.0 * c + c ** 3) / (3.0 * s ** 3) - target

    lo, hi = 1e-9, math.pi - 1e-9
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f(mid) > 0.0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def young_angle(angle: float, factor: float) -> float:
    """θ_Y [rad] of Young's balance c k cos θ_Y = cos θ: the contact angle at which the discrete
    energy γ(c A_LA − cos θ A_LS) is stationary against moving a straight contact line when
    its liquid–air part carries γ c k per unit smooth area (factor = c k, from
    :func:`tension_factor`). NaN when |cos θ| > c k (no such angle)."""
    cos_y = math.cos(angle) / factor
    return math.acos(cos_y) if -1.0 <= cos_y <= 1.0 else math.nan


def liquid_air_factor(energy: str, radius: float, reference_spacing: float,
                      wetting: str = WETTING_ENERGIES[0]) -> float:
    """c/s [-]: the liquid–air energy's factor when the wall energy is written
    s γ((c/s) A_LA − cos θ A_LS), the form :func:`fvpm.surface_tension.balance_angle` and
    Young's balance take (the positive s changes no balance). c: eq 29's factor for balls of
    radius r [m] at the spacing d_ref [m] for the surface energy ``energy``
    (numerics.surface_tension_correction), or 1 for "none"; s: the wetting energy's factor
    for ``wetting`` (numerics.wetting_correction, :func:`fvpm.surface_tension.wetting_factor`),
    1 for "none"."""
    c = 1.0
    if energy == PAPER:
        one = np.zeros(1, dtype=np.int64)
        c = float(correction_factor(one, one, np.array([radius]), reference_spacing)[0])
    s = float(wetting_factor(wetting, energy, np.array([radius]), reference_spacing)[0])
    return c / s


def tension_factor(energy: str, radius: float, reference_spacing: float,
                   area_excess: float, wetting: str = WETTING_ENERGIES[0]) -> float:
    """(c/s) k [-]: the liquid–air energy per unit smooth area over the wetting energy's
    factor times γ, for the energies ``energy`` and ``wetting`` (c/s of
    :func:`liquid_air_factor`) and the area excess k."""
    return liquid_air_factor(energy, radius, reference_spacing, wetting) * area_excess


def drop_on_wall(state, ev, factor: float, fluid) -> dict:
    """Shape of a drop on wall 0 (module docstring): t, volume, wetted area, the macroscopic
    cap's angle [deg], height and base radius (NaN where its fit is undetermined: fewer than
    four free-surface balls clear of the wall), the area excess k = A_LA / (2π R_s H) of the
    union's liquid–air area over that cap's, wetted radius √(A_LS/π), top of the union,
    the angles θ_Va and θ_Ha [deg], the balance angle θ_b [deg] of the energy with the
    liquid–air factor c = ``factor`` under the hydrostatic pressure of ``fluid``'s density
    and gravity (config.fluid; NaN before the drop wets the wall), mean and largest speed."""
    g = ev.geometry
    volume = float(g.volume.sum())
    wetted = float(g.wall_area[:, 0].sum())
    a = math.sqrt(wetted / math.pi)
    free = g.exposed_area > 0.0
    height = float(np.max(state.positions[free, 2] + state.radii[free])) if free.any() else 0.0
    speed = np.linalg.norm(state.velocity, axis=1)
    try:
        cap = volume_matched_cap(state.positions, state.radii, g.exposed_area, volume, 0.0)
        excess = float(g.exposed_area.sum()) / cap_surface_area(cap["radius"],
                                                                cap["centre_height"])
    except ValueError:
        cap = {"angle": math.nan, "height": math.nan, "base_radius": math.nan}
        excess = math.nan
    try:
        rates = wall_mode_rates(state.positions, state.radii, FLOOR, g, fluid.gravity)
        balance = math.degrees(balance_angle(rates, factor,
                                             fluid.density / fluid.surface_tension)[0])
    except ValueError:
        balance = math.nan
    return {"t": state.t, "volume": volume, "wetted_area": wetted,
            "angle_cap_deg": math.degrees(cap["angle"]), "cap_height": cap["height"],
            "cap_base_radius": cap["base_radius"], "area_excess": excess, "base_radius": a,
            "height": height,
            "angle_volume_deg": math.degrees(cap_angle_from_volume(volume, a)) if a > 0 else 180.0,
            "angle_height_deg": math.degrees(2.0 * math.atan2(height, a)),
            "balance_angle_deg": balance,
            "mean_speed": float(speed.mean()), "max_speed": float(speed.max())}


def slice_picture(path, frames, gamma, contact_angles):
    """PNG of the slice |y − ȳ| < r of each frame (label, state, evaluation): particles coloured
    by pressure, arrows of the liquid–air force −γ ∂A_LA/∂x_i (black) and of the wetting force
    γ Σ_w cos θ_w ∂A_LS,w/∂x_i (green), as in the paper's Figs. 3–4."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(frames), figsize=(5.5 * len(frames), 4.5), squeeze=False)
    for ax, (label, s, ev) in zip(axes[0], frames):
        g = ev.geometry
        la = -gamma * g.free_surface_gradient
        wet = gamma * np.einsum("w,wik->ik", np.cos(contact_angles), g.wetted_area_gradient)
        centre = np.average(s.positions, axis=0, weights=s.mass)
        rel = (s.positions - [centre[0], centre[1], 0.0]) * 1e3
        sl = np.abs(rel[:, 1]) < s.radii.max() * 1e3
        p = ev.pressure[sl]
        lo, hi = float(p.min()), float(p.max())
        if hi - lo < PLOT_UNIFORM_PRESSURE_SPAN:
            mid, half = 0.5 * (lo + hi), 0.5 * PLOT_UNIFORM_PRESSURE_SPAN
            lo, hi = mid - half, mid + half
        sc = ax.scatter(rel[sl, 0], rel[sl, 2], c=p, s=25, cmap="coolwarm", vmin=lo, vmax=hi)
        # one scale for both kinds of arrow: the largest is a fifth of the slice's extent
        big = max(float(np.abs(la[sl]).max(initial=0.0)), float(np.abs(wet[sl]).max(initial=0.0)))
        extent = float(np.ptp(rel[sl, 0])) if sl.any() else 1.0
        scale = big / (0.2 * extent) if big > 0.0 else 1.0
        for force, colour in ((la, "k"), (wet, "g")):
            ax.quiver(rel[sl, 0], rel[sl, 2], force[sl, 0], force[sl, 2], color=colour,
                      width=0.004, angles="xy", scale_units="xy", scale=scale)
        ax.axhline(0.0, color="0.3", lw=2)
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("z [mm]")
        ax.set_title(f"{label}\nblack −γ∂A_LA/∂x, green γ cosθ ∂A_LS/∂x", fontsize=9)
        fig.colorbar(sc, ax=ax, label="p [Pa]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
