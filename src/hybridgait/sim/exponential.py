"""Exponential integration of a system whose stiffness is a few fast modes (``integrator``).

A walker's closed loop under feedback regularization or input-output linearization is stiff in
its output dynamics alone: each output's error decays at about ``-K_d`` (``-1250 1/s`` for the
paper's gains; on an uncertain robot ``-K_d`` times an eigenvalue of the decoupling matrices'
ratio, ``-1213`` and ``-825 1/s`` for the paper's Fig. 4 robot) while the walker moves at a few
per second. An explicit method's step is bound by that pole everywhere (Dopri5: ``h <~ 2.6
ms``), an implicit one resolves the transient after each impact in steps of tens of
microseconds (``benchmarks/stiff.py``). This method integrates the fast modes exactly and the
rest explicitly, with one error control on the whole state.

**The split.** ``modes`` (one a controlled output: the integrator is told, ``EXPONENTIAL``) fast
modes of the Jacobian ``J = f'(y)`` (forward differences, ``n_x`` evaluations, at a phase's
start, every ``jacobian_steps`` accepted steps and after a step rejected with an older one):
subspace iteration on ``J`` and ``J^T`` (each iteration gains the ratio of the slowest fast to
the fastest slow eigenvalue, about 800 here), the Rayleigh quotient diagonalized
(``fast_modes``), ``A = V Lambda W^T``, ``W^T V = I``. Where the iteration does not converge in
``MAX_ITERATIONS`` (a gap below about 7) there are none (``r = 0``): the method is then a
classical Runge-Kutta method, correct but bound by stability. Then ``y' = A y + N(y)``, ``N = f -
A y``, and a function ``psi`` of ``h A`` is ``psi(0) I + V (psi(h Lambda) - psi(0)) W^T``: scalar
functions of ``r`` numbers and two products with ``n_x x r`` matrices, never a matrix
exponential. Any ``A`` is a valid split (the method's order does not rest on ``A`` being the
Jacobian); it has to hold the stiffness, and a Jacobian kept a few steps does.

**The method**: Hochbruck & Ostermann's explicit exponential Runge-Kutta method of stiff order
four (2005, "Explicit exponential Runge-Kutta methods for semilinear parabolic problems",
SIAM J. Numer. Anal. 43, eq. (5.8)), five stages at ``c = (0, 1/2, 1/2, 1, 1/2)``, for ``A = 0``
a classical fourth-order method. Measured (``tests/test_exponential.py``): one step 0.2 s into a
phase of the matched walker at ``h`` = 5, 10, 20 ms (``h |lambda|`` = 6 to 25) errs 3e-12,
8e-11, 2.5e-9, growing as ``h^5``; on the uncertain robot (true torso mass x1.5) about as
``h^3.6`` (``f''`` carries ``K_d`` times the derivative of the decoupling matrices' mismatch, a
stiff nonlinearity that stays in ``N``), 3e-10 to 4e-8. Cox & Matthews' ETDRK4 (four stages,
stiff order two at worst) erred 3 to 4 times more at the same steps, with the same order.

**Error control by step doubling** (Hairer, Norsett & Wanner, *Solving ODEs I*, II.4): each
step is taken once with ``h`` and twice with ``h/2``; the error of the latter (the solution
kept) is ``(y_{h/2,h/2} - y_h) / (2^4 - 1)``. An embedded estimate from the same stages
(Krogstad's weights) measured 100 to 700 times below the true error in the 5 ms after an
impact: it compares stages at one node (``c = 1/2``), blind to the quadrature of ``N`` across the
step, and there ``N`` varies at the fast rates (the fast modes enter it nonlinearly). Doubling
costs 14 evaluations a step (the long step needs no ``f(y1)``).

Dense output: the quintic Hermite interpolant through the step's start, middle and end with
their derivatives (``f`` there is evaluated anyway). ``phi_k(z) = sum_j z^j / (j + k)!`` by its
Taylor series for ``|z| < 1``, else by ``phi_{k+1} = (phi_k - 1/k!) / z``.
"""

import cmath

import numpy as np
from numba import njit

