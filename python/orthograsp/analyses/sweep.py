"""Sweeps: any named parameters of any concept, one solve per case, resumable.

>>> import orthograsp
>>> df = orthograsp.sweep("exemplary", model="static", grid={"L_T_mm": (40, 60, 3), "D_obj_mm": (60, 75, 2)},
...                       out="results/sweep")                # a pandas DataFrame, one row per case

(``orthograsp.sweep`` is this function; import the module's other names with
``from orthograsp.sweep import ...``.)

A plan is either a full grid (``NAME=START:STOP:COUNT``: COUNT evenly spaced values from
START to STOP inclusive, the cartesian product over names) or a uniform random sample
(``--sample N --range NAME=LO:HI ... --seed S``: numpy's ``default_rng(S)``, so a seed
gives the same cases on every machine). ``--set NAME=V`` fixes other parameters.

Writes, in DIR:
  results.csv      the journal: one row per case as it finishes (``orthograsp.run_store``:
                   locked while the sweep runs, resumable, no row lost or doubled);
  results.parquet  the same rows, typed, in the journal's order: streamed in row groups as
                   the rows arrive and moved into place when the sweep ends (a re-run
                   streams the journal into it again), so no run holds its rows in memory;
  sweep.json       what was swept (the design: the concept's content hash and every
                   override; model, cases, fixed parameters): a re-run on DIR continues only
                   the same sweep, and rows without it are not resumed.

Equal cases (``--grid X=60:60:3``, a sample whose range has LO = HI) are merged before
solving: the plan says how many it was given and how many distinct cases it solves. A case
that fails (the concept rejects its values, or its solve raises) is a row with its status
and reason; the sweep goes on.

A static grid is walked warm by default: along each grid line (the last, fastest axis) a
case continues from its neighbour's equilibrium (the kernel's solve_warm, which falls back
to the full multistart when the grasp changes), the same rows as cold solves within the
warm-solve tolerance; ``cold=True`` (``--cold``) solves each case on its own. Cases go out
in batches (sweep_cases.py), each worker keeping one engine.DesignPoint: to
``jobs`` worker processes (or threads, ``pool="threads"``), or as Dask tasks of a batch each
to an existing Dask distributed cluster at ``scheduler`` (same rows), at most a few batches
per worker at a time, so the memory of a run does not grow with its plan.

Row columns: the swept parameters, then ``model, status, success, reason``, the metric
columns the concept declares (named and chosen as in the study's CSV: ``CaseResult.row()``),
``solve_time_s`` and ``flags``. A dynamic row is the dynamic model alone (``orthograsp
compare`` runs both models side by side). docs/throughput.md says what it costs.
"""
from __future__ import annotations

import itertools
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ..concepts import Concept, ConceptError, limits, load_concept
from ..concepts.grid import parse_axis, parse_bounds
from ..engine.columns import metric_columns as concept_metric_columns
from ..engine.columns import optional_metric_columns
from ..engine import DesignPoint
from ..io.parquet_rows import ParquetRows
from ..io.run_store import RunStore, RunStoreError, check_manifest
from .cluster import check_scheduler_address
from .sweep_cases import POOLS, case_row, run_batches
from .run_columns import STATE_COLUMNS, TRAILING_COLUMNS, check_parameter_names
from .run_design import design_record

__all__ = ["SweepPlan", "SweepRun", "grid_plan", "sample_plan", "parse_grid", "parse_range", "evaluate_case", "sweep",
           "run_sweep",
           "STATE_COLUMNS", "TEXT_COLUMNS", "metric_columns", "read_results"]

TEXT_COLUMNS = {"model", "status", "success", "reason", "touching", "flags"}  # the others are numbers
MAX_CASES = limits.MAX_CASES


# ---- plans ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SweepPlan:
    names: Tuple[str, ...]
    cases: Tuple[Tuple[float, ...], ...]  # distinct, in plan order
    kind: str  # "grid" or "sample"
    planned: int = 0  # cases given, equal ones counted (0: as many as `cases`)

    def __post_init__(self):
        if not self.planned:
            object.__setattr__(self, "planned", len(self.cases))

    def describe(self) -> str:
        """'3 cases', or '1 distinct case of 3 planned' when equal cases were merged."""
        n = len(self.cases)
        if n == self.planned:
            return f"{n} case{'s' * (n != 1)}"
        return f"{n} distinct case{'s' * (n != 1)} of {self.planned} planned (equal cases merged)"

    def values(self, i: int) -> Dict[str, float]:
        return dict(zip(self.names, self.cases[i]))

    def key(self, values: Sequence[float]) -> Tuple[float, ...]:
        return tuple(float(v) for v in values)


