"""The semi-discrete FVPM of one configuration and its time step (SSP Runge–Kutta).

Time integration: the explicit SSP Runge–Kutta schemes of Shu & Osher (J. Comput. Phys. 77
(1988) 439–471), written as convex combinations of forward-Euler steps:

    SSP-RK2 (Heun):   U1 = U0 + dt L(U0);  U = ½ U0 + ½ (U1 + dt L(U1))
    SSP-RK3:          U1 = U0 + dt L(U0);  U2 = ¾ U0 + ¼ (U1 + dt L(U1));
                      U = ⅓ U0 + ⅔ (U2 + dt L(U2))

Why: each stage is a forward-Euler step of the (TVD-limited) spatial operator, so the
stability of the limited second-order reconstruction carries over. Positions, masses, momenta
and the eq-4 volumes are advanced together.

Where the geometry is evaluated (``numerics.geometry_update``):

* ``mid-step`` (default): once per step, at the predicted mid-step positions
  x* = x_n + ½Δt ẋ_n, and reused by every stage. In weakly compressible flow a particle moves
  a fraction Ma ≈ 0.1 of the acoustic distance per step, so Γ, Δ and B change an order of
  magnitude more slowly than the pressure and velocity the stages resolve. The frozen Γ, Δ, B
  make the flux integral over the step a midpoint rule in time, second order. The density of
  a stage at time t uses the geometric volume continued to t,
  V_i(t) = V_i(x*) + (t − t*) V̇_i, with V̇_i of eq 4 at x* (exactly the time derivative of the
  geometric V_i, docs/method.md §3 item 5), so the density follows the exact volume to O(Δt²) and does
  not drift. Mass and momentum stay conserved to round-off: the fluxes are antisymmetric
  whatever geometry they use. The prediction moves the particles with the fluid velocity
  (slowed towards walls, :meth:`fvpm.domain.Domain.limit_approach`) plus, with particle
  shifting (numerics.ale > 0), the shift velocity of the last step (State.shift; on a run's
  first step the shift at the initial positions, which costs one more geometry); the shift
  velocity δẋ (:mod:`fvpm.solver.shifting`) is then computed once on the mid-step geometry
  and added to the fluid velocity of every stage and of V̇_i. Predicting with the lagged
  shift keeps the geometry at the midpoint of the path to O(Δt²); without it the eq-4
  volume drifts from the geometric one at first order (taylor-green n = 16 to t = 0.08,
  ale 0.1, r/Δx 1.1: 1.8e-4 and 9.7e-5 at cfl 0.3 and 0.15 with the fluid velocity alone,
  1.0e-5 and 2.2e-6 with the lagged shift, 2.1e-6 with the every-stage geometry).
* ``every-stage``: the geometry at every stage (three per SSP-RK3 step): third order in
  time, three times the cost; kept as the reference.

The acoustic sub-cycle (``numerics.substeps`` = m > 1, ``mid-step`` only): a step of size Δt
is m Runge–Kutta steps of Δt/m on one geometry, computed at the predicted midpoint
x* = x_n + ½Δt ẋ_n of all of them, with the volume continued linearly from t* = t_n + ½Δt
as above. Each Runge–Kutta step is acoustically stable on its own (:meth:`Model.time_step`
returns m times the stable step of one); the geometry, which the particles change about ten
times more slowly than the pressure waves cross them (Mach ≈ 0.1), is evaluated once per m
of them. Over the whole step
the frozen geometry is again a midpoint rule, so the scheme stays second order in time, with
an error constant that grows like m²; mass and momentum are conserved to round-off as with
m = 1, which is bitwise the ``mid-step`` scheme above. The step is also kept short enough for
no particle to move, or change its volume, by more than GEOMETRY_CHANGE_MAX of its size over
the one geometry (:meth:`Model.time_step`; docs/method.md §8). Not with particle shifting
(the configuration refuses it): the shift is one descent step per geometry.

Positions are not wrapped into a periodic box inside a step (the geometry uses minimum-image
displacements), only after it. The particles are kept in spatial order between steps
(:meth:`Model.in_spatial_order`), so every kernel runs on neighbours that are close in memory
and the geometry needs no permutation.
"""

