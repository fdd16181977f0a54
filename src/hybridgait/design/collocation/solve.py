"""Solve a step's collocation (``transcription.StepCollocation``) with IPOPT; its first guess.

IPOPT (Waechter & Biegler 2006, the interior-point method FROST and C-FROST use) through CasADi,
whose wheel bundles it with MUMPS; the exact Hessian of the Lagrangian is CasADi's. A design is
converged when IPOPT says so and every constraint group holds to ``FEASIBLE``; otherwise the
result names the group that binds most.
"""

import signal
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..sampled_step import SampledStep
from ..solve import FEASIBLE, DesignError
from .transcription import StepGuess


@dataclass
class CollocationResult(SampledStep):
    converged: bool
    message: str
    t: np.ndarray              # s, the points' times from the impact that begins the step
    x: np.ndarray              # (points, 2 n) the states at the points
    u: np.ndarray              # (points, m) the torques
    joint_rate: np.ndarray     # (points, m) the actuated joints' rates B^T q', rad/s
    force: np.ndarray          # (points, 2) the stance foot's (F_t, F_n), N (its toe's with a heel held)
    held_force: np.ndarray     # (points, 2) the held contact's, N (zero where none is held)
    foot: np.ndarray           # (points, 2) the swing foot's position, m
    impulse: np.ndarray        # (F_t, F_n) at the impact, N s (a flat landing's: the whole foot's)
    alpha: tuple | None        # each domain's outputs' Bezier control points (p, M + 1), rad (with outputs)
    curves: tuple | None       # each domain's torque curves' control points (motors, points), N m (None: none)
    cost: float                # the design's cost (unscaled; 0 for a passive walker)
    iterations: int
    evaluations: int           # IPOPT's evaluations of the constraints
    seconds: float
    binding: tuple             # (name, violation) of the most violated constraint group
    mid: int                   # the point at mid-step (``transcription``: where the phase is half way)

    @property
    def mid_step(self):
        return self.mid

    @property
    def n(self):
        return self.x.shape[1] // 2

    def as_guess(self, collocation):
        """This solution as a first guess of ``collocation`` (the same points)."""
        return StepGuess(tuple(np.diff(self.t[collocation.boundaries])), self.x, self.u, self.alpha, curves=self.curves)


def guess_from_samples(collocation, t, x, u):
    """A ``StepGuess`` from a step sampled at times ``t`` (from its impact, increasing) with
    states ``x`` and torques ``u`` (a walk's first step): the samples
    interpolated (cubic) at the points, the segments split where the phase reaches each junction's
    (``StepCollocation.junction_phases``)."""
    from scipy.interpolate import CubicSpline

    n, m = collocation.n, collocation.m
    t = np.asarray(t, float)
    x, u = np.asarray(x, float)[:, :2 * n], np.asarray(u, float).reshape(t.size, m)
    t, keep = np.unique(t, return_index=True)
    x, u, T = x[keep], u[keep], float(t[-1])
    spline, fine = CubicSpline(t, x), np.linspace(0.0, T, 2001)
    theta = spline(fine)[:, :n] @ collocation.c
    cuts = [min(max(float(fine[np.argmin(np.abs(theta - value))]), 0.1 * T), 0.9 * T)
            for value in collocation.junction_phases(theta[0], theta[-1])]
    durations = tuple(np.diff(np.concatenate(([0.0], cuts, [T]))))
    if min(durations) <= 0.0:
        raise DesignError("the first guess's phase does not pass the domains' exits in order")
    points = collocation.times(durations)
    u_at = CubicSpline(t, u)(points) if m else np.zeros((points.size, 0))
    return StepGuess(durations, spline(points), u_at)


def guess_from_walk(collocation, walk):
    """``guess_from_samples`` of the first step of ``walk`` (a ``WalkResult`` with its trajectory,
    begun at an impact)."""
    tr = walk.trajectory
    if not len(walk.steps):
        raise DesignError(f"the first guess does not walk a step ({walk.outcome}): give a state nearer a gait")
    inside = tr.step == tr.step[0]
    return guess_from_samples(collocation, tr.t[inside] - tr.t[inside][0], tr.x[inside], tr.u[inside])


