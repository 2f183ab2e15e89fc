"""Range of motion: the hand closed by the orthosis with no object, over the whole stroke.

The static model without contacts (the object body kept but fixed and untouched) is
followed as a quasi-static path in the stroke joint's length s: at every s the state is
the equilibrium of the springs with s prescribed,

    grad V(q) + Phi_q(q)^T lambda + mu grad s(q) = 0,   Phi(q) = 0,   s(q) = s_k,

solved by Newton's method from the previous state (natural-parameter continuation),
starting at the stroke of the assembled start posture (the spring rest angles) and going
both ways until the stroke ends or the mechanism meets a limit: a joint limit or a
declared inequality (located by bisection to 1e-6 mm), or no equilibrium (Newton fails:
a singular, toggle position). Transmission angles (the concept's [rom.transmission]
triples) below the threshold are reported where they occur; the path goes on through
them. mu gives the force the stroke joint needs to hold s against the springs.

Concept table (all optional)::

    [rom]
    tips = { fingertip = "DP/tip", thumb_tip = "tDP/tip" }   # points whose paths are written
    transmission = { cylinder = ["ground/H", "rod/P1", "T/C"] }  # angle at the middle point
    min_transmission_deg = 10
    step_mm = 0.5
"""
from __future__ import annotations

import csv
import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .. import _core
from ..concepts import ConceptError, limits
from ..concepts.builder import build_model, start_state
from ..concepts.rom_section import RRom
from ..engine import STATIC_TIME

__all__ = ["RomSettings", "RangeOfMotion", "rom_settings", "free_hand", "range_of_motion", "write_rom",
           "transmission_angle_deg"]

NEWTON_TOLERANCE = 1e-12  # relative residual
MAX_NEWTON = 40


RomSettings = RRom  # the [rom] section as concepts reads it


def rom_settings(concept, rc) -> RomSettings:
    """The concept's [rom] table (read and checked when the concept was resolved)."""
    return rc.rom


def free_hand(rc):
    """The resolved concept without contacts (and contact-gap inequalities, and grasp
    groups naming contacts): the hand and the orthosis alone. The object body stays,
    fixed by the caller. A motion actuator is left out too: the range of motion walks the
    stroke itself."""
    changes = {"contacts": {}, "inequalities": {k: v for k, v in rc.inequalities.items() if v.type != "contact_gap"},
               "actuators": {k: v for k, v in rc.actuators.items() if v.kind != "motion"}}
    changes["grasp"] = dataclasses.replace(rc.grasp, groups={})
    return dataclasses.replace(rc, **changes)


def transmission_angle_deg(model, q, refs: Sequence[str]) -> float:
    """The angle at refs[1] between the lines to refs[0] and refs[2], folded to 0..90 deg
    (0: the two lines are aligned, the drive has no lever; 90: best transmission). NaN when
    the vertex meets one of the other points: the angle is undefined there, not 0."""
    a, b, c = (np.asarray(_core.point_position(model, q, r)) for r in refs)
    u, w = a - b, c - b
    lengths = float(np.linalg.norm(u)) * float(np.linalg.norm(w))
    if not lengths > 0:
        return math.nan
    cosang = float(u @ w) / lengths
    ang = math.degrees(math.acos(max(-1.0, min(1.0, cosang))))
    return min(ang, 180.0 - ang)


