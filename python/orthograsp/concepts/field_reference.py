"""The field reference of docs/concept_schema.md, generated from the field tables.

``python -m orthograsp.concepts.field_reference docs/concept_schema.md`` rewrites the part
of that page between its two markers; a test checks that the page and the tables agree."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import List

from .fields import REMOVED, SECTIONS, TOP_LEVEL, TOP_REQUIRED, Field, Section
from .units import DIMENSIONLESS

__all__ = ["field_reference", "BEGIN", "END", "update_page"]

BEGIN = "<!-- field reference: generated from python/orthograsp/concepts/fields.py; do not edit -->"
END = "<!-- end of the field reference -->"


def _unit(f: Field) -> str:
    if isinstance(f.unit, tuple):
        return f"{f.unit[0]} / {f.unit[1]}"
    return "" if f.unit == DIMENSIONLESS else f.unit


def _bounds(f: Field) -> str:
    parts = []
    if f.minimum is not None:
        parts.append(f"{'>' if f.exclusive_minimum else '>='} {f.minimum:g}")
    if f.maximum is not None:
        parts.append(f"{'<' if f.exclusive_maximum else '<='} {f.maximum:g}")
    if f.choices:
        parts.append(" \\| ".join(f"`{c}`" for c in f.choices))
    if not f.finite:
        parts.append("may be ±inf")
    return ", ".join(parts)


def _default(f: Field) -> str:
    if f.default is None:
        return ""
    text = f"`{list(f.default) if isinstance(f.default, tuple) else f.default}`"
    return text + "".join(f"; {variant}: `{value}`" for variant, value in f.variant_defaults)


def _section(s: Section) -> List[str]:
    lines = [f"#### `[{s.path}]`", ""]
    if not s.fields:
        return lines + [f"{s.doc} (any names).", ""]
    lines += ["| field | kind | unit | bounds / choices | default | required | note |", "|---|---|---|---|---|---|---|"]
    for f in s.fields:
        only = [v for v, names in (s.variants or {}).items() if f.name in names]
        note = f.doc + (f" (type {', '.join(only)})" if s.variants and len(only) < len(s.variants) else "")
        lines.append(f"| `{f.name}` | {f.kind} | {_unit(f)} | {_bounds(f)} | {_default(f)} | "
                     f"{'yes' if f.required else ''} | {note.strip()} |")
    if not s.closed:
        lines.append("")
        lines.append("Other names are allowed.")
    return lines + [""]


def field_reference() -> str:
    """The markdown of the field reference (between the markers)."""
    lines = ["Sections: " + ", ".join(f"`[{n}]`" + (" (required)" if n in TOP_REQUIRED else "") for n in TOP_LEVEL)
             + ". `<name>` stands for any table name. Units: the kind of `[units]` the value is in "
               "(a / b: by the joint's type, revolute / prismatic).", ""]
    for s in SECTIONS:
        lines += _section(s)
    lines += ["Removed or renamed fields (the loader names the replacement):", ""]
    lines += [f"* `{path}`: {message}" for path, message in REMOVED.items()]
    return "\n".join(lines)


def update_page(text: str) -> str:
    """text with its field reference (between BEGIN and END) regenerated."""
    head, sep, rest = text.partition(BEGIN)
    if not sep:
        raise ValueError(f"the page has no line {BEGIN!r}")
    _, sep, tail = rest.partition(END)
    if not sep:
        raise ValueError(f"the page has no line {END!r}")
    return f"{head}{BEGIN}\n{field_reference()}\n{END}{tail}"


if __name__ == "__main__":  # pragma: no cover
    page = Path(sys.argv[1])
    page.write_text(update_page(page.read_text(encoding="utf-8")), encoding="utf-8")
