"""The Dormand-Prince tableau, its order conditions; the generic integrator (explicit
Runge-Kutta and BDF) on systems defined here, outside the package (their hooks kernels of this
file, which the package's compiled integrators call without recompiling), against SciPy and
closed forms: end states, dense output, event location."""

import numpy as np
import pytest
from scipy.integrate import RK45, solve_ivp

from hybridgait.control import Passive
from hybridgait.kernel import kernel
from hybridgait.layout import Layout
from hybridgait.sim.bdf import BDF, integrate_bdf
from hybridgait.sim.integrator import SETTINGS, poly_into
from hybridgait.sim.runge_kutta import integrate_rk
from hybridgait.sim.system import GUARD_SIGNATURE, ON_STEP_SIGNATURE, RHS_SIGNATURE, START_SIGNATURE, Hooks, System
from hybridgait.terrain.kernels import plane_ground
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


# -- a system of this file: four ODEs, guards ``y[j] - c`` with directions, dense sampling ------

ODE = Layout("TestODE", """
    kind:int    which right-hand side
    ng:int      guards
    nt:int      sample times
    guards:ng,2 (component j, value c) of guard y[j] - c
    times:nt    where to sample the dense output
""")
ODE_WORK = Layout("TestODEWork", """
    nt:int          sample times
    ny:int          components
    samples:nt,ny   the dense output at the sample times
    ends:1000,2     (t_end, y_end[0]) of the first 1000 steps
""")
ROTATION, VAN_DER_POL, EXPONENTIAL, RAMP, STIFF = 0, 1, 2, 3, 4


@kernel(RHS_SIGNATURE)
def ode_rhs(system, t, y, dydt):
    """A test ODE's right-hand side."""
    k = ODE.kind(system.data)
    if k == ROTATION:          # y = (sin t, cos t) from (0, 1)
        dydt[0], dydt[1] = y[1], -y[0]
    elif k == VAN_DER_POL:
        dydt[0], dydt[1] = y[1], 2.0 * (1 - y[0] ** 2) * y[1] - y[0]
    elif k == EXPONENTIAL:
        dydt[0] = y[0]
    elif k == RAMP:            # y0 = t, y1 = exp(-t)
        dydt[0], dydt[1] = 1.0, -y[1]
    else:                      # stiff linear: y0' = -1000 (y0 - cos t), y1' = y0
        dydt[0], dydt[1] = -1000.0 * (y[0] - np.cos(t)), y[0]


@kernel(GUARD_SIGNATURE)
def ode_guard(system, rhs, k, t, y):
    """A test ODE's guard ``k``."""
    g = ODE.guards(system.data)
    return y[int(g[k, 0])] - g[k, 1]


@kernel(ON_STEP_SIGNATURE)
def ode_on_step(system, rhs, t, h, coef, t_end, y_end):
    """Samples the dense output and notes each step's end."""
    c, times = system.ints, ODE.times(system.data)
    samples, ends = ODE_WORK.samples(system.work), ODE_WORK.ends(system.work)
    while c[0] < times.size and times[c[0]] <= t_end:
        poly_into(coef, (times[c[0]] - t) / h, samples[c[0]])
        c[0] += 1
    if c[1] < ends.shape[0]:
        ends[c[1], 0], ends[c[1], 1] = t_end, y_end[0]
    c[1] += 1


@kernel(START_SIGNATURE)
def ode_start(system, rhs, t, y):
    """Nothing to do where a phase starts."""


HOOKS = Hooks(ode_rhs, ode_guard, ode_on_step, ode_start)


def run(kind, y0, t_end, rtol, atol, guards=(), directions=(), times=(), method="rk", event_tol=1e-13):
    g = np.array(guards, dtype=float).reshape(-1, 2)
    data = ODE.pack(kind=kind, guards=g, times=np.array(times, float))
    work = ODE_WORK.empty(nt=len(times), ny=len(y0))
    system = System(data, work, np.zeros(2, np.int64), Passive.kernels()[0], plane_ground)
    y_end = np.empty(len(y0))
    d = np.array(directions, dtype=float)
    y0 = np.array(y0, dtype=float)
    settings = SETTINGS.pack(rtol=rtol, atol=atol, event_tol=event_tol, h_min=1e-12, max_steps=100000)
    integrate, row = (integrate_rk, DOPRI5.method()) if method == "rk" else (integrate_bdf, BDF.pack(max_order=5))
    status, t = integrate(row, system, HOOKS, d, y0, 0.0, t_end, settings, y_end)
    w = ODE_WORK.read(work)
    return status, t, y_end, w.samples, w.ends[:min(system.ints[1], 1000)], system.ints[1]


