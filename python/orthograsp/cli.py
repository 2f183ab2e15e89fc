"""The `orthograsp` command line: study, solve, show, optimize, map.

Errors (bad file, unknown parameter, impossible geometry, solver failure) end with exit
status 1 (2 for usage errors) and a one-line message on stderr; `--debug` shows the
traceback.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import List, Optional

os.environ.setdefault("MPLBACKEND", "Agg")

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

    s = sub.add_parser("study", help="run the paper's 3x3 study (L_T x D_obj, static and dynamic models)")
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
    v.add_argument("--sensitivities", action="store_true",
                   help="static model: add d(metric)/d(parameter) for every parameter (implicit function theorem "
                        "at the equilibrium; see orthograsp.sensitivities)")
    v.add_argument("--no-reference", action="store_true",
                   help="dynamic model: skip the static solve at the same parameters that decides the "
                        "'not the static grasp' flag")

    o = sub.add_parser("optimize", help="gradient-based design optimisation of the static grasp (NLopt, "
                                        "fed with the sensitivities)")
    o.add_argument("concept")
    goal = o.add_mutually_exclusive_group(required=True)
    goal.add_argument("--maximize", metavar="METRIC", help="e.g. F_hold_N")
    goal.add_argument("--minimize", metavar="METRIC")
    o.add_argument("--vary", action="append", required=True, metavar="NAME=LO:HI", help="a parameter and its box")
    o.add_argument("--constraint", action="append", metavar="METRIC>=V", help="'METRIC>=V' or 'METRIC<=V'")
    o.add_argument("--set", action="append", metavar="NAME=VALUE", help="fixed parameter overrides")
    o.add_argument("--starts", type=int, default=1, help="optimiser starts over the box (default 1)")
    o.add_argument("--algorithm", choices=("slsqp", "mma", "ccsaq"), default="slsqp")
    o.add_argument("--max-evaluations", type=int, default=60, help="per start (default 60)")
    o.add_argument("--out", required=True, help="directory for optimum.json, history.csv, optimum.png")

    m = sub.add_parser("map", help="F_hold, torque ratio, stability margin and contact set over a 2-D design grid")
    m.add_argument("concept")
    m.add_argument("--grid", action="append", required=True, metavar="NAME=LO:HI:N",
                   help="a parameter's grid (exactly two; N values from LO to HI)")
    m.add_argument("--set", action="append", metavar="NAME=VALUE")
    m.add_argument("--out", default="map", help="output stem: STEM.png and STEM.csv (default map)")
    m.add_argument("--jobs", type=int, default=1, help="grid points solved in parallel threads")

    w = sub.add_parser("show", help="draw a concept's assembled starting configuration")
    w.add_argument("concept")
    w.add_argument("--model", choices=("static", "dynamic"), default="dynamic",
                   help="which start state: dynamic (default) is the placement protocol, nothing touching; "
                        "static is the spring rest posture with the object at [start] (the multistart moves it)")
    w.add_argument("--set", action="append", metavar="NAME=VALUE")
    w.add_argument("--out", default="concept.png", help="PNG file (default concept.png)")
    return p


def _cmd_study(args) -> int:
    from .concepts import load_concept
    from .study import format_table, run_study

    if args.jobs < 1:
        raise CliError("--jobs must be >= 1")
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    concept = load_concept(args.concept)
    try:
        result = run_study(Path(args.out), concept, models=models, jobs=args.jobs, progress=not args.no_progress)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    rows = result["rows"]
    print(format_table(rows))
    print()
    for line in (result["report"] or "").splitlines():
        if line.startswith("- ") and ("reproduced" in line or "comparison" in line):
            print(line)
    print(f"\nwritten: {args.out}/results.csv, fig4.png, fig4.svg, configurations.png, REPORT.md")
    bad = [r for r in rows if r["status"] not in ("converged", "settled")]
    if bad:
        print(f"{len(bad)} of {len(rows)} cases did not succeed: "
              + ", ".join(f"{r['model']} L_T={r['L_T_mm']} D={r['D_obj_mm']} ({r['status']})" for r in bad),
              file=sys.stderr)
        return 1
    return 0


def _cmd_solve(args) -> int:
    from .concepts import build, load_concept
    from .solve import compare_with_static, solve_dynamic, solve_static

    if args.sensitivities and args.model != "static":
        raise CliError("--sensitivities needs --model static")
    concept = load_concept(args.concept, parse_sets(args.set))
    built = build(concept, args.model)
    res = solve_static(built) if args.model == "static" else solve_dynamic(built)
    if args.model == "dynamic" and res.success and not args.no_reference:
        same = concept.with_overrides(contact_stiffness=res.parameters["contact_stiffness"])
        ref = solve_static(build(same, "static"))
        flag = compare_with_static(res, ref) if ref.success else "static reference failed: " + ref.status
        if flag:
            res.flags.append(flag)
    if args.out and res.q is not None:
        from .figures import save_configuration
        save_configuration(built, res.q, args.out, title=f"{args.model}: {res.status}")
    sens = None
    if args.sensitivities:
        if res.success:
            from .sensitivities import compute_sensitivities
            from .solve import static_options
            sens = compute_sensitivities(concept, res.q, fixed_coordinates=static_options(built).fixed_coordinates)
    if args.json:
        out = res.to_json()
        if sens is not None:
            out["sensitivities"] = sens.to_json()
        print(json.dumps(out, indent=1, allow_nan=False, default=_json_default))
    else:
        m = res.metrics
        print(f"{args.model}: {res.status} ({res.reason}) in {res.solve_time_s:.3f} s")
        if m is not None:
            print(f"  F_hold = {m.F_hold_N:.3f} N (finger {m.F_hold_finger_N:.3f} N), F_pull = {m.F_pull_N:.3f} N, "
                  f"torque ratio = {m.torque_ratio:.4f}, cylinder = {m.cylinder_length_mm:.3f} mm")
            for c in m.contacts:
                if c["normal_force_N"] > 0:
                    print(f"  {c['element']:>5}: F_N = {c['normal_force_N']:.3f} N, F_T = "
                          f"{c['tangential_force_N']:.3f} N, at ({c['point_mm'][0]:.2f}, {c['point_mm'][1]:.2f}) mm, "
                          f"indentation {c['indentation_mm']:.4f} mm")
            print("  joints [deg]: " + ", ".join(f"{k} {v:.2f}" for k, v in m.joint_angles_deg.items()))
        for f in res.flags:
            print(f"  flag: {f}")
        if sens is not None:
            print(_format_sensitivities(sens))
    if not res.success:
        print(f"orthograsp: solver failure: {res.status}: {res.reason}", file=sys.stderr)
        return 1
    return 0


def _format_sensitivities(sens) -> str:
    if not sens.valid:
        return f"  sensitivities: not given: {sens.reason}"
    rows = ["F_hold_N", "torque_ratio", "cylinder_length_mm"]
    lines = ["  sensitivities (per unit of the parameter)   " + "  ".join(f"{r:>18}" for r in rows) + "   margin"]
    for p in sens.parameters:
        vals = "  ".join(f"{sens.get(r, p):>18.6g}" for r in rows)
        lines.append(f"    {p:<40} {vals}   {sens.margin[p]:.3g} ({sens.margin_event[p]})")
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


def _cmd_optimize(args) -> int:
    from .concepts import load_concept
    from .optimize import OptimizationError, optimize, parse_constraint, parse_vary

    try:
        variables = [parse_vary(v) for v in args.vary]
        constraints = [parse_constraint(c) for c in args.constraint or []]
        concept = load_concept(args.concept, parse_sets(args.set))
        sense, metric = ("max", args.maximize) if args.maximize else ("min", args.minimize)

        def show(row):
            print(f"  start {row['start']} #{row['evaluation']:>3}: {metric} = {row['objective']:.8g}  "
                  + ", ".join(f"{v.name}={row[v.name]:.6g}" for v in variables) + f"  ({row['solve']})"
                  + ("" if row["ok"] else f"  FAILED: {row['reason']}"), flush=True)
        result = optimize(concept, metric, sense, variables, constraints, starts=args.starts, out=Path(args.out),
                          algorithm=args.algorithm, max_evaluations=args.max_evaluations, progress=show)
    except OptimizationError as exc:
        raise CliError(str(exc)) from None
    print(f"optimum: {metric} = {result['objective']['value']:.8g} at "
          + ", ".join(f"{k} = {v:.6g}" for k, v in result["parameters"].items())
          + f" ({result['evaluations']} evaluations, {result['time_s']:.1f} s)")
    for c in result["constraints"]:
        print(f"  {c['constraint']}: {c['value']:.6g} ({'active' if c['active'] else 'inactive'})")
    print(f"  {result['equilibrium']['cold_check']}")
    print(f"written: {args.out}/optimum.json, history.csv, optimum.png")
    return 0


def _cmd_map(args) -> int:
    from .concepts import load_concept
    from .maps import MapError, parse_grid, run_map

    try:
        grids = [parse_grid(g) for g in args.grid]
        concept = load_concept(args.concept, parse_sets(args.set))
        if args.jobs < 1:
            raise CliError("--jobs must be >= 1")
        res = run_map(concept, grids, Path(args.out), jobs=args.jobs)
    except MapError as exc:
        raise CliError(str(exc)) from None
    print(f"{res['points']} points ({res['failed']} without a grasp) in {res['time_s']:.1f} s")
    print(f"written: {res['png']}, {res['csv']}")
    return 0


def _cmd_show(args) -> int:
    from .concepts import build, load_concept
    from .figures import save_configuration

    concept = load_concept(args.concept, parse_sets(args.set))
    built = build(concept, args.model)
    save_configuration(built, built.q0, args.out, title=f"{concept.name}: start ({args.model} model)")
    print(f"written: {args.out}")
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return {"study": _cmd_study, "solve": _cmd_solve, "show": _cmd_show, "optimize": _cmd_optimize,
                "map": _cmd_map}[args.command](args)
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
    from .solve import SolverUnavailable

    if isinstance(exc, GeometryError):
        return ""
    if isinstance(exc, ConceptError):
        return "concept error: "
    if isinstance(exc, SolverUnavailable):
        return "solver unavailable: "
    if isinstance(exc, CliError):
        return ""
    if isinstance(exc, OSError):
        return "I/O error: "
    return f"{type(exc).__name__}: "


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
