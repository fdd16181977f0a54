"""The ground kernel's type: ``ground(T, k, foot_x, foot_y, x) -> (H_k(x), its inclination)``
(``kernels.GROUND_KERNELS``). A module of its own, so that what only hands the ground on (the
``System`` record, and so every integrator) does not depend on the terrain's code: an edit of
``kernels.py`` recompiles what calls the ground, not the integrators."""

from numba import types

GROUND_SIGNATURE = types.UniTuple(types.float64, 2)(types.float64[::1], types.int64, types.float64, types.float64,
                                                    types.float64)
GROUND = types.FunctionType(GROUND_SIGNATURE)
