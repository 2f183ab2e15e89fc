"""Gradient-based design optimisation of a concept's static grasp (NLopt SLSQP or MMA fed
with the sensitivities of orthograsp.sensitivities), with an optional global phase.

The varied parameters are scaled to [0, 1] over their box; each start runs the optimiser
from one point of the box (the first from the concept's own values, clipped, the others
from a Latin hypercube; with `global_designs`, from the best feasible designs of a
space-filling sample solved as a sweep: analyses/optimize_global.py). Consecutive iterates
are solved warm (the kernel's solve_warm from the previous equilibrium; the full multistart
when the grasp changes character) and differentiated from the same resolve
(analyses/optimize_point.py). A start stops on a stated criterion (first-order optimality,
step and objective change, the budget: analyses/optimize_stopping.py) and says which. An
iterate whose grasp fails (or whose geometry cannot close) gets a value worse than the
last good iterate's, growing with the distance from it, so that the optimiser backs off;
after MAX_FAILED_ITERATES failures in a row the start ends with its best feasible iterate.
The optimum is finally re-solved cold (full multistart) and its metrics and sensitivities
written; if the cold solve selects another equilibrium, optimum.json says so.
"""
from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np

from ..engine import STATIC_TIME
from ..engine.columns import current_column
from ..engine.interfaces import interface_column_names
from ..io.csv_cells import write_csv
from .cluster import check_scheduler_address
from .optimize_point import Evaluator, Point, interface_values, warm_static_solve
from .optimize_problem import (Constraint, OptimizationError, Variable, constraint_tolerance, feasible,
                               parse_constraint, parse_vary)
from .optimize_stopping import CONVERGED, StopReason, StopRule, kkt_residual

__all__ = ["Variable", "Constraint", "parse_vary", "parse_constraint", "optimize", "OptimizationError", "warm_static_solve",
           "interface_values", "StopReason"]

AT_BOUND = 1e-6  # a parameter within this fraction of its range from a bound is reported "at" it
MAX_FAILED_ITERATES = 5  # consecutive failed iterates (stepped back from) before a start ends
ALGORITHMS = {"slsqp": "LD_SLSQP", "mma": "LD_MMA", "ccsaq": "LD_CCSAQ"}
POLISHED = 8  # global phase: at most this many designs of the sample's front polished by the local optimiser
SAME_OPTIMUM = 1e-3  # two optima this close (max norm, box fractions) are one basin's
NLOPT_XTOL, NLOPT_FTOL = 1e-6, 1e-6  # NLopt's xtol_abs, ftol_rel: these fractions of xtol, ftol
NLOPT_STOPS = {3: StopReason.FTOL, 4: StopReason.XTOL, 5: StopReason.MAX_EVALUATIONS}


def _latin_hypercube(n: int, dim: int, rng: np.random.Generator) -> np.ndarray:
    cells = np.array([rng.permutation(n) for _ in range(dim)]).T
    return (cells + rng.random((n, dim))) / n


