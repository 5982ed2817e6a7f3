"""A 3-D static drop in PySPH, with an outer phase: the PySPH side of the drop comparison of
``benchmarks/compare_pysph.py`` (run by PySPH's virtual environment, never imported by fvpm).

The physical set-up is fvpm's ``static-drop`` case: a water drop of radius R = 1 mm,
ρ = 1000 kg/m³, γ = 0.072 N/m, μ = 0.05 Pa s, Tait equation of state (exponent 7, sound speed
a = 2.5 m/s), no gravity, at rest at t = 0 as the points of a cubic lattice of spacing
Δx = R/N (one of them at the centre) strictly inside the sphere; end time 10 ms, results
averaged over the steps from t ≥ 2/3 t_end.

SPH's surface-tension models act on an interface between two phases, so the drop sits in an
outer phase: the rest of the same lattice, filling a periodic cube of side ``--box`` × R
(default 4; rounded to whole lattice spacings) centred on the drop. The outer phase has the
drop's density, viscosity and equation of state (the equilibrium jump 2γ/R does not depend on
the outer density; equal densities are the usual SPH test and avoid the instabilities of
large density ratios), so both phases are one particle array told apart by a colour (1 in the
drop, 0 outside), as in PySPH's own 2-D surface-tension examples.

Schemes (``--scheme``), each assembled from PySPH's library equations
(pysph.sph.surface_tension, pysph.sph.wc): density by summation
(SummationDensitySourceMass) and TaitEOS (γ = 7, background pressure ``--pb``) in all, then

* ``morris``: CSF of Morris (2000): SmoothedColor, MorrisColorGradient,
  InterfaceCurvatureFromDensity (Morris' correction), CSFSurfaceTensionForce, with Morris'
  pressure gradient and viscosity (MomentumEquationPressureGradientMorris,
  MomentumEquationViscosityMorris);
* ``tvf``: the same CSF (InterfaceCurvatureFromNumberDensity) in the transport-velocity
  formulation (MomentumEquationPressureGradient with background pressure ``--pb`` for the
  transport velocity, MomentumEquationViscosity, MomentumEquationArtificialStress);
* ``adami``: Adami, Hu & Adams (2010): AdamiColorGradient, AdamiReproducingDivergence
  (dim = 3), CSFSurfaceTensionForceAdami, MomentumEquationPressureGradientAdami,
  MomentumEquationViscosityAdami;
* ``shadloo``: Shadloo & Yildiz (2011): SY11ColorGradient, SY11DiracDelta on a smoothing
  length scaled by 0.8, InterfaceCurvatureFromNumberDensity, ShadlooYildizSurfaceTensionForce,
  with the transport-velocity pressure gradient (pb = 0) and MomentumEquationViscosity.

(PySPH's fifth model, ``adami_stress``, builds a 2-D stress tensor only.) Kernel: Wendland
quintic, h = ``--hdx`` Δx (1.3, as PySPH's dam_break_3d). Integrator: PECIntegrator with
TransportVelocityStep (kick, drift, evaluate, kick: one evaluation per step). Fixed time step
min(0.25 h/(1.1 a), 0.125 h²/ν, √(ρ Δx³/(2πγ))): the CFL and viscous limits of PySPH's
examples and Brackbill's capillary limit.

Measurement, as fvpm's drop_measurements: drop centre = mean position of the drop particles;
pressure jump = mean pressure of the drop particles within R/2 of it minus the mean pressure
of the outer particles farther than R + 2 kernel supports (4h) from it (fvpm's outside is at
pressure 0, so fvpm uses the inner mean alone); R = the radius of the sphere of volume
(number of drop particles) × Δx³, the drop's volume on the lattice; error = Δp/(2γ/R) − 1 with
Δp and R averaged over the steps from t ≥ 2/3 t_end; the largest particle speed (both phases)
averaged over the same steps, and its maximum there.

Run:  .venv-pysph/bin/python benchmarks/pysph_drop.py --resolution 4 [--scheme adami]
          [--box 4] [--pb 0] [--hdx 1.3] [--threads 1]
The last line of stdout is one JSON object with the results; the time-loop wall time excludes
PySPH's set-up and code generation.
"""

import json
import math
import resource
import sys
import tempfile
import time

import numpy as np

from compare_pysph import interior_neighbours   # this script's folder; stdlib only
from pysph.base.kernels import WendlandQuintic
from pysph.base.nnps import DomainManager
from pysph.base.utils import get_particle_array
from pysph.solver.application import Application
from pysph.solver.solver import Solver
from pysph.sph.equation import Group
from pysph.sph.gas_dynamics.basic import ScaleSmoothingLength
from pysph.sph.integrator import PECIntegrator
from pysph.sph.integrator_step import TransportVelocityStep
from pysph.sph.surface_tension import (
    AdamiColorGradient, AdamiReproducingDivergence, CSFSurfaceTensionForce,
    CSFSurfaceTensionForceAdami, InterfaceCurvatureFromDensity,
    InterfaceCurvatureFromNumberDensity, MomentumEquationPressureGradientAdami,
    MomentumEquationPressureGradientMorris, MomentumEquationViscosityAdami,
    MomentumEquationViscosityMorris, MorrisColorGradient, ShadlooYildizSurfaceTensionForce,
    SmoothedColor, SummationDensitySourceMass, SY11ColorGradient, SY11DiracDelta)
