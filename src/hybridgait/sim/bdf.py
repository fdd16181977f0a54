"""One swing phase by variable-order BDF, compiled: the stiff alternative to Dopri5.

The quasi-constant-step numerical differentiation formulas of orders 1 to 5 (Shampine &
Reichelt 1997, "The MATLAB ODE suite", SIAM J. Sci. Comput. 18), step for step as SciPy's
``BDF`` implements them: modified divided differences ``D`` (``D[0] = y_n``), a simplified
Newton iteration with ``LU(I - h / alpha_k J)`` (``J`` by forward differences, refreshed only
when Newton fails with a stale one), the error estimate ``error_const_k d``, and the order
chosen among ``k - 1, k, k + 1`` after ``k + 1`` steps of equal size.

Each accepted step's dense output is the interpolating polynomial through the last ``k + 1``
points, ``y(t_n + (theta - 1) h) = D_0 + sum_i D_i prod_{j<i} (theta - 1 + j) / (j + 1)``,
written in powers of ``theta`` so that ``integrator.accepted_step`` locates the events and
reports the step exactly as for a Runge-Kutta method. Measured against Dopri5 on the Fig. 4 walk
(``benchmarks/stiff.py``): 1.9x less time per phase (1.4x per walk, where the interpolant's
event location costs accuracy) for errors near 1e-6, slower at 1e-8 and tighter; so Dopri5
stays the default and this is ``method="bdf"``.
"""

from math import inf, sqrt

import numpy as np
from numba import njit

from ..kernel import kernel
from ..layout import Layout
from ..linalg import lu_factor, lu_solve
from .integrator import (NON_FINITE, SETTINGS, STEP_LIMIT, T_MAX, UNDERFLOW, accepted_step, all_finite, guards_into,
                         initial_step)
from .system import INTEGRATE_SIGNATURE

MAX_ORDER, NEWTON_MAXITER = 5, 4
#: the method's row (its constants are this module's, for orders up to ``MAX_ORDER``)
BDF = Layout("BDF", "max_order:int")
MIN_FACTOR, MAX_FACTOR = 0.2, 10.0
KAPPA = np.array([0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0])
GAMMA = np.concatenate((np.zeros(1), np.cumsum(1.0 / np.arange(1, MAX_ORDER + 1))))
ALPHA = (1.0 - KAPPA) * GAMMA
ERROR_CONST = KAPPA * GAMMA + 1.0 / np.arange(1, MAX_ORDER + 2)


@njit(cache=True, _nrt=False)
def rms(v, scale):
    s = 0.0
    for j in range(v.size):
        s += (v[j] / scale[j]) ** 2
    return sqrt(s / v.size)


@njit(cache=True, _nrt=False)
def step_ratio_into(order, factor, M):
    """SciPy's ``compute_R`` into ``M[:order + 1, :order + 1]``: re-expresses ``D`` for a step
    ``factor`` times as long."""
    for i in range(order + 1):
        for j in range(order + 1):
            M[i, j] = 1.0 if i == 0 else (0.0 if j == 0 else (i - 1 - factor * j) / i)
    for i in range(1, order + 1):
        for j in range(order + 1):
            M[i, j] *= M[i - 1, j]


@njit(cache=True, _nrt=False)
def change_step(D, order, factor, R, U, Dtmp):
    """``D[:order + 1] = (R U)^T D[:order + 1]`` with ``R = R(factor)``, ``U = R(1)``."""
    step_ratio_into(order, factor, R)
    step_ratio_into(order, 1.0, U)
    k1, nx = order + 1, D.shape[1]
    for i in range(k1):
        for j in range(nx):
            a = 0.0
            for k in range(k1):
                ru = 0.0
                for l in range(k1):
                    ru += R[k, l] * U[l, i]
                a += ru * D[k, j]
            Dtmp[i, j] = a
    for i in range(k1):
        for j in range(nx):
            D[i, j] = Dtmp[i, j]


