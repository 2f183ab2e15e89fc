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

import enum
import math
import time
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Union

import numpy as np

from . import _core
from .concepts import Built, Concept
from .concepts.validation import validate_resolved
from .interfaces import case_interfaces, interface_columns, interfaces_json
from .metrics import EquilibriumChecks, GraspMetrics, equilibrium_checks, grasp_metrics

__all__ = ["evaluate", "CaseResult", "Flag", "FlagKind", "compare_with_static", "static_reference", "grasp_at",
           "INDENTATION_WARNING_FRACTION", "STATIC_TIME"]

# Contact indentation beyond this fraction of the object's radius is physically implausible
# for the rigid-body contact model (flag "implausible_indentation").
INDENTATION_WARNING_FRACTION = 0.2
# The static model is evaluated after every time-switched load has reached its final value.
STATIC_TIME = 1e9


class FlagKind(str, enum.Enum):
    STABILITY = "stability"  # the selected static minimum is not a strict minimum
    JOINT_LIMIT = "joint_limit"  # a joint at or beyond a limit
    STATIC_INEQUALITY = "static_inequality"  # dynamic: a static-only inequality is violated
    IMPLAUSIBLE_INDENTATION = "implausible_indentation"
    NOT_STATIC_GRASP = "not_static_grasp"  # dynamic: another equilibrium than the static model's
    STATIC_REFERENCE_FAILED = "static_reference_failed"
    SOLVER_DEGRADED = "solver_degraded"


@dataclass
class Flag:
    """A warning on a result: typed kind, a message naming what and by how much."""

    kind: FlagKind
    message: str
    name: str = ""  # the joint, inequality or contact concerned
    margin: Optional[float] = None  # signed distance to the bound, in `unit` (negative: violated)
    unit: str = ""

    def __str__(self) -> str:
        return self.message

    def to_json(self) -> Dict[str, Any]:
        out: Dict[str, Any] = {"kind": self.kind.value, "message": self.message}
        if self.name:
            out["name"] = self.name
        if self.margin is not None:
            out["margin"] = _num(self.margin)
            out["unit"] = self.unit
        return out


def _num(x):
    try:
        x = float(x)
    except (TypeError, ValueError):
        return x
    return x if math.isfinite(x) else None


