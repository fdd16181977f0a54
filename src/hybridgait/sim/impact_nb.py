"""The impact map and its validity checks, compiled (the twin of ``hybridgait.model.impact``).

Rigid impact of the swing foot (Grizzle, Abba & Plestan 2001; the paper's appendix): with the
extended inertia ``D_e`` of the floating tree in ``(q, p_h)`` and ``E = d p_2 / d(q, p_h)``,
solve the saddle-point system::

    [ D_e  -E^T ] [ dq_e+ ]   [ D_e dq_e- ]
    [ E     0   ] [ F     ] = [ 0         ],

then relabel with ``R``. ``D_e`` uses the hip-based moments ``W_h``, ``w_h`` packed with the
plant: ``D_e = [[W_h cos(q_i - q_j) + J, w_h (cos q, -sin q)], [., M_total I_2]]``.
"""

from math import cos, isnan, sin

import numpy as np
from numba import njit

from .linalg_nb import lu_factor, lu_solve
from .packing import plant_views

IMPACT_VALID, NEGATIVE_NORMAL_IMPULSE, FOOT_SLIPS, STANCE_FOOT_STAYS = 0, 1, 2, 3


@njit(cache=True)
def impact_into(P, q, dq, q_plus, dq_plus, impulse):
    """Post-impact, relabelled ``(q+, dq+)`` and the impulse ``(F_t, F_n)``; returns the
    old stance foot's normal velocity after the impact."""
    n = P.n
    N = n + 4
    K = np.zeros((N, N))
    rhs = np.zeros(N)
    for i in range(n):
        ci, si = cos(q[i]), sin(q[i])
        for j in range(n):
            K[i, j] = P.W_h[i, j] * cos(q[i] - q[j])
        K[i, i] += P.J[i]
        K[i, n], K[i, n + 1] = P.w_h[i] * ci, -P.w_h[i] * si
        K[n, i], K[n + 1, i] = K[i, n], K[i, n + 1]
        a = P.foot[i] - P.hip[i]
        # E = [d p_foot/dq (relative to the hip), I_2]: rows n+2, n+3; columns of -E^T
        K[n + 2, i], K[n + 3, i] = a * ci, -a * si
        K[i, n + 2], K[i, n + 3] = -a * ci, a * si
    K[n, n] = K[n + 1, n + 1] = P.total_mass
    K[n + 2, n], K[n + 3, n + 1] = 1.0, 1.0
    K[n, n + 2], K[n + 1, n + 3] = -1.0, -1.0
    dqe = np.empty(n + 2)
    dqe[:n] = dq
    vx, vy = 0.0, 0.0
    for j in range(n):
        vx += P.hip[j] * cos(q[j]) * dq[j]
        vy -= P.hip[j] * sin(q[j]) * dq[j]
    dqe[n], dqe[n + 1] = vx, vy
    for i in range(n + 2):
        s = 0.0
        for j in range(n + 2):
            s += K[i, j] * dqe[j]
        rhs[i] = s
    piv = np.empty(N, np.int64)
    lu_factor(K, piv)
    lu_solve(K, piv, rhs)
    old_stance_vy = rhs[n + 1]
    for j in range(n):
        old_stance_vy += P.hip[j] * sin(q[j]) * rhs[j]
    for i in range(n):
        a, b = 0.0, 0.0
        for j in range(n):
            a += P.R[i, j] * q[j]
            b += P.R[i, j] * rhs[j]
        q_plus[i], dq_plus[i] = a, b
    impulse[0], impulse[1] = rhs[n + 2], rhs[n + 3]
    return old_stance_vy


@njit(cache=True)
def impact_violation(O, impulse, old_stance_vy):
    """The first violated condition, in the order of ``ImpactResult.violation``; 0 if none."""
    F_t, F_n = impulse[0], impulse[1]
    if O.positive_normal_impulse and not F_n > 0:
        return NEGATIVE_NORMAL_IMPULSE
    if not isnan(O.friction) and abs(F_t) > O.friction * F_n:
        return FOOT_SLIPS
    if O.stance_foot_lifts and not old_stance_vy > 0:
        return STANCE_FOOT_STAYS
    return IMPACT_VALID


@njit(cache=True)
def impact_packed(plant_row, q, dq):
    """``(q+, dq+, (F_t, F_n), old stance foot's normal velocity)`` from a packed plant row."""
    P = plant_views(plant_row)
    q_plus, dq_plus, impulse = np.empty(P.n), np.empty(P.n), np.empty(2)
    vy = impact_into(P, q, dq, q_plus, dq_plus, impulse)
    return q_plus, dq_plus, impulse, vy
