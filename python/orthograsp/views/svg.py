"""A scene (views/scene.py) as SVG markup: what the live design page and the notebook show.

World millimetres are the SVG's user units with y flipped (SVG's y points down). Every
element carries `data-kind` (body, joint, segment, object, contact-force, skin-force) and
`data-name`, so that tests and users' scripts find them with `document.querySelector`. Joints
at a limit get the class `at-limit`. One design is one `<g class="design">`; the page draws
pinned designs as further groups in the same coordinates."""
from __future__ import annotations

import math
from html import escape
from typing import Iterable, Optional, Sequence

import numpy as np

from .scene import ObjectCircle, ObjectEllipse, ObjectPolygon, PadCircle, Scene, SegmentShape, scene_extent

__all__ = ["scene_group", "scene_svg", "CONTACT_COLOUR", "SKIN_COLOUR"]

CONTACT_COLOUR, SKIN_COLOUR = "#d62728", "#2ca02c"  # as in the configuration pictures (views/sheets.py)


def _xy(p) -> str:
    return f"{float(p[0]):.4f},{-float(p[1]):.4f}"


def _attr(**attrs) -> str:
    return " ".join(f'{k.rstrip("_").replace("_", "-")}="{escape(str(v), quote=True)}"' for k, v in attrs.items())


def _arrow(kind: str, name: str, point, force, scale: float, colour: str, label: str, value: float) -> str:
    tip = np.asarray(point) + scale * np.asarray(force)
    a, b = _xy(point).split(","), _xy(tip).split(",")
    text = f'<text x="{b[0]}" y="{b[1]}" fill="{colour}" class="force-label">{escape(label)}</text>' if label else ""
    return (f'<g {_attr(data_kind=kind, data_name=name, data_value=repr(float(value)))}>'
            f'<line x1="{a[0]}" y1="{a[1]}" x2="{b[0]}" y2="{b[1]}" stroke="{colour}" '
            f'marker-end="url(#arrow-{kind})" class="force"/>{text}</g>')


def scene_group(scene: Scene, force_scale_mm_per_N: float = 0.5, at_limit: Iterable[str] = (),
                design: str = "current") -> str:
    """One design's `<g class="design" data-design=...>` (no `<svg>` around it)."""
    limit = set(at_limit)
    parts = [f'<g class="design" {_attr(data_design=design)}>']
    for sh in scene.shapes:  # the object below everything, as in the pictures
        if isinstance(sh, ObjectCircle):
            parts.append(f'<circle {_attr(data_kind="object", data_name=sh.name)} cx="{sh.centre[0]:.4f}" '
                         f'cy="{-sh.centre[1]:.4f}" r="{sh.radius:.4f}" class="object"/>')
        elif isinstance(sh, ObjectEllipse):  # the page's y points down: the turn is clockwise there
            cx, cy = sh.centre[0], -sh.centre[1]
            parts.append(f'<ellipse {_attr(data_kind="object", data_name=sh.name)} cx="{cx:.4f}" cy="{cy:.4f}" '
                         f'rx="{sh.semi_axes[0]:.4f}" ry="{sh.semi_axes[1]:.4f}" '
                         f'transform="rotate({-math.degrees(sh.angle):.4f} {cx:.4f} {cy:.4f})" class="object"/>')
        elif isinstance(sh, ObjectPolygon):  # the rounded outline, sampled
            pts = " ".join(_xy(p) for p in sh.outline())
            parts.append(f'<polygon {_attr(data_kind="object", data_name=sh.name)} points="{pts}" class="object"/>')
    for body in scene.bodies:
        pts = " ".join(_xy(p) for p in body.points)
        tag = "polygon" if len(body.points) >= 3 else "polyline"
        parts.append(f'<{tag} {_attr(data_kind="body", data_name=body.name, data_role=body.role)} points="{pts}" '
                     f'fill="{escape(body.colour) if tag == "polygon" else "none"}" '
                     f'stroke="{"#000" if tag == "polygon" else escape(body.colour)}" class="body {tag}"/>')
    for sh in scene.shapes:
        if isinstance(sh, SegmentShape):
            a, b = _xy(sh.a).split(","), _xy(sh.b).split(",")
            parts.append(f'<line {_attr(data_kind="segment", data_name=sh.name)} x1="{a[0]}" y1="{a[1]}" '
                         f'x2="{b[0]}" y2="{b[1]}" class="segment"/>')
        elif isinstance(sh, PadCircle):
            parts.append(f'<circle {_attr(data_kind="pad", data_name=sh.name)} cx="{sh.centre[0]:.4f}" '
                         f'cy="{-sh.centre[1]:.4f}" r="{sh.radius:.4f}" class="segment" fill="none"/>')
    for j in scene.joints:
        cls = "joint at-limit" if j.name in limit else "joint"
        parts.append(f'<circle {_attr(data_kind="joint", data_name=j.name)} cx="{j.point[0]:.4f}" '
                     f'cy="{-j.point[1]:.4f}" class="{cls}"/>')
    for arrow in scene.contact_arrows:
        parts.append(_arrow("contact-force", arrow.name, arrow.point, arrow.force, force_scale_mm_per_N,
                            CONTACT_COLOUR, f"{arrow.normal_N:.1f}" if arrow.normal_N >= 0.5 else "", arrow.normal_N))
    for arrow in scene.interface_arrows:
        parts.append(_arrow("skin-force", arrow.name, arrow.point, arrow.force, force_scale_mm_per_N, SKIN_COLOUR,
                            f"{arrow.name}: n {arrow.normal_N:.0f}, s {arrow.shear_N:.0f}", arrow.normal_N))
    parts.append("</g>")
    return "".join(parts)


