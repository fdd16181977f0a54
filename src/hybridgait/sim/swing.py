"""The swing phase of a walker as a system of the integrator: closed loop, guards, statistics.

State ``x = (q, q', z)``: the configuration, its rate and the controller's internal states.
The right-hand side is the plant driven by the controller::

    u = regularize(nominal model, outputs, v),   (v, z') = law(q, q', y, y', z),
    q'' = M^{-1} (G - C q' + B u)                 on the plant (the true robot and slope).

Torques are clipped to ``+-torque_limit`` when the limit saturates. The right-hand side keeps
the state it was last evaluated at, its torques, accelerations and the sines and cosines of
``q`` (``current``), so that the guards and statistics at a state the integrator has just
evaluated cost no second evaluation. Guards (events); a guard that does not apply is off
(``guard_directions``: direction 0, never evaluated):

0. the end of the step: the phase ``c q`` reaching the switching value upward (the paper's
   ``q1 = q1_ref``), or the swing foot reaching the surface moving down more than
   ``min_step`` ahead of the stance foot: ``max(y_foot, min_step - x_foot)`` crossing zero
   downward (the second term keeps the start of the step and a dip below the surface behind
   ``min_step`` from counting);
1. a fall: ``min(hip height - fall height, lowest centre of mass height)`` crossing zero downward;
2. with an unsaturated torque limit, ``limit - max |u_i|`` crossing zero downward;
3. with a speed limit, ``limit - max |(B^T q')_i|``;
4. with a friction coefficient, the stance foot's normal force ``F_n`` (lifts);
5. with a friction coefficient, ``mu F_n - |F_t|`` (slips);
6. with scuffing failing, ``max(y_foot + clearance, min_step - (x_foot - x_lift), x_foot - min_step)``:
   the swing foot below ``-clearance`` more than ``min_step`` past where it lifted off
   (``x_lift``, at the step's start) and behind the step's end region (``min_step`` ahead of the
   stance foot, where a foot that touches the surface ends the step, or, by a switching guard,
   touches down early: the paper's Assumption 1, not checked).

Each accepted step folds, at its end point, the peak ``|u_i|``, the peak joint rate
``|(B^T q')_i|`` and mechanical power ``|u_i (B^T q')_i|``, the range of the stance force's
normal component and the largest ``|F_t| / F_n`` (infinite where ``F_n <= 0``), and the swing
foot's lowest height (at the end point and the step's midpoint); when sampling, it appends the
states at ``0, dt, 2 dt, ..`` to the sample buffer.
"""

from collections import namedtuple
from math import inf

import numpy as np
from numba import njit

from ..control.outputs import outputs_into
from ..control.regularization import regularize_into
from ..layout import Layout
from ..linalg import lu_factor, lu_solve
from ..model.kernels import (differences_into, drift_into, mass_matrix_into, point_advance, point_height,
                             stance_force_into, trig_into)
from ..dispatch import implements
from .integrator import evaluate, guard, on_step, poly_into, rhs

SWITCH, FOOT_CONTACT = 0, 1
GUARD = Layout("Guard", "kind:int n:int c:n value min_step")
guard_views = GUARD.views

STEP_END, FALL, TORQUE_LIMIT, SPEED_LIMIT, STANCE_LIFTS, STANCE_SLIPS, SCUFFS = range(7)
GUARDS = 7
#: the sample buffer's row: ``(t, x, u, F_t, F_n, step, stance_x)``: four columns past ``u``
SAMPLE_EXTRA = 4

Swing = namedtuple("Swing", (
    "P N O G L law params fall_height sample_dt "                                  # the problem
    "s c cd sd M piv drift XB A piv_out h dh ddh y dy Jy bias v dz work u acc at F sg cg xtmp f "  # scratch
    "peak speed power force lowest lift samples counts tail"))                           # statistics, samples


@njit(cache=True)
def swing_buffer_sizes(n, m, p, n_states, work_size, sample_rows):
    """``(floats, ints)``: the entries of a Swing's scratch, statistics and samples (``swing_on``)."""
    nx = 2 * n + n_states
    floats = (6 * n + 3 * n * n + m * n + p * m + 7 * p + p * n + n_states + max(work_size, 1) + 4 * m + 3 * nx + 10
              + sample_rows * (1 + nx + m + SAMPLE_EXTRA))
    return floats, n + p + 3