from ..kernel import kernel
from ..layout import Layout
from ..linalg import copy_into, lu_factor, lu_solve
from .bdf import jacobian_into
from .integrator import (MAX_FACTOR, MIN_FACTOR, NON_FINITE, SAFETY, SETTINGS, STEP_LIMIT, T_MAX, UNDERFLOW,
                         accepted_step, all_finite, guards_into, initial_step, rms_scaled)
from .system import INTEGRATE_SIGNATURE

EXPONENTIAL = Layout("Exponential", """
    modes:int           the fast modes the closed loop has (one a controlled output)
    jacobian_steps:int  accepted steps a Jacobian's fast modes are kept
""")
#: measured on the Fig. 4 walk at rtol 1e-8 (error <= 1e-6): kept 5, 10, 20 and 40 steps, 15,524, 15,220, 14,834
#: and 14,500 evaluations, errors 2.8, 3.4, 3.6 and 8.3e-7
JACOBIAN_STEPS = 10
ORDER = 4                    # the method's: the doubled step's error is (y_{h/2,h/2} - y_h) / (2^ORDER - 1)
TAYLOR_RADIUS, TAYLOR_TERMS = 1.0, 18
INVERSE_FACTORIALS = 1.0 / np.cumprod(np.r_[1.0, np.arange(1.0, TAYLOR_TERMS + 3)])    # 1 / j!, j = 0..20
#: of subspace iteration, each gaining the gap (the ratio of the slowest fast mode's rate to the fastest slow
#: one's): converging to ``CONVERGED`` from a fixed start in 12 takes a gap of about 7 or more
MAX_ITERATIONS = 12
CONVERGED = 1e-10            # the subspace's residual ||J V - V S|| / ||S|| it must reach
#: the stage weights as functions of the scalars ``K`` (``_coefficients``): their rows, and their values at 0
A21, A31, A32, A41, A42, A51, A52, A54, B1, B4, B5, E_HALF, E_FULL = range(13)
AT_ZERO = np.array([0.5, 0.0, 0.5, 0.0, 0.5, 0.25, 0.125, 0.0, 1 / 6, 1 / 6, 2 / 3, 1.0, 1.0])


@njit(cache=True, _nrt=False)
def phi_into(z, out):
    """``out[k] = phi_k(z)``, ``k = 0..3`` (``phi_0 = e^z``)."""
    if abs(z) < TAYLOR_RADIUS:
        # Horner's rule on sum_j z^j / (j + k)! in real arithmetic: 30 ns a call, against 340 ns for the
        # series by complex divisions (the short steps after an impact take this branch)
        x, y = z.real, z.imag
        for k in range(4):
            a, b = INVERSE_FACTORIALS[TAYLOR_TERMS - 1 + k], 0.0
            for j in range(TAYLOR_TERMS - 2, -1, -1):
                a, b = a * x - b * y + INVERSE_FACTORIALS[j + k], a * y + b * x
            out[k] = complex(a, b)
    else:
        out[0] = cmath.exp(z)
        out[1] = (out[0] - 1.0) / z
        out[2] = (out[1] - 1.0) / z
        out[3] = (out[2] - 0.5) / z


@njit(cache=True, _nrt=False)
def _orthonormalize(Q):
    """Modified Gram-Schmidt on the columns of ``Q``; False where they are dependent."""
    n, r = Q.shape
    for i in range(r):
        for k in range(i):
            d = 0.0
            for j in range(n):
                d += Q[j, k] * Q[j, i]
            for j in range(n):
                Q[j, i] -= d * Q[j, k]
        s = 0.0
        for j in range(n):
            s += Q[j, i] * Q[j, i]
        if not s > 0.0:
            return False
        s = 1.0 / np.sqrt(s)
        for j in range(n):
            Q[j, i] *= s
    return True