def _markers() -> str:
    return "<defs>" + "".join(
        f'<marker id="arrow-{kind}" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="5" markerHeight="5" '
        f'orient="auto-start-reverse"><path d="M0,0 L10,5 L0,10 z" fill="{colour}"/></marker>'
        for kind, colour in (("contact-force", CONTACT_COLOUR), ("skin-force", SKIN_COLOUR))) + "</defs>"


def scene_svg(scene: Scene, force_scale_mm_per_N: float = 0.5, at_limit: Iterable[str] = (),
              extent: Optional[Sequence[float]] = None) -> str:
    """A whole `<svg>`: the scene's group, sized to `extent` (xmin, xmax, ymin, ymax mm; default:
    the scene's own, arrows included). Line widths scale with the drawing."""
    x0, x1, y0, y1 = extent if extent is not None else scene_extent(scene, force_scale_mm_per_N)
    w, h = x1 - x0, y1 - y0
    stroke = max(w, h) / 400.0
    style = (f"<style>.body{{stroke-width:{0.6 * stroke:.4f};opacity:0.85}}.polyline{{stroke-width:{3 * stroke:.4f};"
             f"stroke-linecap:round}}.segment{{stroke:#8c564b;stroke-width:{1.2 * stroke:.4f}}}"
             f".joint{{r:{1.2 * stroke:.4f}px;fill:#fff;stroke:#000;stroke-width:{0.8 * stroke:.4f}}}"
             f".joint.at-limit{{fill:#ff0;stroke:#d00;r:{3 * stroke:.4f}px;stroke-width:{1.5 * stroke:.4f}}}"
             f".object{{fill:#9ecae1;stroke:#08519c;fill-opacity:0.5;stroke-width:{0.8 * stroke:.4f}}}"
             f".force{{stroke-width:{1.3 * stroke:.4f}}}.force-label{{font-size:{9 * stroke:.4f}px;"
             f"font-family:sans-serif}}</style>")
    return (f'<svg xmlns="http://www.w3.org/2000/svg" data-drawing="configuration" '
            f'viewBox="{x0:.4f} {-y1:.4f} {w:.4f} {h:.4f}" preserveAspectRatio="xMidYMid meet">'
            f"{style}{_markers()}{scene_group(scene, force_scale_mm_per_N, at_limit)}</svg>")
