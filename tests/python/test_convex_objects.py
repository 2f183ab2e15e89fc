"""Ellipses as objects and pads as counterparts, in both models.

The geometry and every derivative against finite differences: tests/cpp/test_convex_contact.cpp.
Here, with the tolerances stated at each test:
- an ellipse with a = b in the exemplary equals its circle in F_hold (1e-9 relative);
- an ellipse with its spin free, pressed between two parallel plates, turns its minor axis
  between them: gap 2b - 2 delta, delta = (F / K)^(1/n) (1e-9 m), angle 0 mod pi (1e-6 rad);
- the static equilibrium and the settled dynamic run agree for the ellipse (1e-6 m and rad, 1e-5 in force);
- a circle pressed on a pad indents it by (F / K)^(1/n) along the line of centres;
- the concept format: the new fields read in SI, and the bad input named by its field."""
from __future__ import annotations

import math
from importlib import resources

import numpy as np
import pytest

import orthograsp as og
from orthograsp.concepts import ConceptError, build, load_concept
from orthograsp.engine import evaluate

EXEMPLARY = resources.files("orthograsp.concepts").joinpath("exemplary.toml").read_text()
CIRCLE = '[shapes.object]\ntype = "circle"\nbody = "object"\ncentre = [0, 0]\nradius = "r_obj_mm"\n'

A, B = 0.03, 0.018  # the plates' ellipse, m
FORCE, K, N = 10.0, 1e7, 1.5  # N, N/m^n


def with_object(tmp_path, shape: str, name: str = "variant.toml", contact_key: str = "shape",
                free_spin: bool = False) -> str:
    """The exemplary with its object's circle replaced by `shape` (a [shapes.object] table);
    `free_spin`: the object's angle no longer fixed in the static model."""
    assert CIRCLE in EXEMPLARY
    text = EXEMPLARY.replace(CIRCLE, shape).replace('circle = "object"', f'{contact_key} = "object"')
    if free_spin:
        text = text.replace('fixed = ["object.phi"]', "fixed = []")
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_ellipse_with_equal_axes_holds_as_its_circle(tmp_path):
    # 1e-9 relative: the two shapes' contact geometry agrees to rounding (C++ test), the solves
    # converge to the same minimum
    circle = evaluate(load_concept("exemplary"), "static")
    ellipse = evaluate(load_concept(with_object(
        tmp_path, '[shapes.object]\ntype = "ellipse"\nbody = "object"\ncentre = [0, 0]\n'
                  'semi_axes = ["r_obj_mm", "r_obj_mm"]\nangle = 35\n')), "static")
    assert circle.success and ellipse.success, ellipse.reason
    f_circle, f_ellipse = circle.metrics.F_hold_N, ellipse.metrics.F_hold_N
    assert abs(f_ellipse - f_circle) <= 1e-9 * f_circle, (f_circle, f_ellipse)


def plates_spec(law: str = "hertz", friction: float = 0.0) -> og.ModelSpec:
    """A free ellipse between the ground's plate (y = 0) and an upper plate sliding on a
    vertical prismatic joint, pressed down by FORCE (`friction`: the dynamic model's, which
    vanishes at rest and so leaves the equilibrium as it is)."""
    s = og.ModelSpec("plates")
    s.add_body("plate", 0.05, 2e-5)
    s.add_body("egg", 0.02, 0.02 * (A * A + B * B) / 4)
    s.add_point("ground", "P", [0.0, 0.0])
    s.add_point("plate", "P", [0.0, 0.0])
    s.add_point("egg", "centre", [0.0, 0.0])
    s.add_prismatic("lift", "ground/P", "plate/P", axis=[0.0, 1.0])
    s.add_constant_force("press", "plate/P", [0.0, -FORCE])
    s.add_ellipse("egg_shape", "egg", [0.0, 0.0], [A, B], angle=0.0)
    s.add_segment("floor", "ground", [-0.1, 0.0], [0.1, 0.0])
    s.add_segment("ceiling", "plate", [0.1, 0.0], [-0.1, 0.0])
    for seg in ("floor", "ceiling"):
        s.add_contact(seg, "egg_shape", seg, law=law, stiffness=K, exponent=N, restitution=0.3, friction=friction)
    return s