class _Path:
    """Newton's method on the stationarity conditions with the stroke prescribed."""

    def __init__(self, rc, model, stroke_joint: str, fixed: Sequence[int]):
        self.rc, self.model = rc, model
        self.j = rc.joints[stroke_joint]
        self.k = model.joint_index(stroke_joint)
        n = model.num_coordinates
        self.free = np.array([i for i in range(n) if i not in set(fixed)], dtype=int)
        self.n, self.m = n, model.num_constraints

    def stroke(self, q) -> float:
        """Reported stroke joint value (SI)."""
        return self.j.from_kernel(float(np.asarray(_core.joint_coordinates(self.model, q))[self.k]))

    def grad_stroke(self, q) -> np.ndarray:
        """d(kernel coordinate)/dq (exact: the joint rate is linear in the velocity)."""
        eye = np.eye(self.n)
        return np.array([float(np.asarray(_core.joint_rates(self.model, q, eye[i]))[self.k]) for i in range(self.n)])

    def hess_stroke(self, q, h: float = 1e-7) -> np.ndarray:
        """Its Hessian by central differences of the exact gradient (enters only the Newton
        matrix: the residual, and so the solution, stays exact)."""
        out = np.zeros((self.n, self.n))
        for i in self.free:
            e = np.zeros(self.n)
            e[i] = h
            out[:, i] = (self.grad_stroke(q + e) - self.grad_stroke(q - e)) / (2 * h)
        return 0.5 * (out + out.T)

    def residual(self, q, lam, mu, target_kernel):
        g = np.asarray(_core.potential_gradient(self.model, STATIC_TIME, q))
        J = np.asarray(_core.constraint_jacobian(self.model, q)).reshape(self.m, self.n)
        gs = self.grad_stroke(q)
        r1 = (g + J.T @ lam + mu * gs)[self.free]
        r2 = np.asarray(_core.constraint_residual(self.model, q))
        r3 = float(np.asarray(_core.joint_coordinates(self.model, q))[self.k]) - target_kernel
        return r1, r2, r3, g, J, gs

    def solve(self, q, target: float, lam=None, mu: float = 0.0):
        """Equilibrium at reported stroke `target` from q; (q, lam, mu, iterations) or
        raises RuntimeError."""
        q = np.array(q, dtype=float)
        lam = np.zeros(self.m) if lam is None else np.array(lam, dtype=float)
        tk = self.j.to_kernel(target)
        nf = self.free.size
        for it in range(MAX_NEWTON):
            r1, r2, r3, g, J, gs = self.residual(q, lam, mu, tk)
            scale = max(1.0, float(np.max(np.abs(g[self.free]))))
            if (np.max(np.abs(r1)) <= NEWTON_TOLERANCE * scale and np.max(np.abs(r2), initial=0.0) <= 1e-14
                    and abs(r3) <= 1e-14):
                return q, lam, mu, it
            H = np.asarray(_core.potential_hessian(self.model, STATIC_TIME, q))
            if self.m:
                H = H + np.asarray(_core.constraint_hessian_contraction(self.model, q, lam))
            H = H + mu * self.hess_stroke(q)
            Jf, gf = J[:, self.free], gs[self.free]
            K = np.zeros((nf + self.m + 1, nf + self.m + 1))
            K[:nf, :nf] = H[np.ix_(self.free, self.free)]
            K[:nf, nf:nf + self.m] = Jf.T
            K[nf:nf + self.m, :nf] = Jf
            K[:nf, -1] = gf
            K[-1, :nf] = gf
            rhs = -np.concatenate([r1, r2, [r3]])
            try:
                d = np.linalg.solve(K, rhs)
            except np.linalg.LinAlgError:
                raise RuntimeError("singular equilibrium equations (a toggle position?)") from None
            if not np.all(np.isfinite(d)):
                raise RuntimeError("non-finite Newton step")
            q[self.free] += d[:nf]
            lam = lam + d[nf:nf + self.m]
            mu = mu + float(d[-1])
        raise RuntimeError(f"no convergence in {MAX_NEWTON} Newton iterations")


@dataclass
class RangeOfMotion:
    concept: str
    stroke_joint: str
    stroke_mm: List[float]
    rest_stroke_mm: float
    joint_angles_deg: Dict[str, List[float]]  # revolute joints, reported convention
    tips_mm: Dict[str, List[Tuple[float, float]]]
    transmission_deg: Dict[str, List[float]]
    required_force_N: List[float]  # stroke joint force holding s against the springs (no object)
    events: List[str]  # limits met, transmission lost, ends of the path
    q: List[np.ndarray]  # states (SI), in stroke order
    built: object = None  # (rc, model) of the free hand
    min_transmission_deg: float = 10.0

    def angle_ranges_deg(self) -> Dict[str, Tuple[float, float]]:
        return {j: (min(v), max(v)) for j, v in self.joint_angles_deg.items()}


