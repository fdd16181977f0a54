"""A ball around a stable gait's pre-impact state that the return map contracts: where a walker
of a batch may stop (early exit), known to walk on to the gait.

Let ``x*`` be a fixed point of the return map ``P`` on full pre-impact states (``return_map``)
and ``A = DP(x*)``, of spectral radius below 1. ``L`` solves the discrete Lyapunov equation
``A^T L A - L = -I`` (positive definite because ``A`` is stable), so that
``|A d|_L^2 = |d|_L^2 - |d|^2 <= kappa^2 |d|_L^2`` with ``kappa = sqrt(1 - 1 / lambda_max(L))``:
the linearization contracts in the norm ``|d|_L = sqrt(d^T L d)``. As ``P(x* + d) = x* + A d +
O(|d|^2)``, some ball ``|x - x*|_L <= r`` is mapped into itself with
``|P(x) - x*|_L <= kappa_bar |x - x*|_L``, ``kappa_bar = (1 + kappa) / 2 < 1``; every walker
whose pre-impact state lies in it walks on to the gait, its distance shrinking geometrically.

The radius is measured, not proved: from ``r0`` down by halves, the first ``r`` at which every
one of ``samples`` states drawn uniformly in the ball's slice of the switching surface (seeded)
completes its step under the problem's limits and lands at most ``kappa_bar`` times as far from
``x*``, then refined by bisection between it and the radius twice as large that failed. It is a
sampled certificate: a thin region of the ball that no sample hit could still fail (the tests
compare batches with early exit against full runs walker by walker).
"""

from dataclasses import dataclass

import numpy as np
from scipy.linalg import cholesky, solve_discrete_lyapunov

from ..outcomes import Outcome
from ..sim.batch import walk_batch_rows
from .fixed_point import jacobian
from .return_map import ReturnMap


@dataclass(frozen=True)
class ContractionBall:
    center: np.ndarray        # x*, the gait's pre-impact state (q, dq, z)
    L: np.ndarray             # the Lyapunov matrix of DP(x*): |d|_L = sqrt(d^T L d)
    radius: float             # r in |.|_L (0: no ball was certified)
    rate: float               # kappa, the linearization's contraction factor in |.|_L
    bound: float              # kappa_bar, the factor every sample met
    worst: float              # the largest factor |P(x) - x*|_L / |x - x*|_L among the samples at r
    samples: int

    def distance(self, x):
        """``|x - x*|_L`` for a state ``x`` or each row of an array of states."""
        d = np.asarray(x, float) - self.center
        return np.sqrt(np.einsum("...j,jk,...k->...", d, self.L, d))

    def to_dict(self):
        """Plain data (lists and numbers: JSON, a sweep's tasks); ``from_dict`` reads it back."""
        return {"center": self.center.tolist(), "L": self.L.tolist(), "radius": self.radius, "rate": self.rate,
                "bound": self.bound, "worst": self.worst, "samples": self.samples}

    @classmethod
    def from_dict(cls, data):
        return cls(**{**data, "center": np.asarray(data["center"], float), "L": np.asarray(data["L"], float)})

    def row(self):
        """The compiled walk's row ``(r^2, x*, L)`` (``sim.walk.inside_ball``)."""
        return np.concatenate(([self.radius ** 2], self.center, self.L.ravel()))


def contraction_ball(problem, center, samples=256, seed=0, r0=1.0, halvings=20, bisections=3, h=1e-5):
    """The ``ContractionBall`` of the gait of ``problem`` whose pre-impact state is ``center``
    (a fixed point of its return map, ``analysis.orbit.find_orbit``). ``DP`` by central
    differences at tight tolerances; the samples are walked by ``problem``'s own options and
    limits. Raises ``ValueError`` for an unstable gait."""
    center = np.asarray(center, float)
    P = ReturnMap(problem)
    A = jacobian(P, center, h)
    if np.max(np.abs(np.linalg.eigvals(A))) >= 1.0:
        raise ValueError("the gait is not stable: no ball contracts around it")
    L = solve_discrete_lyapunov(A.T, np.eye(A.shape[0]))
    L = 0.5 * (L + L.T)
    rate = float(np.sqrt(1.0 - 1.0 / np.max(np.linalg.eigvalsh(L))))
    bound = 0.5 * (1.0 + rate)
    Q = P.section_basis(center)
    C = cholesky(Q.T @ L @ Q, lower=True)          # w^T (Q^T L Q) w = |C^T w|^2
    rng = np.random.default_rng(seed)
    k = Q.shape[1]
    u = rng.standard_normal((samples, k))
    u *= (rng.random(samples) ** (1.0 / k) / np.linalg.norm(u, axis=1))[:, None]   # uniform in the unit ball
    directions = np.linalg.solve(C.T, u.T).T @ Q.T                                    # |d|_L = |u|

    unit = ContractionBall(center, L, 0.0, rate, bound, np.inf, samples)   # its distance() only

    def worst_factor(r):
        x0 = center + r * directions
        batch = walk_batch_rows(problem, x0, 1, pre_impact=True)
        if not np.all(batch.outcome == Outcome.COMPLETED):
            return np.inf
        return float(np.max(unit.distance(batch.pre_impact_state) / unit.distance(x0)))

    r = r0
    for k in range(halvings + 1):
        worst = worst_factor(r)
        if worst <= bound:
            if k > 0:
                low, high = r, 2 * r
                for _ in range(bisections):
                    mid = 0.5 * (low + high)
                    w = worst_factor(mid)
                    low, high, worst = (mid, high, w) if w <= bound else (low, mid, worst)
                r = low
            return ContractionBall(center, L, r, rate, bound, worst, samples)
        r *= 0.5
    return unit
