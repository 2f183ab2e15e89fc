"""The simulated pull-out's peak against the pull's rate (prints only; asserts nothing).

    python benchmarks/pullout_rates.py [--concept exemplary] [--direction 340] [--set K=V ...]

For one concept and one pull direction: the static frictionless escape force (continued
from the static grasp), then for the frictionless concept (every contact's friction 0, via
the exemplary's `friction_coefficient`) and the concept as it is, the simulated peak at
each rate, its ratio to the slowest rate's, the end, and the wall and CPU time of each
pull (the settle run not counted). It names the slowest rate whose peak departs by more
than 5 % from the slowest one's: the rate at which inertia starts to matter.
"""
import argparse
import time

from orthograsp.concepts import load_concept
from orthograsp.engine import evaluate
from orthograsp.engine.escape import escape_polar
from orthograsp.engine.pullout import pullout

RATES = (0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0)  # N/s


def table(case, direction, rates):
    rows = []
    for r in rates:
        t0, c0 = time.perf_counter(), time.process_time()
        p = pullout(case, direction, r)
        rows.append((r, p, time.perf_counter() - t0, time.process_time() - c0))
    slow = rows[0][1].peak_force_N
    departs = next((r for r, p, _, _ in rows if abs(p.peak_force_N / slow - 1) > 0.05), None)
    for r, p, wall, cpu in rows:
        print(f"  {r:8.3g} N/s  peak {p.peak_force_N:8.4g} N  x{p.peak_force_N / slow:6.3f}  {p.end:14s} "
              f"wall {wall:6.3f} s  cpu {cpu:6.3f} s")
    print(f"  departs by > 5 % from {rates[0]:g} N/s at: {departs if departs is not None else 'none of these'} N/s")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--concept", default="exemplary")
    ap.add_argument("--direction", type=float, default=340.0)
    ap.add_argument("--friction-parameter", default="friction_coefficient",
                    help="the concept parameter that is the contacts' friction coefficient")
    ap.add_argument("--set", action="append", default=[], metavar="K=V")
    a = ap.parse_args()
    base = {k: float(v) for k, v in (s.split("=", 1) for s in a.set)}
    frictionless = {**base, a.friction_parameter: 0.0}
    static = evaluate(load_concept(a.concept, frictionless), "static")
    (d,) = escape_polar(static, [a.direction]).directions
    print(f"{a.concept} at {a.direction:g} deg: static frictionless escape force {d.F_escape_N:.4g} N ({d.end}), "
          f"F_hold {static.grasp['hold_force_N']:.4g} N")
    for label, ov in (("frictionless", frictionless), ("as given", base)):
        t0 = time.perf_counter()
        case = evaluate(load_concept(a.concept, ov), "dynamic")
        print(f"{label}: settled at {case.time:.4g} s, F_hold {case.grasp['hold_force_N']:.4g} N "
              f"(settle run {time.perf_counter() - t0:.3f} s)")
        table(case, a.direction, RATES)


if __name__ == "__main__":
    main()
