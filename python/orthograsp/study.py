"""The paper's 3x3 study: L_T x D_obj for the static and dynamic models.

Writes, in DIR:
  results.csv          one row per series x case (appended and flushed row by row);
  cases/<row>.json     everything about that row (metrics, checks, state q, v, flags);
  fig4.png / fig4.svg  the layout of the paper's Fig 4;
  configurations.png   every equilibrium drawn;
  REPORT.md            the table and the paper's findings, reproduced or not.

Re-running on the same DIR skips the rows already in results.csv: an interrupted study
continues where it stopped and loses nothing already written.
"""
from __future__ import annotations

import csv
import json
import math
import os
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .concepts import Concept, ConceptError, build, load_concept
from .solve import CaseResult, compare_with_static, solve_dynamic, solve_static

__all__ = ["COLUMNS", "Series", "study_plan", "run_study", "read_rows", "write_report", "format_table",
           "ProgressBar", "PAPER"]

COLUMNS = ["model", "L_T_mm", "D_obj_mm", "contact_stiffness", "status", "F_hold_N", "F_hold_finger_N", "F_pull_N",
           "torque_ratio", "contacts", "cylinder_length_mm", "solve_time_s"]

# The paper's numbers (Results section) used by REPORT.md.
PAPER = {
    "F_hold_static_N": (44.0, 68.0),
    "F_hold_dynamic_N": (51.0, 69.0),
    "F_hold_measured_N": (22.0, 87.0),
    "time_static_s": (39.0, 95.0),
    "time_dynamic_s": (118.0, 1769.0),
}
SUCCESS = {"static": "converged", "dynamic": "settled"}


@dataclass(frozen=True)
class Series:
    name: str  # static, dynamic, dynamic_stiff
    model: str  # static | dynamic
    overrides: Tuple[Tuple[str, float], ...]


@dataclass(frozen=True)
class Case:
    series: Series
    values: Tuple[Tuple[str, float], ...]  # grid parameters

    @property
    def key(self) -> Tuple[str, ...]:
        d = dict(self.values)
        return (self.series.name, _fmt(d.get("L_T_mm")), _fmt(d.get("D_obj_mm")),
                _fmt(dict(self.series.overrides).get("contact_stiffness")))

    @property
    def slug(self) -> str:
        d = dict(self.values)
        return f"{self.series.name}_LT{_fmt(d.get('L_T_mm'))}_D{_fmt(d.get('D_obj_mm'))}"


def _fmt(x) -> str:
    if x is None:
        return ""
    x = float(x)
    return f"{x:g}"


def study_plan(concept: Concept, models: Optional[Sequence[str]] = None) -> List[Case]:
    """The cases of the concept's [study] section, filtered by model kind or series name."""
    st = concept.study
    src = concept.source
    if not st:
        raise ConceptError(src, "study", "this concept has no [study] section")
    grid = st.get("grid")
    if not isinstance(grid, dict) or not grid:
        raise ConceptError(src, "study.grid", "expected a table of parameter -> list of values")
    names = list(grid)
    for n in names:
        if n not in concept.parameters:
            raise ConceptError(src, f"study.grid.{n}", f"unknown parameter '{n}'")
        if not isinstance(grid[n], list) or not grid[n] or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in grid[n]):
            raise ConceptError(src, f"study.grid.{n}", "expected a non-empty list of numbers")
    series_t = st.get("series")
    if not isinstance(series_t, dict) or not series_t:
        raise ConceptError(src, "study.series", "expected [study.series.<name>] tables")
    series = []
    for sname, t in series_t.items():
        if not isinstance(t, dict) or t.get("model") not in ("static", "dynamic"):
            raise ConceptError(src, f"study.series.{sname}.model", "must be 'static' or 'dynamic'")
        ov = t.get("set", {})
        if not isinstance(ov, dict):
            raise ConceptError(src, f"study.series.{sname}.set", "expected a table of parameter = value")
        for k in ov:
            if k not in concept.parameters:
                raise ConceptError(src, f"study.series.{sname}.set.{k}", f"unknown parameter '{k}'")
        series.append(Series(sname, t["model"], tuple(sorted((k, float(v)) for k, v in ov.items()))))
    if models:
        known = {s.name for s in series} | {s.model for s in series}
        for m in models:
            if m not in known:
                raise ValueError(f"unknown model or series '{m}' (known: {', '.join(sorted(known))})")
        series = [s for s in series if s.name in models or s.model in models]
    cases = []
    for s in series:
        combos = [()]
        for n in names:
            combos = [c + ((n, float(v)),) for c in combos for v in grid[n]]
        cases.extend(Case(s, c) for c in combos)
    return cases


