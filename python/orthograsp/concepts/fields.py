"""The concept format as tables: one table of fields per section, the top-level sections,
and the removed or renamed fields.

A :class:`Field` says what a field holds (its kind), the unit kind of its value, its
bounds, its default and whether it is required. The section readers read the fields
through :func:`orthograsp.concepts.field_reading.read_fields` (sub-tables and lists of
other shapes, the TABLE and LIST kinds, by the section that knows their keys); the JSON Schema
(:mod:`orthograsp.concepts.json_schema`) and the field reference test of
docs/concept_schema.md read the same tables.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple, Union

from . import limits
from .multistart_modes import MULTISTART_MODE_NAMES
from .units import CONTACT_STIFFNESS, DIMENSIONLESS, OPTIONAL_UNITS, UNITS

__all__ = ["Field", "Section", "SECTIONS", "TOP_LEVEL", "TOP_REQUIRED", "REMOVED", "check_removed", "section", "JOINT_UNITS",
           "LAWS", "PROFILES", "LOAD_AXES", "BODY_ROLES", "PROFILE_KEYS", "EXPRESSION_FIELD", "ACTUATOR_KINDS",
           "SHAPE_TYPES", "CONVEX_SHAPE_TYPES"]

BODY_ROLES = ("hand", "orthosis", "object", "ground")
LAWS = ("hertz", "hunt_crossley", "lankarani_nikravesh", "flores", "gonthier", "zhiying_qishao")
PROFILES = ("constant", "linear", "smooth")
LOAD_AXES = ("world", "body")
# [actuators.<name>] type: a pressure on an area (the default), a force between two points, a
# torque on a revolute joint, a prescribed joint coordinate (docs/actuators.md)
ACTUATOR_KINDS = ("pressure", "force", "torque", "motion")

# A spring's profile by joint type: its (coordinate key, unit kind), (force key, unit kind);
# and the field of a spring's expression (concepts/spring_profiles.py).
PROFILE_KEYS = {"revolute": (("angle", "angle"), ("torque", "torque")),
                "prismatic": (("position", "length"), ("force", "force"))}
EXPRESSION_FIELD = {"revolute": "torque", "prismatic": "force"}
SHAPE_TYPES = ("circle", "segment", "ellipse", "polygon")
CONVEX_SHAPE_TYPES = ("circle", "ellipse", "polygon")  # what a contact's `shape` may name
# A polygon's corner is a left turn when cross(in, out) > this x perimeter^2 (the kernel's
# Model build applies the same bound).
POLYGON_TURN_TOLERANCE = 1e-12

# A unit that depends on the joint a field belongs to: (revolute joint's, prismatic joint's).
JointUnit = Tuple[str, str]
JOINT_UNITS: Dict[str, JointUnit] = {
    "coordinate": ("angle", "length"),
    "stiffness": ("torsional_stiffness", "linear_stiffness"),
    "damping": ("torsional_damping", "linear_damping"),
}

# value kinds
NUMBER = "number"  # a number or an expression string
INTEGER = "integer"
STRING = "string"
STRINGS = "strings"  # a list of strings
VEC2 = "vec2"  # [x, y], numbers or expressions
POINT = "point"  # "body/point"
TABLE = "table"  # a sub-table (its own section, or a free table)
NUMBERS = "numbers"  # a list of numbers or expressions
LIST = "list"  # a list of some other shape (described in `doc`)
NUMBER_OR_VEC2 = "number or vec2"  # a hold's target: [x, y] (body hold) or a joint value


@dataclass(frozen=True)
class Field:
    """One field of a section."""

    name: str
    kind: str
    unit: Union[str, JointUnit] = DIMENSIONLESS  # unit kind of the value (UNITS key), "1", or by joint type
    minimum: Optional[float] = None
    exclusive_minimum: bool = False  # minimum itself excluded (> rather than >=)
    maximum: Optional[float] = None
    exclusive_maximum: bool = False  # maximum itself excluded (< rather than <=)
    default: Any = None  # None: no default (absent means "not set", or it is required)
    required: bool = False
    choices: Tuple[str, ...] = ()
    finite: bool = True  # False: +-inf allowed (open bounds)
    doc: str = ""
    variant_defaults: Tuple[Tuple[str, Any], ...] = ()  # (type, default) where a type's differs

    def default_for(self, variant: Optional[str]) -> Any:
        """The default of the field for the section's `type` = variant."""
        return dict(self.variant_defaults).get(variant, self.default)