def van_der_pol(t, y):
    return np.array([y[1], 2.0 * (1 - y[0] ** 2) * y[1] - y[0]])
def test_the_integrator_agrees_with_scipy_at_the_end_and_between_the_steps():
    times = np.linspace(0.0, 6.0, 97)
    status, t, y, samples, ends, _ = run(VAN_DER_POL, [2.0, 0.0], 6.0, 1e-10, 1e-12, times=times)
    assert status == -1 and t == 6.0 and ends[-1, 0] == 6.0    # T_MAX: no guards
    ref = solve_ivp(van_der_pol, (0, 6.0), [2.0, 0.0], method="DOP853", rtol=1e-13, atol=1e-14, dense_output=True)
    assert np.allclose(y, ref.y[:, -1], rtol=0, atol=1e-7)
    same = solve_ivp(van_der_pol, (0, 6.0), [2.0, 0.0], method="RK45", rtol=1e-10, atol=1e-12)
    assert np.allclose(y, same.y[:, -1], rtol=0, atol=1e-7)
    assert np.allclose(samples, ref.sol(times).T, rtol=0, atol=1e-7)


@pytest.mark.parametrize("guard_, direction, t_star", [
    ((0, 0.5), +1, np.pi / 6),                  # sin t = 1/2 upward
    ((1, 0.0), -1, np.pi / 2),                  # cos t = 0 downward
    ((0, -np.sqrt(0.5)), -1, 5 * np.pi / 4),
    ((0, 1e-3), +1, np.arcsin(1e-3)),            # in the very first steps
])
@pytest.mark.parametrize("method", ["rk", "bdf"])
def test_an_event_time_is_located_to_1e_10(guard_, direction, t_star, method):
    status, t, y, _, _, _ = run(ROTATION, [0.0, 1.0], 10.0, 1e-12, 1e-14, [guard_], [direction], method=method)
    assert status == 0
    # measured worst over these cases: Dopri5 6.5e-13, BDF 1.5e-10 (its interpolant is less
    # accurate than its steps); asked 15x and 20x that
    tol = 1e-11 if method == "rk" else 3e-9
    assert abs(t - t_star) < tol
    assert np.allclose(y, [np.sin(t_star), np.cos(t_star)], atol=tol)


def test_the_earliest_of_several_events_fires():
    status, t, _, _, _, _ = run(ROTATION, [0.0, 1.0], 10.0, 1e-12, 1e-14, [(1, -0.5), (0, 0.5)], [-1, +1])
    assert status == 1 and abs(t - np.pi / 6) < 1e-10


def test_an_exponential_event():
    status, t, _, _, _, _ = run(EXPONENTIAL, [1.0], 5.0, 1e-12, 1e-14, [(0, 2.0)], [+1])
    assert status == 0 and abs(t - np.log(2.0)) < 1e-10


def test_an_event_exactly_at_the_end_of_an_accepted_step():
    """Regression: a guard that is exactly zero at an accepted step's end fires there."""
    _, _, _, _, ends, _ = run(RAMP, [0.0, 1.0], 10.0, 1e-6, 1e-9)
    t3, c = ends[3]
    status, t, y, _, _, _ = run(RAMP, [0.0, 1.0], 10.0, 1e-6, 1e-9, [(0, c)], [+1])
    assert status == 0 and abs(t - t3) < 1e-12 and y[0] == pytest.approx(c, abs=1e-12)


def test_bdf_on_a_stiff_problem_against_scipy():
    """``y0' = -1000 (y0 - cos t)``: an explicit method needs ~1,000 steps per unit time, BDF few."""
    def f(t, y):
        return np.array([-1000.0 * (y[0] - np.cos(t)), y[0]])
    ref = solve_ivp(f, (0, 2.0), [0.0, 0.0], method="Radau", rtol=1e-12, atol=1e-14)
    status, t, y, _, _, steps_bdf = run(STIFF, [0.0, 0.0], 2.0, 1e-8, 1e-10, method="bdf")
    assert status == -1 and np.allclose(y, ref.y[:, -1], atol=1e-6)
    _, _, y_rk, _, _, steps_rk = run(STIFF, [0.0, 0.0], 2.0, 1e-8, 1e-10, method="rk")
    assert np.allclose(y_rk, ref.y[:, -1], atol=1e-6)
    assert 5 * steps_bdf < steps_rk