@dataclass
class CaseResult:
    """Everything computed for one case of one model kind (SI inside, units in the names)."""

    model: str  # "static" or "dynamic"
    parameters: Dict[str, float]  # effective parameter values (file units)
    status: str  # the solver's status; "no_grasp" when it ended without a grasp
    success: bool  # converged / settled AND the kernel's grasp rule holds
    reason: str
    solve_time_s: float
    q: Optional[np.ndarray] = None
    v: Optional[np.ndarray] = None
    time: float = math.nan  # final simulated time (dynamic)
    metrics: Optional[GraspMetrics] = None
    checks: Optional[EquilibriumChecks] = None
    stability: Optional[Dict[str, Any]] = None
    statistics: Dict[str, float] = field(default_factory=dict)
    flags: List[Flag] = field(default_factory=list)
    minima: List[Dict[str, Any]] = field(default_factory=list)
    grasp: Optional[Dict[str, Any]] = None  # the kernel's GraspEvaluation at q
    degradation: Optional[Dict[str, Any]] = None  # dynamic: retries, order caps, fallbacks
    warm_start: str = ""  # static: "" (not asked), the kernel's WarmStartOutcome name, or "unavailable"
    built: Optional[Built] = None
    raw: Any = field(default=None, repr=False)  # the kernel's Result (for warm starts)
    interfaces: Optional[Dict[str, Any]] = None  # fixation name -> interfaces.InterfaceForce

    @property
    def concept_name(self) -> str:
        return self.built.rc.name if self.built is not None else ""

    def flag_text(self) -> str:
        return "; ".join(f.message for f in self.flags)

    def row(self) -> Dict[str, Any]:
        """One flat row (CSV / parquet): parameter columns, model, status, success, then the
        metric columns the concept declares (absent metrics are not columns)."""
        out: Dict[str, Any] = dict(self.parameters)
        out.update({"model": self.model, "status": self.status, "success": self.success})
        m = self.metrics
        out["F_hold_N"] = m.F_hold_N if m else None
        if self.built is not None:
            for g in self.built.rc.grasp.groups:
                out[f"F_hold_{g}_N"] = m.F_hold_groups_N.get(g) if m else None
        ro = self.built.rc.roles if self.built is not None else None
        if ro is not None and ro.pull_friction_coefficient is not None:
            out["F_pull_N"] = m.F_pull_N if m else None
        if ro is not None and ro.has_torque_ratio:
            out["torque_ratio"] = m.torque_ratio if m else None
        out["touching"] = "+".join(m.touching) if m else ""
        if ro is not None and ro.stroke_joint:
            out["cylinder_length_mm"] = m.cylinder_length_mm if m else None
        if ro is not None and ro.actuator:
            out["actuator_force_N"] = m.actuator_force_N if m else None
        if self.built is not None:
            out.update(interface_columns(self.interfaces, self.built.rc))
        out["solve_time_s"] = self.solve_time_s
        out["flags"] = self.flag_text()
        return out

    def to_json(self) -> Dict[str, Any]:
        m = self.metrics
        out: Dict[str, Any] = {
            "concept": self.concept_name,
            "model": self.model,
            "status": self.status,
            "success": self.success,
            "reason": self.reason,
            "parameters": self.parameters,
            "solve_time_s": self.solve_time_s,
            "grasp": self.grasp,
            "flags": [f.to_json() for f in self.flags],
            "statistics": {k: _num(v) for k, v in self.statistics.items()},
            "q": None if self.q is None else [float(x) for x in self.q],
            "v": None if self.v is None else [float(x) for x in self.v],
        }
        if m is not None:  # the metrics the concept declares, flat (absent ones are not keys)
            d = m.as_dict()
            groups = d.pop("F_hold_groups_N")
            out.update({k: _json_value(v) for k, v in d.items() if v is not None})
            out.update({f"F_hold_{g}_N": _num(v) for g, v in groups.items()})
        if self.built is not None and self.built.rc.interfaces:
            out.update(interface_columns(self.interfaces, self.built.rc))
            out["interfaces"] = interfaces_json(self.interfaces)
        if self.model == "static":
            out["stability"] = self.stability
            out["minima"] = self.minima
            if self.warm_start:
                out["warm_start"] = self.warm_start
        else:
            out["final_time_s"] = _num(self.time)
            out["degradation"] = self.degradation
        if self.checks is not None:
            c = self.checks
            out["equilibrium"] = {"net_force_ratio": _num(c.net_force_ratio),
                                  "virtual_work_max_relative_residual": _num(c.max_relative_residual),
                                  "virtual_work_max_relative_residual_all": _num(c.max_relative_residual_all),
                                  "gradient_consistency": _num(c.gradient_consistency),
                                  "closure_m": _num(c.closure), "virtual_work": _json_value(c.virtual_work)}
        return out


