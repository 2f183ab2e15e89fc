"""The resolved description of a concept: one model kind, every value in SI units
(m, kg, s, N, rad, Pa), as the section readers produce it and the builder consumes it."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

from .fields import BODY_ROLES
from .rom_section import RRom
from .units import Units

__all__ = ["MODEL_KINDS", "BODY_ROLES", "RBody", "RJoint", "RSpring", "RActuator", "RShape", "RContact",
           "RInequality", "RHold", "RStart", "RRoles", "RGrasp", "RStatic", "RDynamic", "Resolved"]

MODEL_KINDS = ("static", "dynamic")


@dataclass
class RBody:
    name: str
    role: str = ""  # "", or one of BODY_ROLES (drawing colours and report texts)
    colour: str = ""  # "#rrggbb" or "" (the role's colour)
    mass: float = 0.0
    inertia: float = 0.0
    com: Tuple[float, float] = (0.0, 0.0)
    points: Dict[str, Tuple[float, float]] = field(default_factory=dict)
    outline: List[Tuple[float, float]] = field(default_factory=list)


@dataclass
class RJoint:
    name: str
    type: str  # revolute | prismatic
    a: str
    b: str
    sign: float = 1.0
    zero: float = 0.0  # reported = sign * coordinate - zero
    lower: float = -math.inf  # reported convention, SI
    upper: float = math.inf
    axis: Tuple[float, float] = (1.0, 0.0)
    angle: float = 0.0
    stop_stiffness: float = 0.0
    stop_damping: float = 0.0

    def to_kernel(self, reported: float) -> float:
        return self.sign * (reported + self.zero)

    def from_kernel(self, coordinate: float) -> float:
        return self.sign * coordinate - self.zero

    def profile_to_kernel(self, coordinate, force) -> Tuple[list, list]:
        """A spring characteristic (reported coordinates, resisting force) in the kernel's
        coordinate: V is the same, so the force turns with the sign (dV/ds = sign dV/dr),
        and a sign of -1 reverses the order to keep the coordinates increasing."""
        s = [self.to_kernel(float(x)) for x in coordinate]
        f = [self.sign * float(y) for y in force]
        return (s, f) if self.sign > 0 else (s[::-1], f[::-1])

    def kernel_limits(self) -> Tuple[float, float]:
        lo, hi = self.to_kernel(self.lower), self.to_kernel(self.upper)
        return (lo, hi) if lo <= hi else (hi, lo)


@dataclass
class RSpring:
    name: str
    joint: str
    stiffness: float  # 0 with a profile
    rest: float  # reported convention
    damping: float
    # a profile or a tabulated expression (concepts/spring_profiles.py): the resisting force
    # at increasing coordinates, SI, reported convention; empty for a linear spring
    profile_coordinate: Tuple[float, ...] = ()
    profile_force: Tuple[float, ...] = ()
    tabulation_error: float = 0.0  # an expression's measured interpolation error (N m or N)


@dataclass
class RActuator:
    """An actuator of any kind (fields.ACTUATOR_KINDS). Pressure: area x pressure between a
    and b; force: `push` between a and b; torque: `torque` on `joint`; motion: `joint`
    prescribed, ending at `position`. Values SI, the joint's reported convention."""

    name: str
    a: str
    b: str
    area: float
    pressure: float
    dynamic_profile: str
    ramp_start: float
    ramp_end: float
    kind: str = "pressure"
    joint: str = ""  # torque, motion
    push: float = 0.0  # N, force (> 0 pushes a and b apart)
    torque: float = 0.0  # N m, torque, in the joint's reported positive sense
    position: float = 0.0  # rad or m, motion: the joint's reported coordinate it ends at

    @property
    def force(self) -> float:
        """The force between a and b (pressure and force kinds; 0 for the others)."""
        return self.area * self.pressure if self.kind == "pressure" else self.push if self.kind == "force" else 0.0

    @property
    def between_points(self) -> bool:
        """A force along the line of two points (pressure, force), not on a joint."""
        return self.kind in ("pressure", "force")


