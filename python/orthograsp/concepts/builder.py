"""Resolved concept (SI) -> kernel ModelSpec / Model, and the assembled start state.

The builder is generic: it knows nothing about hands. Per model kind:

* static : actuators at their final (constant) value, no holds, no friction (the
  static model is frictionless [P]), no joint stops (limits are inequalities);
* dynamic: actuators with their ramp profile, holds, friction, joint stops.

A motion actuator is a drive (one more constraint row): the static model holds its joint at
the final position, the dynamic one moves it there from its start value (concepts/actuators.py).
"""
from __future__ import annotations

import math
from typing import Dict, Optional, Tuple

import numpy as np

from .. import _core
from .actuators import add_actuator, driven_joints, start_time
from .cables import add_cables
from .loads import add_loads
from .errors import ConceptError
from .resolved import Resolved
from .planar import rotation

__all__ = ["GeometryError", "build_spec", "build_model", "start_state", "initial_guess", "Built", "build"]


SPRING_PREFIX = "spring_"  # a concept spring's kernel element is named spring_<name>


class GeometryError(ConceptError):
    """The concept's geometry cannot be assembled (loops do not close, wrong branch, limits)."""


def build_spec(rc: Resolved) -> "_core.ModelSpec":
    dyn = rc.kind == "dynamic"
    s = _core.ModelSpec(rc.name)
    for b in rc.bodies.values():
        if b.name != "ground":
            s.add_body(b.name, b.mass, b.inertia, com=list(b.com))
    for b in rc.bodies.values():
        for pname, xy in b.points.items():
            s.add_point(b.name, pname, list(xy))
    for j in rc.joints.values():
        lo, hi = j.kernel_limits()
        ks, cs = (j.stop_stiffness, j.stop_damping) if dyn else (0.0, 0.0)
        if j.type == "revolute":
            s.add_revolute(j.name, j.a, j.b, lower=lo, upper=hi, stop_stiffness=ks, stop_damping=cs)
        else:
            s.add_prismatic(j.name, j.a, j.b, axis=list(j.axis), angle=j.angle, lower=lo, upper=hi,
                            stop_stiffness=ks, stop_damping=cs)
    for sp in rc.springs.values():
        j = rc.joints[sp.joint]
        if sp.profile_coordinate:  # a measured or tabulated characteristic (concepts/spring_profiles.py)
            coordinate, force = j.profile_to_kernel(sp.profile_coordinate, sp.profile_force)
            s.add_profile_spring(f"{SPRING_PREFIX}{sp.name}", sp.joint, coordinate, force,
                                 damping=sp.damping if dyn else 0.0)
            continue
        s.add_joint_spring(f"{SPRING_PREFIX}{sp.name}", sp.joint, sp.stiffness, rest=j.to_kernel(sp.rest),
                           damping=sp.damping if dyn else 0.0)
    for a in rc.actuators.values():
        if a.kind != "pressure":
            add_actuator(s, rc, a, dyn)  # force, torque, motion: concepts/actuators.py
        elif dyn and a.dynamic_profile != "constant":
            s.add_actuator(a.name, a.a, a.b, a.area, a.pressure, profile=a.dynamic_profile, start_value=0.0,
                           start_time=a.ramp_start, end_time=a.ramp_end)
        else:
            s.add_actuator(a.name, a.a, a.b, a.area, a.pressure)
    add_cables(s, rc.cables, dyn)  # [cables.<name>]: concepts/cables.py
    add_loads(s, rc.loads, rc.gravity, dyn)  # [loads.<name>], [gravity]: concepts/loads.py
    for sh in rc.shapes.values():
        if sh.type == "circle":
            s.add_circle(sh.name, sh.body, list(sh.a), sh.radius)
        elif sh.type == "ellipse":
            s.add_ellipse(sh.name, sh.body, list(sh.a), list(sh.semi_axes), sh.angle)
        elif sh.type == "polygon":
            s.add_polygon(sh.name, sh.body, [list(v) for v in sh.vertices], sh.radius)
        else:
            s.add_segment(sh.name, sh.body, list(sh.a), list(sh.b))
    for c in rc.contacts.values():
        s.add_contact(c.name, c.circle, c.segment, law=c.law, stiffness=c.stiffness, exponent=c.exponent,
                      restitution=c.restitution, onset_velocity_floor=c.onset_velocity_floor,
                      friction=c.friction if dyn else 0.0, transition_velocity=c.transition_velocity)
    for q in rc.inequalities.values():
        if q.type == "point_line_distance":
            s.add_point_line_distance(q.name, q.p1, q.p2, q.p3, lower=q.lower, upper=q.upper)
        elif q.type == "turn_sine":
            s.add_turn_sine(q.name, q.p1, q.p2, q.p3, lower=q.lower, upper=q.upper)
        else:
            s.add_contact_gap(q.name, q.contact, lower=q.lower, upper=q.upper)
    if dyn:
        for h in rc.holds.values():
            if h.type == "body":
                s.add_body_hold(h.name, h.point, list(h.target), h.angle, h.stiffness, h.damping,
                                h.angular_stiffness, h.angular_damping, h.release_time)
            else:
                j = rc.joints[h.joint]
                s.add_joint_hold(h.name, h.joint, j.to_kernel(h.target_value), h.stiffness, h.damping,
                                 h.release_time)
    g = rc.grasp  # the kernel decides what a grasp is; unset thresholds keep the kernel's defaults
    rule = {k: v for k, v in (("contact_force_threshold", g.min_contact_force),
                              ("net_force_ratio", g.max_net_force_ratio)) if v is not None}
    s.set_grasp_rule(rc.roles.object, dict(g.groups), **rule)
    return s


