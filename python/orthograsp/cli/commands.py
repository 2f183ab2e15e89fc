"""The `orthograsp` command line: study, solve, show, sweep, concepts, compare, optimize, map.

Errors (bad file, unknown parameter, impossible geometry, solver failure) end with exit
status 1 (2 for usage errors) and a one-line message on stderr; `--debug` shows the
traceback.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import warnings

from .arguments import CliError, add_override_arguments, check_out, concept_overrides, parse_sets, whole
from .run_extras import (add_measured, add_uncertain, print_measured, print_uncertainty, read_measured,
                         uncertainty_spec)
from .shipped import shipped_concept_heads
from ..analyses.worker_pools import POOLS
from ..views.backend import use_agg

__all__ = ["main", "parse_sets"]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="orthograsp", description="Grasp equilibria of hand orthosis concepts.")
    p.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("study", help="run a concept's [study] (its grid x its series; default: the paper's 3x3 study "
                                     "of the exemplary concept)")
    s.add_argument("--out", default="results/study", help="output directory (default results/study)")
    s.add_argument("--models", default="static,dynamic",
                   help="comma-separated model kinds or series (static, dynamic, dynamic_stiff)")
    s.add_argument("--jobs", type=whole(1, "MAX_JOBS"), default=1, help="cases solved in parallel threads")
    _add_multistart_mode(s)
    s.add_argument("--concept", default="exemplary", help="concept file or shipped name (default exemplary)")
    add_override_arguments(s, "fix a parameter of the concept for every case (repeatable; the grid and the series "
                              "set theirs on top)")
    s.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_measured(s)

    v = sub.add_parser("solve", help="solve one case of a concept")
    v.add_argument("concept", help="concept file path or shipped concept name (e.g. exemplary)")
    v.add_argument("--model", choices=("static", "dynamic"), default="static")
    add_override_arguments(v)
    v.add_argument("--json", action="store_true", help="print one JSON object")
    _add_multistart_mode(v)
    v.add_argument("--out", help="also draw the equilibrium into this PNG file")
    v.add_argument("--sensitivities", action="store_true",
                   help="static model: add d(metric)/d(parameter) for every parameter (implicit function theorem "
                        "at the equilibrium; see orthograsp.sensitivities)")
    v.add_argument("--escape", type=whole(1, "MAX_ESCAPE_DIRECTIONS"), metavar="N",
                   help="static model: the escape force in N pull directions round the object (docs/holding.md)")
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
    add_override_arguments(o, "fixed parameter overrides")
    o.add_argument("--restarts", type=whole(1, "MAX_STARTS"), default=None, metavar="N",
                   help="optimiser runs: from the concept's values, then N-1 Latin-hypercube points of the box "
                        "(default 1)")
    o.add_argument("--starts", type=whole(1, "MAX_STARTS"), default=None, dest="restarts_old",
                   help=argparse.SUPPRESS)  # the old name of --restarts, with its bounds
    o.add_argument("--algorithm", choices=("slsqp", "mma", "ccsaq"), default="slsqp")
    o.add_argument("--max-evaluations", type=whole(1, "MAX_EVALUATIONS"), default=60, help="per start (default 60)")
    o.add_argument("--global", type=whole(1, "MAX_CASES"), default=None, dest="global_designs", metavar="N",
                   help="first solve a seeded Latin-hypercube sample of N designs of the box (a sweep), then "
                        "polish the best feasible ones locally; reports the basins found")
    o.add_argument("--seed", type=whole(0, "MAX_SEED"), default=0, help="seed of --global and --restarts (default 0)")
    o.add_argument("--jobs", type=whole(1, "MAX_JOBS"), default=1, help="--global: designs solved in parallel threads")
    o.add_argument("--scheduler", metavar="ADDRESS", help="--global: solve the sample on this Dask scheduler")
    o.add_argument("--out", required=True, help="directory for optimum.json, history.csv, optimum.png")

    m = sub.add_parser("map", help="F_hold, torque ratio, stability margin and contact set over a 2-D design grid")
    m.add_argument("concept")
    m.add_argument("--grid", action="append", required=True, metavar="NAME=LO:HI:N",
                   help="a parameter's grid (exactly two; N values from LO to HI)")
    add_override_arguments(m)
    m.add_argument("--out", default="map", help="output folder: DIR/map.png and DIR/map.csv (default map)")
    m.add_argument("--jobs", type=whole(1, "MAX_JOBS"), default=1, help="grid points solved in parallel threads")

    g = sub.add_parser("sweep", help="solve a concept over a grid or a random sample of its parameters",
                       description="Sweep any named parameters of a concept. Writes DIR/results.csv (row by row; "
                                   "a re-run on DIR continues), DIR/results.parquet and DIR/sweep.json.")
    g.add_argument("concept", help="concept file path or shipped concept name")
    g.add_argument("--model", choices=("static", "dynamic"), default="static")
    g.add_argument("--grid", action="extend", nargs="+", metavar="NAME=START:STOP:COUNT",
                   help="COUNT values from START to STOP inclusive; several names give the cartesian product")
    g.add_argument("--sample", type=whole(1, "MAX_CASES"), metavar="N", help="N cases drawn uniformly in the --range box")
    g.add_argument("--range", action="extend", nargs="+", metavar="NAME=LO:HI", dest="ranges")
    g.add_argument("--seed", type=whole(0, "MAX_SEED"), help="random seed of --sample (required with it)")
    add_override_arguments(g, "fix a parameter (repeatable)")
    g.add_argument("--out", required=True, help="output directory")
    g.add_argument("--jobs", type=whole(1, "MAX_JOBS"), default=1,
                   help="cases solved in parallel, by that many worker processes (or threads: --pool) (default 1)")
    g.add_argument("--pool", choices=POOLS, default=POOLS[0],
                   help="what runs --jobs N: worker processes (default) or threads")
    g.add_argument("--cold", action="store_true",
                   help="solve every grid case on its own (default: each continues from its neighbour along the "
                        "last --grid axis, the same rows within the warm-solve tolerance)")
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the cases on this Dask distributed scheduler (e.g. tcp://127.0.0.1:8786)")
    g.add_argument("--metrics", action="append", default=[], metavar="SET",
                   help="add an optional metric set to every row (repeatable): escape (F_escape_min_N and its "
                        "direction over 36 pulls, static model; docs/holding.md)")
    g.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_measured(g)
    add_uncertain(g)

    sub.add_parser("concepts", help="list the shipped concepts: name, then a one-line description")

    c = sub.add_parser("compare", help="solve several concepts over the same cases and rank them",
                       description="Writes DIR/compare.csv, DIR/compare.png and DIR/COMPARE.md; each concept's "
                                   "sweeps go to DIR/runs/<concept>/<model>/ (a re-run continues them).")
    c.add_argument("concepts", nargs="+", metavar="CONCEPT", help="concept file paths or shipped names (>= 2)")
    c.add_argument("--grid", action="extend", nargs="+", metavar="[CONCEPT:]NAME=START:STOP:COUNT", default=[],
                   help="a grid for every concept (NAME must exist in each), or for one concept with CONCEPT:")
    c.add_argument("--models", default="static,dynamic", help="comma-separated model kinds (default static,dynamic)")
    c.add_argument("--out", required=True, help="output directory")
    c.add_argument("--jobs", type=whole(1, "MAX_JOBS"), default=1, help="cases solved in parallel threads (default 1)")
    c.add_argument("--scheduler", metavar="ADDRESS", help="run the cases on this Dask distributed scheduler")
    c.add_argument("--no-progress", action="store_true", help="no progress bars")
    c.add_argument("--rank-by", default="F_pull_N", metavar="METRIC",
                   help="what ranks concepts that hold equally often: mean F_pull (default) or mean F_escape_min "
                        "(the escape force's weakest pull direction, static model; docs/holding.md)")
    add_measured(c)
    add_uncertain(c)
    c.add_argument("--seed", type=whole(0, "MAX_SEED"), help="random seed of --uncertain (required with it)")

    w = sub.add_parser("show", help="draw a concept's assembled starting configuration")
    w.add_argument("concept")
    w.add_argument("--model", choices=("static", "dynamic"), default="dynamic",
                   help="which start state: dynamic (default) is the placement protocol, nothing touching; "
                        "static is the spring rest posture with the object at [start] (the multistart moves it)")
    add_override_arguments(w)
    w.add_argument("--out", default="concept.png", help="PNG file (default concept.png)")
    from .view_commands import add_commands, add_show_result
    from . import calibrate_command, concept_commands, design_command, escape_command, pullout_command

    add_show_result(w)
    for parser, handler in ((s, _cmd_study), (v, _cmd_solve), (o, _cmd_optimize), (m, _cmd_map), (g, _cmd_sweep),
                            (sub.choices["concepts"], _cmd_concepts), (c, _cmd_compare), (w, _cmd_show)):
        parser.set_defaults(handler=handler)
    add_commands(sub)
    concept_commands.add_commands(sub)
    design_command.add_command(sub)
    calibrate_command.add_commands(sub)
    escape_command.add_command(sub)
    pullout_command.add_command(sub)
    return p


def _cmd_study(args) -> int:
    from ..analyses import paper
    from ..concepts import load_concept
    from ..analyses.study import format_table, run_study

    if args.jobs < 1:
        raise CliError("--jobs must be >= 1")
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    overrides = _multistart_option(args.starts)
    check_out(args.out, directory=True)
    concept = load_concept(args.concept, concept_overrides(args))
    measured = read_measured(args.measured, [concept])
    application = paper.PaperStudy(measured) if paper.applies_to(concept) else None
    use_agg()
    try:
        result = run_study(args.out, concept, models=models, jobs=args.jobs, progress=not args.no_progress,
                           application=application, static_options=overrides, measured=measured)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    print_measured(result["measured"])
    rows = result["rows"]
    print(format_table(rows, result["columns"]))
    print()
    for line in (result["report"] or "").splitlines():
        if line.startswith("- ") and ("reproduced" in line or "comparison" in line):
            print(line)
    print(f"\nwritten: {args.out}/" + f", {args.out}/".join(result["written"]))
    bad = [r for r in rows if r.get("success") != "true"]
    if bad:
        cols = result["columns"]
        names = cols[cols.index("model") + 1:cols.index("status")]
        print(f"{len(bad)} of {len(rows)} cases did not succeed: "
              + ", ".join(f"{r['series']} " + " ".join(f"{n}={_short(r[n])}" for n in names) + f" ({r['status']})"
                          for r in bad), file=sys.stderr)
        return 1
    return 0


def _short(cell: str) -> str:
    """A CSV number shortened for a message (the CSV keeps it exact)."""
    try:
        return f"{float(cell):g}"
    except ValueError:
        return cell


def _add_multistart_mode(parser) -> None:
    parser.add_argument("--starts", default=None, metavar="MODE",
                        help="static multistart mode: fast, or exhaustive (every start; the reference); default: "
                             "the concept's [static.multistart] search, else the kernel's (fast)")


def _multistart_option(mode: "str | None"):
    """--starts: the static solve's override of the multistart mode (engine.options reads it)."""
    if mode is None:
        return None  # the concept's [static.multistart] search, else the kernel's default
    from ..engine.options import multistart_mode

    try:
        multistart_mode(mode)
    except ValueError as exc:
        raise CliError(f"--starts: {exc}") from None
    return {"multistart": mode}