@dataclass(frozen=True)
class Section:
    """The fields of one table. `path` names it as errors do ("joints.<name>" for each
    named table); `closed`: unknown keys are errors; `variants`: by the value of `type`,
    the names of the fields that type allows."""

    path: str
    fields: Tuple[Field, ...]
    closed: bool = True
    variants: Optional[Mapping[str, Tuple[str, ...]]] = None
    doc: str = ""

    def names(self, variant: Optional[str] = None) -> Tuple[str, ...]:
        if variant is not None and self.variants:
            return self.variants[variant]
        return tuple(f.name for f in self.fields)

    def required(self, variant: Optional[str] = None) -> Tuple[str, ...]:
        allowed = self.names(variant)
        return tuple(f.name for f in self.fields if f.required and f.name in allowed)

    def field(self, name: str) -> Field:
        return next(f for f in self.fields if f.name == name)


def _law_fields(required_stiffness: bool = False) -> Tuple[Field, ...]:
    return (Field("law", STRING, choices=LAWS, default="hertz"),
            Field("stiffness", NUMBER, CONTACT_STIFFNESS, minimum=0, exclusive_minimum=True, doc="K_c"),
            Field("exponent", NUMBER, minimum=0, exclusive_minimum=True, maximum=limits.MAX_CONTACT_EXPONENT,
                  default=1.5, doc="n"),
            Field("restitution", NUMBER, minimum=0, exclusive_minimum=True, maximum=1, default=1.0),
            Field("onset_velocity_floor", NUMBER, "velocity", minimum=0, exclusive_minimum=True, default=0.01),
            Field("friction", NUMBER, minimum=0, default=0.0, doc="dynamic model only"),
            Field("transition_velocity", NUMBER, "velocity", minimum=0, exclusive_minimum=True, default=0.01))


_RAMP = (Field("dynamic_profile", STRING, choices=PROFILES, default="constant"),
         Field("ramp_start", NUMBER, "time", default=0.0),
         Field("ramp_end", NUMBER, "time", default=0.0))

