"""The numeric model against the sympy Lagrangian and against the paper's printed I, G, B, Gamma."""

from functools import lru_cache

import numpy as np
import sympy as sp
from hypothesis import given
from strategies import angles, rates, robots

from hybridgait.model import derivation as d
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
    args = (p["m"], p["M_H"], p["M_T"], p["l"], p["r"], p["g"], p["slope"], p["leg_inertia"],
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
