"""Every tolerance and numerical epsilon of fvpm, in one place.

Each constant says what it guards against and what error it can introduce. Lengths are relative
to the radius of the sphere being partitioned unless stated otherwise.
"""

__all__ = [
    "IDENTICAL_CIRCLE_TOL",
    "TANGENT_TOL",
    "POLE_MARGIN_MIN",
    "POLE_MARGIN_GOOD",
    "POLE_MARGIN_FALLBACK",
    "CROSSING_BAND",
    "EMPTY_SURFACE_TOL",
    "GRADIENT_AMPLIFICATION_MAX",
    "PROJECTION_TOL",
    "LIMITER_EPS",
    "FIT_OMEGA_TOL",
    "PLOT_UNIFORM_PRESSURE_SPAN",
    "RESORT_DISORDER",
    "CFL_MAX",
    "SUBSTEPS_MAX",
    "GEOMETRY_CHANGE_MAX",
    "DT_COLLAPSE_FRACTION",
    "LANCZOS_ITERATIONS",
    "LANCZOS_BREAKDOWN",
    "MACH_WARNING",
    "DENSITY_VARIATION_WARNING",
    "WALL_NORMAL_TOL",
    "WALL_COINCIDENT_TOL",
    "WALL_PARALLEL_TOL",
    "DISC_IDENTICAL_TOL",
    "DISC_TANGENT_TOL",
    "LINE_PARALLEL_TOL",
    "CONSISTENCY_TOL",
    "CONSISTENCY_MAX_ITER",
    "BALANCE_DET_TOL",
]

#: Two cap circles on one sphere whose planes agree to this (angle between axes and offset of
#: the planes, relative to r) are treated as the same circle and ordered symbolically (a cap
#: with the larger index is taken as infinitesimally smaller). Merging circles that truly differ
#: by δ moves an area of at most ~δ·r², so results stay exact to about this relative level.
#: Circles built from neighbours on one ray agree to ~1e-16 only, hence the need for a tolerance.
IDENTICAL_CIRCLE_TOL = 1e-12

#: Two circles that cross with a half-angle φ, seen from the smaller circle, with sin φ below
#: this are treated as tangent (not crossing). (Seen from the larger circle, a tiny cap cut
#: through its middle has sin φ ≈ ρ_small/ρ_large: that is a crossing, not a tangency.) The lens that is neglected has an area ~ ρ² φ³, i.e.
#: ≤ 1e-18 ρ². The value must sit above the round-off noise of sin φ at an exact tangency,
#: ~ (ε r / (ρ s))^½ ≈ 1e-8 for ordinary circles: below it, three circles tangent at one point
#: were classified inconsistently (two pairs crossing, one not), breaking closure by 1e-8 r².
TANGENT_TOL = 1e-6

#: The area integrals use a 1-form that is singular at one reference point ŝ of the sphere.
#: ŝ is chosen among fixed candidates to maximise its distance to all cap circles, measured as
#: min |ŝ·u_c − cos α_c|. The round-off of an arc's area integral grows like ε/margin; a
#: margin below POLE_MARGIN_MIN raises a status flag (it has never been observed).
POLE_MARGIN_MIN = 1e-3

#: A candidate reference point with at least this margin is accepted without trying the others.
POLE_MARGIN_GOOD = 0.15

#: Below this best margin over the first candidates, a denser candidate set is searched
#: (lattices reach ≈ 0.07 with the first set; random clusters with 400 neighbours ≈ 0.01).
POLE_MARGIN_FALLBACK = 0.02

#: Fast path of the circle-pair test: a pair whose axis cosine lies this far outside the band
#: (cos(α_c + α_q), cos(α_c − α_q)) of crossing pairs, with axes not within this of parallel,
#: is classified without the careful (cancellation-free) formulas. Not an accuracy tolerance.
CROSSING_BAND = 1e-6

#: In the partition inspection (not in any computation), an elementary surface with
#: |A_P| ≤ this·r² is reported as degenerate: triple points and coincident circles produce
#: such surfaces of zero area (measured ≤ 1e-15 r² on lattices), which carry no weight.
EMPTY_SURFACE_TOL = 1e-12

