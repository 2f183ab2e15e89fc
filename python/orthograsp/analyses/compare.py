"""Concepts compared: the same cases through each concept, side by side and ranked.

>>> from orthograsp.compare import compare
>>> df = compare(["exemplary", "lever", "tendon_glove"], grids={None: {"D_obj_mm": (60, 67.5, 2)}},
...              out="results/compare")

Each concept is swept (``orthograsp.sweep``) once per model kind into
``DIR/runs/<concept>/<model>/`` (locked, resumable). A grid given for all concepts
(key ``None``; ``--grid NAME=START:STOP:COUNT`` on the command line) needs a parameter
every concept declares; a grid for one concept (``--grid CONCEPT:NAME=...``) sweeps only
it. A concept without a grid is solved once at its own parameter values.

Writes, in DIR:
  compare.csv   one row per concept, model and case (the sweep's columns, plus concept,
                case and contact count);
  compare.png   F_hold, F_pull, torque ratio and touching contacts per concept and case;
  COMPARE.md    the concepts ranked, with the rule stated, and static vs dynamic per concept.
"""
from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

from ..concepts import Concept, ConceptError, load_concept
from ..concepts.grid import parse_axis
from ..io.csv_cells import write_csv
from ..engine.number_text import number_text
from ..io.output_paths import inside
from .run_columns import STATE_COLUMNS
from .sweep import sweep

__all__ = ["compare", "parse_compare_grid", "rank", "rank_rule", "write_compare_md", "RANK_BY"]

Grid = Mapping[str, Tuple[float, float, int]]


def parse_compare_grid(items: Sequence[str]) -> Dict[Optional[str], Dict[str, Tuple[float, float, int]]]:
    """['[CONCEPT:]NAME=START:STOP:COUNT', ...] -> {concept or None: grid}."""
    out: Dict[Optional[str], Dict[str, Tuple[float, float, int]]] = {}
    for item in items:
        head, _, _ = item.partition("=")
        concept, sep, _ = head.partition(":")
        key, text = (concept.strip(), item[len(concept) + 1:]) if sep else (None, item)
        axis = parse_axis(text, "--grid", lists=False)  # the grid syntax of concepts/grid.py
        if axis.name in out.setdefault(key, {}):
            raise ValueError(f"--grid {item!r}: {axis.name} given twice" + (f" for {key}" if key else ""))
        out[key][axis.name] = axis.span
    return out


def _case_label(row: Mapping, names: Sequence[str], fmt: str = "g") -> str:
    if fmt == "r":  # every digit: the shortest text that reads back as the same number
        return ", ".join(f"{n}={float(row[n])!r}" for n in names)
    return ", ".join(f"{n}={float(row[n]):{fmt}}" for n in names) if names else "defaults"


def _case_labels(df, names: Sequence[str]) -> List[str]:
    """One label per case: 6 digits, or every digit where 6 would make two cases look alike."""
    labels = [_case_label(r, names) for _, r in df.iterrows()]
    if len(set(labels)) < len(labels):
        labels = [_case_label(r, names, "r") for _, r in df.iterrows()]
    return labels


