"""The engine: one concept case -> one CaseResult that carries everything computed.

:func:`evaluate` resolves the concept once, builds the kernel model once, solves it, and
computes the metrics, the equilibrium checks and the flags once. Studies, sweeps, figures,
the command line and JSON read the CaseResult; none of them calls the kernel again.

* static : ``StaticSolver.solve_multistart`` over the concept's start grid (placed at
  ``[start].object``) with the contact-stiffness continuation; the kernel's grasp rule
  (the concept's ``[grasp]``) selects the minimum (stable first, then the smallest KKT
  residual).
* dynamic: ``DynamicSolver.solve`` from the placement start state (holds released at their
  times) until settled; the kernel's grasp rule judges the final state.

What a grasp is, and F_hold, are the kernel's (``og.evaluate_grasp``); this module only reads
them.
"""
from __future__ import annotations

import math
import os
import time
from typing import Any, Dict, List, Mapping, Optional, Union

import numpy as np

from .. import _core
from ..concepts import Built, Concept
from ..concepts.validation import validate_resolved
from .flags import equilibrium_flags, indentation_flags, limit_flags, static_inequality_flags
from .interfaces import case_interfaces, result_multipliers
from .metrics import equilibrium_checks, grasp_metrics, torque_ratio_contacts
from .no_grasp import no_grasp_advice, no_grasp_cause
from .no_grasp_cause import NoGraspCause
from .options import STATIC_TIME, dynamic_options, static_solve
from .result import CaseResult, Flag, FlagKind, json_number
from .status import CaseStatus, dynamic_case_status

__all__ = ["evaluate", "grasp_at", "grasp_dict", "no_grasp_summary", "not_an_equilibrium"]


# ---- kernel results -> plain data ---------------------------------------------------------------
def grasp_at(model: "_core.Model", q, t: float = STATIC_TIME) -> Dict[str, Any]:
    """The kernel's grasp rule at state q (time t) as plain data: verdict, holds,
    hold_force_N, net_force_N, touching, missing_groups, explanation."""
    return grasp_dict(_core.evaluate_grasp(model, t, q))


def not_an_equilibrium(rc, model: "_core.Model", q) -> str:
    """Why the state q is not a static equilibrium of the resolved concept rc and its kernel
    model ('' when it is): the equilibrium check every solve runs (metrics.equilibrium_checks)
    at q, at the static model's tolerance."""
    q = np.asarray(q, dtype=float)
    return equilibrium_checks(rc, model, q, grasp_at(model, q), STATIC_TIME).failure()


def grasp_dict(g: "_core.GraspEvaluation") -> Dict[str, Any]:
    """The kernel's GraspEvaluation as plain data (its own to_dict)."""
    return dict(g.to_dict())


def _stability_dict(s) -> Dict[str, Any]:
    out = {"verdict": s.verdict, "stable": bool(s.stable), "evaluated": bool(s.evaluated),
           "min_eigenvalue": json_number(s.min_eigenvalue), "null_space_dimension": int(s.null_space_dimension)}
    if s.not_evaluated_because:
        out["not_evaluated_because"] = s.not_evaluated_because
    return out


# ---- the engine -------------------------------------------------------------------------------
def evaluate(concept: Union[Concept, Built], model: str = "static", *, warm: Optional[CaseResult] = None,
             static_options: Optional[Mapping[str, Any]] = None) -> CaseResult:
    """Solve one case: `concept` (a Concept, resolved and built here once, or a Built) with
    the `model` kind "static" or "dynamic". `warm`: a neighbouring design's static
    CaseResult to continue from (kernel's solve_warm); `static_options`: StaticOptions
    fields overriding the concept's. Returns a CaseResult; solver failures are statuses."""
    if model not in ("static", "dynamic"):
        raise ValueError(f"model: unknown model '{model}' (static, dynamic)")
    if not isinstance(concept, (Concept, Built)):
        hint = f"orthograsp.load_concept({concept!r})" if isinstance(concept, (str, os.PathLike)) else "load_concept(...)"
        raise TypeError(f"evaluate: expected a Concept (from {hint}) or a Built, got {type(concept).__name__}")
    if isinstance(concept, Built):
        built = concept
        if built.kind != model:
            raise ValueError(f"model: the Built is for the {built.kind} model, not {model}")
    else:
        rc = concept.resolve(model)
        built = Built(rc, validate_resolved(rc))  # this kind's checks, and its model built once
    if built.rc.roles.has_torque_ratio:
        torque_ratio_contacts(built.rc)  # a declared contact set the finger chain does not give: ConceptError
    if model == "static":
        if warm is not None and warm.model != "static":  # the kernel continues from a StaticResult only
            raise ValueError(f"warm: a {warm.model} CaseResult; a warm start continues from a static one")
        return _solve_static(built, warm, static_options)
    if warm is not None or static_options:
        raise ValueError("warm and static_options apply to the static model only")
    return _solve_dynamic(built)


