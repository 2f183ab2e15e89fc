"""StaticSolver from Python: options, results, multistart, errors, the GIL released.

Tolerances: indentation 1e-6 relative to (F/K)^(1/n); Eq 17 multipliers 1e-8 relative;
both backends 1e-6 relative.
"""
import threading

import numpy as np
import pytest

import orthograsp as og
from conftest import disk_on_segment_spec, four_bar_guess, four_bar_spec

FORCE = 10.0


def pressed_disk(stiffness):
    s = disk_on_segment_spec(stiffness=stiffness, exponent=1.5)
    s.add_constant_force("press", "disk/c", [0.0, -FORCE])
    s.set_grasp_rule("disk", {})  # the object placed at a multistart's starts
    return og.Model(s)


def disk_options(backend="ipopt"):
    o = og.StaticOptions()
    o.backend = backend
    o.fixed_coordinates = [0, 2]  # x and spin carry no energy
    return o


def test_options_defaults_and_validation():
    o = og.StaticOptions()
    assert o.backend == "ipopt" and o.hessian == "exact"
    assert o.constraint_tolerance == 1e-9 and o.stiffness_stages == []
    with pytest.raises(ValueError):
        o.backend = "fmincon"
    with pytest.raises(ValueError):
        o.hessian = "bfgs"
    o.fixed_coordinates = [7]
    with pytest.raises(ValueError):
        og.StaticSolver(pressed_disk(1e6), o)


@pytest.mark.parametrize("backend", ["ipopt", "slsqp"])
@pytest.mark.parametrize("stiffness", [1e5, 1e7, 1e9])
def test_disk_indentation(backend, stiffness):
    expected = (FORCE / stiffness) ** (1 / 1.5)
    r = og.StaticSolver(pressed_disk(stiffness), disk_options(backend)).solve(
        np.array([0.0, 0.02 - 0.5 * expected, 0.0]))
    assert r.status == "converged", r.reason
    assert r.success
    assert abs(r.contacts[0].indentation - expected) <= 1e-6 * expected
    assert abs(r.contacts[0].normal_force - FORCE) <= 1e-6 * FORCE
    assert r.statistics["constraint_residual"] <= 1e-9
    assert isinstance(r.q, np.ndarray) and r.q.shape == (3,)


def spring_four_bar():
    s = four_bar_spec()
    s.add_joint_spring("rocker_spring", "D", 0.5, rest=1.3)
    s.add_constant_torque("input", "crank", 0.02)
    return og.Model(s)


@pytest.mark.parametrize("backend", ["ipopt", "slsqp"])
def test_four_bar_multipliers_equal_eq17(backend):
    model = spring_four_bar()
    o = og.StaticOptions()
    o.backend = backend
    r = og.StaticSolver(model, o).solve(four_bar_guess(model, 0.8))
    assert r.success, r.reason
    J = og.constraint_jacobian(model, r.q)
    f = -og.potential_gradient(model, np.inf, r.q)
    lam17 = np.linalg.solve(J @ J.T, J @ f)
    assert np.max(np.abs(r.lam - lam17)) <= 1e-8 * np.max(np.abs(lam17))
    # Equilibrium: Phi_q^T lambda = f on every coordinate.
    assert np.max(np.abs(J.T @ r.lam - f)) <= 1e-6 * np.max(np.abs(f))
    assert len(r.reactions) == 4 and r.reactions[0].joint == "O"
    assert r.stability.verdict == "stable"


def test_backends_agree_on_four_bar():
    model = spring_four_bar()
    q = []
    for backend in ("ipopt", "slsqp"):
        o = og.StaticOptions()
        o.backend = backend
        q.append(og.StaticSolver(model, o).solve(four_bar_guess(model, 0.8)).q)
    assert np.max(np.abs(q[0] - q[1])) <= 1e-6 * np.max(np.abs(q[0]))


def test_lbfgs_hessian_reaches_the_same_point():
    model = spring_four_bar()
    o = og.StaticOptions()
    exact = og.StaticSolver(model, o).solve(four_bar_guess(model, 0.8))
    o.hessian = "lbfgs"
    lbfgs = og.StaticSolver(model, o).solve(four_bar_guess(model, 0.8))
    assert lbfgs.success, lbfgs.reason
    assert np.max(np.abs(exact.q - lbfgs.q)) <= 1e-6