def compare(concepts: Sequence[Union[str, Path, Concept]], *,
            grids: Optional[Mapping[Optional[str], Grid]] = None, models: Sequence[str] = ("static", "dynamic"),
            out: Union[str, Path], jobs: int = 1, scheduler: Optional[str] = None, progress: bool = True,
            figures: bool = True, measured=None, uncertainty: Optional[Mapping] = None,
            rank_by: str = "F_pull_N") -> "pd.DataFrame":  # noqa: F821
    """Sweep every concept for every model kind; write compare.csv/.png and COMPARE.md.
    `measured`: a measured table (analyses/measured.py) drawn and reported beside the cases;
    `uncertainty`: run_uncertainty's dists, samples, seed and requirements
    (analyses/uncertainty.py): the static cases under uncertainty, and a ranking under it.
    `rank_by`: the metric that ranks concepts holding equally often (:data:`RANK_BY`);
    F_escape_min_N adds the escape metrics to the static sweeps."""
    import pandas as pd

    if rank_by not in RANK_BY:
        raise ValueError(f"--rank-by: unknown metric '{rank_by}' ({', '.join(RANK_BY)})")
    if rank_by == "F_escape_min_N" and "static" not in models:
        raise ValueError("--rank-by F_escape_min_N needs the static model (--models static[,dynamic])")

    loaded = [c if isinstance(c, Concept) else load_concept(c) for c in concepts]
    if len(loaded) < 2:
        raise ValueError("compare: give at least two concepts")
    names = [c.name for c in loaded]
    if len(set(names)) != len(names):
        raise ValueError(f"compare: concept names repeat ({', '.join(names)}); each needs its own name")
    for i, m in enumerate(models):
        if m not in ("static", "dynamic"):
            raise ValueError(f"compare: unknown model '{m}' (static, dynamic)")
        if m in models[:i]:
            raise ValueError(f"compare: model '{m}' given twice (--models {','.join(models)})")
    if not models:
        raise ValueError("compare: give at least one model kind (static, dynamic)")
    grids = dict(grids or {})
    for key in grids:
        if key is not None and key not in names:
            raise ValueError(f"--grid {key}:...: '{key}' is not one of the compared concepts ({', '.join(names)})")
    plans = {}
    for c in loaded:  # every parameter checked before anything is solved
        g = {**grids.get(None, {}), **grids.get(c.name, {})}
        for pname in g:
            if pname not in c.parameters:
                raise ConceptError(c.source, f"parameters.{pname}",
                                   f"unknown parameter '{pname}' (known: {', '.join(sorted(c.parameters))}); "
                                   f"grid it for one concept with --grid {names[0]}:{pname}=...")
        plans[c.name] = g
    if uncertainty is not None:
        from .uncertainty import check_inputs

        check_inputs(loaded, uncertainty["dists"], uncertainty.get("requirements", ()),
                     sorted({p for g in plans.values() for p in g}))
    out = Path(out)
    run_dirs = {c.name: inside(out, "runs", c.name) for c in loaded}  # a name is one path component
    if len(set(run_dirs.values())) != len(run_dirs):
        raise ValueError(f"compare: concept names {', '.join(names)} give the same run directory name under "
                         f"{out / 'runs'}; give each concept a distinct name of letters, digits and _.+-")
    frames = []
    for c in loaded:
        for m in models:
            # cold: each concept's case solved on its own, so the comparison's numbers are the cases' own
            optional = RANK_BY[rank_by] if m == "static" else ()
            df = sweep(c, m, grid=plans[c.name], out=run_dirs[c.name] / m, jobs=jobs, scheduler=scheduler,
                       progress=progress, cold=True, metrics=optional)
            swept = list(plans[c.name])
            df.insert(0, "case", _case_labels(df, swept))
            df.insert(0, "concept", c.name)
            frames.append(df)
    table = pd.concat(frames, ignore_index=True, sort=False)  # a metric one concept lacks: empty
    for col in ("F_hold_N", "F_pull_N", "torque_ratio") + (("F_escape_min_N",) if rank_by == "F_escape_min_N" else ()):
        if col not in table:
            table[col] = math.nan
    table["touching"] = table["touching"].fillna("")
    table["n_contacts"] = [len(s.split("+")) if s else 0 for s in table["touching"]]
    swept = {p for g in plans.values() for p in g}
    params = [c for c in table.columns if c in swept]
    rest = [c for c in table.columns if c not in {"concept", "case", *STATE_COLUMNS, *params}]
    table = table[["concept", "case", *STATE_COLUMNS, *rest, *params]]
    _atomic_csv(table, out / "compare.csv")
    if figures:
        from ..views.compare_figure import compare_figure

        compare_figure(table, out / "compare.png", {"torque_ratio": _ratio_label(loaded)})
    extra = []
    if measured is not None:
        from .measured_beside import beside_run, cases_from_rows

        cases = [v for c in loaded for v in cases_from_rows(c, table[table["concept"] == c.name].to_dict("records"))]
        table.attrs["measured"] = beside_run(out, measured, cases, "measured vs modelled, per concept and model")
        extra = table.attrs["measured"]["lines"]
    if uncertainty is not None:
        from .uncertainty import run_uncertainty

        cases = {c.name: [{p: float(r[p]) for p in plans[c.name]} for r in
                          table[(table["concept"] == c.name)].drop_duplicates("case").to_dict("records")]
                 for c in loaded}
        table.attrs["uncertainty"] = run_uncertainty(out, loaded, cases, jobs=jobs, scheduler=scheduler, **uncertainty)
        extra = list(extra) + table.attrs["uncertainty"]["lines"]
    table.attrs["rank_by"] = rank_by
    write_compare_md(table, out / "COMPARE.md", loaded, extra)
    return table


