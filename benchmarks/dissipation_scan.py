"""Numerical dissipation of each scheme choice, measured on inviscid flows (issue: fidelity).

For every scheme (interface flux, reconstruction order, slope limiter, AUSM+-up's M_inf, κ of
the unlimited reconstruction) the
script runs

1. the n = 2 oscillation of an **inviscid** water drop (``oscillating-drop`` with
   ``fluid.viscosity = 0``, R/Δx = ``--resolution``): with no viscosity the exact oscillation
   does not decay, so the fitted decay time τ is the scheme's own. The table gives the
   amplitude lost per period, 1 − exp(−T/τ), the period error against Rayleigh's, and the
   mechanical energy dissipated over the run (diagnostics mechanical_energy) over the
   oscillation's initial kinetic energy KE₀. The drop starts relaxed, as the case does
   (``--set case.relax_time=0``: on the lattice);
2. optionally (``--taylor-green N``) the **inviscid** Taylor–Green vortex at n = N to
   t = 0.1 L/U (the case's set-up: ALE shifting on a jittered lattice, see the case): the
   kinetic energy lost, 1 − E(t)/E(0), which is zero for the exact solution.

``--free-stretch`` adds, for the first scheme, the drop's initial flow **without surface
tension** (γ = 0: the ball stretches freely, and an inviscid liquid keeps its kinetic energy)
for one Rayleigh period of the case's γ: the kinetic energy lost, from t = 0 and from the
first diagnostics row (after the lattice start's transient), is the flux scheme's dissipation
of the same flow with the surface-tension force taken away. As amplitude per period of the
oscillation (half of whose energy is kinetic on average) it is about a quarter of that.

``--viscous`` adds, for the first scheme, the drop with the viscosity that makes the
viscous decay time R²/(5ν) three Rayleigh periods: the fitted τ against R²/(5ν) says whether
the scheme's damping is small beside the physical one.

Run:  python benchmarks/dissipation_scan.py [--resolution 5] [--taylor-green 16] [--viscous]
          [--free-stretch]
          [--schemes ausm+up/van-albada/2 ausm+up/none/2 rusanov/none/2 ...]
          [--set KEY=VALUE ...]

A scheme is flux/limiter/order[/mach_cutoff[/kappa]], e.g. ausm+up/none/2/0.1/0.3333 (κ needs
limiter none). Each drop run takes about a minute at the default resolution on two cores (nine
to eleven at R/Δx = 8, loaded); a Taylor–Green run to t = 0.1 takes about three minutes at
n = 32.
"""

import argparse
import math
import sys
import tempfile
import time

from fvpm.cases import load_case_config, run_case
from fvpm.cases import oscillating_drop
from fvpm.cases.common import run_with_output

TG_T_END = 0.1      # s: the end time for the inviscid Taylor–Green energy (L/U = 1 s)
DEFAULT_SCHEMES = ("ausm+up/van-albada/2", "ausm+up/minmod/2", "ausm+up/none/2",
                   "ausm+up/van-albada/1", "rusanov/van-albada/2", "rusanov/none/2")


def scheme_settings(text: str) -> list[str]:
    """"flux/limiter/order[/mach_cutoff[/kappa]]" → --set texts."""
    parts = text.split("/")
    if len(parts) not in (3, 4, 5):
        raise SystemExit(f"--schemes {text!r}: expected flux/limiter/order[/mach_cutoff[/kappa]]")
    sets = [f'numerics.flux="{parts[0]}"', f'numerics.limiter="{parts[1]}"',
            f"numerics.order={parts[2]}"]
    if len(parts) >= 4:
        sets.append(f"numerics.mach_cutoff={parts[3]}")
    if len(parts) == 5:
        sets.append(f"numerics.kappa={parts[4]}")
    return sets


def drop(sets: list[str], out: str, viscosity: float = 0.0) -> dict:
    """The oscillating drop's period error, decay time and loss per period."""
    config = load_case_config("oscillating-drop", sets + [f"fluid.viscosity={float(viscosity)!r}"])
    r = oscillating_drop.run_one(config, out, config.numerics.surface_tension_correction,
                                 "dissipation scan")["results"]
    period, tau = r["period_s"], r["decay_time_s"]
    loss = r["amplitude_loss_per_period"]
    return {"period_error": r["period_error"], "tau": tau,
            "energy": r["energy_dissipated_over_initial_kinetic"],
            "loss": float("nan") if loss is None else loss,
            "rayleigh_period": period / (1.0 + r["period_error"]), "radius": r["radius_m"]}


