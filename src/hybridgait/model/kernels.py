"""The physics of a planar tree of links in absolute angles, written once, compiled with numba.

Every point of the robot is ``p = sum_i a_i (sin q_i, cos q_i)`` in the surface frame (x
along the surface, y along its normal, stance foot at the origin); see ``tree``. With the
point masses ``m_k`` at rows ``a_k`` of ``A`` and the constant inertia ``J`` (link and rotor
inertias), the Lagrangian needs two constant arrays:

* ``W = A^T diag(m) A`` (n x n), so that ``M_ij = W_ij cos(q_i - q_j) + J_ij``;
* ``w = A^T m`` (n), the first moments, so that ``V = g sum_i w_i cos(q_i - lambda)``.

Euler-Lagrange gives (checked against sympy Lagrangians in the tests)::

    M(q) q'' + C(q, q') q' = G(q) + B u,
    C_ij = W_ij sin(q_i - q_j) q'_j,     G_i = -dV/dq_i = g w_i sin(q_i - lambda).

The row layout ``ROBOT`` is the robot's compiled form (``planar.PlanarBiped.row``). The
functions ending in ``_into`` write into arrays they are given and allocate nothing (the
swing phase's right-hand side calls them); the others are what the Python API calls.
Only ``sin q_i`` and ``cos q_i`` are evaluated: angle differences follow by products.

The impact (Grizzle, Abba & Plestan 2001; the paper's appendix): at the impact the robot is a
free-floating tree in ``(q, p_h)`` (``p_h`` the hip position) with the extended inertia
``D_e``; the impulsive ground force ``F`` acts at the swing foot only, which neither slips
nor rebounds, and the torques are not impulsive::

    [ D_e  -E^T ] [ dq_e+ ]   [ D_e dq_e- ]
    [ E     0   ] [ F     ] = [ 0         ],     E = d p_foot / d(q, p_h),

then the legs are relabelled with ``R``. ``D_e`` uses the hip-based moments ``W_h``, ``w_h``
(coefficient rows relative to the hip): ``D_e = [[W_h cos(q_i - q_j) + J, w_h (cos q, -sin q)],
[., M_total I_2]]``.
"""

from math import cos, sin

import numpy as np
from numba import njit

from ..layout import Layout
from ..linalg import lu_factor, lu_solve

ROBOT = Layout("Robot", "n:int K:int m:int g slope cos_slope sin_slope total_mass W:n,n w:n J:n,n A:K,n "
                        "masses:K hip:n foot:n B:n,m R:n,n W_h:n,n w_h:n")
robot_views = ROBOT.views


@njit(cache=True, _nrt=False)
def trig_into(q, s, c):
    for i in range(q.size):
        s[i], c[i] = sin(q[i]), cos(q[i])


@njit(cache=True, _nrt=False)
def differences_into(s, c, cd, sd):
    """``cd_ij = cos(q_i - q_j)``, ``sd_ij = sin(q_i - q_j)`` from ``s = sin q``, ``c = cos q``."""
    n = s.size
    for i in range(n):
        cd[i, i], sd[i, i] = 1.0, 0.0
        for j in range(i + 1, n):
            a = c[i] * c[j] + s[i] * s[j]
            b = s[i] * c[j] - c[i] * s[j]
            cd[i, j], cd[j, i], sd[i, j], sd[j, i] = a, a, b, -b


@njit(cache=True, _nrt=False)
def mass_matrix_into(P, cd, M):
    n = P.n
    for i in range(n):
        for j in range(n):
            M[i, j] = P.W[i, j] * cd[i, j] + P.J[i, j]


@njit(cache=True, _nrt=False)
def gravity_into(P, s, c, G):
    """``G(q) = -dV/dq``; ``sin(q_i - lambda) = s_i cos(lambda) - c_i sin(lambda)``."""
    gc, gs = P.g * P.cos_slope, P.g * P.sin_slope
    for i in range(P.n):
        G[i] = P.w[i] * (gc * s[i] - gs * c[i])


