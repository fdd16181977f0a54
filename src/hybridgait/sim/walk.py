"""The hybrid walk: swing phase until the step's guard, impact, relabelling, repeat.

``walk_core`` (compiled) runs the whole N-step loop without returning to the interpreter,
on the problem's float rows (``WalkProblem.rows``) and the controller's compiled law, which
it receives as first-class function values: it is compiled once, for every robot and every
controller. The impact map is applied where the step's guard fires whether or not the swing
foot touches the ground there (for the paper's ``q1 = q1_ref``: its Assumption 1); the swing
foot's lowest height is recorded so that scuffing stays visible. A walk ends with an
``Outcome``, never an exception: a walker that falls is a result.

``walk`` is the Python entry point: it packs nothing (the problem did), calls ``walk_core``
in chunks of steps (so that a long walk reports progress and stops on Ctrl-C between chunks)
and builds the ``WalkResult``.

numba caches each compiled function on disk keyed on its own source file only: after editing
a kernel, delete the ``.nbi``/``.nbc`` files under ``src/hybridgait`` so that its callers
recompile too.
"""

import signal
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numba import njit, typeof, types

from ..control.law import AFTER_IMPACT, LAW
from ..control.outputs import outputs_into, outputs_views
from ..layout import Layout
from ..model.impact import impact_violation
from ..model.kernels import impact_into, point_advance, robot_views
from ..outcomes import Outcome
from .bdf import BDF, MAX_ORDER
from ..linalg import copy_into, fill
from .integrator import NON_FINITE, STEP_LIMIT, T_MAX, UNDERFLOW, all_finite, integrate
from .options import LIMITS, OPTIONS, ActuatorLimits, Contact, SimulationOptions, limits_row
from .result import StepRecord, Trajectory, WalkResult
from .swing import (FALL, GUARDS, SAMPLE_EXTRA, SCUFFS, SPEED_LIMIT, STANCE_LIFTS, STANCE_SLIPS, STEP_END, TORQUE_LIMIT,
                    append_sample, guard_directions, guard_views, new_swing, start_stats, violated_at_start)
from .tableau import DOPRI5

limits_views, options_views = LIMITS.views, OPTIONS.views
RECORD = Layout("Record", "step_time:1 t_impact:1 pre:nx post:nx impulse:2 output_error:p output_error_rate:p "
                          "peak_torque:m min_swing_foot_height:1 step_length:1 stance_force:3 peak_power:m "
                          "peak_speed:m", extern=("nx", "p", "m"))
record_views = RECORD.views
#: a walk's summary: over its completed steps, and where it ended (``end_time``, s from its start)
SUMMARY = Layout("Summary", "max_output_error:1 peak_torque:m max_friction_ratio:1 min_normal_force:1 "
                            "min_swing_foot_height:1 end_time:1 evaluations:1", extern=("m",))
summary_views = SUMMARY.views
NO_BALL = np.zeros(1)   # ``walk_core``'s ball row for none


def ball_row(ball, nx):
    """``walk_core``'s row of a ``ContractionBall`` (or of none) for walkers of ``nx`` states."""
    if ball is None:
        return NO_BALL
    if ball.center.size != nx:
        raise ValueError(f"the contraction ball is about states of {ball.center.size} entries, "
                         f"the walkers have {nx}")
    return ball.row()
METHODS = {"dopri5": DOPRI5.method(), "bdf": BDF(MAX_ORDER)}

_i, _v, _m = types.int64, types.float64[::1], types.float64[:, ::1]


def walk_signature(method):
    """``walk_core``'s signature for an integration method (its class is part of the type)."""
    return types.Tuple((_i, _i, types.boolean, _m, _i))(
        LAW, AFTER_IMPACT, _v, _v, _v, _v, _v, _v, _v, _v, _i, _v, types.boolean, _i, typeof(method), _v, _m,
        types.boolean, _v, _v, _m)


#: the outcome where a swing's guard fires (``swing.FALL`` ...), and where the integrator stops
#: otherwise (its statuses ``T_MAX``, ``NON_FINITE``, ``UNDERFLOW``, ``STEP_LIMIT``: -1 .. -4)
GUARD_OUTCOMES = np.zeros(GUARDS, np.int64)
for _guard, _outcome in ((FALL, Outcome.FELL), (TORQUE_LIMIT, Outcome.TORQUE_LIMIT_EXCEEDED),
                         (SPEED_LIMIT, Outcome.SPEED_LIMIT_EXCEEDED), (STANCE_LIFTS, Outcome.STANCE_FOOT_LIFTS),
                         (STANCE_SLIPS, Outcome.STANCE_FOOT_SLIPS), (SCUFFS, Outcome.SWING_FOOT_SCUFFS)):
    GUARD_OUTCOMES[_guard] = _outcome
