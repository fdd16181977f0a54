"""The physics of a planar tree of links in absolute angles, written once, compiled with numba.

Every point of the robot is ``p = sum_i a_i e(q_i) + b_i e'(q_i)``, ``e(t) = (sin t, cos t)``,
``e'(t) = (cos t, -sin t)``, in the surface frame (x along the surface, y along its normal,
stance foot at the origin); see ``tree`` (``b``: across the links, zero for a point on their
axes). With the point masses ``m_k`` at rows ``a_k`` of ``A`` and ``b_k`` of ``A_b``, and the
constant inertia ``J`` (link and rotor inertias), the Lagrangian needs four constant arrays:

* ``W = A^T diag(m) A + A_b^T diag(m) A_b`` (n x n, symmetric) and ``V = A^T diag(m) A_b -
  A_b^T diag(m) A`` (antisymmetric), so that ``M_ij = W_ij cos(q_i - q_j) + V_ij sin(q_i - q_j)
  + J_ij``;
* ``w = A^T m`` and ``u = A_b^T m`` (n), the first moments, so that ``V = g sum_i (w_i cos(q_i -
  lambda) - u_i sin(q_i - lambda))``.

Euler-Lagrange gives (checked against sympy Lagrangians in the tests)::

    M(q) q'' + C(q, q') q' = G(q) + B u,
    C_ij = (W_ij sin(q_i - q_j) - V_ij cos(q_i - q_j)) q'_j,
    G_i = -dV/dq_i = g (w_i sin(q_i - lambda) + u_i cos(q_i - lambda)).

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

then the legs are relabelled with ``R``. ``D_e`` uses the hip-based moments ``W_h``, ``V_h``,
``w_h`` (coefficient rows relative to the hip; ``A_b`` is the same about the hip, which lies on
the links' axes): ``D_e = [[W_h cos(q_i - q_j) + V_h sin(q_i - q_j) + J, w_h e'(q) - u e(q)],
[., M_total I_2]]``.
"""

from math import cos, sin

import numpy as np
from numba import njit, types

from ..kernel import kernel
from ..layout import Layout
from ..linalg import lu_factor, lu_solve

ROBOT = Layout("Robot", """
    n:int        coordinates q
    K:int        point masses
    m:int        actuated inputs u
    across:int   1 where a centre of mass lies off its link's axis (V, u, A_b not zero), else 0
    g            m/s^2, gravity
    slope        rad, the walking surface's inclination (positive uphill)
    cos_slope    cos(slope)
    sin_slope    sin(slope)
    total_mass   kg, the sum of the point masses
    W:n,n        kg m^2, A^T diag(masses) A + A_b^T diag(masses) A_b: M_ij = W_ij cos(q_i - q_j) + ...
    V:n,n        kg m^2, A^T diag(masses) A_b - A_b^T diag(masses) A: ... + V_ij sin(q_i - q_j) + J_ij
    w:n          kg m, A^T masses, the first moments: V = g sum_i (w_i cos(q_i - slope) - u_i sin(q_i - slope))
    u:n          kg m, A_b^T masses
    J:n,n        kg m^2, the constant inertia (links' and rotors')
    A:K,n        m, the point masses' coefficient rows (position = sum_i A_ki e(q_i) + A_b,ki e'(q_i))
    A_b:K,n      m, their rows across the links
    masses:K     kg
    hip:n        m, the hip's coefficient row
    foot:n       m, the swing foot's coefficient row
    foot_b:n     m, its offset across the links: the foot is at sum_i foot_i e(q_i) + foot_b_i e'(q_i)
    B:n,m        the input matrix (M q'' + C q' = G + B u)
    R:n,n        the relabelling at an impact, q+ = R q- + R_offset
    R_offset:n   rad
    W_h:n,n      kg m^2, W about the hip (rows A - hip)
    V_h:n,n      kg m^2, V about the hip
    w_h:n        kg m, w about the hip
""")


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
def mass_matrix_into(P, cd, sd, M):
    """``M(q)`` from ``cd_ij = cos(q_i - q_j)``, ``sd_ij = sin(q_i - q_j)`` (``V``'s terms only for a
    robot with a centre of mass off its link's axis: the others pay nothing for them)."""
    W, J = ROBOT.W(P), ROBOT.J(P)
    n = W.shape[0]
    for i in range(n):
        for j in range(n):
            M[i, j] = W[i, j] * cd[i, j] + J[i, j]
    if ROBOT.across(P):
        V = ROBOT.V(P)
        for i in range(n):
            for j in range(n):
                M[i, j] += V[i, j] * sd[i, j]


