"""The contracture example of docs/joint_characteristics.md: the exemplary hand with a stiff
PIP (its spring's torque rising steeply beyond 60 degrees of flexion, as an expression),
against the shipped linear PIP spring. Solves both at the given cases in both models,
prints the table (markdown) and draws docs/img/stiff_pip.png: the two torque-angle curves
and the two static grasps.

Usage: python scripts/joint_characteristics.py [--out docs/img/stiff_pip.png]
       [--concept-out stiff_pip.toml] [--cases 60,67.5,75]   (from the repository root)
"""
import argparse
import math
import tempfile
from importlib import resources
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from orthograsp.concepts import build, load_concept  # noqa: E402
from orthograsp.engine import evaluate  # noqa: E402
from orthograsp.views.sheets import draw_state  # noqa: E402

# the PIP spring's resisting torque (N*m) at flexion q (deg): the shipped linear spring
# plus a steep rise beyond 60 degrees (e-fold every 4.8 degrees)
STIFF_PIP = "k_finger * radians(q - 20) + 0.05 * exp(12 * radians(q - 60))"
LINEAR_PIP = '[springs.pip]\njoint = "pip"\nstiffness = "k_finger"\nrest = 20\n'
UNITS_END = 'contact_stiffness = "N/m^n"\n'


def stiff_pip_text() -> str:
    """The shipped exemplary concept with the stiff PIP spring (and the torque unit it needs)."""
    text = resources.files("orthograsp.concepts").joinpath("exemplary.toml").read_text()
    if LINEAR_PIP not in text or UNITS_END not in text:
        raise SystemExit("exemplary.toml's PIP spring or [units] changed: update this script")
    text = text.replace(LINEAR_PIP, f'[springs.pip]\njoint = "pip"\ntorque = "{STIFF_PIP}"\n', 1)
    text = text.replace('name = "exemplary"', 'name = "exemplary_stiff_pip"', 1)
    return text.replace(UNITS_END, UNITS_END + 'torque = "N*m"\n', 1)


def row(result) -> str:
    m = result.metrics
    if not result.success or m is None:
        return f"{result.status} | — | — | — | —"
    pip = m.joint_angles_deg["pip"]
    return (f"{result.status} | {m.F_hold_N:.2f} | {m.torque_ratio:.3f} | {pip:.1f} | "
            f"{', '.join(sorted(m.touching))}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    root = Path(__file__).resolve().parents[1]
    ap.add_argument("--out", default=str(root / "docs" / "img" / "stiff_pip.png"))
    ap.add_argument("--concept-out", default="", help="also write the stiff-PIP concept file here")
    ap.add_argument("--cases", default="60,67.5,75", help="object diameters D_obj_mm")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(args.concept_out or Path(tmp) / "exemplary_stiff_pip.toml")
        path.write_text(stiff_pip_text())
        concepts = {"linear PIP": lambda **o: load_concept("exemplary", o),
                    "stiff PIP": lambda **o: load_concept(path, o)}
        print("| PIP spring | D_obj mm | model | status | F_hold N | M_PIP/M_MCP | PIP deg | touching |")
        print("|---|---|---|---|---|---|---|---|")
        static = {}
        for d in (float(x) for x in args.cases.split(",")):
            for name, make in concepts.items():
                for kind in ("static", "dynamic"):
                    r = evaluate(make(D_obj_mm=d), kind)
                    print(f"| {name} | {d:g} | {kind} | {row(r)} |", flush=True)
                    if kind == "static" and d == float(args.cases.split(",")[0]):
                        static[name] = r
        stiff = build(load_concept(path), "static")
    draw(static, stiff, Path(args.out))


def draw(static, stiff, out: Path) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(11.0, 3.6), gridspec_kw={"width_ratios": [1.0, 1.1, 1.1]})
    q = np.linspace(-5.0, 110.0, 400)
    linear = 0.07 * np.radians(q - 20.0)
    spring = stiff.rc.springs["pip"]
    j = stiff.rc.joints["pip"]
    curve = stiff.model.force_info("spring_pip")["curve"]
    tab = np.array([j.sign * curve.force(j.to_kernel(math.radians(a))) for a in q])
    ax = axes[0]
    ax.plot(q, linear, color="#1f77b4", label="linear (shipped)")
    ax.plot(q, tab, color="#d62728", label="stiff PIP (tabulated)")
    ax.plot(np.degrees(spring.profile_coordinate), spring.profile_force, ".", ms=2, color="#d62728", alpha=0.4)
    for name, colour in (("linear PIP", "#1f77b4"), ("stiff PIP", "#d62728")):
        if name in static and static[name].success:
            a = static[name].metrics.joint_angles_deg["pip"]
            ax.axvline(a, color=colour, ls=":", lw=1)
    ax.set_xlim(-5, 110)
    ax.set_ylim(-0.05, 1.0)
    ax.set_xlabel("PIP flexion (deg)", fontsize=8)
    ax.set_ylabel("resisting torque (N·m)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.2)
    ax.set_title("PIP spring; dotted: static grasp", fontsize=8)
    for ax, name in zip(axes[1:], ("linear PIP", "stiff PIP")):
        r = static.get(name)
        if r is not None and r.q is not None:
            draw_state(ax, r.built, r.q, fontsize=6)
            ax.set_title(f"{name}: F_hold {r.metrics.F_hold_N:.1f} N, M_PIP/M_MCP {r.metrics.torque_ratio:.2f}",
                         fontsize=8)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"written: {out} ({out.stat().st_size // 1024} KiB)")


if __name__ == "__main__":
    main()