def optimize(concept, objective: str, sense: str, variables: Sequence[Variable],
             constraints: Sequence[Constraint] = (), *, starts: int = 1, out: Optional[Path] = None,
             algorithm: str = "slsqp", max_evaluations: int = 60, xtol: float = 1e-3, ftol: float = 1e-5,
             kkt_tolerance: float = 1e-5, seed: int = 0, global_designs: int = 0, jobs: int = 1,
             scheduler: Optional[str] = None, progress=None) -> Dict[str, Any]:
    """Maximise (sense='max') or minimise ('min') the metric `objective` over the box of
    `variables`, subject to `constraints`. Each start stops at a first-order optimum
    (KKT residual <= kkt_tolerance x max(1, |objective|), see optimize_stopping), when the
    last points stay within xtol of the box of the best one without improving it by more
    than ftol (relative), or at max_evaluations. global_designs N > 0: first a seeded Latin-hypercube sample of N
    designs solved as a sweep (`jobs` threads or the Dask `scheduler`), then the local
    optimiser from the best of its Pareto front of (objective, constraint violation)
    (at most POLISHED, apart: optimize_global), besides the `starts`.
    Returns the optimum.json content; with `out`, writes optimum.json, history.csv and
    optimum.png there."""
    import nlopt

    from ..concepts import limits

    if sense not in ("max", "min"):
        raise OptimizationError(f"sense must be 'max' or 'min', got {sense!r}")
    if algorithm not in ALGORITHMS:
        raise OptimizationError(f"unknown algorithm {algorithm!r} ({', '.join(ALGORITHMS)})")
    if not variables:
        raise OptimizationError("give at least one --vary NAME=LO:HI")
    try:
        starts = limits.whole_number(starts, "starts (--restarts)", 1, limits.MAX_STARTS)
        limits.whole_number(max_evaluations, "max_evaluations (--max-evaluations)", 1, limits.MAX_EVALUATIONS)
        limits.whole_number(global_designs, "global_designs (--global)", 0, limits.MAX_CASES)
        limits.whole_number(jobs, "jobs (--jobs)", 1, limits.MAX_JOBS)
        limits.whole_number(seed, "seed (--seed)", 0, limits.MAX_SEED)
    except ValueError as exc:
        raise OptimizationError(str(exc)) from None
    if scheduler is not None:
        try:
            check_scheduler_address(scheduler)  # before anything is solved
        except ValueError as exc:
            raise OptimizationError(str(exc)) from None
    if not (kkt_tolerance >= 0 and xtol >= 0 and ftol >= 0):
        raise OptimizationError("kkt_tolerance, xtol and ftol must be >= 0")
    names = [v.name for v in variables]
    if len(set(names)) != len(names):
        raise OptimizationError("a parameter is varied twice")
    for v in variables:
        if v.name not in concept.parameters:
            raise OptimizationError(f"unknown parameter '{v.name}' (known: {', '.join(concept.parameters)})")
    objective = current_column(objective)
    constraints = [Constraint(current_column(c.metric), c.sense, c.value) for c in constraints]
    needed = [objective] + [c.metric for c in constraints]
    from .sensitivities import metric_names

    rc = concept.resolve("static")
    known = metric_names(rc) + interface_column_names(rc)  # the fixations' forces too (interface_values)
    unknown = [m for m in needed if m not in known]
    if unknown:
        raise OptimizationError(f"unknown metric(s) {', '.join(unknown)} (known: {', '.join(known)})")
    ev = Evaluator(concept, variables, needed)
    dim = len(variables)
    sign = -1.0 if sense == "max" else 1.0  # NLopt minimises sign * objective
    t_start = time.perf_counter()
    rng = np.random.default_rng(seed)
    base = concept.effective_parameters("static")
    x_first = np.array([min(max((base[v.name] - v.lower) / (v.upper - v.lower), 0.0), 1.0) for v in variables])
    xs = [("concept", x_first)] + [("restart", x) for x in (_latin_hypercube(starts - 1, dim, rng) if starts > 1 else [])]
    sample = None
    if global_designs:
        from .optimize_global import global_sample

        sample = global_sample(concept, variables, constraints, objective, sign, global_designs, seed, POLISHED,
                               jobs=jobs, scheduler=scheduler)
        xs += [("global", x) for x in sample.starts]
    history: List[Dict[str, Any]] = []
    finals = []
    for k, (origin, x0) in enumerate(xs):
        ev.previous = None  # each start solves cold first
        finals.append(_local_run(nlopt, ev, k, origin, x0, objective, sign, constraints, algorithm, max_evaluations,
                                 xtol, ftol, kkt_tolerance, history, progress))
    feasible_starts = [s for s in finals if s["_x"] is not None]
    if not feasible_starts:
        raise OptimizationError("no start reached a feasible grasp: "
                                + "; ".join(f"start {s['start']}: {s['stop']} ({s['stop_detail']})" for s in finals)
                                + _constraints_reached(history, constraints))
    win = min(feasible_starts, key=lambda s: sign * s["objective"])
    wall = time.perf_counter() - t_start
    result = _optimum_record(concept, ev, win, objective, sense, variables, constraints, finals, wall, algorithm)
    result["basins"] = _basins(feasible_starts, sign)
    if sample is not None:
        result["global"] = {"designs": sample.designs, "holding": sample.solved, "feasible": sample.feasible,
                            "polished": len(sample.starts), "best_sampled": sample.best,
                            "sample_time_s": sample.time_s, "seed": seed, "sampler": "Latin hypercube (scipy.stats.qmc)"}
    if out is not None:
        _write_outputs(Path(out), concept, result, history, objective, win, ev)
    return result


