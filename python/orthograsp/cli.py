"""The `orthograsp` command line: study, solve, show, sweep, concepts, compare.

Errors (bad file, unknown parameter, impossible geometry, solver failure) end with exit
status 1 (2 for usage errors) and a one-line message on stderr; `--debug` shows the
traceback.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import List, Optional

__all__ = ["main", "parse_sets"]


class CliError(Exception):
    """A user-facing failure: printed as one line, exit status 1."""


def parse_sets(items: Optional[List[str]]) -> dict:
    out = {}
    for item in items or []:
        if "=" not in item:
            raise CliError(f"--set {item!r}: expected NAME=VALUE")
        name, value = item.split("=", 1)
        name = name.strip()
        try:
            out[name] = float(value)
        except ValueError:
            raise CliError(f"--set {name}: {value!r} is not a number") from None
    return out


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="orthograsp", description="Grasp equilibria of hand orthosis concepts.")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("study", help="run a concept's [study] (its grid x its series; default: the paper's 3x3 study "
                                     "of the exemplary concept)")
    s.add_argument("--out", default="results/study", help="output directory (default results/study)")
    s.add_argument("--models", default="static,dynamic",
                   help="comma-separated model kinds or series (static, dynamic, dynamic_stiff)")
    s.add_argument("--jobs", type=int, default=1, help="cases solved in parallel threads")
    s.add_argument("--concept", default="exemplary", help="concept file or shipped name (default exemplary)")
    s.add_argument("--no-progress", action="store_true", help="no progress bar")

    v = sub.add_parser("solve", help="solve one case of a concept")
    v.add_argument("concept", help="concept file path or shipped concept name (e.g. exemplary)")
    v.add_argument("--model", choices=("static", "dynamic"), default="static")
    v.add_argument("--set", action="append", metavar="NAME=VALUE", help="override a parameter (repeatable)")
    v.add_argument("--json", action="store_true", help="print one JSON object")
    v.add_argument("--out", help="also draw the equilibrium into this PNG file")
    v.add_argument("--no-reference", action="store_true",
                   help="dynamic model: skip the static solve at the same parameters that decides the "
                        "'not the static grasp' flag")

    g = sub.add_parser("sweep", help="solve a concept over a grid or a random sample of its parameters",
                       description="Sweep any named parameters of a concept. Writes DIR/results.csv (row by row; "
                                   "a re-run on DIR continues), DIR/results.parquet and DIR/sweep.json.")
    g.add_argument("concept", help="concept file path or shipped concept name")
    g.add_argument("--model", choices=("static", "dynamic"), default="static")
    g.add_argument("--grid", action="extend", nargs="+", metavar="NAME=START:STOP:COUNT",
                   help="COUNT values from START to STOP inclusive; several names give the cartesian product")
    g.add_argument("--sample", type=int, metavar="N", help="N cases drawn uniformly in the --range box")
    g.add_argument("--range", action="extend", nargs="+", metavar="NAME=LO:HI", dest="ranges")
    g.add_argument("--seed", type=int, help="random seed of --sample (required with it)")
    g.add_argument("--set", action="append", metavar="NAME=VALUE", help="fix a parameter (repeatable)")
    g.add_argument("--out", required=True, help="output directory")
    g.add_argument("--jobs", type=int, default=1, help="cases solved in parallel threads (default 1)")
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the cases on this Dask distributed scheduler (e.g. tcp://127.0.0.1:8786)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")

    sub.add_parser("concepts", help="list the shipped concepts: name, then a one-line description")

    c = sub.add_parser("compare", help="solve several concepts over the same cases and rank them",
                       description="Writes DIR/compare.csv, DIR/compare.png and DIR/COMPARE.md; each concept's "
                                   "sweeps go to DIR/runs/<concept>/<model>/ (a re-run continues them).")
    c.add_argument("concepts", nargs="+", metavar="CONCEPT", help="concept file paths or shipped names (>= 2)")
    c.add_argument("--grid", action="extend", nargs="+", metavar="[CONCEPT:]NAME=START:STOP:COUNT", default=[],
                   help="a grid for every concept (NAME must exist in each), or for one concept with CONCEPT:")
    c.add_argument("--models", default="static,dynamic", help="comma-separated model kinds (default static,dynamic)")
    c.add_argument("--out", required=True, help="output directory")
    c.add_argument("--jobs", type=int, default=1, help="cases solved in parallel threads (default 1)")
    c.add_argument("--scheduler", metavar="ADDRESS", help="run the cases on this Dask distributed scheduler")
    c.add_argument("--no-progress", action="store_true", help="no progress bars")

    w = sub.add_parser("show", help="draw a concept's assembled starting configuration")
    w.add_argument("concept")
    w.add_argument("--model", choices=("static", "dynamic"), default="dynamic",
                   help="which start state: dynamic (default) is the placement protocol, nothing touching; "
                        "static is the spring rest posture with the object at [start] (the multistart moves it)")
    w.add_argument("--set", action="append", metavar="NAME=VALUE")
    w.add_argument("--out", default="concept.png", help="PNG file (default concept.png)")
    return p


def _use_agg() -> None:
    """The command line draws into files: matplotlib's non-interactive backend."""
    import matplotlib

    matplotlib.use("Agg")


