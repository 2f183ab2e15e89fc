"""Grasp metrics and equilibrium checks of one state. SI inside.

Which metrics exist follows the concept's [roles] (docs/concept_schema.md); a metric whose
role is not declared is None (omitted from rows and JSON):

* F_hold   = the kernel's grasp evaluation: the sum of the normal contact forces on the object;
* F_hold per grasp group (e.g. "finger") = the same over that group's contacts;
* F_pull   = mu_pull * F_hold (roles.pull_friction_coefficient);
* torque ratio = M_PIP / M_MCP (roles.mcp_joint, pip_joint): M_MCP is the moment about the
  MCP joint of the forces of the contacts on the finger beyond it (:func:`contacts_beyond`;
  roles.mcp_contacts, if declared, must be that set), M_PIP the same about the PIP joint;
  both positive in the joint's extension sense (the torque the joint has to resist);
* stroke_mm = the reported coordinate of roles.stroke_joint (the old name
  cylinder_length_mm reads the same for one release); actuator_force_N or
  actuator_torque_Nm = the effort of roles.actuator (:func:`actuator_effort`).

The pure functions (:func:`hold_forces`, :func:`moment_about`, :func:`torque_ratio`)
work on :class:`ContactData` and can be checked by hand; :func:`grasp_metrics` applies
them to a kernel state.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence

import numpy as np

from .. import _core
from ..concepts import ConceptError
from ..concepts.actuators import independent_start_joints
from ..concepts.builder import SPRING_PREFIX
from .options import STATIC_TIME

__all__ = ["ContactData", "GraspMetrics", "TORQUE_RATIO_UNDEFINED", "hold_forces", "moment_about", "torque_ratio", "contact_data",
           "grasp_metrics", "actuator_effort", "effort_column", "bodies_beyond", "contacts_beyond", "torque_ratio_contacts",
           "EquilibriumChecks", "equilibrium_checks", "virtual_displacements",
           "EQUILIBRIUM_TOLERANCE", "RELATIVE_FLOOR", "WORK_KINDS"]


@dataclass
class ContactData:
    """One contact as seen by the metrics (SI, world frame).

    normal: unit vector from the hand element towards the object centre; the object
    receives normal_force * normal + tangential_force * tangent, the hand the opposite,
    at `point`."""

    element: str
    group: str  # the grasp group of the contact ("" if in none)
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


def hold_forces(contacts: Iterable[ContactData], groups: Sequence[str]) -> Dict[str, float]:
    """The normal force on the object per grasp group, N."""
    contacts = list(contacts)
    return {g: float(sum(c.normal_force for c in contacts if c.group == g)) for g in groups}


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


def torque_ratio(mcp_centre, pip_centre, contacts: Iterable[ContactData], mcp_elements: Sequence[str],
                 pip_elements: Sequence[str], extension_sign: float) -> Dict[str, float]:
    """M_MCP (mcp_elements about the MCP), M_PIP (pip_elements about the PIP) and their
    ratio (NaN when M_MCP is 0)."""
    contacts = list(contacts)
    m_mcp = moment_about(mcp_centre, [c for c in contacts if c.element in mcp_elements], extension_sign)
    m_pip = moment_about(pip_centre, [c for c in contacts if c.element in pip_elements], extension_sign)
    ratio = m_pip / m_mcp if m_mcp != 0.0 else math.nan
    return {"M_MCP": m_mcp, "M_PIP": m_pip, "ratio": ratio}


def _body(ref: str) -> str:
    return ref.split("/")[0]


def bodies_beyond(rc, joint: str) -> List[str]:
    """The bodies of the finger chain beyond `joint`: those joined to its distal body through
    the hand's joints without passing the joint itself, in concept order. The hand is every
    body that is neither the object nor an orthosis part (a linkage closing back through an
    orthosis does not make the metacarpal "beyond" the MCP). The distal body is the one whose
    side does not reach the ground (else the joint's b body). ValueError if both bodies of the
    joint are on one side (the joint lies on a loop of the hand)."""
    hand = {n for n, b in rc.bodies.items() if b.role not in ("orthosis", "object") and n != rc.roles.object}
    edges = [(_body(j.a), _body(j.b)) for n, j in rc.joints.items()
             if n != joint and _body(j.a) in hand and _body(j.b) in hand]

    def side(start: str) -> set:
        seen, todo = {start}, [start]
        while todo:
            x = todo.pop()
            for a, b in edges:
                for u, w in ((a, b), (b, a)):
                    if u == x and w not in seen:
                        seen.add(w)
                        todo.append(w)
        return seen

    j = rc.joints[joint]
    a_side, b_side = side(_body(j.a)), side(_body(j.b))
    if a_side & b_side:
        raise ValueError(f"joint '{joint}' lies on a loop of the hand's bodies: nothing is beyond it")
    beyond = a_side if "ground" in b_side and "ground" not in a_side else b_side
    return [n for n in rc.bodies if n in beyond]


def contacts_beyond(rc, joint: str) -> List[str]:
    """The contacts whose hand side is on a body beyond `joint` (:func:`bodies_beyond`), and
    whose other side is not (a contact inside the chain loads no joint of it)."""
    beyond = set(bodies_beyond(rc, joint))
    out = []
    for name, c in rc.contacts.items():
        sides = (rc.shapes[c.circle].body in beyond, rc.shapes[c.segment].body in beyond)
        if sides[0] != sides[1]:
            out.append(name)
    return out


def torque_ratio_contacts(rc) -> Dict[str, List[str]]:
    """{"mcp": contacts, "pip": contacts} of the torque ratio: each joint's contacts beyond it
    (:func:`contacts_beyond`). A declared roles.mcp_contacts / roles.pip_contacts must be that
    set; ConceptError naming the role otherwise (a contact not beyond the joint, or one left out)."""
    ro = rc.roles
    out = {}
    for key, joint, declared in (("mcp", ro.mcp_joint, ro.mcp_contacts), ("pip", ro.pip_joint, ro.pip_contacts)):
        try:
            derived = contacts_beyond(rc, joint)
        except ValueError as exc:
            raise ConceptError(rc.source, f"roles.{key}_joint", str(exc)) from None
        if declared:
            extra = [c for c in declared if c not in derived]
            missing = [c for c in derived if c not in declared]
            if extra or missing:
                beyond = ", ".join(bodies_beyond(rc, joint))
                what = ([f"{', '.join(extra)} not on a body beyond joint '{joint}'"] * bool(extra)
                        + [f"{', '.join(missing)} left out"] * bool(missing))
                raise ConceptError(rc.source, f"roles.{key}_contacts",
                                   f"must be the contacts on the bodies beyond joint '{joint}' ({beyond}): "
                                   f"[{', '.join(derived)}]; {' and '.join(what)} (or leave it out: it is derived)")
        out[key] = list(declared) if declared else derived
    return out


def contact_data(rc, reports) -> List[ContactData]:
    """ContactData from kernel ContactReports, named and grouped as in the concept."""
    group_of = {c: g for g, names in rc.grasp.groups.items() for c in names}
    return [ContactData(r.name, group_of.get(r.name, ""), np.array(r.point), np.array(r.normal),
                        float(r.normal_force), np.array(r.tangent), float(r.tangential_force), float(r.indentation))
            for r in reports]


# The torque ratio M_PIP / M_MCP is undefined (NaN) when no contact force acts beyond the MCP joint.
TORQUE_RATIO_UNDEFINED = "undefined: no moment about the MCP joint, no force on the contacts beyond it"


@dataclass
class GraspMetrics:
    F_hold_N: float  # the kernel's grasp evaluation
    F_hold_groups_N: Dict[str, float]  # per grasp group
    touching: List[str]  # contacts above the grasp rule's threshold (the kernel's evaluation)
    contacts: List[dict]  # per contact: normal/tangential force (N), point and indentation (mm)
    joint_angles_deg: Dict[str, float]  # revolute joints, reported convention
    net_object_force_N: float  # |net contact force on the object| (the kernel's evaluation)
    F_pull_N: Optional[float] = None  # roles.pull_friction_coefficient
    torque_ratio: Optional[float] = None  # roles.mcp_joint + pip_joint
    M_MCP_Nm: Optional[float] = None
    M_PIP_Nm: Optional[float] = None
    stroke_mm: Optional[float] = None  # roles.stroke_joint
    actuator_force_N: Optional[float] = None  # roles.actuator: a pressure's, a force's, a prismatic motion's
    actuator_torque_Nm: Optional[float] = None  # roles.actuator: a torque's, a revolute motion's

    @property
    def torque_ratio_undefined(self) -> str:
        """Why the torque ratio has no value ('' when it has one, or the concept declares none)."""
        if self.torque_ratio is None or math.isfinite(self.torque_ratio):
            return ""
        return TORQUE_RATIO_UNDEFINED

    @property
    def cylinder_length_mm(self) -> Optional[float]:
        """The old name of stroke_mm, kept for one release."""
        return self.stroke_mm

    def as_dict(self) -> dict:
        return asdict(self)


def _joint_centre(model, rc, q, joint: str) -> np.ndarray:
    return np.asarray(_core.point_position(model, q, rc.joints[joint].a))


def actuator_effort(rc, model, name: str, t: float, lam: Optional[np.ndarray]) -> Optional[float]:
    """What actuator `name` applies at time t: the force (N) along its points (pressure,
    force), or on its joint's reported coordinate the torque (N m; torque, revolute motion)
    or the force (N; prismatic motion). A motion's is its drive row's multiplier: the drive
    applies -lam_row on the kernel coordinate (M v' + Phi_q^T lam = f). None without lam."""
    a = rc.actuators[name]
    if a.between_points:
        return float(_core.actuator_force(model, name, t))  # the kernel's, at t
    sign = rc.joints[a.joint].sign  # a reported sense's work: T_r d(sign q) = (sign T_r) dq
    if a.kind == "torque":
        return float(sign * _core.actuator_torque(model, name, t))
    if lam is None or np.asarray(lam).size != model.num_constraints:
        return None
    return float(-sign * np.asarray(lam)[model.drive_row(name)])


def effort_column(rc, name: str) -> str:
    """The metric an actuator's effort is reported as: actuator_force_N or actuator_torque_Nm."""
    a = rc.actuators[name]
    if a.between_points or (a.kind == "motion" and rc.joints[a.joint].type == "prismatic"):
        return "actuator_force_N"
    return "actuator_torque_Nm"


def grasp_metrics(rc, model, q: np.ndarray, grasp: Dict, t: float, v: Optional[np.ndarray] = None,
                  lam: Optional[np.ndarray] = None) -> GraspMetrics:
    """The metrics of a configuration (static: v = None; dynamic: the final v), from the
    kernel's contact reports and its grasp evaluation `grasp` at the same state (t, q, v);
    lam, the solver's multipliers at q, gives a motion actuator's effort."""
    q = np.asarray(q, dtype=float)
    reports = _core.contact_reports(model, t, q, v) if v is not None else _core.contact_reports(model, t, q)
    cd = contact_data(rc, reports)
    ro = rc.roles
    jc = np.asarray(_core.joint_coordinates(model, q))
    angles = {name: math.degrees(j.from_kernel(jc[model.joint_index(name)]))
              for name, j in rc.joints.items() if j.type == "revolute"}
    contacts = [{"element": c.element, "group": c.group, "normal_force_N": c.normal_force,
                 "tangential_force_N": c.tangential_force, "point_mm": [1e3 * c.point[0], 1e3 * c.point[1]],
                 "indentation_mm": 1e3 * c.indentation,
                 "force_on_object_N": [float(x) for x in c.force_on_object()]} for c in cd]
    f_hold = float(grasp["hold_force_N"])
    out = GraspMetrics(f_hold, hold_forces(cd, list(rc.grasp.groups)), list(grasp["touching"]), contacts, angles,
                       float(np.linalg.norm(grasp["net_force_N"])))
    if ro.pull_friction_coefficient is not None:
        out.F_pull_N = ro.pull_friction_coefficient * f_hold
    if ro.has_torque_ratio:
        ext = -rc.joints[ro.mcp_joint].sign  # flexion = sign * coordinate; extension is the opposite sense
        chains = torque_ratio_contacts(rc)
        tr = torque_ratio(_joint_centre(model, rc, q, ro.mcp_joint), _joint_centre(model, rc, q, ro.pip_joint), cd,
                          chains["mcp"], chains["pip"], ext)
        out.torque_ratio, out.M_MCP_Nm, out.M_PIP_Nm = float(tr["ratio"]), float(tr["M_MCP"]), float(tr["M_PIP"])
    if ro.stroke_joint:
        j = rc.joints[ro.stroke_joint]
        out.stroke_mm = float(1e3 * j.from_kernel(jc[model.joint_index(j.name)]))
    if ro.actuator:
        setattr(out, effort_column(rc, ro.actuator), actuator_effort(rc, model, ro.actuator, t, lam))
    return out


# ---- equilibrium checks (docs/formulation.md) ------------------------------------------------------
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
            if info["type"] == "revolute":  # phi_B - phi_A
                for body, s in ((info["body_b"], 1.0), (info["body_a"], -1.0)):
                    if body != "ground":
                        row[model.coordinate_index(body) + 2] += s
            elif info["type"] == "prismatic":  # the slide's gradient at q (its rates are linear in dq)
                k = model.joint_index(name)
                row = np.array([_core.joint_rates(model, q, e)[k] for e in np.eye(n)])
            else:
                raise ValueError(f"independent joint '{name}' must be revolute or prismatic")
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


# A coordinate on which the elements' works are smaller than this fraction of the largest
# such sum among the coordinates of its kind (rotations, J/rad; translations, J/m) is measured
# against that floor: a spring near its rest alone on a joint then reads its residual against
# the forces that hold the object, not as a 100 % imbalance of the solver's last digits.
RELATIVE_FLOOR = 1e-3
# The check passes when the largest relative residual and the net force on the object over
# F_hold are at most this. Static: the solver's stationarity tolerance leaves ~1e-9. Dynamic:
# a settled state still creeps (settle_speed), and the damping of that creep is left out.
EQUILIBRIUM_TOLERANCE = {"static": 1e-6, "dynamic": 1e-4}
# An inequality of the static model (a joint limit, an [inequalities] entry) within this of
# its bound (m or rad) is taken as active: its reaction is a generalized force of the balance.
ACTIVE_INEQUALITY_TOLERANCE = 1e-6
WORK_KINDS = ("actuator_J", "springs_J", "cables_J", "contacts_J", "other_J", "limits_J")


@dataclass
class EquilibriumChecks:
    net_force_ratio: float  # |sum of contact forces on the object| / F_hold
    # per independent coordinate: the virtual work of each kind of element (WORK_KINDS; other_J
    # is every element the breakdown does not name: holds, loads, a new kind), their sum as
    # the kernel computes it (residual_J) and |residual| / the coordinate's scale (relative)
    virtual_work: Dict[str, Dict[str, float]]
    max_relative_residual: float  # the largest per-coordinate relative residual: the headline
    worst_coordinate: str  # where it is
    gradient_consistency: float  # the largest |other_J| / scale: the share the breakdown does not name
    closure: float  # max |Phi|
    tolerance: float = EQUILIBRIUM_TOLERANCE["static"]  # the model kind's (EQUILIBRIUM_TOLERANCE)

    def passed(self, tolerance: Optional[float] = None) -> bool:
        """The state balances every generalized force within `tolerance` (relative; default:
        the model kind's)."""
        tol = self.tolerance if tolerance is None else tolerance
        return bool(self.max_relative_residual <= tol and self.net_force_ratio <= tol)

    def failure(self) -> str:
        """What fails the check at the model kind's tolerance ('' when it passes): the
        virtual-work residual and the coordinate it is on, or the net force on the object."""
        if self.passed():
            return ""
        if not self.max_relative_residual <= self.tolerance:
            return (f"virtual-work residual {self.max_relative_residual:.3g} of the works on "
                    f"'{self.worst_coordinate}'")
        return f"net force on the object {self.net_force_ratio:.3g} of F_hold"

    def as_dict(self) -> dict:
        return asdict(self)


def _cable_works(rc, model, q, dq, t: float) -> List[float]:
    """Each cable span's virtual work -T dL (the kernel's element names; T its final tension:
    the static model's, and the dynamic model's once its ramp has ended). A span whose
    tension at t is still ramping is left to other_J, which the kernel's total counts."""
    out = []
    for c in rc.cables.values():
        if rc.kind == "dynamic" and c.dynamic_profile != "constant" and not t >= c.ramp_end:
            continue
        for span in c.spans():
            pts = [np.asarray(_core.point_position(model, q, p)) for p in span]
            dps = [np.asarray(_core.point_velocity(model, q, dq, p)) for p in span]
            d_len = sum(float((b - a) @ (db - da)) / float(np.linalg.norm(b - a))
                        for a, b, da, db in zip(pts, pts[1:], dps, dps[1:]))
            out.append(-c.tension * d_len)
    return out


def _named_works(rc, model, q, dq, t_eval, forces, reports, jc) -> Dict[str, List[float]]:
    """The virtual work along dq of every element of the kinds the breakdown names."""
    works: Dict[str, List[float]] = {k: [] for k in WORK_KINDS if k not in ("other_J", "limits_J")}
    dtheta = np.asarray(_core.joint_rates(model, q, dq))
    for a_name, a in rc.actuators.items():
        if a.kind == "torque":  # T dq on the joint's kernel coordinate
            works["actuator_J"].append(forces[a_name] * float(dtheta[model.joint_index(a.joint)]))
        if not a.between_points:  # a motion's joint is held by its drive: dq does not move it
            continue
        pa = np.asarray(_core.point_position(model, q, a.a))
        pb = np.asarray(_core.point_position(model, q, a.b))
        u = (pb - pa) / np.linalg.norm(pb - pa)
        dpa = np.asarray(_core.point_velocity(model, q, dq, a.a))
        dpb = np.asarray(_core.point_velocity(model, q, dq, a.b))
        works["actuator_J"].append(forces[a_name] * float(u @ (dpb - dpa)))
    for s in rc.springs.values():
        j = rc.joints[s.joint]
        k = model.joint_index(s.joint)
        if s.profile_coordinate:  # the kernel's fitted characteristic: its resisting force at the coordinate
            curve = model.force_info(f"{SPRING_PREFIX}{s.name}")["curve"]
            works["springs_J"].append(-curve.force(float(jc[k])) * dtheta[k])
            continue
        works["springs_J"].append(-s.stiffness * (jc[k] - j.to_kernel(s.rest)) * dtheta[k])
    if rc.kind == "dynamic":  # stiff one-sided linear stops at joint limits (energy k (c - limit)^2 / 2)
        for j in rc.joints.values():
            if j.stop_stiffness <= 0.0:
                continue
            k = model.joint_index(j.name)
            lo, hi = j.kernel_limits()
            pen = jc[k] - hi if jc[k] > hi else (jc[k] - lo if jc[k] < lo else 0.0)
            if pen != 0.0:
                works["springs_J"].append(-j.stop_stiffness * pen * dtheta[k])
    works["cables_J"] = _cable_works(rc, model, q, dq, t_eval)
    for r in reports:
        if r.normal_force == 0.0:
            continue
        c = rc.contacts[r.name]
        f_obj = r.normal_force * np.asarray(r.normal)
        x = np.asarray(r.point)
        # each side's work (the circle's and the segment's), for the scale
        works["contacts_J"] += [float(f_obj @ _point_displacement(model, q, dq, rc.shapes[c.circle].body, x)),
                                -float(f_obj @ _point_displacement(model, q, dq, rc.shapes[c.segment].body, x))]
    return works


def _limit_reactions(model, q, names: Sequence[str], works: np.ndarray) -> Dict[str, np.ndarray]:
    """The static model's active inequalities' reactions, as their virtual work per coordinate.

    A reaction is a multiplier nu_k times the inequality's gradient; it can only push h back
    into its range (nu_k <= 0 at an upper bound, >= 0 at a lower one). The multipliers are the
    sign-constrained least-squares fit of W_i + sum_k nu_k dh_k/dq_i = 0 over the coordinates
    i: forces that pull the state off its bound get no reaction, and their work stays in the
    residual. Returns {inequality: its work on each coordinate}."""
    if not model.inequality_names:
        return {}
    h = np.asarray(_core.inequality_values(model, q))
    bounds = np.asarray(model.inequality_bounds)
    active = []
    for k, name in enumerate(model.inequality_names):
        lo, hi = bounds[k]
        if math.isfinite(hi) and hi - h[k] <= ACTIVE_INEQUALITY_TOLERANCE:
            active.append((k, name, -1.0))  # the reaction pushes h down
        elif math.isfinite(lo) and h[k] - lo <= ACTIVE_INEQUALITY_TOLERANCE:
            active.append((k, name, 1.0))
    if not active:
        return {}
    from scipy.optimize import nnls  # heavy: only where a bound is active

    jac = np.asarray(_core.inequality_jacobian(model, q))
    # columns: each reaction's work on the coordinates per unit of its (non-negative) magnitude
    cols = np.array([[sign * float(jac[k] @ dq) for dq in names] for k, _, sign in active]).T
    mags, _ = nnls(cols, -works)
    return {name: mags[c] * cols[:, c] for c, (_, name, _) in enumerate(active)}


def _is_rotation(rc, coordinate: str) -> bool:
    """A body's phi or a revolute joint (J/rad), else a translation (J/m): a body's x, y, a slide."""
    if "." in coordinate:
        return coordinate.endswith(".phi")
    joint = rc.joints.get(coordinate)
    return joint is None or joint.type == "revolute"


def equilibrium_checks(rc, model, q: np.ndarray, grasp: Dict, t: float = STATIC_TIME,
                       independent: Optional[Sequence[str]] = None) -> EquilibriumChecks:
    """Net object force (from the kernel's grasp evaluation `grasp`), the virtual-work
    balance for every admissible virtual displacement, closure.

    The residual on a coordinate is the virtual work of every generalized force the kernel
    applies (``generalized_forces`` at rest: actuators, springs, cables, contacts, joint
    stops, holds, loads and any element added later), so nothing is left out; the breakdown
    by kind is for reading, and what it does not name is other_J. Friction and damping are
    excluded (the state is evaluated at rest, where they vanish)."""
    q = np.asarray(q, dtype=float)
    t_eval = t if math.isfinite(t) else STATIC_TIME
    obj = rc.roles.object
    if independent is None:
        independent = independent_start_joints(rc) + [f"{obj}.x", f"{obj}.y", f"{obj}.phi"]
    dqs = virtual_displacements(rc, model, q, independent)
    total = np.asarray(_core.generalized_forces(model, t_eval, q, np.zeros_like(q)))  # every element, summed
    reports = _core.contact_reports(model, t_eval, q)
    jc = np.asarray(_core.joint_coordinates(model, q))
    forces = {a: _core.actuator_force(model, a, t_eval) if act.between_points else  # the kernel's, at this time
              _core.actuator_torque(model, a, t_eval) if act.kind == "torque" else 0.0
              for a, act in rc.actuators.items()}
    applied = np.array([float(total @ dq) for dq in dqs.values()])
    # the static model's limits and [inequalities] hold by reactions (the dynamic model's by stops)
    limits = _limit_reactions(model, q, list(dqs.values()), applied) if rc.kind == "static" else {}
    vw: Dict[str, Dict[str, float]] = {}
    sizes: Dict[str, float] = {}
    for i, (name, dq) in enumerate(dqs.items()):
        works = _named_works(rc, model, q, dq, t_eval, forces, reports, jc)
        works["limits_J"] = [float(w[i]) for w in limits.values()]
        row = {k: float(sum(v)) for k, v in works.items()}
        row["other_J"] = float(applied[i]) - sum(v for k, v in row.items() if k != "limits_J")
        row = {k: row[k] for k in WORK_KINDS}
        row["residual_J"] = float(applied[i]) + row["limits_J"]
        vw[name] = row
        sizes[name] = sum(abs(x) for v in works.values() for x in v) + abs(row["other_J"])
    floors = {kind: RELATIVE_FLOOR * max([s for n, s in sizes.items() if _is_rotation(rc, n) == kind] + [1e-300])
              for kind in (True, False)}
    worst, worst_name, worst_other = 0.0, "", 0.0
    for name, row in vw.items():
        scale = max(sizes[name], floors[_is_rotation(rc, name)])
        row["relative"] = abs(row["residual_J"]) / scale
        worst_other = max(worst_other, abs(row["other_J"]) / scale)
        if row["relative"] > worst or not worst_name:
            worst, worst_name = row["relative"], name
    closure = float(np.max(np.abs(_core.constraint_residual(model, q)))) if model.num_constraints else 0.0
    f_hold = float(grasp["hold_force_N"])  # the kernel's grasp evaluation at q
    net = float(np.linalg.norm(grasp["net_force_N"]))
    return EquilibriumChecks(net / f_hold if f_hold > 0 else math.inf, vw, worst, worst_name, worst_other, closure,
                             EQUILIBRIUM_TOLERANCE[rc.kind])