def _solve_static(built: Built, warm: Optional[CaseResult], overrides) -> CaseResult:
    rc, model = built.rc, built.model
    setup = static_solve(built, overrides)
    solver, starts = _core.StaticSolver(model, setup.options), setup.starts
    t0 = time.perf_counter()
    warm_start = ""
    if warm is not None and warm.raw is not None:
        res = solver.solve_warm(warm.raw, q0=built.q0, starts=starts)
        warm_start = res.warm_start.name
    else:
        warm_start = "unavailable" if warm is not None else ""  # the full multistart ran instead
        res = solver.solve_multistart(built.q0, starts)
    wall = time.perf_counter() - t0
    minima = [{"index": k, "energy_J": float(mn.energy), "kkt_residual": float(mn.kkt_residual),
               "starts": int(mn.starts), "F_hold_N": float(mn.grasp.hold_force), "holds_object": bool(mn.grasp.holds),
               "grasp": grasp_dict(mn.grasp), "stability": _stability_dict(mn.stability)}
              for k, mn in enumerate(res.minima)]
    out = CaseResult("static", dict(rc.parameters), CaseStatus(res.status), bool(res.success), res.reason, wall,
                     statistics={k: float(v) for k, v in dict(res.statistics).items()}, minima=minima, built=built,
                     raw=res, warm_start=warm_start)
    q = np.asarray(res.q)
    if q.size != model.num_coordinates or not np.all(np.isfinite(q)):
        out.success = False
        if not res.minima:
            out.reason = res.reason or "no start converged"
        return out
    out.q = q
    out.grasp = grasp_dict(res.grasp)
    out.stability = _stability_dict(res.stability)
    if not (out.grasp["holds"] and out.success):
        out.success = False
        if out.status == CaseStatus.NO_GRASP:  # the multistart's verdict: minima, none holds the object
            out.no_grasp_cause = no_grasp_cause(built, res.minima)
            out.reason = no_grasp_summary(built, minima, len(starts), out.no_grasp_cause,
                                          no_grasp_advice(built, out.no_grasp_cause, res.minima))
    out.metrics = grasp_metrics(rc, model, q, out.grasp, STATIC_TIME, lam=result_multipliers(built, res, q))
    out.interfaces = case_interfaces(built, res, q)
    out.checks = equilibrium_checks(rc, model, q, out.grasp, STATIC_TIME)
    if out.success and not res.stability.stable:
        out.flags.append(Flag(FlagKind.STABILITY, f"stability: {res.stability.text}"))
    out.flags += limit_flags(built, q) + indentation_flags(built, out.metrics)
    if out.success:
        out.flags += equilibrium_flags(out.checks)
    return out


def no_grasp_summary(built: Built, minima: List[Dict[str, Any]], num_starts: int, cause: NoGraspCause,
                     advice: str) -> str:
    """What the minima were when none holds the object, the closest one, the cause and its
    advice (engine.no_grasp)."""
    rc = built.rc
    groups = list(rc.grasp.groups)
    verdicts: Dict[str, int] = {}
    for m in minima:
        verdicts[m["grasp"]["verdict"]] = verdicts.get(m["grasp"]["verdict"], 0) + 1
    what = ", ".join(f"{n} {v.replace('_', ' ')}" for v, n in sorted(verdicts.items(), key=lambda kv: -kv[1]))
    # closest: fewest groups missing, then the largest F_hold
    best = min(minima, key=lambda m: (len(m["grasp"]["missing_groups"]) if m["grasp"]["touching"] else len(groups) + 1,
                                      -m["F_hold_N"]))
    g = best["grasp"]
    return (f"{len(minima)} minima from {num_starts} starts, none holds '{rc.roles.object}' with a contact in every "
            f"group of [grasp] ({', '.join(groups)}): {what}. The closest one (minimum {best['index']}, reached from "
            f"{best['starts']} start(s), F_hold {best['F_hold_N']:.3g} N, touching "
            f"{'+'.join(g['touching']) or 'nothing'}): {g['explanation']}. Cause: {cause.value.replace('_', ' ')}. "
            f"{advice}")


def _solve_dynamic(built: Built) -> CaseResult:
    rc, model = built.rc, built.model
    solver = _core.DynamicSolver(model, dynamic_options(built))
    t0 = time.perf_counter()
    res = solver.solve(built.q0)
    wall = time.perf_counter() - t0
    status = CaseStatus(res.status)
    out = CaseResult("dynamic", dict(rc.parameters), status, bool(res.success) and status == CaseStatus.SETTLED,
                     res.reason, wall, statistics={k: float(v) for k, v in dict(res.statistics).items()},
                     built=built, time=float(res.time), raw=res)
    deg = res.degradation
    out.degradation = {"degraded": bool(deg.degraded), "retries_used": int(deg.retries_used),
                       "order_capped": bool(deg.order_capped), "max_order_used": int(deg.max_order_used),
                       "fallbacks": list(deg.fallbacks)}
    if deg.degraded:
        out.flags.append(Flag(FlagKind.SOLVER_DEGRADED, "solver degraded: " + ", ".join(
            [f"{deg.retries_used} retries"] * bool(deg.retries_used) + ["order capped"] * bool(deg.order_capped)
            + list(deg.fallbacks))))
    q = np.asarray(res.q)
    if q.size != model.num_coordinates or not np.all(np.isfinite(q)):
        out.success = False
        return out
    out.q, out.v = q, np.asarray(res.v)
    t_final = float(res.time) if math.isfinite(float(res.time)) else STATIC_TIME
    out.grasp = grasp_dict(res.grasp)
    if out.success and not out.grasp["holds"]:
        out.success = False
        out.status = dynamic_case_status(status, False)  # the run settled; the grasp rule's verdict is the case's
        out.reason = f"settled, but not in a grasp: {out.grasp['explanation']}"
    out.metrics = grasp_metrics(rc, model, q, out.grasp, t_final, v=out.v, lam=result_multipliers(built, res, q))
    out.interfaces = case_interfaces(built, res, q, t_final)
    try:
        # the equilibrium is checked at rest: damping and friction of the residual speeds excluded
        at_rest = grasp_dict(_core.evaluate_grasp(model, t_final, q))
        out.checks = equilibrium_checks(rc, model, q, at_rest, t_final)
    except ValueError:
        out.checks = None
    out.flags += limit_flags(built, q) + static_inequality_flags(built, q) + indentation_flags(built, out.metrics)
    if out.success:
        out.flags += equilibrium_flags(out.checks)
    return out
