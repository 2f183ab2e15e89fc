"""The shipped concepts beside the exemplary: each holds the object in both models, the two
models agree, and the documented limits hold (docs/concepts/*.md)."""
import pytest

from orthograsp.concepts import load_concept, shipped_concepts
from orthograsp.analyses.sweep import evaluate_case, metric_columns

# concept -> (parameter sets that hold, relative static/dynamic F_hold tolerance). Measured:
# lever ~1e-7; tendon_glove 7e-6 and 3.5e-5 (its DIP rests on the limit: a hard inequality in the
# static model, a 1000 N*m/rad stop in the dynamic one, ~0.03 deg deep); motor_oval 1.4e-7 to 1.8e-7
# (docs/concepts/motor_oval.md)
HOLDING = {
    "lever": ([{"D_obj_mm": 60.0}, {"D_obj_mm": 67.5}], 1e-4),
    "tendon_glove": ([{"D_obj_mm": 60.0}, {"D_obj_mm": 67.5}], 2e-4),
    "motor_oval": ([{"D_obj_mm": 60.0}, {"D_obj_mm": 67.5}, {"D_obj_mm": 75.0}], 1e-5),
}


@pytest.mark.parametrize("name", sorted(HOLDING))
def test_static_and_dynamic_find_the_same_grasp(name):
    if name not in shipped_concepts():
        pytest.fail(f"{name} is documented in docs/concepts/ but not shipped")
    concept = load_concept(name)
    cases, tol = HOLDING[name]
    for values in cases:
        st = evaluate_case(concept, "static", values, metric_columns(concept))
        dy = evaluate_case(concept, "dynamic", values, metric_columns(concept))
        assert st["success"] == dy["success"] == "true", (values, st["status"], st["reason"], dy["status"])
        f_st, f_dy = float(st["F_hold_N"]), float(dy["F_hold_N"])
        assert f_st > 5.0  # a real grasp, not a touch
        assert abs(f_dy - f_st) / f_st < tol, (values, f_st, f_dy)
        assert set(st["touching"].split("+")) == set(dy["touching"].split("+"))


def test_lever_cannot_hold_the_large_object_in_either_model():
    # docs/concepts/lever.md: with free middle and distal phalanges the 75 mm object is pushed out
    concept = load_concept("lever")
    st = evaluate_case(concept, "static", {"D_obj_mm": 75.0}, metric_columns(concept))
    dy = evaluate_case(concept, "dynamic", {"D_obj_mm": 75.0}, metric_columns(concept))
    assert st["success"] == dy["success"] == "false"
    assert st["status"] == "no_grasp"
