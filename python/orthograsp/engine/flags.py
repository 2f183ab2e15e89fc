"""Warnings on a solved state: joints at a limit, static-only inequalities the dynamic
model violated, implausibly deep contacts."""
from __future__ import annotations

import math
from typing import List, Optional, Tuple

import numpy as np

from .. import _core
from ..concepts import Built
from ..concepts.fields import CONVEX_SHAPE_TYPES
from .metrics import EquilibriumChecks, GraspMetrics
from .result import Flag, FlagKind

__all__ = ["equilibrium_flags", "joints_at_limits", "limit_flags", "static_inequality_flags", "indentation_flags", "INDENTATION_WARNING_FRACTION"]

# Contact indentation beyond this fraction of the object's radius is physically implausible
# for the rigid-body contact model (flag "implausible_indentation").
INDENTATION_WARNING_FRACTION = 0.2


def joints_at_limits(built: Built, q: np.ndarray) -> List[Tuple[str, str, float, float]]:
    """(joint, "upper"/"lower", reported value, margin) for each joint at or beyond a limit in
    state q, in the reported convention (sign and zero applied; m or rad)."""
    rc, model = built.rc, built.model
    jc = np.asarray(_core.joint_coordinates(model, q))
    out = []
    for j in rc.joints.values():
        rep = j.from_kernel(jc[model.joint_index(j.name)])
        for bound, side, margin in ((j.upper, "upper", j.upper - rep), (j.lower, "lower", rep - j.lower)):
            if math.isfinite(bound) and margin < _limit_tolerance(j):
                out.append((j.name, side, rep, margin))
    return out


def _limit_tolerance(joint) -> float:
    """How close to a bound (m or rad) counts as at it: either side of it."""
    return 1e-9 if joint.type == "prismatic" else 1e-7


def limit_flags(built: Built, q: np.ndarray) -> List[Flag]:
    """Joints at a limit (within the tolerance either side: "at its upper limit") or past it
    ("beyond its upper limit by 66.7°"), in the reported convention (sign and zero applied)."""
    out = []
    for name, side, rep, margin in joints_at_limits(built, q):
        j = built.rc.joints[name]
        unit, f = ("mm", 1e3) if j.type == "prismatic" else ("deg", 180.0 / math.pi)
        bound = j.upper if side == "upper" else j.lower
        # further than the tolerance: beyond it, by how much (three significant digits: a
        # static point a hair past still says by how much)
        where = (f"at its {side} limit" if margin > -_limit_tolerance(j) else
                 f"beyond its {side} limit by {-f * margin:.3g}{'°' if unit == 'deg' else ' mm'}")
        out.append(Flag(FlagKind.JOINT_LIMIT, f"joint '{j.name}' {where} ({f * rep:.3f} {unit}, "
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
            scale, unit = (1.0 / rc.length_unit, rc.length_unit_name) if length else (1.0, "")
            bound = (f">= {lo * scale:.4g}" if h[k] < lo else f"<= {hi * scale:.4g}")
            out.append(Flag(FlagKind.STATIC_INEQUALITY, f"static-only inequality '{name}' violated: "
                            f"{h[k] * scale:.4g} {unit} against {bound} {unit} (margin {margin * scale:.4g} {unit})"
                            .replace("  ", " "), name, margin * scale, unit))
    return out



def indentation_flags(built: Built, metrics: Optional[GraspMetrics]) -> List[Flag]:
    """Contacts indented deeper than INDENTATION_WARNING_FRACTION of the object's radius."""
    if metrics is None:
        return []
    rc = built.rc
    radii = {s.name: s.size for s in rc.shapes.values() if s.type in CONVEX_SHAPE_TYPES}  # RShape.size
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


def equilibrium_flags(checks: Optional[EquilibriumChecks]) -> List[Flag]:
    """A state that fails the equilibrium check: the residual, where, and the tolerance."""
    if checks is None or checks.passed():
        return []
    what = checks.failure()
    return [Flag(FlagKind.NOT_IN_EQUILIBRIUM, f"equilibrium check failed: {what} (tolerance {checks.tolerance:g}): "
                 "the state does not balance its forces", checks.worst_coordinate)]
