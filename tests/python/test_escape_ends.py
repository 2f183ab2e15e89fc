"""The escape force's ends on the exemplary: a reported fold is one (the grasp gives way
just above it and holds just below it, by the kernel's full static solver with the pull in
the model, started from the continuation's last state), and an end the warm solve beyond it
cannot confirm is withheld (no escape force in the result, the CSV or the JSON).
"""
import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from orthograsp import _core
from orthograsp.concepts import build, load_concept
from orthograsp.engine import evaluate, static_options
from orthograsp.engine.escape import EscapeEnd, escape_polar

EXEMPLARY = Path(__file__).resolve().parents[2] / "python" / "orthograsp" / "concepts" / "exemplary.toml"
NEARBY_M = 1e-3  # the kernel's EscapeOptions.nearby_distance: a state within it is the same grasp


@pytest.fixture(scope="module")
def exemplary():
    case = evaluate(load_concept("exemplary"), "static")
    assert case.success, case.reason
    return case


def pulled(tmp_path: Path, force_n: float, deg: float):
    """The exemplary with the pull in the model ([loads.escape_pull] on the object's centre)."""
    t = math.radians(deg)
    text = EXEMPLARY.read_text() + (f'\n[loads.escape_pull]\npoint = "object/centre"\n'
                                    f"force = [{force_n * math.cos(t)!r}, {force_n * math.sin(t)!r}]\n")
    path = tmp_path / f"pulled_{deg:g}_{force_n:.6g}.toml"
    path.write_text(text)
    return build(load_concept(str(path)), "static")


def warm_solve(tmp_path, force_n, deg, q_from):
    """A single-start static solve under the pull from q_from: (holds, the object's move in m)."""
    b = pulled(tmp_path, force_n, deg)
    s = _core.StaticSolver(b.model, static_options(b, continuation=False)).solve(np.asarray(q_from))
    c = b.model.coordinate_index("object")
    moved = float(np.linalg.norm(np.asarray(s.q)[c:c + 2] - np.asarray(q_from)[c:c + 2]))
    return bool(s.success and s.grasp.holds), moved


def continuation(case, deg, **options):
    opts = _core.EscapeOptions()
    for k, v in options.items():
        setattr(opts, k, v)
    (r,) = _core.escape_polar(case.built.model, static_options(case.built), case.q, [math.radians(deg)], opts)
    return r


@pytest.mark.parametrize("deg", [250.0, 300.0, 340.0])
def test_a_reported_fold_is_one(exemplary, tmp_path, deg):
    r = continuation(exemplary, deg)
    assert str(r.end) == "fold", r.reason
    assert r.confirmations >= 1
    held, moved = warm_solve(tmp_path, 0.99 * r.escape_force, deg, r.q)
    assert held and moved < NEARBY_M, (held, moved)
    held, moved = warm_solve(tmp_path, 1.01 * r.escape_force, deg, r.q)
    assert not (held and moved < NEARBY_M), (held, moved)


def test_an_unconfirmable_end_is_withheld(exemplary, tmp_path):
    # One iteration of the warm solve beyond the end can neither converge nor run away.
    r = continuation(exemplary, 340.0, confirm_iterations=1)
    assert str(r.end) == "unconfirmed", r.reason
    assert math.isnan(r.escape_force) and r.held_force > 0.0
    assert "not confirmed" in r.reason
    polar = escape_polar(exemplary, [340.0, 90.0], confirm_iterations=1)
    weak, into_palm = polar.directions
    assert weak.end == EscapeEnd.UNCONFIRMED and weak.F_escape_N is None
    assert weak.F_held_N == pytest.approx(r.held_force)
    assert into_palm.end == EscapeEnd.FORCE_CAP
    # The pull into the palm holds at the cap, above what 340 deg held: the smallest is withheld.
    assert polar.F_escape_min_N is None and polar.F_escape_min_direction_deg is None
    assert "340 deg is unconfirmed" in polar.withheld_because
    doc = polar.to_json()
    assert doc["F_escape_min_N"] is None and "F_escape_min_withheld_because" in doc
    assert doc["directions"][0]["F_escape_N"] is None and doc["directions"][0]["F_held_N"] > 0.0
    json.dumps(doc, allow_nan=False)
    assert weak.row()["F_escape_N"] is None


def test_the_smallest_stands_above_a_withheld_end(exemplary):
    """A withheld direction that held beyond the smallest located escape force leaves it standing."""
    (located,) = escape_polar(exemplary, [340.0]).directions
    capped = escape_polar(exemplary, [250.0], confirm_iterations=1)
    (withheld,) = capped.directions
    assert located.end == EscapeEnd.FOLD and withheld.end == EscapeEnd.UNCONFIRMED
    assert withheld.F_held_N > located.F_escape_N
    mixed = type(capped)((withheld, located), capped.F_hold_N, capped.time_s)
    assert mixed.withheld_because is None
    assert mixed.F_escape_min_N == located.F_escape_N and mixed.F_escape_min_direction_deg == 340.0


def test_escape_csv_leaves_a_withheld_force_empty(tmp_path, exemplary):
    from orthograsp.io.csv_cells import write_csv

    polar = escape_polar(exemplary, [340.0], confirm_iterations=1)
    write_csv(tmp_path / "e.csv", ["direction_deg", "F_escape_N", "end"], [d.row() for d in polar.directions])
    with open(tmp_path / "e.csv") as fh:
        (row,) = list(csv.DictReader(fh))
    assert row["F_escape_N"] == "" and row["end"] == "unconfirmed"


def test_the_figure_draws_a_withheld_polar(tmp_path, exemplary):
    from orthograsp.views.backend import use_agg
    from orthograsp.views.escape_figure import save_escape_polar

    use_agg()
    polar = escape_polar(exemplary, [0.0, 90.0, 340.0], confirm_iterations=1)
    assert polar.F_escape_min_N is None
    save_escape_polar(exemplary, polar, tmp_path / "e.png")
    assert (tmp_path / "e.png").stat().st_size > 1000
