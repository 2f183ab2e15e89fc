"""Sweeps: plans, the same rows through the thread pool and a Dask cluster, kill -9 and resume,
a directory that holds another sweep, parameter sets the concept rejects."""
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

import orthograsp
from orthograsp.concepts import ConceptError, load_concept
from orthograsp.io.run_store import RunStoreError
from orthograsp.analyses.sweep import (STATE_COLUMNS, evaluate_case, grid_plan, metric_columns, parse_grid, parse_range,
                              read_results, sample_plan)


def test_grid_plan_is_the_cartesian_product_inclusive():
    plan = grid_plan(parse_grid(["a=0:1:3", "b=5:5:1"]))
    assert plan.names == ("a", "b")
    assert plan.cases == ((0.0, 5.0), (0.5, 5.0), (1.0, 5.0))
    with pytest.raises(ValueError, match="--grid a: expected 3 numbers"):
        parse_grid(["a=0:1"])
    with pytest.raises(ValueError, match="COUNT must be a whole number"):
        parse_grid(["a=0:1:2.5"])
    with pytest.raises(ValueError, match="given twice"):
        parse_grid(["a=0:1:2", "a=0:1:3"])
    with pytest.raises(ValueError, match="COUNT 1 needs START == STOP"):
        grid_plan({"a": (0.0, 1.0, 1)})


def test_sample_plan_is_reproducible_and_inside_the_box():
    ranges = parse_range(["x=1:2", "y=-3:-1"])
    p1, p2 = sample_plan(50, ranges, seed=7), sample_plan(50, ranges, seed=7)
    assert p1 == p2 and p1 != sample_plan(50, ranges, seed=8)
    assert all(1 <= x <= 2 and -3 <= y <= -1 for x, y in p1.cases)
    with pytest.raises(ValueError, match="need finite LO <= HI"):
        sample_plan(3, {"x": (2.0, 1.0)}, seed=1)
    with pytest.raises(ValueError, match="give --seed"):
        sample_plan(3, ranges, seed=None)


def test_unknown_parameter_and_conflicts_fail_before_solving(tmp_path):
    with pytest.raises(ConceptError, match="parameters.D_mm: unknown parameter 'D_mm'"):
        orthograsp.sweep("exemplary", grid={"D_mm": (1, 2, 2)}, out=tmp_path / "a", progress=False)
    with pytest.raises(ValueError, match="both swept and fixed"):
        orthograsp.sweep("exemplary", grid={"L_T_mm": (40, 50, 2)}, sets={"L_T_mm": 45}, out=tmp_path / "b",
                         progress=False)
    with pytest.raises(ValueError, match="either a grid or a sample"):
        orthograsp.sweep("exemplary", out=tmp_path / "c", progress=False)
    assert not (tmp_path / "a" / "results.csv").exists()


def test_a_rejected_parameter_set_is_an_honest_row():
    concept = load_concept("exemplary")
    row = evaluate_case(concept, "static", {"L_B_mm": 500.0}, metric_columns(concept))  # the loop cannot close
    assert row["status"] == "invalid" and row["success"] == "false"
    assert "impossible geometry" in row["reason"] and row["L_B_mm"] == "500.0"


GRID = {"L_T_mm": (40.0, 60.0, 2), "D_obj_mm": (60.0, 75.0, 2)}


def same_rows(a: pd.DataFrame, b: pd.DataFrame):
    """The same rows, in whatever order (the CSV is in completion order; the returned frame and
    the parquet are in plan order, which the test asserts separately)."""
    cols = [c for c in a.columns if c != "solve_time_s"]
    by = ["L_T_mm", "D_obj_mm"]
    pd.testing.assert_frame_equal(a[cols].sort_values(by).reset_index(drop=True),
                                  b[cols].sort_values(by).reset_index(drop=True), check_exact=True)