def _cmd_solve(args) -> int:
    from ..concepts import load_concept
    from ..engine import compare_with_static, evaluate, static_reference

    if (args.sensitivities or args.escape) and args.model != "static":
        raise CliError(f"{'--sensitivities' if args.sensitivities else '--escape'} needs --model static")
    if args.out:
        check_out(args.out)
    overrides = _multistart_option(args.starts) if args.model == "static" else None
    concept = load_concept(args.concept, concept_overrides(args), validate=False)  # evaluate checks the kind it solves
    res = evaluate(concept, args.model, static_options=overrides)
    if args.model == "dynamic" and res.success and not args.no_reference:
        flag = compare_with_static(res, static_reference(concept, res))
        if flag is not None:
            res.flags.append(flag)
    if args.out and res.q is not None:
        use_agg()
        from ..engine import STATIC_TIME
        from ..engine.interfaces import interfaces_json
        from ..views.sheets import save_state
        save_state(res.built, res.q, args.out, title=f"{concept.name}, {args.model}: {res.status}",
                   t=res.time if math.isfinite(res.time) else STATIC_TIME, interfaces=interfaces_json(res.interfaces))
    sens = None
    if args.sensitivities and res.success:
        from ..engine import static_options
        from ..analyses.sensitivities import compute_sensitivities
        sens = compute_sensitivities(concept, res.q, fixed_coordinates=static_options(res.built).fixed_coordinates,
                                     built=res.built)
    escape = None
    if args.escape and res.success:
        from ..engine.escape import direction_grid, escape_polar
        escape = escape_polar(res, direction_grid(args.escape), static_overrides=overrides)
    if args.json:
        out = res.to_json()
        if sens is not None:
            out["sensitivities"] = sens.to_json()
        if escape is not None:
            out["escape"] = escape.to_json()
        from ..io.json_values import json_text

        print(json_text(out))
    else:
        print(_summary(res))
        if sens is not None:
            print(_format_sensitivities(sens))
        if escape is not None:
            weakest = (f"min {escape.F_escape_min_N:.4g} N at {escape.F_escape_min_direction_deg:g} deg"
                       if escape.F_escape_min_N is not None else f"min withheld: {escape.withheld_because}")
            print(f"escape force: {weakest} ({len(escape.directions)} directions)")
    if not res.success:
        print(f"orthograsp: solver failure: {res.status}: {res.reason}", file=sys.stderr)
        return 1
    return 0


