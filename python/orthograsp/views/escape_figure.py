"""The escape polar: the escape force per pull direction drawn round the object, the grasp
in the middle (the configuration drawing of views/sheets.py). A point of the curve lies in
its pull direction from the object's centre, farther out the larger the escape force (log scale);
rings mark force levels. Directions still held at the force cap, and those whose end is
withheld (drawn at the last load seen to hold), are hollow markers."""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

import matplotlib.pyplot as plt

from ..engine.escape import EscapeEnd
from .sheets import draw_state

__all__ = ["save_escape_polar", "draw_escape_polar"]

POLAR_COLOUR = "#9467bd"


def _levels(lo: float, hi: float) -> Sequence[float]:
    """1-2-5 force levels (N) in (lo, hi] for the rings."""
    out = []
    for e in range(math.floor(math.log10(lo)), math.ceil(math.log10(hi)) + 1):
        out += [m * 10.0 ** e for m in (1, 2, 5) if lo < m * 10.0 ** e <= hi]
    return out if len(out) <= 6 else out[::2]


def draw_escape_polar(ax, case, polar) -> None:
    built, q = case.built, case.q
    draw_state(ax, built, q, label_forces=False, fontsize=7)
    c = built.model.coordinate_index(built.rc.roles.object)  # the pull acts at the centre of mass
    centre = np.asarray(q[c:c + 2], dtype=float) * 1e3
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    inner = 0.5 * max(x1 - x0, y1 - y0) * 0.55  # the curve starts outside most of the hand
    # A withheld direction is drawn at the last load seen to hold, as an open marker.
    forces = np.array([d.F_escape_N if d.F_escape_N is not None else d.F_held_N for d in polar.directions])
    capped = np.array([d.end == EscapeEnd.FORCE_CAP or d.F_escape_N is None for d in polar.directions])
    # A logarithmic scale from half the weakest force to the largest: escape forces span
    # decades round a grasp (weak sideways, strong into the palm).
    positive = forces[forces > 0]
    lo = 0.5 * float(np.min(positive)) if positive.size else 1.0
    hi = max(float(np.max(forces, initial=2 * lo)), 2 * lo)
    span = inner  # mm from lo to hi

    def at(f):
        return inner + span * (np.log10(np.maximum(f, lo)) - math.log10(lo)) / (math.log10(hi) - math.log10(lo))

    theta = np.radians([d.direction_deg for d in polar.directions])
    radius = at(forces)
    pts = centre + np.c_[radius * np.cos(theta), radius * np.sin(theta)]
    closed = np.vstack([pts, pts[:1]])
    ax.plot(closed[:, 0], closed[:, 1], "-", color=POLAR_COLOUR, lw=1.6, zorder=8)
    ax.plot(pts[~capped, 0], pts[~capped, 1], "o", color=POLAR_COLOUR, ms=3.5, zorder=9)
    ax.plot(pts[capped, 0], pts[capped, 1], "o", mfc="white", mec=POLAR_COLOUR, ms=4.5, zorder=9)
    ring = np.linspace(0, 2 * np.pi, 181)
    for level in _levels(lo, hi):
        r = float(at(level))
        ax.plot(centre[0] + r * np.cos(ring), centre[1] + r * np.sin(ring), ":", color="0.55", lw=0.7, zorder=1)
        ax.text(centre[0] + r * math.cos(math.radians(80)), centre[1] + r * math.sin(math.radians(80)),
                f"{level:g} N", fontsize=6.5, color="0.35", zorder=9)
    weak = polar.weakest
    if weak is not None:
        a = math.radians(weak.direction_deg)
        r = float(at(weak.F_escape_N))
        ax.annotate(f"weakest: {weak.F_escape_N:.3g} N at {weak.direction_deg:g}°", xy=centre + r * np.array(
            [math.cos(a), math.sin(a)]), xytext=centre + (inner + 1.25 * span) * np.array([math.cos(a), math.sin(a)]),
            fontsize=7.5, color=POLAR_COLOUR, ha="center", arrowprops={"arrowstyle": "-|>", "color": POLAR_COLOUR})
    lim = inner + 1.35 * span
    ax.set_xlim(min(x0, centre[0] - lim), max(x1, centre[0] + lim))
    ax.set_ylim(min(y0, centre[1] - lim), max(y1, centre[1] + lim))


def save_escape_polar(case, polar, path, title: str = "", dpi: int = 110) -> None:
    fig, ax = plt.subplots(figsize=(6.6, 6.6))
    draw_escape_polar(ax, case, polar)
    ax.set_xlabel("x [mm]", fontsize=8)
    ax.set_ylabel("y [mm]", fontsize=8)
    if title:
        ax.set_title(title, fontsize=9)
    withheld = any(d.F_escape_N is None for d in polar.directions)
    fig.text(0.5, 0.01, "escape force of a pull on the object's centre (frictionless, quasi-static), drawn in its "
                        "pull direction,\nfarther out the larger (log scale, rings in N); hollow: still held at the "
                        "force cap" + (", or no end confirmed (at the last load seen to hold)" if withheld else ""),
             ha="center", fontsize=6.5)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(path, dpi=dpi)
    plt.close(fig)