class _Free:
    """A Built-like pair for drawing (rc, model)."""

    def __init__(self, rc, model):
        self.rc, self.model = rc, model
        self.kind = "static"


def _violations(rc, model, q) -> List[Tuple[str, float]]:
    """(description, how far inside: < 0 violated) for every limit and inequality. A joint's
    limits are named once, as the joint's, in the concept's convention and unit (the kernel
    also lists them as the inequality '<joint>.limits'); "limit" is the one word for a bound."""
    out = []
    jc = np.asarray(_core.joint_coordinates(model, q))
    for j in rc.joints.values():
        val = j.from_kernel(jc[model.joint_index(j.name)])
        scale, unit = ((180.0 / math.pi, " deg") if j.type == "revolute" else
                       (1.0 / rc.length_unit, f" {rc.length_unit_name}"))
        if math.isfinite(j.upper):
            out.append((f"joint '{j.name}' reaches its upper limit {scale * j.upper:g}{unit}", j.upper - val))
        if math.isfinite(j.lower):
            out.append((f"joint '{j.name}' reaches its lower limit {scale * j.lower:g}{unit}", val - j.lower))
    h = np.asarray(_core.inequality_values(model, q))
    bounds = np.asarray(model.inequality_bounds).reshape(-1, 2)
    joint_limits = {f"{name}.limits" for name in rc.joints}
    for k, name in enumerate(model.inequality_names):
        if name in joint_limits:  # reported above, as the joint's
            continue
        lo, hi = bounds[k]
        length = name not in rc.inequalities or rc.inequalities[name].type != "turn_sine"
        scale, unit = (1.0 / rc.length_unit, f" {rc.length_unit_name}") if length else (1.0, "")
        if math.isfinite(lo):
            out.append((f"inequality '{name}' reaches its lower limit {lo * scale:g}{unit}", h[k] - lo))
        if math.isfinite(hi):
            out.append((f"inequality '{name}' reaches its upper limit {hi * scale:g}{unit}", hi - h[k]))
    return out


def _step(concept, joint, given_mm: Optional[float], concept_mm: float) -> float:
    """The stroke step in m: finite, > 0, and at most MAX_ROM_STATES steps over the joint's
    range (docs/limits.md); the error names --step or [rom] step_mm, whichever gave it."""
    name = "step_mm (--step)" if given_mm is not None else "rom.step_mm"
    mm = given_mm if given_mm is not None else concept_mm
    if isinstance(mm, bool) or not isinstance(mm, (int, float)) or not (math.isfinite(mm) and mm > 0):
        raise _step_error(concept, name, f"expected a finite stroke step > 0 in mm, got {mm!r}")
    span_mm = 1e3 * (joint.upper - joint.lower)
    if not math.isfinite(span_mm):
        raise ConceptError(concept.source, f"joints.{joint.name}", "rom needs the stroke joint's lower and upper limits")
    if span_mm / mm > limits.MAX_ROM_STATES:
        raise _step_error(concept, name, f"{mm:g} mm gives {span_mm / mm:.3g} states over the stroke range of "
                          f"{span_mm:.4g} mm, more than the limit of {limits.MAX_ROM_STATES}: use a step of at least "
                          f"{span_mm / limits.MAX_ROM_STATES:.3g} mm")
    if mm > span_mm:
        raise _step_error(concept, name, f"{mm:g} mm is larger than the stroke range of {span_mm:.4g} mm")
    return mm * 1e-3


def _step_error(concept, name: str, why: str) -> Exception:
    return ConceptError(concept.source, name, why) if name.startswith("rom.") else ValueError(f"{name}: {why}")


