"""
Basin of attraction of the compass gait
=======================================

The passive compass gait walks down a 3 deg slope with no actuators at all. We find its
period-one gait (a fixed point of the step-to-step return map), then walk a grid of walkers
started at offsets from the gait's pre-impact state, and colour each start by how its walk
ends: on the gait, walking somewhere else, or falling.
"""

# %%
# The gait
# --------
# ``find_orbit`` walks a few steps from the scenario's start, then refines the last
# pre-impact state by Newton's method. The multipliers are the eigenvalues of the return
# map's Jacobian on the switching surface: all inside the unit circle means a stable gait.
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap

import hybridgait as hg
from hybridgait.sweeps import apply_overrides
from hybridgait.viz.sweep_figures import COLORS

orbit = hg.analysis.find_orbit("compass-gait")
print(orbit.message)
print(f"step time {orbit.step_time:.4f} s; pre-impact q = {np.degrees(orbit.pre_q).round(3)} deg, "
      f"dq = {orbit.pre_dq.round(4)} rad/s")
print("|multipliers|:", np.abs(orbit.multipliers).round(4))

# %%
# A grid of starts around the gait
# --------------------------------
# Each walker starts at the gait's pre-impact state (impacted at t = 0) moved along two
# coordinates: the legs spread by ``d`` (``q1 + d``, ``q2 - d``, so the swing foot stays
# on the surface) and the stance leg's rate ``dq1`` changed. ``apply_overrides`` adds such
# offsets as a sweep does (``initial.offset.*`` keys, degrees and rad/s).
# ``simulate_batch`` walks them all in parallel, 30 steps each. To scale up, make the grid
# finer (``N = 101`` is 10,201 walkers) or wider, walk more steps, or run the same offsets
# as a sweep file (axes ``initial.offset.q_deg`` with values ``[d, -d]`` and
# ``initial.offset.dq1``, a ``[basin]`` section; ``hybridgait sweep``, docs/sweeps.md).
N, steps = 21, 30
spread = np.linspace(-6.0, 6.0, N)                # deg
rate = np.linspace(-24.0, 24.0, N)                # deg/s
base = hg.load_scenario("compass-gait").with_overrides(
    {"initial.q_deg": np.degrees(orbit.pre_q).tolist(), "initial.dq": orbit.pre_dq.tolist()})
walkers = [apply_overrides(base, {"initial.offset.q_deg": [d, -d], "initial.offset.dq1": np.radians(w)})
           for w in rate for d in spread]
batch = hg.simulate_batch(walkers, steps=steps)

# %%
# Outcomes
# --------
# A walker that completes all steps with its last pre-impact state within 1e-4 of the
# fixed point is on the gait; one that completes them elsewhere has "walked"; any other
# walk ended early, and its outcome says how (``fell``: the hip dropped).
x_star = np.concatenate((orbit.pre_q, orbit.pre_dq))
near = np.linalg.norm(batch.pre_impact_state[:, :4] - x_star, axis=1) < 1e-4
names = np.array(batch.outcome_names, dtype=object)
names[names == "completed"] = "walked"
names[(batch.outcome == hg.Outcome.COMPLETED) & near] = "converged"
kinds = [k for k in COLORS if k in set(names)]
for k in kinds:
    print(f"{k:>10}: {np.sum(names == k):4d} of {names.size}")
print("steps before a fall: median", np.median(batch.steps_completed[names == "fell"]))

# %%
# The map: left the outcome of each start (the cross is the gait), right how many steps each
# walker took (30: all of them).
codes = np.array([kinds.index(k) for k in names]).reshape(N, N)
fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.6), sharey=True, constrained_layout=True)
ax.pcolormesh(spread, rate, codes, cmap=ListedColormap([COLORS[k] for k in kinds]),
              vmin=-0.5, vmax=len(kinds) - 0.5, shading="nearest")
ax.legend(handles=[plt.Rectangle((0, 0), 1, 1, color=COLORS[k]) for k in kinds],
          labels=["on the gait" if k == "converged" else k for k in kinds], loc="lower right", fontsize=8)
mesh = ax2.pcolormesh(spread, rate, batch.steps_completed.reshape(N, N), cmap="viridis", shading="nearest")
fig.colorbar(mesh, ax=ax2, label="steps completed")
for a in (ax, ax2):
    a.plot(0, 0, "k+", ms=14, mew=2)
    a.set_xlabel("leg spread offset d (deg): q1 + d, q2 - d")
ax.set_ylabel("stance-leg rate offset dq1 (deg/s)")
fig.suptitle(f"compass gait, 3 deg downhill: {N}x{N} starts around the gait, {steps} steps each")
plt.show()
