"""The pull-out test simulated (engine/pullout.py, `orthograsp pullout`): on the disc in a V
of data/disc_in_vee.toml, whose frictionless static escape force has a closed form
(test_escape_force.py), a slow pull's peak agrees with the static escape force; the peak
does not depend on the rate at slow rates and grows with it once the disc's inertia
matters; friction does not lower it; a pull into the V is held at the bound; the command
writes its three files and refuses bad input with the flag's name.

Why the slow peak lies a little above the static escape force: past the escape the disc
has to travel to the threshold (a quarter of its 15 mm radius) while the pull still rises.
"""
import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from orthograsp.concepts import load_concept
from orthograsp.engine import evaluate
from orthograsp.engine.escape import escape_polar
from orthograsp.engine.pullout import BOUND_HOLD_FORCES, DEFAULT_THRESHOLD_FRACTION, PulloutEnd, pullout

VEE = str(Path(__file__).parent / "data" / "disc_in_vee.toml")
R_DISC = 15e-3  # m
SLOW = 0.1  # N/s: 1 % of the press P per second


@pytest.fixture(scope="module")
def settled():
    case = evaluate(load_concept(VEE), "dynamic")
    assert case.success, case.reason
    return case


@pytest.fixture(scope="module")
def static_case():
    case = evaluate(load_concept(VEE), "static")
    assert case.success, case.reason
    return case


@pytest.mark.parametrize("t_deg, end", [(0.0, PulloutEnd.ESCAPED), (30.0, PulloutEnd.ESCAPED),
                                        (90.0, PulloutEnd.LEFT_CONTACTS), (150.0, PulloutEnd.ESCAPED)])
def test_slow_frictionless_peak_is_the_static_escape_force(settled, static_case, t_deg, end):
    """Within 0.5 % of the static frictionless escape force (which is the closed form to 1e-3)."""
    (static,) = escape_polar(static_case, [t_deg]).directions
    p = pullout(settled, t_deg, SLOW)
    assert p.end == end, p.reason
    assert p.peak_force_N == pytest.approx(static.F_escape_N, rel=5e-3)
    assert p.threshold_m == pytest.approx(DEFAULT_THRESHOLD_FRACTION * R_DISC, rel=1e-12)
    if end == PulloutEnd.ESCAPED:  # located to 1 % of the threshold
        assert p.displacement_at_peak_m == pytest.approx(p.threshold_m, rel=1e-9)
        assert p.displacement_m[-1] >= p.threshold_m and p.displacement_m[-2] < p.threshold_m
    else:  # straight up both flanks let go at F = P together: the disc rose by its settled
        # indentation delta0 = (N0 / K)^(1/n), N0 = P / (2 cos b), over cos b
        delta0 = (10.0 / (2 * math.cos(math.radians(35.0))) / 1e6) ** (1 / 1.5)
        assert p.displacement_at_peak_m == pytest.approx(delta0 / math.cos(math.radians(35.0)), rel=1e-2)
        assert p.contact_forces_N[-1].max() == 0.0 and p.contact_forces_N[0].min() > 0.0
    assert p.force_N[-1] >= p.peak_force_N and math.isclose(p.force_N[0], 0.0, abs_tol=1e-12)


def test_peak_is_rate_independent_when_slow_and_grows_with_inertia(settled):
    """At 30 deg: 0.03 and 0.3 N/s agree to 0.5 %; the peak grows with the rate; at 300 N/s
    it is > 20 % above the slow one (the 5 g disc's inertia)."""
    peaks = {r: pullout(settled, 30.0, r).peak_force_N for r in (0.03, 0.3, 3.0, 30.0, 300.0)}
    assert peaks[0.3] == pytest.approx(peaks[0.03], rel=5e-3)
    rates = sorted(peaks)
    assert all(peaks[a] < peaks[b] for a, b in zip(rates, rates[1:])), peaks
    assert peaks[300.0] > 1.2 * peaks[0.03], peaks


def test_friction_does_not_lower_the_peak(settled):
    frictionless = pullout(settled, 30.0, 1.0).peak_force_N
    rough = evaluate(load_concept(VEE, {"mu": 0.3}), "dynamic")
    assert rough.success, rough.reason
    assert pullout(rough, 30.0, 1.0).peak_force_N >= frictionless * (1 - 1e-6)


