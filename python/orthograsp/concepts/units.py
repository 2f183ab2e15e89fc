"""Units of a concept file: the [units] table read into the unit *names* the file chose,
and the one conversion from a file value to SI that every section reader uses.

Every quantity kind has a table of unit name -> SI factor. The contact stiffness is the
one kind whose factor depends on another value: a stiffness in N/mm^n is
1000^n N/m^n, n the contact exponent, so its table holds the per-length base (1 for
N/m^n, 1000 for N/mm^n) and the factor is base**n.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, Mapping, Optional

from .errors import ConceptError

__all__ = ["UNITS", "OPTIONAL_UNITS", "DIMENSIONLESS", "CONTACT_STIFFNESS", "Units", "read_units"]

UNITS: Dict[str, Dict[str, float]] = {
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0},
    "mass": {"kg": 1.0, "g": 1e-3},
    "inertia": {"kg*m^2": 1.0, "kg*mm^2": 1e-6, "g*mm^2": 1e-9, "g*cm^2": 1e-7},
    "time": {"s": 1.0, "ms": 1e-3},
    "force": {"N": 1.0},
    "pressure": {"Pa": 1.0, "kPa": 1e3, "bar": 1e5, "MPa": 1e6},
    "torsional_stiffness": {"N*m/rad": 1.0, "N*mm/rad": 1e-3},
    "torsional_damping": {"N*m*s/rad": 1.0, "N*mm*s/rad": 1e-3},
    "linear_stiffness": {"N/m": 1.0, "N/mm": 1e3},
    "linear_damping": {"N*s/m": 1.0, "N*s/mm": 1e3},
    "velocity": {"m/s": 1.0, "mm/s": 1e-3},
    "energy": {"J": 1.0, "mJ": 1e-3, "N*mm": 1e-3},
    "contact_stiffness": {"N/m^n": 1.0, "N/mm^n": 1000.0},  # per-length base: the factor is base**n
    "acceleration": {"m/s^2": 1.0, "mm/s^2": 1e-3, "g": 9.80665},
    "density": {"kg/m^3": 1.0, "g/cm^3": 1e3, "g/mm^3": 1e6},
    "torque": {"N*m": 1.0, "N*mm": 1e-3},
}
# Kinds a concept declares only when it uses them ([gravity]; a beam's density; a torque: a
# load's moment, a spring's torque profile or expression, a torque actuator).
OPTIONAL_UNITS = ("acceleration", "density", "torque")

UNITS: Dict[str, Dict[str, float]] = {
    "length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0},
    "mass": {"kg": 1.0, "g": 1e-3},
    "inertia": {"kg*m^2": 1.0, "kg*mm^2": 1e-6, "g*mm^2": 1e-9, "g*cm^2": 1e-7},
    "time": {"s": 1.0, "ms": 1e-3},
    "force": {"N": 1.0},
    "pressure": {"Pa": 1.0, "kPa": 1e3, "bar": 1e5, "MPa": 1e6},
    "torsional_stiffness": {"N*m/rad": 1.0, "N*mm/rad": 1e-3},
    "torsional_damping": {"N*m*s/rad": 1.0, "N*mm*s/rad": 1e-3},
    "linear_stiffness": {"N/m": 1.0, "N/mm": 1e3},
    "linear_damping": {"N*s/m": 1.0, "N*s/mm": 1e3},
    "velocity": {"m/s": 1.0, "mm/s": 1e-3},
    "energy": {"J": 1.0, "mJ": 1e-3, "N*mm": 1e-3},
    "contact_stiffness": {"N/m^n": 1.0, "N/mm^n": 1000.0},  # per-length base: the factor is base**n
    "acceleration": {"m/s^2": 1.0, "mm/s^2": 1e-3, "g": 9.80665},
    "density": {"kg/m^3": 1.0, "g/cm^3": 1e3, "g/mm^3": 1e6},
    "torque": {"N*m": 1.0, "N*mm": 1e-3},
}
# Kinds a concept declares only when it uses them ([gravity]; a load's moment; a beam's density;
# a torque actuator).
OPTIONAL_UNITS = ("acceleration", "moment", "density", "torque")
DIMENSIONLESS = "1"
CONTACT_STIFFNESS = "contact_stiffness"


@dataclass(frozen=True)
class Units:
    """The unit names a concept file declares, one per quantity kind, and their SI factors."""

    names: Mapping[str, str]  # kind -> unit name as written in [units]

    def name(self, kind: str) -> str:
        return "" if kind == DIMENSIONLESS else self.names[kind]

    def declares(self, kind: str) -> bool:
        return kind == DIMENSIONLESS or kind in self.names

    def factor(self, kind: str, exponent: Optional[float] = None) -> float:
        """SI per file unit of `kind`; the contact stiffness needs its contact's exponent."""
        if kind == DIMENSIONLESS:
            return 1.0
        base = UNITS[kind][self.names[kind]]
        if kind == CONTACT_STIFFNESS:
            if exponent is None:
                raise ValueError("the contact stiffness unit needs the contact exponent")
            return base ** exponent
        return base

    @staticmethod
    def si_name(kind: str) -> str:
        """The SI unit's name of `kind` (the unit whose factor is 1)."""
        return next(name for name, factor in UNITS[kind].items() if factor == 1.0)

    def to_si(self, value: float, kind: str, exponent: Optional[float] = None) -> float:
        """value (in the file's unit of `kind`) in SI."""
        return value * self.factor(kind, exponent)


def read_units(source: str, table: Any) -> Units:
    """The [units] table: every kind named once, each a supported unit."""
    if table is None:
        raise ConceptError(source, "units", "missing table")
    if not isinstance(table, dict):
        raise ConceptError(source, "units", f"expected a table, got {type(table).__name__}")
    allowed = tuple(UNITS)
    for key in table:
        if key not in allowed:
            raise ConceptError(source, f"units.{key}", f"unknown field (allowed: {', '.join(allowed)})")
    for key in allowed:
        if key not in table and key not in OPTIONAL_UNITS:
            raise ConceptError(source, f"units.{key}", "missing field")
    for kind, choices in UNITS.items():
        if kind not in table:
            continue
        unit = table[kind]
        if not isinstance(unit, str) or unit not in choices:
            raise ConceptError(source, f"units.{kind}", f"unit {unit!r} not supported (use one of: {', '.join(choices)})")
    return Units({kind: table[kind] for kind in UNITS if kind in table})