@njit(cache=True, _nrt=False)
def drift_into(P, s, c, sd, dq, out):
    """``G(q) - C(q, q') q'``."""
    n = P.n
    gravity_into(P, s, c, out)
    for i in range(n):
        a = 0.0
        for j in range(n):
            a += P.W[i, j] * sd[i, j] * dq[j] * dq[j]
        out[i] -= a


@njit(cache=True, _nrt=False)
def point_height(a, c):
    """The normal coordinate of the point with row ``a``, from ``c = cos q``."""
    h = 0.0
    for j in range(c.size):
        h += a[j] * c[j]
    return h


@njit(cache=True, _nrt=False)
def point_advance(a, s):
    """The coordinate along the surface of the point with row ``a``, from ``s = sin q``."""
    x = 0.0
    for j in range(s.size):
        x += a[j] * s[j]
    return x


@njit(cache=True, _nrt=False)
def point_velocity_into(a, s, c, dq, v):
    """``v = (d/dt) sum_i a_i (sin q_i, cos q_i)``."""
    vx, vy = 0.0, 0.0
    for j in range(dq.size):
        vx += a[j] * c[j] * dq[j]
        vy -= a[j] * s[j] * dq[j]
    v[0], v[1] = vx, vy


@njit(cache=True, _nrt=False)
def stance_force_into(P, s, c, dq, ddq, F):
    """``F = (F_t, F_n)``, the ground's force on the stance foot (surface frame), by Newton's law
    for the whole robot: ``F = dp/dt + M_total g (sin lambda, cos lambda)``, with the linear
    momentum ``p = sum_j w_j (cos q_j, -sin q_j) q'_j`` (``w = A^T m``: only point masses carry
    momentum; link and rotor inertias do not). Needs the accelerations ``ddq`` of the swing."""
    ft, fn = 0.0, 0.0
    for j in range(dq.size):
        w2 = P.w[j] * dq[j] * dq[j]
        ft += P.w[j] * c[j] * ddq[j] - w2 * s[j]
        fn -= P.w[j] * s[j] * ddq[j] + w2 * c[j]
    weight = P.total_mass * P.g
    F[0], F[1] = ft + weight * P.sin_slope, fn + weight * P.cos_slope


# -- the Python API's kernels (each allocates its result) ------------------------------------------

@njit(cache=True)
def _trig(q):
    s, c = np.empty(q.size), np.empty(q.size)
    trig_into(q, s, c)
    cd, sd = np.empty((q.size, q.size)), np.empty((q.size, q.size))
    differences_into(s, c, cd, sd)
    return s, c, cd, sd


@njit(cache=True)
def mass_matrix(row, q):
    P = robot_views(row)
    _, _, cd, _ = _trig(q)
    M = np.empty((P.n, P.n))
    mass_matrix_into(P, cd, M)
    return M


@njit(cache=True)
def coriolis_matrix(row, q, dq):
    """``C(q, q')`` with ``C q'`` the vector of centripetal forces."""
    P = robot_views(row)
    _, _, _, sd = _trig(q)
    C = np.empty((P.n, P.n))
    for i in range(P.n):
        for j in range(P.n):
            C[i, j] = P.W[i, j] * sd[i, j] * dq[j]
    return C


@njit(cache=True)
def gravity(row, q):
    P = robot_views(row)
    s, c, _, _ = _trig(q)
    G = np.empty(P.n)
    gravity_into(P, s, c, G)
    return G


@njit(cache=True)
def acceleration(row, q, dq, u):
    """``q'' = M^{-1} (G - C q' + B u)``."""
    P = robot_views(row)
    s, c, cd, sd = _trig(q)
    M, rhs, piv = np.empty((P.n, P.n)), np.empty(P.n), np.empty(P.n, np.int64)
    mass_matrix_into(P, cd, M)
    drift_into(P, s, c, sd, dq, rhs)
    rhs += P.B @ u
    lu_factor(M, piv)
    lu_solve(M, piv, rhs)
    return rhs


@njit(cache=True)
def stance_force(row, q, dq, ddq):
    """``(F_t, F_n)`` on the stance foot at ``(q, q', q'')``."""
    P = robot_views(row)
    s, c, _, _ = _trig(q)
    F = np.empty(2)
    stance_force_into(P, s, c, dq, ddq, F)
    return F


