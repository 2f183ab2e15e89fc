"""Joint springs with a measured profile or an expression (concepts/spring_profiles.py):
the reported convention (sign, zero) carried into the kernel, a linear profile equal to the
linear spring, the tabulation error of an expression, the errors naming the field, and the
virtual-work breakdown of a profile spring."""
import math
from importlib import resources

import numpy as np
import pytest

from orthograsp import _core
from orthograsp.concepts import ConceptError, build_model, load_concept
from orthograsp.concepts.spring_profiles import TABULATION_FLOOR, TABULATION_TOLERANCE
from orthograsp.engine import evaluate

PIP_LINEAR = '[springs.pip]\njoint = "pip"\nstiffness = "k_finger"\nrest = 20\n'
UNITS_END = 'contact_stiffness = "N/m^n"\n'


def exemplary_text():
    return resources.files("orthograsp.concepts").joinpath("exemplary.toml").read_text()


def with_pip(tmp_path, spring_body, torque_unit=True, name="pip_profile.toml"):
    """The exemplary concept with its PIP spring's characteristic replaced by `spring_body`."""
    text = exemplary_text()
    assert PIP_LINEAR in text and UNITS_END in text
    text = text.replace(PIP_LINEAR, f'[springs.pip]\njoint = "pip"\n{spring_body}\n', 1)
    if torque_unit:
        text = text.replace(UNITS_END, UNITS_END + 'torque = "N*m"\n', 1)
    p = tmp_path / name
    p.write_text(text)
    return p


def start_state(concept, kind="static"):
    from orthograsp.concepts import build

    b = build(concept, kind)
    return b.rc, b.model, np.asarray(b.q0)


def linear_pip_table(angles):
    """k_finger (0.07 N*m/rad) * (q - 20 deg) at the angles (deg), as TOML arrays."""
    torques = [0.07 * math.radians(a - 20.0) for a in angles]
    return (f"profile = {{ angle = [{', '.join(repr(a) for a in angles)}], "
            f"torque = [{', '.join(repr(t) for t in torques)}] }}")


def test_a_linear_profile_on_a_reversed_joint_is_the_linear_spring(tmp_path):
    """The PIP reports flexion with sign = -1: the profile's knots are reversed into the
    kernel's coordinate and its torques turn sign, so the same spring results."""
    linear = load_concept("exemplary")
    profile = load_concept(with_pip(tmp_path, linear_pip_table([-5.0, 20.0, 47.5, 80.0, 110.0])))
    rc_l, m_l, q = start_state(linear)
    rc_p, m_p, _ = start_state(profile)
    assert rc_p.springs["pip"].stiffness == 0.0 and len(rc_p.springs["pip"].profile_coordinate) == 5
    for dq in (0.0, 0.3, -0.4):  # the start, and the finger turned (in and beyond the table)
        x = q.copy()
        x[m_l.coordinate_index("IP") + 2] += dq
        g_l = np.asarray(_core.potential_gradient(m_l, _core.STATIC_TIME, x))
        g_p = np.asarray(_core.potential_gradient(m_p, _core.STATIC_TIME, x))
        assert np.max(np.abs(g_p - g_l)) <= 1e-13 * np.max(np.abs(g_l))
        h_l = np.asarray(_core.potential_hessian(m_l, _core.STATIC_TIME, x))
        h_p = np.asarray(_core.potential_hessian(m_p, _core.STATIC_TIME, x))
        assert np.max(np.abs(h_p - h_l)) <= 1e-12 * np.max(np.abs(h_l))


def test_an_expression_is_tabulated_within_its_tolerance(tmp_path):
    expr = "k_finger * radians(q - 20) + 0.05 * exp(12 * radians(q - 60))"
    concept = load_concept(with_pip(tmp_path, f'torque = "{expr}"'))
    rc, model, _ = start_state(concept)
    spring = rc.springs["pip"]
    lo, hi = math.radians(-5.0), math.radians(110.0)  # the PIP's limits, +10 % each side
    assert spring.profile_coordinate[0] == pytest.approx(lo - 0.1 * (hi - lo))
    assert spring.profile_coordinate[-1] == pytest.approx(hi + 0.1 * (hi - lo))
    curve = model.force_info("spring_pip")["curve"]
    j = rc.joints["pip"]
    rng = np.random.default_rng(3)
    q_deg = rng.uniform(-16.5, 121.5, 2000)  # reported angles over the whole table
    exact = 0.07 * np.radians(q_deg - 20) + 0.05 * np.exp(12 * np.radians(q_deg - 60))
    # the kernel's curve is in its own coordinate: s = sign (q + zero), force sign * torque
    kernel = np.array([j.sign * curve.force(j.to_kernel(math.radians(a))) for a in q_deg])
    floor = TABULATION_FLOOR * np.max(np.abs(spring.profile_force))
    assert np.max(np.abs(kernel - exact) / np.maximum(np.abs(exact), floor)) <= TABULATION_TOLERANCE
    assert 0.0 < spring.tabulation_error <= TABULATION_TOLERANCE * np.max(np.abs(spring.profile_force))


