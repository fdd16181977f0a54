"""One step as a nonlinear program: collocation of the swing, its impact, periodicity.

The step (one domain: the stance foot pinned, from the impact that begins it to the swing foot's
next) is two halves of ``N / 2`` intervals each, of durations ``T_1`` and ``T_2`` (variables;
the step time is ``T = T_1 + T_2``), joined where the phase is half way (``c q = (theta+ +
theta-) / 2``): the zero-dynamics design's mid-step, where its clearance is asked. Each interval
has the points of its scheme (``schemes``: Hermite-Simpson or Radau); at every point the state
``x = (q, q')``, the accelerations ``q''`` and the torques ``u`` are variables, and the program
asks:

* the dynamics at every point, implicitly: ``M(q) q'' = G - C q' + B u`` (``model``: the
  simulator's kernels traced);
* the scheme's defects on every interval (``f = (q', q'')``);
* the guard at the step's end (the swing foot on the surface at least ``min_step`` ahead), the
  impact there as its linear system (``model.SymbolicRobot.impact``, with the impulse and the
  extended rates as variables) and periodicity: the first point is the relabelled post-impact
  state of the last;
* the physical constraints of the zero-dynamics design (``problem.GaitDesign``), the same named
  groups: a positive normal impulse inside the friction cone, the old stance foot lifting off,
  the stance force inside the cone at every point, torque and joint-rate limits, the swing
  foot's clearance, the target speed or step length;
* with virtual constraints (``outputs``: the rows ``H0`` of the actuated coordinates and a
  Bezier degree; the phase is ``c``), the outputs ``y = H0 q - h_d(theta)`` and their rates zero
  after the impact and their second derivatives zero at every point, with ``h_d``'s control
  points variables (``control.outputs.shape_into``, traced): the trajectory is then the hybrid
  zero dynamics' orbit of the designed outputs, whose multiplier ``delta^2`` (``delta = sigma+ /
  sigma-``, the angular momenta about the stance foot at the step's ends) is kept below
  ``max_multiplier``. A position constraint ``y = 0`` at every point
  instead would be an index-three condition, which collocation meets with oscillating torques
  (measured: IPOPT did not find a feasible point in 300 iterations from the zero-dynamics
  optimum); FROST imposes its outputs at the acceleration level too.

Parameters every point needs (the outputs' control points and end phases, the intervals'
lengths) are variables at every point (interval), held equal by constraints between neighbours,
as FROST does: the program stays sparse, and CasADi builds its Hessian in a second where one
shared copy took it 8 s (RABBIT, 160 intervals). The cost is ``"torque"``, ``int |u|^2 dt`` per
metre walked, by the scheme's quadrature (the cost of transport is the zero-dynamics design's
only: ``design``); a walker without actuators has none (the program finds a passive gait).
IPOPT solves it with CasADi's exact first and second derivatives.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ...model.kernels import impact, point_velocity
from .model import SymbolicRobot, outputs
from .schemes import HermiteSimpson, every

PHASE_RATE = 1e-3          # rad/s: the phase advancing at every point (with outputs)
MIN_HALF = 0.01            # s, the least duration of each half of the step


@dataclass(frozen=True)
class StepGuess:
    """A first guess: the halves' durations ``T1``, ``T2`` and, at the program's points, the
    state ``x`` ``(points, 2 n)`` and the torques ``u`` ``(points, m)``; with outputs, their
    control points ``alpha`` (p, M + 1)."""
    T1: float
    T2: float
    x: np.ndarray
    u: np.ndarray
    alpha: np.ndarray | None = None
    phases: tuple | None = None       # (theta+, theta-) of the outputs; default: the phase at x's ends


@dataclass(frozen=True)
class Group:
    """A named constraint group: ``value >= 0`` (``equality``: ``value = 0``)."""
    name: str
    value: object            # a CasADi expression of the program's variables
    equality: bool


@dataclass
class Program:
    """A built program: CasADi's ``Opti``, its variables by name, its constraint groups and its
    cost (unscaled)."""
    opti: object
    variables: dict
    groups: list
    cost: object


class StepCollocation:
    """The program of one step of ``plant`` (a ``PlanarBiped``: for a design file the controller's
    model) within ``limits`` (``sim.ActuatorLimits``) and ``contact`` (``sim.Contact``), for
    ``targets`` (``problem.Targets``), on ``intervals`` intervals (even) of ``scheme``
    (``schemes``), with the phase ``c``; ``outputs = (H0, degree)`` designs Bezier virtual
    constraints with the gait."""

    def __init__(self, plant, targets, limits, contact, phase, intervals=40, outputs=None, max_step_time=2.0,
                 scheme=None):
        if intervals < 2 or intervals % 2:
            raise ValueError(f"the intervals must be an even number >= 2, got {intervals}")
        self.plant, self.targets, self.limits, self.contact = plant, targets, limits, contact
        self.c, self.N, self.outputs = np.asarray(phase, float), int(intervals), outputs
        self.max_step_time, self.scheme = max_step_time, scheme or HermiteSimpson()
        self.model = SymbolicRobot(plant)
        self.n, self.m = plant.n, plant.m
        self.weight = plant.total_mass * plant.g
        self._point_functions()

    @property
    def points(self):
        return self.scheme.d * self.N + 1

    def times(self, T1, T2):
        """The points' times for halves of durations ``T1``, ``T2``."""
        half, tau = self.N // 2, self.scheme.tau[:-1]
        starts = np.concatenate((np.arange(half) * T1 / half, T1 + np.arange(half) * T2 / half))
        lengths = np.repeat([T1 / half, T2 / half], half)
        return np.append((starts[:, None] + lengths[:, None] * tau[None, :]).ravel(), T1 + T2)

    # -- the expressions at one point, as CasADi functions mapped over the points ---------------
    def _point_functions(self):
        n, m, S, P = self.n, self.m, self.model, self.points
        q, dq, ddq, u = ca.SX.sym("q", n), ca.SX.sym("dq", n), ca.SX.sym("ddq", n), ca.SX.sym("u", m)
        M, rhs = S.manipulator(q, dq, u)
        self._dynamics = ca.Function("dynamics", [q, dq, u, ddq], [M @ ddq - rhs]).map(P)
        self.forces = ca.Function("force", [q, dq, ddq], [ca.vertcat(*S.stance_force(q, dq, ddq))]).map(P)
        self.feet = ca.Function("foot", [q], [ca.vertcat(*S.swing_foot(q))]).map(P)
        dqe, F = ca.SX.sym("dqe", n + 2), ca.SX.sym("F", 2)
        self._impact = ca.Function("impact", [q, dq, dqe, F], list(S.impact(q, dq, dqe, F)))
        if self.outputs is not None:
            H0, degree = self.outputs
            p = np.atleast_2d(H0).shape[0]
            params = ca.SX.sym("params", p * (degree + 1) + 2)        # vec(alpha), theta+, theta-
            a = ca.reshape(params[:-2], p, degree + 1)
            y = outputs(np.asarray(H0, float), self.c, a, params[-2], params[-1], q, dq, ddq)
            self._outputs = ca.Function("outputs", [q, dq, ddq, params], list(y)).map(P)
            #: the angular momentum about the stance foot, ``sigma = 1^T M(q) q'`` (``analysis.hzd``)
            self._momentum = ca.Function("momentum", [q, dq], [ca.DM.ones(1, n) @ M @ dq])

    # -- the program -----------------------------------------------------------------------------
    def build(self, guess):
        """The ``Program`` from ``guess`` (a ``StepGuess``)."""
        n, m, N, P, t, L, C = self.n, self.m, self.N, self.points, self.targets, self.limits, self.contact
        opti = ca.Opti()
        half = N // 2
        h = opti.variable(1, N)                 # the intervals' lengths: T1 / half, then T2 / half
        T1, T2 = half * h[0], half * h[-1]
        X, A = opti.variable(2 * n, P), opti.variable(n, P)
        U = opti.variable(m, P) if m else ca.MX(0, P)
        E, F = opti.variable(n + 2), opti.variable(2)
        Q, DQ = X[:n, :], X[n:, :]
        groups = []

        def add(name, value, equality=False):
            groups.append(Group(name, value, equality))
            opti.subject_to(value == 0 if equality else value >= 0)

        add("dynamics", self._dynamics(Q, DQ, U, A) / self.weight, True)
        add("equal intervals in each half", ca.vertcat(ca.vec(h[1:half] - h[:half - 1]),
                                                      ca.vec(h[half + 1:] - h[half:-1])), True)
        add(f"collocation defects ({self.scheme.name})",
            self.scheme.defects(X, ca.vertcat(DQ, A), ca.repmat(h, 2 * n, 1)), True)
        theta, mid = ca.DM(self.c).T @ Q, half * self.scheme.d
        add("mid-step half way in phase", theta[mid] - (theta[0] + theta[-1]) / 2, True)
        feet = self.feet(Q)
        step = feet[0, -1]
        add("swing foot on the floor at the impact", feet[1, -1], True)
        add("step length >= min_step", step - t.min_step)
        residual, q_plus, dq_plus, old_stance = self._impact(Q[:, -1], DQ[:, -1], E, F)
        add("the impact", residual / self.weight, True)
        add("periodicity", ca.vertcat(Q[:, 0] - q_plus, DQ[:, 0] - dq_plus), True)
        add("normal impulse at the impact", F[1] / self.weight)
        add("old stance foot lifts off", old_stance[1])
        force = self.forces(Q, DQ, A) / self.weight
        add("stance foot normal force", force[1, :].T)
        mu = C.friction
        if mu is not None and np.isfinite(mu):
            add("stance foot friction cone", ca.vertcat((mu * force[1, :] - force[0, :]).T,
                                                        (mu * force[1, :] + force[0, :]).T))
            add("impact impulse friction cone", ca.vertcat(mu * F[1] - F[0], mu * F[1] + F[0]) / self.weight)
        if m and L.torque_limit is not None:
            add("torque limit", ca.vec(1.0 - (U / L.torque_limit) ** 2))
        if m and L.speed_limit is not None:
            rates = ca.DM(self.plant.B).T @ DQ
            add("joint speed limit", ca.vec(1.0 - (rates / L.speed_limit) ** 2))
        if C.scuffing == "fail":
            add("swing foot scuffs (below -contact.clearance_m)", feet[1, 1:-1].T + C.clearance)
        if t.clearance is not None:
            add("swing foot above the floor", feet[1, 1:-1].T)
            add("swing foot clearance at mid-step", feet[1, mid] - t.clearance)
        if t.speed is not None:
            add("speed", step / (T1 + T2) - t.speed, True)
        if t.step_length is not None:
            add("step length", step - t.step_length, True)
        alpha = None
        if self.outputs is not None:       # the parameters at every point, equal: a sparse program
            p, d1 = guess.alpha.shape
            params = opti.variable(p * d1 + 2, P)
            alpha = ca.reshape(params[:-2, 0], p, d1)
            add("the outputs' parameters equal at every point", ca.vec(params[:, 1:] - params[:, :-1]), True)
            add("the outputs' phases at the step's ends", params[-2:, 0] - ca.vertcat(theta[0], theta[-1]), True)
            y, dy, ddy = self._outputs(Q, DQ, A, params)
            add("outputs zero after the impact", y[:, 0], True)
            add("outputs' rates zero after the impact", dy[:, 0], True)
            add("outputs' second derivatives zero", ca.vec(ddy), True)
            add("the phase advances", (ca.DM(self.c).T @ DQ).T - PHASE_RATE)
            delta = self._momentum(Q[:, 0], DQ[:, 0]) / self._momentum(Q[:, -1], DQ[:, -1])
            add("hybrid zero dynamics' multiplier <= max_multiplier", t.max_multiplier - delta ** 2)
            th = guess.x[[0, -1], :self.n] @ self.c if guess.phases is None else np.asarray(guess.phases, float)
            opti.set_initial(params, np.repeat(np.append(np.ravel(guess.alpha, order="F"), th)[:, None], P, axis=1))
        opti.subject_to(opti.bounded(MIN_HALF, T1, self.max_step_time))
        opti.subject_to(opti.bounded(MIN_HALF, T2, self.max_step_time))
        opti.subject_to(T1 + T2 <= self.max_step_time)
        if m:
            sq, d, w = ca.sum1(U ** 2), self.scheme.d, self.scheme.weights      # the scheme's quadrature
            energy = ca.sum2(h * sum(float(w[r]) * every(sq, r, N, d) for r in range(d + 1) if w[r]))
            cost = energy / ca.fmax(step, 1e-6)
        else:
            cost = ca.MX(0)
        self._set_guess(opti, guess, h, X, A, U, E, F)
        return Program(opti, dict(T1=T1, T2=T2, X=X, A=A, U=U, E=E, F=F, alpha=alpha), groups, cost)

    def _set_guess(self, opti, guess, h, X, A, U, E, F):
        n, m, P = self.n, self.m, self.points
        x, u = np.asarray(guess.x, float), np.asarray(guess.u, float).reshape(P, m)
        if x.shape != (P, 2 * n):
            raise ValueError(f"the guess has {x.shape[0]} points of {x.shape[1]} states, not {P} of {2 * n}")
        half = self.N // 2
        opti.set_initial(h, np.repeat([guess.T1 / half, guess.T2 / half], half)[None, :])
        opti.set_initial(X, x.T)
        opti.set_initial(A, np.array([self.plant.acceleration(xi[:n], xi[n:], ui) for xi, ui in zip(x, u)]).T)
        if m:
            opti.set_initial(U, u.T)
        q, dq = x[-1, :n], x[-1, n:]
        _, dq_plus, impulse, old_stance = impact(self.plant.row, q, dq)
        rates = np.linalg.solve(self.plant.relabel, dq_plus)           # before the relabelling
        opti.set_initial(F, impulse)
        opti.set_initial(E, np.concatenate((rates, old_stance + point_velocity(self.plant.hip, q, rates))))
