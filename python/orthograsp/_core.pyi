"""Type stubs for orthograsp._core (the compiled kernel). SI units throughout."""
import enum
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

# The time at which the static model is evaluated: inf (after every switching time).
STATIC_TIME: float

class ModelError(ValueError): ...
class AssemblyError(RuntimeError): ...
class EvaluationError(ValueError): ...  # a state where the model's laws are undefined

# ---- model description -------------------------------------------------------------
class SpringCurve:
    """A joint spring's characteristic f(s): PCHIP through the table, linear beyond it; the
    energy its exact integral (0 at the first knot); stiffness df/ds."""
    coordinate: List[float]
    force_values: List[float]
    slope: List[float]
    energy_values: List[float]
    def __init__(self, coordinate: Sequence[float], force: Sequence[float]) -> None: ...
    def force(self, s: Any) -> Any: ...  # a float, or a list for a sequence
    def energy(self, s: Any) -> Any: ...
    def stiffness(self, s: Any) -> Any: ...

class ModelSpec:
    name: str
    def __init__(self, name: str = "model") -> None: ...
    def add_body(self, name: str, mass: float, inertia: float, com: Sequence[float] = (0.0, 0.0)) -> None: ...
    def add_point(self, body: str, name: str, local: Sequence[float]) -> None: ...
    def add_revolute(self, name: str, a: str, b: str, lower: float = ..., upper: float = ...,
                     stop_stiffness: float = 0.0, stop_damping: float = 0.0) -> None: ...
    def add_prismatic(self, name: str, a: str, b: str, axis: Sequence[float] = (1.0, 0.0), angle: float = 0.0,
                      lower: float = ..., upper: float = ..., stop_stiffness: float = 0.0,
                      stop_damping: float = 0.0) -> None: ...
    def add_pin_in_slot(self, name: str, a: str, b: str, axis: Sequence[float] = (1.0, 0.0),
                        lower: float = ..., upper: float = ...) -> None: ...
    def add_weld(self, name: str, a: str, b: str, angle: float = 0.0) -> None: ...
    def add_joint_spring(self, name: str, joint: str, stiffness: float, rest: float = 0.0,
                         damping: float = 0.0) -> None: ...
    # a measured characteristic: the resisting force (N m or N) at increasing coordinates (rad or m)
    def add_profile_spring(self, name: str, joint: str, coordinate: Sequence[float], force: Sequence[float],
                           damping: float = 0.0) -> None: ...
    def add_linear_spring(self, name: str, a: str, b: str, stiffness: float, rest: float = 0.0,
                          damping: float = 0.0) -> None: ...
    def add_actuator(self, name: str, a: str, b: str, area: float, pressure: float, profile: str = "constant",
                     start_value: float = 0.0, start_time: float = 0.0, end_time: float = 0.0) -> None: ...
    def add_point_force(self, name: str, a: str, b: str, force: float, profile: str = "constant",
                        start_value: float = 0.0, start_time: float = 0.0, end_time: float = 0.0) -> None: ...
    def add_joint_torque(self, name: str, joint: str, torque: float, profile: str = "constant",
                         start_value: float = 0.0, start_time: float = 0.0, end_time: float = 0.0) -> None: ...
    def add_drive(self, name: str, joint: str, position: float, profile: str = "constant",
                  start_value: float = 0.0, start_time: float = 0.0, end_time: float = 0.0) -> None: ...
    def add_cable(self, name: str, path: Sequence[str], tension: float, profile: str = "constant",
                  start_value: float = 0.0, start_time: float = 0.0, end_time: float = 0.0) -> None: ...
    def add_constant_force(self, name: str, point: str, force: Sequence[float]) -> None: ...
    def add_load(self, name: str, point: str, force: Sequence[float], moment: float = 0.0, axes: str = "world",
                 profile: str = "constant", factor: float = 1.0, start_factor: float = 0.0, start_time: float = 0.0,
                 end_time: float = 0.0) -> None: ...  # world axes: V = -factor (F.x + M phi); body: follower (dynamic)
    def set_gravity(self, vector: Sequence[float]) -> None: ...  # m/s^2, every body's weight at its com
    def add_constant_torque(self, name: str, body: str, torque: float) -> None: ...
    def add_body_hold(self, name: str, point: str, target: Sequence[float], target_angle: float, stiffness: float,
                      damping: float, angular_stiffness: float, angular_damping: float,
                      release_time: float) -> None: ...
    def add_joint_hold(self, name: str, joint: str, target: float, stiffness: float, damping: float,
                       release_time: float) -> None: ...
    def add_circle(self, name: str, body: str, centre: Sequence[float], radius: float) -> None: ...
    def add_ellipse(self, name: str, body: str, centre: Sequence[float], semi_axes: Sequence[float],
                    angle: float = 0.0) -> None: ...
    def add_polygon(self, name: str, body: str, vertices: Sequence[Sequence[float]],
                    corner_radius: float = 0.0) -> None: ...
    def add_segment(self, name: str, body: str, a: Sequence[float], b: Sequence[float]) -> None: ...
    def add_contact(self, name: str, circle: str, segment: str, law: str = "hertz", stiffness: float = 1e5,
                    exponent: float = 1.5, restitution: float = 1.0, onset_velocity_floor: float = 0.01,
                    friction: float = 0.0, transition_velocity: float = 0.01) -> None: ...
    def add_point_line_distance(self, name: str, p1: str, p2: str, p3: str, lower: float = ...,
                                upper: float = ...) -> None: ...
    def add_turn_sine(self, name: str, p1: str, p2: str, p3: str, lower: float = ..., upper: float = ...) -> None: ...
    def add_contact_gap(self, name: str, contact: str, lower: float = 0.0, upper: float = ...) -> None: ...
    def set_grasp_rule(self, object_body: str, groups: Dict[str, List[str]], contact_force_threshold: float = 0.5,
                       net_force_ratio: float = 0.01) -> None: ...

