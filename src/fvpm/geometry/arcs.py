"""Closed-form integrals along one arc of a cap circle on a sphere (pure scalar functions).

A cap circle on the sphere S_i (centre at the origin, radius r) is written
    x(t) = h u + ρ (cos t a + sin t b),  a × b = u,  ρ² + h² = r²,
so that increasing t runs counter-clockwise around u: the cap {x·u > h} lies on the left when
seen from outside the sphere, i.e. t increasing is the positive orientation of the cap's
boundary. Everything in this module is exact up to round-off.
"""


from numba import njit

from fvpm.geometry.fastmath import atan2

__all__ = ["arc_vector_area", "pole_frame", "pole_angle", "arc_pole_area", "weight"]


@njit(cache=True)
def weight(n):
    """w(n) = 1/(n+1) − 1/n, the top-hat weight of eq 16 with n counting OTHER balls.

    docs/method.md §2: the paper's eq 16 written with σ = σ⁻ = n+1 gives the wrong weight; this is the
    weight that follows from eq 8 and eq 14. w(0) is never used (a face inside a ball has
    n ≥ 1); it returns 0 so that prefix sums over arcs stay finite.
    """
    if n <= 0:
        return 0.0
    return 1.0 / (n + 1.0) - 1.0 / n


@njit(cache=True)
def arc_vector_area(h, rho, ux, uy, uz, ax, ay, az, bx, by, bz, dt, s0, c0, s1, c1):
    """½ ∫ x × dx along the arc t0 → t1 (docs/method.md §4), origin at the sphere centre.

    With c = h u:  ½ ∫ x × dx = ½ [ ρ² Δt u − h ρ ((sin t1 − sin t0) a − (cos t1 − cos t0) b) ].
    s0, c0, s1, c1 are sin/cos of t0 and t1. Summed over the boundary arcs of a face (each with
    its orientation) this is the face's area vector S_P = ∫_P n̂ dA (paper eq 19–21).
    """
    ds = s1 - s0
    dc = c1 - c0
    q = 0.5 * rho * rho * dt
    p = 0.5 * h * rho
    return (q * ux - p * (ds * ax - dc * bx),
            q * uy - p * (ds * ay - dc * by),
            q * uz - p * (ds * az - dc * bz))


@njit(cache=True)
def pole_frame(r, h, rho, ux, uy, uz, ax, ay, az, bx, by, bz, px, py, pz):
    """Constants of the area 1-form of :func:`arc_pole_area` for one circle and pole p̂.

    The area of a region P of the sphere is A_P = ∮_{∂P} ω + 4π r² [p̂ ∈ P] with
        ω = −r (x × dx)·p̂ / (r − x·p̂),        dω = dA away from the point r p̂.
    On the circle, (x × dx)·p̂ = ρ² σ_u − h ρ R cos ψ and r − x·p̂ = D − ρ R cos ψ, with
    σ_u = p̂·u, R cos ψ = σ_a cos t + σ_b sin t (σ_a = p̂·a, σ_b = p̂·b), D = r − h σ_u. Since
    D² − ρ² R² = (r σ_u − h)², the integrand reduces to h + r (r σ_u − h) / (D − ρ R cos ψ),
    whose antiderivative is elementary (Gradshteyn & Ryzhik 2.553.3, with E = ρ R):
        ∫ dψ / (D − E cos ψ) = (ψ + 2 atan2(E sin ψ, D + k − E cos ψ)) / k,  k = |r σ_u − h|.
    The atan2 form has no branch cut along the circle since D + k − E cos ψ ≥ k > 0.
    Returns (ρ σ_a, ρ σ_b, D + k, sign(r σ_u − h), k); k/r is the distance of the pole from the
    circle (in cosine), which the pole choice keeps away from zero; sign > 0 iff p̂ is in the cap.
    """
    su = px * ux + py * uy + pz * uz
    ea = rho * (px * ax + py * ay + pz * az)
    eb = rho * (px * bx + py * by + pz * bz)
    g = r * su - h
    k = abs(g)
    sgn = 1.0 if g > 0.0 else -1.0
    return ea, eb, r - h * su + k, sgn, k


@njit(cache=True)
def pole_angle(cos_t, sin_t, ea, eb, dk):
    """atan2(E sin ψ, D + k − E cos ψ) at the point of angle t (see :func:`pole_frame`).

    E sin ψ = ρ (σ_a sin t − σ_b cos t) and E cos ψ = ρ (σ_a cos t + σ_b sin t).
    """
    # the polynomial atan2 of fvpm.geometry.fastmath (≤ 2 ulp); the denominator is ≥ k > 0,
    # so the result lies in (−π/2, π/2)
    return atan2(ea * sin_t - eb * cos_t, dk - (ea * cos_t + eb * sin_t))


@njit(cache=True)
def arc_pole_area(r, h, sgn, dt, g0, g1):
    """∫ ω along the arc (see :func:`pole_frame`); g0, g1 are :func:`pole_angle` at its ends.

    ∫ ω = −r [ h Δt + r sgn (Δt + 2 (g1 − g0)) ]. For the full circle with the pole outside the
    cap this is 2π r² (1 − cos α), the cap area.
    """
    return -r * (h * dt + r * sgn * (dt + 2.0 * (g1 - g0)))