@njit(cache=True, _nrt=False)
def jacobian_into(system, rhs, t, y, f, J, ytmp, fy):
    """Forward differences ``J[:, j] = (f(y + delta e_j) - f(y)) / delta``."""
    nx = y.size
    for j in range(nx):
        delta = sqrt(2.2e-16) * max(abs(y[j]), 1e-5)
        for i in range(nx):
            ytmp[i] = y[i]
        ytmp[j] += delta
        rhs(system, t, ytmp, fy)
        for i in range(nx):
            J[i, j] = (fy[i] - f[i]) / delta


@njit(cache=True, _nrt=False)
def interpolant(D, order, basis, coef):
    """``coef[d]``: the step's interpolating polynomial ``sum_d coef[d] theta^d`` on ``[t_n - h, t_n]``."""
    nx = D.shape[1]
    for d in range(coef.shape[0]):
        basis[d] = 0.0
        for j in range(nx):
            coef[d, j] = D[0, j] if d == 0 else 0.0
    basis[0] = 1.0
    for i in range(1, order + 1):            # basis_i = basis_{i-1} (theta + i - 2) / i
        a = i - 2.0
        for d in range(i, 0, -1):
            basis[d] = (basis[d - 1] + a * basis[d]) / i
        basis[0] = a * basis[0] / i
        for d in range(i + 1):
            for j in range(nx):
                coef[d, j] += D[i, j] * basis[d]


