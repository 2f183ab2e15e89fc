"""Rounded convex polygons as objects, in both models.

The point model and every derivative against finite differences: tests/cpp/test_polygon_contact.cpp.
Here, with the tolerances stated at each test:
- a rounded square held only at its bottom corner in a V of two plates equals circles of the
  corner radius at its vertices (F_hold 1e-9 relative, coordinates 1e-12 m), and each plate
  pushes with F / (2 cos 30 deg) (1e-6 relative);
- a square resting flat on a plate that ends under it, loaded at the overlap's centre: the
  reported force acts there (1e-9 m), the block does not turn (1e-9 rad), each of its two
  points indents by (F / 2K)^(1/n) (1e-9 m);
- a square between two plates pushed together turns flat between them, whatever its start
  tilt: gap 2(h + r) - 2 delta, delta = (F / 2K)^(1/n) (1e-9 m); the settled dynamic run
  agrees with the static equilibrium (1e-6 m and rad);
- the concept format: the fields read in SI, bad vertices and corner radii named by field."""
from __future__ import annotations

import math
from importlib import resources

import numpy as np
import pytest

import orthograsp as og
from orthograsp.concepts import ConceptError, build, load_concept

EXEMPLARY = resources.files("orthograsp.concepts").joinpath("exemplary.toml").read_text()
CIRCLE = '[shapes.object]\ntype = "circle"\nbody = "object"\ncentre = [0, 0]\nradius = "r_obj_mm"\n'

HALF, CORNER = 0.012, 0.004  # the square's half side and corner radius, m
FORCE, K, N = 10.0, 1e7, 1.5  # N, N/m^n
SQUARE = [[-HALF, -HALF], [HALF, -HALF], [HALF, HALF], [-HALF, HALF]]


def rotated(points, angle):
    c, s = math.cos(angle), math.sin(angle)
    return [[c * x - s * y, s * x + c * y] for x, y in points]


def v_spec(as_circles: bool) -> og.ModelSpec:
    """A rounded square standing on a corner (a diamond) in a V of two plates at 30 deg to the
    horizontal, pressed down by FORCE at its centre; `as_circles`: its polygon replaced by
    circles of the corner radius at its vertices, each against both plates."""
    s = og.ModelSpec("v")
    s.add_body("block", 0.02, 1e-6)
    s.add_point("block", "centre", [0.0, 0.0])
    s.add_constant_force("press", "block/centre", [0.0, -FORCE])
    diamond = rotated(SQUARE, math.pi / 4)
    t = math.radians(30.0)
    s.add_segment("left", "ground", [-0.1 * math.cos(t), 0.1 * math.sin(t)], [0.0, 0.0])
    s.add_segment("right", "ground", [0.0, 0.0], [0.1 * math.cos(t), 0.1 * math.sin(t)])
    shapes = []
    if as_circles:
        for i, v in enumerate(diamond):
            s.add_circle(f"corner{i}", "block", v, CORNER)
            shapes.append(f"corner{i}")
    else:
        s.add_polygon("block_shape", "block", diamond, CORNER)
        shapes.append("block_shape")
    names = []
    for sh in shapes:
        for plate in ("left", "right"):
            s.add_contact(f"{sh}_{plate}", sh, plate, stiffness=K, exponent=N)
            names.append(f"{sh}_{plate}")
    s.set_grasp_rule("block", {"plates": names})
    return s


def test_a_corner_alone_holds_as_the_circle_at_its_vertex():
    results = []
    for as_circles in (False, True):
        model = og.Model(v_spec(as_circles))
        o = og.StaticOptions()
        o.fixed_coordinates = [model.coordinate_index("block") + 2]  # standing on a corner: unstable in turn
        r = og.StaticSolver(model, o).solve(np.array([0.0, HALF * math.sqrt(2) + 0.003, 0.0]))
        assert r.success, r.reason
        g = og.evaluate_grasp(model, og.STATIC_TIME, r.q)
        results.append((np.asarray(r.q), g.hold_force, r.contacts))
    (q_poly, f_poly, contacts), (q_circ, f_circ, _) = results
    assert abs(f_poly - f_circ) <= 1e-9 * f_circ, (f_poly, f_circ)
    assert np.max(np.abs(q_poly - q_circ)) <= 1e-12
    plate_force = FORCE / (2 * math.cos(math.radians(30.0)))
    for c in contacts:
        assert abs(c.normal_force - plate_force) <= 1e-6 * plate_force


