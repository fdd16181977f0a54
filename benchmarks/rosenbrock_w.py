"""Adaptive Rosenbrock-W integration of a system (``hybridgait.sim.integrator``): linearly
implicit, one-step; the third stiff candidate measured in ``stiff.py`` (a method of the generic
integrator, with events and dense output as the package's two; importing this module registers
it, so it is not in the package: it loses to BDF at every accuracy, see below).

A Rosenbrock method with ``s`` stages (Hairer & Wanner, *Solving ODEs II*, IV.7)::

    k_i = h f(y + sum_j alpha_ij k_j) + h W sum_{j<=i} gamma_ij k_j,   y_1 = y + sum_j b_j k_j,

is a *W-method* when its order holds for any matrix ``W`` in place of the Jacobian ``f'(y)``
(Steihaug & Wolfbrandt 1979). Then ``W`` only has to capture the stiff directions, and may be
kept over many steps. The stiffness of a walker's closed loop sits in its output dynamics (the
fast pole near ``-K_d``), whose eigenvalue changes little along a step; so the Jacobian (forward
differences, ``n_x`` evaluations) is computed at a phase's start and refreshed only every
``jacobian_steps`` accepted steps or after a rejected step. Each step factors
``I / (h gamma) - W`` (``linalg.lu_factor``) and needs ``s - 1`` new evaluations: the first
stage is ``f(y)``, which the previous step evaluated for its dense output.

Stages in the transformed variables ``u_i = sum_j gamma_ij k_j`` (no products with ``W``)::

    (I / (h gamma) - W) u_i = f(y + sum_{j<i} a_ij u_j) + sum_{j<i} (c_ij / h) u_j,
    y_1 = y + sum_j m_j u_j,   error estimate sum_j e_j u_j,

with ``a = alpha Gamma^-1``, ``c = diag(1 / gamma) - Gamma^-1``, ``m = b^T Gamma^-1``,
``e = (b - b_hat)^T Gamma^-1`` (``rosenbrock_w``). The systems of this package are
autonomous (the swing's ``rhs`` does not read ``t``), so the ``d f / d t`` terms are left out.

Dense output: the cubic Hermite interpolant of ``y, h f(y), y_1, h f(y_1)``, of the method's
order 3, for events and ``on_step`` exactly as the other methods' polynomials. Step-size control
as ``runge_kutta`` (``0.9 err^(-1/(q+1))`` within ``[0.2, 10]``, ``q`` the embedded order).

ROS34PW2 (Rang & Angermann 2005, "New Rosenbrock W-methods of order 3 for partial differential
algebraic equations of index 1", BIT 45): 4 stages, order 3 for any ``W``, embedded order 2,
stiffly accurate and L-stable (``R(inf) = 0``: the fast output error after an impact is damped
at any step size, not followed).

Measured (``stiff.py``): what bounds it is not stability but the fast transient after each
impact, where the output error decays at ``-K_d``: resolving it to the tolerance takes steps of
about 30 us for 8 ms, 200 of a phase's 270 steps at ``rtol = 1e-6``, after which the steps are
7 ms. Third order pays for that transient more than BDF's fifth (and Dopri5's). Filtering the
error estimate through ``(I - h gamma W)^-1`` (Hairer & Wanner IV.8) changes nothing, since
``h |lambda|`` is about 0.04 there: the transient is resolved, not damped. A method that wins
must treat the linear output dynamics exactly (exponential integration).
"""

import numpy as np
from numba import njit

from hybridgait.kernel import kernel
from hybridgait.layout import Layout
from hybridgait.linalg import copy_into, lu_factor, lu_solve
from hybridgait.sim.bdf import jacobian_into
from hybridgait.sim.integrator import (MAX_FACTOR, MIN_FACTOR, NON_FINITE, SAFETY, SETTINGS, STEP_LIMIT, T_MAX,
                                      UNDERFLOW, accepted_step, all_finite, guards_into, initial_step, rms_scaled)
from hybridgait.sim.system import INTEGRATE_SIGNATURE

#: a Rosenbrock-W method as the integrator takes it: the transformed coefficients (``rosenbrock_w``), the
#: embedded order, and how many accepted steps a Jacobian is kept
ROSENBROCK_W = Layout("RosenbrockW", """
    s:int               stages
    error_order:int     the embedded solution's order
    jacobian_steps:int  accepted steps a Jacobian is kept
    gamma               the diagonal of Gamma
    a:s,s               alpha Gamma^-1
    c:s,s               diag(1 / gamma) - Gamma^-1
    m:s                 b Gamma^-1
    e:s                 (b - b_hat) Gamma^-1
""")


def rosenbrock_w(gamma, alpha, Gamma, b, b_hat, error_order, jacobian_steps):
    """``(integrate_rosenbrock, its row)`` of a method given as ``alpha`` (strictly lower),
    ``Gamma`` (strictly lower, its diagonal all ``gamma``), ``b`` and the embedded ``b_hat``."""
    Gamma = np.array(Gamma, float) + gamma * np.eye(len(b))
    inv = np.linalg.inv(Gamma)
    return integrate_rosenbrock, ROSENBROCK_W.pack(
        gamma=float(gamma), a=np.array(alpha, float) @ inv, c=np.diag(1.0 / np.diag(Gamma)) - inv,
        m=np.array(b, float) @ inv, e=(np.array(b, float) - np.array(b_hat, float)) @ inv,
        error_order=int(error_order), jacobian_steps=int(jacobian_steps))


