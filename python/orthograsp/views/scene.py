"""One state of a concept as drawing primitives in mm: the bodies, joints, contact segments,
the object, the contact forces on the object and the forces on the skin at the fixations.

The primitives are what every renderer draws: the matplotlib configuration pictures
(views/sheets.py) and the SVG of the live design page (views/svg.py). They know nothing of a
renderer; colours come from each body's `colour` or role (views/figures.py, body_colour),
else hand = bodies that carry a contact segment, orthosis = the rest."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Mapping, Optional, Tuple, Union

import numpy as np

from .. import _core
from ..concepts.planar import rotation
from ..engine import STATIC_TIME
from .colours import ROLE_COLOURS, body_colour

__all__ = ["BodyShape", "JointMark", "SegmentShape", "ObjectCircle", "ObjectEllipse", "ObjectPolygon",
           "PadCircle", "rounded_polygon_outline", "ForceArrow",
           "Scene", "state_scene",
           "body_frame", "body_role", "outline_world", "configuration_extent", "scene_extent"]


@dataclass(frozen=True)
class BodyShape:
    name: str
    role: str  # hand, orthosis, object, ground (declared, else inferred: body_role)
    colour: str
    points: np.ndarray  # (n, 2) mm, world; a polygon when n >= 3, else a line


@dataclass(frozen=True)
class JointMark:
    name: str
    point: np.ndarray  # mm


@dataclass(frozen=True)
class SegmentShape:
    name: str
    body: str
    a: np.ndarray  # mm
    b: np.ndarray  # mm


@dataclass(frozen=True)
class ObjectCircle:
    name: str
    body: str
    centre: np.ndarray  # mm
    radius: float  # mm


@dataclass(frozen=True)
class ObjectEllipse:
    name: str
    body: str
    centre: np.ndarray  # mm
    semi_axes: Tuple[float, float]  # mm, (a, b)
    angle: float  # rad, world: the a axis

    def outline(self, n: int = 96) -> np.ndarray:
        """(n, 2) mm, world: points around the boundary."""
        t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
        local = np.stack([self.semi_axes[0] * np.cos(t), self.semi_axes[1] * np.sin(t)], axis=1)
        return self.centre + local @ rotation(self.angle).T


def rounded_polygon_outline(vertices: np.ndarray, corner_radius: float, per_corner: int = 12) -> np.ndarray:
    """(m, 2): the boundary of the convex polygon `vertices` (counter-clockwise) grown by a
    disc of `corner_radius`: at each vertex an arc between its edges' outward normals."""
    v = np.asarray(vertices, dtype=float)
    if corner_radius <= 0.0:
        return v
    out = []
    for i in range(len(v)):
        e_in, e_out = v[i] - v[i - 1], v[(i + 1) % len(v)] - v[i]
        a0 = np.arctan2(-e_in[0], e_in[1])  # the outward normal of a counter-clockwise edge
        a1 = np.arctan2(-e_out[0], e_out[1])
        a1 = a1 + 2.0 * np.pi if a1 < a0 else a1
        t = np.linspace(a0, a1, per_corner)
        out.append(v[i] + corner_radius * np.stack([np.cos(t), np.sin(t)], axis=1))
    return np.concatenate(out)


@dataclass(frozen=True)
class ObjectPolygon:
    """A rounded convex polygon (an object's shape)."""
    name: str
    body: str
    vertices: np.ndarray  # (m, 2) mm, world, counter-clockwise
    corner_radius: float  # mm

    @property
    def centre(self) -> np.ndarray:
        return self.vertices.mean(axis=0)

    def outline(self) -> np.ndarray:
        """(k, 2) mm, world: points around the rounded boundary."""
        return rounded_polygon_outline(self.vertices, self.corner_radius)


@dataclass(frozen=True)
class PadCircle:
    """A circle on the hand or the orthosis that an object's shape meets (a contact's pad)."""
    name: str
    body: str
    centre: np.ndarray  # mm
    radius: float  # mm


