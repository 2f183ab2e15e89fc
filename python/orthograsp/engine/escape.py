"""The frictionless static escape force of a solved grasp, per direction of an in-plane pull.

From the static solve's selected grasp, a force F on the object's centre of mass along a
direction (degrees counter-clockwise from the world +x axis: 90 pulls along +y) is raised
quasi-statically and the equilibrium followed in F by the kernel's continuation
(``_core.escape_polar``: tangent predictor, Newton corrector, bisection at the end; see
docs/holding.md) until the grasp stops holding: a fold of the path or a required group
losing its last contact. What ended it is the kernel's ``EscapeEnd`` (a StrEnum: ``fold``,
``contacts_lost``, ``force_cap``, ``not_held``, ``step_limit``).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

from .. import _core
from .columns import OPTIONAL_METRICS
from .options import static_options
from .result import CaseResult, json_number

__all__ = ["EscapeDirection", "EscapePolar", "ESCAPE_COLUMNS", "ESCAPE_METRICS", "ROW_DIRECTIONS", "direction_grid",
           "escape_polar", "escape_cells", "optional_metric_cells", "EscapeEnd"]

EscapeEnd = _core.EscapeEnd
ESCAPE_COLUMNS = ("direction_deg", "F_escape_N", "end")  # one row per direction (escape.csv)
ESCAPE_METRICS = OPTIONAL_METRICS["escape"]  # per case: F_escape_min_N, F_escape_min_direction_deg
ROW_DIRECTIONS = 36  # directions behind a row's escape metrics (sweep, compare): every 10 degrees


@dataclass(frozen=True)
class EscapeDirection:
    direction_deg: float
    F_escape_N: float  # the last load that holds (force_cap: held at the cap, so at least this)
    end: "_core.EscapeEnd"
    reason: str
    corrections: int
    newton_iterations: int

    def row(self) -> Dict[str, Any]:
        return {"direction_deg": self.direction_deg, "F_escape_N": self.F_escape_N, "end": self.end}


@dataclass(frozen=True)
class EscapePolar:
    """The escape force around the object of one solved case."""

    directions: Tuple[EscapeDirection, ...]
    F_hold_N: float  # of the grasp the continuation starts from
    time_s: float  # wall time of the continuation, all directions

    @property
    def weakest(self) -> EscapeDirection:
        return min(self.directions, key=lambda d: d.F_escape_N)

    @property
    def F_escape_min_N(self) -> float:
        return self.weakest.F_escape_N

    @property
    def F_escape_min_direction_deg(self) -> float:
        return self.weakest.direction_deg

    def metrics(self) -> Dict[str, float]:
        return {"F_escape_min_N": self.F_escape_min_N, "F_escape_min_direction_deg": self.F_escape_min_direction_deg}

    def to_json(self) -> Dict[str, Any]:
        return {**{k: json_number(v) for k, v in self.metrics().items()},
                "F_hold_N": json_number(self.F_hold_N), "time_s": self.time_s,
                "directions": [{**{k: json_number(v) if isinstance(v, float) else str(v) for k, v in d.row().items()},
                                "reason": d.reason} for d in self.directions]}


def direction_grid(count: int) -> List[float]:
    """`count` directions evenly round the circle, degrees from 0."""
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ValueError(f"directions: expected a whole number >= 1, got {count!r}")
    return [360.0 * k / count for k in range(count)]


def escape_polar(case: CaseResult, directions_deg: Sequence[float], *,
                 static_overrides: Optional[Mapping[str, Any]] = None, force_cap_N: Optional[float] = None,
                 relative_tolerance: Optional[float] = None) -> EscapePolar:
    """The escape force of the solved static `case` in each direction (degrees). Raises
    ValueError for a case that is not a static grasp (no grasp to continue from) or a
    direction that is not finite."""
    if case.model != "static" or case.built is None:
        raise ValueError("escape force: needs a case of the static model")
    if not case.success or case.q is None:
        raise ValueError(f"escape force: the case does not hold the object ({case.status}: {case.reason})")
    degrees = [float(d) for d in directions_deg]
    if not degrees:
        raise ValueError("escape force: no direction given")
    for d in degrees:
        if not math.isfinite(d):
            raise ValueError(f"escape force: a direction is not finite ({d})")
    opts = _core.EscapeOptions()
    if force_cap_N is not None:
        opts.force_cap = float(force_cap_N)
    if relative_tolerance is not None:
        opts.relative_tolerance = float(relative_tolerance)
    options = static_options(case.built, static_overrides, continuation=False)
    t0 = time.perf_counter()
    results = _core.escape_polar(case.built.model, options, case.q, [math.radians(d) for d in degrees], opts)
    wall = time.perf_counter() - t0
    out = tuple(EscapeDirection(d, float(r.escape_force), r.end, r.reason, int(r.corrections),
                                int(r.newton_iterations)) for d, r in zip(degrees, results))
    return EscapePolar(out, float(case.grasp["hold_force_N"]) if case.grasp else math.nan, wall)


def escape_cells(case: CaseResult, directions: int = ROW_DIRECTIONS) -> Dict[str, Optional[float]]:
    """A row's escape metrics (:data:`ESCAPE_METRICS`) of a solved case: over `directions`
    round the circle; None for a case that does not hold."""
    if not case.success or case.q is None or case.model != "static":
        return dict.fromkeys(ESCAPE_METRICS)
    return escape_polar(case, direction_grid(directions)).metrics()


def optional_metric_cells(case: CaseResult, columns: Sequence[str]) -> Dict[str, Optional[float]]:
    """The optional metrics among `columns` (engine.columns.OPTIONAL_METRICS) of a solved
    case: only the sets asked for run."""
    if any(c in columns for c in ESCAPE_METRICS):
        return escape_cells(case)
    return {}
