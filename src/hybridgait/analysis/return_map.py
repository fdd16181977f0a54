"""The return map of a walker on its step's guard (the Poincare map of the gait).

Coordinates: the full pre-impact state ``x = (q, dq, z)``, including the controller's
internal (integral) states ``z``. ``P(x)`` applies the impact (and the controller's
``after_impact``) to ``x``, integrates one swing phase to the next guard crossing and returns
that pre-impact state; ``step_time(x)`` is the duration of that swing. Its fixed points are
period-one gaits. ``P`` maps every state onto the switching surface ``S``, so ``DP`` has one
eigenvalue 0 beyond those of the map restricted to ``S``: the orbit's Floquet multipliers are
the eigenvalues of ``Q^T DP Q``, ``Q`` an orthonormal basis of ``S``'s tangent space
(``section_basis``). A swing that does not end in an impact (the walker falls, the impact is
invalid, ...) raises ``MapFailure`` naming the simulator's outcome. ``jacobian`` is ``DP`` from
the variational equations (``variational``), where ``P`` is smooth (``smooth_at``).
"""

import dataclasses

import numpy as np

from ..sim import walk
from . import variational
from .fixed_point import MapFailure

TIGHT = dict(rtol=1e-11, atol=1e-12, event_tol=1e-13)


class ReturnMap:
    """``P`` on the guard of ``problem`` (a ``sim.WalkProblem``).

    ``tight=True`` re-integrates at ``rtol = 1e-11`` (what finite-difference Jacobians need).
    """

    def __init__(self, problem, tight=True):
        if not problem.terrain.is_plane:
            raise ValueError(f"a return map needs ground that repeats from step to step (a plane: terrain kind "
                             f"slope), not {problem.terrain.describe()}")
        options = dataclasses.replace(problem.options, sample_dt=None, **(TIGHT if tight else {}))
        self.problem = problem.replace(options=options)
        self.n = problem.n
        self.n_z = problem.n_states
        self.dim = 2 * self.n + self.n_z
        self.evaluations = 0
        self._cache = {}

    # -- coordinates ---------------------------------------------------------------------
    def to_section(self, q, dq, z=()):
        return np.concatenate((np.asarray(q, float), np.asarray(dq, float), np.asarray(z, float)))

    def from_section(self, x):
        x = np.asarray(x, float)
        n = self.n
        return x[:n], x[n:2 * n], x[2 * n:]

    def section_basis(self, x):
        """``Q`` (dim, dim - 1): orthonormal columns spanning the tangent space of the switching
        surface at ``x`` (the guard's gradient is ``(dg/dq, 0, 0)``)."""
        normal = np.zeros(self.dim)
        normal[:self.n] = self.problem.guard.gradient(self.problem.plant, x[:self.n])
        _, _, vt = np.linalg.svd(normal.reshape(1, -1))
        return vt[1:].T

    # -- the map -------------------------------------------------------------------------
    def step(self, x):
        """The ``StepRecord`` of the swing that starts by impacting ``x``."""
        key = np.asarray(x, float).tobytes()
        if key in self._cache:
            return self._cache[key]
        q, dq, z = self.from_section(x)
        result = walk(self.problem, q, dq, 1, phase="pre-impact", z0=z if self.n_z else None)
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

    def smooth_at(self, x):
        """Whether ``P`` is smooth near ``x`` and ``jacobian`` applies: the controller's law is
        (``Controller.smooth``), no torque saturates during the step from ``x``, and every
        transition of the cycle is one the variational Jacobian runs through (phase exits and the
        impact that leaves only the new stance foot down; not double support's)."""
        limits = self.problem.limits
        saturating = limits.saturate and limits.torque_limit is not None
        supported = all(not d.holds and d.exit.guard in ("phase", "step_end") for d in self.problem.domains)
        return supported and self.problem.controller.smooth and not (
            saturating and np.max(self.step(x).peak_torque, initial=0.0) >= limits.torque_limit)

    def jacobian(self, x, rtol=variational.RTOL):
        """``DP(x)`` from the variational equations and the saltation matrix (``variational``)."""
        s = self.step(x)
        x_minus = self.to_section(s.pre_q, s.pre_dq, s.pre_z)
        return variational.return_map_jacobian(self.problem, x, s.durations, x_minus, rtol=rtol)

    def multipliers(self, x, jacobian):
        """The Floquet multipliers at a fixed point ``x`` from the full-state ``DP``."""
        Q = self.section_basis(x)
        return np.linalg.eigvals(Q.T @ jacobian @ Q)
