"""Hybrid zero dynamics of a walker with one degree of underactuation (Westervelt, Grizzle et
al., *Feedback Control of Dynamic Bipedal Robot Locomotion*, 2007, ch. 5; Grizzle, Abba,
Plestan 2001).

On the output-zeroing manifold ``Z = {y = 0, y' = 0}`` of outputs ``y = H0 q - h_d(theta)``,
``theta = c q``, the configuration is a curve in the phase: ``[H0; c] q = [h_d(theta); theta]``,
so ``q = q(theta)``, ``q' = q_theta(theta) theta'``. The row ``a = (1, ..., 1)`` annihilates
``B`` (every torque acts between two links), and the kinetic energy depends on ``q`` through
angle differences only, so ``sigma = a^T M(q) q'``, the angular momentum about the stance
foot, obeys ``dsigma/dt = a^T G(q)`` exactly: the hip torques cannot change it. On ``Z``::

    theta' = sigma / I(theta),   dsigma/dt = a^T G(q(theta)),   I(theta) = a^T M(q(theta)) q_theta(theta).

Hence ``zeta = sigma^2 / 2`` obeys ``d zeta / d theta = I(theta) a^T G(q(theta))``: over a
swing from ``theta+`` to ``theta-``, ``zeta- = zeta+ - V_zero`` with
``V_zero = -int I a^T G dtheta``, and the step time is ``int I / sigma dtheta``.

The impact need not map ``Z`` into ``Z`` (for the paper's constant outputs the post-impact
output rate is generally non-zero), so the restricted map needs a projection of the
post-impact state back onto ``Z``. Two readings:

* ``"momentum"`` (default, the book's ``zeta = sigma`` coordinate): keep ``theta+`` and the
  angular momentum ``sigma+``; a fast (finite-time) output controller cannot change it.
* ``"velocity"``: keep ``theta+`` and ``theta'+`` (Grizzle et al. 2001's ``dq1`` approach).

Either way ``sigma+ = delta sigma-`` with a constant ``delta``, so the restricted map is
``zeta -> delta^2 zeta - V_zero``: a line of slope ``delta^2`` (the multiplier), fixed point
``zeta* = -V_zero / (1 - delta^2)``, valid when ``zeta`` stays positive over the swing.
Everything is computed on the *plant* (the true robot and slope): on ``Z`` the controller's
model no longer matters. The end of the step is the switching value of the phase
(``gait.guard = "switch"``).
"""

from dataclasses import dataclass

import numpy as np

PROJECTIONS = ("momentum", "velocity")

_GL_X, _GL_W = np.polynomial.legendre.leggauss(32)


