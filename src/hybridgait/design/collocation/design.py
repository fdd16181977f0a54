"""A design file's gait by collocation: the program from the spec, its first guess, the result.

An actuated walker designs its Bezier outputs with its gait, from the file's outputs (their
curve walked at a steady pace, ``steady_guess``; or, ``guess = "standing"``, their configuration
at mid-step at rest, through a first solve with free torques); the result is written as the
zero-dynamics method's is: impact-invariant outputs (``alpha_0``, ``alpha_1``,
``theta+`` from the designed ``alpha_M``, ``alpha_{M-1}``, ``theta-``, which the collocation
meets to its own error) and the hybrid zero dynamics' periodic phase rate of those outputs
(``analysis.hzd``), so the written scenario walks the zero dynamics' orbit exactly and the
collocation's to its error. A walker without actuators (a passive gait) starts from the first
step it walks from the scenario's initial state.
"""

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ...analysis.hzd import HybridZeroDynamics
from ...control import VirtualConstraints, impact_invariant, joined
from ..gait_on_z import gait_on_z
from ..solve import DesignError, DesignResult
from .schemes import SCHEMES, Radau
from .solve import guess_from_walk, solve
from .transcription import Hold, StepCollocation, StepGuess

#: Legendre-Gauss-Radau points an interval: on RABBIT's design, 20 intervals of 4 points met the
#: zero dynamics' orbit to 2e-8 s in step time, where Hermite-Simpson on as many points missed
#: by 2.6e-5 s and needed 160 intervals (and 15x the time) for 1e-7 (``benchmarks/design.py``)
RADAU_POINTS = 4


def scheme_of(name):
    return Radau(RADAU_POINTS) if name == "radau" else SCHEMES[name]()


def collocate(spec, progress=None, verbose=False, x0=None):
    """Design ``spec`` (a ``DesignSpec``) by collocation: a ``DesignResult`` whose
    ``collocation`` is the program's solution (``solve.CollocationResult``); ``x0`` a first guess
    for the zero-dynamics program (``problem.GaitDesign.pack``) instead of the file's."""
    s, sc = spec.settings, spec.scenario
    if s["cost"] != "torque":
        raise DesignError(f"design.cost = {s['cost']!r}: collocation minimizes \"torque\" only (on rabbit-walk "
                          "IPOPT did not converge on the smoothed cost of transport in 300 iterations, from the "
                          "torque's optimum either, nor in 1500 with |power| split exactly into two signed parts); method = \"zero-dynamics\" has it")
    model = sc.nominal_model()
    scheme = scheme_of(s["scheme"])
    plan = domain_plan(spec)
    exits = plan.exits
    if exits and s["scheme"] != "radau":
        raise DesignError(f"design.scheme = {s['scheme']!r}: a step of several domains needs \"radau\" (the vector "
                          "field may jump at a domain's exit)")
    stages = []                        # (what, CollocationResult) solved on the way to the design's program
    longest = sc.data["simulation"]["max_step_time"]          # the walk's own bound on a step
    if model.m:
        design, x_file = spec.problem()
        first = design.outputs(x_file if x0 is None else x0)
        collocation = StepCollocation(model, design.targets, design.limits, design.contact, first.phase,
                                      s["intervals"], outputs=(first.H0, design.degree), scheme=scheme,
                                      max_step_time=longest, phases=(first.theta_plus, first.theta_minus),
                                      **plan.placed(first.theta_plus, first.theta_minus))
        if s["guess"] == "standing":
            guess, free = _through_free_torques(spec, collocation, first, standing_guess(collocation, first),
                                                progress, verbose)
            stages.append(("with free torques from the standing guess", free))
        else:
            guess = steady_guess(collocation, first)
    else:
        from ...simulate import simulate

        if plan.lifts or any(plan.holds):
            raise DesignError("a passive walker's gait is designed through domains that hold only its stance foot")
        walked = simulate(sc, steps=1)
        phase = sc.controller(model).outputs.phase
        ends = ((walked.trajectory.q[[0, -1]] @ phase) if len(walked.steps) else (0.0, 0.0)) if exits else None
        collocation = StepCollocation(model, spec.targets(), spec.limits(), spec.contact(), phase, s["intervals"],
                                      scheme=scheme, max_step_time=longest, exits=exits, phases=ends)
        guess = guess_from_walk(collocation, walked)
    r = solve(collocation, guess, s["max_iterations"], progress=progress, verbose=verbose)
    outputs = gait = x = domain_outputs = None
    message, converged = r.message, r.converged
    if r.alpha is not None and converged:
        c, n = collocation.c, model.n
        theta_minus = float(c @ r.x[-1, :n])
        if exits:
            domain_outputs = _joined(first, r, collocation, model)
            outputs = domain_outputs[0]
        else:
            outputs = impact_invariant(VirtualConstraints(first.H0, c, "bezier", r.alpha[0], float(c @ r.x[0, :n]),
                                                          theta_minus), model)
            fixed = HybridZeroDynamics(model, outputs, theta_minus).fixed_point()
            if fixed is None:
                converged = False
                message = f"{message}, but the designed outputs' zero dynamics have no periodic orbit"
            else:
                gait = gait_on_z(model, outputs, fixed.pre_impact_dtheta, s["nodes"])
                x = design.pack(outputs.coefficients, theta_minus, fixed.pre_impact_dtheta)

    iterations, evaluations, seconds = r.iterations, r.evaluations, r.seconds
    for what, stage in stages:
        iterations, evaluations, seconds = (iterations + stage.iterations, evaluations + stage.evaluations,
                                            seconds + stage.seconds)
        message = f"{message} (and {stage.iterations} {what})"
    return DesignResult(converged, message, x, outputs, gait, r.cost, iterations, evaluations, seconds, r.binding,
                        collocation=r, domain_outputs=domain_outputs)


