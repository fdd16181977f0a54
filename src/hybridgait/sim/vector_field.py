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
from numba import njit, types

from ..control.law import LAW
from ..control.outputs import outputs_views
from ..model.kernels import robot_views
from .integrator import rhs
from .options import LIMITS
from .swing import guard_views, new_swing
from .walk import compiled_entry

_i, _f, _v, _m = types.int64, types.float64, types.float64[::1], types.float64[:, ::1]
limits_views = LIMITS.views
JACOBIAN_STEP = 1e-3


@njit(cache=True)
def _swing(law, plant, nominal, outputs, params, guard, limits, work_size, nx):
    P = robot_views(plant)
    return new_swing(P, robot_views(nominal), outputs_views(outputs), guard_views(guard), limits_views(limits), law,
                     params, work_size, nx - 2 * P.n, 0.0, 0.0, 1)


@njit(cache=True)
def _field_body(law, plant, nominal, outputs, params, guard, limits, work_size, X):
    S = _swing(law, plant, nominal, outputs, params, guard, limits, work_size, X.shape[1])
    F, U = np.empty_like(X), np.empty((X.shape[0], S.P.m))
    for k in range(X.shape[0]):
        rhs(S, 0.0, X[k], F[k])
        U[k] = S.u
    return F, U


def _field_entry(law, plant, nominal, outputs, params, guard, limits, work_size, X):
    return _field_body(law, plant, nominal, outputs, params, guard, limits, work_size, X)


@njit(cache=True)
def _jacobian_body(law, plant, nominal, outputs, params, guard, limits, work_size, x, h):
    nx = x.size
    S = _swing(law, plant, nominal, outputs, params, guard, limits, work_size, nx)
    f, J, y, g = np.empty(nx), np.empty((nx, nx)), x.copy(), np.empty(nx)
    weights = (-1.0, 9.0, -45.0, 45.0, -9.0, 1.0)
    offsets = (-3.0, -2.0, -1.0, 1.0, 2.0, 3.0)
    for j in range(nx):
        hj = h * (1.0 + abs(x[j]))
        for i in range(nx):
            J[i, j] = 0.0
        for w, o in zip(weights, offsets):
            y[j] = x[j] + o * hj
            rhs(S, 0.0, y, g)
            for i in range(nx):
                J[i, j] += w * g[i]
        y[j] = x[j]
        for i in range(nx):
            J[i, j] /= 60.0 * hj
    rhs(S, 0.0, x, f)
    return f, J


def _jacobian_entry(law, plant, nominal, outputs, params, guard, limits, work_size, x, h):
    return _jacobian_body(law, plant, nominal, outputs, params, guard, limits, work_size, x, h)


FIELD_SIGNATURE = types.Tuple((_m, _m))(LAW, _v, _v, _v, _v, _v, _v, _i, _m)
JACOBIAN_SIGNATURE = types.Tuple((_v, _m))(LAW, _v, _v, _v, _v, _v, _v, _i, _v, _f)


def _rows(problem):
    c = problem.controller
    return (type(c).law, *problem.rows[:6], c.work_size)


def _states(problem, X):
    X = np.ascontiguousarray(np.atleast_2d(X), dtype=float)
    nx = 2 * problem.n + problem.n_states
    if X.shape[1] != nx:
        raise ValueError(f"states of {X.shape[1]} entries; the walker's have {nx}")
    return X


def vector_field(problem, X):
    """``(F, U)``: ``f(x)`` and the torques at each row ``x = (q, q', z)`` of ``X``."""
    return compiled_entry(_field_entry, FIELD_SIGNATURE)(*_rows(problem), _states(problem, X))


def vector_field_jacobian(problem, x, h=JACOBIAN_STEP):
    """``(f(x), Df(x))`` at one state ``x`` (see the module notes)."""
    x = _states(problem, x)[0]
    return compiled_entry(_jacobian_entry, JACOBIAN_SIGNATURE)(*_rows(problem), x, float(h))
