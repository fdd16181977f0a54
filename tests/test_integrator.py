"""The Dormand-Prince tableau, its order conditions, the integrator against SciPy, event location."""

import numpy as np
import pytest
from scipy.integrate import RK45, solve_ivp

from hybridgait.sim.rk import integrate, locate_root
from hybridgait.sim.tableau import DOPRI5


@pytest.mark.parametrize("name", ["C", "A", "B", "E", "P"])
def test_tableau_equals_scipys_rk45(name):
    assert np.array_equal(getattr(DOPRI5, name), getattr(RK45, name))


def test_orders_equal_scipys():
    assert (DOPRI5.order, DOPRI5.error_order) == (RK45.order, RK45.error_estimator_order)


# Butcher's order conditions: sum_i b_i Phi_i(tree) = 1 / gamma(tree), trees up to order 5
def _trees(c, A):
    """``[(order, gamma, Phi)]`` for the 17 rooted trees of order <= 5."""
    one = np.ones_like(c)
    Ac, Ac2, Ac3 = A @ c, A @ c**2, A @ c**3
    AAc = A @ Ac
    return [
        (1, 1, one), (2, 2, c), (3, 3, c**2), (3, 6, Ac),
        (4, 4, c**3), (4, 8, c * Ac), (4, 12, Ac2), (4, 24, AAc),
        (5, 5, c**4), (5, 10, c**2 * Ac), (5, 15, c * Ac2), (5, 30, c * AAc), (5, 20, Ac**2),
        (5, 20, Ac3), (5, 40, A @ (c * Ac)), (5, 60, A @ Ac2), (5, 120, A @ AAc),
    ]


def extended_tableau():
    """The seven stages with the first-same-as-last stage: ``c_7 = 1``, ``a_7j = b_j``."""
    A = np.zeros((7, 7))
    A[:6, :5] = DOPRI5.A
    A[6, :6] = DOPRI5.B
    return np.append(DOPRI5.C, 1.0), A


def order_of(b, c, A, theta=1.0):
    """The largest p <= 5 with every condition of order <= p met (``theta``: dense output)."""
    met = {p: True for p in range(1, 6)}
    for p, gamma, phi in _trees(c, A):
        if abs(b @ phi - theta**p / gamma) > 1e-13:
            met[p] = False
    order = 0
    while order < 5 and met[order + 1]:
        order += 1
    return order


def test_row_sums():
    assert np.allclose(DOPRI5.A.sum(axis=1), DOPRI5.C, atol=1e-15)


def test_order_conditions_of_the_propagated_and_the_embedded_solutions():
    c, A = extended_tableau()
    b = np.append(DOPRI5.B, 0.0)
    b_hat = b - DOPRI5.E
    assert order_of(b, c, A) == 5
    assert order_of(b_hat, c, A) == 4   # exactly four: some fifth-order condition fails


@pytest.mark.parametrize("theta", [0.1, 0.37, 0.5, 0.81, 1.0])
def test_dense_output_is_fourth_order_and_ends_on_the_step(theta):
    c, A = extended_tableau()
    b_theta = DOPRI5.P @ theta ** np.arange(1, 5)
    assert order_of(b_theta, c, A, theta) >= 4
    if theta == 1.0:
        assert np.allclose(b_theta, np.append(DOPRI5.B, 0.0), atol=1e-15)


def van_der_pol(t, y, mu=2.0):
    return np.array([y[1], mu * (1 - y[0] ** 2) * y[1] - y[0]])


def test_integrator_agrees_with_scipy():
    y0 = np.array([2.0, 0.0])
    status, seg = integrate(van_der_pol, DOPRI5, 0.0, y0, 6.0, 1e-10, 1e-12)
    assert status == "t_max" and seg.t[-1] == 6.0
    ref = solve_ivp(van_der_pol, (0, 6.0), y0, method="DOP853", rtol=1e-13, atol=1e-14, dense_output=True)
    assert np.allclose(seg.y[-1], ref.y[:, -1], rtol=0, atol=1e-7)
    same = solve_ivp(van_der_pol, (0, 6.0), y0, method="RK45", rtol=1e-10, atol=1e-12)
    assert np.allclose(seg.y[-1], same.y[:, -1], rtol=0, atol=1e-7)
    # the dense output between the steps
    times = np.linspace(0.0, 6.0, 97)
    assert np.allclose(seg.sample(times), ref.sol(times).T, rtol=0, atol=1e-7)


def rotation(t, y):
    return np.array([y[1], -y[0]])   # y = (sin t, cos t) from (0, 1)


@pytest.mark.parametrize("event, t_star", [
    ((lambda y: y[0] - 0.5, +1), np.pi / 6),          # sin t = 1/2 upward
    ((lambda y: y[1], -1), np.pi / 2),                # cos t = 0 downward
    ((lambda y: y[0] + np.sqrt(0.5), -1), 5 * np.pi / 4),
    ((lambda y: y[0] - 1e-3, +1), np.arcsin(1e-3)),    # in the very first steps
])
def test_event_time_is_located_to_1e_10(event, t_star):
    status, seg = integrate(rotation, DOPRI5, 0.0, np.array([0.0, 1.0]), 10.0, 1e-12, 1e-14,
                            events=[event], event_tol=1e-13)
    assert status == 0
    assert abs(seg.t[-1] - t_star) < 1e-10
    assert np.allclose(seg.y[-1], [np.sin(t_star), np.cos(t_star)], atol=1e-10)


def test_the_earliest_of_several_events_fires():
    events = [(lambda y: y[1] + 0.5, -1), (lambda y: y[0] - 0.5, +1)]
    status, seg = integrate(rotation, DOPRI5, 0.0, np.array([0.0, 1.0]), 10.0, 1e-12, 1e-14, events=events)
    assert status == 1 and abs(seg.t[-1] - np.pi / 6) < 1e-10


def test_exponential_event():
    status, seg = integrate(lambda t, y: y, DOPRI5, 0.0, np.array([1.0]), 5.0, 1e-12, 1e-14,
                            events=[(lambda y: y[0] - 2.0, +1)])
    assert status == 0 and abs(seg.t[-1] - np.log(2.0)) < 1e-10


def test_locate_root_at_the_very_end_of_a_step():
    """A sign change whose root is the step's end point (g1 == 0) is located there, not at 0."""
    K = np.ones((7, 1))   # y' = 1: the dense output is exactly y0 + theta h
    theta = locate_root(lambda y: y[0] - 1.0, DOPRI5, np.zeros(1), 1.0, K, -1.0, 0.0, 1e-12)
    assert theta == pytest.approx(1.0, abs=1e-12)


def test_event_exactly_on_an_accepted_step():
    """Regression: an event function that is exactly zero at an accepted step's end."""
    f = lambda t, y: np.array([1.0, -y[1]])  # noqa: E731  y0 = t
    _, free = integrate(f, DOPRI5, 0.0, np.array([0.0, 1.0]), 10.0, 1e-6, 1e-9)
    c = free.y[3][0]
    status, seg = integrate(f, DOPRI5, 0.0, np.array([0.0, 1.0]), 10.0, 1e-6, 1e-9,
                            events=[(lambda y: y[0] - c, +1)])
    assert status == 0 and abs(seg.t[-1] - free.t[3]) < 1e-12