@dataclass(frozen=True)
class DomainPlan:
    """The design file's domains as the collocation has them (``StepCollocation``'s arguments):
    each exit's phase but the last's (NaN for one by a force, placed by the first guess:
    ``placed``), each domain's held contact (``Hold`` or None), controlled outputs and torque
    curves (``sim.domains.Domain.torque_curves``: their motors, degree and first guess), the
    domains left by their held contact's force, and the swing heel where the foot lands flat."""
    exits: tuple
    holds: tuple
    controlled: tuple
    lifts: tuple
    landing: tuple | None
    torque_curves: tuple

    def placed(self, theta_plus, theta_minus):
        """The collocation's arguments, an exit by a force first guessed at ``(k + 1) / (K + 1)``
        of the step's phases (``K`` domains)."""
        K = len(self.exits) + 1
        exits = tuple(theta_plus + (k + 1) / (K + 1) * (theta_minus - theta_plus) if k in self.lifts else e
                      for k, e in enumerate(self.exits))
        return dict(exits=exits, holds=self.holds, controlled=self.controlled, lifts=self.lifts,
                    landing=self.landing, torque_curves=self.torque_curves)


def domain_plan(spec):
    """The ``DomainPlan`` of the design file's domains (``[[domain]]``). Collocation transcribes
    domains that hold only the stance foot, or, entered by the step's impact, a point of its link
    (its heel: the foot lands flat, ``sim.domains``); each is left at a phase, or (holding) where
    that point's normal force reaches zero, the last by the step's guard (``DesignError`` for
    others)."""
    sc = spec.scenario
    model = sc.nominal_model()
    domains = sc.domains(model, sc.controller(model))
    holds, lifts = [], []
    for k, d in enumerate(domains):
        if d.outputs is not None or d.gains:
            raise DesignError(f"domain {d.name!r}: its outputs are designed, from [outputs] as the first guess: "
                              "give it no outputs or gains of its own")
        held = d.holds[0] if d.holds else None
        if held is not None and (k or model.hold_rows(held) != 1):
            raise DesignError(f"domain {d.name!r}: collocation designs a domain that holds a point of the stance "
                              f"foot's link (its heel), entered by the step's impact, not one holding the {held}"
                              + (" later in the step" if k else " (double support)"))
        if d.exit.guard not in ("phase", "step_end", "held_lifts"):
            raise DesignError(f"domain {d.name!r}: collocation designs domains that end at a phase (exit = "
                              "\"phase\"), by their held contact's force (\"held_lifts\") or by the step's guard, "
                              f"not exit = {d.exit.guard!r}")
        if d.exit.guard == "held_lifts":
            lifts.append(k)
        holds.append(None if held is None else Hold(held, *model.contact(held), model.hold_rows(held)))
    landing = None
    if domains[-1].exit.reset == "impact_flat":
        landing = model.contact("swing " + holds[0].name.split(" ", 1)[1])
    exits = tuple(math.nan if d.exit.guard == "held_lifts" else d.exit_phase for d in domains[:-1])
    return DomainPlan(exits, tuple(holds), tuple(d.controlled for d in domains), tuple(lifts), landing,
                      tuple(d.torque_curves for d in domains))


