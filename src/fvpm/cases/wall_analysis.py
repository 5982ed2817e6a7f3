"""Analysis of the wall cases (sessile drop, drop impact, hydrostatic column, dam break):
exact references and measurements from particle data, independent of the solver.

Units are SI (lengths in m, pressures in Pa, angles in radians) unless stated. The wall of a
drop is the plane z = z_w with the liquid above it (normal +z); the back wall of a dam break is
the plane x = x0 with the liquid at x > x0.
"""

import csv
import math
from importlib import resources

import numpy as np

__all__ = ["spherical_cap", "contact_angle_from_cap", "fit_sphere", "sphere_contact_angle",
           "fitted_contact_angle", "cap_volume", "cap_surface_area", "volume_matched_cap",
           "segment_area", "volume_matched_segment", "cap_height",
           "wetted_radius", "hydrostatic_pressure", "hydrostatic_error", "surge_front",
           "martin_moyce_front", "compare_front", "plot_front", "MARTIN_MOYCE_SOURCE"]

#: The source of martin_moyce_1952_n2.csv, for captions and reports.
MARTIN_MOYCE_SOURCE = ("Martin & Moyce (1952), Phil. Trans. R. Soc. A 244, 312-324, Fig. 3, "
                       "n² = 2;\ndigitised in PySPH (pypr/pysph, pysph/examples/db_exp_data.py)")

_MM_FILE = "martin_moyce_1952_n2.csv"


# --- sessile drop: spherical cap -----------------------------------------------------------

def spherical_cap(volume: float, angle: float):
    """(R, height, base_radius) [m] of the spherical cap of volume V [m³] that meets a plane at
    the contact angle θ [rad] (measured inside the liquid, 0 < θ < π): the shape of a drop at
    rest on a wall when gravity is negligible (Bond number ≪ 1).

    V = (π R³ / 3)(2 − 3 cos θ + cos³θ), so R = [3V / (π(2 − 3 cos θ + cos³θ))]^(1/3); the
    height is R(1 − cos θ) and the base (wetted) radius R sin θ.
    """
    if not volume > 0.0:
        raise ValueError(f"volume: must be > 0, got {volume!r}")
    if not 0.0 < angle < math.pi:
        raise ValueError(f"angle: must be in (0, π) rad, got {angle!r}")
    c = math.cos(angle)
    radius = (3.0 * volume / (math.pi * (2.0 - 3.0 * c + c ** 3))) ** (1.0 / 3.0)
    return radius, radius * (1.0 - c), radius * math.sin(angle)


def contact_angle_from_cap(height: float, base_radius: float) -> float:
    """Contact angle θ = 2 atan(H / a) [rad] of a cap of height H and base radius a [m].

    Exact for a spherical cap: H = R(1 − cos θ), a = R sin θ, and (1 − cos θ)/sin θ = tan(θ/2).
    For any other shape it is the angle of the spherical cap with the same H and a.
    """
    if not (height > 0.0 and base_radius > 0.0):
        raise ValueError(f"height and base_radius: must be > 0, got {height!r}, "
                         f"{base_radius!r}")
    return 2.0 * math.atan2(height, base_radius)


