"""[actuators.<name>] type = "force" | "torque" | "motion" on the small lever concepts of
tests/python/data (lever_torque.toml, lever_force.toml, lever_motion.toml: a lever on a
return spring pressing a disc onto a plate).

The kernel's elements against analytic equilibria and finite differences are in
tests/cpp/test_actuator_equilibria.cpp and test_actuator_derivatives.cpp; here:

* a torque T on the hinge and a force F on a lever arm r with F r = T (its line along the
  arm's tangent at the torque's equilibrium) give the same state, within 1e-9 rad and
  1e-9 m (both solves converge to ~1e-12);
* a motion actuator holding the hinge where the torque settles reports that torque back,
  within 1e-6 relative (the contacts' indentation differs by the solver's tolerance);
* static and dynamic agree for each kind at the same contact stiffness (joint angle within
  1e-5 rad, F_hold within 1e-5 relative: test_static_vs_dynamic's tolerances);
* every bad input names its field.
"""
from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from orthograsp import _core
from orthograsp.concepts import ConceptError, build, load_concept
from orthograsp.engine import evaluate

DATA = Path(__file__).parent / "data"
TORQUE, FORCE, MOTION = (DATA / f"lever_{k}.toml" for k in ("torque", "force", "motion"))
ARM_M = 0.020  # the tail point E is 20 mm behind the hinge


def hinge_rad(case) -> float:
    return math.radians(case.metrics.joint_angles_deg["hinge"])


def disc_centre(case) -> np.ndarray:
    i = case.built.model.coordinate_index("disc")
    return np.asarray(case.q[i:i + 2])


def tangent_anchor(case, back_mm: float = 35.0):
    """The ground point back_mm behind the tail E along its tangent at the case's state, in
    mm: a push from there on E is perpendicular to the arm."""
    model, q = case.built.model, case.q
    e = np.asarray(_core.point_position(model, q, "lever/E"))
    p = np.asarray(_core.point_position(model, q, "ground/P"))
    r = e - p
    u = -np.array([-r[1], r[0]]) / np.linalg.norm(r)  # turning the lever down: clockwise
    a = (e - 1e-3 * back_mm * u) * 1e3
    return float(a[0]), float(a[1])


@pytest.fixture(scope="module")
def torque_case():
    case = evaluate(load_concept(TORQUE), "static")
    assert case.success, case.reason
    return case


def test_torque_and_force_on_a_lever_arm_give_the_same_state(torque_case):
    T = torque_case.metrics.actuator_torque_Nm
    assert T == pytest.approx(0.2, rel=1e-12)  # the concept's motor_Nm, in the hinge's reported sense
    ax, ay = tangent_anchor(torque_case)
    force = load_concept(FORCE, {"push_N": T / ARM_M, "anchor_x_mm": ax, "anchor_y_mm": ay})
    case = evaluate(force, "static")
    assert case.success, case.reason
    assert case.metrics.actuator_force_N == pytest.approx(T / ARM_M, rel=1e-12)
    assert abs(hinge_rad(case) - hinge_rad(torque_case)) <= 1e-9
    assert np.max(np.abs(disc_centre(case) - disc_centre(torque_case))) <= 1e-9
    assert case.metrics.F_hold_N == pytest.approx(torque_case.metrics.F_hold_N, rel=1e-7)
    assert case.checks.passed(), case.checks.failure()


def test_motion_holding_the_torques_equilibrium_reports_the_torque(torque_case):
    angle_deg = torque_case.metrics.joint_angles_deg["hinge"]
    case = evaluate(load_concept(MOTION, {"lever_deg": angle_deg}), "static")
    assert case.success, case.reason
    assert hinge_rad(case) == pytest.approx(hinge_rad(torque_case), abs=1e-12)  # prescribed
    assert case.metrics.actuator_torque_Nm == pytest.approx(torque_case.metrics.actuator_torque_Nm, rel=1e-6)
    assert case.metrics.actuator_force_N is None  # a revolute motion's effort is a torque
    assert case.checks.passed(), case.checks.failure()
    assert "hinge" not in case.checks.virtual_work  # the drive's joint is not an independent coordinate
    row = case.row()
    assert row["actuator_torque_Nm"] == case.metrics.actuator_torque_Nm and "actuator_force_N" not in row