#: Renormalised gradient (fvpm.solver.rhs.gradients): M_i⁻¹ is used only where its
#: amplification V_i‖M_i⁻¹‖_F is at most this (√3 for M_i = V_i·I); elsewhere the plain FVPM
#: gradient b_i/V_i. A particle's viscous stiffness grows with it. The free-drop scene, on
#: which the viscous time-step factor was scanned, has amplifications up to 3.5, and the
#: default factor keeps a margin of 6.1 to the limit found there (docs/method.md §8):
#: 3.5 × 6.1 ≈ 21, rounded down. Measured elsewhere: 1.7–3.2 in the bulk, 3.2–7.3 at free
#: surfaces (lattice cubes, corners included), 2–4.3 in the wall layers of `hydrostatic`,
#: 12–16 at the edge of a block on a wall; in the random packings of `cube-drop-coarse` and
#: `cube-drop` ≤ 24 and ≤ 12 for 99.9 % of the particles (max 50 and 30); 40 to 1.2e4 for
#: contact-line particles pressed onto a wall (h < 0.1 Δx; a 40° sessile drop, whose viscous
#: stress blew up after 0.24 s), up to 2.6e4 at the dam-break front.
GRADIENT_AMPLIFICATION_MAX = 20.0

#: Particle shifting (fvpm.solver.shifting): a surface or wall normal whose part orthogonal to
#: the normals already projected out is below this fraction of its length adds no constraint
#: (it lies in their span, e.g. E_i parallel to a wall normal); dropping it changes nothing.
PROJECTION_TOL = 1e-9

#: Regularisation of the van Albada limiter relative to the squared slopes (avoids 0/0 where
#: both slopes vanish); smaller than any slope that matters.
LIMITER_EPS = 1e-12

#: Relative resolution at which fvpm.cases.drop_analysis.fit_damped_oscillation stops refining
#: ω (far below the 1e-3 noise of any measured period).
FIT_OMEGA_TOL = 1e-9

#: Pictures of particles coloured by pressure (fvpm.cases.cube_drop): a field whose span is
#: below this [Pa] is uniform to round-off (the start, |p| ~ 1e-12 Pa) and drawn in one colour.
PLOT_UNIFORM_PRESSURE_SPAN = 1.0

#: The solver keeps the particles sorted by neighbour-search cell (neighbours close in
#: memory). Between steps it re-sorts them when more than this fraction of them are out of
#: cell order; the order changes no result beyond round-off, only the speed.
RESORT_DISORDER = 0.05

#: Crash safety of the time loop (fvpm.solver.driver): a run fails when its stable time step
#: falls below this fraction of its initial value: the acoustic limit h/(c + |C|) then says
#: that speeds or sound speeds (densities, through eq 2) have grown a thousandfold, which in
#: weakly compressible flow is a blow-up in the making, not a physical transient.
DT_COLLAPSE_FRACTION = 1e-3

#: Lanczos iterations of the spectral radius that limits the time step on AUSM+-up's pressure
#: diffusion (fvpm.solver.stability). The top Ritz value converges to λ_max from below:
#: measured 0.957, 0.985, 0.996, 0.998 of it after 5, 10, 20, 30 iterations on a jittered
#: 12³ lattice at r/Δx = 1.0 (0.88, 0.97, 0.9995, 1.0000 on the 5864 particles of the cube
#: drop); numerics.diffusion_factor (0.9) covers what 20 leave.
LANCZOS_ITERATIONS = 20

#: A Lanczos residual below this fraction of the first Ritz value ends the iteration: the
#: Krylov space is invariant and the tridiagonal matrix's spectrum already exact (a handful of
#: particles, fewer distinct modes than iterations).
LANCZOS_BREAKDOWN = 1e-12

#: Mach number max|C_i| / a above which the run warns: the weakly compressible model (eq 2)
#: keeps density variations ~Ma² small only for Ma below about 0.3.
MACH_WARNING = 0.3

#: Relative density variation max|ρ_i/ρ0 − 1| above which the run warns ("a few per cent":
#: the weakly compressible model assumes it small; raise fluid.sound_speed if it is not).
DENSITY_VARIATION_WARNING = 0.03

#: Largest accepted acoustic CFL number (numerics.cfl) per interface flux. Measured with
#: `python benchmarks/stability_scan.py` (free-drop, 251 particles, 5 ms, bisection to 0.014):
#: AUSM+-up is stable up to 0.59 (order 1) and 0.61 (order 2) with the mid-step geometry, 0.58
#: and 0.59 with the geometry at every stage, and blows up above; Rusanov is stable at 1.0 in
#: all four. With surface tension (γ = 0.072 N/m) AUSM+-up order 2 is stable to 0.564 with the
#: plain pressure force and to 0.536 with the consistent one (numerics.consistent_pressure =
#: "always", unstable at 0.550). The limit keeps a margin below the smallest measured value.
#: These scans start from a uniform density: a perturbed one grows above a CFL number of about
#: 0.45 from AUSM+-up's pressure diffusion, whose own limit the time step enforces
#: (fvpm.solver.stability, docs/method.md §8).
CFL_MAX = {"ausm+up": 0.5, "rusanov": 1.0}

