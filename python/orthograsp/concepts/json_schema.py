"""A JSON Schema (draft 2020-12) of the concept format, generated from the field tables
(concepts/fields.py): what an editor's TOML language server needs to check and complete a
concept file as it is typed (docs/concept_schema.md says how to use it).

The schema checks shapes: types, units (in the descriptions), constant bounds, choices,
required fields and unknown keys. What needs the whole file (references between names,
expressions, the degrees of freedom, the geometry) is checked by the loader
(``orthograsp check CONCEPT``)."""
from __future__ import annotations

from typing import Any, Dict, Optional

from .fields import (INTEGER, LIST, NUMBER, NUMBER_OR_VEC2, NUMBERS, POINT, PROFILE_KEYS, SECTIONS, STRING, STRINGS,
                     TABLE, TOP_LEVEL, TOP_REQUIRED, VEC2, Field, Section, section)
from .units import DIMENSIONLESS, UNITS

__all__ = ["concept_json_schema", "SCHEMA_ID"]

SCHEMA_ID = "https://orthograsp.invalid/concept.schema.json"
_NUMBER = {"type": ["number", "string"]}  # a number, or an expression string
_NAMED = [s.path[:-len(".<name>")] for s in SECTIONS if s.path.endswith(".<name>")]


def _unit_text(unit) -> str:
    if isinstance(unit, tuple):
        return f"{_unit_text(unit[0])} (revolute) or {_unit_text(unit[1])} (prismatic)" if unit[0] != "length" \
            else f"{_unit_text(unit[0])} or {_unit_text(unit[1])} by type"
    if unit == DIMENSIONLESS:
        return "dimensionless"
    return f"[units].{unit} ({', '.join(UNITS[unit])})"


def _vec2() -> Dict[str, Any]:
    return {"type": "array", "items": dict(_NUMBER), "minItems": 2, "maxItems": 2}


# value schemas of tables that are free (name = value) rather than sections of their own
_FREE_TABLES: Dict[str, Dict[str, Any]] = {
    "bodies.<name>.points": {"type": "object", "additionalProperties": _vec2()},
    "start.joints": {"type": "object", "additionalProperties": dict(_NUMBER)},
    "start.guess": {"type": "object", "additionalProperties": dict(_NUMBER)},
    "dynamic.start.joints": {"type": "object", "additionalProperties": dict(_NUMBER)},
    "grasp.groups": {"type": "object", "minProperties": 1,
                     "additionalProperties": {"type": "array", "minItems": 1, "items": {"type": "string"}}},
    "static.parameters": {"type": "object", "additionalProperties": {"type": "number"}},
    "dynamic.parameters": {"type": "object", "additionalProperties": {"type": "number"}},
    "study.grid": {"type": "object", "minProperties": 1,
                   "additionalProperties": {"type": "array", "minItems": 1, "items": {"type": "number"}}},
    "study.series.<name>.set": {"type": "object", "additionalProperties": {"type": "number"}},
    "design.range": {"type": "object", "additionalProperties": {"type": "array", "minItems": 2, "maxItems": 2,
                                                                 "items": {"type": "number"}}},
    "design.groups": {"type": "object", "additionalProperties": {"type": "array", "items": {"type": "string"}}},
    "rom.tips": {"type": "object", "additionalProperties": {"type": "string"}},
    "springs.<name>.profile": {"type": "object", "additionalProperties": False, "minProperties": 2, "maxProperties": 2,
                               "properties": {k: {"type": "array", "minItems": 2, "items": dict(_NUMBER)}
                                              for pair in PROFILE_KEYS.values() for k, _ in pair}},
    "rom.transmission": {"type": "object", "additionalProperties": {"type": "array", "minItems": 3, "maxItems": 3,
                                                                     "items": {"type": "string"}}},
}