@pytest.mark.slow
def test_thread_pool_and_dask_cluster_give_the_same_rows(tmp_path):
    from distributed import LocalCluster

    threads = orthograsp.sweep("exemplary", "static", grid=GRID, out=tmp_path / "threads", jobs=2, progress=False)
    assert list(threads.columns) == ["L_T_mm", "D_obj_mm"] + STATE_COLUMNS + metric_columns(load_concept("exemplary"))
    for col in ("F_hold_N", "F_pull_N", "torque_ratio", "touching", "stroke_mm", "solve_time_s", "flags"):
        assert col in threads.columns  # named as in the study's CSV
    assert len(threads) == 4 and threads["success"].all()
    assert list(zip(threads["L_T_mm"], threads["D_obj_mm"])) == [(40, 60), (40, 75), (60, 60), (60, 75)]
    assert threads["F_hold_N"].between(30, 90).all()  # the study's range for these designs
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        dask = orthograsp.sweep("exemplary", "static", grid=GRID, out=tmp_path / "dask",
                                scheduler=cluster.scheduler_address, progress=False)
    same_rows(threads, dask)
    assert list(zip(dask["L_T_mm"], dask["D_obj_mm"])) == [(40, 60), (40, 75), (60, 60), (60, 75)]  # plan order
    same_rows(pd.read_parquet(tmp_path / "dask" / "results.parquet"), dask)
    same_rows(read_results(tmp_path / "threads"), threads)
    # resuming a complete sweep solves nothing and returns the same rows
    again = orthograsp.sweep("exemplary", "static", grid=GRID, out=tmp_path / "threads", progress=False)
    pd.testing.assert_frame_equal(again, threads)
    with pytest.raises(RunStoreError, match="holds another sweep .differs in: cases"):
        orthograsp.sweep("exemplary", "static", grid={"L_T_mm": (40.0, 50.0, 2), "D_obj_mm": (60.0, 75.0, 2)},
                         out=tmp_path / "threads", progress=False)


def sweep_cmd(out):
    # the dynamic model: ~0.2 s a case, so the stop below lands between rows
    return [sys.executable, "-m", "orthograsp", "sweep", "exemplary", "--model", "dynamic", "--grid",
            "L_T_mm=50:50:1", "D_obj_mm=60:75:3", "--out", str(out), "--no-progress"]


def n_rows(out):
    p = out / "results.csv"
    return max(len(p.read_text().splitlines()) - 1, 0) if p.exists() else 0


@pytest.mark.slow
def test_killed_and_restarted_sweep_has_exactly_the_expected_rows(tmp_path):
    out = tmp_path / "sw"
    proc = subprocess.Popen(sweep_cmd(out), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    try:
        while n_rows(out) < 1:
            assert proc.poll() is None, proc.stderr.read()
            assert time.monotonic() - t0 < 600
            time.sleep(0.01)
        proc.send_signal(signal.SIGSTOP)  # frozen mid-run, still holding the lock
        busy = subprocess.run(sweep_cmd(out), capture_output=True, text=True, timeout=120)
        assert busy.returncode == 1 and "another orthograsp run is writing" in busy.stderr
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert 1 <= n_rows(out) < 3 and not (out / "results.parquet").exists()
    done = subprocess.run(sweep_cmd(out), capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    assert "3 cases: 3 settled" in done.stdout
    df = read_results(out)
    assert sorted(df["D_obj_mm"]) == [60.0, 67.5, 75.0] and (df["L_T_mm"] == 50).all()
    assert df["success"].all()
    pq = pd.read_parquet(out / "results.parquet")
    assert list(pq["D_obj_mm"]) == [60.0, 67.5, 75.0]  # the journal's order: here the plan's (one job)


@pytest.mark.parametrize("args, message", [
    (["--sample", "3", "--range", "L_T_mm=40:60"], "--sample needs --seed"),
    (["--grid", "L_T_mm=40:60:2", "--sample", "3", "--seed", "1"], "either --grid or --sample"),
    ([], "give --grid"),
    (["--grid", "L_T_mm=40:60"], "--grid L_T_mm: expected 3 numbers"),
])
def test_cli_usage_errors_name_the_option(tmp_path, capsys, args, message):
    from orthograsp.cli import main
    assert main(["sweep", "exemplary", "--out", str(tmp_path / "x"), *args]) == 1
    assert message in capsys.readouterr().err


def test_a_sweep_with_no_answered_case_exits_non_zero(tmp_path, capsys):
    from orthograsp.cli import main
    # L_B = 500 mm and 600 mm: the orthosis loop cannot close, so every case is rejected
    out = tmp_path / "x"
    assert main(["sweep", "exemplary", "--model", "static", "--grid", "L_B_mm=500:600:2", "--out", str(out),
                 "--no-progress"]) == 1
    err = capsys.readouterr().err
    assert "none of the 2 cases was answered (2 invalid)" in err
    rows = pd.read_csv(out / "results.csv")
    assert list(rows["status"]) == ["invalid", "invalid"]  # the record of why stays


def test_a_sweep_with_one_answered_case_exits_zero(tmp_path):
    from orthograsp.cli import main
    assert main(["sweep", "exemplary", "--model", "static", "--grid", "L_B_mm=25:500:2", "--out", str(tmp_path / "y"),
                 "--no-progress"]) == 0
