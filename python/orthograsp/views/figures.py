"""Generic figures (matplotlib): configurations of any concept.

Sizes come from the concept's geometry, colours from each body's `colour` or `role`
(docs/concept_schema.md). The paper's Fig 4 layout lives in :mod:`orthograsp.paper`.
The backend is the caller's (matplotlib's default, or MPLBACKEND); the CLI picks Agg.
"""
from __future__ import annotations

from typing import Dict, Optional, Sequence

import numpy as np

import matplotlib.pyplot as plt
from matplotlib.patches import Circle, Ellipse, Polygon

from .. import _core
from ..concepts.planar import rotation
from .colours import ROLE_COLOURS, body_colour
from .scene import body_frame, rounded_polygon_outline  # one body-frame rule for every drawing

__all__ = ["draw_configuration", "save_configuration", "ROLE_COLOURS", "body_colour", "body_frame"]


def _extent(rc, model, q, obj: str) -> np.ndarray:
    """[xmin, xmax, ymin, ymax] in mm of every outline, point and object circle at q."""
    pts = []
    for name, body in rc.bodies.items():
        o, a = body_frame(rc, model, q, name)
        for p in list(body.outline) + list(body.points.values()):
            pts.append(o + rotation(a) @ np.asarray(p))
    for sh in rc.shapes.values():
        o, a = body_frame(rc, model, q, sh.body)
        c = o + rotation(a) @ np.asarray(sh.a)
        if sh.type == "polygon":
            pts += list(o + rounded_polygon_outline(np.asarray(sh.vertices) @ rotation(a).T, sh.radius))
        elif sh.type in ("circle", "ellipse"):
            pts += [c - sh.extent, c + sh.extent]
        else:
            pts += [c, o + rotation(a) @ np.asarray(sh.b)]
    pts = 1e3 * np.array(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.05 * float(max(hi - lo)) + 1.0
    return np.array([lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad])


def draw_configuration(ax, built, q, contacts: Optional[Sequence[Dict]] = None, force_scale_mm_per_N: float = 0.5,
                       title: str = "", limits: Optional[Sequence[float]] = None):
    """Bodies, joints, contact segments, the object and the contact forces (arrows: the
    force on the object, from `contacts` as in GraspMetrics.contacts) in mm."""
    rc, model = built.rc, built.model
    q = np.asarray(q, dtype=float)
    k = 1e3
    obj = rc.roles.object
    for name, body in rc.bodies.items():
        if not body.outline or name == obj:
            continue
        o, a = body_frame(rc, model, q, name)
        pts = np.array([o + rotation(a) @ np.asarray(p) for p in body.outline]) * k
        col = body_colour(body)
        if len(pts) >= 3:
            ax.add_patch(Polygon(pts, closed=True, facecolor=col, edgecolor="k", lw=0.6, alpha=0.85, zorder=2))
        else:
            ax.plot(pts[:, 0], pts[:, 1], "-", color=col, lw=2.5, zorder=3)
    for j in rc.joints.values():
        p = np.asarray(_core.point_position(model, q, j.a)) * k
        ax.plot(p[0], p[1], "o", ms=2.5, color="k", zorder=4)
    for sh in rc.shapes.values():
        o, a = body_frame(rc, model, q, sh.body)
        if sh.type == "segment":
            pa, pb = (o + rotation(a) @ np.asarray(sh.a)) * k, (o + rotation(a) @ np.asarray(sh.b)) * k
            ax.plot([pa[0], pb[0]], [pa[1], pb[1]], "-", color="#8c564b", lw=1.2, zorder=3)
        else:
            c = (o + rotation(a) @ np.asarray(sh.a)) * k
            col = body_colour(rc.bodies[sh.body]) if sh.body != obj or rc.bodies[obj].colour else ROLE_COLOURS["object"]
            if sh.type == "polygon":
                outline = rounded_polygon_outline((o + np.asarray(sh.vertices) @ rotation(a).T) * k, sh.radius * k)
                ax.add_patch(Polygon(outline, closed=True, facecolor=col, edgecolor="#08519c", alpha=0.5, zorder=1))
            elif sh.type == "ellipse":
                ax.add_patch(Ellipse(c, 2 * sh.semi_axes[0] * k, 2 * sh.semi_axes[1] * k,
                                     angle=float(np.degrees(a + sh.angle)), facecolor=col, edgecolor="#08519c",
                                     alpha=0.5, zorder=1))
            else:
                ax.add_patch(Circle(c, sh.radius * k, facecolor=col, edgecolor="#08519c", alpha=0.5, zorder=1))
    for c in contacts or []:
        if c.get("normal_force_N", 0.0) <= 0 or "force_on_object_N" not in c:
            continue
        p = np.asarray(c["point_mm"])
        d = np.asarray(c["force_on_object_N"]) * force_scale_mm_per_N
        ax.annotate("", xy=p + d, xytext=p, arrowprops={"arrowstyle": "->", "color": "#d62728", "lw": 1.2}, zorder=5)
        ax.text(*(p + d), f"{c['normal_force_N']:.1f}", fontsize=5, color="#d62728", zorder=6)
    ax.set_aspect("equal")
    lim = _extent(rc, model, q, obj) if limits is None else limits
    ax.set_xlim(lim[0], lim[1])
    ax.set_ylim(lim[2], lim[3])
    ax.tick_params(labelsize=5)
    if title:
        ax.set_title(title, fontsize=6)


def save_configuration(built, q, path, title: str = "", contacts: Optional[Sequence[Dict]] = None):
    fig, ax = plt.subplots(figsize=(6, 5))
    draw_configuration(ax, built, q, contacts=contacts, title=title, force_scale_mm_per_N=0.5)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


