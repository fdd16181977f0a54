"""The hybrid walk: each step's domains in turn until the step's guard, impact, relabelling, repeat.

``walk_kernel`` (compiled) runs the whole N-step loop without returning to the interpreter, on
a ``Walker`` (``problem.WalkProblem.walker``): the swing phase as a system (``swing``), its
hooks, the integration method and the controller's ``after_impact``, every one a kernel it
calls through a pointer, so it is compiled once, for every robot, controller and method. A step
is a cycle of domains (``domains``): each is integrated until a guard fires, and the guard's
transition says what follows: the next domain with no jump, the impact that ends the step, or
the end of the walk (a fall, a limit). The ground is the terrain's (``terrain``): footfalls land
on it, and the impulses and forces are split along and across it. The impact map is applied
where the step's guard fires whether or not the swing foot touches the
ground there (for the paper's ``q1 = q1_ref``: its Assumption 1); the swing foot's lowest height
is recorded so that scuffing stays visible. A walk ends with an ``Outcome``, never an
exception: a walker that falls is a result.

``walk`` is the Python entry point: it packs nothing (the problem did), calls the kernel in
chunks of steps (so that a long walk reports progress and stops on Ctrl-C between chunks) and
builds the ``WalkResult``, whose steps are the kernel's record rows (``result.StepTable``).
"""

import signal
import threading
import time
from contextlib import contextmanager

import numpy as np
from numba import njit, types

from ..kernel import kernel
from ..linalg import copy_into, fill
from ..model.kernels import ROBOT, point_position, relabel_into
from ..outcomes import Outcome
from .domains import CONTINUE, DOMAINS, ENDS_WALK, IMPACT, IMPACT_FLAT, IMPACT_HOLD, RELABEL, TOUCH
from .integrator import NON_FINITE, STEP_LIMIT, T_MAX, UNDERFLOW, all_finite
from .options import OPTIONS
from .result import RECORD, SUMMARY, Trajectory, WalkResult
from .swing import (FALL, GUARD_NAMES, HELD_LIFTS, HELD_SLIPS, PROBLEM, SAMPLE_EXTRA, SCUFFS, SPEED_LIMIT,
                    STANCE_LIFTS, STANCE_SLIPS, STEP_END, SWING, TORQUE_LIMIT, TOUCHES, append_sample, current,
                    swing_foot)
from .walker import WALKER

#: the outcome where a swing's guard fires (``swing.FALL`` ...), and where the integrator stops
#: otherwise (its statuses ``T_MAX``, ``NON_FINITE``, ``UNDERFLOW``, ``STEP_LIMIT``: -1 .. -4)
GUARD_OUTCOMES = np.zeros(len(GUARD_NAMES), np.int64)
for _guard, _outcome in ((FALL, Outcome.FELL), (TORQUE_LIMIT, Outcome.TORQUE_LIMIT_EXCEEDED),
                         (SPEED_LIMIT, Outcome.SPEED_LIMIT_EXCEEDED), (STANCE_LIFTS, Outcome.STANCE_FOOT_LIFTS),
                         (STANCE_SLIPS, Outcome.STANCE_FOOT_SLIPS), (SCUFFS, Outcome.SWING_FOOT_SCUFFS),
                         (HELD_SLIPS, Outcome.STANCE_FOOT_SLIPS)):
    GUARD_OUTCOMES[_guard] = _outcome
STATUS_OUTCOMES = np.array([Outcome.NO_IMPACT, Outcome.NON_FINITE_STATE, Outcome.STEP_SIZE_UNDERFLOW,
                            Outcome.STEP_LIMIT_EXCEEDED], np.int64)
assert (T_MAX, NON_FINITE, UNDERFLOW, STEP_LIMIT) == (-1, -2, -3, -4)
#: the guards that may be violated where a domain starts (they would then never cross zero): a
#: release's fires at once (a foot pulled on at an impact into double support is let go)
STARTING_GUARDS = np.array([TORQUE_LIMIT, SPEED_LIMIT, STANCE_LIFTS, STANCE_SLIPS, HELD_LIFTS, HELD_SLIPS], np.int64)