def grid_plan(grid: Mapping[str, Tuple[float, float, int]]) -> SweepPlan:
    """The cartesian product of COUNT evenly spaced values START..STOP (inclusive) per name
    (an empty grid: one case, the concept's own parameter values)."""
    axes = []
    total = 1
    for name, (start, stop, count) in grid.items():
        if not (math.isfinite(start) and math.isfinite(stop)):
            raise ValueError(f"grid {name}: START and STOP must be finite")
        if isinstance(count, bool) or not math.isfinite(count) or int(count) != count or count < 1:
            raise ValueError(f"grid {name}: COUNT must be a whole number >= 1, got {count}")
        if count == 1 and start != stop:
            raise ValueError(f"grid {name}: COUNT 1 needs START == STOP")
        total *= int(count)
        if total > MAX_CASES:
            raise ValueError(f"grid: more than {MAX_CASES} cases")
        axes.append([float(v) for v in np.linspace(start, stop, int(count))])
    combos = [tuple(c) for c in itertools.product(*axes)]
    return SweepPlan(tuple(grid), _distinct(combos), "grid", len(combos))


def _distinct(cases: Iterable[Tuple[float, ...]]) -> Tuple[Tuple[float, ...], ...]:
    """The cases with equal ones merged, first occurrence kept (one solve, one row each)."""
    return tuple(dict.fromkeys(cases))


def sample_plan(n: int, ranges: Mapping[str, Tuple[float, float]], seed: int) -> SweepPlan:
    """N cases drawn uniformly in the box of ranges with numpy's default_rng(seed)."""
    if not ranges:
        raise ValueError("sample: give at least one --range NAME=LO:HI")
    n = limits.whole_number(n, "sample (--sample N)", 1, MAX_CASES)
    if seed is None:
        raise ValueError("sample: give --seed S (the same seed gives the same cases)")
    seed = limits.whole_number(seed, "seed (--seed)", 0, limits.MAX_SEED)  # 1.7 is no seed, nor is -1
    for name, (lo, hi) in ranges.items():
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ValueError(f"range {name}: need finite LO <= HI, got {lo}:{hi}")
    rng = np.random.default_rng(int(seed))
    lo = np.array([r[0] for r in ranges.values()])
    hi = np.array([r[1] for r in ranges.values()])
    pts = lo + (hi - lo) * rng.random((int(n), len(ranges)))
    return SweepPlan(tuple(ranges), _distinct(tuple(float(x) for x in p) for p in pts), "sample", int(n))


def parse_grid(items: Iterable[str]) -> Dict[str, Tuple[float, float, int]]:
    """['NAME=START:STOP:COUNT', ...] -> {name: (start, stop, count)} (the grid syntax of
    concepts/grid.py; a sweep's grid takes no value lists)."""
    out: Dict[str, Tuple[float, float, int]] = {}
    for item in items:
        axis = parse_axis(item, "--grid", lists=False)
        if axis.name in out:
            raise ValueError(f"--grid {axis.name}: given twice")
        out[axis.name] = axis.span
    return out


def parse_range(items: Iterable[str]) -> Dict[str, Tuple[float, float]]:
    """['NAME=LO:HI', ...] -> {name: (lo, hi)}."""
    out: Dict[str, Tuple[float, float]] = {}
    for item in items:
        name, lo, hi = parse_bounds(item, "--range")
        if name in out:
            raise ValueError(f"--range {name}: given twice")
        out[name] = (lo, hi)
    return out


# ---- one case -----------------------------------------------------------------------------------
def metric_columns(concept: Concept, metrics: Sequence[str] = ()) -> List[str]:
    """The columns after ``success`` of a sweep's rows: the concept's metric columns
    (engine.columns), those of the optional metric sets `metrics` (e.g. "escape"), then
    solve_time_s and flags."""
    return concept_metric_columns(concept.resolve("static")) + optional_metric_columns(metrics) + TRAILING_COLUMNS