def solve(collocation, guess, max_iterations=500, tolerance=1e-10, progress=None, verbose=False):
    """IPOPT on ``collocation``'s program from ``guess``; ``progress(iteration, cost, (name,
    violation))`` after each iteration; ``verbose`` prints IPOPT's log. A Ctrl-C stops the solver
    and raises ``KeyboardInterrupt``."""
    try:
        program = collocation.build(guess)
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise DesignError(f"the first guess cannot start the collocation: {exc}") from None
    opti, v, groups = program.opti, program.variables, program.groups
    _scaled_by_guess(opti)
    values = ca.Function("values", [opti.x, opti.p], [program.cost] + [g.value for g in groups])
    x0 = opti.debug.value(opti.x, opti.initial())
    scale = float(values(x0, [])[0]) or 1.0
    opti.minimize(program.cost / scale)
    iteration = [0]

    def evaluate(x):
        out = values(x, [])
        return float(out[0]), _binding(groups, [np.array(o).ravel() for o in out[1:]])

    def callback(k):
        iteration[0] = k
        if progress is not None:
            cost, binding = evaluate(opti.debug.value(opti.x))
            progress(k, cost, binding)

    opti.callback(callback)
    opti.solver("ipopt", {"print_time": False},
                {"print_level": 5 if verbose else 0, "sb": "yes", "max_iter": int(max_iterations), "tol": tolerance})
    began = time.perf_counter()
    try:
        with _noting_interrupts() as interrupted:
            solution = opti.solve()
        stats, x = solution.stats(), solution.value(opti.x)
    except RuntimeError:
        if interrupted:           # CasADi turns the KeyboardInterrupt into a failed solve: raise it again
            raise KeyboardInterrupt from None
        stats, x = opti.stats(), opti.debug.value(opti.x)
    seconds = time.perf_counter() - began
    cost, binding = evaluate(x)
    value = (lambda e: np.array(ca.Function("e", [opti.x], [e])(x)).reshape(e.shape))
    feasible = binding[1] <= FEASIBLE
    success = bool(stats.get("success"))
    iterations = int(stats.get("iter_count", iteration[0]))
    if success and feasible:
        message = f"converged after {iterations} iterations"
    elif feasible:
        message = f"feasible but not optimal after {iterations} iterations ({stats.get('return_status')})"
    else:
        message = (f"no feasible gait found ({stats.get('return_status')}): the constraint that binds is "
                   f"'{binding[0]}' (violated by {binding[1]:.3g})")
    t = collocation.times(value(v["durations"]).ravel())
    X = value(v["X"])
    foot = np.array(collocation.feet(X[:collocation.n])).T
    return CollocationResult(
        converged=success and feasible, message=message, t=t, x=X.T,
        u=value(v["U"]).T.reshape(t.size, collocation.m), joint_rate=X[collocation.n:].T @ collocation.plant.B,
        force=value(program.force).T, held_force=value(program.held_force).T, foot=foot,
        impulse=value(v["impulse"]).ravel(), alpha=None if v["alpha"] is None else tuple(value(a) for a in v["alpha"]),
        curves=None if v["curves"] is None else tuple(None if a is None else value(a) for a in v["curves"]),
        cost=cost,
        iterations=iterations, evaluations=int(stats.get("n_call_nlp_g", 0)), seconds=seconds, binding=binding,
        mid=collocation.mid_point(X[:collocation.n].T))


def _scaled_by_guess(opti):
    """Each decision variable scaled by its first guess, row by row: the largest magnitude over
    its points, at least 1e-2 of its largest row's (1 where the guess is zero), so that IPOPT's
    steps and the regularization it adds to an indefinite Hessian weigh each row at its own size
    (torques of 100 N m, forces of 700 N and intervals of 10 ms). Measured (``docs/design.md``,
    ``benchmarks/README.md``): ``rabbit-walk`` converges in 12 iterations against 16 unscaled, to
    the same optimum (7.6e-11 relative), its two-domain design in 27 against 19; the seven-link
    walker's on 12 intervals (joint ranges and a 0.66 m step asked too, straight from the file's
    guess) in 403, where unscaled IPOPT found no feasible point in 800."""
    for v in opti.decisions:
        guess = np.abs(np.array(opti.debug.value(v, opti.initial()), float).reshape(v.shape))
        rows = guess.max(axis=1, keepdims=True)
        top = float(rows.max())
        scale = np.maximum(rows, 1e-2 * top) if top > 0 else np.ones_like(rows)
        opti.set_linear_scale(v, ca.DM(np.repeat(scale, v.shape[1], axis=1)))


@contextmanager
def _noting_interrupts():
    """A list that a Ctrl-C during the block appends to (then raised as usual, which CasADi
    catches wherever IPOPT is, and stops); nothing outside the main thread."""
    noted = []
    if threading.current_thread() is not threading.main_thread():
        yield noted
        return

    def handler(signum, frame):
        noted.append(signum)
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield noted
    finally:
        signal.signal(signal.SIGINT, previous)


def _binding(groups, values):
    worst = ("none", 0.0)
    for g, v in zip(groups, values):
        violation = (float(np.max(np.abs(v))) if g.equality else float(max(0.0, -np.min(v)))) if v.size else 0.0
        if violation > worst[1]:
            worst = (g.name, violation)
    return worst
