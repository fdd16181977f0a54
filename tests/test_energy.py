"""Passive swings conserve energy, for every robot; constant torques change it by their work."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from strategies import any_robot, states, vectors


def swing(robot, u):
    n = robot.n

    def f(t, x):
        return np.concatenate((x[n:], robot.acceleration(x[:n], x[n:], u)))
    return f


def integrate(robot, u, x0, t_end):
    sol = solve_ivp(swing(robot, u), (0.0, t_end), x0, method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
    assert sol.success
    return sol.y.T


def energy_scale(robot, x0):
    """Sum of the magnitudes of the kinetic and potential energies: what drift is relative to."""
    n = robot.n
    return robot.kinetic_energy(x0[:n], x0[n:]) + abs(robot.potential_energy(x0[:n])) + 1e-3


@settings(max_examples=15)
@given(any_robot(), st.data())
def test_passive_swing_conserves_energy(robot, data):
    q0, dq0 = data.draw(states(robot.n, rate=3.0))
    x0 = np.concatenate((q0, dq0))
    n = robot.n
    E = np.array([robot.energy(x[:n], x[n:]) for x in integrate(robot, np.zeros(robot.m), x0, 0.6)])
    # DOP853 at rtol 1e-11 over 0.6 s: the worst drift of 200 examples measured 6.1e-11 of the scale
    assert np.max(np.abs(E - E[0])) <= 1e-9 * energy_scale(robot, x0)


@settings(max_examples=10)
@given(any_robot(), st.data())
def test_constant_torque_work_equals_energy_change(robot, data):
    """``dE/dt = u . phi'`` with ``phi = B^T q`` the driven joints' angles, so
    ``E(t) - E(0) = u . B^T (q(t) - q(0))``."""
    q0, dq0 = data.draw(states(robot.n, rate=2.0))
    u = data.draw(vectors(robot.m, -5, 5))
    x0 = np.concatenate((q0, dq0))
    n = robot.n
    X = integrate(robot, u, x0, 0.4)
    E = np.array([robot.energy(x[:n], x[n:]) for x in X])
    work = np.array([u @ robot.B.T @ (x[:n] - q0) for x in X])
    scale = energy_scale(robot, x0) + np.max(np.abs(work), initial=0.0)
    assert np.max(np.abs(E - E[0] - work)) <= 1e-8 * scale
