"""Forces at the orthosis-to-body fixations ("interfaces"), split into normal and shear
relative to the body's axis (the phalanx axis).

A concept marks its fixations in its own table::

    [interfaces.C]            # the name is the column prefix: C_normal_N, C_shear_N
    joint = "C"               # the joint that fixes the orthosis to the body
    skin_body = "PP"          # the body whose skin carries it (one of the joint's bodies)
    # axis = [1, 0]           # optional: the body's axis in its frame (default its x axis)
    # outward = [0, 1]        # optional: the skin's outward normal in the body frame; default:
    #                         # perpendicular to the axis, on the side of the fixation point

The force on the skin is what the orthosis exerts on `skin_body` at the joint: the joint's
reaction (from the result's multipliers) plus the forces of actuators whose end is that
same point (a cylinder hinged on a bracket loads the bracket directly, not through the
hinge joint). Components, in the skin body's frame at the state:

* ``normal_N``: along -outward, positive when the fixation presses into the skin;
* ``shear_N``: along the axis, positive distal (the axis direction).

Everything is SI inside; the reported columns are N.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from .. import _core
from ..concepts.interfaces import Interface
from ..concepts.planar import rotation
from .options import STATIC_TIME, static_options

__all__ = ["Interface", "InterfaceForce", "interface_forces", "interface_columns",
           "interface_column_names", "result_multipliers", "static_multipliers", "body_force_balance",
           "case_interfaces", "interfaces_json"]



@dataclass(frozen=True)
class InterfaceForce:
    name: str
    force: np.ndarray  # N, world: what the orthosis exerts on the skin body
    point: np.ndarray  # m, world
    normal_N: float
    shear_N: float
    inward: np.ndarray  # world unit vector into the skin
    axis: np.ndarray  # world unit vector along the body axis


def _angle(model, q, body: str) -> float:
    return 0.0 if body == "ground" else float(q[model.coordinate_index(body) + 2])


def _actuator_force_on(model, q, t: float, name: str, a, point: str) -> np.ndarray:
    """The force actuator `name` (ends a.a, a.b) exerts on its end `point` at time t (it
    pushes its ends apart; its magnitude is the kernel's, ramp included)."""
    pa = np.asarray(_core.point_position(model, q, a.a))
    pb = np.asarray(_core.point_position(model, q, a.b))
    u = (pb - pa) / np.linalg.norm(pb - pa)
    return _core.actuator_force(model, name, t) * (u if point == a.b else -u)


def _prismatic_drive_force_on(rc, model, q: np.ndarray, lam: np.ndarray, a, body: str) -> List[np.ndarray]:
    """The force a motion actuator on a prismatic joint exerts on `body` (one of the joint's
    two): its effort -lam_row along the joint's axis, on body b, the opposite on body a."""
    info = model.joint_info(a.joint)
    if body not in (info["body_a"], info["body_b"]):
        return []
    axis = rotation(_angle(model, q, info["body_a"])) @ np.asarray(rc.joints[a.joint].axis)
    force = -float(np.asarray(lam)[model.drive_row(a.name)]) * axis
    return [force if body == info["body_b"] else -force]


def interface_forces(rc, model, q: np.ndarray, lam: np.ndarray, t: float = STATIC_TIME) -> Dict[str, InterfaceForce]:
    """The force on the skin at every declared interface, at state q and time t with
    multipliers lam (the convention of the kernel's joint_reaction)."""
    q = np.asarray(q, dtype=float)
    lam = np.asarray(lam, dtype=float)
    out = {}
    for it in rc.interfaces.values():
        info = model.joint_info(it.joint)
        r = np.asarray(_core.joint_reaction(model, q, lam, it.joint))[:2]  # on body b
        f = r if info["body_b"] == it.skin_body else -r
        for a in it.actuators:
            f = f + _actuator_force_on(model, q, t, a, rc.actuators[a], it.skin_point)
        rot = rotation(_angle(model, q, it.skin_body))
        axis = rot @ np.asarray(it.axis)
        inward = -(rot @ np.asarray(it.outward))
        out[it.name] = InterfaceForce(it.name, f, np.asarray(_core.point_position(model, q, it.skin_point)),
                                      float(f @ inward), float(f @ axis), inward, axis)
    return out


def interface_column_names(rc) -> List[str]:
    names = []
    for name in rc.interfaces:
        names += [f"{name}_normal_N", f"{name}_shear_N"]
    return names


def interface_columns(forces: Optional[Mapping[str, InterfaceForce]], rc=None) -> Dict[str, Optional[float]]:
    """Flat columns {C_normal_N, C_shear_N, ...}; None for every column when forces is None."""
    if forces is None:
        return {k: None for k in (interface_column_names(rc) if rc is not None else [])}
    out: Dict[str, Optional[float]] = {}
    for name, f in forces.items():
        out[f"{name}_normal_N"] = f.normal_N
        out[f"{name}_shear_N"] = f.shear_N
    return out


def static_multipliers(built, q: np.ndarray) -> Optional[np.ndarray]:
    """The multipliers of the static model at the equilibrium q: a static solve started
    at q (no stiffness continuation), whose state must stay at q (else None)."""
    again = _core.StaticSolver(built.model, static_options(built, continuation=False)).solve(np.asarray(q, dtype=float))
    if again.status != _core.SolveStatus.CONVERGED or np.max(np.abs(np.asarray(again.q) - q)) > 1e-9:
        return None
    return np.asarray(again.lam)


def result_multipliers(built, solver_result, q: np.ndarray) -> Optional[np.ndarray]:
    """The multipliers at q: the solver result's own when its state is q; otherwise (the
    caller selected another minimum) those of a static solve from q."""
    q = np.asarray(q, dtype=float)
    rq, lam = np.asarray(solver_result.q), np.asarray(solver_result.lam)
    if rq.shape == q.shape and lam.size == built.model.num_constraints and np.array_equal(rq, q):
        return lam
    return static_multipliers(built, q) if built.kind == "static" else None


def body_force_balance(rc, model, q: np.ndarray, lam: np.ndarray, body: str, t: float = STATIC_TIME,
                       v: Optional[np.ndarray] = None, replace: Optional[Mapping[str, np.ndarray]] = None,
                       onset: Optional[np.ndarray] = None) -> Tuple[np.ndarray, float]:
    """Sum of the forces on `body`'s free body (joint reactions from lam, contact forces,
    actuators ending on it) and the largest single force (the scale). Dynamic states: pass
    v and the contacts' onset velocities (the hysteresis laws depend on them). `replace` maps a
    joint name to the force to use for it instead of its reaction (e.g. an interface's
    reported force, actuators at that point included)."""
    q = np.asarray(q, dtype=float)
    replace = dict(replace or {})
    forces: List[np.ndarray] = []
    covered_points = set()
    for jn in model.joint_names:
        info = model.joint_info(jn)
        if body not in (info["body_a"], info["body_b"]):
            continue
        if jn in replace:
            forces.append(np.asarray(replace[jn], dtype=float))
            j = rc.joints[jn]
            covered_points.add(j.a if j.a.startswith(body + "/") else j.b)
            continue
        r = np.asarray(_core.joint_reaction(model, q, lam, jn))[:2]
        forces.append(r if info["body_b"] == body else -r)
    for a in rc.actuators.values():
        if a.kind == "motion" and rc.joints[a.joint].type == "prismatic":
            forces += _prismatic_drive_force_on(rc, model, q, lam, a, body)
        for end in (a.a, a.b):
            if end.split("/")[0] == body and end not in covered_points:
                forces.append(_actuator_force_on(model, q, t, a.name, a, end))
    t_eval = t if math.isfinite(t) else STATIC_TIME
    if v is None:
        reports = _core.contact_reports(model, t_eval, q)
    else:
        reports = _core.contact_reports(model, t_eval, q, v, onset) if onset is not None else \
            _core.contact_reports(model, t_eval, q, v)
    for rep in reports:
        c = rc.contacts[rep.name]
        f_obj = rep.normal_force * np.asarray(rep.normal) + rep.tangential_force * np.asarray(rep.tangent)
        if rc.shapes[c.segment].body == body:
            forces.append(-f_obj)
        if rc.shapes[c.circle].body == body:
            forces.append(f_obj)
    total = np.sum(forces, axis=0) if forces else np.zeros(2)
    scale = max([float(np.linalg.norm(f)) for f in forces] + [0.0])
    return total, scale


def case_interfaces(built, solver_result, q: Optional[np.ndarray], t: float = STATIC_TIME
                    ) -> Optional[Dict[str, InterfaceForce]]:
    """Interface forces of a solved case (None when the concept declares none, or no
    multipliers are available at q)."""
    if q is None or not built.rc.interfaces:
        return None
    lam = result_multipliers(built, solver_result, q)
    if lam is None:
        return None
    return interface_forces(built.rc, built.model, q, lam, t)


def interfaces_json(forces: Optional[Mapping[str, InterfaceForce]]) -> Dict[str, Any]:
    """Per interface: force on the skin (world, N), point (mm), normal and shear (N)."""
    if not forces:
        return {}
    return {n: {"normal_N": f.normal_N, "shear_N": f.shear_N, "force_N": [float(x) for x in f.force],
                "point_mm": [1e3 * float(x) for x in f.point]} for n, f in forces.items()}
