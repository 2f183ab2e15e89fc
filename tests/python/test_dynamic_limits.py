"""The dynamic solver's input and resource limits from Python: an empty model raises
(solve and simulate, dense and KLU) instead of crashing, the wall-time limit and the
history bound act, and the degradation record is typed and exposed."""
import numpy as np
import pytest

import orthograsp as og


def pendulum():
    s = og.ModelSpec("pendulum")
    s.add_body("bob", 0.5, 2e-3)
    s.add_point("ground", "O", [0, 0])
    s.add_point("bob", "pivot", [0, 0.3])
    s.add_point("bob", "c", [0, 0])
    s.add_revolute("hinge", "ground/O", "bob/pivot")
    s.add_constant_force("gravity", "bob/c", [0, -0.5 * 9.81])
    return og.Model(s), np.array([0.3 * np.sin(1.0), -0.3 * np.cos(1.0), 1.0])


@pytest.mark.parametrize("linear_solver", ["dense", "klu"])
def test_empty_model_raises(linear_solver):
    o = og.DynamicOptions()
    o.linear_solver = linear_solver
    # refused where it is built (the API boundary); the solver's own check is a ctest
    with pytest.raises(ValueError, match="no bodies besides ground"):
        og.DynamicSolver(og.Model(og.ModelSpec()), o)


def test_wall_time_limit():
    m, q0 = pendulum()
    o = og.DynamicOptions()
    o.max_wall_time = 1e-9
    r = og.DynamicSolver(m, o).solve(q0)
    assert r.status == "failed" and not r.success and "max_wall_time" in r.reason


def test_history_is_bounded_and_says_so():
    m, q0 = pendulum()
    o = og.DynamicOptions()
    o.record_history = True
    o.history_interval = 1e-9
    o.max_history_samples = 500
    r = og.DynamicSolver(m, o).simulate(q0, None, 1.0)
    assert r.status == "completed"
    assert len(r.history.t) <= 500 and r.history.decimation >= 2**21
    assert np.all(np.diff(r.history.t) > 0)


def test_degradation_is_typed():
    m, q0 = pendulum()
    r = og.DynamicSolver(m, og.DynamicOptions()).simulate(q0, None, 1.0)
    d = r.degradation
    assert isinstance(d, og.Degradation)
    assert d.degraded is False and d.retries_used == 0 and d.order_capped is False and d.fallbacks == []
    assert 3 <= d.max_order_used <= 5
