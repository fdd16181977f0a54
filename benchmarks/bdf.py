"""A compiled multistep method, variable-order BDF (NDF), on the same closed loop: the second
stiff candidate measured in ``stiff.py``.

The quasi-constant-step numerical differentiation formulas of orders 1 to 5 (Shampine &
Reichelt 1997, "The MATLAB ODE suite", SIAM J. Sci. Comput. 18), step for step as SciPy's
``BDF`` implements them: the modified divided differences ``D``, a simplified Newton iteration
with ``LU(I - h / alpha_k J)``, the error ``error_const_k d``, the order chosen among
``k - 1, k, k + 1`` after ``k + 1`` equal steps. ``J`` by forward differences, recomputed only
when Newton fails to converge with a stale one, as in SciPy.

Integration over a fixed interval only (``stiff.py`` integrates each swing phase over its
reference duration).
"""

from math import sqrt

import numpy as np
from numba import njit

from hybridgait.sim.closed_loop_nb import closed_loop_rhs
from hybridgait.sim.linalg_nb import lu_factor, lu_solve
from hybridgait.sim.rk_nb import initial_step

MAX_ORDER, NEWTON_MAXITER = 5, 4
MIN_FACTOR, MAX_FACTOR = 0.2, 10.0
KAPPA = np.array([0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0])
GAMMA = np.concatenate((np.zeros(1), np.cumsum(1.0 / np.arange(1, MAX_ORDER + 1))))
ALPHA = (1.0 - KAPPA) * GAMMA
ERROR_CONST = KAPPA * GAMMA + 1.0 / np.arange(1, MAX_ORDER + 2)


@njit(cache=True)
def _R(order, factor):
    M = np.zeros((order + 1, order + 1))
    M[0, :] = 1.0
    for i in range(1, order + 1):
        for j in range(1, order + 1):
            M[i, j] = (i - 1 - factor * j) / i
    for i in range(1, order + 1):
        M[i] *= M[i - 1]
    return M


@njit(cache=True)
def _change_D(D, order, factor):
    RU = _R(order, factor) @ _R(order, 1.0)
    D[:order + 1] = RU.T @ D[:order + 1]


@njit(cache=True)
def _rms(v, scale):
    s = 0.0
    for j in range(v.size):
        s += (v[j] / scale[j]) ** 2
    return sqrt(s / v.size)


@njit(cache=True)
def _jacobian(P, C, ws, y, f0, J, ytmp, fy):
    nx = y.size
    for j in range(nx):
        delta = sqrt(2.2e-16) * max(abs(y[j]), 1e-5)
        ytmp[:] = y
        ytmp[j] += delta
        closed_loop_rhs(P, C, ytmp, fy, ws)
        for i in range(nx):
            J[i, j] = (fy[i] - f0[i]) / delta
    return nx


@njit(cache=True)
def bdf_interval(P, C, ws, y0, T, rtol, atol):
    """Integrate the closed loop from ``y0`` over ``[0, T]``; returns ``(y(T), f evaluations)``."""
    nx = y0.size
    D = np.zeros((MAX_ORDER + 3, nx))
    f, ytmp, fy = np.empty(nx), np.empty(nx), np.empty(nx)
    J, LU = np.empty((nx, nx)), np.empty((nx, nx))
    piv = np.empty(nx, np.int64)
    y, y_new, d, dy, scale, psi = y0.copy(), np.empty(nx), np.empty(nx), np.empty(nx), np.empty(nx), np.empty(nx)
    closed_loop_rhs(P, C, y, f, ws)
    evals = 1
    h = initial_step(P, C, y, f, 1, rtol, atol, ytmp, fy, ws)
    evals += 1
    evals += _jacobian(P, C, ws, y, f, J, ytmp, fy)
    newton_tol = max(10 * 2.2e-16 / rtol, min(0.03, rtol ** 0.5))
    D[0] = y
    D[1] = f * h
    t, order, n_equal, have_lu, current_jac = 0.0, 1, 0, False, True
    error_norm = 0.0
    while t < T:
        accepted, last = False, False
        n_iter = 0
        while not accepted:
            if t + h >= T:
                _change_D(D, order, (T - t) / h)
                h = T - t
                n_equal, have_lu, last = 0, False, True
            for j in range(nx):
                s = 0.0
                for i in range(order + 1):
                    s += D[i, j]
                ytmp[j] = s                                  # y_predict
                scale[j] = atol + rtol * abs(s)
                p = 0.0
                for i in range(1, order + 1):
                    p += D[i, j] * GAMMA[i]
                psi[j] = p / ALPHA[order]
            c = h / ALPHA[order]
            converged = False
            while not converged:
                if not have_lu:
                    for i in range(nx):
                        for j in range(nx):
                            LU[i, j] = -c * J[i, j]
                        LU[i, i] += 1.0
                    lu_factor(LU, piv)
                    have_lu = True
                y_new[:] = ytmp
                d[:] = 0.0
                old = -1.0
                for k in range(NEWTON_MAXITER):
                    closed_loop_rhs(P, C, y_new, fy, ws)
                    evals += 1
                    n_iter = k + 1
                    if not np.all(np.isfinite(fy)):
                        break
                    for j in range(nx):
                        dy[j] = c * fy[j] - psi[j] - d[j]
                    lu_solve(LU, piv, dy)
                    dy_norm = _rms(dy, scale)
                    rate = dy_norm / old if old > 0 else -1.0
                    if rate >= 0 and (rate >= 1 or rate ** (NEWTON_MAXITER - k) / (1 - rate) * dy_norm > newton_tol):
                        break
                    y_new += dy
                    d += dy
                    if dy_norm == 0 or (rate >= 0 and rate / (1 - rate) * dy_norm < newton_tol):
                        converged = True
                        break
                    old = dy_norm
                if not converged:
                    if current_jac:
                        break
                    closed_loop_rhs(P, C, ytmp, f, ws)
                    evals += 1 + _jacobian(P, C, ws, ytmp, f, J, y_new, fy)
                    have_lu, current_jac = False, True
            if not converged:
                h *= 0.5
                _change_D(D, order, 0.5)
                n_equal, have_lu = 0, False
                continue
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            for j in range(nx):
                scale[j] = atol + rtol * abs(y_new[j])
            error_norm = ERROR_CONST[order] * _rms(d, scale)
            if error_norm > 1:
                factor = max(MIN_FACTOR, safety * error_norm ** (-1.0 / (order + 1)))
                h *= factor
                _change_D(D, order, factor)
                n_equal = 0
            else:
                accepted = True
        n_equal += 1
        t = T if last else t + h
        y[:] = y_new
        current_jac = False
        D[order + 2] = d - D[order + 1]
        D[order + 1] = d
        for i in range(order, -1, -1):
            D[i] += D[i + 1]
        if n_equal < order + 1:
            continue
        e_minus = ERROR_CONST[order - 1] * _rms(D[order], scale) if order > 1 else np.inf
        e_plus = ERROR_CONST[order + 1] * _rms(D[order + 2], scale) if order < MAX_ORDER else np.inf
        best, delta = -1.0, 0
        for k, e in enumerate((e_minus, error_norm, e_plus)):
            fac = e ** (-1.0 / (order + k)) if e > 0 else np.inf
            if fac > best:
                best, delta = fac, k - 1
        order += delta
        factor = min(MAX_FACTOR, safety * best)
        h *= factor
        _change_D(D, order, factor)
        n_equal, have_lu = 0, False
    return y, evals
