"""One swing phase, compiled: adaptive explicit Runge-Kutta with dense output and events.

The twin of ``hybridgait.sim.rk.integrate`` for the closed loop of ``closed_loop_nb``, step
for step: the same tableau arrays (``sim.tableau``), the same step-size control (Hairer,
Norsett & Wanner, *Solving ODEs I*, II.4; ``rk.SAFETY``, ``MIN_FACTOR``, ``MAX_FACTOR``), the
same starting step, and the same Illinois iteration on the dense output for the events

    0: switching ``q1 - q1_ref``, upward;   1: ground clearance, downward;
    2: torque margin ``limit - max |u|``, downward (only for an unsaturated torque limit).

Each accepted step's dense output is a polynomial in ``theta`` (``dense_coefficients``,
``poly_into``), so ``accepted_step`` (events, statistics) and ``append_samples`` serve any
stepper that can write one (``bdf_nb`` does). On top of what the plain path keeps in a ``Segment``, it folds each
accepted step into the swing statistics as it goes (peak ``|u|`` over the accepted points, lowest swing-foot height
over the accepted points and step midpoints, as ``hybrid._swing_statistics`` does) and,
when asked, appends uniformly sampled states to a growing buffer, so that nothing of the
segment has to be stored.
"""

from math import inf, sqrt

import numpy as np
from numba import njit

from .closed_loop_nb import closed_loop_rhs, ground_clearance, point_height, torque_into
from .rk import MAX_FACTOR, MIN_FACTOR, SAFETY

SWITCHED, FELL, TORQUE_LIMIT, T_MAX, NON_FINITE, UNDERFLOW, STEP_LIMIT = 0, 1, 2, 3, 4, 5, 6
DIRECTIONS = (1.0, -1.0, -1.0)


@njit(cache=True, _nrt=False)
def event_value(k, P, C, switch_angle, fall_hip_height, x, ws):
    """Event function ``k`` at ``x`` (``ws`` as scratch; the RHS rewrites all of it)."""
    n = P.n
    if k == 0:
        return x[0] - switch_angle
    if k == 1:
        return ground_clearance(P, fall_hip_height, x[:n], ws.cq)
    torque_into(C, x[:n], x[n:2 * n], x[2 * n:], ws, ws.u)
    peak = 0.0
    for i in range(ws.u.size):
        peak = max(peak, abs(ws.u[i]))
    return C.torque_limit - peak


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


@njit(cache=True, _nrt=False)
def poly_into(coef, theta, out):
    """``out = sum_d coef[d] theta^d`` (Horner): a step's dense output at ``t0 + theta h``."""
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
def initial_step(P, C, y0, f0, order, rtol, atol, ytmp, f1, ws):
    """Hairer-Norsett-Wanner's starting step size, as ``rk.initial_step``."""
    d0 = rms_scaled(y0, y0, y0, rtol, atol)
    d1 = rms_scaled(f0, y0, y0, rtol, atol)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    for j in range(y0.size):
        ytmp[j] = y0[j] + h0 * f0[j]
    closed_loop_rhs(P, C, ytmp, f1, ws)
    for j in range(y0.size):
        ytmp[j] = f1[j] - f0[j]
    d2 = rms_scaled(ytmp, y0, y0, rtol, atol) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / (order + 1))
    return min(100 * h0, h1)


@njit(cache=True, _nrt=False)
def rk_step(P, C, tab_C, tab_A, tab_B, tab_E, y, h, K, y_new, err, ytmp, ws):
    """One step from ``y`` (with ``K[0] = f(y)``): fills ``K`` (stages and ``f(y_new)``), ``y_new``, ``err``."""
    s, nx = tab_B.size, y.size
    for i in range(1, s):
        for j in range(nx):
            a = 0.0
            for l in range(i):
                a += tab_A[i, l] * K[l, j]
            ytmp[j] = y[j] + h * a
        closed_loop_rhs(P, C, ytmp, K[i], ws)
    for j in range(nx):
        b = 0.0
        for l in range(s):
            b += tab_B[l] * K[l, j]
        y_new[j] = y[j] + h * b
    closed_loop_rhs(P, C, y_new, K[s], ws)
    for j in range(nx):
        e = 0.0
        for l in range(s + 1):
            e += tab_E[l] * K[l, j]
        err[j] = h * e


@njit(cache=True, _nrt=False)
def locate_root(k, P, C, switch_angle, fall_hip_height, coef, h, g0, g1, tol, ytmp, ws):
    """``theta`` in ``[0, 1]`` where event ``k`` changes sign on the dense output (``rk.locate_root``)."""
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
        gc = event_value(k, P, C, switch_angle, fall_hip_height, ytmp, ws)
        if gc == 0.0:
            return c
        if (gc > 0) == (gb > 0):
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
def all_finite(v):
    for j in range(v.size):
        if not np.isfinite(v[j]):
            return False
    return True


@njit(cache=True, _nrt=False)
def fold_peak(u, peak):
    for i in range(peak.size):
        peak[i] = max(peak[i], abs(u[i]))


@njit(cache=True)
def append_sample(P, C, t, x, ws, samples, count, tail):
    """Row ``(t, x, u(x), tail...)`` at ``samples[count]``, doubling the buffer when full."""
    n, nx, m = P.n, x.size, P.m
    if count == samples.shape[0]:
        grown = np.empty((2 * samples.shape[0] + 16, samples.shape[1]))
        grown[:count] = samples[:count]
        samples = grown
    torque_into(C, x[:n], x[n:2 * n], x[2 * n:], ws, ws.u)
    row = samples[count]
    row[0] = t
    row[1:1 + nx] = x
    row[1 + nx:1 + nx + m] = ws.u
    row[1 + nx + m:] = tail
    return samples, count + 1