class Model:
    def __init__(self, spec: ModelSpec) -> None: ...
    name: str
    spec: ModelSpec
    num_bodies: int
    num_coordinates: int
    num_constraints: int
    body_names: List[str]
    point_names: List[str]
    joint_names: List[str]
    force_names: List[str]
    contact_names: List[str]
    shape_names: List[str]
    inequality_names: List[str]
    inequality_bounds: Array
    switching_times: List[float]
    drive_names: List[str]
    def drive_row(self, name: str) -> int: ...
    def body_index(self, name: str) -> int: ...
    def point_index(self, ref: str) -> int: ...
    def joint_index(self, name: str) -> int: ...
    def force_index(self, name: str) -> int: ...
    def contact_index(self, name: str) -> int: ...
    def coordinate_index(self, body: str) -> int: ...
    def body_info(self, name: str) -> dict: ...
    def joint_info(self, name: str) -> dict: ...
    def force_info(self, name: str) -> dict: ...
    def contact_info(self, name: str) -> dict: ...
    def shape_info(self, name: str) -> dict: ...

# ---- kernel evaluations ---------------------------------------------------------------
def point_position(model: Model, q: Array, point: str) -> Array: ...
def point_velocity(model: Model, q: Array, v: Array, point: str) -> Array: ...
def body_point_position(model: Model, q: Array, body: str, local: Sequence[float]) -> Array: ...
def joint_coordinates(model: Model, q: Array) -> Array: ...
def joint_rates(model: Model, q: Array, v: Array) -> Array: ...
def cable_length(model: Model, q: Array, name: str) -> float: ...
def actuator_force(model: Model, name: str, t: float) -> float: ...  # N: pressure at t x area, or a point force
def actuator_torque(model: Model, name: str, t: float) -> float: ...  # N m, a joint torque at t
def constraint_residual(model: Model, q: Array, t: float = ...) -> Array: ...  # t: the drives' rows (default inf)
def constraint_jacobian(model: Model, q: Array) -> Array: ...
def constraint_gamma(model: Model, q: Array, v: Array, t: float = ...) -> Array: ...
def constraint_time_derivative(model: Model, t: float) -> Array: ...  # Phi_t
def constraint_hessian_contraction(model: Model, q: Array, w: Array) -> Array: ...
def constraint_velocity_jacobian(model: Model, q: Array, v: Array) -> Array: ...
def mass_diagonal(model: Model) -> Array: ...
def kinetic_energy(model: Model, v: Array) -> float: ...
def potential_energy(model: Model, t: float, q: Array) -> float: ...
def potential_gradient(model: Model, t: float, q: Array) -> Array: ...
def potential_hessian(model: Model, t: float, q: Array) -> Array: ...
def generalized_forces(model: Model, t: float, q: Array, v: Array, onset: Optional[Array] = None) -> Array: ...
def generalized_force_jacobians(model: Model, t: float, q: Array, v: Array,
                                onset: Optional[Array] = None) -> Tuple[Array, Array, Array]: ...