SECTIONS: Tuple[Section, ...] = (
    Section("concept", (Field("name", STRING, required=True), Field("schema_version", INTEGER, required=True,
                                                                    minimum=1, maximum=1),
                        Field("description", STRING))),
    Section("units", tuple(Field(kind, STRING, required=kind not in OPTIONAL_UNITS, choices=tuple(units),
                                 doc="only with [gravity]" if kind == "acceleration" else
                                 "only with a beam's density" if kind == "density" else
                                 "only with a torque: a load's moment, a spring's torque, a torque actuator"
                                 if kind == "torque" else "")
                           for kind, units in UNITS.items())),
    Section("parameters", (), closed=False, doc="name = number"),
    Section("derived", (), closed=False, doc="name = number or expression"),
    Section("bodies.<name>", (
        Field("mass", NUMBER, "mass", minimum=0, exclusive_minimum=True, required=True, doc="not for ground"),
        Field("inertia", NUMBER, "inertia", minimum=0, exclusive_minimum=True, doc="about the com; or length"),
        Field("length", NUMBER, "length", minimum=0, exclusive_minimum=True, doc="inertia m*l^2/12"),
        Field("com", VEC2, "length", required=True, doc="not for ground"),
        Field("points", TABLE, "length", doc="name = [x, y]"),
        Field("outline", LIST, "length", doc="[[x, y], ...]"),
        Field("role", STRING, choices=BODY_ROLES),
        Field("colour", STRING, doc="#rrggbb"))),
    Section("joints.<name>", (
        Field("type", STRING, required=True, choices=("revolute", "prismatic")),
        Field("a", POINT, required=True), Field("b", POINT, required=True),
        Field("sign", NUMBER, default=1.0, doc="1 or -1"),
        Field("zero", NUMBER, JOINT_UNITS["coordinate"], default=0.0),
        Field("lower", NUMBER, JOINT_UNITS["coordinate"], finite=False, default=-math.inf),
        Field("upper", NUMBER, JOINT_UNITS["coordinate"], finite=False, default=math.inf),
        Field("stop_stiffness", NUMBER, JOINT_UNITS["stiffness"], minimum=0,
              doc="dynamic model; absent on a limited joint: 100 N*m/rad (revolute), 1e6 N/m (prismatic)"),
        Field("stop_damping", NUMBER, JOINT_UNITS["damping"], minimum=0,
              doc="absent: 0, or with the default stop 0.05 N*m*s/rad (revolute), 50 N*s/m (prismatic)"),
        Field("axis", VEC2, default=(1.0, 0.0), doc="prismatic only"),
        Field("angle", NUMBER, "angle", default=0.0, doc="prismatic only")),
        variants={"revolute": ("type", "a", "b", "sign", "zero", "lower", "upper", "stop_stiffness", "stop_damping"),
                  "prismatic": ("type", "a", "b", "sign", "zero", "lower", "upper", "stop_stiffness", "stop_damping",
                                "axis", "angle")}),
    Section("springs.<name>", (
        Field("joint", STRING, required=True),
        Field("stiffness", NUMBER, JOINT_UNITS["stiffness"], minimum=0,
              doc="a linear spring; or give profile, or torque / force"),
        Field("rest", NUMBER, JOINT_UNITS["coordinate"], default=0.0, doc="a linear spring's"),
        Field("damping", NUMBER, JOINT_UNITS["damping"], minimum=0, default=0.0),
        Field("profile", TABLE, doc="revolute: { angle = [...], torque = [...] } (angle, torque units); "
                                    "prismatic: { position = [...], force = [...] } (length, force units): the "
                                    "resisting torque or force at increasing coordinates, interpolated by PCHIP"),
        Field("torque", STRING, doc="revolute: the resisting torque (torque unit), an expression of q (the joint's "
                                    "coordinate, angle unit) and the parameters"),
        Field("force", STRING, doc="prismatic: the resisting force (force unit), an expression of q (length unit)"),
        Field("range", NUMBERS, JOINT_UNITS["coordinate"], doc="[lo, hi] an expression is tabulated over "
                                                               "(+10 % each side); default: the joint's limits")),
        doc="a joint's spring-damper: linear (stiffness, rest), a measured profile, or an expression"),
    Section("actuators.<name>", (
        Field("type", STRING, choices=ACTUATOR_KINDS, default="pressure"),
        Field("a", POINT, required=True), Field("b", POINT, required=True),
        Field("bore", NUMBER, "length", minimum=0, exclusive_minimum=True, doc="or area"),
        Field("area", NUMBER, minimum=0, exclusive_minimum=True, doc="length^2; or bore"),
        Field("pressure", NUMBER, "pressure", minimum=0, required=True),
        Field("force", NUMBER, "force", required=True, doc="> 0 pushes a and b apart"),
        Field("joint", STRING, required=True, doc="torque: revolute; motion: revolute or prismatic"),
        Field("torque", NUMBER, "torque", required=True, doc="in the joint's reported positive sense"),
        Field("position", NUMBER, JOINT_UNITS["coordinate"], required=True,
              doc="the joint's reported coordinate the motion ends at"),
        _RAMP[0],
        Field("ramp_start", NUMBER, "time", default=0.0, doc="motion: where it leaves its start value"),
        Field("ramp_end", NUMBER, "time", default=0.0, variant_defaults=(("motion", 0.1),),
              doc="motion: where it reaches position (C1 smoothstep)")),
        variants={"pressure": ("type", "a", "b", "bore", "area", "pressure", "dynamic_profile", "ramp_start",
                               "ramp_end"),
                  "force": ("type", "a", "b", "force", "dynamic_profile", "ramp_start", "ramp_end"),
                  "torque": ("type", "joint", "torque", "dynamic_profile", "ramp_start", "ramp_end"),
                  "motion": ("type", "joint", "position", "ramp_start", "ramp_end")}),
    Section("cables.<name>", (
        Field("path", STRINGS, required=True, doc=">= 2 body/point"),
        Field("tension", NUMBER, "force", minimum=0, required=True)) + _RAMP),
    Section("loads.<name>", (
        Field("point", POINT, required=True, doc="body/point the force acts at"),
        Field("force", VEC2, "force", required=True, doc="[Fx, Fy] in `axes`"),
        Field("moment", NUMBER, "torque", default=0.0, doc="on the point's body, counter-clockwise"),
        Field("axes", STRING, choices=LOAD_AXES, default="world", doc="body: turns with the body (dynamic only)"))
        + _RAMP, doc="an external load; the dynamic profile ramps it from 0 to its value"),
    Section("gravity", (Field("vector", VEC2, "acceleration", required=True, doc="[gx, gy], world axes"),),
            doc="every body's weight at its centre of mass"),
    Section("beams.<name>", (
        Field("base", POINT, required=True, doc="body/point the beam is clamped at"),
        Field("end", POINT, doc="body/point the end is pinned to (a closed loop); absent: a free end"),
        Field("angle", NUMBER, "angle", default=0.0, doc="the unloaded beam's direction in the base body's axes"),
        Field("length", NUMBER, "length", minimum=0, exclusive_minimum=True, required=True),
        Field("E", NUMBER, "pressure", minimum=0, exclusive_minimum=True, required=True, doc="Young's modulus"),
        Field("I", NUMBER, minimum=0, exclusive_minimum=True, doc="length^4; or width and thickness"),
        Field("width", NUMBER, "length", minimum=0, exclusive_minimum=True, doc="rectangle: I = width thickness^3/12"),
        Field("thickness", NUMBER, "length", minimum=0, exclusive_minimum=True, doc="in the plane of bending"),
        Field("segments", INTEGER, minimum=1, maximum=limits.MAX_BEAM_SEGMENTS, default=1,
              doc="1: Howell's 1R model; more: joints at the Gauss-Legendre points"),
        Field("mass", NUMBER, "mass", minimum=0, exclusive_minimum=True, doc="the beam's; or density"),
        Field("density", NUMBER, "density", minimum=0, exclusive_minimum=True,
              doc="with width and thickness; absent, and no mass: 7850 kg/m^3 (spring steel)"),
        Field("damping", NUMBER, "torsional_damping", minimum=0, default=0.0, doc="each joint's (dynamic model)"),
        Field("role", STRING, choices=BODY_ROLES), Field("colour", STRING, doc="#rrggbb")),
        doc="a slender beam as a pseudo-rigid-body chain of links, joints and springs (docs/compliant_members.md)"),
    Section("shapes.<name>", (
        Field("type", STRING, required=True, choices=SHAPE_TYPES),
        Field("body", STRING, required=True),
        Field("centre", VEC2, "length", required=True), Field("radius", NUMBER, "length", minimum=0,
                                                              exclusive_minimum=True, required=True),
        Field("semi_axes", VEC2, "length", required=True, doc="[a, b], each > 0"),
        Field("angle", NUMBER, "angle", default=0.0, doc="of the a axis in the body frame"),
        Field("a", VEC2, "length", required=True), Field("b", VEC2, "length", required=True),
        Field("vertices", LIST, "length", required=True,
              doc="[[x, y], ...]: >= 3, convex, counter-clockwise, in the body frame"),
        Field("corner_radius", NUMBER, "length", minimum=0, default=0.0,
              doc="the polygon grown by a disc of this radius (rounded corners)")),
        variants={"circle": ("type", "body", "centre", "radius"), "segment": ("type", "body", "a", "b"),
                  "ellipse": ("type", "body", "centre", "semi_axes", "angle"),
                  "polygon": ("type", "body", "vertices", "corner_radius")}),
    Section("contact_law", _law_fields()),
    Section("contacts.<name>", (Field("circle", STRING, doc="a circle; or `shape`"),
                                Field("shape", STRING, doc="a circle, an ellipse or a polygon; or `circle`"),
                                Field("segment", STRING, doc="on another body; or `pad`"),
                                Field("pad", STRING, doc="a circle on another body; or `segment`"))
            + _law_fields()),
    Section("inequalities.<name>", (
        Field("type", STRING, required=True, choices=("point_line_distance", "turn_sine", "contact_gap")),
        Field("p1", POINT, required=True), Field("p2", POINT, required=True), Field("p3", POINT, required=True),
        Field("contact", STRING, required=True),
        Field("lower", NUMBER, ("length", "1"), finite=False, doc="length (point_line_distance, contact_gap)"),
        Field("upper", NUMBER, ("length", "1"), finite=False, doc="or dimensionless (turn_sine)")),
        variants={"point_line_distance": ("type", "p1", "p2", "p3", "lower", "upper"),
                  "turn_sine": ("type", "p1", "p2", "p3", "lower", "upper"),
                  "contact_gap": ("type", "contact", "lower", "upper")}),
    Section("holds.<name>", (
        Field("type", STRING, required=True, choices=("body", "joint")),
        Field("point", POINT, required=True), Field("joint", STRING, required=True),
        Field("target", NUMBER_OR_VEC2, JOINT_UNITS["coordinate"], required=True, doc="body hold: [x, y] length"),
        Field("angle", NUMBER, "angle", default=0.0),
        Field("stiffness", NUMBER, JOINT_UNITS["stiffness"], minimum=0, required=True,
              doc="body hold: linear; joint hold: > 0"),
        Field("damping", NUMBER, JOINT_UNITS["damping"], minimum=0, default=0.0),
        Field("angular_stiffness", NUMBER, "torsional_stiffness", minimum=0, default=0.0),
        Field("angular_damping", NUMBER, "torsional_damping", minimum=0, default=0.0),
        Field("release_time", NUMBER, "time", minimum=0, required=True)),
        variants={"body": ("type", "point", "target", "angle", "stiffness", "damping", "angular_stiffness",
                           "angular_damping", "release_time"),
                  "joint": ("type", "joint", "target", "stiffness", "damping", "release_time")}),
    Section("start", (Field("joints", TABLE, JOINT_UNITS["coordinate"], required=True, doc="joint = value"),
                      Field("guess", TABLE, JOINT_UNITS["coordinate"], doc="joint = value"),
                      Field("object", VEC2, "length", required=True))),
    Section("roles", (
        Field("object", STRING, required=True), Field("contact_stiffness", STRING, doc="a parameter"),
        Field("contact_exponent", STRING, doc="a parameter"), Field("actuator", STRING),
        Field("stroke_joint", STRING, doc="prismatic"), Field("mcp_joint", STRING, doc="revolute"),
        Field("pip_joint", STRING, doc="revolute"), Field("mcp_contacts", STRINGS), Field("pip_contacts", STRINGS),
        Field("pull_friction_coefficient", NUMBER, minimum=0))),
    Section("grasp", (Field("groups", TABLE, required=True, doc="group = [contacts]"),
                      Field("min_contact_force", NUMBER, "force", minimum=0),
                      Field("max_net_force_ratio", NUMBER, minimum=0, exclusive_minimum=True))),
    Section("static", (
        Field("backend", STRING, choices=("ipopt", "slsqp")),
        Field("continuation", NUMBERS, CONTACT_STIFFNESS, minimum=0, exclusive_minimum=True,
              doc="increasing K_c stages before the final value"),
        Field("fixed", STRINGS, default=(), doc="body.x | body.y | body.phi"),
        # tolerances of 1 or more would accept any point: (0, 1)
        Field("tolerance", NUMBER, minimum=0, exclusive_minimum=True, maximum=1, exclusive_maximum=True),
        Field("kkt_tolerance", NUMBER, minimum=0, exclusive_minimum=True, maximum=1, exclusive_maximum=True),
        Field("constraint_tolerance", NUMBER, minimum=0, exclusive_minimum=True, maximum=1, exclusive_maximum=True,
              doc="m"),
        Field("parameters", TABLE, doc="parameter = number"),
        Field("multistart", TABLE, required=True))),
    Section("static.multistart", (
        Field("x", NUMBERS, "length", required=True, doc="[start, stop, step] offsets"),
        Field("y", NUMBERS, "length", required=True, doc="[start, stop, step] offsets"),
        Field("keep", STRINGS, default=(), doc="boolean expressions of x, y, dx, dy"),
        Field("angles", NUMBERS, "angle", doc="object angles each position is tried at (absent: the start's)"),
        Field("search", STRING, choices=MULTISTART_MODE_NAMES))),
    Section("dynamic", (
        Field("t_end", NUMBER, "time", minimum=0, exclusive_minimum=True),
        Field("settle_kinetic_energy", NUMBER, "energy", minimum=0, exclusive_minimum=True),
        Field("settle_speed", NUMBER, "velocity", minimum=0, exclusive_minimum=True),
        Field("settle_window", NUMBER, "time", minimum=0, exclusive_minimum=True),
        Field("rtol", NUMBER, minimum=0, exclusive_minimum=True, maximum=1, exclusive_maximum=True),
        Field("atol", NUMBER, minimum=0, exclusive_minimum=True, maximum=1, exclusive_maximum=True, doc="m or rad"),
        Field("linear_solver", STRING, choices=("klu", "dense")),
        Field("atol_algebraic", NUMBER, minimum=0, exclusive_minimum=True),
        Field("max_retries", INTEGER, minimum=0, maximum=limits.MAX_RETRIES, doc="re-initialisations"),
        Field("parameters", TABLE, doc="parameter = number"),
        Field("start", TABLE))),
    Section("dynamic.start", (Field("joints", TABLE, JOINT_UNITS["coordinate"], doc="joint = value"),
                              Field("object", VEC2, "length"))),
    Section("study", (Field("grid", TABLE, required=True, doc="parameter = [values]"),
                      Field("series", TABLE, required=True))),
    Section("study.series.<name>", (Field("model", STRING, required=True, choices=("static", "dynamic")),
                                    Field("set", TABLE, doc="parameter = number"))),
    Section("interfaces.<name>", (Field("joint", STRING, required=True), Field("skin_body", STRING, required=True),
                                  Field("axis", VEC2, default=(1.0, 0.0)), Field("outward", VEC2))),
    Section("rom", (Field("tips", TABLE, doc="name = body/point"),
                    Field("transmission", TABLE, doc="name = [p1, vertex, p3]"),
                    Field("min_transmission_deg", NUMBER, minimum=0, exclusive_minimum=True, maximum=90,
                          exclusive_maximum=True, default=10.0, doc="the angle is folded to 0..90 deg"),
                    Field("step_mm", NUMBER, minimum=0, exclusive_minimum=True, default=0.5))),
    Section("design", (Field("range", TABLE, doc="parameter = [lo, hi]: its slider's range (default: the value "
                                                 "+- 50 %)"),
                       Field("groups", TABLE, doc="group = [parameters], in the page's order (the rest: 'other')"))),
)

