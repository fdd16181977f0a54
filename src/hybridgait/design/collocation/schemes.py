"""Collocation schemes: how the states at an interval's points meet the dynamics there.

An interval of length ``h`` has ``d + 1`` points at ``t_k + h tau_r`` (``tau_0 = 0``, ``tau_d =
1``, shared with the next interval); the state ``x`` and its rate ``f = (q', q'')`` are known at
every point. A scheme gives the defects (zero on a solution) and the quadrature weights ``w_r``
of ``int_0^h g dt = h sum_r w_r g(tau_r)``.

* ``HermiteSimpson`` (``d = 2``; Hargraves & Paris 1987, the separated form of Betts 2010, sec.
  4.6): ``x_1 - x_0 = h/6 (f_0 + 4 f_m + f_1)``, ``x_m = (x_0 + x_1)/2 + h/8 (f_0 - f_1)``;
  fourth order, Simpson's rule.
* ``Radau`` (``d`` points of Legendre-Gauss-Radau, ``tau_d = 1``: Radau IIA, order ``2 d - 1``;
  the scheme of GPOPS and of CasADi's examples): the state is the polynomial of degree ``d``
  through the ``d + 1`` points, its derivative at each Radau point equals ``f`` there; the
  quadrature is Radau's on those points (the first point's weight is zero).
"""

import casadi as ca
import numpy as np
from numpy.polynomial import polynomial as P

from . import SCHEME_NAMES


class HermiteSimpson:
    name = "hermite-simpson"
    d = 2
    order = 4
    tau = np.array([0.0, 0.5, 1.0])
    weights = np.array([1.0, 4.0, 1.0]) / 6.0

    def defects(self, X, F, H):
        """The defects of every interval: ``X``, ``F`` (rows, points), ``H`` the lengths (rows, N)."""
        x0, xm, x1, f0, fm, f1 = X[:, 0:-1:2], X[:, 1::2], X[:, 2::2], F[:, 0:-1:2], F[:, 1::2], F[:, 2::2]
        return ca.vertcat(ca.vec(x1 - x0 - H / 6 * (f0 + 4 * fm + f1)), ca.vec(xm - (x0 + x1) / 2 - H / 8 * (f0 - f1)))


class Radau:
    name = "radau"

    def __init__(self, d=3):
        self.d, self.order = int(d), 2 * int(d) - 1
        self.tau = np.append(0.0, ca.collocation_points(self.d, "radau"))
        basis = [P.polyfromroots(np.delete(self.tau, r)) / np.prod(self.tau[r] - np.delete(self.tau, r))
                 for r in range(self.d + 1)]
        #: C[r, j] = L_r'(tau_j): the derivative at point j of the polynomial through the points
        self.C = np.array([[P.polyval(self.tau[j], P.polyder(b)) for j in range(self.d + 1)] for b in basis])
        inner = self.tau[1:]
        radau = [P.polyfromroots(np.delete(inner, r)) / np.prod(inner[r] - np.delete(inner, r)) for r in range(self.d)]
        self.weights = np.append(0.0, [P.polyval(1.0, P.polyint(b)) - P.polyval(0.0, P.polyint(b)) for b in radau])

    def defects(self, X, F, H):
        d, N = self.d, H.shape[1]
        at = [every(X, r, N, d) for r in range(d + 1)]
        out = []
        for j in range(1, d + 1):
            slope = sum(float(self.C[r, j]) * at[r] for r in range(d + 1))
            out.append(ca.vec(slope - H * every(F, j, N, d)))
        return ca.vertcat(*out)


def every(X, start, count, step):
    """Columns ``start, start + step, ...`` of ``X``, ``count`` of them (CasADi's slices stop
    inside the matrix)."""
    return X[:, start:start + (count - 1) * step + 1:step]


SCHEMES = dict(zip(SCHEME_NAMES, (Radau, HermiteSimpson)))
