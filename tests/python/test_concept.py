"""Concept files: the exemplary geometry against the numbers of docs/exemplary_concept.md, derived geometry
following parameters, unit conversion, and the loader's validation messages."""
import math
from importlib import resources

import numpy as np
import pytest

import orthograsp as og
from orthograsp.concepts import (ConceptError, GeometryError, build, evaluate, exemplary, load_concept,
                                 shipped_concepts)
from orthograsp.concepts.expressions import ExpressionError

CASES = [(lt, d) for lt in (40, 50, 60) for d in (60, 67.5, 75)]


def shipped_text():
    return resources.files("orthograsp.concepts").joinpath("exemplary.toml").read_text()


def variant(tmp_path, old, new, name="variant.toml"):
    text = shipped_text()
    assert old in text, old
    p = tmp_path / name
    p.write_text(text.replace(old, new, 1))
    return p


# ---- docs/exemplary_concept.md checks ------------------------------------------------------------------------
@pytest.mark.parametrize("lt, length_mm, crank_mm", [(40, 78.88, 29.15), (50, 75.89, 38.08), (60, 75.45, 47.43)])
def test_rest_posture_cylinder_length_and_crank(lt, length_mm, crank_mm):
    b = build(exemplary(L_T_mm=lt), "static")
    m, q = b.model, b.q0
    L = og.joint_coordinates(m, q)[m.joint_index("cylinder")]
    assert 1e3 * L == pytest.approx(length_mm, abs=0.006)  # the document gives 2 decimals
    # |P1 - H| is the cylinder length (the prismatic joint keeps P1 on the barrel axis)
    H, P1 = og.point_position(m, q, "ground/H"), og.point_position(m, q, "rod/P1")
    assert np.linalg.norm(P1 - H) == pytest.approx(L, rel=1e-12)
    C, P2 = og.point_position(m, q, "T/C"), og.point_position(m, q, "T/P2")
    assert 1e3 * np.linalg.norm(C - P2) == pytest.approx(crank_mm, abs=0.006)
    # binary link length 25 mm is kept by the loop closure
    Q = og.point_position(m, q, "IP/Q")
    assert 1e3 * np.linalg.norm(P2 - Q) == pytest.approx(25.0, abs=1e-9)


def test_rest_posture_angles_thumb_tip_and_branch():
    b = build(exemplary(), "static")
    m, q, rc = b.model, b.q0, b.rc
    jc = og.joint_coordinates(m, q)
    reported = {n: math.degrees(rc.joints[n].from_kernel(jc[m.joint_index(n)])) for n in ("mcp", "pip", "dip",
                                                                                       "tmcp", "tip")}
    assert reported == pytest.approx({"mcp": 15, "pip": 20, "dip": 10, "tmcp": 0, "tip": 50}, abs=1e-9)
    # a_PP = -th1 (flexion clockwise): the PP body angle is -15 deg
    assert math.degrees(q[m.coordinate_index("PP") + 2]) == pytest.approx(-15, abs=1e-9)
    tip = 1e3 * og.point_position(m, q, "tDP/tip")
    assert tip == pytest.approx([-8.1, -93.3], abs=0.05)
    T1 = 1e3 * og.point_position(m, q, "tPP/T1")
    assert T1 == pytest.approx([-38.7, -80.9], abs=0.05)
    # docs/exemplary_concept.md §3 (L_T = 50): sin(C->P2, P2->Q) = -0.996, sin(PIP->Q, Q->P2) = +0.994
    h = dict(zip(m.inequality_names, og.inequality_values(m, q)))
    assert h["branch_ternary"] == pytest.approx(-0.996, abs=6e-4)
    assert h["branch_IP"] == pytest.approx(0.994, abs=6e-4)
    # rod clears the knuckle: O at least 14.5 mm below the line H -> P1
    assert h["rod_clears_knuckle"] <= -14.5e-3


