"""Adaptive explicit Runge-Kutta stepping with dense output and event location.

One generic implementation for any tableau of ``tableau`` (methods as data). Step-size
control follows Hairer, Norsett & Wanner, *Solving ODEs I*, II.4: the error is the RMS of
``h K^T E`` scaled by ``atol + rtol max(|y0|, |y1|)``, and the step grows or shrinks by
``0.9 err^(-1/(q+1))`` within ``[0.2, 10]``. Events are located by a safeguarded
Illinois (modified regula falsi) iteration on the dense output, to ``event_tol`` in time,
never by a sign check on the steps alone.

The functions take plain arrays and a right-hand side ``f(t, y)``, in a form numba can
compile; this file is the plain reference path.
"""

import numpy as np

SAFETY, MIN_FACTOR, MAX_FACTOR = 0.9, 0.2, 10.0
H_MIN = 1e-12  # s, the smallest step before "step_size_underflow"


def rk_step(f, tab, t, y, fy, h):
    """One step: ``(y_new, f_new, K, err_vector)``; ``K`` holds the stages plus ``f(y_new)``."""
    s = tab.B.size
    K = np.empty((s + 1, y.size))
    K[0] = fy
    for i in range(1, s):
        K[i] = f(t + tab.C[i] * h, y + h * (tab.A[i, :i] @ K[:i]))
    y_new = y + h * (tab.B @ K[:s])
    K[s] = f(t + h, y_new)
    return y_new, K[s], K, h * (tab.E @ K)


def error_norm(err, y0, y1, rtol, atol):
    scale = atol + rtol * np.maximum(np.abs(y0), np.abs(y1))
    return np.sqrt(np.mean((err / scale) ** 2))


def dense(tab, y0, h, K, theta):
    """The continuous extension at ``t0 + theta h``."""
    powers = theta ** np.arange(1, tab.P.shape[1] + 1)
    return y0 + h * (K.T @ (tab.P @ powers))


def initial_step(f, t0, y0, f0, order, rtol, atol):
    """Hairer-Norsett-Wanner's starting step size (the one SciPy uses)."""
    scale = atol + np.abs(y0) * rtol
    d0 = np.sqrt(np.mean((y0 / scale) ** 2))
    d1 = np.sqrt(np.mean((f0 / scale) ** 2))
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    f1 = f(t0 + h0, y0 + h0 * f0)
    d2 = np.sqrt(np.mean(((f1 - f0) / scale) ** 2)) / h0
    h1 = max(1e-6, h0 * 1e-3) if d1 <= 1e-15 and d2 <= 1e-15 else (0.01 / max(d1, d2)) ** (1.0 / (order + 1))
    return min(100 * h0, h1)


def locate_root(g, tab, y0, h, K, g0, g1, tol):
    """``theta`` in ``[0, 1]`` where ``g(dense(theta))`` changes sign (``g0``, ``g1`` at the ends)."""
    a, b, ga, gb = 0.0, 1.0, g0, g1
    side = 0
    xtol = tol / abs(h)
    for _ in range(200):
        if b - a <= xtol:
            break
        c = (a * gb - b * ga) / (gb - ga)
        if not a < c < b:
            c = 0.5 * (a + b)
        gc = g(dense(tab, y0, h, K, c))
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


class Segment:
    """The accepted steps of one integration: times, states, stages (for dense output)."""

    def __init__(self, tab, t0, y0):
        self.tab = tab
        self.t = [t0]
        self.y = [y0]
        self.K = []
        self.h = []

    def append(self, t, y, K, h):
        """An accepted step ending at ``t`` (an event may cut it short of its length ``h``)."""
        self.t.append(t)
        self.y.append(y)
        self.K.append(K)
        self.h.append(h)

    def sample(self, times):
        """States at ``times`` (within the segment) from the dense output."""
        t = np.asarray(self.t)
        out = np.empty((len(times), self.y[0].size))
        for j, tj in enumerate(times):
            i = min(max(int(np.searchsorted(t, tj, side="right")) - 1, 0), len(self.K) - 1)
            out[j] = dense(self.tab, self.y[i], self.h[i], self.K[i], (tj - t[i]) / self.h[i])
        return out


def integrate(f, tab, t0, y0, t_max, rtol, atol, events=(), event_tol=1e-12, h_min=H_MIN):
    """Integrate ``y' = f(t, y)`` from ``t0`` until the first event or ``t_max``.

    ``events`` are ``(g, direction)`` pairs; ``direction`` +1 fires on an upward crossing,
    -1 on a downward one. Returns ``(status, segment)`` with ``status`` the index of the event
    that fired, ``"t_max"``, ``"non_finite"`` or ``"step_size_underflow"``; the last point
    of the segment is the event state.
    """
    y = np.array(y0, dtype=float)
    t = float(t0)
    fy = f(t, y)
    seg = Segment(tab, t, y)
    g_prev = [g(y) for g, _ in events]
    h = initial_step(f, t, y, fy, tab.error_order, rtol, atol)
    exponent = -1.0 / (tab.error_order + 1)
    while True:
        if t + h > t_max:
            h = t_max - t
        y_new, f_new, K, err = rk_step(f, tab, t, y, fy, h)
        if not np.all(np.isfinite(y_new)):
            if h > h_min:
                h *= MIN_FACTOR
                continue
            return "non_finite", seg
        en = error_norm(err, y, y_new, rtol, atol)
        if en > 1.0:
            h *= max(MIN_FACTOR, SAFETY * en ** exponent)
            if h < h_min:
                return "step_size_underflow", seg
            continue
        # accepted: look for the earliest event inside [t, t + h]
        fired, theta_fired = None, 2.0
        g_new = [g(y_new) for g, _ in events]
        for k, (g, direction) in enumerate(events):
            crossed = (g_prev[k] < 0 <= g_new[k]) if direction > 0 else (g_prev[k] > 0 >= g_new[k])
            if crossed:
                theta = locate_root(g, tab, y, h, K, g_prev[k], g_new[k], event_tol)
                if theta < theta_fired:
                    fired, theta_fired = k, theta
        if fired is not None:
            seg.append(t + theta_fired * h, dense(tab, y, h, K, theta_fired), K, h)
            return fired, seg
        t, y, fy = t + h, y_new, f_new
        seg.append(t, y, K, h)
        g_prev = g_new
        if t >= t_max:
            return "t_max", seg
        h *= min(MAX_FACTOR, SAFETY * en ** exponent) if en > 0 else MAX_FACTOR

