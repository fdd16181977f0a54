"""Figures of one walk, in the paper's layout: step times, the trajectory projected onto
``(q1, dq1, dq3)``, output errors and torques against time, and (in the book's layout) the
stance foot's normal force and friction ratio against time."""

import numpy as np

from ..sim.domains import output_errors

DEG = 180.0 / np.pi


def _pyplot():
    """pyplot, imported when a figure is first drawn (the command line picks the Agg backend;
    a user's own session keeps whichever it has)."""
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
    """The trajectory projected onto ``(q1, dq1, dq_n)`` (``dq3``, the torso's rate, for the
    three-link walker); the circle marks the initial point."""
    plt = _pyplot()
    fig = plt.figure(figsize=(5.5, 4.6), constrained_layout=True)
    ax = fig.add_subplot(projection="3d")
    tr = result.trajectory
    last = tr.n
    q1, dq1, dq3 = tr.q[:, 0] * DEG, tr.dq[:, 0], tr.dq[:, last - 1]
    for k in np.unique(tr.step):
        sel = tr.step == k
        shade = 0.25 + 0.75 * (k + 1) / (tr.step.max() + 1)
        ax.plot(q1[sel], dq1[sel], dq3[sel], lw=0.9, color=(0.12, 0.37 * shade, 0.66 * shade))
    ax.scatter([q1[0]], [dq1[0]], [dq3[0]], s=50, facecolors="none", edgecolors="#d62728", linewidths=1.5)
    ax.set_xlabel("q1 (deg)")
    ax.set_ylabel("dq1 (rad/s)")
    ax.set_zlabel(f"dq{last} (rad/s)")
    ax.set_title(title or f"{result.scenario}: trajectory on (q1, dq1, dq{last})")
    return fig


def outputs_figure(result, outputs, title="", controlled=None):
    """Every output ``y`` (for the paper: ``q3 - q3_ref``, ``q1 + q2``) and every torque against
    time; ``outputs``: the virtual constraints of each domain (``Scenario.domain_outputs``), each
    drawn where its domain controls it (``controlled``: ``Scenario.controlled_outputs``)."""
    plt = _pyplot()
    tr = result.trajectory
    e = output_errors(tr, outputs, controlled)
    p = e.shape[1]
    fig, axes = plt.subplots(p + 1, 1, figsize=(7, 2.1 * (p + 1)), sharex=True, constrained_layout=True)
    axes = np.atleast_1d(axes)
    labels = [f"{name} (deg)" for name in outputs[0].labels()]
    for ax, series, label in zip(axes[:p], e.T, labels):
        ax.plot(tr.t, series * DEG, lw=0.9, color="#1f5fa8")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for i in range(tr.u.shape[1]):
        axes[p].plot(tr.t, tr.u[:, i], lw=0.9, label=f"u{i + 1}")
    axes[p].set_ylabel("torque (N m)")
    axes[p].set_xlabel("time (s)")
    if tr.u.shape[1]:
        axes[p].legend(loc="upper right", fontsize=8)
    axes[p].grid(alpha=0.3)
    _mark_impacts(axes, result)
    axes[0].set_title(title or f"{result.scenario}: outputs and torques")
    return fig


def _mark_impacts(axes, result):
    """Dotted grey vertical lines at the impacts."""
    for ax in axes:
        for s in result.steps:
            ax.axvline(s.t_impact, color="0.6", lw=0.4, ls=":")


def friction_ratio(force):
    """``F_t / F_n`` of each row ``(F_t, F_n)`` of ``force``; NaN where ``F_n <= 0``, where the
    foot does not press on the floor and the ratio means nothing."""
    force = np.asarray(force, dtype=float)
    f_t, f_n = force[:, 0], force[:, 1]
    return np.divide(f_t, f_n, out=np.full(f_n.shape, np.nan), where=f_n > 0)


def stance_force_figure(result, friction=None, title=""):
    """The floor's force on the stance foot against time, as the book plots the three-link
    walker's: the normal force ``F_n`` (top) and the ratio ``F_t / F_n`` (bottom) with the
    friction cone's edges ``+-mu`` where ``friction`` (the floor's ``mu``) is given and finite.
    The ratio is left out where ``F_n <= 0``."""
    plt = _pyplot()
    tr = result.trajectory
    fig, axes = plt.subplots(2, 1, figsize=(7, 4.2), sharex=True, constrained_layout=True)
    axes[0].plot(tr.t, tr.force[:, 1], lw=0.9, color="#1f5fa8")
    axes[0].axhline(0.0, color="k", lw=0.5)
    axes[0].set_ylabel("F_n (N)")
    axes[1].plot(tr.t, friction_ratio(tr.force), lw=0.9, color="#1f5fa8")
    axes[1].axhline(0.0, color="k", lw=0.5)
    if friction is not None and np.isfinite(friction):
        for sign in (1.0, -1.0):
            axes[1].axhline(sign * friction, color="#d62728", lw=0.9, ls="--",
                            label=f"\u00b1\u03bc = \u00b1{friction:g}" if sign > 0 else None)
        axes[1].legend(loc="upper right", fontsize=8)
    axes[1].set_ylabel("F_t / F_n")
    axes[1].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
    _mark_impacts(axes, result)
    axes[0].set_title(title or f"{result.scenario}: stance-foot force")
    return fig