def test_dynamic_start_smallest_gap_and_starts_per_case():
    gaps = []
    for lt, d in CASES:
        c = exemplary(L_T_mm=lt, D_obj_mm=d)
        b = build(c, "dynamic")
        reps = og.contact_reports(b.model, 0.0, b.q0)
        assert all(r.gap > 0 for r in reps)  # nothing touches at t = 0
        gaps.append(min(r.gap for r in reps))
        # the object is held at (2, -26 - r) mm, the thumb MCP open at -20 deg
        i = b.model.coordinate_index("object")
        assert 1e3 * b.q0[i:i + 2] == pytest.approx([2, -26 - d / 2], abs=1e-9)
        jc = og.joint_coordinates(b.model, b.q0)
        assert math.degrees(b.rc.joints["tmcp"].from_kernel(jc[b.model.joint_index("tmcp")])) == pytest.approx(-20)
        assert len(c.resolve("static").static.starts) == 42
    assert 1e3 * min(gaps) == pytest.approx(5.2, abs=0.1)


def test_multistart_grid_follows_the_rules():
    rc = exemplary(D_obj_mm=75).resolve("static")
    pts = 1e3 * np.array(rc.static.starts)
    r = 37.5
    assert np.all(pts[:, 1] < -20 - r / 2)
    assert np.all(np.hypot(pts[:, 0], pts[:, 1]) <= 114)
    assert np.all(pts[:, 0] >= -52)
    assert np.allclose((pts[:, 0] + 90) / 15, np.round((pts[:, 0] + 90) / 15), atol=1e-9)  # x in -90 + 15 k
    assert np.allclose(pts[:, 1] / 15, np.round(pts[:, 1] / 15), atol=1e-9)  # y in -15 k
    # the rules leave exactly 10 + 10 + 9 + 8 + 5 starts on the rows y = -45 ... -105
    rows = {y: int(np.sum(np.isclose(pts[:, 1], y))) for y in (-45, -60, -75, -90, -105)}
    assert rows == {-45: 10, -60: 10, -75: 9, -90: 8, -105: 5}


def test_derived_geometry_follows_parameters():
    for lt in (40, 55.5):
        rc = exemplary(L_T_mm=lt).resolve("static")
        assert rc.bodies["T"].points["P2"] == pytest.approx(((lt - 15) * 1e-3, 15e-3))
        assert rc.bodies["T"].com == pytest.approx(((lt - 30) / 3 * 1e-3, 10e-3))
    rc = exemplary(D_obj_mm=60).resolve("static")
    assert rc.shapes["object"].radius == pytest.approx(0.030)
    assert rc.bodies["object"].mass == pytest.approx(0.064)
    assert rc.bodies["object"].inertia == pytest.approx(0.064 * 0.03**2)


def test_units_are_converted_to_si():
    rc = exemplary().resolve("static")
    assert rc.actuators["cylinder"].force == pytest.approx(62.832, abs=5e-4)  # 1.25 MPa * pi 8^2/4 mm^2
    assert rc.actuators["cylinder"].pressure == pytest.approx(1.25e6)
    assert rc.bodies["PP"].points["C"] == pytest.approx((0.025, 0.013136), abs=1e-6)
    assert rc.bodies["IP"].points["Q"] == pytest.approx((0.010, 0.011045), abs=1e-6)
    assert rc.bodies["PP"].mass == pytest.approx(0.006)
    assert rc.bodies["PP"].inertia == pytest.approx(0.006 * 0.055**2 / 12)
    assert rc.springs["mcp"].stiffness == pytest.approx(0.07)
    assert rc.springs["tip"].rest == pytest.approx(math.radians(50))
    assert rc.joints["cylinder"].lower == pytest.approx(0.063) and rc.joints["cylinder"].upper == pytest.approx(0.099)
    # flexion clockwise: reported th1 in [-20, 100] deg is kernel coordinate in [-100, 20] deg
    lo, hi = rc.joints["mcp"].kernel_limits()
    assert (math.degrees(lo), math.degrees(hi)) == pytest.approx((-100, 20))
    assert rc.contacts["PP"].stiffness == 1e9 and rc.contacts["PP"].exponent == 1.5
    assert rc.contacts["PP"].restitution == 0.1
    # model-specific defaults: the dynamic model runs at the paper's K_c = 1e5
    rd = exemplary().resolve("dynamic")
    assert rd.contacts["PP"].stiffness == 1e5 and rd.contacts["PP"].friction == 0.12
    assert set(rd.holds) == {"object", "thumb_open"} and rc.holds == {}
    # an explicit override beats the model default
    assert exemplary(contact_stiffness=3e7).resolve("dynamic").contacts["DP"].stiffness == 3e7