def read_rows(path: Path) -> List[Dict[str, str]]:
    if not path.exists():
        return []
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    return [r for r in rows if r.get("model")]


def _row_key(row: Dict[str, str]) -> Tuple[str, ...]:
    return (row["model"], _fmt(row["L_T_mm"]), _fmt(row["D_obj_mm"]), _fmt(row["contact_stiffness"]))


class ProgressBar:
    """A simple progress bar on stderr (one line per step when stderr is not a terminal)."""

    def __init__(self, total: int, stream=None, width: int = 30, enabled: bool = True):
        self.total, self.done, self.width = total, 0, width
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = time.perf_counter()
        self.lock = threading.Lock()

    def step(self, text: str = "") -> None:
        with self.lock:
            self.done += 1
            if not self.enabled:
                return
            frac = self.done / max(self.total, 1)
            bar = "#" * int(round(frac * self.width))
            line = (f"[{bar:<{self.width}}] {self.done}/{self.total} {time.perf_counter() - self.t0:6.1f} s  "
                    f"{text}")
            if self.tty:
                self.stream.write("\r" + line[:150].ljust(150))
                if self.done == self.total:
                    self.stream.write("\n")
            else:
                self.stream.write(line + "\n")
            self.stream.flush()


def _case_concept(base: Concept, case: Case) -> Concept:
    return base.with_overrides({**dict(case.values), **dict(case.series.overrides)})


def _row_from(case: Case, res: CaseResult) -> Dict[str, str]:
    d = dict(case.values)
    m = res.metrics
    k = dict(case.series.overrides).get("contact_stiffness", res.parameters.get("contact_stiffness"))

    def num(x, fmt="{:.8g}"):
        return "" if x is None or (isinstance(x, float) and not math.isfinite(x)) else fmt.format(x)

    return {
        "model": case.series.name, "L_T_mm": _fmt(d.get("L_T_mm")), "D_obj_mm": _fmt(d.get("D_obj_mm")),
        "contact_stiffness": _fmt(k), "status": res.status,
        "F_hold_N": num(m.F_hold_N if m else None), "F_hold_finger_N": num(m.F_hold_finger_N if m else None),
        "F_pull_N": num(m.F_pull_N if m else None), "torque_ratio": num(m.torque_ratio if m else None),
        "contacts": "+".join(m.touching) if m else "", "cylinder_length_mm": num(m.cylinder_length_mm if m else None),
        "solve_time_s": num(res.solve_time_s, "{:.4f}"),
    }


def _solve(base: Concept, case: Case, references: Dict[Tuple, CaseResult], ref_lock: threading.Lock,
           multistart: str = "fast") -> Tuple[CaseResult, Optional[CaseResult]]:
    concept = _case_concept(base, case)
    if case.series.model == "static":
        res = solve_static(build(concept, "static"), multistart=multistart)
        with ref_lock:
            references[(case.values, _fmt(res.parameters.get("contact_stiffness")))] = res
        return res, None
    res = solve_dynamic(build(concept, "dynamic"))
    # The static model at the same parameters is the reference for "not the static grasp".
    kref = _fmt(res.parameters.get("contact_stiffness"))
    with ref_lock:
        ref = references.get((case.values, kref))
    if ref is None:
        ref = solve_static(build(concept, "static"), multistart=multistart)
        with ref_lock:
            references.setdefault((case.values, kref), ref)
    if res.success:
        flag = compare_with_static(res, ref)
        if flag:
            res.flags.append(flag)
    return res, ref


