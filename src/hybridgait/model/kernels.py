"""Manipulator terms of a planar point-mass tree in absolute angles, as plain array functions.

Every point of the robot sits at ``p = sum_i a_i (sin q_i, cos q_i)`` in the surface frame
(x along the surface, y along its normal, stance foot at the origin), because each link angle
is measured from the surface normal.  With point masses ``m_k`` at rows ``a_k`` of a
coefficient matrix ``A`` the Lagrangian only needs two constant arrays:

* ``W = A^T diag(m) A`` (n x n), so that ``M_ij = W_ij cos(q_i - q_j) + delta_ij J_i``;
* ``w = A^T m`` (n), the first moments, so that ``V = g sum_i w_i cos(q_i - lambda)``.

Euler-Lagrange then gives (derivation in ``hybridgait.model.derivation``)::

    M(q) q'' + C(q, q') q' = G(q) + B u,
    C_ij = W_ij sin(q_i - q_j) q'_j,     G_i = -dV/dq_i = g w_i sin(q_i - lambda).

These functions take plain floats and arrays only, so they can be compiled with numba.
"""

import numpy as np


def mass_matrix(W, J, q):
    """``M(q)``: ``W_ij cos(q_i - q_j)`` plus the link inertias ``J`` on the diagonal."""
    d = q.reshape(-1, 1) - q.reshape(1, -1)
    return W * np.cos(d) + np.diag(J)


def coriolis(W, q, dq):
    """``C(q, dq)`` such that ``C @ dq`` is the vector of centripetal forces."""
    d = q.reshape(-1, 1) - q.reshape(1, -1)
    return W * np.sin(d) * dq.reshape(1, -1)


def gravity(w, g, slope, q):
    """``G(q) = -dV/dq``, right-hand side sign; ``slope`` > 0 is uphill."""
    return g * w * np.sin(q - slope)


def potential_energy(w, g, slope, q):
    """``V(q)`` relative to the stance foot, measured along gravity's up direction."""
    return g * np.sum(w * np.cos(q - slope))


def kinetic_energy(W, J, q, dq):
    return 0.5 * dq @ mass_matrix(W, J, q) @ dq


def point_position(a, q):
    """Surface-frame position ``sum_i a_i (sin q_i, cos q_i)``."""
    return np.array([np.sum(a * np.sin(q)), np.sum(a * np.cos(q))])


def point_jacobian(a, q):
    """``d p / d q`` (2 x n) of the point with coefficient row ``a``."""
    return np.vstack((a * np.cos(q), -a * np.sin(q)))


def point_velocity(a, q, dq):
    return point_jacobian(a, q) @ dq
