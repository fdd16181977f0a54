"""The compiled kernels' own Python source, run on symbols: one model, two uses.

``traced(kernel, sin, cos)`` is the Python function of a numba kernel (``py_func``) whose calls
to other kernels are traced in turn, whose layouts' accessors are NumPy's slices
(``Layout.python``) and whose ``sin`` and ``cos`` (``math``'s, as the kernels import them) are
the given ones. Handed arrays of symbols (``dtype=object``: CasADi's ``SX``, sympy's
expressions) for the state and the model's float rows for the constants, a kernel that writes
into arrays it is given (``kernels.*_into``) writes the expressions of what it computes: the
collocation's dynamics (``design.collocation``) are the simulator's arithmetic, not a copy.

What traces: straight-line arithmetic, loops over sizes read from the rows, and calls to other
kernels of that kind. What does not: a branch on a state's value (pivoting in ``lu_factor``, a
``max``): such a kernel raises the symbol type's own error, and its callers solve by other means.
"""

import types

from numba.core.dispatcher import Dispatcher

from .layout import Layout


def traced(kernel, sin, cos):
    """``kernel``'s Python function with ``sin``, ``cos`` for ``math``'s (see the module)."""
    return _traced(kernel, sin, cos, {})


def _traced(kernel, sin, cos, memo):
    if id(kernel) in memo:
        return memo[id(kernel)]
    f = kernel.py_func
    names = dict(f.__globals__)
    names.update(sin=sin, cos=cos)
    for name in f.__code__.co_names:
        value = names.get(name)
        if isinstance(value, Layout):
            names[name] = value.python
        elif isinstance(value, Dispatcher):
            names[name] = _traced(value, sin, cos, memo)
    memo[id(kernel)] = out = types.FunctionType(f.__code__, names, f.__name__, f.__defaults__, f.__closure__)
    return out