@dataclass
class RShape:
    name: str
    type: str
    body: str
    a: Tuple[float, float]  # a circle's or an ellipse's centre, a polygon's vertices' mean; a segment's end A
    b: Tuple[float, float] = (0.0, 0.0)
    radius: float = 0.0  # circles; polygons: the corner radius, m
    semi_axes: Tuple[float, float] = (0.0, 0.0)  # ellipses: (a, b), m
    angle: float = 0.0  # ellipses: the a axis in the body frame, rad
    vertices: Tuple[Tuple[float, float], ...] = ()  # polygons: convex, counter-clockwise, m

    @property
    def turns_its_contacts(self) -> bool:
        """Whether the shape's angle moves its contacts (its normal forces miss its centre): an
        ellipse whose axes differ, a polygon."""
        return self.type == "polygon" or (self.type == "ellipse" and self.semi_axes[0] != self.semi_axes[1])

    @property
    def size(self) -> float:
        """How big a convex shape is (m): a circle's radius, an ellipse's smaller semi-axis, a
        polygon's corner radius plus the distance of its centre to its nearest edge's line."""
        if self.type == "polygon":
            c, v, m = self.a, self.vertices, len(self.vertices)
            inner = min(((v[(i + 1) % m][0] - v[i][0]) * (c[1] - v[i][1])
                         - (v[(i + 1) % m][1] - v[i][1]) * (c[0] - v[i][0])) / math.dist(v[i], v[(i + 1) % m])
                        for i in range(m))
            return self.radius + inner
        return min(self.semi_axes) if self.type == "ellipse" else self.radius

    @property
    def extent(self) -> float:
        """The largest distance (m) of a convex shape's boundary from its centre."""
        if self.type == "polygon":
            c = self.a
            return self.radius + max(math.dist(c, v) for v in self.vertices)
        return max(self.semi_axes) if self.type == "ellipse" else self.radius


@dataclass
class RContact:
    """`circle` names the contact's convex shape (a circle or an ellipse: the concept's
    `circle` or `shape`), `segment` what it meets (a segment, or a pad circle: `segment` or
    `pad`), as the kernel's contact pair does."""
    name: str
    circle: str
    segment: str
    law: str
    stiffness: float
    exponent: float
    restitution: float
    onset_velocity_floor: float
    friction: float
    transition_velocity: float


@dataclass
class RInequality:
    name: str
    type: str
    p1: str = ""
    p2: str = ""
    p3: str = ""
    contact: str = ""
    lower: float = -math.inf
    upper: float = math.inf


@dataclass
class RHold:
    name: str
    type: str  # body | joint
    point: str = ""
    joint: str = ""
    target: Tuple[float, float] = (0.0, 0.0)
    target_value: float = 0.0  # joint hold, reported convention
    angle: float = 0.0
    stiffness: float = 0.0
    damping: float = 0.0
    angular_stiffness: float = 0.0
    angular_damping: float = 0.0
    release_time: float = math.inf


@dataclass
class RStart:
    joints: Dict[str, float]  # reported convention, SI
    guess: Dict[str, float]
    object: Tuple[float, float]


@dataclass
class RRoles:
    """What the concept's names mean to the engine ([roles]); optional roles are "" / []."""

    object: str  # the free object body
    contact_stiffness: str = ""  # parameter a series may override (K_c)
    contact_exponent: str = ""  # parameter (n)
    actuator: str = ""  # actuator -> actuator_force_N or actuator_torque_Nm (engine/metrics.py)
    stroke_joint: str = ""  # prismatic joint -> stroke_mm
    mcp_joint: str = ""  # revolute; with pip_joint -> torque_ratio
    pip_joint: str = ""
    mcp_contacts: List[str] = field(default_factory=list)  # declared contacts beyond the MCP (checked against the finger chain)
    pip_contacts: List[str] = field(default_factory=list)  # contacts distal of the PIP
    pull_friction_coefficient: Optional[float] = None  # F_pull = mu F_hold (None: no F_pull)

    @property
    def has_torque_ratio(self) -> bool:
        return bool(self.mcp_joint and self.pip_joint)


