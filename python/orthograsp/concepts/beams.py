"""Compliant members in concept files: ``[beams.<name>]`` -> a pseudo-rigid-body chain of
rigid links, revolute joints and linear torsional springs (docs/compliant_members.md).

```toml
[beams.leaf]
base = "ground/clamp"        # body/point the beam is clamped at
angle = 0                    # the unloaded beam's direction in the base body's axes
# end = "finger/pin"         # optional: the end pinned to a body point (a closed loop)
length = 40                  # length unit
E = 200000                   # pressure unit (here MPa)
width = 8                    # length unit: I = width thickness^3 / 12 ...
thickness = 0.3              #   ... or I = ... (length unit^4)
segments = 3                 # 1: Howell's 1R model; N > 1: the Gauss-Legendre chain
density = 7.85e-3            # density unit (or mass; default 7850 kg/m^3)
damping = 0.001              # each joint's, torsional damping unit (dynamic model)
```

What it generates (the names a concept may use elsewhere):

* bodies ``leaf_1`` .. ``leaf_N``, each with points ``root`` (its proximal joint, the
  body's origin) and ``tip`` (its distal end), x along the unloaded link; the beam's free
  end is ``leaf_N/tip``. Shapes, loads, joints and cables may use them.
* a point ``leaf_root`` on the base body, where the first joint is;
* joints ``leaf_1`` .. ``leaf_N`` (joint i carries link i), reported as the deflection:
  0 for the unloaded beam; with ``end``, joint ``leaf_end`` (a pin, no spring);
* springs ``leaf_1`` .. ``leaf_N`` on those joints, rest 0.

The models (:func:`prbm_chain`): N = 1 is Howell's 1R pseudo-rigid-body model of a
cantilever with an end force: the pivot at (1 - gamma) L from the clamp, one link of
gamma L, K = gamma K_Theta E I / L with gamma = 0.85, K_Theta = 2.65. N > 1 is the
Gauss-Legendre chain: a joint at each of the N Gauss-Legendre points s_i of [0, L], of
stiffness E I / w_i (w_i the point's weight, summing to L), so that the chain's bending
energy sum K_i theta_i^2 / 2 is the N-point quadrature of the beam's integral of
E I kappa^2 / 2 (theta_i = kappa(s_i) w_i). The clamp to the first joint is part of the
base body; the links run from joint to joint, the last one to the tip.

The start: a cantilever's joints are prescribed at 0 (unloaded) in ``[start].joints``,
each unless the file gives it a value there or in ``[start].guess``. With ``end`` the loop
leaves N - 2 degrees of freedom beside those of the body the end is pinned to: joints 1 to
N - 2 are prescribed so, the last two and the pin close the loop, and the file prescribes
the rest as for any loop.
"""
from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

from .field_reading import read_fields
from .fields import section
from .resolved import RBody, RJoint, RSpring, RStart
from .tangents import TANGENT_FUNCTIONS

__all__ = ["HOWELL_GAMMA", "HOWELL_K_THETA", "DEFAULT_DENSITY", "PrbmChain", "prbm_chain", "RBeam", "Beams",
           "read_beams"]

_BEAM = section("beams.<name>")

# Howell's 1R pseudo-rigid-body model of a cantilever with an end force (Howell, Compliant
# Mechanisms, Wiley 2001, sec. 5.3): the characteristic radius factor and stiffness
# coefficient, the averages over the load directions.
HOWELL_GAMMA = 0.85
HOWELL_K_THETA = 2.65
DEFAULT_DENSITY = 7850.0  # kg/m^3, spring steel: a beam's density without `mass` or `density`
_DRAWN_THICKNESS = 0.02  # of the length: the outline of a beam given by I alone


@dataclass(frozen=True)
class PrbmChain:
    """A beam's pseudo-rigid-body chain in SI: where the first joint is (from the clamp),
    each link's length and each joint's stiffness."""

    root: float  # m, clamp to the first joint (part of the base body)
    lengths: Tuple[float, ...]  # m, link i from joint i to joint i + 1 (the last to the tip)
    stiffnesses: Tuple[float, ...]  # N m/rad, joint i's


