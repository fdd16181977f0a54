"""Virtual constraints: polynomial and Bezier outputs and their derivatives, the zero-dynamics
manifold, impact invariance, and the Westervelt et al. book's three-link outputs as printed."""

import math

import numpy as np
import pytest
from hypothesis import given
from strategies import floats, vectors

from hybridgait import load_scenario
from hybridgait.control import VirtualConstraints, impact_invariant
from hybridgait.model import load_robot

A_BOOK = [0.512, 0.073, 0.035, -0.819, -2.27, 3.26, 3.11, 1.89]
TH1D = math.pi / 8


def finite_difference(f, x, h=1e-6):
    return (f(x + h) - f(x - h)) / (2 * h)


def random_outputs(kind, rng, n=5, p=4):
    H0 = rng.normal(size=(p, n))
    c = rng.normal(size=n)
    a = rng.normal(size=(p, 6))
    return VirtualConstraints(H0, c, kind, a, theta_plus=-0.3, theta_minus=0.4)


@pytest.mark.parametrize("kind", ["polynomial", "bezier"])
def test_the_derivatives_are_those_of_y_along_a_motion(kind):
    """``y' = d/dt y(q(t))`` and ``y'' = J_y q'' + b`` on the motion ``q(t) = q0 + v t + w t^2 / 2``."""
    rng = np.random.default_rng(3)
    out = random_outputs(kind, rng)
    q0, v, w = rng.normal(size=5) * 0.3, rng.normal(size=5), rng.normal(size=5)
    q = lambda t: q0 + v * t + w * t * t / 2          # noqa: E731
    dq = lambda t: v + w * t                           # noqa: E731
    for t in (0.0, 0.1, 0.37):
        y, dy, Jy, bias = out.evaluate(q(t), dq(t))
        assert np.allclose(dy, finite_difference(lambda s: out.error(q(s)), t), atol=1e-7)
        ddy = finite_difference(lambda s: out.evaluate(q(s), dq(s))[1], t)
        assert np.allclose(ddy, Jy @ w + bias, atol=1e-6)


@given(vectors(6, -2, 2), floats(-0.3, 0.4))
def test_the_bezier_curve_passes_through_its_end_points(alpha, theta):
    out = VirtualConstraints(np.ones((1, 2)), [1.0, 0.0], "bezier", [alpha], theta_plus=-0.3, theta_minus=0.4)
    h_start, h_end = out.desired(-0.3)[0][0], out.desired(0.4)[0][0]
    assert h_start == pytest.approx(alpha[0]) and h_end == pytest.approx(alpha[-1])
    # the end slopes: M (alpha_1 - alpha_0) / (theta- - theta+) and M (alpha_M - alpha_{M-1}) / (...)
    M, span = 5, 0.7
    assert out.desired(-0.3)[1][0] == pytest.approx(M * (alpha[1] - alpha[0]) / span)
    assert out.desired(0.4)[1][0] == pytest.approx(M * (alpha[5] - alpha[4]) / span)
    assert min(alpha) - 1e-12 <= out.desired(theta)[0][0] <= max(alpha) + 1e-12   # convex hull


def test_the_zero_dynamics_state_zeroes_the_outputs():
    rng = np.random.default_rng(4)
    out = random_outputs("bezier", rng)
    q, dq = out.zero_dynamics_state(0.1, 1.3)
    y, dy, _, _ = out.evaluate(q, dq)
    assert np.allclose(y, 0, atol=1e-12) and np.allclose(dy, 0, atol=1e-12)
    assert out.phase @ q == pytest.approx(0.1) and out.phase @ dq == pytest.approx(1.3)


def test_impact_invariant_bezier_outputs_keep_the_walker_on_z():
    """Fix ``alpha_0, alpha_1`` from ``alpha_M, alpha_{M-1}`` through the impact: a pre-impact
    state on ``Z`` then lands on ``Z`` (Westervelt et al. 2007, Theorem 6.5), whatever ``theta'-``."""
    rabbit = load_robot("rabbit")
    H0 = np.array(rabbit.description["outputs"]["H0"], float)
    phase = np.array(rabbit.description["outputs"]["phase"], float)
    rng = np.random.default_rng(5)
    alpha = np.array([[3.4, 3.6, 3.5, 3.3, 3.2, 3.3], [3.0, 2.9, 3.1, 3.3, 3.4, 3.5],
                      [0.3, 0.4, 0.6, 0.5, 0.3, 0.2], [0.3, 0.6, 0.9, 0.8, 0.5, 0.2]]) + 0.01 * rng.normal(size=(4, 6))
    alpha[:, -1] = [3.3, 3.6, 0.2, 0.15]
    out = impact_invariant(VirtualConstraints(H0, phase, "bezier", alpha, -0.2, 0.2), rabbit)
    for dtheta in (0.8, 1.6):
        q, dq = out.zero_dynamics_state(out.theta_minus, dtheta)
        q_plus, dq_plus, _ = rabbit.impact(q, dq)
        y, dy, _, _ = out.evaluate(q_plus, dq_plus)
        assert np.allclose(y, 0, atol=1e-10) and np.allclose(dy, 0, atol=1e-9)
        assert out.phase @ q_plus == pytest.approx(out.theta_plus)