def plates_start(model, tilt: float) -> np.ndarray:
    """The egg tilted by `tilt` between the plates, each indented by the final delta (a
    start with a stiffness on every coordinate)."""
    h = math.sqrt((A * math.sin(tilt)) ** 2 + (B * math.cos(tilt)) ** 2)
    delta = (FORCE / K) ** (1 / N)
    q = np.zeros(model.num_coordinates)
    ip, ie = model.coordinate_index("plate"), model.coordinate_index("egg")
    q[ip + 1] = 2 * h - 2 * delta
    q[ie:ie + 3] = [0.0, h - delta, tilt]
    return q


def plates_static(model, q0):
    o = og.StaticOptions()
    o.fixed_coordinates = [model.coordinate_index("egg")]  # its x: no force along the plates
    r = og.StaticSolver(model, o).solve(q0)
    assert r.success, r.reason
    return r


@pytest.mark.parametrize("tilt_deg", [50.0, -20.0, 130.0])
def test_ellipse_between_plates_turns_its_minor_axis_between_them(tilt_deg):
    model = og.Model(plates_spec())
    r = plates_static(model, plates_start(model, math.radians(tilt_deg)))
    delta = (FORCE / K) ** (1 / N)
    ip, ie = model.coordinate_index("plate"), model.coordinate_index("egg")
    assert abs(r.q[ip + 1] - (2 * B - 2 * delta)) <= 1e-9, (r.q[ip + 1], 2 * B - 2 * delta)
    turn = math.remainder(r.q[ie + 2], math.pi)
    assert abs(turn) <= 1e-6, r.q[ie + 2]
    for c in r.contacts:
        assert abs(c.normal_force - FORCE) <= 1e-6 * FORCE
    assert r.stability.stable


def test_ellipse_between_plates_static_equals_settled_dynamic():
    # 1e-6 m and rad in the coordinates, 1e-5 relative in the forces: the settled run still creeps
    model = og.Model(plates_spec("hunt_crossley", friction=0.3))
    q0 = plates_start(model, math.radians(40.0))
    static = plates_static(model, q0)
    o = og.DynamicOptions()
    o.t_end = 20.0
    o.settle_speed = 1e-7
    o.settle_kinetic_energy = 1e-14
    dynamic = og.DynamicSolver(model, o).solve(q0)
    assert dynamic.status == "settled", dynamic.reason
    ip, ie = model.coordinate_index("plate"), model.coordinate_index("egg")
    assert abs(static.q[ip + 1] - dynamic.q[ip + 1]) <= 1e-6
    assert abs(static.q[ie + 1] - dynamic.q[ie + 1]) <= 1e-6
    assert abs(math.remainder(static.q[ie + 2] - dynamic.q[ie + 2], math.pi)) <= 1e-6
    for cs, cd in zip(static.contacts, dynamic.contacts):
        assert abs(cs.normal_force - cd.normal_force) <= 1e-5 * FORCE


def test_circle_on_a_pad_indents_along_the_line_of_centres():
    # the Hertz law's delta = (F / K)^(1/n) to 1e-9 m; the force along the line of centres
    s = og.ModelSpec("pad")
    s.add_body("disk", 0.01, 1e-6)
    s.add_point("disk", "c", [0.0, 0.0])
    s.add_circle("disk_shape", "disk", [0.0, 0.0], 0.01)
    s.add_circle("knuckle", "ground", [0.0, 0.0], 0.008)
    s.add_contact("touch", "disk_shape", "knuckle", stiffness=K, exponent=N)
    u = np.array([0.6, 0.8])
    s.add_constant_force("press", "disk/c", list(-FORCE * u))
    model = og.Model(s)
    o = og.StaticOptions()
    o.fixed_coordinates = [2]
    r = og.StaticSolver(model, o).solve(np.array([*(0.0179 * u), 0.0]))
    assert r.success, r.reason
    delta = (FORCE / K) ** (1 / N)
    assert abs(np.linalg.norm(r.q[:2]) - (0.018 - delta)) <= 1e-9
    assert np.allclose(r.contacts[0].normal, u, atol=1e-9)
    assert abs(r.contacts[0].normal_force - FORCE) <= 1e-6 * FORCE


