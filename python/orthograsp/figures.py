"""Figures (matplotlib, Agg backend): configurations and the paper's Fig 4 layout."""
from __future__ import annotations

import math
from typing import Dict, List, Sequence

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from . import _core  # noqa: E402

__all__ = ["draw_configuration", "save_configuration", "configurations_figure", "fig4"]

SERIES_STYLE = {
    "static": {"color": "#1f77b4", "label": "static model (K_c = 1e9)", "marker": "o"},
    "dynamic": {"color": "#ff7f0e", "label": "dynamic model (K_c = 1e5)", "marker": "s"},
    "dynamic_stiff": {"color": "#2ca02c", "label": "dynamic model (K_c = 1e9)", "marker": "^"},
}
PAPER_MEASURED_RANGE_N = (22.0, 87.0)  # F_hold from the measurements (paper, Results)
IDEAL_TORQUE_RATIO = 59.0 / 114.0  # (L_IP + L_DP) / (L_PP + L_IP + L_DP)


def _rot(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s], [s, c]])


def _body_frame(rc, model, q, body):
    if body == "ground":
        return np.zeros(2), 0.0
    i = model.coordinate_index(body)
    a = float(q[i + 2])
    return np.asarray(q[i:i + 2]) - _rot(a) @ np.asarray(rc.bodies[body].com), a


def draw_configuration(ax, built, q, t: float = 1e9, force_scale_mm_per_N: float = 0.5, title: str = "",
                       show_forces: bool = True):
    """Hand, mechanism, object and contact forces (arrows: force on the object) in mm."""
    rc, model = built.rc, built.model
    q = np.asarray(q, dtype=float)
    k = 1e3
    colors = {"ground": "#bbbbbb", "barrel": "#555555", "rod": "#888888", "T": "#d62728", "B": "#d62728"}
    for name, body in rc.bodies.items():
        if not body.outline or name == rc.metrics.object:
            continue
        o, a = _body_frame(rc, model, q, name)
        pts = np.array([o + _rot(a) @ np.asarray(p) for p in body.outline]) * k
        col = colors.get(name, "#f2c9a0")
        if len(pts) >= 3:
            ax.add_patch(Polygon(pts, closed=True, facecolor=col, edgecolor="k", lw=0.6, alpha=0.85, zorder=2))
        else:
            ax.plot(pts[:, 0], pts[:, 1], "-", color=col, lw=2.5, zorder=3)
    # joints
    for j in rc.joints.values():
        p = np.asarray(_core.point_position(model, q, j.a)) * k
        ax.plot(p[0], p[1], "o", ms=2.5, color="k", zorder=4)
    # contact segments
    for sh in rc.shapes.values():
        if sh.type != "segment":
            continue
        o, a = _body_frame(rc, model, q, sh.body)
        pa, pb = (o + _rot(a) @ np.asarray(sh.a)) * k, (o + _rot(a) @ np.asarray(sh.b)) * k
        ax.plot([pa[0], pb[0]], [pa[1], pb[1]], "-", color="#8c564b", lw=1.2, zorder=3)
    # object
    obj = rc.metrics.object
    for sh in rc.shapes.values():
        if sh.type == "circle" and sh.body == obj:
            o, a = _body_frame(rc, model, q, obj)
            c = (o + _rot(a) @ np.asarray(sh.a)) * k
            ax.add_patch(Circle(c, sh.radius * k, facecolor="#9ecae1", edgecolor="#08519c", alpha=0.5, zorder=1))
    if show_forces:
        for r in _core.contact_reports(model, t, q):
            if r.normal_force <= 0:
                continue
            p = np.asarray(r.point) * k
            f = (r.normal_force * np.asarray(r.normal) + r.tangential_force * np.asarray(r.tangent))
            d = f * force_scale_mm_per_N
            ax.annotate("", xy=p + d, xytext=p, arrowprops={"arrowstyle": "->", "color": "#d62728", "lw": 1.2},
                        zorder=5)
            ax.text(*(p + d), f"{r.normal_force:.1f}", fontsize=5, color="#d62728", zorder=6)
    ax.set_aspect("equal")
    ax.set_xlim(-90, 110)
    ax.set_ylim(-125, 45)
    ax.tick_params(labelsize=5)
    if title:
        ax.set_title(title, fontsize=6)