import logging
import time
from dataclasses import dataclass

import numpy as np

from fvpm.config import Config
from fvpm.constants import GEOMETRY_CHANGE_MAX, RESORT_DISORDER
from fvpm.domain import Domain
from fvpm.fluxes.eos import elastic_energy
from fvpm.fluxes.riemann import ausm_up_diffusion_weights
from fvpm.geometry import Geometry, geometry_in_order
from fvpm.neighbours import cell_ids
from fvpm.options import AUSM_UP, FLAT_FACE, INTEGRATORS, PAPER, SSP_RK2
from fvpm.solver.consistency import consistency_of
from fvpm.solver.rhs import RhsParams, renormalisation, right_hand_side, volume_rate
from fvpm.solver.shifting import shift_velocity
from fvpm.solver.stability import diffusion_time_step
from fvpm.solver.state import Rates, State
from fvpm.surface_tension import (
    surface_energy,
    surface_tension_flux,
    wall_surface_force,
    wetting_factor,
)
from fvpm.validation import check_centres_radii

__all__ = ["Model", "Evaluation"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Evaluation:
    """One evaluation of L(U): the geometry it used, the volumes that defined the density,
    primitives and rates.

    geometry: exact geometry at the positions it was computed at (the state's own positions
        for :meth:`Model.evaluate`; the mid-step positions inside a ``mid-step`` step).
    volume:   (N,) [m³] V_i of the density (geometric, or its mid-step continuation).
    density:  (N,) [kg/m³] m_i / V_i;  pressure: (N,) [Pa] gauge, eq 2;
    sound_speed: (N,) [m/s];  rates: the time derivatives.
    """

    geometry: Geometry
    volume: np.ndarray
    density: np.ndarray
    pressure: np.ndarray
    sound_speed: np.ndarray
    rates: Rates


class Model:
    """The semi-discrete FVPM of one configuration: L(U), the time step and its limit.

    domain: where the particles live (:class:`fvpm.domain.Domain`; None: open space).
    prescribed_velocity: optional function (positions, t) → (N, 3) particle velocity
    replacing the fluid velocity (kinematic tests). reference_spacing: d_ref [m] of eq 29's
    correction factor (the initial particle spacing); required when
    fluid.surface_tension > 0 and numerics.surface_tension_correction is "paper".
    """

    def __init__(self, config: Config, domain: Domain | None = None, prescribed_velocity=None,
                 reference_spacing: float | None = None):
        gamma = config.fluid.surface_tension
        if (gamma > 0.0 and config.numerics.surface_tension_correction == PAPER
                and not (reference_spacing and reference_spacing > 0.0)):
            raise ValueError("reference_spacing: the surface-tension correction of eq 29 needs "
                             "d_ref > 0 (the initial particle spacing)")
        self.config = config
        self.domain = Domain.open() if domain is None else domain
        self.params = RhsParams.from_config(config, self.domain, prescribed_velocity)
        self.reference_spacing = reference_spacing
        self._energy = config.numerics.surface_tension_correction
        self._wetting = config.numerics.wetting_correction
        self._wetting_cache = None        # (radii array, its wetting factors)
        if (gamma > 0.0 and self._wetting == FLAT_FACE and self.domain.n_walls
                and not (reference_spacing and reference_spacing > 0.0)):
            raise ValueError(f"reference_spacing: the wetting energy {FLAT_FACE!r} needs "
                             "d_ref > 0 (the initial particle spacing)")
        self._every_stage = config.numerics.geometry_update == "every-stage"
        self._substeps = config.numerics.substeps
        #: seconds spent, accumulated: sort, neighbours, geometry, assembly (the geometry),
        #: fluxes (gradients, pair fluxes, gather), surface_tension (eq 29 pair force, when
        #: γ > 0; the free-surface gradient itself is part of 'geometry'), shifting (when
        #: ale > 0), consistency (the pressure-force correction), stability (the
        #: pressure-diffusion limit of the time step), integration
        self.timings: dict = {}

    # -- particles and geometry -----------------------------------------------------------
    def prepare(self, state: State, sort: bool = True) -> State:
        """Check the particles once for a run (finite, r > 0, suited to the domain) and return
        them in spatial order; ``sort=False`` keeps their order (a run resumed from a
        checkpoint must go on in the order it had, to continue bit for bit)."""
        check_centres_radii(state.positions, state.radii)
        self.domain.check(state.radii)
        return self.in_spatial_order(state, force=True) if sort else state

    def in_spatial_order(self, state: State, force: bool = False) -> State:
        """The state with its particles sorted by neighbour-search cell, if more than
        RESORT_DISORDER of them are out of cell order (or ``force``); else unchanged."""
        clock = time.perf_counter()
        cells = cell_ids(state.positions, state.radii, self.domain)
        out = state
        if force or np.count_nonzero(np.diff(cells) < 0) > RESORT_DISORDER * len(cells):
            perm = np.argsort(cells, kind="stable")
            out = state.permuted(perm)
        self.timings["sort"] = self.timings.get("sort", 0.0) + time.perf_counter() - clock
        return out

    def _geometry(self, positions, state: State) -> Geometry:
        return geometry_in_order(np.ascontiguousarray(positions), state.radii, self.domain,
                                 self.timings, state.particle_ids)

    # -- the operator -----------------------------------------------------------------------
    def evaluate(self, state: State) -> Evaluation:
        """Geometry at the state's positions, primitives and all rates (paper eq 3–7)."""
        g = self._geometry(state.positions, state)
        return self._evaluation(state, g, g.volume, self._surface_forces(state, g),
                                self._shift(state, g), self._consistency(g))

    def _evaluation(self, state, g, volume, surface_forces, shift, consistency,
                    renorm=None) -> Evaluation:
        clock = time.perf_counter()
        r = right_hand_side(state, g, volume, self.params, *surface_forces, shift=shift,
                            consistency=consistency, renorm=renorm)
        self.timings["fluxes"] = self.timings.get("fluxes", 0.0) + time.perf_counter() - clock
        return Evaluation(g, volume, r.density, r.pressure, r.sound_speed, r.rates)

    def _wetting_factor(self, radii):
        """(N,) s_i of the wetting energy (:func:`fvpm.surface_tension.wetting_factor`), or
        None for "none"; computed once for the run's radii array."""
        if self._wetting != FLAT_FACE:
            return None
        if self._wetting_cache is None or self._wetting_cache[0] is not radii:
            self._wetting_cache = (radii, wetting_factor(self._wetting, self._energy, radii,
                                                         self.reference_spacing))
        return self._wetting_cache[1]

    def _surface_forces(self, state: State, g: Geometry):
        """(pair flux (P, 3) or None, particle–wall force (N, 3) or None) of the surface
        energy at geometry g (:mod:`fvpm.surface_tension`)."""
        gamma = self.config.fluid.surface_tension
        if gamma == 0.0:
            return None, None
        clock = time.perf_counter()
        flux = None
        if len(g.pair_data.first):
            flux = surface_tension_flux(g.pair_data, state.radii, gamma, self._energy,
                                        self.reference_spacing)
        wall = None
        if self.domain.n_walls:
            wall = wall_surface_force(g, gamma, self.domain.contact_angles, self._energy,
                                      state.radii, self.reference_spacing,
                                      self._wetting_factor(state.radii))
        self.timings["surface_tension"] = (self.timings.get("surface_tension", 0.0)
                                           + time.perf_counter() - clock)
        return flux, wall

    def _consistency(self, g: Geometry):
        """The pressure-force correction of geometry g (:mod:`fvpm.solver.consistency`),
        or None (numerics.consistent_pressure "off", or "walls" without walls, a prescribed
        velocity, or nothing to correct against: no wall and no free surface)."""
        if not self.params.consistent_pressure or self.params.prescribed_velocity is not None:
            return None
        clock = time.perf_counter()
        out = consistency_of(g, g.volume, self.domain.wall_normals,
                             wall_extrapolation=self.config.numerics.order == 2)
        self.timings["consistency"] = (self.timings.get("consistency", 0.0)
                                       + time.perf_counter() - clock)
        return out

    def _shift(self, state: State, g: Geometry | None):
        """(N, 3) [m/s] the particle-shifting velocity at geometry g (None: the geometry at
        the state's positions, computed here), or None (ale = 0, or the particle velocity is
        prescribed)."""
        ale = self.config.numerics.ale
        if ale == 0.0 or self.params.prescribed_velocity is not None:
            return None
        if g is None:
            g = self._geometry(state.positions, state)
        clock = time.perf_counter()
        shift = shift_velocity(g, state.radii, ale, self.config.fluid.sound_speed,
                               self.domain.wall_normals)
        self.timings["shifting"] = self.timings.get("shifting", 0.0) + time.perf_counter() - clock
        return shift

    def surface_tension_force(self, state: State, g: Geometry) -> np.ndarray:
        """(N, 3) [N] the surface-energy force on each particle: the sum of its eq 29 pair
        forces (the flux from i to j is subtracted from i and added to j, as in the momentum
        balance) and, with walls, its contact-line and wetting force; zero without surface
        tension."""
        force = np.zeros((len(state.radii), 3))
        flux, wall = self._surface_forces(state, g)
        if flux is not None:
            pd = g.pair_data
            np.subtract.at(force, pd.first, flux)
            np.add.at(force, pd.second, flux)
        if wall is not None:
            force += wall
        return force

    def energies(self, state: State, ev: Evaluation) -> dict:
        """[J] the potential energies of ``state`` (``ev`` its own evaluation): surface (the
        energy whose negative gradient the surface forces are,
        :func:`fvpm.surface_tension.surface_energy`; 0 without surface tension), elastic
        (Σ_i m_i e(ρ_i), :func:`fvpm.fluxes.eos.tait_elastic_energy`) and gravitational
        (−Σ_i m_i g·x_i, from the positions as they are: in a box periodic along g it jumps
        where a particle wraps). With the kinetic energy they add up to the mechanical energy
        that an inviscid flow conserves: what the run loses of it is what viscosity and the
        scheme dissipate."""
        gamma = self.config.fluid.surface_tension
        surface = 0.0
        if gamma > 0.0:
            surface = surface_energy(ev.geometry, gamma, self.domain.contact_angles,
                                     self._energy, state.radii, self.reference_spacing,
                                     self._wetting_factor(state.radii))
        f = self.config.fluid
        elastic = float(np.dot(state.mass, elastic_energy(ev.density, f.density, f.sound_speed,
                                                          f.tait_exponent)))
        potential = -float(np.dot(state.mass, state.positions @ self.params.gravity))
        return {"surface_energy": surface, "elastic_energy": elastic,
                "potential_energy": potential}

    # -- time step ----------------------------------------------------------------------------
    def time_step(self, state: State, ev: Evaluation) -> float:
        """Stable Δt (docs/method.md §8): acoustic CFL·h/(c + |C|), viscous factor·h²ρ/μ, capillary
        factor·√(ρ h³/(2π γ)), with h_i = V_i^(1/3) the particle size, the damping of
        the no-slip wall shear (:meth:`_wall_shear_limit`), and with AUSM+-up the pressure
        diffusion, factor·s/λ_max (:meth:`_diffusion_limit`). With numerics.substeps = m > 1, m
        times that (the step :meth:`advance` divides into m Runge–Kutta steps), but no more
        than GEOMETRY_CHANGE_MAX·min(h/|ẋ|, V/|V̇|), so that no particle moves more than that
        fraction of its size, or changes its volume by more than that fraction, over the
        step's one geometry, unless that is shorter than one stable step: then one stable
        step, taken as m Runge–Kutta steps."""
        f, nm = self.config.fluid, self.config.numerics
        h = np.cbrt(ev.volume)
        speed = np.linalg.norm(ev.rates.velocity, axis=1)
        flow = np.linalg.norm(state.velocity, axis=1)
        dt = nm.cfl * np.min(h / (ev.sound_speed + np.maximum(speed, flow)))
        if f.viscosity > 0.0:
            dt = min(dt, nm.viscous_factor * float(np.min(h * h * ev.density)) / f.viscosity)
            dt = min(dt, self._wall_shear_limit(state, ev))
        if f.surface_tension > 0.0:
            dt = min(dt, nm.capillary_factor * float(np.min(
                np.sqrt(ev.density * h ** 3 / (2.0 * np.pi * f.surface_tension)))))
        if nm.flux == AUSM_UP:
            dt = min(dt, self._diffusion_limit(ev, dt))
        if self._substeps > 1:
            # the fastest relative change of the geometry: travel over size, volume rate
            rate = max(float(np.max(np.maximum(speed, flow) / h)),
                       float(np.max(np.abs(ev.rates.volume) / ev.volume)))
            if rate > 0.0:
                # never below one stable step: then the m steps are pieces of it
                dt = max(dt, min(self._substeps * dt, GEOMETRY_CHANGE_MAX / rate))
            else:
                dt = self._substeps * dt
        return float(dt)

    def _diffusion_limit(self, ev: Evaluation, cap: float) -> float:
        """diffusion_factor·s/λ_max (inf where it cannot be below cap, the other limits):
        AUSM+-up's pressure diffusion is a diffusion of density on the pair graph whose
        largest rate λ_max (fvpm.solver.stability, with the weights of
        fvpm.fluxes.riemann.ausm_up_diffusion_weights) an explicit step resolves for
        Δt λ_max ≤ s, the integrator's stability interval on the negative real axis
        (fvpm.options.INTEGRATORS)."""
        clock = time.perf_counter()
        nm = self.config.numerics
        pd = ev.geometry.pair_data
        k = ausm_up_diffusion_weights(pd.first, pd.second, pd.area, ev.sound_speed,
                                      nm.mach_cutoff, nm.pressure_diffusion)
        out = diffusion_time_step(pd, k, ev.volume, INTEGRATORS[nm.integrator],
                                  nm.diffusion_factor, cap)
        self.timings["stability"] = (self.timings.get("stability", 0.0)
                                     + time.perf_counter() - clock)
        return out

    def _wall_shear_limit(self, state: State, ev: Evaluation) -> float:
        """1/max_i k_i with k_i = μ Σ_w s_iw/(h_iw m_i) over no-slip walls: the no-slip shear
        damps the tangential velocity at the rate k_i (fvpm.fluxes.wall), which an explicit
        step resolves for Δt k < 2 (forward Euler; 2.5 for SSP-RK3): half of that. A particle
        the approach limit has brought close to a wall has a large k."""
        slip = self.domain.no_slip
        g = ev.geometry
        if not slip.any() or g.wall_area.shape[1] == 0:
            return np.inf
        with np.errstate(divide="ignore", invalid="ignore"):
            per = np.where(slip & (g.wall_area > 0.0), g.wall_area / g.wall_height, 0.0)
        rate = self.config.fluid.viscosity * per.sum(axis=1) / state.mass
        top = float(rate.max(initial=0.0))
        return 1.0 / top if top > 0.0 else np.inf

    # -- one step -------------------------------------------------------------------------------
    def advance(self, state: State, dt: float) -> tuple[State, Evaluation]:
        """One step of size dt (module docstring): one SSP Runge–Kutta step, or with
        numerics.substeps = m, m of size dt/m on one mid-step geometry. Returns the new state
        and the evaluation of the last stage (for the next time-step limit)."""
        if self._every_stage:
            return self._runge_kutta(state, dt, self.evaluate)
        stage, shift = self._mid_step_stage(state, dt)
        h = dt / self._substeps
        for _ in range(self._substeps):
            state, ev = self._runge_kutta(state, h, stage)
        return state.with_(shift=shift), ev

    def _runge_kutta(self, state: State, dt: float, stage) -> tuple[State, Evaluation]:
        """One SSP Runge–Kutta step of size dt with the stage evaluation ``stage``."""
        ev = stage(state)
        u1 = self._axpy(state, dt, ev.rates)
        ev = stage(u1)
        if self.config.numerics.integrator == SSP_RK2:
            return self._axpy(u1, 0.5 * dt, ev.rates, b=0.5, base=state), ev
        u2 = self._axpy(u1, 0.25 * dt, ev.rates, b=0.75, base=state)
        ev = stage(u2)
        return self._axpy(u2, 2.0 / 3.0 * dt, ev.rates, b=1.0 / 3.0, base=state), ev

    def _mid_step_stage(self, state: State, dt: float):
        """(the stage evaluation on one geometry at the predicted mid-step positions, the shift
        velocity used, or None) for a ``mid-step`` step of size dt, all its sub-steps
        included (module docstring). The prediction moves the particles with the fluid
        velocity and the shift of the last step (on the first step, the shift at the state's
        positions, one more geometry), so that with shifting the geometry stays at the
        midpoint of the path to O(Δt²)."""
        lagged = state.shift
        if lagged is None:           # first step: the shift at the state's own positions
            lagged = self._shift(state, None)
        xdot = self._predictor_velocity(state, lagged)
        g = self._geometry(state.positions + 0.5 * dt * xdot, state)
        shift = self._shift(state, g)
        if shift is not None:
            xdot = self._predictor_velocity(state, shift)
        vdot = volume_rate(g.pair_data, xdot, g.boundary - g.wall_vector)
        t_mid = state.t + 0.5 * dt
        forces = self._surface_forces(state, g)
        consistency = self._consistency(g)
        renorm = self._renormalisation(g)

        def stage(u):
            return self._evaluation(u, g, g.volume + (u.t - t_mid) * vdot, forces, shift,
                                    consistency, renorm)

        return stage, shift

    def _renormalisation(self, g: Geometry):
        """M_i⁻¹ of the geometry g for all its stages (None where no gradient is needed)."""
        if not self.params.gradients:
            return None
        clock = time.perf_counter()
        out = renormalisation(g.pair_data, len(g.volume))
        self.timings["fluxes"] = self.timings.get("fluxes", 0.0) + time.perf_counter() - clock
        return out

    def _predictor_velocity(self, state: State, shift) -> np.ndarray:
        """ẋ_n of the mid-step prediction: the prescribed velocity, or the fluid velocity plus
        the shift velocity ``shift`` (None: none), slowed towards walls."""
        if self.params.prescribed_velocity is not None:
            return np.ascontiguousarray(self.params.prescribed_velocity(state.positions,
                                                                        state.t))
        vel = state.velocity if shift is None else state.velocity + shift
        return self.domain.limit_approach(state.positions, state.radii, vel)

    def _axpy(self, state, a, rates, b=1.0, base=None):
        clock = time.perf_counter()
        out = state.axpy(a, rates, b=b, base=base)
        self.timings["integration"] = self.timings.get("integration", 0.0) \
            + time.perf_counter() - clock
        return out

    def wrap(self, state: State) -> State:
        """Positions back into [0, L) along periodic axes (between steps only)."""
        if not self.domain.is_periodic:
            return state
        return state.with_(positions=self.domain.wrap(state.positions))
