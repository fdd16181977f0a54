"""Passive swing conserves energy; a constant hip torque changes it by exactly its work."""

import numpy as np
from hypothesis import given, settings
from strategies import angles, robots, vectors

from hybridgait.sim.rk import integrate
from hybridgait.sim.tableau import DOPRI5


def swing(robot, u):
    n = robot.n

    def f(t, x):
        return np.concatenate((x[n:], robot.acceleration(x[:n], x[n:], u)))
    return f


def energies(robot, seg):
    return np.array([robot.energy(y[:3], y[3:]) for y in seg.y])


def energy_scale(robot, x0):
    """Sum of the magnitudes of the kinetic and potential energies: what drift is relative to."""
    return robot.kinetic_energy(x0[:3], x0[3:]) + abs(robot.potential_energy(x0[:3])) + 1e-3


@settings(max_examples=12)
@given(robots(), angles, vectors(3, -3, 3))
def test_passive_swing_conserves_energy(robot, q0, dq0):
    x0 = np.concatenate((q0, dq0))
    status, seg = integrate(swing(robot, np.zeros(2)), DOPRI5, 0.0, x0, 1.0, 1e-10, 1e-12)
    assert status == "t_max"
    E = energies(robot, seg)
    assert np.max(np.abs(E - E[0])) <= 1e-8 * energy_scale(robot, x0)


@settings(max_examples=8)
@given(robots(), angles, vectors(3, -2, 2), vectors(2, -5, 5))
def test_constant_torque_work_equals_energy_change(robot, q0, dq0, u):
    """``dE/dt = u . phi'`` with ``phi = B^T q``, so ``E(t) - E(0) = u . B^T (q(t) - q(0))``."""
    x0 = np.concatenate((q0, dq0))
    status, seg = integrate(swing(robot, u), DOPRI5, 0.0, x0, 0.5, 1e-10, 1e-12)
    assert status == "t_max"
    E = energies(robot, seg)
    work = np.array([u @ robot.B.T @ (y[:3] - q0) for y in seg.y])
    scale = energy_scale(robot, x0) + np.max(np.abs(work))
    assert np.max(np.abs(E - E[0] - work)) <= 1e-8 * scale
