"""A case's status: how its solve ended, as the kernel names it, or INVALID for a concept
rejected before any solve (which the kernel never sees).

The members are made from the kernel's own enum (``_core.SolveStatus``: names and strings),
so a status written by the kernel and one written here are one vocabulary. A member is a
``str``: it compares with, prints as and serialises to (CSV, JSON) its string."""
from __future__ import annotations

import enum

from .. import _core

__all__ = ["CaseStatus", "ANSWERED", "dynamic_case_status"]

CaseStatus = enum.StrEnum(
    "CaseStatus",
    [(s.name, s.value) for s in _core.SolveStatus] + [("INVALID", "invalid")],
    module=__name__,
)
CaseStatus.__doc__ = ("A case's status: every kernel SolveStatus (converged, no_grasp, settled, ...), "
                      "plus INVALID, a concept rejected before solving.")

# The statuses that answer the design question, holding or not: a verified static equilibrium
# (with or without a grasp) or a settled dynamic run. The others (failed, infeasible, invalid,
# not_converged, ...) give no answer about the design.
ANSWERED = frozenset({CaseStatus.CONVERGED, CaseStatus.NO_GRASP, CaseStatus.SETTLED})


def dynamic_case_status(kernel_status, holds: bool) -> "CaseStatus":
    """A dynamic run's status: the kernel's, except that a run that settled without holding the
    object is NO_GRASP (the grasp rule's verdict is the case's, as in every report)."""
    status = CaseStatus(kernel_status)
    return CaseStatus.NO_GRASP if status == CaseStatus.SETTLED and not holds else status
