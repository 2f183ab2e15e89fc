"""Sensitivities of a static equilibrium: d(metric)/d(parameter) by the implicit function
theorem on the KKT system, at the selected equilibrium and its active set (no re-solve).

At an equilibrium q* with multipliers nu = (lambda, mu_A) of the equalities Phi and the
active inequalities h_A (convention grad V + Phi_q^T lambda + h_Aq^T mu_A = 0, on the free
coordinates F), the KKT residual is

    R(q, nu, p) = [ (grad V + Phi_q^T lambda + h_Aq^T mu_A)_F ;  Phi ;  h_A - bound_A ] = 0,

and for a parameter p:  K [dq_F; dnu] = -dR/dp,  K = [[H_L, G^T], [G, 0]],
H_L = Hess V + sum lambda_i Hess Phi_i + sum mu_k Hess h_k,  G = [Phi_q; h_Aq] on F.

What is exact and what is differenced:
* K is exact: the kernel's Hessians (forward-mode AD of every element) and Jacobians.
* The parameters enter through the concept's expressions (geometry, stiffnesses,
  pressures, limits). The concept is resolved once with its parameters as forward-mode
  tangents (concepts/tangents.py): every resolved value carries d(value)/dp exactly.
* dR/dp (partial, at the FIXED state q*, nu) is a central difference (Richardson) of the
  kernel's residual over models built from those values linearised along p, at p +- h:
  no re-resolve; the kernel's own response to its model's numbers is what is differenced.
* Each metric m(q, p) is differenced along the equilibrium's tangent the same way
  (q + e dq/dp with the model's values linearised at p + e).

Active-set changes: the result is only meaningful while the active set (which
inequalities are at a bound, which contacts indent, on which part of a segment each
contact lies) stays the same. At a degenerate state (an active inequality with a vanishing
multiplier, a contact just grazing, an inactive inequality at its bound, a contact point at
a segment's end) no derivative is given (NaN) and `reason` says why. Otherwise each
parameter gets `margin`: the first-order parameter change (either way) at which the
active set would change, and the event that sets it. The difference steps stay inside
those margins (difference_steps): a derivative is two-sided, one-sided (`side`: above or
below, the other side's differs) or withheld (NaN) with `side_reason` saying why.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import _core
from ..engine import STATIC_TIME as _T_STATIC  # holds released, actuators at their final value
from ..engine.columns import metric_columns
from ..engine.evaluate import not_an_equilibrium
from ..engine.metrics import EQUILIBRIUM_TOLERANCE
from ..concepts.tangents import Linearised
from ..engine.interfaces import interface_column_names
from .difference_steps import (DerivativeSide, DifferenceScheme, choose_scheme, default_scheme, differences,
                               MIN_RELATIVE_STEP, one_sided)
from .onset_margins import near_active_set_changes

__all__ = ["Sensitivities", "NotAnEquilibrium", "compute_sensitivities", "sensitivities", "metric_names",
           "metric_vector", "resolved_with_tangents"]

_WEAK_MULTIPLIER = 1e-6  # an active inequality's force below this x max generalized force: weakly active
_GRAZING_FORCE = 1e-6  # a contact force below this x F_hold (but indenting): grazing
_NEAR_BOUND = 10.0  # an inactive inequality within this x the active tolerance of its bound: nearly active
_SEGMENT_END = 1e-7  # a contact's projection parameter this close to 0 or 1: at a segment end


@dataclass
class Sensitivities:
    """d(metric)/d(parameter) at one static equilibrium (parameters in the concept's units)."""

    parameters: List[str]
    metrics: List[str]
    values: Dict[str, float]  # parameter values (file units)
    metric_values: Dict[str, float]
    matrix: np.ndarray  # (metrics, parameters); NaN where not valid
    valid: bool
    reason: str
    active_set: Dict[str, Any]
    margin: Dict[str, float]  # per parameter: |delta p| to the nearest active-set change (first order)
    margin_event: Dict[str, str]
    notes: Dict[str, str] = field(default_factory=dict)  # per parameter: e.g. one-sided difference
    dq: Dict[str, np.ndarray] = field(default_factory=dict)  # per parameter: dq*/dp (SI per file unit)
    side: Dict[str, DerivativeSide] = field(default_factory=dict)  # per parameter: which derivative it is
    side_reason: Dict[str, str] = field(default_factory=dict)  # per parameter: why one-sided or withheld
    step: Dict[str, float] = field(default_factory=dict)  # per parameter: the metrics' difference step
    near_changes: List[Dict[str, Any]] = field(default_factory=list)  # contacts / inequalities within the margins

    def frame(self):
        """A pandas DataFrame: rows = metrics, columns = parameters; attrs carry the rest."""
        import pandas as pd

        df = pd.DataFrame(self.matrix, index=pd.Index(self.metrics, name="metric"),
                          columns=pd.Index(self.parameters, name="parameter"))
        df.attrs.update({"valid": self.valid, "reason": self.reason, "active_set": self.active_set,
                         "margin": dict(self.margin), "margin_event": dict(self.margin_event),
                         "parameter_values": dict(self.values), "metric_values": dict(self.metric_values),
                         "notes": dict(self.notes), "derivative_side": {p: v.value for p, v in self.side.items()},
                         "derivative_reason": dict(self.side_reason), "near_active_set_changes": list(self.near_changes)})
        return df

    def get(self, metric: str, parameter: str) -> float:
        return float(self.matrix[self.metrics.index(metric), self.parameters.index(parameter)])

    def to_json(self) -> Dict[str, Any]:
        def num(x):
            return float(x) if math.isfinite(x) else None

        return {
            "method": "implicit function theorem on the KKT system (exact Hessian and Jacobians; the "
                      "resolved values' parameter derivatives by forward mode through the expressions; the "
                      "kernel's response to them and the metric partials by central differences)",
            "valid": self.valid, "reason": self.reason,
            "parameters": self.parameters,
            "d_metric_d_parameter": {m: {p: num(self.matrix[i, j]) for j, p in enumerate(self.parameters)}
                                     for i, m in enumerate(self.metrics)},
            "active_set": self.active_set,
            "active_set_margin": {p: num(v) for p, v in self.margin.items()},
            "active_set_margin_event": self.margin_event,
            "notes": self.notes,
            "derivative_side": {p: v.value for p, v in self.side.items()},
            "derivative_reason": self.side_reason,
            "difference_step": {p: num(v) for p, v in self.step.items()},
            "near_active_set_changes": self.near_changes,
        }


# ---- metrics as functions of (model, q) ------------------------------------------------
def metric_names(rc) -> List[str]:
    """The metrics differentiated: the study's metric columns the concept declares
    (engine.columns) but the touching set, the actuator's effort and the fixations' forces, then
    each contact's normal force and each revolute joint's angle."""
    skipped = {"touching", "actuator_force_N", "actuator_torque_Nm", *interface_column_names(rc)}
    names = [c for c in metric_columns(rc) if c not in skipped]
    names += [f"F_N_{c}_N" for c in rc.contacts]
    names += [f"angle_{j}_deg" for j, jt in rc.joints.items() if jt.type == "revolute"]
    return names


def metric_vector(rc, model, q: np.ndarray) -> np.ndarray:
    """The values of metric_names(rc) at q (the engine's metrics.grasp_metrics, with the
    kernel's grasp evaluation at the same state)."""
    from ..engine import grasp_at
    from ..engine.metrics import grasp_metrics

    g = grasp_metrics(rc, model, q, grasp_at(model, q, _T_STATIC), _T_STATIC)
    forces = {c["element"]: c["normal_force_N"] for c in g.contacts}
    ro = rc.roles
    out = [g.F_hold_N] + [g.F_hold_groups_N[k] for k in rc.grasp.groups]
    if ro.pull_friction_coefficient is not None:
        out.append(g.F_pull_N)
    if ro.has_torque_ratio:
        out.append(g.torque_ratio)
    if ro.stroke_joint:
        out.append(g.stroke_mm)
    out += [forces[c] for c in rc.contacts]
    out += [g.joint_angles_deg[j] for j, jt in rc.joints.items() if jt.type == "revolute"]
    return np.array(out, dtype=float)


def _auxiliary(model, q: np.ndarray) -> np.ndarray:
    """Contact gaps (m) and projection parameters, for the active-set margins."""
    reports = _core.contact_reports(model, _T_STATIC, q)
    return np.array([r.gap for r in reports] + [r.along for r in reports], dtype=float)


# ---- the pieces of the KKT system ----------------------------------------------------------
def _inequality_units(rc, model) -> List[str]:
    """'m' or 'rad' (or '1') per kernel inequality: joint limits first, then the named ones."""
    units = []
    for name in model.inequality_names:
        if name.endswith(".limits") and name[:-7] in rc.joints:
            units.append("m" if rc.joints[name[:-7]].type == "prismatic" else "rad")
        else:
            t = rc.inequalities[name].type
            units.append("1" if t == "turn_sine" else "m")
    return units


def _active_inequalities(model, q: np.ndarray, units: Sequence[str], tolerance: float) -> List[Tuple[int, int]]:
    """(index, side) of the inequalities at a bound: side -1 lower, +1 upper."""
    h = np.asarray(_core.inequality_values(model, q))
    bounds = np.asarray(model.inequality_bounds).reshape(-1, 2)
    active = []
    for k, (lo, hi) in enumerate(bounds):
        tol = tolerance * (1e-3 if units[k] == "m" else 1.0)
        if math.isfinite(lo) and h[k] - lo <= tol:
            active.append((k, -1))
        elif math.isfinite(hi) and hi - h[k] <= tol:
            active.append((k, +1))
    return active


def _kkt_residual(model, q, lam, mu_full, active, free) -> np.ndarray:
    """R(q, nu, p) for the model built at p (multipliers held fixed)."""
    g = np.asarray(_core.potential_gradient(model, _T_STATIC, q))
    r1 = g.copy()
    if model.num_constraints:
        r1 += np.asarray(_core.constraint_jacobian(model, q)).T @ lam
    parts = [r1[free]]
    if model.num_constraints:
        parts.append(np.asarray(_core.constraint_residual(model, q)))
    if active:
        jh = np.asarray(_core.inequality_jacobian(model, q))
        parts[0] = parts[0] + (jh.T @ mu_full)[free]
        h = np.asarray(_core.inequality_values(model, q))
        bounds = np.asarray(model.inequality_bounds).reshape(-1, 2)
        parts.append(np.array([h[k] - bounds[k, 0 if side < 0 else 1] for k, side in active]))
    return np.concatenate(parts)


_STEP_AGREEMENT = 1e-4  # two successive difference steps agree to 1e-4 of each metric (or of its scale)
_NOISY_AGREEMENT = 1e-3  # ... or, where the solver's noise prevents that, the best pair to 1e-3
_NOISE_GROWTH = 4.0  # a disagreement 4x the best so far: the halving is into the noise
_NEAR_STEPS = 10.0  # an active-set change within this many steps: the steps are checked by halving


class _NoSettledStep(Exception):
    """The differences by `scheme` never settled; `nearest`: the closest first-order
    active-set change (signed parameter change, what happens) seen on the way, if any."""

    def __init__(self, scheme, nearest=None):
        super().__init__(scheme)
        self.scheme, self.nearest = scheme, nearest


def resolved_with_tangents(concept, names: Sequence[str]):
    """The concept resolved (static) once with its parameters `names` seeded as Tangents:
    every resolved value carries its derivatives in them (forward mode through the
    expressions and the section readers, concepts/tangents.py)."""
    from ..concepts import Concept
    from ..concepts.tangents import seeded

    values = concept.effective_parameters("static")
    return Concept(concept.name, concept.source, concept.data, concept.parameters,
                   {**concept.overrides, **seeded(values, names)}).resolve("static")


class NotAnEquilibrium(ValueError):
    """The state given is not an equilibrium of the concept: nothing to differentiate."""


def compute_sensitivities(concept, q: np.ndarray, parameters: Optional[Sequence[str]] = None, *,
                          fixed_coordinates: Optional[Sequence[int]] = None,
                          active_tolerance: float = 1e-6, built=None, tangents=None) -> Sensitivities:
    """Sensitivities at the static equilibrium q of `concept` (a Concept with its overrides).

    parameters: names from concept.parameters (default: all). fixed_coordinates: indices
    of q kept fixed by the static solve (default: the concept's [static] fixed list).
    active_tolerance: an inequality within this (in mm for lengths, rad otherwise) of a
    bound is active (the static solver's own default). built: the concept's static Built
    that the solve of q used (else the concept is resolved and built here). tangents: a
    concepts.tangents.Linearised of resolved_with_tangents(concept, parameters), when the
    caller has one (else it is made here: one resolve with the parameters as tangents); the
    parameter differences build their models from it."""
    from ..concepts import build_model
    from ..concepts.schema import ConceptError
    from ..concepts.validation import coordinate_index

    if built is None:
        rc = concept.resolve("static")
        model = build_model(rc)
    elif built.kind != "static":
        raise ValueError(f"built: sensitivities need the static model's Built, not the {built.kind} one")
    else:
        rc, model = built.rc, built.model
    q = np.asarray(q, dtype=float)
    n = model.num_coordinates
    if q.shape != (n,):
        raise ValueError(f"q: {q.size} values, the concept's static model has {n} coordinates")
    if not np.all(np.isfinite(q)):
        i = int(np.flatnonzero(~np.isfinite(q))[0])
        raise ValueError(f"q[{i}]: {q[i]} is not a finite number")
    why = not_an_equilibrium(rc, model, q)
    if why:  # e.g. another design's equilibrium: its derivatives would be of no design at all
        raise NotAnEquilibrium(f"q is not a static equilibrium of '{concept.name}' at its parameter values: {why} "
                               f"(tolerance {EQUILIBRIUM_TOLERANCE['static']:g}); solve this design and pass its "
                               "result")
    names = list(concept.parameters) if parameters is None else list(parameters)
    for p in names:
        if p not in concept.parameters:
            raise ValueError(f"unknown parameter '{p}' (known: {', '.join(concept.parameters)})")
    if fixed_coordinates is None:
        fixed_coordinates = [coordinate_index(model, ref) for ref in rc.static.fixed]
    fixed = set(int(i) for i in fixed_coordinates)
    free = np.array([i for i in range(n) if i not in fixed], dtype=int)
    comp_of = ["x", "y", "phi"] * (n // 3)
    D = np.array([1e-3 if comp_of[i] != "phi" else 1.0 for i in free])  # variable scaling (mm, rad)

    units = _inequality_units(rc, model)
    active = _active_inequalities(model, q, units, active_tolerance)
    m_eq = model.num_constraints
    jphi = np.asarray(_core.constraint_jacobian(model, q)) if m_eq else np.zeros((0, n))
    jh_all = np.asarray(_core.inequality_jacobian(model, q)).reshape(-1, n)
    G = np.vstack([jphi[:, free]] + [jh_all[[k for k, _ in active]][:, free]] if active else [jphi[:, free]])
    grad = np.asarray(_core.potential_gradient(model, _T_STATIC, q))
    # multipliers: least squares on the free coordinates (as the solver's own check)
    nu, *_ = np.linalg.lstsq(G.T, -grad[free], rcond=None)
    lam = nu[:m_eq]
    mu_full = np.zeros(len(units))
    for a, (k, _) in enumerate(active):
        mu_full[k] = nu[m_eq + a]
    stationarity = grad[free] + G.T @ nu
    force_scale = max(float(np.max(np.abs(grad[free] * D))), 1e-300)  # J per (mm or rad)

    H = np.asarray(_core.potential_hessian(model, _T_STATIC, q))
    if m_eq:
        H = H + np.asarray(_core.constraint_hessian_contraction(model, q, lam))
    if active:
        H = H + np.asarray(_core.inequality_hessian_contraction(model, q, mu_full))
    Hf = H[np.ix_(free, free)]

    # ---- degeneracy of the active set at this state ----
    problems: List[str] = []
    reports = _core.contact_reports(model, _T_STATIC, q)
    f_hold = sum(r.normal_force for r in reports)
    h_now = np.asarray(_core.inequality_values(model, q))
    bounds = np.asarray(model.inequality_bounds).reshape(-1, 2)
    inames = list(model.inequality_names)
    for a, (k, side) in enumerate(active):
        pushed = abs(nu[m_eq + a]) * float(np.linalg.norm(jh_all[k, free] * D))
        if pushed <= _WEAK_MULTIPLIER * force_scale:
            problems.append(f"inequality '{inames[k]}' is at its {'upper' if side > 0 else 'lower'} bound with a "
                            f"vanishing multiplier (weakly active: the derivative is one-sided)")
        wrong = nu[m_eq + a] * side < 0  # grad V = -mu grad h: at an upper bound mu >= 0
        if wrong and pushed > _WEAK_MULTIPLIER * force_scale:
            problems.append(f"inequality '{inames[k]}': multiplier of the wrong sign (not a KKT point)")
    active_k = {k for k, _ in active}
    for k in range(len(units)):
        if k in active_k:
            continue
        slack = min(h_now[k] - bounds[k, 0], bounds[k, 1] - h_now[k])
        if slack <= _NEAR_BOUND * active_tolerance * (1e-3 if units[k] == "m" else 1.0):
            problems.append(f"inequality '{inames[k]}' is {slack:.3g} from its bound but not active")
    for r in reports:
        if 0.0 < r.indentation and r.normal_force <= _GRAZING_FORCE * max(f_hold, 1e-300):
            problems.append(f"contact '{r.name}' is grazing (indentation {r.indentation:.3g} m, "
                            f"{r.normal_force:.3g} N): touching / not touching is undecided")
        if r.indentation > 0.0 and (abs(r.along) <= _SEGMENT_END or abs(r.along - 1.0) <= _SEGMENT_END):
            problems.append(f"contact '{r.name}' lies at an end of its segment (along = {r.along:.3g})")

    # ---- scaled KKT matrix: x = q/D, rows of G normalised ----
    Gs = G * D[None, :]
    row = 1.0 / np.maximum(np.linalg.norm(Gs, axis=1), 1e-300) if G.shape[0] else np.zeros(0)
    Gs = Gs * row[:, None]
    nf, nc = len(free), G.shape[0]
    K = np.zeros((nf + nc, nf + nc))
    K[:nf, :nf] = D[:, None] * Hf * D[None, :]
    K[:nf, nf:] = Gs.T
    K[nf:, :nf] = Gs
    sv = np.linalg.svd(K, compute_uv=False)
    cond = sv[0] / sv[-1] if sv[-1] > 0 else math.inf
    if not cond < 1e12:
        problems.append(f"the KKT matrix is singular (condition {cond:.3g}): redundant constraints or a "
                        "neutral direction; the equilibrium does not depend smoothly on the parameters")

    near = near_active_set_changes(reports, f_hold, h_now, bounds, inames, units, active_k)
    mnames = metric_names(rc)
    m0 = metric_vector(rc, model, q)
    aux0 = _auxiliary(model, q)

    values = concept.effective_parameters("static")
    linear = tangents
    if linear is None and names:
        try:
            linear = Linearised(resolved_with_tangents(concept, names))
        except (ConceptError, ValueError) as exc:
            raise ValueError(f"the concept cannot be resolved with derivatives in {', '.join(names)}: {exc}") from None
    S = np.full((len(mnames), len(names)), math.nan)
    margin: Dict[str, float] = {}
    margin_event: Dict[str, str] = {}
    notes: Dict[str, str] = {}
    dq_all: Dict[str, np.ndarray] = {}
    sides: Dict[str, DerivativeSide] = {}
    side_reasons: Dict[str, str] = {}
    steps: Dict[str, float] = {}
    rscale = np.concatenate([D, row]) if nc else D
    nm, nr = len(mnames), len(reports)
    gaps, along = aux0[:nr], aux0[nr:]
    for j, pname in enumerate(names):
        p0 = values[pname]

        def at(value, j=j, p0=p0):
            rcs = linear.at(j, value - p0)
            return rcs, build_model(rcs)

        def residual(value):
            return [_kkt_residual(at(value)[1], q, lam, mu_full, active, free)]

        def along_tangent(value, dqa):
            rcs, mod = at(value)
            qq = q + (value - p0) * dqa
            b = np.asarray(mod.inequality_bounds, dtype=float).reshape(-1, 2)
            return [np.concatenate([metric_vector(rcs, mod, qq), _auxiliary(mod, qq)]),
                    np.asarray(_core.inequality_values(mod, qq)), np.where(np.isfinite(b), b, 0.0)]

        def derivative(scheme: DifferenceScheme):
            """dq/dp, dnu/dp, the metrics' and auxiliaries' total derivatives, dh/dp, dbounds/dp."""
            dR = differences(residual, p0, scheme.residual_step, scheme.sign)[0]
            dz, *_ = np.linalg.lstsq(K, -dR * rscale, rcond=None)  # K dz = -dR, scaled
            dqa = np.zeros(n)
            dqa[free] = D * dz[:nf]
            dnu = row * dz[nf:] if nc else np.zeros(0)
            # metrics along the equilibrium's tangent (q + e dq/dp, p + e): one directional
            # difference, free of the cancellation that dm/dq dq/dp would suffer (the contact
            # forces vary on the micron scale of the indentation in every single coordinate)
            total, dh, dB = differences(lambda v: along_tangent(v, dqa), p0, scheme.tangent_step, scheme.sign)
            return dqa, dnu, total, dh, dB

        def events_of(dnu, total, dh, dB) -> List[Tuple[float, str]]:
            """The first-order active-set changes as (signed parameter change, what happens)."""
            events: List[Tuple[float, str]] = []
            for k in range(len(units)):
                if k in active_k:
                    a = [i for i, (kk, _) in enumerate(active) if kk == k][0]
                    if dnu[m_eq + a] != 0.0:
                        events.append((-nu[m_eq + a] / dnu[m_eq + a], f"inequality '{inames[k]}' leaves its bound"))
                    continue
                for b in (0, 1):
                    rate = dh[k] - dB[k, b]
                    if math.isfinite(bounds[k, b]) and rate != 0.0:
                        events.append((-(h_now[k] - bounds[k, b]) / rate, f"inequality '{inames[k]}' reaches its "
                                                                          f"{'lower' if b == 0 else 'upper'} bound"))
            dgap, dalong = total[nm:nm + nr], total[nm + nr:]
            for i, r in enumerate(reports):
                if dgap[i] != 0.0:
                    events.append((-gaps[i] / dgap[i], f"contact '{r.name}' {'opens' if gaps[i] < 0 else 'closes'}"))
                if r.indentation > 0.0 and dalong[i] != 0.0:
                    for edge in (0.0, 1.0):
                        events.append((-(along[i] - edge) / dalong[i],
                                       f"contact '{r.name}' crosses its segment's end {'A' if edge == 0 else 'B'}"))
            return events

        def room_of(result) -> float:
            """The first-order distance to the nearest active-set change, either way (its force
            law is stiff on the near side of the onset too)."""
            return min((abs(d) for d, _ in events_of(*result[1:])), default=math.inf)

        def settled(scheme: DifferenceScheme):
            """The derivative by `scheme`; where an active-set change lies within _NEAR_STEPS steps,
            the steps halved until two successive steps agree (within _STEP_AGREEMENT of every
            metric, or of its scale): a step that straddles the onset of a contact, or the stiff
            first microns of its force law, does not agree with its half. Where the solver's
            noise stops the halving from agreeing that well (the disagreement grows again), the
            best-agreeing pair stands if it agrees within _NOISY_AGREEMENT. Far from any change
            the default steps stand (halving them there would only amplify the noise)."""
            scale = np.maximum(np.abs(m0), 1.0) / max(abs(p0), 1.0)  # a metric's own scale per unit parameter
            coarse = derivative(scheme)
            best = None  # (disagreement, scheme, result) of the best-agreeing pair so far
            while room_of(coarse) < _NEAR_STEPS * scheme.tangent_step:
                half = DifferenceScheme(scheme.side, scheme.residual_step / 2, scheme.tangent_step / 2)
                if not half.tangent_step >= MIN_RELATIVE_STEP * max(abs(p0), 1.0):
                    break
                fine = derivative(half)
                a, b = coarse[2][:nm], fine[2][:nm]
                disagreement = float(np.max(np.abs(a - b) / np.maximum(np.abs(b), scale), initial=0.0))
                if disagreement <= _STEP_AGREEMENT:
                    return scheme, coarse
                if best is None or disagreement < best[0]:
                    best = (disagreement, scheme, coarse)
                elif best[0] <= _NOISY_AGREEMENT and disagreement > _NOISE_GROWTH * best[0]:
                    break  # it had nearly settled and grows again: the noise, not the step, from here on
                scheme, coarse = half, fine
            else:
                return scheme, coarse
            if best is not None and best[0] <= _NOISY_AGREEMENT:
                return best[1], best[2]
            raise _NoSettledStep(scheme, min(events_of(*coarse[1:]), key=lambda e: abs(e[0]), default=None))

        def attempt(scheme: DifferenceScheme):
            """The derivative by `scheme`, its events, and the margin it leaves on its own side(s)."""
            scheme, (dqa, dnu, total, dh, dB) = settled(scheme)
            events = events_of(dnu, total, dh, dB)
            own = [e for e in events if scheme.sign == 0 or e[0] * scheme.sign > 0.0]
            room = min((abs(d) for d, _ in own), default=math.inf)
            return scheme, (dqa, total), events, room, min(own, key=lambda e: abs(e[0]), default=None)

        unsettled: List[_NoSettledStep] = []

        def tried(scheme: DifferenceScheme):
            """attempt(scheme), or None where its differences do not settle (recorded)."""
            try:
                return attempt(scheme)
            except _NoSettledStep as exc:
                unsettled.append(exc)
                return None

        try:
            central = tried(default_scheme(p0))
            if central is not None:
                scheme, (dqa, total), events, room, blocked = central
            else:  # a central step straddles the change: each side on its own
                blocked = unsettled[0].nearest
            if central is None or room < 2.0 * scheme.tangent_step:  # one side only
                tries = {side: tried(one_sided(p0, side)) for side in (DerivativeSide.ABOVE, DerivativeSide.BELOW)}
                tries = {sd: t for sd, t in tries.items() if t is not None}
                if not tries:  # the one naming the nearest change, if any
                    raise next((e for e in unsettled if e.nearest is not None), unsettled[-1])
                clear = [sd for sd, t in tries.items() if t[3] >= 2.0 * t[0].tangent_step]
                side = clear[0] if clear else max(tries, key=lambda sd: tries[sd][3])
                scheme, (dqa, total), events, room, _ = tries[side]
                if not clear:  # both sides close: shorter steps on the roomier side, if any are usable
                    scheme = choose_scheme(p0, *((room, 0.0) if side is DerivativeSide.ABOVE else (0.0, room)))
                    if scheme.side is not DerivativeSide.WITHHELD:
                        scheme, (dqa, total), events, room, _ = attempt(scheme)
                        if room < 2.0 * scheme.tangent_step:
                            scheme = DifferenceScheme(DerivativeSide.WITHHELD, math.nan, math.nan)
        except _NoSettledStep as exc:
            margin[pname], margin_event[pname] = math.nan, ""
            sides[pname] = DerivativeSide.WITHHELD
            nearest = "" if exc.nearest is None else (
                f": {exc.nearest[1]} {abs(exc.nearest[0]):.3g} {'above' if exc.nearest[0] > 0 else 'below'} "
                f"{pname} = {p0:.12g}")
            side_reasons[pname] = (f"withheld: the differences over {pname} do not settle down to a step of "
                                   f"{exc.scheme.tangent_step:.3g} on either side (an active-set change or a stiff "
                                   f"onset within it){nearest}")
            continue
        except (ConceptError, ValueError) as exc:
            notes[pname] = f"the concept cannot be built near {pname} = {p0:g}: {exc}"
            margin[pname], margin_event[pname] = math.nan, ""
            sides[pname], side_reasons[pname] = DerivativeSide.WITHHELD, notes[pname]
            continue
        dq_all[pname] = dqa
        if events:
            d, what = min(events, key=lambda e: abs(e[0]))
            margin[pname], margin_event[pname] = abs(float(d)), what
        else:
            margin[pname], margin_event[pname] = math.inf, ""
        sides[pname], steps[pname] = scheme.side, scheme.tangent_step
        if scheme.side is DerivativeSide.TWO_SIDED:
            S[:, j] = total[:nm]
            continue
        towards = "above" if scheme.side is DerivativeSide.BELOW else "below"
        # the change that blocks the other side, as this side's (settled) derivative sees it
        blocked = min((e for e in events if e[0] * scheme.sign < 0.0), key=lambda e: abs(e[0]), default=blocked)
        where = (f"{blocked[1]} {abs(blocked[0]):.3g} {'above' if blocked[0] > 0 else 'below'} {pname} = "
                 f"{p0:.12g}" if blocked is not None
                 else f"an active-set change within {2.0 * default_scheme(p0).tangent_step:.3g} {towards}")
        if scheme.side is DerivativeSide.WITHHELD:
            side_reasons[pname] = (f"withheld: an active-set change within the smallest usable step on both sides "
                                   f"({where})")
        else:
            S[:, j] = total[:nm]
            side_reasons[pname] = (f"one-sided ({scheme.side.value}, step {scheme.tangent_step:.3g}): {where}; "
                                   f"the derivative {towards} is not given")

    if linear is not None:
        linear.at(0, 0.0)  # the caller's resolved values back as resolved (a Built may hold them)
    valid = not problems
    if not valid:
        S[:] = math.nan
        for pname in names:
            sides[pname], side_reasons[pname] = DerivativeSide.WITHHELD, "withheld: " + "; ".join(problems)
    active_set = {
        "inequalities": [{"name": inames[k], "bound": "upper" if s > 0 else "lower",
                          "multiplier": float(nu[m_eq + a])} for a, (k, s) in enumerate(active)],
        "contacts_indenting": [r.name for r in reports if r.indentation > 0.0],
        "contact_segment_parts": {r.name: ["end A", "interior", "end B"][r.segment_case] for r in reports
                                  if r.indentation > 0.0},
        "stationarity_residual": float(np.max(np.abs(stationarity * D)) / force_scale) if nf else 0.0,
        "kkt_condition": float(cond),
    }
    return Sensitivities(names, mnames, {p: float(values[p]) for p in names},
                         {m: float(v) for m, v in zip(mnames, m0)}, S, valid,
                         "; ".join(problems) if problems else "", active_set, margin, margin_event, notes, dq_all,
                         sides, side_reasons, steps, near)


def sensitivities(concept="exemplary", parameters: Optional[Sequence[str]] = None, *,
                  overrides: Optional[Dict[str, float]] = None, result=None):
    """d(metric)/d(parameter) at the static equilibrium as a pandas DataFrame
    (rows: metrics, columns: parameters; NaN where the active set is degenerate).

    concept: a Concept, a shipped concept name or a file path; overrides: parameter values;
    result: a static CaseResult of that concept (else it is solved here). df.attrs holds
    'valid', 'reason', 'active_set', 'margin' (per parameter: first-order distance to an
    active-set change) and the metric values."""
    return _sensitivities_of(concept, parameters, overrides, result).frame()


def _sensitivities_of(concept, parameters, overrides, result) -> Sensitivities:
    from ..concepts import Concept, load_concept
    from ..engine import evaluate, static_options

    if not isinstance(concept, Concept):
        concept = load_concept(concept, overrides)
    elif overrides:
        concept = concept.with_overrides(overrides)
    if result is None:
        result = evaluate(concept, "static")
    if not result.success or result.q is None:
        raise ValueError(f"no static equilibrium to differentiate: {result.status} ({result.reason})")
    fixed = list(static_options(result.built).fixed_coordinates) if result.built is not None else None
    return compute_sensitivities(concept, result.q, parameters, fixed_coordinates=fixed,
                                 built=result.built if _built_of(result.built, concept) else None)


def _built_of(built, concept) -> bool:
    """Whether `built` is `concept`'s static model (a caller's result may be of other values)."""
    return (built is not None and built.kind == "static" and built.rc.source == concept.source
            and built.rc.parameters == concept.effective_parameters("static"))