#: Rang & Angermann's ROS34PW2 (Table 2.2 of their paper)
ROS34PW2 = dict(
    gamma=4.3586652150845900e-01,
    alpha=[[0, 0, 0, 0],
           [8.7173304301691801e-01, 0, 0, 0],
           [8.4457060015369423e-01, -1.1299064236484185e-01, 0, 0],
           [0, 0, 1, 0]],
    Gamma=[[0, 0, 0, 0],
           [-8.7173304301691801e-01, 0, 0, 0],
           [-9.0338057013044082e-01, 5.4180672388095326e-02, 0, 0],
           [2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01, 0]],
    b=[2.4212380706095346e-01, -1.2232505839045147e+00, 1.5452602553351020e+00, 4.3586652150845900e-01],
    b_hat=[3.7810903145819369e-01, -9.6042292212423178e-02, 0.5, 2.1793326075422950e-01],
    error_order=2)


@njit(_nrt=False)
def hermite_coefficients(y0, y1, f0, f1, h, coef):
    """``coef[d]``: the cubic through ``y0, y1`` with slopes ``h f0, h f1``, in powers of ``theta``."""
    for j in range(y0.size):
        dy, a, b = y1[j] - y0[j], h * f0[j], h * f1[j]
        coef[0, j] = y0[j]
        coef[1, j] = a
        coef[2, j] = 3.0 * dy - 2.0 * a - b
        coef[3, j] = -2.0 * dy + a + b


@kernel(INTEGRATE_SIGNATURE, nrt=True, description="ROS34PW2")
def integrate_rosenbrock(method, system, hooks, directions, y0, t0, t_max, settings, y_end):
    """``integrator``'s integration by the Rosenbrock-W method of the row ``method``."""
    rtol, atol, event_tol = SETTINGS.rtol(settings), SETTINGS.atol(settings), SETTINGS.event_tol(settings)
    h_min, max_steps = SETTINGS.h_min(settings), SETTINGS.max_steps(settings)
    error_order = ROSENBROCK_W.error_order(method)
    nx, s = y0.size, ROSENBROCK_W.s(method)
    U = np.empty((s, nx))
    coef = np.empty((4, nx))
    J, LU, piv = np.empty((nx, nx)), np.empty((nx, nx)), np.empty(nx, np.int64)
    y, y_new, err, ytmp = y0.copy(), np.empty(nx), np.empty(nx), np.empty(nx)
    f0, f1, ftmp = np.empty(nx), np.empty(nx), np.empty(nx)
    g_prev, g_new = np.empty(directions.size), np.empty(directions.size)
    rhs = hooks.rhs
    rhs(system, t0, y, f0)
    guards_into(system, hooks, directions, t0, y, g_prev)
    h = initial_step(system, rhs, t0, y, f0, error_order, rtol, atol, ytmp, f1)
    gamma, a, c, m, e = (ROSENBROCK_W.gamma(method), ROSENBROCK_W.a(method), ROSENBROCK_W.c(method),
                         ROSENBROCK_W.m(method), ROSENBROCK_W.e(method))
    jacobian_steps, t = ROSENBROCK_W.jacobian_steps(method), t0
    exponent = -1.0 / (error_order + 1)
    status = T_MAX
    attempts, age = 0, jacobian_steps          # age >= jacobian_steps: the Jacobian is due
    while True:
        attempts += 1
        if attempts > max_steps:
            status = STEP_LIMIT
            break
        if t + h > t_max:
            h = t_max - t
        if age >= jacobian_steps:
            jacobian_into(system, rhs, t, y, f0, J, ytmp, ftmp)
            age = 0
        inv = 1.0 / (h * gamma)
        for i in range(nx):
            for j in range(nx):
                LU[i, j] = -J[i, j]
            LU[i, i] += inv
        lu_factor(LU, piv)
        for i in range(s):
            if i == 0:
                copy_into(ftmp, f0)
            else:
                for j in range(nx):
                    v = y[j]
                    for l in range(i):
                        v += a[i, l] * U[l, j]
                    ytmp[j] = v
                rhs(system, t + h, ytmp, ftmp)
            for j in range(nx):
                v = ftmp[j]
                for l in range(i):
                    v += c[i, l] / h * U[l, j]
                U[i, j] = v
            lu_solve(LU, piv, U[i])
        for j in range(nx):
            v, w = y[j], 0.0
            for l in range(s):
                v += m[l] * U[l, j]
                w += e[l] * U[l, j]
            y_new[j], err[j] = v, w
        if not all_finite(y_new):
            if h > h_min:
                h *= MIN_FACTOR
                age = jacobian_steps
                continue
            status = NON_FINITE
            break
        en = rms_scaled(err, y, y_new, rtol, atol)
        if en > 1.0:
            h *= max(MIN_FACTOR, SAFETY * en ** exponent)
            if h < h_min:
                status = UNDERFLOW
                break
            if age > 0:
                age = jacobian_steps       # rejected with a kept Jacobian: a fresh one
            continue
        rhs(system, t + h, y_new, f1)
        hermite_coefficients(y, y_new, f0, f1, h, coef)
        fired, t_next = accepted_step(system, hooks, directions, coef, t, h, y_new, g_prev, g_new, event_tol, ytmp)
        if fired >= 0:
            t = t_next
            copy_into(y, y_new)
            status = fired
            break
        t = t_next
        copy_into(y, y_new)
        copy_into(f0, f1)
        for k in range(g_prev.size):
            g_prev[k] = g_new[k]
        if t >= t_max:
            break
        age += 1
        h *= min(MAX_FACTOR, SAFETY * en ** exponent) if en > 0 else MAX_FACTOR
    copy_into(y_end, y)
    return status, t
