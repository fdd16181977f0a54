"""Snapshot strips for papers: a sequence of poses over one or more steps, drawn where they
happened on the slope (a stroboscopic picture), older poses fainter. PNG, SVG or PDF by the
file's extension."""

import numpy as np

from . import style
from .animation import _pyplot, draw_ground
from .pose import ending, footprints, labelled_masses, mass_marker_sizes, swing_phases, trajectory_poses

FORMATS = (".png", ".svg", ".pdf")


def strip_samples(result, first_step, last_step, per_step=4):
    """Trajectory sample indices of the strip: ``per_step`` evenly spaced samples of each swing
    phase ``first_step..last_step`` (1-based, inclusive), plus the last step's pre-impact pose."""
    step = result.trajectory.step
    n = swing_phases(result)
    if not 1 <= first_step <= last_step <= n:
        raise ValueError(f"steps {first_step}..{last_step} outside the walk's 1..{n}")
    idx = []
    for k in range(first_step - 1, last_step):
        sel = np.flatnonzero(step == k)
        idx.extend(sel[np.linspace(0, len(sel) - 1, per_step, endpoint=False).astype(int)])
    idx.append(np.flatnonzero(step == last_step - 1)[-1])
    return np.array(idx)


def strip_figure(result, model, first_step=1, last_step=2, per_step=4, title=""):
    """A figure with the poses at ``strip_samples``; returns (figure, sample indices)."""
    plt = _pyplot()
    p = trajectory_poses(model, result.trajectory)
    idx = strip_samples(result, first_step, last_step, per_step)
    times = p.t[idx]
    feet = footprints(model, result)[first_step - 1: last_step + 1]
    pts = np.concatenate([p.links[idx].reshape(-1, 2), p.masses[idx].reshape(-1, 2), feet])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = hi - lo
    fig, ax = plt.subplots(figsize=(max(4.0, 1.9 * span[0] + 1.2), max(2.6, 1.9 * span[1] + 0.9)),
                           constrained_layout=True)
    ax.set_aspect("equal")
    c, s = np.cos(model.slope), np.sin(model.slope)
    along = np.array([f[0] * c + f[1] * s for f in feet])
    draw_ground(ax, model, result, along.min() - 3.0, along.max() + 3.0)
    ax.scatter(feet[:, 0], feet[:, 1], marker="^", s=40, zorder=4, edgecolors="k", linewidths=0.6,
               c=[style.LEG_COLORS[j % 2] for j in range(first_step - 1, first_step - 1 + len(feet))])
    alphas = np.linspace(0.3, 1.0, len(idx))
    sizes = 0.5 * mass_marker_sizes(p.mass_values)
    labelled = labelled_masses(model)
    for a, i in zip(alphas, idx):
        kw = dict(lw=2.4, solid_capstyle="round", alpha=a, zorder=5)
        for k in range(len(p.groups)):
            leg = p.leg_of(k, i)
            ax.plot(*p.links[i, k].T, color=style.TORSO_COLOR if leg is None else style.LEG_COLORS[leg], **kw)
        for k in labelled:
            ax.plot(*p.masses[i, k], "o", ms=sizes[k], color=style.BODY_MASS_COLOR, alpha=a, zorder=6)
    ax.plot(p.hip[idx[0]: idx[-1] + 1, 0], p.hip[idx[0]: idx[-1] + 1, 1], color=style.HIP_TRACE_COLOR, lw=0.9,
            ls="--", zorder=3)
    pad = 0.15
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_xlabel("x (m, horizontal)")
    ax.set_ylabel("height (m)")
    ax.tick_params(labelsize=8)
    steps = f"step {first_step}" if first_step == last_step else f"steps {first_step}-{last_step}"
    end = ending(result) if last_step == swing_phases(result) else None
    ax.set_title(title or f"{result.scenario}: {steps}, t = {times[0]:.2f}-{times[-1]:.2f} s, "
                 f"slope {np.degrees(model.slope):+.1f} deg" + (f"; {end}" if end else ""), fontsize=9)
    return fig, idx


def write_strip(result, model, out, first_step=1, last_step=2, per_step=4, title="", dpi=200):
    """Write a strip to ``out`` (.png, .svg or .pdf); returns the path."""
    from pathlib import Path

    out = Path(out)
    if out.suffix.lower() not in FORMATS:
        raise ValueError(f"strip format must be one of {', '.join(FORMATS)}, got {out.name!r}")
    fig, _ = strip_figure(result, model, first_step, last_step, per_step, title)
    fig.savefig(out, dpi=dpi)
    _pyplot().close(fig)
    return out
