"""A prismatic joint as the independent coordinate of the equilibrium check
(tests/python/data/slide_plate.toml): a plate on a linear guide, pushed by a 10 N actuator
against a measured return-spring profile, presses a disc into a 90-degree V-groove.

Analytic: along the guide N_plate = F - f(s) (f the spring's force at the stroke s); on the
disc, each groove face carries N_plate / (2 cos 45 deg), so F_hold = (1 + sqrt 2) N_plate.
The static model meets both to the solver's tolerance, the dynamic one settles on the same
grasp at the same contact stiffness (its checks' 1e-4)."""
import math
from pathlib import Path

import pytest

from orthograsp.concepts import load_concept
from orthograsp.engine import evaluate

CONCEPT = Path(__file__).parent / "data" / "slide_plate.toml"
PUSH_N = 10.0  # push_area_mm2 x 1 MPa


@pytest.fixture(scope="module")
def static_result():
    return evaluate(load_concept(CONCEPT), "static")


def plate_force(result):
    return next(c["normal_force_N"] for c in result.metrics.contacts if c["element"] == "face")


def spring_force(result, stroke_mm):
    """The profile spring's resisting force at the stroke (the kernel's curve; sign 1)."""
    curve = result.built.model.force_info("spring_guide")["curve"]
    return curve.force(stroke_mm * 1e-3)


def test_the_static_grasp_balances_the_slide_in_newtons(static_result):
    r = static_result
    assert r.success, r.reason
    assert r.checks.passed(), r.checks.failure()
    row = r.checks.virtual_work["guide"]  # J per m of stroke: the plate's force balance, N
    assert row["relative"] <= 1e-6
    s = r.metrics.stroke_mm
    assert 35.5 < s < 36.0  # the face at the seated disc (x 45.86 - r 10), less the indentation
    f = spring_force(r, s)
    assert 1.5 < f < 2.0  # on the profile's piece 35..40 mm
    assert row["springs_J"] == pytest.approx(-f, rel=1e-12)
    assert row["actuator_J"] == pytest.approx(PUSH_N, rel=1e-12)
    n_plate = plate_force(r)
    assert n_plate == pytest.approx(PUSH_N - f, rel=1e-6)
    assert r.metrics.F_hold_N == pytest.approx((1.0 + math.sqrt(2.0)) * n_plate, rel=1e-6)


def test_the_dynamic_model_settles_on_the_static_grasp(static_result):
    d = evaluate(load_concept(CONCEPT), "dynamic")
    assert d.success, d.reason
    assert d.checks.passed(), d.checks.failure()
    assert d.metrics.F_hold_N == pytest.approx(static_result.metrics.F_hold_N, rel=1e-4)
    assert d.metrics.stroke_mm == pytest.approx(static_result.metrics.stroke_mm, abs=1e-4)
    assert plate_force(d) == pytest.approx(PUSH_N - spring_force(d, d.metrics.stroke_mm), rel=1e-4)
