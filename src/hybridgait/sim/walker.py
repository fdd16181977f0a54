"""A walker as the compiled walk takes it (``problem.WalkProblem.walker``): its swing phase as a
system with its hooks, the integration method and its row, the controller's ``after_impact``,
the step's impact kernel and its contraction ball's row. Apart from ``problem`` so that the walk's
compiled code depends on these types alone, not on every integration method a problem can choose
(``_cache``: an edit of a module recompiles the modules that import it)."""

from collections import namedtuple

from numba import types

from ..control.law import AFTER_IMPACT
from .impacts import IMPACT_KERNEL
from .system import HOOKS, INTEGRATE, SYSTEM

Walker = namedtuple("Walker", "system hooks integrate method after_impact impact ball")
_v = types.float64[::1]
WALKER = types.NamedTuple((SYSTEM, HOOKS, INTEGRATE, _v, AFTER_IMPACT, IMPACT_KERNEL, _v), Walker)
