"""Parallel loop over spheres and assembly of the pair and particle quantities (eq 5, 7, 12)."""

import numpy as np
from numba import njit, prange

from fvpm.domain.periodic import min_image
from fvpm.geometry.pairs import empty_pair_arrays
from fvpm.geometry.sphere import STATUS_OK, partition_sphere, workspace

__all__ = ["all_spheres", "assemble"]


@njit(cache=True, parallel=True)
def all_spheres(centres, radii, box, wall_points, wall_normals, start, index, kmax, poles,
                n_chunks):
    """Partition every sphere; each sphere writes only its own neighbour slots (no races).

    wall_points, wall_normals: (W, 3) plane walls (W may be 0), see partition_sphere.
    Returns slot_gamma (M,3) = Γ_ji, slot_area (M,) = G_ji and slot_grad (M,3) (the part of
    ∂A_free/∂x_i from the free-surface arcs shared with j) for the entry i→j, and per sphere:
    self_area, exposed_area A_i, exposed_vector E_i, status, pole margin, wall_grad (the
    particle–wall part of ∂A_free/∂x_i, from the contact-line arcs).
    Spheres are processed in ``n_chunks`` contiguous chunks (one workspace each). Each sphere
    is computed independently of the others and of the thread that runs it, so the results do
    not depend on the number of threads or chunks.
    """
    n = radii.shape[0]
    m_slots = index.shape[0]
    slot_gamma = np.zeros((m_slots, 3))
    slot_area = np.zeros(m_slots)
    slot_grad = np.zeros((m_slots, 3))
    self_area = np.zeros(n)
    exp_area = np.zeros(n)
    exp_vec = np.zeros((n, 3))
    status = np.zeros(n, dtype=np.int64)
    margin = np.zeros(n)
    wall_grad = np.zeros((n, 3))
    for ch in prange(n_chunks):
        ws = workspace(kmax, wall_points.shape[0], False)
        for i in range(ch * n // n_chunks, (ch + 1) * n // n_chunks):
            st, nc, na, sa, ea, ex, ey, ez, mg, wx, wy, wz = partition_sphere(
                i, centres, radii, box, wall_points, wall_normals, start, index, poles, False,
                ws)
            status[i] = st
            margin[i] = mg
            if st != STATUS_OK:
                continue
            self_area[i] = sa
            exp_area[i] = ea
            exp_vec[i, 0] = ex
            exp_vec[i, 1] = ey
            exp_vec[i, 2] = ez
            wall_grad[i, 0] = wx
            wall_grad[i, 1] = wy
            wall_grad[i, 2] = wz
            s0 = start[i]
            for s in range(start[i + 1] - s0):
                slot_gamma[s0 + s, 0] = ws.acc[s, 0]
                slot_gamma[s0 + s, 1] = ws.acc[s, 1]
                slot_gamma[s0 + s, 2] = ws.acc[s, 2]
                slot_area[s0 + s] = ws.acc[s, 3]
                slot_grad[s0 + s, 0] = ws.acc[s, 4]
                slot_grad[s0 + s, 1] = ws.acc[s, 5]
                slot_grad[s0 + s, 2] = ws.acc[s, 6]
    return (slot_gamma, slot_area, slot_grad, self_area, exp_area, exp_vec, status, margin,
            wall_grad)


@njit(cache=True, parallel=True)
def assemble(centres, radii, box, start, index, reverse, slot_gamma, slot_area, slot_grad,
             self_area):
    """Pair data, B_i, V_i and ∂A_free/∂x_i from the slot sums, in the order of the arrays.

    box: (3,) periods (0 = not periodic): x_l − x_k is the minimum-image displacement.
    For the entry s = (k→l), slot_gamma[s] = Γ_lk (on S_k inside B_l) and
    slot_gamma[reverse[s]] = Γ_kl. Then Δ_kl = Γ_kl − Γ_lk (eq 5), B_k = −Σ_l Δ_kl (eq 7), and
    the exact volume of eq 12 by the divergence theorem (docs/method.md §3 item 4):
        V_k = ⅓ [ r_k Σ_P A_P/(n_P+1) + Σ_l ( r_l G_kl + (x_l − x_k)·Γ_kl ) ].
    grad: ∂A_free/∂x_k = Σ_l ½ (F_kl − F_lk) (eq 25–28): each shared free-surface arc enters
    both spheres' sums with opposite signs, so Σ_k grad_k = 0 to round-off.
    Pairs (k, l), k < l, are numbered row by row (so they come out sorted); the neighbour CSR
    (start, its entries) is also the per-particle CSR of the pairs. Each particle sums its own
    entries: no races, deterministic sums.
    Returns first, second, disp, gamma_ij, gamma_ji, delta, area, surface_gradient, pair, sign
    (the fields of :class:`fvpm.geometry.pairs.PairData`), boundary, volume, grad.
    """
    n = radii.shape[0]
    m = index.shape[0]
    count = np.zeros(n + 1, np.int64)
    for k in prange(n):
        c = 0
        for s in range(start[k], start[k + 1]):
            if index[s] > k:
                c += 1
        count[k + 1] = c
    for k in range(n):
        count[k + 1] += count[k]
    n_pairs = count[n]
    (first, second, disp, gamma_ij, gamma_ji, delta, area,
     surface_gradient) = empty_pair_arrays(n_pairs)
    pair = np.empty(m, np.int64)
    sign = np.empty(m)
    boundary = np.zeros((n, 3))
    volume = np.zeros(n)
    grad = np.zeros((n, 3))
    for k in prange(n):
        bx = 0.0
        by = 0.0
        bz = 0.0
        v = radii[k] * self_area[k]
        g0 = 0.0
        g1 = 0.0
        g2 = 0.0
        p = count[k]
        for s in range(start[k], start[k + 1]):
            j = index[s]
            t = reverse[s]
            # the shared arcs seen from both spheres, antisymmetrised: exact ± pair values
            h0 = 0.5 * (slot_grad[s, 0] - slot_grad[t, 0])
            h1 = 0.5 * (slot_grad[s, 1] - slot_grad[t, 1])
            h2 = 0.5 * (slot_grad[s, 2] - slot_grad[t, 2])
            g0 += h0
            g1 += h1
            g2 += h2
            bx -= slot_gamma[t, 0] - slot_gamma[s, 0]
            by -= slot_gamma[t, 1] - slot_gamma[s, 1]
            bz -= slot_gamma[t, 2] - slot_gamma[s, 2]
            d0 = min_image(centres[j, 0] - centres[k, 0], box[0])
            d1 = min_image(centres[j, 1] - centres[k, 1], box[1])
            d2 = min_image(centres[j, 2] - centres[k, 2], box[2])
            v += radii[j] * slot_area[t]
            v += d0 * slot_gamma[t, 0] + d1 * slot_gamma[t, 1] + d2 * slot_gamma[t, 2]
            if j > k:
                first[p] = k
                second[p] = j
                disp[p, 0] = d0
                disp[p, 1] = d1
                disp[p, 2] = d2
                a2 = 0.0
                for x in range(3):
                    gamma_ij[p, x] = slot_gamma[t, x]     # on S_j inside B_k
                    gamma_ji[p, x] = slot_gamma[s, x]     # on S_k inside B_j
                    dx = slot_gamma[t, x] - slot_gamma[s, x]
                    delta[p, x] = dx
                    a2 += dx * dx
                area[p] = np.sqrt(a2)
                surface_gradient[p, 0] = h0
                surface_gradient[p, 1] = h1
                surface_gradient[p, 2] = h2
                pair[s] = p
                sign[s] = 1.0
                p += 1
        boundary[k, 0] = bx
        boundary[k, 1] = by
        boundary[k, 2] = bz
        volume[k] = v / 3.0
        grad[k, 0] = g0
        grad[k, 1] = g1
        grad[k, 2] = g2
    for k in prange(n):
        for s in range(start[k], start[k + 1]):
            if index[s] < k:
                pair[s] = pair[reverse[s]]
                sign[s] = -1.0
    return (first, second, disp, gamma_ij, gamma_ji, delta, area, surface_gradient, pair, sign,
            boundary, volume, grad)
