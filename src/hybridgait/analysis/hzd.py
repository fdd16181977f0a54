"""Hybrid zero dynamics of the three-link walker (Westervelt, Grizzle et al., *Feedback Control
of Dynamic Bipedal Robot Locomotion*, 2007, ch. 5; Grizzle, Abba, Plestan 2001).

The output-zeroing manifold ``Z = {q_e = 0, dq_e = 0}`` of ``q_e = (q3 - q3_ref, q1 + q2)`` is
``q = (q1, -q1, q3_ref)``, ``dq = e dq1`` with ``e = (1, -1, 0)``. The row ``a = (1, 1, 1)``
annihilates ``B`` (``a^T B = 0``): ``sigma = a^T M(q) dq`` is the angular momentum about the
stance foot, which the hip torques cannot change, and for point masses in absolute angles
``a^T (dM/dt - C) dq = 0``, so ``dsigma/dt = a^T G(q)`` exactly. On ``Z``::

    dq1/dt = sigma / I(q1),   dsigma/dt = a^T G(q1),   I(q1) = a^T M(q) e.

Hence ``zeta = sigma^2 / 2`` obeys ``d zeta / d q1 = I(q1) a^T G(q1)``: over a swing from
``q1+ = -q1_ref`` to ``q1- = q1_ref``, ``zeta- = zeta+ - V_zero`` with
``V_zero = -int I a^T G dq1``, and the step time is ``int I / sigma dq1``.

The impact does not map ``Z`` into ``Z`` for this walker (the post-impact ``dq_e`` is
generally non-zero), so the restricted map needs a projection of the post-impact state back
onto ``Z``. Two readings:

* ``"momentum"`` (default, the book's ``zeta = sigma`` coordinate): keep ``q1+`` and the
  angular momentum ``sigma+``; a fast (finite-time) output controller cannot change it.
* ``"velocity"``: keep ``q1+`` and ``dq1+`` (Grizzle et al. 2001's ``dq1`` approach).

Either way ``sigma+ = delta sigma-`` with a constant ``delta``, so the restricted map is
``zeta -> delta^2 zeta - V_zero``: a line of slope ``delta^2`` (the multiplier), fixed point
``zeta* = -V_zero / (1 - delta^2)``, valid when ``zeta`` stays positive over the swing.
Everything is computed on the *plant* (the true robot and slope): on ``Z`` the controller's
model no longer matters.
"""

from dataclasses import dataclass

import numpy as np

from ..model import impact_map

E = np.array([1.0, -1.0, 0.0])
A = np.array([1.0, 1.0, 1.0])
PROJECTIONS = ("momentum", "velocity")

_GL_X, _GL_W = np.polynomial.legendre.leggauss(32)


