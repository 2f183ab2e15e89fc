"""The pull-out test, simulated: a pull on the settled object ramped up until it comes out.

From the concept's own dynamic run, settled in a grasp, a force on the object's centre of
mass along a direction (degrees counter-clockwise from the world +x axis, as in the escape
force) grows linearly in time at a rate (N/s) from zero. The dynamic solver continues from
the settled state with a model that carries the pull as a load whose factor follows a
linear ramp from the settle time. It runs in chunks, and the run stops at the first of:

* ``escaped``: the displacement of the object's centre of mass from the settled grasp
  passes the threshold (default: a quarter of the object's radius);
* ``left_contacts``: no contact on the object carries a force any more;
* ``t_end_reached``: the pull reached its bound, :data:`BOUND_HOLD_FORCES` x F_hold of the
  settled grasp, still held (the grasp holds at least that much);
* ``failed``: the solver did not get through a chunk.

The peak force is the pull at the end: the ramp only rises, so it is the largest pull the
grasp withstood before the object came out (docs/holding.md).
"""
from __future__ import annotations

import dataclasses
import enum
import math
import time
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from .. import _core
from ..concepts.builder import build_model
from ..concepts.loads import RLoad
from .options import dynamic_options
from .result import CaseResult, json_number

__all__ = ["PulloutEnd", "Pullout", "pullout", "object_radius", "DEFAULT_THRESHOLD_FRACTION", "BOUND_HOLD_FORCES",
           "PULLOUT_COLUMNS"]


class PulloutEnd(enum.StrEnum):
    ESCAPED = "escaped"  # the displacement passed the threshold
    LEFT_CONTACTS = "left_contacts"  # no contact on the object carries a force
    T_END_REACHED = "t_end_reached"  # the pull reached its bound still held
    FAILED = "failed"  # the solver did not get through


DEFAULT_THRESHOLD_FRACTION = 0.25  # of the object's radius: the default escape displacement
BOUND_HOLD_FORCES = 20.0  # the pull's bound, in F_hold of the settled grasp (the escape force's cap)
SAMPLES_PER_HOLD_FORCE = 400  # history samples per F_hold of pull: the force's resolution
CHUNK_HOLD_FORCES = 0.25  # one chunk of the run: this many F_hold of pull
REFINED_STEP = 0.01  # the end is located to samples this fraction of the threshold apart
REFINEMENT, MAX_REFINEMENTS = 50, 6  # each refinement samples this much finer, at most this often
PULLOUT_COLUMNS = ("time_s", "force_N", "displacement_mm", "F_hold_N")  # then one N_<contact>_N per contact


@dataclass
class Pullout:
    """A simulated pull-out of one settled grasp: the history (pull from its start) and its end."""

    direction_deg: float
    rate_N_s: float
    threshold_m: float
    end: PulloutEnd
    reason: str
    peak_force_N: float  # the pull at the end (t_end_reached: held at it; failed: the last pull reached)
    displacement_at_peak_m: float
    pull_start_s: float  # the settle time: the pull's t = 0
    F_hold_N: float  # of the settled grasp
    t_bound_s: float  # the pull's duration bound
    contacts: Tuple[str, ...]  # the object's contacts, in the columns' order
    time_s: np.ndarray = field(default_factory=lambda: np.zeros(0))  # since the pull began
    force_N: np.ndarray = field(default_factory=lambda: np.zeros(0))
    displacement_m: np.ndarray = field(default_factory=lambda: np.zeros(0))
    hold_force_N: np.ndarray = field(default_factory=lambda: np.zeros(0))
    contact_forces_N: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))  # samples x contacts
    chunks: int = 0
    wall_s: float = 0.0

    def columns(self) -> List[str]:
        return list(PULLOUT_COLUMNS) + [f"N_{c}_N" for c in self.contacts]

    def rows(self) -> List[Dict[str, float]]:
        out = []
        for k in range(self.time_s.size):
            row = {"time_s": float(self.time_s[k]), "force_N": float(self.force_N[k]),
                   "displacement_mm": 1e3 * float(self.displacement_m[k]), "F_hold_N": float(self.hold_force_N[k])}
            row.update({f"N_{c}_N": float(self.contact_forces_N[k, j]) for j, c in enumerate(self.contacts)})
            out.append(row)
        return out

    def to_json(self) -> Dict[str, Any]:
        return {"peak_force_N": json_number(self.peak_force_N),
                "displacement_at_peak_mm": json_number(1e3 * self.displacement_at_peak_m),
                "threshold_mm": 1e3 * self.threshold_m, "rate_N_per_s": self.rate_N_s,
                "direction_deg": self.direction_deg, "end": str(self.end), "reason": self.reason,
                "pull_start_s": self.pull_start_s, "F_hold_N": json_number(self.F_hold_N),
                "t_bound_s": self.t_bound_s, "samples": int(self.time_s.size), "chunks": self.chunks,
                "wall_time_s": self.wall_s}


