"""Figures of a period-one gait: its phase portrait and the HZD's restricted map."""

import numpy as np

from .walk_figures import _pyplot

DEG = 180.0 / np.pi


def orbit_portrait_figure(trajectory, title=""):
    """One period of the orbit on ``(q1, dq1)`` and ``(q3, dq3)``."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
    q, dq = trajectory.q, trajectory.dq
    for ax, i, name in ((axes[0], 0, "q1"), (axes[1], 2, "q3")):
        ax.plot(q[:, i] * DEG, dq[:, i], lw=1.2, color="#1f5fa8")
        ax.plot([q[-1, i] * DEG], [dq[-1, i]], "o", mfc="none", mec="#d62728", label="pre-impact")
        ax.set_xlabel(f"{name} (deg)")
        ax.set_ylabel(f"d{name} (rad/s)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle(title or "periodic orbit")
    return fig


def restricted_map_figure(hzd, fixed_point=None, dtheta_range=(0.05, 3.0), title=""):
    """The HZD restricted map ``theta'- -> theta'-`` of the next step, against the identity
    (``theta = q1`` for the paper's outputs)."""
    plt = _pyplot()
    x = np.linspace(*dtheta_range, 200)
    y = np.array([hzd.restricted_map(v) for v in x])
    fig, ax = plt.subplots(figsize=(4.8, 4.2), constrained_layout=True)
    ax.plot(x, y, lw=1.4, color="#1f5fa8", label=f"restricted map ({hzd.projection})")
    ax.plot(x, x, "k--", lw=0.8, label="identity")
    if fixed_point is not None:
        ax.plot([fixed_point.pre_impact_dtheta], [fixed_point.pre_impact_dtheta], "o", color="#d62728",
                label=f"fixed point {fixed_point.pre_impact_dtheta:.3f} rad/s, slope {fixed_point.multiplier:.3f}")
    rate = hzd.phase_rate_name
    ax.set_xlabel(f"pre-impact {rate}, step k (rad/s)")
    ax.set_ylabel(f"pre-impact {rate}, step k+1 (rad/s)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    ax.set_title(title or "hybrid zero dynamics")
    return fig