def _bernstein(degree, low, high, theta):
    """The Bernstein basis of ``degree`` over the phases ``[low, high]`` at each of ``theta``
    (rows), as the controllers' own Bezier curves evaluate it: ``h_d`` is linear in the control
    points, ``h_d(theta) = basis(theta) alpha^T``."""
    d1 = degree + 1
    curve = VirtualConstraints(np.zeros((d1, 1)), [1.0], "bezier", np.eye(d1), low, high)
    return np.array([curve.desired(th)[0] for th in theta])


def _on_span(outputs, low, high):
    """``outputs``' curve (Bezier) over the phases ``[low, high]``: the same polynomial's control
    points there (fitted at Chebyshev points, exactly for a curve of its degree)."""
    d1 = outputs.coefficients.shape[1]
    theta = low + (high - low) * 0.5 * (1.0 - np.cos(np.pi * (np.arange(d1) + 0.5) / d1))
    target = np.array([outputs.desired(th)[0] for th in theta])
    return np.linalg.solve(_bernstein(d1 - 1, low, high, theta), target).T


def _joined(first, r, collocation, model):
    """Each domain's designed outputs, their curves joined where the collocation joins them, to
    its error (the control points it leaves free): the first domain's ``alpha_0``, ``alpha_1``
    by the impact from the last domain's end (``impact_invariant``; a flat landing's where the foot
    lands flat), each later domain's first two by the previous one's last two (``joined``): the
    written gait's outputs are then zero with their rates through every transition. A held
    domain's outputs that it does not control are the trajectory's, fitted (``_fitted``)."""
    c, n = collocation.c, model.n
    exits = collocation.exit_phases(r.x)
    lows = [float(c @ r.x[0, :n])] + exits
    highs = exits + [float(c @ r.x[-1, :n])]
    alphas = list(r.alpha)
    for k in reversed(range(collocation.domains)):
        rows = collocation.controlled[k]
        if rows is not None:
            after = alphas[k + 1] if k + 1 < collocation.domains else None
            alphas[k] = _fitted(first, r, collocation, k, rows, alphas[k], lows[k], highs[k],
                                None if after is None else (after, highs[k + 1] - lows[k + 1]))
    curves = [VirtualConstraints(first.H0, c, "bezier", a, lo, hi) for a, lo, hi in zip(alphas, lows, highs)]
    landing = None if collocation.landing is None else _flat_landing(model, collocation.holds[0].name)
    out = [impact_invariant(curves[0], model, last=curves[-1], impact=landing)]
    for curve in curves[1:]:
        out.append(joined(out[-1], curve))
    return tuple(out)


def _flat_landing(model, heel):
    """The impact map of a foot that lands flat (``sim.impacts._flat_strike``): the toe's impact
    and the relabelling, then the new stance ``heel``'s impact in the pinned coordinates."""
    def impact(q, dq):
        q_plus, dq_toe, _ = model.impact(q, dq)
        dq_plus, heel_impulse, toe_impulse = model.held_impact(q_plus, dq_toe, heel)
        return q_plus, dq_plus, (toe_impulse, heel_impulse)
    return impact


def _fitted(first, r, collocation, k, rows, alpha, low, high, after):
    """Domain ``k``'s control points, all outputs: its controlled ``rows`` designed (``alpha``),
    the others the least-squares Bezier fit of the collocation's trajectory over its points, their
    last two such that ``joined`` gives the next domain's designed first two (``after``: its
    control points and phase span), so the next domain starts on its designed outputs."""
    H0, d1 = first.H0, first.coefficients.shape[1]
    M = d1 - 1
    points = sorted(set([collocation.domain_starts[k]] + collocation.domain_points(k)))
    q = r.x[points, :collocation.n]
    basis = _bernstein(M, low, high, q @ collocation.c)
    full = np.empty((H0.shape[0], d1))
    full[list(rows)] = alpha
    others = [i for i in range(H0.shape[0]) if i not in rows]
    target = q @ H0[others].T
    if after is None:
        full[others] = np.linalg.lstsq(basis, target, rcond=None)[0].T
        return full
    b, span = np.asarray(after[0]), after[1]      # the next domain holds nothing: all its outputs
    end = b[others, 0]
    before_end = end - (b[others, 1] - end) * (high - low) / span      # the same slope
    fixed = np.stack((before_end, end), axis=1)
    free = np.linalg.lstsq(basis[:, :-2], target - basis[:, -2:] @ fixed.T, rcond=None)[0]
    full[others] = np.concatenate((free.T, fixed), axis=1)
    return full


