"""Section readers of how a concept is solved: [start], [roles], [grasp], [static],
[dynamic]."""
from __future__ import annotations

import math
from typing import Dict, List

from . import limits
from .expressions import ExpressionError, evaluate
from .field_reading import read_fields, unit_of
from .fields import section
from .grid import GridAxis, step_values
from .resolved import RDynamic, RGrasp, RRoles, RStart, RStatic
from .units import CONTACT_STIFFNESS

__all__ = ["read_start", "read_roles", "read_grasp", "read_static", "read_dynamic"]

_START, _DYNAMIC_START, _ROLES = section("start"), section("dynamic.start"), section("roles")
_GRASP, _STATIC, _MULTISTART, _DYNAMIC = (section("grasp"), section("static"), section("static.multistart"),
                                          section("dynamic"))


def read_start(r, table, dyn_table, joints) -> RStart:
    """[start] (and, for the dynamic model, [dynamic.start] over it): read by their tables;
    the joint values each in its joint's unit."""
    t = r.table(table, "start")
    v = read_fields(r, t, "start", _START, skip=("joints", "guess"))
    js = _joint_values(r, t["joints"], "start.joints", _START.field("joints"), joints)
    guess = _joint_values(r, t["guess"], "start.guess", _START.field("guess"), joints) if "guess" in t else {}
    obj = v["object"]
    if dyn_table is not None:
        dt = r.table(dyn_table, "dynamic.start")
        dv = read_fields(r, dt, "dynamic.start", _DYNAMIC_START, skip=("joints",))
        if "joints" in dt:
            js.update(_joint_values(r, dt["joints"], "dynamic.start.joints", _DYNAMIC_START.field("joints"), joints))
        if dv["object"] is not None:
            obj = dv["object"]
    for jn in js:
        if jn in guess:
            raise r.error(f"start.guess.{jn}", "joint is already prescribed in start.joints")
    for jn, j in joints.items():
        if jn in js and not j.lower <= js[jn] <= j.upper:
            raise r.error(f"start.joints.{jn}", "start value outside the joint's limits")
    return RStart(js, guess, obj)


def _joint_values(r, table, path, f, joints) -> Dict[str, float]:
    """A table joint = value (field f), each value in its joint's unit; unknown joints are errors."""
    tab = r.table(table, path)
    out: Dict[str, float] = {}
    for jn in tab:
        if jn not in joints:
            raise r.error(f"{path}.{jn}", f"unknown joint '{jn}'")
        out[jn] = r.number(tab, jn, path, unit_of(f, joints[jn].type == "revolute"))
    return out


def read_roles(r, table, params, bodies, joints, contacts, actuators) -> RRoles:
    """[roles]: what the concept's names mean; read by its table, then each role's
    reference checked."""
    t = r.table(table, "roles")
    v = read_fields(r, t, "roles", _ROLES)
    ro = RRoles(v["object"], **{k: x for k, x in v.items() if k != "object" and x is not None})
    if ro.object not in bodies or ro.object == "ground":
        raise r.error("roles.object", f"unknown body '{ro.object}' (the free object body)")
    for key in ("contact_stiffness", "contact_exponent"):
        if getattr(ro, key) and getattr(ro, key) not in params:
            raise r.error(f"roles.{key}", f"unknown parameter '{getattr(ro, key)}' (a name declared in [parameters])")
    if ro.actuator and ro.actuator not in actuators:
        raise r.error("roles.actuator", f"unknown actuator '{ro.actuator}'")
    for key, want in (("stroke_joint", "prismatic"), ("mcp_joint", "revolute"), ("pip_joint", "revolute")):
        _check_joint_role(r, key, getattr(ro, key), want, joints)
    if bool(ro.mcp_joint) != bool(ro.pip_joint):
        missing = "pip_joint" if ro.mcp_joint else "mcp_joint"
        raise r.error(f"roles.{missing}", "the torque ratio needs both mcp_joint and pip_joint")
    if ro.mcp_joint and ro.mcp_joint == ro.pip_joint:
        raise r.error("roles.pip_joint", "must differ from mcp_joint")
    for key in ("mcp_contacts", "pip_contacts"):
        if key in t:
            if not ro.has_torque_ratio:
                raise r.error(f"roles.{key}", "only meaningful with mcp_joint and pip_joint")
            for c in getattr(ro, key):
                if c not in contacts:
                    raise r.error(f"roles.{key}", f"unknown contact '{c}'")
    if ro.has_torque_ratio and not ro.pip_contacts:
        raise r.error("roles.pip_contacts", "missing field (the contacts distal of pip_joint)")
    return ro