@dataclass
class RGrasp:
    """The grasp rule ([grasp]) handed to the kernel (spec.set_grasp_rule); the kernel decides."""

    groups: Dict[str, List[str]]  # group -> contacts; a grasp touches in every group
    min_contact_force: Optional[float] = None  # N; None: the kernel's default
    max_net_force_ratio: Optional[float] = None  # None: the kernel's default


@dataclass
class RStatic:
    backend: Optional[str]  # None: the kernel's default
    continuation: List[float]
    fixed: List[str]
    tolerance: Optional[float]  # None: the solver's default
    kkt_tolerance: Optional[float]
    constraint_tolerance: Optional[float]
    starts: List[Tuple[float, float]]  # object centres, m (the grid placed at [start].object)
    search: Optional[str] = None  # "fast" | "exhaustive"; None: the kernel's default (fast)


@dataclass
class RDynamic:
    """The [dynamic] options given in the file; None = the kernel's default (DynamicOptions)."""

    t_end: Optional[float] = None
    settle_kinetic_energy: Optional[float] = None
    settle_speed: Optional[float] = None
    settle_window: Optional[float] = None
    rtol: Optional[float] = None
    atol: Optional[float] = None  # -> DynamicOptions.atol_q
    linear_solver: Optional[str] = None  # "klu" (sparse) or "dense"
    atol_algebraic: Optional[float] = None  # absolute tolerance of the multipliers (SI: N, N m)
    max_retries: Optional[int] = None  # re-initialisations after integrator failures

    def options(self) -> Dict[str, Any]:
        """The DynamicOptions fields this file sets (kernel names)."""
        names = {"atol": "atol_q"}
        return {names.get(k, k): v for k, v in self.__dict__.items() if v is not None}


@dataclass
class Resolved:
    """A concept evaluated for one model kind, in SI units."""

    name: str
    source: str
    kind: str
    parameters: Dict[str, float]  # effective values, file units
    variables: Dict[str, float]  # parameters + derived, file units
    bodies: Dict[str, RBody]
    joints: Dict[str, RJoint]
    springs: Dict[str, RSpring]
    actuators: Dict[str, RActuator]
    shapes: Dict[str, RShape]
    contacts: Dict[str, RContact]
    inequalities: Dict[str, RInequality]
    holds: Dict[str, RHold]
    start: RStart
    roles: RRoles
    grasp: RGrasp
    static: RStatic
    dynamic: RDynamic
    units: Units  # the file's unit names (and, through them, the SI factors)
    cables: Dict[str, Any] = field(default_factory=dict)  # name -> cables.RCable
    loads: Dict[str, Any] = field(default_factory=dict)  # name -> loads.RLoad
    gravity: Optional[Tuple[float, float]] = None  # m/s^2, world axes; None: no gravity
    interfaces: Dict[str, Any] = field(default_factory=dict)  # name -> interfaces.Interface
    beams: Dict[str, Any] = field(default_factory=dict)  # name -> beams.RBeam (its links are in bodies, ...)
    rom: RRom = field(default_factory=RRom)  # [rom]: what the range of motion reports

    def contact_group(self, group: str) -> List[str]:
        return list(self.grasp.groups.get(group, []))

    @property
    def object(self) -> str:
        return self.roles.object

    @property
    def length_unit(self) -> float:
        """SI factor of the file's length unit (for reports in the file's unit)."""
        return self.units.factor("length")

    @property
    def length_unit_name(self) -> str:
        return self.units.name("length")