@njit(cache=True, inline="always")
def _vector(buffer, at, size):
    return buffer[at:at + size], at + size


@njit(cache=True, inline="always")
def _matrix(buffer, at, rows, cols):
    return buffer[at:at + rows * cols].reshape((rows, cols)), at + rows * cols


@njit(cache=True)
def swing_on(P, N, O, G, L, law, params, work_size, n_states, fall_height, sample_dt, sample_rows, floats, ints):
    """A ``Swing`` whose scratch, statistics and samples are views of the buffers ``floats`` and
    ``ints`` (sized by ``swing_buffer_sizes``), as they are: ``new_swing`` allocates and
    initializes them; a caller that keeps its own buffers (a ``cfunc`` right-hand side for
    another solver, which gets only a pointer at each call) carves the same Swing every time."""
    n, m, p = P.n, P.m, O.p
    nx = 2 * n + n_states
    s, a = _vector(floats, 0, n)
    c, a = _vector(floats, a, n)
    cd, a = _matrix(floats, a, n, n)
    sd, a = _matrix(floats, a, n, n)
    M, a = _matrix(floats, a, n, n)
    drift, a = _vector(floats, a, n)
    XB, a = _matrix(floats, a, m, n)
    A, a = _matrix(floats, a, p, m)
    h, a = _vector(floats, a, p)
    dh, a = _vector(floats, a, p)
    ddh, a = _vector(floats, a, p)
    y, a = _vector(floats, a, p)
    dy, a = _vector(floats, a, p)
    Jy, a = _matrix(floats, a, p, n)
    bias, a = _vector(floats, a, p)
    v, a = _vector(floats, a, p)
    dz, a = _vector(floats, a, n_states)
    work, a = _vector(floats, a, max(work_size, 1))
    u, a = _vector(floats, a, m)
    acc, a = _vector(floats, a, n)
    at, a = _vector(floats, a, nx)
    F, a = _vector(floats, a, 2)
    sg, a = _vector(floats, a, n)
    cg, a = _vector(floats, a, n)
    xtmp, a = _vector(floats, a, nx)
    f, a = _vector(floats, a, nx)
    peak, a = _vector(floats, a, m)
    speed, a = _vector(floats, a, m)
    power, a = _vector(floats, a, m)
    force, a = _vector(floats, a, 3)
    lowest, a = _vector(floats, a, 1)
    lift, a = _vector(floats, a, 1)
    tail, a = _vector(floats, a, 3)
    samples, a = _matrix(floats, a, sample_rows, 1 + nx + m + SAMPLE_EXTRA)
    piv, b = _vector(ints, 0, n)
    piv_out, b = _vector(ints, b, p)
    counts, b = _vector(ints, b, 3)
    if a != floats.size or b != ints.size:
        raise ValueError("swing_on: the buffers are not of swing_buffer_sizes")
    return Swing(P, N, O, G, L, law, params, fall_height, sample_dt,
                 s, c, cd, sd, M, piv, drift, XB, A, piv_out, h, dh, ddh, y, dy, Jy, bias, v, dz, work, u, acc, at, F,
                 sg, cg, xtmp, f, peak, speed, power, force, lowest, lift, samples, counts, tail)


@njit(cache=True)
def new_swing(P, N, O, G, L, law, params, work_size, n_states, fall_height, sample_dt, sample_rows):
    """A ``Swing`` with its scratch allocated once (a walk reuses it for every step)."""
    floats, ints = swing_buffer_sizes(P.n, P.m, O.p, n_states, work_size, sample_rows)
    S = swing_on(P, N, O, G, L, law, params, work_size, n_states, fall_height, sample_dt, sample_rows,
                 np.empty(floats), np.empty(ints, np.int64))
    clear_swing(S)
    return S


