"""The numeric model against the sympy Lagrangian and against the paper's printed I, G, B, Gamma;
every built-in robot against an independent sympy derivation from its robot file; the
three-link walker against the Westervelt et al. book's printed model."""

from functools import lru_cache

import numpy as np
import sympy as sp
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import TEST_ROBOTS, angles, any_robot, rates, robots, states

import symbolic as sym

from hybridgait.model import derivation as d
from hybridgait.model import load_robot
from hybridgait.model import paper_forms as pf

ARGS = (d.m, d.M_H, d.M_T, d.l, d.r, d.g, d.lam, d.J_L, d.J_T, d.q1, d.q2, d.q3, d.dq1, d.dq2, d.dq3)


@lru_cache(maxsize=None)
def _lambdified(name):
    sd = d.swing_dynamics()
    exprs = dict(M=sd.M, C=sd.C, G=sd.G, T=sd.T, V=sd.V, B=sd.B, I=pf.I_PRINTED, G_paper=pf.G_PRINTED,
                 B_paper=pf.B_PRINTED, Gamma_paper=pf.GAMMA_SWING_PRINTED,
                 Mdot=sum((sd.M.diff(x) * v for x, v in zip(d.q, d.dq)), sp.zeros(3, 3)))
    return sp.lambdify(ARGS, exprs[name], "numpy")


def symbolic(name, robot, q, dq=np.zeros(3)):
    p = robot.parameters
    args = (p["m"], p["M_H"], p["M_T"], p["l"], p["r"], robot.g, robot.slope, p["leg_inertia"],
            p["torso_inertia"], *q, *dq)
    return np.asarray(_lambdified(name)(*args), dtype=float)


def close(a, b, rtol=1e-12):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(1.0, float(np.max(np.abs(b))))
    return float(np.max(np.abs(a - b))) <= rtol * scale


@given(robots(), angles, rates)
def test_numeric_terms_equal_the_lagrangian(robot, q, dq):
    assert close(robot.mass_matrix(q), symbolic("M", robot, q))
    assert close(robot.coriolis(q, dq), symbolic("C", robot, q, dq))
    assert close(robot.gravity(q), symbolic("G", robot, q).ravel())
    assert close(robot.input_matrix(), symbolic("B", robot, q))
    assert close(robot.kinetic_energy(q, dq), symbolic("T", robot, q, dq))
    assert close(robot.potential_energy(q), symbolic("V", robot, q))


@given(robots(inertias=False), angles, rates)
def test_numeric_terms_equal_the_papers_printed_forms(robot, q, dq):
    assert close(robot.mass_matrix(q), symbolic("I", robot, q))
    assert close(robot.gravity(q), symbolic("G_paper", robot, q).ravel())
    assert close(robot.input_matrix(), symbolic("B_paper", robot, q))
    assert close(robot.coriolis(q, dq), symbolic("Gamma_paper", robot, q, dq))


def test_coriolis_of_the_lagrangian_is_the_christoffel_form_and_the_equations_follow():
    """Euler-Lagrange d/dt dL/dq' - dL/dq = Q equals M q'' + C q' - G symbolically."""
    sd = d.swing_dynamics()
    ddq = sp.Matrix(sp.symbols("ddq1:4"))
    L = sd.T - sd.V
    t = sp.Symbol("t")
    path = {x: sp.Function(f"x{i}")(t) for i, x in enumerate(d.q)}
    rate = {v: sp.diff(path[x], t) for x, v in zip(d.q, d.dq)}
    back = {**{sp.diff(path[x], t, 2): a for x, a in zip(d.q, ddq)},
            **{sp.diff(path[x], t): v for x, v in zip(d.q, d.dq)}, **{path[x]: x for x in d.q}}
    for i, (x, v) in enumerate(zip(d.q, d.dq)):
        el = sp.diff(sp.diff(L, v).subs({**path, **rate}), t).subs(back) - sp.diff(L, x)
        lhs = (sd.M * ddq + sd.C * d.dq - sd.G)[i]
        assert d.canonical(el - lhs) == 0


def test_skew_symmetry_symbolic():
    sd = d.swing_dynamics()
    N = sum((sd.M.diff(x) * v for x, v in zip(d.q, d.dq)), sp.zeros(3, 3)) - 2 * sd.C
    assert (N + N.T).applyfunc(d.canonical) == sp.zeros(3, 3)


@given(robots(), angles, rates)
def test_skew_symmetry_of_the_numeric_model(robot, q, dq):
    """``dM/dt - 2 C`` is skew, with ``dM/dt`` from the Lagrangian and ``C`` from the model."""
    N = symbolic("Mdot", robot, q, dq) - 2 * robot.coriolis(q, dq)
    assert np.max(np.abs(N + N.T)) <= 1e-12 * max(1.0, np.max(np.abs(N)))


@given(any_robot(), st.data())
def test_every_robot_equals_its_own_lagrangian(robot, data):
    """``M``, ``G - C q'``, ``T`` and ``V`` of the kernels against a sympy Lagrangian written from
    the robot file's links (``tests/symbolic.py``), for every built-in robot."""
    q, dq = data.draw(states(robot.n))
    assert close(robot.mass_matrix(q), sym.evaluate_at(robot, "M", q, dq))
    drift = robot.gravity(q) - robot.coriolis(q, dq) @ dq
    assert close(drift, sym.evaluate_at(robot, "G", q, dq) - sym.evaluate_at(robot, "bias", q, dq), rtol=1e-11)
    assert close(robot.kinetic_energy(q, dq), sym.evaluate_at(robot, "T", q, dq))
    assert close(robot.potential_energy(q), sym.evaluate_at(robot, "V", q, dq))
    assert close(robot.hip_position(q), sym.evaluate_at(robot, "hip", q))
    assert close(robot.swing_foot_position(q), sym.evaluate_at(robot, "foot", q))