def object_radius(rc) -> float:
    """The object's radius (m): its circle's, an ellipse's smaller semi-axis; nan without either."""
    sizes = [sh.radius if sh.type == "circle" else min(sh.semi_axes)
             for sh in rc.shapes.values() if sh.body == rc.roles.object and sh.type in ("circle", "ellipse")]
    return min(sizes) if sizes else math.nan


def _unused(name: str, taken) -> str:
    k, out = 1, name
    while out in taken:
        k, out = k + 1, f"{name}_{k}"
    return out


def _pull_model(rc, direction: np.ndarray, rate: float, t0: float, duration: float):
    """The dynamic model with the pull: a world-axes load at the object's centre of mass whose
    factor ramps linearly from 0 at t0 to 1 at t0 + duration (force rate x duration)."""
    obj = rc.bodies[rc.roles.object]
    point = _unused("pullout_com", obj.points)
    bodies = dict(rc.bodies)
    bodies[obj.name] = dataclasses.replace(obj, points={**obj.points, point: tuple(obj.com)})
    name = _unused("pullout_force", rc.loads)
    force = (float(rate * duration * direction[0]), float(rate * duration * direction[1]))
    load = RLoad(name, f"{obj.name}/{point}", force, 0.0, "world", "linear", t0, t0 + duration)
    return build_model(dataclasses.replace(rc, bodies=bodies, loads={**rc.loads, name: load}))


def _com(model, rc, q: np.ndarray) -> np.ndarray:
    """World position of the object's centre of mass at each row of q."""
    c = model.coordinate_index(rc.roles.object)
    cx, cy = rc.bodies[rc.roles.object].com
    x, y, phi = q[:, c], q[:, c + 1], q[:, c + 2]
    return np.column_stack([x + np.cos(phi) * cx - np.sin(phi) * cy, y + np.sin(phi) * cx + np.cos(phi) * cy])