def _basins(starts: Sequence[Mapping[str, Any]], sign: float) -> Dict[str, Any]:
    """The distinct end points of the starts (apart by more than SAME_OPTIMUM of the box),
    best first; `converged`: whether a start that stopped converged ended there (an end
    point on the evaluation budget is where a start was, not yet an optimum)."""
    optima: List[Dict[str, Any]] = []
    for s in sorted(starts, key=lambda s: sign * s["objective"]):
        same = [o for o in optima if float(np.max(np.abs(s["_x"] - o["_x"]))) <= SAME_OPTIMUM]
        if not same:
            optima.append({"_x": s["_x"], "objective": s["objective"], "parameters": s["best"], "starts": [],
                           "converged": False})
        o = same[0] if same else optima[-1]
        o["starts"].append(s["start"])
        o["converged"] = o["converged"] or s["converged"]
    return {"count": len(optima), "converged": sum(o["converged"] for o in optima),
            "optima": [{k: v for k, v in o.items() if k != "_x"} for o in optima]}


def _local_run(nlopt, ev: Evaluator, k: int, origin: str, x0: np.ndarray, objective: str, sign: float,
               constraints: Sequence[Constraint], algorithm: str, max_evaluations: int, xtol: float, ftol: float,
               kkt_tolerance: float, history: List[Dict[str, Any]], progress) -> Dict[str, Any]:
    """One start of the local optimiser; its record (best point, why it stopped)."""
    dim = len(ev.variables)
    state: Dict[str, Any] = {"best": None, "n": 0, "good": None, "failures": 0, "stop": None}
    rule = StopRule(kkt_tolerance=kkt_tolerance, xtol=xtol, ftol=ftol)

    def record(x, p: Point):
        state["n"] += 1
        row = {"start": k, "evaluation": state["n"], **p.values, "ok": p.ok, "solve": p.solve,
               "objective": p.metrics.get(objective, math.nan)}
        for c in constraints:
            row[c.text()] = p.metrics.get(c.metric, math.nan)
        row["touching"] = p.touching
        row["gradient"] = p.gradient_source
        row["kkt_residual"] = math.nan
        row["solve_time_s"] = p.solve_time_s
        row["evaluation_time_s"] = p.time_s
        row["reason"] = p.reason
        history.append(row)
        if p.ok and feasible(p.metrics, constraints):
            val = p.metrics[objective]
            if state["best"] is None or sign * val < sign * state["best"][1]:
                state["best"] = (np.array(x), val)
            residual = kkt_residual(sign * p.gradient[objective], np.asarray(x),
                                    [c.violation(p.metrics[c.metric]) for c in constraints],
                                    [p.gradient[c.metric] * (-1.0 if c.sense == ">=" else 1.0) for c in constraints],
                                    [c.value for c in constraints])
            row["kkt_residual"] = residual
            stop = rule.check(np.asarray(x), sign * val, residual)
            if stop is not None and state["stop"] is None:
                state["stop"] = stop
        if progress:
            progress(row)

    def step_back(x, grad, good_value):
        """A failed iterate (no grasp, impossible geometry): a value worse than the last
        good iterate's, growing with the distance from it, so that the line search backs off."""
        x_good, _ = state["good"]
        dx = np.asarray(x) - x_good
        scale = abs(good_value) + 1.0
        if grad.size:
            grad[:] = 2.0 * scale * dx
        return good_value + scale * (1.0 + float(dx @ dx))

    def proposed(x):
        """Stop at a point NLopt should not propose (non-finite: its model broke down)."""
        if not np.all(np.isfinite(x)):
            if state["stop"] is None:
                state["stop"] = StopReason.ERROR
                rule.detail = "NLopt proposed a non-finite point (its quadratic model broke down)"
            raise nlopt.ForcedStop(rule.detail)

    def f(x, grad):
        if state["stop"] is not None:  # the previous point met the stopping rule
            raise nlopt.ForcedStop(state["stop"])
        proposed(x)
        key = tuple(float(a) for a in x)
        p = ev(x)
        if key != state.get("last_key"):  # NLopt asks again for the point it has: not a new evaluation
            record(x, p)
        state["last_key"] = key
        if not p.ok:
            state["failures"] += 1
            if state["good"] is None or state["failures"] > MAX_FAILED_ITERATES:
                state["stop"] = StopReason.GRASP_FAILS
                rule.detail = (f"the grasp fails at the first point ({p.reason})" if state["good"] is None else
                               f"the grasp failed at {state['failures']} iterates in a row (last: {p.reason})")
                raise nlopt.ForcedStop(p.reason)
            return step_back(x, grad, sign * state["good"][1].metrics[objective])
        state["good"], state["failures"] = (np.array(x), p), 0
        if grad.size:
            grad[:] = sign * p.gradient[objective]
        return sign * p.metrics[objective]

    opt = nlopt.opt(getattr(nlopt, ALGORITHMS[algorithm]), dim)
    opt.set_lower_bounds(np.zeros(dim))
    opt.set_upper_bounds(np.ones(dim))
    opt.set_min_objective(f)
    for c in constraints:
        def g(x, grad, c=c):
            proposed(x)
            p = ev(x)
            if not p.ok:
                if state["good"] is None:
                    raise nlopt.ForcedStop(p.reason)
                return step_back(x, grad, max(c.violation(state["good"][1].metrics[c.metric]), 0.0))
            if grad.size:
                grad[:] = p.gradient[c.metric] * (-1.0 if c.sense == ">=" else 1.0)
            return c.violation(p.metrics[c.metric])
        opt.add_inequality_constraint(g, constraint_tolerance(c))
    opt.set_xtol_abs(NLOPT_XTOL * xtol)  # NLopt's own tests, far tighter: a standstill
    opt.set_ftol_rel(NLOPT_FTOL * ftol)
    opt.set_maxeval(max_evaluations)
    try:
        x_end = opt.optimize(np.asarray(x0, dtype=float))
        code = opt.last_optimize_result()
        if state["stop"] is None:
            state["stop"] = NLOPT_STOPS.get(code, StopReason.STEP if code == 1 else StopReason.ERROR)
            rule.detail = {StopReason.FTOL: f"NLopt: objective change below {NLOPT_FTOL * ftol:g} (relative)",
                           StopReason.XTOL: f"NLopt: step below {NLOPT_XTOL * xtol:g} of the box",
                           StopReason.MAX_EVALUATIONS: f"the budget of {max_evaluations} objective calls (repeats "
                                                       "included) is spent"}.get(
                state["stop"], f"NLopt result {code}")
        p_end = ev(x_end)
        if p_end.ok and feasible(p_end.metrics, constraints) and (
                state["best"] is None or sign * p_end.metrics[objective] <= sign * state["best"][1]):
            state["best"] = (np.array(x_end), p_end.metrics[objective])  # NLopt's own answer, when no worse
    except nlopt.ForcedStop:
        pass  # our stopping rule, or a failing grasp: state["stop"] says which
    except (RuntimeError, ValueError) as exc:  # NLopt's roundoff-limited / invalid-argument stops
        if state["stop"] is None:
            roundoff = type(exc).__name__ == "RoundoffLimited"
            state["stop"] = StopReason.NO_PROGRESS if roundoff else StopReason.ERROR
            rule.detail = ("NLopt could make no further progress (roundoff-limited)" if roundoff
                           else f"{type(exc).__name__}: {exc}")
    best = state["best"]
    return {"start": k, "from": origin, "x0": ev.values(x0), "stop": str(state["stop"]), "stop_detail": rule.detail,
            "converged": state["stop"] in CONVERGED, "evaluations": state["n"],
            "best": ev.values(best[0]) if best is not None else None,
            "objective": best[1] if best is not None else None, "_x": best[0] if best is not None else None}