def _check_joint_role(r, key: str, name: str, want: str, joints) -> None:
    """A joint role names a joint of the type it needs ("" : the role is not given)."""
    if not name:
        return
    if name not in joints:
        raise r.error(f"roles.{key}", f"unknown joint '{name}'")
    if joints[name].type != want:
        raise r.error(f"roles.{key}", f"joint '{name}' is {joints[name].type}; {key} needs a {want} joint")


def read_grasp(r, table, contacts, shapes, obj) -> RGrasp:
    """[grasp]: the contact groups of the grasp rule (decided by the kernel)."""
    t = r.table(table, "grasp")
    r.keys(t, "grasp", _GRASP.names(), _GRASP.required())
    groups_t = r.table(t["groups"], "grasp.groups")
    if not groups_t:
        raise r.error("grasp.groups", "needs at least one group of contacts")
    groups: Dict[str, List[str]] = {}
    for g in groups_t:
        names = r.strings(groups_t, g, "grasp.groups")
        if not names:
            raise r.error(f"grasp.groups.{g}", "an empty group can never touch")
        for c in names:
            if c not in contacts:
                raise r.error(f"grasp.groups.{g}", f"unknown contact '{c}'")
            ct = contacts[c]
            if obj not in (shapes[ct.circle].body, shapes[ct.segment].body):
                raise r.error(f"grasp.groups.{g}", f"contact '{c}' does not touch the object body '{obj}'")
        groups[g] = names
    v = read_fields(r, t, "grasp", _GRASP, skip=("groups",))
    return RGrasp(groups, v["min_contact_force"], v["max_net_force_ratio"])


def _step_axis(r, spec, path, name) -> GridAxis:
    """A [start, stop, step] list of the file -> a grid axis."""
    if not (isinstance(spec, list) and len(spec) == 3):
        raise r.error(path, "expected [start, stop, step]")
    a, b, s = (r.raw_number(v, f"{path}[{i}]") for i, v in enumerate(spec))
    values = step_values(a, b, s)
    if values is None:
        raise r.error(path, "step must be non-zero and point from start to stop")
    if not values:
        raise r.error(path, f"more than {limits.MAX_GRID_POINTS} grid values")
    return GridAxis(name, values)


def _one_exponent(r, contacts) -> float:
    """The contact exponent the continuation stages are converted with: the one all contacts
    share (a stage sets every contact's stiffness)."""
    exponents = sorted({c.exponent for c in contacts.values()})
    if len(exponents) > 1 and r.units.factor(CONTACT_STIFFNESS, 1.0) != 1.0:
        raise r.error("static.continuation", f"stages in {r.units.name(CONTACT_STIFFNESS)} need one contact "
                                             f"exponent, but the contacts have {', '.join(f'{n:g}' for n in exponents)}")
    return exponents[0]


class _GridPoint(dict):
    """A start grid point's variables (x, y, dx, dy) over the concept's, which are read
    through (only the names a keep rule uses are looked up there)."""

    def __init__(self, variables):
        super().__init__()
        self.variables = variables

    def __contains__(self, key):
        return dict.__contains__(self, key) or key in self.variables

    def __missing__(self, key):
        return self.variables[key]