def test_new_fields_are_read_in_si(tmp_path):
    text = with_object(tmp_path, '[shapes.object]\ntype = "ellipse"\nbody = "object"\ncentre = [1, 2]\n'
                                 'semi_axes = [30, "r_obj_mm / 2"]\nangle = 90\n', free_spin=True)
    rc = load_concept(text).resolve("static")
    sh = rc.shapes["object"]
    assert sh.type == "ellipse" and sh.a == (0.001, 0.002) and sh.angle == pytest.approx(math.pi / 2)
    assert sh.semi_axes == pytest.approx((0.03, 0.016875))
    assert rc.contacts["PP"].circle == "object" and rc.contacts["PP"].segment == "PP"
    info = build(load_concept(text), "static").model.shape_info("object")
    assert info["type"] == "ellipse" and tuple(info["semi_axes"]) == pytest.approx((0.03, 0.016875))


ELLIPSE = '[shapes.object]\ntype = "ellipse"\nbody = "object"\ncentre = [0, 0]\nsemi_axes = [{a}, {b}]\n'


@pytest.mark.parametrize("shape, extra, field, reason", [
    (ELLIPSE.format(a=0, b=20), "", "shapes.object.semi_axes", "semi-axis a must be > 0"),
    (ELLIPSE.format(a=30, b=-2), "", "shapes.object.semi_axes", "semi-axis b must be > 0"),
    (ELLIPSE.format(a=30, b=20) + "radius = 3\n", "", "shapes.object.radius", ""),
    (ELLIPSE.format(a=30, b=20), "", "static.fixed[0]", "its angle cannot be fixed"),
    (CIRCLE, '[contacts.extra]\nshape = "object"\ncircle = "object"\nsegment = "palm"\n',
     "contacts.extra.shape", "not both"),
    (CIRCLE, '[contacts.extra]\nshape = "object"\nsegment = "palm"\npad = "object"\n',
     "contacts.extra.pad", "not both"),
    (CIRCLE, '[contacts.extra]\nshape = "object"\n', "contacts.extra", "`segment` or `pad`"),
    (CIRCLE, '[contacts.extra]\nsegment = "palm"\n', "contacts.extra", "`circle` or `shape`"),
    (CIRCLE, '[contacts.extra]\nshape = "object"\npad = "palm"\n', "contacts.extra.pad",
     "is a segment, not a circle"),
    (CIRCLE, '[contacts.extra]\nshape = "palm"\nsegment = "PP"\n', "contacts.extra.shape",
     "is a segment, not a circle or an ellipse"),
    (ELLIPSE.format(a=30, b=20), '[contacts.extra]\ncircle = "object"\nsegment = "DP"\n', "contacts.extra.circle",
     "is an ellipse, not a circle"),
])
def test_bad_shapes_and_contacts_name_the_field(tmp_path, shape, extra, field, reason):
    path = with_object(tmp_path, shape, contact_key="shape" if "ellipse" in shape else "circle")
    with open(path, "a") as f:
        f.write("\n" + extra)
    with pytest.raises(ConceptError) as err:
        build(load_concept(path), "static")
    assert err.value.path == field and reason in err.value.reason, (err.value.path, err.value.reason)