def inequality_values(model: Model, q: Array) -> Array: ...
def inequality_jacobian(model: Model, q: Array) -> Array: ...
def inequality_hessian_contraction(model: Model, q: Array, w: Array) -> Array: ...
def contact_reports(model: Model, t: float, q: Array, v: Optional[Array] = None,
                    onset: Optional[Array] = None) -> List["ContactReport"]: ...
def joint_reaction(model: Model, q: Array, lam: Array, joint: str) -> Array: ...
def assemble(model: Model, guess: Array, joints: Dict[str, float] = ..., bodies: Dict[str, float] = ...,
             tolerance: float = 1e-12, max_iterations: int = 100, t: float = ...) -> Array: ...
def project_velocities(model: Model, q: Array, v: Array, joints: Dict[str, float] = ...,
                       bodies: Dict[str, float] = ..., t: float = ...) -> Array: ...

# ---- results ------------------------------------------------------------------------------
class ContactReport:
    name: str
    pair: int
    gap: float
    indentation: float
    indentation_rate: float
    tangential_velocity: float
    normal_force: float
    tangential_force: float
    point: Array
    normal: Array
    tangent: Array
    segment_case: int
    along: float
    active: bool

class JointReaction:
    joint: str
    force_moment: Array

class EventKind(enum.StrEnum):
    """What happened at a dynamic run's event; a member is its name in result files (str)."""
    ONSET = "onset"            # a contact closed
    SEPARATION = "separation"  # a contact opened
    LIMIT = "limit"            # a joint reached a limit's stop
    LIMIT_EXIT = "limit_exit"  # ... and left it
    RELEASE = "release"        # a hold let go

class Event:
    time: float
    kind: EventKind
    name: str
    index: int
    velocity: float

class History:
    t: Array
    q: Array
    v: Array
    kinetic_energy: Array
    decimation: int  # 1, or the factor the sample grid was thinned by (max_history_samples)

class Degradation:
    retries_used: int
    order_capped: bool
    max_order_used: int
    fallbacks: List[str]
    degraded: bool

class StabilityVerdict(enum.StrEnum):
    """The static equilibrium's second-order verdict; a member is its name in result files (str)."""
    NOT_EVALUATED = "not_evaluated"  # not computed: not_evaluated_because says why
    STABLE = "stable"                # reduced Hessian positive definite
    UNSTABLE = "unstable"            # a negative eigenvalue
    NEUTRAL = "neutral"              # smallest eigenvalue zero within the tolerance

class Stability:
    evaluated: bool
    stable: bool
    min_eigenvalue: float
    null_space_dimension: int
    verdict: StabilityVerdict
    not_evaluated_because: str  # '' unless verdict is NOT_EVALUATED
    text: str                   # the verdict as one phrase: 'stable', 'not evaluated: failed'

# The grasp rule (cpp/include/orthograsp/grasp.hpp), set with ModelSpec.set_grasp_rule(
# object_body, groups: dict[str, list[str]], contact_force_threshold=0.5, net_force_ratio=0.01)
# and checked by Model(spec); Model.grasp / ModelSpec.grasp return it.
class GraspVerdict(enum.Enum):
    Holds = ...
    NoObjectDeclared = ...
    NothingTouches = ...
    MissingGroup = ...
    Unbalanced = ...

class GraspRule:
    object_body: str
    groups: Dict[str, List[str]]  # each group needs >= 1 contact above the threshold
    contact_force_threshold: float  # N
    net_force_ratio: float  # |net contact force on the object| <= ratio x F_hold

class GraspEvaluation:
    verdict: GraspVerdict
    holds: bool
    hold_force: float  # N, sum of normal forces on the object
    net_force: Array  # N, world
    net_moment: float  # N m, a non-circular object's net moment about its centre of mass (0 for circles)
    touching: List[str]
    missing_groups: List[str]
    explanation: str
    def to_dict(self) -> Dict[str, Any]: ...

def evaluate_grasp(model: Model, t: float, q: Array, v: Optional[Array] = None,
                   onset: Optional[Array] = None) -> GraspEvaluation: ...  # onset: one per contact pair (mid-impact)

class Minimum:
    q: Array
    energy: float
    kkt_residual: float
    stability: Stability
    starts: int
    grasp: GraspEvaluation  # the grasp rule at q: holds, hold_force, ...

class WarmStartOutcome(enum.Enum):
    """How a static solve used a neighbouring design's solution."""
    NotUsed = ...
    Continued = ...
    FellBack = ...

