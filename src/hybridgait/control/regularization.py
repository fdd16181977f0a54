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

**Through a held contact** (double support, ``sim.domains``): with a second point held,
``M q'' = G - C q' + B u + J^T lambda`` and ``J q'' = -J' q'``, so ``q'' = a_0 + G_u u``, where
``a_0`` is the held acceleration under no torque and column ``k`` of ``G_u`` that of the torque
``u = e_k`` with no gravity, drift or ``J' q'`` (``model.kernels.hold_into``: ``lambda`` by the
Schur complement). The outputs then obey ``y'' = J_y a_0 + b + A_c u``, ``A_c = J_y G_u``, of rank
at most the held chain's degrees of freedom (``n - 2``; ``n - 1`` for a point of the pinned link,
a foot's heel, whose height is its one constraint). The domain's *controlled* outputs (rows
``R``, at most that many) are given their ``v`` exactly, and the torques' remaining
freedom (``m - |R|`` directions, the internal force between the feet among them) is fixed by the
least Euclidean norm of ``u``::

    u = A_R^T (A_R A_R^T)^{-1} (v_R - b_R - J_R a_0),

``A_R`` the rows ``R`` of ``A_c``; the other outputs are not controlled there. Least norm is this
package's choice (a weighted norm, or the internal force as a design variable, would be others);
it is computed on the nominal model with the held point's rows of the nominal robot. Where some
motors follow the domain's torque curves (``sim.domains``: ``u_k = tau_k`` for the motors off
``free``, ``F`` the diagonal of ``free``), the others are solved for, with the least norm among
them::

    u = (1 - F) tau + F A_R^T (A_R F A_R^T)^{-1} (v_R - b_R - J_R a_0 - A_R (1 - F) tau).
"""

from numba import njit

from ..linalg import lu_factor, lu_solve
from ..model.kernels import ROBOT, drift_into, held_directions_into, hold_into, hold_jacobian_into, mass_matrix_into


@njit(cache=True, _nrt=False, inline="always")
def _free_accelerations_into(N, s, c, cd, sd, dq, M, piv, drift, XB):
    """``M``'s LU factors (``piv``), ``drift = M^{-1} (G - C q')`` and ``XB[k] = M^{-1} B e_k``
    on the model ``N``: the accelerations of no torque and of each unit torque."""
    B = ROBOT.B(N)
    mass_matrix_into(N, cd, sd, M)
    lu_factor(M, piv)
    drift_into(N, s, c, sd, dq, drift)
    lu_solve(M, piv, drift)
    for k in range(B.shape[1]):
        for j in range(B.shape[0]):
            XB[k, j] = B[j, k]
        lu_solve(M, piv, XB[k])


@njit(cache=True, _nrt=False)
def regularize_into(N, s, c, cd, sd, dq, Jy, bias, v, u, M, piv, drift, XB, A, piv_out):
    """``u`` on the nominal model ``N`` (its robot row), from the trigonometric values of ``q``;
    ``M``, ``piv``, ``drift``, ``XB`` (m, n), ``A`` (p, m), ``piv_out`` are scratch."""
    n, m = ROBOT.B(N).shape
    p = Jy.shape[0]
    _free_accelerations_into(N, s, c, cd, sd, dq, M, piv, drift, XB)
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


@njit(cache=True, _nrt=False)
def regularize_held_into(N, s, c, cd, sd, dq, Jy, bias, v, controlled, free, tau, a, b, rows, incline, u, M, piv,
                         drift, XB, A, piv_out, J, jbias, Y, lam, Ac):
    """``u`` on the nominal model ``N`` with the contact point of rows ``a``, ``b``
    (``model.kernels.point_position``) held (``rows`` constraints at the ground's ``incline``:
    ``model.kernels.hold_jacobian_into``), giving the outputs with ``controlled[i] != 0`` the
    acceleration ``v_i`` with the least ``|u|`` of the motors with ``free[k] != 0``, the others
    ``u_k = tau_k`` (above). Scratch as ``regularize_into``'s, and
    ``J``, ``Y`` (2 x n), ``jbias``, ``lam`` (2), ``Ac`` (p x m); ``A`` (p x m, ``p = m``) holds
    ``A_R F A_R^T``, its rows of the uncontrolled outputs those of the identity."""
    n, m = ROBOT.B(N).shape
    p = Jy.shape[0]
    _free_accelerations_into(N, s, c, cd, sd, dq, M, piv, drift, XB)
    hold_jacobian_into(a, b, s, c, dq, rows, incline, J, jbias)
    held_directions_into(M, piv, J, Y, rows)
    hold_into(J, Y, drift, jbias, lam, rows)           # a_0
    jbias[0], jbias[1] = 0.0, 0.0
    for k in range(m):
        hold_into(J, Y, XB[k], jbias, lam, rows)       # column k of G_u
    for i in range(p):
        on = controlled[i] != 0.0
        r = v[i] - bias[i]
        for j in range(n):
            r -= Jy[i, j] * drift[j]
        for k in range(m):
            t = 0.0
            if on:
                for j in range(n):
                    t += Jy[i, j] * XB[k, j]
            Ac[i, k] = t
            if free[k] == 0.0:
                r -= t * tau[k]
        u[i] = r if on else 0.0
    for i in range(p):
        for l in range(p):
            t = 0.0
            if controlled[i] == 0.0:
                t = 1.0 if i == l else 0.0
            elif controlled[l] != 0.0:
                for k in range(m):
                    if free[k] != 0.0:
                        t += Ac[i, k] * Ac[l, k]
            A[i, l] = t
    lu_factor(A, piv_out)
    lu_solve(A, piv_out, u)                            # the multipliers w: u = F A_R^T w + (1 - F) tau
    for k in range(m):                                 # (XB's first column is free now)
        t = tau[k]
        if free[k] != 0.0:
            t = 0.0
            for i in range(p):
                t += Ac[i, k] * u[i]
        XB[k, 0] = t
    for k in range(m):
        u[k] = XB[k, 0]
