"""Configuration pictures readable at 100 %: one state drawn alone, and one 3 x 3 sheet
per model series of a study (rows and columns = the study's two grid parameters).

Drawing is generic: bodies are coloured by their declared colour or role (hand, orthosis,
object, ground; views/colours.py), else hand = bodies that carry a contact segment,
orthosis = the rest. The backend is the caller's (the CLI picks Agg).
Arrows: contact forces on the object (red) and the forces on the skin at the declared
interfaces (green), both at the same scale in mm per N.
"""
from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence

import numpy as np

import matplotlib.pyplot as plt
from matplotlib.patches import Circle, Polygon

from ..engine import STATIC_TIME
from .colours import ROLE_COLOURS
from .scene import ObjectEllipse, ObjectPolygon, PadCircle, SegmentShape, body_role, configuration_extent, outline_world, state_scene

__all__ = ["configuration_extent", "draw_state", "hand_outlines", "save_state", "series_sheets", "SHEET_SHAPE"]

SHEET_SHAPE = (3, 3)
PANEL_IN = (4.2, 3.6)  # inches per panel at 100 dpi: 420 x 360 px, 8-pt labels stay readable
CONTACT_ARROW, INTERFACE_ARROW = "#d62728", "#2ca02c"


def hand_outlines(built, q) -> Dict[str, np.ndarray]:
    """World outlines (mm) of the hand's bodies (not ground, object or orthosis) at q."""
    rc, model = built.rc, built.model
    return {n: outline_world(rc, model, np.asarray(q, dtype=float), n) for n, b in rc.bodies.items()
            if b.outline and body_role(rc, n) == "hand" and n != "ground"}


def draw_state(ax, built, q, t: float = STATIC_TIME, v=None, onset=None, force_scale_mm_per_N: float = 0.5,
               limits: Optional[Sequence[float]] = None, label_forces: bool = True,
               interfaces: Optional[Mapping[str, Mapping]] = None, fontsize: float = 7.0,
               draw_object: bool = True, alpha: float = 0.85) -> None:
    """Bodies, joints, contact segments, the object, contact-force arrows (force on the
    object) and interface arrows (force on the skin; `interfaces` as in the result JSON:
    name -> {force_N, point_mm, normal_N, shear_N})."""
    scene = state_scene(built, q, t=t, v=v, onset=onset, interfaces=interfaces)
    for body in scene.bodies:
        pts = body.points
        if len(pts) >= 3:
            ax.add_patch(Polygon(pts, closed=True, facecolor=body.colour, edgecolor="k", lw=0.6, alpha=alpha,
                                 zorder=2 if body.role != "orthosis" else 3))
        else:
            ax.plot(pts[:, 0], pts[:, 1], "-", color=body.colour, lw=3.0, solid_capstyle="round", zorder=3)
    for j in scene.joints:
        ax.plot(j.point[0], j.point[1], "o", ms=3.0, mfc="white", mec="k", mew=0.8, zorder=4)
    for sh in scene.shapes:
        if isinstance(sh, SegmentShape):
            ax.plot([sh.a[0], sh.b[0]], [sh.a[1], sh.b[1]], "-", color="#8c564b", lw=1.2, zorder=3)
        elif isinstance(sh, PadCircle):
            ax.add_patch(Circle(sh.centre, sh.radius, facecolor="none", edgecolor="#8c564b", lw=1.2, zorder=3))
        elif draw_object and isinstance(sh, (ObjectEllipse, ObjectPolygon)):
            ax.add_patch(Polygon(sh.outline(), closed=True, facecolor=ROLE_COLOURS["object"], edgecolor="#08519c",
                                 alpha=0.5, zorder=1))
        elif draw_object:
            ax.add_patch(Circle(sh.centre, sh.radius, facecolor=ROLE_COLOURS["object"], edgecolor="#08519c",
                                alpha=0.5, zorder=1))
    for arrow in scene.contact_arrows:
        _arrow(ax, arrow.point, arrow.force * force_scale_mm_per_N, CONTACT_ARROW,
               f"{arrow.normal_N:.1f}" if label_forces and arrow.normal_N >= 0.5 else "", fontsize)
    for arrow in scene.interface_arrows:
        _arrow(ax, arrow.point, arrow.force * force_scale_mm_per_N, INTERFACE_ARROW,
               f"{arrow.name}: n {arrow.normal_N:.0f}, s {arrow.shear_N:.0f}" if label_forces else "", fontsize)
    ax.set_aspect("equal")
    lim = limits if limits is not None else configuration_extent(built, q, interfaces=interfaces,
                                                                   force_scale_mm_per_N=force_scale_mm_per_N)
    ax.set_xlim(lim[0], lim[1])
    ax.set_ylim(lim[2], lim[3])
    ax.tick_params(labelsize=fontsize)
    ax.grid(alpha=0.15)


