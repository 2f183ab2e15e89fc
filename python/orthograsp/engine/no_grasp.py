"""Why no minimum of a static multistart holds the object: the cause read from the minima,
and the advice that fits it. The rules, checked in this order:

* ``hand_closed_on_a_limit``: in every minimum a joint (or the stroke) has moved onto a
  limit it was not at in the start state: the hand closed onto its stop, not onto the
  object; a limit, not the search, decides.
* ``squeezed_out``: in no minimum does anything touch the object, yet the closed hand of
  some minimum overlaps the object's placement: the hand pushed it out.
* ``too_weak``: the minima are alike (one energy, one set of touching contacts) and each
  carries less force on the object than one contact needs ([grasp] min_contact_force): the
  drive is too weak, and a wider search finds the same.
* ``search_too_narrow``: otherwise (the minima differ, or some carry force): a grasp may lie
  outside the starts; only then is widening [static.multistart] the advice.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from .. import _core
from ..concepts import Built
from ..concepts.fields import CONVEX_SHAPE_TYPES
from ..concepts.validation import coordinate_index
from .flags import joints_at_limits
from .no_grasp_cause import NoGraspCause
from .options import STATIC_TIME

__all__ = ["NoGraspCause", "no_grasp_advice", "no_grasp_cause"]


_OVERLAP_FRACTION = 0.1  # the closed hand overlaps the placed object by more than 10 % of its radius
_ALIKE_ENERGY = 1e-6  # minima whose energies differ by less than 1e-6 x max(|E|, 1 mJ) are one minimum
_ENERGY_FLOOR_J = 1e-3


def _deepest(built: Built, q) -> float:
    return max((r.indentation for r in _core.contact_reports(built.model, STATIC_TIME, q)), default=0.0)


def _limits_reached(built: Built, q) -> set:
    """The (joint, "upper"/"lower") pairs at a limit in state q (the joint-limit flags' test)."""
    return {(name, side) for name, side, _, _ in joints_at_limits(built, np.asarray(q, dtype=float))}


def _closed_on_a_limit(built: Built, minima) -> bool:
    """Every minimum has a joint at a limit it was not at in the start state (a joint resting
    on its stop from the start, e.g. an open hand that never moved, does not count)."""
    at_start = _limits_reached(built, built.q0)
    return all(_limits_reached(built, mn.q) - at_start for mn in minima)


def _squeezed_out(built: Built, minima) -> bool:
    """Nothing touches the object in any minimum, yet the hand of some minimum, with the object
    put back at its placement ([start].object), overlaps it by more than _OVERLAP_FRACTION of
    the object's radius beyond the start state's own overlap: the closed hand occupies the
    place where the object was, so the object had to leave. (Where the object is untouched
    its position is neutral and says nothing: the test is on the hand.)"""
    radii = [s.size for s in built.rc.shapes.values()
             if s.body == built.rc.roles.object and s.type in CONVEX_SHAPE_TYPES]
    if not radii or any(mn.grasp.touching for mn in minima):
        return False
    ix = coordinate_index(built.model, f"{built.rc.roles.object}.x")
    q0 = np.asarray(built.q0, dtype=float)
    allowed = _deepest(built, q0) + _OVERLAP_FRACTION * max(radii)
    for mn in minima:
        q = np.array(mn.q, dtype=float)
        q[ix:ix + 3] = q0[ix:ix + 3]
        if _deepest(built, q) > allowed:
            return True
    return False


def _alike(minima) -> bool:
    """One energy (to _ALIKE_ENERGY) and one set of touching contacts in every minimum."""
    energies = [float(mn.energy) for mn in minima]
    scale = max(max(abs(e) for e in energies), _ENERGY_FLOOR_J)
    return (max(energies) - min(energies) <= _ALIKE_ENERGY * scale
            and len({tuple(sorted(mn.grasp.touching)) for mn in minima}) == 1)


def no_grasp_cause(built: Built, minima: Sequence) -> NoGraspCause:
    """The cause for the kernel's minima (`Minimum`s, none of which holds)."""
    if not minima:
        return NoGraspCause.SEARCH_TOO_NARROW
    if _closed_on_a_limit(built, minima):
        return NoGraspCause.HAND_CLOSED_ON_A_LIMIT
    if _squeezed_out(built, minima):
        return NoGraspCause.SQUEEZED_OUT
    threshold = float(built.model.grasp.contact_force_threshold)
    if _alike(minima) and all(mn.grasp.hold_force < threshold for mn in minima):
        return NoGraspCause.TOO_WEAK
    return NoGraspCause.SEARCH_TOO_NARROW


def no_grasp_advice(built: Built, cause: NoGraspCause, minima: Sequence) -> str:
    """What to change for `cause`; only a search that may have missed a grasp is told to widen it."""
    obj = built.rc.roles.object
    if cause is NoGraspCause.HAND_CLOSED_ON_A_LIMIT:
        at_start = _limits_reached(built, built.q0)
        reached = sorted(set().union(*[_limits_reached(built, mn.q) - at_start for mn in minima]))
        which = ", ".join(f"'{j}' ({side})" for j, side in reached)
        return (f"Every minimum has the hand on a limit it was not on at the start ({which}): it closes onto its "
                f"stop, not onto '{obj}'. Widen that limit ([joints] lower/upper, or the stroke) or change the "
                "geometry so the object is reached first; a wider start grid finds the same.")
    if cause is NoGraspCause.SQUEEZED_OUT:
        return (f"No minimum touches '{obj}', and the closed hand of a minimum occupies the place where it was put "
                "([start].object): the hand squeezes the object out. Change the geometry (object size, phalanx "
                "lengths, support) or the friction so the object is held against the support; a wider start grid "
                "finds the same.")
    if cause is NoGraspCause.TOO_WEAK:
        threshold = float(built.model.grasp.contact_force_threshold)
        largest = max(float(mn.grasp.hold_force) for mn in minima)
        return (f"Every start reaches the same minimum, carrying less than {threshold:.3g} N ([grasp] "
                f"min_contact_force) on '{obj}' (the largest {largest:.3g} N): the drive is too weak. Raise it "
                "(pressure, actuator force) or lower the return springs; a wider start grid finds the same.")
    return ("To widen the search, place [start].object where the grasp is expected, widen or refine "
            "[static.multistart] x and y (offsets from [start].object) and relax its keep rules "
            "(docs/concept_schema.md), or compare with the dynamic model.")
