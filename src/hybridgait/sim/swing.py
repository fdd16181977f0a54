"""The swing phase of a walker as a system of the integrator: closed loop, guards, statistics.

State ``x = (q, q', z)``: the configuration, its rate and the controller's internal states.
The right-hand side is the plant driven by the controller::

    u = regularize(nominal model, outputs, v),   (v, z') = law(q, q', y, y', z),
    q'' = M^{-1} (G - C q' + B u)                 on the plant (the true robot and slope).

Torques are clipped to ``+-torque_limit`` when the limit saturates. Guards (events):

0. the end of the step: the phase ``c q`` reaching the switching value upward (the paper's
   ``q1 = q1_ref``), or the swing foot reaching the surface moving down more than
   ``min_step`` ahead of the stance foot: ``max(y_foot, min_step - x_foot)`` crossing zero
   downward (the second term keeps the start of the step and a dip below the surface behind
   ``min_step`` from counting);
1. a fall: ``min(hip height - fall height, lowest centre of mass height)`` crossing zero downward;
2. with an unsaturated torque limit, ``limit - max |u_i|`` crossing zero downward.

Each accepted step folds the peak ``|u_i|`` (at the accepted points) and the swing foot's
lowest height (at the accepted points and the steps' midpoints) and, when sampling, appends
the states at ``0, dt, 2 dt, ..`` to the sample buffer; the torques are the ones the
right-hand side computed at the step's end (first same as last) when they are current.
"""

from collections import namedtuple
from math import inf

import numpy as np
from numba import njit

from ..control.outputs import outputs_into
from ..control.regularization import regularize_into
from ..layout import Layout
from ..linalg import lu_factor, lu_solve
from ..model.kernels import differences_into, drift_into, mass_matrix_into, point_advance, point_height, trig_into
from ..dispatch import implements
from .integrator import evaluate, guard, on_step, poly_into, rhs

SWITCH, FOOT_CONTACT = 0, 1
GUARD = Layout("Guard", "kind:int n:int c:n value min_step")
guard_views = GUARD.views

STEP_END, FALL, TORQUE_LIMIT = 0, 1, 2

Swing = namedtuple("Swing", (
    "P N O G law params torque_limit saturate fall_height sample_dt "       # the problem
    "s c cd sd M piv drift XB A piv_out h dh ddh y dy Jy bias v dz work u xtmp f "  # scratch
    "peak lowest samples counts tail"))                                      # statistics, samples


@njit(cache=True)
def new_swing(P, N, O, G, law, params, work_size, n_states, torque_limit, saturate, fall_height, sample_dt,
              sample_rows):
    """A ``Swing`` with its scratch allocated once (a walk reuses it for every step)."""
    n, m, p = P.n, P.m, O.p
    nx = 2 * n + n_states
    return Swing(P, N, O, G, law, params, torque_limit, saturate, fall_height, sample_dt,
                 np.empty(n), np.empty(n), np.empty((n, n)), np.empty((n, n)), np.empty((n, n)),
                 np.empty(n, np.int64), np.empty(n), np.empty((m, n)), np.empty((p, m)), np.empty(p, np.int64),
                 np.empty(p), np.empty(p), np.empty(p), np.empty(p), np.empty(p), np.empty((p, n)), np.empty(p),
                 np.empty(p), np.empty(n_states), np.empty(max(work_size, 1)), np.zeros(m), np.empty(nx), np.empty(nx),
                 np.zeros(m), np.full(1, inf), np.empty((sample_rows, 1 + nx + m + 2)), np.zeros(3, np.int64),
                 np.zeros(3))


@njit(cache=True, _nrt=False, inline="always")
def torque_into(S, x):
    """``S.u``: the controller's torques at ``x`` (and the trigonometric values of ``q`` in ``S``)."""
    n = S.P.n
    q, dq, z = x[:n], x[n:2 * n], x[2 * n:]
    trig_into(q, S.s, S.c)
    differences_into(S.s, S.c, S.cd, S.sd)
    if S.O.p == 0:
        for k in range(S.u.size):
            S.u[k] = 0.0
        return
    outputs_into(S.O, q, dq, S.h, S.dh, S.ddh, S.y, S.dy, S.Jy, S.bias)
    S.law(S.params, q, dq, S.s, S.c, S.y, S.dy, z, S.v, S.dz, S.work)
    regularize_into(S.N, S.s, S.c, S.cd, S.sd, dq, S.Jy, S.bias, S.v, S.u, S.M, S.piv, S.drift, S.XB, S.A, S.piv_out)
    if S.saturate and S.torque_limit < inf:
        for k in range(S.u.size):
            S.u[k] = min(max(S.u[k], -S.torque_limit), S.torque_limit)


