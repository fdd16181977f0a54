"""The return map's Jacobian from the variational equations and the saltation matrix.

The return map (``return_map``) from a pre-impact state ``x`` is ``P(x) = phi(T(x+), x+)``
with ``x+ = Delta(x)`` (the impact, the relabelling and the controller's ``after_impact``),
``phi`` the swing's flow and ``T`` the time at which it meets the step's guard
``g(x) = 0`` again. By the chain rule (Aizerman & Gantmakher 1958; Hiskens & Pai 2000)::

    DP(x) = S(x-) Phi(T) DDelta(x),     S(x-) = I - f(x-) dg^T / (dg^T f(x-)),

(and across a cycle of domains, ``Phi(T)`` is each domain's flow in turn with the saltation
of each transition between them: ``saltation``),

* ``Phi(T) = d phi(T, x+) / d x+``, from the variational equations ``Phi' = Df(x(t)) Phi``,
  ``Phi(0) = I``, integrated beside the state by SciPy's DOP853 (eighth order) at
  ``rtol = 1e-12``; ``Df`` from the compiled vector field (``sim.vector_field``);
* ``S``, the saltation matrix of a guard that does not depend on time: the step's end moves
  with the state, ``dT = -dg^T Phi dx+ / (dg^T f(x-))``; ``dg = (dg/dq, 0, 0)``;
* ``DDelta``, by sixth-order central differences of the impact map (algebraic: no integrator).

So ``DP`` is accurate to about ``1e-10``, where central differences of ``P`` itself are limited
to about ``1e-6`` by the tolerance of the integrator inside them (``fixed_point``). How we know
(``tests/test_variational.py``): on a designed gait (impact-invariant outputs held exactly) the
largest Floquet multiplier must equal the hybrid zero dynamics' ``delta^2``, an algebraic
quantity of the impact: they agree to 4e-11 (three-link) and 8e-12 (RABBIT); the Liouville
identity ``det Phi(T) = det M(q+) / det M(q-)`` of a passive walker holds to 1e-10; the impact
is linear in the velocities; ``DP`` agrees with differences of ``P`` and between tolerances.
"""

import numpy as np
from scipy.integrate import solve_ivp

from ..sim.vector_field import vector_field, vector_field_jacobian

RTOL, ATOL = 1e-12, 1e-12
IMPACT_STEP = 1e-3


def flow_jacobian(problem, x0, T, rtol=RTOL, atol=ATOL, domain=0):
    """``(x(T), Phi(T))`` of the swing in ``domain`` from ``x0`` over ``[0, T]`` (variational
    equations)."""
    x0 = np.asarray(x0, float)
    nx = x0.size

    def augmented(t, y):
        f, J = vector_field_jacobian(problem, y[:nx], domain=domain)
        return np.concatenate((f, (J @ y[nx:].reshape(nx, nx)).ravel()))

    y0 = np.concatenate((x0, np.eye(nx).ravel()))
    sol = solve_ivp(augmented, (0.0, float(T)), y0, method="DOP853", rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"the variational equations could not be integrated: {sol.message}")
    y = sol.y[:, -1]
    return y[:nx], y[nx:].reshape(nx, nx)


def post_impact(problem, x):
    """``Delta(x)``: the state after the impact at the pre-impact state ``x = (q, q', z)``."""
    n = problem.n
    q, dq, _ = problem.plant.impact(x[:n], x[n:2 * n])
    return np.concatenate((q, dq, problem.controller.states_after_impact(x[2 * n:])))


def impact_jacobian(problem, x, h=IMPACT_STEP):
    """``DDelta(x)`` by sixth-order central differences (as ``sim.vector_field``), column ``j``
    with step ``h (1 + |x_j|)``."""
    x = np.asarray(x, float)
    nx = x.size
    J = np.zeros((nx, nx))
    for j in range(nx):
        hj = h * (1.0 + abs(x[j]))
        for w, o in zip((-1.0, 9.0, -45.0, 45.0, -9.0, 1.0), (-3.0, -2.0, -1.0, 1.0, 2.0, 3.0)):
            e = x.copy()
            e[j] += o * hj
            J[:, j] += w * post_impact(problem, e)
        J[:, j] /= 60.0 * hj
    return J


def saltation(problem, x_minus, domain=0, into=None):
    """The saltation matrix where the swing in ``domain`` meets a guard at ``x-``: of the step's
    end, ``S = I - f dg^T / (dg^T f)`` (the impact's own Jacobian follows in ``DDelta``); of a
    ``CONTINUE`` transition into domain ``into`` (no jump, the phase's guard ``dg = (c, 0, 0)``),
    ``S = I + (f+ - f-) dg^T / (dg^T f-)`` (Hiskens & Pai 2000): the identity where the two
    domains' vector fields agree."""
    n, nx = problem.n, len(x_minus)
    x_minus = np.asarray(x_minus, float)
    dg = np.zeros(nx)
    if into is None:
        dg[:n] = problem.guard.gradient(problem.plant, x_minus[:n])
    else:
        dg[:n] = problem.guard.phase
    f = vector_field(problem, x_minus, domain)[0][0]
    rate = dg @ f
    if not abs(rate) > 0:
        raise ValueError("the swing meets a guard tangentially (dg/dt = 0): the transition is not transversal")
    jump = -f if into is None else vector_field(problem, x_minus, into)[0][0] - f
    return np.eye(nx) + np.outer(jump, dg) / rate


def return_map_jacobian(problem, x, durations, x_minus, rtol=RTOL):
    """``DP(x)`` from a step's pre-impact state ``x``, the time it spent in each domain of the
    cycle (``durations``, in order; NaN for a domain it skipped) and where it ended, ``x_minus``
    (``ReturnMap.step`` gives them): ``DP = S(x-) Phi_last ... S_1 Phi_1 DDelta(x)``, each
    ``S_k`` the saltation of a ``CONTINUE`` transition."""
    visited = [d for d, t in enumerate(durations) if t == t]
    state = post_impact(problem, np.asarray(x, float))
    J = impact_jacobian(problem, x)
    for k, d in enumerate(visited):
        state, Phi = flow_jacobian(problem, state, durations[d], rtol=rtol, domain=d)
        last = k == len(visited) - 1
        J = saltation(problem, x_minus if last else state, d, None if last else visited[k + 1]) @ Phi @ J
    return J