def _format_sensitivities(sens) -> str:
    from ..engine.number_text import number_text

    if not sens.valid:
        return f"  sensitivities: not given: {sens.reason}"
    rows = [r for r in ("F_hold_N", "torque_ratio", "stroke_mm") if r in sens.metrics]
    lines = ["  sensitivities (per unit of the parameter)   " + "  ".join(f"{r:>18}" for r in rows) + "   margin"]
    for p in sens.parameters:
        vals = "  ".join(f"{number_text(sens.get(r, p), '{:.6g}'):>18}" for r in rows)
        lines.append(f"    {p:<40} {vals}   {number_text(sens.margin[p], '{:.3g}')} ({sens.margin_event[p]})")
        if p in sens.side_reason:  # one-sided or withheld: which, and why
            lines.append(f"      {sens.side_reason[p]}")
    return "\n".join(lines)


def _summary(res) -> str:
    from ..engine.number_text import number_text

    m = res.metrics
    lines = [f"{res.model}: {res.status} ({res.reason}) in {res.solve_time_s:.3f} s"]
    if m is not None:
        parts = [f"F_hold = {m.F_hold_N:.3f} N"] + [f"{g} {v:.3f} N" for g, v in m.F_hold_groups_N.items()]
        for label, value, unit, why in (("F_pull", m.F_pull_N, " N", ""),
                                        ("torque ratio", m.torque_ratio, "", m.torque_ratio_undefined),
                                        ("stroke", m.stroke_mm, " mm", ""), ("actuator", m.actuator_force_N, " N", ""),
                                        ("actuator", m.actuator_torque_Nm, " N*m", "")):
            if value is not None:  # None: the concept declares no such role
                parts.append(f"{label} = {number_text(value, '{:.4g}' + unit, why)}")
        lines.append("  " + ", ".join(parts))
        for c in m.contacts:
            if c["normal_force_N"] > 0:
                lines.append(f"  {c['element']:>5}: F_N = {c['normal_force_N']:.3f} N, F_T = "
                             f"{c['tangential_force_N']:.3f} N, at ({c['point_mm'][0]:.2f}, {c['point_mm'][1]:.2f}) mm,"
                             f" indentation {c['indentation_mm']:.4f} mm")
        lines.append("  joints [deg]: " + ", ".join(f"{k} {v:.2f}" for k, v in m.joint_angles_deg.items()))
        for name, f in (res.interfaces or {}).items():
            lines.append(f"  fixation {name}: normal {f.normal_N:.3f} N (into the skin), shear {f.shear_N:.3f} N")
    lines += [f"  flag: {f}" for f in res.flags]
    return "\n".join(lines)


