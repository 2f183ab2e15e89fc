"""Per-case and total solve times of the paper's 3x3 study, static and dynamic model.

    python benchmarks/study.py [--repeat N] [--models static,dynamic,dynamic_stiff]

Targets (one core): static <= 20 ms per case including its multistart, dynamic <= 200 ms
per case at K_c = 1e5. Reported, not asserted; the breakdown columns say where the time
goes (static: backend calls and iterations, time per iteration; dynamic: steps,
residual and Jacobian evaluations, time per step).
"""
import argparse
import statistics
import sys
import time

from orthograsp.concepts import build, exemplary
from orthograsp.engine import evaluate

TARGET_S = {"static": 0.020, "dynamic": 0.200, "dynamic_stiff": None}
SERIES = {"static": ("static", 1e9), "dynamic": ("dynamic", 1e5), "dynamic_stiff": ("dynamic", 1e9)}


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=1, help="runs per case (the minimum is reported)")
    ap.add_argument("--models", default="static,dynamic,dynamic_stiff")
    args = ap.parse_args(argv)
    totals = {}
    for series in [s.strip() for s in args.models.split(",") if s.strip()]:
        kind, k = SERIES[series]
        print(f"\n== {series}: {kind} model, K_c = {k:g} N/m^1.5")
        if kind == "static":
            print(f"{'L_T':>4} {'D_obj':>5} {'time[s]':>8} {'status':>10} {'F_hold':>7} {'calls':>6} {'iters':>6} "
                  f"{'ms/iter':>8} {'kept':>5} {'minima':>6}")
        else:
            print(f"{'L_T':>4} {'D_obj':>5} {'time[s]':>8} {'status':>11} {'F_hold':>7} {'steps':>6} {'res.ev':>7} "
                  f"{'jac.ev':>6} {'us/step':>8} {'events':>6} {'t_sim':>6}")
        times = []
        for lt in (40, 50, 60):
            for d in (60, 67.5, 75):
                built = build(exemplary(L_T_mm=lt, D_obj_mm=d, contact_stiffness=k), kind)
                best = None
                for _ in range(max(args.repeat, 1)):
                    t0 = time.perf_counter()
                    res = evaluate(built, kind)
                    dt = time.perf_counter() - t0
                    best = (dt, res) if best is None or dt < best[0] else best
                dt, res = best
                times.append(dt)
                st = res.statistics
                fh = res.metrics.F_hold_N if res.metrics else float("nan")
                if kind == "static":
                    it = st.get("iterations", 0.0)
                    ms_it = 1e3 * st.get("backend_time", dt) / it if it else float("nan")
                    print(f"{lt:>4} {d:>5} {dt:>8.3f} {res.status:>10} {fh:>7.2f} {st.get('backend_calls', 0):>6.0f} "
                          f"{it:>6.0f} {ms_it:>8.3f} {st.get('starts_kept', 0):>5.0f} "
                          f"{st.get('distinct_minima', 0):>6.0f}")
                else:
                    steps = st.get("steps", 0.0)
                    us = 1e6 * dt / steps if steps else float("nan")
                    print(f"{lt:>4} {d:>5} {dt:>8.3f} {res.status:>11} {fh:>7.2f} {steps:>6.0f} "
                          f"{st.get('residual_evaluations', 0):>7.0f} {st.get('jacobian_evaluations', 0):>6.0f} "
                          f"{us:>8.1f} {st.get('root_events', 0):>6.0f} {res.time:>6.2f}")
        totals[series] = times
        target = TARGET_S[series]
        verdict = "" if target is None else (f"target {1e3 * target:.0f} ms/case: "
                                             + ("met" if max(times) <= target else "missed"))
        print(f"total {sum(times):.3f} s, per case mean {1e3 * statistics.mean(times):.1f} ms, "
              f"max {1e3 * max(times):.1f} ms  {verdict}")
    print("\n== summary")
    for series, times in totals.items():
        print(f"{series:>14}: total {sum(times):8.3f} s over {len(times)} cases "
              f"({1e3 * statistics.mean(times):.1f} ms/case)")
    if "static" in totals:
        for series, times in totals.items():
            if series != "static":
                print(f"static is {sum(times) / sum(totals['static']):.0f}x faster than {series} in this run "
                      f"(the paper: about 10x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
