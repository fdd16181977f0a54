"""
Walk the paper's robot
======================

The three-link biped of Weerakoon et al. (two legs and a torso, point feet) walks 30 steps
up a 25 deg slope under the geometric PID controller. The built-in scenario ``paper-fig4``
is the paper's Figs. 3 and 4: the true torso is 50 % heavier than the 3 kg the controller's
model assumes, and the controller does not measure the slope (it assumes 25 deg, here the true
slope).
"""

# %%
# Simulate
# --------
# ``hg.simulate`` takes a scenario (a built-in name, a TOML path or a ``Scenario``) and
# returns a ``WalkResult``: its outcome, one ``StepRecord`` per completed step and the
# sampled trajectory. For a longer walk pass ``steps=`` (e.g. ``steps=200``); the sampled
# trajectory grows with it, ``trajectory=False`` leaves it out.
import numpy as np
import matplotlib.pyplot as plt

import hybridgait as hg

scenario = hg.load_scenario("paper-fig4")
result = hg.simulate(scenario)
times = result.step_times()
print(f"{scenario.name} ({result.limits}): {result.headline()}")
print(f"step time: first {times[0]:.4f} s, last {times[-1]:.4f} s")

# %%
# Step times
# ----------
# The walk starts late in a swing (``q1`` = 11.25 deg of the 15 deg at which a step ends), so
# the first step is short; the step times then approach those of a periodic gait.
fig, ax = plt.subplots(figsize=(6, 3), layout="constrained")
ax.plot(np.arange(1, times.size + 1), times, "o-", ms=3)
ax.set_xlabel("step")
ax.set_ylabel("step time (s)")
ax.set_title(f"{scenario.name}: {result.headline()}")
ax.grid(alpha=0.3)

# %%
# Outputs
# -------
# The outputs are the virtual-constraint errors ``q_e``: the torso's angle minus its 110 deg
# reference, and ``q1 + q2`` (the legs' symmetry). The walk starts off the constraints; the
# errors shrink from step to step, each impact (dotted lines) kicking them a little. With the
# torso heavier than the controller believes they need not vanish. The scenario's controller
# (built on its nominal model) evaluates them along the sampled trajectory.
controller = scenario.build().controller
tr = result.trajectory
q_e = controller.outputs.along(tr.q, tr.dq)[0]
fig, axes = plt.subplots(q_e.shape[1], 1, figsize=(7, 4), sharex=True, layout="constrained")
for ax, e, label in zip(axes, q_e.T, controller.outputs.labels()):
    ax.plot(tr.t, np.degrees(e), lw=0.9)
    for step in result.steps:
        ax.axvline(step.t_impact, color="0.6", lw=0.4, ls=":")
    ax.set_ylabel(f"{label} (deg)")
    ax.grid(alpha=0.3)
axes[-1].set_xlabel("time (s)")
axes[0].set_title("virtual-constraint errors q_e")

last = result.steps[-1]
print("q_e at the last impact (deg):", np.round(np.degrees(last.output_error), 3))
print(f"largest |q_e| over the walk: {np.degrees(np.abs(q_e).max()):.2f} deg")
plt.show()
