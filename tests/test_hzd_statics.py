"""Hybrid zero dynamics against direct integration, and the static-balance bound."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hybridgait.analysis import HybridZeroDynamics, lambda_max, torso_refs_for_slope
from hybridgait.control import paper_outputs
from hybridgait.model import ThreeLinkBiped, builtin_robots, load_robot

DEG = math.pi / 180


def paper_hzd(projection="momentum"):
    return HybridZeroDynamics(ThreeLinkBiped(slope=25 * DEG), paper_outputs(105 * DEG), 15 * DEG, projection)


@pytest.mark.parametrize("name", builtin_robots())
def test_angular_momentum_rate_is_the_gravity_moment(name):
    """``d/dt (1^T M q') = 1^T G`` under any torques (every robot: the torques act between links)."""
    plant = load_robot(name, slope=0.2)
    rng = np.random.default_rng(0)
    a = np.ones(plant.n)
    for _ in range(5):
        q, dq, u = rng.normal(size=plant.n), rng.normal(size=plant.n), rng.normal(size=plant.m)
        ddq = plant.acceleration(q, dq, u)
        Mdot = (plant.mass_matrix(q + 1e-6 * dq) - plant.mass_matrix(q - 1e-6 * dq)) / 2e-6
        sigma_dot = a @ (plant.mass_matrix(q) @ ddq + Mdot @ dq)
        assert sigma_dot == pytest.approx(a @ plant.gravity(q), abs=1e-6 * (1 + abs(a @ plant.gravity(q))))


def zero_dynamics(h, theta, dtheta):
    """``theta''`` on ``Z``: the full model's acceleration along ``q(theta)`` written here from
    ``a^T (M (q_theta theta'' + q_thetatheta theta'^2) + C q' - G) = 0``."""
    d = 1e-5
    q, qt = h.q(theta), h.q_theta(theta)
    qtt = (h.q_theta(theta + d) - h.q_theta(theta - d)) / (2 * d)
    dq = qt * dtheta
    M = h.plant.mass_matrix(q)
    rest = M @ qtt * dtheta ** 2 + h.plant.coriolis(q, dq) @ dq - h.plant.gravity(q)
    return float(-(h.a @ rest) / (h.a @ M @ qt))


def test_restricted_map_agrees_with_integrating_the_zero_dynamics():
    h = paper_hzd()
    dq1_minus = 1.3
    imp_sigma = h.delta * h.inertia(h.theta_minus) * dq1_minus
    dq1_plus = imp_sigma / h.inertia(h.theta_plus)

    def f(t, y):
        return [y[1], zero_dynamics(h, y[0], y[1])]

    def hit(t, y):
        return y[0] - h.theta_minus
    hit.terminal, hit.direction = True, 1
    sol = solve_ivp(f, (0, 5), [h.theta_plus, dq1_plus], events=hit, rtol=1e-11, atol=1e-12)
    assert sol.t_events[0].size == 1
    assert h.restricted_map(dq1_minus) == pytest.approx(sol.y_events[0][0][1], rel=1e-8)
    assert h.step_time(h.restricted_map(dq1_minus)) == pytest.approx(sol.t_events[0][0], rel=1e-7)


@pytest.mark.parametrize("projection", ["momentum", "velocity"])
def test_fixed_point_and_slope_of_the_restricted_map(projection):
    h = paper_hzd(projection)
    fp = h.fixed_point()
    assert h.restricted_map(fp.pre_impact_dtheta) == pytest.approx(fp.pre_impact_dtheta, rel=1e-12)
    d = 1e-5
    slope = (h.restricted_map(fp.pre_impact_dtheta + d) - h.restricted_map(fp.pre_impact_dtheta - d)) / (2 * d)
    assert slope == pytest.approx(fp.multiplier, rel=1e-6)
    assert 0 < fp.multiplier < 1


def test_impact_does_not_keep_the_zero_manifold():
    h = paper_hzd()
    assert np.max(np.abs(h.post_impact_output_rate)) > 0.1


def test_lambda_max_of_the_nominal_robot():
    assert math.degrees(lambda_max(ThreeLinkBiped())) == pytest.approx(26.74, abs=0.01)


def test_torso_refs_on_the_bound():
    robot = ThreeLinkBiped()
    k = (3 + 1 + 1) * 1.0 / (3 * 0.75)
    lo, hi = torso_refs_for_slope(robot, 25 * DEG)
    for ref in (lo, hi):
        assert math.sin(ref - 25 * DEG) / math.sin(25 * DEG) == pytest.approx(k)
    assert lo < 105 * DEG < hi
    assert torso_refs_for_slope(robot, 27 * DEG) is None
