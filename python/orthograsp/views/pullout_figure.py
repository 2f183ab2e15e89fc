"""The pull-out curve: the pull on the object against its displacement from the settled
grasp, the peak (the pull at the end) marked, the threshold drawn, and F_hold of the grasp
on a second axis (how the squeeze fades as the object comes out)."""
from __future__ import annotations

import matplotlib.pyplot as plt

__all__ = ["save_pullout_curve"]

PULL_COLOUR, HOLD_COLOUR = "#d62728", "#7f7f7f"


def save_pullout_curve(result, path, title: str = "", dpi: int = 110) -> None:
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    d = 1e3 * result.displacement_m
    ax.plot(d, result.force_N, color=PULL_COLOUR, lw=1.6, label="pull on the object")
    ax.plot([1e3 * result.displacement_at_peak_m], [result.peak_force_N], "o", color=PULL_COLOUR, ms=7,
            label=f"peak {result.peak_force_N:.3g} N ({result.end})")
    ax.axvline(1e3 * result.threshold_m, color="k", ls=":", lw=1,
               label=f"threshold {1e3 * result.threshold_m:.3g} mm")
    ax.set_xlabel("displacement of the object's centre from the settled grasp [mm]")
    ax.set_ylabel("pull [N]")
    ax.set_xlim(left=0.0)
    ax.set_ylim(bottom=0.0)
    twin = ax.twinx()
    twin.plot(d, result.hold_force_N, color=HOLD_COLOUR, lw=1, ls="--", label="F_hold (sum of contact forces)")
    twin.set_ylabel("F_hold [N]", color=HOLD_COLOUR)
    twin.set_ylim(bottom=0.0)
    lines = ax.get_legend_handles_labels()
    more = twin.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], fontsize=7, loc="lower right")
    ax.set_title(title or f"pull at {result.direction_deg:g} deg, {result.rate_N_s:g} N/s", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