def _start_angles(r, values) -> List[float]:
    """[static.multistart] angles: a non-empty list of angles, in the angle unit."""
    path = "static.multistart.angles"
    if not isinstance(values, list) or not values:
        raise r.error(path, "expected a non-empty list of angles")
    factor = r.units.factor("angle")
    return [r.raw_number(a, f"{path}[{i}]") * factor for i, a in enumerate(values)]


def read_static(r, table, variables, contacts, base_object) -> RStatic:
    t = r.table(table, "static")
    v = read_fields(r, t, "static", _STATIC, skip=("continuation", "parameters", "multistart"))
    cont = t.get("continuation", [])
    if not isinstance(cont, list):
        raise r.error("static.continuation", "expected a list of contact stiffnesses")
    stages = [r.raw_number(x, f"static.continuation[{i}]") for i, x in enumerate(cont)]
    if any(not (math.isfinite(s) and s > 0) for s in stages):
        raise r.error("static.continuation", "stages must be finite and > 0")
    if any(b <= a for a, b in zip(stages, stages[1:])):
        raise r.error("static.continuation", "stages must increase")
    if stages:  # contact stiffnesses, in the file's contact-stiffness unit like K_c
        n = _one_exponent(r, contacts)
        stages = [r.bounded(f"static.continuation[{i}]",
                            r.finite(f"static.continuation[{i}]", lambda: r.units.to_si(k, CONTACT_STIFFNESS, n)),
                            CONTACT_STIFFNESS)
                  for i, k in enumerate(stages)]
    ms = r.table(t["multistart"], "static.multistart")
    m = read_fields(r, ms, "static.multistart", _MULTISTART, skip=("x", "y", "angles"))
    # the grid is given as offsets from [start].object, in the length unit
    dxs = _step_axis(r, ms["x"], "static.multistart.x", "dx").values
    dys = _step_axis(r, ms["y"], "static.multistart.y", "dy").values
    length = r.units.factor("length")
    ox, oy = base_object[0] / length, base_object[1] / length
    keep = m["keep"]
    if len(dxs) * len(dys) > limits.MAX_GRID_POINTS:
        raise r.error("static.multistart", f"the grid has {len(dxs)} x {len(dys)} = {len(dxs) * len(dys)} points, "
                                           f"more than the limit of {limits.MAX_GRID_POINTS}")
    starts = []
    env = _GridPoint(variables)  # one environment, its grid variables updated per point
    for dy in dys:
        for dx in dxs:
            x, y = ox + dx, oy + dy
            env.update(x=x, y=y, dx=dx, dy=dy)
            ok = True
            for i, rule in enumerate(keep):
                try:
                    ok = bool(evaluate(rule, env))
                except ExpressionError as exc:
                    raise r.error(f"static.multistart.keep[{i}]", str(exc)) from None
                if not ok:
                    break
            if ok:
                starts.append((x * length, y * length))
    if not starts:
        raise r.error("static.multistart", "the grid and keep rules leave no start")
    far = next((p for p in starts for c in p if abs(c) > limits.MAX_SI["length"]), None)
    if far is not None:  # the object's start positions are lengths like any other
        raise r.error("static.multistart", f"a start at ({far[0]:.3g}, {far[1]:.3g}) m is beyond the bound of "
                                           f"±{limits.MAX_SI['length']:g} m for a length")
    if "angles" in ms:  # a non-circular object: every position at every angle
        angles = _start_angles(r, ms["angles"])
        starts = [(x, y, a) for (x, y) in starts for a in angles]
    if len(starts) > limits.MAX_STARTS:
        raise r.error("static.multistart", f"{len(starts)} starts exceed the limit of {limits.MAX_STARTS}")
    return RStatic(v["backend"], stages, v["fixed"], v["tolerance"], v["kkt_tolerance"], v["constraint_tolerance"],
                   starts, m["search"])


def read_dynamic(r, table) -> RDynamic:
    """[dynamic]: the options the file gives; the others stay at the kernel's defaults."""
    t = r.table(table, "dynamic")
    v = read_fields(r, t, "dynamic", _DYNAMIC, skip=("parameters", "start"))
    return RDynamic(**v)