class SolveStatus(enum.StrEnum):
    """How a solve ended; a member is its name in result files (str)."""
    CONVERGED = "converged"        # static: equilibrium verified on our own checks
    NOT_CONVERGED = "not_converged"  # static: feasible but not stationary
    INFEASIBLE = "infeasible"      # static: the backend proves the constraints infeasible
    FAILED = "failed"              # static or dynamic: the solve or run broke down
    NO_GRASP = "no_grasp"          # static multistart: converged, but no point holds the object
    TIME_LIMIT = "time_limit"      # static: the wall-time budget ran out
    SETTLED = "settled"            # dynamic: the settle criteria held for the settle window
    NOT_SETTLED = "not_settled"    # dynamic: t_end reached before the model settled
    COMPLETED = "completed"        # dynamic: t_end reached, no settling asked for

class SolveState:
    """The state a solve ended in and how it ended: what StaticResult and DynamicResult share."""
    status: SolveStatus
    success: bool
    reason: str
    q: Array
    v: Array
    lam: Array
    contacts: List[ContactReport]
    reactions: List[JointReaction]
    statistics: Dict[str, float]
    wall_time: float
    grasp: GraspEvaluation  # the model's grasp rule at q (NoObjectDeclared without one)

class StaticResult(SolveState):
    stability: Stability
    minima: List[Minimum]  # the distinct minima of a multistart
    warm_start: WarmStartOutcome
    multistart_q0: Array  # the multistart's q0 (for a warm fallback)
    multistart_starts: Array  # its (k, 2) starts

class DynamicResult(SolveState):
    time: float  # final simulated time, s
    events: List[Event]
    history: History  # when DynamicOptions.record_history
    degradation: Degradation

# ---- dynamic solver -------------------------------------------------------------
# >>> dynamic section
class DynamicOptions:
    """Options of the dynamic solver (SI units); validated when a DynamicSolver is built."""
    rtol: float  # 1e-6
    atol_q: float  # 1e-9 m or rad
    atol_v: float  # 1e-7 m/s or rad/s
    atol_algebraic: float  # 1e-4, lambda and mu
    max_order: int  # 5
    max_step: float  # 0 = unlimited
    initial_step: float  # 0 = IDA's estimate
    max_steps: int  # 500000
    max_wall_time: float  # 300 s per solve / simulate
    max_events: int  # 20000
    max_retries: int  # 2
    linear_solver: str  # "dense" | "klu" (the kernel's DynamicLinearSolver; anything else: ValueError)
    start_time: float  # 0
    t_end: float  # 5 s
    settle_kinetic_energy: float  # 1e-9 J
    settle_speed: float  # 1e-4
    settle_acceleration: float  # inf (not checked)
    settle_window: float  # 0.05 s
    settle_earliest: float  # 0 (and never before the last switching time)
    record_history: bool  # False
    history_every: int  # 1
    history_interval: float  # 0 (> 0: fixed sampling interval)
    max_history_samples: int  # 100000
    def __init__(self) -> None: ...
    def validate(self) -> None: ...

class DynamicSolver:
    """GGL index-2 equations of motion on SUNDIALS IDA; contact onsets, separations,
    joint stops and hold releases as events. The GIL is released during a run."""
    def __init__(self, model: Model, options: DynamicOptions = ...) -> None: ...
    @property
    def options(self) -> DynamicOptions: ...
    @property
    def model(self) -> Model: ...
    def solve(self, q0: Array, v0: Optional[Array] = None) -> DynamicResult: ...
    def simulate(self, q0: Array, v0: Optional[Array] = None, t_end: Optional[float] = None) -> DynamicResult: ...
# <<< dynamic section

