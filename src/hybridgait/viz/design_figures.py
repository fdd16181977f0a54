"""The figure of a designed gait: its virtual constraints, torques and swing-foot path."""

import numpy as np

from .walk_figures import _pyplot

DEG = 180.0 / np.pi


def designed_gait_figure(gait, limits, outputs, title="designed gait"):
    """Three panels over one step (``design.gait_on_z.GaitOnZ``, or a collocation's
    ``design.collocation.solve.CollocationResult``; ``outputs`` None for a passive gait, a tuple of
    each domain's for a step of several): the outputs' desired values ``h_d`` against the
    normalized phase with their Bezier control points (a passive gait: its joint angles against
    time), the torques against time with the torque limit, and the swing foot's path with its
    mid-step height (where the phase is half way)."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8), constrained_layout=True)
    mid = gait.mid_step
    if outputs is None:
        for j in range(gait.n):
            axes[0].plot(gait.t, gait.x[:, j] * DEG, lw=1.3, label=f"q{j + 1}")
        axes[0].set_xlabel("t (s)")
        axes[0].set_ylabel("q (deg)")
    else:
        curves = outputs if isinstance(outputs, tuple) else (outputs,)
        theta = gait.theta if hasattr(gait, "theta") else gait.x[:, :gait.n] @ curves[0].phase
        low, span = theta[0], theta[-1] - theta[0]
        for i, name in enumerate(curves[0].labels()):
            color = None
            for k, o in enumerate(curves):
                inside = theta[(theta >= min(o.theta_plus, o.theta_minus)) & (theta <= max(o.theta_plus, o.theta_minus))]
                h = np.array([o.desired(th)[0][i] for th in inside])
                line, = axes[0].plot((inside - low) / span, h * DEG, lw=1.3, color=color, label=None if k else name)
                color = line.get_color()
                a = o.coefficients[i]
                ends = (np.array([o.theta_plus, o.theta_minus]) - low) / span
                axes[0].plot(np.linspace(*ends, a.size), a * DEG, "o", ms=3, mfc="none", color=color)
        axes[0].set_xlabel("normalized phase s" + (f" ({len(curves)} domains)" if len(curves) > 1 else ""))
        axes[0].set_ylabel("h_d (deg); circles: control points")
    axes[0].legend(fontsize=7)
    for k in range(gait.u.shape[1]):
        axes[1].plot(gait.t, gait.u[:, k], lw=1.2, label=f"u{k + 1}")
    if limits.torque_limit is not None:
        for sign in (1, -1):
            axes[1].axhline(sign * limits.torque_limit, color="k", ls="--", lw=0.8)
    axes[1].set_xlabel("t (s)")
    axes[1].set_ylabel("torque (N m); dashed: limit")
    if gait.u.shape[1]:
        axes[1].legend(fontsize=7)
    axes[2].plot(gait.foot[:, 0], gait.foot[:, 1], lw=1.3, color="#1f5fa8")
    axes[2].plot([gait.foot[mid, 0]], [gait.foot[mid, 1]], "o", color="#d62728",
                 label=f"mid-step {gait.foot[mid, 1] * 1000:.0f} mm")
    axes[2].axhline(0.0, color="#5b4320", lw=1.0)
    axes[2].set_xlabel("swing foot x (m)")
    axes[2].set_ylabel("swing foot height (m)")
    axes[2].set_aspect("equal", adjustable="datalim")
    axes[2].legend(fontsize=7)
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle(f"{title}: {gait.speed:.3f} m/s, step {gait.step_length:.3f} m in {gait.step_time:.3f} s")
    return fig
