"""One swing phase by variable-order BDF, compiled: the stiff alternative to Dopri5.

The quasi-constant-step numerical differentiation formulas of orders 1 to 5 (Shampine &
Reichelt 1997, "The MATLAB ODE suite", SIAM J. Sci. Comput. 18), step for step as SciPy's
``BDF`` implements them: modified divided differences ``D`` (``D[0] = y_n``), a simplified
Newton iteration with ``LU(I - h / alpha_k J)`` (``J`` by forward differences, refreshed only
when Newton fails with a stale one), the error estimate ``error_const_k d``, and the order
chosen among ``k - 1, k, k + 1`` after ``k + 1`` steps of equal size.

Each accepted step's dense output is the interpolating polynomial through the last ``k + 1``
points, ``y(t_n + (theta - 1) h) = D_0 + sum_i D_i prod_{j<i} (theta - 1 + j) / (j + 1)``,
written in powers of ``theta`` so that ``rk_nb.accepted_step`` locates the events, folds the
swing statistics and samples exactly as for Dopri5. Measured against Dopri5 on the Fig. 4 walk
(``benchmarks/stiff.py``): 1.9x less time per phase (1.4x per walk, where the interpolant's
event location costs accuracy) for errors near 1e-6, slower at 1e-8 and tighter; so Dopri5
stays the default and this is ``method="bdf"``.
"""

from math import inf, sqrt

import numpy as np
from numba import njit

from .closed_loop_nb import closed_loop_rhs, torque_into
from .linalg_nb import lu_factor, lu_solve
from .rk_nb import (NON_FINITE, STEP_LIMIT, T_MAX, UNDERFLOW, accepted_step, append_sample, append_samples,
                    event_value, fold_peak, initial_step)

MAX_ORDER, NEWTON_MAXITER = 5, 4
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


@njit(cache=True)
def step_ratio_matrix(order, factor):
    """SciPy's ``compute_R``: re-expresses ``D`` for a step ``factor`` times as long."""
    M = np.zeros((order + 1, order + 1))
    M[0, :] = 1.0
    for i in range(1, order + 1):
        for j in range(1, order + 1):
            M[i, j] = (i - 1 - factor * j) / i
    for i in range(1, order + 1):
        M[i] *= M[i - 1]
    return M


@njit(cache=True)
def change_step(D, order, factor):
    RU = step_ratio_matrix(order, factor) @ step_ratio_matrix(order, 1.0)
    D[:order + 1] = RU.T @ D[:order + 1]


@njit(cache=True, _nrt=False)
def jacobian_into(P, C, ws, y, f, J, ytmp, fy):
    """Forward differences ``J[:, j] = (f(y + delta e_j) - f(y)) / delta``."""
    nx = y.size
    for j in range(nx):
        delta = sqrt(2.2e-16) * max(abs(y[j]), 1e-5)
        for i in range(nx):
            ytmp[i] = y[i]
        ytmp[j] += delta
        closed_loop_rhs(P, C, ytmp, fy, ws)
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