@kernel(INTEGRATE_SIGNATURE, nrt=True, description="BDF")
def integrate_bdf(method, system, hooks, directions, y0, t0, t_max, settings, y_end):
    """``integrator``'s integration by BDF of orders 1 to ``MAX_ORDER`` (``method``: a ``BDF`` row)."""
    rtol, atol, event_tol = SETTINGS.rtol(settings), SETTINGS.atol(settings), SETTINGS.event_tol(settings)
    h_min, max_steps = SETTINGS.h_min(settings), SETTINGS.max_steps(settings)
    rhs = hooks.rhs
    nx = y0.size
    D = np.zeros((MAX_ORDER + 3, nx))
    coef, basis = np.empty((MAX_ORDER + 1, nx)), np.empty(MAX_ORDER + 1)
    f, fy, ytmp, mid = np.empty(nx), np.empty(nx), np.empty(nx), np.empty(nx)
    J, LU, piv = np.empty((nx, nx)), np.empty((nx, nx)), np.empty(nx, np.int64)
    y, y_new, d, dy, scale, psi = np.empty(nx), np.empty(nx), np.empty(nx), np.empty(nx), np.empty(nx), np.empty(nx)
    g_prev, g_new = np.empty(directions.size), np.empty(directions.size)
    R, U = np.empty((MAX_ORDER + 1, MAX_ORDER + 1)), np.empty((MAX_ORDER + 1, MAX_ORDER + 1))
    Dtmp = np.empty((MAX_ORDER + 1, nx))
    for j in range(nx):
        y[j] = y0[j]
    t = t0
    rhs(system, t, y, f)
    guards_into(system, hooks, directions, t, y, g_prev)
    h = initial_step(system, rhs, t, y, f, 1, rtol, atol, ytmp, fy)
    jacobian_into(system, rhs, t, y, f, J, ytmp, fy)
    newton_tol = max(10 * 2.2e-16 / rtol, min(0.03, sqrt(rtol)))
    for j in range(nx):
        D[0, j] = y[j]
        D[1, j] = f[j] * h
    order, n_equal, have_lu, current_jac = 1, 0, False, True
    safety, status = 0.9, T_MAX
    attempts = 0
    while True:
        attempts += 1
        if attempts > max_steps:
            status = STEP_LIMIT
            break
        accepted, last, failed = False, False, False
        error_norm = 0.0
        while not accepted:
            if t + h >= t_max:
                change_step(D, order, (t_max - t) / h, R, U, Dtmp)
                h = t_max - t
                n_equal, have_lu, last = 0, False, True
            if h < h_min:
                failed = True
                break
            for j in range(nx):
                s = 0.0
                for i in range(order + 1):
                    s += D[i, j]
                ytmp[j] = s                                   # the predictor
                scale[j] = atol + rtol * abs(s)
                p = 0.0
                for i in range(1, order + 1):
                    p += D[i, j] * GAMMA[i]
                psi[j] = p / ALPHA[order]
            c = h / ALPHA[order]
            converged, n_iter = False, 0
            while not converged:
                if not have_lu:
                    for i in range(nx):
                        for j in range(nx):
                            LU[i, j] = -c * J[i, j]
                        LU[i, i] += 1.0
                    lu_factor(LU, piv)
                    have_lu = True
                for j in range(nx):
                    y_new[j] = ytmp[j]
                    d[j] = 0.0
                old = -1.0
                for k in range(NEWTON_MAXITER):
                    rhs(system, t + h, y_new, fy)
                    n_iter = k + 1
                    if not all_finite(fy):
                        break
                    for j in range(nx):
                        dy[j] = c * fy[j] - psi[j] - d[j]
                    lu_solve(LU, piv, dy)
                    dy_norm = rms(dy, scale)
                    rate = dy_norm / old if old > 0 else -1.0
                    if rate >= 0 and (rate >= 1 or rate ** (NEWTON_MAXITER - k) / (1 - rate) * dy_norm > newton_tol):
                        break
                    for j in range(nx):
                        y_new[j] += dy[j]
                        d[j] += dy[j]
                    if dy_norm == 0 or (rate >= 0 and rate / (1 - rate) * dy_norm < newton_tol):
                        converged = True
                        break
                    old = dy_norm
                if not converged:
                    if current_jac:
                        break
                    rhs(system, t + h, ytmp, fy)
                    jacobian_into(system, rhs, t + h, ytmp, fy, J, mid, dy)
                    have_lu, current_jac = False, True
            if not converged:
                h *= 0.5
                change_step(D, order, 0.5, R, U, Dtmp)
                n_equal, have_lu, last = 0, False, False
                continue
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            for j in range(nx):
                scale[j] = atol + rtol * abs(y_new[j])
            error_norm = ERROR_CONST[order] * rms(d, scale)
            if error_norm > 1:
                factor = max(MIN_FACTOR, safety * error_norm ** (-1.0 / (order + 1)))
                h *= factor
                change_step(D, order, factor, R, U, Dtmp)
                n_equal, last = 0, False
            else:
                accepted = True
        if failed:
            status = UNDERFLOW if all_finite(y) else NON_FINITE
            break
        current_jac = False
        for j in range(nx):
            D[order + 2, j] = d[j] - D[order + 1, j]
            D[order + 1, j] = d[j]
        for i in range(order, -1, -1):
            for j in range(nx):
                D[i, j] += D[i + 1, j]
        interpolant(D, order, basis, coef)
        fired, t_next = accepted_step(system, hooks, directions, coef, t, h, y_new, g_prev, g_new, event_tol, ytmp)
        t = t_max if last and fired < 0 else t_next
        for j in range(nx):
            y[j] = y_new[j]
        if fired >= 0:
            status = fired
            break
        for k in range(g_prev.size):
            g_prev[k] = g_new[k]
        if last:
            break
        n_equal += 1
        if n_equal < order + 1:
            continue
        e_minus = ERROR_CONST[order - 1] * rms(D[order], scale) if order > 1 else inf
        e_plus = ERROR_CONST[order + 1] * rms(D[order + 2], scale) if order < MAX_ORDER else inf
        best, delta = -1.0, 0
        for k in range(3):
            e = e_minus if k == 0 else (error_norm if k == 1 else e_plus)
            fac = e ** (-1.0 / (order + k)) if e > 0 else inf
            if fac > best:
                best, delta = fac, k - 1
        order += delta
        factor = min(MAX_FACTOR, safety * best)
        h *= factor
        change_step(D, order, factor, R, U, Dtmp)
        n_equal, have_lu = 0, False
    for j in range(nx):
        y_end[j] = y[j]
    return status, t
