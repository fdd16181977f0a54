"""Regularized output dynamics under the geometric PID, and the paper metric's connection.

With the nominal model equal to the plant, the controller must give the outputs exactly
``q_e'' = -Gamma q_e' - K_p eta - K_d q_e' - K_I w_I`` with ``I_e eta = sin q_e``; the metric and
connection used here come from the paper's printed forms (``paper_forms``), not from
``control.metric``.
"""

from functools import lru_cache

import numpy as np
import pytest
from hypothesis import assume, given
from strategies import angles, floats, rates, robots, vectors

from hybridgait.control import GeometricPID, paper_outputs
from hybridgait.control.metric import paper_metric_and_connection
from hybridgait.model import ThreeLinkBiped
from hybridgait.model import derivation as d
from hybridgait.model import paper_forms as pf
from hybridgait.sim.hybrid import closed_loop
from hybridgait.sim.rk import integrate
from hybridgait.sim.tableau import DOPRI5


def sample(robot, q, dq):
    p = robot.parameters
    s = {d.m: p["m"], d.M_H: p["M_H"], d.M_T: p["M_T"], d.l: p["l"], d.r: p["r"], d.g: p["g"],
         d.lam: p["slope"], d.J_L: 0.0, d.J_T: 0.0, d.q1: q[0], d.q2: q[1], d.q3: q[2],
         d.dq1: dq[0], d.dq2: dq[1], d.dq3: dq[2], d.alpha: 2 * (q[0] - q[2]), d.beta: 2 * (q[0] - q[1]),
         d.omega_e1: dq[2], d.omega_e2: dq[0] + dq[1], d.omega_1: dq[0]}
    return s


@lru_cache(maxsize=None)
def _printed():
    return pf._f(pf.I_E_PRINTED), pf._f(pf.GAMMA_E_PRINTED)


def printed_geometry(metric, robot, q, dq):
    if metric == "identity":
        return np.eye(2), np.zeros((2, 2))
    I_e, Gamma = _printed()
    s = sample(robot, q, dq)
    return I_e(s), Gamma(s)


def well_conditioned(robot, outputs, q):
    A = outputs.H @ np.linalg.solve(robot.mass_matrix(q), robot.B)
    return np.linalg.cond(A) < 1e6


@pytest.mark.parametrize("metric", ["paper", "identity"])
@given(robot=robots(), q=angles, dq=rates, z=vectors(2, -1, 1), ref=floats(-1.5, 1.5),
       gains=vectors(3, 0.5, 2000))
def test_output_acceleration_is_the_geometric_pid_law(metric, robot, q, dq, z, ref, gains):
    outputs = paper_outputs(ref)
    assume(well_conditioned(robot, outputs, q))
    kp, kd, ki = gains
    ctrl = GeometricPID(robot, outputs, kp=kp, kd=kd, ki=ki, metric=metric)
    u = ctrl.torque(q, dq, z)
    acc = outputs.H @ robot.acceleration(q, dq, u)
    e, de = outputs.error(q), outputs.error_rate(dq)
    I_e, Gamma = printed_geometry(metric, robot, q, dq)
    eta = np.linalg.solve(I_e, np.sin(e))
    terms = [-Gamma @ de, -kp * eta, -kd * de, -ki * z]
    scale = 1.0 + max(np.max(np.abs(t)) for t in terms)
    assert np.max(np.abs(acc - sum(terms))) <= 1e-8 * scale
    # the integral state obeys I_e nabla w_I = I_e eta, i.e. w_I' = eta - Gamma w_I
    assert np.allclose(ctrl.state_rate(q, dq, z), eta - Gamma @ z, rtol=1e-12, atol=1e-12)


@given(robot=robots(inertias=False), q=angles, dq=rates)
def test_metric_module_implements_the_printed_metric_and_connection(robot, q, dq):
    p = (robot.m, robot.M_H, robot.M_T, robot.l, robot.r)
    I_e, Gamma = paper_metric_and_connection(p, q, dq)
    I_ref, Gamma_ref = printed_geometry("paper", robot, q, dq)
    assert np.allclose(I_e, I_ref, rtol=1e-13, atol=0)
    assert np.allclose(Gamma, Gamma_ref, rtol=1e-12, atol=1e-12)


def test_paper_connection_is_compatible_with_i_e_along_a_closed_loop_trajectory():
    """``d/dt (w^T I_e w / 2) = w^T I_e (w' + Gamma w)`` with ``w = q_e'``, by (fourth-order) central
    differences of the dense output."""
    robot = ThreeLinkBiped(slope=np.deg2rad(25))
    outputs = paper_outputs(np.deg2rad(110))
    ctrl = GeometricPID(robot, outputs, metric="paper")
    f = closed_loop(robot, ctrl)
    x0 = np.concatenate((np.deg2rad([-15.0, 15.0, 112.0]), [1.3, -1.4, 0.5], [0.01, -0.02]))
    status, seg = integrate(f, DOPRI5, 0.0, x0, 0.4, 1e-12, 1e-13)
    assert status == "t_max"

    def kinetic(x):
        I_e, _ = printed_geometry("paper", robot, x[:3], x[3:6])
        w = outputs.error_rate(x[3:6])
        return 0.5 * w @ I_e @ w

    h = 1e-3
    worst, gamma_part = 0.0, 0.0
    for t in np.linspace(0.02, 0.38, 19):
        xmm, xm, x, xp, xpp = seg.sample(t + h * np.arange(-2, 3))
        lhs = (kinetic(xmm) - 8 * kinetic(xm) + 8 * kinetic(xp) - kinetic(xpp)) / (12 * h)
        q, dq, z = x[:3], x[3:6], x[6:]
        w = outputs.error_rate(dq)
        w_dot = outputs.H @ robot.acceleration(q, dq, ctrl.torque(q, dq, z))
        I_e, Gamma = printed_geometry("paper", robot, q, dq)
        rhs = w @ I_e @ (w_dot + Gamma @ w)
        scale = abs(w @ I_e @ w_dot) + abs(w @ I_e @ Gamma @ w)
        worst = max(worst, abs(lhs - rhs) / scale)
        gamma_part = max(gamma_part, abs(w @ I_e @ Gamma @ w) / scale)
    assert worst < 1e-6
    assert gamma_part > 1e-2   # the connection term matters here: without it the identity fails
