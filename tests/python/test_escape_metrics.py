"""The escape force where a run reports it when asked: `solve --json --escape N`, the sweep's
opt-in metric set (`--metrics escape`) and compare's `--rank-by F_escape_min_N`, on the disc
in a V of data/disc_in_vee.toml (closed form: the weakest of 36 pulls, at 30 and 150 deg,
is P sin(beta) / cos(5 deg), linear in the press P)."""
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from orthograsp.analyses.compare import compare, rank
from orthograsp.analyses.sweep import sweep

VEE = Path(__file__).parent / "data" / "disc_in_vee.toml"
BETA = math.radians(35.0)


def weakest(press_n: float) -> float:
    return press_n * math.sin(BETA) / math.cos(math.radians(5.0))


def run(*args):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "orthograsp", *args], capture_output=True, text=True, env=env,
                          timeout=600)


def test_solve_json_reports_the_escape_force():
    proc = run("solve", str(VEE), "--json", "--escape", "36")
    assert proc.returncode == 0, proc.stderr
    esc = json.loads(proc.stdout)["escape"]
    assert esc["F_escape_min_N"] == pytest.approx(weakest(10.0), rel=1e-3)
    assert esc["F_escape_min_direction_deg"] in (30.0, 150.0)
    assert len(esc["directions"]) == 36 and esc["directions"][9]["direction_deg"] == 90.0
    assert esc["directions"][9]["F_escape_N"] == pytest.approx(10.0, rel=1e-3)
    assert esc["directions"][9]["end"] == "contacts_lost"
    plain = json.loads(run("solve", str(VEE), "--json").stdout)
    assert "escape" not in plain


def test_solve_escape_needs_the_static_model():
    proc = run("solve", str(VEE), "--model", "dynamic", "--escape", "8")
    assert proc.returncode == 1 and "--escape needs --model static" in proc.stderr


def test_sweep_rows_carry_the_escape_metrics_when_asked(tmp_path):
    df = sweep(str(VEE), grid={"press_N": (5.0, 10.0, 2)}, out=tmp_path / "s", progress=False, metrics=["escape"])
    for _, row in df.iterrows():
        assert row["F_escape_min_N"] == pytest.approx(weakest(row["press_N"]), rel=1e-3)
        assert row["F_escape_min_direction_deg"] in (30.0, 150.0)
    plain = sweep(str(VEE), grid={"press_N": (5.0, 10.0, 2)}, out=tmp_path / "p", progress=False)
    assert "F_escape_min_N" not in plain.columns
    with pytest.raises(ValueError, match="--metrics: unknown metric set 'grip'"):
        sweep(str(VEE), grid={"press_N": (5.0, 10.0, 2)}, out=tmp_path / "x", progress=False, metrics=["grip"])


def test_sweep_command_metrics_flag(tmp_path):
    proc = run("sweep", str(VEE), "--grid", "press_N=8:8:1", "--metrics", "escape", "--out", str(tmp_path / "s"),
               "--no-progress")
    assert proc.returncode == 0, proc.stderr
    header = (tmp_path / "s" / "results.csv").read_text().splitlines()[0].split(",")
    assert "F_escape_min_N" in header and "F_escape_min_direction_deg" in header


def test_compare_ranks_by_the_escape_force(tmp_path):
    strong = tmp_path / "strong_vee.toml"
    strong.write_text(VEE.read_text().replace('name = "disc_in_vee"', 'name = "strong_vee"')
                      .replace("press_N = 10.0", "press_N = 20.0"))
    table = compare([str(VEE), str(strong)], grids={None: {"r_disc_mm": (15.0, 15.0, 1)}}, models=("static",),
                    out=tmp_path / "c", progress=False, figures=False, rank_by="F_escape_min_N")
    ranking = rank(table)
    assert [s["concept"] for s in ranking] == ["strong_vee", "disc_in_vee"]
    assert ranking[0]["F_escape_min_mean_N"] == pytest.approx(weakest(20.0), rel=1e-3)
    assert "smallest escape force" in (tmp_path / "c" / "COMPARE.md").read_text()
    with pytest.raises(ValueError, match="--rank-by: unknown metric"):
        compare([str(VEE), str(strong)], models=("static",), out=tmp_path / "d", progress=False, rank_by="grip")
