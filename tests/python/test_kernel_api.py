"""The kernel from Python: models built with numpy, every evaluation callable, and the
numbers checked against independent numpy computations or finite differences."""
import numpy as np
import pytest

import orthograsp as og
from conftest import disk_on_segment_spec, four_bar_guess, four_bar_spec


def rot(phi):
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s], [s, c]])


def fd_jacobian(fn, x, h=1e-6):
    f0 = np.atleast_1d(fn(x))
    J = np.zeros((f0.size, x.size))
    for i in range(x.size):
        e = np.zeros_like(x)
        e[i] = h
        J[:, i] = (np.atleast_1d(fn(x + e)) - np.atleast_1d(fn(x - e))) / (2 * h)
    return J


def test_model_inspection(four_bar):
    m = four_bar
    assert m.num_bodies == 4 and m.num_coordinates == 9 and m.num_constraints == 8
    assert m.body_names == ["ground", "crank", "coupler", "rocker"]
    assert m.joint_names == ["O", "A", "B", "D"]
    assert m.coordinate_index("coupler") == 3
    assert m.joint_info("A")["type"] == "revolute"
    assert m.body_info("crank")["com"] == pytest.approx([0.01, 0.0])
    assert "crank/tip" in m.point_names


def test_assembly_and_constraints_match_numpy(four_bar):
    m = four_bar
    theta = 0.7
    q = og.assemble(m, four_bar_guess(m, theta), joints={"O": theta})
    # Independent residual: joint points from each body's centre-of-mass pose.
    def world(body, local):
        i = m.coordinate_index(body)
        com = np.array(m.body_info(body)["com"])
        return q[i:i + 2] + rot(q[i + 2]) @ (np.asarray(local) - com)
    assert np.allclose(world("crank", [0, 0]), [0, 0], atol=1e-12)
    assert np.allclose(world("crank", [0.02, 0]), world("coupler", [0, 0]), atol=1e-12)
    assert np.allclose(world("coupler", [0.07, 0]), world("rocker", [0.05, 0]), atol=1e-12)
    assert np.allclose(world("rocker", [0, 0]), [0.06, 0], atol=1e-12)
    assert np.allclose(og.point_position(m, q, "coupler/tip"), world("coupler", [0.07, 0]), atol=1e-14)
    assert np.abs(og.constraint_residual(m, q)).max() < 1e-12
    assert og.joint_coordinates(m, q)[0] == pytest.approx(theta, abs=1e-12)
    # Jacobian and second-order terms against finite differences, at an off-manifold point too.
    rng = np.random.default_rng(1)
    for x in (q, q + 0.01 * rng.standard_normal(q.size)):
        J = og.constraint_jacobian(m, x)
        assert np.allclose(J, fd_jacobian(lambda y: og.constraint_residual(m, y), x), atol=1e-8)
        v = rng.standard_normal(x.size)
        Jv = og.constraint_velocity_jacobian(m, x, v)
        assert np.allclose(Jv, fd_jacobian(lambda y: og.constraint_jacobian(m, y) @ v, x), atol=1e-7)
        assert np.allclose(og.constraint_gamma(m, x, v), -Jv @ v, atol=1e-7)
        w = rng.standard_normal(m.num_constraints)
        H = og.constraint_hessian_contraction(m, x, w)
        assert np.allclose(H, fd_jacobian(lambda y: og.constraint_jacobian(m, y).T @ w, x), atol=1e-7)


def test_mass_and_energy(four_bar):
    m = four_bar
    d = og.mass_diagonal(m)
    assert d[0] == d[1] == 0.01 and d[2] == pytest.approx(0.01 * 0.02**2 / 12)
    v = np.arange(9.0)
    assert og.kinetic_energy(m, v) == pytest.approx(0.5 * np.sum(d * v * v))


