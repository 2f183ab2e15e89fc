"""A joint spring's characteristic other than linear: a measured table (`profile`) or an
expression of the joint's coordinate (`torque` on a revolute joint, `force` on a prismatic
one), read into one table of (coordinate, resisting torque or force) in SI and the joint's
reported convention. The kernel interpolates the table by PCHIP (cpp/include/orthograsp/
spring_curve.hpp); an expression is tabulated densely enough that the interpolant is
within TABULATION_TOLERANCE of it, relative, at the quarter points of every interval
(measured, not assumed), over its range plus TABULATION_MARGIN each side
(docs/joint_characteristics.md).
"""
from __future__ import annotations

import ast
import math
from collections import ChainMap
from dataclasses import dataclass
from typing import Any, Mapping, Optional, Tuple

from . import limits
from .expressions import ExpressionError, evaluate
from .fields import EXPRESSION_FIELD, PROFILE_KEYS

__all__ = ["SpringTable", "read_spring_table", "EXPRESSION_COORDINATE",
           "TABULATION_TOLERANCE", "TABULATION_FLOOR", "TABULATION_MARGIN", "TABULATION_POINTS"]

EXPRESSION_COORDINATE = "q"  # the joint's reported coordinate inside the expression, in the file's unit
# The tabulated interpolant's error at each check point, relative to the torque there (or
# to TABULATION_FLOOR of the table's largest |torque|, where the torque is smaller: near a
# zero crossing); the table doubles from the first count until every check point meets it.
TABULATION_TOLERANCE = 1e-6
TABULATION_FLOOR = 1e-3
TABULATION_MARGIN = 0.1  # of the range's span, tabulated beyond each end
TABULATION_POINTS = (33, 4097)  # the first and the largest number of knots


@dataclass(frozen=True)
class SpringTable:
    """A spring's characteristic in SI, the joint's reported convention: the resisting
    force (positive resists an increase of the coordinate) at strictly increasing
    coordinates; `tabulation_error`: an expression's measured interpolation error (SI)."""

    coordinate: Tuple[float, ...]
    force: Tuple[float, ...]
    tabulation_error: float = 0.0


def read_spring_table(r: Any, st: Mapping[str, Any], path: str, joint: Any,
                      range_si: Optional[Tuple[float, float]]) -> Optional[SpringTable]:
    """The `profile` or the expression of spring table `st` (None: neither; a linear spring).
    r: the concept's field reader; joint: the RJoint; range_si: the `range` field in SI."""
    expression_key = EXPRESSION_FIELD[joint.type]
    other = EXPRESSION_FIELD["prismatic" if joint.type == "revolute" else "revolute"]
    if other in st:
        raise r.error(f"{path}.{other}", f"a {joint.type} joint's spring gives '{expression_key}', not '{other}'")
    given = [k for k in ("stiffness", "profile", expression_key) if k in st]
    if len(given) > 1:
        raise r.error(f"{path}.{given[1]}", f"both '{given[0]}' and '{given[1]}' given: a spring has one "
                                            "characteristic (stiffness, profile or " + expression_key + ")")
    if not given:
        raise r.error(f"{path}.stiffness", f"missing field (give stiffness, profile or {expression_key})")
    if given[0] == "stiffness":
        if range_si is not None:
            raise r.error(f"{path}.range", f"only an expression ({expression_key}) is tabulated over a range")
        return None
    if "rest" in st:
        raise r.error(f"{path}.rest", f"the rest value is a linear spring's: the {given[0]} gives the torque at "
                                      "every coordinate")
    if given[0] == "profile":
        if range_si is not None:
            raise r.error(f"{path}.range", f"only an expression ({expression_key}) is tabulated over a range")
        return _read_profile(r, st["profile"], f"{path}.profile", joint.type)
    return _tabulate(r, st[expression_key], f"{path}.{expression_key}", joint, range_si)


def _require_unit(r: Any, kind: str, path: str) -> None:
    if not r.units.declares(kind):
        raise r.error(f"units.{kind}", f"missing field: {path} needs a {kind} unit")


def _read_profile(r: Any, table: Any, path: str, joint_type: str) -> SpringTable:
    (x_key, x_kind), (y_key, y_kind) = PROFILE_KEYS[joint_type]
    table = r.table(table, path)
    r.keys(table, path, (x_key, y_key), (x_key, y_key))
    _require_unit(r, y_kind, f"{path}.{y_key}")
    xs = _numbers(r, table[x_key], f"{path}.{x_key}", x_kind)
    ys = _numbers(r, table[y_key], f"{path}.{y_key}", y_kind)
    if len(xs) < 2:
        raise r.error(f"{path}.{x_key}", f"needs at least 2 points, got {len(xs)}")
    if len(ys) != len(xs):
        raise r.error(f"{path}.{y_key}", f"{len(ys)} values, but {x_key} has {len(xs)}: one {y_key} per {x_key}")
    for i in range(1, len(xs)):
        if not xs[i] > xs[i - 1]:
            raise r.error(f"{path}.{x_key}[{i}]", f"must be above {x_key}[{i - 1}] (the {x_key}s increase strictly), "
                                                  f"got {table[x_key][i]!r} after {table[x_key][i - 1]!r}")
    return SpringTable(tuple(xs), tuple(ys))