def test_pull_into_the_vee_is_held_at_the_bound(settled):
    p = pullout(settled, 270.0, 100.0)
    assert p.end == PulloutEnd.T_END_REACHED, p.reason
    assert p.peak_force_N == pytest.approx(BOUND_HOLD_FORCES * p.F_hold_N, rel=1e-9)
    assert p.displacement_at_peak_m < p.threshold_m


@pytest.mark.parametrize("kwargs, word", [({"rate_N_s": 0.0}, "rate"), ({"rate_N_s": -1.0}, "rate"),
                                          ({"direction_deg": math.nan}, "direction"),
                                          ({"threshold_m": 0.0}, "threshold")])
def test_bad_arguments(settled, kwargs, word):
    args = {"direction_deg": 30.0, "rate_N_s": 1.0, **kwargs}
    with pytest.raises(ValueError, match=word):
        pullout(settled, args["direction_deg"], args["rate_N_s"], kwargs.get("threshold_m"))


def run(*args):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "orthograsp", *args], capture_output=True, text=True, env=env,
                          timeout=600)


def test_pullout_command_writes_its_files(tmp_path):
    out = tmp_path / "po"
    proc = run("pullout", VEE, "--direction", "90", "--rate", "1", "--threshold-mm", "2", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in out.iterdir()) == ["pullout.csv", "pullout.json", "pullout.png"]
    with open(out / "pullout.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == ["time_s", "force_N", "displacement_mm", "F_hold_N", "N_left_N", "N_right_N"]
    for r in rows[::25]:
        assert float(r["force_N"]) == pytest.approx(1.0 * float(r["time_s"]), rel=1e-9, abs=1e-12)
        assert float(r["F_hold_N"]) == pytest.approx(float(r["N_left_N"]) + float(r["N_right_N"]), rel=1e-12)
    doc = json.loads((out / "pullout.json").read_text())
    assert doc["end"] == "left_contacts" and doc["threshold_mm"] == 2.0
    assert doc["peak_force_N"] == pytest.approx(10.0, rel=5e-3)  # straight up: F = P
    assert doc["direction_deg"] == 90.0 and doc["rate_N_per_s"] == 1.0
    assert doc["concept"] == "disc_in_vee" and len(doc["content_sha256"]) == 64 and doc["overrides"] == {}
    assert float(rows[-1]["force_N"]) >= doc["peak_force_N"]
    assert (out / "pullout.png").stat().st_size > 1000


@pytest.mark.parametrize("args, flag", [(["--rate", "0"], "--rate"), (["--rate", "-2"], "--rate"),
                                        (["--rate", "inf"], "--rate"),
                                        (["--rate", "1", "--direction", "nan"], "--direction"),
                                        (["--rate", "1", "--direction", "inf"], "--direction"),
                                        (["--rate", "1", "--threshold-mm", "0"], "--threshold-mm"),
                                        (["--rate", "1", "--threshold-mm", "-1"], "--threshold-mm")])
def test_pullout_bad_flags(tmp_path, args, flag):
    argv = ["pullout", VEE, *args, "--out", str(tmp_path / "o")]
    if "--direction" not in args:
        argv[2:2] = ["--direction", "30"]
    proc = run(*argv)
    assert proc.returncode != 0
    assert flag in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()


def test_pullout_without_a_grasp_writes_nothing(tmp_path):
    proc = run("pullout", VEE, "--set", "press_N=0", "--direction", "30", "--rate", "1", "--out", str(tmp_path / "o"))
    assert proc.returncode == 1
    assert "Traceback" not in proc.stderr and "does not hold" in proc.stderr
    assert not any((tmp_path / "o").glob("pullout*")) if (tmp_path / "o").exists() else True


def test_pullout_of_a_concept_without_an_object(tmp_path):
    text = Path(VEE).read_text().replace('object = "disc"\ncontact_stiffness', 'contact_stiffness')
    bad = tmp_path / "no_object.toml"
    bad.write_text(text)
    proc = run("pullout", str(bad), "--direction", "30", "--rate", "1", "--out", str(tmp_path / "o"))
    assert proc.returncode == 1
    assert "roles.object" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()