def _cmd_study(args) -> int:
    from . import paper
    from .concepts import load_concept
    from .study import format_table, run_study

    if args.jobs < 1:
        raise CliError("--jobs must be >= 1")
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    concept = load_concept(args.concept)
    application = paper.PaperStudy() if paper.applies_to(concept) else None
    _use_agg()
    try:
        result = run_study(Path(args.out), concept, models=models, jobs=args.jobs, progress=not args.no_progress,
                           application=application)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    rows = result["rows"]
    print(format_table(rows, result["columns"]))
    print()
    for line in (result["report"] or "").splitlines():
        if line.startswith("- ") and ("reproduced" in line or "comparison" in line):
            print(line)
    print(f"\nwritten: {args.out}/" + f", {args.out}/".join(result["written"]))
    bad = [r for r in rows if r.get("success") != "true"]
    if bad:
        names = result["columns"][1:result["columns"].index("status")]
        print(f"{len(bad)} of {len(rows)} cases did not succeed: "
              + ", ".join(f"{r['model']} " + " ".join(f"{n}={r[n]}" for n in names) + f" ({r['status']})"
                          for r in bad), file=sys.stderr)
        return 1
    return 0


def _cmd_solve(args) -> int:
    from .concepts import build, load_concept
    from .engine import compare_with_static, evaluate, static_reference

    if args.out and not args.out.lower().endswith(".png"):
        raise CliError(f"--out {args.out}: expected a .png file")
    concept = load_concept(args.concept, parse_sets(args.set))
    res = evaluate(build(concept, args.model), args.model)
    if args.model == "dynamic" and res.success and not args.no_reference:
        flag = compare_with_static(res, static_reference(concept, res))
        if flag is not None:
            res.flags.append(flag)
    if args.out and res.q is not None:
        _use_agg()
        from .figures import save_configuration
        save_configuration(res.built, res.q, args.out, title=f"{args.model}: {res.status}",
                           contacts=res.metrics.contacts if res.metrics else None)
    if args.json:
        print(json.dumps(res.to_json(), indent=1, allow_nan=False, default=_json_default))
    else:
        print(_summary(res))
    if not res.success:
        print(f"orthograsp: solver failure: {res.status}: {res.reason}", file=sys.stderr)
        return 1
    return 0


def _summary(res) -> str:
    m = res.metrics
    lines = [f"{res.model}: {res.status} ({res.reason}) in {res.solve_time_s:.3f} s"]
    if m is not None:
        parts = [f"F_hold = {m.F_hold_N:.3f} N"] + [f"{g} {v:.3f} N" for g, v in m.F_hold_groups_N.items()]
        for label, value, unit in (("F_pull", m.F_pull_N, " N"), ("torque ratio", m.torque_ratio, ""),
                                   ("stroke", m.cylinder_length_mm, " mm"), ("actuator", m.actuator_force_N, " N")):
            if value is not None:
                parts.append(f"{label} = {value:.4g}{unit}")
        lines.append("  " + ", ".join(parts))
        for c in m.contacts:
            if c["normal_force_N"] > 0:
                lines.append(f"  {c['element']:>5}: F_N = {c['normal_force_N']:.3f} N, F_T = "
                             f"{c['tangential_force_N']:.3f} N, at ({c['point_mm'][0]:.2f}, {c['point_mm'][1]:.2f}) mm,"
                             f" indentation {c['indentation_mm']:.4f} mm")
        lines.append("  joints [deg]: " + ", ".join(f"{k} {v:.2f}" for k, v in m.joint_angles_deg.items()))
    lines += [f"  flag: {f}" for f in res.flags]
    return "\n".join(lines)