def _cmd_optimize(args) -> int:
    from ..concepts import load_concept
    from ..analyses.optimize import OptimizationError, optimize, parse_constraint, parse_vary
    from ..engine.number_text import number_text

    restarts = args.restarts
    if args.restarts_old is not None:
        warnings.warn("optimize --starts N is now --restarts N; the old name will be removed", FutureWarning,
                      stacklevel=1)
        if restarts is not None and restarts != args.restarts_old:
            raise CliError(f"optimize: --restarts {restarts} and its old name --starts {args.restarts_old} disagree")
        restarts = args.restarts_old
    check_out(args.out, directory=True)
    try:
        variables = [parse_vary(v) for v in args.vary]
        constraints = [parse_constraint(c) for c in args.constraint or []]
        concept = load_concept(args.concept, concept_overrides(args))
        sense, metric = ("max", args.maximize) if args.maximize else ("min", args.minimize)

        def show(row):
            print(f"  start {row['start']} #{row['evaluation']:>3}: {metric} = "
                  f"{number_text(row['objective'], '{:.8g}', 'no value at this design')}  "
                  + ", ".join(f"{v.name}={row[v.name]:.6g}" for v in variables) + f"  ({row['solve']})"
                  + ("" if row["ok"] else f"  FAILED: {row['reason']}"), flush=True)
        result = optimize(concept, metric, sense, variables, constraints, starts=1 if restarts is None else restarts, out=args.out,
                          algorithm=args.algorithm, max_evaluations=args.max_evaluations, seed=args.seed,
                          global_designs=args.global_designs or 0, jobs=args.jobs, scheduler=args.scheduler,
                          progress=show)
    except OptimizationError as exc:
        raise CliError(str(exc)) from None
    except ValueError as exc:  # a --scheduler that does not answer
        raise CliError(str(exc)) from None
    g = result.get("global")
    if g:
        print(f"global: {g['designs']} designs sampled in {g['sample_time_s']:.1f} s, {g['holding']} hold, "
              f"{g['feasible']} feasible; {g['polished']} polished")
    for s in result["starts"]:
        print(f"  start {s['start']} ({s['from']}): stopped: {s['stop']} after {s['evaluations']} evaluations "
              f"({s['stop_detail']})")
    print(f"optimum: {metric} = {number_text(result['objective']['value'], '{:.8g}')} at "
          + ", ".join(f"{k} = {v:.6g}" for k, v in result["parameters"].items())
          + f" ({result['evaluations']} evaluations, {result['time_s']:.1f} s; {result['basins']['count']} distinct "
          + f"end point(s), {result['basins']['converged']} of them converged optima)")
    for c in result["constraints"]:
        print(f"  {c['constraint']}: {number_text(c['value'], '{:.6g}')} ({'active' if c['active'] else 'inactive'})")
    print(f"  {result['equilibrium']['cold_check']}")
    print(f"written: {args.out}/optimum.json, history.csv, optimum.png")
    return 0