@njit(cache=True, _nrt=False)
def _status_outcome(status):
    return GUARD_OUTCOMES[status] if status >= 0 else STATUS_OUTCOMES[-1 - status]


@njit(cache=True, _nrt=False)
def _append_samples(out, count, system):
    """The swing phase's samples appended to ``out`` after its first ``count`` rows (those that fit)."""
    rows = SWING.samples(system.work)
    k = 0
    while k < system.ints[0] and count < out.shape[0]:
        copy_into(out[count], rows[k])
        count += 1
        k += 1
    return count


@njit(cache=True, _nrt=False)
def inside_ball(ball, x):
    """Whether ``x`` lies in the ball ``(x - c)^T L (x - c) <= r^2`` of the row ``ball = (r^2, c, L)``
    (``analysis.contraction.ContractionBall.row``; ``r^2 = 0``: no ball)."""
    nx = x.size
    if ball[0] <= 0.0:
        return False
    d2 = 0.0
    for i in range(nx):
        di = x[i] - ball[1 + i]
        a = 0.0
        for j in range(nx):
            a += ball[1 + nx + i * nx + j] * (x[j] - ball[1 + j])
        d2 += di * a
    return d2 <= ball[0]


@njit(cache=True, _nrt=False)
def violated_at_start(system, hooks, directions, x):
    """The first of the torque, speed and contact-force guards that is on and already violated
    (negative) at ``x``, where a domain starts, or -1: a guard negative from the start never
    crosses zero."""
    for k in STARTING_GUARDS:
        if directions[k] != 0 and hooks.guard(system, hooks.rhs, k, 0.0, x) < 0:
            return k
    return -1


@njit(cache=True, _nrt=False)
def _record_step(walker, R, t_walk, t_step, x_minus, x_plus, impulse, Sm, step_length, footfall, ground):
    """Step ``R``'s record (``RECORD``) and the walk's summary folded with it. ``x_plus`` is the
    post-impact state before the controller's ``after_impact``; ``footfall`` the new stance
    foot's position and ``ground`` the ground's inclination there."""
    system = walker.system
    data, W = system.data, system.work
    n, m, p = SWING.n(W), SWING.m(W), SWING.p(W)
    nx, nd = x_minus.size, DOMAINS.count(PROBLEM.domains(data))
    RECORD.step_time(R, nx, p, m, nd)[0] = t_step
    RECORD.t_impact(R, nx, p, m, nd)[0] = t_walk + t_step
    copy_into(RECORD.pre(R, nx, p, m, nd), x_minus)
    post = RECORD.post(R, nx, p, m, nd)
    copy_into(post, x_plus)
    walker.after_impact(PROBLEM.params(data), post[2 * n:])
    copy_into(RECORD.impulse(R, nx, p, m, nd), impulse)
    current(system, walker.hooks.rhs, x_minus)      # its outputs: the closed loop's, evaluated at the step's end
    y, dy = SWING.y(W), SWING.dy(W)
    error, rate = RECORD.output_error(R, nx, p, m, nd), RECORD.output_error_rate(R, nx, p, m, nd)
    norm2 = 0.0
    for i in range(p):
        error[i], rate[i] = y[i], dy[i]
        norm2 += y[i] * y[i] + dy[i] * dy[i]
    max_error = SUMMARY.max_output_error(Sm, m)
    max_error[0] = max(max_error[0], np.sqrt(norm2))
    peak = RECORD.peak_torque(R, nx, p, m, nd)
    copy_into(peak, SWING.peak(W))
    copy_into(RECORD.peak_power(R, nx, p, m, nd), SWING.power(W))
    copy_into(RECORD.peak_speed(R, nx, p, m, nd), SWING.speed(W))
    force = RECORD.stance_force(R, nx, p, m, nd)
    copy_into(force, SWING.force(W))
    lowest = SWING.lowest(W)[0]
    RECORD.min_swing_foot_height(R, nx, p, m, nd)[0] = lowest
    RECORD.step_length(R, nx, p, m, nd)[0] = step_length
    copy_into(RECORD.footfall(R, nx, p, m, nd), footfall)
    RECORD.ground(R, nx, p, m, nd)[0] = ground
    copy_into(RECORD.durations(R, nx, p, m, nd), SWING.durations(W))
    least = RECORD.domain_force(R, nx, p, m, nd)
    forces = SWING.domain_force(W)
    for d in range(nd):
        least[d, 0], least[d, 1] = forces[d, 0], forces[d, 1]
    peaks = SUMMARY.peak_torque(Sm, m)
    for i in range(m):
        peaks[i] = max(peaks[i], peak[i])
    SUMMARY.max_friction_ratio(Sm, m)[0] = max(SUMMARY.max_friction_ratio(Sm, m)[0], force[2])
    SUMMARY.min_normal_force(Sm, m)[0] = min(SUMMARY.min_normal_force(Sm, m)[0], force[0])
    SUMMARY.min_swing_foot_height(Sm, m)[0] = min(SUMMARY.min_swing_foot_height(Sm, m)[0], lowest)


