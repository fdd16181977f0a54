"""The passive compass gait: its period-one orbit and multipliers from ``find_orbit`` against an
independent computation here (the sympy model of ``tests/symbolic.py``, SciPy's DOP853 with its
own event location, its own impact solve, ``scipy.optimize.fsolve``)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

import symbolic as sym
from hybridgait import load_scenario, simulate
from hybridgait.analysis import find_orbit


def independent_step(robot, alpha, dq, min_step=0.05):
    """One step from the symmetric pre-impact state ``q = (alpha, -alpha)`` with rates ``dq``:
    impact, swing to the next foot contact; returns ``(alpha', dq', step time)``."""
    q_minus = np.array([alpha, -alpha])
    dq_plus, _, _ = sym.impact(robot, q_minus, dq)
    x0 = np.concatenate((q_minus[::-1], dq_plus[::-1]))     # relabel: the legs swap

    def f(t, x):
        q, v = x[:2], x[2:]
        M = sym.evaluate_at(robot, "M", q, v)
        rhs = sym.evaluate_at(robot, "G", q, v) - sym.evaluate_at(robot, "bias", q, v)
        return np.concatenate((v, np.linalg.solve(M, rhs)))

    def contact(t, x):
        foot = sym.evaluate_at(robot, "foot", x[:2])
        return max(foot[1], min_step - foot[0])
    contact.terminal, contact.direction = True, -1.0
    sol = solve_ivp(f, (0, 3.0), x0, method="DOP853", rtol=1e-12, atol=1e-12, events=contact)
    x = sol.y_events[0][0]
    return x[0], x[2:], sol.t_events[0][0]


def test_the_passive_gait_equals_an_independent_computation():
    robot = load_scenario("compass-gait").plant_model()

    def residual(v):
        a, dq, _ = independent_step(robot, v[0], v[1:])
        return np.concatenate(([a - v[0]], dq - v[1:]))
    guess = np.concatenate(([np.radians(15.53)], [1.494, 1.806]))
    star = fsolve(residual, guess, xtol=1e-12)
    step_time = independent_step(robot, star[0], star[1:])[2]
    # the restricted map's Jacobian by central differences: the Floquet multipliers
    h = 1e-6
    J = np.column_stack([(residual(star + h * e) - residual(star - h * e)) / (2 * h) for e in np.eye(3)]) + np.eye(3)
    mu_ref = np.sort_complex(np.linalg.eigvals(J))

    orbit = find_orbit("compass-gait")
    assert orbit.converged and orbit.stable
    np.testing.assert_allclose(orbit.pre_q, [star[0], -star[0]], atol=1e-9)
    np.testing.assert_allclose(orbit.pre_dq, star[1:], atol=1e-8)
    assert orbit.step_time == pytest.approx(step_time, abs=1e-9)
    assert orbit.multipliers.size == 3
    np.testing.assert_allclose(np.sort_complex(orbit.multipliers), mu_ref, atol=1e-5)


def test_the_compass_gait_walks_its_thirty_steps_unchanged():
    r = simulate("compass-gait", trajectory=False)
    assert r.outcome == "completed" and r.steps_completed == 30
    times = r.step_times()
    assert np.ptp(times[-10:]) < 1e-6
    assert all(s.peak_torque.size == 0 and s.output_error.size == 0 for s in r.steps)
    # scuffing is ignored (as in Drake): the swing foot dips below the surface, behind the stance foot
    assert -0.01 < r.steps[-1].min_swing_foot_height < 0
