"""Section readers of a concept's mechanism: [bodies], [joints], [springs], [actuators],
[shapes], [contact_law] / [contacts], [inequalities], [holds]. Each reads its values by
its field table (read_fields: file units -> SI), then checks what the table cannot say
(references to bodies, points, joints and shapes; rules between fields) by small checks."""
from __future__ import annotations

import math
import re
from typing import Any, Dict, Tuple

from . import limits
from .actuators import MOTION_PROFILE
from .field_reading import read_field, read_fields, unit_of
from .fields import CONVEX_SHAPE_TYPES, POLYGON_TURN_TOLERANCE, SHAPE_TYPES, section
from .joint_stops import joint_stop
from .reader import FieldReader
from .spring_profiles import read_spring_table
from .resolved import RActuator, RBody, RContact, RHold, RInequality, RJoint, RShape, RSpring

__all__ = ["read_bodies", "read_joints", "read_springs", "read_actuators", "read_shapes", "read_contacts",
           "read_inequalities", "read_holds"]

_BODY, _JOINT, _SPRING = section("bodies.<name>"), section("joints.<name>"), section("springs.<name>")
_ACTUATOR, _SHAPE, _LAW = section("actuators.<name>"), section("shapes.<name>"), section("contact_law")
_CONTACT, _INEQUALITY, _HOLD = section("contacts.<name>"), section("inequalities.<name>"), section("holds.<name>")
_GROUND_FIELDS = ("points", "outline", "role", "colour")  # the ground: no mass, no com


def read_bodies(r: FieldReader, table: Any) -> Dict[str, RBody]:
    t = r.table(table, "bodies")
    out: Dict[str, RBody] = {}
    for name, bt in t.items():
        path = f"bodies.{name}"
        bt = r.table(bt, path)
        if not name.isidentifier():
            raise r.error(path, "body names must be identifiers")
        b = RBody(name)
        if name == "ground":  # no mass: only its points, outline and looks
            r.keys(bt, path, _GROUND_FIELDS)
            v = {f: read_field(r, bt, path, _BODY.field(f)) if f in bt else None for f in ("role", "colour")}
        else:
            # the inertia, or a length for m*l^2/12 (a length beside the inertia is not read)
            v = read_fields(r, bt, path, _BODY, skip=("points", "outline") + (("length",) if "inertia" in bt else ()))
            b.mass, b.com = v["mass"], v["com"]
            if v["inertia"] is not None:
                b.inertia = v["inertia"]
            elif v.get("length") is not None:
                length = v["length"]
                b.inertia = r.finite(f"{path}.length", lambda: b.mass * length**2 / 12.0)
            else:
                raise r.error(f"{path}.inertia", "missing field (give inertia, or length for m*l^2/12)")
        b.role = v["role"] or ""
        b.colour = v["colour"] or ""
        if b.colour and not re.fullmatch(r"#[0-9a-fA-F]{6}", b.colour):
            raise r.error(f"{path}.colour", f"expected '#rrggbb', got {b.colour!r}")
        pts = r.table(bt.get("points", {}), f"{path}.points", required=False)
        for pname, value in pts.items():
            if not pname.isidentifier():
                raise r.error(f"{path}.points.{pname}", "point names must be identifiers")
            b.points[pname] = r.vec2_value(value, f"{path}.points.{pname}", "length")
        outline = bt.get("outline", [])
        if not isinstance(outline, list):
            raise r.error(f"{path}.outline", "expected a list of [x, y] points")
        b.outline = [r.vec2_value(v, f"{path}.outline[{i}]", "length") for i, v in enumerate(outline)]
        out[name] = b
    if "ground" not in out:
        out["ground"] = RBody("ground")
    if len(out) < 2:
        raise r.error("bodies", "a concept needs at least one moving body")
    return out