_BY_PATH = {s.path: s for s in SECTIONS}


def section(path: str) -> Section:
    """The section table of `path` ("joints.<name>", "static", ...)."""
    return _BY_PATH[path]


TOP_LEVEL = ("concept", "units", "parameters", "derived", "bodies", "beams", "joints", "springs", "actuators", "shapes",
             "contact_law", "contacts", "inequalities", "holds", "start", "roles", "grasp", "static", "dynamic",
             "study", "cables", "interfaces", "rom", "loads", "gravity", "design")

TOP_REQUIRED = ("concept", "units", "parameters", "bodies", "joints", "shapes", "contacts", "start", "roles",
                "grasp", "static", "dynamic")

# Removed or renamed fields: the path (with <name> for any table name) -> what replaces it.
REMOVED: Dict[str, str] = {
    "metrics": "replaced by [roles] (object, mcp_joint, pip_joint, pip_contacts, actuator, stroke_joint, "
               "pull_friction_coefficient); see docs/concept_schema.md",
    "static.validity": "replaced by the [grasp] section (groups, min_contact_force, max_net_force_ratio); "
                       "see docs/concept_schema.md",
    "contacts.<name>.group": "contact groups moved to [grasp].groups (see docs/concept_schema.md)",
    "units.moment": "renamed to units.torque, the one unit of every torque (a load's moment, a spring's torque, "
                    "a torque actuator)",
}


def check_removed(data: Mapping[str, Any], error: Callable[[str, str], Exception]) -> None:
    """Raise error(path, what replaces it) for the first removed field the data holds."""
    for pattern, message in REMOVED.items():
        for path in _matches(data, pattern.split(".")):
            raise error(path, message)


def _matches(table: Any, parts: Sequence[str], prefix: str = ""):
    if not isinstance(table, dict):
        return
    head, rest = parts[0], parts[1:]
    keys = list(table) if head == "<name>" else [head] if head in table else []
    for key in keys:
        path = f"{prefix}.{key}" if prefix else key
        if not rest:
            yield path
        else:
            yield from _matches(table[key], rest, path)
