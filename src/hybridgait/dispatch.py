"""Functions generic over the named-tuple class of their first argument, resolved when numba
compiles a caller: the compiled code calls the implementation directly (no pointer, inlined
where LLVM sees fit), and a caller is compiled and cached once per argument type. For
example::

    @generic
    def rhs(system, t, y, dydt):
        "y' = f(t, y)"

    @implements(rhs, Swing)
    def swing_rhs(system, t, y, dydt):
        ...

Implementations take the generic function's parameter names. Without the JIT
(``NUMBA_DISABLE_JIT=1``) a call looks the implementation up in a table, so the same source
runs as plain Python. ``implements`` returns the implementation compiled on its own, for calls
from Python.
"""

import functools
import inspect
import warnings

from numba import njit, types
from numba.core.errors import NumbaIRAssumptionWarning
from numba.extending import overload

_TABLE = {}


def generic(stub):
    """A function dispatched on the class of its first argument."""
    name = stub.__name__

    @functools.wraps(stub)
    def dispatch(first, *args):
        try:
            fn = _TABLE[(name, type(first))]
        except KeyError:
            raise TypeError(f"{type(first).__name__} does not implement {name!r}") from None
        return fn(first, *args)

    dispatch.parameters = list(inspect.signature(stub).parameters)
    return dispatch


def implements(function, cls, allocates=False, inline="never"):
    """Register the decorated function as ``function`` for a first argument of named-tuple class
    ``cls``. Unless ``allocates``, it is compiled without numba's reference-counting runtime,
    which makes passing arrays and tuples of arrays free (it may then not allocate).
    ``inline="always"`` inlines it into its callers at numba's level (no call, no copy of a
    large argument tuple; more code to compile)."""
    names = function.parameters

    def register(fn):
        if inline == "always":
            # numba's IR inliner warns ("variable ... is not in scope", an internal pedantic check
            # it asks to report) when an inlined function's variables live in a caller's loop;
            # the code is right. Silenced for this function's variables only.
            warnings.filterwarnings("ignore", message=rf"variable '{fn.__name__}_v\d+", category=NumbaIRAssumptionWarning)
        if list(inspect.signature(fn).parameters) != names:
            raise TypeError(f"{fn.__name__} must take the parameters of {function.__name__}: {', '.join(names)}")
        _TABLE[(function.__name__, cls)] = fn
        source = (f"def typing({', '.join(names)}):\n"
                  f"    if isinstance({names[0]}, types.BaseNamedTuple) and {names[0]}.instance_class is cls:\n"
                  f"        return fn\n")
        namespace = {"types": types, "cls": cls, "fn": fn}
        exec(source, namespace)
        overload(function, jit_options={} if allocates else {"_nrt": False}, inline=inline)(namespace["typing"])
        return njit(cache=True, **({} if allocates else {"_nrt": False}))(fn)

    return register