def pullout(case: CaseResult, direction_deg: float, rate_N_s: float, threshold_m: Optional[float] = None) -> Pullout:
    """Pull the settled dynamic `case`'s object along `direction_deg` at `rate_N_s` until it
    escapes (:class:`PulloutEnd`). `threshold_m`: the escape displacement (None: a quarter
    of the object's radius). Raises ValueError for bad arguments or a case that does not
    hold the object."""
    if case.model != "dynamic" or case.built is None:
        raise ValueError("pull-out: needs a case of the dynamic model")
    rc = case.built.rc
    if not isinstance(rate_N_s, (int, float)) or not math.isfinite(rate_N_s) or rate_N_s <= 0:
        raise ValueError(f"rate: must be a finite number > 0 N/s, got {rate_N_s!r}")
    if not isinstance(direction_deg, (int, float)) or not math.isfinite(direction_deg):
        raise ValueError(f"direction: must be a finite number of degrees, got {direction_deg!r}")
    if threshold_m is None:
        radius = object_radius(rc)
        if not math.isfinite(radius):
            raise ValueError(f"threshold: the object '{rc.roles.object}' has no circle or ellipse to take a "
                             "default from; give one")
        threshold_m = DEFAULT_THRESHOLD_FRACTION * radius
    if not isinstance(threshold_m, (int, float)) or not math.isfinite(threshold_m) or threshold_m <= 0:
        raise ValueError(f"threshold: must be a finite length > 0, got {threshold_m!r}")
    if not case.success or case.q is None or case.v is None:
        raise ValueError(f"pull-out: the concept's dynamic run does not hold the object ({case.status}: "
                         f"{case.reason})")
    F_hold = float(case.grasp["hold_force_N"])
    t0 = float(case.time)
    d = np.array([math.cos(math.radians(direction_deg)), math.sin(math.radians(direction_deg))])
    duration = BOUND_HOLD_FORCES * F_hold / rate_N_s
    model = _pull_model(rc, d, rate_N_s, t0, duration)
    contacts = tuple(n for n in model.contact_names
                     if rc.roles.object in (model.contact_info(n)["circle_body"], model.contact_info(n)["segment_body"]))
    index = [model.contact_names.index(n) for n in contacts]
    chunk = CHUNK_HOLD_FORCES * F_hold / rate_N_s
    interval = F_hold / rate_N_s / SAMPLES_PER_HOLD_FORCE
    origin = _com(model, rc, np.asarray(case.q)[None, :])[0]

    def run(q, v, t_a, t_b, every):
        """One stretch of the pull simulated from (q, v) at t_a: the result and its samples
        (time, q, v, displacement, contact forces)."""
        opts = dynamic_options(case.built)
        opts.start_time, opts.t_end = t_a, t_b
        opts.record_history, opts.history_interval = True, every
        res = _core.DynamicSolver(model, opts).simulate(q, v, t_b)
        h = res.history
        th, qh, vh = np.asarray(h.t), np.asarray(h.q), np.asarray(h.v)
        reports = [_core.contact_reports(model, float(tk), qk, vk) for tk, qk, vk in zip(th, qh, vh)]
        nk = np.array([[rep[j].normal_force for j in index] for rep in reports]).reshape(th.size, len(index))
        disp = np.linalg.norm(_com(model, rc, qh) - origin, axis=1) if th.size else np.zeros(0)
        return res, [th, qh, vh, disp, nk]

    parts: List[List[np.ndarray]] = []  # per chunk: time, q, v, displacement, contact forces
    q, v, t = np.asarray(case.q, dtype=float), np.asarray(case.v, dtype=float), t0
    end, reason, t_peak, chunks = PulloutEnd.T_END_REACHED, "", t0 + duration, 0
    wall0 = time.perf_counter()
    while t < t0 + duration * (1 - 1e-12):
        t_next = min(t + chunk, t0 + duration)
        res, part = run(q, v, t, t_next, interval)
        chunks += 1
        if parts and part[0].size and part[0][0] <= parts[-1][0][-1]:
            part = [a[1:] for a in part]  # the chunk's first sample is the last one's end
        parts.append(part)
        if res.status != "completed":
            end, reason = PulloutEnd.FAILED, f"the dynamic solver at t = {t:.6g} s: {res.status}: {res.reason}"
            t_peak = float(part[0][-1]) if part[0].size else t
            break
        stop = _first_end(part[0], part[3], part[4], threshold_m, res.events, contacts)
        # Between two samples the object may have gone far: the stretch before the end is
        # simulated again with finer samples until the displacement's step is small.
        for _ in range(MAX_REFINEMENTS):
            if stop is None:
                break
            k = min(int(np.searchsorted(part[0], stop[1] - 1e-12)), part[0].size - 1)
            if k == 0 or part[3][k] - part[3][k - 1] <= REFINED_STEP * threshold_m:
                break
            sub_res, sub = run(part[1][k - 1], part[2][k - 1], float(part[0][k - 1]), float(part[0][k]),
                               (part[0][k] - part[0][k - 1]) / REFINEMENT)
            sub_stop = _first_end(sub[0], sub[3], sub[4], threshold_m, sub_res.events, contacts)
            if sub_res.status != "completed" or sub_stop is None:
                break
            part = [np.concatenate([a[:k - 1], b]) for a, b in zip(part, sub)]
            parts[-1], stop = part, sub_stop
        if stop is not None:
            end, t_peak = stop
            break
        q, v, t = np.asarray(res.q, dtype=float), np.asarray(res.v, dtype=float), float(res.time)
    ts = [p[0] for p in parts]
    disp = [p[3] for p in parts]
    normal = [p[4] for p in parts]
    hold = [p[4].sum(axis=1) for p in parts]
    wall = time.perf_counter() - wall0

    T = np.concatenate(ts) if ts else np.zeros(0)
    D = np.concatenate(disp) if disp else np.zeros(0)
    N = np.concatenate(normal) if normal else np.zeros((0, len(contacts)))
    H = np.concatenate(hold) if hold else np.zeros(0)
    cut = min(T.size, int(np.searchsorted(T, t_peak - 1e-12)) + 1)  # up to the first sample at or past the end
    T, D, N, H = T[:cut], D[:cut], N[:cut], H[:cut]
    D_peak = float(np.interp(t_peak, T, D)) if T.size else math.nan
    if not reason:
        reason = {PulloutEnd.ESCAPED: f"the object's centre moved {1e3 * threshold_m:.4g} mm from the settled grasp",
                  PulloutEnd.LEFT_CONTACTS: "no contact on the object carries a force",
                  PulloutEnd.T_END_REACHED: f"still held at the bound, {BOUND_HOLD_FORCES:g} x F_hold"}[end]
    return Pullout(float(direction_deg), float(rate_N_s), float(threshold_m), end, reason,
                   rate_N_s * (t_peak - t0), D_peak, t0, F_hold, duration, contacts, T - t0, rate_N_s * (T - t0), D,
                   H, N, chunks, wall)


def _first_end(t: np.ndarray, disp: np.ndarray, normal: np.ndarray, threshold: float, events,
               contacts) -> Optional[Tuple[PulloutEnd, float]]:
    """The first end within one chunk's samples, and its time: the threshold's crossing
    (interpolated between samples) or the separation that left the object free."""
    over = np.flatnonzero(disp >= threshold)
    free = np.flatnonzero(~np.any(normal > 0.0, axis=1)) if normal.shape[1] else np.zeros(0, int)
    k_over = int(over[0]) if over.size else None
    k_free = int(free[0]) if free.size else None
    if k_over is None and k_free is None:
        return None
    if k_free is not None and (k_over is None or k_free <= k_over):
        # the last separation of an object's contact up to that sample is when it came free
        seps = [e.time for e in events
                if str(e.kind) == "separation" and e.name in contacts and e.time <= t[k_free] + 1e-12]
        return PulloutEnd.LEFT_CONTACTS, max(seps) if seps else float(t[k_free])
    if k_over == 0:
        return PulloutEnd.ESCAPED, float(t[0])
    a, b = k_over - 1, k_over
    s = (threshold - disp[a]) / (disp[b] - disp[a])
    return PulloutEnd.ESCAPED, float(t[a] + s * (t[b] - t[a]))