@njit(cache=True)
def integrate_swing_bdf(P, C, O, switch_angle, y0, ws, y_end, peak, samples, count, t_offset, tail):
    """``rk_nb.integrate_swing`` by BDF: same arguments (less the tableau), same results."""
    n, nx = P.n, y0.size
    n_events = 3 if C.torque_limit < inf and not C.saturate else 2
    rtol, atol, t_max, h_min = O.rtol, O.atol, O.max_step_time, O.h_min
    D = np.zeros((MAX_ORDER + 3, nx))
    coef, basis = np.empty((MAX_ORDER + 1, nx)), np.empty(MAX_ORDER + 1)
    f, fy, ytmp, mid, u_new = np.empty(nx), np.empty(nx), np.empty(nx), np.empty(nx), np.empty(P.m)
    J, LU, piv = np.empty((nx, nx)), np.empty((nx, nx)), np.empty(nx, np.int64)
    y, y_new, d, dy = y0.copy(), np.empty(nx), np.empty(nx), np.empty(nx)
    scale, psi = np.empty(nx), np.empty(nx)
    g_prev, g_new = np.empty(n_events), np.empty(n_events)
    closed_loop_rhs(P, C, y, f, ws)
    peak[:] = 0.0
    fold_peak(ws.u, peak)
    for k in range(n_events):
        g_prev[k] = event_value(k, P, C, switch_angle, O.fall_hip_height, y, ws)
    h = initial_step(P, C, y, f, 1, rtol, atol, ytmp, fy, ws)
    jacobian_into(P, C, ws, y, f, J, ytmp, fy)
    newton_tol = max(10 * 2.2e-16 / rtol, min(0.03, sqrt(rtol)))
    D[0] = y
    D[1] = f * h
    t, order, n_equal, have_lu, current_jac = 0.0, np.int64(1), 0, False, True
    lowest, next_sample, safety, status = inf, np.int64(0), 0.9, T_MAX
    attempts = 0
    while True:
        attempts += 1
        if attempts > O.max_steps:
            status = STEP_LIMIT
            break
        accepted, last, failed = False, False, False
        error_norm = 0.0
        while not accepted:
            if t + h >= t_max:
                change_step(D, order, (t_max - t) / h)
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
                y_new[:] = ytmp
                d[:] = 0.0
                old = -1.0
                for k in range(NEWTON_MAXITER):
                    closed_loop_rhs(P, C, y_new, fy, ws)
                    n_iter = k + 1
                    if not np.all(np.isfinite(fy)):
                        break
                    for j in range(nx):
                        dy[j] = c * fy[j] - psi[j] - d[j]
                    lu_solve(LU, piv, dy)
                    dy_norm = rms(dy, scale)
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
                    closed_loop_rhs(P, C, ytmp, fy, ws)
                    jacobian_into(P, C, ws, ytmp, fy, J, mid, dy)
                    have_lu, current_jac = False, True
            if not converged:
                h *= 0.5
                change_step(D, order, 0.5)
                n_equal, have_lu, last = 0, False, False
                continue
            safety = 0.9 * (2 * NEWTON_MAXITER + 1) / (2 * NEWTON_MAXITER + n_iter)
            for j in range(nx):
                scale[j] = atol + rtol * abs(y_new[j])
            error_norm = ERROR_CONST[order] * rms(d, scale)
            if error_norm > 1:
                factor = max(MIN_FACTOR, safety * error_norm ** (-1.0 / (order + 1)))
                h *= factor
                change_step(D, order, factor)
                n_equal, last = 0, False
            else:
                accepted = True
        if failed:
            status = UNDERFLOW if np.all(np.isfinite(y)) else NON_FINITE
            break
        current_jac = False
        D[order + 2] = d - D[order + 1]
        D[order + 1] = d
        for i in range(order, -1, -1):
            D[i] += D[i + 1]
        interpolant(D, order, basis, coef)
        torque_into(C, y_new[:n], y_new[n:2 * n], y_new[2 * n:], ws, u_new)
        fired, t_next, lowest = accepted_step(P, C, O, switch_angle, coef, t, h, y_new, u_new, g_prev, g_new,
                                              peak, lowest, ytmp, mid, ws)
        if O.sample_dt > 0:
            samples, count, next_sample = append_samples(P, C, coef, t, h, t_next, O.sample_dt, next_sample, ytmp,
                                                         ws, samples, count, t_offset, tail)
        t = t_max if last and fired < 0 else t_next
        y[:] = y_new
        if fired >= 0:
            status = fired
            break
        g_prev[:] = g_new
        if last:
            break
        n_equal += 1
        if n_equal < order + 1:
            continue
        e_minus = ERROR_CONST[order - 1] * rms(D[order], scale) if order > 1 else inf
        e_plus = ERROR_CONST[order + 1] * rms(D[order + 2], scale) if order < MAX_ORDER else inf
        best, delta = -1.0, 0
        for k, e in enumerate((e_minus, error_norm, e_plus)):
            fac = e ** (-1.0 / (order + k)) if e > 0 else inf
            if fac > best:
                best, delta = fac, k - 1
        order += delta
        factor = min(MAX_FACTOR, safety * best)
        h *= factor
        change_step(D, order, factor)
        n_equal, have_lu = 0, False
    y_end[:] = y
    if O.sample_dt > 0:
        samples, count = append_sample(P, C, t_offset + t, y, ws, samples, count, tail)
    return status, t, lowest, samples, count
