"""Compiled entries for the benchmarks that look inside a walk (``profile.py``, ``stiff.py``).

Each builds the walker's swing phase as ``hybridgait.sim.walk.walk_core`` builds it: a
``hybridgait.sim.swing.Swing`` (``new_swing``) on the problem's rows, the system the generic
integrator integrates. A controller's ``law`` reaches compiled code as a first-class function
value: the entries are compiled with explicit signatures that take ``control.law.LAW`` (as
``walk.walk_signature`` does; ``walk.compiled_entry`` compiles them on first use), and the
bodies beneath them lazily. ``S.counts[2]`` counts the closed-loop evaluations (``rhs``).

* ``kernel_seconds``: the time of ``calls`` evaluations of the closed-loop right-hand side
  (``integrator.rhs`` on the Swing), of the torque alone (``swing.torque_into``) or of the
  impact map (``kernels.impact_into``), each in a tight compiled loop; the first two loops are
  compiled without numba's runtime (``_nrt=False``), as the integrator's stepping loops are.
  ``kernel_ns``: the best of 7 such loops, in nanoseconds per call.
* ``phases``: one swing phase from each given start state by the problem's method as a walk
  integrates it (``integrator.integrate``, events on), until the step's guard or a given
  duration; or by Rodas4 (``rodas4.py``) over the given duration. ``walk_evaluations``: a
  walk's closed-loop evaluations, counted by integrating its phases one by one from its own
  start states.

numba caches these functions keyed on this directory's files only, while they embed the
package's kernels (the integrator's hooks are resolved at compile time); so, like the
package's own ``_cache``, this module drops the benchmarks' cache files whenever a source file
of the package or of the benchmarks changed.
"""

import hashlib
import time
from pathlib import Path

import numpy as np
from numba import njit, typeof, types

HERE = Path(__file__).resolve().parent


def _drop_stale_caches():
    import hybridgait

    digest = hashlib.sha256()
    for root in (Path(hybridgait.__file__).resolve().parent, HERE):
        for path in sorted(root.rglob("*.py")):
            digest.update(str(path.relative_to(root)).encode())
            digest.update(path.read_bytes())
    marker = HERE / "__pycache__" / "numba-sources.sha256"
    try:
        if marker.is_file() and marker.read_text() == digest.hexdigest():
            return
        for path in HERE.glob("__pycache__/*.nb[ic]"):
            path.unlink(missing_ok=True)
        marker.parent.mkdir(exist_ok=True)
        marker.write_text(digest.hexdigest())
    except OSError:
        pass


_drop_stale_caches()   # before any of the functions below loads from the cache

from hybridgait.control.law import LAW  # noqa: E402
from hybridgait.control.outputs import outputs_views  # noqa: E402
from hybridgait.model.kernels import impact_into, robot_views  # noqa: E402
from hybridgait.sim.integrator import integrate, rhs  # noqa: E402
from hybridgait.sim.options import H_MIN, LIMITS, ActuatorLimits, Contact, limits_row  # noqa: E402
from hybridgait.sim.swing import guard_views, new_swing, torque_into  # noqa: E402
from hybridgait.sim.walk import METHODS, compiled_entry  # noqa: E402

from rodas4 import A as RODAS_A, C as RODAS_C, rodas4_interval  # noqa: E402
from scenario import pre_states  # noqa: E402

_i, _f, _v, _m = types.int64, types.float64, types.float64[::1], types.float64[:, ::1]
RHS, TORQUE, IMPACT = 0, 1, 2
NO_LIMITS = limits_row(ActuatorLimits(), Contact())
limits_views = LIMITS.views


@njit(cache=True)
def _swing(law, plant, nominal, outputs, params, guard, work_size, n_states, fall_height):
    """The Swing of ``walk_core`` for actuators without limits, an ideal floor and no sampling."""
    P, N, O, G = robot_views(plant), robot_views(nominal), outputs_views(outputs), guard_views(guard)
    L = limits_views(NO_LIMITS.copy())
    return new_swing(P, N, O, G, L, law, params, work_size, n_states, fall_height, 0.0, 1)


# -- kernel timing ----------------------------------------------------------------------------------

@njit(cache=True, _nrt=False)
def _rhs_loop(S, x, out, calls):
    acc = 0.0
    for _ in range(calls):
        x[0] += 1e-12
        rhs(S, 0.0, x, out)
        acc += out[4]
    return acc


@njit(cache=True, _nrt=False)
def _torque_loop(S, x, calls):
    acc = 0.0
    for _ in range(calls):
        x[0] += 1e-12
        torque_into(S, x)
        acc += S.u[0]
    return acc


@njit(cache=True)
def _impact_loop(P, x, calls):
    n = P.n
    q_plus, dq_plus, impulse, v_old = np.empty(n), np.empty(n), np.empty(2), np.empty(2)
    acc = 0.0
    for _ in range(calls):
        x[0] += 1e-12
        impact_into(P, x[:n], x[n:2 * n], q_plus, dq_plus, impulse, v_old)
        acc += dq_plus[0]
    return acc


@njit(cache=True)
def _kernel_body(law, plant, nominal, outputs, params, guard, work_size, n_states, x, kernel, calls):
    S = _swing(law, plant, nominal, outputs, params, guard, work_size, n_states, 0.5)
    out = np.empty(x.size)
    if kernel == RHS:
        acc = _rhs_loop(S, x, out, calls)
    elif kernel == TORQUE:
        acc = _torque_loop(S, x, calls)
    else:
        acc = _impact_loop(S.P, x, calls)
    return acc


