"""Command line: ``fvpm run``, ``cases``, ``show``, ``report``, ``geometry``, ``partition`` (the
only module that prints)."""

import argparse
import logging
import sys
import time

import numpy as np

__all__ = ["main"]


def _lattice_args(p):
    p.add_argument("--n", type=int, default=20, help="lattice of n³ particles (default 20)")
    p.add_argument("--ratio", type=float, default=1.2,
                   help="kernel radius / spacing r/Δx (default 1.2)")
    p.add_argument("--jitter", type=float, default=0.0,
                   help="uniform jitter of each coordinate, in units of Δx (default 0)")
    p.add_argument("--seed", type=int, default=0, help="seed of the jitter (default 0)")


def _parser():
    p = argparse.ArgumentParser(prog="fvpm", description=(
        "Finite Volume Particle Method on spherical top-hat kernels. "
        "Without a command, runs `fvpm geometry` on the default lattice."))
    p.add_argument("-v", "--verbose", action="store_true", help="log progress")
    sub = p.add_subparsers(dest="command")
    r = sub.add_parser("run", help="run a bundled case or a TOML case file")
    r.add_argument("case", help="bundled case name (see `fvpm cases`), a scene file "
                                "(TOML with [[body]] tables) or a TOML file with "
                                "[case] name = ...")
    r.add_argument("--out", default=None, help="output folder (default runs/CASE)")
    r.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one input, e.g. --set numerics.order=1 (repeatable)")
    _scene_commands(sub)
    g = sub.add_parser("geometry", help="exact geometry of a cubic lattice: statistics and checks")
    _lattice_args(g)
    q = sub.add_parser("partition", help="elementary surfaces of one sphere, as a table and PNG")
    _lattice_args(q)
    q.set_defaults(n=3)
    q.add_argument("--particle", type=int, default=None,
                   help="index of the sphere (default: the one nearest the lattice centre)")
    q.add_argument("--png", default="partition.png", help="picture to write (default partition.png)")
    return p


def _scene_commands(sub):
    """The subcommands of case files and run folders: cases, show, report."""
    sub.add_parser("cases", help="list the bundled cases, one line each")
    s = sub.add_parser("show", help="print a case's resolved configuration as TOML that "
                                    "`fvpm run` accepts (or the case-file reference)")
    s.add_argument("case", nargs="?", help="bundled case name or TOML file")
    s.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one input before printing (repeatable)")
    s.add_argument("--reference", action="store_true",
                   help="print the case-file reference (every key: meaning, unit, default, "
                        "allowed range) as Markdown")
    r = sub.add_parser("report", help="plots and a Markdown page of a run folder "
                                      "(DIR/report/report.md)")
    r.add_argument("dir", help="output folder of a run (holds summary.json, diagnostics.csv)")


def _cases(args) -> int:
    from fvpm.cases import case_descriptions

    table = case_descriptions()
    width = max(len(k) for k in table)
    for name, text in table.items():
        print(f"{name:<{width}}  {text}")
    return 0


def _show(args) -> int:
    if args.reference:
        from fvpm.case_reference import reference_markdown
        print(reference_markdown(), end="")
        return 0
    if not args.case:
        raise ValueError("fvpm show: give a case (see `fvpm cases`) or --reference")
    from fvpm.cases import load_case_config
    from fvpm.config import config_to_toml
    print(config_to_toml(load_case_config(args.case, args.overrides)), end="")
    return 0


def _report(args) -> int:
    from fvpm.output.report import write_report
    print(f"wrote {write_report(args.dir)}")
    return 0