def _ratio_names(concepts: Sequence[Concept]) -> Dict[str, str]:
    """Each concept's torque ratio in its own joints' names ('' where it declares none)."""
    from ..engine.columns import torque_ratio_label

    out = {}
    for c in concepts:
        rc = c.resolve("static")
        out[c.name] = torque_ratio_label(rc)[len("torque ratio "):] if rc.roles.has_torque_ratio else ""
    return out


def _ratio_label(concepts: Sequence[Concept]) -> str:
    names = {n for n in _ratio_names(concepts).values() if n}
    return f"torque ratio {names.pop()}" if len(names) == 1 else "torque ratio (each concept's joints: COMPARE.md)"


def _atomic_csv(df, path: Path) -> None:
    write_csv(path, list(df.columns), df.to_dict("records"))


# ---- ranking --------------------------------------------------------------------------------------
# What ranks concepts that hold equally often: metric -> the optional metric sets it needs.
RANK_BY = {"F_pull_N": (), "F_escape_min_N": ("escape",)}
RANK_RULE = ("ranked by the share of cases that hold the object (every model kind), then by the mean F_pull of "
             "the cases that hold (static model where it ran, else dynamic)")


def rank_rule(rank_by: str = "F_pull_N") -> str:
    if rank_by == "F_escape_min_N":
        return ("ranked by the share of cases that hold the object (every model kind), then by the mean of the "
                "static cases' smallest escape force over 36 in-plane pull directions (F_escape_min, frictionless, "
                "docs/holding.md)")
    return RANK_RULE


def _rank_by(table) -> str:
    return table.attrs.get("rank_by", "F_pull_N")


def rank(table) -> List[Dict[str, object]]:
    """One summary per concept, best first (the rule: :func:`rank_rule` of the table's rank_by)."""
    rank_by = _rank_by(table)
    out = []
    for name, sub in table.groupby("concept", sort=False):
        held = sub[sub["success"]]
        ref_model = "static" if (sub["model"] == "static").any() else "dynamic"
        ref = held[held["model"] == ref_model]
        agreement = _static_dynamic(sub)
        out.append({
            "concept": name, "cases": int(len(sub)), "held": int(len(held)),
            "share_held": float(len(held)) / len(sub) if len(sub) else 0.0,
            "reference_model": ref_model,
            "F_hold_mean_N": _mean(ref["F_hold_N"]), "F_hold_min_N": _min(ref["F_hold_N"]),
            "F_hold_max_N": _max(ref["F_hold_N"]), "F_pull_mean_N": _mean(ref["F_pull_N"]),
            "torque_ratio_mean": _mean(ref["torque_ratio"]), "contacts_mean": _mean(ref["n_contacts"]),
            "static_dynamic_max_rel_diff": agreement,
            "failed": [f"{r['model']} {r['case']}: {r['status']}" for _, r in sub[~sub["success"]].iterrows()],
        })
        if rank_by == "F_escape_min_N":
            out[-1]["F_escape_min_mean_N"] = _mean(held[held["model"] == "static"]["F_escape_min_N"])
    key = "F_escape_min_mean_N" if rank_by == "F_escape_min_N" else "F_pull_mean_N"
    out.sort(key=lambda s: (-s["share_held"], -(s[key] if math.isfinite(s[key]) else -1)))
    return out