def _constraints_reached(history: Sequence[Mapping[str, Any]], constraints: Sequence[Constraint]) -> str:
    """The best value each constraint's metric reached over the grasps evaluated, when none met it."""
    notes = []
    for c in constraints:
        values = [r[c.text()] for r in history if r["ok"] and math.isfinite(r[c.text()])]
        if not values:
            continue
        best = max(values) if c.sense == ">=" else min(values)
        if c.violation(best) > constraint_tolerance(c):
            notes.append(f"{c.text()} was never met: the {'largest' if c.sense == '>=' else 'smallest'} "
                         f"{c.metric} over {len(values)} grasp(s) evaluated is {best:.6g}")
    return (". " + "; ".join(notes) + " (the constraint may be infeasible in the --vary box)") if notes else ""


def _optimum_record(concept, ev, win, objective, sense, variables, constraints, finals, wall, algorithm):
    from ..concepts import build
    from ..engine import evaluate, grasp_at, static_options
    from ..engine.metrics import grasp_metrics
    from .sensitivities import compute_sensitivities

    best_point = ev(win["_x"])
    values = best_point.values
    c_opt = concept.with_overrides(values)
    cold = evaluate(c_opt, "static")
    same = cold.success and float(np.max(np.abs(np.asarray(cold.q) - best_point.q))) <= 1e-6
    case = cold if same else None
    q = best_point.q
    built = build(c_opt, "static")
    sens_all = compute_sensitivities(c_opt, q, fixed_coordinates=static_options(built).fixed_coordinates, built=built)
    grasp = grasp_at(built.model, q, STATIC_TIME)
    gm = grasp_metrics(built.rc, built.model, q, grasp, STATIC_TIME)
    # the study's metric columns (CaseResult.row()) at the optimum's equilibrium, then the rest
    metrics = {k: v for k, v in best_point.metrics.items() if not k.startswith(("F_N_", "angle_"))}
    metrics["touching"] = "+".join(gm.touching)
    for effort in ("actuator_force_N", "actuator_torque_Nm"):  # a motion's needs the multipliers: not here
        if getattr(gm, effort) is not None:
            metrics[effort] = getattr(gm, effort)
    metrics.update({k: v for k, v in best_point.metrics.items() if k not in metrics})
    note = ("the cold multistart at the optimum selects the same equilibrium" if same else
            ("the cold multistart at the optimum selects another equilibrium (F_hold "
             f"{cold.metrics.F_hold_N:.6g} N, touching {'+'.join(cold.metrics.touching)}): the optimum "
             "holds on the branch followed by the warm solves" if cold.success else
             f"the cold multistart at the optimum fails ({cold.status}): the optimum is on the warm branch"))
    return {
        "concept": concept.name,
        "objective": {"metric": objective, "sense": "maximize" if sense == "max" else "minimize",
                      "value": best_point.metrics[objective]},
        "parameters": values,
        "box": {v.name: [v.lower, v.upper] for v in variables},
        "at_bound": {v.name: ("lower" if abs(values[v.name] - v.lower) <= AT_BOUND * (v.upper - v.lower) else
                              "upper" if abs(values[v.name] - v.upper) <= AT_BOUND * (v.upper - v.lower) else "")
                     for v in variables},
        "constraints": [{"constraint": c.text(), "value": best_point.metrics[c.metric],
                         "satisfied": c.violation(best_point.metrics[c.metric]) <= constraint_tolerance(c),
                         "active": abs(c.violation(best_point.metrics[c.metric])) <= 1e-6 * max(1.0, abs(c.value))}
                        for c in constraints],
        "metrics": metrics,
        "equilibrium": {"solve": best_point.solve, "cold_check": note, "stability": case.stability if case else None},
        "sensitivities": sens_all.to_json(),
        "algorithm": f"NLopt {ALGORITHMS[algorithm]}",
        "starts": [{k: v for k, v in s.items() if k != "_x"} for s in finals],
        "evaluations": sum(s["evaluations"] for s in finals),
        "solves": dict(ev.counts),
        "time_s": wall,
    }


def _write_outputs(out: Path, concept, result, history, objective, win, ev):
    from ..io.json_values import json_default

    out.mkdir(parents=True, exist_ok=True)
    (out / "optimum.json").write_text(json.dumps(result, indent=1, default=json_default, allow_nan=False,
                                                 sort_keys=False) + "\n")
    write_csv(out / "history.csv", list(dict.fromkeys(k for row in history for k in row)), history)
    from ..views.optimize_figure import optimum_figure

    optimum_figure(out / "optimum.png", concept, result, history, objective, ev(win["_x"]).q)
