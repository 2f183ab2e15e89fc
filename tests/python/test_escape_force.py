"""The escape force: the closed form of a disc in a V, its mirror symmetry, agreement with
cold static solves under the load fixed below and above it, `orthograsp escape` and its
bad input.

The test concept (data/disc_in_vee.toml) is a disc pressed into a symmetric V (flanks at
beta above the horizontal) by a frictionless plunger with a constant force P. A pull F on
the disc along d = (cos t, sin t) is balanced by the flank forces N1 (left, normal
(sin b, cos b)), N2 (right, normal (-sin b, cos b)) and the plunger's P down:
(N1 - N2) sin b = -F cos t and (N1 + N2) cos b = P - F sin t, so
N1 = [(P - F sin t) / cos b - F cos t / sin b] / 2 and
N2 = [(P - F sin t) / cos b + F cos t / sin b] / 2. The grasp ends when a flank force
reaches zero (the rule's threshold is 0 N): N1 at F = P sin b / cos(t - b), N2 at
F = -P sin b / cos(t + b), the smaller positive one. The flanks are flat, so compliant
contacts obey the same balance, and the plunger keeps P however far it follows.
"""
import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from orthograsp.concepts import load_concept
from orthograsp.engine import evaluate
from orthograsp.engine.escape import direction_grid, escape_polar

VEE = str(Path(__file__).parent / "data" / "disc_in_vee.toml")
P, BETA = 10.0, math.radians(35.0)


def closed_form(t_deg: float) -> float:
    t = math.radians(t_deg)
    out = math.inf
    if math.cos(t - BETA) > 1e-12:
        out = min(out, P * math.sin(BETA) / math.cos(t - BETA))
    if math.cos(t + BETA) < -1e-12:
        out = min(out, -P * math.sin(BETA) / math.cos(t + BETA))
    return out


@pytest.fixture(scope="module")
def vee_case():
    case = evaluate(load_concept(VEE), "static")
    assert case.success, case.reason
    return case


@pytest.mark.parametrize("t_deg", [90.0, 0.0, 30.0, 60.0, 120.0, 150.0, 180.0])
def test_vee_escape_matches_the_closed_form(vee_case, t_deg):
    (d,) = escape_polar(vee_case, [t_deg]).directions
    assert str(d.end) == "contacts_lost", d.reason
    # The last load that holds lies within the bisection's 1e-3 (relative) below the end.
    assert d.F_escape_N <= closed_form(t_deg) * (1 + 1e-9)
    assert d.F_escape_N == pytest.approx(closed_form(t_deg), rel=1e-3)


def test_vee_escape_is_mirror_symmetric(vee_case):
    polar = escape_polar(vee_case, direction_grid(36))
    by_angle = {round(d.direction_deg): d for d in polar.directions}
    for t, d in by_angle.items():
        m = by_angle[(180 - t) % 360]
        assert str(d.end) == str(m.end)
        assert d.F_escape_N == pytest.approx(m.F_escape_N, rel=2e-3), (t, d.reason, m.reason)
    # Into the V the grasp holds at any load: the cap (20 F_hold) ends those directions.
    assert str(by_angle[270].end) == "force_cap"
    # The weakest pull is at t = beta and 180 deg - beta (F = P sin b, along a flank): on
    # the 10-degree grid at 30 and 150 degrees.
    assert polar.F_escape_min_N == pytest.approx(closed_form(30.0), rel=1e-3)
    assert polar.F_escape_min_direction_deg in (30.0, 150.0)


@pytest.mark.parametrize("t_deg", [60.0, 90.0, 170.0])
def test_cold_solves_under_the_load_agree(vee_case, t_deg):
    """A cold static solve with the load in the model ([loads.pull]) holds just below the
    escape force (at the continuation's state) and does not just above it."""
    (d,) = escape_polar(vee_case, [t_deg]).directions
    below = evaluate(load_concept(VEE, {"pull_N": 0.99 * d.F_escape_N, "pull_deg": t_deg}), "static")
    assert below.success and below.grasp["holds"], below.reason
    above = evaluate(load_concept(VEE, {"pull_N": 1.01 * d.F_escape_N, "pull_deg": t_deg}), "static")
    assert not (above.success and above.grasp and above.grasp["holds"]), above.reason
    # The held state under 0.99 F_escape: the corrector's and the cold solve's agree.
    import orthograsp._core as core
    from orthograsp.engine import static_options

    eq = core.load_equilibrium(vee_case.built.model, static_options(vee_case.built), vee_case.q,
                               math.radians(t_deg), 0.99 * d.F_escape_N)
    assert eq.converged and eq.stable and eq.grasp.holds
    c = vee_case.built.model.coordinate_index("disc")
    assert np.max(np.abs(np.asarray(eq.q)[c:c + 2] - below.q[c:c + 2])) < 1e-8  # m


def test_the_loaded_grasp_is_not_unbalanced():
    """The grasp rule's net-force check counts the load: a disc held under a pull is held."""
    case = evaluate(load_concept(VEE, {"pull_N": 3.0, "pull_deg": 90.0}), "static")
    assert case.success and case.grasp["holds"], case.reason
    assert np.linalg.norm(case.grasp["net_force_N"]) <= 1e-6 * case.grasp["hold_force_N"]
    assert case.checks.passed, case.checks.failure()


def run(*args):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "orthograsp", *args], capture_output=True, text=True, env=env,
                          timeout=600)


def test_escape_command_writes_the_polar(tmp_path):
    out = tmp_path / "esc"
    proc = run("escape", VEE, "--directions", "8", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    with open(out / "escape.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["direction_deg", "F_escape_N", "end"]
    assert [float(r["direction_deg"]) for r in rows] == [45.0 * k for k in range(8)]
    assert float(rows[2]["F_escape_N"]) == pytest.approx(P, rel=1e-3)  # 90 deg: straight up
    assert {r["end"] for r in rows} <= {"contacts_lost", "force_cap"}
    doc = json.loads((out / "escape.json").read_text())
    assert doc["F_escape_min_N"] == pytest.approx(closed_form(45.0), rel=1e-3)
    assert doc["F_escape_min_direction_deg"] in (45.0, 135.0)
    assert (out / "escape.png").stat().st_size > 1000
    assert sorted(p.name for p in out.iterdir()) == ["escape.csv", "escape.json", "escape.png"]


@pytest.mark.parametrize("args, flag", [(["--directions", "0"], "--directions"),
                                        (["--directions", "-3"], "--directions"),
                                        (["--direction", "nan"], "--direction"),
                                        (["--direction", "inf"], "--direction")])
def test_escape_bad_directions(tmp_path, args, flag):
    proc = run("escape", VEE, *args, "--out", str(tmp_path / "o"))
    assert proc.returncode != 0
    assert flag in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()


def test_escape_without_a_grasp_writes_nothing(tmp_path):
    proc = run("escape", VEE, "--set", "press_N=0", "--out", str(tmp_path / "o"))
    assert proc.returncode == 1
    assert "Traceback" not in proc.stderr and "does not hold" in proc.stderr
    assert not any((tmp_path / "o").glob("escape*")) if (tmp_path / "o").exists() else True


def test_escape_of_a_concept_without_an_object(tmp_path):
    text = Path(VEE).read_text().replace('object = "disc"\ncontact_stiffness', 'contact_stiffness')
    bad = tmp_path / "no_object.toml"
    bad.write_text(text)
    proc = run("escape", str(bad), "--out", str(tmp_path / "o"))
    assert proc.returncode == 1
    assert "roles.object" in proc.stderr and "Traceback" not in proc.stderr
