"""What a controller is to the simulator: a law on the outputs, compiled once, plugged in.

Every controller of hybridgait acts through feedback regularization (``regularization``): it
chooses a desired output acceleration ``v = y''_des`` (and, if it has internal states ``z``,
their rate), and the walk inverts the nominal model to get the torques. A controller module
therefore provides two compiled functions with the signatures below, and a ``Controller``
subclass that checks its parameters and packs them into one float row:

* ``law(params, q, dq, s, c, y, dy, z, v, dz, work)``: write ``v`` and ``dz`` from the row
  ``params``, the state, ``s = sin q``, ``c = cos q``, the outputs ``y``, ``y'`` and the states
  ``z`` (``work``: ``work_size`` floats of scratch; the law may not allocate);
* ``after_impact(params, z)``: update the states in place at an impact.

Both are kernels (``hybridgait.kernel``): the walk receives them as first-class function values,
so it is compiled once for every controller, and a controller written outside the package (a
test file, a user's module, with ``@kernel(LAW_SIGNATURE)`` or ``@njit(LAW_SIGNATURE)``) runs on
the compiled walk without recompiling it. A new controller is therefore one module and one line
in the registry (``control.CONTROLLERS``).

Each controller declares its parameters once, in ``PARAMETERS``: ``name: Parameter(default,
rule)``; the scenario schema, the constructor's checks and the defaults all come from there.
"""

from dataclasses import dataclass

import numpy as np
from numba import types

from ..kernel import as_kernel, kernel

_a = types.float64[::1]
LAW_SIGNATURE = types.void(_a, _a, _a, _a, _a, _a, _a, _a, _a, _a, _a)
AFTER_IMPACT_SIGNATURE = types.void(_a, _a)
LAW = types.FunctionType(LAW_SIGNATURE)
AFTER_IMPACT = types.FunctionType(AFTER_IMPACT_SIGNATURE)

RULES = ("number", "positive", "non_negative", "open_unit_interval")


@dataclass(frozen=True)
class Parameter:
    """A controller parameter: its default and its rule (one of ``RULES``, or a tuple of choices)."""

    default: object
    rule: object = "number"
    doc: str = ""

    def check(self, name, value):
        """``value`` if it obeys the rule, else ``ValueError`` naming ``name``."""
        if isinstance(self.rule, tuple):
            if value not in self.rule:
                raise ValueError(f"{name} must be one of {', '.join(self.rule)}; got {value!r}")
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) or not np.isfinite(value):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
        value = float(value)
        if self.rule == "positive" and not value > 0:
            raise ValueError(f"{name} must be positive, got {value:g}")
        if self.rule == "non_negative" and value < 0:
            raise ValueError(f"{name} must not be negative, got {value:g}")
        if self.rule == "open_unit_interval" and not 0 < value < 1:
            raise ValueError(f"{name} must lie in (0, 1), got {value:g}")
        return value


@kernel(AFTER_IMPACT_SIGNATURE, description="the states kept at impacts")
def keep_states(params, z):
    """``after_impact`` of a controller whose states carry over the impact (or that has none)."""


#: how much faster than the output dynamics' other poles its fastest must be to count as fast
FAST_GAP = 10.0


def fast_output_modes(p, coefficients):
    """``p`` (one an output) where the output dynamics ``y^(k) + c_1 y^(k-1) + ... = 0`` (each output
    alike, ``coefficients = (1, c_1, ...)``) have one real pole at least ``FAST_GAP`` times faster than
    the others; else 0."""
    poles = np.roots(coefficients)
    order = np.argsort(-np.abs(poles))
    fastest, rest = poles[order[0]], np.abs(poles[order[1:]])
    fast = abs(fastest.imag) == 0.0 and fastest.real < 0 and np.all(abs(fastest) >= FAST_GAP * rest)
    return p if fast else 0


class Controller:
    """A law on the outputs ``outputs`` of the controller's own model ``nominal``.

    ``nominal`` is the robot (parameters and slope) the controller assumes, never the plant.
    Subclasses set ``kind``, ``PARAMETERS``, ``law`` and, if needed, ``after_impact``, and
    implement ``pack`` (the float row the law reads) and ``n_states``.
    """

    kind = ""
    PARAMETERS = {}
    law = None
    after_impact = keep_states
    #: whether the law is continuously differentiable in the state: then the return map's
    #: Jacobian comes from the variational equations (``analysis.variational``)
    smooth = True

    def __init__(self, nominal, outputs, **params):
        unknown = sorted(set(params) - set(self.PARAMETERS))
        if unknown:
            raise ValueError(f"{self.kind or type(self).__name__} has no parameter {unknown[0]!r}; "
                             f"its parameters: {', '.join(self.PARAMETERS) or 'none'}")
        self.nominal, self.outputs = nominal, outputs
        for name, spec in self.PARAMETERS.items():
            setattr(self, name, spec.check(name, params.get(name, spec.default)))
        if outputs.p != nominal.m:
            raise ValueError(f"{outputs.p} outputs for {nominal.m} inputs: feedback regularization needs as "
                             "many outputs as actuated joints")
        self.params = np.ascontiguousarray(self.pack(), dtype=float)

    n_states = 0

    @property
    def fast_modes(self):
        """How many fast modes its closed loop has: one an output where the output dynamics are
        linear on the nominal model with one real pole at least ``FAST_GAP`` times faster than
        their others (``fast_output_modes``); 0 for any other law. The exponential integrator
        (``sim.exponential``) integrates them exactly."""
        return 0

    @property
    def work_size(self):
        return 1

    def pack(self):
        return np.zeros(1)

    def initial_states(self):
        return np.zeros(self.n_states)

    @classmethod
    def kernels(cls):
        """``(law, after_impact)`` as kernels (a user's ``@njit(LAW_SIGNATURE)`` law wrapped)."""
        return as_kernel(cls.law, LAW_SIGNATURE), as_kernel(cls.after_impact, AFTER_IMPACT_SIGNATURE)

    def with_gains(self, **changes):
        """This controller with some of its parameters changed (a domain's gain schedule)."""
        return type(self)(self.nominal, self.outputs, **{**{k: getattr(self, k) for k in self.PARAMETERS}, **changes})

    def states_after_impact(self, z):
        z = np.array(z, dtype=float)
        self.kernels()[1](self.params, z)
        return z

    def desired_acceleration(self, q, dq, z=None):
        """``(v, dz)`` of the law at a state (the compiled law, called from Python)."""
        q, dq = np.ascontiguousarray(q, float), np.ascontiguousarray(dq, float)
        z = self.initial_states() if z is None else np.ascontiguousarray(z, float)
        y, dy, _, _ = self.outputs.evaluate(q, dq)
        v, dz = np.empty(self.outputs.p), np.empty(self.n_states)
        self.kernels()[0](self.params, q, dq, np.sin(q), np.cos(q), y, dy, z, v, dz, np.empty(self.work_size))
        return v, dz
