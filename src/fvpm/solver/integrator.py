"""Evaluation of the FVPM rates on a State and strong-stability-preserving Runge–Kutta steps.

Time integration: the explicit SSP Runge–Kutta schemes of Shu & Osher (J. Comput. Phys. 77
(1988) 439–471), written as convex combinations of forward-Euler steps:

    SSP-RK2 (Heun):   U1 = U0 + dt L(U0);  U = ½ U0 + ½ (U1 + dt L(U1))
    SSP-RK3:          U1 = U0 + dt L(U0);  U2 = ¾ U0 + ¼ (U1 + dt L(U1));
                      U = ⅓ U0 + ⅔ (U2 + dt L(U2))

Why: each stage is a forward-Euler step of the (TVD-limited) spatial operator, so the
stability of the limited second-order reconstruction carries over; the third-order scheme
keeps the time error well below the spatial error at the acoustic CFL of weakly compressible
flow. Positions, masses, momenta and the eq-4 volumes are advanced together; the geometry
(Γ, Δ, B, V) is recomputed from the positions at every stage. Positions are not wrapped into
a periodic box inside a step (the geometry uses minimum-image displacements), only after it.
"""

import logging
import time
from dataclasses import dataclass

import numpy as np

from fvpm.config import Config
from fvpm.fluxes import pressure, sound_speed
from fvpm.geometry import Geometry, compute_geometry
from fvpm.solver.rhs import (
    FLUX_AUSM,
    FLUX_RUSANOV,
    LIMITER_MINMOD,
    LIMITER_NONE,
    LIMITER_VAN_ALBADA,
    gather,
    gradients,
    pair_fluxes,
    pair_lists,
)
from fvpm.solver.state import Rates, State

