"""`orthograsp escape`: the escape polar of one case written out.

The case is solved (static model), the escape force found in each direction
(engine/escape.py), and three files are written into the output directory only once
everything is computed and drawn, each replaced atomically: ``escape.csv`` (one row per
direction: ``direction_deg``, ``F_escape_N``, ``end``), ``escape.json`` (``F_escape_min_N``,
``F_escape_min_direction_deg``, every direction with its reason, the design) and
``escape.png`` (the polar round the grasp, views/escape_figure.py).
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Sequence, Union

from ..concepts import Concept
from ..engine import evaluate
from ..engine.escape import ESCAPE_COLUMNS, EscapePolar, escape_polar
from ..io.csv_cells import write_csv
from ..io.json_values import json_text
from .run_design import design_record

__all__ = ["run_escape", "ESCAPE_FILES"]

ESCAPE_FILES = ("escape.csv", "escape.json", "escape.png")


def run_escape(concept: Concept, directions_deg: Sequence[float], out: Union[str, os.PathLike], *,
               static_options: Optional[Mapping[str, Any]] = None) -> EscapePolar:
    """Solve `concept` (static), its escape polar over `directions_deg`, and write
    :data:`ESCAPE_FILES` into `out` (created). Raises ValueError when the case does not
    hold the object; nothing is written then."""
    from ..views.escape_figure import save_escape_polar

    case = evaluate(concept, "static", static_options=static_options)
    polar = escape_polar(case, directions_deg, static_overrides=static_options)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    png_tmp = out / "escape.png.tmp.png"
    save_escape_polar(case, polar, png_tmp, title=f"{concept.name}: escape force, F_hold {polar.F_hold_N:.3g} N")
    record: Dict[str, Any] = {**design_record(concept, static_options), "parameters": case.parameters,
                              "method": "continuation in the load from the static grasp: tangent predictor, Newton "
                                        "corrector, bisection to 1e-3 relative (docs/holding.md)",
                              **polar.to_json()}
    json_tmp = out / "escape.json.tmp"
    json_tmp.write_text(json_text(record) + "\n")
    write_csv(out / "escape.csv", list(ESCAPE_COLUMNS), [d.row() for d in polar.directions])
    os.replace(json_tmp, out / "escape.json")
    os.replace(png_tmp, out / "escape.png")
    return polar
