"""The closed-loop swing phase, compiled: plant plus controller, with no allocation per call.

Reads the packed rows of ``hybridgait.sim.packing`` and writes into a ``Work`` of scratch
arrays allocated once per walk. The mathematics is that of the plain path, term by term:

* plant, ``hybridgait.model.kernels``: ``M_ij = W_ij cos(q_i - q_j) + delta_ij J_i``,
  ``(C q')_i = sum_j W_ij sin(q_i - q_j) q'_j^2``, ``G_i = g w_i sin(q_i - lambda)``,
  ``q'' = M^{-1}(G - C q' + B u)``;
* regularization, ``hybridgait.control.regularization``: on the *nominal* model,
  ``u = (H M^{-1} B)^{-1} (q_e''_des - H M^{-1}(G - C q'))``;
* ``q_e''_des`` of the geometric PID/PD (``control.geometric_pid``, with the paper's metric
  terms shared through ``control.metric.paper_metric_terms``) or of the finite-time law
  (``control.finite_time.bhat_bernstein``, shared as is);
* the integral state ``w_I' = eta_e - Gamma w_I``.

Only ``sin q_i``, ``cos q_i`` (and ``sin q_e``) are evaluated: the differences
``sin(q_i - q_j) = s_i c_j - c_i s_j``, ``cos(q_i - q_j) = c_i c_j + s_i s_j``, shared by the plant
and the nominal model, the gravity terms ``sin(q_i - lambda) = s_i cos(lambda) - c_i sin(lambda)``
and the metric's double angles ``alpha = 2(q1 - q3)``, ``beta = 2(q1 - q2)`` follow by products
(trigonometric calls were a fifth of the time).
"""

from collections import namedtuple
from math import cos, inf, sin

import numpy as np
from numba import njit

from ..control.finite_time import bhat_bernstein
from ..control.metric import paper_metric_terms
from .linalg_nb import lu_factor, lu_solve
from .packing import KIND_GEOMETRIC, METRIC_PAPER, controller_views, plant_views

bhat_bernstein_nb = njit(cache=True)(bhat_bernstein)
paper_metric_terms_nb = njit(cache=True)(paper_metric_terms)

Work = namedtuple("Work", "cd sd sq cq M piv drift XB A_out piv_out e de eta Gamma eddot u evaluations")


@njit(cache=True)
def new_work(P, C):
    n, m, p = P.n, P.m, C.H.shape[0]
    return Work(np.empty((n, n)), np.empty((n, n)), np.empty(n), np.empty(n), np.empty((n, n)), np.empty(n, np.int64),
                np.empty(n), np.empty((m, n)), np.empty((p, m)), np.empty(p, np.int64), np.empty(p),
                np.empty(p), np.empty(p), np.zeros((p, p)), np.empty(p), np.empty(m), np.zeros(1, np.int64))


@njit(cache=True, _nrt=False)
def angle_differences(q, sq, cq, cd, sd):
    """``sq, cq = sin q, cos q``; ``cd_ij = cos(q_i - q_j)``, ``sd_ij = sin(q_i - q_j)``."""
    n = q.size
    for i in range(n):
        sq[i], cq[i] = sin(q[i]), cos(q[i])
    for i in range(n):
        cd[i, i], sd[i, i] = 1.0, 0.0
        for j in range(i + 1, n):
            c = cq[i] * cq[j] + sq[i] * sq[j]
            s = sq[i] * cq[j] - cq[i] * sq[j]
            cd[i, j], cd[j, i], sd[i, j], sd[j, i] = c, c, s, -s


@njit(cache=True, _nrt=False)
def factor_mass_matrix(P, ws):
    """``ws.M`` = LU of ``M(q)``, from the angle differences in ``ws``."""
    n = P.n
    for i in range(n):
        for j in range(n):
            ws.M[i, j] = P.W[i, j] * ws.cd[i, j]
        ws.M[i, i] += P.J[i]
    lu_factor(ws.M, ws.piv)


@njit(cache=True, _nrt=False)
def drift_into(P, ws, dq, out):
    """``G(q) - C(q, q') q'`` from the trigonometric values in ``ws``."""
    n = P.n
    W, sd, sq, cq = P.W, ws.sd, ws.sq, ws.cq
    gc, gs = P.g * P.cos_slope, P.g * P.sin_slope
    for i in range(n):
        c = 0.0
        for j in range(n):
            c += W[i, j] * sd[i, j] * dq[j] * dq[j]
        out[i] = P.w[i] * (gc * sq[i] - gs * cq[i]) - c