@njit(cache=True, _nrt=False)
def gravity_into(P, s, c, G):
    """``G(q) = -dV/dq``; ``sin(q_i - lambda) = s_i cos(lambda) - c_i sin(lambda)``, ``cos(q_i -
    lambda) = c_i cos(lambda) + s_i sin(lambda)``."""
    w, g = ROBOT.w(P), ROBOT.g(P)
    gc, gs = g * ROBOT.cos_slope(P), g * ROBOT.sin_slope(P)
    for i in range(w.size):
        G[i] = w[i] * (gc * s[i] - gs * c[i])
    if ROBOT.across(P):
        u = ROBOT.u(P)
        for i in range(w.size):
            G[i] += u[i] * (gc * c[i] + gs * s[i])


@njit(cache=True, _nrt=False)
def drift_into(P, s, c, sd, dq, out):
    """``G(q) - C(q, q') q'``, from ``s = sin q``, ``c = cos q`` and ``sd_ij = sin(q_i - q_j)``
    (``cos(q_i - q_j) = c_i c_j + s_i s_j``)."""
    W = ROBOT.W(P)
    n = W.shape[0]
    gravity_into(P, s, c, out)
    for i in range(n):
        a = 0.0
        for j in range(n):
            a += W[i, j] * sd[i, j] * dq[j] * dq[j]
        out[i] -= a
    if ROBOT.across(P):
        V = ROBOT.V(P)
        for i in range(n):
            a = 0.0
            for j in range(n):
                a += V[i, j] * (c[i] * c[j] + s[i] * s[j]) * dq[j] * dq[j]
            out[i] += a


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


@njit(cache=True, _nrt=False, inline="always")
def point_position(a, b, s, c):
    """``(x, y)`` of the point ``sum_i a_i (sin q_i, cos q_i) + b_i (cos q_i, -sin q_i)``: a point
    off its links' axes (``b``: a contact across its link, a rimless wheel's next spoke) as well
    as on them (``tree``)."""
    x, y = 0.0, 0.0
    for j in range(s.size):
        x += a[j] * s[j] + b[j] * c[j]
        y += a[j] * c[j] - b[j] * s[j]
    return x, y


@njit(cache=True, _nrt=False)
def point_jacobian_into(a, b, s, c, dq, J, bias):
    """``J = d p / dq`` (2 x n) of the point with rows ``a``, ``b`` (``point_position``) and
    ``bias = J' q'`` (its acceleration at ``q'' = 0``): ``d/dq_j [a_j e(q_j) + b_j e'(q_j)] =
    a_j e'(q_j) - b_j e(q_j)``, ``e' = (cos, -sin)``."""
    bx, by = 0.0, 0.0
    for j in range(s.size):
        J[0, j], J[1, j] = a[j] * c[j] - b[j] * s[j], -a[j] * s[j] - b[j] * c[j]
        w2 = dq[j] * dq[j]
        bx -= (a[j] * s[j] + b[j] * c[j]) * w2
        by -= (a[j] * c[j] - b[j] * s[j]) * w2
    bias[0], bias[1] = bx, by