def range_of_motion(concept, step_mm: Optional[float] = None) -> RangeOfMotion:
    """The quasi-static closing path of the concept's hand without object (static model)."""
    rc0 = concept.resolve("static")
    settings = rom_settings(concept, rc0)
    stroke_joint = rc0.roles.stroke_joint
    if not stroke_joint or stroke_joint not in rc0.joints or rc0.joints[stroke_joint].type != "prismatic":
        raise ConceptError(concept.source, "roles.stroke_joint", "rom needs a prismatic stroke joint")
    step = _step(concept, rc0.joints[stroke_joint], step_mm, settings.step_mm)
    rc = free_hand(rc0)
    model = build_model(rc)
    q0 = start_state(rc, model)
    obj = rc.roles.object
    fixed = []
    if obj and obj != "ground":
        i = model.coordinate_index(obj)
        fixed = [i, i + 1, i + 2]
    path = _Path(rc, model, stroke_joint, fixed)
    j = rc.joints[stroke_joint]
    lo, hi = j.lower, j.upper
    s0 = path.stroke(q0)
    q_rest, lam, mu, _ = path.solve(q0, s0)
    events: List[str] = []
    branches = {}
    for direction, end in ((+1, hi), (-1, lo)):
        states = [(s0, q_rest, lam, mu)]
        s, q, lm, m_ = s0, q_rest, lam, mu
        while True:
            s_next = s + direction * step
            at_end = (direction > 0 and s_next >= end) or (direction < 0 and s_next <= end)
            if at_end:
                s_next = end
            try:
                qn, ln, mn, _ = path.solve(q, s_next, lm, m_)
            except RuntimeError as exc:
                events.append(f"no equilibrium beyond stroke {1e3 * s:.3f} mm ({exc})")
                break
            bad = [(d, x) for d, x in _violations(rc, model, qn) if x < 0]
            if bad:
                # bisect to the first crossing between s and s_next
                a, b = s, s_next
                qa, la, ma = q, lm, m_
                for _ in range(60):
                    if abs(b - a) <= 1e-9:
                        break
                    c = 0.5 * (a + b)
                    qc, lc, mc, _ = path.solve(qa, c, la, ma)
                    if any(x < 0 for _, x in _violations(rc, model, qc)):
                        b = c
                    else:
                        a, qa, la, ma = c, qc, lc, mc
                states.append((a, qa, la, ma))
                crossing = min(bad, key=lambda dx: dx[1])[0]
                names = sorted({d for d, x in _violations(rc, model, path.solve(qa, b, la, ma)[0])
                                if x < 0}) or [crossing]
                events.append(f"{'; '.join(names)} at stroke {1e3 * a:.4f} mm (closing)" if direction > 0 else
                              f"{'; '.join(names)} at stroke {1e3 * a:.4f} mm (opening)")
                break
            states.append((s_next, qn, ln, mn))
            s, q, lm, m_ = s_next, qn, ln, mn
            if at_end:
                events.append(f"stroke joint '{stroke_joint}' at its {'upper' if direction > 0 else 'lower'} limit "
                              f"{1e3 * end:.3f} mm")
                break
        branches[direction] = states
    states = list(reversed(branches[-1][1:])) + branches[+1]
    rom = RangeOfMotion(concept.name, stroke_joint, [], 1e3 * s0, {}, {k: [] for k in settings.tips},
                        {k: [] for k in settings.transmission}, [], events, [], _Free(rc, model),
                        settings.min_transmission_deg)
    act = rc.actuators.get(rc.roles.actuator, None)
    if act is not None and not act.between_points:  # a torque or motion does not push along the stroke
        act = None
    lost = {}
    for s, q, lm, m_ in states:
        rom.stroke_mm.append(1e3 * s)
        rom.q.append(q)
        jc = np.asarray(_core.joint_coordinates(model, q))
        for jn, jt in rc.joints.items():
            if jt.type == "revolute":
                rom.joint_angles_deg.setdefault(jn, []).append(math.degrees(jt.from_kernel(jc[model.joint_index(jn)])))
        for name, ref in settings.tips.items():
            p = np.asarray(_core.point_position(model, q, ref)) * 1e3
            rom.tips_mm[name].append((float(p[0]), float(p[1])))
        for name, refs in settings.transmission.items():
            a = transmission_angle_deg(model, q, refs)
            rom.transmission_deg[name].append(a)
            if a < settings.min_transmission_deg and name not in lost:
                lost[name] = (1e3 * s, a)
        # grad V = grad V_springs - F grad s (the actuator acting along the stroke joint): the force
        # holding s against the springs alone is F - mu (mu in the joint's kernel coordinate)
        f_act = act.force if act is not None else 0.0
        rom.required_force_N.append(f_act - j.sign * m_ if act is not None else -j.sign * m_)
    for name, (s, a) in lost.items():
        rom.events.append(f"transmission '{name}' below {settings.min_transmission_deg:g} deg "
                          f"({a:.2f} deg) at stroke {s:.3f} mm")
    for name, values in rom.transmission_deg.items():
        undefined = [1e3 * s for (s, *_), a in zip(states, values) if math.isnan(a)]
        if undefined:
            rom.events.append(f"transmission '{name}' undefined (its vertex meets one of its points) at "
                              f"{len(undefined)} state(s), first at stroke {undefined[0]:.3f} mm")
    if not lost and settings.transmission:
        worst = {n: min((a for a in v if not math.isnan(a)), default=math.nan)
                 for n, v in rom.transmission_deg.items()}
        rom.events.append("transmission kept above {:g} deg over the path (minimum {})".format(
            settings.min_transmission_deg, ", ".join(f"{n} {a:.1f} deg" if not math.isnan(a) else f"{n} undefined"
                                                     for n, a in worst.items())))
    return rom