#: Largest accepted numerics.substeps (Runge–Kutta steps on one geometry, the acoustic
#: sub-cycle of fvpm.solver.integrator).
SUBSTEPS_MAX = 4

#: With the acoustic sub-cycle (numerics.substeps > 1) no particle may move more than this
#: fraction of its size h_i = V_i^(1/3), or change its volume by more than this fraction of it,
#: over one step of the run, i.e. over one geometry: the sub-cycled step is also limited to
#: GEOMETRY_CHANGE_MAX · min(h_i/|ẋ_i|, V_i/|V̇_i|). Without the first, the cube drop (Mach 0.2
#: in its first 3 ms) failed at t = 3.7 ms with 2 sub-steps at CFL 0.5, its particles moving
#: about 0.2 h per geometry (one Runge–Kutta step at CFL 0.5 moves them 0.08 h at Mach 0.2);
#: with it alone, at t = 14.3 ms, the linear volume continuation of a nearly covered particle
#: of its random packing turning negative; with both, at 22.8 ms, from the pressure-diffusion
#: instability that the time step now limits (fvpm.solver.stability; with it the run ends at
#: 30 ms, docs/method.md §8).
GEOMETRY_CHANGE_MAX = 0.1

#: A wall normal whose length differs from 1 by more than this is rejected as a typo (normals
#: written with 16 digits are unit to ~2e-16); within it the normal is renormalised.
WALL_NORMAL_TOL = 1e-12

#: Two walls whose normals agree to this (1 − cos of their angle) and whose planes are closer
#: than this times the largest radius are the same wall given twice (ValueError): it would count
#: one solid surface twice.
WALL_COINCIDENT_TOL = 1e-12

#: Another wall whose normal makes |sin| below this with the normal of wall w is parallel to
#: plane w: it leaves the plane whole or removes it (its clipping line would lie ~1e12 radii
#: away, beyond any disc).
WALL_PARALLEL_TOL = 1e-12

#: Two discs on a wall plane whose centres and radii agree to this (relative to the larger
#: radius) are the same disc, ordered symbolically (the later index is taken infinitesimally
#: smaller, inside the other). Merging discs that truly differ by δ moves an area of ~δ ρ².
#: Such discs come from balls at one (x, y) whose radii are given to round-off (~1e-16).
DISC_IDENTICAL_TOL = 1e-12

#: Two circles on a wall plane (or a circle and a clipping line) that cross with a half-angle φ,
#: seen from the smaller circle, with sin φ below this are tangent (not crossing). The lens
#: neglected has an area ~ ρ² φ³ ≤ 1e-18 ρ². The value must sit above the round-off noise of
#: sin φ at an exact tangency, ~ (ε ρ_large / ρ_small)^½ ≈ 1e-8 (lattice layers at
#: r/Δx = √3/2 make diagonal discs touch exactly where four circles cross).
DISC_TANGENT_TOL = 1e-6

#: Two clipping lines on a wall plane (the traces of two other walls) with |sin| of their angle
#: below this are parallel: each lies wholly inside or outside the other's half-plane, and two
#: that also coincide (offset below this times the largest disc radius) are ordered
#: symbolically. Treating lines that cross at such an angle as parallel moves an area of at most
#: this times ρ² over a disc of radius ρ.
LINE_PARALLEL_TOL = 1e-12

#: Pressure-force consistency (fvpm.solver.consistency): conjugate gradients stop at this
#: residual relative to the norm of the defect's largest component, in every component. A linear pressure field is then
#: balanced to the round-off of the density field itself (9e-11 on the test block, the same
#: at 1e-9 and 1e-12); 14, 27 and 41 iterations on 8³, 16³, 24³ lattices in a box.
CONSISTENCY_TOL = 1e-10

#: … and give up (RuntimeError) after this many iterations (about 2 n for n layers).
CONSISTENCY_MAX_ITER = 2000

#: The balance angle of a drop on a wall (fvpm.surface_tension.balance_angle) is undetermined
#: where the determinant of its two mode equations is below this times the sum of the
#: magnitudes of its two products: the two equations are then parallel to round-off (no
#: wetted area, or nothing spreading, e.g. one ball). On drops the ratio is of order 1: it is
#: 1 on the hemisphere of tests/test_wetting_balance.py, whose two products have one sign
#: (stretching a drop shrinks its wetted area).
BALANCE_DET_TOL = 1e-12