def test_grasp_rule_asks_a_turning_object_for_moment_balance():
    # a tilted egg pressed equally by both plates: no net force (point symmetry), but a net
    # moment; at the equilibrium the moment is gone (1e-9 N m)
    s = plates_spec()
    s.set_grasp_rule("egg", {"plates": ["floor", "ceiling"]})
    model = og.Model(s)
    tilted = plates_start(model, math.radians(30.0))
    g = og.evaluate_grasp(model, og.STATIC_TIME, tilted)
    assert np.linalg.norm(g.net_force) <= 1e-9 * g.hold_force
    assert abs(g.net_moment) > 1e-3 and g.verdict == og.GraspVerdict.Unbalanced and "net moment" in g.explanation
    settled_q = plates_static(model, tilted).q
    g = og.evaluate_grasp(model, og.STATIC_TIME, settled_q)
    assert g.holds and abs(g.net_moment) <= 1e-9, g.explanation
    circle = og.evaluate_grasp(og.Model(pressed_circle_spec()), og.STATIC_TIME, np.array([0.0, 0.0199, 0.3]))
    assert circle.net_moment == 0.0  # a circle's verdict does not look at moments


def pressed_circle_spec() -> og.ModelSpec:
    s = og.ModelSpec("disk")
    s.add_body("disk", 0.01, 1e-6)
    s.add_circle("disk_shape", "disk", [0.0, 0.0], 0.02)
    s.add_segment("floor", "ground", [-0.1, 0.0], [0.1, 0.0])
    s.add_contact("floor", "disk_shape", "floor", stiffness=K, exponent=N)
    s.set_grasp_rule("disk", {"floor": ["floor"]})
    return s


def oval_variant(tmp_path) -> str:
    return with_object(tmp_path, '[shapes.object]\ntype = "ellipse"\nbody = "object"\ncentre = [0, 0]\n'
                                 'semi_axes = [40, 27]\nangle = 10\n', free_spin=True)


def test_multistart_tries_each_position_at_each_angle(tmp_path):
    path = oval_variant(tmp_path)
    text = open(path).read()
    end = text.index("\n", text.index("[static.multistart]")) + 1
    text = text[:end] + "angles = [0, 90]\n" + text[end:]
    open(path, "w").write(text)
    built = build(load_concept(path), "static")
    from orthograsp.engine.options import start_grid
    starts = start_grid(built)
    plain = start_grid(build(load_concept("exemplary"), "static"))
    assert starts.shape == (2 * len(plain), 3)
    assert np.array_equal(starts[::2, :2], plain) and set(np.round(np.degrees(starts[:, 2]), 9)) == {0.0, 90.0}
    res = evaluate(load_concept(path), "static")
    assert res.success, res.reason
    assert np.asarray(res.raw.multistart_starts).shape[1] == 3


def test_pictures_draw_the_ellipse_turned_with_its_body(tmp_path):
    from orthograsp.views.scene import ObjectEllipse, state_scene
    from orthograsp.views.svg import scene_group
    built = build(load_concept(oval_variant(tmp_path)), "static")
    q = np.array(built.q0, dtype=float)
    i = built.model.coordinate_index("object")
    q[i + 2] = 0.5
    (ellipse,) = [sh for sh in state_scene(built, q).shapes if isinstance(sh, ObjectEllipse)]
    assert ellipse.semi_axes == pytest.approx((40.0, 27.0)) and ellipse.angle == pytest.approx(0.5 + math.radians(10))
    outline = ellipse.outline()
    local = (outline - ellipse.centre) @ np.array([[math.cos(ellipse.angle), -math.sin(ellipse.angle)],
                                                   [math.sin(ellipse.angle), math.cos(ellipse.angle)]])
    assert np.allclose((local[:, 0] / 40) ** 2 + (local[:, 1] / 27) ** 2, 1.0)
    svg = scene_group(state_scene(built, q))
    assert '<ellipse data-kind="object" data-name="object"' in svg
    assert f"rotate({-math.degrees(0.5 + math.radians(10)):.4f}" in svg
