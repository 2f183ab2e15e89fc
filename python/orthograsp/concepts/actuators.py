"""The actuator kinds beyond a pressure, as kernel elements (docs/actuators.md).

```toml
[units]
torque = "N*mm"                    # only with a torque actuator

[actuators.motor]                  # a force between two points: an ideal linear motor
type = "force"                     #   or a preloaded spring
a = "ground/base"
b = "rod/end"
force = 20.0                       # force unit; > 0 pushes a and b apart
dynamic_profile = "smooth"         # as for a pressure: from 0 at ramp_start to the force at ramp_end

[actuators.servo]                  # a torque on a revolute joint, equal and opposite on its bodies
type = "torque"
joint = "mcp"
torque = 150.0                     # torque unit, in the joint's reported positive sense (sign, zero)

[actuators.stroke]                 # a prescribed joint coordinate
type = "motion"
joint = "cylinder"                 # revolute or prismatic
position = 88.0                    # the joint's reported coordinate (length or angle unit)
ramp_start = 0.0                   # dynamic model: from its start value (its [start].joints value,
ramp_end = 0.1                     #   else position) along a C1 smoothstep, then held
```

The static model holds a motion actuator's joint at `position` (an equality constraint);
the dynamic one moves it by a rheonomic constraint. Either way the actuator is a kernel
drive (one more row of Phi), and its effort is that row's multiplier (engine/metrics.py).
"""
from __future__ import annotations

from typing import Any, List, Set

from .. import _core

__all__ = ["MOTION_PROFILE", "add_actuator", "driven_joints", "independent_start_joints", "start_time", "kernel_torque"]


# The dynamic model's path of a motion from its start value to its position: the kernel's C1
# smoothstep (TimeProfile::SmoothRamp), the profile name "smooth" of fields.PROFILES.
MOTION_PROFILE = "smooth"


def driven_joints(rc: Any) -> Set[str]:
    """The joints a motion actuator prescribes."""
    return {a.joint for a in rc.actuators.values() if a.kind == "motion"}


def independent_start_joints(rc: Any) -> List[str]:
    """The [start].joints a drive does not prescribe: with the object's x, y, phi, the
    independent coordinates of the model (and of the equilibrium check)."""
    driven = driven_joints(rc)
    return [name for name in rc.start.joints if name not in driven]


def start_time(rc: Any) -> float:
    """The time of the model kind's start state, where the drives hold their start values
    (static: the static time, every drive at its final value)."""
    return _core.STATIC_TIME if rc.kind == "static" else _core.DynamicOptions().start_time


def kernel_torque(joint: Any, reported: float) -> float:
    """A torque in the joint's reported positive sense as one on its kernel coordinate
    (reported = sign * coordinate - zero: the same work T_r d(reported) = T_k d(coordinate))."""
    return joint.sign * reported


def add_actuator(spec: Any, rc: Any, a: Any, dynamic: bool) -> None:
    """Add a force, torque or motion actuator to a kernel ModelSpec (static model: the final
    value, constant)."""
    ramp = dynamic and a.dynamic_profile != "constant"
    profile = dict(profile=a.dynamic_profile, start_value=0.0, start_time=a.ramp_start, end_time=a.ramp_end)
    if a.kind == "force":
        spec.add_point_force(a.name, a.a, a.b, a.push, **(profile if ramp else {}))
    elif a.kind == "torque":
        spec.add_joint_torque(a.name, a.joint, kernel_torque(rc.joints[a.joint], a.torque), **(profile if ramp else {}))
    elif a.kind == "motion":
        j = rc.joints[a.joint]
        end = j.to_kernel(a.position)
        if dynamic and a.joint in rc.start.joints:
            spec.add_drive(a.name, a.joint, end, profile=MOTION_PROFILE,
                           start_value=j.to_kernel(rc.start.joints[a.joint]), start_time=a.ramp_start,
                           end_time=a.ramp_end)
        else:
            spec.add_drive(a.name, a.joint, end)
    else:  # pragma: no cover - the reader admits fields.ACTUATOR_KINDS only
        raise ValueError(f"actuator '{a.name}': no kernel element for type '{a.kind}'")
