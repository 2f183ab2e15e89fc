"""Static solver timings (prints only; nothing here asserts a time).

* the exemplary hand case (docs/exemplary_concept.md §6: its start grid, K_c continuation, object spin
  fixed) per backend, Ipopt with the exact Hessian and with L-BFGS, and per multistart
  size (the first k starts of the grid);
* a small four-bar (9 coordinates) single solve, to show the per-call floor.

Run:  ORTHOGRASP_CORE_PATH=build/static/bindings PYTHONPATH=python python3 benchmarks/static.py
Ipopt's linear solver defaults to our dense Bunch-Kaufman LDL^T ("dense"); "mumps" rows
show what Debian's MUMPS costs on the same problems. OPENBLAS_NUM_THREADS=1 made little
difference here (about 5%, within the noise of a shared machine).
"""
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "python"))

import orthograsp as og  # noqa: E402

REPEATS = int(os.environ.get("REPEATS", "3"))

# (backend, hessian, Ipopt linear solver)
VARIANTS = [("ipopt", "exact", "dense"), ("ipopt", "exact", "mumps"), ("ipopt", "lbfgs", "dense"),
            ("slsqp", "exact", "dense")]


def best_of(fn, repeats=REPEATS):
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def line(label, wall, r):
    st = r.statistics
    calls = st.get("backend_calls", 0.0)
    per_call = st.get("backend_time", 0.0) / calls * 1e3 if calls else float("nan")
    iters = st.get("iterations", 0.0)
    per_iter = st.get("backend_time", 0.0) / iters * 1e3 if iters else float("nan")
    print(f"{label:34s} {wall * 1e3:9.1f} ms  status={r.status:10s} calls={calls:4.0f} "
          f"iter={iters:5.0f} f-evals={st.get('objective_evaluations', 0):6.0f} "
          f"h-evals={st.get('hessian_evaluations', 0):5.0f}  {per_call:6.2f} ms/call {per_iter:6.3f} ms/iter  "
          f"kept={st.get('starts_kept', float('nan')):3.0f} minima={st.get('distinct_minima', float('nan')):3.0f}")


def hand_case():
    from orthograsp import engine
    from orthograsp.concepts import build, exemplary

    built = build(exemplary(), "static")
    opts = engine.static_options(built)
    starts = np.asarray(built.rc.static.starts, dtype=float).reshape(-1, 2)
    m = built.model
    print(f"hand case: {m.num_coordinates} coordinates, {m.num_constraints} equalities, "
          f"{len(m.inequality_names)} inequalities, {len(m.contact_names)} contacts, {len(starts)} starts, "
          f"stages {list(opts.stiffness_stages)} + model")
    for backend, hessian, linear_solver in VARIANTS:
        opts.backend, opts.hessian, opts.linear_solver = backend, hessian, linear_solver
        solver = og.StaticSolver(m, opts)
        for k in (1, 6, 14, len(starts)):
            wall, r = best_of(lambda: solver.solve_multistart(built.q0, built.rc.roles.object, starts[:k]))
            line(f"{backend}/{hessian}/{linear_solver} starts={k}", wall, r)
    opts.backend, opts.hessian, opts.linear_solver = "ipopt", "exact", "dense"
    # Continuation settings, all starts: warm-started stages and a loose intermediate
    # tolerance (defaults) against cold, tight stages; a shorter stage schedule.
    for label, warm, stage_tol, stages in (("cold, tight stages", False, 0.0, None),
                                           ("warm, stage_tolerance 1e-6", True, 1e-6, None),
                                           ("warm, stages 1e5,1e7", True, 1e-6, [1e5, 1e7])):
        o = engine.static_options(built)
        o.warm_start, o.stage_tolerance = warm, stage_tol
        if stages is not None:
            o.stiffness_stages = stages
        solver = og.StaticSolver(m, o)
        wall, r = best_of(lambda: solver.solve_multistart(built.q0, built.rc.roles.object, starts))
        line(f"ipopt {label}", wall, r)
    for threads in (1, 2):
        opts.threads = threads
        solver = og.StaticSolver(m, opts)
        wall, r = best_of(lambda: solver.solve_multistart(built.q0, built.rc.roles.object, starts))
        line(f"ipopt/exact/dense threads={threads}", wall, r)
    opts.threads = 1
    case = og.evaluate(built, "static")
    print(f"og.evaluate (the study's call): {case.solve_time_s * 1e3:.1f} ms "
          f"status={case.status} F_hold={getattr(case.metrics, 'F_hold_N', float('nan')):.4f} N")
    opts.stiffness_stages = []
    solver = og.StaticSolver(m, opts)
    wall, r = best_of(lambda: solver.solve_multistart(built.q0, built.rc.roles.object, starts))
    line("ipopt/exact no continuation", wall, r)


def four_bar_case():
    from conftest import four_bar_guess, four_bar_spec

    s = four_bar_spec()
    s.add_joint_spring("rocker_spring", "D", 0.5, rest=1.3)
    s.add_constant_torque("input", "crank", 0.02)
    model = og.Model(s)
    q0 = four_bar_guess(model, 0.8)
    print("four-bar: 9 coordinates, 8 equalities, single solve")
    for backend, hessian, linear_solver in VARIANTS:
        o = og.StaticOptions()
        o.backend, o.hessian, o.linear_solver = backend, hessian, linear_solver
        solver = og.StaticSolver(model, o)
        wall, r = best_of(lambda: solver.solve(q0), repeats=10)
        line(f"{backend}/{hessian}/{linear_solver}", wall, r)


if __name__ == "__main__":
    four_bar_case()
    try:
        hand_case()
    except ImportError as e:  # the concept builder is another issue's work
        print(f"hand case skipped: {e}")
