"""The exemplary orthosis holding an oval handle instead of its disc, and its picture.

    python examples/oval_handle.py [--out docs/img/oval_handle.png]

The shipped exemplary concept with its object's circle replaced by an ellipse (80 x 54 mm,
i.e. semi-axes 40 and 27 mm), the object's spin free in the static model and the multistart
trying each start position at four angles. Solves it statically, prints F_hold, the object's
angle and the touching contacts, and draws the equilibrium (docs/convex_objects.md).
Run with PYTHONPATH as in the README.
"""
from __future__ import annotations

import argparse
import math
import tempfile
from importlib import resources
from pathlib import Path

CIRCLE = '[shapes.object]\ntype = "circle"\nbody = "object"\ncentre = [0, 0]\nradius = "r_obj_mm"\n'


def variant_text(shape: str, free_spin: bool, angles_deg=None) -> str:
    """The exemplary's text with `shape` (a [shapes.object] table) as its object, the
    contacts naming it by `shape`; `free_spin`: its angle not fixed in the static model;
    `angles_deg`: the multistart's start angles."""
    text = resources.files("orthograsp.concepts").joinpath("exemplary.toml").read_text()
    assert CIRCLE in text, "the exemplary's object table changed"
    text = text.replace(CIRCLE, shape).replace('circle = "object"', 'shape = "object"')
    if free_spin:
        text = text.replace('fixed = ["object.phi"]', "fixed = []")
    if angles_deg:
        head = text.index("[static.multistart]")
        end = text.index("\n", head) + 1
        text = text[:end] + f"angles = {list(angles_deg)}\n" + text[end:]
    return text


def ellipse(a_mm, b_mm, angle_deg=0.0) -> str:
    return (f'[shapes.object]\ntype = "ellipse"\nbody = "object"\ncentre = [0, 0]\n'
            f'semi_axes = [{a_mm}, {b_mm}]\nangle = {angle_deg}\n')


OVAL = dict(shape=ellipse(40, 27), free_spin=True, angles_deg=(0, 45, 90, 135))


def write_variant(directory: Path, name: str, **variant) -> Path:
    path = Path(directory) / f"{name}.toml"
    path.write_text(variant_text(**variant))
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/img/oval_handle.png")
    args = ap.parse_args()
    from orthograsp.concepts import build, load_concept
    from orthograsp.engine import evaluate
    from orthograsp.views.sheets import save_state
    with tempfile.TemporaryDirectory() as tmp:
        concept = load_concept(write_variant(Path(tmp), "oval_handle", **OVAL))
        res = evaluate(concept, "static")
        built = build(concept, "static")
    if not res.success:
        raise SystemExit(f"no grasp: {res.reason}")
    phi = res.q[built.model.coordinate_index("object") + 2]
    print(f"F_hold {res.metrics.F_hold_N:.2f} N, object angle {math.degrees(phi):.1f} deg, "
          f"touching {', '.join(res.metrics.touching)}")
    save_state(built, res.q, args.out, title=f"oval handle 80 x 54 mm: F_hold {res.metrics.F_hold_N:.1f} N",
               dpi=80)
    print(f"written: {args.out}")


if __name__ == "__main__":
    main()