def read_joints(r, table, bodies, check_point) -> Dict[str, RJoint]:
    t = r.table(table, "joints")
    out = {}
    for name, jt in t.items():
        path = f"joints.{name}"
        jt = r.table(jt, path)
        kind = r.string(jt, "type", path, ("revolute", "prismatic"))
        v = read_fields(r, jt, path, _JOINT, variant=kind, revolute=kind == "revolute")
        stop = joint_stop(kind, v["lower"], v["upper"], v["stop_stiffness"], v["stop_damping"])
        j = RJoint(name, kind, v["a"], v["b"], v["sign"], v["zero"], v["lower"], v["upper"],
                   stop_stiffness=stop[0], stop_damping=stop[1])
        check_point(j.a, f"{path}.a")
        check_point(j.b, f"{path}.b")
        if j.a.split("/")[0] == j.b.split("/")[0]:
            raise r.error(path, f"joins body '{j.a.split('/')[0]}' to itself")
        if j.sign not in (1.0, -1.0):
            raise r.error(f"{path}.sign", f"must be 1 or -1, got {j.sign}")
        if not j.lower < j.upper:
            raise r.error(f"{path}.lower", f"lower limit {jt.get('lower')} is not below upper limit {jt.get('upper')}")
        if kind == "prismatic":
            ax = v["axis"]
            norm = math.hypot(*ax)
            if norm == 0:
                raise r.error(f"{path}.axis", "must not be zero")
            j.axis = (ax[0] / norm, ax[1] / norm)
            j.angle = v["angle"]
        out[name] = j
    return out


def read_springs(r, table, joints) -> Dict[str, RSpring]:
    t = r.table(table, "springs", required=False)
    out = {}
    for name, st in t.items():
        path = f"springs.{name}"
        st = r.table(st, path)
        r.keys(st, path, _SPRING.names(), _SPRING.required())
        joint = r.string(st, "joint", path)
        if joint not in joints:
            raise r.error(f"{path}.joint", f"unknown joint '{joint}'")
        j = joints[joint]
        v = read_fields(r, st, path, _SPRING, revolute=j.type == "revolute",
                        skip=("stiffness", "profile", "torque", "force", "range"))
        table = read_spring_table(r, st, path, j, _spring_range(r, st, path, j))
        if table is None:  # linear: as it always was
            stiffness = read_field(r, st, path, _SPRING.field("stiffness"), revolute=j.type == "revolute")
            out[name] = RSpring(name, joint, stiffness, v["rest"], v["damping"])
        else:
            out[name] = RSpring(name, joint, 0.0, 0.0, v["damping"], table.coordinate, table.force,
                                table.tabulation_error)
    return out


def _spring_range(r, st, path, joint):
    """The `range` an expression is tabulated over, in SI (None: absent)."""
    if "range" not in st:
        return None
    value, p = st["range"], f"{path}.range"
    kind = unit_of(_SPRING.field("range"), joint.type == "revolute")
    if not isinstance(value, list) or len(value) != 2:
        raise r.error(p, "expected [lo, hi]")
    ends = []
    for i, x in enumerate(value):
        end = r.raw_number(x, f"{p}[{i}]")
        if not math.isfinite(end):
            raise r.error(f"{p}[{i}]", f"must be finite, got {end}")
        ends.append(r.bounded(f"{p}[{i}]", end * r.units.factor(kind), kind))
    lo, hi = ends
    if not lo < hi:
        raise r.error(p, f"lo {value[0]!r} is not below hi {value[1]!r}")
    return lo, hi