def _json_value(x):
    if isinstance(x, dict):
        return {k: _json_value(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_value(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return _num(x)
    if isinstance(x, np.ndarray):
        return [_json_value(v) for v in x.tolist()]
    return x


# ---- kernel results -> plain data ---------------------------------------------------------------
def grasp_at(model: "_core.Model", q, t: float = STATIC_TIME) -> Dict[str, Any]:
    """The kernel's grasp rule at state q (time t) as plain data: verdict, holds,
    hold_force_N, net_force_N, touching, missing_groups, explanation."""
    return _grasp_dict(_core.evaluate_grasp(model, t, q))


def _grasp_dict(g) -> Dict[str, Any]:
    if hasattr(g, "to_dict"):
        return dict(g.to_dict())
    return {"verdict": _verdict_name(g.verdict), "holds": bool(g.holds), "hold_force_N": float(g.hold_force),
            "net_force_N": [float(x) for x in np.asarray(g.net_force)], "touching": list(g.touching),
            "missing_groups": list(g.missing_groups), "explanation": str(g.explanation)}


def _verdict_name(v) -> str:
    name = getattr(v, "name", str(v))
    return {"Holds": "holds", "NoObjectDeclared": "no_object_declared", "NothingTouches": "nothing_touches",
            "MissingGroup": "missing_group", "Unbalanced": "unbalanced"}.get(name, name)


def _stability_dict(s) -> Dict[str, Any]:
    return {"verdict": s.verdict, "stable": bool(s.stable), "evaluated": bool(s.evaluated),
            "min_eigenvalue": _num(s.min_eigenvalue), "null_space_dimension": int(s.null_space_dimension)}


def _set_options(opts, values: Mapping[str, Any], what: str):
    for key, value in values.items():
        if not hasattr(opts, key):
            raise ValueError(f"{what} has no option '{key}'")
        setattr(opts, key, value)
    return opts


def static_options(built: Built, overrides: Optional[Mapping[str, Any]] = None) -> "_core.StaticOptions":
    """The concept's [static] settings on the kernel's StaticOptions (unset fields keep the
    kernel's defaults), then `overrides`."""
    rc, model = built.rc, built.model
    k_final = max(c.stiffness for c in rc.contacts.values())
    fixed = []
    for ref in rc.static.fixed:
        body, comp = ref.split(".")
        fixed.append(model.coordinate_index(body) + {"x": 0, "y": 1, "phi": 2}[comp])
    values: Dict[str, Any] = {"stiffness_stages": [float(k) for k in rc.static.continuation if k < k_final],
                              "fixed_coordinates": fixed}
    for key in ("backend", "tolerance", "kkt_tolerance", "constraint_tolerance"):
        if getattr(rc.static, key) is not None:
            values[key] = getattr(rc.static, key)
    if rc.static.search is not None:
        values["multistart"] = {"fast": _core.MultistartMode.Fast, "exhaustive": _core.MultistartMode.Exhaustive}[
            rc.static.search]
    opts = _set_options(_core.StaticOptions(), values, "StaticOptions")
    return _set_options(opts, overrides or {}, "StaticOptions")


def dynamic_options(built: Built) -> "_core.DynamicOptions":
    """The concept's [dynamic] settings on the kernel's DynamicOptions (unset: kernel defaults)."""
    return _set_options(_core.DynamicOptions(), built.rc.dynamic.options(), "DynamicOptions")


# ---- the engine -------------------------------------------------------------------------------
def evaluate(concept: Union[Concept, Built], model: str = "static", *, warm: Optional[CaseResult] = None,
             static_options: Optional[Mapping[str, Any]] = None) -> CaseResult:
    """Solve one case: `concept` (a Concept, resolved and built here once, or a Built) with
    the `model` kind "static" or "dynamic". `warm`: a neighbouring design's static
    CaseResult to continue from (kernel's solve_warm); `static_options`: StaticOptions
    fields overriding the concept's. Returns a CaseResult; solver failures are statuses."""
    if model not in ("static", "dynamic"):
        raise ValueError(f"model: unknown model '{model}' (static, dynamic)")
    if isinstance(concept, Built):
        built = concept
        if built.kind != model:
            raise ValueError(f"model: the Built is for the {built.kind} model, not {model}")
    else:
        rc = concept.resolve(model)
        built = Built(rc, validate_resolved(rc))  # this kind's checks, and its model built once
    if model == "static":
        return _solve_static(built, warm, static_options)
    if warm is not None or static_options:
        raise ValueError("warm and static_options apply to the static model only")
    return _solve_dynamic(built)


def _solve_static(built: Built, warm: Optional[CaseResult], overrides) -> CaseResult:
    rc, model = built.rc, built.model
    solver = _core.StaticSolver(model, static_options(built, overrides))
    starts = np.asarray(rc.static.starts, dtype=float).reshape(-1, 2)
    t0 = time.perf_counter()
    warm_start = ""
    if warm is not None and warm.raw is not None and hasattr(solver, "solve_warm"):
        res = solver.solve_warm(warm.raw, q0=built.q0, starts=starts)
        warm_start = getattr(getattr(res, "warm_start", None), "name", "Continued")
    else:
        warm_start = "unavailable" if warm is not None else ""  # the full multistart ran instead
        res = solver.solve_multistart(built.q0, starts)
    wall = time.perf_counter() - t0
    minima = [{"index": k, "energy_J": float(mn.energy), "kkt_residual": float(mn.kkt_residual),
               "starts": int(mn.starts), "F_hold_N": float(mn.grasp.hold_force), "holds_object": bool(mn.grasp.holds),
               "grasp": _grasp_dict(mn.grasp), "stability": _stability_dict(mn.stability)}
              for k, mn in enumerate(res.minima)]
    out = CaseResult("static", dict(rc.parameters), res.status, bool(res.success), res.reason, wall,
                     statistics={k: float(v) for k, v in dict(res.statistics).items()}, minima=minima, built=built,
                     raw=res, warm_start=warm_start)
    q = np.asarray(res.q)
    if q.size != model.num_coordinates or not np.all(np.isfinite(q)):
        out.success = False
        if not res.minima:
            out.reason = res.reason or "no start converged"
        return out
    out.q = q
    out.grasp = _grasp_dict(res.grasp)
    out.stability = _stability_dict(res.stability)
    if out.grasp["holds"] and out.success:
        out.status = "converged"
    else:
        out.success = False
        if res.minima and not any(m["holds_object"] for m in minima):
            out.status = "no_grasp"
            out.reason = no_grasp_summary(built, minima, len(starts))
    out.metrics = grasp_metrics(rc, model, q, out.grasp, STATIC_TIME)
    out.interfaces = case_interfaces(built, res, q)
    out.checks = equilibrium_checks(rc, model, q, out.grasp, STATIC_TIME)
    if out.success and not res.stability.stable:
        out.flags.append(Flag(FlagKind.STABILITY, f"stability: {res.stability.verdict}"))
    out.flags += limit_flags(built, q) + indentation_flags(built, out.metrics)
    return out


def no_grasp_summary(built: Built, minima: List[Dict[str, Any]], num_starts: int) -> str:
    """What the minima were when none holds the object, the closest one, and how to widen the search."""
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
            f"{'+'.join(g['touching']) or 'nothing'}): {g['explanation']}. To widen the search, place [start].object "
            f"where the grasp is expected, widen or refine [static.multistart] x and y (offsets from [start].object) "
            f"and relax its keep rules (docs/concept_schema.md), or compare with the dynamic model.")


def _solve_dynamic(built: Built) -> CaseResult:
    rc, model = built.rc, built.model
    solver = _core.DynamicSolver(model, dynamic_options(built))
    t0 = time.perf_counter()
    res = solver.solve(built.q0)
    wall = time.perf_counter() - t0
    out = CaseResult("dynamic", dict(rc.parameters), res.status, bool(res.success) and res.status == "settled",
                     res.reason, wall, statistics={k: float(v) for k, v in dict(res.statistics).items()},
                     built=built, time=float(res.time), raw=res)
    deg = getattr(res, "degradation", None)
    if deg is not None:
        out.degradation = {"degraded": bool(deg.degraded), "retries_used": int(deg.retries_used),
                           "order_capped": bool(deg.order_capped), "max_order_used": int(deg.max_order_used),
                           "fallbacks": list(deg.fallbacks)}
        if deg.degraded:
            out.flags.append(Flag(FlagKind.SOLVER_DEGRADED, "solver degraded: " + ", ".join(
                [f"{deg.retries_used} retries"] * bool(deg.retries_used) + ["order capped"] * bool(deg.order_capped)
                + list(deg.fallbacks))))
    q = np.asarray(res.q) if res.q is not None else np.zeros(0)
    if q.size != model.num_coordinates or not np.all(np.isfinite(q)):
        out.success = False
        return out
    out.q, out.v = q, np.asarray(res.v)
    t_final = float(res.time) if math.isfinite(float(res.time)) else STATIC_TIME
    out.grasp = _grasp_dict(res.grasp)
    if out.success and not out.grasp["holds"]:
        out.success = False
        out.status = "no_grasp"
        out.reason = f"settled, but not in a grasp: {out.grasp['explanation']}"
    out.metrics = grasp_metrics(rc, model, q, out.grasp, t_final, v=out.v)
    out.interfaces = case_interfaces(built, res, q, t_final)
    try:
        # the equilibrium is checked at rest: damping and friction of the residual speeds excluded
        at_rest = _grasp_dict(_core.evaluate_grasp(model, t_final, q))
        out.checks = equilibrium_checks(rc, model, q, at_rest, t_final)
    except ValueError:
        out.checks = None
    out.flags += limit_flags(built, q) + static_inequality_flags(built, q) + indentation_flags(built, out.metrics)
    return out


# ---- flags ------------------------------------------------------------------------------------
def limit_flags(built: Built, q: np.ndarray) -> List[Flag]:
    """Joints at or beyond a limit, named in the reported convention (sign and zero applied)."""
    rc, model = built.rc, built.model
    jc = np.asarray(_core.joint_coordinates(model, q))
    out = []
    for j in rc.joints.values():
        rep = j.from_kernel(jc[model.joint_index(j.name)])
        unit, f = ("mm", 1e3) if j.type == "prismatic" else ("deg", 180.0 / math.pi)
        tol = 1e-9 if j.type == "prismatic" else 1e-7
        for bound, side, margin in ((j.upper, "upper", j.upper - rep), (j.lower, "lower", rep - j.lower)):
            if math.isfinite(bound) and margin < tol:
                out.append(Flag(FlagKind.JOINT_LIMIT, f"joint '{j.name}' at its {side} limit ({f * rep:.3f} {unit}, "
                                f"limit {f * bound:.3f} {unit})", j.name, f * margin, unit))
    return out


def static_inequality_flags(built: Built, q: np.ndarray, tolerance: float = 1e-9) -> List[Flag]:
    """Dynamic model: the concept's [inequalities] (which only the static model enforces)
    violated at q, each with its margin (negative) in the file's unit."""
    rc, model = built.rc, built.model
    if not model.inequality_names:
        return []
    h = np.asarray(_core.inequality_values(model, q))
    bounds = np.asarray(model.inequality_bounds)
    out = []
    for k, name in enumerate(model.inequality_names):
        if name not in rc.inequalities:  # joint limits: stops in the dynamic model, see limit_flags
            continue
        lo, hi = bounds[k]
        margin = min(h[k] - lo if math.isfinite(lo) else math.inf, hi - h[k] if math.isfinite(hi) else math.inf)
        if margin < -tolerance:
            length = rc.inequalities[name].type != "turn_sine"
            scale, unit = (1.0 / rc.length_unit, _length_unit_name(rc)) if length else (1.0, "")
            bound = (f">= {lo * scale:.4g}" if h[k] < lo else f"<= {hi * scale:.4g}")
            out.append(Flag(FlagKind.STATIC_INEQUALITY, f"static-only inequality '{name}' violated: "
                            f"{h[k] * scale:.4g} {unit} against {bound} {unit} (margin {margin * scale:.4g} {unit})"
                            .replace("  ", " "), name, margin * scale, unit))
    return out


def _length_unit_name(rc) -> str:
    return {1.0: "m", 1e-2: "cm", 1e-3: "mm"}.get(rc.length_unit, "m")


def indentation_flags(built: Built, metrics: Optional[GraspMetrics]) -> List[Flag]:
    """Contacts indented deeper than INDENTATION_WARNING_FRACTION of the object's radius."""
    if metrics is None:
        return []
    rc = built.rc
    radii = {s.name: s.radius for s in rc.shapes.values() if s.type == "circle"}
    out = []
    for c in metrics.contacts:
        r = radii.get(rc.contacts[c["element"]].circle, math.nan)
        depth = 1e-3 * c["indentation_mm"]
        if math.isfinite(r) and depth > INDENTATION_WARNING_FRACTION * r:
            out.append(Flag(FlagKind.IMPLAUSIBLE_INDENTATION, f"contact '{c['element']}' indented {1e3 * depth:.3g} mm, "
                            f"more than {100 * INDENTATION_WARNING_FRACTION:g} % of the radius {1e3 * r:.3g} mm: "
                            "physically implausible for rigid bodies (contact stiffness too low?)",
                            c["element"], 1e3 * (INDENTATION_WARNING_FRACTION * r - depth), "mm"))
    return out


# ---- the dynamic model against the static model ------------------------------------------------
def static_reference(concept: Concept, dyn: CaseResult) -> CaseResult:
    """The static model at the dynamic case's effective parameters (model-specific
    defaults included), for :func:`compare_with_static`."""
    return evaluate(concept.with_overrides(dyn.parameters, validate=False), "static")


def compare_with_static(dyn: CaseResult, ref: CaseResult, position_tolerance: float = 1e-3,
                        force_tolerance: float = 0.05) -> Optional[Flag]:
    """A flag when a dynamic grasp differs from the static model's equilibrium at the same
    parameters (object centre farther than position_tolerance m, F_hold off by more than
    force_tolerance relative, or other contacts touching); None when they agree."""
    if not dyn.success:
        return None
    if not ref.success:
        return Flag(FlagKind.STATIC_REFERENCE_FAILED, f"static reference failed: {ref.status}")
    obj = dyn.built.rc.roles.object
    i = dyn.built.model.coordinate_index(obj)
    j = ref.built.model.coordinate_index(obj)
    d = float(np.linalg.norm(dyn.q[i:i + 2] - ref.q[j:j + 2]))
    df = abs(dyn.metrics.F_hold_N - ref.metrics.F_hold_N) / max(ref.metrics.F_hold_N, 1e-12)
    if d > position_tolerance or df > force_tolerance or set(dyn.metrics.touching) != set(ref.metrics.touching):
        return Flag(FlagKind.NOT_STATIC_GRASP,
                    f"not the static grasp: object {1e3 * d:.2f} mm from the static equilibrium, "
                    f"F_hold {dyn.metrics.F_hold_N:.2f} vs {ref.metrics.F_hold_N:.2f} N, touching "
                    f"{'+'.join(dyn.metrics.touching)} vs {'+'.join(ref.metrics.touching)}")
    return None