STATUS_OUTCOMES = np.array([Outcome.NO_IMPACT, Outcome.NON_FINITE_STATE, Outcome.STEP_SIZE_UNDERFLOW,
                            Outcome.STEP_LIMIT_EXCEEDED], np.int64)
assert (T_MAX, NON_FINITE, UNDERFLOW, STEP_LIMIT) == (-1, -2, -3, -4)


@njit(cache=True)
def _status_outcome(status):
    return GUARD_OUTCOMES[status] if status >= 0 else STATUS_OUTCOMES[-1 - status]


@njit(cache=True)
def _append(out, count, rows):
    """``out`` with ``rows`` appended after its first ``count`` rows (grown by doubling)."""
    need = count + rows.shape[0]
    if need > out.shape[0]:
        grown = np.empty((max(need, 2 * out.shape[0] + 16), rows.shape[1]))
        for i in range(count):
            copy_into(grown[i], out[i])
        out = grown
    for i in range(rows.shape[0]):
        copy_into(out[count + i], rows[i])
    return out, need


@njit(cache=True)
def _fold_summary(Sm, R, m):
    """Fold a completed step's record into the walk's summary."""
    for i in range(m):
        Sm.peak_torque[i] = max(Sm.peak_torque[i], R.peak_torque[i])
    Sm.max_friction_ratio[0] = max(Sm.max_friction_ratio[0], R.stance_force[2])
    Sm.min_normal_force[0] = min(Sm.min_normal_force[0], R.stance_force[0])
    Sm.min_swing_foot_height[0] = min(Sm.min_swing_foot_height[0], R.min_swing_foot_height[0])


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