def prbm_chain(length: float, EI: float, segments: int) -> PrbmChain:
    """The chain of a beam of `length` (m) and bending stiffness `EI` (N m^2) in `segments`:
    Howell's 1R model for one, the Gauss-Legendre chain for more."""
    if segments == 1:
        return PrbmChain((1.0 - HOWELL_GAMMA) * length, (HOWELL_GAMMA * length,),
                         (HOWELL_GAMMA * HOWELL_K_THETA * EI / length,))
    import numpy as np

    nodes, weights = np.polynomial.legendre.leggauss(segments)  # on [-1, 1]
    s = [0.5 * (1.0 + float(x)) * length for x in nodes]
    lengths = tuple(b - a for a, b in zip(s, s[1:])) + (length - s[-1],)
    return PrbmChain(s[0], lengths, tuple(EI / (0.5 * float(w) * length) for w in weights))


@dataclass
class RBeam:
    """One beam, resolved: its data in SI and the names it generated."""

    name: str
    base: str  # "body/point"
    end: str  # "body/point" or "" (a free end)
    angle: float  # rad, in the base body's axes
    length: float
    EI: float  # N m^2
    mass: float  # kg, of the links (the clamp's part moves with the base body)
    chain: PrbmChain
    bodies: List[str] = field(default_factory=list)
    joints: List[str] = field(default_factory=list)  # the spring joints, then the pin (with `end`)

    @property
    def tip(self) -> str:
        return f"{self.bodies[-1]}/tip"


@dataclass
class Beams:
    """Every beam of a concept and what it adds to the bodies, joints, springs and start."""

    beams: Dict[str, RBeam]
    bodies: Dict[str, RBody]  # the concept's bodies (a base body with its new point copied) and the links
    joints: Dict[str, RJoint]  # generated
    springs: Dict[str, RSpring]  # generated
    start_joints: Dict[str, float]  # joint -> 0 (unloaded): prescribed unless the file gives it a value

    def merged(self, r: Any, what: str, given: Dict[str, Any], generated: Dict[str, Any]) -> Dict[str, Any]:
        """`given` ([joints] or [springs] of the file) with the generated ones after them;
        a name in both is an error naming the beam."""
        for name in generated:
            if name in given:
                owner = next(b for b in self.beams.values() if name in b.joints)
                raise r.error(f"beams.{owner.name}", f"generates {what[:-1]} '{name}', which [{what}] already has")
        return {**given, **generated}

    def start(self, start: RStart) -> RStart:
        """`start` with the beams' unloaded joints prescribed (see the module's docstring)."""
        joints = {j: v for j, v in self.start_joints.items() if j not in start.guess}
        joints.update(start.joints)
        return RStart(joints, dict(start.guess), start.object)


def read_beams(r: Any, table: Any, bodies: Dict[str, RBody]) -> Beams:
    """The ``[beams]`` section, validated and expanded (r: the schema's field reader)."""
    t = r.table(table, "beams")
    out = Beams({}, dict(bodies), {}, {}, {})
    for name, bt in t.items():
        path = f"beams.{name}"
        bt = r.table(bt, path)
        if not name.isidentifier():
            raise r.error(path, "beam names must be identifiers")
        v = read_fields(r, bt, path, _BEAM, skip=("I", "density"))
        if v["colour"] and not re.fullmatch(r"#[0-9a-fA-F]{6}", v["colour"]):
            raise r.error(f"{path}.colour", f"expected '#rrggbb', got {v['colour']!r}")
        base_body, base_point = _point(r, out.bodies, v["base"], f"{path}.base")
        if v["end"] is not None:
            _point(r, out.bodies, v["end"], f"{path}.end")
        EI, area = _bending_stiffness(r, bt, path, v)
        L, n = v["length"], v["segments"]
        chain = prbm_chain(L, EI, n)
        if v["mass"] is not None:
            if "density" in bt:
                raise r.error(f"{path}.density", "give mass or density, not both")
            mass_per_length = v["mass"] / L
        else:
            density = _density(r, bt, path)
            if area is None:
                raise r.error(f"{path}.mass", "missing field (a beam given by I has no section area: give its "
                                              "mass, or width and thickness)")
            mass_per_length = r.finite(f"{path}.density", lambda: density * area)
        beam = RBeam(name, v["base"], v["end"] or "", v["angle"], L, EI,
                     mass_per_length * sum(chain.lengths), chain)
        _expand(r, out, beam, base_body, base_point, v, mass_per_length)
        out.beams[name] = beam
    return out


def _point(r: Any, bodies: Dict[str, RBody], ref: str, path: str) -> Tuple[str, str]:
    body, _, point = ref.partition("/")
    if body not in bodies or point not in bodies[body].points:
        known = sorted(f"{b.name}/{p}" for b in bodies.values() for p in b.points)
        raise r.error(path, f"unknown point '{ref}' (write 'body/point'; known: {', '.join(known)})")
    return body, point