@njit(cache=True, _nrt=False)
def _landing(system, k, a, b, x_minus, at):
    """Where the point with rows ``a``, ``b`` (``kernels.point_position``: the swing foot at the
    end of step ``k``, a contact that touches) lands at ``x_minus`` (``at``: x along the base
    plane, y over it: on the ground at its x, the paper's Assumption 1, as on the plane); returns
    its advance from the stance foot and the ground's inclination there."""
    W, T = system.work, PROBLEM.terrain(system.data)
    n, tail = SWING.n(W), SWING.tail(W)
    s, c = SWING.sg(W), SWING.cg(W)
    for j in range(n):
        s[j], c[j] = np.sin(x_minus[j]), np.cos(x_minus[j])
    advance = point_position(a, b, s, c)[0]
    x = tail[2] + advance
    height, incline = system.ground(T, k, tail[2], tail[3], x)
    at[0], at[1] = x, height
    return advance, incline


@njit(cache=True, _nrt=False, inline="always")
def _footfall(system, k, x_minus, footfall):
    """``_landing`` of the swing foot at the end of step ``k``."""
    P = PROBLEM.plant(system.data)
    return _landing(system, k, ROBOT.foot(P), ROBOT.foot_b(P), x_minus, footfall)


@njit(cache=True, _nrt=False)
def _flat_hold(system, start, toe_x, toe_y, ground):
    """After a flat landing (``IMPACT_FLAT``): the held heel (the first domain's contact) where it
    lies from the new stance foot at ``(toe_x, toe_y)``, at the post-impact ``SWING.q_plus``, on
    the ground's ``ground`` inclination there (``start[6:9]``)."""
    W, D = system.work, PROBLEM.domains(system.data)
    s, c, q = SWING.sg(W), SWING.cg(W), SWING.q_plus(W)
    for j in range(q.size):
        s[j], c[j] = np.sin(q[j]), np.cos(q[j])
    x, y = point_position(DOMAINS.held(D)[0], DOMAINS.held_b(D)[0], s, c)
    start[6], start[7], start[8] = toe_x + x, toe_y + y, ground


@njit(cache=True, _nrt=False)
def _relabel(system, x):
    """The stance foot lifts off and the walker pivots on its held foot: relabel ``x`` in place
    (no jump in the velocities) and move the stance foot to where the held foot is."""
    W, P = system.work, PROBLEM.plant(system.data)
    n = SWING.n(W)
    q_plus, dq_plus, tail, hold = SWING.q_plus(W), SWING.dq_plus(W), SWING.tail(W), SWING.hold(W)
    relabel_into(P, x[:n], x[n:2 * n], q_plus, dq_plus)
    copy_into(x, q_plus)
    copy_into(x, dq_plus, n)
    tail[2], tail[3], tail[4] = hold[0], hold[1], hold[2]
    SWING.lift(W)[0] = swing_foot(system, x[:n])[0]


