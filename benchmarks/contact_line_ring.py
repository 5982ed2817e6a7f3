"""The contact-line ring of drops on the floor z = 0, and how its height moves the balance.

The ring is the outermost band of wetted balls: those whose centre lies within one lattice
spacing Δx = r/kernel_ratio of the largest distance of a wetted centre from the axis of the
wetted balls (the vertical line through their mean position). For each checkpoint of
`sessile-drop` or a drop impact this prints the ring's heights against those of the wetted
balls inside it (in Δx), the macroscopic angle of the arrangement
(:func:`fvpm.cases.wall_analysis.volume_matched_cap`), its balance angle θ_b with the run's
energy (:func:`fvpm.surface_tension.balance_angle`, with the run's liquid–air and wetting
factors), the surface forces on the ring balls along the wall normal (liquid–air, its
contact-line part, and wetting parts of the exact gradient, mean per ring ball), and all of
these again with the ring alone moved to each ``--height`` (the rest of the arrangement
kept). docs/walls.md, says what it shows: the ring's height is a lever of several
degrees per tenth of Δx on the balance.

Run:  python benchmarks/contact_line_ring.py --angle 40 RUN/theta40/checkpoints/*.h5
                                            [--height 0.5 [--height 0.8 ...]]

--angle is the wall's contact angle of the runs (a checkpoint does not hold it: `sessile-drop`
builds its wall from `case.contact_angles`, one run per angle, the last one in RUN itself).

The hydrostatic part of the balance is left out (the sessile drops run without gravity; for
a drop impact θ_b differs from the case's by that part). About a second per checkpoint.
"""

import argparse
import math
import tomllib

import numpy as np

from fvpm.cases.wall_analysis import volume_matched_cap
from fvpm.cases.wall_drops import FLOOR, liquid_air_factor
from fvpm.geometry import compute_geometry
from fvpm.options import WETTING_ENERGIES
from fvpm.output.checkpoint import read_checkpoint
from fvpm.surface_tension import balance_angle, wall_mode_rates, wetting_factor


def ring_mask(positions, wetted, spacing: float) -> np.ndarray:
    """(N,) mask of the ring: wetted balls (mask ``wetted``) whose distance from the axis of
    the wetted balls is within ``spacing`` [m] of the largest such distance."""
    x = np.asarray(positions, dtype=np.float64)
    wetted = np.asarray(wetted, dtype=bool)
    axis = x[wetted, :2].mean(axis=0)
    rho = np.linalg.norm(x[:, :2] - axis, axis=1)
    return wetted & (rho > rho[wetted].max() - spacing)


def ring_forces(geometry, ring, factor: float, gamma: float, angle: float):
    """(liquid–air, its contact-line part, wetting) [N]: the mean wall-normal surface forces
    on the balls of mask ``ring`` of ``geometry`` (on the floor, normal +z): −γ c ∂A_LA/∂z_i
    (all of it: pair and wall terms), −γ c times the wall terms alone (the free arcs of the
    ball's wall circle) and γ cos θ ∂A_LS/∂z_i; c = ``factor``, θ = ``angle`` [rad]. One ball
    at height h: −2πγ c r (all of it at the wall) and −2πγ h cos θ."""
    liquid_air = -gamma * factor * geometry.free_surface_gradient[ring, 2]
    contact_line = -gamma * factor * geometry.free_surface_wall_gradient[ring, 2]
    wetting = gamma * math.cos(angle) * geometry.wetted_area_gradient[0][ring, 2]
    return float(np.mean(liquid_air)), float(np.mean(contact_line)), float(np.mean(wetting))