@njit(cache=True, _nrt=False)
def hold_jacobian_into(a, b, s, c, dq, rows, incline, J, bottom):
    """The held point's constraint ``J q'' = bottom`` (``J``: 2 x n storage, its first ``rows``
    used): with ``rows = 2`` (a point of any link but the pinned one) both its coordinates in the
    base plane's frame, ``J = dp/dq`` and ``bottom = -J' q'`` (``point_jacobian_into``); with
    ``rows = 1`` (a point of the pinned link, a foot's heel while its toe is pinned: its distance to
    the pinned point is fixed, so only its height is a constraint) the component along the ground's
    normal ``(-sin incline, cos incline)`` there."""
    point_jacobian_into(a, b, s, c, dq, J, bottom)
    bottom[0], bottom[1] = -bottom[0], -bottom[1]
    if rows == 1:
        nx, ny = -sin(incline), cos(incline)
        for j in range(s.size):
            J[0, j] = nx * J[0, j] + ny * J[1, j]
        bottom[0] = nx * bottom[0] + ny * bottom[1]


@njit(cache=True, _nrt=False)
def held_directions_into(LU, piv, J, Y, rows):
    """``Y = M^{-1} J^T`` (its first ``rows`` rows; ``LU``, ``piv``: ``M``'s factors): how a force on
    the held point accelerates the coordinates (``hold_into``)."""
    for r in range(rows):
        y = Y[r]
        for i in range(J.shape[1]):
            y[i] = J[r, i]
        lu_solve(LU, piv, y)


@njit(cache=True, _nrt=False)
def hold_into(J, Y, a, bottom, lam, rows):
    """Correct ``a = M^{-1} f`` to ``x = M^{-1} (f + J^T lam)`` with ``J x = bottom``, in place, for
    a hold of ``rows`` constraints (``hold_jacobian_into``; ``Y``: ``held_directions_into``): by
    the Schur complement, ``(J Y) lam = bottom - J a`` (1 x 1, or 2 x 2 by Cramer's rule;
    ``lam[1] = 0`` for one). ``bottom`` is read before ``lam`` is written."""
    n = a.size
    if rows == 1:
        s00, r0 = 0.0, bottom[0]
        for i in range(n):
            s00 += J[0, i] * Y[0, i]
            r0 -= J[0, i] * a[i]
        lam[0], lam[1] = r0 / s00, 0.0
        for i in range(n):
            a[i] += Y[0, i] * lam[0]
        return
    s00, s01, s10, s11, r0, r1 = 0.0, 0.0, 0.0, 0.0, bottom[0], bottom[1]
    for i in range(n):
        s00 += J[0, i] * Y[0, i]
        s01 += J[0, i] * Y[1, i]
        s10 += J[1, i] * Y[0, i]
        s11 += J[1, i] * Y[1, i]
        r0 -= J[0, i] * a[i]
        r1 -= J[1, i] * a[i]
    det = s00 * s11 - s01 * s10
    lam[0], lam[1] = (r0 * s11 - s01 * r1) / det, (s00 * r1 - s10 * r0) / det
    for i in range(n):
        a[i] += Y[0, i] * lam[0] + Y[1, i] * lam[1]


@njit(cache=True, _nrt=False)
def hold_force_into(lam, rows, incline):
    """The ground's force (or impulse) on the held point in the base plane's frame, from
    ``hold_into``'s ``lam``: itself for two rows; for one, its normal times the normal there."""
    if rows == 1:
        lam[0], lam[1] = -sin(incline) * lam[0], cos(incline) * lam[0]


@njit(cache=True, _nrt=False)
def constrain_into(LU, piv, J, a, bottom, Y, lam, rows):
    """Hold a contact point: correct ``a = M^{-1} f`` (the unconstrained solution; ``LU``, ``piv``:
    ``M``'s factors) to ``x = M^{-1} (f + J^T lam)`` with ``J x = bottom`` (``rows`` constraints,
    ``hold_jacobian_into``), in place; ``lam`` the ground's force (or impulse) on the held point
    as ``hold_into`` leaves it (``held_directions_into``, then ``hold_into``; ``Y``: 2 x n
    scratch)."""
    held_directions_into(LU, piv, J, Y, rows)
    hold_into(J, Y, a, bottom, lam, rows)


