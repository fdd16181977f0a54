"""The swing phase's closed-loop vector field at given states, and its Jacobian, from Python.

``vector_field(problem, X)`` evaluates the right-hand side ``f(x)`` that a walk integrates
(``swing.swing_rhs``: the plant driven by the controller through feedback regularization,
torques saturated as the problem's limits say) at each row ``x = (q, q', z)`` of ``X``, with
the torques there. ``vector_field_jacobian(problem, x)`` adds ``Df(x)``, what the variational
equations of the return map need (``analysis.variational``).

The Jacobian is taken by sixth-order central differences of the compiled ``f``, column ``j``
with step ``h_j = h (1 + |x_j|)``, ``h = 1e-3``::

    Df e_j = (-f_-3 + 9 f_-2 - 45 f_-1 + 45 f_1 - 9 f_2 + f_3) / (60 h_j),   f_k = f(x + k h_j e_j),

off by about ``h^6 |f^(7)| / 140`` (truncation) plus ``eps |f| / h`` (rounding). Measured on the
orbits of two designed gaits (``tests/test_variational.py``), where the Floquet multiplier must
equal the hybrid zero dynamics' ``delta^2``: fourth-order differences at ``h = 1e-3`` miss it by
1.1e-7 on the three-link walker (1e-9 at ``h = 3e-4``, then rounding sets in), these by 4e-11.
The differences are of the vector field itself, with no integrator in between, which is why
they are accurate where differences of the return map (an integrator's result, off by its
tolerance) are not. Exact symbolic derivatives are not
available in general: a controller's law is any compiled function (``control.law``). Where
a torque saturates, ``f`` has a kink; the differences there are one-sided averages.
"""

import numpy as np
from numba import types

from ..kernel import kernel
from .swing import SWING
from .system import RHS, SYSTEM

_f, _v, _m = types.float64, types.float64[::1], types.float64[:, ::1]
JACOBIAN_STEP = 1e-3


@kernel(types.void(SYSTEM, RHS, _m, _m, _m), description="the vector field")
def field_kernel(system, rhs, X, F, U):
    """``F[k] = f(X[k])`` and ``U[k]`` the torques there."""
    u = SWING.u(system.work)
    for k in range(X.shape[0]):
        rhs(system, 0.0, X[k], F[k])
        for i in range(u.size):
            U[k, i] = u[i]


@kernel(types.void(SYSTEM, RHS, _v, _f, _v, _m, _v, _v), description="its Jacobian")
def jacobian_kernel(system, rhs, x, h, f, J, y, g):
    """``f = f(x)`` and ``J = Df(x)`` by sixth-order central differences (``y``, ``g`` scratch)."""
    nx = x.size
    weights = (-1.0, 9.0, -45.0, 45.0, -9.0, 1.0)
    offsets = (-3.0, -2.0, -1.0, 1.0, 2.0, 3.0)
    for j in range(nx):
        y[j] = x[j]
    for j in range(nx):
        hj = h * (1.0 + abs(x[j]))
        for i in range(nx):
            J[i, j] = 0.0
        for w, o in zip(weights, offsets):
            y[j] = x[j] + o * hj
            rhs(system, 0.0, y, g)
            for i in range(nx):
                J[i, j] += w * g[i]
        y[j] = x[j]
        for i in range(nx):
            J[i, j] /= 60.0 * hj
    rhs(system, 0.0, x, f)


KERNELS = (field_kernel, jacobian_kernel)


def _states(problem, X):
    X = np.ascontiguousarray(np.atleast_2d(X), dtype=float)
    if X.shape[1] != problem.nx:
        raise ValueError(f"states of {X.shape[1]} entries; the walker's have {problem.nx}")
    return X


def _system(problem, domain):
    """A system of ``problem`` in ``domain`` of its cycle (whose gains the law then uses)."""
    system = problem.system()
    SWING.read(system.work).tail[5] = domain
    return system


def vector_field(problem, X, domain=0):
    """``(F, U)``: ``f(x)`` and the torques at each row ``x = (q, q', z)`` of ``X`` (in
    ``domain`` of the problem's cycle)."""
    X = _states(problem, X)
    system = _system(problem, domain)
    F, U = np.empty_like(X), np.empty((X.shape[0], problem.plant.m))
    field_kernel(system, problem.hooks.rhs, X, F, U)
    return F, U


def vector_field_jacobian(problem, x, h=JACOBIAN_STEP, domain=0):
    """``(f(x), Df(x))`` at one state ``x`` (in ``domain``; see the module notes)."""
    x = _states(problem, x)[0]
    nx = x.size
    f, J = np.empty(nx), np.empty((nx, nx))
    jacobian_kernel(_system(problem, domain), problem.hooks.rhs, x, float(h), f, J, np.empty(nx), np.empty(nx))
    return f, J