@njit(cache=True)
def walk_core(law, after_impact, plant, nominal, outputs, params, guard, limits, options, ball, work_size, x0,
              pre_impact, steps, method, start, records, keep_all, final_state, summary, samples):
    """Walk ``steps`` steps from ``x0 = (q, dq, z)``; see the module notes.

    ``ball``: a contraction ball of a stable gait (``inside_ball``): a walk whose pre-impact
    state enters it ends there with ``Outcome.REACHED_ORBIT`` (it would walk on to the gait).

    ``start = (t, step index, stance foot position)`` where this chunk of a walk begins; it is
    advanced past every completed step (where the next chunk begins).
    Step ``k``'s record goes to ``records[k]`` (``keep_all``) or always to ``records[0]``;
    ``summary`` is a ``SUMMARY`` row. Returns ``(outcome, steps completed, final state
    written?, samples, number of samples)``; sample rows ``(t, x, u, F_t, F_n, step, stance_x)``.
    A guard violated where a step starts ends the walk there (``violated_at_start``).
    """
    P, N, O, G = robot_views(plant), robot_views(nominal), outputs_views(outputs), guard_views(guard)
    L, Opt = limits_views(limits), options_views(options)
    n, m, p = P.n, P.m, O.p
    nx = x0.size
    n_z = nx - 2 * n
    rows = int(np.floor(Opt.max_step_time / Opt.sample_dt)) + 3 if Opt.sample_dt > 0 else 1
    S = new_swing(P, N, O, G, L, law, params, work_size, n_z, Opt.fall_hip_height, Opt.sample_dt, rows)
    directions = guard_directions(G, L)
    x, x_minus = x0.copy(), np.empty(nx)
    q_plus, dq_plus, impulse, v_old = np.empty(n), np.empty(n), np.empty(2), np.empty(2)
    s = np.empty(n)
    fill(summary, 0.0)
    Sm = summary_views(summary, m)
    Sm.min_normal_force[0], Sm.min_swing_foot_height[0] = np.inf, np.inf
    Sm.end_time[0] = start[0]
    n_samples = np.int64(0)
    check_normal, check_lift = Opt.check_normal_impulse != 0, Opt.check_stance_foot_lifts != 0
    if pre_impact:
        impact_into(P, x[:n], x[n:2 * n], q_plus, dq_plus, impulse, v_old)
        bad = impact_violation(check_normal, L.friction, check_lift, impulse, v_old[1])
        if bad != Outcome.COMPLETED:
            copy_into(final_state, x)
            Sm.evaluations[0] = S.counts[2]
            return bad, 0, True, samples, n_samples
        copy_into(x, q_plus)
        copy_into(x, dq_plus, n)
        after_impact(params, x[2 * n:])
    for k in range(steps):
        t_walk, stance_x = start[0], start[2]
        S.tail[0], S.tail[1], S.tail[2] = t_walk, start[1], stance_x
        S.counts[0], S.counts[1] = 0, 0
        start_stats(S, x)
        status = violated_at_start(S, directions, x)
        t_step = 0.0
        if status >= 0:
            copy_into(x_minus, x)
            if Opt.sample_dt > 0:
                append_sample(S, 0.0, x)
        else:
            status, t_step = integrate(method, S, directions, x, 0.0, Opt.max_step_time, Opt.rtol, Opt.atol,
                                       Opt.event_tol, Opt.h_min, Opt.max_steps, x_minus)
            if Opt.sample_dt > 0:
                append_sample(S, t_step, x_minus)
        if Opt.sample_dt > 0:
            samples, n_samples = _append(samples, n_samples, S.samples[:S.counts[0]])
        Sm.end_time[0] = t_walk + t_step
        if status != STEP_END:
            copy_into(final_state, x_minus)
            Sm.evaluations[0] = S.counts[2]
            return _status_outcome(status), k, True, samples, n_samples
        impact_into(P, x_minus[:n], x_minus[n:2 * n], q_plus, dq_plus, impulse, v_old)
        R = record_views(records[k] if keep_all else records[0], nx, p, m)
        R.step_time[0] = t_step
        R.t_impact[0] = t_walk + t_step
        copy_into(R.pre, x_minus)
        copy_into(R.post, q_plus)
        copy_into(R.post, dq_plus, n)
        copy_into(R.post, x_minus[2 * n:], 2 * n)
        after_impact(params, R.post[2 * n:])
        copy_into(R.impulse, impulse)
        outputs_into(O, x_minus[:n], x_minus[n:2 * n], S.h, S.dh, S.ddh, S.y, S.dy, S.Jy, S.bias)
        norm2 = 0.0
        for i in range(p):
            R.output_error[i], R.output_error_rate[i] = S.y[i], S.dy[i]
            norm2 += S.y[i] * S.y[i] + S.dy[i] * S.dy[i]
        Sm.max_output_error[0] = max(Sm.max_output_error[0], np.sqrt(norm2))
        copy_into(R.peak_torque, S.peak)
        copy_into(R.peak_power, S.power)
        copy_into(R.peak_speed, S.speed)
        copy_into(R.stance_force, S.force)
        for j in range(n):
            s[j] = np.sin(x_minus[j])
        step_length = point_advance(P.foot, s)
        R.min_swing_foot_height[0], R.step_length[0] = S.lowest[0], step_length
        _fold_summary(Sm, R, m)
        start[0], start[1], start[2] = t_walk + t_step, start[1] + 1, stance_x + step_length
        copy_into(x, R.post)
        bad = impact_violation(check_normal, L.friction, check_lift, impulse, v_old[1])
        if bad != Outcome.COMPLETED:
            copy_into(final_state, x_minus)
            Sm.evaluations[0] = S.counts[2]
            return bad, k + 1, True, samples, n_samples
        if not all_finite(x):
            Sm.evaluations[0] = S.counts[2]
            return Outcome.NON_FINITE_STATE, k + 1, False, samples, n_samples
        if inside_ball(ball, x_minus):
            copy_into(final_state, x)
            Sm.evaluations[0] = S.counts[2]
            return Outcome.REACHED_ORBIT, k + 1, True, samples, n_samples
    copy_into(final_state, x)
    Sm.evaluations[0] = S.counts[2]
    return Outcome.COMPLETED, steps, True, samples, n_samples


def _walk_entry(law, after_impact, plant, nominal, outputs, params, guard, limits, options, ball, work_size, x0,
                pre_impact, steps, method, start, records, keep_all, final_state, summary, samples):
    """``walk_core`` from Python (see ``compiled_entry``)."""
    return walk_core(law, after_impact, plant, nominal, outputs, params, guard, limits, options, ball, work_size, x0,
                     pre_impact, steps, method, start, records, keep_all, final_state, summary, samples)


@dataclass(frozen=True, eq=False)
class WalkProblem:
    """Everything a walk needs but its initial state: the plant (the true robot and slope), the
    controller (with its own nominal model and outputs), where a step ends, the simulation
    options, the actuators' limits and the floor. ``rows`` are its compiled form, packed once."""

    plant: object
    controller: object
    guard: object
    options: SimulationOptions = field(default_factory=SimulationOptions)
    limits: ActuatorLimits = field(default_factory=ActuatorLimits)
    contact: Contact = field(default_factory=Contact)

    def __post_init__(self):
        c = self.controller
        if c.nominal.n != self.plant.n or c.nominal.m != self.plant.m:
            raise ValueError(f"the controller's model has {c.nominal.n} coordinates and {c.nominal.m} inputs, "
                             f"the plant {self.plant.n} and {self.plant.m}")
        object.__setattr__(self, "rows", (self.plant.row, c.nominal.row, c.outputs.row, c.params, self.guard.pack(),
                                          limits_row(self.limits, self.contact), self.options.pack()))

    @property
    def n(self):
        return self.plant.n

    @property
    def n_states(self):
        return self.controller.n_states

    def replace(self, **changes):
        from dataclasses import replace

        return replace(self, **changes)

    def initial_state(self, q0, dq0, z0=None):
        z = self.controller.initial_states() if z0 is None else np.asarray(z0, float)
        return np.concatenate((np.asarray(q0, float), np.asarray(dq0, float), z))

    def record_width(self):
        return RECORD.size(nx=2 * self.n + self.n_states, p=self.controller.outputs.p, m=self.plant.m)


