"""Newton's method and the Jacobian on maps whose fixed points and slopes are known in closed form."""

import numpy as np
import pytest

from hybridgait.analysis import MapFailure, jacobian, newton_fixed_point


def test_affine_map_fixed_point_and_multipliers():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(5, 5))
    A *= 0.8 / np.max(np.abs(np.linalg.eigvals(A)))
    b = rng.normal(size=5)
    fp = newton_fixed_point(lambda x: A @ x + b, np.zeros(5))
    assert fp.converged
    np.testing.assert_allclose(fp.x, np.linalg.solve(np.eye(5) - A, b), atol=1e-10)
    np.testing.assert_allclose(np.sort_complex(fp.multipliers), np.sort_complex(np.linalg.eigvals(A)), atol=1e-8)
    assert fp.spectral_radius == pytest.approx(0.8, abs=1e-8)


def test_one_dimensional_map_cosine():
    # x = cos x: the Dottie number, slope -sin(x*)
    fp = newton_fixed_point(lambda x: np.cos(x), np.array([1.0]), tol=1e-13)
    assert fp.converged
    assert fp.x[0] == pytest.approx(0.7390851332151607, abs=1e-10)
    assert fp.multipliers[0].real == pytest.approx(-np.sin(0.7390851332151607), abs=1e-8)


def test_unstable_fixed_point_is_found_too():
    fp = newton_fixed_point(lambda x: 3.0 * x - 2.0, np.array([0.3]))
    assert fp.converged and fp.x[0] == pytest.approx(1.0) and fp.spectral_radius == pytest.approx(3.0)


def test_central_differences_are_second_order():
    P = lambda x: np.array([np.sin(x[0]) * x[1], np.exp(x[1])])
    x = np.array([0.4, -0.2])
    exact = np.array([[np.cos(0.4) * -0.2, np.sin(0.4)], [0.0, np.exp(-0.2)]])
    err = [np.max(np.abs(jacobian(P, x, h) - exact)) for h in (1e-2, 1e-3)]
    assert err[1] < err[0] / 50


def test_a_map_that_fails_is_reported_not_raised():
    def P(x):
        if x[0] > 2.0:
            raise MapFailure("fell")
        return np.array([5.0])   # fixed point 5 is beyond where the map works
    fp = newton_fixed_point(P, np.array([1.0]))
    assert not fp.converged and ("fell" in fp.message or "line search" in fp.message)


def test_failure_at_first_guess():
    def P(x):
        raise MapFailure("the walker fell")
    fp = newton_fixed_point(P, np.array([1.0]))
    assert not fp.converged and "first guess" in fp.message
