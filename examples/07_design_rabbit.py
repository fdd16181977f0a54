"""
Designing a RABBIT gait, then walking it
========================================

``hybridgait design rabbit-walk`` finds Bezier virtual constraints for the five-link RABBIT
whose hybrid zero dynamics walk periodically at 0.75 m/s with 0.1 m of swing-foot clearance,
within the realistic profile's torque, joint-rate and friction limits, at the least integral
of squared torque per metre. Here the same steps from Python: load the design file, solve it,
look at the gait, walk the designed scenario on the full robot, and design it again by
collocation of the full dynamics.
"""

# %%
# Solve the design
# ----------------
# A design file is a scenario (the first guess) plus a ``[design]`` section
# (src/hybridgait/design/rabbit-walk.toml, docs/design.md). ``problem()`` gives the
# nonlinear program and its starting point; ``solve`` runs SciPy's SLSQP on it.
import matplotlib.pyplot as plt
import numpy as np

import hybridgait as hg
from hybridgait.design import load_design, solve
from hybridgait.viz.design_figures import designed_gait_figure
from hybridgait.viz.strip import strip_figure

spec = load_design("rabbit-walk")
design, x0 = spec.problem()
result = solve(design, x0, spec.settings["max_iterations"])
print(f"{spec.name}: {result.message} in {result.seconds:.1f} s ({result.evaluations} evaluations)")
gait = result.gait
print(f"speed {gait.speed:.4f} m/s, step length {gait.step_length:.4f} m, step time {gait.step_time:.4f} s")
print(f"peak torque {np.abs(gait.u).max():.2f} N m, "
      f"largest |F_t|/F_n {np.max(np.abs(gait.force[:, 0]) / gait.force[:, 1]):.3f}")
print(f"zero dynamics' multiplier {gait.multiplier:.4f}")

# %%
# The designed gait
# -----------------
# One step on the zero dynamics: the outputs' desired values with their Bezier control
# points, the four torques against the limit, and the swing foot's path.
scenario = hg.Scenario(spec.designed(result), spec.scenario.source)
designed_gait_figure(gait, scenario.limits(), result.outputs, title=spec.name)
plt.show()

# %%
# Walk it
# -------
# ``spec.designed`` is the scenario file ``hybridgait design`` writes: the designed outputs,
# switching angle and phase rate, started on the gait at an impact. The full robot walks it
# under the input-output linearization, on the realistic floor. To go further, walk more
# steps, take its Floquet multipliers with ``hg.analysis.find_orbit(scenario)`` (they should
# equal the zero dynamics' one), perturb it with a sweep (the built-in ``rabbit-slope``), or
# design other targets by editing ``[design]`` (``speed_mps``, ``step_length_m``,
# ``clearance_m``) in a copy of the file.
walked = hg.simulate(scenario, steps=20)
print(f"walk: {walked.headline()} (limits: {walked.limits})")
times = walked.step_times()
print(f"step times {times.min():.6f} .. {times.max():.6f} s; designed {gait.step_time:.6f} s")
print(f"largest peak torque over the walk {max(s.peak_torque.max() for s in walked.steps):.2f} N m")
strip_figure(walked, scenario.plant_model(), first_step=len(walked.steps) - 1, last_step=len(walked.steps))
plt.show()

# %%
# The same gait by collocation
# ----------------------------
# ``method = "collocation"`` (the default for design files that do not pin a method) solves the
# program over the full dynamics: Legendre-Gauss-Radau points along the step, the state,
# accelerations and torques as variables at each, IPOPT with CasADi's exact derivatives. Its
# dynamics are the simulator's kernels run on CasADi's symbols. It reaches the same gait, to
# its discretization's error (the costs agree to about 1e-6 relative).
from hybridgait.design.collocation.design import collocate

by_collocation = collocate(load_design("rabbit-walk", method="collocation"))
print(f"collocation: {by_collocation.message} in {by_collocation.seconds:.1f} s; cost "
      f"{by_collocation.cost:.4f} against {result.cost:.4f} N^2 m s on the zero dynamics")
points = by_collocation.collocation
plt.figure(figsize=(6, 3.2))
for k in range(points.u.shape[1]):
    plt.plot(points.t, points.u[:, k], ".-", ms=3, lw=0.8, label=f"u{k + 1}, collocation")
plt.xlabel("t (s)")
plt.ylabel("torque (N m)")
plt.legend(fontsize=7)
plt.tight_layout()
plt.show()
