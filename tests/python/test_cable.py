"""The cable element from Python: a lever pulled by a cable over a ground guide point.

The lever (length l) is hinged at the ground origin with a torsional spring k; a cable with
tension T runs from its tip P over the guide G to an anchor. At equilibrium
k theta = T (P x u)_z with u = (G - P)/|G - P|: theta is found here by scipy's brentq on
that scalar equation, independently of the kernel, and both solvers must match it."""
import numpy as np
import pytest
from scipy.optimize import brentq

import orthograsp as og

L, K, T = 0.1, 0.5, 3.0
GUIDE, ANCHOR = np.array([0.1, 0.08]), np.array([0.3, 0.08])


def lever_spec(path=("lever/tip", "ground/G", "ground/A"), tension=T):
    s = og.ModelSpec("cable_lever")
    s.add_body("lever", 0.1, 1e-4, com=[L / 2, 0.0])
    s.add_point("ground", "O", [0.0, 0.0])
    s.add_point("ground", "G", GUIDE.tolist())
    s.add_point("ground", "A", ANCHOR.tolist())
    s.add_point("lever", "O", [0.0, 0.0])
    s.add_point("lever", "tip", [L, 0.0])
    s.add_revolute("hinge", "ground/O", "lever/O")
    s.add_joint_spring("spring", "hinge", K, damping=2e-3)
    s.add_cable("tendon", list(path), tension)
    return s


def pose(theta):
    return np.array([0.5 * L * np.cos(theta), 0.5 * L * np.sin(theta), theta])


def cable_moment(theta):
    p = L * np.array([np.cos(theta), np.sin(theta)])
    u = (GUIDE - p) / np.linalg.norm(GUIDE - p)
    return T * (p[0] * u[1] - p[1] * u[0])


THETA = brentq(lambda th: K * th - cable_moment(th), 0.0, 1.5, xtol=1e-15)


def test_cable_length_and_energy():
    m = og.Model(lever_spec())
    q = pose(0.3)
    p = L * np.array([np.cos(0.3), np.sin(0.3)])
    length = np.linalg.norm(GUIDE - p) + np.linalg.norm(ANCHOR - GUIDE)
    assert og.cable_length(m, q, "tendon") == pytest.approx(length, rel=1e-14)
    spring = 0.5 * K * 0.3**2
    assert og.potential_energy(m, 0.0, q) == pytest.approx(spring + T * length, rel=1e-13)
    assert m.force_info("tendon")["type"] == "cable"
    assert m.force_info("tendon")["path"] == ["lever/tip", "ground/G", "ground/A"]


def test_lever_static_equilibrium_is_the_torque_balance():
    assert 0.2 < THETA < 1.4
    r = og.StaticSolver(og.Model(lever_spec()), og.StaticOptions()).solve(pose(0.0))
    assert r.success
    assert r.q[2] == pytest.approx(THETA, abs=1e-9)


def test_lever_dynamic_equilibrium():
    o = og.DynamicOptions()
    o.t_end = 20.0
    o.settle_kinetic_energy = 1e-14
    o.settle_speed = 1e-7
    r = og.DynamicSolver(og.Model(lever_spec()), o).solve(pose(0.0))
    assert r.status == "settled"
    assert r.q[2] == pytest.approx(THETA, abs=1e-6)


@pytest.mark.parametrize("path, tension, fragment", [
    (["lever/tip"], T, "at least 2"),
    (["lever/tip", "ground/nowhere"], T, "nowhere"),
    (["lever/tip", "ground/G", "ground/G"], T, "coincide"),
    (["lever/tip", "ground/G"], float("nan"), "tension"),
    (["lever/tip", "ground/G"], -1.0, ">= 0"),
])
def test_bad_cable_names_it(path, tension, fragment):
    with pytest.raises(ValueError, match=fragment) as e:
        og.Model(lever_spec(path, tension))
    assert "cable 'tendon'" in str(e.value)


def test_cable_length_of_a_non_cable_is_an_error():
    m = og.Model(lever_spec())
    with pytest.raises(ValueError, match="not a cable"):
        og.cable_length(m, pose(0.0), "spring")
    with pytest.raises(ValueError, match="unknown force element"):
        og.cable_length(m, pose(0.0), "nothing")
