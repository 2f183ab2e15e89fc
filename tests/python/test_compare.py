"""orthograsp concepts / orthograsp compare, end to end on the shipped concepts (small grid)."""
import subprocess
import sys

import pandas as pd
import pytest

from orthograsp.analyses.compare import parse_compare_grid, rank
from orthograsp.concepts import shipped_concepts

COMPARED = [c for c in ("exemplary", "lever", "tendon_glove", "motor_oval") if c in shipped_concepts()]


def run(*args, **kw):
    return subprocess.run([sys.executable, "-m", "orthograsp", *args], capture_output=True, text=True, timeout=1800,
                          **kw)


def test_concepts_lists_every_shipped_concept_name_first_one_line_each():
    proc = run("concepts")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert [ln.split()[0] for ln in lines] == shipped_concepts()
    assert all(len(ln.split(None, 1)) == 2 for ln in lines)  # a description after the name
    assert {"exemplary", "lever"} <= set(shipped_concepts())


def test_compare_grid_parsing():
    g = parse_compare_grid(["D_obj_mm=60:75:3", "lever:p_PP_mm=20:30:2"])
    assert g == {None: {"D_obj_mm": (60.0, 75.0, 3)}, "lever": {"p_PP_mm": (20.0, 30.0, 2)}}
    with pytest.raises(ValueError, match="given twice"):
        parse_compare_grid(["a=1:2:2", "a=1:3:2"])


def test_compare_refuses_a_parameter_one_concept_lacks(tmp_path):
    proc = run("compare", "exemplary", "lever", "--grid", "L_T_mm=40:50:2", "--out", str(tmp_path / "c"))
    assert proc.returncode == 1
    assert "lever.toml (shipped): parameters.L_T_mm: unknown parameter 'L_T_mm'" in proc.stderr
    assert "exemplary:L_T_mm=" in proc.stderr  # says how to grid one concept only
    assert not (tmp_path / "c" / "runs").exists()  # nothing solved


@pytest.mark.slow
def test_compare_the_shipped_concepts_end_to_end(tmp_path):
    assert len(COMPARED) >= 2
    out = tmp_path / "cmp"
    proc = run("compare", *COMPARED, "--grid", "D_obj_mm=60:67.5:2", "--models", "static,dynamic", "--out", str(out),
               "--no-progress", "--jobs", "2")
    assert proc.returncode == 0, proc.stderr
    table = pd.read_csv(out / "compare.csv", keep_default_na=False)
    assert len(table) == len(COMPARED) * 2 * 2
    assert set(table["concept"]) == set(COMPARED) and set(table["case"]) == {"D_obj_mm=60", "D_obj_mm=67.5"}
    for col in ("F_hold_N", "F_pull_N", "torque_ratio", "n_contacts", "status", "model"):
        assert col in table.columns
    # every shipped concept holds the object in both models, and the two models agree
    assert (table["success"].astype(str) == "True").all(), table[["concept", "model", "case", "status"]]
    for (concept, case), sub in table.groupby(["concept", "case"]):
        st = float(sub[sub["model"] == "static"]["F_hold_N"].iloc[0])
        dy = float(sub[sub["model"] == "dynamic"]["F_hold_N"].iloc[0])
        tol = 0.05 if concept == "exemplary" else 1e-4  # exemplary: dynamic at K_c 1e5, static 1e9
        assert abs(dy - st) / st < tol, (concept, case, st, dy)
    # compare.csv holds exactly what each sweep wrote (its Parquet file in the journal's order)
    for concept in COMPARED:
        sweep = pd.read_parquet(out / "runs" / concept / "static" / "results.parquet").sort_values("D_obj_mm")
        mine = table[(table["concept"] == concept) & (table["model"] == "static")]
        assert list(mine["F_hold_N"].astype(float)) == list(sweep["F_hold_N"])
    png = (out / "compare.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    md = (out / "COMPARE.md").read_text()
    ranking = [s["concept"] for s in rank(_typed(table))]
    ranked_lines = [ln for ln in md.splitlines() if ln.startswith("| ") and ln.split("|")[1].strip().isdigit()]
    assert [ln.split("|")[2].strip() for ln in ranked_lines] == ranking
    assert "ranked by the share of cases that hold the object" in md
    for word in ("paper", "Fig 4", "CONCEPT" + ".md"):  # no paper text, no document outside the repository
        assert word not in md
    # a re-run continues: nothing is solved again, same table
    again = run("compare", *COMPARED, "--grid", "D_obj_mm=60:67.5:2", "--models", "static,dynamic", "--out",
                str(out), "--no-progress")
    assert again.returncode == 0, again.stderr
    pd.testing.assert_frame_equal(pd.read_csv(out / "compare.csv", keep_default_na=False), table)


def _typed(table):
    t = table.copy()
    t["success"] = t["success"].astype(str) == "True"
    for c in ("F_hold_N", "F_pull_N", "torque_ratio", "n_contacts"):
        t[c] = pd.to_numeric(t[c].replace("", float("nan")))
    return t
