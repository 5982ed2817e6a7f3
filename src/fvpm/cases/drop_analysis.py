"""Analysis of drop oscillations: period and decay estimates from a deformation signal."""

import numpy as np

from fvpm.constants import FIT_OMEGA_TOL

__all__ = ["measured_period", "measured_decay_time", "fit_damped_oscillation",
           "damped_oscillation"]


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

    The offset c absorbs the mean deformation the drop oscillates about (the rest shape of the
    particles and the prolate bias of a finite amplitude), which biases zero-crossing periods.
    (c, a, b) are solved linearly for each (ω, 1/τ); these two are found by a grid search
    (ω in [0.5, 2]·omega_guess, 1/τ in [0, ω/2]) refined by shrinking the grid around the best
    point until ω is fixed to FIT_OMEGA_TOL relative.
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
        if dw < FIT_OMEGA_TOL * w:
            break
    _, w, lam = best
    _, (c, a, b) = _damped_fit_residual(t, d, w, lam)
    tau = 1.0 / lam if lam > 0.0 else float("inf")
    return float(w), float(tau), float(c), float(np.hypot(a, b)), float(np.arctan2(-b, a))


def damped_oscillation(t, omega, tau, offset, amplitude, phase):
    """c + A e^(−t/τ) cos(ωt + φ), the model of :func:`fit_damped_oscillation`."""
    return offset + amplitude * np.exp(-np.asarray(t) / tau) * np.cos(omega * np.asarray(t)
                                                                        + phase)