__all__ = ["Model", "Evaluation"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Evaluation:
    """Everything known at one state: its geometry, primitives and rates."""

    geometry: Geometry
    density: np.ndarray       # (N,) [kg/m³] m_i / V_i (geometric V_i)
    pressure: np.ndarray      # (N,) [Pa] gauge, eq 2
    sound_speed: np.ndarray   # (N,) [m/s]
    rates: Rates


class Model:
    """The semi-discrete FVPM of one configuration: L(U) and the time step limit.

    box: (3,) periods of the domain (0 = not periodic). prescribed_velocity: optional function
    (positions, t) → (N, 3) particle velocity replacing the fluid velocity (kinematic tests).
    reference_spacing: d_ref [m] of eq 29's correction factor (the initial particle spacing);
    required when fluid.surface_tension > 0 and numerics.surface_tension_correction is on.
    """

    def __init__(self, config: Config, box=None, prescribed_velocity=None,
                 reference_spacing: float | None = None):
        if (config.fluid.surface_tension > 0.0 and config.numerics.surface_tension_correction
                and not (reference_spacing and reference_spacing > 0.0)):
            raise ValueError("reference_spacing: the surface-tension correction of eq 29 needs "
                             "d_ref > 0 (the initial particle spacing)")
        self.reference_spacing = reference_spacing
        self.config = config
        self.box = np.zeros(3) if box is None else np.asarray(box, dtype=np.float64)
        self.prescribed_velocity = prescribed_velocity
        f, nm = config.fluid, config.numerics
        self._flux = {"ausm+up": FLUX_AUSM, "rusanov": FLUX_RUSANOV}[nm.flux]
        self._limiter = {"van-albada": LIMITER_VAN_ALBADA, "minmod": LIMITER_MINMOD,
                         "none": LIMITER_NONE}[nm.limiter]
        self._gravity = np.asarray(f.gravity, dtype=np.float64)
        #: seconds spent, accumulated: sort, neighbours, geometry, assembly (compute_geometry),
        #: fluxes (gradients, pair fluxes, gather), surface_tension (eq 29 pair force, when
        #: γ > 0; the free-surface gradient itself is part of 'geometry'), integration
        self.timings: dict = {}

    # -- the operator -----------------------------------------------------------------------
    def evaluate(self, state: State) -> Evaluation:
        """Geometry, primitives and all rates at ``state`` (paper eq 3–7)."""
        f, nm = self.config.fluid, self.config.numerics
        g = compute_geometry(state.positions, state.radii, self.box, timings=self.timings)
        clock = time.perf_counter()
        n = len(state.radii)
        rho = state.mass / g.volume
        vel = state.velocity
        p = tait_pressure_array(rho, f)
        c = tait_sound_speed_array(rho, f)
        pstart, pindex, psign = pair_lists(g.pairs, n)
        if self.prescribed_velocity is not None:
            xdot = np.ascontiguousarray(self.prescribed_velocity(state.positions, state.t))
        else:
            xdot = vel
        need_grad = nm.order == 2 or f.viscosity > 0.0 or nm.ale > 0.0
        if need_grad:
            fields = np.column_stack([rho, vel, g.volume])
            grad = gradients(fields, g.pairs, g.delta, state.positions, self.box, g.volume,
                             pstart, pindex, psign)
        else:
            grad = np.zeros((n, 5, 3))
        if nm.ale > 0.0 and self.prescribed_velocity is None:
            xdot = vel + self._shift_velocity(g, grad[:, 4, :], c)
        fm, fmom, q = pair_fluxes(
            g.pairs, g.gamma_ij, g.gamma_ji, g.delta, state.positions, self.box, xdot, rho,
            vel, grad, nm.order, self._limiter, self._flux, nm.mach_cutoff, f.viscosity,
            f.density, f.sound_speed, f.tait_exponent)
        st_time = 0.0
        if f.surface_tension > 0.0 and len(g.pairs):
            st_clock = time.perf_counter()
            fmom += self._surface_tension_pair_flux(state, g)
            st_time = time.perf_counter() - st_clock
            self.timings["surface_tension"] = self.timings.get("surface_tension", 0.0) + st_time
        dm, dmom, dv = gather(n, fm, fmom, q, pstart, pindex, psign, xdot, g.boundary,
                              state.mass, self._gravity)
        if self.prescribed_velocity is not None:
            dm = np.zeros(n)
            dmom = np.zeros((n, 3))
        self.timings["fluxes"] = self.timings.get("fluxes", 0.0) + time.perf_counter() - clock \
            - st_time
        return Evaluation(g, rho, p, c, Rates(xdot, dm, dmom, dv))

    def _surface_tension_pair_flux(self, state: State, g: Geometry) -> np.ndarray:
        """Eq 29 as a momentum flux from i to j: F_i = −γ c_ij ∂A_free/∂x_i|_(ij) and
        F_j = −F_i, with c_ij = 1 − 1/η², η = (r_i + r_j)/d_ref (or 1 without correction).
        Pairwise and antisymmetric, so momentum is conserved to round-off."""
        c = np.ones(len(g.pairs))
        if self.config.numerics.surface_tension_correction:
            eta = (state.radii[g.pairs[:, 0]] + state.radii[g.pairs[:, 1]]) \
                / self.reference_spacing
            c = 1.0 - 1.0 / (eta * eta)
        return self.config.fluid.surface_tension * c[:, None] * g.free_surface_gradient_pairs

    def _shift_velocity(self, g: Geometry, grad_v: np.ndarray, c: np.ndarray) -> np.ndarray:
        """ALE correction: particles drift up the gradient of their volume (towards sparser
        regions), δẋ_i = ale · c_i · h_i · ∇V_i / V_i with h_i = V_i^(1/3), in the spirit of the
        particle shifting of Lind et al. (J. Comput. Phys. 231 (2012) 1499). At the free surface
        only its tangential part is kept (B_i-normal part removed), so the surface still moves
        with the fluid and no mass crosses it. The scheme stays conservative whatever ẋ is
        (eq 3–6): this only changes where the particles go."""
        h = np.cbrt(g.volume)
        shift = self.config.numerics.ale * (c * h / g.volume)[:, None] * grad_v
        bn = np.linalg.norm(g.boundary, axis=1)
        surf = bn > 0.0
        nrm = np.zeros_like(g.boundary)
        nrm[surf] = g.boundary[surf] / bn[surf, None]
        shift -= np.einsum("ij,ij->i", shift, nrm)[:, None] * nrm
        return shift

    # -- time step ----------------------------------------------------------------------------
    def time_step(self, state: State, ev: Evaluation) -> float:
        """Stable Δt (NOTES §8): acoustic CFL·h/(c + |C|), viscous factor·h²ρ/μ, capillary
        factor·√(ρ h³/(2π γ)), with h_i = V_i^(1/3) the particle size."""
        f, nm = self.config.fluid, self.config.numerics
        h = np.cbrt(ev.geometry.volume)
        speed = np.linalg.norm(ev.rates.velocity, axis=1)
        flow = np.linalg.norm(state.velocity, axis=1)
        dt = nm.cfl * np.min(h / (ev.sound_speed + np.maximum(speed, flow)))
        if f.viscosity > 0.0:
            dt = min(dt, nm.viscous_factor * float(np.min(h * h * ev.density)) / f.viscosity)
        if f.surface_tension > 0.0:
            dt = min(dt, nm.capillary_factor * float(np.min(
                np.sqrt(ev.density * h ** 3 / (2.0 * np.pi * f.surface_tension)))))
        return float(dt)

    # -- one step -------------------------------------------------------------------------------
    def step(self, state: State, dt: float, first: Evaluation | None = None) -> State:
        """One SSP Runge–Kutta step of size dt (see the module docstring)."""
        ev0 = first if first is not None else self.evaluate(state)
        u1 = self._axpy(state, dt, ev0.rates)
        if self.config.numerics.integrator == "ssp-rk2":
            return self._axpy(u1, 0.5 * dt, self.evaluate(u1).rates, b=0.5, base=state)
        u2 = self._axpy(u1, 0.25 * dt, self.evaluate(u1).rates, b=0.75, base=state)
        return self._axpy(u2, 2.0 / 3.0 * dt, self.evaluate(u2).rates, b=1.0 / 3.0, base=state)

    def _axpy(self, state, a, rates, b=1.0, base=None):
        clock = time.perf_counter()
        out = state.axpy(a, rates, b=b, base=base)
        self.timings["integration"] = self.timings.get("integration", 0.0) \
            + time.perf_counter() - clock
        return out

    def wrap(self, state: State) -> State:
        """Positions back into [0, L) along periodic axes (between steps only)."""
        if not np.any(self.box > 0.0):
            return state
        periodic = self.box > 0.0
        safe = np.where(periodic, self.box, 1.0)
        pos = np.where(periodic, state.positions - safe * np.floor(state.positions / safe),
                       state.positions)
        return state.with_(positions=np.ascontiguousarray(pos))


def tait_pressure_array(rho: np.ndarray, f) -> np.ndarray:
    """Gauge pressure (eq 2) of an array of densities."""
    return pressure(rho, f.density, f.sound_speed, f.tait_exponent)


def tait_sound_speed_array(rho: np.ndarray, f) -> np.ndarray:
    """Sound speed c = √(dp/dρ) of an array of densities."""
    return sound_speed(rho, f.density, f.sound_speed, f.tait_exponent)
