"""The metric columns of a concept, in one place: which metrics a row (CaseResult.row(), the
study's and the sweep's CSV) carries for a concept, in order, and their values for one case.
A metric the concept does not declare (no pull friction, no stroke joint, ...) is no column."""
from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional

from .interfaces import interface_column_names, interface_columns
from .metrics import GraspMetrics, effort_column

__all__ = ["metric_columns", "metric_cells", "DEPRECATED_COLUMNS", "current_column", "torque_ratio_label", "stroke_label",
           "OPTIONAL_METRICS", "optional_metric_columns"]

# Metric sets a run adds only when asked (`--metrics NAME`): name -> its columns. They cost
# more than the solve itself, so no row carries them by default.
OPTIONAL_METRICS = {"escape": ("F_escape_min_N", "F_escape_min_direction_deg")}  # values: engine/escape.py

# Old metric names still accepted where a metric is named (optimize's objective and
# constraints, GraspMetrics' attribute) for one release, with a warning; never written.
DEPRECATED_COLUMNS = {"cylinder_length_mm": "stroke_mm"}


def current_column(name: str) -> str:
    """`name`, or the column an old name now has (a DeprecationWarning says so)."""
    new = DEPRECATED_COLUMNS.get(name)
    if new is None:
        return name
    import warnings

    warnings.warn(f"the metric '{name}' is now '{new}'; the old name is accepted until the next release",
                  DeprecationWarning, stacklevel=3)
    return new


def torque_ratio_label(rc) -> str:
    """The torque ratio in the concept's words: its two joints' names."""
    return f"torque ratio M_{rc.roles.pip_joint}/M_{rc.roles.mcp_joint}"


def stroke_label(rc) -> str:
    """The stroke joint's reported length in the concept's words."""
    return f"{rc.roles.stroke_joint} [mm]" if rc.roles.stroke_joint else "stroke [mm]"


def _cells(rc, m: Optional[GraspMetrics]) -> Dict[str, Any]:
    # The one list: column -> its value from the metrics (None, or "" for touching, without them).
    ro = rc.roles
    out: Dict[str, Any] = {"F_hold_N": m.F_hold_N if m else None}
    for g in rc.grasp.groups:
        out[f"F_hold_{g}_N"] = m.F_hold_groups_N.get(g) if m else None
    if ro.pull_friction_coefficient is not None:
        out["F_pull_N"] = m.F_pull_N if m else None
    if ro.has_torque_ratio:
        out["torque_ratio"] = m.torque_ratio if m else None
    out["touching"] = "+".join(m.touching) if m else ""
    if ro.stroke_joint:
        out["stroke_mm"] = m.stroke_mm if m else None
    if ro.actuator:  # its force or torque (metrics.effort_column)
        column = effort_column(rc, ro.actuator)
        out[column] = getattr(m, column) if m else None
    return out


def metric_columns(rc) -> List[str]:
    """The metric columns of the resolved concept `rc`: F_hold (total, then per [grasp]
    group), F_pull, torque ratio, touching, stroke, actuator force, the fixations' forces."""
    return list(_cells(rc, None)) + interface_column_names(rc)


def metric_cells(rc, metrics: Optional[GraspMetrics], interfaces: Optional[Mapping[str, Any]]) -> Dict[str, Any]:
    """{column: value} over :func:`metric_columns` for one case (None without metrics)."""
    return {**_cells(rc, metrics), **interface_columns(interfaces, rc)}


def optional_metric_columns(names) -> List[str]:
    """The columns of the optional metric sets `names` (ValueError naming an unknown one)."""
    out: List[str] = []
    for name in names:
        if name not in OPTIONAL_METRICS:
            raise ValueError(f"--metrics: unknown metric set '{name}' ({', '.join(OPTIONAL_METRICS)})")
        out += [c for c in OPTIONAL_METRICS[name] if c not in out]
    return out

