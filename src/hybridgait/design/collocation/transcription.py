"""One step as a nonlinear program: collocation of its domains, its impact, periodicity.

The step (the stance foot pinned, from the impact that begins it to the swing foot's next) is a
cycle of ``K`` domains (``sim.domains``), each left at a phase (``c q = exit_k``, no jump) but
the last, which the impact ends; ``K = 1`` is today's walkers' one domain. The step is cut into
segments: each domain, and the domain in which mid-step lies (the phase half way, ``c q =
(theta+ + theta-) / 2``, the zero-dynamics design's mid-step, where its clearance is asked) in
two, joined there: one domain is two halves. A segment has an equal share of the ``N``
intervals, of equal lengths; its duration is a variable (the step time is their sum). Each
interval has the points of its scheme (``schemes``: Hermite-Simpson or Radau); at every point the state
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
  Bezier degree; the phase is ``c``), each domain's own: its outputs ``y = H0 q - h_d(theta)``
  and their rates zero where it starts (after the impact, or at the previous domain's exit) and
  their second derivatives zero at its points, with ``h_d``'s control points variables
  (``control.outputs.shape_into``, traced), its curve spanning its phases: the trajectory is
  then the hybrid zero dynamics' orbit of the designed outputs, whose multiplier ``delta^2`` (``delta = sigma+ /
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

Several domains need the Radau scheme: where a domain's outputs or gains change, the vector field
jumps at its exit, and an interval's first point, where the next domain begins, is no
collocation point of Radau's (Hermite-Simpson's defects read the rate there from both sides).
A point belongs to the domain of the interval it ends (the step's first point to the first).
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ...model.kernels import impact, point_velocity
from .model import SymbolicRobot, outputs
from .schemes import HermiteSimpson, every

PHASE_RATE = 1e-3          # rad/s: the phase advancing at every point (with outputs)
MIN_SEGMENT = 0.01         # s, the least duration of each segment of the step


@dataclass(frozen=True)
class StepGuess:
    """A first guess: the segments' durations (``StepCollocation.segments``) and, at the program's
    points, the state ``x`` ``(points, 2 n)`` and the torques ``u`` ``(points, m)``; with outputs,
    each domain's control points ``alpha`` (a tuple of (p, M + 1) arrays)."""
    durations: tuple
    x: np.ndarray
    u: np.ndarray
    alpha: tuple | None = None
    phases: tuple | None = None       # (theta+, theta-) of the step; default: the phase at x's ends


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
    ``targets`` (``problem.Targets``), on ``intervals`` intervals (shared equally by the segments)
    of ``scheme`` (``schemes``), with the phase ``c``; ``outputs = (H0, degree)`` designs Bezier
    virtual constraints with the gait, each domain's. ``exits``: the phases (rad, increasing) at
    which each domain but the last ends; ``phases`` ``(theta+, theta-)``, the step's ends as the
    first guess has them, place mid-step among the domains."""

    def __init__(self, plant, targets, limits, contact, phase, intervals=40, outputs=None, max_step_time=2.0,
                 scheme=None, exits=(), phases=None):
        self.scheme = scheme or HermiteSimpson()
        self.exits = tuple(float(e) for e in exits)
        if self.exits and self.scheme.name != "radau":
            raise ValueError("a step of several domains needs the radau scheme (the vector field may jump at a "
                             f"domain's exit), not {self.scheme.name}")
        if self.exits and phases is None:
            raise ValueError("a step of several domains needs the first guess's phases at its ends")
        if any(b <= a for a, b in zip(self.exits, self.exits[1:])):
            raise ValueError(f"the domains' exit phases must increase, got {list(self.exits)}")
        middle = 0.0 if not self.exits else 0.5 * (phases[0] + phases[1])
        split = sum(e < middle for e in self.exits)          # the domain mid-step lies in
        #: each segment's domain, and each junction between segments: "mid" or the exit of domain k
        self.segments, self.junctions = [], []
        for k in range(len(self.exits) + 1):
            for part in range(2 if k == split else 1):
                if self.segments:
                    self.junctions.append("mid" if part else k - 1)
                self.segments.append(k)
        self.per = max(1, round(intervals / len(self.segments)))
        if not self.exits and (intervals < 2 or intervals % 2):
            raise ValueError(f"the intervals must be an even number >= 2, got {intervals}")
        self.plant, self.targets, self.limits, self.contact = plant, targets, limits, contact
        self.c, self.N, self.outputs = np.asarray(phase, float), self.per * len(self.segments), outputs
        self.max_step_time = max_step_time
        self.model = SymbolicRobot(plant)
        self.n, self.m = plant.n, plant.m
        self.weight = plant.total_mass * plant.g
        self._point_functions()

    @property
    def domains(self):
        return len(self.exits) + 1

    @property
    def points(self):
        return self.scheme.d * self.N + 1

    @property
    def boundaries(self):
        """The points where the segments meet, with the step's first and last."""
        return [s * self.per * self.scheme.d for s in range(len(self.segments))] + [self.points - 1]

    @property
    def domain_starts(self):
        """The point where each domain starts: the step's first, then each exit's."""
        cut = self.boundaries
        return [0] + [cut[1 + j] for j, k in enumerate(self.junctions) if k != "mid"]

    def domain_points(self, k):
        """The points of domain ``k``: those its intervals end (its collocation points), and the
        step's first for the first."""
        d = self.scheme.d
        owned = [r for r in range(1, self.points) if self.segments[((r - 1) // d) // self.per] == k]
        return ([0] if k == 0 else []) + owned

    def junction_phases(self, theta_plus, theta_minus):
        """The phase at each junction for a step from ``theta_plus`` to ``theta_minus``."""
        return [0.5 * (theta_plus + theta_minus) if j == "mid" else self.exits[j] for j in self.junctions]

    def steady_durations(self, T, theta_plus, theta_minus):
        """The segments' durations of a step of ``T`` seconds at a steady phase rate."""
        cuts = np.array([theta_plus] + self.junction_phases(theta_plus, theta_minus) + [theta_minus])
        return tuple(T * np.diff(cuts) / (theta_minus - theta_plus))

    def times(self, durations):
        """The points' times for segments of ``durations``."""
        tau, per = self.scheme.tau[:-1], self.per
        ends = np.concatenate(([0.0], np.cumsum(durations)))
        starts = np.concatenate([ends[s] + np.arange(per) * durations[s] / per for s in range(len(durations))])
        lengths = np.repeat(np.asarray(durations, float) / per, per)
        return np.append((starts[:, None] + lengths[:, None] * tau[None, :]).ravel(), ends[-1])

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
            self._outputs = ca.Function("outputs", [q, dq, ddq, params], list(y))
            #: the angular momentum about the stance foot, ``sigma = 1^T M(q) q'`` (``analysis.hzd``)
            self._momentum = ca.Function("momentum", [q, dq], [ca.DM.ones(1, n) @ M @ dq])

    # -- the program -----------------------------------------------------------------------------
    def build(self, guess):
        """The ``Program`` from ``guess`` (a ``StepGuess``)."""
        n, m, N, P, t, L, C = self.n, self.m, self.N, self.points, self.targets, self.limits, self.contact
        opti = ca.Opti()
        per, S = self.per, len(self.segments)
        h = opti.variable(1, N)                 # the intervals' lengths: per segment, equal
        T = [per * h[s * per] for s in range(S - 1)] + [per * h[-1]]       # the segments' durations
        X, A = opti.variable(2 * n, P), opti.variable(n, P)
        U = opti.variable(m, P) if m else ca.MX(0, P)
        E, F = opti.variable(n + 2), opti.variable(2)
        Q, DQ = X[:n, :], X[n:, :]
        groups = []

        def add(name, value, equality=False):
            groups.append(Group(name, value, equality))
            opti.subject_to(value == 0 if equality else value >= 0)

        add("dynamics", self._dynamics(Q, DQ, U, A) / self.weight, True)
        add("equal intervals in each " + ("half" if S == 2 and not self.exits else "segment"),
            ca.vertcat(*[ca.vec(h[s * per + 1:(s + 1) * per] - h[s * per:(s + 1) * per - 1]) for s in range(S)]),
            True)
        add(f"collocation defects ({self.scheme.name})",
            self.scheme.defects(X, ca.vertcat(DQ, A), ca.repmat(h, 2 * n, 1)), True)
        theta, cut = ca.DM(self.c).T @ Q, self.boundaries
        mid = cut[1 + self.junctions.index("mid")]
        add("mid-step half way in phase", theta[mid] - (theta[0] + theta[-1]) / 2, True)
        for j, k in enumerate(self.junctions):
            if k != "mid":
                add(f"domain {k + 1} ends at its exit phase", theta[cut[1 + j]] - self.exits[k], True)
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
        duration = T[0]
        for T_s in T[1:]:
            duration = duration + T_s
        if t.speed is not None:
            add("speed", step / duration - t.speed, True)
        if t.step_length is not None:
            add("step length", step - t.step_length, True)
        alpha = None
        if self.outputs is not None:
            alpha = self._add_outputs(opti, add, guess, Q, DQ, A, theta)
        for T_s in T:
            opti.subject_to(opti.bounded(MIN_SEGMENT, T_s, self.max_step_time))
        opti.subject_to(duration <= self.max_step_time)
        if m:
            sq, d, w = ca.sum1(U ** 2), self.scheme.d, self.scheme.weights      # the scheme's quadrature
            energy = ca.sum2(h * sum(float(w[r]) * every(sq, r, N, d) for r in range(d + 1) if w[r]))
            cost = energy / ca.fmax(step, 1e-6)
        else:
            cost = ca.MX(0)
        self._set_guess(opti, guess, h, X, A, U, E, F)
        return Program(opti, dict(durations=ca.vertcat(*T), X=X, A=A, U=U, E=E, F=F, alpha=alpha), groups, cost)

    def _add_outputs(self, opti, add, guess, Q, DQ, A, theta):
        """Each domain's outputs: their parameters (variables at every point, equal: a sparse
        program), zero with their rates where the domain starts, their second derivatives zero at
        its points; the phase advancing, the multiplier bounded. Returns each domain's control
        points (expressions)."""
        K, P = self.domains, self.points
        p, d1 = guess.alpha[0].shape
        size = p * d1 + 2                              # vec(alpha), theta+, theta- of one domain
        params = opti.variable(K * size, P)
        add("the outputs' parameters equal at every point", ca.vec(params[:, 1:] - params[:, :-1]), True)
        block = [slice(k * size, (k + 1) * size) for k in range(K)]
        starts = [theta[0]] + [ca.DM(e) for e in self.exits]
        ends = [ca.DM(e) for e in self.exits] + [theta[-1]]
        add("the outputs' phases at the step's ends" if K == 1 else "the outputs' phases at their domains' ends",
            ca.vertcat(*[params[k * size + size - 2:(k + 1) * size, 0] - ca.vertcat(starts[k], ends[k])
                         for k in range(K)]), True)
        begins = self.domain_starts
        for k in range(K):
            points = self.domain_points(k)
            outputs = self._outputs.map(len(points)) if K > 1 else self._outputs.map(P)
            if K == 1:
                y, dy, ddy = outputs(Q, DQ, A, params)
            else:
                y, dy, ddy = outputs(Q[:, points], DQ[:, points], A[:, points], params[block[k], points])
            if k == 0:
                add("outputs zero after the impact", y[:, 0], True)
                add("outputs' rates zero after the impact", dy[:, 0], True)
            else:
                b = begins[k]
                y0, dy0, _ = self._outputs(Q[:, b], DQ[:, b], A[:, b], params[block[k], b])
                add(f"domain {k + 1}'s outputs zero where it starts", y0, True)
                add(f"domain {k + 1}'s outputs' rates zero where it starts", dy0, True)
            add("outputs' second derivatives zero" + (f" in domain {k + 1}" if K > 1 else ""), ca.vec(ddy), True)
        add("the phase advances", (ca.DM(self.c).T @ DQ).T - PHASE_RATE)
        delta = self._momentum(Q[:, 0], DQ[:, 0]) / self._momentum(Q[:, -1], DQ[:, -1])
        add("hybrid zero dynamics' multiplier <= max_multiplier", self.targets.max_multiplier - delta ** 2)
        th = guess.x[[0, -1], :self.n] @ self.c if guess.phases is None else np.asarray(guess.phases, float)
        spans = list(zip([th[0]] + list(self.exits), list(self.exits) + [th[1]]))
        initial = np.concatenate([np.append(np.ravel(a, order="F"), span) for a, span in zip(guess.alpha, spans)])
        opti.set_initial(params, np.repeat(initial[:, None], P, axis=1))
        return [ca.reshape(params[k * size:(k + 1) * size - 2, 0], p, d1) for k in range(K)]

    def _set_guess(self, opti, guess, h, X, A, U, E, F):
        n, m, P = self.n, self.m, self.points
        x, u = np.asarray(guess.x, float), np.asarray(guess.u, float).reshape(P, m)
        if x.shape != (P, 2 * n):
            raise ValueError(f"the guess has {x.shape[0]} points of {x.shape[1]} states, not {P} of {2 * n}")
        opti.set_initial(h, np.repeat(np.asarray(guess.durations, float) / self.per, self.per)[None, :])
        opti.set_initial(X, x.T)
        opti.set_initial(A, np.array([self.plant.acceleration(xi[:n], xi[n:], ui) for xi, ui in zip(x, u)]).T)
        if m:
            opti.set_initial(U, u.T)
        q, dq = x[-1, :n], x[-1, n:]
        _, dq_plus, impulse, old_stance = impact(self.plant.row, q, dq)
        rates = np.linalg.solve(self.plant.relabel, dq_plus)           # before the relabelling
        opti.set_initial(F, impulse)
        opti.set_initial(E, np.concatenate((rates, old_stance + point_velocity(self.plant.hip, q, rates))))