@pytest.mark.parametrize("path", [TORQUE, FORCE, MOTION], ids=["torque", "force", "motion"])
def test_static_and_dynamic_agree(path):
    concept = load_concept(path)
    static, dynamic = evaluate(concept, "static"), evaluate(concept, "dynamic")
    assert static.success, static.reason
    assert dynamic.success and dynamic.status == "settled", dynamic.reason
    assert abs(hinge_rad(static) - hinge_rad(dynamic)) <= 1e-5
    assert dynamic.metrics.F_hold_N == pytest.approx(static.metrics.F_hold_N, rel=1e-5)
    for effort in ("actuator_force_N", "actuator_torque_Nm"):
        s, d = getattr(static.metrics, effort), getattr(dynamic.metrics, effort)
        assert (s is None) == (d is None)
        if s is not None:
            assert d == pytest.approx(s, rel=1e-5)


def test_the_motion_follows_its_ramp_from_the_start_value():
    """The dynamic drive moves the hinge from [start].joints (29 deg) to position along the
    C1 smoothstep between ramp_start and ramp_end (the kernel's TimeProfile), then holds it."""
    built = build(load_concept(MOTION), "dynamic")
    model, rc = built.model, built.rc
    j = rc.joints["hinge"]
    assert j.from_kernel(_core.joint_coordinates(model, built.q0)[0]) == pytest.approx(math.radians(29), abs=1e-12)
    start, end = math.radians(29), rc.actuators["motor"].position
    for t, s in ((0.0, 0.0), (0.025, 0.5), (0.05, 1.0), (1.0, 1.0)):
        row = np.asarray(_core.constraint_residual(model, built.q0, t))[model.drive_row("motor")]
        # Phi = q_kernel - position_kernel(t): at q0 (29 deg) it is the profile's distance from its start
        assert -j.sign * row == pytest.approx(start + s * (end - start) - start, abs=1e-12)
    assert model.switching_times == [0.0, 0.05]


def concept_text(path: Path, old: str, new: str) -> str:
    text = path.read_text()
    assert old in text, old
    return text.replace(old, new, 1)


@pytest.mark.parametrize("path, old, new, field, reason", [
    (TORQUE, 'type = "torque"\n', 'type = "thrust"\n', "actuators.motor.type", "is not one of"),
    (TORQUE, 'joint = "hinge"\ntorque', 'joint = "nowhere"\ntorque', "actuators.motor.joint", "unknown joint"),
    (TORQUE, 'torque = "N*m"\n', '', "units.torque", "missing field"),
    (TORQUE, 'torque = "motor_Nm"', 'torque = "inf"', "actuators.motor.torque", "finite"),
    (TORQUE, 'torque = "motor_Nm"', 'torque = "motor_Nm"\nforce = 1', "actuators.motor.force", "unknown field"),
    (FORCE, 'force = "push_N"', 'force = nan', "actuators.motor.force", "NaN"),
    (FORCE, 'b = "lever/E"\n', '', "actuators.motor.b", "missing field"),
    (MOTION, 'position = "lever_deg"', 'position = nan', "actuators.motor.position", "NaN"),
    (MOTION, 'position = "lever_deg"', 'position = 60', "actuators.motor.position", "limits"),
    (MOTION, 'position = "lever_deg"', '', "actuators.motor.position", "missing field"),
    (MOTION, 'ramp_end = 0.05', 'ramp_end = 0.0', "actuators.motor.ramp_end", "after ramp_start"),
    (MOTION, 'ramp_end = 0.05', 'ramp_end = "inf"', "actuators.motor.ramp_end", "finite"),
])
def test_bad_actuators_name_the_field(path, old, new, field, reason):
    with pytest.raises(ConceptError) as err:
        load_concept(concept_text(path, old, new))
    assert err.value.path == field, err.value
    assert reason in err.value.reason, err.value


PRISMATIC = """
[joints.slide]
type = "prismatic"
a = "ground/P"
b = "lever/O"
"""


def test_a_torque_on_a_prismatic_joint_is_refused():
    text = concept_text(TORQUE, 'joint = "hinge"\ntorque', 'joint = "slide"\ntorque') + PRISMATIC
    with pytest.raises(ConceptError) as err:
        load_concept(text, validate=False).resolve("static")
    assert err.value.path == "actuators.motor.joint" and "prismatic" in err.value.reason


def test_a_motion_on_a_held_joint_is_refused():
    text = MOTION.read_text() + ('\n[holds.lever]\ntype = "joint"\njoint = "hinge"\ntarget = 29\nstiffness = 10\n'
                                 'release_time = 0.1\n')
    with pytest.raises(ConceptError) as err:
        load_concept(text)
    assert err.value.path == "actuators.motor.joint" and "also held by [holds.lever]" in err.value.reason


def test_two_motions_on_one_joint_are_refused():
    text = MOTION.read_text() + '\n[actuators.again]\ntype = "motion"\njoint = "hinge"\nposition = 20\n'
    with pytest.raises(ConceptError) as err:
        load_concept(text)
    assert err.value.path == "actuators.again.joint" and "already driven" in err.value.reason