@njit(cache=True, _nrt=False)
def _iterate(M, transpose, Q, MQ, R, iterations):
    """Up to ``iterations`` steps of subspace iteration ``Q <- orth(M Q)`` (``M^T Q`` with
    ``transpose``), until the residual ``||M Q - Q (Q^T M Q)||_F / ||Q^T M Q||_F`` of the basis is
    below ``CONVERGED``; that residual (inf where ``Q`` collapsed). ``MQ``, ``R``: scratch."""
    n, r = Q.shape
    residual = np.inf
    for _ in range(iterations):
        for i in range(r):
            for j in range(n):
                v = 0.0
                for k in range(n):
                    v += (M[k, j] if transpose else M[j, k]) * Q[k, i]
                MQ[j, i] = v
        num, den = 0.0, 0.0
        for i in range(r):
            for j in range(n):
                R[j] = MQ[j, i]
            for k in range(r):
                c = 0.0
                for j in range(n):
                    c += Q[j, k] * MQ[j, i]
                den += c * c
                for j in range(n):
                    R[j] -= c * Q[j, k]
            for j in range(n):
                num += R[j] * R[j]
        residual = np.sqrt(num / den) if den > 0.0 else np.inf
        for i in range(r):
            for j in range(n):
                Q[j, i] = MQ[j, i]
        if not _orthonormalize(Q):
            return np.inf
        if residual < CONVERGED:
            break
    return residual


@njit(cache=True, _nrt=False)
def _product_into(A, B, out):
    """``out = A B`` by loops (numba's ``@`` compiles a BLAS call for each pair of types)."""
    for i in range(A.shape[0]):
        for j in range(B.shape[1]):
            v = A[i, 0] * B[0, j]
            for k in range(1, A.shape[1]):
                v += A[i, k] * B[k, j]
            out[i, j] = v


@njit(cache=True)
def _solve_rows_into(G, B, out):
    """``out = G^-1 B`` (``G`` small and square, overwritten by its LU factors)."""
    r = G.shape[0]
    piv, col = np.empty(r, np.int64), np.empty(r, G.dtype)
    lu_factor(G, piv)
    for j in range(B.shape[1]):
        for i in range(r):
            col[i] = B[i, j]
        lu_solve(G, piv, col)
        for i in range(r):
            out[i, j] = col[i]


@njit(cache=True)
def fast_modes(J, r, cold, Q, P, V, Wt, lam):
    """The number of fast modes found (``r`` or 0): their eigenvalues ``lam[:r]``, right
    eigenvectors ``V[:, :r]`` and the dual left ones ``Wt[:r]`` (``Wt V = I``), by subspace
    iteration on ``J`` (basis ``Q``) and ``J^T`` (basis ``P``), from the last ones (``cold``:
    from a fixed start); 0 where either does not converge in ``MAX_ITERATIONS``. The ``r x r``
    Rayleigh quotient's eigenvectors are LAPACK's (``numpy.linalg.eig``), the rest loops."""
    n = J.shape[0]
    if r == 0:
        return 0
    if cold:
        for i in range(r):
            for j in range(n):
                Q[j, i] = np.sin(1.0 + j + 7.0 * i)
                P[j, i] = np.cos(2.0 + 3.0 * j + 5.0 * i)
        _orthonormalize(Q)
        _orthonormalize(P)
    MQ, R = np.empty((n, r)), np.empty(n)
    if (_iterate(J, False, Q, MQ, R, MAX_ITERATIONS) > CONVERGED
            or _iterate(J, True, P, MQ, R, MAX_ITERATIONS) > CONVERGED):
        return 0
    # D = (P^T Q)^-1 P^T: the rows dual to Q in the left subspace (D Q = I); S = D J Q
    Pt, G, D, S = np.ascontiguousarray(P.T), np.empty((r, r)), np.empty((r, n)), np.empty((r, r))
    _product_into(Pt, Q, G)
    _solve_rows_into(G, Pt, D)
    _product_into(J, Q, MQ)
    _product_into(D, MQ, S)
    w, X = np.linalg.eig(S.astype(np.complex128))
    # V = Q X, Wt = X^-1 D
    Xi = np.empty((r, r), np.complex128)
    _solve_rows_into(X.copy(), np.eye(r).astype(np.complex128), Xi)
    _product_into(Q, X, V)
    _product_into(Xi, D, Wt)
    for i in range(r):
        lam[i] = w[i]
    return r if _finite(Wt) else 0


@njit(cache=True, _nrt=False)
def _finite(A):
    """Whether every entry of the complex matrix ``A`` is finite."""
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            if not (np.isfinite(A[i, j].real) and np.isfinite(A[i, j].imag)):
                return False
    return True


