"""The accuracy of the pseudo-rigid-body beams (docs/compliant_members.md): the cantilever
of tests/python/data/leaf_cantilever.toml solved by the static model at end forces
alpha = P L^2 / EI, its tip against F L^3 / 3EI (small deflection) and the elastica (the
elliptic-integral solution of tests/python/test_beams.py).

Usage: python scripts/beam_accuracy.py   (from the repository root, package importable)
"""
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))

from test_beams import EI, L, cantilever, elastica_tip, tip  # noqa: E402

from orthograsp.concepts import load_concept  # noqa: E402
from orthograsp.engine import evaluate  # noqa: E402

SEGMENTS = (1, 2, 3, 4, 6, 8)
ALPHAS = (0.5, 1.0, 2.0, 3.0, 5.0)


def tip_of(folder: Path, segments: int, force: float) -> np.ndarray:
    case = evaluate(load_concept(cantilever(folder, segments, force_N=force)), "static")
    return tip(case, segments) / L


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        folder = Path(d)
        print("small deflection (F L^2/EI = 0.006): tip deflection / (F L^3 / 3EI)")
        for n in SEGMENTS:
            print(f"  N = {n}: {-tip_of(folder, n, 0.1)[1] / (0.1 * L**2 / (3 * EI)):.5f}")
        print("large deflection: |tip - elastica's tip| / L, % (tip slope of the elastica)")
        print("  alpha  slope  " + "  ".join(f"N = {n:<3d}" for n in SEGMENTS))
        for alpha in ALPHAS:
            x, y = elastica_tip(alpha)
            errors = []
            for n in SEGMENTS:
                got = tip_of(folder, n, alpha * EI / L**2)
                errors.append(100 * math.hypot(got[0] - x, -got[1] - y))
            slope = math.degrees(math.asin(min(1.0, alpha * x * x / 2)))  # sin psi0 = alpha x^2 / 2
            print(f"  {alpha:5.1f}  {slope:4.1f}   " + "  ".join(f"{e:7.3f}" for e in errors))


if __name__ == "__main__":
    main()