def test_a_pressure_actuator_reads_as_before():
    """type = "pressure" is the default: the shipped concepts' actuators read the same with
    it written out."""
    a = load_concept("lever").resolve("static").actuators["cylinder"]
    assert a.kind == "pressure" and a.between_points and a.force == a.area * a.pressure
    text = resources.files("orthograsp.concepts").joinpath("lever.toml").read_text().replace("[actuators.cylinder]\n", '[actuators.cylinder]\ntype = "pressure"\n', 1)
    assert load_concept(text).resolve("static").actuators["cylinder"] == a


STROKE = DATA / "lever_stroke.toml"  # the shipped lever with its cylinder's stroke prescribed


def test_a_prescribed_stroke_needs_the_cylinders_force():
    """lever_stroke.toml holds the cylinder at the stroke lever.toml's 1.25 MPa reaches: the
    drive's effort is the cylinder's force (1e-6 relative) and the grasp the same (F_hold 1e-5
    relative: the stiff contact, ~4.5e6 N/m at its 9 um, turns the two solves' ~1e-11 m
    difference in state into ~7e-5 N); the dynamic model, extending the stroke from its start,
    agrees within the shipped concepts' 1e-4 (test_shipped_concepts.py)."""
    pressure = evaluate(load_concept("lever"), "static")
    assert pressure.success, pressure.reason
    stroke = load_concept(STROKE, {"stroke_mm": pressure.metrics.stroke_mm})
    static = evaluate(stroke, "static")
    assert static.success, static.reason
    assert static.metrics.stroke_mm == pytest.approx(pressure.metrics.stroke_mm, abs=1e-9)
    assert static.metrics.actuator_force_N == pytest.approx(pressure.metrics.actuator_force_N, rel=1e-6)
    assert static.metrics.F_hold_N == pytest.approx(pressure.metrics.F_hold_N, rel=1e-5)
    dynamic = evaluate(stroke, "dynamic")
    assert dynamic.success, dynamic.reason
    assert dynamic.metrics.actuator_force_N == pytest.approx(static.metrics.actuator_force_N, rel=1e-4)
    assert dynamic.metrics.F_hold_N == pytest.approx(static.metrics.F_hold_N, rel=1e-4)


def test_a_prismatic_drive_balances_its_bodies():
    """Newton on the barrel and the rod of lever_stroke.toml's driven cylinder: the drive's
    force (its multiplier along the axis) with the joints' reactions sums to zero (1e-9 of the
    largest force); without it the rod would carry the full 62.8 N unbalanced."""
    from orthograsp.engine.interfaces import body_force_balance

    built = build(load_concept(STROKE), "static")
    case = evaluate(built, "static")
    assert case.success, case.reason
    lam = np.asarray(case.raw.lam)
    for body in ("barrel", "rod"):
        total, scale = body_force_balance(built.rc, built.model, case.q, lam, body)
        assert scale > 10.0 and np.linalg.norm(total) <= 1e-9 * scale, (body, total, scale)
    cut = lam.copy()
    cut[built.model.drive_row("cylinder")] = 0.0
    total, _ = body_force_balance(built.rc, built.model, case.q, cut, "rod")
    assert np.linalg.norm(total) > 60.0


def test_a_pressure_actuator_balances_the_rod_it_ends_on():
    """The shipped lever's cylinder pushes its rod at rod/P1: the rod's free body balances
    with that push counted (1e-9 of the largest force)."""
    from orthograsp.engine.interfaces import body_force_balance

    built = build(load_concept("lever"), "static")
    case = evaluate(built, "static")
    assert case.success, case.reason
    total, scale = body_force_balance(built.rc, built.model, case.q, np.asarray(case.raw.lam), "rod")
    assert scale > 10.0 and np.linalg.norm(total) <= 1e-9 * scale, (total, scale)


def test_the_json_schema_takes_each_kind_and_its_fields_only():
    """`orthograsp schema --json` (concepts/json_schema.py): each test concept validates; a
    motion with a torque field, or a force without its type (so a pressure's fields), does not."""
    import tomllib

    jsonschema = pytest.importorskip("jsonschema")
    from orthograsp.concepts.json_schema import concept_json_schema

    schema = concept_json_schema()
    for path in (TORQUE, FORCE, MOTION, STROKE):
        jsonschema.validate(tomllib.loads(path.read_text()), schema)
    for path, edit in ((MOTION, lambda a: a.update(torque=1.0)), (FORCE, lambda a: a.pop("type"))):
        data = tomllib.loads(path.read_text())
        edit(data["actuators"]["motor" if "motor" in data["actuators"] else "cylinder"])
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(data, schema)
