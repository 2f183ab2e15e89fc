"""The fast static multistart selects the grasp of the exhaustive one (issue 8).

On the 27 study cases (the paper's 3x3 designs at K_c = 1e9, 1e7, 1e5) and a seeded
subset of 40 of the random designs in tests/data/static_random_designs.json, the two
paths give the same status and, for a grasp, the same touching contacts and F_hold
within 1e-6 relative. benchmarks/static.py runs all 220 random designs and prints
every difference with its reason.

One kind of design is not an agreement by construction: where the exhaustive path finds
two distinct stable holding minima, its rule picks the one with the lower KKT residual,
i.e. by round-off (both are converged to ~1e-12). There the test asserts that the fast
selection is one of those stable holding minima. Nothing here asserts a time.
"""
import numpy as np
import pytest

import static_agreement as sa

SUBSET_SEED = 8
SUBSET_SIZE = 40


def _subset():
    designs = sa.random_designs()
    pick = np.random.default_rng(SUBSET_SEED).choice(len(designs), SUBSET_SIZE, replace=False)
    return [designs[i] for i in sorted(pick)]


CASES = [pytest.param(d, id="study-" + "-".join(f"{v:g}" for v in d.values())) for d in sa.study_designs()] + \
        [pytest.param(d, id="random-" + "-".join(f"{v:g}" for v in d.values())) for d in _subset()]


@pytest.mark.parametrize("design", CASES)
def test_fast_selects_the_exhaustive_grasp(design):
    fast = sa.summary(sa.solve(design, "fast"))
    exhaustive = sa.summary(sa.solve(design, "exhaustive", threads=2))
    why = sa.compare(fast, exhaustive)
    if why is not None and exhaustive["stable_holding_minima"] > 1 and fast["status"] == "converged":
        assert fast["touching"] in [t for t, _ in exhaustive["stable_holding"]], why
        return
    assert why is None, why
    if fast["status"] == "converged":
        assert fast["F_hold_N"] > 0.0