def _geometry(args) -> int:
    from fvpm.geometry import compute_geometry
    from fvpm.particles import cubic_lattice

    centres, radii = cubic_lattice(args.n, 1.0, args.ratio, args.jitter, args.seed)
    print(f"fvpm geometry: {len(radii)} balls on a {args.n}³ cubic lattice, r/Δx = {args.ratio}, "
          f"jitter ±{args.jitter} Δx")
    compute_geometry(centres[:8], radii[:8])  # compile (or load the cache) before timing
    timings = {}
    t0 = time.perf_counter()
    g = compute_geometry(centres, radii, timings=timings)
    dt = time.perf_counter() - t0
    union = (radii * g.exposed_area + np.einsum("ij,ij->i", centres, g.exposed_vector)).sum() / 3
    centre = int(np.argmin(np.sum((centres - centres.mean(axis=0)) ** 2, axis=1)))
    n = len(radii)
    rows = [
        ("overlapping pairs", f"{len(g.pairs)}"),
        ("neighbours per ball (mean, max)",
         f"{g.neighbour_count.mean():.2f}, {g.neighbour_count.max()}"),
        ("time [µs per ball]", f"{dt / n * 1e6:.1f}  (" + ", ".join(
            f"{k} {v / n * 1e6:.1f}" for k, v in timings.items()) + ")"),
        ("free-surface area Σ A_i [Δx²]", f"{g.exposed_area.sum():.12g}"),
        ("volume Σ V_i [Δx³]", f"{g.volume.sum():.12g}"),
        ("union volume ⅓Σ(r A + x·E) [Δx³]", f"{union:.12g}"),
        ("|Σ V_i − union| / union", f"{abs(g.volume.sum() - union) / union:.2e}"),
        ("max |B_i − E_i| [Δx²] (closure, eq 7)", f"{np.abs(g.boundary - g.exposed_vector).max():.2e}"),
        ("|Σ E_i| [Δx²]", f"{np.abs(g.exposed_vector.sum(axis=0)).max():.2e}"),
        (f"V of the central ball {centre} [Δx³]", f"{g.volume[centre]:.15g}"),
    ]
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"  {k:<{width}}  {v}")
    return 0


def _partition(args) -> int:
    from fvpm.geometry.partition import sphere_partition
    from fvpm.geometry.plot import plot_partition
    from fvpm.particles import cubic_lattice

    centres, radii = cubic_lattice(args.n, 1.0, args.ratio, args.jitter, args.seed)
    i = args.particle
    if i is None:
        i = int(np.argmin(np.sum((centres - centres.mean(axis=0)) ** 2, axis=1)))
    part = sphere_partition(i, centres, radii)
    print(part.table())
    plot_partition(part, args.png)
    print(f"wrote {args.png}")
    return 0


def _run(args) -> int:
    from pathlib import Path

    from fvpm.cases import load_case_config, run_case

    config = load_case_config(args.case, args.overrides)
    out = Path(args.out) if args.out else Path("runs") / config.case
    print(f"fvpm run {config.case}: output in {out}")
    summary = run_case(args.case, out, args.overrides)
    _print_results(summary.get("results", {}), summary.get("references", {}))
    print(f"wrote {out / 'summary.json'}, {out / 'diagnostics.csv'}, {out / 'particles.pvd'}")
    return 0


def _print_results(results, references, indent="  "):
    for key, value in results.items():
        if isinstance(value, dict):
            print(f"{indent}{key}:")
            _print_results(value, references.get(key, {}) if isinstance(references, dict) else {},
                           indent + "  ")
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            print(f"{indent}{key}:")
            for item in value:
                print(indent + "  " + ", ".join(f"{k} = {_fmt(v)}" for k, v in item.items()))
        else:
            ref = references.get(key) if isinstance(references, dict) else None
            tail = f"   (reference {_fmt(ref)})" if ref is not None else ""
            print(f"{indent}{key} = {_fmt(value)}{tail}")


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    logging.basicConfig(level=logging.INFO if args.verbose or args.command == "run"
                        else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    command = args.command or "geometry"
    if args.command is None:
        args = _parser().parse_args(["geometry"])
    try:
        return {"geometry": _geometry, "partition": _partition, "run": _run, "cases": _cases,
                "show": _show, "report": _report}[command](args)
    except ValueError as exc:
        print(f"fvpm: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
