"""A sweep's cases in batches, and the batches run in this process, on threads, on worker
processes or on a Dask cluster: the same batches everywhere, so the same rows.

A batch is a few consecutive cases of the plan. In a warm grid walk a batch is one grid line
(the cases along the last, fastest axis with the other values fixed), cut into stretches of
at most CASES_PER_BATCH: its first case is solved cold, each next one continues from the one
before (the kernel's solve_warm, which falls back to the full multistart when the grasp
changes); these batches depend on the plan alone, so every executor walks the same chains
and gives the same rows. Cold, every case is solved on its own, and the batches are as many
as keep every worker busy (a few per worker, at most CASES_PER_BATCH cases each). Each worker keeps one :class:`~orthograsp.engine.DesignPoint` per concept, so a
case re-reads only the concept sections its values change.

Rows come back to the caller, which alone writes the journal: a kill -9 of the sweep (or of
a worker) leaves only whole rows on file, and a killed worker process leaves no orphan (it
exits when its parent has gone).
"""
from __future__ import annotations

import os
import threading
import time
from dataclasses import dataclass
from typing import Dict, Iterable, Iterator, List, Mapping, Optional, Sequence, Tuple

from ..concepts import Concept, ConceptError
from ..engine import CaseResult, CaseStatus, DesignPoint
from ..engine.escape import optional_metric_cells
from ..io.csv_cells import csv_cell
from .bounded_pool import BATCH_PER_WORKER, bounded_map
from .worker_pools import POOLS

__all__ = ["CASES_PER_BATCH", "POOLS", "CaseBatch", "batch_size", "batches", "case_row", "run_batch", "run_batches"]

# Cases per batch: a Dask task or a pool item. At a few ms a case, a batch is ~0.1 s of work,
# so a scheduler's few ms per task stay a few per cent; small enough that the journal is
# written every few tenths of a second.
CASES_PER_BATCH = 20
_PARENT_POLL_S = 0.5  # how often a worker process checks that its parent still runs


@dataclass(frozen=True)
class CaseBatch:
    """Consecutive cases (parameter values), solved in order; `warm`: each from the one before."""
    cases: Tuple[Dict[str, float], ...]
    warm: bool = False