def read_actuators(r, table, check_point, joints) -> Dict[str, RActuator]:
    """[actuators.<name>] of every kind (fields.ACTUATOR_KINDS; docs/actuators.md)."""
    t = r.table(table, "actuators", required=False)
    out = {}
    for name, at in t.items():
        path = f"actuators.{name}"
        at = r.table(at, path)
        kind = r.string(at, "type", path, _ACTUATOR.field("type").choices, default=_ACTUATOR.field("type").default)
        if kind == "pressure":
            out[name] = _pressure_actuator(r, at, path, name, check_point)
        elif kind == "force":
            v = read_fields(r, at, path, _ACTUATOR, variant=kind)
            check_point(v["a"], f"{path}.a")
            check_point(v["b"], f"{path}.b")
            _check_ramp(r, path, v)
            out[name] = RActuator(name, v["a"], v["b"], 0.0, 0.0, v["dynamic_profile"], v["ramp_start"], v["ramp_end"],
                                  kind=kind, push=v["force"])
        else:
            r.keys(at, path, _ACTUATOR.names(kind), _ACTUATOR.required(kind))
            joint = r.string(at, "joint", path)
            if joint not in joints:
                raise r.error(f"{path}.joint", f"unknown joint '{joint}'")
            rev = joints[joint].type == "revolute"
            if kind == "torque":
                if not rev:
                    raise r.error(f"{path}.joint", f"joint '{joint}' is prismatic: a torque acts on a revolute "
                                                   "joint (drive a prismatic joint with type = \"force\" or "
                                                   "\"motion\")")
                if not r.units.declares("torque"):
                    raise r.error("units.torque", f"missing field: {path}.torque needs a torque unit "
                                                  "(e.g. torque = \"N*m\")")
            v = read_fields(r, at, path, _ACTUATOR, variant=kind, revolute=rev)
            v.setdefault("dynamic_profile", MOTION_PROFILE)  # a motion has no other
            _check_ramp(r, path, v)
            out[name] = RActuator(name, "", "", 0.0, 0.0, v["dynamic_profile"], v["ramp_start"], v["ramp_end"],
                                  kind=kind, joint=joint, torque=v.get("torque", 0.0), position=v.get("position", 0.0))
    return out


def _check_ramp(r, path: str, v) -> None:
    profile, t0, t1 = v["dynamic_profile"], v["ramp_start"], v["ramp_end"]
    if profile != "constant" and not t1 > t0:
        raise r.error(f"{path}.ramp_end", f"must be after ramp_start for a '{profile}' profile")


def _pressure_actuator(r, at, path: str, name: str, check_point) -> RActuator:
    v = read_fields(r, at, path, _ACTUATOR, variant="pressure")
    a, b = v["a"], v["b"]
    check_point(a, f"{path}.a")
    check_point(b, f"{path}.b")
    if (v["bore"] is None) == (v["area"] is None):
        raise r.error(f"{path}.bore", "give exactly one of bore (a length) and area (length^2)")
    if v["bore"] is not None:
        bore = v["bore"]
        area = r.finite(f"{path}.bore", lambda: math.pi * bore**2 / 4.0)
    else:  # the table reads it as a plain number: its unit is the square of the length unit
        area_raw = v["area"]
        area = r.finite(f"{path}.area", lambda: area_raw * r.units.factor("length") ** 2)
        if area > limits.MAX_SI["length"] ** 2:  # a bore's square is bounded by the length bound
            raise r.error(f"{path}.area", f"{area:.3g} m^2 is beyond the bound of "
                                          f"{limits.MAX_SI['length'] ** 2:g} m^2 (the square of the length bound)")
    _check_ramp(r, path, v)
    return RActuator(name, a, b, area, v["pressure"], v["dynamic_profile"], v["ramp_start"], v["ramp_end"])


def read_shapes(r, table, bodies) -> Dict[str, RShape]:
    t = r.table(table, "shapes")
    out = {}
    for name, st in t.items():
        path = f"shapes.{name}"
        st = r.table(st, path)
        kind = r.string(st, "type", path, SHAPE_TYPES)
        v = read_fields(r, st, path, _SHAPE, variant=kind, skip=("type", "vertices"))
        body = v["body"]
        if body not in bodies:
            raise r.error(f"{path}.body", f"unknown body '{body}'")
        if kind == "circle":
            out[name] = RShape(name, kind, body, v["centre"], radius=v["radius"])
        elif kind == "ellipse":
            semi = v["semi_axes"]
            for i, x in enumerate(semi):
                if not x > 0.0:
                    raise r.error(f"{path}.semi_axes", f"semi-axis {'ab'[i]} must be > 0 (got {x:g} m)")
            out[name] = RShape(name, kind, body, v["centre"], semi_axes=semi, angle=v["angle"])
        elif kind == "polygon":
            vertices = _polygon_vertices(r, st, path)
            mean = (sum(p[0] for p in vertices) / len(vertices), sum(p[1] for p in vertices) / len(vertices))
            out[name] = RShape(name, kind, body, mean, vertices=vertices, radius=v["corner_radius"])
        else:
            a, b = v["a"], v["b"]
            if a == b:
                raise r.error(f"{path}.b", "segment of zero length")
            out[name] = RShape(name, kind, body, a, b)
    return out