@njit(cache=True, _nrt=False)
def _touch(walker, x_minus):
    """A contact point touches the ground at ``x_minus`` (the ``touches`` exit): it is held where
    it lands (on the ground at its x, as a footfall), its impact into double support applied to
    ``x_minus`` in place (``walker.impact``, ``TOUCH``) where it passes its checks; returns the
    impact's outcome."""
    system = walker.system
    W, D = system.work, PROBLEM.domains(system.data)
    n, tail, hold = SWING.n(W), SWING.tail(W), SWING.hold(W)
    d = int(DOMAINS.next(D)[int(tail[5]), TOUCHES])
    hold[2] = _landing(system, int(tail[1]), DOMAINS.held(D)[d], DOMAINS.held_b(D)[d], x_minus, hold)[1]
    outcome = walker.impact(system, TOUCH, x_minus, hold[2], tail[4])
    if outcome == Outcome.COMPLETED:
        copy_into(x_minus, SWING.dq_plus(W), n)
    return outcome


@njit(cache=True, _nrt=False, inline="always")
def _domains_of_step(walker, x, x_minus, max_step_time, settings, sampling, holding):
    """One step from ``x``: its domains in turn (from ``tail[5]``), each integrated until a guard
    fires; a ``CONTINUE`` transition enters the next domain at that state, with no jump. Writes
    each domain's duration (``SWING.durations``) and the step's end state to ``x_minus``, leaves
    ``tail[5]`` at the last domain; returns ``(status, its reset, the step's time, outcome)``: the
    reset is ``IMPACT`` or ``IMPACT_HOLD`` where the step ends (``walker.impact``: ``impacts``),
    ``ENDS_WALK`` where the walk does (``status`` says why, or ``outcome``, where not
    ``COMPLETED``: a touch's impact failed its checks). With ``holding`` (a constant of the
    kernel), a ``RELABEL`` transition (the stance foot lifting off in double support) relabels the
    state and moves the stance foot to the held one (``_relabel``), a ``TOUCH`` applies the
    touching point's impact (``_touch``)."""
    system, hooks = walker.system, walker.hooks
    W, D = system.work, PROBLEM.domains(system.data)
    tail, durations = SWING.tail(W), SWING.durations(W)
    fill(durations, np.nan)
    t_step = 0.0
    while True:
        d = int(tail[5])
        directions = DOMAINS.directions(D)[d]
        t_begin = t_step
        status = violated_at_start(system, hooks, directions, x)
        if status >= 0:
            copy_into(x_minus, x)
        else:
            status, t_step = walker.integrate(walker.method, system, hooks, directions, x, t_step, max_step_time,
                                              settings, x_minus)
        durations[d] = t_step - t_begin
        reset = DOMAINS.reset(D)[d, status] if status >= 0 else ENDS_WALK
        if reset != CONTINUE and reset != RELABEL and not (holding and reset == TOUCH):
            if sampling:
                append_sample(system, hooks.rhs, t_step, x_minus)
            return status, reset, t_step, Outcome.COMPLETED
        if holding and reset == TOUCH:
            outcome = _touch(walker, x_minus)
            if outcome != Outcome.COMPLETED:
                return status, ENDS_WALK, t_step, outcome
        tail[5] = DOMAINS.next(D)[d, status]
        copy_into(x, x_minus)
        if holding and reset == RELABEL:
            _relabel(system, x)
        fill(SWING.at(W), np.nan)       # the law's gains, the contacts may differ in the next domain