# ---- static solver --------------------------------------------------------------
# >>> static section
class StaticOptions:
    """Options of the static model. Lengths in m, energies in J; 'scaled' means
    generalized force x length_scale / energy_scale (dimensionless)."""
    backend: str                 # "ipopt" (reference) or "slsqp"
    hessian: str                 # "exact" or "lbfgs" (Ipopt only)
    linear_solver: str           # Ipopt: "dense" (LAPACK Bunch-Kaufman, thread-safe) or "mumps" (serialised)
    tolerance: float             # backend tolerance, scaled problem (1e-10)
    max_iterations: int          # per backend call (1000)
    max_wall_time: float         # s per backend call (30)
    constraint_tolerance: float  # |Phi|inf and inequality violation accepted, m / rad (1e-9)
    kkt_tolerance: float         # projected gradient accepted, scaled (1e-7)
    active_tolerance: float      # inequality active within this x its unit (1e-6)
    length_scale: float          # m (1e-3)
    energy_scale: float          # J; <= 0: max drive force x 10 length_scale (0)
    stiffness_stages: List[float]  # K_c continuation, each stage from the last; [] = none
    stage_tolerance: float       # Ipopt's tolerance in intermediate stages, scaled; <= 0: tolerance (1e-6)
    warm_start: bool             # Ipopt: each stage starts from the last stage's multipliers (True)
    fixed_coordinates: List[int]   # indices into q kept at their start value
    stability_tolerance: float   # relative, neutral band of the reduced Hessian (1e-9)
    threads: int                 # multistart worker threads; the fast path's answer does not depend on them (Ipopt with MUMPS is serialised)
    merge_tolerance: float       # m / rad, two end points closer are one minimum (1e-6)
    prune_starts: bool           # stop continuing starts whose object touches nothing
    def __init__(self) -> None: ...

class StaticSolver:
    """min V(t=inf, q) s.t. Phi(q) = 0, lower <= h(q) <= upper. Results are verified by
    our own checks; status "converged", "not_converged", "infeasible", "failed" (solve) or
    also "no_grasp" (solve_multistart). StaticResult.lam follows Phi_q^T lam = -grad V.
    StaticResult.stability.min_eigenvalue is in scaled units."""
    def __init__(self, model: Model, options: StaticOptions = ...) -> None: ...
    model: Model
    options: StaticOptions
    def solve(self, q0: Array) -> StaticResult: ...
    def solve_multistart(self, q0: Array, starts: Array) -> StaticResult: ...  # the grasp rule's object
    def solve_warm(self, previous: StaticResult, q_hint: Optional[Array] = None, q0: Optional[Array] = None,
                   starts: Optional[Array] = None) -> StaticResult: ...  # warm_start says how it went

def grid_starts(x_min: float, x_max: float, y_min: float, y_max: float, spacing: float) -> Array: ...
# <<< static section

# >>> escape section (escape.hpp)
class EscapeEnd(enum.StrEnum):
    """What ended the continuation of a grasp in the escape load; str() is the kernel's name."""
    FOLD = "fold"                    # no stable equilibrium near the path beyond escape_force
    CONTACTS_LOST = "contacts_lost"  # a required group has no contact above the rule's threshold
    FORCE_CAP = "force_cap"          # still held at force_cap: the escape force is at least that
    NOT_HELD = "not_held"            # the start does not hold the object
    STEP_LIMIT = "step_limit"        # max_steps corrections used before the end was located
    UNCONFIRMED = "unconfirmed"      # stopped, but the warm solve beyond could not tell a fold

class EscapeOptions:
    relative_tolerance: float  # bracket of the end, relative to the load (1e-3)
    initial_step: float        # N; <= 0: 0.05 F_hold of the start
    force_cap: float           # N; <= 0: 20 F_hold of the start
    max_steps: int             # corrections per direction (400)
    max_newton_iterations: int  # per correction (12)
    confirm_iterations: int     # of the warm solve that confirms a fold (60)
    nearby_distance: float      # m, a held state beyond a candidate fold within this resumes (1e-3)
    def __init__(self) -> None: ...

class EscapePathPoint:
    force: float           # N
    min_eigenvalue: float  # reduced Hessian, scaled units
    hold_force: float      # N

class EscapeResult:
    direction: float     # rad, counter-clockwise from world +x
    escape_force: float  # N, the last load that holds (nan: step_limit, unconfirmed)
    upper_force: float   # N, the first that does not
    held_force: float    # N, the last load that holds, also when the end is not located
    end: EscapeEnd
    reason: str
    q: Array             # the state at escape_force
    path: List[EscapePathPoint]
    corrections: int
    newton_iterations: int
    rejected: int
    confirmations: int   # warm solves beyond a candidate fold

class LoadEquilibrium:
    converged: bool
    stable: bool
    q: Array
    tangent: Array  # dq/dF, m/N and rad/N
    min_eigenvalue: float
    iterations: int
    grasp: GraspEvaluation

def escape_polar(model: Model, options: StaticOptions, q: Array, directions: Sequence[float],
                 escape: EscapeOptions = ...) -> List[EscapeResult]: ...  # directions in rad, each from q
def load_equilibrium(model: Model, options: StaticOptions, q: Array, direction: float,
                     force: float) -> LoadEquilibrium: ...  # followed from q's load-free equilibrium
# <<< escape section