@njit(cache=True, _nrt=False)
def _fast(p, Wt, x, r):
    """``p = Wt x``: the fast coordinates of ``x``."""
    for i in range(r):
        v = 0j
        for j in range(x.size):
            v += Wt[i, j] * x[j]
        p[i] = v


@njit(cache=True, _nrt=False)
def _lift(out, V, c, r):
    """``out += Re(V c)``."""
    for i in range(r):
        for j in range(out.size):
            out[j] += (V[j, i] * c[i]).real


@njit(cache=True, _nrt=False)
def _evaluate(system, rhs, t, U, V, Wt, lam, r, N, pN, pU, fs, c):
    """``N = N(U) = f(U) - A U`` and its fast coordinates ``pN``."""
    rhs(system, t, U, fs)
    _fast(pU, Wt, U, r)
    _fast(pN, Wt, fs, r)
    copy_into(N, fs)
    for i in range(r):
        c[i] = -lam[i] * pU[i]
        pN[i] += c[i]
    _lift(N, V, c, r)


@njit(cache=True, _nrt=False)
def _coefficients(h, lam, r, K, phi):
    """``K[row, i]``: the method's weights at ``z = h lambda_i`` (``phi_{k,j} = phi_k(c_j z)``)."""
    for i in range(r):
        phi_into(0.5 * h * lam[i], phi)
        e2, p12, p22, p32 = phi[0], phi[1], phi[2], phi[3]
        phi_into(h * lam[i], phi)
        e1, p1, p2, p3 = phi[0], phi[1], phi[2], phi[3]
        a52 = 0.5 * p22 - p3 + 0.25 * p2 - 0.5 * p32
        a54 = 0.25 * p22 - a52
        K[A21, i] = 0.5 * p12
        K[A31, i] = 0.5 * p12 - p22
        K[A32, i] = p22
        K[A41, i] = p1 - 2.0 * p2
        K[A42, i] = p2
        K[A51, i] = 0.5 * p12 - 2.0 * a52 - a54
        K[A52, i] = a52
        K[A54, i] = a54
        K[B1, i] = p1 - 3.0 * p2 + 4.0 * p3
        K[B4, i] = 4.0 * p3 - p2
        K[B5, i] = 4.0 * p2 - 8.0 * p3
        K[E_HALF, i] = e2
        K[E_FULL, i] = e1


@njit(cache=True, _nrt=False)
def exponential_step(system, rhs, t, y, N1, p, h, V, Wt, lam, r, K, S, y1, f1, last):
    """One step of the method from ``y`` (``N1 = N(y)``; ``p[0], p[1]``: the fast coordinates of
    ``y`` and ``N1``) with the weights ``K`` of ``h``: ``y1`` and (``last``) ``f1 = f(y1)``.
    ``S`` (6 x n) and ``p`` (8 x r) scratch besides. A stage ``e^{c hA} y + h sum_j a_j(hA) N_j``
    is ``y + h sum_j a_j(0) N_j`` plus ``Re V c`` with ``c = (e^{c h lambda} - 1) Wt y + h sum_j
    (a_j(h lambda) - a_j(0)) Wt N_j``."""
    N2, N3, N4, N5, U, fs = S[0], S[1], S[2], S[3], S[4], S[5]
    py, p1, p2, p3, p4, p5, pU, c = p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7]
    n = y.size
    z = AT_ZERO
    for j in range(n):                                              # U2
        U[j] = y[j] + h * z[A21] * N1[j]
    for i in range(r):
        c[i] = (K[E_HALF, i] - 1.0) * py[i] + h * (K[A21, i] - z[A21]) * p1[i]
    _lift(U, V, c, r)
    _evaluate(system, rhs, t + 0.5 * h, U, V, Wt, lam, r, N2, p2, pU, fs, c)
    for j in range(n):                                              # U3
        U[j] = y[j] + h * (z[A31] * N1[j] + z[A32] * N2[j])
    for i in range(r):
        c[i] = (K[E_HALF, i] - 1.0) * py[i] + h * ((K[A31, i] - z[A31]) * p1[i] + (K[A32, i] - z[A32]) * p2[i])
    _lift(U, V, c, r)
    _evaluate(system, rhs, t + 0.5 * h, U, V, Wt, lam, r, N3, p3, pU, fs, c)
    for j in range(n):                                              # U4
        U[j] = y[j] + h * (z[A41] * N1[j] + z[A42] * (N2[j] + N3[j]))
    for i in range(r):
        c[i] = (K[E_FULL, i] - 1.0) * py[i] + h * ((K[A41, i] - z[A41]) * p1[i]
                                                  + (K[A42, i] - z[A42]) * (p2[i] + p3[i]))
    _lift(U, V, c, r)
    _evaluate(system, rhs, t + h, U, V, Wt, lam, r, N4, p4, pU, fs, c)
    for j in range(n):                                              # U5
        U[j] = y[j] + h * (z[A51] * N1[j] + z[A52] * (N2[j] + N3[j]) + z[A54] * N4[j])
    for i in range(r):
        c[i] = (K[E_HALF, i] - 1.0) * py[i] + h * ((K[A51, i] - z[A51]) * p1[i]
                                                  + (K[A52, i] - z[A52]) * (p2[i] + p3[i])
                                                  + (K[A54, i] - z[A54]) * p4[i])
    _lift(U, V, c, r)
    _evaluate(system, rhs, t + 0.5 * h, U, V, Wt, lam, r, N5, p5, pU, fs, c)
    for j in range(n):                                              # y1
        y1[j] = y[j] + h * (z[B1] * N1[j] + z[B4] * N4[j] + z[B5] * N5[j])
    for i in range(r):
        c[i] = (K[E_FULL, i] - 1.0) * py[i] + h * ((K[B1, i] - z[B1]) * p1[i] + (K[B4, i] - z[B4]) * p4[i]
                                                  + (K[B5, i] - z[B5]) * p5[i])
    _lift(y1, V, c, r)
    if last and all_finite(y1):
        rhs(system, t + h, y1, f1)