@njit(cache=True, _nrt=False)
def point_velocity_into(a, s, c, dq, v):
    """``v = (d/dt) sum_i a_i (sin q_i, cos q_i)``."""
    vx, vy = 0.0, 0.0
    for j in range(dq.size):
        vx += a[j] * c[j] * dq[j]
        vy -= a[j] * s[j] * dq[j]
    v[0], v[1] = vx, vy


@njit(cache=True, _nrt=False)
def momentum_into(P, s, c, dq, p):
    """The walker's linear momentum ``p = sum_j (w_j e'(q_j) - u_j e(q_j)) q'_j`` (base frame, the
    pinned point at rest; only point masses carry it, ``stance_force_into``) at rates ``dq``."""
    w, u = ROBOT.w(P), ROBOT.u(P)
    px, py = 0.0, 0.0
    for j in range(dq.size):
        px += (w[j] * c[j] - u[j] * s[j]) * dq[j]
        py -= (w[j] * s[j] + u[j] * c[j]) * dq[j]
    p[0], p[1] = px, py


@njit(cache=True, _nrt=False)
def stance_force_into(P, s, c, dq, ddq, F):
    """``F = (F_t, F_n)``, the ground's force on the stance foot (surface frame), by Newton's law
    for the whole robot: ``F = dp/dt + M_total g (sin lambda, cos lambda)``, with the linear
    momentum ``p = sum_j (w_j e'(q_j) - u_j e(q_j)) q'_j`` (``w = A^T m``, ``u = A_b^T m``: only
    point masses carry momentum; link and rotor inertias do not), so ``dp/dt = sum_j (w_j e'_j -
    u_j e_j) q''_j - (w_j e_j + u_j e'_j) q'_j^2``. Needs the accelerations ``ddq`` of the swing."""
    w, u = ROBOT.w(P), ROBOT.u(P)
    ft, fn = 0.0, 0.0
    for j in range(dq.size):
        w2, u2 = w[j] * dq[j] * dq[j], u[j] * dq[j] * dq[j]
        ft += w[j] * c[j] * ddq[j] - w2 * s[j] - u[j] * s[j] * ddq[j] - u2 * c[j]
        fn -= w[j] * s[j] * ddq[j] + w2 * c[j] + u[j] * c[j] * ddq[j] - u2 * s[j]
    weight = ROBOT.total_mass(P) * ROBOT.g(P)
    F[0], F[1] = ft + weight * ROBOT.sin_slope(P), fn + weight * ROBOT.cos_slope(P)


# -- the Python API's kernels (each allocates its result) ------------------------------------------
_v, _f2 = types.float64[::1], types.float64[:, ::1]

@njit(cache=True)
def _trig(q):
    s, c = np.empty(q.size), np.empty(q.size)
    trig_into(q, s, c)
    cd, sd = np.empty((q.size, q.size)), np.empty((q.size, q.size))
    differences_into(s, c, cd, sd)
    return s, c, cd, sd


@kernel(_f2(_v, _v), nrt=True, description="the mass matrix")
def mass_matrix(row, q):
    _, _, cd, sd = _trig(q)
    M = np.empty((q.size, q.size))
    mass_matrix_into(row, cd, sd, M)
    return M


@kernel(_f2(_v, _v, _v), nrt=True, description="the Coriolis matrix")
def coriolis_matrix(row, q, dq):
    """``C(q, q')`` with ``C q'`` the vector of centripetal forces."""
    W, V = ROBOT.W(row), ROBOT.V(row)
    _, _, cd, sd = _trig(q)
    C = np.empty((q.size, q.size))
    for i in range(q.size):
        for j in range(q.size):
            C[i, j] = (W[i, j] * sd[i, j] - V[i, j] * cd[i, j]) * dq[j]
    return C