@pytest.mark.parametrize("body, field, needle", [
    ('stiffness = 0.1\nprofile = { angle = [0, 10], torque = [0, 1] }', "springs.pip.profile",
     "both 'stiffness' and 'profile'"),
    ('profile = { angle = [0, 10], torque = [0, 1] }\ntorque = "q"', "springs.pip.torque",
     "both 'profile' and 'torque'"),
    ('profile = { angle = [0, 10, 10, 20], torque = [0, 1, 2, 3] }', "springs.pip.profile.angle[2]",
     "must be above angle[1]"),
    ('profile = { angle = [0], torque = [0] }', "springs.pip.profile.angle", "at least 2 points"),
    ('profile = { angle = [0, 10, 20], torque = [0, 1] }', "springs.pip.profile.torque",
     "2 values, but angle has 3"),
    ('profile = { angle = [0, 10], torque = [0, "inf"] }', "springs.pip.profile.torque[1]", "must be finite"),
    ('profile = { angle = [0, 10], torque = [0, "nan"] }', "springs.pip.profile.torque[1]", ""),
    ('profile = { angle = [0, 10], force = [0, 1] }', "springs.pip.profile.force", "unknown field"),
    ('torque = "radians(q"', "springs.pip.torque", ""),
    ('torque = "k_fingr * q"', "springs.pip.torque", "unknown name 'k_fingr'"),
    ('torque = "exp(10 * q)"', "springs.pip.torque", "at q = "),
    ('torque = "exp(q)"', "springs.pip.torque", "varies too fast to tabulate"),
    ('force = "q"', "springs.pip.force", "gives 'torque', not 'force'"),
    ('rest = 5\ntorque = "q"', "springs.pip.rest", "linear spring's"),
    ('torque = "q"\nrange = [10, 0]', "springs.pip.range", "not below"),
    ('torque = "q"\nrange = [0, "inf"]', "springs.pip.range[1]", "must be finite"),
    ('stiffness = 0.1\nrange = [0, 10]', "springs.pip.range", "only an expression"),
    ('', "springs.pip.stiffness", "give stiffness, profile or torque"),
])
def test_a_bad_characteristic_is_an_error_naming_the_field(tmp_path, body, field, needle):
    with pytest.raises(ConceptError) as info:
        load_concept(with_pip(tmp_path, body))
    msg = str(info.value)
    assert f": {field}: " in msg and needle in msg, msg


def test_a_torque_profile_needs_the_torque_unit(tmp_path):
    with pytest.raises(ConceptError, match=r"units\.torque: missing field: springs\.pip\.profile\.torque"):
        load_concept(with_pip(tmp_path, 'profile = { angle = [0, 10], torque = [0, 1] }', torque_unit=False))


def test_an_unlimited_joint_needs_a_range_for_an_expression(tmp_path):
    text = exemplary_text().replace(UNITS_END, UNITS_END + 'torque = "N*m"\n', 1)
    text += '\n[springs.Q]\njoint = "Q"\ntorque = "0.001 * radians(q)"\n'
    p = tmp_path / "q_spring.toml"
    p.write_text(text)
    with pytest.raises(ConceptError, match=r"springs\.Q\.range: joint 'Q' has no lower limit"):
        load_concept(p)
    p.write_text(text.replace('torque = "0.001 * radians(q)"', 'torque = "0.001 * radians(q)"\nrange = [-90, 90]'))
    rc = load_concept(p).resolve("static")
    assert rc.springs["Q"].profile_coordinate[0] == pytest.approx(math.radians(-108.0))


def test_a_profile_spring_is_in_the_virtual_work_breakdown(tmp_path):
    """The breakdown names the profile spring's work (springs_J), so other_J stays at the
    solver's round-off: the check's gradient_consistency."""
    expr = "k_finger * radians(q - 20) + 0.01 * exp(8 * radians(q - 60))"
    result = evaluate(load_concept(with_pip(tmp_path, f'torque = "{expr}"')), "static")
    assert result.success, result.reason
    assert result.checks.passed()
    assert result.checks.gradient_consistency < 1e-9
    assert result.checks.virtual_work["pip"]["springs_J"] != 0.0


def test_sensitivities_see_a_parameter_through_the_expression(tmp_path):
    """k_finger enters the tabulated PIP torque: the forward-mode tangents carry it through
    every knot, and agree with central differences of re-solved designs."""
    import orthograsp as og

    expr = "k_finger * radians(q - 20) + 0.05 * exp(12 * radians(q - 60))"
    p = with_pip(tmp_path, f'torque = "{expr}"')
    df = og.sensitivities(load_concept(p), ["k_finger"])
    assert df.attrs["valid"], df.attrs["reason"]
    h = 1e-4
    f = [evaluate(load_concept(p, {"k_finger": 0.07 + s * h}), "static").metrics.F_hold_N for s in (-1, 1)]
    assert df.loc["F_hold_N", "k_finger"] == pytest.approx((f[1] - f[0]) / (2 * h), rel=1e-4)
