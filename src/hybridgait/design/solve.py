"""Solve a gait design (``problem.GaitDesign``) with SciPy's SLSQP.

SLSQP (Kraft 1988, sequential least squares) suits this program: a few tens of variables,
dense constraint Jacobians, every evaluation a quadrature along one step (a few ms), gradients
by forward differences of those deterministic, smooth evaluations. IPOPT (``cyipopt``) has no
wheel for this platform. Measured on ``rabbit-walk`` (``benchmarks/design.py``): SLSQP converges
in 24 iterations (1,451 evaluations, 5.6 s); ``trust-constr`` from the same guess had not
converged after 900 iterations (66,804 evaluations, 289 s) at twice the cost. A design
is converged when SLSQP says so and every constraint holds to ``FEASIBLE`` (in its scaled
units); otherwise the result names the constraint that binds most.
"""

import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

FEASIBLE = 1e-6


class DesignError(ValueError):
    """A first guess that is not a step on the zero dynamics (one line, naming why)."""


@dataclass
class DesignResult:
    converged: bool
    message: str
    x: np.ndarray
    outputs: object            # control.VirtualConstraints, impact invariant
    gait: object               # gait_on_z.GaitOnZ
    cost: float                # the design's cost (unscaled)
    iterations: int
    evaluations: int
    seconds: float
    binding: tuple             # (name, violation) of the most violated constraint
    collocation: object = None  # the collocation's solution (``collocation.solve.CollocationResult``)
    domain_outputs: tuple = None   # a step of several domains: each one's outputs (``outputs`` the first's)


def _stacked(design, x, equality):
    return np.concatenate([c.values for c in design.constraints(x) if c.equality == equality])


def solve(design, x0, max_iterations=300, tolerance=1e-9, progress=None):
    """Minimize ``design``'s cost from ``x0``; ``progress(iteration, cost, (name, violation))``
    after each iteration. A Ctrl-C stops the solver and raises ``KeyboardInterrupt``."""
    x0 = np.asarray(x0, float)
    try:
        design.scale = 1.0
        design.scale = design.raw_cost(design.gait(x0)) or 1.0
        sizes = [len(_stacked(design, x0, e)) for e in (True, False)]
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise DesignError(f"the first guess is not a step on the zero dynamics: {exc}") from None
    evaluations = [0]

    def guarded(f, size):
        def g(x):
            evaluations[0] += 1
            try:
                return f(x)
            except (ValueError, np.linalg.LinAlgError, FloatingPointError):
                return np.full(size, np.nan) if size else np.nan
        return g

    cost = guarded(design.cost, 0)
    eq = guarded(lambda x: _stacked(design, x, True), sizes[0])
    ineq = guarded(lambda x: _stacked(design, x, False), sizes[1])
    iteration = [0]

    def callback(x):
        iteration[0] += 1
        if progress is not None:
            progress(iteration[0], design.raw_cost(design.gait(x)), design.binding(x))

    began = time.perf_counter()
    res = minimize(cost, x0, method="SLSQP", callback=callback,
                   constraints=[{"type": "eq", "fun": eq}, {"type": "ineq", "fun": ineq}],
                   options=dict(maxiter=max_iterations, ftol=tolerance))
    seconds = time.perf_counter() - began
    x = res.x
    try:
        gait, binding = design.gait(x), design.binding(x)
    except (ValueError, np.linalg.LinAlgError) as exc:
        return DesignResult(False, f"the solver ended where the gait cannot be evaluated ({exc})", x, None, None,
                            float("nan"), res.nit, evaluations[0], seconds, ("evaluation", float("inf")))
    feasible = binding[1] <= FEASIBLE
    converged = bool(res.success and feasible)
    if converged:
        message = f"converged after {res.nit} iterations"
    elif feasible:
        message = f"feasible but not optimal after {res.nit} iterations ({res.message})"
    else:
        message = (f"no feasible gait found ({res.message}): the constraint that binds is "
                   f"'{binding[0]}' (violated by {binding[1]:.3g})")
    return DesignResult(converged, message, x, design.outputs(x), gait, design.raw_cost(gait), res.nit,
                        evaluations[0], seconds, binding)