def step_records(records, n, n_states, p, m, first=0):
    """``StepRecord`` objects from packed record rows."""
    out = []
    for k, rec in enumerate(records):
        f = RECORD.read(rec, 2 * n + n_states, p, m)
        out.append(StepRecord(
            index=first + k, step_time=float(f.step_time[0]), t_impact=float(f.t_impact[0]),
            pre_q=f.pre[:n].copy(), pre_dq=f.pre[n:2 * n].copy(), pre_z=f.pre[2 * n:].copy(),
            post_q=f.post[:n].copy(), post_dq=f.post[n:2 * n].copy(), post_z=f.post[2 * n:].copy(),
            impulse=f.impulse.copy(), output_error=f.output_error.copy(),
            output_error_rate=f.output_error_rate.copy(), peak_torque=f.peak_torque.copy(),
            min_swing_foot_height=float(f.min_swing_foot_height[0]), step_length=float(f.step_length[0]),
            stance_force=f.stance_force.copy(), peak_power=f.peak_power.copy(), peak_speed=f.peak_speed.copy()))
    return out


@lru_cache(maxsize=None)
def compiled_entry(function, signature):
    """``function`` compiled for ``signature``, on first use (not at import: a cold compilation
    takes a minute). The explicit signature makes a controller's ``law`` and ``after_impact``
    function values rather than the dispatchers themselves, so the entry is compiled and cached
    once for every controller; the walk beneath it is compiled lazily (numba optimizes that
    body markedly better than the same body under an explicit signature: measured 20 ms
    against 29 ms for a 30-step walk)."""
    return njit(signature, cache=True)(function)


CHUNK_STEPS = 500


def compilation_cached():
    """Whether the compiled walk is in numba's on-disk cache (False: the first walk compiles it,
    which takes about a minute on two cores; True also where a custom ``NUMBA_CACHE_DIR`` hides it)."""
    import os
    from pathlib import Path

    if os.environ.get("NUMBA_CACHE_DIR"):
        return True
    return any((Path(__file__).parent / "__pycache__").glob("walk._walk_entry-*.nbi"))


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
         chunk_seconds=None, ball=None):
    """Simulate ``steps`` steps from ``(q0, dq0)`` (and the controller's states ``z0``).

    ``phase="swing"``: the state at ``t = 0`` of a swing phase (a post-impact state is one);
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
    c = problem.controller
    n, m, p, n_z = problem.n, problem.plant.m, c.outputs.p, c.n_states
    x = problem.initial_state(q0, dq0, z0)
    if x.size != 2 * n + n_z:
        raise ValueError(f"the initial state has {x.size} entries, the walker needs {2 * n + n_z}")
    law, after = type(c).law, type(c).after_impact
    method = METHODS[problem.options.integration[0]]
    entry = compiled_entry(_walk_entry, walk_signature(method))
    ball_in = ball_row(ball, x.size)
    result = WalkResult(scenario=name, outcome=Outcome.COMPLETED.label)
    start = np.zeros(3)
    samples = np.empty((0, 1 + x.size + m + SAMPLE_EXTRA))
    pieces = []
    done, pre = 0, phase == "pre-impact"
    size = chunk_steps if chunk_seconds is None else 1
    final = np.empty(x.size)
    summary = np.empty(SUMMARY.size(m=m))
    with _interrupts_between_chunks() as held:
        try:
            while True:
                chunk = min(size, steps - done)
                records = np.empty((max(chunk, 1), problem.record_width()))
                began = time.perf_counter()
                outcome, k, has_final, samples, count = entry(law, after, *problem.rows, ball_in, c.work_size, x, pre,
                                                              chunk, method, start, records, True, final, summary,
                                                              samples[:0])
                if chunk_seconds is not None:
                    size = _next_chunk(chunk, time.perf_counter() - began, chunk_seconds, chunk_steps)
                result.steps.extend(step_records(records[:k], n, n_z, p, m, done))
                totals = SUMMARY.read(summary, m)
                result.evaluations += int(totals.evaluations[0])
                result.end_time = float(totals.end_time[0])
                if count:
                    pieces.append(samples[:count].copy())
                done += k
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
                                               force=S[:, 1 + nx + m:3 + nx + m], step=S[:, -2].astype(int),
                                               stance_x=S[:, -1], n=n)
    return result
