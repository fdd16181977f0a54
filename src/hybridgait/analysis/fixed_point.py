"""Fixed points of maps by Newton's method with a central-difference Jacobian.

For a map ``P: R^n -> R^n`` we solve ``F(x) = P(x) - x = 0``. The Jacobian ``DP`` is taken by
central differences, column ``j`` with step ``h_j = h (1 + |x_j|)``. For a map evaluated by an
integrator whose result carries a (non-smooth) error ``eps`` (about its tolerances), a column
is off by about ``eps / h + h^2 |P'''|``; the best step is ``h ~ eps^(1/3)``. With
``rtol = 1e-11`` we take ``h = 1e-5`` (error ~1e-6 from the integrator, ~1e-10 from truncation);
``orbit`` reports the spread of the multipliers between two steps as their accuracy.
The eigenvalues of ``DP`` at the fixed point are the Floquet multipliers of the orbit.

A map that cannot be evaluated (the walker falls) raises ``MapFailure``; the search then
stops and says so, it never raises to the caller.
"""

from dataclasses import dataclass, field

import numpy as np


class MapFailure(RuntimeError):
    """The map could not be evaluated at a point (for a return map: the walker did not step)."""


@dataclass
class FixedPointResult:
    x: np.ndarray
    converged: bool
    iterations: int
    residual: float                  # |P(x) - x|_inf at x
    jacobian: np.ndarray | None      # DP at x
    message: str = ""
    history: list = field(default_factory=list)   # residual per iteration

    @property
    def multipliers(self):
        return np.linalg.eigvals(self.jacobian) if self.jacobian is not None else np.array([])

    @property
    def spectral_radius(self):
        mu = self.multipliers
        return float(np.max(np.abs(mu))) if mu.size else float("nan")


def jacobian(P, x, h=1e-5):
    """``DP(x)`` by central differences."""
    x = np.asarray(x, float)
    n = x.size
    J = np.empty((n, n))
    for j in range(n):
        hj = h * (1.0 + abs(x[j]))
        e = np.zeros(n)
        e[j] = hj
        J[:, j] = (np.asarray(P(x + e)) - np.asarray(P(x - e))) / (2.0 * hj)
    return J


def newton_fixed_point(P, x0, tol=1e-9, max_iter=12, h=1e-5, max_step=None, jacobian_fn=None):
    """Solve ``P(x) = x`` from ``x0``; returns a ``FixedPointResult`` (never raises ``MapFailure``).

    Damped Newton: ``dx = -(J - I)^{-1} (P(x) - x)`` with ``J = DP``, scaled down to
    ``max_step`` (inf-norm) when given, then halved (up to 10 times) until the residual
    ``|P(x) - x|_inf`` decreases and the map can be evaluated (the walker does not fall).
    The Jacobian is re-evaluated only when an iteration reduces the residual by less than a
    factor 4 (chord Newton: each Jacobian costs ``2 n`` map evaluations). Converged when the
    residual is below ``tol``; the Jacobian returned is evaluated afresh at the final point
    (its eigenvalues are the multipliers there). ``jacobian_fn(P, x, h)`` replaces the
    central differences.
    """
    jac = jacobian_fn or jacobian
    x = np.array(x0, float)
    n = x.size

    def residual(y):
        r = np.asarray(P(y)) - y
        if not np.all(np.isfinite(r)):
            raise MapFailure("the map returned a non-finite value")
        return r, float(np.max(np.abs(r)))

    try:
        r, res = residual(x)
    except MapFailure as exc:
        return FixedPointResult(x, False, 0, float("nan"), None, f"the map fails at the first guess: {exc}", [])
    history = [res]
    J, fresh = None, False
    try:
        for it in range(max_iter):
            if res < tol:
                return FixedPointResult(x, True, it, res, jac(P, x, h), "converged", history)
            if J is None:
                J, fresh = jac(P, x, h), True
            dx = -np.linalg.solve(J - np.eye(n), r)
            if max_step is not None and np.max(np.abs(dx)) > max_step:
                dx *= max_step / float(np.max(np.abs(dx)))
            last_error = "the residual did not decrease"
            for _ in range(11):
                try:
                    r_new, res_new = residual(x + dx)
                    if res_new < res:
                        break
                except MapFailure as exc:
                    last_error = str(exc)
                dx *= 0.5
            else:
                if not fresh:          # a stale Jacobian: retry from here with a fresh one
                    J = None
                    continue
                return FixedPointResult(x, False, it, res, None,
                                        f"the Newton line search failed ({last_error})", history)
            x, r = x + dx, r_new
            if res_new > 0.25 * res:
                J = None
            res, fresh = res_new, False
            history.append(res)
        if res < tol:
            return FixedPointResult(x, True, max_iter, res, jac(P, x, h), "converged", history)
    except MapFailure as exc:
        return FixedPointResult(x, False, len(history), history[-1], None,
                                f"the map failed during the search: {exc}", history)
    except np.linalg.LinAlgError as exc:
        return FixedPointResult(x, False, len(history), history[-1], None, f"singular Newton system: {exc}", history)
    return FixedPointResult(x, False, max_iter, res, None,
                            f"no convergence in {max_iter} Newton iterations (residual {res:.2e})", history)
