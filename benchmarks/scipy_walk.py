"""The baseline a SciPy user would write: ``solve_ivp`` with terminal events, one call per step.

Drives the NumPy closed loop of ``numpy_walker`` (the package's model, controller and impact
map in plain NumPy; the package itself has only its compiled path), with the same events as
``hybridgait.walk`` (switching surface upward, ground clearance downward) and the same impact
map, and returns the step times and pre-impact states, the quantities the benchmark compares.
"""

import numpy as np
from scipy.integrate import solve_ivp

from numpy_walker import NumpyWalker


def scipy_walk(problem, x0, steps, method, rtol, atol):
    """``(step_times, pre_impact_states, work)`` of the walk of ``problem`` (a ``WalkProblem``)
    from the swing state ``x0 = (q, q', z)``; stops early if the walker falls. The step's time
    limit and the fall height are the problem's options'.

    ``work`` sums ``solve_ivp``'s counters ``nfev``, ``njev`` and ``nlu`` over the steps.
    """
    walker = NumpyWalker(problem)

    def switching(t, x):
        return walker.switching(x)

    def ground_clearance(t, x):
        return walker.ground_clearance(x)

    switching.terminal, switching.direction = True, 1
    ground_clearance.terminal, ground_clearance.direction = True, -1
    x = np.asarray(x0, float)
    times, states, work = [], [], dict(nfev=0, njev=0, nlu=0)
    for _ in range(steps):
        sol = solve_ivp(walker.f, (0.0, walker.max_step_time), x, method=method, rtol=rtol, atol=atol,
                        events=(switching, ground_clearance))
        for key in work:
            work[key] += getattr(sol, key)
        if sol.status != 1 or len(sol.t_events[0]) == 0:
            break
        x_minus = sol.y_events[0][0]
        times.append(sol.t_events[0][0])
        states.append(x_minus)
        x = walker.impact(x_minus)
    return np.array(times), np.array(states), work
