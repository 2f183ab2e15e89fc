"""The frictionless static escape force of a solved grasp, per direction of an in-plane pull.

From the static solve's selected grasp, a force F on the object's centre of mass along a
direction (degrees counter-clockwise from the world +x axis: 90 pulls along +y) is raised
quasi-statically and the equilibrium followed in F by the kernel's continuation
(``_core.escape_polar``: tangent predictor, Newton corrector, bisection at the end; see
docs/holding.md) until the grasp stops holding: a fold of the path or a required group
losing its last contact. What ended it is the kernel's ``EscapeEnd`` (a StrEnum: ``fold``,
``contacts_lost``, ``force_cap``, ``not_held``, ``step_limit``, ``unconfirmed``). A fold is
reported only once a warm static solve beyond it finds no held state nearby; an end that is
not located (``step_limit``) or not confirmed (``unconfirmed``) has no escape force, only the
last load seen to hold.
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
           "escape_polar", "escape_cells", "optional_metric_cells", "EscapeEnd", "WITHHELD_ENDS"]

EscapeEnd = _core.EscapeEnd
ESCAPE_COLUMNS = ("direction_deg", "F_escape_N", "end")  # one row per direction (escape.csv)
ESCAPE_METRICS = OPTIONAL_METRICS["escape"]  # per case: F_escape_min_N, F_escape_min_direction_deg
ROW_DIRECTIONS = 36  # directions behind a row's escape metrics (sweep, compare): every 10 degrees


WITHHELD_ENDS = (EscapeEnd.STEP_LIMIT, EscapeEnd.UNCONFIRMED)  # ends with no escape force


@dataclass(frozen=True)
class EscapeDirection:
    direction_deg: float
    # The last load that holds (force_cap: held at the cap, so at least this); None where the
    # end is withheld (WITHHELD_ENDS): not located, or not confirmed.
    F_escape_N: Optional[float]
    end: "_core.EscapeEnd"
    reason: str
    corrections: int
    newton_iterations: int
    F_held_N: float = math.nan  # the last load seen to hold, also where the end is withheld

    def row(self) -> Dict[str, Any]:
        return {"direction_deg": self.direction_deg, "F_escape_N": self.F_escape_N, "end": self.end}


@dataclass(frozen=True)
class EscapePolar:
    """The escape force around the object of one solved case."""

    directions: Tuple[EscapeDirection, ...]
    F_hold_N: float  # of the grasp the continuation starts from
    time_s: float  # wall time of the continuation, all directions

    @property
    def located_weakest(self) -> Optional[EscapeDirection]:
        """The weakest direction among those with an escape force (None: none has one)."""
        located = [d for d in self.directions if d.F_escape_N is not None]
        return min(located, key=lambda d: d.F_escape_N) if located else None

    @property
    def withheld_because(self) -> Optional[str]:
        """Why the polar's smallest escape force is withheld, None when it stands. A withheld
        direction holds at least to its last load seen to hold, so the smallest located force
        stands when every withheld direction held beyond it; otherwise the smallest might be
        in a withheld direction."""
        w = self.located_weakest
        below = [d for d in self.directions if d.F_escape_N is None and (w is None or d.F_held_N < w.F_escape_N)]
        if not below:
            return None if w is not None else "no direction has an escape force"
        d = below[0]
        return (f"the end at {d.direction_deg:g} deg is {d.end} after holding to {d.F_held_N:.4g} N, below the "
                f"smallest escape force located" + (f" ({w.F_escape_N:.4g} N)" if w is not None else ""))

    @property
    def weakest(self) -> Optional[EscapeDirection]:
        """The weakest direction, None when the smallest escape force is withheld."""
        return None if self.withheld_because else self.located_weakest

    @property
    def F_escape_min_N(self) -> Optional[float]:
        w = self.weakest
        return None if w is None else w.F_escape_N

    @property
    def F_escape_min_direction_deg(self) -> Optional[float]:
        w = self.weakest
        return None if w is None else w.direction_deg

    def metrics(self) -> Dict[str, Optional[float]]:
        return {"F_escape_min_N": self.F_escape_min_N, "F_escape_min_direction_deg": self.F_escape_min_direction_deg}

    def to_json(self) -> Dict[str, Any]:
        why = self.withheld_because
        return {**{k: json_number(v) for k, v in self.metrics().items()},
                **({"F_escape_min_withheld_because": why} if why else {}),
                "F_hold_N": json_number(self.F_hold_N), "time_s": self.time_s,
                "directions": [{"direction_deg": d.direction_deg, "F_escape_N": json_number(d.F_escape_N),
                                "end": str(d.end), "reason": d.reason,
                                **({"F_held_N": json_number(d.F_held_N)} if d.F_escape_N is None else {})}
                               for d in self.directions]}


def direction_grid(count: int) -> List[float]:
    """`count` directions evenly round the circle, degrees from 0."""
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ValueError(f"directions: expected a whole number >= 1, got {count!r}")
    return [360.0 * k / count for k in range(count)]


def escape_polar(case: CaseResult, directions_deg: Sequence[float], *,
                 static_overrides: Optional[Mapping[str, Any]] = None, force_cap_N: Optional[float] = None,
                 relative_tolerance: Optional[float] = None, confirm_iterations: Optional[int] = None) -> EscapePolar:
    """The escape force of the solved static `case` in each direction (degrees). Raises
    ValueError for a case that is not a static grasp (no grasp to continue from) or a
    direction that is not finite. `confirm_iterations`: of the warm solve that confirms a
    fold (the kernel's default when None)."""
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
    if confirm_iterations is not None:
        opts.confirm_iterations = int(confirm_iterations)
    options = static_options(case.built, static_overrides, continuation=False)
    t0 = time.perf_counter()
    results = _core.escape_polar(case.built.model, options, case.q, [math.radians(d) for d in degrees], opts)
    wall = time.perf_counter() - t0
    out = tuple(EscapeDirection(d, None if r.end in WITHHELD_ENDS else float(r.escape_force), r.end, r.reason,
                                int(r.corrections), int(r.newton_iterations), float(r.held_force))
                for d, r in zip(degrees, results))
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