def free_stretch(sets: list[str], out: str) -> tuple[float, float, float]:
    """(Rayleigh period [s], KE lost from t = 0, KE lost from the first row) of the drop's
    initial flow with γ = 0, run for one Rayleigh period of the case's γ."""
    config = load_case_config("oscillating-drop", sets + ["fluid.viscosity=0.0"])
    state, dx = oscillating_drop.initial_state(config)
    _, period = oscillating_drop.rayleigh_period(state, config.fluid)
    config = load_case_config("oscillating-drop", sets + ["fluid.viscosity=0.0",
                                                          "fluid.surface_tension=0.0",
                                                          f"run.t_end={period!r}"])
    rows = run_with_output(config, out, state, lambda *a: ({}, {}),
                           reference_spacing=dx)["rows"]
    ke = [r["kinetic_energy"] for r in rows]
    return period, 1.0 - ke[-1] / ke[0], 1.0 - ke[-1] / ke[1]


def taylor_green(sets: list[str], n: int, out: str) -> float:
    """1 − E(t_end)/E(0) of the inviscid Taylor–Green vortex at resolution n."""
    summary = run_case("taylor-green", out, sets + ["fluid.viscosity=0.0",
                                                    f"case.resolutions=[{n}]",
                                                    f"run.t_end={TG_T_END}"])
    row = summary["results"]["resolutions"][0]
    return 1.0 - math.exp(-row["decay_rate"] * TG_T_END)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--resolution", type=int, default=5, help="drop R/Δx (default 5)")
    p.add_argument("--taylor-green", type=int, default=None, metavar="N",
                   help="also the inviscid Taylor–Green vortex at n = N")
    p.add_argument("--viscous", action="store_true",
                   help="also the first scheme with ν such that R²/(5ν) = 3 periods")
    p.add_argument("--free-stretch", action="store_true",
                   help="also the first scheme's drop flow with γ = 0 for one period")
    p.add_argument("--schemes", nargs="+", default=list(DEFAULT_SCHEMES))
    p.add_argument("--set", action="append", default=[], dest="sets",
                   help="further KEY=VALUE settings for every run")
    args = p.parse_args(argv)
    base = args.sets + [f"case.resolution={args.resolution}"]
    print(f"| scheme (flux/limiter/order[/M_inf[/κ]]) | drop R/Δx = {args.resolution}: amplitude "
          "lost per period | period error | decay time [ms] | energy dissipated / KE₀ |"
          + (f" Taylor–Green n = {args.taylor_green}: energy lost to t = {TG_T_END} |"
             if args.taylor_green else ""), flush=True)
    print("|---|---|---|---|---|" + ("---|" if args.taylor_green else ""), flush=True)
    first = None
    with tempfile.TemporaryDirectory() as tmp:
        for k, text in enumerate(args.schemes):
            sets = scheme_settings(text)
            clock = time.perf_counter()
            d = drop(base + sets, f"{tmp}/drop{k}")
            first = first or (sets, d)
            row = (f"| {text} | {d['loss']:.3f} | {d['period_error']:+.4f} | "
                   f"{d['tau'] * 1e3:.1f} | {d['energy']:.3f} |")
            if args.taylor_green:
                tg_sets = args.sets + sets
                row += f" {taylor_green(tg_sets, args.taylor_green, f'{tmp}/tg{k}'):.4f} |"
            print(row + f" <!-- {time.perf_counter() - clock:.0f} s -->", flush=True)
        if args.free_stretch:
            period, lost, lost_after = free_stretch(base + first[0], f"{tmp}/stretch")
            print(f"\nfree stretch (γ = 0), {args.schemes[0]}: kinetic energy lost in one "
                  f"Rayleigh period ({period * 1e3:.2f} ms) {lost:.4f} from t = 0, "
                  f"{lost_after:.4f} after the first row", flush=True)
        if args.viscous:
            sets, d = first
            density = load_case_config("oscillating-drop", base).fluid.density
            nu = d["radius"] ** 2 / (5.0 * 3.0 * d["rayleigh_period"])
            v = drop(base + sets, f"{tmp}/viscous", viscosity=nu * density)
            ref = d["radius"] ** 2 / (5.0 * nu)
            print(f"\nviscous check, {args.schemes[0]}: μ = {nu * density:.4g} Pa s, fitted "
                  f"τ = {v['tau'] * 1e3:.2f} ms against R²/(5ν) = {ref * 1e3:.2f} ms "
                  f"({v['tau'] / ref - 1.0:+.1%})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