def test_contact_stiffness_in_n_per_mm_power_n(tmp_path):
    p = variant(tmp_path, 'contact_stiffness = "N/m^n"', 'contact_stiffness = "N/mm^n"')
    c = load_concept(p, {"contact_stiffness": 31622.7766})
    assert c.resolve("static").contacts["PP"].stiffness == pytest.approx(1e9, rel=1e-9)


def test_shipped_and_by_path_agree(tmp_path):
    assert "exemplary" in shipped_concepts()
    p = tmp_path / "copy.toml"
    p.write_text(shipped_text())
    a, b = load_concept("exemplary").resolve("static"), load_concept(str(p)).resolve("static")
    assert a.bodies["T"].points == b.bodies["T"].points
    assert load_concept(str(p)).source == str(p)


def test_the_model_has_two_mechanism_dofs_plus_dip_thumb_object():
    b = build(exemplary(), "static")
    m = b.model
    jac = og.constraint_jacobian(m, b.q0)
    dof = m.num_coordinates - np.linalg.matrix_rank(jac)
    assert dof == 2 + 1 + 2 + 3  # mechanism 2, DIP 1, thumb 2, object 3
    assert len(m.contact_names) == 6


# ---- validation ----------------------------------------------------------------------------------
def expect_error(fn, *fragments):
    with pytest.raises(ConceptError) as info:
        fn()
    msg = str(info.value)
    for f in fragments:
        assert f in msg, msg
    assert isinstance(info.value, ValueError)
    return msg


