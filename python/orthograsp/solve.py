"""The one place that calls the compiled solvers: a concept case -> a CaseResult.

* static : StaticSolver.solve_multistart over the concept's start grid with the K_c
  continuation, the object's rotation fixed; then the concept's validity rule
  (CONCEPT.md §6) is applied here, to every distinct minimum, and the valid one that is
  stable, then has the smallest KKT residual, is selected.
* dynamic: DynamicSolver.solve from the placement start state (holds released at their
  times) until settled.

Everything else (metrics, checks, JSON) is computed from the returned state.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np

from . import _core
from .concepts import Built, Concept, build
from .metrics import EquilibriumChecks, GraspMetrics, equilibrium_checks, grasp_metrics

__all__ = ["SolverUnavailable", "CaseResult", "solve_case", "solve_static", "solve_dynamic", "validity",
           "solvers_available"]


class SolverUnavailable(RuntimeError):
    """The compiled module has no StaticSolver / DynamicSolver (not built yet)."""


def solvers_available() -> Dict[str, bool]:
    return {"static": hasattr(_core, "StaticSolver"), "dynamic": hasattr(_core, "DynamicSolver")}


def _options(cls_name: str, values: Dict[str, Any]):
    cls = getattr(_core, cls_name, None)
    if cls is None:
        raise SolverUnavailable(f"orthograsp._core has no {cls_name}: the solver is not built in this module")
    opts = cls()
    for key, value in values.items():
        if not hasattr(opts, key):
            raise SolverUnavailable(f"{cls_name} has no option '{key}' (API drift: update orthograsp/solve.py)")
        setattr(opts, key, value)
    return opts


@dataclass
class CaseResult:
    model: str  # "static" or "dynamic"
    parameters: Dict[str, float]
    status: str
    success: bool
    reason: str
    solve_time_s: float
    q: Optional[np.ndarray] = None
    v: Optional[np.ndarray] = None
    time: float = math.nan  # final simulated time (dynamic)
    metrics: Optional[GraspMetrics] = None
    checks: Optional[EquilibriumChecks] = None
    stability: Optional[Dict[str, Any]] = None
    statistics: Dict[str, float] = field(default_factory=dict)
    flags: List[str] = field(default_factory=list)
    minima: List[Dict[str, Any]] = field(default_factory=list)
    built: Optional[Built] = None

    def to_json(self) -> Dict[str, Any]:
        m = self.metrics
        out: Dict[str, Any] = {
            "model": self.model,
            "status": self.status,
            "success": self.success,
            "reason": self.reason,
            "parameters": self.parameters,
            "F_hold_N": m.F_hold_N if m else None,
            "F_hold_finger_N": m.F_hold_finger_N if m else None,
            "F_pull_N": m.F_pull_N if m else None,
            "torque_ratio": _num(m.torque_ratio) if m else None,
            "cylinder_length_mm": m.cylinder_length_mm if m else None,
            "solve_time_s": self.solve_time_s,
            "contacts": [{k: c[k] for k in ("element", "normal_force_N", "tangential_force_N", "point_mm",
                                            "indentation_mm")} for c in m.contacts] if m else [],
            "touching": m.touching if m else [],
            "joint_angles_deg": m.joint_angles_deg if m else {},
            "M_MCP_Nm": m.M_MCP_Nm if m else None,
            "M_PIP_Nm": m.M_PIP_Nm if m else None,
            "flags": self.flags,
            "statistics": {k: _num(v) for k, v in self.statistics.items()},
        }
        if self.model == "static":
            out["stability"] = self.stability
            out["minima"] = self.minima
        else:
            out["final_time_s"] = _num(self.time)
        if self.checks is not None:
            c = self.checks
            out["equilibrium"] = {"net_force_ratio": _num(c.net_force_ratio),
                                  "virtual_work_max_relative_residual": _num(c.max_relative_residual),
                                  "closure_m": c.closure}
        return out


def _num(x):
    try:
        x = float(x)
    except (TypeError, ValueError):
        return x
    return x if math.isfinite(x) else None


def validity(built: Built, q: np.ndarray) -> Dict[str, Any]:
    """The validity rule of CONCEPT.md §6 at q: finger and support contacts above the
    threshold, net object force below the ratio, closure."""
    rc, model = built.rc, built.model
    reports = _core.contact_reports(model, 1e9, q)
    f_hold = sum(r.normal_force for r in reports)
    thr = rc.static.min_contact_force
    finger = any(r.normal_force > thr for r in reports if rc.contacts[r.name].group == "finger")
    support = any(r.normal_force > thr for r in reports if rc.contacts[r.name].group == "support")
    net = float(np.linalg.norm(np.sum([r.normal_force * np.asarray(r.normal) for r in reports], axis=0)))
    closure = float(np.max(np.abs(_core.constraint_residual(model, q))))
    ratio = net / f_hold if f_hold > 0 else math.inf
    ok = finger and support and ratio < rc.static.max_net_force_ratio and closure <= rc.static.closure_tolerance
    why = []
    if not finger:
        why.append(f"no finger contact above {thr:g} N")
    if not support:
        why.append(f"no palm/thumb contact above {thr:g} N")
    if not ratio < rc.static.max_net_force_ratio:
        why.append(f"net object force {ratio:.2%} of F_hold")
    if closure > rc.static.closure_tolerance:
        why.append(f"closure |Phi| = {closure:.2g} m")
    return {"valid": ok, "F_hold": f_hold, "net_ratio": ratio, "closure": closure, "why": "; ".join(why)}


def _stability_dict(s) -> Dict[str, Any]:
    return {"verdict": s.verdict, "stable": bool(s.stable), "evaluated": bool(s.evaluated),
            "min_eigenvalue": _num(s.min_eigenvalue), "null_space_dimension": int(s.null_space_dimension)}


MULTISTART_MODES = ("fast", "exhaustive")  # StaticOptions.multistart: --starts on the command line


def static_options(built: Built, multistart: str = "fast") -> Any:
    rc, model = built.rc, built.model
    if multistart not in MULTISTART_MODES:
        raise ValueError(f"unknown multistart mode '{multistart}' ({', '.join(MULTISTART_MODES)})")
    k_final = max(c.stiffness for c in rc.contacts.values())
    stages = [float(k) for k in rc.static.continuation if k < k_final]
    fixed = []
    for ref in rc.static.fixed:
        body, comp = ref.split(".")
        fixed.append(model.coordinate_index(body) + {"x": 0, "y": 1, "phi": 2}[comp])
    values = {
        "backend": rc.static.backend,
        "stiffness_stages": stages,
        "fixed_coordinates": fixed,
        "multistart": getattr(_core.MultistartMode, multistart.capitalize()),
    }
    for key in ("tolerance", "kkt_tolerance", "constraint_tolerance"):
        if getattr(rc.static, key) is not None:
            values[key] = getattr(rc.static, key)
    return _options("StaticOptions", values)


def solve_static(built: Built, starts: Optional[np.ndarray] = None, multistart: str = "fast") -> CaseResult:
    rc, model = built.rc, built.model
    opts = static_options(built, multistart)
    solver = _core.StaticSolver(model, opts)
    starts = np.asarray(rc.static.starts if starts is None else starts, dtype=float).reshape(-1, 2)
    t0 = time.perf_counter()
    res = solver.solve_multistart(built.q0, rc.metrics.object, starts)
    wall = time.perf_counter() - t0
    stats = {k: float(v) for k, v in dict(res.statistics).items()}
    minima = []
    best = None
    for k, mn in enumerate(res.minima):
        q = np.asarray(mn.q)
        v = validity(built, q)
        entry = {"index": k, "energy_J": float(mn.energy), "kkt_residual": float(mn.kkt_residual),
                 "starts": int(mn.starts), "F_hold_N": v["F_hold"], "holds_object": v["valid"],
                 "solver_holds_object": bool(mn.holds_object), "stability": _stability_dict(mn.stability),
                 "why_not": v["why"]}
        minima.append(entry)
        if v["valid"]:
            key = (0 if mn.stability.stable else 1, float(mn.kkt_residual))
            if best is None or key < best[0]:
                best = (key, q, mn.stability)
    out = CaseResult("static", dict(rc.parameters), res.status, False, res.reason, wall, statistics=stats,
                     minima=minima, built=built)
    if best is None:
        out.status = "no_grasp" if res.minima else (res.status if res.status != "converged" else "failed")
        out.reason = ("no minimum holds the object (validity rule of CONCEPT.md §6)" if res.minima
                      else (res.reason or "no start converged"))
        if res.minima:
            out.q = np.asarray(res.minima[0].q)
        return out
    out.q = best[1]
    out.status, out.success = "converged", True
    out.reason = res.reason or "converged"
    out.stability = _stability_dict(best[2])
    if not best[2].stable:
        out.flags.append(f"stability: {best[2].verdict}")
    out.metrics = grasp_metrics(rc, model, out.q)
    out.checks = equilibrium_checks(rc, model, out.q)
    out.flags += limit_flags(built, out.q)
    return out


def dynamic_options(built: Built) -> Any:
    d = built.rc.dynamic
    return _options("DynamicOptions", {
        "t_end": d.t_end, "settle_kinetic_energy": d.settle_kinetic_energy, "settle_speed": d.settle_speed,
        "settle_window": d.settle_window, "rtol": d.rtol, "atol_q": d.atol, "linear_solver": d.linear_solver,
        "atol_algebraic": d.atol_algebraic, "max_retries": d.max_retries,
    })


def solve_dynamic(built: Built) -> CaseResult:
    rc, model = built.rc, built.model
    solver = _core.DynamicSolver(model, dynamic_options(built))
    t0 = time.perf_counter()
    res = solver.solve(built.q0)
    wall = time.perf_counter() - t0
    stats = {k: float(v) for k, v in dict(res.statistics).items()}
    out = CaseResult("dynamic", dict(rc.parameters), res.status, bool(res.success) and res.status == "settled",
                     res.reason, wall, statistics=stats, built=built, time=float(res.time))
    if res.q is not None and np.asarray(res.q).size == model.num_coordinates:
        out.q = np.asarray(res.q)
        out.v = np.asarray(res.v)
        t_final = float(res.time) if math.isfinite(float(res.time)) else 1e9
        out.metrics = grasp_metrics(rc, model, out.q, t=t_final, v=out.v)
        try:
            out.checks = equilibrium_checks(rc, model, out.q, t=t_final)
        except ValueError:
            out.checks = None
        out.flags += limit_flags(built, out.q)
        m = out.metrics
        finger = any(c["normal_force_N"] > rc.static.min_contact_force for c in m.contacts if c["group"] == "finger")
        support = any(c["normal_force_N"] > rc.static.min_contact_force for c in m.contacts if c["group"] == "support")
        if not (finger and support):
            out.flags.append("not a grasp: the object is not held between finger and palm/thumb")
    return out


def limit_flags(built: Built, q: np.ndarray) -> List[str]:
    """Joints at or beyond a limit (e.g. the cylinder at the end of its stroke)."""
    rc, model = built.rc, built.model
    jc = np.asarray(_core.joint_coordinates(model, q))
    out = []
    for j in rc.joints.values():
        lo, hi = j.kernel_limits()
        c = jc[model.joint_index(j.name)]
        unit, f = ("mm", 1e3) if j.type == "prismatic" else ("deg", 180.0 / math.pi)
        tol = 1e-9 if j.type == "prismatic" else 1e-7
        for bound, side in ((hi, "upper"), (lo, "lower")):
            if math.isfinite(bound) and (c - bound if side == "upper" else bound - c) > -tol:
                out.append(f"joint '{j.name}' at its {side} limit ({f * j.from_kernel(c):.3f} {unit}, limit "
                           f"{f * j.from_kernel(bound):.3f} {unit})")
    return out


def solve_case(concept: Concept, model: str = "static") -> CaseResult:
    """Build the concept for `model` ("static" or "dynamic") and solve it."""
    if model not in ("static", "dynamic"):
        raise ValueError(f"unknown model '{model}' (static, dynamic)")
    built = build(concept, model)
    return solve_static(built) if model == "static" else solve_dynamic(built)


def compare_with_static(dyn: CaseResult, ref: CaseResult, position_tolerance: float = 1e-3,
                        force_tolerance: float = 0.05) -> Optional[str]:
    """'not the static grasp' when a settled dynamic state differs from the static model's
    equilibrium at the same parameters (object centre farther than position_tolerance m,
    or F_hold off by more than force_tolerance relative, or other elements touching)."""
    if not (dyn.metrics and ref.metrics and dyn.q is not None and ref.q is not None):
        return None
    obj = dyn.built.rc.metrics.object
    i = dyn.built.model.coordinate_index(obj)
    j = ref.built.model.coordinate_index(obj)
    d = float(np.linalg.norm(dyn.q[i:i + 2] - ref.q[j:j + 2]))
    df = abs(dyn.metrics.F_hold_N - ref.metrics.F_hold_N) / max(ref.metrics.F_hold_N, 1e-12)
    if d > position_tolerance or df > force_tolerance or set(dyn.metrics.touching) != set(ref.metrics.touching):
        return (f"not the static grasp: object {1e3 * d:.2f} mm from the static equilibrium, "
                f"F_hold {dyn.metrics.F_hold_N:.2f} vs {ref.metrics.F_hold_N:.2f} N, touching "
                f"{'+'.join(dyn.metrics.touching)} vs {'+'.join(ref.metrics.touching)}")
    return None
