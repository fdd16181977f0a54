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

from scipy.integrate import solve_ivp

from hybridgait.control import GeometricPID, paper_outputs
from hybridgait.control.regularization import regularize_into
from hybridgait.model import ThreeLinkBiped
from hybridgait.model import derivation as d
from hybridgait.model import paper_forms as pf
from hybridgait.model.kernels import differences_into, trig_into


def sample(robot, q, dq):
    p = robot.parameters
    s = {d.m: p["m"], d.M_H: p["M_H"], d.M_T: p["M_T"], d.l: p["l"], d.r: p["r"], d.g: robot.g,
         d.lam: robot.slope, d.J_L: 0.0, d.J_T: 0.0, d.q1: q[0], d.q2: q[1], d.q3: q[2],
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
    A = outputs.H0 @ np.linalg.solve(robot.mass_matrix(q), robot.B)
    return np.linalg.cond(A) < 1e6


def torque(ctrl, q, dq, z):
    """The regularized torque of ``ctrl`` (the compiled law, then ``regularize_into`` on its
    nominal model), as the walk computes it."""
    v, dz = ctrl.desired_acceleration(q, dq, z)
    y, dy, Jy, bias = ctrl.outputs.evaluate(q, dq)
    n, m, p = ctrl.nominal.n, ctrl.nominal.m, ctrl.outputs.p
    s, c, cd, sd = np.empty(n), np.empty(n), np.empty((n, n)), np.empty((n, n))
    trig_into(q, s, c)
    differences_into(s, c, cd, sd)
    u = np.empty(m)
    regularize_into(ctrl.nominal.row, s, c, cd, sd, np.asarray(dq, float), Jy, bias, v, u,
                    np.empty((n, n)), np.empty(n, np.int64), np.empty(n), np.empty((m, n)), np.empty((p, m)),
                    np.empty(p, np.int64))
    return u, dz


@pytest.mark.parametrize("metric", ["paper", "identity"])
@given(robot=robots(), q=angles, dq=rates, z=vectors(2, -1, 1), ref=floats(-1.5, 1.5),
       gains=vectors(3, 0.5, 2000))
def test_output_acceleration_is_the_geometric_pid_law(metric, robot, q, dq, z, ref, gains):
    outputs = paper_outputs(ref)
    assume(well_conditioned(robot, outputs, q))
    kp, kd, ki = gains
    ctrl = GeometricPID(robot, outputs, kp=kp, kd=kd, ki=ki, metric=metric)
    u, dz = torque(ctrl, q, dq, z)
    acc = outputs.H0 @ robot.acceleration(q, dq, u)
    e, de = outputs.error(q), outputs.error_rate(q, dq)
    I_e, Gamma = printed_geometry(metric, robot, q, dq)
    eta = np.linalg.solve(I_e, np.sin(e))
    terms = [-Gamma @ de, -kp * eta, -kd * de, -ki * z]
    scale = 1.0 + max(np.max(np.abs(t)) for t in terms)
    assert np.max(np.abs(acc - sum(terms))) <= 1e-8 * scale
    # the integral state obeys I_e nabla w_I = I_e eta, i.e. w_I' = eta - Gamma w_I
    assert np.allclose(dz, eta - Gamma @ z, rtol=1e-12, atol=1e-12)


@given(robot=robots(inertias=False), q=angles, dq=rates)
def test_the_configuration_error_is_the_printed_metrics(robot, q, dq):
    """``eta = I_e^{-1} sin q_e`` of the compiled law against the paper's printed ``I_e``."""
    outputs = paper_outputs(0.3)
    ctrl = GeometricPID(robot, outputs, metric="paper")
    I_ref, _ = printed_geometry("paper", robot, q, dq)
    eta = ctrl.configuration_error(q, dq)
    assert np.allclose(I_ref @ eta, np.sin(outputs.error(q)), rtol=1e-12, atol=1e-14)


def test_the_papers_metric_is_refused_where_it_is_not_defined():
    from hybridgait.control import VirtualConstraints
    from hybridgait.model import load_robot

    rabbit = load_robot("rabbit")
    outputs = VirtualConstraints(np.eye(5)[1:], np.eye(5)[0], "constant", np.zeros((4, 1)))
    with pytest.raises(ValueError, match="identity"):
        GeometricPID(rabbit, outputs, metric="paper")
    assert GeometricPID(rabbit, outputs, metric="identity").n_states == 4


def test_paper_connection_is_compatible_with_i_e_along_a_closed_loop_trajectory():
    """``d/dt (w^T I_e w / 2) = w^T I_e (w' + Gamma w)`` with ``w = q_e'`` at states of a closed-loop
    trajectory. The left side by the chain rule along the vector field, exactly:
    ``w^T I_e w' + w^T (dI_e/dalpha alpha' + dI_e/dbeta beta') w / 2`` with the derivatives of the
    printed ``I_e`` taken by sympy (no differences: the identity holds to rounding, 2e-16 relative
    measured; 1e-12 asked)."""
    robot = ThreeLinkBiped(slope=np.deg2rad(25))
    outputs = paper_outputs(np.deg2rad(110))
    ctrl = GeometricPID(robot, outputs, metric="paper")

    def f(t, x):
        q, dq, z = x[:3], x[3:6], x[6:]
        u, dz = torque(ctrl, q, dq, z)
        return np.concatenate((dq, robot.acceleration(q, dq, u), dz))

    x0 = np.concatenate((np.deg2rad([-15.0, 15.0, 112.0]), [1.3, -1.4, 0.5], [0.01, -0.02]))
    seg = solve_ivp(f, (0.0, 0.4), x0, method="DOP853", rtol=1e-10, atol=1e-11, dense_output=True)
    assert seg.success
    dI_dalpha, dI_dbeta = pf._f(pf.I_E_PRINTED.diff(pf.a)), pf._f(pf.I_E_PRINTED.diff(pf.b))
    worst, gamma_part = 0.0, 0.0
    for t in np.linspace(0.02, 0.38, 19):
        x = seg.sol(t)
        q, dq, z = x[:3], x[3:6], x[6:]
        w = outputs.error_rate(q, dq)
        w_dot = outputs.H0 @ robot.acceleration(q, dq, torque(ctrl, q, dq, z)[0])
        I_e, Gamma = printed_geometry("paper", robot, q, dq)
        s = sample(robot, q, dq)
        dI = dI_dalpha(s) * 2 * (dq[0] - dq[2]) + dI_dbeta(s) * 2 * (dq[0] - dq[1])   # alpha = 2(q1 - q3), beta = 2(q1 - q2)
        lhs = w @ I_e @ w_dot + 0.5 * w @ dI @ w
        rhs = w @ I_e @ (w_dot + Gamma @ w)
        scale = abs(w @ I_e @ w_dot) + abs(w @ I_e @ Gamma @ w)
        worst = max(worst, abs(lhs - rhs) / scale)
        gamma_part = max(gamma_part, abs(w @ I_e @ Gamma @ w) / scale)
    assert worst < 1e-12
    assert gamma_part > 1e-2   # the connection term matters here: without it the identity fails
