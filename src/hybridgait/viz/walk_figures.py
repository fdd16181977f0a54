"""Figures of one walk, in the paper's layout: step times, the trajectory projected onto
``(q1, dq1, dq3)``, and output errors and torques against time."""

import numpy as np

DEG = 180.0 / np.pi


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def step_time_figure(result, title=""):
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.2), constrained_layout=True)
    times = result.step_times()
    ax.plot(np.arange(1, times.size + 1), times, "o-", ms=3.5, lw=1.2, color="#1f5fa8")
    ax.set_xlabel("step")
    ax.set_ylabel("step time (s)")
    ax.set_title(title or f"{result.scenario}: step time ({result.outcome})")
    ax.grid(alpha=0.3)
    return fig


def phase_portrait_figure(result, title=""):
    """The trajectory projected onto ``(q1, dq1, dq3)``; the circle marks the initial point."""
    plt = _pyplot()
    fig = plt.figure(figsize=(5.5, 4.6), constrained_layout=True)
    ax = fig.add_subplot(projection="3d")
    tr = result.trajectory
    q1, dq1, dq3 = tr.q[:, 0] * DEG, tr.dq[:, 0], tr.dq[:, 2]
    for k in np.unique(tr.step):
        sel = tr.step == k
        shade = 0.25 + 0.75 * (k + 1) / (tr.step.max() + 1)
        ax.plot(q1[sel], dq1[sel], dq3[sel], lw=0.9, color=(0.12, 0.37 * shade, 0.66 * shade))
    ax.scatter([q1[0]], [dq1[0]], [dq3[0]], s=50, facecolors="none", edgecolors="#d62728", linewidths=1.5)
    ax.set_xlabel("q1 (deg)")
    ax.set_ylabel("dq1 (rad/s)")
    ax.set_zlabel("dq3 (rad/s)")
    ax.set_title(title or f"{result.scenario}: trajectory on (q1, dq1, dq3)")
    return fig


def outputs_figure(result, controller, title=""):
    """Output errors ``q_e = (q3 - q3_ref, q1 + q2)`` and hip torques against time."""
    plt = _pyplot()
    tr = result.trajectory
    e = tr.q @ controller.outputs.H.T - controller.outputs.ref
    fig, axes = plt.subplots(3, 1, figsize=(7, 6.4), sharex=True, constrained_layout=True)
    labels = ("q3 - q3_ref (deg)", "q1 + q2 (deg)")
    for ax, series, label in zip(axes[:2], e.T, labels):
        ax.plot(tr.t, series * DEG, lw=0.9, color="#1f5fa8")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for i, color in enumerate(("#d62728", "#2ca02c")):
        axes[2].plot(tr.t, tr.u[:, i], lw=0.9, color=color, label=f"u{i + 1}")
    axes[2].set_ylabel("torque (N m)")
    axes[2].set_xlabel("time (s)")
    axes[2].legend(loc="upper right", fontsize=8)
    axes[2].grid(alpha=0.3)
    for ax in axes:
        for s in result.steps:
            ax.axvline(s.t_impact, color="0.6", lw=0.4, ls=":")
    axes[0].set_title(title or f"{result.scenario}: outputs and torques")
    return fig
