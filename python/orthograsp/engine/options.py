"""The solvers' options for a concept, written once: what the caller asks (the command line's
--starts, an analysis's overrides), else the concept's [static] / [dynamic] settings, else
the kernel's defaults (unset fields keep them)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Union

import numpy as np

from .. import _core
from ..concepts import Built
from ..concepts.multistart_modes import MULTISTART_MODES  # the modes by name, read from the kernel
from ..concepts.validation import coordinate_index

__all__ = ["MULTISTART_MODES", "multistart_mode", "stiffness_stages", "start_grid", "StaticSolve", "static_solve",
           "static_options", "dynamic_options", "STATIC_TIME"]

# The time at which the static model is evaluated (the kernel's constant, inf): after every
# switching time, holds released and loads at their final values.
STATIC_TIME: float = _core.STATIC_TIME


def multistart_mode(mode: Union[str, "_core.MultistartMode"]) -> "_core.MultistartMode":
    """The kernel's MultistartMode for a mode name (or the mode itself)."""
    if isinstance(mode, _core.MultistartMode):
        return mode
    try:
        return MULTISTART_MODES[mode]
    except (KeyError, TypeError):
        raise ValueError(f"unknown multistart mode {mode!r} ({', '.join(MULTISTART_MODES)})") from None


def stiffness_stages(built: Built) -> List[float]:
    """The contact stiffnesses the static solve passes through before the final K_c: the
    concept's [static] continuation, less every stage at or above the stiffest contact
    (such a stage would be no softer than the final solve)."""
    rc = built.rc
    k_final = max(c.stiffness for c in rc.contacts.values())
    return [float(k) for k in rc.static.continuation if k < k_final]


def start_grid(built: Built) -> np.ndarray:
    """The static multistart's object positions, one (x, y) row each (offsets from
    [start].object, kept by the concept's keep rules), or (x, y, angle) rows with
    [static.multistart] angles."""
    starts = built.rc.static.starts
    return np.asarray(starts, dtype=float).reshape(-1, len(starts[0]))


def _fixed_coordinates(built: Built) -> List[int]:
    return [coordinate_index(built.model, ref) for ref in built.rc.static.fixed]


def _set_options(opts, values: Mapping[str, Any], what: str):
    for key, value in values.items():
        if not hasattr(opts, key):
            raise ValueError(f"{what} has no option '{key}'")
        setattr(opts, key, value)
    return opts


@dataclass(frozen=True)
class StaticSolve:
    """What a static solve of a built concept runs with: the kernel's options and the starts."""

    options: "_core.StaticOptions"
    starts: np.ndarray


def static_solve(built: Built, overrides: Optional[Mapping[str, Any]] = None, *,
                 continuation: bool = True) -> StaticSolve:
    """The static solve's options and start grid. Precedence, field by field: `overrides`
    (StaticOptions fields; `multistart` may be a mode name) > the concept's [static] >
    the kernel's defaults. `continuation=False`: no stiffness stages (a solve started at an
    equilibrium, or a neighbour's)."""
    st = built.rc.static
    values: Dict[str, Any] = {"stiffness_stages": stiffness_stages(built) if continuation else [],
                              "fixed_coordinates": _fixed_coordinates(built)}
    for key in ("backend", "tolerance", "kkt_tolerance", "constraint_tolerance"):
        if getattr(st, key) is not None:
            values[key] = getattr(st, key)
    if st.search is not None:
        values["multistart"] = st.search
    values.update(overrides or {})
    if "multistart" in values:
        values["multistart"] = multistart_mode(values["multistart"])
    return StaticSolve(_set_options(_core.StaticOptions(), values, "StaticOptions"), start_grid(built))


def static_options(built: Built, overrides: Optional[Mapping[str, Any]] = None, *,
                   continuation: bool = True) -> "_core.StaticOptions":
    """The kernel's StaticOptions of :func:`static_solve`."""
    return static_solve(built, overrides, continuation=continuation).options


def dynamic_options(built: Built) -> "_core.DynamicOptions":
    """The concept's [dynamic] settings on the kernel's DynamicOptions (unset: kernel defaults)."""
    return _set_options(_core.DynamicOptions(), built.rc.dynamic.options(), "DynamicOptions")