def evaluate_case(concept: Concept, model: str, values: Mapping[str, float],
                  columns: Sequence[str]) -> Dict[str, str]:
    """Solve one case, cold, and return its row (module-level and pure, so a Dask worker can
    run it). `columns`: the metric columns (:func:`metric_columns`). A rejected parameter set
    or a solve that raises is an honest row (``sweep_cases.case_row``)."""
    return case_row(DesignPoint(concept, model), values, columns)[0]


# ---- the sweep --------------------------------------------------------------------------------
def _manifest(concept: Concept, model: str, plan: SweepPlan, sets: Mapping[str, float],
              metrics: Sequence[str] = ()) -> Dict[str, Any]:
    out = {"design": design_record(concept), "model": model, "plan": plan.kind, "parameters": list(plan.names),
           "set": dict(sorted(sets.items())), "cases": [list(c) for c in plan.cases]}
    if metrics:  # only when asked, so the manifests of runs without them stay as they were
        out["metrics"] = list(metrics)
    return out


def read_results(directory: Union[str, Path]) -> "pd.DataFrame":  # noqa: F821
    """The typed rows of a sweep directory's results.csv (numbers as floats, success as bool)."""
    import pandas as pd

    df = pd.read_csv(Path(directory) / "results.csv", dtype=str, keep_default_na=False)
    return _typed(df)


def _typed(df):
    import pandas as pd

    for c in df.columns:
        if c in TEXT_COLUMNS:
            continue
        df[c] = pd.to_numeric(df[c].replace("", float("nan")))
    if "success" in df:
        df["success"] = df["success"] == "true"
    return df


@dataclass(frozen=True)
class SweepRun:
    """What a sweep run left in its directory: the plan's description, how many rows of each
    status (the rows are in results.csv and results.parquet)."""
    directory: Path
    plan: SweepPlan
    counts: Dict[str, int]

    @property
    def rows(self) -> int:
        return sum(self.counts.values())


def sweep(concept: Union[str, Path, Concept], model: str = "static", *,
          grid: Optional[Mapping[str, Tuple[float, float, int]]] = None,
          sample: Optional[int] = None, ranges: Optional[Mapping[str, Tuple[float, float]]] = None,
          seed: Optional[int] = None, sets: Optional[Mapping[str, float]] = None,
          out: Union[str, Path], jobs: int = 1, scheduler: Optional[str] = None,
          progress: bool = True, cold: bool = False, pool: str = POOLS[0],
          metrics: Sequence[str] = ()) -> "pd.DataFrame":  # noqa: F821
    """Run (or continue) a sweep into `out` (:func:`run_sweep`); returns its rows in plan
    order as a DataFrame."""
    import pandas as pd

    run = run_sweep(concept, model, grid=grid, sample=sample, ranges=ranges, seed=seed, sets=sets, out=out,
                    jobs=jobs, scheduler=scheduler, progress=progress, cold=cold, pool=pool, metrics=metrics)
    df = pd.read_parquet(run.directory / "results.parquet")
    names = list(run.plan.names)
    order = {run.plan.key(c): i for i, c in enumerate(run.plan.cases)}
    at = [order[tuple(float(x) for x in vals)] for vals in zip(*(df[n] for n in names))] if names else [0] * len(df)
    df = df.iloc[sorted(range(len(df)), key=at.__getitem__)].reset_index(drop=True)
    df.attrs["plan"] = run.plan.describe()  # the plan's count, equal cases merged
    return df


