"""[loads.<name>] and [gravity] in concept files.

Physics of the load element (analytic lever and spring, static against dynamic, the grasp
rule counting the load, derivatives against finite differences) is in tests/cpp/test_loads.cpp
and tests/cpp/test_kernel_derivatives.cpp; here: the concept format, the bad-input errors and the
grasp rule carrying a load on the exemplary."""
from __future__ import annotations

from importlib import resources

import numpy as np
import pytest

from orthograsp.concepts import ConceptError, build, load_concept
from orthograsp.engine import evaluate

EXEMPLARY = resources.files("orthograsp.concepts").joinpath("exemplary.toml").read_text()
UNITS_LINE = 'contact_stiffness = "N/m^n"\n'


def concept_with(tmp_path, extra: str, units: str = ""):
    text = EXEMPLARY.replace(UNITS_LINE, UNITS_LINE + units, 1) + "\n" + extra + "\n"
    path = tmp_path / "loaded.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("extra, units, field, reason", [
    ('[loads.pull]\npoint = "object/nowhere"\nforce = [1, 0]', "", "loads.pull.point", "unknown point"),
    ('[loads.pull]\npoint = "nobody/centre"\nforce = [1, 0]', "", "loads.pull.point", "nobody"),
    ('[loads.pull]\npoint = "object/centre"\nforce = ["inf", 0]', "", "loads.pull.force[0]", ""),
    ('[loads.pull]\npoint = "object/centre"\nforce = [1, 0]\naxes = "body"', "", "loads.pull.axes",
     "world axes only"),
    ('[loads.pull]\npoint = "object/centre"\nforce = [1, 0]\naxes = "sideways"', "", "loads.pull.axes", ""),
    ('[loads.pull]\npoint = "object/centre"\nforce = [1, 0]\nmoment = 1', "", "units.torque", "missing field"),
    ('[loads.pull]\npoint = "object/centre"', "", "loads.pull.force", "missing field"),
    ('[gravity]\nvector = [0, -9.81]', "", "units.acceleration", "missing field"),
    ('[gravity]\nvector = [0, "nan"]', 'acceleration = "m/s^2"\n', "gravity.vector[1]", ""),
    ('[gravity]\nvector = [0, -9.81]\ng = 1', 'acceleration = "m/s^2"\n', "gravity.g", "unknown field"),
])
def test_bad_loads_and_gravity_name_the_field(tmp_path, extra, units, field, reason):
    with pytest.raises(ConceptError) as err:
        build(load_concept(concept_with(tmp_path, extra, units)), "static")
    assert err.value.path == field and reason in err.value.reason


def test_loads_and_gravity_are_read_in_si(tmp_path):
    c = load_concept(concept_with(tmp_path, '[loads.pull]\npoint = "object/centre"\nforce = [0.5, "-2 * 1.5"]\n'
                                            'moment = 20\ndynamic_profile = "linear"\nramp_start = 0\nramp_end = 0.2\n'
                                            '[gravity]\nvector = [0, -1]',
                                  'acceleration = "g"\ntorque = "N*mm"\n'))
    rc = c.resolve("dynamic")
    ld = rc.loads["pull"]
    assert ld.force == (0.5, -3.0) and ld.moment == pytest.approx(0.02) and ld.axes == "world"
    assert (ld.dynamic_profile, ld.ramp_start, ld.ramp_end) == ("linear", 0.0, 0.2)
    assert rc.gravity == (0.0, -9.80665)
    assert load_concept("exemplary").resolve("static").loads == {}
    assert load_concept("exemplary").resolve("static").gravity is None


def test_a_load_on_the_object_is_carried_by_the_grasp(tmp_path):
    """The grasp rule's net-force check counts the load: a loaded grasp holds, and its
    contacts balance the load (net contact force = -load)."""
    pull = np.array([3.0, -2.0])
    case = evaluate(load_concept(concept_with(tmp_path, f'[loads.pull]\npoint = "object/centre"\n'
                                                        f'force = [{pull[0]}, {pull[1]}]')), "static")
    assert case.success and case.grasp["holds"]
    contacts = np.zeros(2)
    for c in case.raw.contacts:  # the forces on the circle, which is the object in every exemplary pair
        contacts += c.normal_force * np.asarray(c.normal) + c.tangential_force * np.asarray(c.tangent)
    assert np.linalg.norm(contacts + pull) <= 1e-6 * np.linalg.norm(pull)
    assert np.linalg.norm(case.grasp["net_force_N"]) <= 1e-6 * np.linalg.norm(pull)


def test_the_old_moment_unit_kind_is_refused_with_its_new_name(tmp_path):
    with pytest.raises(ConceptError) as err:
        load_concept(concept_with(tmp_path, '[loads.pull]\npoint = "object/centre"\nforce = [1, 0]\nmoment = 1',
                                  'moment = "N*m"\n')).resolve("static")
    assert err.value.path == "units.moment" and "renamed to units.torque" in err.value.reason
