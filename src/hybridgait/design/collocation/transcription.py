"""One step as a nonlinear program: collocation of its domains, its impact, periodicity.

The step (the stance foot pinned, from the impact that begins it to the swing foot's next) is a
cycle of ``K`` domains (``sim.domains``), each left at a phase (``c q = exit_k``, no jump) but
the last, which the impact ends; ``K = 1`` is today's walkers' one domain. The step is cut into
segments: each domain, and the domain in which mid-step lies (the phase half way, ``c q =
(theta+ + theta-) / 2``, the zero-dynamics design's mid-step, where its clearance is asked) in
two, joined there: one domain is two halves. Where a domain ends by a contact's force, its exit's
phase is the program's own and whether mid-step comes before or after it is not known: there the
segments are the domains and the clearance is asked along the whole swing, ``4 s (1 - s)`` of it
at the step's phase ``s`` (``clearance_m`` at mid-step; measured on the seven-link walker: with
mid-step a junction after heel-off, the optimum squeezed the segment between them to its least
duration, and before it, the other way). A segment has an equal share of the ``N``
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
  foot's clearance, the target speed, step length or both; and each actuated joint inside its
  range of motion where the robot file gives one (``range_deg``);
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

A domain that holds a contact (``Hold``: a heel, one row, with the toe pinned) has the held
point's force ``lambda`` as a variable at each of its points: ``M q'' = f + B u + J^T lambda``,
``J q'' = bottom`` (the simulator's ``kernels.hold_jacobian_into``, traced), the pinned point's
force the total less the held one's, both normal parts non-negative (the centre of pressure
inside the foot), the total inside the friction cone (the whole foot's); one left by its force
(``lifts``) ends where ``lambda`` is zero, at a phase the program finds. It controls the outputs
``controlled`` names, with the least torques that zero them (``_least_norm``, as the simulator's
controller); where some of its motors follow torque curves (``torque_curves``: Bezier curves
of the domain's phase, their control points variables, ``model.torque_curve``, the simulator's
``sim.domains``), the others are the least that zero its outputs (as many as those outputs: the
torques that zero them). The step's impact into it lands the swing foot flat (``landing``: its heel on the
floor at the impact; ``_flat_landing``), the whole foot's impulse inside the cone, the toe's and
the heel's each positive. A walker with feet keeps its stance heel above the floor where no domain
holds it. The multiplier bound is that of one underactuated domain's zero dynamics, not imposed
where a domain holds a contact.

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
from .model import SymbolicRobot, outputs, torque_curve
from .schemes import HermiteSimpson, every

PHASE_RATE = 1e-3          # rad/s: the phase advancing at every point (with outputs)
MIN_SEGMENT = 0.01         # s, the least duration of each segment of the step


class DecisionOpti(ca.Opti):
    """CasADi's ``Opti`` that keeps its decision variables, in the order made (``solve`` scales
    them by the first guess)."""

    def __init__(self):
        super().__init__()
        self.decisions = []

    def variable(self, *shape):
        v = super().variable(*shape)
        self.decisions.append(v)
        return v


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
    curves: tuple | None = None       # each domain's torque curves' points (motors, points); default: the file's


@dataclass(frozen=True)
class Hold:
    """A contact a domain holds besides the pinned one: its name and rows ``a``, ``b`` on the model
    (``PlanarBiped.contact``), its constraints ``rows`` (``PlanarBiped.hold_rows``)."""
    name: str
    a: np.ndarray
    b: np.ndarray
    rows: int


@dataclass(frozen=True)
class Group:
    """A named constraint group: ``value >= 0`` (``equality``: ``value = 0``)."""
    name: str
    value: object            # a CasADi expression of the program's variables
    equality: bool


@dataclass
class Program:
    """A built program: CasADi's ``Opti``, its variables by name, its constraint groups, its
    cost (unscaled), and at the points the ground's force on the pinned point and on the held
    one (zero where none is held), ``2 x points`` each."""
    opti: object
    variables: dict
    groups: list
    cost: object
    force: object
    held_force: object


class StepCollocation:
    """The program of one step of ``plant`` (a ``PlanarBiped``: for a design file the controller's
    model) within ``limits`` (``sim.ActuatorLimits``) and ``contact`` (``sim.Contact``), for
    ``targets`` (``problem.Targets``), on ``intervals`` intervals (shared equally by the segments)
    of ``scheme`` (``schemes``), with the phase ``c``; ``outputs = (H0, degree)`` designs Bezier
    virtual constraints with the gait, each domain's. ``exits``: the phases (rad, increasing) at
    which each domain but the last ends; ``phases`` ``(theta+, theta-)``, the step's ends as the
    first guess has them, place mid-step among the domains. ``holds``: each domain's held contact
    (a ``Hold``, or None); ``lifts``: the domains that end where their held contact's normal force
    reaches zero (``exits`` has the first guess's phase there); ``controlled``: each domain's
    controlled outputs (rows of ``H0``; None: all); ``landing``: the rows ``(a, b)`` of the swing
    foot's point that lands with it (its heel: the foot lands flat, the first domain holding the
    new stance foot's); ``torque_curves``: in each domain that holds a contact and controls fewer
    outputs than it has motors, ``((motor, control points N m), ...)``, the motors that follow a
    Bezier curve of its phase (the points its first guess and its degree; with outputs only)."""

    def __init__(self, plant, targets, limits, contact, phase, intervals=40, outputs=None, max_step_time=2.0,
                 scheme=None, exits=(), phases=None, holds=None, lifts=(), controlled=None, landing=None,
                 torque_curves=None):
        self.scheme = scheme or HermiteSimpson()
        self.exits = tuple(float(e) for e in exits)
        K = len(self.exits) + 1
        self.holds = tuple(holds) if holds is not None else (None,) * K
        self.lifts, self.landing = frozenset(lifts), landing
        self.controlled = tuple(controlled) if controlled is not None else (None,) * K
        self.torque_curves = tuple(tuple(c) for c in torque_curves) if torque_curves is not None else ((),) * K
        if len(self.holds) != K or len(self.controlled) != K or len(self.torque_curves) != K:
            raise ValueError(f"{K} domains need {K} holds, controlled outputs and torque curves")
        if any(c and (h is None or outputs is None) for c, h in zip(self.torque_curves, self.holds)):
            raise ValueError("only a domain that holds a contact, with outputs, has motors on torque curves")
        if any(k >= K - 1 or self.holds[k] is None for k in self.lifts):
            raise ValueError("only a domain that holds a contact, and not the last, ends by its force")
        if any(r is not None and h is None for r, h in zip(self.controlled, self.holds)):
            raise ValueError("only a domain that holds a contact controls some of its outputs")
        if landing is not None and (self.holds[0] is None or self.holds[0].rows != 1):
            raise ValueError("a flat landing enters a first domain that holds a point of the new stance foot")
        if self.exits and self.scheme.name != "radau":
            raise ValueError("a step of several domains needs the radau scheme (the vector field may jump at a "
                             f"domain's exit), not {self.scheme.name}")
        if self.exits and phases is None:
            raise ValueError("a step of several domains needs the first guess's phases at its ends")
        if any(b <= a for a, b in zip(self.exits, self.exits[1:])):
            raise ValueError(f"the domains' exit phases must increase, got {list(self.exits)}")
        middle = 0.0 if not self.exits else 0.5 * (phases[0] + phases[1])
        #: mid-step a junction: where every exit's phase is known (else the clearance is a profile)
        self.mid_junction = not self.lifts
        split = sum(e < middle for e in self.exits) if self.mid_junction else -1    # the domain mid-step lies in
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

    def exit_phases(self, x):
        """Each exit's phase (but the last's) on the states ``x`` at the points: a phase exit's
        own, one by a force where the states reach it."""
        begins = self.domain_starts
        return [float(self.c @ x[begins[k + 1], :self.n]) if k in self.lifts else e for k, e in enumerate(self.exits)]

    def mid_point(self, q):
        """The point at mid-step on the configurations ``q`` at the points: its junction, or (past
        an exit by a force) the point whose phase is nearest half way."""
        if self.mid_junction:
            return self.boundaries[1 + self.junctions.index("mid")]
        theta = np.asarray(q, float) @ self.c
        return int(np.argmin(np.abs(theta - 0.5 * (theta[0] + theta[-1]))))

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
        self._dynamics_at = ca.Function("dynamics", [q, dq, u, ddq], [M @ ddq - rhs])
        self._dynamics = self._dynamics_at.map(P)
        #: per held domain, at a point: the dynamics with the held point's force ``lam``, ``M q'' = f
        #: + J^T lam``, and its acceleration held, ``J q'' = bottom`` (the simulator's ``hold_into``)
        self._held = {}
        for k, hold in enumerate(self.holds):
            if hold is not None:
                lam = ca.SX.sym("lam", hold.rows)
                J, bottom = S.hold(hold.a, hold.b, hold.rows, q, dq)
                self._held[k] = ca.Function("held", [q, dq, u, ddq, lam],
                                            [ca.vertcat(M @ ddq - rhs - J.T @ lam, J @ ddq - bottom)])
        if self.landing is not None:
            self._landing = self._flat_landing(M, q)
            self._landing_height = ca.Function("landing_height", [q], [S.point(*self.landing, q)[1]])
        contacts = self.plant.contacts
        #: a walker with feet: the heights of its stance and swing heels
        self._heels_at = (ca.Function("heels", [q], [ca.vertcat(S.point(*contacts["stance heel"], q)[1],
                                                                 S.point(*contacts["swing heel"], q)[1])]).map(P)
                          if "stance heel" in contacts and "swing heel" in contacts else None)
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
            self._domain_outputs = [self._outputs if rows is None else self._output_function(H0, degree, rows, q, dq, ddq)
                                    for rows in self.controlled]
            self._least_torque = {k: self._least_norm(k, M, q, dq, ddq) for k in self._held}
            self._curves = {k: self._curve_function(k, q) for k, c in enumerate(self.torque_curves) if c}

    def _output_function(self, H0, degree, rows, q, dq, ddq):
        """``(y, y', y'')`` of the outputs ``rows`` of ``H0`` from their parameters."""
        H = np.atleast_2d(np.asarray(H0, float))[list(rows)]
        params = ca.SX.sym("params", len(rows) * (degree + 1) + 2)
        a = ca.reshape(params[:-2], len(rows), degree + 1)
        return ca.Function("outputs", [q, dq, ddq, params],
                           list(outputs(H, self.c, a, params[-2], params[-1], q, dq, ddq)))

    def _least_norm(self, k, M, q, dq, ddq):
        """Domain ``k`` holds a contact: its torques are the least that zero its controlled
        outputs, as the simulator's (``control.regularization.regularize_held_into``): ``u = A_R^T
        w`` with ``A_R = J_R P B``, ``P = M^-1 - M^-1 J^T (J M^-1 J^T)^-1 J M^-1`` the hold's;
        implicitly, ``u = B^T z`` with ``M z + J^T mu = J_R^T w``, ``J z = 0``; with torque curves,
        ``u = F B^T z + (1 - F) tau``, ``F`` the free motors' diagonal and ``tau`` the curves. A
        function of the point's ``(q, q')``, the domain's output parameters, ``u``, ``(z, mu, w)``
        and ``tau``, zero there."""
        hold, function = self.holds[k], self._domain_outputs[k]
        params = ca.SX.sym("params", function.size1_in(3))
        _, dy, _ = function(q, dq, ddq, params)
        J_R = ca.jacobian(dy, dq)
        J, _ = self.model.hold(hold.a, hold.b, hold.rows, q, dq)
        u, z, mu, w, tau = (ca.SX.sym(name, size) for name, size in (("u", self.m), ("z", self.n), ("mu", hold.rows),
                                                                    ("w", dy.numel()), ("tau", self.m)))
        free = np.ones(self.m)
        free[[motor for motor, _ in self.torque_curves[k]]] = 0.0
        residual = ca.vertcat(M @ z + J.T @ mu - J_R.T @ w, J @ z,
                              u - ca.diag(ca.DM(free)) @ ca.DM(self.plant.B).T @ z - ca.DM(1.0 - free) * tau)
        return ca.Function("least_torque", [q, dq, params, u, z, mu, w, tau], [residual])

    def _curve_function(self, k, q):
        """Domain ``k``'s torque curves at a point: ``tau`` (``m``, zero for the free motors) from
        ``q``, the domain's output parameters (their last two its phases) and the curves' control
        points (by motor, in the order of ``torque_curves``)."""
        curves, function = self.torque_curves[k], self._domain_outputs[k]
        params, d1 = ca.SX.sym("params", function.size1_in(3)), len(curves[0][1])
        a = ca.SX.sym("a", len(curves) * d1)
        tau = [ca.SX(0)] * self.m
        for i, (motor, _) in enumerate(curves):
            tau[motor] = torque_curve(a[i * d1:(i + 1) * d1], params[-2], params[-1], self.c, q)
        return ca.Function("curves", [q, params, a], [ca.vertcat(*tau)])

    def _flat_landing(self, M, q):
        """The foot landing flat, its second stage (``sim.impacts._flat_strike``): after the
        toe's impact and the relabelling ``(q+, dq_toe)``, the new stance heel's in the pinned
        coordinates, ``M (dq+ - dq_toe) = J^T L``, ``J dq+ = 0``. A function of ``(q+, dq_toe,
        dq+, L)``: that residual, the walker's change of linear momentum (the two contacts'
        impulses) and the old stance foot's velocity after."""
        hold, S, n = self.holds[0], self.model, self.n
        dq_toe, dq_plus, L = ca.SX.sym("dq_toe", n), ca.SX.sym("dq_plus", n), ca.SX.sym("L", 1)
        J, _ = S.hold(hold.a, hold.b, 1, q, dq_plus)
        residual = ca.vertcat(M @ (dq_plus - dq_toe) - J.T @ L, J @ dq_plus)
        foot, _ = S.hold(self.plant.swing_foot, self.plant.swing_foot_across, 2, q, dq_plus)
        return ca.Function("landing", [q, dq_toe, dq_plus, L],
                           [residual, S.momentum(q, dq_plus - dq_toe), foot @ dq_plus])

    # -- the program -----------------------------------------------------------------------------
    def build(self, guess):
        """The ``Program`` from ``guess`` (a ``StepGuess``)."""
        n, m, N, P, t, L, C = self.n, self.m, self.N, self.points, self.targets, self.limits, self.contact
        shape = np.shape(guess.x)
        if shape != (P, 2 * n):
            raise ValueError(f"the guess has {shape[0]} points of {shape[1]} states, not {P} of {2 * n}")
        if any(h is not None and h.rows == 2 for h in self.holds):
            raise ValueError("a hold of two rows (double support: each foot's own friction cone, a relabelling "
                             "mid-step) is not collocated")
        opti = DecisionOpti()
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

        held_points = {k: self.domain_points(k) for k in self._held}
        lam = {k: opti.variable(self.holds[k].rows, len(pts)) for k, pts in held_points.items()}
        if self._held:
            free = [r for r in range(P) if not any(r in pts for pts in held_points.values())]
            add("dynamics", self._dynamics_at.map(len(free))(Q[:, free], DQ[:, free], U[:, free], A[:, free])
                / self.weight, True)
            for k, pts in held_points.items():
                add(f"dynamics holding the {self.holds[k].name}",
                    self._held[k].map(len(pts))(Q[:, pts], DQ[:, pts], U[:, pts], A[:, pts], lam[k]) / self.weight,
                    True)
        else:
            add("dynamics", self._dynamics(Q, DQ, U, A) / self.weight, True)
        add("equal intervals in each " + ("half" if S == 2 and not self.exits else "segment"),
            ca.vertcat(*[ca.vec(h[s * per + 1:(s + 1) * per] - h[s * per:(s + 1) * per - 1]) for s in range(S)]),
            True)
        add(f"collocation defects ({self.scheme.name})",
            self.scheme.defects(X, ca.vertcat(DQ, A), ca.repmat(h, 2 * n, 1)), True)
        theta, cut = ca.DM(self.c).T @ Q, self.boundaries
        mid = cut[1 + self.junctions.index("mid")] if self.mid_junction else None
        if self.mid_junction:
            add("mid-step half way in phase", theta[mid] - (theta[0] + theta[-1]) / 2, True)
        for j, k in enumerate(self.junctions):
            if k != "mid" and k in self.lifts:
                add(f"domain {k + 1} ends where the {self.holds[k].name}'s normal force is zero",
                    lam[k][-1, -1] / self.weight, True)
            elif k != "mid":
                add(f"domain {k + 1} ends at its exit phase", theta[cut[1 + j]] - self.exits[k], True)
        feet = self.feet(Q)
        step = feet[0, -1]
        add("swing foot on the floor at the impact", feet[1, -1], True)
        add("step length >= min_step", step - t.min_step)
        residual, q_plus, dq_plus, old_stance = self._impact(Q[:, -1], DQ[:, -1], E, F)
        add("the impact", residual / self.weight, True)
        landed = {}
        if self.landing is not None:
            impulse, old_stance, dq_plus, landed = self._land(opti, add, Q, q_plus, dq_plus, F)
        else:
            impulse = F
        add("periodicity", ca.vertcat(Q[:, 0] - q_plus, DQ[:, 0] - dq_plus), True)
        add("normal impulse at the impact", impulse[1] / self.weight)
        add("old stance foot lifts off", old_stance[1])
        total = self.forces(Q, DQ, A)
        held_force = self._held_forces(lam, P)
        whole = total / self.weight     # with a held point of the pinned link, the whole foot's: its cone
        force = (total - held_force) / self.weight if lam else whole
        add("stance foot normal force", force[1, :].T)
        for k, pts in held_points.items():       # (not where it is zero by the exit: no interior point there)
            add(f"{self.holds[k].name} normal force" + (" (the centre of pressure inside the foot)"
                                                        if self.holds[k].rows == 1 else ""),
                held_force[1, pts[:-1] if k in self.lifts else pts].T / self.weight)
        mu = C.friction
        if mu is not None and np.isfinite(mu):
            add("stance foot friction cone", ca.vertcat((mu * whole[1, :] - whole[0, :]).T,
                                                        (mu * whole[1, :] + whole[0, :]).T))
            add("impact impulse friction cone",
                ca.vertcat(mu * impulse[1] - impulse[0], mu * impulse[1] + impulse[0]) / self.weight)
        self._heels(add, Q, held_points, t.clearance is not None)
        if m and L.torque_limit is not None:
            add("torque limit", ca.vec(1.0 - (U / L.torque_limit) ** 2))
        if m and L.speed_limit is not None:
            rates = ca.DM(self.plant.B).T @ DQ
            add("joint speed limit", ca.vec(1.0 - (rates / L.speed_limit) ** 2))
        ranged = np.flatnonzero(np.isfinite(self.plant.joint_ranges).all(axis=1)) if m else ()
        if len(ranged):
            low, high = (ca.DM(self.plant.joint_ranges[ranged, j]) for j in (0, 1))
            angles = ca.DM(self.plant.B[:, ranged]).T @ Q
            add("joints inside their ranges of motion (the robot file's range_deg)",
                ca.vec(ca.vertcat(angles - low, high - angles)))
        if C.scuffing == "fail":
            add("swing foot scuffs (below -contact.clearance_m)", feet[1, 1:-1].T + C.clearance)
        if t.clearance is not None:
            add("swing foot above the floor", feet[1, 1:-1].T)
            if self.mid_junction:
                add("swing foot clearance at mid-step", feet[1, mid] - t.clearance)
            else:
                along = (theta[1:-1] - theta[0]) / (theta[-1] - theta[0])        # the step's phase, 0 to 1
                add("swing foot clearance (clearance_m at mid-step, 4 s (1 - s) of it at the step's phase s)",
                    (feet[1, 1:-1] - 4.0 * t.clearance * along * (1.0 - along)).T)
        duration = T[0]
        for T_s in T[1:]:
            duration = duration + T_s
        if t.speed is not None:
            add("speed", step / duration - t.speed, True)
        if t.step_length is not None:
            add("step length", step - t.step_length, True)
        alpha = curves = None
        if self.outputs is not None:
            alpha, curves = self._add_outputs(opti, add, guess, Q, DQ, A, U, theta, held_points)
        for T_s in T:
            opti.subject_to(opti.bounded(MIN_SEGMENT, T_s, self.max_step_time))
        opti.subject_to(duration <= self.max_step_time)
        if m:
            sq, d, w = ca.sum1(U ** 2), self.scheme.d, self.scheme.weights      # the scheme's quadrature
            energy = ca.sum2(h * sum(float(w[r]) * every(sq, r, N, d) for r in range(d + 1) if w[r]))
            cost = energy / ca.fmax(step, 1e-6)
        else:
            cost = ca.MX(0)
        self._set_guess(opti, guess, h, X, A, U, E, F, lam, held_points, landed)
        return Program(opti, dict(durations=ca.vertcat(*T), X=X, A=A, U=U, E=E, F=F, alpha=alpha, curves=curves,
                                  impulse=impulse), groups, cost, total - held_force if lam else total, held_force)

    def _held_forces(self, lam, P):
        """The ground's force on the held point at each point (base frame; zero where none is
        held): ``kernels.hold_force_into`` on the floor, the normal for one row."""
        columns = [ca.MX.zeros(2, 1) for _ in range(P)]
        for k, L in lam.items():
            for i, r in enumerate(self.domain_points(k)):
                columns[r] = L[:, i] if self.holds[k].rows == 2 else ca.vertcat(0, L[0, i])
        return ca.horzcat(*columns)

    def _land(self, opti, add, Q, q_plus, dq_toe, F):
        """The foot landing flat (``_flat_landing``): its heel on the floor with its toe, the
        heel's impact after the toe's. Returns the whole foot's impulse, the old stance foot's
        velocity after, the post-impact rates and the landing's variables."""
        dq_plus, L = opti.variable(self.n), opti.variable(1)
        add("swing heel on the floor at the impact (the foot lands flat)", self._landing_height(Q[:, -1]), True)
        residual, jump, old_stance = self._landing(q_plus, dq_toe, dq_plus, L)
        add("the heel's impact", residual / self.weight, True)
        foot = F + jump                            # the toe's two impulses and the heel's
        add("toe's normal impulse at the landing", (foot[1] - L) / self.weight)
        add("heel's normal impulse at the landing", L / self.weight)
        return foot, old_stance, dq_plus, dict(dq_plus=dq_plus, L=L)

    def _heels(self, add, Q, held_points, clearance):
        """A walker with feet: its stance heel above the floor where no domain holds it, its swing
        heel (with the swing foot's clearance) in the swing."""
        if self._heels_at is None:
            return
        heights = self._heels_at(Q)
        held = {r for k, pts in held_points.items() if self.holds[k].name == "stance heel" for r in pts}
        add("stance heel above the floor", heights[0, [r for r in range(self.points) if r not in held]].T)
        if clearance:
            add("swing heel above the floor", heights[1, 1:-1].T)

    def _add_outputs(self, opti, add, guess, Q, DQ, A, U, theta, held_points):
        """Each domain's outputs (its controlled rows): their parameters (variables at every point,
        equal: a sparse program), zero with their rates where the domain starts, their second
        derivatives zero at its points; in a domain that holds a contact the least torques that do
        it (``_least_norm``); the phase advancing, the multiplier bounded (where no domain holds a
        contact). Returns each domain's control points (expressions)."""
        K, P = self.domains, self.points
        d1 = guess.alpha[0].shape[1]
        rows = [range(guess.alpha[0].shape[0]) if r is None else r for r in self.controlled]
        curves = [None] * K
        sizes = [len(r) * d1 + 2 for r in rows]       # vec(alpha), theta+, theta- of each domain
        offsets = np.concatenate(([0], np.cumsum(sizes)))
        params = opti.variable(int(offsets[-1]), P)
        add("the outputs' parameters equal at every point", ca.vec(params[:, 1:] - params[:, :-1]), True)
        block = [slice(int(offsets[k]), int(offsets[k + 1])) for k in range(K)]
        begins = self.domain_starts
        exits = [theta[begins[k + 1]] if k in self.lifts else ca.DM(e) for k, e in enumerate(self.exits)]
        starts, ends = [theta[0]] + exits, exits + [theta[-1]]
        add("the outputs' phases at the step's ends" if K == 1 else "the outputs' phases at their domains' ends",
            ca.vertcat(*[params[int(offsets[k + 1]) - 2:int(offsets[k + 1]), 0] - ca.vertcat(starts[k], ends[k])
                         for k in range(K)]), True)
        for k in range(K):
            points, function = self.domain_points(k), self._domain_outputs[k]
            if K == 1:
                y, dy, ddy = function.map(P)(Q, DQ, A, params)
            else:
                y, dy, ddy = function.map(len(points))(Q[:, points], DQ[:, points], A[:, points],
                                                       params[block[k], points])
            if k == 0:
                add("outputs zero after the impact", y[:, 0], True)
                add("outputs' rates zero after the impact", dy[:, 0], True)
            else:
                b = begins[k]
                y0, dy0, _ = function(Q[:, b], DQ[:, b], A[:, b], params[block[k], b])
                add(f"domain {k + 1}'s outputs zero where it starts", y0, True)
                add(f"domain {k + 1}'s outputs' rates zero where it starts", dy0, True)
            add("outputs' second derivatives zero" + (f" in domain {k + 1}" if K > 1 else ""), ca.vec(ddy), True)
            if k in held_points:
                curves[k] = self._add_least_torque(opti, add, k, held_points[k], Q, DQ, U,
                                                   params[block[k], held_points[k]],
                                                   np.asarray(guess.u, float).reshape(P, self.m)[held_points[k]].T,
                                                   None if guess.curves is None else guess.curves[k])
        add("the phase advances", (ca.DM(self.c).T @ DQ).T - PHASE_RATE)
        if not self._held:
            delta = self._momentum(Q[:, 0], DQ[:, 0]) / self._momentum(Q[:, -1], DQ[:, -1])
            add("hybrid zero dynamics' multiplier <= max_multiplier", self.targets.max_multiplier - delta ** 2)
        th = guess.x[[0, -1], :self.n] @ self.c if guess.phases is None else np.asarray(guess.phases, float)
        spans = list(zip([th[0]] + list(self.exits), list(self.exits) + [th[1]]))
        chosen = [a if a.shape[0] == len(r) else np.asarray(a)[list(r)] for a, r in zip(guess.alpha, rows)]
        initial = np.concatenate([np.append(np.ravel(a, order="F"), span) for a, span in zip(chosen, spans)])
        opti.set_initial(params, np.repeat(initial[:, None], P, axis=1))
        alphas = [ca.reshape(params[int(offsets[k]):int(offsets[k + 1]) - 2, 0], len(rows[k]), d1) for k in range(K)]
        return alphas, curves

    def _add_least_torque(self, opti, add, k, points, Q, DQ, U, params, u, curves):
        """Domain ``k``'s torques the least that zero its outputs (``_least_norm``), at its points
        (``u``: the first guess's torques there), its motors on torque curves on them (``curves``:
        their first guess, else the file's). Where the other motors are as many as the controlled
        outputs, zeroing those outputs fixes their torques (``A_R F`` square: the least-norm
        condition holds for every solution) and only the curves are asked: measured on the
        seven-link walker's flat foot, with the least-norm condition's bilinear variables ``(z,
        mu, w)`` IPOPT regularized the Hessian by 1e2-1e3 at each step and had no optimum after 1000
        iterations; without them it converged in 171 (a 0.66 m step at 1.2 m/s). Returns the
        curves' control points (motors, points), or None."""
        hold, p = self.holds[k], self._domain_outputs[k].size1_out(0)
        tau, a = ca.MX.zeros(self.m, len(points)), None
        if self.torque_curves[k]:
            first = np.array([c for _, c in self.torque_curves[k]] if curves is None else curves, float)
            a = opti.variable(first.size)
            opti.set_initial(a, first.ravel())
            tau = self._curves[k].map(len(points))(Q[:, points], params, a)
            if p == self.m - len(first):
                motors = [motor for motor, _ in self.torque_curves[k]]
                add(f"the torque curves holding the {hold.name}", ca.vec(U[motors, points] - tau[motors, :]), True)
                return ca.reshape(a, first.shape[1], first.shape[0]).T
        z, mu, w = opti.variable(self.n, len(points)), opti.variable(hold.rows, len(points)), opti.variable(p, len(points))
        add(f"the least torques that zero the outputs holding the {hold.name}"
            + (" (the others on their torque curves)" if a is not None else ""),
            self._least_torque[k].map(len(points))(Q[:, points], DQ[:, points], params, U[:, points], z, mu, w, tau),
            True)
        B = np.asarray(self.plant.B, float)
        opti.set_initial(z, B @ np.linalg.solve(B.T @ B, u))          # u = B^T z, the least such z
        return None if a is None else ca.reshape(a, first.shape[1], first.shape[0]).T

    def _set_guess(self, opti, guess, h, X, A, U, E, F, lam, held_points, landed):
        n, m, P = self.n, self.m, self.points
        x, u = np.asarray(guess.x, float), np.asarray(guess.u, float).reshape(P, m)
        opti.set_initial(h, np.repeat(np.asarray(guess.durations, float) / self.per, self.per)[None, :])
        opti.set_initial(X, x.T)
        ddq = np.array([self.plant.acceleration(xi[:n], xi[n:], ui) for xi, ui in zip(x, u)])
        for k, points in held_points.items():          # the held dynamics' accelerations and forces
            name = self.holds[k].name
            held = [self.plant.held_acceleration(x[r, :n], x[r, n:], u[r], name) for r in points]
            ddq[points] = [a for a, _ in held]
            opti.set_initial(lam[k], np.array([f if self.holds[k].rows == 2 else f[1:] for _, f in held]).T)
        opti.set_initial(A, ddq.T)
        if m:
            opti.set_initial(U, u.T)
        q, dq = x[-1, :n], x[-1, n:]
        q_plus, dq_plus, impulse, old_stance = impact(self.plant.row, q, dq)
        if landed:
            after, heel, _ = self.plant.held_impact(q_plus, dq_plus, self.holds[0].name)
            opti.set_initial(landed["dq_plus"], after)
            opti.set_initial(landed["L"], heel[1])
        rates = np.linalg.solve(self.plant.relabel, dq_plus)           # before the relabelling
        opti.set_initial(F, impulse)
        opti.set_initial(E, np.concatenate((rates, old_stance + point_velocity(self.plant.hip, q, rates))))
