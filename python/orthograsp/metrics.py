"""Grasp metrics (ARCHITECTURE.md, CONCEPT.md §8) and equilibrium checks. SI inside.

* F_hold   = sum of the normal contact forces on the object over all contacts;
* F_finger = the same over the finger contacts (group "finger": PP, IP, DP);
* F_pull   = mu_pull * F_hold (mu_pull = 0.12, the paper's measured friction);
* torque ratio = M_PIP / M_MCP: M_MCP is the moment about the MCP joint of all finger
  contact forces acting on the hand, M_PIP the moment about the PIP joint of the
  contact forces on the phalanges distal of it (IP, DP); both positive in the joint's
  extension sense (the torque the joint has to resist).

The pure functions (:func:`hold_forces`, :func:`moment_about`, :func:`torque_ratio`)
work on :class:`ContactData` and can be checked by hand; :func:`grasp_metrics` applies
them to a kernel state.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence

import numpy as np

from . import _core

__all__ = ["ContactData", "GraspMetrics", "hold_forces", "moment_about", "torque_ratio", "contact_data",
           "grasp_metrics", "EquilibriumChecks", "equilibrium_checks", "virtual_displacements"]


@dataclass
class ContactData:
    """One contact as seen by the metrics (SI, world frame).

    normal: unit vector from the hand element towards the object centre; the object
    receives normal_force * normal + tangential_force * tangent, the hand the opposite,
    at `point`."""

    element: str
    group: str  # "finger" or "support"
    point: np.ndarray
    normal: np.ndarray
    normal_force: float
    tangent: np.ndarray = field(default_factory=lambda: np.zeros(2))
    tangential_force: float = 0.0
    indentation: float = 0.0

    def force_on_object(self) -> np.ndarray:
        return self.normal_force * np.asarray(self.normal) + self.tangential_force * np.asarray(self.tangent)

    def force_on_hand(self) -> np.ndarray:
        return -self.force_on_object()


def hold_forces(contacts: Iterable[ContactData]) -> Dict[str, float]:
    """F_hold (all contacts) and F_finger (group "finger"), N."""
    contacts = list(contacts)
    total = float(sum(c.normal_force for c in contacts))
    finger = float(sum(c.normal_force for c in contacts if c.group == "finger"))
    return {"F_hold": total, "F_finger": finger}


def moment_about(centre: Sequence[float], contacts: Iterable[ContactData], extension_sign: float) -> float:
    """Moment about `centre` of the contact forces acting on the hand, N m, positive in
    the extension sense (extension_sign = +1 when extension is counter-clockwise)."""
    centre = np.asarray(centre, dtype=float)
    total = 0.0
    for c in contacts:
        r = np.asarray(c.point, dtype=float) - centre
        f = c.force_on_hand()
        total += r[0] * f[1] - r[1] * f[0]
    return extension_sign * total


def torque_ratio(mcp_centre, pip_centre, contacts: Iterable[ContactData], pip_elements: Sequence[str],
                 extension_sign: float) -> Dict[str, float]:
    """M_MCP (finger contacts about the MCP), M_PIP (pip_elements about the PIP) and their
    ratio (NaN when M_MCP is 0)."""
    finger = [c for c in contacts if c.group == "finger"]
    m_mcp = moment_about(mcp_centre, finger, extension_sign)
    m_pip = moment_about(pip_centre, [c for c in finger if c.element in pip_elements], extension_sign)
    ratio = m_pip / m_mcp if m_mcp != 0.0 else math.nan
    return {"M_MCP": m_mcp, "M_PIP": m_pip, "ratio": ratio}


def contact_data(rc, reports) -> List[ContactData]:
    """ContactData from kernel ContactReports, named and grouped as in the concept."""
    out = []
    for r in reports:
        c = rc.contacts[r.name]
        out.append(ContactData(r.name, c.group, np.array(r.point), np.array(r.normal), float(r.normal_force),
                               np.array(r.tangent), float(r.tangential_force), float(r.indentation)))
    return out


@dataclass
class GraspMetrics:
    F_hold_N: float
    F_hold_finger_N: float
    F_pull_N: float
    torque_ratio: float
    M_MCP_Nm: float
    M_PIP_Nm: float
    touching: List[str]  # elements whose normal force exceeds the touch threshold
    contacts: List[dict]  # per element: normal/tangential force (N), point and indentation (mm)
    joint_angles_deg: Dict[str, float]  # revolute joints, reported (flexion) convention
    cylinder_length_mm: float
    net_object_force_N: float

    def as_dict(self) -> dict:
        return asdict(self)


def _joint_centre(model, rc, q, joint: str) -> np.ndarray:
    return np.asarray(_core.point_position(model, q, rc.joints[joint].a))


def grasp_metrics(rc, model, q: np.ndarray, t: float = math.inf, v: Optional[np.ndarray] = None,
                  touch_threshold: Optional[float] = None) -> GraspMetrics:
    """All metrics of a configuration (static: v = None; dynamic: the final v)."""
    q = np.asarray(q, dtype=float)
    t_eval = 1e9 if not math.isfinite(t) else t
    reports = _core.contact_reports(model, t_eval, q, v) if v is not None else _core.contact_reports(model, t_eval, q)
    cd = contact_data(rc, reports)
    hf = hold_forces(cd)
    met = rc.metrics
    ext = -rc.joints[met.mcp_joint].sign  # flexion = sign * coordinate; extension is the opposite sense
    tr = torque_ratio(_joint_centre(model, rc, q, met.mcp_joint), _joint_centre(model, rc, q, met.pip_joint), cd,
                      met.pip_contacts, ext)
    threshold = rc.static.min_contact_force if touch_threshold is None else touch_threshold
    jc = np.asarray(_core.joint_coordinates(model, q))
    angles = {}
    for name, j in rc.joints.items():
        if j.type == "revolute":
            angles[name] = math.degrees(j.from_kernel(jc[model.joint_index(name)]))
    cyl = rc.joints[met.cylinder_joint].from_kernel(jc[model.joint_index(met.cylinder_joint)])
    net = np.sum([c.force_on_object() for c in cd], axis=0) if cd else np.zeros(2)
    contacts = [{"element": c.element, "group": c.group, "normal_force_N": c.normal_force,
                 "tangential_force_N": c.tangential_force, "point_mm": [1e3 * c.point[0], 1e3 * c.point[1]],
                 "indentation_mm": 1e3 * c.indentation} for c in cd]
    return GraspMetrics(hf["F_hold"], hf["F_finger"], met.pull_friction_coefficient * hf["F_hold"], tr["ratio"],
                        tr["M_MCP"], tr["M_PIP"], [c.element for c in cd if c.normal_force > threshold], contacts,
                        angles, 1e3 * cyl, float(np.linalg.norm(net)))


# ---- equilibrium checks (CONCEPT.md §8) ------------------------------------------------------
def virtual_displacements(rc, model, q: np.ndarray, independent: Sequence[str]) -> Dict[str, np.ndarray]:
    """For each independent coordinate (a joint name, or 'body.x|y|phi'), the admissible
    virtual displacement dq (Phi_q dq = 0) with unit change of that coordinate and the
    others fixed. Raises ValueError if they do not parametrise the motion."""
    n = model.num_coordinates
    rows = [np.asarray(_core.constraint_jacobian(model, q))]
    selectors = []
    for name in independent:
        row = np.zeros(n)
        if "." in name:
            body, comp = name.split(".")
            row[model.coordinate_index(body) + {"x": 0, "y": 1, "phi": 2}[comp]] = 1.0
        else:
            info = model.joint_info(name)
            if info["type"] != "revolute":
                raise ValueError(f"independent joint '{name}' must be revolute")
            for body, s in ((info["body_b"], 1.0), (info["body_a"], -1.0)):
                if body != "ground":
                    row[model.coordinate_index(body) + 2] += s
        selectors.append(row)
    A = np.vstack(rows + [np.array(selectors)])
    if A.shape[0] != n or np.linalg.matrix_rank(A) < n:
        raise ValueError(f"the independent coordinates {list(independent)} do not parametrise the "
                         f"{n - rows[0].shape[0]}-DOF motion")
    out = {}
    for k, name in enumerate(independent):
        rhs = np.zeros(n)
        rhs[rows[0].shape[0] + k] = 1.0
        out[name] = np.linalg.solve(A, rhs)
    return out


def _point_displacement(model, q, dq, body: str, x: np.ndarray) -> np.ndarray:
    """Virtual displacement of the body-fixed point at world position x."""
    if body == "ground":
        return np.zeros(2)
    i = model.coordinate_index(body)
    r = x - q[i:i + 2]
    return dq[i:i + 2] + dq[i + 2] * np.array([-r[1], r[0]])


@dataclass
class EquilibriumChecks:
    net_force_ratio: float  # |sum of contact forces on the object| / F_hold
    # per independent coordinate: actuator, springs (+ joint stops, dynamic), contacts, residual
    virtual_work: Dict[str, Dict[str, float]]
    max_relative_residual: float  # over the actuated coordinates: |residual| / |actuator work|
    max_relative_residual_all: float  # over all: |residual| / sum of |individual element works|
    gradient_consistency: float  # |sum of the element works + grad V . dq| / scale (bookkeeping check)
    closure: float  # max |Phi|

    def as_dict(self) -> dict:
        return asdict(self)


def equilibrium_checks(rc, model, q: np.ndarray, t: float = math.inf,
                       independent: Optional[Sequence[str]] = None) -> EquilibriumChecks:
    """Net object force, per-coordinate virtual work balance (actuator + springs + contacts
    = 0 for every admissible virtual displacement; in the dynamic model a joint pressed
    into its stiff stop adds the stop's work to the springs'), closure. Friction and
    damping are excluded (they vanish at rest); holds are assumed released (t after them)."""
    q = np.asarray(q, dtype=float)
    t_eval = 1e9 if not math.isfinite(t) else t
    obj = rc.metrics.object
    if independent is None:
        independent = list(rc.start.joints) + [f"{obj}.x", f"{obj}.y", f"{obj}.phi"]
    dqs = virtual_displacements(rc, model, q, independent)
    reports = _core.contact_reports(model, t_eval, q)
    jc = np.asarray(_core.joint_coordinates(model, q))
    grad = np.asarray(_core.potential_gradient(model, t_eval, q))
    shapes = rc.shapes
    f_hold = sum(r.normal_force for r in reports)
    net = np.sum([r.normal_force * np.asarray(r.normal) for r in reports], axis=0)
    terms = {}
    sizes = {}
    for name, dq in dqs.items():
        parts = []  # every element's (and every contact side's) work, for the scale
        w_act = 0.0
        for a in rc.actuators.values():
            pa = np.asarray(_core.point_position(model, q, a.a))
            pb = np.asarray(_core.point_position(model, q, a.b))
            u = (pb - pa) / np.linalg.norm(pb - pa)
            dpa = np.asarray(_core.point_velocity(model, q, dq, a.a))
            dpb = np.asarray(_core.point_velocity(model, q, dq, a.b))
            w_act += a.force * float(u @ (dpb - dpa))
            parts.append(a.force * float(u @ (dpb - dpa)))
        dtheta = np.asarray(_core.joint_rates(model, q, dq))
        w_spr = 0.0
        for s in rc.springs.values():
            j = rc.joints[s.joint]
            k = model.joint_index(s.joint)
            w_spr += -s.stiffness * (jc[k] - j.to_kernel(s.rest)) * dtheta[k]
            parts.append(-s.stiffness * (jc[k] - j.to_kernel(s.rest)) * dtheta[k])
        # dynamic model: stiff one-sided linear stops at joint limits (energy k (c - limit)^2 / 2)
        w_stop = 0.0
        if rc.kind == "dynamic":
            for j in rc.joints.values():
                if j.stop_stiffness <= 0.0:
                    continue
                k = model.joint_index(j.name)
                lo, hi = j.kernel_limits()
                pen = jc[k] - hi if jc[k] > hi else (jc[k] - lo if jc[k] < lo else 0.0)
                if pen != 0.0:
                    w_stop += -j.stop_stiffness * pen * dtheta[k]
                    parts.append(-j.stop_stiffness * pen * dtheta[k])
        w_con = 0.0
        for r in reports:
            if r.normal_force == 0.0:
                continue
            c = rc.contacts[r.name]
            f_obj = r.normal_force * np.asarray(r.normal)
            x = np.asarray(r.point)
            d_obj = _point_displacement(model, q, dq, shapes[c.circle].body, x)
            d_hand = _point_displacement(model, q, dq, shapes[c.segment].body, x)
            w_con += float(f_obj @ d_obj - f_obj @ d_hand)
            parts += [float(f_obj @ d_obj), float(f_obj @ d_hand)]
        sizes[name] = float(sum(abs(x) for x in parts))
        terms[name] = (float(w_act), float(w_spr) + float(w_stop), float(w_con), -float(grad @ dq))
    # Relative measures divide by the sum of the magnitudes of the individual works on that
    # coordinate (each actuator, spring and contact side), floored at 1e-9 of the largest such
    # sum (so that a coordinate on which nothing works, e.g. the object's spin, is not 0/0).
    floor = 1e-9 * max(list(sizes.values()) + [1e-300])
    vw = {}
    worst_act, worst_all, worst_grad = 0.0, 0.0, 0.0
    for name, (w_act, w_spr, w_con, w_grad) in terms.items():
        residual = w_act + w_spr + w_con
        scale = max(sizes[name], floor)
        worst_grad = max(worst_grad, abs(residual - w_grad) / max(scale, abs(w_grad)))
        vw[name] = {"actuator_J": w_act, "springs_J": w_spr, "contacts_J": w_con, "residual_J": residual,
                    "relative": abs(residual) / scale}
        worst_all = max(worst_all, abs(residual) / scale)
        if abs(w_act) > floor:
            worst_act = max(worst_act, abs(residual) / abs(w_act))
    closure = float(np.max(np.abs(_core.constraint_residual(model, q)))) if model.num_constraints else 0.0
    return EquilibriumChecks(float(np.linalg.norm(net)) / f_hold if f_hold > 0 else math.inf, vw, worst_act,
                             worst_all, worst_grad, closure)
