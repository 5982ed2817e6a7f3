"""ALE particle shifting: the particles drift down the gradient of their overlap energy.

FVPM lets the particles move with any velocity ẋ: eq 3–6 carry the mass and momentum across
the moving interfaces, so the scheme stays conservative whatever ẋ is, and the particles may
be kept regular instead of following the fluid (an arbitrary Lagrangian–Eulerian method, as
in Nestor, Basa & Quinlan's particle velocity correction for FVPM). Lagrangian particles are
stretched by the flow (at the hyperbolic points of a Taylor–Green vortex until holes open
between the balls); a shift has to respond to the *arrangement*, not only to the volume: a
uniformly stretched block keeps every V_i, so a shift up the volume gradient does not see it.

The energy: U = Σ_{i<j} |Ω_i ∩ Ω_j|, the sum of the pair overlap (lens) volumes. It is
½(∫ σ² dV − ∫ σ dV) over the union, with σ the number of balls covering a point and ∫ σ dV
fixed, so by Cauchy–Schwarz it is smallest for the most even coverage of the largest union:
it rises when a hole opens (the union shrinks) or when the balls bunch. Its gradient is exact
and pairwise: d|Ω_i ∩ Ω_j|/d d_ij = −π ρ_ij², ρ_ij the radius of the two spheres' common
circle, ρ² = r_i² − a², a = (d² + r_i² − r_j²)/(2d), so

    −∂U/∂x_i = π Σ_j ρ_ij² (x_i − x_j)/d_ij                     (a soft pair repulsion)

and the shift velocity is gradient descent on U on the acoustic time scale,

    δẋ_i = ale · a₀ · (−∂U/∂x_i)/(π r_i²) = ale · a₀ · Σ_j (ρ_ij²/r_i²) (x_i − x_j)/d_ij,

with a₀ the configured sound speed (fluid.sound_speed) and ale = numerics.ale. Linearised on
a cubic lattice at r/Δx = 1 the restoring rate is about 5 ale a₀/Δx, i.e. about 1.5 ale per
acoustic step at CFL 0.3. On the Taylor–Green vortex (r/Δx = 1.1, n = 24) ale = 0.1 runs
smoothly and 0.4 drives density variations past 3 % within 20 steps; the case runs at 0.15,
which its less dissipative κ = 1/2 reconstruction needs to keep every hole closed.

A perfect lattice is an equilibrium of any such pair energy (each ball is a centre of
symmetry of its neighbours), also when the flow stretches it uniformly: the rearrangement
that relieves the stretch has to be seeded. Lattice noise does it at coarse resolution; the
`taylor-green` case jitters its lattice by 5 % of Δx, without which holes still open at
n = 24 at t ≈ 0.14 L/U (and close again by 0.28).

Boundaries: the missing neighbours beyond a free surface or a wall unbalance the repulsion of
every particle within reach of them (up to 2r deep), which would push those layers out of the
fluid or into the wall. So within one interaction range of the free surface (the particle or
one of its neighbours exposed) the shift keeps only its part tangent to the surface, whose
normal is taken as Σ E_j over the particle and its neighbours; and within 2 r_i of a wall only
its part in the wall plane (the surface moves with the fluid, no mass crosses it, and no
particle is pushed into a wall).
"""

import math

import numpy as np
from numba import njit, prange

from fvpm.constants import PROJECTION_TOL

__all__ = ["shift_velocity", "overlap_force", "overlap_force_reference", "overlap_energy"]


@njit(cache=True, inline="always")
def _circle_radius_sq(d, ri, rj):
    """ρ² of the common circle of spheres (r_i, r_j) with centres d apart (0 if they do not
    cross: apart, or one inside the other)."""
    a = (d * d + ri * ri - rj * rj) / (2.0 * d)
    return max(ri * ri - a * a, 0.0)


@njit(cache=True, parallel=True)
def _overlap_force(pd, radii):
    """(N, 3) −∂U/∂x_i / π = Σ_j ρ_ij² (x_i − x_j)/d_ij over the pairs of ``pd`` (CSR gather:
    each pair's term is computed from (first, second) alike from both ends, so the two
    particles receive exactly opposite values)."""
    out = np.zeros((radii.shape[0], 3))
    for i in prange(pd.n_owned):
        f0 = 0.0
        f1 = 0.0
        f2 = 0.0
        for s in range(pd.start[i], pd.start[i + 1]):
            p = pd.pair[s]
            d0, d1, d2 = pd.disp[p, 0], pd.disp[p, 1], pd.disp[p, 2]
            d = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            if d == 0.0:
                continue
            w = pd.sign[s] * _circle_radius_sq(d, radii[pd.first[p]], radii[pd.second[p]]) / d
            # disp = x_second − x_first: the first particle is pushed along −disp
            f0 -= w * d0
            f1 -= w * d1
            f2 -= w * d2
        out[i, 0] = f0
        out[i, 1] = f1
        out[i, 2] = f2
    return out