def _static_dynamic(sub) -> float:
    """Largest |F_hold dynamic - static| / static over the cases both models hold (nan: none)."""
    st = sub[(sub["model"] == "static") & sub["success"]].set_index("case")["F_hold_N"]
    dy = sub[(sub["model"] == "dynamic") & sub["success"]].set_index("case")["F_hold_N"]
    both = st.index.intersection(dy.index)
    if len(both) == 0:
        return math.nan
    return float(max(abs(dy[k] - st[k]) / st[k] for k in both))


def _mean(s) -> float:
    s = s.dropna()
    return float(s.mean()) if len(s) else math.nan


def _min(s) -> float:
    s = s.dropna()
    return float(s.min()) if len(s) else math.nan


def _max(s) -> float:
    s = s.dropna()
    return float(s.max()) if len(s) else math.nan


def _f(x: float, fmt: str = "{:.2f}") -> str:
    return number_text(x, fmt)


def write_compare_md(table, path: Path, concepts: Sequence[Concept], extra: Sequence[str] = ()) -> str:
    ranking = rank(table)
    desc = {c.name: " ".join(str((c.data.get("concept") or {}).get("description", "")).split()) for c in concepts}
    models = ", ".join(sorted(set(table["model"])))
    lines = ["# Concepts compared", "",
             f"{len(ranking)} concepts, model kinds: {models}; {len(table)} solves in all. The concepts are "
             f"{rank_rule(_rank_by(table))}.", "", "## Ranking", "",
             "| rank | concept | held | F_hold [N] mean (min-max) | F_pull [N] mean | torque ratio mean | "
             "contacts mean | static vs dynamic F_hold |",
             "|---|---|---|---|---|---|---|---|"]
    for i, s in enumerate(ranking, 1):
        f_hold = (f"{_f(s['F_hold_mean_N'])} ({_f(s['F_hold_min_N'])}-{_f(s['F_hold_max_N'])})"
                  if s["held"] else "— (no case holds)")
        lines.append(f"| {i} | {s['concept']} | {s['held']}/{s['cases']} | {f_hold} | {_f(s['F_pull_mean_N'])} | "
                     f"{_f(s['torque_ratio_mean'], '{:.3f}')} | {_f(s['contacts_mean'], '{:.1f}')} | "
                     f"{_f(100 * s['static_dynamic_max_rel_diff'], '{:.2g} %')} |")
    if _rank_by(table) == "F_escape_min_N":
        lines += ["", "Escape force (static cases that hold, mean of each case's weakest pull direction): " + "; ".join(
            f"{s['concept']} {_f(s['F_escape_min_mean_N'])} N" for s in ranking) + "."]
    ratios = _ratio_names(concepts)
    lines += ["", "The torque ratio of each concept is the moment about its second finger joint over that about its "
              "first, of the contacts beyond each: " + "; ".join(
                  f"{n}: {r or 'not declared'}" for n, r in ratios.items()) + "."]
    lines += ["", f"Means are over the cases that hold, in the {'static' if 'static' in models else 'dynamic'} "
              "model where it ran. 'static vs dynamic' is the largest relative F_hold difference over the cases "
              "both models hold; each model runs at the concept's own parameter values for it (a concept may, "
              "for example, give its dynamic model a softer contact).", "", "## Concepts", ""]
    for s in ranking:
        lines.append(f"- **{s['concept']}**: {desc.get(s['concept']) or '(no description)'}")
        for f in s["failed"]:
            lines.append(f"  - no grasp: {f}")
    lines += ["", "## Every case", "",
              "| concept | model | case | status | F_hold [N] | F_pull [N] | torque ratio | contacts |",
              "|---|---|---|---|---|---|---|---|"]
    for _, r in table.iterrows():
        lines.append(f"| {r['concept']} | {r['model']} | {r['case']} | {r['status']} | {_f(r['F_hold_N'])} | "
                     f"{_f(r['F_pull_N'])} | {_f(r['torque_ratio'], '{:.3f}')} | {r['touching'] or '-'} |")
    lines += [""] + list(extra)
    lines += ["", "Files: `compare.csv`, `compare.png`, `runs/<concept>/<model>/results.csv` (each sweep).", ""]
    text = "\n".join(lines)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
    return text