@kernel(_v(_v, _v), nrt=True, description="the gravity torques")
def gravity(row, q):
    s, c, _, _ = _trig(q)
    G = np.empty(q.size)
    gravity_into(row, s, c, G)
    return G


@kernel(_v(_v, _v, _v, _v), nrt=True, description="the accelerations")
def acceleration(row, q, dq, u):
    """``q'' = M^{-1} (G - C q' + B u)``."""
    n = q.size
    ddq = np.empty(n)
    _free_acceleration(row, q, dq, u, np.empty((n, n)), np.empty(n, np.int64), ddq)
    return ddq


@njit(cache=True)
def _free_acceleration(row, q, dq, u, M, piv, ddq):
    """``ddq = M^{-1} (G - C q' + B u)``, leaving ``M``'s LU factors in ``M``, ``piv``; returns
    ``(sin q, cos q)``."""
    s, c, cd, sd = _trig(q)
    mass_matrix_into(row, cd, sd, M)
    drift_into(row, s, c, sd, dq, ddq)
    B = ROBOT.B(row)
    for i in range(q.size):
        for k in range(u.size):
            ddq[i] += B[i, k] * u[k]
    lu_factor(M, piv)
    lu_solve(M, piv, ddq)
    return s, c


@kernel(_v(_v, _v, _v, _v), nrt=True, description="the stance force")
def stance_force(row, q, dq, ddq):
    """``(F_t, F_n)`` on the stance foot at ``(q, q', q'')``."""
    s, c, _, _ = _trig(q)
    F = np.empty(2)
    stance_force_into(row, s, c, dq, ddq, F)
    return F


@kernel(types.float64(_v, _v), nrt=True, description="the potential energy")
def potential_energy(row, q):
    """``V(q)`` relative to the stance foot, along gravity's up direction."""
    w, u, slope = ROBOT.w(row), ROBOT.u(row), ROBOT.slope(row)
    v = 0.0
    for i in range(q.size):
        v += w[i] * cos(q[i] - slope) - u[i] * sin(q[i] - slope)
    return ROBOT.g(row) * v


@kernel(types.float64(_v, _v, _v), nrt=True, description="the kinetic energy")
def kinetic_energy(row, q, dq):
    _, _, cd, sd = _trig(q)
    M = np.empty((q.size, q.size))
    mass_matrix_into(row, cd, sd, M)
    return 0.5 * dq @ (M @ dq)


@kernel(_f2(_f2, _v), nrt=True, description="the points' positions")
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


@kernel(_v(_v, _v, _v), nrt=True, description="a point's velocity")
def point_velocity(a, q, dq):
    s, c, _, _ = _trig(q)
    v = np.empty(2)
    point_velocity_into(a, s, c, dq, v)
    return v


# -- the impact ------------------------------------------------------------------------------------

