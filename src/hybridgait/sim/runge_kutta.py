"""Adaptive explicit Runge-Kutta integration of a system (``integrator``), for any tableau.

The method is data (``tableau``: a ``TABLEAU`` row); the stepping lives here once, one kernel
for every tableau and every system. Step-size control follows Hairer, Norsett & Wanner,
*Solving ODEs I*, II.4: the error is the RMS of ``h K^T E`` scaled by ``atol + rtol max(|y0|,
|y1|)``, and the step grows or shrinks by ``0.9 err^(-1/(q+1))`` within ``[0.2, 10]`` (``q``
the order of the embedded estimate). The continuous extension ``y(t + theta h) = y + h K^T P
(theta, theta^2, ...)`` is the dense output that events are located on. First-same-as-last
tableaux reuse ``f(y_new)``.
"""

import numpy as np
from numba import njit

from ..kernel import kernel
from ..layout import Layout
from .integrator import (MAX_FACTOR, MIN_FACTOR, NON_FINITE, SAFETY, SETTINGS, STEP_LIMIT, T_MAX, UNDERFLOW,
                         accepted_step, all_finite, guards_into, initial_step, rms_scaled)
from .system import INTEGRATE_SIGNATURE

TABLEAU = Layout("Tableau", """
    stages:int       s
    stages1:int      s + 1 (the first-same-as-last stage f(y_new))
    degree:int       the dense output's degree in theta
    error_order:int  q, the order of the embedded estimate
    C:stages         the nodes
    A:stages,stages  the stage weights
    B:stages         the weights of the propagated solution
    E:stages1        B - B_hat, the error estimate's weights (f(y_new) last)
    P:stages1,degree the dense output's coefficients
""")


@njit(cache=True, _nrt=False)
def rk_step(system, rhs, tab_C, tab_A, tab_B, tab_E, t, y, h, K, y_new, err, ytmp):
    """One step from ``y`` (with ``K[0] = f(y)``): fills ``K`` (stages and ``f(y_new)``), ``y_new``, ``err``."""
    s, nx = tab_B.size, y.size
    for i in range(1, s + 1):          # the stages, then f(y_new) (first same as last): one call site
        last = i == s
        into = y_new if last else ytmp
        for j in range(nx):
            a = 0.0
            for l in range(i):
                a += (tab_B[l] if last else tab_A[i, l]) * K[l, j]
            into[j] = y[j] + h * a
        rhs(system, t + (h if last else tab_C[i] * h), into, K[i])
    for j in range(nx):
        e = 0.0
        for l in range(s + 1):
            e += tab_E[l] * K[l, j]
        err[j] = h * e


@njit(cache=True, _nrt=False)
def dense_coefficients(tab_P, y0, h, K, coef):
    """``coef[d]`` of the continuous extension ``y0 + h K^T P (theta, theta^2, ..) = sum_d coef[d] theta^d``."""
    nx = y0.size
    for j in range(nx):
        coef[0, j] = y0[j]
    for d in range(tab_P.shape[1]):
        for j in range(nx):
            a = 0.0
            for i in range(K.shape[0]):
                a += tab_P[i, d] * K[i, j]
            coef[d + 1, j] = h * a


@kernel(INTEGRATE_SIGNATURE, nrt=True, description="Dopri5")
def integrate_rk(method, system, hooks, directions, y0, t0, t_max, settings, y_end):
    """``integrator``'s integration by the explicit Runge-Kutta pair of the tableau row ``method``."""
    tab_C, tab_A, tab_B, tab_E, tab_P = (TABLEAU.C(method), TABLEAU.A(method), TABLEAU.B(method), TABLEAU.E(method),
                                         TABLEAU.P(method))
    error_order = TABLEAU.error_order(method)
    rtol, atol, event_tol = SETTINGS.rtol(settings), SETTINGS.atol(settings), SETTINGS.event_tol(settings)
    h_min, max_steps = SETTINGS.h_min(settings), SETTINGS.max_steps(settings)
    rhs = hooks.rhs
    nx, s = y0.size, tab_B.size
    K = np.empty((s + 1, nx))
    coef = np.empty((tab_P.shape[1] + 1, nx))
    y, y_new, err = y0.copy(), np.empty(nx), np.empty(nx)
    ytmp, fy = np.empty(nx), np.empty(nx)
    g_prev, g_new = np.empty(directions.size), np.empty(directions.size)
    t = t0
    rhs(system, t, y, fy)
    guards_into(system, hooks, directions, t, y, g_prev)
    h = initial_step(system, rhs, t, y, fy, error_order, rtol, atol, ytmp, y_new)
    exponent = -1.0 / (error_order + 1)
    status = T_MAX
    attempts = 0
    while True:
        attempts += 1
        if attempts > max_steps:
            status = STEP_LIMIT
            break
        if t + h > t_max:
            h = t_max - t
        for j in range(nx):
            K[0, j] = fy[j]
        rk_step(system, rhs, tab_C, tab_A, tab_B, tab_E, t, y, h, K, y_new, err, ytmp)
        if not all_finite(y_new):
            if h > h_min:
                h *= MIN_FACTOR
                continue
            status = NON_FINITE
            break
        en = rms_scaled(err, y, y_new, rtol, atol)
        if en > 1.0:
            h *= max(MIN_FACTOR, SAFETY * en ** exponent)
            if h < h_min:
                status = UNDERFLOW
                break
            continue
        dense_coefficients(tab_P, y, h, K, coef)
        fired, t_next = accepted_step(system, hooks, directions, coef, t, h, y_new, g_prev, g_new, event_tol, ytmp)
        if fired >= 0:
            t = t_next
            for j in range(nx):
                y[j] = y_new[j]
            status = fired
            break
        t = t_next
        for j in range(nx):
            y[j], y_new[j] = y_new[j], y[j]
            fy[j] = K[s, j]
        for k in range(g_prev.size):
            g_prev[k] = g_new[k]
        if t >= t_max:
            break
        h *= min(MAX_FACTOR, SAFETY * en ** exponent) if en > 0 else MAX_FACTOR
    for j in range(nx):
        y_end[j] = y[j]
    return status, t