@njit(cache=True)
def clear_swing(S):
    """A new Swing's torques, accelerations, statistics and counts zero, its last evaluated
    state none (``current``)."""
    for z in (S.u, S.acc, S.F, S.peak, S.speed, S.power, S.force, S.lift, S.tail):
        z[:] = 0.0
    S.at[:] = np.nan
    S.lowest[0] = inf
    S.counts[:] = 0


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
    limit = S.L.torque_limit
    if S.L.saturate != 0 and limit < inf:
        for k in range(S.u.size):
            S.u[k] = min(max(S.u[k], -limit), limit)


@njit(cache=True, _nrt=False, inline="always")
def current(S, x):
    """Make ``S.u``, ``S.acc``, ``S.s``, ``S.c`` those at ``x``: nothing to do where the right-hand
    side was last evaluated at ``x``; else through ``integrator.evaluate`` (the whole right-hand
    side, into ``S.f``), whose compiled code the integrator shares, rather than another inlined
    copy of it."""
    for j in range(x.size):
        if S.at[j] != x[j]:
            evaluate(S, 0.0, x, S.f)
            return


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
        S.acc[i] = acc[i]
    for j in range(x.size):
        S.at[j] = x[j]
    S.counts[2] += 1


@njit(cache=True, _nrt=False)
def ground_clearance(S, q):
    """``min(hip height - fall height, lowest centre of mass height)``: negative, the walker fell."""
    P = S.P
    for j in range(P.n):
        S.cg[j] = np.cos(q[j])
    lowest = inf
    hip = -S.fall_height
    for j in range(P.n):
        hip += P.hip[j] * S.cg[j]
    for k in range(P.A.shape[0]):
        lowest = min(lowest, point_height(P.A[k], S.cg))
    return min(hip, lowest)


@njit(cache=True)
def guard_directions(G, L):
    """The direction of each guard's event (``integrator.integrate``): the step's end upward
    for a switching guard, downward otherwise; a fall and the limits downward; 0 for the limits
    that are off (no torque limit or a saturating one, no speed limit, no friction, scuffing
    ignored), which the integrator then never evaluates."""
    d = np.full(GUARDS, -1.0)
    d[STEP_END] = 1.0 if G.kind == SWITCH else -1.0
    if not (L.torque_limit < inf and L.saturate == 0):
        d[TORQUE_LIMIT] = 0.0
    if not L.speed_limit < inf:
        d[SPEED_LIMIT] = 0.0
    if L.friction != L.friction:
        d[STANCE_LIFTS], d[STANCE_SLIPS] = 0.0, 0.0
    if L.scuff == 0:
        d[SCUFFS] = 0.0
    return d


@njit(cache=True, _nrt=False, inline="always")
def joint_rate(S, dq, k):
    """Actuator ``k``'s joint rate ``(B^T q')_k``."""
    w = 0.0
    for i in range(dq.size):
        w += S.P.B[i, k] * dq[i]
    return w


@njit(cache=True, _nrt=False, inline="always")
def stance_force_at(S, x):
    """``S.F = (F_t, F_n)`` on the stance foot at ``x`` (see ``kernels.stance_force_into``)."""
    current(S, x)
    n = S.P.n
    stance_force_into(S.P, S.s, S.c, x[n:2 * n], S.acc, S.F)


@implements(guard, Swing, inline="always")
def swing_guard(system, k, t, y):
    S, x = system, y
    n, L = S.P.n, S.L
    if k == STEP_END:
        G = S.G
        if G.kind == SWITCH:
            theta = 0.0
            for j in range(n):
                theta += G.c[j] * x[j]
            return theta - G.value
        for j in range(n):
            S.sg[j], S.cg[j] = np.sin(x[j]), np.cos(x[j])
        return max(point_height(S.P.foot, S.cg), G.min_step - point_advance(S.P.foot, S.sg))
    if k == FALL:
        return ground_clearance(S, x[:n])
    if k == TORQUE_LIMIT:
        current(S, x)
        peak = 0.0
        for i in range(S.u.size):
            peak = max(peak, abs(S.u[i]))
        return L.torque_limit - peak
    if k == SPEED_LIMIT:
        peak = 0.0
        for i in range(S.u.size):
            peak = max(peak, abs(joint_rate(S, x[n:2 * n], i)))
        return L.speed_limit - peak
    if k == STANCE_LIFTS or k == STANCE_SLIPS:
        stance_force_at(S, x)
        return S.F[1] if k == STANCE_LIFTS else L.friction * S.F[1] - abs(S.F[0])
    for j in range(n):
        S.sg[j], S.cg[j] = np.sin(x[j]), np.cos(x[j])
    advance = point_advance(S.P.foot, S.sg)
    return max(point_height(S.P.foot, S.cg) + L.clearance, S.G.min_step - (advance - S.lift[0]),
               advance - S.G.min_step)


