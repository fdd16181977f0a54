"""Symbolic derivation (sympy) of the three-link biped's swing dynamics and of the paper's
decoupled form. Used by the tests and by ``docs/DERIVATION.md``; nothing here prints.

(a) The Lagrangian. With ``e(t) = (sin t, cos t)`` the point masses sit, in the surface frame
with the stance foot at the origin, at::

    stance leg  m    (r/2) e(q1)
    hip         M_H  r e(q1)
    swing leg   m    r e(q1) - (r/2) e(q2)
    torso       M_T  r e(q1) + l e(q3)

plus optional rotational inertias ``J_L`` (each leg) and ``J_T`` (torso). Gravity's "up" is
``u = (sin lambda, cos lambda)``, so ``V = g sum_k m_k u . p_k`` and
``T = sum_k m_k |p_k'|^2 / 2 + sum_i J_i q_i'^2 / 2``. Euler-Lagrange gives
``M q'' + C(q, q') q' = G + B u`` with::

    M = d^2 T / dq'^2,    C_ij = sum_k Gamma_ijk q'_k,
    Gamma_ijk = (d_k M_ij + d_j M_ik - d_i M_jk) / 2      (Christoffel symbols of the first kind)
    G = -dV/dq,           B = (d phi / dq)^T,  phi = (q3 - q1, q3 - q2),

``phi`` being the hip angles on which the torques ``u`` do work (``delta W = u . delta phi``).

(b) The decoupled form (Section III, eqs. (outputEQ), (actuatorEQ); Appendix C). Coordinates
``xi = (q_e1, q_e2, q1)`` with ``q_e = (q3 - q3_ref, q1 + q2)``, so ``q' = J xi'`` with the
constant ``J = dq/dxi``; ``alpha = 2(q1 - q3)``, ``beta = 2(q1 - q2)``. With the paper's
``I_e = diag(l^2 D, r^2 D)``, ``I_z = r^2 D / 4``,
``D = 4 M_H + 2 M_T (1 - cos alpha) + m (3 - 2 cos beta) = 16 det M / (M_T m l^2 r^4)``, the
left multiplier ``P = blockdiag(I_e, I_z) (M J)^{-1}`` is the unique one with
``P M J = blockdiag(I_e, I_z)``. Because ``I_e`` and ``I_z`` are multiples of ``det M``,
``P = diag(16/(M_T m r^4), 16/(M_T m l^2 r^2), 4/(M_T m l^2 r^2)) J^{-1} adj(M)``, free of
``1/det M``. Multiplying the swing dynamics by ``P``::

    I_e omega_e' + tau_e + tau_g^e = B_e u,        I_z omega_1' + tau_z + tau_g^z = tau_u^z u,
    (tau_e, tau_z) = P C q',   (tau_g^e, tau_g^z) = -P G,   (B_e, tau_u^z) = P B,

with ``omega_e = q_e'`` and ``omega_1 = q1'``. Every decoupled term is returned in the paper's
variables ``(q1, alpha, beta, omega_e1, omega_e2, omega_1)`` with ``q2 = q1 - beta/2``,
``q3 = q1 - alpha/2``, ``q1' = omega_1``, ``q2' = omega_e2 - omega_1``, ``q3' = omega_e1``.
"""

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp
from sympy.simplify.fu import TR8

m, M_H, M_T, l, r, g = sp.symbols("m M_H M_T l r g", positive=True)
lam = sp.Symbol("lambda", real=True)
J_L, J_T = sp.symbols("J_L J_T", nonnegative=True)
q1, q2, q3 = sp.symbols("q1 q2 q3", real=True)
dq1, dq2, dq3 = sp.symbols("dq1 dq2 dq3", real=True)
alpha, beta = sp.symbols("alpha beta", real=True)
omega_e1, omega_e2, omega_1 = sp.symbols("omega_e1 omega_e2 omega_1", real=True)
q_e1, q_e2, q3_ref = sp.symbols("q_e1 q_e2 q3_ref", real=True)

q = sp.Matrix([q1, q2, q3])
dq = sp.Matrix([dq1, dq2, dq3])
PARAMETERS = (m, M_H, M_T, l, r, g, lam)
#: every symbol an expression of this module may contain, in a fixed order (for lambdify)
ALL_SYMBOLS = PARAMETERS + (J_L, J_T, q1, q2, q3, dq1, dq2, dq3, alpha, beta, omega_e1, omega_e2, omega_1)

#: the paper's D(alpha, beta)
D = 4 * M_H + 2 * M_T * (1 - sp.cos(alpha)) + m * (3 - 2 * sp.cos(beta))
I_e = sp.diag(l**2 * D, r**2 * D)
I_z = r**2 * D / 4


def _e(angle):
    return sp.Matrix([sp.sin(angle), sp.cos(angle)])


def point_masses():
    """``[(mass, position)]`` of the four point masses, surface frame, stance foot at the origin."""
    hip = r * _e(q1)
    return [(m, r / 2 * _e(q1)), (M_H, hip), (m, hip - r / 2 * _e(q2)), (M_T, hip + l * _e(q3))]


def christoffel_matrix(M, x, v):
    """``C_ij = sum_k (d_k M_ij + d_j M_ik - d_i M_jk) v_k / 2`` for metric ``M(x)``, velocity ``v``."""
    n = M.shape[0]
    return sp.Matrix(n, n, lambda i, j: sum(
        sp.Rational(1, 2) * (sp.diff(M[i, j], x[k]) + sp.diff(M[i, k], x[j]) - sp.diff(M[j, k], x[i])) * v[k]
        for k in range(n)))


def canonical(expr):
    """A canonical trigonometric form: products of sines and cosines turned into sums."""
    return sp.expand(TR8(sp.expand(expr)))