def plate_spec(plate_end: float, load_x: float) -> og.ModelSpec:
    """The rounded square on the ground's plate y = 0 from x = -0.1 to `plate_end`, pressed
    down by FORCE at x = load_x (its body frame); its x held, its spin free."""
    s = og.ModelSpec("plate")
    s.add_body("block", 0.02, 1e-6)
    s.add_point("block", "load", [load_x, 0.0])
    s.add_constant_force("press", "block/load", [0.0, -FORCE])
    s.add_polygon("block_shape", "block", SQUARE, CORNER)
    s.add_segment("plate", "ground", [-0.1, 0.0], [plate_end, 0.0])
    s.add_contact("plate", "block_shape", "plate", stiffness=K, exponent=N)
    return s


@pytest.mark.parametrize("plate_end", [0.1, 0.005])
def test_a_flat_face_acts_at_the_overlaps_centre_and_does_not_turn(plate_end):
    centre = 0.5 * (-HALF + min(plate_end, HALF))  # the overlap of the face [-h, h] and the plate
    model = og.Model(plate_spec(plate_end, centre))
    o = og.StaticOptions()
    o.fixed_coordinates = [model.coordinate_index("block")]
    delta = (FORCE / (2 * K)) ** (1 / N)
    r = og.StaticSolver(model, o).solve(np.array([0.0, HALF + CORNER - 0.5 * delta, 0.02]))
    assert r.success, r.reason
    ib = model.coordinate_index("block")
    assert abs(r.q[ib + 2]) <= 1e-9, r.q[ib + 2]
    assert abs(r.q[ib + 1] - (HALF + CORNER - delta)) <= 1e-9
    (c,) = r.contacts
    assert abs(c.point[0] - centre) <= 1e-9 and abs(c.normal_force - FORCE) <= 1e-9 * FORCE
    assert abs(c.indentation - delta) <= 1e-9


def plates_spec(law: str = "hertz", friction: float = 0.0) -> og.ModelSpec:
    """The rounded square between the ground's plate (y = 0) and an upper plate on a vertical
    prismatic joint pressed down by FORCE."""
    s = og.ModelSpec("plates")
    s.add_body("plate", 0.05, 2e-5)
    s.add_body("block", 0.02, 0.02 * (2 * HALF) ** 2 / 6)
    s.add_point("ground", "P", [0.0, 0.0])
    s.add_point("plate", "P", [0.0, 0.0])
    s.add_prismatic("lift", "ground/P", "plate/P", axis=[0.0, 1.0])
    s.add_constant_force("press", "plate/P", [0.0, -FORCE])
    s.add_polygon("block_shape", "block", SQUARE, CORNER)
    s.add_segment("floor", "ground", [-0.1, 0.0], [0.1, 0.0])
    s.add_segment("ceiling", "plate", [0.1, 0.0], [-0.1, 0.0])
    for seg in ("floor", "ceiling"):
        s.add_contact(seg, "block_shape", seg, law=law, stiffness=K, exponent=N, restitution=0.3, friction=friction)
    return s


def plates_start(model, tilt: float) -> np.ndarray:
    """The square tilted by `tilt`, touching both plates with its corners."""
    reach = HALF * math.sqrt(2) * math.cos(math.pi / 4 - abs(tilt)) + CORNER  # its half height when tilted
    q = np.zeros(model.num_coordinates)
    ip, ib = model.coordinate_index("plate"), model.coordinate_index("block")
    q[ip + 1] = 2 * reach - 2e-5
    q[ib:ib + 3] = [0.0, reach - 1e-5, tilt]
    return q


def plates_static(model, q0):
    o = og.StaticOptions()
    o.fixed_coordinates = [model.coordinate_index("block")]  # its x: no force along the plates
    r = og.StaticSolver(model, o).solve(q0)
    assert r.success, r.reason
    return r


@pytest.mark.parametrize("tilt_deg", [2.0, -1.5])
def test_a_square_between_plates_turns_flat_between_them(tilt_deg):
    model = og.Model(plates_spec())
    r = plates_static(model, plates_start(model, math.radians(tilt_deg)))
    delta = (FORCE / (2 * K)) ** (1 / N)
    ip, ib = model.coordinate_index("plate"), model.coordinate_index("block")
    assert abs(r.q[ip + 1] - (2 * (HALF + CORNER) - 2 * delta)) <= 1e-9, r.q[ip + 1]
    assert abs(math.remainder(r.q[ib + 2], math.pi / 2)) <= 1e-6, r.q[ib + 2]
    for c in r.contacts:
        assert abs(c.normal_force - FORCE) <= 1e-6 * FORCE