@njit(cache=True, _nrt=False, inline="always")
def _walk(walker, x0, pre_impact, steps, start, records, keep_all, final_state, summary, samples, holding):
    """Walk ``steps`` steps from ``x0 = (q, dq, z)``; see the module notes. ``holding`` (a
    constant of the kernel: ``walk_core``, ``held_walk_core``) compiles double support's paths.

    The walker's ``ball``: a contraction ball of a stable gait (``inside_ball``): a walk whose
    pre-impact state enters it ends there with ``Outcome.REACHED_ORBIT`` (it would walk on to the
    gait). ``start = (t, step index, stance foot x, y, the ground's inclination under it,
    domain, held foot x, y, inclination)`` where this chunk of a walk begins; it is advanced
    past every completed step (where the next chunk begins). Step ``k``'s record goes to
    ``records[k]`` (``keep_all``) or always to ``records[0]``; ``summary`` is a
    ``SUMMARY`` row; the sampled motion goes to ``samples``, rows ``(t, x, u, F_t, F_n, step,
    stance_x, stance_y, domain)``, as many as fit. Returns ``(outcome, steps completed, final state written?,
    samples written)``. A guard violated where a step starts ends the walk there
    (``violated_at_start``). Allocates nothing: its scratch is the walker's.
    """
    system, hooks = walker.system, walker.hooks
    data, W = system.data, system.work
    Opt, settings, params = PROBLEM.options(data), PROBLEM.settings(data), PROBLEM.params(data)
    n, m = SWING.n(W), SWING.m(W)
    x, x_minus, x_plus = SWING.x(W), SWING.x_minus(W), SWING.x_plus(W)
    q_plus, dq_plus, impulse = SWING.q_plus(W), SWING.dq_plus(W), SWING.impulse(W)
    counts = system.ints
    copy_into(x, x0)
    counts[2] = 0
    fill(SWING.at(W), np.nan)          # nothing evaluated yet
    fill(summary, 0.0)
    SUMMARY.min_normal_force(summary, m)[0], SUMMARY.min_swing_foot_height(summary, m)[0] = np.inf, np.inf
    SUMMARY.end_time(summary, m)[0] = start[0]
    n_samples = 0
    sample_dt, max_step_time = OPTIONS.sample_dt(Opt), OPTIONS.max_step_time(Opt)
    outcome, done, has_final = Outcome.COMPLETED, steps, True
    tail, footfall, D = SWING.tail(W), SWING.footfall(W), PROBLEM.domains(data)
    nd = DOMAINS.count(D)
    copy_into(tail, start[:6])
    copy_into(SWING.hold(W), start[6:])
    if pre_impact:                      # the last domain's impact, the walk's origin the stance foot
        reset = DOMAINS.reset(D)[nd - 1, STEP_END]
        start[5] = DOMAINS.next(D)[nd - 1, STEP_END]
        ground = start[4]
        if holding and reset == IMPACT_HOLD:
            ground = _footfall(system, 0, x, footfall)[1]
            start[6], start[7], start[8] = footfall[0], footfall[1], ground
            copy_into(SWING.hold(W), start[6:])
        outcome = walker.impact(system, int(reset), x, ground, start[4])
        if outcome != Outcome.COMPLETED:
            steps, done = 0, 0
        else:
            copy_into(x, q_plus)
            copy_into(x, dq_plus, n)
            walker.after_impact(params, x[2 * n:])
            if holding and reset == IMPACT_FLAT:
                _flat_hold(system, start, start[2], start[3], ground)
    for k in range(steps):
        t_walk = start[0]
        copy_into(tail, start[:6])
        copy_into(SWING.hold(W), start[6:])
        hooks.start(system, hooks.rhs, 0.0, x)
        status, reset, t_step, failed = _domains_of_step(walker, x, x_minus, max_step_time, settings, sample_dt > 0,
                                                         holding)
        if sample_dt > 0:
            n_samples = _append_samples(samples, n_samples, system)
        SUMMARY.end_time(summary, m)[0] = t_walk + t_step
        if reset != IMPACT and reset != IMPACT_HOLD and reset != IMPACT_FLAT:
            outcome, done = failed if failed != Outcome.COMPLETED else _status_outcome(status), k
            copy_into(x, x_minus)
            break
        step_length, ground = _footfall(system, int(tail[1]), x_minus, footfall)
        outcome = walker.impact(system, int(reset), x_minus, ground, tail[4])
        copy_into(x_plus, q_plus)
        copy_into(x_plus, dq_plus, n)
        copy_into(x_plus, x_minus[2 * n:], 2 * n)
        R = records[k] if keep_all else records[0]
        _record_step(walker, R, t_walk, t_step, x_minus, x_plus, impulse, summary, step_length, footfall, ground)
        start[0], start[1], start[5] = t_walk + t_step, start[1] + 1, DOMAINS.next(D)[int(tail[5]), STEP_END]
        if not holding or reset == IMPACT or reset == IMPACT_FLAT:      # the struck foot is the stance foot
            start[2], start[3], start[4] = footfall[0], footfall[1], ground
            if holding and reset == IMPACT_FLAT:
                _flat_hold(system, start, footfall[0], footfall[1], ground)
        else:                           # the stance foot stays; the struck foot is held where it landed
            start[2], start[3], start[4] = tail[2], tail[3], tail[4]
            start[6], start[7], start[8] = footfall[0], footfall[1], ground
        copy_into(x, RECORD.post(R, x.size, SWING.p(W), m, nd))
        if outcome != Outcome.COMPLETED:
            done = k + 1
            copy_into(x, x_minus)
            break
        if not all_finite(x):
            outcome, done, has_final = Outcome.NON_FINITE_STATE, k + 1, False
            break
        if inside_ball(walker.ball, x_minus):
            outcome, done = Outcome.REACHED_ORBIT, k + 1
            break
    if has_final:
        copy_into(final_state, x)
    SUMMARY.evaluations(summary, m)[0] = counts[2]
    return outcome, done, has_final, n_samples