@dataclass(frozen=True)
class ForceArrow:
    name: str  # the contact's or the fixation's name
    point: np.ndarray  # mm, where the force acts
    force: np.ndarray  # N, world: on the object (contacts) or on the skin (fixations)
    normal_N: float
    shear_N: float = 0.0  # fixations only


@dataclass
class Scene:
    bodies: List[BodyShape] = field(default_factory=list)
    joints: List[JointMark] = field(default_factory=list)
    shapes: List[Union[SegmentShape, ObjectCircle, ObjectEllipse, ObjectPolygon, PadCircle]] = field(default_factory=list)  # concept order
    contact_arrows: List[ForceArrow] = field(default_factory=list)
    interface_arrows: List[ForceArrow] = field(default_factory=list)


def body_frame(rc, model, q, body):
    """The origin (m) and angle of a body's frame at q (ground: the world's)."""
    if body == "ground":
        return np.zeros(2), 0.0
    i = model.coordinate_index(body)
    a = float(q[i + 2])
    return np.asarray(q[i:i + 2]) - rotation(a) @ np.asarray(rc.bodies[body].com), a


def body_role(rc, name: str) -> str:
    declared = rc.bodies[name].role
    if declared:
        return declared
    if name == "ground":
        return "ground"
    if name == rc.roles.object:
        return "object"
    pads = {c.segment for c in rc.contacts.values()}  # what the object's shapes meet: the hand's surfaces
    hand = {sh.body for sh in rc.shapes.values() if sh.type == "segment" or sh.name in pads}
    return "hand" if name in hand else "orthosis"


def outline_world(rc, model, q, name) -> np.ndarray:
    o, a = body_frame(rc, model, q, name)
    return np.array([o + rotation(a) @ np.asarray(p) for p in rc.bodies[name].outline]).reshape(-1, 2) * 1e3


def configuration_extent(built, q, margin_mm: float = 8.0, interfaces: Optional[Mapping[str, Mapping]] = None,
                         force_scale_mm_per_N: float = 0.5) -> tuple:
    """(xmin, xmax, ymin, ymax) in mm of every outline, shape, object and joint at q, and
    of the interface arrows' tips when given."""
    rc, model = built.rc, built.model
    q = np.asarray(q, dtype=float)
    pts = [np.asarray(_core.point_position(model, q, j.a)) * 1e3 for j in rc.joints.values()]
    for it in (interfaces or {}).values():
        pts.append(np.asarray(it["point_mm"], dtype=float) + force_scale_mm_per_N * np.asarray(it["force_N"]))
    for name, b in rc.bodies.items():
        if b.outline:
            pts += list(outline_world(rc, model, q, name))
    for sh in rc.shapes.values():
        o, a = body_frame(rc, model, q, sh.body)
        if sh.type == "polygon":
            pts += list((o + np.asarray(sh.vertices) @ rotation(a).T) * 1e3 + [[sh.radius * 1e3, sh.radius * 1e3]])
            pts += list((o + np.asarray(sh.vertices) @ rotation(a).T) * 1e3 - [[sh.radius * 1e3, sh.radius * 1e3]])
        elif sh.type in ("circle", "ellipse"):
            c = (o + rotation(a) @ np.asarray(sh.a)) * 1e3
            r = sh.extent * 1e3
            pts += [c + [r, r], c - [r, r]]
        else:
            pts += [(o + rotation(a) @ np.asarray(sh.a)) * 1e3, (o + rotation(a) @ np.asarray(sh.b)) * 1e3]
    p = np.array(pts)
    return (p[:, 0].min() - margin_mm, p[:, 0].max() + margin_mm, p[:, 1].min() - margin_mm,
            p[:, 1].max() + margin_mm)