from pysph.sph.wc.basic import TaitEOS
from pysph.sph.wc.transport_velocity import (
    MomentumEquationArtificialStress, MomentumEquationPressureGradient,
    MomentumEquationViscosity)

# fvpm's static-drop case (fvpm show static-drop)
RADIUS = 1.0e-3        # m
RHO0 = 1000.0          # kg/m³
GAMMA = 0.072          # N/m
MU = 0.05              # Pa s
SOUND_SPEED = 2.5      # m/s
TAIT_EXPONENT = 7.0
T_END = 0.01           # s
AVERAGE_FROM = 2.0 / 3.0

SCHEMES = ("morris", "tvf", "adami", "shadloo")
SHADLOO_FACTOR = 0.8   # smoothing-length scale of SY11's Dirac delta (PySPH's examples)


class StaticDrop(Application):
    def add_user_options(self, group):
        group.add_argument("--resolution", type=int, default=4, help="R/Δx (default 4)")
        group.add_argument("--scheme", choices=SCHEMES, default="adami",
                           help="surface-tension model (default adami)")
        group.add_argument("--box", type=float, default=4.0,
                           help="side of the periodic box over R (default 4)")
        group.add_argument("--pb", type=float, default=0.0,
                           help="background pressure [Pa] of the EOS and of tvf's transport "
                                "velocity (default 0)")
        group.add_argument("--hdx", type=float, default=1.3, help="h/Δx (default 1.3)")

    def consume_user_options(self):
        o = self.options
        self.n = o.resolution
        self.dx = RADIUS / self.n
        self.h = o.hdx * self.dx
        self.nu = MU / RHO0
        self.half = max(1, int(math.ceil(0.5 * o.box * self.n)))    # lattice points per half side
        dt_cfl = 0.25 * self.h / (1.1 * SOUND_SPEED)
        dt_visc = 0.125 * self.h ** 2 / self.nu
        dt_cap = math.sqrt(RHO0 * self.dx ** 3 / (2.0 * math.pi * GAMMA))
        self.dt = min(dt_cfl, dt_visc, dt_cap)
        self.samples = []

    def create_domain(self):
        lo, hi = -(self.half + 0.5) * self.dx, (self.half - 0.5) * self.dx
        return DomainManager(xmin=lo, xmax=hi, ymin=lo, ymax=hi, zmin=lo, zmax=hi,
                             periodic_in_x=True, periodic_in_y=True, periodic_in_z=True)

    def create_particles(self):
        i = np.arange(-self.half, self.half, dtype=np.float64) * self.dx
        x, y, z = (a.ravel() for a in np.meshgrid(i, i, i, indexing="ij"))
        volume = self.dx ** 3
        props = ["V", "alpha", "color", "scolor", "cx", "cy", "cz", "nx", "ny", "nz",
                 "ddelta", "kappa", "N", "wij_sum", "uhat", "vhat", "what", "auhat",
                 "avhat", "awhat", "vmag2", "nu"]
        fluid = get_particle_array(name="fluid", x=x, y=y, z=z, h=self.h, m=RHO0 * volume,
                                   rho=RHO0, cs=SOUND_SPEED, additional_props=props)
        fluid.color[:] = (x * x + y * y + z * z < RADIUS * RADIUS).astype(np.float64)
        fluid.V[:] = 1.0 / volume
        fluid.nu[:] = self.nu
        fluid.alpha[:] = GAMMA
        fluid.p[:] = self.options.pb
        self.drop = fluid.color > 0.5
        return [fluid]

    def create_solver(self):
        integrator = PECIntegrator(fluid=TransportVelocityStep())
        return Solver(kernel=WendlandQuintic(dim=3), dim=3, integrator=integrator,
                      dt=self.dt, tf=T_END, adaptive_timestep=False, pfreq=10 ** 9)

    def create_equations(self):
        f, s = ["fluid"], self.options.scheme
        pb = self.options.pb
        eos = TaitEOS(dest="fluid", sources=None, rho0=RHO0, c0=SOUND_SPEED,
                      gamma=TAIT_EXPONENT, p0=pb)
        groups = [Group([SummationDensitySourceMass(dest="fluid", sources=f)])]
        if s in ("morris", "tvf"):
            curvature = (InterfaceCurvatureFromDensity if s == "morris"
                         else InterfaceCurvatureFromNumberDensity)
            groups += [
                Group([eos, SmoothedColor(dest="fluid", sources=f)]),
                Group([MorrisColorGradient(dest="fluid", sources=f, epsilon=0.01 / self.h)]),
                Group([curvature(dest="fluid", sources=f, with_morris_correction=True)])]
            if s == "morris":
                momentum = [MomentumEquationPressureGradientMorris(dest="fluid", sources=f),
                            MomentumEquationViscosityMorris(dest="fluid", sources=f)]
            else:
                momentum = [MomentumEquationPressureGradient(dest="fluid", sources=f, pb=pb),
                            MomentumEquationViscosity(dest="fluid", sources=f, nu=self.nu),
                            MomentumEquationArtificialStress(dest="fluid", sources=f)]
            momentum.append(CSFSurfaceTensionForce(dest="fluid", sources=None, sigma=GAMMA))
        elif s == "adami":
            groups += [
                Group([eos]),
                Group([AdamiColorGradient(dest="fluid", sources=f)]),
                Group([AdamiReproducingDivergence(dest="fluid", sources=f, dim=3)])]
            momentum = [MomentumEquationPressureGradientAdami(dest="fluid", sources=f),
                        MomentumEquationViscosityAdami(dest="fluid", sources=f),
                        CSFSurfaceTensionForceAdami(dest="fluid", sources=None, sigma=GAMMA)]
        else:   # shadloo
            groups += [
                Group([eos, SY11ColorGradient(dest="fluid", sources=f)]),
                Group([ScaleSmoothingLength(dest="fluid", sources=None,
                                            factor=SHADLOO_FACTOR)], update_nnps=True),
                Group([SY11DiracDelta(dest="fluid", sources=f)]),
                Group([InterfaceCurvatureFromNumberDensity(dest="fluid", sources=f,
                                                           with_morris_correction=True)]),
                Group([ScaleSmoothingLength(dest="fluid", sources=None,
                                            factor=1.0 / SHADLOO_FACTOR)], update_nnps=True)]
            momentum = [MomentumEquationPressureGradient(dest="fluid", sources=f, pb=0.0),
                        MomentumEquationViscosity(dest="fluid", sources=f, nu=self.nu),
                        ShadlooYildizSurfaceTensionForce(dest="fluid", sources=None,
                                                         sigma=GAMMA)]
        groups.append(Group(momentum))
        return groups

    def post_step(self, solver):
        if solver.t < AVERAGE_FROM * T_END * (1.0 - 1e-12):
            return
        pa = self.particles[0]
        pos = np.column_stack([pa.x, pa.y, pa.z])
        drop = pa.color > 0.5
        centre = pos[drop].mean(axis=0)
        dist = np.linalg.norm(pos - centre, axis=1)
        radius = (3.0 * np.count_nonzero(drop) * self.dx ** 3 / (4.0 * np.pi)) ** (1.0 / 3.0)
        inner = drop & (dist < 0.5 * radius)
        outer = ~drop & (dist > radius + 4.0 * self.h)
        speed = np.sqrt(pa.u ** 2 + pa.v ** 2 + pa.w ** 2)
        self.samples.append((solver.t, float(pa.p[inner].mean()), float(pa.p[outer].mean()),
                             radius, float(speed.max()), int(inner.sum()), int(outer.sum())))


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    threads = 1
    if "--threads" in argv:
        k = argv.index("--threads")
        threads = int(argv[k + 1])
        del argv[k:k + 2]
    with tempfile.TemporaryDirectory() as tmp:
        app = StaticDrop(fname="pysph_drop")
        app.setup(argv + ["--disable-output", "-q", "-d", tmp,
                          "--openmp" if threads > 1 else "--no-openmp"])
        clock = time.perf_counter()
        app.solver.solve(False)
        wall = time.perf_counter() - clock
    t, p_in, p_out, rad, vmax, n_in, n_out = (np.array(c) for c in zip(*app.samples))
    dp, radius = float(np.mean(p_in - p_out)), float(np.mean(rad))
    laplace = 2.0 * GAMMA / radius
    n_drop = int(np.count_nonzero(app.drop))
    total = len(app.drop)
    steps = int(app.solver.count)
    print(json.dumps({
        "code": "PySPH", "scheme": app.options.scheme, "resolution": app.n,
        "particles": {"drop": n_drop, "total": total},
        "neighbours": interior_neighbours(2.0 * app.options.hdx),
        "box_side_m": 2 * app.half * app.dx, "background_pressure_Pa": app.options.pb,
        "hdx": app.options.hdx, "dt": app.dt, "steps": steps, "wall": wall,
        "us_per_particle_step": 1e6 * wall / (total * steps),
        "pressure_inner_Pa": float(p_in.mean()), "pressure_outer_Pa": float(p_out.mean()),
        "pressure_jump": dp, "radius": radius, "laplace": laplace,
        "laplace_error": dp / laplace - 1.0,
        "max_speed_mean": float(vmax.mean()), "max_speed_max": float(vmax.max()),
        "capillary_number": MU * float(vmax.mean()) / GAMMA,
        "samples": len(t), "inner_particles": int(n_in.min()),
        "outer_particles": int(n_out.min()), "threads": threads,
        "peak_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
