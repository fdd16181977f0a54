"""The five-link walker fits the same planar model: passive energy conservation and impact
invariants hold with no code specific to it."""

import numpy as np
from scipy.integrate import solve_ivp

from hybridgait.model import FiveLinkBiped, impact_map


def angular_momentum_about(model, q, dq, point):
    """Angular momentum of the point masses (z component) about ``point``, surface frame."""
    H = 0.0
    for a, m in zip(model.coefficients, model.masses):
        p = np.array([np.sum(a * np.sin(q)), np.sum(a * np.cos(q))]) - point
        v = np.array([np.sum(a * np.cos(q) * dq), -np.sum(a * np.sin(q) * dq)])
        H += m * (p[0] * v[1] - p[1] * v[0])
    return H


def test_passive_five_link_conserves_energy():
    model = FiveLinkBiped(slope=0.1)
    rng = np.random.default_rng(1)

    def f(t, x):
        q, dq = x[:5], x[5:]
        return np.concatenate((dq, model.acceleration(q, dq, np.zeros(4))))

    x0 = np.concatenate((rng.uniform(-0.4, 0.4, 5), rng.uniform(-1, 1, 5)))
    sol = solve_ivp(f, (0, 1.0), x0, method="DOP853", rtol=1e-12, atol=1e-12)
    E = [model.energy(x[:5], x[5:]) for x in sol.y.T]
    assert np.ptp(E) < 1e-8 * max(1.0, abs(E[0]))


def test_five_link_impact_invariants():
    model = FiveLinkBiped()
    rng = np.random.default_rng(2)
    for _ in range(50):
        q = np.array([0.25, 0.3, -0.2, -0.3, 0.1]) + rng.normal(0, 0.05, 5)
        dq = rng.normal(0, 1.0, 5)
        foot = model.swing_foot_position(q)
        imp = impact_map(model, q, dq)
        # angular momentum about the impact point is conserved (the impulse acts there)
        H_minus = angular_momentum_about(model, q, dq, foot)
        assert np.allclose(model.relabel.T @ imp.q, q)   # the relabelling is a permutation
        # post-impact velocities are those of a chain pinned at the new stance foot
        H_plus = angular_momentum_about(model, imp.q, imp.dq, np.zeros(2))
        assert abs(H_plus - H_minus) < 1e-9 * max(1.0, abs(H_minus))
        assert model.kinetic_energy(imp.q, imp.dq) <= model.kinetic_energy(q, dq) + 1e-12
        # the new stance foot is at rest: the hip velocity seen from it (pinned chain) equals the
        # hip velocity seen from the old stance foot, which moves with old_stance_foot_velocity
        from_new_stance = model.hip_velocity(imp.q, imp.dq)
        from_old_stance = imp.old_stance_foot_velocity + model.hip_velocity(q, model.relabel.T @ imp.dq)
        assert np.allclose(from_new_stance, from_old_stance, atol=1e-10)