def run_sweep(concept: Union[str, Path, Concept], model: str = "static", *,
              grid: Optional[Mapping[str, Tuple[float, float, int]]] = None,
              sample: Optional[int] = None, ranges: Optional[Mapping[str, Tuple[float, float]]] = None,
              seed: Optional[int] = None, sets: Optional[Mapping[str, float]] = None,
              out: Union[str, Path], jobs: int = 1, scheduler: Optional[str] = None,
              progress: bool = True, cold: bool = False, pool: str = POOLS[0],
              metrics: Sequence[str] = ()) -> SweepRun:
    """Run (or continue) a sweep into `out`, holding no more rows in memory than one Parquet
    row group, whatever the plan's size.

    A grid walks its lines warm (each case continued from its neighbour along the last
    axis; sweep_cases.py) unless `cold`; a sample, or the dynamic model, solves every case
    cold. `jobs` > 1: that many worker processes (`pool` "processes") or threads. `metrics`:
    optional metric sets added to every row (engine.columns.OPTIONAL_METRICS, e.g. "escape":
    the escape force's minimum over 36 directions and its direction, static model)."""
    from tqdm.auto import tqdm

    if model not in ("static", "dynamic"):
        raise ValueError(f"model: unknown model '{model}' (static, dynamic)")
    optional = list(dict.fromkeys(metrics))
    optional_metric_columns(optional)  # an unknown set is an error before anything runs
    if optional and model != "static":
        raise ValueError(f"--metrics {','.join(optional)}: needs --model static (the escape force continues a "
                         "static equilibrium)")
    if (grid is None) == (sample is None):
        raise ValueError("give either a grid or a sample (with ranges and a seed), not both or neither")
    jobs = limits.whole_number(jobs, "jobs (--jobs)", 1, limits.MAX_JOBS)
    if pool not in POOLS:
        raise ValueError(f"pool (--pool): unknown pool '{pool}' ({', '.join(POOLS)})")
    if scheduler is not None:
        check_scheduler_address(scheduler)  # before any solving (the connection waits a bounded time)
    plan = grid_plan(grid) if grid is not None else sample_plan(sample, ranges or {}, seed)
    base = concept if isinstance(concept, Concept) else load_concept(concept)
    sets = dict(sets or {})
    for name in plan.names:
        if name not in base.parameters:
            raise ConceptError(base.source, f"parameters.{name}",
                               f"unknown parameter '{name}' (known: {', '.join(sorted(base.parameters))})")
        if name in sets:
            raise ValueError(f"{name}: both swept and fixed with --set")
    base = base.with_overrides(sets)  # checks the fixed values once, before any solving
    check_parameter_names(base)
    out = Path(out)
    metrics = metric_columns(base, metrics)
    columns = list(plan.names) + STATE_COLUMNS + metrics
    names = plan.names
    warm = not cold and plan.kind == "grid" and model == "static"

    def key(row: Mapping[str, str]) -> Tuple[float, ...]:
        return tuple(float(row[n]) for n in names)

    counts: Dict[str, int] = {}
    with RunStore(out, columns, key=key, keep_rows=False) as store:
        for note in store.repairs:
            print(f"orthograsp: {store.path}: {note}", file=sys.stderr)
        check_manifest(out / "sweep.json", _manifest(base, model, plan, sets, optional), len(store.done))
        planned = {plan.key(c) for c in plan.cases}
        stray = [k for k in store.done if k not in planned]
        if stray:
            raise RunStoreError(f"{store.path}: {len(stray)} row(s) are not cases of this sweep")
        del planned, stray
        table = ParquetRows(out / "results.parquet", columns, TEXT_COLUMNS)
        try:
            for row in store.rows_on_file():  # the journal's rows first, then each new one as it is written
                table.add(row)
                counts[row["status"]] = counts.get(row["status"], 0) + 1
            # the cases to solve, made as they are handed out (not a list of the plan's size)
            left = len(plan.cases) - len(store.done)  # every row on file is a case of the plan (above)
            todo = (plan.values(i) for i, c in enumerate(plan.cases) if plan.key(c) not in store.done)
            bar = tqdm(total=len(plan.cases), initial=len(plan.cases) - left, disable=not progress,
                       desc=f"sweep {base.name} ({model}{', warm' * warm})", unit="case", file=sys.stderr)
            try:
                for row in run_batches(base, model, todo, left, names, metrics, warm=warm, jobs=jobs, pool=pool,
                                       scheduler=scheduler):
                    store.append(row)
                    table.add(row)
                    counts[row["status"]] = counts.get(row["status"], 0) + 1
                    bar.set_postfix_str(f"{row['status']} F_hold={row.get('F_hold_N', '')[:8]}", refresh=False)
                    bar.update(1)
            finally:
                bar.close()
        except BaseException:
            table.abandon()
            raise
        table.close()
    return SweepRun(out, plan, counts)
