"""Feedback regularization: the torques that give the outputs a prescribed acceleration.

With ``q'' = M^{-1}(G - C q' + B u)`` the outputs obey (``outputs``)
``y'' = J_y M^{-1}(G - C q') + b + A u``, ``A = J_y M^{-1} B`` (invertible for the walkers
here). Every controller of hybridgait chooses a desired output acceleration ``v`` and this
relation is inverted with the controller's own *nominal* model (robot parameters and slope it
assumes)::

    u = A^{-1} (v - b - J_y M^{-1}(G - C q')).

For the geometric PID, ``v`` is chosen so that, on the nominal model, the output error is
exactly the mechanical system ``I_e nabla_{q_e'} q_e' = tau~`` on ``S^1 x S^1`` (the paper's
"regularizing plus potential shaping" control); for the Grizzle 2001 baseline it is the
finite-time law (partial feedback linearization); with a PD law on ``y`` it is the standard
input-output linearization. On the true plant the mismatch shows up as the paper's
disturbance ``tau_d``.
"""

from numba import njit

from ..linalg import lu_factor, lu_solve
from ..model.kernels import ROBOT, drift_into, mass_matrix_into


@njit(cache=True, _nrt=False)
def regularize_into(N, s, c, cd, sd, dq, Jy, bias, v, u, M, piv, drift, XB, A, piv_out):
    """``u`` on the nominal model ``N`` (its robot row), from the trigonometric values of ``q``;
    ``M``, ``piv``, ``drift``, ``XB`` (m, n), ``A`` (p, m), ``piv_out`` are scratch."""
    B = ROBOT.B(N)
    n, m = B.shape
    p = Jy.shape[0]
    mass_matrix_into(N, cd, sd, M)
    lu_factor(M, piv)
    drift_into(N, s, c, sd, dq, drift)
    lu_solve(M, piv, drift)
    for k in range(m):
        for j in range(n):
            XB[k, j] = B[j, k]
        lu_solve(M, piv, XB[k])
    for i in range(p):
        r = v[i] - bias[i]
        for j in range(n):
            r -= Jy[i, j] * drift[j]
        u[i] = r
        for k in range(m):
            a = 0.0
            for j in range(n):
                a += Jy[i, j] * XB[k, j]
            A[i, k] = a
    lu_factor(A, piv_out)
    lu_solve(A, piv_out, u)
