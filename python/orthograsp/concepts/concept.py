"""A concept: its parsed file and parameter overrides; :meth:`Concept.resolve` evaluates it
for one model kind into a :class:`~orthograsp.concepts.resolved.Resolved` in SI units."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, Mapping, Optional, Sequence

from . import limits
from .beams import read_beams
from .cables import read_cables
from .loads import read_gravity, read_loads
from .errors import ConceptError
from .expressions import check_identifier
from .interfaces import read_interfaces
from .mechanism_sections import (read_actuators, read_bodies, read_contacts, read_holds, read_inequalities,
                                 read_joints, read_shapes, read_springs)
from .reader import NO_UNITS, FieldReader
from .resolved import MODEL_KINDS, Resolved
from .rom_section import read_rom
from .section_cache import NO_CACHE
from .solve_sections import read_dynamic, read_grasp, read_roles, read_start, read_static
from .units import read_units
from .validation import validate_resolved

__all__ = ["Concept", "check_override"]


@dataclass
class Concept:
    """A parsed concept file (checked as far as :func:`load_concept` was asked to) and its
    parameter overrides. Use :meth:`resolve` for SI values of one model kind."""

    name: str
    source: str  # file path (or "exemplary (shipped)")
    data: Dict[str, Any]
    parameters: Dict[str, float]  # the file's defaults
    overrides: Dict[str, float] = field(default_factory=dict)

    # -- parameters ------------------------------------------------------------------
    def with_overrides(self, overrides: Optional[Mapping[str, Any]] = None, validate: bool = True,
                       **more: Any) -> "Concept":
        """A copy with parameter overrides (unknown names and non-numbers are errors). With
        validate=False the copy is not resolved here: the caller resolves it once, for the
        model kind it solves (orthograsp.evaluate), which validates that kind."""
        merged = dict(self.overrides)
        for key, value in {**(overrides or {}), **more}.items():
            merged[key] = check_override(self.source, key, value, self.parameters)
        c = Concept(self.name, self.source, self.data, self.parameters, merged)
        if validate:
            c.validate()
        return c

    def effective_parameters(self, kind: str) -> Dict[str, float]:
        if kind not in MODEL_KINDS:
            raise ConceptError(self.source, "", f"unknown model kind '{kind}' (static, dynamic)")
        values = dict(self.parameters)
        section = self.data.get(kind, {}) or {}
        for key, value in (section.get("parameters", {}) or {}).items():
            values[key] = float(value)  # validated at load
        values.update(self.overrides)
        return values

    def validate(self, kinds: Sequence[str] = MODEL_KINDS) -> None:
        """Resolve and check each model kind of `kinds` (see concepts/validation.py): a
        ConceptError naming the field for the first problem."""
        for kind in kinds:
            validate_resolved(self.resolve(kind))

    # -- resolution ------------------------------------------------------------------
    def resolve(self, kind: str = "static", sections: Any = NO_CACHE) -> Resolved:
        """This concept's values for model kind `kind`, in SI. `sections`: a
        :class:`~orthograsp.concepts.section_cache.SectionCache` of this concept's data and
        kind, whose sections are reused where they read nothing that changed (the same
        result as without it, bitwise)."""
        d = self.data
        src = self.source
        params = self.effective_parameters(kind)
        variables: Dict[str, float] = dict(params)
        derived = d.get("derived", {}) or {}
        rd = FieldReader(src, NO_UNITS, variables)
        rd.table(derived, "derived", required=False)
        for key, value in derived.items():
            if not check_identifier(key):
                raise rd.error(f"derived.{key}", "not a valid name")
            if key in params:
                raise rd.error(f"derived.{key}", "redefines a parameter")
            variables[key] = rd.raw_number(value, f"derived.{key}")
        # What each section reads, for `sections`. A section's inputs are the earlier results
        # whose numbers it uses; the names and types it checks there are the file's, the same
        # at every parameter value.
        seen, seen_params = sections.recorders(variables, params)
        read = sections.read

        units = read("units", (d.get("units"),), lambda: read_units(src, d.get("units")))
        r = FieldReader(src, units, seen)

        bodies = read("bodies", (units, d.get("bodies")), lambda: read_bodies(r, d.get("bodies")))
        beams = None
        if "beams" in d:  # [beams.<name>]: links, joints and springs of concepts/beams.py
            file_bodies = bodies
            beams = read("beams", (units, file_bodies), lambda: read_beams(r, d.get("beams"), file_bodies))
            bodies = beams.bodies
        point_refs = {f"{b.name}/{p}" for b in bodies.values() for p in b.points}

        def check_point(ref: str, path: str) -> None:
            if ref not in point_refs:
                raise r.error(path, f"unknown point '{ref}' (write 'body/point'; known: {', '.join(sorted(point_refs))})")

        joints = read("joints", (units,), lambda: read_joints(r, d.get("joints"), bodies, check_point))
        if beams is not None:
            file_joints = joints
            joints = read("beam_joints", (file_joints, beams),
                          lambda: beams.merged(r, "joints", file_joints, beams.joints))
        springs = read("springs", (units, joints), lambda: read_springs(r, d.get("springs", {}), joints))
        if beams is not None:
            file_springs = springs
            springs = read("beam_springs", (file_springs, beams),
                           lambda: beams.merged(r, "springs", file_springs, beams.springs))
        actuators = read("actuators", (units,),
                         lambda: read_actuators(r, d.get("actuators", {}), check_point, joints))
        shapes = read("shapes", (units,), lambda: read_shapes(r, d.get("shapes"), bodies))
        contacts = read("contacts", (units,),
                        lambda: read_contacts(r, d.get("contact_law", {}), d.get("contacts"), shapes))
        inequalities = read("inequalities", (units,),
                            lambda: read_inequalities(r, d.get("inequalities", {}), contacts, check_point))
        holds = read("holds", (units,), lambda: read_holds(r, d.get("holds", {}), joints, check_point))
        if kind == "static":
            holds = {}  # read to validate only
        start = read("start", (units,), lambda: read_start(
            r, d.get("start"), (d.get(kind) or {}).get("start") if kind == "dynamic" else None, joints))
        if beams is not None:  # the beams' joints unloaded at the start
            file_start = start
            start = read("beam_start", (file_start, beams), lambda: beams.start(file_start))
        roles = read("roles", (units,),
                     lambda: read_roles(r, d.get("roles"), seen_params, bodies, joints, contacts, actuators))
        grasp = read("grasp", (units,),
                     lambda: read_grasp(r, d.get("grasp"), contacts, shapes, roles.object))
        base_object = start.object if kind == "static" else read(
            "start_base", (units,), lambda: read_start(r, d.get("start"), None, joints)).object
        static = read("static", (units, tuple(c.exponent for c in contacts.values()), base_object),
                      lambda: read_static(r, d.get("static"), seen, contacts, base_object))
        dynamic = read("dynamic", (units,), lambda: read_dynamic(r, d.get("dynamic")))
        rc = Resolved(self.name, src, kind, params, variables, bodies, joints, springs, actuators, shapes,
                      contacts, inequalities, holds, start, roles, grasp, static, dynamic, units)
        rc.beams = beams.beams if beams is not None else {}
        rc.cables = read("cables", (units,),
                         lambda: read_cables(r, d.get("cables"), check_point))  # [cables.<name>]: concepts/cables.py
        rc.loads = read("loads", (units,),  # [loads.<name>]: concepts/loads.py
                        lambda: read_loads(r, d.get("loads"), check_point, kind))
        rc.gravity = read("gravity", (units,), lambda: read_gravity(r, d.get("gravity")))  # concepts/loads.py
        rc.interfaces = read("interfaces", (units, bodies, joints, actuators),  # concepts/interfaces.py
                             lambda: read_interfaces(r, d.get("interfaces"), bodies, joints, actuators))
        rc.rom = read("rom", (units,), lambda: read_rom(r, d.get("rom"), point_refs))  # concepts/rom_section.py
        return rc

    # -- the study section (read by concepts/study_section.py) ---------------------------
    @property
    def study(self) -> Dict[str, Any]:
        return self.data.get("study", {}) or {}


def check_override(source: str, key: str, value: Any, known: Mapping[str, float]) -> float:
    """A parameter override (a number, or a string of one) checked: a declared name, a finite
    value within the magnitude limits; errors name parameters.<key>."""
    if key not in known:
        raise ConceptError(source, f"parameters.{key}",
                           f"unknown parameter '{key}' (known: {', '.join(sorted(known))})")
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise ConceptError(source, f"parameters.{key}", f"'{value}' is not a number") from None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConceptError(source, f"parameters.{key}", f"expected a number, got {type(value).__name__}")
    if isinstance(value, int) and limits.magnitude_problem(value):  # before float(): it could overflow
        raise ConceptError(source, f"parameters.{key}", limits.magnitude_problem(value))
    value = float(value)
    if not math.isfinite(value):
        raise ConceptError(source, f"parameters.{key}", f"must be finite, got {value}")
    if limits.magnitude_problem(value):
        raise ConceptError(source, f"parameters.{key}", limits.magnitude_problem(value))
    return value
