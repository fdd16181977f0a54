"""What every integration method shares: settings, dense output, events, the first step.

The integrators (``runge_kutta``, ``bdf``) know nothing about walkers. Each is a kernel of
``system.INTEGRATE_SIGNATURE`` that integrates a *system* by its hooks (``system``), compiled
once for every system: it calls the hooks through pointers. Every method writes its steps' dense
output as a polynomial in ``theta`` (``coef``), so event location (a safeguarded Illinois
iteration on the dense output, to ``event_tol`` in time, never a sign check on the steps alone)
and ``on_step`` are the same for all methods (``accepted_step``).

``integrate(method, system, hooks, directions, y0, t0, t_max, settings, y_end)`` integrates from
``(t0, y0)`` until the first event or ``t_max``, writes the end state to ``y_end`` and returns
``(status, t_end)``: the guard that fired, or ``T_MAX``, ``NON_FINITE``, ``UNDERFLOW``,
``STEP_LIMIT`` (more than ``max_steps`` attempted steps).
"""

from math import sqrt

import numpy as np
from numba import njit

from ..layout import Layout

# integrator statuses besides "event k fired" (k >= 0)
T_MAX, NON_FINITE, UNDERFLOW, STEP_LIMIT = -1, -2, -3, -4
SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0

SETTINGS = Layout("Settings", """
    rtol            relative tolerance
    atol            absolute tolerance
    event_tol       s, the accuracy of an event's time on the dense output
    h_min           s, the smallest step before UNDERFLOW
    max_steps:int   attempted steps of one integration before STEP_LIMIT
""")


@njit(cache=True, _nrt=False)
def poly_into(coef, theta, out):
    """``out = sum_d coef[d] theta^d`` (Horner): a step's dense output at ``t + theta h``."""
    deg = coef.shape[0] - 1
    for j in range(out.size):
        v = coef[deg, j]
        for d in range(deg - 1, -1, -1):
            v = v * theta + coef[d, j]
        out[j] = v


@njit(cache=True, _nrt=False)
def rms_scaled(v, y0, y1, rtol, atol):
    """``sqrt(mean((v / (atol + rtol max(|y0|, |y1|)))^2))``."""
    s = 0.0
    for j in range(v.size):
        r = v[j] / (atol + rtol * max(abs(y0[j]), abs(y1[j])))
        s += r * r
    return sqrt(s / v.size)


@njit(cache=True, _nrt=False)
def all_finite(v):
    for j in range(v.size):
        if not np.isfinite(v[j]):
            return False
    return True


@njit(cache=True, _nrt=False)
def initial_step(system, rhs, t, y0, f0, order, rtol, atol, ytmp, f1):
    """Hairer, Norsett & Wanner's starting step size (*Solving ODEs I*, II.4; SciPy's)."""
    d0 = rms_scaled(y0, y0, y0, rtol, atol)
    d1 = rms_scaled(f0, y0, y0, rtol, atol)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 or not np.isfinite(d1) else 0.01 * d0 / d1
    for j in range(y0.size):
        ytmp[j] = y0[j] + h0 * f0[j]
    rhs(system, t + h0, ytmp, f1)
    for j in range(y0.size):
        ytmp[j] = f1[j] - f0[j]
    d2 = rms_scaled(ytmp, y0, y0, rtol, atol) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1))
    h = min(100 * h0, h1)
    return h if h > 0 else h0   # a non-finite derivative: the first step finds the state non-finite


@njit(cache=True, _nrt=False)
def locate_root(system, hooks, k, coef, t, h, g0, g1, tol, ytmp):
    """``theta`` in ``[0, 1]`` where guard ``k`` changes sign on the dense output.

    ``g0`` (at ``theta = 0``) is nonzero; ``g1`` may be zero (a root at the end of the step).
    The bracket is kept by comparing signs with the ``a`` end, whose value never vanishes.
    """
    a, b, ga, gb = 0.0, 1.0, g0, g1
    side = 0
    xtol = tol / abs(h)
    for _ in range(200):
        if b - a <= xtol:
            break
        c = (a * gb - b * ga) / (gb - ga)
        if not a < c < b:
            c = 0.5 * (a + b)
        poly_into(coef, c, ytmp)
        gc = hooks.guard(system, hooks.rhs, k, t + c * h, ytmp)
        if gc == 0.0:
            return c
        if (gc > 0) != (ga > 0):
            b, gb = c, gc
            if side == -1:
                ga *= 0.5
            side = -1
        else:
            a, ga = c, gc
            if side == 1:
                gb *= 0.5
            side = 1
    return b


@njit(cache=True, _nrt=False)
def guards_into(system, hooks, directions, t, y, g):
    """``g[k]``: guard ``k`` at ``(t, y)`` where it is on (``directions[k] != 0``), else 1."""
    for k in range(g.size):
        g[k] = hooks.guard(system, hooks.rhs, k, t, y) if directions[k] != 0 else 1.0


@njit(cache=True, _nrt=False)
def accepted_step(system, hooks, directions, coef, t, h, y_new, g_prev, g_new, event_tol, ytmp):
    """Events and ``on_step`` of a step accepted from ``t`` to ``t + h``.

    The earliest event inside the step cuts it short: ``y_new`` becomes the event state.
    Returns ``(guard that fired or -1, end time)``; ``g_new`` holds the guards at ``y_new``
    (at the uncut end when no event fired).
    """
    fired, theta_fired = -1, 2.0
    guards_into(system, hooks, directions, t + h, y_new, g_new)
    for k in range(g_new.size):
        crossed = (g_prev[k] < 0 <= g_new[k]) if directions[k] > 0 else (g_prev[k] > 0 >= g_new[k])
        if crossed:
            theta = locate_root(system, hooks, k, coef, t, h, g_prev[k], g_new[k], event_tol, ytmp)
            if theta < theta_fired:
                fired, theta_fired = k, theta
    t_end = t + h
    if fired >= 0:
        t_end = t + theta_fired * h
        poly_into(coef, theta_fired, y_new)
    hooks.on_step(system, hooks.rhs, t, h, coef, t_end, y_new)
    return fired, t_end