@njit(cache=True, _nrt=False)
def torque_at(S, x):
    """``S.u`` at ``x`` off the right-hand side's hot path: through ``integrator.evaluate`` (the
    whole right-hand side, into ``S.f``), whose compiled code the integrator shares, rather than
    another inlined copy of ``torque_into``."""
    evaluate(S, 0.0, x, S.f)


@implements(rhs, Swing, inline="always")
def swing_rhs(system, t, y, dydt):
    S, x, out = system, y, dydt
    P = S.P
    n, m = P.n, P.m
    dq = x[n:2 * n]
    n_z = x.size - 2 * n
    torque_into(S, x)
    for i in range(n_z):
        out[2 * n + i] = S.dz[i]
    acc = out[n:2 * n]
    mass_matrix_into(P, S.cd, S.M)
    lu_factor(S.M, S.piv)
    drift_into(P, S.s, S.c, S.sd, dq, acc)
    for i in range(n):
        bu = 0.0
        for k in range(m):
            bu += P.B[i, k] * S.u[k]
        acc[i] += bu
    lu_solve(S.M, S.piv, acc)
    for i in range(n):
        out[i] = dq[i]
    S.counts[2] += 1


@njit(cache=True, _nrt=False)
def ground_clearance(S, q):
    """``min(hip height - fall height, lowest centre of mass height)``: negative, the walker fell."""
    P = S.P
    for j in range(P.n):
        S.c[j] = np.cos(q[j])
    lowest = inf
    hip = -S.fall_height
    for j in range(P.n):
        hip += P.hip[j] * S.c[j]
    for k in range(P.A.shape[0]):
        lowest = min(lowest, point_height(P.A[k], S.c))
    return min(hip, lowest)


@implements(guard, Swing)
def swing_guard(system, k, t, y):
    S, x = system, y
    n = S.P.n
    if k == STEP_END:
        G = S.G
        if G.kind == SWITCH:
            theta = 0.0
            for j in range(n):
                theta += G.c[j] * x[j]
            return theta - G.value
        for j in range(n):
            S.s[j], S.c[j] = np.sin(x[j]), np.cos(x[j])
        return max(point_height(S.P.foot, S.c), G.min_step - point_advance(S.P.foot, S.s))
    if k == FALL:
        return ground_clearance(S, x[:n])
    torque_at(S, x)
    peak = 0.0
    for i in range(S.u.size):
        peak = max(peak, abs(S.u[i]))
    return S.torque_limit - peak


@njit(cache=True, _nrt=False)
def fold_peak(S):
    for i in range(S.peak.size):
        S.peak[i] = max(S.peak[i], abs(S.u[i]))


@njit(cache=True, _nrt=False)
def append_sample(S, t, x):
    """Row ``(t, x, u(x), step, stance_x)`` of the sample buffer (dropped when it is full)."""
    k = S.counts[0]
    if k >= S.samples.shape[0]:
        return
    torque_at(S, x)
    row = S.samples[k]
    nx, m = x.size, S.u.size
    row[0] = S.tail[0] + t
    for j in range(nx):
        row[1 + j] = x[j]
    for j in range(m):
        row[1 + nx + j] = S.u[j]
    row[1 + nx + m], row[2 + nx + m] = S.tail[1], S.tail[2]
    S.counts[0] = k + 1


@implements(on_step, Swing)
def swing_on_step(system, t, h, coef, t_end, y_end, fresh):
    S = system
    n = S.P.n
    if not fresh:
        torque_at(S, y_end)
    fold_peak(S)
    poly_into(coef, (0.5 * (t + t_end) - t) / h, S.xtmp)
    for j in range(n):
        S.c[j] = np.cos(S.xtmp[j])
    lowest = min(S.lowest[0], point_height(S.P.foot, S.c))
    for j in range(n):
        S.c[j] = np.cos(y_end[j])
    S.lowest[0] = min(lowest, point_height(S.P.foot, S.c))
    dt = S.sample_dt
    if dt > 0:
        k = S.counts[1]
        while k * dt < t_end:
            poly_into(coef, (k * dt - t) / h, S.xtmp)
            append_sample(S, k * dt, S.xtmp)
            k += 1
        S.counts[1] = k
