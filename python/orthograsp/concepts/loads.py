"""External loads and gravity in concept files: ``[loads.<name>]`` and ``[gravity]`` -> the
kernel's load element and the model's gravity.

```toml
[units]
acceleration = "m/s^2"             # only with [gravity]
torque = "N*mm"                    # only with a torque (here: a load's moment)

[loads.cup]
point = "object/centre"            # body/point the force acts at
force = [0.0, "-cup_weight_N"]     # [Fx, Fy], force unit, in `axes`
moment = 0.0                       # on the point's body, counter-clockwise (torque unit)
axes = "world"                     # world | body (body: turns with the body; dynamic model only)
dynamic_profile = "constant"       # dynamic model: constant, or from 0 at ramp_start to the
ramp_start = 0.0                   #   value at ramp_end (linear | smooth)
ramp_end = 0.0

[gravity]
vector = [0.0, -9.81]              # [gx, gy], acceleration unit: every body's weight m g at its com
```

In the static model a world-axes load and gravity are conservative (V = -F.x - M phi, and
-m g.x_com); in the dynamic model they are forces. Default: no loads, no gravity (the plane
may be horizontal). Read by :func:`read_loads` and :func:`read_gravity` when a concept is
resolved, added to a model by :func:`add_loads`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Dict, Optional, Tuple

from .field_reading import read_field, read_fields
from .fields import section

__all__ = ["RLoad", "read_loads", "read_gravity", "add_loads"]

_LOAD, _GRAVITY = section("loads.<name>"), section("gravity")


@dataclass
class RLoad:
    name: str
    point: str  # "body/point"
    force: Tuple[float, float]  # N, in `axes`
    moment: float  # N m
    axes: str  # "world" | "body"
    dynamic_profile: str
    ramp_start: float  # s
    ramp_end: float  # s


def _require_unit(r: Any, kind: str, path: str) -> None:
    if not r.units.declares(kind):
        raise r.error(f"units.{kind}", f"missing field: {path} needs an {kind} unit" if kind == "acceleration"
                      else f"missing field: {path} needs a {kind} unit")


def read_loads(r: Any, table: Any, check_point: Callable[[str, str], None], kind: str) -> Dict[str, RLoad]:
    """The ``[loads]`` section, validated (r: the schema's field reader, in the file's units;
    kind: the model kind, since the static model takes world-axes loads only)."""
    t = r.table(table, "loads", required=False)
    out: Dict[str, RLoad] = {}
    for name, lt in t.items():
        path = f"loads.{name}"
        lt = r.table(lt, path)
        r.keys(lt, path, _LOAD.names(), _LOAD.required())
        v = read_fields(r, lt, path, _LOAD, skip=("moment",))
        v["moment"] = 0.0  # its unit is declared only by files that give one
        if "moment" in lt:
            _require_unit(r, "torque", f"{path}.moment")
            v["moment"] = read_field(r, lt, path, _LOAD.field("moment"))
        check_point(v["point"], f"{path}.point")
        profile, t0, t1 = v["dynamic_profile"], v["ramp_start"], v["ramp_end"]
        if profile != "constant" and not t1 > t0:
            raise r.error(f"{path}.ramp_end", f"must be after ramp_start for a '{profile}' profile")
        if v["axes"] == "body" and kind == "static":
            raise r.error(f"{path}.axes", "a load in body axes turns with its body and has no potential: the "
                                          "static model takes world axes only (use axes = \"world\")")
        if v["point"].split("/")[0] == "ground":
            raise r.error(f"{path}.point", "a load on ground does nothing")
        out[name] = RLoad(name, v["point"], tuple(v["force"]), v["moment"], v["axes"], profile, t0, t1)
    return out


def read_gravity(r: Any, table: Any) -> Optional[Tuple[float, float]]:
    """The ``[gravity]`` section: its vector in m/s^2, or None without one."""
    if table is None:
        return None
    t = r.table(table, "gravity")
    r.keys(t, "gravity", _GRAVITY.names(), _GRAVITY.required())
    _require_unit(r, "acceleration", "gravity.vector")
    return tuple(read_fields(r, t, "gravity", _GRAVITY)["vector"])


def add_loads(spec: Any, loads: Dict[str, RLoad], gravity: Optional[Tuple[float, float]], dynamic: bool) -> None:
    """Add the loads and gravity to a kernel ModelSpec (static model: the final value, constant)."""
    for ld in loads.values():
        if dynamic and ld.dynamic_profile != "constant":
            spec.add_load(ld.name, ld.point, list(ld.force), moment=ld.moment, axes=ld.axes,
                          profile=ld.dynamic_profile, factor=1.0, start_factor=0.0, start_time=ld.ramp_start,
                          end_time=ld.ramp_end)
        else:
            spec.add_load(ld.name, ld.point, list(ld.force), moment=ld.moment, axes=ld.axes)
    if gravity is not None:
        spec.set_gravity(list(gravity))