def save_configuration(built, q, path, title: str = "", t: float = 1e9):
    fig, ax = plt.subplots(figsize=(6, 5))
    draw_configuration(ax, built, q, t=t, title=title, force_scale_mm_per_N=0.5)
    ax.set_xlabel("x [mm] (distal)")
    ax.set_ylabel("y [mm] (dorsal)")
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def configurations_figure(panels: Sequence[dict], path, columns: int = 9):
    """panels: dicts with built, q, title (and t). One panel per equilibrium."""
    n = max(len(panels), 1)
    cols = min(columns, n)
    rows = int(math.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(2.2 * cols, 2.0 * rows), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, p in zip(axes.flat, panels):
        ax.axis("on")
        draw_configuration(ax, p["built"], p["q"], t=p.get("t", 1e9), title=p.get("title", ""),
                           force_scale_mm_per_N=0.5)
    fig.suptitle("Equilibria: hand, mechanism, object; arrows = contact forces on the object (0.5 mm/N)",
                 fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fig4(rows: List[Dict], path_stem, mu_pull: float = 0.12, series: Sequence[str] = ("static", "dynamic",
                                                                                           "dynamic_stiff")):
    """The layout of the paper's Fig 4: per case (grouped by object diameter) horizontal
    bars of F_pull (bottom axis) = mu F_hold (top axis), the paper's measured F_hold range
    shaded, and the torque ratios M_PIP/M_MCP on the right. Writes .png and .svg."""
    cases = sorted({(float(r["D_obj_mm"]), float(r["L_T_mm"])) for r in rows})
    present = [s for s in series if any(r["model"] == s for r in rows)]
    by = {(r["model"], float(r["D_obj_mm"]), float(r["L_T_mm"])): r for r in rows}
    fig, (ax, axr) = plt.subplots(1, 2, figsize=(9, 6), gridspec_kw={"width_ratios": [3, 1.3]}, sharey=True)
    h = 0.8 / max(len(present), 1)
    ypos, labels = [], []
    y = 0.0
    last_d = None
    for d, lt in cases:
        if last_d is not None and d != last_d:
            y += 0.6
        last_d = d
        ypos.append(y)
        labels.append(f"D={d:g}, L_T={lt:g}")
        y += 1.0
    for k, s in enumerate(present):
        st = SERIES_STYLE.get(s, {"color": None, "label": s, "marker": "o"})
        fp, tr, ys = [], [], []
        for (d, lt), yy in zip(cases, ypos):
            r = by.get((s, d, lt))
            off = yy - 0.4 + h * (k + 0.5)
            fpull = _f(r, "F_pull_N") if r else math.nan
            fp.append(fpull)
            ys.append(off)
            tr.append(_f(r, "torque_ratio") if r else math.nan)
        ax.barh(ys, fp, height=h * 0.9, color=st["color"], label=st["label"])
        axr.plot(tr, ys, st["marker"], color=st["color"], label=st["label"], ms=5, ls="none")
    lo, hi = PAPER_MEASURED_RANGE_N
    ax.axvspan(mu_pull * lo, mu_pull * hi, color="0.85", zorder=0,
               label=f"measured range (paper): F_hold {lo:g}-{hi:g} N")
    ax.set_yticks(ypos)
    ax.set_yticklabels(labels, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("F_pull [N]  (= %.2f F_hold)" % mu_pull)
    top = ax.secondary_xaxis("top", functions=(lambda x: x / mu_pull, lambda x: x * mu_pull))
    top.set_xlabel("F_hold [N]  (sum of normal forces on the object)")
    handles, labs = ax.get_legend_handles_labels()
    fig.legend(handles, labs, fontsize=7, loc="lower center", ncol=2, frameon=False)
    ax.grid(axis="x", alpha=0.3)
    axr.axvline(IDEAL_TORQUE_RATIO, color="0.5", ls="--", lw=0.8)
    axr.text(IDEAL_TORQUE_RATIO, ypos[0] - 0.9 if ypos else 0, "ideal 0.52", fontsize=6, ha="center")
    axr.set_xlabel("torque ratio M_PIP / M_MCP")
    ratios = [_f(r, "torque_ratio") for r in rows]
    ratios = [x for x in ratios if math.isfinite(x)]
    axr.set_xlim(min([0.0] + ratios) - 0.02, max([0.7] + ratios) + 0.02)
    axr.grid(axis="x", alpha=0.3)
    axr.yaxis.set_label_position("right")
    fig.suptitle("Ability to hold (cf. the paper's Fig 4)", fontsize=10)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    for ext in ("png", "svg"):
        fig.savefig(f"{path_stem}.{ext}", dpi=150)
    plt.close(fig)


def _f(row, key) -> float:
    try:
        return float(row[key])
    except (TypeError, ValueError, KeyError):
        return math.nan