@njit(cache=True, _nrt=False)
def start_into(y, f, V, Wt, lam, r, N, p):
    """``N = N(y)`` from ``f = f(y)``, and the fast coordinates of ``y`` (``p[0]``) and ``N`` (``p[1]``)."""
    _fast(p[0], Wt, y, r)
    _fast(p[1], Wt, f, r)
    copy_into(N, f)
    c = p[7]
    for i in range(r):
        c[i] = -lam[i] * p[0, i]
        p[1, i] += c[i]
    _lift(N, V, c, r)


@njit(cache=True, _nrt=False)
def quintic_coefficients(y0, ym, y1, f0, fm, f1, h, coef):
    """``coef[d]``: the quintic through ``y0, ym, y1`` at ``theta = 0, 1/2, 1`` with slopes ``h f``
    there (the six conditions solved by sympy)."""
    for j in range(y0.size):
        a0, am, a1, d0, dm, d1 = y0[j], ym[j], y1[j], h * f0[j], h * fm[j], h * f1[j]
        coef[0, j] = a0
        coef[1, j] = d0
        coef[2, j] = -23.0 * a0 + 16.0 * am + 7.0 * a1 - 6.0 * d0 - 8.0 * dm - d1
        coef[3, j] = 66.0 * a0 - 32.0 * am - 34.0 * a1 + 13.0 * d0 + 32.0 * dm + 5.0 * d1
        coef[4, j] = -68.0 * a0 + 16.0 * am + 52.0 * a1 - 12.0 * d0 - 40.0 * dm - 8.0 * d1
        coef[5, j] = 24.0 * a0 - 24.0 * a1 + 4.0 * d0 + 16.0 * dm + 4.0 * d1