@given(any_robot(), st.data())
def test_the_input_matrix_is_the_virtual_work_of_the_joint_torques(robot, data):
    """Each input is a torque between two links: ``B^T dq`` is the relative rate of the joint it
    drives, so a rigid rotation of the whole robot does no work and ``1^T B = 0``."""
    q, dq = data.draw(states(robot.n))
    assert np.allclose(np.ones(robot.n) @ robot.B, 0.0)
    for k, name in enumerate(robot.inputs):
        assert sorted(robot.B[:, k]) == [-1.0] + [0.0] * (robot.n - 2) + [1.0], name


# The book's three-link model, as printed in dynamics_three_link.m (D q'' + C q' + G = B u, with
# G = dV/dq on the left): th1 stance leg, th2 swing leg, th3 torso, r, m, Mh, Mt, L.
def book_D_C_G(r, m, Mh, Mt, L, g, q, dq):
    th1, th2, th3 = q
    dth1, dth2, dth3 = dq
    D = np.array([[5 / 4 * m * r**2 + Mh * r**2 + r**2 * Mt, -1 / 2 * r**2 * np.cos(th1 - th2) * m,
                   Mt * r * L * np.cos(-th1 + th3)],
                  [-1 / 2 * r**2 * np.cos(th1 - th2) * m, 1 / 4 * m * r**2, 0.0],
                  [Mt * r * L * np.cos(-th1 + th3), 0.0, L**2 * Mt]])
    C = np.array([[0.0, -1 / 2 * r**2 * np.sin(th1 - th2) * m * dth2, -Mt * r * L * np.sin(-th1 + th3) * dth3],
                  [1 / 2 * r**2 * np.sin(th1 - th2) * m * dth1, 0.0, 0.0],
                  [Mt * r * L * np.sin(-th1 + th3) * dth1, 0.0, 0.0]])
    G = np.array([-3 / 2 * r * np.sin(th1) * m * g - r * np.sin(th1) * Mh * g - r * np.sin(th1) * Mt * g,
                  1 / 2 * r * np.sin(th2) * m * g, -L * np.sin(th3) * Mt * g])
    return D, C, G


@given(angles, rates)
def test_the_book_robot_is_the_books_printed_model(q, dq):
    from hybridgait.model import load_robot

    robot = load_robot("book-three-link")
    D, C, G = book_D_C_G(1.0, 5.0, 15.0, 10.0, 0.5, 9.8, q, dq)
    assert robot.g == 9.8
    assert close(robot.mass_matrix(q), D)
    assert close(robot.coriolis(q, dq) @ dq, C @ dq)
    assert close(robot.gravity(q), -G)
    assert np.array_equal(robot.B, [[-1, 0], [0, -1], [1, 1]])


@pytest.mark.parametrize("reflected", [False, True])
def test_centres_of_mass_off_their_links_equal_the_lagrangian(reflected):
    """The test robot whose every centre of mass lies off its link's axis (``com_across``, which no
    built-in robot has): its mass matrix, drift, energies, impact, stance force, the positions of
    its masses and the fall guard's lowest one against the sympy derivation, at 20 random
    states, to rounding (1e-12 relative; the drift 1e-11, as above)."""
    from hybridgait.model import kernels
    from hybridgait.sim.swing import ground_clearance

    robot = load_robot(TEST_ROBOTS[0], slope=0.1, reflected_inertia=reflected)
    assert np.any(robot.coefficients_across) and np.any(robot.V)
    rng = np.random.default_rng(3)
    for _ in range(20):
        q, dq, ddq = rng.uniform(-1, 1, robot.n), rng.uniform(-3, 3, robot.n), rng.uniform(-20, 20, robot.n)
        assert close(robot.mass_matrix(q), sym.evaluate_at(robot, "M", q, dq))
        drift = robot.gravity(q) - robot.coriolis(q, dq) @ dq
        assert close(drift, sym.evaluate_at(robot, "G", q, dq) - sym.evaluate_at(robot, "bias", q, dq), rtol=1e-11)
        assert close(robot.kinetic_energy(q, dq), sym.evaluate_at(robot, "T", q, dq))
        assert close(robot.potential_energy(q), sym.evaluate_at(robot, "V", q, dq))
        assert close(kernels.stance_force(robot.row, q, dq, ddq), sym.stance_force(robot, q, dq, ddq))
        positions = sym.evaluate_at(robot, "masses", q).reshape(-1, 2)
        assert close(robot.mass_positions(q), positions)
        hip = sym.evaluate_at(robot, "hip", q)
        lowest = ground_clearance(robot.row, q, np.empty(robot.n), np.empty(robot.n), 0.3)
        assert close(lowest, min(hip[1] - 0.3, positions[:, 1].min()))
        dq_plus, _, impulse = sym.impact(robot, q, dq)
        ours = robot.impact(q, dq)
        assert close(ours[1], robot.relabel @ dq_plus) and close(ours[2], impulse)