def to_paper_variables(expr):
    """Rewrite an expression of ``(q, q')`` in ``(q1, alpha, beta, omega_e1, omega_e2, omega_1)``."""
    expr = sp.sympify(expr).subs({dq1: omega_1, dq2: omega_e2 - omega_1, dq3: omega_e1})
    expr = expr.subs({q2: q1 - beta / 2, q3: q1 - alpha / 2})
    return expr.applyfunc(canonical) if isinstance(expr, sp.MatrixBase) else canonical(expr)


@dataclass(frozen=True)
class SwingDynamics:
    T: sp.Expr
    V: sp.Expr
    M: sp.Matrix
    C: sp.Matrix
    G: sp.Matrix
    B: sp.Matrix


@lru_cache(maxsize=None)
def swing_dynamics():
    """``M, C, G, B`` (and ``T, V``) from the Lagrangian, with link inertias ``J_L, J_T``."""
    up = sp.Matrix([sp.sin(lam), sp.cos(lam)])
    T = (J_L * (dq1**2 + dq2**2) + J_T * dq3**2) / 2
    V = sp.Integer(0)
    for mass, p in point_masses():
        v = p.jacobian(q) * dq
        T += mass * (v.T * v)[0] / 2
        V += mass * g * (up.T * p)[0]
    T, V = canonical(T), canonical(V)
    M = sp.hessian(T, dq).applyfunc(canonical)
    C = christoffel_matrix(M, q, dq).applyfunc(canonical)
    G = sp.Matrix([-sp.diff(V, x) for x in q]).applyfunc(canonical)
    phi = sp.Matrix([q3 - q1, q3 - q2])
    B = phi.jacobian(q).T
    return SwingDynamics(T=T, V=V, M=M, C=C, G=G, B=B)


def paper_layout(expr):
    """The paper's robot: point masses only (``J_L = J_T = 0``)."""
    return expr.subs({J_L: 0, J_T: 0})


def d_relation_residual():
    """``D - 16 det M / (M_T m l^2 r^4)`` in canonical form: zero when the paper's D is right."""
    M = paper_layout(swing_dynamics().M)
    return sp.simplify(canonical(D) - to_paper_variables(16 * M.det() / (M_T * m * l**2 * r**4)))


@dataclass(frozen=True)
class DecoupledForm:
    J: sp.Matrix        # dq / d(q_e1, q_e2, q1), constant
    P: sp.Matrix        # left multiplier, paper variables
    I_e: sp.Matrix
    I_z: sp.Expr
    tau_e: sp.Matrix    # quadratic velocity forces of the outputs
    tau_z: sp.Expr
    tau_g_e: sp.Matrix  # gravitational terms (left-hand side sign)
    tau_g_z: sp.Expr
    B_e: sp.Matrix
    tau_u_z: sp.Matrix  # 1 x 2 row: tau_u^z = tau_u_z u


@lru_cache(maxsize=None)
def decoupled_form():
    """The decoupled equations of Section III, derived from ``swing_dynamics`` (see module doc)."""
    sd = swing_dynamics()
    M, C, G, B = (paper_layout(x) for x in (sd.M, sd.C, sd.G, sd.B))
    xi = sp.Matrix([q_e1, q_e2, q1])
    J = sp.Matrix([q1, q_e2 - q1, q_e1 + q3_ref]).jacobian(xi)
    det_M = to_paper_variables(M.det())
    # row scalings I / det M: constants (this is the D relation)
    k = [sp.cancel(canonical(x) / det_M) for x in (I_e[0, 0], I_e[1, 1], I_z)]
    P_q = sp.diag(*k) * J.inv() * M.adjugate()
    return DecoupledForm(
        J=J,
        P=to_paper_variables(P_q),
        I_e=I_e,
        I_z=I_z,
        tau_e=to_paper_variables((P_q * C * dq)[:2, 0]),
        tau_z=to_paper_variables((P_q * C * dq)[2, 0]),
        tau_g_e=to_paper_variables((-P_q * G)[:2, 0]),
        tau_g_z=to_paper_variables((-P_q * G)[2, 0]),
        B_e=to_paper_variables((P_q * B)[:2, :]),
        tau_u_z=to_paper_variables((P_q * B)[2:, :]),
    )


def alpha_beta_rates():
    """``(alpha', beta')`` in the paper's variables: ``2(omega_1 - omega_e1)``, ``2(2 omega_1 - omega_e2)``."""
    return 2 * (omega_1 - omega_e1), 2 * (2 * omega_1 - omega_e2)


@lru_cache(maxsize=None)
def output_levi_civita():
    """Christoffel matrix ``C_LC(omega_e)`` of ``I_e`` as a metric on ``G_e`` (chart ``q_e``),
    ``q1`` held fixed: ``alpha = 2(q1 - q_e1 - q3_ref)``, ``beta = 2(2 q1 - q_e2)``.

    The Levi-Civita covariant derivative is then ``I_e omega_e' + C_LC(omega_e) omega_e``.
    """
    chart = {alpha: 2 * (q1 - q_e1 - q3_ref), beta: 2 * (2 * q1 - q_e2)}
    C = christoffel_matrix(I_e.subs(chart), [q_e1, q_e2], [omega_e1, omega_e2])
    back = {q_e1: q1 - q3_ref - alpha / 2, q_e2: 2 * q1 - beta / 2}
    return C.subs(back).applyfunc(canonical)


def zero_dynamics_christoffel():
    """``(1/2) dI_z/dq1`` with ``q_e`` held fixed: ``I_z nabla omega_1 = I_z omega_1' + this * omega_1^2``."""
    return canonical((2 * sp.diff(I_z, alpha) + 4 * sp.diff(I_z, beta)) / 2)