def _arrow(ax, p, d, colour, label, fontsize):
    ax.annotate("", xy=p + d, xytext=p, arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.3,
                                                    "mutation_scale": 8}, zorder=6)
    if label:
        ax.text(*(p + d), label, fontsize=fontsize, color=colour, zorder=7,
                bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.7})


def _legend_note(force_scale_mm_per_N: float) -> str:
    return (f"red: contact force on the object [N]; green: force on the skin at a fixation, "
            f"n = normal (into the skin), s = shear (distal) [N]; arrows {force_scale_mm_per_N:g} mm/N")


def save_state(built, q, path, title: str = "", t: float = STATIC_TIME, interfaces=None, force_scale_mm_per_N: float = 0.5,
               dpi: int = 120) -> None:
    """One configuration alone (e.g. `orthograsp show --result CASE.json`)."""
    fig, ax = plt.subplots(figsize=(7.5, 6.2))
    draw_state(ax, built, q, t=t, interfaces=interfaces, force_scale_mm_per_N=force_scale_mm_per_N, fontsize=8)
    ax.set_xlabel("x [mm]", fontsize=9)
    ax.set_ylabel("y [mm]", fontsize=9)
    if title:
        ax.set_title(title, fontsize=10)
    fig.text(0.5, 0.01, _legend_note(force_scale_mm_per_N), ha="center", fontsize=7)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    fig.savefig(path, dpi=dpi)
    plt.close(fig)


def series_sheets(panels: Sequence[dict], out_dir, stem: str = "configurations",
                  force_scale_mm_per_N: float = 0.5, dpi: int = 100) -> List[Path]:
    """One sheet per series: panels are dicts with built, q, t, series, row, col (grid
    labels), title and interfaces (optional). Rows and columns are the sorted distinct
    row/col values; a sheet holds up to SHEET_SHAPE panels. Returns the files written
    (`<stem>_<series>.png`)."""
    by_series: Dict[str, List[dict]] = {}
    for p in panels:
        by_series.setdefault(p["series"], []).append(p)
    written = []
    for series, ps in by_series.items():
        rows = sorted({p["row"] for p in ps}, key=_sort_key)
        cols = sorted({p["col"] for p in ps}, key=_sort_key)
        nr, nc = max(len(rows), 1), max(len(cols), 1)
        fig, axes = plt.subplots(nr, nc, figsize=(PANEL_IN[0] * nc, PANEL_IN[1] * nr + 0.6), squeeze=False)
        for ax in axes.flat:
            ax.axis("off")
        # one common extent per sheet: panels compare at a glance
        ext = np.array([configuration_extent(p["built"], p["q"], interfaces=p.get("interfaces"),
                                             force_scale_mm_per_N=force_scale_mm_per_N) for p in ps])
        lim = (ext[:, 0].min(), ext[:, 1].max(), ext[:, 2].min(), ext[:, 3].max())
        for p in ps:
            ax = axes[rows.index(p["row"]), cols.index(p["col"])]
            ax.axis("on")
            draw_state(ax, p["built"], p["q"], t=p.get("t", STATIC_TIME), interfaces=p.get("interfaces"),
                       force_scale_mm_per_N=force_scale_mm_per_N, limits=lim, fontsize=7)
            ax.set_title(p.get("title", ""), fontsize=8)
        fig.suptitle(f"{series}: equilibria. " + _legend_note(force_scale_mm_per_N), fontsize=9)
        fig.tight_layout(rect=(0, 0, 1, 0.97))
        path = Path(out_dir) / f"{stem}_{series}.png"
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        written.append(path)
    return written


def _sort_key(x):
    try:
        return (0, float(str(x).split("=")[-1]))
    except ValueError:
        return (1, str(x))