def write_rom(rom: RangeOfMotion, out: Path) -> List[Path]:
    """rom.csv (angles, tips, transmission, required force against stroke), rom.png,
    paths.png (tip paths and the closed-hand envelope), envelope.csv, rom.txt (events)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files = []
    cols = (["stroke_mm"] + [f"{j}_deg" for j in rom.joint_angles_deg]
            + [f"{n}_{c}_mm" for n in rom.tips_mm for c in ("x", "y")]
            + [f"transmission_{n}_deg" for n in rom.transmission_deg] + ["required_force_N"])
    p = out / "rom.csv"
    with p.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for i, s in enumerate(rom.stroke_mm):
            row = [s] + [v[i] for v in rom.joint_angles_deg.values()]
            for v in rom.tips_mm.values():
                row += list(v[i])
            row += [v[i] for v in rom.transmission_deg.values()] + [rom.required_force_N[i]]
            w.writerow([f"{x:.10g}" for x in row])
    files.append(p)
    env = _envelope(rom)
    p = out / "envelope.csv"
    with p.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["x_mm", "y_mm"])
        w.writerows([[f"{x:.6g}", f"{y:.6g}"] for x, y in env])
    files.append(p)
    p = out / "rom.txt"
    p.write_text("\n".join([f"range of motion of {rom.concept}: stroke joint '{rom.stroke_joint}', "
                            f"{rom.stroke_mm[0]:.3f} .. {rom.stroke_mm[-1]:.3f} mm, rest at {rom.rest_stroke_mm:.3f} mm"]
                           + [f"- {e}" for e in rom.events]) + "\n")
    files.append(p)
    from ..views.rom_figures import angles_figure, paths_figure

    files.append(angles_figure(rom, out / "rom.png"))
    files.append(paths_figure(rom, env, out / "paths.png"))
    return files


def _envelope(rom: RangeOfMotion) -> List[Tuple[float, float]]:
    """The closed hand's envelope: the convex hull of the hand bodies' outlines at the
    closed end of the path (mm)."""
    from ..views.sheets import hand_outlines

    pts = np.vstack([o for o in hand_outlines(rom.built, rom.q[-1]).values()])
    return [tuple(map(float, p)) for p in _hull(pts)]


def _hull(p: np.ndarray) -> np.ndarray:
    """Convex hull (monotone chain), counter-clockwise, closed."""
    pts = sorted(set(map(tuple, np.round(p, 9))))
    if len(pts) < 3:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for q in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], q) <= 0:
            lower.pop()
        lower.append(q)
    for q in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], q) <= 0:
            upper.pop()
        upper.append(q)
    h = lower[:-1] + upper[:-1]
    return np.array(h + [h[0]])