@njit(cache=True, _nrt=False)
def impact_system_into(P, s, c, dq, K, rhs, dqe):
    """The impact's linear system ``K [dq_e+; F] = rhs`` (the module's notes) at ``s = sin q``,
    ``c = cos q`` for pre-impact rates ``dq``: ``K = [[D_e, -E^T], [E, 0]]`` (``(n + 4)`` square),
    ``rhs = [D_e dq_e-; 0]`` with the extended rates ``dq_e- = (dq, p_h')`` (into ``dqe``, ``n + 2``:
    the hip's velocity with the stance foot at rest). ``impact_into`` solves it; the collocation
    holds it as equations (``design.collocation.model``)."""
    W_h, V_h, w_h, u, J = ROBOT.W_h(P), ROBOT.V_h(P), ROBOT.w_h(P), ROBOT.u(P), ROBOT.J(P)
    hip, foot, foot_b = ROBOT.hip(P), ROBOT.foot(P), ROBOT.foot_b(P)
    n = s.size
    for i in range(n + 4):
        for j in range(n + 4):
            K[i, j] = 0.0
    for i in range(n):
        for j in range(n):
            K[i, j] = W_h[i, j] * (c[i] * c[j] + s[i] * s[j]) + V_h[i, j] * (s[i] * c[j] - c[i] * s[j]) + J[i, j]
        K[i, n], K[i, n + 1] = w_h[i] * c[i] - u[i] * s[i], -w_h[i] * s[i] - u[i] * c[i]
        K[n, i], K[n + 1, i] = K[i, n], K[i, n + 1]
        a, b = foot[i] - hip[i], foot_b[i]
        K[n + 2, i], K[n + 3, i] = a * c[i] - b * s[i], -a * s[i] - b * c[i]
        K[i, n + 2], K[i, n + 3] = -K[n + 2, i], -K[n + 3, i]
    K[n, n] = K[n + 1, n + 1] = ROBOT.total_mass(P)
    K[n + 2, n], K[n + 3, n + 1] = 1.0, 1.0
    K[n, n + 2], K[n + 1, n + 3] = -1.0, -1.0
    for j in range(n):
        dqe[j] = dq[j]
    point_velocity_into(hip, s, c, dq, dqe[n:n + 2])
    for i in range(n + 2):
        a = 0.0
        for j in range(n + 2):
            a += K[i, j] * dqe[j]
        rhs[i] = a
    rhs[n + 2], rhs[n + 3] = 0.0, 0.0


@njit(cache=True, _nrt=False, inline="always")
def old_stance_velocity_into(P, s, c, dqe_plus, v):
    """The old stance foot's velocity (surface frame) after the impact: the hip's, less the hip's
    relative to that foot at the joints' rates ``dqe_plus[:n]``."""
    n = s.size
    point_velocity_into(ROBOT.hip(P), s, c, dqe_plus[:n], v)
    v[0], v[1] = dqe_plus[n] - v[0], dqe_plus[n + 1] - v[1]


@njit(cache=True, _nrt=False)
def impact_into(P, q, dq, q_plus, dq_plus, impulse, old_stance_v, K, work, piv):
    """Post-impact, relabelled ``(q+, dq+)``, the impulse ``(F_t, F_n)`` on the new stance foot
    and the old stance foot's velocity just after the impact (``old_stance_v``, surface frame).
    Scratch: ``K`` ``(n + 4, n + 4)``, ``work`` ``impact_work_size(n)`` floats, ``piv`` ``n + 4``."""
    n = q.size
    N = n + 4
    rhs, s, c, dqe = work[:N], work[N:N + n], work[N + n:N + 2 * n], work[N + 2 * n:N + 3 * n + 2]
    trig_into(q, s, c)
    impact_system_into(P, s, c, dq, K, rhs, dqe)
    lu_factor(K, piv)
    lu_solve(K, piv, rhs)
    old_stance_velocity_into(P, s, c, rhs, old_stance_v)
    relabel_into(P, q, rhs[:n], q_plus, dq_plus)
    impulse[0], impulse[1] = rhs[n + 2], rhs[n + 3]


@njit(cache=True, _nrt=False)
def relabel_into(P, q, dq, q_plus, dq_plus):
    """The legs' (or spokes') new roles: ``q+ = R q + R_offset``, ``dq+ = R dq``."""
    R, offset = ROBOT.R(P), ROBOT.R_offset(P)
    for i in range(q.size):
        a, b = 0.0, 0.0
        for j in range(q.size):
            a += R[i, j] * q[j]
            b += R[i, j] * dq[j]
        q_plus[i], dq_plus[i] = a + offset[i], b