def _json_default(x):
    try:
        import numpy as np
        if isinstance(x, np.ndarray):
            return x.tolist()
        if isinstance(x, np.generic):
            return x.item()
    except ImportError:  # pragma: no cover
        pass
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def _cmd_sweep(args) -> int:
    from .sweep import parse_grid, parse_range, sweep

    if args.grid and (args.sample is not None or args.ranges):
        raise CliError("sweep: give either --grid or --sample/--range/--seed, not both")
    if not args.grid and args.sample is None:
        raise CliError("sweep: give --grid NAME=START:STOP:COUNT ... or --sample N --range NAME=LO:HI ... --seed S")
    if args.sample is not None and args.seed is None:
        raise CliError("sweep: --sample needs --seed S (the same seed gives the same cases)")
    if args.ranges and args.sample is None:
        raise CliError("sweep: --range goes with --sample N")
    try:
        grid = parse_grid(args.grid) if args.grid else None
        ranges = parse_range(args.ranges or []) if args.sample is not None else None
        df = sweep(args.concept, args.model, grid=grid, sample=args.sample, ranges=ranges, seed=args.seed,
                   sets=parse_sets(args.set), out=Path(args.out), jobs=args.jobs, scheduler=args.scheduler,
                   progress=not args.no_progress)
    except ValueError as exc:
        if type(exc) is not ValueError:
            raise
        raise CliError(str(exc)) from None
    counts = df["status"].value_counts()
    print(f"{len(df)} cases: " + ", ".join(f"{n} {s}" for s, n in counts.items()))
    print(f"written: {args.out}/results.csv, results.parquet, sweep.json")
    return 0


def _cmd_concepts(args) -> int:
    import tomllib
    from importlib import resources

    from .concepts import shipped_concepts

    folder = resources.files("orthograsp.concepts")
    for name in shipped_concepts():
        head = tomllib.loads(folder.joinpath(name + ".toml").read_text(encoding="utf-8")).get("concept", {})
        print(f"{name}  {' '.join(str(head.get('description', '')).split())}")
    return 0


def _cmd_compare(args) -> int:
    from .compare import compare, parse_compare_grid, rank

    models = [m.strip() for m in args.models.split(",") if m.strip()]
    if args.jobs < 1:
        raise CliError("--jobs must be >= 1")
    try:
        grids = parse_compare_grid(args.grid)
        table = compare(args.concepts, grids=grids, models=models, out=Path(args.out), jobs=args.jobs,
                        scheduler=args.scheduler, progress=not args.no_progress)
    except ValueError as exc:
        if type(exc) is not ValueError:
            raise
        raise CliError(str(exc)) from None
    for i, s in enumerate(rank(table), 1):
        print(f"{i}. {s['concept']}: {s['held']}/{s['cases']} cases hold, mean F_hold {s['F_hold_mean_N']:.2f} N, "
              f"mean F_pull {s['F_pull_mean_N']:.2f} N")
    print(f"written: {args.out}/compare.csv, compare.png, COMPARE.md")
    return 0


def _cmd_show(args) -> int:
    from .concepts import build, load_concept
    from .figures import save_configuration

    if not args.out.lower().endswith(".png"):
        raise CliError(f"--out {args.out}: expected a .png file")
    concept = load_concept(args.concept, parse_sets(args.set))
    built = build(concept, args.model)
    _use_agg()
    save_configuration(built, built.q0, args.out, title=f"{concept.name}: start ({args.model} model)")
    print(f"written: {args.out}")
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return {"study": _cmd_study, "solve": _cmd_solve, "show": _cmd_show, "sweep": _cmd_sweep,
                "concepts": _cmd_concepts, "compare": _cmd_compare}[args.command](args)
    except KeyboardInterrupt:
        print("orthograsp: interrupted (a study re-run on the same --out continues)", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the CLI's contract: one line, unless --debug
        if args.debug:
            raise
        msg = " ".join(str(exc).split()) or type(exc).__name__
        kind = _kind(exc)
        print(f"orthograsp: {kind}{msg}", file=sys.stderr)
        return 1


def _kind(exc: Exception) -> str:
    from .concepts import ConceptError, GeometryError
    from .run_store import RunStoreError

    if isinstance(exc, (GeometryError, RunStoreError)):
        return ""
    if isinstance(exc, ConceptError):
        return "concept error: "
    if isinstance(exc, CliError):
        return ""
    if isinstance(exc, OSError):
        return "I/O error: "
    return f"{type(exc).__name__}: "


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