def _cmd_map(args) -> int:
    from ..concepts import load_concept
    from ..analyses.maps import MapError, parse_grid, run_map

    stem_form = os.path.splitext(args.out)[1].lower() in (".png", ".csv")  # the older form: see map_paths
    check_out((os.path.dirname(args.out) or ".") if stem_form else args.out, directory=True)
    try:
        grids = [parse_grid(g) for g in args.grid]
        concept = load_concept(args.concept, concept_overrides(args))
        if args.jobs < 1:
            raise CliError("--jobs must be >= 1")
        res = run_map(concept, grids, args.out, jobs=args.jobs)
    except MapError as exc:
        raise CliError(str(exc)) from None
    counts: dict = {}
    for r in res["rows"]:
        if r["status"] != "converged":
            counts[r["status"]] = counts.get(r["status"], 0) + 1
    print(f"{res['points']} points ({res['failed']} without a grasp"
          + (": " + ", ".join(f"{n} {st}" for st, n in counts.items()) if counts else "")
          + f") in {res['time_s']:.1f} s")
    print(f"written: {res['png']}, {res['csv']}")
    if res["failed"] == res["points"]:  # as `solve` does for one case that holds nothing
        print("orthograsp: no point of the map holds the object", file=sys.stderr)
        return 1
    return 0


