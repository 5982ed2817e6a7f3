"""The explicit step's limit from a diffusion on the particle graph (docs/method.md §8).

AUSM+-up's pressure diffusion moves mass from denser to lighter particles,
ṁ_ij = k_ij (ρ_i − ρ_j) (fvpm.fluxes.riemann.ausm_up_diffusion_weights), so that on a frozen
geometry the densities obey

    dρ/dt = −V⁻¹ L ρ,      L = Σ_pairs k_ij (e_i − e_j)(e_i − e_j)ᵀ,

L the weighted graph Laplacian of the pairs and V = diag(V_i). V⁻¹L is similar to the
symmetric positive semi-definite S = V^(−½) L V^(−½), so its eigenvalues are real and lie in
[0, λ_max]. An explicit Runge–Kutta step whose stability interval on the negative real axis
has length s (fvpm.options.INTEGRATORS) is stable on it for Δt λ_max ≤ s.

Bounds, with r_i = K_i/V_i and K_i = Σ_j k_ij the rate of particle i alone:

- λ_max ≥ max_i r_i, the Rayleigh quotient of S at e_i (rigorous);
- λ_max ≤ 2 max_i r_i by Gershgorin's theorem (rigorous), attained by the odd–even mode of a
  bipartite arrangement (a 1-D chain);
- in 3-D packings most neighbourhoods are not bipartite, and λ_max is close to the lower
  bound: 1.09–1.16 max r_i on jittered lattices at r/Δx = 1.0, 1.05–1.09 at 1.2, 1.07 on the
  random packing of the cube drop (measured with dense and sparse eigensolvers). A step from
  Gershgorin's bound would be 1.7–1.9 times shorter than needed there; a step from the lower
  bound is unstable on a bipartite arrangement.

So λ_max itself is computed: :func:`diffusion_spectral_radius` runs a fixed number of
Lanczos iterations (LANCZOS_ITERATIONS; Lanczos, J. Res. Nat. Bur. Standards 45, 1950: the
top eigenvalue of the tridiagonal matrix they build, the top Ritz value, is the largest
Rayleigh quotient of S over the Krylov space) on S from a fixed pseudo-random start (the
result depends only on the state: a run resumed from a checkpoint continues bit for bit) and
returns the larger of the top Ritz value and max r_i, both lower bounds of λ_max that
converge to it or bound it closely (measured after 20 iterations: 0.985–0.999 of λ_max on
50 jittered lattices of 216 and 1000 particles, 0.9995 on the cube drop's 5864). The time step
takes a safety factor below the limit (numerics.diffusion_factor) for the remaining
underestimate and for the change of the sound speeds within the step.
"""

import numpy as np
from numba import njit, prange

from fvpm.constants import LANCZOS_BREAKDOWN, LANCZOS_ITERATIONS
from fvpm.geometry.pairs import pair_partner

__all__ = ["diffusion_spectral_radius", "diffusion_time_step"]


@njit(cache=True, parallel=True)
def _rows(pd, weights, scale):
    """(neighbour (2P,), coefficient (2P,)): row i of S's off-diagonal part, −k_ij V_i^(−½)
    V_j^(−½), as entries pd.start[i]:pd.start[i+1] (the order of pd's CSR of pairs)."""
    neighbour = np.empty(pd.pair.shape[0], np.int64)
    coefficient = np.empty(pd.pair.shape[0])
    for i in prange(pd.start.shape[0] - 1):
        for s in range(pd.start[i], pd.start[i + 1]):
            j = pair_partner(pd, s)
            neighbour[s] = j
            coefficient[s] = -weights[pd.pair[s]] * scale[i] * scale[j]
    return neighbour, coefficient


@njit(cache=True, parallel=True)
def _product(start, neighbour, coefficient, diagonal, x, out):
    """out = S x for S in rows (start, neighbour, coefficient) plus its diagonal. Each row is
    summed in a fixed order: no races, the same bits on any number of threads."""
    for i in prange(x.shape[0]):
        acc = diagonal[i] * x[i]
        for s in range(start[i], start[i + 1]):
            acc += coefficient[s] * x[neighbour[s]]
        out[i] = acc


def diffusion_time_step(pd, weights, volume, interval: float, factor: float,
                        cap: float = np.inf) -> float:
    """[s] factor·interval/λ_max, the step limit of the diffusion (module docstring), or inf
    where it cannot be below ``cap`` (the step the other limits allow): Gershgorin's bound
    λ_max ≤ 2 max_i r_i then proves factor·interval/λ_max ≥ cap, and the Lanczos iterations
    are skipped. interval: s of the integrator; factor: numerics.diffusion_factor."""
    if len(weights) == 0:
        return np.inf
    weights = np.ascontiguousarray(weights, dtype=np.float64)
    volume = np.asarray(volume, dtype=np.float64)
    rate = _rates(pd, weights, volume)
    top = float(rate.max())
    if top <= 0.0 or factor * interval / (2.0 * top) >= cap:
        return np.inf
    return factor * interval / _lanczos(pd, weights, volume, rate, LANCZOS_ITERATIONS)


def _rates(pd, weights, volume):
    """(N,) [1/s] r_i = K_i/V_i, K_i = Σ_j k_ij."""
    n = len(volume)
    return (np.bincount(pd.first, weights=weights, minlength=n)
            + np.bincount(pd.second, weights=weights, minlength=n)) / volume


def diffusion_spectral_radius(pd, weights, volume,
                              iterations: int = LANCZOS_ITERATIONS) -> float:
    """[1/s] λ_max of V⁻¹L (module docstring), estimated from below: the larger of the top Ritz
    value of ``iterations`` Lanczos steps (with full reorthogonalisation) and max_i K_i/V_i.

    pd: the pairs (fvpm.geometry.PairData: first, second and their CSR); weights: (P,)
    [m³/s] k_ij ≥ 0; volume: (N,) [m³]. 0 when there are no pairs.
    """
    if len(weights) == 0:
        return 0.0
    weights = np.ascontiguousarray(weights, dtype=np.float64)
    volume = np.asarray(volume, dtype=np.float64)
    return _lanczos(pd, weights, volume, _rates(pd, weights, volume), iterations)


def _lanczos(pd, weights, volume, rate, iterations):
    """max(top Ritz value of ``iterations`` Lanczos steps on S, max r_i) for
    diffusion_spectral_radius; rate: r_i, the diagonal of S."""
    n = len(volume)
    neighbour, coefficient = _rows(pd, weights, 1.0 / np.sqrt(volume))
    basis = np.empty((min(iterations, n) + 1, n))
    q = np.random.default_rng(0).standard_normal(n)
    basis[0] = q / np.linalg.norm(q)
    alpha, beta = [], []
    z = np.empty(n)
    for k in range(min(iterations, n)):
        _product(pd.start, neighbour, coefficient, rate, basis[k], z)
        alpha.append(float(basis[k] @ z))
        # full reorthogonalisation against every earlier vector (k + 1 ≤ 21 of them)
        z -= basis[:k + 1].T @ (basis[:k + 1] @ z)
        b = float(np.linalg.norm(z))
        if b <= LANCZOS_BREAKDOWN * abs(alpha[0]):    # an invariant subspace
            break
        beta.append(b)
        basis[k + 1] = z / b
    m = len(alpha)
    tri = np.diag(alpha) + np.diag(beta[:m - 1], 1) + np.diag(beta[:m - 1], -1)
    return max(float(np.linalg.eigvalsh(tri)[-1]), float(rate.max()))
