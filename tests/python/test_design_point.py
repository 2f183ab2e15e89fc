"""DesignPoint: a concept moved to new parameter values re-reads only the sections that read a
changed value, and is bitwise the fresh build (resolved values, kernel model, start, solve)."""
import numpy as np
import pytest

from orthograsp import load_concept
from orthograsp.concepts import ConceptError, build
from orthograsp.engine import DesignPoint, evaluate

SHIPPED = ("exemplary", "lever", "tendon_glove", "motor_oval")


def _steps(concept, rng, n):
    """n designs: one to three parameters moved by up to ±10 % each (some back to a value seen)."""
    names = sorted(concept.parameters)
    out = []
    for _ in range(n):
        picked = rng.choice(names, size=int(rng.integers(1, 4)), replace=False)
        out.append({p: concept.parameters[p] * (0.9 + 0.2 * rng.random()) for p in picked})
    return out + [{}]  # and the file's own values again


@pytest.mark.parametrize("name", SHIPPED)
@pytest.mark.parametrize("kind", ["static", "dynamic"])
def test_every_update_is_bitwise_the_fresh_build(name, kind):
    concept = load_concept(name)
    point = DesignPoint(concept, kind)
    rng = np.random.default_rng(7)
    checked = 0
    for values in _steps(concept, rng, 12):
        try:
            fresh = build(concept.with_overrides(values, validate=False), kind)
        except ConceptError as exc:  # a value the concept rejects: the point rejects it too, alike
            with pytest.raises(ConceptError) as err:
                point.built(values)
            assert str(err.value) == str(exc)
            continue
        moved = point.built(values)
        assert repr(moved.rc) == repr(fresh.rc)  # every resolved value, floats by repr (exact)
        assert moved.q0.tobytes() == fresh.q0.tobytes()
        assert moved.model.num_coordinates == fresh.model.num_coordinates
        checked += 1
    assert checked >= 6
    assert point.sections_reused > 0  # it did reuse sections, or there was nothing to show


@pytest.mark.parametrize("name", ["exemplary", "lever"])
def test_solves_after_updates_are_bitwise_the_fresh_ones(name):
    concept = load_concept(name)
    point = DesignPoint(concept)
    swept = sorted(concept.parameters)[:2]
    for k in range(4):
        values = {p: concept.parameters[p] * (0.95 + 0.03 * k) for p in swept}
        a = point.evaluate(values)
        b = evaluate(concept.with_overrides(values), "static")
        assert a.status == b.status and a.reason == b.reason
        assert (a.q is None) == (b.q is None)
        if a.q is not None:
            assert a.q.tobytes() == b.q.tobytes()
        ra, rb = a.row(), b.row()
        ra.pop("solve_time_s"), rb.pop("solve_time_s")
        assert repr(ra) == repr(rb)


def test_a_parameter_that_only_the_actuator_reads_reuses_the_rest():
    point = DesignPoint(load_concept("exemplary"))
    point.built({"pressure_MPa": 1.0})
    before = point.sections_reused
    point.built({"pressure_MPa": 1.1})
    reused = point.sections_reused - before
    assert reused >= 12  # every section but the ones reading the pressure (actuators)


def test_bad_values_and_arguments_are_named():
    point = DesignPoint(load_concept("exemplary"))
    with pytest.raises(ConceptError, match="parameters.nope"):
        point.built({"nope": 1.0})
    with pytest.raises(ConceptError, match="parameters.L_T_mm"):
        point.built({"L_T_mm": "wide"})
    with pytest.raises(TypeError, match="Concept"):
        DesignPoint("exemplary")
    with pytest.raises(ValueError, match="model"):
        DesignPoint(load_concept("exemplary"), "quasi")


def test_a_section_is_read_again_exactly_when_what_it_read_changed():
    from orthograsp.concepts.section_cache import SectionCache

    cache = SectionCache()
    calls = []

    def resolve(values):
        seen, = cache.recorders(values)
        one = cache.read("one", (), lambda: calls.append("one") or seen["a"] * 2)
        whole = cache.read("whole", (), lambda: calls.append("whole") or sum(seen.values()))
        after = cache.read("after", (one,), lambda: calls.append("after") or one + 1)
        return one, whole, after

    assert resolve({"a": 1.0, "b": 2.0}) == (2.0, 3.0, 3.0)
    assert resolve({"a": 1.0, "b": 5.0}) == (2.0, 6.0, 3.0)  # b: only the section reading every value
    assert resolve({"a": -0.0, "b": 5.0}) == (-0.0, 5.0, 1.0)
    assert resolve({"a": 0.0, "b": 5.0}) == (0.0, 5.0, 1.0)  # -0.0 and 0.0 are different values
    assert calls == ["one", "whole", "after", "whole", "one", "whole", "after", "one", "whole", "after"]