@njit(cache=True)
def potential_energy(row, q):
    """``V(q)`` relative to the stance foot, along gravity's up direction."""
    P = robot_views(row)
    v = 0.0
    for i in range(P.n):
        v += P.w[i] * cos(q[i] - P.slope)
    return P.g * v


@njit(cache=True)
def kinetic_energy(row, q, dq):
    M = mass_matrix(row, q)
    return 0.5 * dq @ (M @ dq)


@njit(cache=True)
def point_positions(rows, q):
    """Surface-frame positions ``(K, 2)`` of the points with coefficient rows ``rows`` (K, n)."""
    out = np.empty((rows.shape[0], 2))
    for k in range(rows.shape[0]):
        x, y = 0.0, 0.0
        for j in range(q.size):
            x += rows[k, j] * sin(q[j])
            y += rows[k, j] * cos(q[j])
        out[k, 0], out[k, 1] = x, y
    return out


@njit(cache=True)
def point_velocity(a, q, dq):
    s, c, _, _ = _trig(q)
    v = np.empty(2)
    point_velocity_into(a, s, c, dq, v)
    return v


# -- the impact ------------------------------------------------------------------------------------

@njit(cache=True)
def impact_into(P, q, dq, q_plus, dq_plus, impulse, old_stance_v):
    """Post-impact, relabelled ``(q+, dq+)``, the impulse ``(F_t, F_n)`` on the new stance foot
    and the old stance foot's velocity just after the impact (``old_stance_v``, surface frame)."""
    n = P.n
    N = n + 4
    K = np.zeros((N, N))
    rhs = np.zeros(N)
    s, c = np.empty(n), np.empty(n)
    trig_into(q, s, c)
    for i in range(n):
        for j in range(n):
            K[i, j] = P.W_h[i, j] * (c[i] * c[j] + s[i] * s[j]) + P.J[i, j]
        K[i, n], K[i, n + 1] = P.w_h[i] * c[i], -P.w_h[i] * s[i]
        K[n, i], K[n + 1, i] = K[i, n], K[i, n + 1]
        a = P.foot[i] - P.hip[i]
        K[n + 2, i], K[n + 3, i] = a * c[i], -a * s[i]
        K[i, n + 2], K[i, n + 3] = -a * c[i], a * s[i]
    K[n, n] = K[n + 1, n + 1] = P.total_mass
    K[n + 2, n], K[n + 3, n + 1] = 1.0, 1.0
    K[n, n + 2], K[n + 1, n + 3] = -1.0, -1.0
    dqe = np.empty(n + 2)
    for j in range(n):
        dqe[j] = dq[j]
    v = np.empty(2)
    point_velocity_into(P.hip, s, c, dq, v)
    dqe[n], dqe[n + 1] = v[0], v[1]
    for i in range(n + 2):
        a = 0.0
        for j in range(n + 2):
            a += K[i, j] * dqe[j]
        rhs[i] = a
    piv = np.empty(N, np.int64)
    lu_factor(K, piv)
    lu_solve(K, piv, rhs)
    point_velocity_into(P.hip, s, c, rhs[:n], v)
    old_stance_v[0], old_stance_v[1] = rhs[n] - v[0], rhs[n + 1] - v[1]
    for i in range(n):
        a, b = 0.0, 0.0
        for j in range(n):
            a += P.R[i, j] * q[j]
            b += P.R[i, j] * rhs[j]
        q_plus[i], dq_plus[i] = a, b
    impulse[0], impulse[1] = rhs[n + 2], rhs[n + 3]


@njit(cache=True)
def impact(row, q, dq):
    """``(q+, dq+, (F_t, F_n), old stance foot's velocity)`` of a robot row."""
    P = robot_views(row)
    q_plus, dq_plus, impulse, v = np.empty(P.n), np.empty(P.n), np.empty(2), np.empty(2)
    impact_into(P, q, dq, q_plus, dq_plus, impulse, v)
    return q_plus, dq_plus, impulse, v
