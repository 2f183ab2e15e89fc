"""Bad input raises ValueError (or a subclass) naming the culprit; nothing crashes."""
import math

import numpy as np
import pytest

import orthograsp as og
from conftest import disk_on_segment_spec, four_bar_spec


def build(mutate):
    s = four_bar_spec()
    mutate(s)
    return og.Model(s)


@pytest.mark.parametrize("mass,inertia", [(0.0, 1e-6), (-1.0, 1e-6), (1.0, 0.0), (1.0, -1e-6),
                                          (math.nan, 1e-6), (1.0, math.inf)])
def test_non_physical_body(mass, inertia):
    with pytest.raises(ValueError, match="body 'extra'"):
        build(lambda s: s.add_body("extra", mass, inertia))


def test_zero_length_segment():
    s = disk_on_segment_spec()
    s.add_segment("dot", "ground", [0.01, 0.02], [0.01, 0.02])
    with pytest.raises(ValueError, match="shape 'dot'.*zero length"):
        og.Model(s)


def test_joint_naming_unknown_body_or_point():
    with pytest.raises(ValueError, match="joint 'J'.*unknown body 'nobody'"):
        build(lambda s: s.add_revolute("J", "nobody/x", "crank/tip"))
    with pytest.raises(ValueError, match="joint 'J'.*unknown point 'nowhere'"):
        build(lambda s: s.add_revolute("J", "crank/nowhere", "coupler/tip"))
    with pytest.raises(ValueError, match="body/point"):
        build(lambda s: s.add_revolute("J", "crank", "coupler/tip"))


def test_contact_naming_unknown_shape_or_same_body():
    s = disk_on_segment_spec()
    s.add_contact("ghost", "disk_shape", "no_such_segment")
    with pytest.raises(ValueError, match="contact pair 'ghost'.*unknown shape 'no_such_segment'"):
        og.Model(s)
    s = disk_on_segment_spec()
    s.add_segment("rim", "disk", [0.0, 0.0], [0.01, 0.0])
    s.add_contact("self", "disk_shape", "rim")
    with pytest.raises(ValueError, match="contact pair 'self'.*both shapes are on body 'disk'"):
        og.Model(s)


def test_nan_and_inf_values():
    with pytest.raises(ValueError, match="point 'crank/bad'"):
        build(lambda s: s.add_point("crank", "bad", [math.nan, 0.0]))
    with pytest.raises(ValueError, match="force element 'spring'.*stiffness"):
        build(lambda s: s.add_joint_spring("spring", "O", math.inf))
    s = disk_on_segment_spec(stiffness=math.nan)
    with pytest.raises(ValueError, match="contact pair 'floor_contact'.*contact stiffness"):
        og.Model(s)
    s = disk_on_segment_spec()
    s.add_constant_force("push", "disk/c", [0.0, math.inf])
    with pytest.raises(ValueError, match="force element 'push'"):
        og.Model(s)


def test_prismatic_with_lower_above_upper():
    def mutate(s):
        s.add_body("slider", 0.01, 1e-6)
        s.add_point("slider", "p", [0.0, 0.0])
        s.add_prismatic("slide", "ground/O", "slider/p", axis=[1.0, 0.0], lower=0.05, upper=0.01)
    with pytest.raises(ValueError, match="joint 'slide'.*lower limit"):
        build(mutate)


def test_other_bad_descriptions():
    with pytest.raises(ValueError, match="restitution"):
        og.Model(_with_restitution(0.0))
    with pytest.raises(ValueError, match="unknown contact law 'rubber'"):
        disk_on_segment_spec(law="rubber")
    with pytest.raises(ValueError, match="name used twice"):
        build(lambda s: s.add_body("crank", 1.0, 1.0))
    with pytest.raises(ValueError, match="reserved"):
        build(lambda s: s.add_body("ground", 1.0, 1.0))
    with pytest.raises(ValueError, match="unknown pressure profile"):
        build(lambda s: s.add_actuator("cyl", "ground/D", "crank/tip", 1e-5, 1e6, profile="sine"))
    with pytest.raises(ValueError, match="force element 'cyl'.*area"):
        build(lambda s: s.add_actuator("cyl", "ground/D", "crank/tip", 0.0, 1e6))


def _with_restitution(cr):
    s = og.ModelSpec("r")
    s.add_body("disk", 0.1, 1e-5)
    s.add_circle("c", "disk", [0, 0], 0.01)
    s.add_segment("s", "ground", [0, 0], [1, 0])
    s.add_contact("k", "c", "s", law="hunt_crossley", restitution=cr)
    return s


def test_bad_state_input(four_bar):
    m = four_bar
    q = np.zeros(m.num_coordinates)
    with pytest.raises(ValueError, match="argument 'q': has 4 entries, expected 9"):
        og.constraint_residual(m, np.zeros(4))
    bad = q.copy()
    bad[2] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        og.potential_energy(m, 0.0, bad)
    with pytest.raises(ValueError, match="NaN"):
        og.assemble(m, bad)
    with pytest.raises(ValueError, match="unknown joint 'Z'"):
        og.assemble(m, q, joints={"Z": 0.1})
    with pytest.raises(ValueError, match="argument 'onset': has 5 entries, expected 1"):
        og.generalized_forces(og.Model(disk_on_segment_spec()), 0.0, np.zeros(3), np.zeros(3), np.zeros(5))


def test_impossible_closure_is_an_assembly_error():
    m = og.Model(four_bar_spec(0.02, 0.01, 0.01, 0.2))
    with pytest.raises(og.AssemblyError, match="joint '"):
        og.assemble(m, np.zeros(9), joints={"O": 0.3})
    assert issubclass(og.AssemblyError, RuntimeError) and issubclass(og.ModelError, ValueError)


def test_joint_hold_on_a_grounded_joint_is_accepted():
    """A joint hold acts on both of its joint's bodies; one of them may be ground."""
    s = og.ModelSpec("r")
    s.add_body("link", 0.1, 1e-4, com=[0.05, 0])
    s.add_point("ground", "p", [0, 0])
    s.add_point("link", "p", [0, 0])
    s.add_revolute("j", "ground/p", "link/p")
    s.add_joint_hold("h", "j", 0.3, 10.0, 0.1, 0.15)
    m = og.Model(s)
    q = og.assemble(m, np.array([0.05, 0.0, 0.0]), joints={"j": 0.0})
    assert og.potential_energy(m, 0.0, q) == pytest.approx(0.5 * 10.0 * 0.3**2)
    assert og.potential_energy(m, 0.2, q) == 0.0  # released
    with pytest.raises(ValueError, match="force element 'push'.*acts on ground"):
        s.add_constant_force("push", "ground/p", [1.0, 0.0])
        og.Model(s)
