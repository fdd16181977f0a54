"""The baseline of Grizzle, Abba and Plestan (2001): partial feedback linearization plus the
finite-time stabilizing law of Bhat and Bernstein, per output channel::

    y''_i = (1 / eps^2) psi(y_i, eps y'_i),
    psi(x1, x2) = -sign(x2) |x2|^a - sign(phi) |phi|^(a / (2 - a)),
    phi = x1 + sign(x2) |x2|^(2 - a) / (2 - a),

with ``0 < a < 1`` (``alpha`` in the paper, default 0.9) and ``eps > 0`` (default 0.1); the
Westervelt et al. book's ``control_three_link.m`` is the same law.
"""

import numpy as np
from numba import njit

from ..kernel import kernel
from ..layout import Layout
from .law import LAW_SIGNATURE, Controller, Parameter

FINITE_TIME = Layout("FiniteTime", """
    alpha     the exponent a, in (0, 1)
    epsilon   s, the time scale eps
""")


@njit(cache=True, _nrt=False)
def bhat_bernstein(x1, x2, a):
    phi = x1 + np.sign(x2) * np.abs(x2) ** (2.0 - a) / (2.0 - a)
    return -np.sign(x2) * np.abs(x2) ** a - np.sign(phi) * np.abs(phi) ** (a / (2.0 - a))


@kernel(LAW_SIGNATURE, description="the finite-time law")
def finite_time_law(params, q, dq, s, c, y, dy, z, v, dz, work):
    """The Bhat-Bernstein law on each output."""
    eps, a = FINITE_TIME.epsilon(params), FINITE_TIME.alpha(params)
    for i in range(y.size):
        v[i] = bhat_bernstein(y[i], eps * dy[i], a) / eps ** 2


class FiniteTimePFL(Controller):
    """``FiniteTimePFL(nominal, outputs, alpha=0.9, epsilon=0.1)``."""

    kind = "finite-time"
    PARAMETERS = {
        "alpha": Parameter(0.9, "open_unit_interval", "exponent a of the Bhat-Bernstein law"),
        "epsilon": Parameter(0.1, "positive", "time scale eps of the Bhat-Bernstein law, s"),
    }
    law = finite_time_law
    smooth = False          # |y|^a with a < 1: not differentiable on Z, where its gaits run

    def pack(self):
        return FINITE_TIME.pack(alpha=self.alpha, epsilon=self.epsilon)