def _bending_stiffness(r: Any, bt: Dict[str, Any], path: str, v: Dict[str, Any]) -> Tuple[float, Optional[float]]:
    """E I in N m^2, and the section's area in m^2 (None for a beam given by I)."""
    width, thickness, E = v["width"], v["thickness"], v["E"]
    if "I" in bt:
        if width is not None or thickness is not None:
            raise r.error(f"{path}.I", "give I, or width and thickness, not both")
        I_file = r.number(bt, "I", path, "1", positive=True)
        I = r.finite(f"{path}.I", lambda: I_file * r.units.factor("length") ** 4)  # length^4
        return r.finite(f"{path}.I", lambda: E * I), None
    if width is None and thickness is None:
        raise r.error(f"{path}.I", "missing field (give I, or width and thickness)")
    for key, value in (("width", width), ("thickness", thickness)):
        if value is None:
            raise r.error(f"{path}.{key}", "missing field (a rectangular section needs width and thickness)")
    return r.finite(f"{path}.E", lambda: E * width * thickness ** 3 / 12.0), width * thickness


def _density(r: Any, bt: Dict[str, Any], path: str) -> float:
    if "density" not in bt:
        return DEFAULT_DENSITY
    if not r.units.declares("density"):
        raise r.error("units.density", f"missing field: {path}.density needs a density unit")
    return r.number(bt, "density", path, "density", positive=True)


def _expand(r: Any, out: Beams, beam: RBeam, base_body: str, base_point: str, v: Dict[str, Any],
            mass_per_length: float) -> None:
    """The beam's links, joints and springs added to `out` (the base body copied with its new point)."""
    name, chain = beam.name, beam.chain
    links = [f"{name}_{i + 1}" for i in range(len(chain.lengths))]
    pin = [f"{name}_end"] if beam.end else []
    for body in links:
        if body in out.bodies:
            raise r.error(f"beams.{name}", f"generates body '{body}', which the concept already has")
    base = out.bodies[base_body]
    root = f"{name}_root"
    if root in base.points:
        raise r.error(f"beams.{name}", f"generates point '{base_body}/{root}', which the concept already has")
    bx, by = base.points[base_point]
    # the expressions' cos and sin: the angle's derivatives carried for the sensitivities (concepts/tangents.py)
    c, s = TANGENT_FUNCTIONS["cos"](beam.angle), TANGENT_FUNCTIONS["sin"](beam.angle)
    out.bodies[base_body] = dataclasses.replace(base, points={**base.points,
                                                              root: (bx + chain.root * c, by + chain.root * s)})
    half = 0.5 * (v["thickness"] if v["thickness"] is not None else _DRAWN_THICKNESS * beam.length)
    previous = f"{base_body}/{root}"
    for i, (body, l, k) in enumerate(zip(links, chain.lengths, chain.stiffnesses)):
        m = mass_per_length * l
        r.bounded(f"beams.{name}.E", k, "torsional_stiffness")  # the joints' stiffness, from E I / L
        r.bounded(f"beams.{name}.mass", m, "mass")
        if not (m > 0 and m * l * l > 0):  # a link the kernel cannot move
            raise r.error(f"beams.{name}.length", f"link '{body}' of {l:.3g} m and {m:.3g} kg has no inertia "
                                                  "in double precision")
        out.bodies[body] = RBody(body, role=v["role"] or "", colour=v["colour"] or "", mass=m,
                                 inertia=m * l * l / 12.0, com=(0.5 * l, 0.0),
                                 points={"root": (0.0, 0.0), "tip": (l, 0.0)},
                                 outline=[(0.0, -half), (l, -half), (l, half), (0.0, half)])
        # reported = kernel coordinate - zero: 0 for the unloaded beam
        out.joints[body] = RJoint(body, "revolute", previous, f"{body}/root", zero=beam.angle if i == 0 else 0.0)
        out.springs[body] = RSpring(body, body, k, 0.0, v["damping"])
        out.start_joints[body] = 0.0
        previous = f"{body}/tip"
    if beam.end:
        out.joints[pin[0]] = RJoint(pin[0], "revolute", previous, beam.end)
        for body in links[-2:]:  # left free to close the loop
            del out.start_joints[body]
    if beam.end and base_body == beam.end.split("/")[0] and len(links) < 2:
        raise r.error(f"beams.{name}.end", "a one-link beam pinned to its own base body cannot move "
                                           "(give segments >= 2, or an end on another body)")
    beam.bodies, beam.joints = links, links + pin
