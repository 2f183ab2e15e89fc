"""Load-time validation of a resolved concept, the same for both model kinds.

:func:`validate_resolved` checks one model kind. :meth:`Concept.validate` runs it for
both kinds (``load_concept`` by default, ``with_overrides``, ``orthograsp check``), so a
concept that either kind would reject is rejected at load; ``orthograsp.evaluate`` runs
it for the one kind it solves, on the model it then solves (built once). It checks

* the references the section readers cannot check on their own: ``static.fixed``
  coordinates, the free object body, and that
  ``[start].joints`` with the object's x, y, phi are as many as the mechanism's degrees
  of freedom (they are the independent coordinates of the equilibrium check);
* the kernel's own rules (unique element names per kind, ...), by building the kernel
  model; its message is mapped to the concept's field paths of the named element.

Geometry (whether the loops close at the start) is checked by the builder, which
assembles the start.
"""
from __future__ import annotations

import re
from typing import List

from .actuators import independent_start_joints
from .builder import SPRING_PREFIX, build_model
from .errors import ConceptError
from .resolved import Resolved

__all__ = ["validate_resolved", "COORDINATES", "coordinate_index"]

COORDINATES = ("x", "y", "phi")  # a body's planar coordinates, as in "object.phi"


def coordinate_index(model, ref: str) -> int:
    """The index in q of a body coordinate named as in [static] fixed ("object.phi")."""
    body, comp = ref.split(".")
    return model.coordinate_index(body) + COORDINATES.index(comp)


def validate_resolved(rc: Resolved):
    """Raise ConceptError (file, field path, reason) if rc cannot be built or solved;
    returns the kernel model built on the way (so that a caller builds it once)."""
    _check_fixed(rc)
    _check_roles(rc)
    _check_motion_actuators(rc)
    model = _kernel_model(rc)
    _check_degrees_of_freedom(rc, model)
    return model


def _error(rc: Resolved, path: str, reason: str) -> ConceptError:
    return ConceptError(rc.source, path, reason)


def _check_fixed(rc: Resolved) -> None:
    for i, ref in enumerate(rc.static.fixed):
        path = f"static.fixed[{i}]"
        body, dot, comp = ref.partition(".")
        if not dot or comp not in COORDINATES:
            raise _error(rc, path, f"'{ref}' is not 'body.x', 'body.y' or 'body.phi'")
        if body not in rc.bodies or body == "ground":
            raise _error(rc, path, f"unknown moving body '{body}'")
        turning = [s for s in rc.shapes.values() if s.body == body and s.turns_its_contacts]
        if comp == "phi" and turning:  # its spin moves its contacts: it is part of the equilibrium
            raise _error(rc, path, f"body '{body}' carries the {turning[0].type} '{turning[0].name}', whose angle "
                                   f"changes its contacts: its angle cannot be fixed")


def _joints_of(rc: Resolved, body: str) -> List[str]:
    return [j.name for j in rc.joints.values() if body in (j.a.split("/")[0], j.b.split("/")[0])]


def _check_roles(rc: Resolved) -> None:
    """The object is free (the role types are checked by the [roles] reader; the start
    joints, revolute or prismatic, are the equilibrium check's independent coordinates)."""
    obj = rc.roles.object
    joined = _joints_of(rc, obj)
    if joined:
        raise _error(rc, "roles.object", f"the object '{obj}' must be a free body, but joint '{joined[0]}' connects it")


def _check_motion_actuators(rc: Resolved) -> None:
    """A motion actuator prescribes its joint: no other motion actuator or joint hold may
    (the dynamic model's holds; the static model has none), and its position lies within
    the joint's limits."""
    driven = {}
    for a in rc.actuators.values():
        if a.kind != "motion":
            continue
        path = f"actuators.{a.name}"
        if a.joint in driven:
            raise _error(rc, f"{path}.joint", f"joint '{a.joint}' is already driven by motion actuator "
                                              f"'{driven[a.joint]}'")
        driven[a.joint] = a.name
        for h in rc.holds.values():
            if h.type == "joint" and h.joint == a.joint:
                raise _error(rc, f"{path}.joint", f"joint '{a.joint}' is also held by [holds.{h.name}]: a "
                                                  "prescribed joint cannot be held as well (drop the hold, or "
                                                  "start the motion where the hold would hold it)")
        j = rc.joints[a.joint]
        if not j.lower <= a.position <= j.upper:
            raise _error(rc, f"{path}.position", f"outside joint '{a.joint}''s limits")


# the kernel's element kinds (as its messages name them) -> the concept's sections
_KERNEL_KINDS = {"body": ("bodies",), "joint": ("joints",), "force element": ("springs", "actuators", "holds"),
                 "shape": ("shapes",), "contact pair": ("contacts",), "inequality": ("inequalities",),
                 "drive": ("actuators",)}


def _element_paths(rc: Resolved, message: str) -> List[str]:
    """Field paths of the elements a kernel message names ("force element 'cylinder': ...")."""
    paths = []
    for kind, name in re.findall(r"(body|joint|force element|shape|contact pair|inequality|drive) '([^']+)'",
                                 message):
        for section in _KERNEL_KINDS[kind]:
            table = getattr(rc, section)
            key = name[len(SPRING_PREFIX):] if section == "springs" and name.startswith(SPRING_PREFIX) else name
            if key in table and (section != "springs" or key != name):
                paths.append(f"{section}.{key}")
    return list(dict.fromkeys(paths))


def _kernel_model(rc: Resolved):
    try:
        return build_model(rc)
    except ConceptError as exc:
        raise _error(rc, ", ".join(_element_paths(rc, exc.reason)), f"{exc.reason} ({rc.kind} model)") from None


def _check_degrees_of_freedom(rc: Resolved, model) -> None:
    dof = model.num_coordinates - model.num_constraints  # the drives' rows counted
    # the start joints (a driven one is the drive's) and the free object's x, y, phi
    given = len(independent_start_joints(rc)) + len(COORDINATES)
    if given != dof:
        prefix = "dynamic.start.joints and " if rc.kind == "dynamic" else ""
        raise _error(rc, "start.joints",
                     f"{prefix}start.joints prescribe {given - len(COORDINATES)} joint(s) not driven by a "
                     f"motion actuator ({', '.join(independent_start_joints(rc)) or 'none'}); with the object's "
                     f"x, y, phi that is {given} "
                     f"coordinates, but the {rc.kind} model has {dof} degrees of freedom: prescribe "
                     f"{'one more joint' if given + 1 == dof else f'{dof - given} more joints' if given < dof else f'{given - dof} fewer'}")
