"""What lies just beyond each end of the exemplary's escape polar (prints only).

    python scripts/escape_ends.py [--directions N] [--beyond R]

For every direction: the end, the last load that holds, the warm solves the continuation ran
beyond candidate folds (each resumed path counts one), the smallest reduced-Hessian
eigenvalue at the last three loads that hold, the kernel's reason, and the contacts at the
end state (normal force in N, segment_case:
0 end A, 1 interior, 2 end B). Then a single-start static solve (the kernel's full solver)
with the pull in the model at (1 + R) F_escape, started from the continuation's end state:
its status, whether its grasp holds, how far the object moved (mm) and its contacts. A
held state within a fraction of a millimetre says the continuation stopped short of its
end; a state that does not hold, or one far away, says the grasp gave way.
"""
import argparse
import math
import tempfile
from pathlib import Path

import numpy as np

from orthograsp import _core
from orthograsp.concepts import build, load_concept
from orthograsp.engine import evaluate, static_options
from orthograsp.engine.escape import direction_grid, escape_polar

EXEMPLARY = Path(__file__).resolve().parents[1] / "python" / "orthograsp" / "concepts" / "exemplary.toml"


def loaded_model(force_n: float, deg: float, folder: Path):
    """The exemplary with a pull on the object's centre, built (not solved)."""
    text = EXEMPLARY.read_text() + (
        f'\n[loads.escape_pull]\npoint = "object/centre"\n'
        f'force = [{force_n * math.cos(math.radians(deg))!r}, {force_n * math.sin(math.radians(deg))!r}]\n')
    path = folder / "exemplary_pulled.toml"
    path.write_text(text)
    return load_concept(str(path))


def contacts(model, q):
    return " ".join(f"{c.name}:{c.normal_force:.2f}N/s{c.segment_case}" for c in _core.contact_reports(model, 0.0, q)
                    if c.normal_force > 1e-9)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--directions", type=int, default=36)
    ap.add_argument("--beyond", type=float, default=1e-3)
    a = ap.parse_args()
    case = evaluate(load_concept("exemplary"), "static")
    polar = escape_polar(case, direction_grid(a.directions))
    opts = _core.EscapeOptions()
    raw = _core.escape_polar(case.built.model, static_options(case.built), case.q,
                             [math.radians(d.direction_deg) for d in polar.directions], opts)
    obj = case.built.model.coordinate_index("object")
    with tempfile.TemporaryDirectory() as tmp:
        for d, r in zip(polar.directions, raw):
            eig = ", ".join(f"{p.min_eigenvalue:.2e}" for p in r.path[-3:])
            print(f"{d.direction_deg:5g} deg  {str(d.end):13s} held to {r.held_force:8.4g} N  "
                  f"looked beyond {r.confirmations}  eig(last 3) [{eig}]")
            print(f"      {r.reason}")
            print(f"      end state: {contacts(case.built.model, r.q)}")
            if str(d.end) in ("force_cap", "not_held") or not math.isfinite(r.held_force):
                continue
            pulled = loaded_model((1 + a.beyond) * r.held_force, d.direction_deg, Path(tmp))
            b = build(pulled, "static")
            solver = _core.StaticSolver(b.model, static_options(b, continuation=False))
            s = solver.solve(np.asarray(r.q))
            moved = 1e3 * float(np.linalg.norm(np.asarray(s.q)[obj:obj + 2] - np.asarray(r.q)[obj:obj + 2]))
            holds = s.success and s.grasp.holds
            print(f"      at (1+{a.beyond:g}) F: {s.status}, holds {holds}, object moved {moved:.3g} mm, "
                  f"eig {s.stability.min_eigenvalue:.2e}  {contacts(b.model, s.q)}")


if __name__ == "__main__":
    main()
