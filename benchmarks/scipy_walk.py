"""The baseline a SciPy user would write: ``solve_ivp`` with terminal events, one call per step.

Drives the same closed loop (``hybridgait.sim.closed_loop``), the same events (switching
surface upward, ground clearance downward) and the same impact map as ``hybridgait.sim.walk``,
and returns the step times and pre-impact states, the quantities the benchmark compares.
"""

import numpy as np
from scipy.integrate import solve_ivp

from hybridgait.model import impact_map
from hybridgait.sim import closed_loop


def scipy_walk(plant, controller, switch_angle, x0, steps, method, rtol, atol,
               max_step_time=5.0, fall_hip_height=0.5):
    """``(step_times, pre_impact_states, n_rhs_evaluations)``; stops early if the walker falls."""
    n = plant.n
    f = closed_loop(plant, controller)

    def switching(t, x):
        return x[0] - switch_angle

    def ground_clearance(t, x):
        q = x[:n]
        return min(float(plant.hip @ np.cos(q)) - fall_hip_height, float(np.min(plant.coefficients @ np.cos(q))))

    switching.terminal, switching.direction = True, 1
    ground_clearance.terminal, ground_clearance.direction = True, -1
    x = np.asarray(x0, float)
    times, states, nfev = [], [], 0
    for _ in range(steps):
        sol = solve_ivp(f, (0.0, max_step_time), x, method=method, rtol=rtol, atol=atol,
                        events=(switching, ground_clearance))
        nfev += sol.nfev
        if sol.status != 1 or len(sol.t_events[0]) == 0:
            break
        x_minus = sol.y_events[0][0]
        imp = impact_map(plant, x_minus[:n], x_minus[n:2 * n])
        times.append(sol.t_events[0][0])
        states.append(x_minus)
        x = np.concatenate((imp.q, imp.dq, controller.states_after_impact(x_minus[2 * n:])))
    return np.array(times), np.array(states), nfev