def _polygon_vertices(r, st, path) -> Tuple[Tuple[float, float], ...]:
    """A polygon's vertices: >= 3 [x, y] points, each corner a strict left turn (convex,
    counter-clockwise), the first offending vertex named."""
    raw = st.get("vertices")
    if not isinstance(raw, list):
        raise r.error(f"{path}.vertices", "expected a list of [x, y] points")
    if len(raw) < 3:
        raise r.error(f"{path}.vertices", f"a polygon needs at least 3 vertices (got {len(raw)})")
    v = [r.vec2_value(p, f"{path}.vertices[{i}]", "length") for i, p in enumerate(raw)]
    m = len(v)
    perimeter = sum(math.dist(v[i], v[(i + 1) % m]) for i in range(m))
    turned = 0.0
    for i in range(m):
        a = (v[i][0] - v[i - 1][0], v[i][1] - v[i - 1][1])
        b = (v[(i + 1) % m][0] - v[i][0], v[(i + 1) % m][1] - v[i][1])
        turn = a[0] * b[1] - a[1] * b[0]
        if not turn > POLYGON_TURN_TOLERANCE * perimeter**2:
            why = "a right turn (clockwise order, or a dent)" if turn < 0 else "no turn (a straight corner or a repeat)"
            raise r.error(f"{path}.vertices[{i}]", f"{why}: the vertices must form a convex polygon, counter-clockwise")
        turned += math.atan2(turn, a[0] * b[0] + a[1] * b[1])
    if turned > 2.0 * math.pi + 1e-9:
        raise r.error(f"{path}.vertices", "the vertices wind round more than once: not a convex polygon")
    return tuple(v)


# the law's fields in the order they are read: the exponent before the stiffness, whose unit depends on it
_LAW_ORDER = tuple(sorted(_LAW.fields, key=lambda f: {"law": 0, "exponent": 1}.get(f.name, 2)))


def read_contacts(r, law_table, table, shapes) -> Dict[str, RContact]:
    base = r.table(law_table, "contact_law", required=False)
    r.keys(base, "contact_law", _LAW.names())
    t = r.table(table, "contacts")
    out = {}
    for name, ct in t.items():
        path = f"contacts.{name}"
        ct = r.table(ct, path)
        r.keys(ct, path, _CONTACT.names(), _CONTACT.required())
        circle, segment = _contact_shapes(r, ct, path, shapes)
        merged = {**base, **ct}  # a contact's own law fields over [contact_law]'s; errors name where each is
        law: Dict[str, Any] = {}
        for f in _LAW_ORDER:
            law[f.name] = read_field(r, merged, path if f.name in ct else "contact_law", f,
                                     exponent=law.get("exponent"))
        out[name] = RContact(name, circle, segment, law["law"], law["stiffness"], law["exponent"],
                             law["restitution"], law["onset_velocity_floor"], law["friction"],
                             law["transition_velocity"])
    if not out:
        raise r.error("contacts", "a concept needs at least one contact")
    return out


# A contact's two shapes: the convex one (`circle`, or `shape`) and what it meets (`segment`,
# or `pad`), each key with the shape types it may name.
_CONTACT_SIDES = ((("circle", ("circle",)), ("shape", CONVEX_SHAPE_TYPES)),
                  (("segment", ("segment",)), ("pad", ("circle",))))


def _a(kind: str) -> str:
    return ("an " if kind[0] in "aeiou" else "a ") + kind