def ring_state(x, r, ring, factor: float, gamma: float, angle: float,
               wetting: float = 1.0, geometry=None) -> dict:
    """Macroscopic angle and θ_b [deg] of the arrangement x (N, 3), radii r on the floor,
    with the liquid–air factor c = ``factor`` and the wetting energy's factor s = ``wetting``
    (numerics.wetting_correction), and :func:`ring_forces` on mask ``ring`` (its wetting part
    times s); geometry: compute_geometry's result for x, if already computed."""
    g = compute_geometry(x, r, walls=FLOOR) if geometry is None else geometry
    cap = volume_matched_cap(x, r, g.exposed_area, g.volume.sum(), 0.0)
    rates = wall_mode_rates(x, r, FLOOR, geometry=g)
    liquid_air, contact_line, wetting_force = ring_forces(g, ring, factor, gamma, angle)
    return {"macroscopic": math.degrees(cap["angle"]),
            "balance": math.degrees(balance_angle(rates, factor / wetting)[0]),
            "force_liquid_air": liquid_air, "force_contact_line": contact_line,
            "force_wetting": wetting * wetting_force}


def ring_report(x, r, factor: float, spacing: float, gamma: float, angle: float,
                heights=(), wetting: float = 1.0) -> dict:
    """The ring of one arrangement (module docstring): its heights over Δx and the median
    height of the wetted balls inside it, and :func:`ring_state` of the arrangement as it is
    (key None) and with the ring moved to each of ``heights`` [Δx]."""
    g = compute_geometry(x, r, walls=FLOOR)
    wetted = g.wall_area[:, 0] > 0.0
    ring = ring_mask(x, wetted, spacing)
    states = {None: ring_state(x, r, ring, factor, gamma, angle, wetting, g)}
    for h in heights:
        y = x.copy()
        y[ring, 2] = h * spacing
        states[h] = ring_state(y, r, ring, factor, gamma, angle, wetting)
    return {"ring": int(ring.sum()), "wetted": int(wetted.sum()),
            "ring_height": np.quantile(x[ring, 2] / spacing, [0.0, 0.5, 1.0]),
            "inner_height": float(np.median(x[wetted & ~ring, 2] / spacing)),
            "states": states}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("checkpoints", nargs="+", help="checkpoints of drops on the floor")
    p.add_argument("--angle", type=float, required=True,
                   help="contact angle θ [deg] of the wall of these runs")
    p.add_argument("--height", type=float, action="append", dest="heights",
                   help="a height [Δx] to move the ring to (repeatable; default 0.5)")
    args = p.parse_args(argv)
    heights = args.heights or [0.5]
    print("heights in Δx; angles in degrees; the wall-normal surface forces on a ring ball "
          "[N], mean: F_LA liquid–air (F_CL its contact-line part), F_wet wetting")
    for path in args.checkpoints:
        cp = read_checkpoint(path)
        x, r = cp.arrays["positions"], cp.arrays["radii"]
        config = tomllib.loads(cp.config_toml)
        spacing = float(r[0]) / config["case"]["kernel_ratio"]
        numerics = config["numerics"]
        energy = numerics["surface_tension_correction"]
        factor = liquid_air_factor(energy, float(r[0]), spacing)
        wetting = float(wetting_factor(numerics.get("wetting_correction", WETTING_ENERGIES[0]),
                                       energy, r[:1], spacing)[0])
        rep = ring_report(x, r, factor, spacing, config["fluid"]["surface_tension"],
                          math.radians(args.angle), heights, wetting)
        lo, mid, hi = rep["ring_height"]
        print(f"{str(path)[-60:]}: θ {args.angle:g}, {rep['wetted']} wetted balls, ring of "
              f"{rep['ring']}: heights {lo:.3f} / {mid:.3f} / {hi:.3f} (min / median / max), "
              f"inner median {rep['inner_height']:.3f}")
        for h, st in rep["states"].items():
            where = "as it is" if h is None else f"ring at {h:g}"
            print(f"    {where:>12s}: macroscopic {st['macroscopic']:7.2f}  θ_b "
                  f"{st['balance']:7.2f}  F_LA {st['force_liquid_air']:+.2e}  F_CL "
                  f"{st['force_contact_line']:+.2e}  F_wet {st['force_wetting']:+.2e}")


if __name__ == "__main__":
    main()
