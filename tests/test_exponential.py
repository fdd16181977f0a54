"""The exponential integrator (``sim.exponential``): its scalar functions, the fast modes it
finds, its stiff order on the walker, and walks that agree with independent ones to their
tolerance, on the paper's uncertain robots too."""

import dataclasses
import tomllib

import mpmath
import numpy as np
import pytest
from numba import njit

import reference_walk as ref
from hybridgait import SimulationOptions
from hybridgait.control import FiniteTimePFL, GeometricPID, InputOutputPD, paper_outputs
from hybridgait.scenarios import Scenario, load_scenario
from hybridgait.sim import walk
from hybridgait.sim.bdf import jacobian_into
from hybridgait.sim.exponential import MAX_ITERATIONS, _coefficients, exponential_step, fast_modes, phi_into, start_into
from test_held_control import SEVEN_LINK
from test_walk_reference import pre, spec_of
from walkers import KINDS, paper_robot, walker


def _phi_exact(z, k):
    """``phi_k(z) = (e^z - sum_{j<k} z^j / j!) / z^k`` at 50 digits."""
    with mpmath.workdps(50):
        z = mpmath.mpc(z)
        return complex((mpmath.exp(z) - sum(z ** j / mpmath.factorial(j) for j in range(k))) / z ** k)


@pytest.mark.parametrize("z", [1e-9, 0.3, -0.7 + 0.2j, 0.999, -1.0, 1.5j, -2.0, -40.0, -1250.0 * 0.02, 3.0 - 4.0j])
def test_phi_functions_equal_their_closed_forms(z):
    """Series below ``|z| = 1``, recurrence above: both to 1e-13 relative (the series' truncation
    is 1/18! = 2e-16; the recurrence loses at most ``|z|^-k`` of eps at ``|z| = 1``)."""
    out = np.empty(4, np.complex128)
    phi_into(complex(z), out)
    for k in range(4):
        assert out[k] == pytest.approx(_phi_exact(z, k), rel=1e-13)


def _fast(J, r, cold=True):
    n = J.shape[0]
    Q, P = np.empty((n, r)), np.empty((n, r))
    V, Wt, lam = np.empty((n, r), np.complex128), np.empty((r, n), np.complex128), np.empty(r, np.complex128)
    found = fast_modes(J, r, cold, Q, P, V, Wt, lam)
    return found, V, Wt, lam


@pytest.mark.parametrize("spectrum", [(-1000.0, -700.0, -3.0, -1.0, -0.5, 0.2),
                                      (-1000.0, -1000.0, -3.0, 2.0, -0.5, -0.1)])   # repeated: the matched robot's
def test_fast_modes_recover_a_known_spectrum(spectrum):
    """``J = T diag(spectrum) T^-1`` (``T`` random, condition about 30): the two fast eigenvalues
    to 1e-9 relative, ``J V = V Lambda`` and ``Wt V = I`` to 1e-9 of ``|J|`` and 1e-12 (subspace
    iteration converged to 1e-10 of the Rayleigh quotient)."""
    rng = np.random.default_rng(3)
    T = np.eye(6) + 0.3 * rng.standard_normal((6, 6))
    J = T @ np.diag(spectrum) @ np.linalg.inv(T)
    r, V, Wt, lam = _fast(J, 2)
    assert r == 2
    np.testing.assert_allclose(np.sort(lam.real), np.sort(spectrum)[:2], rtol=1e-9)
    assert np.abs(lam.imag).max() < 1e-9 * 1000
    assert np.abs(J @ V - V * lam).max() < 1e-9 * np.abs(J).max()
    np.testing.assert_allclose(Wt @ V, np.eye(2), atol=1e-12)


def test_without_a_gap_there_are_no_fast_modes():
    """Rates 5, 4, 3, ...: subspace iteration gains 5/4 an iteration, far from converging in
    ``MAX_ITERATIONS``: the method then has no fast modes (a classical Runge-Kutta method)."""
    rng = np.random.default_rng(4)
    T = np.eye(6) + 0.3 * rng.standard_normal((6, 6))
    J = T @ np.diag([-5.0, -4.0, -3.0, -2.0, -1.0, -0.5]) @ np.linalg.inv(T)
    assert MAX_ITERATIONS < 40
    assert _fast(J, 2)[0] == 0


def test_controllers_say_how_many_fast_modes_they_have():
    nominal, outputs = paper_robot(), paper_outputs(np.radians(110.0))
    assert GeometricPID(nominal, outputs).fast_modes == 2                         # -1250 beside -1.2 and -0.1
    assert InputOutputPD(nominal, outputs).fast_modes == 2
    assert InputOutputPD(nominal, outputs, kp=400.0, kd=40.0).fast_modes == 0    # a double pole at -20
    assert FiniteTimePFL(nominal, outputs).fast_modes == 0
    stiff = SEVEN_LINK.replace("kp = 25.0\nkd = 10.0", "kp = 1500.0\nkd = 1250.0")
    held = Scenario(tomllib.loads(stiff), "stand").build(trajectory=False).problem
    assert held.controller.fast_modes == 6 and held.fast_modes == 0        # a domain holds the heel: 5 controlled