def test_a_square_between_plates_static_equals_settled_dynamic():
    # 1e-6 m and rad: the settled run still creeps
    model = og.Model(plates_spec("hunt_crossley", friction=0.3))
    q0 = plates_start(model, math.radians(2.0))
    static = plates_static(model, q0)
    o = og.DynamicOptions()
    o.t_end = 20.0
    o.settle_speed = 1e-7
    o.settle_kinetic_energy = 1e-14
    dynamic = og.DynamicSolver(model, o).solve(q0)
    assert dynamic.status == "settled", dynamic.reason
    ip, ib = model.coordinate_index("plate"), model.coordinate_index("block")
    assert abs(static.q[ip + 1] - dynamic.q[ip + 1]) <= 1e-6
    assert abs(static.q[ib + 1] - dynamic.q[ib + 1]) <= 1e-6
    assert abs(math.remainder(static.q[ib + 2] - dynamic.q[ib + 2], math.pi / 2)) <= 1e-6


POLYGON = '[shapes.object]\ntype = "polygon"\nbody = "object"\nvertices = {v}\ncorner_radius = {r}\n'
BOX = "[[-20, -15], [20, -15], [20, 15], [-20, 15]]"


def with_object(tmp_path, shape: str) -> str:
    """The exemplary with its object's circle replaced by `shape`, its spin free."""
    assert CIRCLE in EXEMPLARY
    text = EXEMPLARY.replace(CIRCLE, shape).replace('circle = "object"', 'shape = "object"')
    text = text.replace('fixed = ["object.phi"]', "fixed = []")
    path = tmp_path / "variant.toml"
    path.write_text(text)
    return str(path)


def test_polygon_fields_are_read_in_si(tmp_path):
    rc = load_concept(with_object(tmp_path, POLYGON.format(v=BOX, r=5))).resolve("static")
    sh = rc.shapes["object"]
    assert sh.type == "polygon" and sh.radius == pytest.approx(0.005)
    assert np.allclose(sh.vertices, [(-0.02, -0.015), (0.02, -0.015), (0.02, 0.015), (-0.02, 0.015)], rtol=0, atol=1e-15)
    info = build(load_concept(with_object(tmp_path, POLYGON.format(v=BOX, r=5))), "static").model.shape_info("object")
    assert info["type"] == "polygon" and info["corner_radius"] == pytest.approx(0.005)


@pytest.mark.parametrize("vertices, radius, field, reason", [
    ("[[-20, -15], [20, -15]]", 5, "shapes.object.vertices", "at least 3 vertices"),
    ("[[-20, -15], [-20, 15], [20, 15], [20, -15]]", 5, "shapes.object.vertices[0]", "counter-clockwise"),
    ("[[-20, -15], [20, -15], [0, -5], [20, 15], [-20, 15]]", 5, "shapes.object.vertices[2]", "right turn"),
    ("[[-20, -15], [0, -15], [20, -15], [20, 15], [-20, 15]]", 5, "shapes.object.vertices[1]", "no turn"),
    (BOX, -1, "shapes.object.corner_radius", ""),
    ("[[-20, -15], [20, -15], [20]]", 5, "shapes.object.vertices[2]", ""),
])
def test_bad_polygons_name_the_field(tmp_path, vertices, radius, field, reason):
    path = with_object(tmp_path, POLYGON.format(v=vertices, r=radius))
    with pytest.raises(ConceptError) as err:
        build(load_concept(path), "static")
    assert err.value.path == field and reason in err.value.reason, (err.value.path, err.value.reason)


def test_a_polygons_angle_cannot_be_fixed(tmp_path):
    path = with_object(tmp_path, POLYGON.format(v=BOX, r=5))
    text = open(path).read().replace("fixed = []", 'fixed = ["object.phi"]')
    with open(path, "w") as f:
        f.write(text)
    with pytest.raises(ConceptError) as err:
        build(load_concept(path), "static")
    assert err.value.path == "static.fixed[0]" and "polygon 'object'" in err.value.reason


def test_pictures_draw_the_rounded_polygon_turned_with_its_body(tmp_path):
    # the outline is the polygon grown by its corner radius: every point at distance r from
    # the turned rectangle (1e-9 mm), in the scene and in the design page's SVG
    from orthograsp.views.scene import ObjectPolygon, state_scene
    from orthograsp.views.svg import scene_group
    built = build(load_concept(with_object(tmp_path, POLYGON.format(v=BOX, r=5))), "static")
    q = np.array(built.q0, dtype=float)
    i = built.model.coordinate_index("object")
    q[i + 2] = 0.5
    (poly,) = [sh for sh in state_scene(built, q).shapes if isinstance(sh, ObjectPolygon)]
    c, s = math.cos(0.5), math.sin(0.5)
    local = (poly.outline() - poly.centre) @ np.array([[c, -s], [s, c]])  # back in the body frame, mm
    outside = np.maximum(np.abs(local) - [20.0, 15.0], 0.0)
    assert np.allclose(np.hypot(outside[:, 0], outside[:, 1]), 5.0, atol=1e-9)
    assert '<polygon data-kind="object" data-name="object"' in scene_group(state_scene(built, q))