def test_malformed_toml(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(shipped_text().replace("[joints.mcp]", "[joints.mcp", 1))
    expect_error(lambda: load_concept(p), str(p), "malformed TOML")


def test_missing_field(tmp_path):
    p = variant(tmp_path, 'a = "ground/O"\nb = "PP/O"', 'b = "PP/O"')
    expect_error(lambda: load_concept(p), str(p), "joints.mcp.a", "missing field")


def test_wrong_unit(tmp_path):
    p = variant(tmp_path, 'length = "mm"', 'length = "furlong"')
    expect_error(lambda: load_concept(p), str(p), "units.length", "furlong", "mm")


def test_missing_unit(tmp_path):
    p = variant(tmp_path, 'pressure = "MPa"\n', '')
    expect_error(lambda: load_concept(p), "units.pressure", "missing field")


def test_nan_value(tmp_path):
    p = variant(tmp_path, "lower = -20\nupper = 100", "lower = nan\nupper = 100")
    expect_error(lambda: load_concept(p), str(p), "joints.mcp.lower", "NaN")


def test_nan_parameter_override():
    expect_error(lambda: exemplary(L_T_mm=float("nan")), "parameters.L_T_mm", "finite")


def test_unknown_parameter_override():
    expect_error(lambda: exemplary(L_X_mm=3), "exemplary.toml", "parameters.L_X_mm", "unknown parameter")
    expect_error(lambda: load_concept("exemplary", {"L_T_mm": "abc"}), "parameters.L_T_mm", "not a number")


def test_unknown_field_and_section(tmp_path):
    p = variant(tmp_path, "[joints.mcp]\n", "[joints.mcp]\nstifness = 3\n")
    expect_error(lambda: load_concept(p), "joints.mcp.stifness", "unknown field")
    p = variant(tmp_path, "[concept]", "[concpt]\nx = 1\n\n[concept]", "v2.toml")
    expect_error(lambda: load_concept(p), "concpt", "unknown section")


def test_unknown_point_and_body(tmp_path):
    p = variant(tmp_path, 'a = "PP/PIP"', 'a = "PP/nowhere"')
    expect_error(lambda: load_concept(p), "joints.pip.a", "unknown point 'PP/nowhere'")
    p = variant(tmp_path, 'body = "IP"\na = [0, "-h_IP0"]', 'body = "IPX"\na = [0, "-h_IP0"]', "v3.toml")
    expect_error(lambda: load_concept(p), "shapes.IP.body", "unknown body 'IPX'")


def test_bad_values(tmp_path):
    p = variant(tmp_path, "[bodies.PP]\nmass = 6", "[bodies.PP]\nmass = -6")
    expect_error(lambda: load_concept(p), "bodies.PP.mass", "> 0")
    p = variant(tmp_path, "lower = -20\nupper = 100", "lower = 100\nupper = -20", "v2.toml")
    expect_error(lambda: load_concept(p), "joints.mcp.lower", "not below")
    p = variant(tmp_path, 'type = "revolute"\na = "ground/O"', 'type = "hinge"\na = "ground/O"', "v3.toml")
    expect_error(lambda: load_concept(p), "joints.mcp.type", "'hinge' is not one of")
    p = variant(tmp_path, 'L_T_mm = 50.0', 'L_T_mm = "fifty"', "v4.toml")
    expect_error(lambda: load_concept(p), "parameters.L_T_mm", "must be a number")


def test_expression_errors_name_the_field(tmp_path):
    p = variant(tmp_path, 'C = ["p_PP_mm", "C_y"]', 'C = ["p_PP_mm", "C_yy"]')
    expect_error(lambda: load_concept(p), "bodies.PP.points.C[1]", "unknown name 'C_yy'")
    p = variant(tmp_path, 'r_obj_mm = "D_obj_mm / 2"', 'r_obj_mm = "__import__(\'os\').getcwd()"', "v2.toml")
    expect_error(lambda: load_concept(p), "derived.r_obj_mm", "not allowed")
    p = variant(tmp_path, 'r_obj_mm = "D_obj_mm / 2"', 'r_obj_mm = "D_obj_mm.real"', "v3.toml")
    expect_error(lambda: load_concept(p), "derived.r_obj_mm", "not allowed")


def test_impossible_geometry_is_reported():
    c = exemplary(L_T_mm=200)  # the four-bar cannot close
    with pytest.raises(GeometryError) as info:
        build(c, "static")
    assert "impossible geometry" in str(info.value) and "start" in str(info.value)


def test_shipped_name_unknown():
    expect_error(lambda: load_concept("no_such_concept"), "no_such_concept", "not a shipped concept")


# ---- the expression evaluator -----------------------------------------------------------------------
def test_evaluator_arithmetic_and_functions():
    v = {"a": 2.0, "b": 3.0}
    assert evaluate("a * b + 1", v) == 7.0
    assert evaluate("a ** 3 - b / 2", v) == 6.5
    assert evaluate("-a + abs(-b)", v) == 1.0
    assert evaluate("hypot(3, 4)", v) == 5.0
    assert evaluate("lerp(12.5, 9.5, 25 / 55) + 2", {}) == pytest.approx(13.13636, abs=1e-5)
    assert evaluate("sin(radians(30))", {}) == pytest.approx(0.5)
    assert evaluate("b if a > 1 else 0", v) == 3.0
    assert evaluate("1 < a <= 2", v) == 1.0 and evaluate("1 < a < 2", v) == 0.0
    assert evaluate("pi", {}) == pytest.approx(math.pi)


@pytest.mark.parametrize("text", ["__import__('os')", "a.__class__", "[1, 2]", "lambda: 1", "open('x')",
                                  "a[0]", "'s'", "2 ** 1000", "max(a, key=1)", "a ^ 2", "1 +"])
def test_evaluator_rejects(text):
    with pytest.raises(ExpressionError):
        evaluate(text, {"a": 1.0})