@njit
def _one_step(system, rhs, y0, h, r):
    """One step of size ``h`` from ``y0`` with the fast modes of ``f'(y0)``."""
    n = y0.size
    f0, f1, y1, N, ytmp, ftmp = np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    J = np.empty((n, n))
    Q, P = np.empty((n, r)), np.empty((n, r))
    V, Wt, lam = np.empty((n, r), np.complex128), np.empty((r, n), np.complex128), np.empty(r, np.complex128)
    K, phi, p = np.empty((13, r), np.complex128), np.empty(4, np.complex128), np.empty((8, r), np.complex128)
    S = np.empty((6, n))
    rhs(system, 0.0, y0, f0)
    jacobian_into(system, rhs, 0.0, y0, f0, J, ytmp, ftmp)
    found = fast_modes(J, r, True, Q, P, V, Wt, lam)
    _coefficients(h, lam, found, K, phi)
    start_into(y0, f0, V, Wt, lam, found, N, p)
    exponential_step(system, rhs, 0.0, y0, N, p, h, V, Wt, lam, found, K, S, y1, f1, False)
    return y1, found


@njit
def _integrate(integrate, method, system, hooks, settings, y0, T):
    y1 = np.empty(y0.size)
    status, t = integrate(method, system, hooks, np.zeros(2), y0, 0.0, T, settings, y1)
    return y1


def _flow(problem, x, T):
    """``x`` after ``T`` seconds of the swing phase by Dopri5 at ``rtol = 1e-13``, no events."""
    tight = problem.replace(options=SimulationOptions(rtol=1e-13, atol=1e-14, method="dopri5"))
    return _integrate(tight.integrate, tight.method, tight.system(), tight.hooks, tight.rows["settings"], x, T)


@pytest.mark.parametrize("kind, least_ratio, most_ratio", [("pd", 2 ** 4.5, 2 ** 5.5), ("pid-paper", 2 ** 3, 2 ** 5.5)])
def test_the_method_keeps_its_order_over_the_fast_pole(kind, least_ratio, most_ratio):
    """One step from a state 0.2 s into a phase at ``h`` = 5, 10, 20 ms, ``h |lambda|`` = 4 to
    25 (fast rates 1250 1/s on the matched robot, 1210 and 830 on the uncertain one): the ratio of
    successive local errors (Dopri5 at 1e-13 the reference). Matched (``pd``): measured 28 and 31,
    the method's stiff order four (``h^5``; asked 2^4.5 to 2^5.5). Uncertain (``pid-paper``, true torso mass
    x1.5): measured 11 and 12.5, about ``h^3.6``: there ``f''`` carries ``K_d`` times the
    derivative of the decoupling matrices' mismatch, a stiff nonlinearity the split leaves in
    ``N`` (asked more than 2^3); the errors stay below 1e-7."""
    problem, q0, dq0 = walker(kind)
    x = _flow(problem, problem.initial_state(q0, dq0), 0.2)
    errors = []
    for h in (5e-3, 10e-3, 20e-3):
        y, found = _one_step(problem.system(), problem.hooks.rhs, x, h, 2)
        assert found == 2
        errors.append(np.abs(y - _flow(problem, x, h)).max())
    ratios = np.array(errors[1:]) / errors[:-1]
    assert np.all((least_ratio < ratios) & (ratios < most_ratio)), errors
    assert errors[-1] < 1e-7


@pytest.mark.parametrize("kind", KINDS)
def test_the_walk_agrees_with_the_independent_walk_to_its_tolerance(kind):
    """At ``rtol = 1e-10`` against SciPy's DOP853 on the book's model (``reference_walk``), every
    controller kind, the uncertain robots, falls and torque limits: measured worst 1.7e-9 s and
    4.7e-9 (the finite-time law and ``pid-identity``); asked 1e-8 and 5e-8."""
    problem, q0, dq0 = walker(kind, SimulationOptions(rtol=1e-10, atol=1e-11, method="exponential"))
    ours = walk(problem, q0, dq0, 3)
    outcome, records, _ = ref.walk(spec_of(kind, problem), q0, dq0, 3)
    assert ours.outcome == outcome and ours.steps_completed == len(records)
    for s, r in zip(ours.steps, records):
        assert s.step_time == pytest.approx(r["step_time"], abs=1e-8)
        np.testing.assert_allclose(pre(s), r["pre"], atol=5e-8)


@pytest.mark.parametrize("name", ["paper-fig3", "paper-fig4", "paper-fig5", "paper-fig6"])
def test_the_papers_walks_stay_within_the_tolerance(name):
    """The 30 steps of Figs. 3-6 (Figs. 4-6: the true torso mass x1.5, the model's stays) at
    ``rtol = 1e-9`` against Dopri5 at 1e-12: the largest error of a step time or a pre-impact
    state, measured 6.7e-9 to 2.4e-8 (the mismatch is part of ``N``, which the error control
    sees); asked 3e-7."""
    setup = load_scenario(name).build(trajectory=False)

    def steps(method, rtol):
        p = setup.problem.replace(options=dataclasses.replace(setup.problem.options, rtol=rtol, atol=rtol / 10,
                                                              method=method))
        r = walk(p, setup.q0, setup.dq0, setup.steps, phase=setup.phase)
        return r.step_times(), np.array([pre(s) for s in r.steps])

    (t0, x0), (t1, x1) = steps("dopri5", 1e-12), steps("exponential", 1e-9)
    assert t1.shape == t0.shape
    assert max(np.abs(t1 - t0).max(), np.abs(x1 - x0).max()) < 3e-7