def _cmd_sweep(args) -> int:
    from ..analyses.sweep import parse_grid, parse_range, run_sweep

    if args.grid and (args.sample is not None or args.ranges):
        raise CliError("sweep: give either --grid or --sample/--range/--seed, not both")
    if not args.grid and args.sample is None:
        raise CliError("sweep: give --grid NAME=START:STOP:COUNT ... or --sample N --range NAME=LO:HI ... --seed S")
    if args.sample is not None and args.seed is None:
        raise CliError("sweep: --sample needs --seed S (the same seed gives the same cases)")
    if args.ranges and args.sample is None:
        raise CliError("sweep: --range goes with --sample N")
    check_out(args.out, directory=True)
    uncertainty = uncertainty_spec(args, args.model)
    measured = None
    if args.measured or uncertainty:
        from ..concepts import load_concept

        base = load_concept(args.concept, concept_overrides(args))
        measured = read_measured(args.measured, [base])
    if uncertainty:
        from ..analyses.uncertainty import check_inputs
        from ..analyses.uncertain_inputs import UncertaintyError

        try:
            check_inputs([base], uncertainty["dists"], uncertainty["requirements"],
                         [a.split("=")[0].strip() for a in (args.grid or [])] + [a.split("=")[0].strip()
                                                                               for a in (args.ranges or [])])
        except UncertaintyError as exc:
            raise CliError(str(exc)) from None
    try:
        grid = parse_grid(args.grid) if args.grid else None
        ranges = parse_range(args.ranges or []) if args.sample is not None else None
        run = run_sweep(args.concept, args.model, grid=grid, sample=args.sample, ranges=ranges, seed=args.seed,
                        sets=concept_overrides(args), out=args.out, jobs=args.jobs, scheduler=args.scheduler,
                        progress=not args.no_progress, cold=args.cold, pool=args.pool, metrics=args.metrics)
    except ValueError as exc:
        if type(exc) is not ValueError:
            raise
        raise CliError(str(exc)) from None
    counts = sorted(run.counts.items(), key=lambda kv: (-kv[1], kv[0]))  # the most frequent first
    print(f"{run.plan.describe()}: " + ", ".join(f"{n} {s}" for s, n in counts))
    if measured is not None or uncertainty:  # these read the rows back: the run holds none in memory
        import pandas as pd

        df = pd.read_parquet(run.directory / "results.parquet")
    extra = ""
    if measured is not None:
        from pathlib import Path

        from ..analyses.measured_beside import beside_run, cases_from_rows

        use_agg()
        beside = beside_run(Path(args.out), measured, cases_from_rows(base, df.to_dict("records")),
                            f"{base.name}: measured vs modelled ({args.model})")
        print_measured(beside)
        extra = ", " + ", ".join(beside["written"])
    if uncertainty:
        from pathlib import Path

        from ..analyses.uncertainty import run_uncertainty

        use_agg()
        names = [n for n in df.columns if n in base.parameters]
        cases = [{n: float(r[n]) for n in names} for r in df.to_dict("records")]
        un = run_uncertainty(Path(args.out), [base], {base.name: cases}, jobs=args.jobs, scheduler=args.scheduler,
                             **uncertainty)
        print_uncertainty(un)
        extra += ", uncertainty.json, uncertainty.csv, uncertainty_samples.csv, uncertainty.png"
    print(f"written: {args.out}/results.csv, results.parquet, sweep.json{extra}")
    return _sweep_exit(run.counts)


