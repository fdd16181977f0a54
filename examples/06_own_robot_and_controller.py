"""
Your own robot and your own controller
======================================

A robot is a TOML file and a controller is a few lines of Python: neither needs a change to
the package. Here a variant of the built-in ``three-link`` walker (with Grizzle et al.'s
masses) whose legs and torso are uniform rods instead of point masses walks on level ground,
first under the built-in input-output linearization, then under a critically damped law
written in this script.
"""

# %%
# A robot file and a scenario that names it
# -----------------------------------------
# The format is in docs/robots.md ("A robot file"). The scenario names the robot by a path
# relative to its own folder. Both are written into a temporary folder.
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from numba import njit

import hybridgait as hg
from hybridgait.control import LAW_SIGNATURE, Controller, Parameter
from hybridgait.sim import walk
from hybridgait.viz.strip import strip_figure

ROBOT = """name = "rod-walker"
description = "the three-link walker with uniform rods for legs and torso"
parameters = {m = 5.0, M_H = 15.0, M_T = 10.0, l = 0.5, r = 1.0}   # kg, m
hip = {mass = "M_H"}
[[leg]]
name = "leg"
length = "r"
mass = "m"
com = "r / 2"                  # from the hip
inertia = "m * r**2 / 12"      # about the centre of mass
[[body]]
name = "torso"
length = "l"
mass = "M_T"
com = "l / 2"
inertia = "M_T * l**2 / 12"
[[actuator]]
name = "hip"
between = ["leg", "torso"]
[outputs]
H0 = [[0, 0, 1], [1, 1, 0]]    # y = (torso angle - reference, q1 + q2)
phase = [1, 0, 0]
"""
SCENARIO = """name = "rod-walk"
robot = {name = "robots/rod-walker.toml"}
controller = {kind = "io-linearization", kp = 400.0, kd = 40.0}
outputs = {torso_ref_deg = 30.0}
gait = {switch_deg = 15.0}
initial = {phase = "pre-impact", q_deg = [15.0, -15.0, 30.0], dq = [1.5, -1.5, 0.0]}
"""
with tempfile.TemporaryDirectory() as folder:
    (Path(folder) / "robots").mkdir()
    (Path(folder) / "robots" / "rod-walker.toml").write_text(ROBOT)
    (Path(folder) / "rod-walk.toml").write_text(SCENARIO)
    print(hg.load_robot(Path(folder) / "robots" / "rod-walker.toml"))
    scenario = hg.load_scenario(Path(folder) / "rod-walk.toml")
    setup = scenario.build()
    reference = hg.simulate(scenario)
print("io-linearization:", reference.headline(), f"final step time {reference.step_times()[-1]:.4f} s")

# %%
# A controller in a few lines
# ---------------------------
# The law writes the desired output acceleration ``v = y''``; the walk turns it into torques
# on the controller's model. ``cache=True`` works from a script too, but writes numba's
# cache beside it (here into the repository's examples/ folder); this law compiles in a
# fraction of a second, so it is not cached.
@njit(LAW_SIGNATURE, cache=False, _nrt=False)
def critically_damped(params, q, dq, s, c, y, dy, z, v, dz, work):
    w = params[0]
    for i in range(y.size):
        v[i] = -w * w * y[i] - 2.0 * w * dy[i]


class CriticallyDamped(Controller):
    kind = "critically-damped"
    PARAMETERS = {"omega": Parameter(20.0, "positive", "natural frequency, 1/s")}
    law = critically_damped

    def pack(self):
        return np.array([self.omega])


# %%
# Walk it
# -------
# ``omega = 20`` is the same law as ``kp = 400, kd = 40`` above, so its steps should agree;
# ``omega = 8`` is a softer loop. To scale up, sweep ``omega`` over many walkers with
# ``hybridgait.sim.batch.walk_batch``, or register the class in ``control.CONTROLLERS`` to
# use it from scenario and sweep files.
p, walks = setup.problem, {}
for omega in (20.0, 8.0):
    ours = p.replace(controller=CriticallyDamped(p.controller.nominal, p.controller.outputs, omega=omega))
    walks[omega] = walk(ours, setup.q0, setup.dq0, 30, phase=setup.phase, name=f"omega = {omega:g}/s")
    print(f"omega = {omega:g}/s:", walks[omega].headline())
same = max(abs(a.step_time - b.step_time) for a, b in zip(walks[20.0].steps, reference.steps))
print(f"omega = 20 against kp = 400, kd = 40: largest step-time difference {same:.2e} s")

# %%
# The outputs ``y`` against time under both loops (each impact kicks them off zero), and the
# stiffer loop's last three steps as a stick figure (``hybridgait.viz.strip``).

fig, axes = plt.subplots(2, 1, figsize=(7, 4.5), sharex=True, constrained_layout=True)
for omega, result in walks.items():
    y = p.controller.outputs.along(result.trajectory.q, result.trajectory.dq)[0]
    for ax, series in zip(axes, y.T):
        ax.plot(result.trajectory.t, np.degrees(series), lw=0.9, label=f"{result.scenario}: {result.outcome}")
for ax, name in zip(axes, p.controller.outputs.labels()):
    ax.set_ylabel(f"{name} (deg)")
    ax.grid(alpha=0.3)
axes[0].legend(fontsize=8)
axes[1].set_xlabel("time (s)")
strip_figure(walks[20.0], setup.plant, first_step=28, last_step=30)
plt.show()