def build_model(rc: Resolved) -> "_core.Model":
    try:
        return _core.Model(build_spec(rc))
    except ValueError as exc:  # ModelError
        raise ConceptError(rc.source, "", f"the kernel rejects the model: {exc}") from None


def initial_guess(rc: Resolved, model: "_core.Model") -> np.ndarray:
    """Forward kinematics over a spanning tree of the joints, from the start values and
    guesses (unknown joint coordinates 0); loops are left open for the assembly to close."""
    pose: Dict[str, Tuple[np.ndarray, float]] = {"ground": (np.zeros(2), 0.0)}
    values = {**rc.start.guess, **rc.start.joints}
    obj = rc.roles.object
    pose[obj] = (np.array(rc.start.object, dtype=float), 0.0)

    def local(ref: str) -> np.ndarray:
        body, p = ref.split("/")
        return np.array(rc.bodies[body].points[p], dtype=float)

    progress = True
    while progress:
        progress = False
        for j in rc.joints.values():
            ba, bb = j.a.split("/")[0], j.b.split("/")[0]
            if (ba in pose) == (bb in pose):
                continue
            coord = j.to_kernel(values[j.name]) if j.name in values else 0.0
            if j.type == "prismatic" and j.name not in values:
                lo, hi = j.kernel_limits()
                coord = 0.5 * (lo + hi) if math.isfinite(lo) and math.isfinite(hi) else 0.0
            if ba in pose:
                oa, aa = pose[ba]
                pa = oa + rotation(aa) @ local(j.a)
                if j.type == "revolute":
                    ab, pb = aa + coord, pa
                else:
                    ab = aa + j.angle
                    pb = pa + coord * (rotation(aa) @ np.array(j.axis))
                pose[bb] = (pb - rotation(ab) @ local(j.b), ab)
            else:
                ob, ab = pose[bb]
                pb = ob + rotation(ab) @ local(j.b)
                if j.type == "revolute":
                    aa, pa = ab - coord, pb
                else:
                    aa = ab - j.angle
                    pa = pb - coord * (rotation(aa) @ np.array(j.axis))
                pose[ba] = (pa - rotation(aa) @ local(j.a), aa)
            progress = True
    q = np.zeros(model.num_coordinates)
    for name in model.body_names[1:]:
        if name not in pose:
            raise GeometryError(rc.source, "joints", f"body '{name}' is not connected to ground by any joint")
        o, a = pose[name]
        i = model.coordinate_index(name)
        q[i:i + 2] = o + rotation(a) @ np.array(rc.bodies[name].com)
        q[i + 2] = a
    return q


def start_state(rc: Resolved, model: "_core.Model") -> np.ndarray:
    """The assembled start configuration (SI): start joints prescribed, object placed,
    loops closed from the guess; checked against the joint limits and inequalities."""
    guess = initial_guess(rc, model)
    driven = driven_joints(rc)  # a motion actuator prescribes its joint (at the start time's value)
    joints = {name: rc.joints[name].to_kernel(v) for name, v in rc.start.joints.items() if name not in driven}
    obj = rc.roles.object
    bodies = {f"{obj}.x": rc.start.object[0], f"{obj}.y": rc.start.object[1], f"{obj}.phi": 0.0}
    t0 = start_time(rc)
    try:
        q = np.asarray(_core.assemble(model, guess, joints=joints, bodies=bodies, t=t0))
    except (RuntimeError, ValueError) as exc:
        raise GeometryError(rc.source, "start", f"impossible geometry: {exc}") from None
    check_configuration(rc, model, q, "start", t=t0)
    return q


def check_configuration(rc: Resolved, model: "_core.Model", q: np.ndarray, path: str,
                        tolerance: float = 1e-9, t: float = _core.STATIC_TIME) -> None:
    """Raise GeometryError if q violates closure (at time t: the drives' rows), a joint limit
    or an inequality."""
    res = np.abs(np.asarray(_core.constraint_residual(model, q, t)))
    if res.size and res.max() > 1e-8:
        raise GeometryError(rc.source, path, f"impossible geometry: loops do not close (|Phi| = {res.max():.3g})")
    h = np.asarray(_core.inequality_values(model, q))
    bounds = np.asarray(model.inequality_bounds)
    for k, name in enumerate(model.inequality_names):
        lo, hi = bounds[k]
        scale = max(1.0, abs(lo) if math.isfinite(lo) else 0.0, abs(hi) if math.isfinite(hi) else 0.0)
        if h[k] < lo - tolerance * scale or h[k] > hi + tolerance * scale:
            raise GeometryError(rc.source, path,
                                f"impossible geometry: inequality '{name}' = {h[k]:.6g} outside [{lo:.6g}, {hi:.6g}]"
                                " (SI units)")


class Built:
    """A concept resolved and built for one model kind: resolved data, model and start."""

    def __init__(self, rc: Resolved, model: "Optional[_core.Model]" = None):
        self.rc = rc
        self.model = model if model is not None else build_model(rc)  # model: rc's, built already
        self.q0 = start_state(rc, self.model)

    @property
    def kind(self) -> str:
        return self.rc.kind


def build(concept, kind: str = "static") -> Built:
    """Resolve `concept` for `kind` and build it (one resolution, one model)."""
    return Built(concept.resolve(kind))