def _sweep_exit(counts) -> int:
    """1 when no case of the sweep was answered (every one failed or was rejected): its files
    record why, row by row, but the run told the designer nothing about the design."""
    from ..engine.status import ANSWERED

    total = sum(counts.values())
    if total and not any(s in ANSWERED for s in counts):
        print(f"sweep: none of the {total} cases was answered ("
              + ", ".join(f"{n} {s}" for s, n in sorted(counts.items())) + "); results.csv's reason column says why",
              file=sys.stderr)
        return 1
    return 0


def _cmd_concepts(args) -> int:
    for name, head in shipped_concept_heads():
        print(f"{name}  {' '.join(str(head.get('description', '')).split())}")
    return 0


def _cmd_compare(args) -> int:
    from ..analyses.compare import compare, parse_compare_grid, rank

    models = [m.strip() for m in args.models.split(",") if m.strip()]
    if args.jobs < 1:
        raise CliError("--jobs must be >= 1")
    check_out(args.out, directory=True)
    uncertainty = uncertainty_spec(args)
    measured = None
    if args.measured:
        from ..concepts import load_concept

        concepts = [load_concept(c) for c in args.concepts]
        measured = read_measured(args.measured, concepts)
        args.concepts = concepts
    try:
        grids = parse_compare_grid(args.grid)
        table = compare(args.concepts, grids=grids, models=models, out=args.out, jobs=args.jobs,
                        scheduler=args.scheduler, progress=not args.no_progress, measured=measured,
                        uncertainty=uncertainty, rank_by=args.rank_by)
    except ValueError as exc:
        if type(exc) is not ValueError:
            raise
        raise CliError(str(exc)) from None
    ranking = rank(table)
    for i, s in enumerate(ranking, 1):
        sub = table[table["concept"] == s["concept"]]
        failed = sub[~sub["success"]]["status"].value_counts()  # the statuses of the cases that do not hold
        means = ", ".join(f"mean {label} {s[key]:.2f} N" for label, key in (("F_hold", "F_hold_mean_N"),
                                                                           ("F_pull", "F_pull_mean_N"))
                          if math.isfinite(s[key]))  # a metric no held case gives is left out, never 'nan'
        print(f"{i}. {s['concept']}: {s['held']}/{s['cases']} cases hold"
              + (" (" + ", ".join(f"{n} {st}" for st, n in failed.items()) + ")" if len(failed) else "")
              + (f", {means}" if means else ""))
    print_measured(table.attrs.get("measured"))
    print_uncertainty(table.attrs.get("uncertainty"))
    print(f"written: {args.out}/compare.csv, compare.png, COMPARE.md"
          + (", measured_residuals.csv, measured.png" if measured is not None else "")
          + (", uncertainty.json, uncertainty.csv, uncertainty_samples.csv, uncertainty.png" if uncertainty else ""))
    empty = [s["concept"] for s in ranking if not s["held"]]
    if empty:  # as `solve` does for one case that holds nothing
        print(f"orthograsp: no case holds the object for {', '.join(empty)}", file=sys.stderr)
        return 1
    return 0


def _cmd_show(args) -> int:
    from ..concepts import build, load_concept
    from ..views.figures import save_configuration

    check_out(args.out)
    if args.result:
        from .view_commands import show_result

        use_agg()
        return show_result(args)
    concept = load_concept(args.concept, concept_overrides(args))
    built = build(concept, args.model)
    use_agg()
    save_configuration(built, built.q0, args.out, title=f"{concept.name}: start ({args.model} model)")
    print(f"written: {args.out}")
    return 0


def main(argv: "list[str] | None" = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return args.handler(args)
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
    from ..concepts import ConceptError, GeometryError
    from ..io.run_store import RunStoreError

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