def overlap_force(pd, radii) -> np.ndarray:
    """(N, 3) [m²] −∂U/∂x_i / π of the overlap energy U (module docstring) for the pairs of
    ``pd`` (:class:`fvpm.geometry.PairData`) and the radii (N,) [m]."""
    return _overlap_force(pd, np.ascontiguousarray(radii, dtype=np.float64))


def overlap_force_reference(first, second, disp, radii) -> np.ndarray:
    """Slow reference of :func:`overlap_force`: a Python loop over the pairs (tests)."""
    out = np.zeros((len(radii), 3))
    for i, j, d in zip(first, second, np.asarray(disp, dtype=np.float64)):
        dist = float(np.linalg.norm(d))
        ri, rj = float(radii[i]), float(radii[j])
        a = (dist * dist + ri * ri - rj * rj) / (2.0 * dist)
        term = max(ri * ri - a * a, 0.0) * d / dist
        out[i] -= term
        out[j] += term
    return out


def overlap_energy(first, second, disp, radii) -> float:
    """U = Σ_pairs |Ω_i ∩ Ω_j| [m³] from the closed-form lens volume
    π (r_i + r_j − d)² (d² + 2d(r_i + r_j) − 3(r_i − r_j)²)/(12 d) (the sum of the two
    spherical caps cut by the common plane, e.g. Weisstein, "Sphere-Sphere Intersection",
    MathWorld; spheres that cross;
    one inside the other counts its whole volume): the energy whose gradient the shift
    follows, for finite-difference tests."""
    total = 0.0
    for i, j, d in zip(first, second, np.asarray(disp, dtype=np.float64)):
        dist = float(np.linalg.norm(d))
        ri, rj = float(radii[i]), float(radii[j])
        if dist >= ri + rj:
            continue
        if dist <= abs(ri - rj):
            total += 4.0 / 3.0 * math.pi * min(ri, rj) ** 3
            continue
        total += (math.pi * (ri + rj - dist) ** 2
                  * (dist * dist + 2.0 * dist * (ri + rj) - 3.0 * (ri - rj) ** 2) / (12.0 * dist))
    return total


def shift_velocity(geometry, radii, ale, speed, wall_normals) -> np.ndarray:
    """(N, 3) [m/s] δẋ_i = ale · speed · (−∂U/∂x_i)/(π r_i²) on ``geometry`` (its pair data,
    exposed vectors, wall shares and heights), projected on the plane tangent to the free
    surface near it and to every wall near it (module docstring). speed: a₀ [m/s];
    wall_normals (W, 3)."""
    shift = (ale * speed / radii ** 2)[:, None] * overlap_force(geometry.pair_data, radii)
    normals = [_surface_normal_near(geometry)]
    for w in range(geometry.wall_area.shape[1]):
        near = (geometry.wall_height[:, w] < 2.0 * radii)[:, None]
        normals.append(np.where(near, wall_normals[w], 0.0))
    return _project_out(shift, normals)


def _surface_normal_near(geometry) -> np.ndarray:
    """(N, 3) Σ E_j over the particle and its neighbours where any of them is exposed (A > 0),
    zero elsewhere: the outward normal of the free surface within one interaction range."""
    pd = geometry.pair_data
    exposed = np.where((geometry.exposed_area > 0.0)[:, None], geometry.exposed_vector, 0.0)
    total = exposed.copy()
    np.add.at(total, pd.first, exposed[pd.second])
    np.add.at(total, pd.second, exposed[pd.first])
    return total


def _project_out(vectors, normals):
    """``vectors`` (N, 3) minus their parts in the span of the rows of ``normals`` (a list of
    (N, 3), zero rows where a constraint does not apply), by Gram–Schmidt per particle."""
    basis = []
    for n in normals:
        u = n.copy()
        for b in basis:
            u -= np.einsum("ij,ij->i", u, b)[:, None] * b
        size = np.linalg.norm(u, axis=1)
        keep = size > PROJECTION_TOL * np.linalg.norm(n, axis=1)
        u[keep] /= size[keep, None]
        u[~keep] = 0.0
        basis.append(u)
    out = vectors.copy()
    for b in basis:
        out -= np.einsum("ij,ij->i", out, b)[:, None] * b
    return out
