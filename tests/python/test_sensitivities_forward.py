"""The parameter partials of the sensitivities by forward mode through the concept's
expressions (concepts/tangents.py), against the same computation with the concept
re-resolved at every difference step (the method they replace)."""
import numpy as np
import pytest

import orthograsp.analyses.difference_steps as difference_steps
import orthograsp.analyses.sensitivities as sensitivities_module
from orthograsp.analyses.sensitivities import compute_sensitivities
from orthograsp.concepts import Concept, build_model, load_concept
from orthograsp.concepts.tangents import Linearised, Tangent, seeded
from orthograsp.engine import evaluate, static_options

TOLERANCE = 1e-6  # relative; or, where larger, within twice the two methods' own error estimate:
# each one's change when its difference steps are halved (up to ~6e-6 relative on the
# exemplary, e.g. d F_N_PP_N / d pressure_MPa): neither is exact to 1e-6 everywhere
# entries below this fraction of the metric's size per unit of the parameter's size are
# compared at this absolute size (a derivative that vanishes is noise in both methods)
FLOOR = 1e-3


class _Reresolved:
    """Linearised's interface, but each step re-resolves the concept at p_j + step."""

    def __init__(self, concept, names):
        self.concept, self.names = concept, names
        self.values = concept.effective_parameters("static")

    def at(self, j, step):
        name = self.names[j]
        return Concept(self.concept.name, self.concept.source, self.concept.data, self.concept.parameters,
                       {**self.concept.overrides, name: self.values[name] + step}).resolve("static")


def _both(concept, monkeypatch):
    res = evaluate(concept, "static")
    assert res.success, res.reason
    fixed = static_options(res.built).fixed_coordinates
    forward = compute_sensitivities(concept, res.q, fixed_coordinates=fixed, built=res.built)
    with monkeypatch.context() as m:
        m.setattr(sensitivities_module, "resolved_with_tangents", lambda c, names: (c, names))
        m.setattr(sensitivities_module, "Linearised", lambda pair: _Reresolved(*pair))
        reresolved = compute_sensitivities(concept, res.q, fixed_coordinates=fixed, built=res.built)
        m.setattr(difference_steps, "RESIDUAL_RELATIVE_STEP", difference_steps.RESIDUAL_RELATIVE_STEP / 2)
        m.setattr(difference_steps, "TANGENT_RELATIVE_STEP", difference_steps.TANGENT_RELATIVE_STEP / 2)
        halved = compute_sensitivities(concept, res.q, fixed_coordinates=fixed, built=res.built)
        m.undo()
        m.setattr(difference_steps, "RESIDUAL_RELATIVE_STEP", difference_steps.RESIDUAL_RELATIVE_STEP / 2)
        m.setattr(difference_steps, "TANGENT_RELATIVE_STEP", difference_steps.TANGENT_RELATIVE_STEP / 2)
        forward_halved = compute_sensitivities(concept, res.q, fixed_coordinates=fixed, built=res.built)
    own_error = np.abs(halved.matrix - reresolved.matrix) + np.abs(forward_halved.matrix - forward.matrix)
    return forward, reresolved, own_error


@pytest.mark.parametrize("name, overrides", [("exemplary", {}), ("exemplary", {"D_obj_mm": 66.0}),
                                             ("lever", {}), ("tendon_glove", {}),
                                             ("motor_oval", {})])
def test_forward_mode_matches_reresolved_differences(name, overrides, monkeypatch):
    concept = load_concept(name, overrides)
    forward, reresolved, own_error = _both(concept, monkeypatch)
    assert forward.valid and reresolved.valid, (forward.reason, reresolved.reason)
    assert forward.parameters == reresolved.parameters and len(forward.parameters) == len(concept.parameters)
    m0 = np.array([abs(forward.metric_values[m]) for m in forward.metrics])
    p0 = np.array([abs(forward.values[p]) for p in forward.parameters])
    floor = FLOOR * np.maximum(m0, 1.0)[:, None] / np.maximum(p0, 1.0)[None, :]
    a, b = forward.matrix, reresolved.matrix
    err = np.abs(a - b) / np.maximum(np.maximum(np.abs(b), floor), 2 * own_error / TOLERANCE)
    i, j = np.unravel_index(int(np.argmax(err)), err.shape)
    assert err[i, j] <= TOLERANCE, (f"d {forward.metrics[i]} / d {forward.parameters[j]}: {a[i, j]:.12g} (forward) "
                                    f"vs {b[i, j]:.12g} (re-resolved), relative {err[i, j]:.2e}")
    assert np.count_nonzero(np.abs(b) > floor) >= 20  # the comparison is not of zeros only


def test_plain_values_of_a_seeded_resolve_are_bitwise_a_plain_resolve():
    concept = load_concept("exemplary", {"L_T_mm": 47.3})
    names = list(concept.parameters)
    seeded_concept = Concept(concept.name, concept.source, concept.data, concept.parameters,
                             seeded(concept.effective_parameters("static"), names))
    plain = build_model(concept.resolve("static"))
    linear = build_model(Linearised(seeded_concept.resolve("static")).plain)
    q = evaluate(concept, "static").q
    from orthograsp import _core

    for f in (lambda m: _core.potential_gradient(m, 1.0, q), lambda m: _core.constraint_residual(m, q),
              lambda m: _core.inequality_values(m, q), lambda m: np.asarray(m.inequality_bounds)):
        assert np.array_equal(np.asarray(f(plain)), np.asarray(f(linear)))


def test_tangent_arithmetic_against_finite_differences():
    x = Tangent(0.7, np.array([1.0, 0.0]))
    y = Tangent(1.9, np.array([0.0, 1.0]))
    from orthograsp.concepts.tangents import TANGENT_FUNCTIONS as F

    def fn(a, b):
        return (F["sqrt"](a * b + 1) / (2 - a) ** 1.5 + F["atan2"](b, a) - abs(a - b) % 0.35
                + F["hypot"](a, b) * F["cos"](b) + 3 ** a + a ** b - F["log"](b) / a + F["asin"](a / 2))

    v = fn(x, y)
    assert float(v) == fn(0.7, 1.9)  # the value: the plain float computation
    h = 1e-6
    fd = [(fn(0.7 + h, 1.9) - fn(0.7 - h, 1.9)) / (2 * h), (fn(0.7, 1.9 + h) - fn(0.7, 1.9 - h)) / (2 * h)]
    np.testing.assert_allclose(v.t, fd, rtol=1e-8)