def _kernel_entry(law, plant, nominal, outputs, params, guard, work_size, n_states, x, kernel, calls):
    return _kernel_body(law, plant, nominal, outputs, params, guard, work_size, n_states, x, kernel, calls)


KERNEL_SIGNATURE = _f(LAW, _v, _v, _v, _v, _v, _i, _i, _v, _i, _i)


def _problem_args(problem):
    c = problem.controller
    return (type(c).law, *problem.rows[:5], c.work_size)


def kernel_seconds(problem, x, kernel, calls):
    """Wall seconds of ``calls`` evaluations of kernel ``RHS``, ``TORQUE`` or ``IMPACT`` at (about) ``x``."""
    entry = compiled_entry(_kernel_entry, KERNEL_SIGNATURE)
    args = _problem_args(problem) + (problem.n_states,)
    x = np.ascontiguousarray(x, dtype=float).copy()
    t = time.perf_counter()
    entry(*args, x, kernel, calls)
    return time.perf_counter() - t


# -- swing phases -----------------------------------------------------------------------------------

@njit(cache=True)
def _phases_body(law, plant, nominal, outputs, params, guard, work_size, fall_height, method, rodas, starts,
                 durations, rtol, atol, event_tol, max_steps, rodas_A, rodas_C, reuse):
    n_states = starts.shape[1] - 2 * robot_views(plant).n
    S = _swing(law, plant, nominal, outputs, params, guard, work_size, n_states, fall_height)
    directions = np.array([1.0 if S.G.kind == 0 else -1.0, -1.0])     # the step's guard, a fall
    K = starts.shape[0]
    ends, t_end, status = np.empty_like(starts), np.empty(K), np.empty(K, np.int64)
    for k in range(K):
        if rodas:
            ends[k] = rodas4_interval(S, starts[k], durations[k], rtol, atol, rodas_A, rodas_C, reuse)
            status[k], t_end[k] = -1, durations[k]
        else:
            status[k], t_end[k] = integrate(method, S, directions, starts[k], 0.0, durations[k], rtol, atol,
                                            event_tol, H_MIN, max_steps, ends[k])
    return ends, t_end, status, S.counts[2]


def _phases_entry(law, plant, nominal, outputs, params, guard, work_size, fall_height, method, rodas, starts,
                  durations, rtol, atol, event_tol, max_steps, rodas_A, rodas_C, reuse):
    return _phases_body(law, plant, nominal, outputs, params, guard, work_size, fall_height, method, rodas, starts,
                        durations, rtol, atol, event_tol, max_steps, rodas_A, rodas_C, reuse)


def phases_signature(method):
    return types.Tuple((_m, _v, types.int64[::1], _i))(LAW, _v, _v, _v, _v, _v, _i, _f, typeof(method), types.boolean,
                                                        _m, _v, _f, _f, _f, _i, _m, _m, _i)


def phases(problem, starts, durations, rodas=False, reuse=1, method=None):
    """``(end states, end times, statuses, closed-loop evaluations)`` of one swing phase from
    each row of ``starts``: by the problem's method (or ``method``, a method of the integrator
    such as ``rosenbrock_w.RosenbrockW``) and options as a walk integrates a phase (status 0: the
    step's guard fired; -1: the phase's duration ran out), or by Rodas4 (``rodas``, keeping its
    Jacobian ``reuse`` steps) over each phase's duration."""
    O = problem.options
    method = METHODS[O.method] if method is None else method
    entry = compiled_entry(_phases_entry, phases_signature(method))
    starts = np.ascontiguousarray(starts, dtype=float)
    durations = np.ascontiguousarray(durations, dtype=float)
    return entry(*_problem_args(problem), O.fall_hip_height, method, bool(rodas), starts, durations, O.rtol, O.atol,
                 O.event_tol, O.max_rk_steps, RODAS_A, RODAS_C, int(reuse))


def kernel_ns(problem, kernel, x, calls=200_000):
    """Nanoseconds per call of kernel ``RHS``, ``TORQUE`` or ``IMPACT`` (best of 7 loops after a warm-up)."""
    kernel_seconds(problem, x, kernel, 10)
    return min(kernel_seconds(problem, x, kernel, calls) for _ in range(7)) / calls * 1e9


def walk_evaluations(problem, q0, dq0, result):
    """Closed-loop evaluations of the walk ``result`` of ``problem`` from ``(q0, dq0)``: its phases
    integrated one by one from the walk's own start states, as the walk integrates them (the
    end states and times are checked to be the walk's), the Swing's counter read."""
    starts = np.array([problem.initial_state(q0, dq0)]
                      + [np.concatenate((s.post_q, s.post_dq, s.post_z)) for s in result.steps[:-1]])
    durations = np.full(len(starts), problem.options.max_step_time)
    ends, times, status, evals = phases(problem, starts, durations)
    same = np.array_equal(ends, np.array(pre_states(result))) and np.array_equal(times, result.step_times())
    if not (np.all(status == 0) and same):
        raise RuntimeError("the phases integrated one by one differ from the walk's")
    return int(evals)