@kernel(INTEGRATE_SIGNATURE, nrt=True, description="the exponential integrator")
def integrate_exponential(method, system, hooks, directions, y0, t0, t_max, settings, y_end):
    """``integrator``'s integration by the exponential method on the Jacobian's fast modes."""
    rtol, atol, event_tol = SETTINGS.rtol(settings), SETTINGS.atol(settings), SETTINGS.event_tol(settings)
    h_min, max_steps = SETTINGS.h_min(settings), SETTINGS.max_steps(settings)
    modes, jacobian_steps = EXPONENTIAL.modes(method), EXPONENTIAL.jacobian_steps(method)
    rhs = hooks.rhs
    nx = y0.size
    modes = min(modes, nx - 1)
    width = max(modes, 1)                  # the modes' arrays (one column where there are none)
    J = np.empty((nx, nx))
    Q, P = np.empty((nx, width)), np.empty((nx, width))
    V, Wt = np.empty((nx, width), np.complex128), np.empty((width, nx), np.complex128)
    lam, phi = np.empty(width, np.complex128), np.empty(4, np.complex128)
    K_full, K_half = np.empty((13, width), np.complex128), np.empty((13, width), np.complex128)
    S, pk = np.empty((6, nx)), np.empty((8, width), np.complex128)
    N_start, N_mid, p_mid = np.empty(nx), np.empty(nx), np.empty((8, width), np.complex128)
    y, y_long, y_half, y_new = y0.copy(), np.empty(nx), np.empty(nx), np.empty(nx)
    f0, f_half, f1 = np.empty(nx), np.empty(nx), np.empty(nx)
    err, ytmp, ftmp = np.empty(nx), np.empty(nx), np.empty(nx)
    coef = np.empty((6, nx))
    g_prev, g_new = np.empty(directions.size), np.empty(directions.size)
    t = t0
    rhs(system, t, y, f0)
    guards_into(system, hooks, directions, t, y, g_prev)
    h = initial_step(system, rhs, t, y, f0, ORDER, rtol, atol, ytmp, f1)
    exponent = -1.0 / (ORDER + 1)
    status = T_MAX
    attempts, age, r, cold = 0, jacobian_steps, 0, True   # age >= jacobian_steps: the Jacobian is due
    while True:
        attempts += 1
        if attempts > max_steps:
            status = STEP_LIMIT
            break
        if t + h > t_max:
            h = t_max - t
        if age >= jacobian_steps:
            jacobian_into(system, rhs, t, y, f0, J, ytmp, ftmp)
            r = fast_modes(J, modes, cold or r == 0, Q, P, V, Wt, lam)
            cold, age = False, 0
        _coefficients(h, lam, r, K_full, phi)
        _coefficients(0.5 * h, lam, r, K_half, phi)
        start_into(y, f0, V, Wt, lam, r, N_start, pk)
        exponential_step(system, rhs, t, y, N_start, pk, h, V, Wt, lam, r, K_full, S, y_long, f1, False)
        exponential_step(system, rhs, t, y, N_start, pk, 0.5 * h, V, Wt, lam, r, K_half, S, y_half, f_half, True)
        finite = all_finite(y_long) and all_finite(y_half) and all_finite(f_half)
        if finite:
            start_into(y_half, f_half, V, Wt, lam, r, N_mid, p_mid)
            exponential_step(system, rhs, t + 0.5 * h, y_half, N_mid, p_mid, 0.5 * h, V, Wt, lam, r, K_half, S, y_new,
                             f1, True)
            finite = all_finite(y_new) and all_finite(f1)
        if not finite:
            if h > h_min:
                h *= MIN_FACTOR
                age = jacobian_steps
                continue
            status = NON_FINITE
            break
        for j in range(nx):
            err[j] = (y_new[j] - y_long[j]) / (2.0 ** ORDER - 1.0)
        en = rms_scaled(err, y, y_new, rtol, atol)
        if en > 1.0:
            h *= max(MIN_FACTOR, SAFETY * en ** exponent)
            if h < h_min:
                status = UNDERFLOW
                break
            if age > 0:
                age = jacobian_steps       # rejected with a kept Jacobian: a fresh one
            continue
        quintic_coefficients(y, y_half, y_new, f0, f_half, f1, h, coef)
        fired, t_next = accepted_step(system, hooks, directions, coef, t, h, y_new, g_prev, g_new, event_tol, ytmp)
        if fired >= 0:
            t = t_next
            copy_into(y, y_new)
            status = fired
            break
        t = t_next
        copy_into(y, y_new)
        copy_into(f0, f1)
        for k in range(g_prev.size):
            g_prev[k] = g_new[k]
        if t >= t_max:
            break
        age += 1
        h *= min(MAX_FACTOR, SAFETY * en ** exponent) if en > 0 else MAX_FACTOR
    copy_into(y_end, y)
    return status, t
