"""Hybrid zero dynamics against direct integration, and the static-balance bound."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hybridgait.analysis import HybridZeroDynamics, lambda_max, torso_refs_for_slope
from hybridgait.analysis.hzd import A, E
from hybridgait.model import ThreeLinkBiped

DEG = math.pi / 180


def paper_hzd(projection="momentum"):
    return HybridZeroDynamics(ThreeLinkBiped(slope=25 * DEG), 15 * DEG, 105 * DEG, projection)


def test_angular_momentum_rate_is_the_gravity_moment():
    plant = ThreeLinkBiped(slope=0.2)
    rng = np.random.default_rng(0)
    for _ in range(5):
        q, dq, u = rng.normal(size=3), rng.normal(size=3), rng.normal(size=2)
        ddq = plant.acceleration(q, dq, u)
        Mdot = (plant.mass_matrix(q + 1e-6 * dq) - plant.mass_matrix(q - 1e-6 * dq)) / 2e-6
        sigma_dot = A @ (plant.mass_matrix(q) @ ddq + Mdot @ dq)
        assert sigma_dot == pytest.approx(A @ plant.gravity(q), abs=1e-6)


def test_restricted_map_agrees_with_integrating_the_zero_dynamics():
    h = paper_hzd()
    dq1_minus = 1.3
    imp_sigma = h.delta * h.inertia(h.q1_ref) * dq1_minus
    dq1_plus = imp_sigma / h.inertia(-h.q1_ref)

    def f(t, y):
        return [y[1], h.zero_dynamics(y[0], y[1])]

    def hit(t, y):
        return y[0] - h.q1_ref
    hit.terminal, hit.direction = True, 1
    sol = solve_ivp(f, (0, 5), [-h.q1_ref, dq1_plus], events=hit, rtol=1e-11, atol=1e-12)
    assert sol.t_events[0].size == 1
    assert h.restricted_map(dq1_minus) == pytest.approx(sol.y_events[0][0][1], rel=1e-8)
    assert h.step_time(h.restricted_map(dq1_minus)) == pytest.approx(sol.t_events[0][0], rel=1e-7)


@pytest.mark.parametrize("projection", ["momentum", "velocity"])
def test_fixed_point_and_slope_of_the_restricted_map(projection):
    h = paper_hzd(projection)
    fp = h.fixed_point()
    assert h.restricted_map(fp.pre_impact_dq1) == pytest.approx(fp.pre_impact_dq1, rel=1e-12)
    d = 1e-5
    slope = (h.restricted_map(fp.pre_impact_dq1 + d) - h.restricted_map(fp.pre_impact_dq1 - d)) / (2 * d)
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