def state_scene(built, q, t: float = STATIC_TIME, v=None, onset=None,
                interfaces: Optional[Mapping[str, Mapping]] = None) -> Scene:
    """The primitives of the state q at time t (v, onset: the contact forces of a moving
    state); `interfaces` as in the result JSON: name -> {force_N, point_mm, normal_N, shear_N}."""
    rc, model = built.rc, built.model
    q = np.asarray(q, dtype=float)
    obj = rc.roles.object
    pads = {c.segment for c in rc.contacts.values() if rc.shapes[c.segment].type == "circle"}
    scene = Scene()
    for name, body in rc.bodies.items():
        if not body.outline or name == obj:
            continue
        kind = body_role(rc, name)
        declared = body.colour or body.role
        col = body_colour(body) if declared else ROLE_COLOURS.get(kind, ROLE_COLOURS[""])
        scene.bodies.append(BodyShape(name, kind, col, outline_world(rc, model, q, name)))
    for j in rc.joints.values():
        scene.joints.append(JointMark(j.name, np.asarray(_core.point_position(model, q, j.a)) * 1e3))
    for sname, sh in rc.shapes.items():
        o, a = body_frame(rc, model, q, sh.body)
        if sh.type == "segment":
            scene.shapes.append(SegmentShape(sname, sh.body, (o + rotation(a) @ np.asarray(sh.a)) * 1e3,
                                             (o + rotation(a) @ np.asarray(sh.b)) * 1e3))
        elif sh.type == "ellipse":
            scene.shapes.append(ObjectEllipse(sname, sh.body, (o + rotation(a) @ np.asarray(sh.a)) * 1e3,
                                              (sh.semi_axes[0] * 1e3, sh.semi_axes[1] * 1e3), a + sh.angle))
        elif sh.type == "polygon":
            scene.shapes.append(ObjectPolygon(sname, sh.body, (o + np.asarray(sh.vertices) @ rotation(a).T) * 1e3,
                                              sh.radius * 1e3))
        elif sh.body == obj:
            scene.shapes.append(ObjectCircle(sname, sh.body, (o + rotation(a) @ np.asarray(sh.a)) * 1e3,
                                             sh.radius * 1e3))
        elif sname in pads:
            scene.shapes.append(PadCircle(sname, sh.body, (o + rotation(a) @ np.asarray(sh.a)) * 1e3,
                                          sh.radius * 1e3))
    if v is None:
        reports = _core.contact_reports(model, t, q)
    else:
        reports = _core.contact_reports(model, t, q, np.asarray(v), onset) if onset is not None else \
            _core.contact_reports(model, t, q, np.asarray(v))
    names = list(model.contact_names)
    for k, r in enumerate(reports):
        if r.normal_force <= 0:
            continue
        f = r.normal_force * np.asarray(r.normal) + r.tangential_force * np.asarray(r.tangent)
        scene.contact_arrows.append(ForceArrow(names[k] if k < len(names) else str(k), np.asarray(r.point) * 1e3, f,
                                               float(r.normal_force)))
    for name, it in (interfaces or {}).items():
        scene.interface_arrows.append(ForceArrow(name, np.asarray(it["point_mm"], dtype=float),
                                                 np.asarray(it["force_N"], dtype=float), float(it["normal_N"]),
                                                 float(it["shear_N"])))
    return scene


def scene_extent(scene: Scene, force_scale_mm_per_N: float, margin_mm: float = 8.0) -> Tuple[float, float, float, float]:
    """(xmin, xmax, ymin, ymax) mm of every primitive of the scene, the arrows' tips included."""
    pts = [j.point for j in scene.joints]
    for b in scene.bodies:
        pts += list(b.points)
    for sh in scene.shapes:
        if isinstance(sh, SegmentShape):
            pts += [sh.a, sh.b]
        elif isinstance(sh, ObjectEllipse):
            pts += [sh.centre + max(sh.semi_axes), sh.centre - max(sh.semi_axes)]
        elif isinstance(sh, ObjectPolygon):
            pts += list(sh.outline())
        else:
            pts += [sh.centre + sh.radius, sh.centre - sh.radius]
    for a in scene.contact_arrows + scene.interface_arrows:
        pts += [a.point, a.point + force_scale_mm_per_N * a.force]
    p = np.array(pts).reshape(-1, 2)
    return (float(p[:, 0].min() - margin_mm), float(p[:, 0].max() + margin_mm), float(p[:, 1].min() - margin_mm),
            float(p[:, 1].max() + margin_mm))