def _contact_shapes(r, ct, path, shapes):
    """A contact's convex shape and its counterpart: one key of each side given, the shapes
    known and of a type the key allows, on two bodies."""
    names = []
    for (key, kinds), (other, other_kinds) in _CONTACT_SIDES:
        if key in ct and other in ct:
            raise r.error(f"{path}.{other}", f"give `{other}` or `{key}`, not both")
        if key not in ct and other not in ct:
            raise r.error(path, f"missing field: `{key}` or `{other}`")
        given, allowed = (key, kinds) if key in ct else (other, other_kinds)
        want = read_field(r, ct, path, _CONTACT.field(given))
        if want not in shapes:
            raise r.error(f"{path}.{given}", f"unknown shape '{want}'")
        if shapes[want].type not in allowed:
            raise r.error(f"{path}.{given}", f"shape '{want}' is {_a(shapes[want].type)}, not "
                                             f"{' or '.join(_a(k) for k in allowed)}")
        names.append(want)
    if shapes[names[0]].body == shapes[names[1]].body:
        raise r.error(path, "its two shapes are on the same body")
    return names[0], names[1]


def read_inequalities(r, table, contacts, check_point) -> Dict[str, RInequality]:
    t = r.table(table, "inequalities", required=False)
    out = {}
    for name, it in t.items():
        path = f"inequalities.{name}"
        it = r.table(it, path)
        kind = r.string(it, "type", path, ("point_line_distance", "turn_sine", "contact_gap"))
        # the bounds' unit pair (length, 1): a distance or a gap is a length, a turn's sine is dimensionless
        v = read_fields(r, it, path, _INEQUALITY, variant=kind, revolute=kind != "turn_sine")
        q = RInequality(name, kind)
        if kind == "contact_gap":
            q.contact = v["contact"]
            if q.contact not in contacts:
                raise r.error(f"{path}.contact", f"unknown contact '{q.contact}'")
        else:
            q.p1, q.p2, q.p3 = v["p1"], v["p2"], v["p3"]
            for key in ("p1", "p2", "p3"):
                check_point(getattr(q, key), f"{path}.{key}")
        q.lower = -math.inf if v["lower"] is None else v["lower"]  # absent: an open bound
        q.upper = math.inf if v["upper"] is None else v["upper"]
        if not q.lower < q.upper:
            raise r.error(f"{path}.lower", "lower bound is not below the upper bound")
        if not (math.isfinite(q.lower) or math.isfinite(q.upper)):
            raise r.error(path, "needs a finite lower or upper bound")
        out[name] = q
    return out


def read_holds(r, table, joints, check_point) -> Dict[str, RHold]:
    t = r.table(table, "holds", required=False)
    out = {}
    for name, ht in t.items():
        path = f"holds.{name}"
        ht = r.table(ht, path)
        kind = r.string(ht, "type", path, ("body", "joint"))
        h = RHold(name, kind)
        if kind == "body":  # a point held at a place, linear springs: the fields as the table says
            v = read_fields(r, ht, path, _HOLD, variant=kind, revolute=False, skip=("target",))
            check_point(v["point"], f"{path}.point")
            h.point, h.target = v["point"], r.vec2(ht, "target", path, "length")
            h.angle, h.stiffness, h.damping = v["angle"], v["stiffness"], v["damping"]
            h.angular_stiffness, h.angular_damping = v["angular_stiffness"], v["angular_damping"]
        else:  # a joint held at a value: its units by the joint's type, a stiffness > 0
            r.keys(ht, path, _HOLD.names(kind), _HOLD.required(kind))
            h.joint = r.string(ht, "joint", path)
            if h.joint not in joints:
                raise r.error(f"{path}.joint", f"unknown joint '{h.joint}'")
            rev = joints[h.joint].type == "revolute"
            v = read_fields(r, ht, path, _HOLD, variant=kind, revolute=rev, skip=("target", "stiffness"))
            h.target_value = r.number(ht, "target", path, "angle" if rev else "length")
            h.stiffness = r.number(ht, "stiffness", path, "torsional_stiffness" if rev else "linear_stiffness",
                                   positive=True)
            h.damping = v["damping"]
        h.release_time = v["release_time"]
        out[name] = h
    return out