def _numbers(r: Any, value: Any, path: str, kind: str) -> list:
    if not isinstance(value, list):
        raise r.error(path, "expected a list of numbers")
    out = []
    for i, v in enumerate(value):
        x = r.raw_number(v, f"{path}[{i}]")
        if not math.isfinite(x):
            raise r.error(f"{path}[{i}]", f"must be finite, got {x}")
        out.append(r.bounded(f"{path}[{i}]", r.finite(f"{path}[{i}]", lambda: x * r.units.factor(kind)), kind))
    return out


def _tabulate(r: Any, text: Any, path: str, joint: Any, range_si: Optional[Tuple[float, float]]) -> SpringTable:
    (_, x_kind), (_, y_kind) = PROFILE_KEYS[joint.type]
    if not isinstance(text, str) or not text.strip():
        raise r.error(path, f"expected an expression string of {EXPRESSION_COORDINATE} (the joint's coordinate)")
    _require_unit(r, y_kind, path)
    if EXPRESSION_COORDINATE in r.variables:
        raise r.error(path, f"'{EXPRESSION_COORDINATE}' is the joint's coordinate here, but a parameter or derived "
                            "value has that name")
    lo, hi = range_si if range_si is not None else (joint.lower, joint.upper)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise r.error(path.rsplit(".", 1)[0] + ".range",
                      f"joint '{joint.name}' has no {'lower' if not math.isfinite(lo) else 'upper'} limit: give "
                      f"range = [lo, hi] to tabulate the {path.rsplit('.', 1)[1]} over")
    x_unit, y_unit = r.units.factor(x_kind), r.units.factor(y_kind)
    margin = TABULATION_MARGIN * (hi - lo)
    a, b = lo - margin, hi + margin

    env: dict = {}

    def at(x_si: float) -> float:
        env[EXPRESSION_COORDINATE] = x_si / x_unit
        try:
            y = evaluate(text, env)
        except ExpressionError as exc:
            raise r.error(path, f"{exc} (at {EXPRESSION_COORDINATE} = {x_si / x_unit:g})") from None
        problem = limits.magnitude_problem(y) or ("" if math.isfinite(y) else f"is {y}")
        if problem:
            raise r.error(path, f"{problem} at {EXPRESSION_COORDINATE} = {x_si / x_unit:g}")
        return y * y_unit

    try:  # the first evaluation reports a text that does not parse, or an unknown name
        evaluate(text, ChainMap({EXPRESSION_COORDINATE: a / x_unit}, r.variables))
    except ExpressionError as exc:
        raise r.error(path, f"{exc} (at {EXPRESSION_COORDINATE} = {a / x_unit:g})") from None
    env.update(_named_variables(text, r.variables))

    from .. import _core  # the kernel's interpolant, to measure its error

    # Knots and check points on one fine grid (index k of `fine`): a point evaluated on one
    # pass is looked up on the next (a pass's knots are the last one's knots and midpoints).
    n, n_max = TABULATION_POINTS
    fine = 4 * (n_max - 1)
    seen: dict = {}

    def value(k: int):
        if k not in seen:
            seen[k] = at(a + (b - a) * k / fine)
        return seen[k]

    while True:
        step = fine // (n - 1)
        xs = [a + (b - a) * (i * step) / fine for i in range(n)]
        ys = [value(i * step) for i in range(n)]
        ks = [i * step + j * step // 4 for i in range(n - 1) for j in (1, 2, 3)]
        checks = [a + (b - a) * k / fine for k in ks]
        exact = [float(value(k)) for k in ks]
        curve = _core.SpringCurve(xs, [float(y) for y in ys])
        floor = TABULATION_FLOOR * max(abs(float(y)) for y in ys)
        errors = [abs(u - v) for u, v in zip(curve.force(checks), exact)]
        relative = max(e / max(abs(v), floor) if e else 0.0 for e, v in zip(errors, exact))
        if relative <= TABULATION_TOLERANCE:
            return SpringTable(tuple(xs), tuple(ys), max(errors))
        if n >= n_max:
            raise r.error(path, f"the expression varies too fast to tabulate: {n} points over "
                                f"[{a / x_unit:g}, {b / x_unit:g}] still leave an interpolation error of "
                                f"{relative:.2g} of the torque (at most {TABULATION_TOLERANCE:g})")
        n = 2 * n - 1


def _named_variables(text: str, variables: Mapping[str, Any]) -> dict:
    """The variables an expression (already parsed once by evaluate) names, looked up
    through `variables` so that a section cache records the reads."""
    names = {n.id for n in ast.walk(ast.parse(text.strip(), mode="eval")) if isinstance(n, ast.Name)}
    return {n: variables[n] for n in sorted(names) if n != EXPRESSION_COORDINATE and n in variables}
