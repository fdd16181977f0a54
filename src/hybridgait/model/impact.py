"""Rigid impact of the swing foot with the ground, followed by the relabelling ``R``.

The model of Grizzle, Abba and Plestan (2001) and of the paper's appendix: at the impact
the robot is a free-floating tree (generalized coordinates ``q`` plus the hip position
``p_h``), the impact is instantaneous, the impulsive ground force ``F`` acts at the swing foot
only, the swing foot does not slip or rebound (its velocity is zero after the impact), and the
torques are not impulsive. With the extended inertia ``D_e`` and ``E = d p_2 / d(q, p_h)``::

    D_e (dq_e+ - dq_e-) = E^T F,        E dq_e+ = 0,

a linear system in ``(dq_e+, F)``. The old stance foot must then leave the ground, the normal
impulse be positive and the tangential one within the friction cone: ``ImpactChecks`` switches
each check on or off.
"""

from dataclasses import dataclass

import numpy as np

from . import kernels


@dataclass(frozen=True)
class ImpactChecks:
    """Validity conditions of an impact. ``friction`` is the Coulomb coefficient (None: no check)."""

    positive_normal_impulse: bool = True
    friction: float | None = None
    stance_foot_lifts: bool = True


@dataclass(frozen=True)
class ImpactResult:
    q: np.ndarray          # post-impact configuration, relabelled
    dq: np.ndarray         # post-impact velocity, relabelled
    impulse: np.ndarray    # (tangential, normal) impulse on the new stance foot, N s
    old_stance_foot_velocity: np.ndarray  # surface frame, after the impact

    def violation(self, checks):
        """The first violated validity condition as a short name, or None."""
        F_t, F_n = self.impulse
        if checks.positive_normal_impulse and not F_n > 0:
            return "negative_normal_impulse"
        if checks.friction is not None and abs(F_t) > checks.friction * F_n:
            return "foot_slips"
        if checks.stance_foot_lifts and not self.old_stance_foot_velocity[1] > 0:
            return "stance_foot_stays"
        return None


def floating_base_moments(model):
    """``(W_h, w_h, M)``: ``W`` and ``w`` of the tree with the hip as the base point, total mass.

    With ``A_h = A - 1 a_hip^T`` (coefficient rows relative to the hip),
    ``W_h = A_h^T diag(m) A_h`` and ``w_h = A_h^T m``; constant, so the compiled path packs them.
    """
    C = model.coefficients - model.hip
    return C.T @ (model.masses[:, None] * C), C.T @ model.masses, float(np.sum(model.masses))


def extended_inertia(model, q):
    """``D_e``: inertia of the floating tree in ``(q, p_h)``, hip as the base point."""
    n = model.n
    Wc, wc, total_mass = floating_base_moments(model)
    D = np.zeros((n + 2, n + 2))
    D[:n, :n] = kernels.mass_matrix(Wc, model.link_inertia, q)
    D[:n, n:] = (wc * np.vstack((np.cos(q), -np.sin(q)))).T
    D[n:, :n] = D[:n, n:].T
    D[n:, n:] = np.eye(2) * total_mass
    return D


def impact_map(model, q, dq):
    """Apply the rigid impact at pre-impact state ``(q, dq)`` and relabel the legs."""
    q = np.asarray(q, dtype=float)
    dq = np.asarray(dq, dtype=float)
    n = model.n
    D = extended_inertia(model, q)
    E = np.hstack((kernels.point_jacobian(model.swing_foot - model.hip, q), np.eye(2)))
    dqe_minus = np.concatenate((dq, kernels.point_velocity(model.hip, q, dq)))
    kkt = np.zeros((n + 4, n + 4))
    kkt[: n + 2, : n + 2] = D
    kkt[: n + 2, n + 2:] = -E.T
    kkt[n + 2:, : n + 2] = E
    rhs = np.concatenate((D @ dqe_minus, np.zeros(2)))
    sol = np.linalg.solve(kkt, rhs)
    dqe_plus, F = sol[: n + 2], sol[n + 2:]
    dq_plus, dp_hip = dqe_plus[:n], dqe_plus[n:]
    old_stance_velocity = dp_hip - kernels.point_velocity(model.hip, q, dq_plus)
    R = model.relabel
    return ImpactResult(q=R @ q, dq=R @ dq_plus, impulse=F, old_stance_foot_velocity=old_stance_velocity)
