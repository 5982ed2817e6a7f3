"""The wetted-area gradient of the wetting force (paper eq 30–34, docs/method.md §6–7), and the
balance of a drop on a wall with its discrete energy.

On a wall w of contact angle θ_w the surface energy is γ (A_LA − Σ_w cos θ_w A_LS,w), so the
wetting part of the force on particle i is γ Σ_w cos θ_w ∂A_LS,w/∂x_i. The wetted areas
A_LS,w are the unions of the discs the balls cut out of the wall planes, clipped by the other
walls (:mod:`fvpm.geometry.walls`); their gradient is exact, from the arcs of the union that
move with each ball.

The balance angle (:func:`wall_mode_rates`, :func:`balance_angle`). A drop at rest on one
wall, with a pressure p that is uniform or hydrostatic (p = p_0 + ρ g·x), feels from the
pressure and gravity together the net force p_i E_i on particle i (E_i = ∂V/∂x_i, the exposed
vector: the wetted discs lie on the fixed wall; for a linear pressure the flux balance with
the consistent pressure force gives p_i E_i − V_i ∇p, and −V_i ∇p = −ρ V_i g cancels the
weight), and the surface force −γ (c ∂A_LA/∂x_i − cos θ ∂A_LS/∂x_i), c the liquid–air factor
(eq 29's, or 1). Their virtual work vanishes for every displacement field δx_i, in particular
for the two that change the shape of a drop without moving the wall:

    λ (spreading):  δx_i = (x_i − p_w) − h_i n_w,  the part along the wall (h_i = (x_i − p_w)·n_w);
    μ (stretching): δx_i = h_i n_w,                 the part normal to it.

With Q_m = Σ_i δx_i·∂Q/∂x_i (m = λ, μ; Q = V, A_LA, A_LS) and G_m = Σ_i g·(x_i − p_w) E_i·δx_i
this is, for each mode,

    (p_0/γ) V_m + (ρ/γ) G_m = c A_LA,m − cos θ A_LS,m,

two linear equations for p_0/γ and cos θ. For a smooth spherical cap of radius R and centre
height d without gravity the same two modes give A_LA,λ = A + I, A_LA,μ = A − I with
I = 2π(R³ + d³)/(3R), A_LS,λ = 2 A_LS, A_LS,μ = 0, V_λ = 2V, V_μ = V, and the two equations
are Young–Laplace: p = 2γ/R and cos θ = −d/R. Solved with the discrete rates of a drop of balls
they give the angle θ_b at which that arrangement is in balance with its discrete energy. A
drop that has reached that balance has θ_b = θ, and its macroscopic angle differs from θ by
how far the discrete rates are from those of the smooth cap: this separates a bias of the
energy (θ_b = θ, the angle off) from a drop held off its balance (θ_b ≠ θ): by inertia while
it moves, or at rest by a pressure that is neither uniform nor hydrostatic (the
particle-scale stresses of a pinned contact line).
"""

import math

import numpy as np

from fvpm.constants import BALANCE_DET_TOL
from fvpm.geometry import compute_geometry
from fvpm.geometry.walls import wetted_area_gradient as _wetted_area_gradient

__all__ = ["wetted_area_gradient", "wall_mode_rates", "balance_angle"]


def wetted_area_gradient(centres, radii, walls) -> np.ndarray:
    """∂A_LS,w/∂x_i (W, N, 3) [m]: centres (N, 3), radii (N,), walls = (points (W, 3), unit
    normals (W, 3) into the fluid). Raises ValueError naming the argument, the particle and
    the wall (:func:`fvpm.geometry.walls.wetted_area_gradient`)."""
    return _wetted_area_gradient(centres, radii, walls)


def wall_mode_rates(centres, radii, walls, geometry=None, gravity=None) -> np.ndarray:
    """(4, 2) rates of a drop on ONE wall under the spreading (λ) and stretching (μ) modes
    (module docstring): rows [V_λ, V_μ] [m³], [A_LA,λ, A_LA,μ] [m²], [A_LS,λ, A_LS,μ] [m²],
    the derivatives at s = 1 of the fluid volume and of the two areas when the centres' offsets
    from the wall point are scaled by s along the wall (λ) or normal to it (μ), the radii
    fixed; and [G_λ, G_μ] [m⁵/s²], the hydrostatic pressure's work per unit ρ (zero without
    gravity).

    centres (N, 3) [m], radii (N,) [m], walls = (points (1, 3), unit normals (1, 3)) as in
    :func:`fvpm.geometry.compute_geometry`; geometry: that function's result for these inputs,
    if already computed (its order must be that of ``centres``); gravity: (3,) [m/s²] or None.
    Exact: the dot products of the modes with the exact gradients E_i, ∂A_LA/∂x_i and
    ∂A_LS/∂x_i. ValueError unless exactly one wall is given.
    """
    if walls is None or np.asarray(walls[0]).reshape(-1, 3).shape[0] != 1:
        raise ValueError("walls: the balance of a drop needs exactly one wall "
                         "(points (1, 3), normals (1, 3))")
    x = np.asarray(centres, dtype=np.float64)
    g = compute_geometry(x, radii, walls=walls) if geometry is None else geometry
    point = np.asarray(walls[0], dtype=np.float64).reshape(3)
    normal = np.asarray(walls[1], dtype=np.float64).reshape(3)
    normal = normal / np.linalg.norm(normal)
    y = x - point
    height = y @ normal
    stretch = np.outer(height, normal)
    spread = y - stretch
    head = y @ (np.zeros(3) if gravity is None else np.asarray(gravity, dtype=np.float64))
    gradients = (g.exposed_vector, g.free_surface_gradient, g.wetted_area_gradient[0],
                 head[:, None] * g.exposed_vector)
    return np.array([[np.einsum("ij,ij->", mode, grad) for mode in (spread, stretch)]
                     for grad in gradients])


def balance_angle(rates, factor: float = 1.0,
                  density_over_tension: float = 0.0) -> tuple[float, float]:
    """(θ_b [rad], p_0/γ [1/m]): the contact angle and the pressure over γ at the wall point at
    which the modes' virtual work vanishes (module docstring), for the rates of
    :func:`wall_mode_rates`, the liquid–air factor c = ``factor`` and ρ/γ [s²/m³] (the
    hydrostatic part; 0 without gravity). θ_b is NaN where the solution has |cos θ| > 1.
    ValueError where the two equations do not determine them (e.g. no wetted area).
    """
    rates = np.asarray(rates, dtype=np.float64)
    (v_l, v_m), (a_l, a_m), (s_l, s_m) = rates[:3]
    g_l, g_m = rates[3] if len(rates) > 3 else (0.0, 0.0)
    det = v_m * s_l - s_m * v_l
    scale = abs(v_m * s_l) + abs(s_m * v_l)
    if not (math.isfinite(det) and abs(det) > BALANCE_DET_TOL * scale):
        raise ValueError(f"rates: the spreading and stretching modes do not determine the "
                         f"balance (determinant {det:.3g}; is any of the drop wetted?)")
    f_l = factor * a_l - density_over_tension * g_l
    f_m = factor * a_m - density_over_tension * g_m
    pressure = (f_m * s_l - s_m * f_l) / det
    cos_b = (v_m * f_l - v_l * f_m) / det
    return (math.acos(cos_b) if -1.0 <= cos_b <= 1.0 else math.nan), pressure