@njit(cache=True, _nrt=False)
def desired_output_acceleration(C, q, dq, z, ws):
    """``ws.eddot = q_e''_des`` (after ``angle_differences``).

    Leaves ``q_e``, ``q_e'``, ``eta_e`` and ``Gamma`` in ``ws`` too.
    """
    p, n = C.H.shape
    e, de, eta, G = ws.e, ws.de, ws.eta, ws.Gamma
    for i in range(p):
        a, b = -C.ref[i], 0.0
        for j in range(n):
            a += C.H[i, j] * q[j]
            b += C.H[i, j] * dq[j]
        e[i], de[i] = a, b
    if C.kind != KIND_GEOMETRIC:
        eps = C.epsilon
        for i in range(p):
            ws.eddot[i] = bhat_bernstein_nb(e[i], eps * de[i], C.alpha) / eps ** 2
        return
    if C.metric == METRIC_PAPER:
        mp = C.metric_parameters
        l, r = mp[3], mp[4]
        ca, sa = ws.cd[0, 2], ws.sd[0, 2]
        cb, sb = ws.cd[0, 1], ws.sd[0, 1]
        D, dD, s = paper_metric_terms_nb(mp[0], mp[1], mp[2], l, r, ca * ca - sa * sa, 2.0 * sa * ca,
                                         cb * cb - sb * sb, 2.0 * sb * cb, 2.0 * (dq[0] - dq[2]), 2.0 * (dq[0] - dq[1]))
        eta[0], eta[1] = sin(e[0]) / (D * l * l), sin(e[1]) / (D * r * r)
        G[0, 0], G[0, 1] = 0.5 * dD / D, s / (D * l * l)
        G[1, 0], G[1, 1] = -s / (D * r * r), 0.5 * dD / D
    else:
        for i in range(p):
            eta[i] = sin(e[i])
    for i in range(p):
        g_de = 0.0
        for j in range(p):
            g_de += G[i, j] * de[j]
        acc = -g_de - C.kp * eta[i] - C.kd * de[i]
        if C.n_states:
            acc -= C.ki * z[i]
        ws.eddot[i] = acc


@njit(cache=True, _nrt=False)
def torque_into(C, q, dq, z, ws, u):
    """Hip torques ``u`` of the controller at ``(q, q', z)``, clipped when it saturates."""
    N = C.nominal
    n, m = N.n, N.m
    p = C.H.shape[0]
    angle_differences(q, ws.sq, ws.cq, ws.cd, ws.sd)
    desired_output_acceleration(C, q, dq, z, ws)
    factor_mass_matrix(N, ws)
    drift_into(N, ws, dq, ws.drift)
    lu_solve(ws.M, ws.piv, ws.drift)
    for k in range(m):
        for j in range(n):
            ws.XB[k, j] = N.B[j, k]
        lu_solve(ws.M, ws.piv, ws.XB[k])
    for i in range(p):
        r = ws.eddot[i]
        for j in range(n):
            r -= C.H[i, j] * ws.drift[j]
        u[i] = r
        for k in range(m):
            a = 0.0
            for j in range(n):
                a += C.H[i, j] * ws.XB[k, j]
            ws.A_out[i, k] = a
    lu_factor(ws.A_out, ws.piv_out)
    lu_solve(ws.A_out, ws.piv_out, u)
    if C.saturate and C.torque_limit < inf:
        for k in range(m):
            u[k] = min(max(u[k], -C.torque_limit), C.torque_limit)


@njit(cache=True, _nrt=False)
def closed_loop_rhs(P, C, x, out, ws):
    """``out = f(x)`` for ``x = (q, q', z)``, the compiled twin of ``hybrid.closed_loop``.

    Counts itself in ``ws.evaluations``.
    """
    ws.evaluations[0] += 1
    n, m = P.n, P.m
    q, dq, z = x[:n], x[n:2 * n], x[2 * n:]
    u = ws.u
    torque_into(C, q, dq, z, ws, u)
    acc = out[n:2 * n]
    factor_mass_matrix(P, ws)
    drift_into(P, ws, dq, acc)
    for i in range(n):
        bu = 0.0
        for k in range(m):
            bu += P.B[i, k] * u[k]
        acc[i] += bu
    lu_solve(ws.M, ws.piv, acc)
    for i in range(n):
        out[i] = dq[i]
    for i in range(C.n_states):
        g_z = 0.0
        for j in range(C.n_states):
            g_z += ws.Gamma[i, j] * z[j]
        out[2 * n + i] = ws.eta[i] - g_z


@njit(cache=True, _nrt=False)
def ground_clearance(P, fall_hip_height, q, cq):
    """``min(hip height - fall height, lowest point mass height)``; negative: the walker fell."""
    n = P.n
    for j in range(n):
        cq[j] = cos(q[j])
    hip = -fall_hip_height
    for j in range(n):
        hip += P.hip[j] * cq[j]
    lowest = inf
    for k in range(P.A.shape[0]):
        h = 0.0
        for j in range(n):
            h += P.A[k, j] * cq[j]
        lowest = min(lowest, h)
    return min(hip, lowest)


@njit(cache=True)
def point_height(a, q):
    h = 0.0
    for j in range(q.size):
        h += a[j] * cos(q[j])
    return h


@njit(cache=True)
def point_advance(a, q):
    s = 0.0
    for j in range(q.size):
        s += a[j] * sin(q[j])
    return s


@njit(cache=True)
def closed_loop_packed(plant_row, controller_row, x):
    """``f(x)`` from packed rows, allocating its own scratch: the compiled ``hybrid.closed_loop``."""
    P, C = plant_views(plant_row), controller_views(controller_row)
    out = np.empty(x.size)
    closed_loop_rhs(P, C, x, out, new_work(P, C))
    return out