def _field(path: str, f: Field) -> Dict[str, Any]:
    here = f"{path}.{f.name}"
    if f.kind in (NUMBER, INTEGER):
        out: Dict[str, Any] = dict(_NUMBER) if f.kind == NUMBER else {"type": "integer"}
        if f.minimum is not None:
            out["exclusiveMinimum" if f.exclusive_minimum else "minimum"] = f.minimum
        if f.maximum is not None:
            out["exclusiveMaximum" if f.exclusive_maximum else "maximum"] = f.maximum
    elif f.kind == STRING:
        out = {"type": "string", "minLength": 1}
        if f.choices:
            out["enum"] = list(f.choices)
    elif f.kind == STRINGS:
        out = {"type": "array", "items": {"type": "string", "minLength": 1}}
    elif f.kind == POINT:
        out = {"type": "string", "pattern": "^[^/]+/[^/]+$"}
    elif f.kind == VEC2:
        out = _vec2()
    elif f.kind == NUMBER_OR_VEC2:
        out = {"anyOf": [dict(_NUMBER), _vec2()]}
    elif f.kind == NUMBERS:
        item = dict(_NUMBER)
        if f.minimum is not None:
            item["exclusiveMinimum" if f.exclusive_minimum else "minimum"] = f.minimum
        out = {"type": "array", "items": item}
    elif f.kind == LIST:
        out = {"type": "array", "items": _vec2()}
    elif f.kind == TABLE:
        if _section_path(here):
            out = _section(section(here))
        elif _section_path(f"{here}.<name>"):  # a table of named sections
            out = {"type": "object", "additionalProperties": _section(section(f"{here}.<name>"))}
        else:
            out = dict(_FREE_TABLES.get(here, {"type": "object"}))
    else:  # pragma: no cover - a kind the tables gained without a schema
        raise ValueError(f"{here}: no JSON Schema for kind {f.kind}")
    words = [f.doc] if f.doc else []
    if f.unit != DIMENSIONLESS or f.kind in (NUMBER, NUMBERS, VEC2, NUMBER_OR_VEC2):
        words.append(f"unit: {_unit_text(f.unit)}")
    if f.default is not None:
        words.append(f"default {list(f.default) if isinstance(f.default, tuple) else f.default}")
    words += [f"{variant}: default {value}" for variant, value in f.variant_defaults]
    if words:
        out["description"] = "; ".join(words)
    return out


def _section_path(path: str) -> Optional[str]:
    try:
        section(path)
        return path
    except KeyError:
        return None


def _variant(s: Section, variant: Optional[str]) -> Dict[str, Any]:
    names = s.names(variant)
    props = {f.name: _field(s.path, f) for f in s.fields if f.name in names}
    if variant is not None:
        props["type"] = dict(props["type"], const=variant)
    out: Dict[str, Any] = {"type": "object", "properties": props}
    required = list(s.required(variant))
    if variant is not None and variant != s.field("type").default:  # a type with a default may be left out
        required = ["type"] + [n for n in required if n != "type"]
    if required:
        out["required"] = required
    if s.closed:
        out["additionalProperties"] = False
    return out


def _section(s: Section) -> Dict[str, Any]:
    if s.path == "parameters":
        return {"type": "object", "additionalProperties": {"type": "number"}, "description": s.doc}
    if s.path == "derived":
        return {"type": "object", "additionalProperties": dict(_NUMBER), "description": s.doc}
    if s.variants:
        if s.field("type").required:
            return {"type": "object", "required": ["type"], "anyOf": [_variant(s, v) for v in s.variants]}
        return {"type": "object", "anyOf": [_variant(s, v) for v in s.variants]}
    return _variant(s, None)


def _top(name: str) -> Dict[str, Any]:
    if name in _NAMED:
        each = _section(section(f"{name}.<name>"))
        if name == "bodies":  # ground is the fixed body: no mass, no com
            ground = {k: v for k, v in each.items() if k != "required"}
            ground["properties"] = {k: v for k, v in each["properties"].items()
                                    if k in ("points", "outline", "role", "colour")}
            return {"type": "object", "properties": {"ground": ground}, "additionalProperties": each}
        return {"type": "object", "additionalProperties": each}
    return _section(section(name))


def concept_json_schema() -> Dict[str, Any]:
    """The JSON Schema of a concept file (as parsed TOML)."""
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": SCHEMA_ID,
            "title": "orthograsp concept file (schema version 1)",
            "description": "docs/concept_schema.md; generated by `orthograsp schema --json`",
            "type": "object", "properties": {name: _top(name) for name in TOP_LEVEL},
            "required": list(TOP_REQUIRED), "additionalProperties": False}