class HybridZeroDynamics:
    """The HZD of ``plant`` under ``outputs`` (``VirtualConstraints``), the step ending at the
    phase ``theta_minus``."""

    def __init__(self, plant, outputs, theta_minus, projection="momentum"):
        if projection not in PROJECTIONS:
            raise ValueError(f"projection must be one of {PROJECTIONS}, got {projection!r}")
        Phi = np.vstack((outputs.H0, outputs.phase))
        if Phi.shape[0] != Phi.shape[1] or abs(np.linalg.det(Phi)) < 1e-12:
            raise ValueError("the hybrid zero dynamics needs outputs that fix the configuration but for the phase")
        self.plant, self.outputs, self.projection = plant, outputs, projection
        self.a = np.ones(plant.n)
        self.theta_minus = float(theta_minus)
        q_minus, dq_minus = self.q(self.theta_minus), self.q_theta(self.theta_minus)
        result = plant.impact(q_minus, dq_minus)
        self.theta_plus = float(outputs.phase @ result[0])
        self.delta = self._impact_ratio(result)

    @classmethod
    def of(cls, problem, projection="momentum"):
        """The HZD of a ``WalkProblem`` (the plant under the controller's outputs and guard), or
        None when it has none here (no outputs, not one degree of underactuation, no switching
        value; a domain with outputs of its own or a contact held: not one curve on one domain)."""
        outputs, guard = problem.controller.outputs, problem.guard
        if outputs.p != problem.n - 1 or guard.kind != "switch":
            return None
        if any(d.outputs is not None or d.holds for d in problem.domains):
            return None
        try:
            return cls(problem.plant, outputs, guard.value, projection)
        except ValueError:
            return None

    @property
    def phase_rate_name(self):
        """``"dq1"`` for the phase ``theta = q1`` (the paper's), else ``"phase rate"``."""
        c = self.outputs.phase
        unit = np.flatnonzero(c)
        return f"dq{unit[0] + 1}" if unit.size == 1 and c[unit[0]] == 1 else "phase rate"

    def q(self, theta):
        return self.outputs.zero_dynamics_curve(theta)[0]

    def q_theta(self, theta):
        return self.outputs.zero_dynamics_curve(theta)[1]

    def inertia(self, theta):
        """``I(theta) = a^T M(q) q_theta`` on ``Z``."""
        return float(self.a @ self.plant.mass_matrix(self.q(theta)) @ self.q_theta(theta))

    def gravity_torque(self, theta):
        """``a^T G(q)`` on ``Z``: the gravity moment about the stance foot."""
        return float(self.a @ self.plant.gravity(self.q(theta)))

    def _impact_ratio(self, result):
        """``delta = sigma+ / sigma-`` for a pre-impact state on ``Z`` (independent of ``theta'-``)."""
        q_plus, dq_plus = result[0], result[1]
        sigma_minus = self.inertia(self.theta_minus)
        if self.projection == "momentum":
            sigma_plus = float(self.a @ self.plant.mass_matrix(q_plus) @ dq_plus)
        else:
            sigma_plus = float(self.outputs.phase @ dq_plus) * self.inertia(self.theta_plus)
        y, dy, _, _ = self.outputs.evaluate(q_plus, dq_plus)
        self.post_impact_output_rate = dy           # per unit theta'-
        return float(sigma_plus / sigma_minus)

    def _nodes(self, a, b):
        return 0.5 * (b - a) * _GL_X + 0.5 * (a + b), 0.5 * (b - a) * _GL_W

    def _work(self, a, b):
        """``int_a^b I a^T G dtheta`` (= ``zeta(b) - zeta(a)``)."""
        x, w = self._nodes(a, b)
        return float(sum(wi * self.inertia(xi) * self.gravity_torque(xi) for xi, wi in zip(x, w)))

    @property
    def v_zero(self):
        return -self._work(self.theta_plus, self.theta_minus)

    def zeta_min_over_swing(self, zeta_plus):
        """The smallest ``zeta`` along a swing starting with ``zeta_plus`` (<= 0: it falls back),
        on a 200-interval grid of the swing."""
        if not hasattr(self, "_work_table"):
            grid = np.linspace(self.theta_plus, self.theta_minus, 201)
            pieces = [self._work(a, b) for a, b in zip(grid[:-1], grid[1:])]
            self._work_table = np.cumsum(pieces)
        return float(zeta_plus + min(0.0, np.min(self._work_table)))

    def restricted_map(self, dtheta_minus):
        """Pre-impact ``theta'-`` of the next step on ``Z`` from this one; ``nan`` when it falls back."""
        sigma = self.delta * self.inertia(self.theta_minus) * dtheta_minus
        zeta_plus = 0.5 * sigma * sigma
        if sigma <= 0 or self.zeta_min_over_swing(zeta_plus) <= 0:
            return float("nan")
        zeta_minus = zeta_plus - self.v_zero
        return float(np.sqrt(2.0 * zeta_minus) / self.inertia(self.theta_minus))

    def step_time(self, dtheta_minus):
        """Duration of the swing on ``Z`` that ends with ``theta'-`` (integral of ``I / sigma``)."""
        zeta_minus = 0.5 * (self.inertia(self.theta_minus) * dtheta_minus) ** 2
        x, w = self._nodes(self.theta_plus, self.theta_minus)
        total = 0.0
        for xi, wi in zip(x, w):
            zeta = zeta_minus - self._work(xi, self.theta_minus)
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
        dtheta = float(np.sqrt(2.0 * zeta_minus) / self.inertia(self.theta_minus))
        if self.delta <= 0 or self.zeta_min_over_swing(d2 * zeta_minus) <= 0:
            return None
        return HZDFixedPoint(pre_impact_dtheta=dtheta, step_time=self.step_time(dtheta), multiplier=d2,
                             delta=self.delta, v_zero=self.v_zero, projection=self.projection)


@dataclass(frozen=True)
class HZDFixedPoint:
    pre_impact_dtheta: float   # rad/s, the phase rate (dq1 for the paper's phase theta = q1)
    step_time: float           # s
    multiplier: float          # slope of the restricted map at its fixed point (= delta^2)
    delta: float               # sigma+ / sigma-
    v_zero: float              # J kg m^2 (zeta units)
    projection: str

    def to_dict(self):
        return {"pre_impact_dtheta": self.pre_impact_dtheta, "step_time": self.step_time,
                "multiplier": self.multiplier}
