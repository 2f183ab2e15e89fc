"""The shipped motor_oval concept (docs/concepts/motor_oval.md): its elements are the ones its
page describes, its oval has the area of the D_obj_mm disc, and its leaf-spring palm pad is in
moment balance with the handle's force on it. Static against dynamic: test_shipped_concepts.py."""
import math

import numpy as np
import pytest

import orthograsp as og
from orthograsp.concepts import load_concept

MM = 1e-3


def test_the_elements_are_a_force_motor_an_oval_a_measured_pip_and_a_leaf_pad():
    concept = load_concept("motor_oval")
    rc = concept.resolve("static")
    motor = rc.actuators[rc.roles.actuator]
    assert motor.kind == "force" and motor.push == pytest.approx(concept.parameters["motor_force_N"])
    shape = rc.shapes["object"]
    assert shape.type == "ellipse" and shape.semi_axes[0] > shape.semi_axes[1]
    assert "object.phi" not in rc.static.fixed  # the oval's spin is free
    pip = rc.springs["pip"]
    assert len(pip.profile_coordinate) == 11 and pip.stiffness == 0  # the measured table, not a linear spring
    assert [n for n in rc.bodies if n.startswith("pad_")] == ["pad_1", "pad_2", "pad_3"]
    assert all(rc.springs[f"pad_{i}"].stiffness > 0 for i in (1, 2, 3))


@pytest.mark.parametrize("d_mm", [60.0, 67.5, 75.0])
@pytest.mark.parametrize("aspect", [1.0, 1.4, 1.8])
def test_the_oval_has_the_area_of_the_D_obj_disc_and_the_stated_aspect(d_mm, aspect):
    rc = load_concept("motor_oval", {"D_obj_mm": d_mm, "oval_aspect": aspect}).resolve("static")
    a, b = rc.shapes["object"].semi_axes
    assert a * b == pytest.approx((d_mm / 2 * MM) ** 2, rel=1e-12)
    assert a / b == pytest.approx(aspect, rel=1e-12)


@pytest.mark.parametrize("d_mm", [60.0, 75.0])
def test_the_palm_pad_springs_balance_the_handles_force_on_the_leaf(d_mm):
    """Links pad_i..pad_3 are loaded only by the handle's contacts and by joint i's spring, so
    K_i theta_i equals the contacts' moment about joint i (counter-clockwise positive)."""
    r = og.evaluate(load_concept("motor_oval", {"D_obj_mm": d_mm}), "static")
    assert r.success, r.reason
    rc, model = r.built.rc, r.built.model
    reports = [rep for rep in og.contact_reports(model, og.STATIC_TIME, r.q) if rep.name.startswith("pad_")]
    assert any(rep.normal_force > 1.0 for rep in reports)  # the handle rests on the leaf

    def angle(body):
        return r.q[model.coordinate_index(body) + 2] if body != "ground" else 0.0

    for i in (1, 2, 3):
        joint = rc.joints[f"pad_{i}"]
        theta = angle(joint.b.split("/")[0]) - angle(joint.a.split("/")[0])
        c = np.asarray(og.point_position(model, r.q, joint.a))
        moment = 0.0
        for rep in reports:
            if int(rep.name.split("_")[1]) >= i:
                f = -(rep.normal_force * np.asarray(rep.normal) + rep.tangential_force * np.asarray(rep.tangent))
                d = np.asarray(rep.point) - c
                moment += d[0] * f[1] - d[1] * f[0]
        k = rc.springs[f"pad_{i}"].stiffness
        assert k * theta == pytest.approx(moment, rel=1e-6, abs=1e-9), (i, k * theta, moment)
    # the leaf bends towards the palm, and stays clear of it (its unloaded gap is pad_gap_mm)
    tip = np.asarray(og.point_position(model, r.q, "pad_3/tip"))
    unloaded_y = (-20.0 - rc.variables["pad_gap_mm"] + rc.variables["pad_thickness_mm"] / 2) * MM
    assert 0.0 < tip[1] - unloaded_y < rc.variables["pad_gap_mm"] * MM
    assert math.isfinite(tip[0])