def standing_guess(collocation, first):
    """The file's outputs' configuration at mid-step, at rest for the whole step (no periodic
    motion; the step's time a pendulum's of the hip's height, ``2 sqrt(h / g)``)."""
    model, P = collocation.plant, collocation.points
    q = first.zero_dynamics_curve(0.5 * (first.theta_plus + first.theta_minus))[0]
    half = math.sqrt(float(model.hip @ np.cos(q)) / model.g)
    return StepGuess(collocation.steady_durations(2 * half, first.theta_plus, first.theta_minus),
                     np.tile(np.append(q, np.zeros(model.n)), (P, 1)), np.zeros((P, model.m)),
                     _domain_alphas(collocation, first))


def _domain_alphas(collocation, first):
    """The file's outputs' curve on each domain's phases (the first guess of each domain's)."""
    if not collocation.exits:
        return (first.coefficients,)
    cuts = [first.theta_plus] + list(collocation.exits) + [first.theta_minus]
    return tuple(_on_span(first, lo, hi) for lo, hi in zip(cuts, cuts[1:]))


def steady_guess(collocation, first):
    """The file's outputs' curve ``q(theta)`` from ``theta+`` to ``theta-``, walked at a steady
    phase rate in a pendulum's step time (``standing_guess``'s). Not the step on the outputs' zero
    dynamics: from 4 of 20 perturbed guesses that step stops short (its phase rate reaches zero)
    and from others it is a poor guess (measured: 7 of 20 guesses failed from it, none from
    this; ``benchmarks/design.py``)."""
    rest = standing_guess(collocation, first)
    T = sum(rest.durations)
    rate = (first.theta_minus - first.theta_plus) / T
    x = np.array([np.concatenate(first.zero_dynamics_state(first.theta_plus + rate * t, rate))
                  for t in collocation.times(rest.durations)])
    return StepGuess(rest.durations, x, rest.u, rest.alpha)


def _through_free_torques(spec, collocation, first, guess, progress, verbose):
    """``guess`` solved first with the torques free (no outputs: a milder program), then its
    Bezier fit (least squares in the phase, on the controllers' own Bernstein basis) as the guess
    of the program with outputs (and a torque curve's, of its motor's free torques), from the
    ``"standing"`` guess (``standing_guess``). Measured on RABBIT from the standing guess: straight
    into the program with outputs IPOPT fails (1000 iterations); through the free torques it
    converges in 192 + 34 iterations to the file's guess's optimum (51 in ``benchmarks/README.md``'s
    table, of an earlier commit). From the file's guess the program goes straight in: on the
    seven-link walker's (``seven-link-walk``, its stance ankle on a torque curve on the flat foot)
    it converges in 316 iterations, where through the free torques (56) it found no feasible point
    in 300 more."""
    model = collocation.plant
    free = StepCollocation(model, collocation.targets, collocation.limits, collocation.contact, collocation.c,
                           collocation.N, scheme=collocation.scheme, max_step_time=collocation.max_step_time,
                           exits=collocation.exits, phases=(first.theta_plus, first.theta_minus),
                           holds=collocation.holds, lifts=collocation.lifts, landing=collocation.landing)
    r = solve(free, StepGuess(guess.durations, guess.x, guess.u), spec.settings["max_iterations"],
              progress=progress, verbose=verbose)
    if not r.converged:
        raise DesignError(f"the gait with free torques: {r.message}")
    q = r.x[:, :model.n]
    theta = q @ collocation.c
    d1 = first.coefficients.shape[1]
    cuts = [theta[0]] + free.exit_phases(r.x) + [theta[-1]]
    begins, alphas, curves = collocation.domain_starts, [], []
    for k in range(collocation.domains):
        points = sorted(set([begins[k]] + collocation.domain_points(k)))
        basis = _bernstein(d1 - 1, cuts[k], cuts[k + 1], theta[points])
        alphas.append(np.linalg.lstsq(basis, q[points] @ first.H0.T, rcond=None)[0].T)
        motors = [motor for motor, _ in collocation.torque_curves[k]]
        if motors:                      # the torque curves fitted to the free torques of their motors
            degree = len(collocation.torque_curves[k][0][1]) - 1
            basis = _bernstein(degree, cuts[k], cuts[k + 1], theta[points])
            curves.append(np.linalg.lstsq(basis, r.u[np.ix_(points, motors)], rcond=None)[0].T)
        else:
            curves.append(None)
    return dataclasses.replace(r.as_guess(collocation), alpha=tuple(alphas), curves=tuple(curves)), r