def walk_core(walker, x0, pre_impact, steps, start, records, keep_all, final_state, summary, samples):
    """The walk (``_walk``) of a cycle whose domains hold one contact each."""
    return _walk(walker, x0, pre_impact, steps, start, records, keep_all, final_state, summary, samples, False)


def held_walk_core(walker, x0, pre_impact, steps, start, records, keep_all, final_state, summary, samples):
    """The walk (``_walk``) of a cycle with double support."""
    return _walk(walker, x0, pre_impact, steps, start, records, keep_all, final_state, summary, samples, True)


_i, _v, _m = types.int64, types.float64[::1], types.float64[:, ::1]
WALK_SIGNATURE = types.Tuple((_i, _i, types.boolean, _i))(WALKER, _v, types.boolean, _i, _v, _m, types.boolean, _v,
                                                          _v, _m)
walk_kernel = kernel(WALK_SIGNATURE, description="the walk")(walk_core)
held_walk_kernel = kernel(WALK_SIGNATURE, description="the walk with double support")(held_walk_core)


def walk_kernel_of(problem):
    """The walk kernel of ``problem``'s cycle: with double support's paths only where a domain
    holds a foot."""
    return held_walk_kernel if any(d.holds for d in problem.domains) else walk_kernel


CHUNK_STEPS = 500


def _next_chunk(chunk, seconds, target, cap):
    """The size of the next chunk so that it lasts about ``target`` s, given that the last one
    of ``chunk`` steps took ``seconds`` (at most ten times larger, at least one step)."""
    if seconds <= 0:
        return min(cap, 10 * chunk)
    return int(max(1, min(cap, 10 * chunk, chunk * target / seconds)))