@njit(cache=True, _nrt=False)
def violated_at_start(S, directions, x):
    """The first of the torque, speed and stance-force guards that is on (``directions``) and
    already violated (negative) at ``x``, where a step starts, or -1: a guard negative from the
    start never crosses zero."""
    for k in (TORQUE_LIMIT, SPEED_LIMIT, STANCE_LIFTS, STANCE_SLIPS):
        if directions[k] != 0 and swing_guard(S, k, 0.0, x) < 0:
            return k
    return -1


@njit(cache=True, _nrt=False, inline="always")
def fold_stats(S, x):
    """Fold the torques, joint rates, powers and stance force at ``x`` into the step's statistics."""
    stance_force_at(S, x)
    n = S.P.n
    for i in range(S.u.size):
        w = joint_rate(S, x[n:2 * n], i)
        S.peak[i] = max(S.peak[i], abs(S.u[i]))
        S.speed[i] = max(S.speed[i], abs(w))
        S.power[i] = max(S.power[i], abs(S.u[i] * w))
    ft, fn = S.F[0], S.F[1]
    S.force[0], S.force[1] = min(S.force[0], fn), max(S.force[1], fn)
    S.force[2] = max(S.force[2], abs(ft) / fn if fn > 0 else inf)


@njit(cache=True, _nrt=False)
def start_stats(S, x):
    """Reset the step's statistics, fold in its initial state ``x`` and note where the swing
    foot lifts off."""
    for j in range(S.P.n):
        S.sg[j] = np.sin(x[j])
    S.lift[0] = point_advance(S.P.foot, S.sg)
    for i in range(S.peak.size):
        S.peak[i], S.speed[i], S.power[i] = 0.0, 0.0, 0.0
    S.force[0], S.force[1], S.force[2] = inf, -inf, 0.0
    S.lowest[0] = inf
    fold_stats(S, x)


@njit(cache=True, _nrt=False)
def append_sample(S, t, x):
    """Row ``(t, x, u(x), F(x), step, stance_x)`` of the sample buffer (dropped when it is full)."""
    k = S.counts[0]
    if k >= S.samples.shape[0]:
        return
    stance_force_at(S, x)
    row = S.samples[k]
    nx, m = x.size, S.u.size
    row[0] = S.tail[0] + t
    for j in range(nx):
        row[1 + j] = x[j]
    for j in range(m):
        row[1 + nx + j] = S.u[j]
    row[1 + nx + m], row[2 + nx + m] = S.F[0], S.F[1]
    row[3 + nx + m], row[4 + nx + m] = S.tail[1], S.tail[2]
    S.counts[0] = k + 1


@implements(on_step, Swing, inline="always")
def swing_on_step(system, t, h, coef, t_end, y_end):
    S = system
    n = S.P.n
    fold_stats(S, y_end)
    poly_into(coef, (0.5 * (t + t_end) - t) / h, S.xtmp)
    for j in range(n):
        S.cg[j] = np.cos(S.xtmp[j])
    lowest = min(S.lowest[0], point_height(S.P.foot, S.cg))
    for j in range(n):
        S.cg[j] = np.cos(y_end[j])
    S.lowest[0] = min(lowest, point_height(S.P.foot, S.cg))
    dt = S.sample_dt
    if dt > 0:
        k = S.counts[1]
        while k * dt < t_end:
            poly_into(coef, (k * dt - t) / h, S.xtmp)
            append_sample(S, k * dt, S.xtmp)
            k += 1
        S.counts[1] = k
