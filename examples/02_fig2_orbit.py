"""
The periodic gait of Fig. 2
===========================

The paper's Fig. 2 (scenario ``paper-fig2``): the nominal three-link robot on a 25 deg
uphill slope, torso held at 105 deg, starting on the zero-dynamics manifold with
``dq1 = 1.168 rad/s``. The paper reports convergence to a periodic gait of step time
0.56 s. Here we find that gait as a fixed point of the return map, and its stability.
"""

# %%
# The orbit
# ---------
# ``hg.analysis.find_orbit`` walks a few warm-up steps, then refines the last pre-impact
# state by Newton's method on ``P(x) = x``. Its Floquet multipliers are the eigenvalues of
# the return map's Jacobian at the fixed point: the gait is stable when all lie inside the
# unit circle. For a tighter fixed point pass ``tol=``; ``warmup_steps=`` helps a start far
# from the gait.
import numpy as np
import matplotlib.pyplot as plt

import hybridgait as hg

orbit = hg.analysis.find_orbit("paper-fig2")
print(orbit.message)
print(f"step time {orbit.step_time:.4f} s (paper: 0.56 s), pre-impact dq1 {orbit.pre_dq[0]:.4f} rad/s")
print(f"spectral radius {orbit.spectral_radius:.4f}, stable: {orbit.stable} ({orbit.jacobian} Jacobian)")
print("multipliers:", np.round(sorted(orbit.multipliers, key=abs, reverse=True), 4))

# %%
# Floquet multipliers
# -------------------
# The README reports a spectral radius of 0.95 for this gait: a deviation from it shrinks by
# about that factor per step, slowly (docs/REPRODUCTION.md finds the 20-step walk of Fig. 2
# still converging).
fig, ax = plt.subplots(figsize=(4.5, 4.5), layout="constrained")
phi = np.linspace(0, 2 * np.pi, 200)
ax.plot(np.cos(phi), np.sin(phi), "k--", lw=0.8, label="unit circle")
ax.plot(orbit.multipliers.real, orbit.multipliers.imag, "o", color="#d62728", label="multipliers")
ax.set_aspect("equal")
ax.set_xlabel("real part")
ax.set_ylabel("imaginary part")
ax.legend(loc="lower left", fontsize=8)
ax.grid(alpha=0.3)

# %%
# The hybrid zero dynamics
# ------------------------
# On the manifold where the outputs vanish, one step is a map of the pre-impact ``dq1``
# alone (the restricted map). The orbit's ``hzd`` holds its fixed point; the map itself comes
# from ``hg.analysis.HybridZeroDynamics`` of the scenario's walk problem. Its slope at the
# fixed point is the HZD's multiplier; where the curve stops, the robot falls back before the
# step ends. A full-orbit spectral radius above that multiplier means the slowest modes are the
# output loop's, not the zero dynamics'. To see more of the map, widen the grid of ``dq1``.
hzd = hg.analysis.HybridZeroDynamics.of(hg.load_scenario("paper-fig2").build().problem)
fp = orbit.hzd
print(f"HZD fixed point: dq1 {fp.pre_impact_dtheta:.4f} rad/s, step time {fp.step_time:.4f} s, "
      f"multiplier {fp.multiplier:.4f}")
dq1 = np.linspace(0.05, 3.0, 120)
fig, ax = plt.subplots(figsize=(4.8, 4.2), layout="constrained")
ax.plot(dq1, [hzd.restricted_map(v) for v in dq1], label="restricted map")
ax.plot(dq1, dq1, "k--", lw=0.8, label="identity")
ax.plot(fp.pre_impact_dtheta, fp.pre_impact_dtheta, "o", color="#d62728", label="HZD fixed point")
ax.plot(orbit.pre_dq[0], orbit.pre_dq[0], "x", color="k", label="full orbit's dq1")
ax.set_xlabel("pre-impact dq1, step k (rad/s)")
ax.set_ylabel("pre-impact dq1, step k+1 (rad/s)")
ax.legend(fontsize=8)
ax.grid(alpha=0.3)
plt.show()