@contextmanager
def _interrupts_between_chunks():
    """Hold a Ctrl-C that arrives during a compiled chunk until it returns (``held()`` says
    whether one came): raised inside numba's own Python code (which boxes the chunk's results),
    it would surface as a ``SystemError``. Only in the main thread under Python's own handler."""
    came = []
    if threading.current_thread() is not threading.main_thread() \
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        yield lambda: False
        return
    signal.signal(signal.SIGINT, lambda signum, frame: came.append(signum))
    try:
        yield lambda: bool(came)
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def walk(problem, q0, dq0, steps, phase="swing", z0=None, name="", progress=None, chunk_steps=CHUNK_STEPS,
         chunk_seconds=None, ball=None, domain=None):
    """Simulate ``steps`` steps from ``(q0, dq0)`` (and the controller's states ``z0``).

    ``phase="swing"``: the state at ``t = 0`` of a swing phase (a post-impact state is one), in
    the cycle's first domain that holds only the stance foot, or in ``domain`` (a name: a
    domain that holds a contact too holds it where ``q0`` puts it);
    ``phase="pre-impact"``: a state on the step's guard, impacted at ``t = 0`` first.
    The compiled walk runs ``chunk_steps`` steps at a time; after each chunk ``progress(steps
    done)`` is called, and a Ctrl-C (held until the chunk returns) raises
    ``KeyboardInterrupt`` carrying the steps walked so far as its ``result``. With
    ``chunk_seconds``, chunks start at one step and are sized to last about that long (at most
    ``chunk_steps``), so that progress and Ctrl-C come about that often whatever a step costs.
    The chunks do not change the walk: each step is integrated from its own start. With
    ``ball`` (an ``analysis.contraction.ContractionBall``), the walk ends with
    ``reached_orbit`` at the first pre-impact state inside it.
    """
    if phase not in ("swing", "pre-impact"):
        raise ValueError(f"phase must be 'swing' or 'pre-impact', got {phase!r}")
    n, n_z, p, m = problem.sizes
    x = problem.initial_state(q0, dq0, z0)
    if x.size != problem.nx:
        raise ValueError(f"the initial state has {x.size} entries, the walker needs {problem.nx}")
    walker = problem.walker(problem.options.samples_per_step or 1, ball)
    run = walk_kernel_of(problem)
    width = RECORD.size(nx=x.size, p=p, m=m, nd=len(problem.domains))
    table = np.empty((max(steps, 1), width))     # pages are touched (resident) only as steps are written
    result = WalkResult(scenario=name, outcome=Outcome.COMPLETED.label, steps=problem.step_table(table[:0]),
                        terrain=problem.terrain)
    start = problem.start(phase, domain, x)
    per_step = problem.options.samples_per_step
    pieces = []
    done, pre = 0, phase == "pre-impact"
    size = chunk_steps if chunk_seconds is None else 1
    final = np.empty(x.size)
    summary = np.empty(SUMMARY.size(m=m))
    with _interrupts_between_chunks() as held:
        try:
            while True:
                chunk = min(size, steps - done)
                samples = np.empty((chunk * per_step, 1 + x.size + m + SAMPLE_EXTRA))   # resident as written
                began = time.perf_counter()
                outcome, k, has_final, count = run(walker, x, pre, chunk, start, table[done:done + max(chunk, 1)],
                                                           True, final, summary, samples)
                if chunk_seconds is not None:
                    size = _next_chunk(chunk, time.perf_counter() - began, chunk_seconds, chunk_steps)
                totals = SUMMARY.read(summary, m)
                result.evaluations += int(totals.evaluations[0])
                result.end_time = float(totals.end_time[0])
                if count:
                    pieces.append(samples[:count].copy())
                done += k
                result.steps = problem.step_table(table[:done])
                result.outcome = Outcome(outcome).label
                result.final_state = final.copy() if has_final else None
                if held():
                    raise KeyboardInterrupt
                if outcome != Outcome.COMPLETED or done >= steps:
                    break
                x, pre = final.copy(), False
                if progress is not None:
                    progress(done)
        except KeyboardInterrupt as exc:
            exc.result = result
            raise
        finally:
            if pieces:
                S = np.concatenate(pieces)
                nx = x.size
                result.trajectory = Trajectory(t=S[:, 0], x=S[:, 1:1 + nx], u=S[:, 1 + nx:1 + nx + m],
                                               force=S[:, 1 + nx + m:3 + nx + m], step=S[:, -4].astype(int),
                                               stance_x=S[:, -3], stance_y=S[:, -2], domain=S[:, -1].astype(int),
                                               n=n)
    return result
