"""
Slopes the controller does not know
===================================

The paper's claim: the geometric controllers (PID and PD) walk the three-link robot up
inclinations they do not know over a far wider range than the finite-time controller of
Grizzle et al. (2001). Each controller here believes the slope is 25 deg
(``controller.slope_deg``) while the true slope (``terrain.slope_deg``) varies; the true torso
is 50 % heavier than the model's (scenario ``paper-fig4``). Each walk is tried on the paper's
ideal model and under the ``realistic`` profile (floor friction 0.6, the swing foot at most
1 mm into the floor, torque and speed limits).
"""

# %%
# Many walks at once
# ------------------
# ``Scenario.with_overrides`` changes any ``section.key`` of a scenario; ``hg.simulate_batch``
# walks a list of scenarios in parallel, returning one summary per walker (outcome, steps
# completed, ...). The walkers of a batch share the controller kind, so there is one batch
# per controller. For a finer study use a 1 deg grid or a wider range of slopes, and more
# steps (``simulate_batch(scenarios, steps=100)``).
from collections import Counter

import numpy as np
import matplotlib.pyplot as plt

import hybridgait as hg

base = hg.load_scenario("paper-fig4")
slopes = np.arange(-20.0, 40.1, 2.5)                    # true slopes, deg
controllers = ["geometric-pid", "geometric-pd", "finite-time"]
profiles = ["ideal", "realistic"]
runs = {}
for kind in controllers:
    scenarios = [base.with_overrides({"controller.kind": kind, "controller.slope_deg": 25.0,
                                      "terrain.slope_deg": float(s), "limits.profile": p})
                 for p in profiles for s in slopes]
    batch = hg.simulate_batch(scenarios)
    for i, p in enumerate(profiles):
        part = slice(i * slopes.size, (i + 1) * slopes.size)
        runs[kind, p] = (batch.outcome_names[part], batch.steps_completed[part], batch.end_time[part])

for (kind, p), (names, done, end) in runs.items():
    walked = np.array(names) == "completed"
    span = f"{slopes[walked].min():g} .. {slopes[walked].max():g} deg" if walked.any() else "none"
    ends = f", the others end by t = {end[~walked].max():.2f} s" if not walked.all() else ""
    print(f"{kind:14s} {p:9s} walks {walked.sum()}/{slopes.size} slopes ({span}){ends}; {dict(Counter(names))}")

# %%
# Outcomes against the true slope
# -------------------------------
# Each point is one walk: the steps it completed (of 30) against the true slope, coloured by
# how it ended. The dashed line is the slope the controllers assume. A fall, a slip or an
# impact that would pull on the floor (``negative_normal_impulse``) is an outcome, not an error.
# Look at the finite-time controller at 25 deg, the slope it assumes: only the torso's mass is
# wrong there. On the realistic floor, note when the walks end (printed above); example 4
# looks at the stance foot's forces.
labels = sorted({n for names, *_ in runs.values() for n in names})
colour = dict(zip(labels, plt.cm.tab10.colors))
fig, axes = plt.subplots(len(controllers), len(profiles), figsize=(8, 7), sharex=True, sharey=True,
                         layout="constrained")
for ax, (kind, p) in zip(axes.flat, [(k, p) for k in controllers for p in profiles]):
    names, done, _ = runs[kind, p]
    ax.scatter(slopes, done, c=[colour[n] for n in names], s=18)
    ax.axvline(25.0, color="0.5", ls="--", lw=0.8)
    ax.set_title(f"{kind}, {p}", fontsize=9)
    ax.grid(alpha=0.3)
for ax in axes[-1]:
    ax.set_xlabel("true slope (deg)")
for ax in axes[:, 0]:
    ax.set_ylabel("steps completed")
fig.legend(handles=[plt.Line2D([], [], ls="", marker="o", color=colour[n], label=n) for n in labels],
           loc="outside lower center", ncol=len(labels), fontsize=8)
plt.show()