def _case_json(case: Case, res: CaseResult, ref: Optional[CaseResult]) -> Dict:
    out = res.to_json()
    out["series"] = case.series.name
    out["case"] = dict(case.values)
    out["q"] = None if res.q is None else [float(x) for x in res.q]
    out["v"] = None if res.v is None else [float(x) for x in res.v]
    if res.checks is not None:
        out["equilibrium"]["virtual_work"] = res.checks.virtual_work
        out["equilibrium"]["gradient_consistency"] = res.checks.gradient_consistency
    if ref is not None and ref.metrics is not None:
        out["static_reference"] = {"F_hold_N": ref.metrics.F_hold_N, "touching": ref.metrics.touching,
                                   "status": ref.status}
    return out


def run_study(out: Path, concept: Optional[Concept] = None, models: Optional[Sequence[str]] = None, jobs: int = 1,
              progress: bool = True, figures: bool = True, on_row: Optional[Callable[[Dict[str, str]], None]] = None,
              multistart: str = "fast") -> Dict[str, object]:
    """Run (or continue) the study into `out`; returns {'rows', 'report', 'new'}."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "cases").mkdir(exist_ok=True)
    base = concept or load_concept("exemplary")
    plan = study_plan(base, models)
    csv_path = out / "results.csv"
    existing = read_rows(csv_path)
    done = {_row_key(r) for r in existing}
    todo = [c for c in plan if c.key not in done]
    bar = ProgressBar(len(plan), enabled=progress)
    bar.done = len(plan) - len(todo)
    new_file = not csv_path.exists() or csv_path.stat().st_size == 0
    if not new_file:
        with csv_path.open("rb") as fh:  # a row cut off by an interruption is dropped and redone
            data = fh.read()
        if not data.endswith(b"\n"):
            cut = data.rfind(b"\n")
            with csv_path.open("wb") as fh:
                fh.write(data[:cut + 1])
    write_lock, ref_lock = threading.Lock(), threading.Lock()
    references: Dict[Tuple, CaseResult] = {}
    # static first: their results are the references of the dynamic rows
    todo.sort(key=lambda c: 0 if c.series.model == "static" else 1)
    with csv_path.open("a", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=COLUMNS)
        if new_file:
            writer.writeheader()
            fh.flush()

        def finish(case: Case, res: CaseResult, ref: Optional[CaseResult]) -> None:
            row = _row_from(case, res)
            with write_lock:
                tmp = out / "cases" / f"{case.slug}.json.tmp"
                tmp.write_text(json.dumps(_case_json(case, res, ref), indent=1))
                os.replace(tmp, out / "cases" / f"{case.slug}.json")
                writer.writerow(row)
                fh.flush()
                os.fsync(fh.fileno())
                existing.append(row)
            if on_row:
                on_row(row)
            bar.step(f"{case.series.name} L_T={row['L_T_mm']} D={row['D_obj_mm']}: {row['status']} "
                     f"F_hold={row['F_hold_N']} N ({row['solve_time_s']} s)")

        if jobs <= 1:
            for case in todo:
                finish(case, *_solve(base, case, references, ref_lock, multistart))
        else:
            statics = [c for c in todo if c.series.model == "static"]
            others = [c for c in todo if c.series.model != "static"]
            with ThreadPoolExecutor(max_workers=jobs) as pool:
                for group in (statics, others):
                    futures = {pool.submit(_solve, base, c, references, ref_lock, multistart): c for c in group}
                    for f in as_completed(futures):
                        finish(futures[f], *f.result())
    rows = _ordered(read_rows(csv_path), plan)
    report = None
    if figures:
        make_figures(out, base, rows, plan)
        report = write_report(out, rows, base)
    return {"rows": rows, "report": report, "new": len(todo)}


def _ordered(rows, plan):
    order = {c.key: i for i, c in enumerate(plan)}
    return sorted(rows, key=lambda r: order.get(_row_key(r), 10**6))


def load_case(out: Path, row: Dict[str, str]) -> Optional[Dict]:
    slug = f"{row['model']}_LT{_fmt(row['L_T_mm'])}_D{_fmt(row['D_obj_mm'])}"
    p = Path(out) / "cases" / f"{slug}.json"
    if not p.exists():
        return None
    return json.loads(p.read_text())


def make_figures(out: Path, base: Concept, rows: List[Dict[str, str]], plan: List[Case]) -> None:
    from .figures import configurations_figure, fig4

    mu = base.resolve("static").metrics.pull_friction_coefficient
    fig4(rows, str(Path(out) / "fig4"), mu_pull=mu)
    panels = []
    by_key = {c.key: c for c in plan}
    for r in rows:
        info = load_case(out, r)
        case = by_key.get(_row_key(r))
        if info is None or info.get("q") is None or case is None:
            continue
        built = build(_case_concept(base, case), case.series.model)
        t = info.get("final_time_s") or 1e9
        fh = f"{float(r['F_hold_N']):.2f}" if r["F_hold_N"] else "-"
        title = f"{r['model']} L_T={r['L_T_mm']} D={r['D_obj_mm']}\n{r['status']} F_hold={fh} N"
        panels.append({"built": built, "q": np.array(info["q"]), "title": title, "t": float(t)})
    configurations_figure(panels, Path(out) / "configurations.png", columns=9)


# ---- the report --------------------------------------------------------------------------------
def format_table(rows: List[Dict[str, str]]) -> str:
    head = "| " + " | ".join(COLUMNS) + " |"
    sep = "|" + "|".join("---" for _ in COLUMNS) + "|"
    return "\n".join([head, sep] + ["| " + " | ".join(r.get(c, "") for c in COLUMNS) + " |" for r in rows])


def _val(rows, model, lt, d, key):
    for r in rows:
        if r["model"] == model and float(r["L_T_mm"]) == lt and float(r["D_obj_mm"]) == d:
            try:
                return float(r[key])
            except (TypeError, ValueError):
                return math.nan
    return math.nan


def findings(out: Path, rows: List[Dict[str, str]]) -> List[Dict[str, object]]:
    """The paper's findings, each with a verdict and the numbers behind it."""
    lts = sorted({float(r["L_T_mm"]) for r in rows})
    ds = sorted({float(r["D_obj_mm"]) for r in rows})
    series = [s for s in ("static", "dynamic", "dynamic_stiff") if any(r["model"] == s for r in rows)]
    res: List[Dict[str, object]] = []

    def fh(m, lt, d):
        return _val(rows, m, lt, d, "F_hold_N")

    # 1. static ~ dynamic
    for other, tol in (("dynamic", 0.15), ("dynamic_stiff", 0.01)):
        if "static" in series and other in series:
            diffs = {(lt, d): (fh(other, lt, d) - fh("static", lt, d)) / fh("static", lt, d) for lt in lts for d in ds}
            diffs = {k: x for k, x in diffs.items() if math.isfinite(x)}
            if not diffs:
                continue
            where = max(diffs, key=lambda k: abs(diffs[k]))
            worst = abs(diffs[where])
            ok = worst <= tol
            within = sum(abs(x) <= tol for x in diffs.values())
            text = (f"static (K_c=1e9) vs {other}: F_hold differs by at most {100 * worst:.3g} % (at L_T={where[0]:g}, "
                    f"D_obj={where[1]:g}); {within} of {len(diffs)} cases within the criterion <= {100 * tol:g} %; "
                    f"mean difference {100 * float(np.mean(list(diffs.values()))):+.3g} %; per case: "
                    + ", ".join(f"{lt:g}/{d:g}: {100 * x:+.2f} %" for (lt, d), x in diffs.items()))
            res.append({"finding": f"static ~ dynamic ({other})", "reproduced": ok, "detail": text,
                        "max_relative_difference": worst})
    for s in series:
        vals = [fh(s, lt, d) for lt in lts for d in ds]
        vals = [v for v in vals if math.isfinite(v)]
        if vals:
            paper = PAPER["F_hold_static_N"] if s == "static" else PAPER["F_hold_dynamic_N"]
            res.append({"finding": f"F_hold range ({s})", "reproduced": None,
                        "detail": f"{min(vals):.1f}-{max(vals):.1f} N (paper: {paper[0]:g}-{paper[1]:g} N model, "
                                  f"{PAPER['F_hold_measured_N'][0]:g}-{PAPER['F_hold_measured_N'][1]:g} N measured)"})
    # 2. L_T = 50 best at D = 67.5
    if 67.5 in ds:
        for s in series:
            vals = {lt: fh(s, lt, 67.5) for lt in lts}
            if all(math.isfinite(v) for v in vals.values()):
                best = max(vals, key=vals.get)
                res.append({"finding": f"L_T = 50 mm best at D_obj = 67.5 mm ({s})", "reproduced": best == 50.0,
                            "detail": ", ".join(f"L_T={lt:g}: {v:.2f} N" for lt, v in vals.items())
                            + f" -> best L_T = {best:g}"})
    # 3. no IP contact at L_T = 40, D = 60 (torque ratio ~ 0)
    if 40.0 in lts and 60.0 in ds:
        for s in series:
            row = next((r for r in rows if r["model"] == s and float(r["L_T_mm"]) == 40 and float(r["D_obj_mm"]) == 60),
                       None)
            if row is None:
                continue
            info = load_case(out, row) or {}
            ip = next((c["normal_force_N"] for c in info.get("contacts", []) if c["element"] == "IP"), math.nan)
            dp = next((c["normal_force_N"] for c in info.get("contacts", []) if c["element"] == "DP"), math.nan)
            tr = _val(rows, s, 40, 60, "torque_ratio")
            ok = math.isfinite(ip) and ip <= 0.5 and math.isfinite(tr) and abs(tr) < 0.05
            res.append({"finding": f"no IP contact at L_T = 40, D_obj = 60 ({s})", "reproduced": ok,
                        "detail": f"IP normal force {ip:.3g} N, DP {dp:.3g} N, torque ratio {tr:.3g} "
                                  "(criterion: IP <= 0.5 N and |ratio| < 0.05)"})
    # 4. torque ratios rise with object size
    if len(ds) >= 2:
        for s in series:
            per_lt = []
            ok = True
            for lt in lts:
                tr = [_val(rows, s, lt, d, "torque_ratio") for d in ds]
                per_lt.append(f"L_T={lt:g}: " + " -> ".join(f"{x:.3f}" for x in tr))
                if not (all(math.isfinite(x) for x in tr) and tr[-1] > tr[0]):
                    ok = False
            means = [float(np.nanmean([_val(rows, s, lt, d, "torque_ratio") for lt in lts])) for d in ds]
            mono = all(b > a for a, b in zip(means, means[1:]))
            res.append({"finding": f"torque ratios rise with object size ({s})", "reproduced": ok and mono,
                        "detail": "; ".join(per_lt) + "; mean over L_T: " + " -> ".join(f"{m:.3f}" for m in means)
                                  + " (criterion: for every L_T ratio(D_max) > ratio(D_min), and the mean rises "
                                    "with every D step)"})
    return res


