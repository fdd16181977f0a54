"""The rimless wheel against its closed form (McGeer 1990; Tedrake's Underactuated Robotics, ch. 4).

Between impacts the wheel (all its mass ``M`` at the hub, spokes of length ``L``, half the angle
between spokes ``alpha = pi / N``) is an inverted pendulum on its stance spoke: with ``theta``
the spoke's angle from the slope normal and the slope ``lam`` (uphill positive), the hub is
``L cos(theta - lam)`` above the contact, so energy gives ``omega(theta)^2 = omega+^2 + 2 g / L
(cos(-alpha - lam) - cos(theta - lam))`` from ``theta = -alpha``. The next spoke strikes at
``theta = alpha``; the hub's velocity keeps its component across the new spoke: ``omega+ =
cos(2 alpha) omega-``. With ``d = omega-^2 - omega+^2 = 2 g / L (cos(alpha + lam) - cos(alpha -
lam))`` its fixed point is ``omega+^2 = c^2 d / (1 - c^2)``, ``c = cos 2 alpha``, and its
multiplier ``c^2`` (``d omega+' / d omega+ = c omega+ / omega- = c^2`` there). The step time is
the quadrature of ``1 / omega``.

Error budget: the walks run at ``rtol = 1e-11`` (Dopri5, events to 1e-12 s), two orders below
the 1e-9 compared to; the quadrature is good to 1e-13.
"""

import json
import math

import numpy as np
from scipy.integrate import quad

from hybridgait import load_scenario
from hybridgait.analysis.orbit import find_orbit
from hybridgait.cli import main
from hybridgait.simulate import simulate

G, L, N, SLOPE = 9.81, 1.0, 8, math.radians(-8.0)
ALPHA = math.pi / N
C = math.cos(2 * ALPHA)
DROP = 2 * G / L * (math.cos(-ALPHA - SLOPE) - math.cos(ALPHA - SLOPE))   # omega-^2 - omega+^2
TIGHT = {"simulation.rtol": 1e-11, "simulation.atol": 1e-12, "simulation.method": "dopri5"}


def step_time(omega_plus):
    def rate(theta):
        return math.sqrt(omega_plus**2 + 2 * G / L * (math.cos(-ALPHA - SLOPE) - math.cos(theta - SLOPE)))
    return quad(lambda th: 1.0 / rate(th), -ALPHA, ALPHA, epsabs=1e-14, epsrel=1e-14)[0]


def test_the_simulated_wheel_follows_the_closed_form_step_by_step():
    result = simulate(load_scenario("rimless-wheel").with_overrides(TIGHT), trajectory=False)
    assert result.outcome == "completed"
    steps = result.steps
    omega_plus = 1.5                                   # the scenario's start: theta = -alpha
    for k in range(len(steps)):
        omega_minus = math.sqrt(omega_plus**2 + DROP)
        assert abs(steps.step_time[k] - step_time(omega_plus)) < 1e-9
        assert abs(steps.pre_q[k, 0] - ALPHA) < 1e-9
        assert abs(steps.pre_dq[k, 0] - omega_minus) < 1e-9
        omega_plus = C * omega_minus
        assert abs(steps.post_q[k, 0] + ALPHA) < 1e-9
        assert abs(steps.post_dq[k, 0] - omega_plus) < 1e-9
        assert abs(steps.step_length[k] - 2 * L * math.sin(ALPHA)) < 1e-9


def test_the_wheel_s_fixed_point_and_multiplier_are_the_closed_form_s():
    omega_plus = math.sqrt(C**2 * DROP / (1 - C**2))
    omega_minus = omega_plus / C
    orbit = find_orbit(load_scenario("rimless-wheel"))
    assert orbit.converged
    assert abs(orbit.pre_q[0] - ALPHA) < 1e-9
    assert abs(orbit.pre_dq[0] - omega_minus) < 1e-9
    assert abs(orbit.step_time - step_time(omega_plus)) < 1e-9
    assert len(orbit.multipliers) == 1 and abs(orbit.multipliers[0] - C**2) < 1e-9


def test_the_command_line_reports_the_closed_form(capsys):
    assert main(["orbit", "rimless-wheel", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    omega_plus = math.sqrt(C**2 * DROP / (1 - C**2))
    assert abs(out["step_time"] - step_time(omega_plus)) < 1e-9
    assert abs(out["multipliers"][0]["re"] - C**2) < 1e-9
    assert main(["simulate", "rimless-wheel", "--json", "--steps", "3"]) == 0
    walk = json.loads(capsys.readouterr().out)
    assert [d["name"] for d in walk["steps"][0]["domains"]] == ["spoke_support"]
    assert walk["steps"][0]["domains"][0]["transition"] == "spoke_strike"


def test_the_impact_keeps_the_hub_velocity_across_the_new_spoke():
    """The impact map alone, at any pre-impact rate: the hub's velocity after it is its velocity
    before, less the part along the new spoke (which the ground's impulse removes)."""
    robot = load_scenario("rimless-wheel").plant_model()
    for omega in (0.3, 1.0, 4.0):
        q_plus, dq_plus, impulse = robot.impact(np.array([ALPHA]), np.array([omega]))
        assert abs(q_plus[0] + ALPHA) < 1e-15
        assert abs(dq_plus[0] - C * omega) < 1e-12
        assert impulse[1] > 0