def batch_size(cases: int, workers: int, warm: bool) -> int:
    """Cases per batch: CASES_PER_BATCH for a warm walk; cold, fewer when the plan is small, so
    that each worker gets BATCH_PER_WORKER batches."""
    if warm:
        return CASES_PER_BATCH
    return max(1, min(CASES_PER_BATCH, -(-cases // (BATCH_PER_WORKER * max(1, workers)))))


def batches(todo: Iterable[Dict[str, float]], names: Sequence[str], warm: bool,
            size: int = CASES_PER_BATCH) -> Iterator[CaseBatch]:
    """The todo cases (in plan order) as batches of at most `size`; with `warm`, a batch never
    leaves its grid line (the cases whose values but the last name's are equal)."""
    line: List[Dict[str, float]] = []
    line_key = None
    for case in todo:
        key = tuple(case[n] for n in names[:-1]) if warm else None
        if line and (len(line) == size or key != line_key):
            yield CaseBatch(tuple(line), warm)
            line = []
        line.append(case)
        line_key = key
    if line:
        yield CaseBatch(tuple(line), warm)


def case_row(point: DesignPoint, values: Mapping[str, float], columns: Sequence[str],
             warm: Optional[CaseResult] = None) -> Tuple[Dict[str, str], Optional[CaseResult]]:
    """One case's row (and its CaseResult, None for a case that did not solve).

    A parameter set the concept rejects (impossible geometry, a value out of range) gives an
    honest row with status ``invalid`` and the reason; a solve that raises (options the solver
    rejects, a state where the model's laws are undefined) a row with status ``failed`` and
    the error. Either way the sweep goes on."""
    row = {n: csv_cell(v) for n, v in values.items()}
    row["model"] = point.kind
    try:
        res = point.evaluate(values, warm=warm)
    except ConceptError as exc:
        return row | {"status": CaseStatus.INVALID, "success": "false", "reason": " ".join(str(exc).split())}, None
    except (ValueError, RuntimeError, ArithmeticError) as exc:  # the kernel's errors, one case's own
        why = " ".join(str(exc).split()) or type(exc).__name__
        return row | {"status": CaseStatus.FAILED, "success": "false", "reason": f"the solve raised: {why}"}, None
    full = res.row()
    try:
        full |= optional_metric_cells(res, columns)
    except (ValueError, RuntimeError, ArithmeticError) as exc:  # the row keeps its solve, without them
        full["flags"] = "; ".join(f for f in (full.get("flags"), f"optional metrics: {exc}") if f)
    row |= {"status": res.status, "success": csv_cell(bool(res.success)), "reason": " ".join(str(res.reason).split())}
    row |= {c: csv_cell(full.get(c)) for c in columns}
    return row, res


def _walk(point: DesignPoint, batch: CaseBatch, columns: Sequence[str]) -> Iterator[Dict[str, str]]:
    previous: Optional[CaseResult] = None
    for values in batch.cases:
        row, res = case_row(point, values, columns, warm=previous if batch.warm else None)
        if batch.warm:  # a case that did not solve breaks the chain: the next one starts cold
            previous = res if res is not None and res.raw is not None else None
        yield row


def run_batch(concept: Concept, model: str, columns: Sequence[str], batch: CaseBatch) -> List[Dict[str, str]]:
    """The rows of one batch (module-level and pure, so a Dask worker can run it)."""
    return list(_walk(DesignPoint(concept, model), batch, columns))


# ---- the executors ------------------------------------------------------------------------------
class _Worker:
    """What a worker keeps between batches: its design point."""
    point: Optional[DesignPoint] = None
    columns: Sequence[str] = ()


_process_worker = _Worker()  # in a worker process: its one design point


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(_PARENT_POLL_S)
    os._exit(1)  # the sweep was killed: its journal holds every row it wrote, nothing else to do


def _start_process_worker(concept: Concept, model: str, columns: Sequence[str]) -> None:
    _process_worker.point = DesignPoint(concept, model)
    _process_worker.columns = list(columns)
    threading.Thread(target=_watch_parent, args=(os.getppid(),), daemon=True).start()


def _run_in_process_worker(batch: CaseBatch) -> List[Dict[str, str]]:
    return list(_walk(_process_worker.point, batch, _process_worker.columns))


def run_batches(concept: Concept, model: str, todo: Iterable[Dict[str, float]], count: int, names: Sequence[str],
                columns: Sequence[str], *, warm: bool, jobs: int = 1, pool: str = POOLS[0],
                scheduler: Optional[str] = None) -> Iterator[Dict[str, str]]:
    """Rows of the `count` todo cases as they finish: here (jobs 1), on `jobs` worker processes
    or threads (`pool`), or on the Dask cluster at `scheduler`; at most BATCH_PER_WORKER batches
    per worker are handed out at a time, so memory does not grow with the plan."""
    if pool not in POOLS:
        raise ValueError(f"pool: unknown pool '{pool}' ({', '.join(POOLS)})")
    if scheduler:
        yield from _on_dask(concept, model, columns, todo, count, names, warm, scheduler)
        return
    work = batches(todo, names, warm, batch_size(count, jobs, warm))
    if jobs == 1:
        point = DesignPoint(concept, model)
        for batch in work:
            yield from _walk(point, batch, columns)  # row by row: the journal follows each case
    elif pool == "threads":
        local = threading.local()

        def on_thread(batch: CaseBatch) -> List[Dict[str, str]]:
            if getattr(local, "point", None) is None:
                local.point = DesignPoint(concept, model)
            return list(_walk(local.point, batch, columns))

        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(max_workers=jobs) as ex:
            for _, rows in bounded_map(ex, on_thread, work, BATCH_PER_WORKER * jobs):
                yield from rows
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        # fork where there is one: the workers start with everything imported (spawn re-imports)
        method = "fork" if "fork" in multiprocessing.get_all_start_methods() else None
        with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context(method),
                                 initializer=_start_process_worker, initargs=(concept, model, list(columns))) as ex:
            for _, rows in bounded_map(ex, _run_in_process_worker, work, BATCH_PER_WORKER * jobs):
                yield from rows


def _on_dask(concept: Concept, model: str, columns: Sequence[str], todo: Iterable[Dict[str, float]], count: int,
             names: Sequence[str], warm: bool, scheduler: str) -> Iterator[Dict[str, str]]:
    from .cluster import connect

    with connect(scheduler) as client:
        from distributed import as_completed as finished

        shared = client.scatter(concept, broadcast=True)
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        work = batches(todo, names, warm, batch_size(count, workers, warm))

        def submit(batch: CaseBatch):
            return client.submit(run_batch, shared, model, list(columns), batch, pure=False)

        first = [submit(b) for _, b in zip(range(BATCH_PER_WORKER * workers), work)]
        running = finished(first, loop=client.loop)
        for fut in running:
            rows = fut.result()
            fut.release()
            nxt = next(work, None)
            if nxt is not None:
                running.add(submit(nxt))
            yield from rows