# -- the book's example (dynamics_three_link.m, sigma_three_link.m) ------------------------------

def book_H_LfH_dLfH(x, a):
    """The book's outputs, their Lie derivative and its gradient, as printed."""
    th1, th2, th3, dth1, dth2, dth3 = x
    a01, a11, a21, a31, a02, a12, a22, a32 = a
    th1d = TH1D
    H = np.array([th3 - a01 - a11 * th1 - a21 * th1**2 - a31 * th1**3,
                  th2 + th1 - (a02 + a12 * th1 + a22 * th1**2 + a32 * th1**3) * (th1 - th1d) * (th1 + th1d)])
    P = a02 + a12 * th1 + a22 * th1**2 + a32 * th1**3
    dP = a12 + 2 * a22 * th1 + 3 * a32 * th1**2
    k = 1 - dP * (th1 - th1d) * (th1 + th1d) - P * (th1 + th1d) - P * (th1 - th1d)
    LfH = np.array([(-a11 - 2 * a21 * th1 - 3 * a31 * th1**2) * dth1 + dth3, k * dth1 + dth2])
    dLfH = np.zeros((2, 6))
    dLfH[0, 0] = (-2 * a21 - 6 * a31 * th1) * dth1
    dLfH[0, 3], dLfH[0, 5] = -a11 - 2 * a21 * th1 - 3 * a31 * th1**2, 1.0
    dLfH[1, 0] = (-(2 * a22 + 6 * a32 * th1) * (th1 - th1d) * (th1 + th1d) - 2 * dP * (th1 + th1d)
                  - 2 * dP * (th1 - th1d) - 2 * P) * dth1
    dLfH[1, 3], dLfH[1, 4] = k, 1.0
    return H, LfH, dLfH


@given(vectors(3, -0.6, 0.6), vectors(3, -3, 3))
def test_the_book_scenarios_outputs_are_the_books(q, dq):
    outputs = load_scenario("book-three-link").controller().outputs
    y, dy, Jy, bias = outputs.evaluate(q, dq)
    H, LfH, dLfH = book_H_LfH_dLfH(np.concatenate((q, dq)), A_BOOK)
    assert np.allclose(y, H, atol=1e-12)
    assert np.allclose(dy, LfH, atol=1e-11)
    assert np.allclose(Jy, dLfH[:, 3:], atol=1e-11)           # d(y')/d(q') = J_y
    assert np.allclose(bias, dLfH[:, :3] @ dq, atol=1e-10)   # y'' = J_y q'' + d(y')/dq q'


def test_the_book_scenario_starts_where_the_book_does():
    """``sigma_three_link(1.55, a)``: on the zero dynamics at ``q1 = pi/8``, ``dq1 = 1.55``."""
    a01, a11, a21, a31, a02, a12, a22, a32 = A_BOOK
    th1, th1d, dth1 = TH1D, TH1D, 1.55
    th3 = a01 + a11 * th1 + a21 * th1**2 + a31 * th1**3
    dth2 = -(1 - 3 * a12 * th1**2 + a12 * th1d**2 - 4 * a22 * th1**3 + 2 * a22 * th1 * th1d**2 - 5 * a32 * th1**4
             + 3 * a32 * th1**2 * th1d**2 - 2 * a02 * th1) * dth1
    dth3 = (a11 + 2 * a21 * th1 + 3 * a31 * th1**2) * dth1
    setup = load_scenario("book-three-link").build()
    assert setup.phase == "pre-impact"
    np.testing.assert_allclose(setup.q0, [th1, -th1, th3], atol=1e-14)
    np.testing.assert_allclose(setup.dq0, [dth1, dth2, dth3], atol=1e-12)
