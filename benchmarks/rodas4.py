"""A compiled Rosenbrock method, Rodas4, on the same closed loop: the stiff candidate measured
against the compiled Dopri5 in ``stiff.py``.

Rodas4 (Hairer & Wanner, *Solving ODEs II*, IV.7, and their code ``rodas.f``): six stages,
order 4 with an embedded order-3 solution, stiffly accurate and L-stable. For the autonomous
``y' = f(y)`` with ``W = I / (h gamma) - J``::

    W k_i = f(y + sum_j a_ij k_j) + sum_j (C_ij / h) k_j,   i = 1..6,
    y_1 = y + sum_j a_5j k_j + k_5 + k_6,                    error estimate k_6,

``J`` by forward differences at every step (``n_x`` extra evaluations), ``W`` factored by
``hybridgait.linalg.lu_factor``. Step control: ``h *= min(6, max(0.2, 0.9 err^(-1/4)))``,
starting from the integrator's ``initial_step``. The closed loop is the package's swing phase
as a system of its integrator (a ``hybridgait.sim.system.System`` and the kernel ``rhs``, which
counts the evaluations in ``system.ints[2]``).
Coefficients as published (``rodas.f``, ``METH = 1``).

Integration over a fixed interval only (``stiff.py`` integrates each swing phase over its
reference duration), so neither dense output nor events are needed here; it stays a benchmark
experiment, since it loses to Dopri5 or BDF at every accuracy the walks need.
"""

from math import sqrt

import numpy as np
from numba import njit

from hybridgait.linalg import lu_factor, lu_solve
from hybridgait.sim.integrator import MIN_FACTOR, SAFETY, all_finite, initial_step, rms_scaled

GAMMA = 0.25
A = np.array([
    [0.0, 0.0, 0.0, 0.0],
    [1.544, 0.0, 0.0, 0.0],
    [0.9466785280815826, 0.2557011698983284, 0.0, 0.0],
    [3.314825187068521, 2.896124015972201, 0.9986419139977817, 0.0],
    [1.221224509226641, 6.019134481288629, 12.53708332932087, -0.687886036105895],
])
C = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [-5.6688, 0.0, 0.0, 0.0, 0.0],
    [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0],
    [-0.1073529058151375, -9.594562251023355, -20.47028614809616, 0.0, 0.0],
    [7.496443313967647, -10.24680431464352, -33.99990352819905, 11.7089089320616, 0.0],
    [8.083246795921522, -7.981132988064893, -31.52159432874371, 16.31930543123136, -6.058818238834054],
])


@njit
def rodas4_interval(system, rhs, y0, T, rtol, atol, A, Cc, reuse):
    """Integrate ``system`` by its right-hand side ``rhs`` from ``y0`` over ``[0, T]``; returns ``y(T)``.

    The Jacobian is kept for up to ``reuse`` accepted steps and refreshed after a rejection
    (``reuse = 1``: a fresh one at every step, as the method's order conditions assume).
    Allocates the scratch here; the stepping runs without numba's runtime (``_nrt=False``),
    as the package's integrators' loops do.
    """
    nx = y0.size
    y = y0.copy()
    _rodas4_loop(system, rhs, y, T, rtol, atol, A, Cc, reuse, np.empty(nx), np.empty(nx), np.empty(nx),
                 np.empty((nx, nx)), np.empty((nx, nx)), np.empty(nx, np.int64), np.empty((6, nx)))
    return y


@njit(_nrt=False)
def _rodas4_loop(system, rhs, y, T, rtol, atol, A, Cc, reuse, f0, ytmp, fy, J, Wm, piv, K):
    nx = y.size
    t, age = 0.0, reuse
    rhs(system, t, y, f0)
    h = initial_step(system, rhs, t, y, f0, 3, rtol, atol, ytmp, fy)
    while t < T:
        if t + h > T:
            h = T - t
        while True:
            if age >= reuse:
                for j in range(nx):                   # forward-difference Jacobian at y
                    delta = sqrt(2.2e-16) * max(abs(y[j]), 1e-5)
                    for i in range(nx):
                        ytmp[i] = y[i]
                    ytmp[j] += delta
                    rhs(system, t, ytmp, fy)
                    for i in range(nx):
                        J[i, j] = (fy[i] - f0[i]) / delta
                age = 0
            for i in range(nx):
                for j in range(nx):
                    Wm[i, j] = -J[i, j]
                Wm[i, i] += 1.0 / (h * GAMMA)
            lu_factor(Wm, piv)
            for s in range(6):
                if s == 0:
                    for j in range(nx):
                        fy[j] = f0[j]
                else:
                    row = min(s, 4)                 # the last stage starts from the embedded solution
                    for j in range(nx):
                        a = K[4, j] if s == 5 else 0.0
                        for l in range(row):
                            a += A[row, l] * K[l, j]
                        ytmp[j] = y[j] + a
                    rhs(system, t, ytmp, fy)
                for j in range(nx):
                    c = 0.0
                    for l in range(s):
                        c += Cc[s, l] * K[l, j]
                    K[s, j] = fy[j] + c / h
                lu_solve(Wm, piv, K[s])
            for j in range(nx):                     # y1 = (y + sum a_5j k_j + k_5) + k_6
                ytmp[j] = ytmp[j] + K[5, j]
            err = rms_scaled(K[5], y, ytmp, rtol, atol)
            if err <= 1.0 and all_finite(ytmp):
                break
            h *= max(MIN_FACTOR, SAFETY * err ** -0.25) if np.isfinite(err) else MIN_FACTOR
            if age > 0:
                age = reuse
        age += 1
        t += h
        for j in range(nx):
            y[j] = ytmp[j]
        rhs(system, t, y, f0)
        h *= min(6.0, max(MIN_FACTOR, SAFETY * err ** -0.25)) if err > 0 else 6.0
