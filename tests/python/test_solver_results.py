"""The solvers' results from Python: a StaticResult and a DynamicResult, both a SolveState.

The shared fields (status, q, contacts, grasp, ...) are read alike from either; the
static-only (stability, minima, warm start) and dynamic-only (time, events, history,
degradation) fields exist only on their own result; a Minimum's grasp verdict lives in
its GraspEvaluation alone.
"""

import ast
from pathlib import Path

import numpy as np

import orthograsp as og

R, K, N = 0.02, 1e8, 1.5
SHARED = {"status", "success", "reason", "q", "v", "lam", "contacts", "reactions", "statistics", "wall_time", "grasp"}
STATIC_ONLY = {"stability", "minima", "warm_start", "multistart_q0", "multistart_starts"}
DYNAMIC_ONLY = {"time", "events", "history", "degradation"}


def squeezed_disk(d=1e-4):
    """A disk pressed between a ground floor and a ground ceiling by d on each side."""
    s = og.ModelSpec("squeezed_disk")
    s.add_body("disk", 0.05, 1e-5)
    s.add_circle("rim", "disk", [0.0, 0.0], R)
    s.add_segment("floor", "ground", [-0.1, 0.0], [0.1, 0.0])
    s.add_segment("ceiling", "ground", [0.1, 2 * R - 2 * d], [-0.1, 2 * R - 2 * d])
    s.add_contact("bottom", "rim", "floor", law="hertz", stiffness=K, exponent=N)
    s.add_contact("top", "rim", "ceiling", law="hertz", stiffness=K, exponent=N)
    s.set_grasp_rule("disk", {"lower": ["bottom"], "upper": ["top"]})
    return og.Model(s)


def attributes(obj):
    return {name for name in dir(obj) if not name.startswith("_")}


def test_static_and_dynamic_results_share_one_state_type():
    model, d = squeezed_disk(), 1e-4
    o = og.StaticOptions()
    o.fixed_coordinates = [2]
    static = og.StaticSolver(model, o).solve_multistart(np.array([0.0, R - d, 0.0]), np.array([[0.0, R - d]]))
    dynamic = og.DynamicSolver(model).solve(np.array([0.0, R - d, 0.0]))
    assert isinstance(static, og.StaticResult) and isinstance(static, og.SolveState)
    assert isinstance(dynamic, og.DynamicResult) and isinstance(dynamic, og.SolveState)
    assert SHARED <= attributes(og.SolveState)
    assert attributes(og.StaticResult) - attributes(og.SolveState) == STATIC_ONLY
    assert attributes(og.DynamicResult) - attributes(og.SolveState) == DYNAMIC_ONLY
    # The shared grasp is the rule's verdict at each result's own end state and time.
    assert static.status == og.SolveStatus.CONVERGED, static.reason
    assert static.grasp.hold_force == og.evaluate_grasp(model, og.STATIC_TIME, static.q).hold_force
    assert dynamic.status == og.SolveStatus.SETTLED, dynamic.reason
    assert dynamic.grasp.hold_force == og.evaluate_grasp(model, dynamic.time, dynamic.q, dynamic.v).hold_force
    assert static.grasp.holds and dynamic.grasp.holds


def test_a_minimum_keeps_its_grasp_verdict_once():
    model, d = squeezed_disk(), 1e-4
    o = og.StaticOptions()
    o.fixed_coordinates = [2]
    r = og.StaticSolver(model, o).solve_multistart(np.array([0.0, R - d, 0.0]), np.array([[0.0, R - d]]))
    assert r.minima
    for m in r.minima:
        assert not {"holds_object", "hold_force"} & attributes(m)
        assert m.grasp.hold_force == og.evaluate_grasp(model, og.STATIC_TIME, m.q).hold_force


def test_the_stub_declares_the_bound_result_attributes():
    """_core.pyi states each result type's own attributes and base as the module binds them."""
    tree = ast.parse((Path(og.__file__).parent / "_core.pyi").read_text())
    stubs = {node.name: node for node in tree.body if isinstance(node, ast.ClassDef)}
    for name in ("SolveState", "StaticResult", "DynamicResult", "Minimum"):
        bound = getattr(og, name)
        declared = {s.target.id for s in stubs[name].body if isinstance(s, ast.AnnAssign)}
        bases = [b.id for b in stubs[name].bases]
        inherited = set().union(*(attributes(getattr(og, b)) for b in bases)) if bases else set()
        assert declared == attributes(bound) - inherited, name
        assert [b.__name__ for b in bound.__bases__ if b is not og.SolveState.__base__] == bases, name


def test_the_stability_verdict_is_an_enum_with_its_reason_apart():
    model, d = squeezed_disk(), 1e-4
    o = og.StaticOptions()
    o.fixed_coordinates = [0, 2]  # only the height is free: pinned between the plates, a minimum
    r = og.StaticSolver(model, o).solve(np.array([0.0, R - d, 0.0]))
    assert r.stability.verdict is og.StabilityVerdict.STABLE and r.stability.verdict == "stable"
    assert r.stability.not_evaluated_because == "" and r.stability.text == "stable"
    assert [v.value for v in og.StabilityVerdict] == ["not_evaluated", "stable", "unstable", "neutral"]
    # One iteration from 5 mm into the ceiling cannot reach the equilibrium: no verdict, and why.
    o.max_iterations = 1
    bad = og.StaticSolver(model, o).solve(np.array([0.0, R + 5e-3, 0.0]))
    assert bad.status == og.SolveStatus.NOT_CONVERGED
    assert bad.stability.verdict is og.StabilityVerdict.NOT_EVALUATED
    assert bad.stability.not_evaluated_because == "not_converged"
    assert bad.stability.text == "not evaluated: not_converged"


def test_an_event_kind_is_an_enum():
    model, d = squeezed_disk(), 1e-4
    r = og.DynamicSolver(model).solve(np.array([0.0, R + 1e-3, 0.0]))  # dropped onto the floor from 1 mm
    kinds = {e.kind for e in r.events}
    assert og.EventKind.ONSET in kinds and all(isinstance(k, og.EventKind) for k in kinds)
    assert [k.value for k in og.EventKind] == ["onset", "separation", "limit", "limit_exit", "release"]
