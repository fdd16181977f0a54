"""The baseline of Grizzle, Abba and Plestan (2001): partial feedback linearization plus the
finite-time stabilizing law of Bhat and Bernstein, per output channel::

    q_e''_i = (1 / eps^2) psi(q_e_i, eps q_e'_i),
    psi(x1, x2) = -sign(x2) |x2|^a - sign(phi) |phi|^(a / (2 - a)),
    phi = x1 + sign(x2) |x2|^(2 - a) / (2 - a),

with ``0 < a < 1`` (``alpha`` in the paper, default 0.9) and ``eps > 0`` (default 0.1).
"""

import numpy as np

from .base import OutputController


def bhat_bernstein(x1, x2, a):
    phi = x1 + np.sign(x2) * np.abs(x2) ** (2.0 - a) / (2.0 - a)
    return -np.sign(x2) * np.abs(x2) ** a - np.sign(phi) * np.abs(phi) ** (a / (2.0 - a))


class FiniteTimePFL(OutputController):
    kind = "finite-time"

    def __init__(self, nominal, outputs, alpha=0.9, epsilon=0.1, torque_limit=None, saturate=True):
        super().__init__(nominal, outputs, torque_limit, saturate)
        if not 0.0 < alpha < 1.0:
            raise ValueError(f"alpha must lie in (0, 1), got {alpha}")
        if not epsilon > 0.0:
            raise ValueError(f"epsilon must be positive, got {epsilon}")
        self.alpha, self.epsilon = float(alpha), float(epsilon)

    def desired_acceleration(self, q, dq, e, de, z):
        return bhat_bernstein(e, self.epsilon * de, self.alpha) / self.epsilon ** 2
