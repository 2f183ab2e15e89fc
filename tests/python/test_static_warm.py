"""Warm static solves (StaticSolver.solve_warm): continuation from the neighbouring design
in a sweep gives the cold solve's grasp (same touching contacts, F_hold within 1e-6
relative), and falls back to the full multistart when the grasp changes character."""
import numpy as np
import pytest

import orthograsp as og
from orthograsp.concepts import build, exemplary
from orthograsp.engine import static_options


def _solver(**params):
    built = build(exemplary(**params), "static")
    starts = np.asarray(built.rc.static.starts, dtype=float).reshape(-1, 2)
    return og.StaticSolver(built.model, static_options(built)), built.q0, starts


def test_sweep_in_object_diameter_continues_and_matches_cold_solves():
    previous = None
    outcomes = []
    for d in np.arange(60.0, 70.01, 2.5):
        solver, q0, starts = _solver(D_obj_mm=float(d))
        cold = solver.solve_multistart(q0, starts)
        assert cold.status == "converged", cold.reason
        assert cold.warm_start == og.WarmStartOutcome.NotUsed
        if previous is not None:
            warm = solver.solve_warm(previous, q0=q0, starts=starts)
            assert warm.status == "converged", warm.reason
            outcomes.append(warm.warm_start)
            assert sorted(warm.grasp.touching) == sorted(cold.grasp.touching)
            assert warm.grasp.hold_force == pytest.approx(cold.grasp.hold_force, rel=1e-6)
            previous = warm
        else:
            previous = cold
    assert og.WarmStartOutcome.Continued in outcomes


def test_changed_touching_set_falls_back_to_the_multistart():
    small, q0s, starts_s = _solver(D_obj_mm=60.0)
    previous = small.solve_multistart(q0s, starts_s)
    solver, q0, starts = _solver(D_obj_mm=75.0)
    cold = solver.solve_multistart(q0, starts)
    assert sorted(previous.grasp.touching) != sorted(cold.grasp.touching)  # palm joins at 75 mm
    warm = solver.solve_warm(previous, q0=q0, starts=starts)
    assert warm.warm_start == og.WarmStartOutcome.FellBack
    assert "warm start not kept" in warm.reason
    assert sorted(warm.grasp.touching) == sorted(cold.grasp.touching)
    assert warm.grasp.hold_force == pytest.approx(cold.grasp.hold_force, rel=1e-6)
    # Without q0 / starts the previous multistart's inputs are used.
    again = solver.solve_warm(previous)
    assert again.status == "converged"


def test_bad_warm_inputs_raise():
    solver, q0, starts = _solver()
    cold = solver.solve_multistart(q0, starts)
    with pytest.raises(ValueError):
        solver.solve_warm(cold, q_hint=np.zeros(3))
    with pytest.raises(ValueError):
        solver.solve_warm(cold, q_hint=np.full(q0.size, np.nan))