@njit(cache=True, _nrt=False)
def accepted_step(P, C, O, switch_angle, coef, t, h, y_new, u_new, g_prev, g_new, peak, lowest, ytmp, mid, ws):
    """Events and swing statistics of a step accepted from ``t`` to ``t + h``.

    ``coef`` is the step's dense output (``poly_into``), ``u_new`` the torque at ``y_new``.
    The earliest event inside the step cuts it short: ``y_new`` becomes the event state.
    Returns ``(event or -1, end time, lowest swing-foot height)``.
    """
    n = P.n
    fired, theta_fired = -1, 2.0
    for k in range(g_new.size):
        g_new[k] = event_value(k, P, C, switch_angle, O.fall_hip_height, y_new, ws)
        crossed = (g_prev[k] < 0 <= g_new[k]) if DIRECTIONS[k] > 0 else (g_prev[k] > 0 >= g_new[k])
        if crossed:
            theta = locate_root(k, P, C, switch_angle, O.fall_hip_height, coef, h, g_prev[k], g_new[k],
                                O.event_tol, ytmp, ws)
            if theta < theta_fired:
                fired, theta_fired = k, theta
    t_next = t + h
    if fired >= 0:
        t_next = t + theta_fired * h
        poly_into(coef, theta_fired, y_new)
        torque_into(C, y_new[:n], y_new[n:2 * n], y_new[2 * n:], ws, u_new)
    fold_peak(u_new, peak)
    poly_into(coef, (0.5 * (t + t_next) - t) / h, mid)
    lowest = min(lowest, point_height(P.foot, mid[:n]), point_height(P.foot, y_new[:n]))
    return fired, t_next, lowest


@njit(cache=True)
def append_samples(P, C, coef, t, h, t_next, dt, next_sample, ytmp, ws, samples, count, t_offset, tail):
    """The samples ``next_sample dt, ..`` before ``t_next`` of a step from ``t``; ``(samples, count, next)``."""
    while next_sample * dt < t_next:
        poly_into(coef, (next_sample * dt - t) / h, ytmp)
        samples, count = append_sample(P, C, t_offset + next_sample * dt, ytmp, ws, samples, count, tail)
        next_sample += 1
    return samples, count, next_sample


@njit(cache=True)
def integrate_swing(P, C, O, switch_angle, tab_C, tab_A, tab_B, tab_E, tab_P, error_order, y0, ws,
                    y_end, peak, samples, count, t_offset, tail):
    """Integrate one swing phase from ``y0`` until the first event or ``max_step_time``.

    Writes the end state to ``y_end`` and the peak torques to ``peak``; returns
    ``(status, t_end, lowest swing-foot height, samples, count)``. With ``O.sample_dt > 0``
    the states at ``0, dt, 2 dt, ..`` and at ``t_end`` are appended to ``samples`` (times
    shifted by ``t_offset``, rows ending with ``tail``). The torque at each accepted point is
    the one the right-hand side computed there for the next step's first stage (FSAL).
    """
    nx, s = y0.size, tab_B.size
    n_events = 3 if C.torque_limit < inf and not C.saturate else 2
    rtol, atol, t_max, h_min = O.rtol, O.atol, O.max_step_time, O.h_min
    K = np.empty((s + 1, nx))
    coef = np.empty((tab_P.shape[1] + 1, nx))
    y, y_new, err = y0.copy(), np.empty(nx), np.empty(nx)
    ytmp, mid, u_new = np.empty(nx), np.empty(nx), np.empty(P.m)
    g_prev, g_new = np.empty(n_events), np.empty(n_events)
    t = 0.0
    closed_loop_rhs(P, C, y, K[0], ws)
    fy = K[0].copy()
    peak[:] = 0.0
    fold_peak(ws.u, peak)
    lowest = inf
    next_sample = np.int64(0)
    for k in range(n_events):
        g_prev[k] = event_value(k, P, C, switch_angle, O.fall_hip_height, y, ws)
    h = initial_step(P, C, y, fy, error_order, rtol, atol, ytmp, y_new, ws)
    exponent = -1.0 / (error_order + 1)
    status = T_MAX
    attempts = 0
    while True:
        attempts += 1
        if attempts > O.max_steps:
            status = STEP_LIMIT
            break
        if t + h > t_max:
            h = t_max - t
        K[0] = fy
        rk_step(P, C, tab_C, tab_A, tab_B, tab_E, y, h, K, y_new, err, ytmp, ws)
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
        u_new[:] = ws.u
        dense_coefficients(tab_P, y, h, K, coef)
        fired, t_next, lowest = accepted_step(P, C, O, switch_angle, coef, t, h, y_new, u_new, g_prev, g_new,
                                              peak, lowest, ytmp, mid, ws)
        if O.sample_dt > 0:
            samples, count, next_sample = append_samples(P, C, coef, t, h, t_next, O.sample_dt, next_sample, ytmp,
                                                         ws, samples, count, t_offset, tail)
        if fired >= 0:
            t, y = t_next, y_new
            status = fired
            break
        t = t_next
        y, y_new = y_new, y
        fy[:] = K[s]
        g_prev[:] = g_new
        if t >= t_max:
            break
        h *= min(MAX_FACTOR, SAFETY * en ** exponent) if en > 0 else MAX_FACTOR
    y_end[:] = y
    if O.sample_dt > 0:
        samples, count = append_sample(P, C, t_offset + t, y, ws, samples, count, tail)
    return status, t, lowest, samples, count
