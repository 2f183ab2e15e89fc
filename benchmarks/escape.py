"""The escape polar's cost (prints only; asserts nothing).

    python benchmarks/escape.py [--directions N] [--repeat R] [--cases]

One run prints, for the exemplary concept at its defaults (the L_T = 50 mm, D_obj = 67.5 mm
case): the static solve's time, the polar's wall and CPU time over N directions (min and
median of R repeats, one thread), the cost per direction, the corrections and Newton iterations per
direction, and the ratio of the polar to the static solve. `--cases` adds the paper's nine
cases (L_T x D_obj) with their weakest direction (the table of docs/holding.md).
Times are those of whatever else runs on the machine.
"""
import argparse
import statistics
import time

from orthograsp.concepts import load_concept
from orthograsp.engine import evaluate
from orthograsp.engine.escape import direction_grid, escape_polar


def polar_times(case, directions, repeat):
    """Wall and CPU (process) times of `repeat` polars: on a machine other work shares, the
    CPU time is the one-core cost."""
    times, cpu, polar = [], [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        polar = escape_polar(case, directions)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return times, cpu, polar


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--directions", type=int, default=36)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cases", action="store_true")
    a = ap.parse_args()
    concept = load_concept("exemplary")
    t0 = time.perf_counter()
    case = evaluate(concept, "static")
    solve = time.perf_counter() - t0
    dirs = direction_grid(a.directions)
    times, cpu, polar = polar_times(case, dirs, a.repeat)
    best, med = min(times), statistics.median(times)
    n = len(dirs)
    corr = sum(d.corrections for d in polar.directions) / n
    newton = sum(d.newton_iterations for d in polar.directions) / n
    print(f"exemplary defaults: F_hold {case.metrics.F_hold_N:.4g} N, static solve {solve:.3f} s")
    print(f"polar of {n} directions: wall min {best:.4f} s, median {med:.4f} s; CPU min {min(cpu):.4f} s, median "
          f"{statistics.median(cpu):.4f} s over {a.repeat} runs (one thread)")
    print(f"per direction: {1e3 * best / n:.2f} ms wall, {1e3 * min(cpu) / n:.2f} ms CPU (min), {corr:.1f} corrections, "
          f"{newton:.1f} Newton iterations")
    print(f"polar / static solve: {best / solve:.2f}")
    ends = {}
    for d in polar.directions:
        ends[str(d.end)] = ends.get(str(d.end), 0) + 1
    weakest = (f"{polar.F_escape_min_N:.4g} N at {polar.F_escape_min_direction_deg:g} deg"
               if polar.F_escape_min_N is not None else f"withheld ({polar.withheld_because})")
    print(f"ends: {ends}; F_escape_min {weakest}")
    if a.cases:
        print("\nL_T_mm D_obj_mm  F_hold_N  F_escape_min_N  direction_deg  end  polar_s  ends")
        for lt in (40.0, 50.0, 60.0):
            for dob in (60.0, 67.5, 75.0):
                c = evaluate(load_concept("exemplary", {"L_T_mm": lt, "D_obj_mm": dob}), "static")
                if not c.success:
                    print(f"{lt:6g} {dob:8g}  {c.status}")
                    continue
                p = escape_polar(c, dirs)
                w = p.weakest
                if w is None:
                    print(f"{lt:6g} {dob:8g}  {c.metrics.F_hold_N:8.4g}  withheld: {p.withheld_because}")
                    continue
                ends = {}
                for d in p.directions:
                    ends[str(d.end)] = ends.get(str(d.end), 0) + 1
                print(f"{lt:6g} {dob:8g}  {c.metrics.F_hold_N:8.4g}  {w.F_escape_N:14.4g}  {w.direction_deg:13g}  "
                      f"{w.end}  {p.time_s:.3f}  {ends}")


if __name__ == "__main__":
    main()
