"""Analysis of drop oscillations: period and decay estimates from a deformation signal, and
the n = 2 period of the particle drop itself, predicted from its exact geometry.

The prediction separates what the particle representation does to Rayleigh's frequency (its
surface stiffness and where its mass sits) from what time integration and numerical
dissipation add: a run that matches it has no other period error.
"""

import numpy as np

from fvpm.constants import MODE_STRAIN_STEP
from fvpm.geometry import compute_geometry

__all__ = ["measured_period", "measured_decay_time", "fit_damped_oscillation",
           "damped_oscillation", "strain_mode_stiffness", "discrete_rayleigh_period"]


def measured_period(t, d):
    """Mean spacing of the zero crossings of d(t) (linear interpolation) × 2; None if < 2."""
    s = np.sign(d)
    idx = np.flatnonzero((s[:-1] < 0) != (s[1:] < 0))
    idx = idx[t[idx] > 0.0]
    zeros = [t[k] - d[k] * (t[k + 1] - t[k]) / (d[k + 1] - d[k]) for k in idx]
    zeros = [z for z in zeros if z > 1e-12]
    if len(zeros) < 2:
        return None
    return float(2.0 * np.mean(np.diff(zeros)))


def measured_decay_time(t, d):
    """τ from the ratio of the first and last extrema of |d| (None if fewer than two)."""
    a = np.abs(d)
    peaks = [k for k in range(1, len(a) - 1) if a[k] >= a[k - 1] and a[k] > a[k + 1]]
    if len(peaks) < 2 or a[peaks[-1]] >= a[peaks[0]]:
        return None
    k0, k1 = peaks[0], peaks[-1]
    return float((t[k1] - t[k0]) / np.log(a[k0] / a[k1]))


def _damped_fit_residual(t, d, omega, rate):
    """Least-squares residual and coefficients of d ≈ c + e^(−rate·t)(a cos ωt + b sin ωt),
    linear in (c, a, b) for fixed (ω, rate)."""
    e = np.exp(-rate * t)
    basis = np.column_stack([np.ones_like(t), e * np.cos(omega * t), e * np.sin(omega * t)])
    coef, *_ = np.linalg.lstsq(basis, d, rcond=None)
    r = d - basis @ coef
    return float(r @ r), coef


def fit_damped_oscillation(t, d, omega_guess):
    """Fit d(t) = c + A e^(−t/τ) cos(ωt + φ) by least squares; returns (ω, τ, c, A, φ).

    The mean offset c absorbs the small static deformation a lattice drop settles to, which
    biases zero-crossing periods. (c, a, b) are solved linearly for each (ω, 1/τ); these two
    are found by a grid search (ω in [0.5, 2]·omega_guess, 1/τ in [0, ω/2]) refined by
    shrinking the grid around the best point until ω is fixed to 1e-9 relative.
    """
    t, d = np.asarray(t, dtype=np.float64), np.asarray(d, dtype=np.float64)
    w_lo, w_hi, l_lo, l_hi = 0.5 * omega_guess, 2.0 * omega_guess, 0.0, 0.5 * omega_guess
    best = None
    for _ in range(60):
        ws, ls = np.linspace(w_lo, w_hi, 21), np.linspace(l_lo, l_hi, 21)
        best = min(((_damped_fit_residual(t, d, w, lam)[0], w, lam) for w in ws for lam in ls))
        _, w, lam = best
        dw, dl = 2.0 * (ws[1] - ws[0]), 2.0 * (ls[1] - ls[0])
        w_lo, w_hi = max(w - dw, 1e-3 * omega_guess), w + dw
        l_lo, l_hi = max(lam - dl, 0.0), lam + dl
        if dw < 1e-9 * w:
            break
    _, w, lam = best
    _, (c, a, b) = _damped_fit_residual(t, d, w, lam)
    tau = 1.0 / lam if lam > 0.0 else float("inf")
    return float(w), float(tau), float(c), float(np.hypot(a, b)), float(np.arctan2(-b, a))


def damped_oscillation(t, omega, tau, offset, amplitude, phase):
    """c + A e^(−t/τ) cos(ωt + φ), the model of :func:`fit_damped_oscillation`."""
    return offset + amplitude * np.exp(-np.asarray(t) / tau) * np.cos(omega * np.asarray(t)
                                                                        + phase)


def strain_mode_stiffness(area_volume, h=MODE_STRAIN_STEP):
    """Capillary stiffness per γ of the n = 2 strain mode, K/γ = A'' − λ V'' [m²].

    ``area_volume(e, s)`` returns (A, V) of the body whose points move to (1 + s) x + e ξ,
    ξ = (−x/2, −y/2, z): e is the mode amplitude, s a uniform dilation. A'' and V'' are
    fourth-order central differences in e; λ = dA/dV under the dilation (central differences
    in s) is the Lagrange multiplier of the volume: γλ is the pressure jump that balances the
    body's surface at rest by virtual work (2/R for a sphere), and −γλV'' is the work of that
    pressure on the second-order volume change of the strain.
    """
    f = [area_volume(k * h, 0.0) for k in (-2, -1, 0, 1, 2)]
    area, vol = np.array([x[0] for x in f]), np.array([x[1] for x in f])
    stencil = np.array([-1.0, 16.0, -30.0, 16.0, -1.0]) / (12.0 * h * h)
    (a_lo, v_lo), (a_hi, v_hi) = area_volume(0.0, -h), area_volume(0.0, h)
    lam = (a_hi - a_lo) / (v_hi - v_lo)
    return float(stencil @ area - lam * (stencil @ vol))


def discrete_rayleigh_period(positions, radii, mass, gamma, factor=1.0):
    """Period [s] of the n = 2 mode of a particle drop, from its exact geometry, no dynamics.

    The particles are moved along Rayleigh's mode, the linear strain ξ_i = (−x/2, −y/2, z)
    about the centre of mass (radii fixed), and ω² = K/M with K = factor·γ·K/γ of
    :func:`strain_mode_stiffness` on the exact free-surface area and union volume, and the
    inertia M = Σ m_i |ξ_i|² of the mass at the centres. For a continuous sphere the same
    formula gives Rayleigh's ω² = 8γ/(ρR³) (tested). ``factor`` is eq 29's (1 − 1/η²) when all
    pairs share it (equal radii). Units: positions and radii [m], mass [kg], γ [N/m].
    """
    positions = np.asarray(positions, dtype=np.float64)
    com = np.average(positions, axis=0, weights=mass)
    x = positions - com
    xi = np.column_stack([-0.5 * x[:, 0], -0.5 * x[:, 1], x[:, 2]])

    def area_volume(e, s):
        g = compute_geometry(np.ascontiguousarray(com + (1.0 + s) * x + e * xi), radii)
        return g.exposed_area.sum(), g.volume.sum()

    stiffness = factor * gamma * strain_mode_stiffness(area_volume)
    inertia = float(np.dot(mass, (xi * xi).sum(axis=1)))
    return float(2.0 * np.pi * np.sqrt(inertia / stiffness))