def fit_sphere(points):
    """(centre (3,), radius) [m] of the sphere fitted to points (M, 3) [m], M ≥ 4.

    Algebraic least squares: |x|² = 2 c·x + k is linear in (c, k), k = R² − |c|² (Kåsa's
    circle fit in 3-D). It minimises Σ (|x − c|² − R²)², not the geometric distances: it is
    exact on exact points, and with noise σ ≪ R nearly the geometric fit. The points are
    shifted to their mean first (conditioning). ValueError when the points do not determine
    a sphere (fewer than 4, or all on one plane or circle).
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 4:
        raise ValueError(f"points: must be an (M, 3) array with M >= 4, got shape {p.shape}")
    fit = _kasa(p)
    if fit is None:
        raise ValueError("points: they lie on one plane or circle, no sphere is determined")
    return fit


def _kasa(p):
    """(centre (D,), radius) of the algebraic least-squares sphere (D = 3) or circle (D = 2)
    through points p (M, D) (:func:`fit_sphere`), or None when they do not determine one."""
    mean = p.mean(axis=0)
    q = p - mean
    a = np.column_stack([2.0 * q, np.ones(len(q))])
    sol, _, rank, _ = np.linalg.lstsq(a, (q * q).sum(axis=1), rcond=None)
    if rank < p.shape[1] + 1:
        return None
    c, k = sol[:-1], sol[-1]
    return c + mean, float(math.sqrt(k + c @ c))


def _matching_radius(content, d: float, target: float, start: float) -> float:
    """R ≥ |d| with content(R, d) = target, by bisection: the content above the wall (volume
    of a cap, area of a segment) of a sphere or circle whose centre lies d above it grows with
    R from its value at R = |d| (0, or the whole ball) to ∞."""
    lo = abs(d)
    hi = max(2.0 * lo, start, 1e-300)
    while content(hi, d) < target:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if content(mid, d) > target:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def sphere_contact_angle(centre, radius: float, wall_z: float) -> float:
    """Contact angle θ [rad] at which the sphere (centre [m], radius R [m]) meets the wall
    z = z_w, measured inside the liquid, the liquid being the part of the ball above the wall.

    cos θ = (z_w − c_z) / R: a centre below the wall gives a cap smaller than a half ball,
    θ < 90°; a centre above it, θ > 90°. ValueError if the sphere misses the plane.
    """
    cos_t = (wall_z - float(centre[2])) / radius
    if not -1.0 <= cos_t <= 1.0:
        raise ValueError(f"the sphere (centre z = {centre[2]!r}, R = {radius!r}) does not meet "
                         f"the wall z = {wall_z!r}")
    return math.acos(cos_t)


def fitted_contact_angle(points, wall_z: float) -> float:
    """Contact angle θ [rad] of the sphere fitted (:func:`fit_sphere`) to points (M, 3) [m] on
    the free surface of a drop resting on the wall z = z_w.

    Which points: the fit sees only what it is given. Particle centres of the free-surface
    particles lie about a centre depth δ (~Δx/2 on a lattice) inside the liquid surface; they
    give the centre right but R − δ, so cos θ is scaled by R/(R − δ): θ moves away from 90° by
    about |cot θ| · δ/R. Measured with the surface centres (a lattice face neighbour missing)
    of cubic-lattice caps at r/Δx = 1.2, more than Δx above the wall: R_fit − R = −0.4 …
    −0.6 Δx; θ = 140° comes out 143.5° … 145.7° (R/Δx = 10 … 6), 90° as 91° … 93°, and 40°
    as 38.9° … 39.9° at R/Δx = 20 … 16 (at R/Δx = 12 the cap has three layers and the fit
    gives 47°). Points next to the wall (the contact line region, where the surface is not a
    sphere on the particle scale) are better left out by the caller.
    """
    centre, radius = fit_sphere(points)
    return sphere_contact_angle(centre, radius, wall_z)


def cap_volume(radius: float, centre_height: float) -> float:
    """Volume [m³] of the part above a wall of the ball of radius R whose centre lies d above
    the wall (−R ≤ d ≤ R): the cap of height H = R + d, V = π H² (3R − H)/3."""
    h = radius + centre_height
    return math.pi * h * h * (3.0 * radius - h) / 3.0


def cap_surface_area(radius: float, centre_height: float) -> float:
    """Curved (liquid–air) area [m²] of the part above a wall of the sphere of radius R whose
    centre lies d above the wall: 2π R H with the cap height H = R + d clamped to [0, 2R]
    (the whole sphere when it has left the wall, d ≥ R)."""
    return 2.0 * math.pi * radius * min(max(radius + centre_height, 0.0), 2.0 * radius)


def volume_matched_cap(positions, radii, free_surface, volume: float, wall_z: float) -> dict:
    """The macroscopic spherical cap of a drop on the wall z = z_w, away from its contact line:
    the centre c of the sphere fitted (:func:`fit_sphere`) to the centres of the free-surface
    particles that the wall does not cut (z_i − z_w > r_i), and the radius R_s for which the
    cap of that sphere above the wall holds the drop's volume V (Σ V_i).

    Why: the centres lie about δ ~ Δx/2 inside the union's surface, which moves the fitted
    radius but not the fitted centre (:func:`fitted_contact_angle`); the volume fixes the
    radius of the surface itself. The contact-line zone (balls cut by the wall) is left out,
    because there the union of balls cannot follow a wedge: its outermost ball meets the wall
    at arccos(−h/r), about 115° for a centre at h = Δx/2 with r = 1.2 Δx, whatever θ. The
    wetted area A_LS ends at that ball's disc, short of where the macroscopic cap meets the
    wall, so angles from A_LS (:func:`fvpm.cases.wall_drops.cap_angle_from_volume`) carry the
    contact-line zone with them. Measured on lattice-filled caps, whose macroscopic angle
    arccos(−d/R_V) is known from the union volume of the uncut ball (tests/
    test_wall_analysis.py): this cap is within 0.9° of it at R/Δx = 8 … 12 for θ = 40°, 90°,
    140° (2.7° at R/Δx = 6), the cap from V and A_LS 6 … 9° off at 40° and 3° at 90°.

    free_surface: (N,) mask or exposed areas A_i (> 0: on the free surface). Returns angle θ
    [rad], radius R_s, centre_height d = c_z − z_w, height H = R_s + d and base radius
    a = √(R_s² − d²) [m]. A fitted centre so high that the ball of volume V would not reach
    the wall (the drop has left it) gives θ = π, a = 0 and H = 2 R_s. ValueError (from
    :func:`fit_sphere`) when fewer than 4 such particles do not determine a sphere.
    """
    p = np.asarray(positions, dtype=np.float64)
    r = np.asarray(radii, dtype=np.float64)
    pick = (np.asarray(free_surface) > 0) & (p[:, 2] - wall_z > r)
    centre, fitted = fit_sphere(p[pick])
    d = float(centre[2]) - wall_z
    if d > 0.0 and volume <= 4.0 / 3.0 * math.pi * d ** 3:
        rs = (3.0 * volume / (4.0 * math.pi)) ** (1.0 / 3.0)
        return {"angle": math.pi, "radius": rs, "centre_height": d, "height": 2.0 * rs,
                "base_radius": 0.0}
    rs = _matching_radius(cap_volume, d, volume, fitted)
    cos_t = min(1.0, max(-1.0, -d / rs))
    return {"angle": math.acos(cos_t), "radius": rs, "centre_height": d, "height": rs + d,
            "base_radius": math.sqrt(max(rs * rs - d * d, 0.0))}


def segment_area(radius: float, centre_height: float) -> float:
    """Area [m²] of the part above a wall of the disc of radius R whose centre lies d above the
    wall (−R ≤ d ≤ R): R² arccos(−d/R) + d √(R² − d²) (0 at d = −R, πR²/2 at d = 0, πR² at
    d = R). The cross-section of a ridge (a drop that is a straight cylinder along the wall)."""
    return (radius * radius * math.acos(max(-1.0, min(1.0, -centre_height / radius)))
            + centre_height * math.sqrt(max(radius * radius - centre_height ** 2, 0.0)))


def volume_matched_segment(positions, radii, free_surface, area: float, wall_z: float) -> dict:
    """The macroscopic circular segment of a ridge on the wall z = z_w (a drop periodic along
    y, straight contact lines along y): the 2-D counterpart of :func:`volume_matched_cap`.

    The circle fitted (Kåsa, in the x–z plane) to the free-surface centres that the wall does
    not cut (z_i − z_w > r_i), its radius R_s the one for which the segment above the wall
    has the ridge's cross-section area (Σ V_i / L_y, :func:`segment_area`). A ridge's contact
    lines keep their length whatever the angle, so a line tension τ that does not depend on
    the angle cannot move its angle, while it moves a drop's by cos θ_app − cos θ = −τ/(γ a)
    (a the base radius): benchmarks/sessile_ridge.py.

    Returns angle θ = arccos(−d/R_s) [rad], radius R_s, centre_height d [m]. ValueError when
    fewer than 3 such particles do not determine a circle.
    """
    p = np.asarray(positions, dtype=np.float64)
    r = np.asarray(radii, dtype=np.float64)
    pick = (np.asarray(free_surface) > 0) & (p[:, 2] - wall_z > r)
    q = p[pick][:, [0, 2]]
    if len(q) < 3:
        raise ValueError(f"free-surface particles clear of the wall: {len(q)}, need >= 3")
    fit = _kasa(q)
    if fit is None:
        raise ValueError("points: they lie on one line, no circle is determined")
    d = float(fit[0][1]) - wall_z
    rs = _matching_radius(segment_area, d, area, fit[1])
    return {"angle": math.acos(min(1.0, max(-1.0, -d / rs))), "radius": rs, "centre_height": d}


def cap_height(positions, radii, wall_z: float, free_surface=None) -> float:
    """Height H [m] of a drop on the wall z = z_w: max over the particles (those with
    free_surface true or > 0, if given: a mask or the exposed areas A_i) of z_i + r_i − z_w.

    This is the top of the union of the balls, a biased estimator of the height of the
    liquid: the top ball reaches r − Δx/2 beyond the top of its lattice cell (0.7 Δx at
    r/Δx = 1.2), give or take the up to Δx at which the lattice cuts the cap. Measured on
    cubic-lattice caps (r/Δx = 1.2, R/Δx = 6 … 10, θ = 40°, 90°, 140°; tests/
    test_wall_analysis.py): H − R(1 − cos θ) = +0.2 … +1.1 Δx, i.e. +0.2 … +0.9 r.
    """
    z, r = _pick(positions, radii, free_surface)
    return float((z[:, 2] + r).max() - wall_z)


def wetted_radius(positions, radii, wall_z: float, axis=None) -> float:
    """Base radius a [m] of a drop on the wall z = z_w: the largest distance from the drop
    axis (the vertical line through axis = (x, y) [m], default the mean (x, y) of the
    particles) reached by the wetted discs of the balls that meet the wall.

    A ball at height h = z_i − z_w with |h| < r_i wets a disc of radius ρ = √(r_i² − h²)
    about its centre's projection, which reaches ρ beyond it. Like :func:`cap_height` this is
    the union's footprint, biased high on a lattice drop: the outermost first-layer ball
    (h = Δx/2) reaches √(r² − Δx²/4) − Δx/2 beyond its cell (0.59 Δx at r/Δx = 1.2), and for
    θ > 90° the first layer, at Δx/2 above the wall, lies where the cap is wider than its
    base by about −cot θ · Δx/2. Measured on cubic-lattice caps (r/Δx = 1.2, R/Δx = 6 … 10):
    a − R sin θ = +0.1 … +0.4 Δx at θ = 40°, +0.8 … +1.0 Δx at 90°, +1.3 … +1.6 Δx at 140°
    (up to 1.4 r). With :func:`cap_height`, θ = 2 atan(H/a) of such a lattice cap is off by
    +3° … +13° at 40°, −4° … −1° at 90°, −9° … −5° at 140°: the estimate resolves angles only
    where R/Δx is large. ValueError if no ball meets the wall.
    """
    p, r = _pick(positions, radii, None)
    h = p[:, 2] - wall_z
    touching = np.abs(h) < r
    if not touching.any():
        raise ValueError(f"no ball meets the wall z = {wall_z!r}")
    centre = p[:, :2].mean(axis=0) if axis is None else np.asarray(axis, dtype=np.float64)
    rho = np.sqrt(r[touching] ** 2 - h[touching] ** 2)
    dist = np.linalg.norm(p[touching, :2] - centre, axis=1)
    return float((dist + rho).max())


def _pick(positions, radii, mask):
    """Positions (N, 3) and radii (N,) as arrays, restricted to mask (bool, or > 0)."""
    p = np.asarray(positions, dtype=np.float64)
    r = np.broadcast_to(np.asarray(radii, dtype=np.float64), (len(p),))
    if mask is not None:
        m = np.asarray(mask)
        m = m if m.dtype == bool else m > 0.0
        p, r = p[m], r[m]
    if len(p) == 0:
        raise ValueError("no particle selected (empty data or free-surface mask)")
    return p, r


# --- hydrostatic column --------------------------------------------------------------------

def hydrostatic_pressure(z, surface_z: float, density: float, gravity: float, eos=None):
    """Gauge pressure p(z) [Pa] of liquid at rest (density ρ0 [kg/m³] at p = 0, gravity g
    [m/s²] along −z) whose free surface is z = z_s [m].

    eos None: incompressible, p = ρ0 g (z_s − z). eos = (a, n): the weakly compressible liquid
    of the Tait equation p = B((ρ/ρ0)^n − 1), B = ρ0 a²/n (paper eq 2), the solution of
    dp/dz = −ρ(p) g: with q = 1 + p/B, q^(−1/n) dq = −(ρ0 g/B) dz, so
        p = B [(1 + (n − 1) g (z_s − z)/a²)^(n/(n−1)) − 1],
    which exceeds ρ0 g (z_s − z) by the fraction ≈ ρ0 g (z_s − z)/(2 ρ0 a²) (the liquid below
    is denser).
    """
    depth = surface_z - np.asarray(z, dtype=np.float64)
    if eos is None:
        return density * gravity * depth
    a, n = eos
    b = density * a * a / n
    return b * np.expm1(n / (n - 1.0) * np.log1p((n - 1.0) * gravity * depth / (a * a)))


def hydrostatic_error(z, pressure, surface_z: float, depth: float, density: float,
                      gravity: float, below=None, eos=None) -> float:
    """max |p_i − p(z_i)| / (ρ0 g H) over the particles with z_i < below (all if None), p the
    hydrostatic pressure of :func:`hydrostatic_pressure` (incompressible, or of the Tait
    liquid ``eos`` = (a, n)): the pressure error of a column of depth H [m] relative to its
    bottom pressure.

    ``below`` lets the caller leave out the particles near the free surface, where a particle
    pressure is the mean over a ball that sticks out of the liquid.
    """
    z = np.asarray(z, dtype=np.float64)
    p = np.asarray(pressure, dtype=np.float64)
    sel = np.ones(len(z), dtype=bool) if below is None else z < below
    if not sel.any():
        raise ValueError(f"no particle below z = {below!r}")
    ref = hydrostatic_pressure(z[sel], surface_z, density, gravity, eos)
    return float(np.abs(p[sel] - ref).max() / (density * gravity * depth))


# --- dam break -----------------------------------------------------------------------------

def surge_front(positions, radii, exposed, x0: float = 0.0) -> float:
    """Surge front [m]: the largest x_i + r_i − x0 over the free-surface particles (exposed:
    a bool mask, or the exposed areas A_i, taken > 0), measured from the back wall x = x0.

    The ball reaches r_i beyond its centre, so this is the front of the union of the
    free-surface balls, like the front a photograph of the experiment shows.
    """
    p, r = _pick(positions, radii, exposed)
    return float((p[:, 0] + r).max() - x0)


def martin_moyce_front(column_width_in: float = 2.25):
    """(T, Z) of the dam-break surge front measured by Martin & Moyce (1952) for the column
    of height 2a and width a (n² = 2) with a = column_width_in [inch] (1.125 or 2.25).

    T = t √(2g/a), Z = z/a with z the front's distance from the back wall. Source (see the
    header of data/martin_moyce_1952_n2.csv): J. C. Martin and W. J. Moyce, Phil. Trans. R.
    Soc. Lond. A 244, 312–324 (1952), doi:10.1098/rsta.1952.0006, Fig. 3, as digitised in
    PySPH, pypr/pysph: pysph/examples/db_exp_data.py (mm_data_1, mm_data_2). The data start
    at T ≈ 0.83 (Z ≈ 1.2). For T ≤ 3 the two sizes differ by up to 4.2 % in Z (at T = 2.95;
    each series interpolated to the other's times): a scale effect of the experiment or the
    reading of the figure, and a floor under the error a simulation can be said to reach.
    """
    text = (resources.files("fvpm.cases") / "data" / _MM_FILE).read_text(encoding="utf-8")
    rows = list(csv.DictReader(line for line in text.splitlines() if not line.startswith("#")))
    sizes = sorted({float(row["a_in"]) for row in rows})
    if column_width_in not in sizes:
        raise ValueError(f"column_width_in: must be one of {sizes} (inch), got "
                         f"{column_width_in!r}")
    sel = [row for row in rows if float(row["a_in"]) == column_width_in]
    return (np.array([float(row["T"]) for row in sel]),
            np.array([float(row["Z"]) for row in sel]))


def compare_front(t_s, front_m, column_width: float, gravity: float, t_max: float = 3.0,
                  column_width_in: float = 2.25):
    """Simulated surge front (times t_s [s], front [m] from the back wall) against Martin &
    Moyce: Z_sim = front/a interpolated (linearly) to the data times T ≤ t_max, T = t √(2g/a).

    Returns {"max_relative_error": max |Z_sim − Z| / Z, "table": [{"T", "Z_data", "Z_sim",
    "relative_error"}, …]}. ValueError if the simulation does not cover those data times
    (a short run would otherwise be compared on fewer points without saying so).
    """
    t_s = np.asarray(t_s, dtype=np.float64)
    z_s = np.asarray(front_m, dtype=np.float64) / column_width
    if t_s.shape != z_s.shape or t_s.ndim != 1 or len(t_s) < 2:
        raise ValueError("t_s and front_m: must be 1-D arrays of one length >= 2")
    if np.any(np.diff(t_s) <= 0.0):
        raise ValueError("t_s: must increase strictly")
    T_s = t_s * math.sqrt(2.0 * gravity / column_width)
    T, Z = martin_moyce_front(column_width_in)
    keep = T <= t_max
    T, Z = T[keep], Z[keep]
    if T.size == 0:
        raise ValueError(f"t_max = {t_max!r}: no data point at T <= t_max (the data start at "
                         "T = 0.83)")
    if T_s[0] > T[0] or T_s[-1] < T[-1]:
        raise ValueError(f"the simulation covers T = {T_s[0]:.3g} … {T_s[-1]:.3g}; the data "
                         f"to compare lie at T = {T[0]:.3g} … {T[-1]:.3g} (t_max = {t_max})")
    z_i = np.interp(T, T_s, z_s)
    rel = np.abs(z_i - Z) / Z
    table = [{"T": float(a), "Z_data": float(b), "Z_sim": float(c), "relative_error": float(d)}
             for a, b, c, d in zip(T, Z, z_i, rel)]
    return {"max_relative_error": float(rel.max()), "table": table}


def plot_front(path, t_s, front_m, column_width: float, gravity: float, label: str = "fvpm"):
    """PNG at path of the simulated surge front Z = front/a against T = t √(2g/a), with the
    Martin & Moyce points (both column sizes), the source named in the caption."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    T_s = np.asarray(t_s, dtype=np.float64) * math.sqrt(2.0 * gravity / column_width)
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    ax.plot(T_s, np.asarray(front_m, dtype=np.float64) / column_width, "-", label=label)
    for size, marker in ((1.125, "o"), (2.25, "s")):
        T, Z = martin_moyce_front(size)
        ax.plot(T, Z, marker, mfc="none", color="k",
                label=f"Martin & Moyce (1952), a = {size} in")
    ax.set_xlabel("T = t √(2g/a)")
    ax.set_ylabel("Z = z / a")
    t_hi = max(float(T_s[-1]), 1.0)
    ax.set_xlim(0.0, t_hi)
    shown = [np.asarray(front_m, dtype=np.float64) / column_width]
    for size in (1.125, 2.25):
        T, Z = martin_moyce_front(size)
        shown.append(Z[T <= t_hi])
    ax.set_ylim(0.0, 1.1 * max(float(np.max(z, initial=1.0)) for z in shown))
    ax.set_title("Dam break (n² = 2): surge front")
    ax.legend(loc="upper left", fontsize=8)
    fig.text(0.01, 0.01, "Data: " + MARTIN_MOYCE_SOURCE, fontsize=6.5)
    fig.tight_layout(rect=(0.0, 0.06, 1.0, 1.0))
    fig.savefig(path, dpi=120)
    plt.close(fig)