class HybridZeroDynamics:
    def __init__(self, plant, switch_angle, torso_ref, projection="momentum"):
        if projection not in PROJECTIONS:
            raise ValueError(f"projection must be one of {PROJECTIONS}, got {projection!r}")
        self.plant, self.q1_ref, self.q3_ref = plant, float(switch_angle), float(torso_ref)
        self.projection = projection
        self.delta = self._impact_ratio()

    def q(self, q1):
        return np.array([q1, -q1, self.q3_ref])

    def inertia(self, q1):
        """``I(q1) = a^T M(q) e`` on ``Z``."""
        return float(A @ self.plant.mass_matrix(self.q(q1)) @ E)

    def gravity_torque(self, q1):
        """``a^T G(q)`` on ``Z``: the gravity moment about the stance foot."""
        return float(A @ self.plant.gravity(self.q(q1)))

    def zero_dynamics(self, q1, dq1):
        """``ddq1`` of the reduced equation ``a^T (M e ddq1 + C e dq1 - G) = 0``."""
        q = self.q(q1)
        dq = E * dq1
        return float((A @ self.plant.gravity(q) - A @ self.plant.coriolis(q, dq) @ dq)
                     / (A @ self.plant.mass_matrix(q) @ E))

    def _impact_ratio(self):
        """``delta = sigma+ / sigma-`` for a pre-impact state on ``Z`` (independent of ``dq1-``)."""
        q_minus = self.q(self.q1_ref)
        sigma_minus = self.inertia(self.q1_ref)
        imp = impact_map(self.plant, q_minus, E)
        if self.projection == "momentum":
            sigma_plus = float(A @ self.plant.mass_matrix(imp.q) @ imp.dq)
        else:
            sigma_plus = imp.dq[0] * self.inertia(imp.q[0])
        self.post_impact_output_rate = np.array([imp.dq[2], imp.dq[0] + imp.dq[1]])  # per unit dq1-
        return float(sigma_plus / sigma_minus)

    def _nodes(self, a, b):
        return 0.5 * (b - a) * _GL_X + 0.5 * (a + b), 0.5 * (b - a) * _GL_W

    def _work(self, a, b):
        """``int_a^b I a^T G dq1`` (= ``zeta(b) - zeta(a)``)."""
        x, w = self._nodes(a, b)
        return float(sum(wi * self.inertia(xi) * self.gravity_torque(xi) for xi, wi in zip(x, w)))

    @property
    def v_zero(self):
        return -self._work(-self.q1_ref, self.q1_ref)

    def zeta_min_over_swing(self, zeta_plus):
        """The smallest ``zeta`` along a swing starting with ``zeta_plus`` (<= 0: it falls back),
        on a 200-interval grid of the swing."""
        if not hasattr(self, "_work_table"):
            grid = np.linspace(-self.q1_ref, self.q1_ref, 201)
            pieces = [self._work(a, b) for a, b in zip(grid[:-1], grid[1:])]
            self._work_table = np.cumsum(pieces)
        return float(zeta_plus + min(0.0, np.min(self._work_table)))

    def restricted_map(self, dq1_minus):
        """Pre-impact ``dq1-`` of the next step on ``Z`` from this one; ``nan`` when it falls back."""
        sigma = self.delta * self.inertia(self.q1_ref) * dq1_minus
        zeta_plus = 0.5 * sigma * sigma
        if sigma <= 0 or self.zeta_min_over_swing(zeta_plus) <= 0:
            return float("nan")
        zeta_minus = zeta_plus - self.v_zero
        return float(np.sqrt(2.0 * zeta_minus) / self.inertia(self.q1_ref))

    def step_time(self, dq1_minus):
        """Duration of the swing on ``Z`` that ends with ``dq1-`` (integral of ``I / sigma``)."""
        zeta_minus = 0.5 * (self.inertia(self.q1_ref) * dq1_minus) ** 2
        x, w = self._nodes(-self.q1_ref, self.q1_ref)
        total = 0.0
        for xi, wi in zip(x, w):
            zeta = zeta_minus - self._work(xi, self.q1_ref)
            if zeta <= 0:
                return float("nan")
            total += wi * self.inertia(xi) / np.sqrt(2.0 * zeta)
        return float(total)

    def fixed_point(self):
        """``HZDFixedPoint`` of the restricted map, or ``None`` when it has none."""
        d2 = self.delta ** 2
        if d2 >= 1.0:
            return None
        zeta_minus = -self.v_zero / (1.0 - d2)   # zeta- = d2 zeta- - V_zero
        if zeta_minus <= 0:
            return None
        dq1 = float(np.sqrt(2.0 * zeta_minus) / self.inertia(self.q1_ref))
        if self.delta <= 0 or self.zeta_min_over_swing(d2 * zeta_minus) <= 0:
            return None
        return HZDFixedPoint(pre_impact_dq1=dq1, step_time=self.step_time(dq1), multiplier=d2,
                             delta=self.delta, v_zero=self.v_zero, projection=self.projection)


@dataclass(frozen=True)
class HZDFixedPoint:
    pre_impact_dq1: float   # rad/s
    step_time: float        # s
    multiplier: float       # slope of the restricted map at its fixed point (= delta^2)
    delta: float            # sigma+ / sigma-
    v_zero: float           # J kg m^2 (zeta units)
    projection: str

    def to_dict(self):
        return {"pre_impact_dq1": self.pre_impact_dq1, "step_time": self.step_time, "multiplier": self.multiplier}
