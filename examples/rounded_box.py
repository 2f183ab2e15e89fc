"""The exemplary orthosis holding a rounded box instead of its disc, and its picture.

    python examples/rounded_box.py [--out docs/img/rounded_box.png]

The shipped exemplary concept with its object's circle replaced by a rounded convex polygon:
a 48 x 32 mm rectangle grown by a 6 mm corner radius (a 60 x 44 mm box with rounded edges),
its spin free in the static model and the multistart trying each start position at four
angles. Solves it statically, prints F_hold, the object's angle and the touching contacts,
and draws the equilibrium (docs/convex_objects.md). Run with PYTHONPATH as in the README.
"""
from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from oval_handle import write_variant  # noqa: E402


def polygon(vertices_mm, corner_radius_mm) -> str:
    return (f'[shapes.object]\ntype = "polygon"\nbody = "object"\nvertices = {vertices_mm}\n'
            f'corner_radius = {corner_radius_mm}\n')


BOX = dict(shape=polygon([[-24, -16], [24, -16], [24, 16], [-24, 16]], 6), free_spin=True,
           angles_deg=(0, 45, 90, 135))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/img/rounded_box.png")
    args = ap.parse_args()
    from orthograsp.concepts import build, load_concept
    from orthograsp.engine import evaluate
    from orthograsp.views.sheets import save_state
    with tempfile.TemporaryDirectory() as tmp:
        concept = load_concept(write_variant(Path(tmp), "rounded_box", **BOX))
        res = evaluate(concept, "static")
        built = build(concept, "static")
        dyn = evaluate(concept, "dynamic")
    if not res.success:
        raise SystemExit(f"no grasp: {res.reason}")
    phi = res.q[built.model.coordinate_index("object") + 2]
    print(f"static: F_hold {res.metrics.F_hold_N:.2f} N, object angle {math.degrees(phi):.1f} deg, "
          f"touching {', '.join(res.metrics.touching)}")
    if dyn.metrics is not None:
        print(f"dynamic: {dyn.status}, F_hold {dyn.metrics.F_hold_N:.2f} N, touching {', '.join(dyn.metrics.touching)}")
    else:
        print(f"dynamic: {dyn.status}: {dyn.reason}")
    save_state(built, res.q, args.out, title=f"rounded box 60 x 44 mm: F_hold {res.metrics.F_hold_N:.1f} N",
               dpi=80)
    print(f"written: {args.out}")


if __name__ == "__main__":
    main()
