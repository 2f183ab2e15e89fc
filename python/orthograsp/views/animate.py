"""An animation of the dynamic run: from the placement start until settled.

Left: the bodies, the contact forces on the object (red arrows, length proportional to
the force) and the forces on the skin at the declared fixations (green; multipliers of the
equations of motion at the frame's state). Right: time traces of F_hold, the stroke joint's length (named as in the concept) and
the kinetic energy, with the hold release and the settle instant marked and a cursor at the
frame's time.

The run's interesting part (placement, impacts, the grasp closing) takes a fraction of a
second; the settling creep that follows can take seconds. Frames are therefore spaced
uniformly in log(1 + t / tau) rather than in t, so that a ~10 s video shows both; the
clock in the title is the simulated time.

Writers: matplotlib.animation with Pillow (GIF) or ffmpeg (MP4); :func:`check_writer`
tells before any solving whether the requested format can be written.
"""
from __future__ import annotations

import math
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

import matplotlib.pyplot as plt
from matplotlib import animation
from matplotlib.ticker import LogLocator, NullLocator

from .. import _core
from ..engine.columns import stroke_label

__all__ = ["WriterUnavailable", "check_writer", "Run", "run_with_history", "frame_times", "animate",
           "draw_frame", "save_frame", "multipliers_at", "state_at", "frame_state", "frame_limits",
           "DEFAULT_FRAMES", "DEFAULT_FPS"]

DEFAULT_FPS = 10
DEFAULT_FRAMES = 100  # 10 s at 10 frames/s
WARP_TIME_S = 0.02  # tau of the frame spacing: the first tens of ms get as many frames as the next decade


class WriterUnavailable(RuntimeError):
    """The requested video format cannot be written on this machine."""


def check_writer(path) -> str:
    """'pillow' for .gif, 'ffmpeg' for .mp4; raises WriterUnavailable otherwise."""
    ext = Path(path).suffix.lower()
    if ext == ".gif":
        if not animation.writers.is_available("pillow"):
            raise WriterUnavailable("writing a GIF needs Pillow (pip install pillow)")
        return "pillow"
    if ext == ".mp4":
        if shutil.which("ffmpeg") is None or not animation.writers.is_available("ffmpeg"):
            raise WriterUnavailable("writing an MP4 needs ffmpeg, which is not installed on this machine "
                                    "(apt-get install ffmpeg), or write a .gif instead")
        return "ffmpeg"
    raise WriterUnavailable(f"--out {path}: unknown video format '{ext}' (use .gif or .mp4)")


@dataclass
class Run:
    """A dynamic run with its recorded history and what the traces need (SI)."""

    built: object
    result: object
    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    kinetic_energy: np.ndarray
    hold_force: np.ndarray  # N, F_hold at every history sample
    stroke: np.ndarray  # m, the stroke joint's reported length at every sample
    release_time: float  # s, the last hold release (NaN: none)
    settle_time: float  # s, NaN when not settled
    onsets: List[tuple]  # (time, contact index, onset velocity)

    @property
    def status(self):
        """The run's case status (engine.CaseStatus): no_grasp when it settled without a grasp."""
        from ..engine import dynamic_case_status

        return dynamic_case_status(self.result.status, bool(self.result.grasp.holds))

    def onset_at(self, t: float, n: int) -> np.ndarray:
        """Onset velocities of the contacts at time t (the last onset event before t)."""
        out = np.zeros(n)
        for te, k, vel in self.onsets:
            if te <= t:
                out[k] = vel
        return out


def run_with_history(built) -> Run:
    """Solve the dynamic model of a built concept, recording every integrator step."""
    from ..engine import dynamic_options

    if built.kind != "dynamic":
        raise ValueError("animate needs the dynamic model (build(concept, 'dynamic'))")
    opts = dynamic_options(built)
    opts.record_history = True
    opts.history_every = 1
    res = _core.DynamicSolver(built.model, opts).solve(built.q0)
    h = res.history
    t = np.asarray(h.t, dtype=float)
    if t.size < 2:
        raise RuntimeError(f"the dynamic run recorded no history ({res.status}: {res.reason})")
    q, v = np.asarray(h.q, dtype=float), np.asarray(h.v, dtype=float)
    model, rc = built.model, built.rc
    onsets = [(float(e.time), int(e.index), float(e.velocity)) for e in res.events if e.kind == _core.EventKind.ONSET]
    releases = [float(e.time) for e in res.events if e.kind == _core.EventKind.RELEASE]
    run = Run(built, res, t, q, v, np.asarray(h.kinetic_energy, dtype=float), np.zeros(t.size), np.zeros(t.size),
              max(releases) if releases else math.nan,
              float(res.time) if res.status == _core.SolveStatus.SETTLED else math.nan, onsets)
    stroke_joint = rc.roles.stroke_joint
    nc = len(model.contact_names)
    for i in range(t.size):
        # the kernel's grasp rule with each contact's onset velocity (the hysteresis laws need it mid-impact)
        run.hold_force[i] = _core.evaluate_grasp(model, t[i], q[i], v[i], onset=run.onset_at(t[i], nc)).hold_force
        if stroke_joint:
            j = rc.joints[stroke_joint]
            run.stroke[i] = j.from_kernel(float(np.asarray(_core.joint_coordinates(model, q[i]))[
                model.joint_index(stroke_joint)]))
    return run