def test_spring_actuator_energy_and_forces():
    s = four_bar_spec()
    s.add_joint_spring("crank_spring", "O", stiffness=0.5, rest=0.2, damping=0.01)
    s.add_actuator("cyl", "ground/D", "crank/tip", area=5e-5, pressure=1e6, profile="smooth", start_time=0.0,
                   end_time=0.1)
    m = og.Model(s)
    q = og.assemble(m, four_bar_guess(m, 0.7), joints={"O": 0.7})
    tip = og.point_position(m, q, "crank/tip")
    length = np.linalg.norm(tip - np.array([0.06, 0.0]))
    V_expected = 0.5 * 0.5 * (0.7 - 0.2) ** 2 - 1e6 * 5e-5 * length
    assert og.potential_energy(m, 1.0, q) == pytest.approx(V_expected, rel=1e-12)
    # Half-way through the smoothstep ramp the pressure is half.
    V_mid = 0.5 * 0.5 * (0.7 - 0.2) ** 2 - 0.5e6 * 5e-5 * length
    assert og.potential_energy(m, 0.05, q) == pytest.approx(V_mid, rel=1e-12)
    # The actuator's force, the same profile: area x pressure, half of it mid-ramp, 0 before it.
    assert og.actuator_force(m, "cyl", 1.0) == pytest.approx(50.0, rel=1e-15)
    assert og.actuator_force(m, "cyl", float("inf")) == pytest.approx(50.0, rel=1e-15)
    assert og.actuator_force(m, "cyl", 0.05) == pytest.approx(25.0, rel=1e-12)
    assert og.actuator_force(m, "cyl", -1.0) == 0.0
    with pytest.raises(og.ModelError, match="'crank_spring' is not a point actuator"):
        og.actuator_force(m, "crank_spring", 1.0)
    with pytest.raises(ValueError, match="t"):
        og.actuator_force(m, "cyl", float("nan"))
    g = og.potential_gradient(m, 1.0, q)
    assert np.allclose(g, fd_jacobian(lambda y: og.potential_energy(m, 1.0, y), q)[0], atol=1e-7)
    H = og.potential_hessian(m, 1.0, q)
    assert np.allclose(H, fd_jacobian(lambda y: og.potential_gradient(m, 1.0, y), q), atol=1e-5)
    v = np.linspace(-1, 1, 9)
    f, dfdq, dfdv = og.generalized_force_jacobians(m, 1.0, q, v)
    assert np.allclose(f, og.generalized_forces(m, 1.0, q, v))
    assert np.allclose(og.generalized_forces(m, 1.0, q, np.zeros(9)), -g)
    assert np.allclose(dfdv, fd_jacobian(lambda y: og.generalized_forces(m, 1.0, q, y), v), atol=1e-8)
    assert np.allclose(dfdq, fd_jacobian(lambda y: og.generalized_forces(m, 1.0, y, v), q), atol=1e-5)


def test_contact_reports_match_hertz():
    K, n, r = 1e6, 1.5, 0.02
    m = og.Model(disk_on_segment_spec(K, n))
    depth = 1e-4
    q = np.array([0.03, r - depth, 0.0])
    (rep,) = og.contact_reports(m, 0.0, q)
    assert rep.name == "floor_contact" and rep.active
    assert rep.gap == pytest.approx(-depth, rel=1e-9)
    assert rep.normal_force == pytest.approx(K * depth**n, rel=1e-9)
    assert np.allclose(rep.normal, [0, 1]) and np.allclose(rep.point, [0.03, 0.0])
    assert rep.segment_case == 1 and rep.along == pytest.approx(0.65)
    # The generalized force on the disk is the contact force.
    f = og.generalized_forces(m, 0.0, q, np.zeros(3))
    assert np.allclose(f, [0.0, K * depth**n, 0.0], rtol=1e-9)
    # Beyond the end of the segment the endpoint case of Eq 6 applies.
    q_end = np.array([0.1 + 0.01, 0.01, 0.0])
    (rep,) = og.contact_reports(m, 0.0, q_end)
    assert rep.segment_case == 2
    assert rep.gap == pytest.approx(np.hypot(0.01, 0.01) - r, rel=1e-12)
    # Inequalities are empty for this model but callable.
    assert og.inequality_values(m, q).size == 0


def test_hunt_crossley_family_uses_onset_velocity():
    m = og.Model(disk_on_segment_spec(1e6, 1.5, law="zhiying_qishao"))
    info = m.contact_info("floor_contact")
    cr = 0.5
    assert info["hysteresis_factor"] == pytest.approx(3 * (1 - cr**2) * np.exp(2 * (1 - cr)) / 4)
    q = np.array([0.0, 0.02 - 1e-4, 0.0])
    v = np.array([0.0, -0.2, 0.0])  # approaching: indentation rate +0.2
    (rep,) = og.contact_reports(m, 0.0, q, v, onset=np.array([0.4]))
    elastic = 1e6 * 1e-4**1.5
    assert rep.normal_force == pytest.approx(elastic * (1 + info["hysteresis_factor"] * 0.2 / 0.4), rel=1e-9)
    # Without an onset velocity the documented floor (0.01 m/s) is used.
    (rep,) = og.contact_reports(m, 0.0, q, v)
    assert rep.normal_force == pytest.approx(elastic * (1 + info["hysteresis_factor"] * 0.2 / 0.01), rel=1e-9)


def test_joint_reaction_from_multipliers(four_bar):
    m = four_bar
    q = og.assemble(m, four_bar_guess(m, 0.4), joints={"O": 0.4})
    lam = np.linspace(-1, 1, m.num_constraints)
    R = og.joint_reaction(m, q, lam, "A")
    # Revolute A: Phi = p_crank - p_coupler, so the force on the coupler (body B) is +lambda_A.
    assert np.allclose(R[:2], lam[2:4]) and abs(R[2]) < 1e-14
