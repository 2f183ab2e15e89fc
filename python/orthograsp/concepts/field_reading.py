"""The one generic section reader: a table read by its field table (concepts/fields.py)."""
from __future__ import annotations

import math
from dataclasses import replace
from typing import Any, Dict, Mapping, Optional

from .fields import INTEGER, NUMBER, POINT, STRING, STRINGS, VEC2, Field, Section
from .reader import FieldReader

__all__ = ["read_fields", "read_field", "unit_of"]


def unit_of(f: Field, revolute: Optional[bool]) -> str:
    """The unit kind of a field's value; a (revolute, prismatic) pair picks by the joint."""
    if isinstance(f.unit, tuple):
        return f.unit[0] if revolute else f.unit[1]
    return f.unit


def read_fields(r: FieldReader, table: Mapping[str, Any], path: str, section: Section, *,
                variant: Optional[str] = None, revolute: Optional[bool] = None,
                skip: tuple = ()) -> Dict[str, Any]:
    """The section's keys checked (unknown and missing fields), then every number, integer,
    string, string list and [x, y] field it allows read in SI: name -> value, None for an
    absent field without a default. Fields of other kinds, and those in `skip`, are the
    caller's to read."""
    allowed = section.names(variant)
    r.keys(table, path, allowed, section.required(variant))
    out: Dict[str, Any] = {}
    for f in section.fields:
        if f.name not in allowed or f.name in skip:
            continue
        if f.variant_defaults:
            f = replace(f, default=f.default_for(variant))
        if f.name not in table and f.default is None:
            out[f.name] = None
            continue
        out[f.name] = read_field(r, table, path, f, revolute)
    return out


def read_field(r: FieldReader, table: Mapping[str, Any], path: str, f: Field, revolute: Optional[bool] = None,
               exponent: Optional[float] = None):
    """One field of `table` by its table entry (`exponent`: the contact exponent a contact
    stiffness's unit depends on)."""
    if f.kind == NUMBER:
        if f.maximum is not None:  # an interval, checked as one
            x = r.number(table, f.name, path, unit_of(f, revolute), default=f.default, finite=f.finite,
                         exponent=exponent)
            return _in_interval(r, f"{path}.{f.name}", f, x)
        lower_zero = f.minimum == 0
        return r.number(table, f.name, path, unit_of(f, revolute), default=f.default, finite=f.finite,
                        positive=lower_zero and f.exclusive_minimum,
                        nonnegative=lower_zero and not f.exclusive_minimum, exponent=exponent)
    if f.kind == INTEGER:
        return r.integer(table, f.name, path, default=f.default, lo=int(f.minimum), hi=int(f.maximum))
    if f.kind in (STRING, POINT):  # a point's reference is checked by the caller, who knows the points
        return r.string(table, f.name, path, f.choices or None, default=f.default)
    if f.kind == STRINGS:
        return r.strings(table, f.name, path, default=f.default)
    if f.kind == VEC2:
        return r.vec2(table, f.name, path, unit_of(f, revolute), default=f.default)
    raise ValueError(f"field {path}.{f.name}: kind {f.kind} is read by its section")


def _in_interval(r: FieldReader, path: str, f: Field, x: float) -> float:
    lo = -math.inf if f.minimum is None else f.minimum
    above = x > lo if f.exclusive_minimum else x >= lo
    below = x < f.maximum if f.exclusive_maximum else x <= f.maximum
    if not (above and below):
        raise r.error(path, f"must be in {'(' if f.exclusive_minimum else '['}{lo:g}, {f.maximum:g}"
                            f"{')' if f.exclusive_maximum else ']'}, got {x:g}")
    return x
