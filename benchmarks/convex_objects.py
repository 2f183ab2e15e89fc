"""Static solve time of the exemplary with its disc, with the disc drawn as an ellipse of
equal axes, holding an oval handle and holding a rounded box (prints only; asserts nothing).

    python benchmarks/convex_objects.py [--repeat N]

The four concepts (examples/oval_handle.py writes the variants from the shipped exemplary):
  circle        the shipped exemplary: the object a 67.5 mm disc, its angle fixed;
  ellipse a=b   the same disc as an ellipse with equal semi-axes: the same problem through
                the ellipse's contact geometry (support point, nearest point solve);
  oval handle   an 80 x 54 mm ellipse, its spin free, the multistart at four start angles;
  rounded box   a 48 x 32 mm rectangle with 6 mm rounded corners (examples/rounded_box.py),
                its spin free, the multistart at four start angles.
Each is loaded and built once, then solved (engine.evaluate, the static model, its default
fast multistart) N times, interleaved so that the machine's load hits each alike. Prints
each one's median and min wall time, the kernel's backend calls, F_hold, and the ratio of
the medians to the circle's. Run with PYTHONPATH as in the README.
"""
import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
from oval_handle import CIRCLE, OVAL, ellipse, write_variant  # noqa: E402
from rounded_box import BOX  # noqa: E402

from orthograsp.concepts import load_concept  # noqa: E402
from orthograsp.engine import evaluate  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        variants = {
            "circle": dict(shape=CIRCLE, free_spin=False),
            "ellipse a=b": dict(shape=ellipse('"r_obj_mm"', '"r_obj_mm"', 35), free_spin=False),
            "oval handle": OVAL,
            "rounded box": BOX,
        }
        concepts = {name: load_concept(write_variant(Path(tmp), name.replace(" ", "_").replace("=", ""), **v))
                    for name, v in variants.items()}
        times = {name: [] for name in concepts}
        last = {}
        for name, c in concepts.items():  # warm: imports, the first model build
            last[name] = evaluate(c, "static")
        for _ in range(args.repeat):
            for name, c in concepts.items():
                t0 = time.perf_counter()
                last[name] = evaluate(c, "static")
                times[name].append(time.perf_counter() - t0)
    base = statistics.median(times["circle"])
    print(f"== static solve of the exemplary by object shape, {args.repeat} interleaved runs each")
    print(f"{'object':<13} {'median s':>9} {'min s':>8} {'x circle':>9} {'backend calls':>14} {'F_hold N':>9}  status")
    for name, ts in times.items():
        r = last[name]
        calls = int(r.statistics.get("backend_calls", r.statistics.get("solves", 0)))
        f = r.metrics.F_hold_N if r.metrics is not None else float("nan")
        print(f"{name:<13} {statistics.median(ts):9.3f} {min(ts):8.3f} {statistics.median(ts) / base:9.2f} "
              f"{calls:14d} {f:9.3f}  {r.status}")


if __name__ == "__main__":
    main()