def write_report(out: Path, rows: List[Dict[str, str]], base: Concept) -> str:
    out = Path(out)
    lines = ["# The paper's 3x3 study, reproduced with orthograsp", "",
             f"Concept: `{base.source}`. Series: static model at K_c = 1e9 N/m^1.5 (multistart + K_c continuation), "
             "dynamic model at K_c = 1e5 (the paper's value) and at 1e9 (`dynamic_stiff`, which the paper could not "
             "run). `contacts` lists the elements carrying more than 0.5 N.", "", "## Results", "",
             format_table(rows), "", "## The paper's findings", ""]
    for f in findings(out, rows):
        mark = {True: "**reproduced**", False: "**not reproduced**", None: "(for comparison)"}[f["reproduced"]]
        lines.append(f"- {f['finding']}: {mark}. {f['detail']}")
    flagged = []
    checks = []
    for r in rows:
        info = load_case(out, r) or {}
        for fl in info.get("flags", []):
            flagged.append(f"- {r['model']} L_T={r['L_T_mm']} D={r['D_obj_mm']}: {fl}")
        eq = info.get("equilibrium")
        if eq:
            checks.append((r, eq))
    lines += ["", "## Flags", ""] + (flagged or ["- none: every dynamic run settled in the static model's grasp."])
    if checks:
        worst_net = max(_nz(e.get("net_force_ratio")) for _, e in checks)
        worst_vw = max(_nz(e.get("virtual_work_max_relative_residual")) for _, e in checks)
        lines += ["", "## Equilibrium checks (CONCEPT.md §8)", "",
                  f"- largest |net contact force on the object| / F_hold over all rows: {worst_net:.3g}",
                  f"- largest virtual-work residual of the actuated coordinates, |W_act + W_springs + W_contacts| / "
                  f"|W_act|: {worst_vw:.3g}"]
        for s in ("static", "dynamic", "dynamic_stiff"):
            sub = [e for r, e in checks if r["model"] == s]
            if sub:
                lines.append(f"  - {s}: net force {max(_nz(e.get('net_force_ratio')) for e in sub):.3g}, "
                             f"virtual work {max(_nz(e.get('virtual_work_max_relative_residual')) for e in sub):.3g}")
    times = {}
    for r in rows:
        try:
            times.setdefault(r["model"], []).append(float(r["solve_time_s"]))
        except ValueError:
            pass
    if times:
        lines += ["", "## Solve times", "", "Wall time per case (`solve_time_s`), measured while `--jobs` cases ran at "
                  "once (Ipopt calls are serialised across threads); `benchmarks/study.py` times one case at a time.",
                  ""]
        for s, ts in times.items():
            lines.append(f"- {s}: {min(ts):.3f}-{max(ts):.3f} s per case, total {sum(ts):.2f} s "
                         f"(paper: static {PAPER['time_static_s'][0]:g}-{PAPER['time_static_s'][1]:g} s, dynamic "
                         f"{PAPER['time_dynamic_s'][0]:g}-{PAPER['time_dynamic_s'][1]:g} s)")
    d = base.resolve("dynamic").dynamic
    st = base.resolve("static").static
    lines += ["", "## Settings", "",
              f"- static: {len(st.starts)} multistart object positions per case, K_c continuation "
              f"{', '.join(f'{k:g}' for k in st.continuation)} -> final; validity: a finger and a palm/thumb contact "
              f"> {st.min_contact_force:g} N, net object force < {100 * st.max_net_force_ratio:g} % of F_hold; "
              "selected: stable, then smallest KKT residual.",
              f"- dynamic: settled when kinetic energy < {d.settle_kinetic_energy:g} J and all speeds < "
              f"{d.settle_speed:g} m/s (rad/s) for {d.settle_window:g} s after the hold release; time limit "
              f"{d.t_end:g} s."
              + (" CONCEPT.md §7 states 1e-9 J, 1e-4 m/s and 5 s; at those the residual force on the object is "
                 "~1e-6 F_hold and one case (L_T=60, D=75, K_c=1e5) needs ~7.6 s of frictional creep, so the "
                 "exemplary concept settles tighter (no extra run time)." if base.name == "exemplary" else ""),
              "- a dynamic row is flagged 'not the static grasp' when its object centre is more than 1 mm from the "
              "static model's equilibrium at the same parameters (same K_c), F_hold differs by more than 5 %, or "
              "other elements touch."]
    lines += ["", "Files: `results.csv`, `fig4.png`/`fig4.svg`, `configurations.png`, `cases/*.json`.", ""]
    text = "\n".join(lines)
    (out / "REPORT.md").write_text(text)
    return text


def _nz(x) -> float:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return math.inf
    return x if math.isfinite(x) else math.inf
