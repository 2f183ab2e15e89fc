"""`orthograsp pullout`: the simulated pull-out of one case written out.

The concept's own dynamic run settles the grasp, the pull ramps from there
(engine/pullout.py), and three files are written into the output directory only once
everything is computed and drawn, each replaced atomically: ``pullout.csv`` (one row per
sample: ``time_s`` since the pull began, ``force_N``, ``displacement_mm``, ``F_hold_N`` and
each object contact's normal force ``N_<contact>_N``), ``pullout.json`` (the peak, its
displacement, the threshold, rate, direction, the end, the design) and ``pullout.png`` (the
pull against the displacement, views/pullout_figure.py).
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Dict, Optional, Union

from ..concepts import Concept
from ..engine import evaluate
from ..engine.pullout import Pullout, pullout
from ..io.csv_cells import write_csv
from ..io.json_values import json_text
from .run_design import design_record

__all__ = ["run_pullout", "PULLOUT_FILES"]

PULLOUT_FILES = ("pullout.csv", "pullout.json", "pullout.png")


def run_pullout(concept: Concept, direction_deg: float, rate_N_s: float, out: Union[str, os.PathLike], *,
                threshold_m: Optional[float] = None) -> Pullout:
    """Settle `concept` (dynamic), pull its object out, and write :data:`PULLOUT_FILES` into
    `out` (created). Raises ValueError when the run does not hold the object or an argument
    is bad; nothing is written then."""
    from ..views.pullout_figure import save_pullout_curve

    case = evaluate(concept, "dynamic")
    result = pullout(case, direction_deg, rate_N_s, threshold_m)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    png_tmp = out / "pullout.png.tmp.png"
    save_pullout_curve(result, png_tmp, title=f"{concept.name}: pull at {direction_deg:g} deg, {rate_N_s:g} N/s, "
                                              f"F_hold {result.F_hold_N:.3g} N")
    record: Dict[str, Any] = {**design_record(concept), "parameters": case.parameters,
                              "method": "the concept's dynamic run settled, then a pull on the object's centre of "
                                        "mass ramped linearly in time, the dynamic solver continued in chunks until "
                                        "the end (docs/holding.md)",
                              **result.to_json()}
    json_tmp = out / "pullout.json.tmp"
    json_tmp.write_text(json_text(record) + "\n")
    write_csv(out / "pullout.csv", result.columns(), result.rows())
    os.replace(json_tmp, out / "pullout.json")
    os.replace(png_tmp, out / "pullout.png")
    return result
