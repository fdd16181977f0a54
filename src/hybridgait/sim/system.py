"""What the integrators integrate: a system, its hooks, and an integration method, as types.

A *system* is one record type for every system, so that each integration method is compiled
once for all of them (``System``):

* ``data``: its constant rows (a walker's: ``swing.PROBLEM``);
* ``work``: its floating-point scratch, statistics and samples;
* ``ints``: its integer scratch and counters;
* ``law``: a function value it calls (a walker's controller law, ``control.law.LAW_SIGNATURE``;
  a system with none passes any law);
* ``ground``: the terrain's kernel (``terrain.kernels.GROUND_KERNELS``: that of its kind), likewise.

Its *hooks* are kernels (``hybridgait.kernel``) passed beside it (``Hooks``):

* ``rhs(system, t, y, dydt)``: write ``y' = f(t, y)``;
* ``guard(system, rhs, k, t, y)``: the value of guard ``k``; an event fires where it crosses
  zero in its direction (``directions[k]``: +1 upward, -1 downward, 0 off: never evaluated);
* ``on_step(system, rhs, t, h, coef, t_end, y_end)``: a step accepted from ``t`` (size ``h``)
  that ends at ``t_end`` (earlier where an event cut it) in ``y_end``; ``coef`` is its dense
  output, ``y(t + theta h) = sum_d coef[d] theta^d``;
* ``start(system, rhs, t, y)``: a phase starts at ``(t, y)`` (the caller of the integrator calls
  it: a walk, before each swing phase).

``guard``, ``on_step`` and ``start`` receive ``rhs`` to evaluate the right-hand side where they
need it (a torque or a contact force at a state the integrator did not evaluate). An
*integration method* is a kernel of ``INTEGRATE_SIGNATURE`` with its own constants in a row
(``runge_kutta``: a tableau; ``bdf``).
"""

from collections import namedtuple

import numpy as np
from numba import typeof, types
from numba.extending import typeof_impl

from ..control.law import LAW
from ..terrain.signature import GROUND

System = namedtuple("System", "data work ints law ground")
Hooks = namedtuple("Hooks", "rhs guard on_step start")

_f, _i, _v, _m, _iv = types.float64, types.int64, types.float64[::1], types.float64[:, ::1], types.int64[::1]
SYSTEM = types.NamedTuple((_v, _v, _iv, LAW, GROUND), System)
RHS_SIGNATURE = types.void(SYSTEM, _f, _v, _v)
RHS = types.FunctionType(RHS_SIGNATURE)
GUARD_SIGNATURE = _f(SYSTEM, RHS, _i, _f, _v)
ON_STEP_SIGNATURE = types.void(SYSTEM, RHS, _f, _f, _m, _f, _v)
START_SIGNATURE = types.void(SYSTEM, RHS, _f, _v)
HOOKS = types.NamedTuple((RHS, types.FunctionType(GUARD_SIGNATURE), types.FunctionType(ON_STEP_SIGNATURE),
                          types.FunctionType(START_SIGNATURE)), Hooks)


@typeof_impl.register(System)
def _typeof_system(value, context):
    """``SYSTEM``, checked by its arrays' flags: numba's own typeof of a tuple takes each field's
    type through Python (about 0.5 ms a call of a kernel from Python, measured), the same type every time."""
    data, work, ints, law, ground = value
    for a, dtype in ((data, np.float64), (work, np.float64), (ints, np.int64)):
        if not (isinstance(a, np.ndarray) and a.dtype == dtype and a.ndim == 1 and a.flags.c_contiguous):
            raise TypeError(f"a System's arrays are 1-D C-contiguous {np.dtype(np.float64)} "
                            f"(ints: int64) arrays, got {getattr(a, 'dtype', type(a).__name__)}")
    if typeof(law) != LAW:
        raise TypeError(f"a System's law is a kernel of LAW_SIGNATURE, got {law!r}")
    if typeof(ground) != GROUND:
        raise TypeError(f"a System's ground is a kernel of GROUND_SIGNATURE, got {ground!r}")
    return SYSTEM


#: ``integrate(method, system, hooks, directions, y0, t0, t_max, settings, y_end) -> (status, t_end)``
INTEGRATE_SIGNATURE = types.Tuple((_i, _f))(_v, SYSTEM, HOOKS, _v, _v, _f, _f, _v, _v)
INTEGRATE = types.FunctionType(INTEGRATE_SIGNATURE)