def frame_times(t_end: float, frames: int, tau: float = WARP_TIME_S) -> np.ndarray:
    """`frames` times from 0 to t_end, uniform in log(1 + t / tau)."""
    if frames < 2:
        raise ValueError("an animation needs at least 2 frames")
    u = np.linspace(0.0, math.log1p(t_end / tau), frames)
    out = tau * np.expm1(u)
    out[-1] = t_end
    return out


def state_at(run: Run, t: float):
    """q, v at time t (linear between recorded steps; q's angles are continuous)."""
    k = int(np.clip(np.searchsorted(run.t, t), 1, run.t.size - 1))
    t0, t1 = run.t[k - 1], run.t[k]
    w = 0.0 if t1 <= t0 else float(np.clip((t - t0) / (t1 - t0), 0.0, 1.0))
    return (1 - w) * run.q[k - 1] + w * run.q[k], (1 - w) * run.v[k - 1] + w * run.v[k]


def frame_limits(run: Run, times: Sequence[float], force_scale_mm_per_N: float = 0.5) -> tuple:
    """Fixed drawing limits (mm) covering every body outline and shape over the frames, and
    the fixation arrows of the final (fully loaded) state."""
    from ..engine.interfaces import interface_forces, interfaces_json
    from .sheets import configuration_extent

    boxes = [configuration_extent(run.built, state_at(run, t)[0]) for t in times[:: max(1, len(times) // 20)]]
    fixations = None
    if run.built.rc.interfaces and np.asarray(run.result.lam).size == run.built.model.num_constraints:
        fixations = interfaces_json(interface_forces(run.built.rc, run.built.model, run.q[-1],
                                                     np.asarray(run.result.lam), float(run.t[-1])))
    boxes.append(configuration_extent(run.built, run.q[-1], interfaces=fixations,
                                      force_scale_mm_per_N=force_scale_mm_per_N))
    b = np.array(boxes)
    return b[:, 0].min() - 10.0, b[:, 1].max() + 10.0, b[:, 2].min(), b[:, 3].max()  # room for labels


def multipliers_at(model, t: float, q, v, onset) -> np.ndarray:
    """The multipliers of the equations of motion at (t, q, v): M a + Phi_q^T lambda = f,
    Phi_q a = -gamma (the kernel's convention, as its dynamic result reports them)."""
    f = np.asarray(_core.generalized_forces(model, t, q, v, onset))
    J = np.asarray(_core.constraint_jacobian(model, q)).reshape(model.num_constraints, model.num_coordinates)
    m = np.asarray(_core.mass_diagonal(model))
    n, k = m.size, J.shape[0]
    K = np.zeros((n + k, n + k))
    K[:n, :n] = np.diag(m)
    K[:n, n:] = J.T
    K[n:, :n] = J
    rhs = np.concatenate([f, -np.asarray(_core.constraint_gamma(model, q, v))])
    return np.linalg.lstsq(K, rhs, rcond=None)[0][n:]


def frame_state(run: Run, t: float):
    """(q, v, contact onset velocities, the fixations' forces as in the result JSON or None) at time t."""
    from ..engine.interfaces import interface_forces, interfaces_json

    q, v = state_at(run, t)
    model = run.built.model
    onset = run.onset_at(t, len(model.contact_names))
    fixations = None
    if getattr(run.built.rc, "interfaces", None):  # forces on the skin, the actuator's ramp included
        fixations = interfaces_json(interface_forces(run.built.rc, model, q, multipliers_at(model, t, q, v, onset), t))
    return q, v, onset, fixations


def draw_frame(axes: Dict[str, object], run: Run, t: float, limits, force_scale_mm_per_N: float) -> None:
    from .sheets import draw_state

    q, v, onset, fixations = frame_state(run, t)
    ax = axes["scene"]
    ax.clear()
    draw_state(ax, run.built, q, t=t, v=v, onset=onset, force_scale_mm_per_N=force_scale_mm_per_N,
               limits=limits, label_forces=True, interfaces=fixations)
    phase = "placement (holds on)" if not t >= run.release_time else "released"
    if math.isfinite(run.settle_time) and t >= run.settle_time:
        phase = "settled"
    ax.set_title(f"t = {t:7.4f} s   {phase}", fontsize=9, family="monospace")
    for key in ("F_hold", "stroke", "ke"):
        axes["cursor_" + key].set_xdata([max(t, 1e-6)] * 2)  # log time axis


def _figure(run: Run, built, frames: int, size_px, dpi: int, force_scale_mm_per_N: float):
    """The animation's figure: scene on the left, the three traces on the right."""
    w, h = int(size_px[0]), int(size_px[1])
    t_end = float(run.t[-1])
    times = frame_times(t_end, frames)
    limits = frame_limits(run, times, force_scale_mm_per_N)
    fig = plt.figure(figsize=(w / dpi, h / dpi), dpi=dpi)
    gs = fig.add_gridspec(3, 2, width_ratios=[1.25, 1.0], hspace=0.15, left=0.06, right=0.98, top=0.92,
                          bottom=0.1, wspace=0.22)
    axes: Dict[str, object] = {"scene": fig.add_subplot(gs[:, 0])}
    trace_specs = [("F_hold", run.hold_force, "F_hold [N]"),
                   ("stroke", 1e3 * run.stroke, stroke_label(built.rc)),
                   ("ke", np.maximum(run.kinetic_energy, 1e-16), "kinetic energy [J]")]
    share = None
    for row, (key, y, label) in enumerate(trace_specs):
        a = fig.add_subplot(gs[row, 1], sharex=share)
        share = share or a
        a.plot(np.maximum(run.t, 1e-6), y, lw=1.0, color="#1f77b4")
        a.set_xscale("log")  # matches the frame spacing: the fast part gets room
        a.xaxis.set_minor_locator(NullLocator())  # fewer ticks: every frame redraws them
        if key == "ke":
            a.set_yscale("log")
            a.yaxis.set_major_locator(LogLocator(numticks=5))
            a.yaxis.set_minor_locator(NullLocator())
        a.set_ylabel(label, fontsize=7)
        a.tick_params(labelsize=6)
        a.grid(alpha=0.3)
        for tt, name, col in ((run.release_time, "release", "#2ca02c"), (run.settle_time, "settled", "#9467bd")):
            if math.isfinite(tt):
                a.axvline(tt, color=col, ls="--", lw=0.9)
                if row == 0:
                    a.text(tt, 1.02, name, transform=a.get_xaxis_transform(), fontsize=6, color=col,
                           ha="right" if name == "settled" else "center")
        axes["cursor_" + key] = a.axvline(max(times[0], 1e-6), color="#d62728", lw=1.0)
        if row < 2:
            a.tick_params(labelbottom=False)
        else:
            a.set_xlabel("simulated time [s] (log)", fontsize=7)
    share.set_xlim(max(run.t[1], 1e-6), t_end * 1.05)
    fig.suptitle(f"{built.rc.name}: dynamic run, {run.result.status} at {t_end:.3f} s; "
                 f"arrows ({force_scale_mm_per_N:g} mm/N): red = contact forces on the object, "
                 f"green = forces on the skin at the fixations", fontsize=8)
    return fig, axes, times, limits


def check_animation_options(frames: int, fps: int, size_px, force_scale_mm_per_N: float) -> None:
    """The bounds of concepts/limits.py (docs/limits.md), each error naming its option."""
    from ..concepts import limits as bounds

    bounds.whole_number(frames, "frames (--frames)", 2, bounds.MAX_FRAMES)
    bounds.whole_number(fps, "fps (--fps)", 1, bounds.MAX_FPS)
    bounds.bounded_number(force_scale_mm_per_N, "force_scale_mm_per_N (--force-scale)", 0.0, bounds.MAX_FORCE_SCALE,
                          lo_open=True)
    w, h = (bounds.whole_number(x, "size_px (--size)", 1, 10**6) for x in size_px)
    (w_min, h_min), most = bounds.MIN_FRAME_SIZE, bounds.MAX_FRAME_PIXELS
    if w < w_min or h < h_min or w * h > most:
        raise ValueError(f"size_px (--size) {w}x{h}: a frame is at least {w_min}x{h_min} pixels and at most {most} "
                         "pixels in all (3840x2160)")


def animate(built, out, frames: int = DEFAULT_FRAMES, fps: int = DEFAULT_FPS, size_px=(960, 540),
            dpi: int = 100, run: Optional[Run] = None, force_scale_mm_per_N: float = 0.5) -> Run:
    """Write the animation of the dynamic run to `out` (.gif or .mp4); returns the run."""
    writer_name = check_writer(out)
    check_animation_options(frames, fps, size_px, force_scale_mm_per_N)
    run = run or run_with_history(built)
    fig, axes, times, limits = _figure(run, built, frames, size_px, dpi, force_scale_mm_per_N)
    writer = animation.PillowWriter(fps=fps) if writer_name == "pillow" else animation.FFMpegWriter(fps=fps)
    with writer.saving(fig, str(out), dpi):  # one draw per frame (FuncAnimation.save draws twice)
        for t in times:
            draw_frame(axes, run, float(t), limits, force_scale_mm_per_N)
            writer.grab_frame()
    plt.close(fig)
    return run


def save_frame(run: Run, t: float, path, size_px=(960, 540), dpi: int = 100,
               force_scale_mm_per_N: float = 0.5) -> None:
    """The animation's frame at simulated time t as a PNG."""
    fig, axes, times, limits = _figure(run, run.built, DEFAULT_FRAMES, size_px, dpi, force_scale_mm_per_N)
    draw_frame(axes, run, float(t), limits, force_scale_mm_per_N)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