def test_multistart_reports_statistics_and_minima():
    o = disk_options()
    o.fixed_coordinates = [2]  # the disk may slide along the floor: neutral in x
    o.stiffness_stages = [1e5, 1e7]
    solver = og.StaticSolver(pressed_disk(1e9), o)
    starts = np.array([[0.0, 0.0199], [0.01, 0.0199], [0.01, 0.0199]])
    r = solver.solve_multistart(np.array([0.0, 0.0199, 0.0]), starts)
    for key in ("starts_tried", "starts_converged", "starts_kept", "iterations", "wall_time",
                "objective_evaluations", "hessian_evaluations"):
        assert key in r.statistics
    assert r.statistics["starts_tried"] == 3
    # Only one body (ground) touches the disk, and the net contact force balances the
    # press, not zero: no point holds it.
    assert r.status == "no_grasp"
    assert not any(m.grasp.holds for m in r.minima)
    assert sum(m.starts for m in r.minima) == 3
    # The two equal starts merged; the start at x = 0 is a different point.
    assert sorted(m.starts for m in r.minima) == [1, 2]


def test_grid_starts():
    g = og.grid_starts(-0.09, 0.0, -0.045, -0.015, 0.015)
    assert g.shape == (7 * 3, 2)
    assert np.allclose(g[0], [-0.09, -0.045]) and np.allclose(g[-1], [0.0, -0.015])
    with pytest.raises(ValueError):
        og.grid_starts(0, 1, 0, 1, 0.0)


def test_bad_inputs_raise():
    solver = og.StaticSolver(pressed_disk(1e6), disk_options())
    with pytest.raises(ValueError):
        solver.solve(np.zeros(2))
    with pytest.raises(ValueError):
        solver.solve(np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(ValueError):
        solver.solve_multistart(np.zeros(3), np.zeros((2, 4)))  # x, y and the angle at most
    no_object = og.StaticSolver(og.Model(disk_on_segment_spec(stiffness=1e6, exponent=1.5)), disk_options())
    with pytest.raises(og.ModelError, match="object"):
        no_object.solve_multistart(np.zeros(3), np.zeros((1, 2)))


def test_threads_give_the_same_numbers_as_sequential_runs():
    solver = og.StaticSolver(spring_four_bar(), og.StaticOptions())
    guesses = [four_bar_guess(solver.model, t) for t in (0.6, 0.8, 1.0, 1.2)]
    sequential = [solver.solve(g).q for g in guesses]
    threaded = [None] * len(guesses)

    def run(i):
        threaded[i] = solver.solve(guesses[i]).q

    workers = [threading.Thread(target=run, args=(i,)) for i in range(len(guesses))]
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    for a, b in zip(sequential, threaded):
        assert np.array_equal(a, b)


def test_disk_indentation_with_mumps_and_without_warm_start():
    # Ipopt with the dense KKT solver (default) and with MUMPS, warm and cold stages, loose
    # and tight intermediate tolerances: the same verified point within 1e-9 m.
    backend = "ipopt"
    results = []
    for linear_solver, warm, stage_tol in (("dense", True, 1e-6), ("mumps", True, 1e-6), ("dense", False, 0.0)):
        o = disk_options(backend)
        o.linear_solver, o.warm_start, o.stage_tolerance = linear_solver, warm, stage_tol
        o.stiffness_stages = [1e5, 1e7]
        r = og.StaticSolver(pressed_disk(1e9), o).solve(np.array([0.0, 0.0199, 0.0]))
        assert r.success, r.reason
        results.append(r.q)
    for q in results[1:]:
        assert np.max(np.abs(q - results[0])) <= 1e-9


def test_linear_solver_option():
    o = og.StaticOptions()
    assert o.linear_solver == "dense" and o.warm_start and o.stage_tolerance == 1e-6
    o.linear_solver = "mumps"
    assert o.linear_solver == "mumps"
    with pytest.raises(ValueError):
        o.linear_solver = "ma57"


def test_multistart_same_minima_with_every_speed_option():
    # Multistart on the spring four-bar's crank angle is not available (no object), so use
    # the disk: dense vs MUMPS, warm vs cold, threads 1 vs 2 give the same minima.
    starts = np.array([[0.0, 0.0199], [0.01, 0.0199], [0.01, 0.0199], [0.005, 0.0195]])
    ref = None
    for linear_solver, warm, threads in (("mumps", False, 1), ("dense", True, 1), ("dense", True, 2)):
        o = disk_options()
        o.fixed_coordinates = [2]
        o.stiffness_stages = [1e5, 1e7]
        o.linear_solver, o.warm_start, o.threads = linear_solver, warm, threads
        if not warm:
            o.stage_tolerance = 0.0
        r = og.StaticSolver(pressed_disk(1e9), o).solve_multistart(np.array([0.0, 0.0199, 0.0]), starts)
        minima = sorted((round(m.q[0], 6), m.starts) for m in r.minima)
        if ref is None:
            ref = (r.status, minima, [m.q for m in r.minima])
        else:
            assert (r.status, minima) == ref[:2]
