"""The return map of a walker on its switching surface (the Poincare map of the gait).

Section: the pre-impact states on ``S = {q1 = q1_ref}``, including the controller's internal
(integral) states ``z``. Coordinates on it drop ``q1``::

    x = (q2, ..., qn, dq1, ..., dqn, z)          (2n - 1 + n_z numbers)

``P(x)`` applies the impact (and ``controller.states_after_impact``) to the pre-impact state
``x``, integrates one swing phase to the next crossing of ``S`` and returns that pre-impact
state in the same coordinates; ``step_time(x)`` is the duration of that swing. Its fixed
points are period-one gaits; the eigenvalues of ``DP`` there are the orbit's Floquet
multipliers. A swing that does not end in an impact (the walker falls, the impact is
invalid, ...) raises ``MapFailure`` naming the simulator's outcome.
"""

import dataclasses

import numpy as np

from .fixed_point import MapFailure


def default_walker():
    """The compiled walk (``sim.walk_compiled``); pass ``walker=sim.walk`` for the plain one."""
    from ..sim import walk_compiled

    return walk_compiled


TIGHT = dict(rtol=1e-11, atol=1e-12, event_tol=1e-13)


class ReturnMap:
    """``P`` on the switching surface of ``setup`` (a ``scenarios.Setup``).

    ``tight=True`` re-integrates at ``rtol = 1e-11`` (what finite-difference Jacobians need).
    """

    def __init__(self, setup, walker=None, tight=True):
        self.plant, self.controller = setup.plant, setup.controller
        self.switch_angle = setup.switch_angle
        self.options = dataclasses.replace(setup.options, sample_dt=None, **(TIGHT if tight else {}))
        self.walker = walker or default_walker()
        self.n = self.plant.n
        self.n_z = self.controller.n_states
        self.dim = 2 * self.n - 1 + self.n_z
        self.evaluations = 0
        self._cache = {}

    # -- coordinates ---------------------------------------------------------------------
    def to_section(self, q, dq, z=()):
        return np.concatenate((np.asarray(q, float)[1:], np.asarray(dq, float), np.asarray(z, float)))

    def from_section(self, x):
        x = np.asarray(x, float)
        n = self.n
        q = np.concatenate(([self.switch_angle], x[: n - 1]))
        return q, x[n - 1: 2 * n - 1], x[2 * n - 1:]

    # -- the map -------------------------------------------------------------------------
    def step(self, x):
        """The ``StepRecord`` of the swing that starts by impacting ``x``."""
        key = np.asarray(x, float).tobytes()
        if key in self._cache:
            return self._cache[key]
        q, dq, z = self.from_section(x)
        result = self.walker(self.plant, self.controller, self.switch_angle, q, dq, 1, phase="pre-impact",
                             z0=z if self.n_z else None, options=self.options)
        self.evaluations += 1
        if not result.walked or not result.steps:
            raise MapFailure(f"the step from this state ended with outcome {result.outcome!r}")
        self._cache = {key: result.steps[0]}  # one-entry cache: P(x) then step_time(x)
        return result.steps[0]

    def __call__(self, x):
        s = self.step(x)
        return self.to_section(s.pre_q, s.pre_dq, s.pre_z)

    def step_time(self, x):
        return self.step(x).step_time
