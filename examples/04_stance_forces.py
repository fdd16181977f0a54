"""
Stance-foot forces and a real floor
===================================

The model pins the stance foot to the floor, which supplies whatever force that takes. The
paper's model (limits profile ``ideal``) never asks whether a real floor could; the
``realistic`` profile ends a walk when the force leaves the friction cone (friction 0.6) or
pulls on the floor, and limits the torques. Here: the normal force ``F_n`` and friction ratio
``|F_t / F_n|`` of the paper's robot (``paper-fig4``) and Grizzle et al.'s (``grizzle2001``).
"""

# %%
# Walk both robots under both profiles
# ------------------------------------
# ``WalkResult.trajectory.force`` holds ``(F_t, F_n)`` (N) at every sample; each
# ``StepRecord`` keeps its swing's smallest normal force and largest friction ratio. For longer
# walks pass ``steps=`` to ``hg.simulate``; a finer force curve needs a smaller
# ``simulation.sample_dt`` (``with_overrides({"simulation.sample_dt": 1e-3})``).
import numpy as np
import matplotlib.pyplot as plt

import hybridgait as hg

def friction_ratio(force):
    """``|F_t / F_n|`` of each sample; NaN where the foot does not press on the floor."""
    f_t, f_n = force.T
    return np.divide(np.abs(f_t), f_n, out=np.full(f_n.shape, np.nan), where=f_n > 0)


runs = {}
for name in ("paper-fig4", "grizzle2001"):
    for profile in ("ideal", "realistic"):
        scenario = hg.load_scenario(name).with_overrides({"limits.profile": profile})
        r = runs[name, profile] = hg.simulate(scenario)
        f_n, ratio = r.trajectory.force[:, 1], friction_ratio(r.trajectory.force)
        print(f"{name:11s} {profile:9s} {r.headline()} (t = {r.end_time:.2f} s); "
              f"F_n {f_n.min():.1f} .. {f_n.max():.0f} N, |F_t/F_n| <= {np.nanmax(ratio):.3f}, at t = 0: {ratio[0]:.3f}")
        if not r.walked:
            print("   ", hg.Outcome.from_label(r.outcome).description)

# %%
# Forces along the ideal walks
# ----------------------------
# The dashed lines are the realistic floor's friction cone, ``|F_t / F_n| = 0.6``: a walk
# whose ratio crosses them would slip there. Dotted lines mark the impacts. ``F_n`` is on a log
# scale for its peaks just after the impacts, where the torques (``trajectory.u``) peak too.
fig, axes = plt.subplots(2, 2, figsize=(9, 5), sharex="col", layout="constrained")
for col, name in enumerate(("paper-fig4", "grizzle2001")):
    r = runs[name, "ideal"]
    tr = r.trajectory
    axes[0, col].semilogy(tr.t, tr.force[:, 1], lw=0.8)
    axes[1, col].plot(tr.t, friction_ratio(tr.force), lw=0.8)
    axes[1, col].axhline(0.6, color="#d62728", ls="--", lw=0.9, label="friction 0.6")
    for ax in axes[:, col]:
        for step in r.steps:
            ax.axvline(step.t_impact, color="0.6", lw=0.3, ls=":")
        ax.grid(alpha=0.3)
    axes[0, col].set_title(f"{name} (ideal): {r.headline()}", fontsize=9)
    axes[1, col].set_xlabel("time (s)")
axes[0, 0].set_ylabel("normal force F_n (N)")
axes[1, 0].set_ylabel("|F_t / F_n|")
axes[1, 0].legend(fontsize=8)

# %%
# Per step
# --------
# The step records' extremes, for every walk that completed steps. A walk that ends in its
# first swing has no record; its sampled trajectory still shows the force it asked for.
fig, ax = plt.subplots(figsize=(6, 3.2), layout="constrained")
for (name, profile), r in runs.items():
    if r.steps:
        ax.plot(np.arange(1, len(r.steps) + 1), [s.max_friction_ratio for s in r.steps],
                "o-" if profile == "ideal" else "x--", ms=4, label=f"{name}, {profile}")
ax.axhline(0.6, color="#d62728", ls="--", lw=0.9)
ax.set_xlabel("step")
ax.set_ylabel("max |F_t / F_n| over the swing")
ax.legend(fontsize=8)
ax.grid(alpha=0.3)
plt.show()