@njit(cache=True, _nrt=False)
def held_impact_into(P, a, b, rows, incline, q, dq, dq_plus, impulse, old_impulse, M, cd, sd, J, Y, work, piv):
    """The rigid impact of the contact point with rows ``a``, ``b`` (``point_position``) that
    stays on the ground (``rows`` constraints at the ground's ``incline``: ``hold_jacobian_into``),
    the stance foot held as well (into double support): in the coordinates that pin the stance
    foot, ``M (dq+ - dq-) = J^T F``, ``J dq+ = 0`` (``J`` the point's constraint), no relabelling.
    ``impulse`` is ``F``, the ground's impulse on the struck point (base frame), ``old_impulse``
    the stance foot's, from the walker's change of linear momentum (``momentum_into`` of
    ``dq+ - dq-``) ``= F + F_old`` (surface frame). Scratch: ``M``, ``cd``, ``sd`` n x n,
    ``J``, ``Y`` 2 x n, ``work`` ``4 n + 8``, ``piv`` n."""
    n = q.size
    s, c, zero = work[:n], work[n:2 * n], work[2 * n:2 * n + 2]
    trig_into(q, s, c)
    differences_into(s, c, cd, sd)
    mass_matrix_into(P, cd, sd, M)
    for i in range(n):
        dq_plus[i] = dq[i]
    lu_factor(M, piv)
    hold_jacobian_into(a, b, s, c, dq, rows, incline, J, zero)
    zero[0], zero[1] = 0.0, 0.0
    constrain_into(M, piv, J, dq_plus, zero, Y, impulse, rows)
    hold_force_into(impulse, rows, incline)
    jump = work[2 * n + 2:3 * n + 2]
    for j in range(n):
        jump[j] = dq_plus[j] - dq[j]
    momentum_into(P, s, c, jump, old_impulse)
    old_impulse[0], old_impulse[1] = old_impulse[0] - impulse[0], old_impulse[1] - impulse[1]


def impact_work_size(n):
    """``impact_into``'s float scratch: the right-hand side, sines, cosines and extended rates."""
    return 4 * n + 8



@kernel(types.UniTuple(_v, 2)(_v, _v, _v, types.int64, _v, _v, _v), nrt=True,
        description="the accelerations in double support")
def held_acceleration(row, a, b, rows, q, dq, u):
    """``(q'', lambda)`` with the contact point of rows ``a``, ``b`` held on the base plane
    (``rows`` constraints: ``hold_jacobian_into``; ``constrain_into``) under torques ``u``;
    ``lambda`` in the base plane's frame."""
    n = q.size
    M, ddq, piv = np.empty((n, n)), np.empty(n), np.empty(n, np.int64)
    J, bias, lam = np.empty((2, n)), np.empty(2), np.empty(2)
    s, c = _free_acceleration(row, q, dq, u, M, piv, ddq)
    hold_jacobian_into(a, b, s, c, dq, rows, 0.0, J, bias)
    constrain_into(M, piv, J, ddq, bias, np.empty((2, n)), lam, rows)
    hold_force_into(lam, rows, 0.0)
    return ddq, lam


@kernel(types.UniTuple(_v, 3)(_v, _v, _v, types.int64, _v, _v), nrt=True, description="the impact into double support")
def held_impact(row, a, b, rows, q, dq):
    """``(dq+, impulse on the struck point, impulse on the stance foot)`` of ``held_impact_into``
    on the base plane."""
    n = q.size
    dq_plus, impulse, old = np.empty(n), np.empty(2), np.empty(2)
    held_impact_into(row, a, b, rows, 0.0, q, dq, dq_plus, impulse, old, np.empty((n, n)), np.empty((n, n)),
                     np.empty((n, n)), np.empty((2, n)), np.empty((2, n)), np.empty(4 * n + 8), np.empty(n, np.int64))
    return dq_plus, impulse, old


@kernel(types.UniTuple(_v, 4)(_v, _v, _v), nrt=True, description="the impact map")
def impact(row, q, dq):
    """``(q+, dq+, (F_t, F_n), old stance foot's velocity)`` of a robot row."""
    n = q.size
    q_plus, dq_plus, impulse, v = np.empty(n), np.empty(n), np.empty(2), np.empty(2)
    impact_into(row, q, dq, q_plus, dq_plus, impulse, v, np.empty((n + 4, n + 4)), np.empty(4 * n + 8),
                np.empty(n + 4, np.int64))
    return q_plus, dq_plus, impulse, v
