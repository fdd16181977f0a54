"""Compiled entries for the benchmarks that look inside a walk (``profile.py``, ``stiff.py``).

Each runs the walker's swing phase as the walk runs it: its ``system.System`` on the problem's
data (``WalkProblem.system``, actuators without limits and an ideal floor as the problem says)
and its hooks (``WalkProblem.hooks``: the closed loop generated for its robot, ``sim.fused``),
every one a kernel called through a pointer.
``system.ints[2]`` counts the closed-loop evaluations.

* ``kernel_seconds``: the time of ``calls`` evaluations of the closed-loop right-hand side (the
  walk's, generated for the robot, through a pointer as the integrators call it; ``GENERIC``:
  the package's one for every robot, ``swing.swing_rhs``), of the generic one's torque alone
  (``swing._torques``) or of the impact map (``kernels.impact_into``), each in a tight compiled
  loop without numba's runtime. ``kernel_ns``: the best of 7 such loops, nanoseconds per call.
* ``phases``: one swing phase from each given start state by the problem's method as a walk
  integrates it (its integrator kernel, events on), until the step's guard or a given duration;
  or by Rodas4 (``rodas4.py``) over the given duration; or by another integrator kernel of
  ``system.INTEGRATE_SIGNATURE`` (``rosenbrock_w.py``). ``walk_evaluations``: a walk's
  closed-loop evaluations, counted by integrating its phases one by one from its own start
  states.

The loops here are compiled on each run (no disk cache: they link the package's kernels, and
numba would key a cache of them on this file only).
"""

import time

import numpy as np
from numba import njit

from hybridgait.model.kernels import impact_into, impact_work_size
from hybridgait.sim.problem import SWING_HOOKS
from hybridgait.sim.swing import SWING, _torques

from rodas4 import A as RODAS_A, C as RODAS_C, rodas4_interval
from scenario import pre_states

RHS, TORQUE, IMPACT, GENERIC = 0, 1, 2, 3


# -- kernel timing ----------------------------------------------------------------------------------

@njit(_nrt=False)
def _rhs_loop(system, rhs, x, out, calls):
    acc = 0.0
    for _ in range(calls):
        x[0] += 1e-12
        rhs(system, 0.0, x, out)
        acc += out[4]
    return acc


@njit(_nrt=False)
def _torque_loop(system, x, calls):
    acc = 0.0
    u = SWING.u(system.work)
    for _ in range(calls):
        x[0] += 1e-12
        _torques(system, x, False)
        acc += u[0]
    return acc


@njit(_nrt=False)
def _impact_loop(plant, x, calls, q_plus, dq_plus, impulse, v_old, K, work, piv):
    n = q_plus.size
    acc = 0.0
    for _ in range(calls):
        x[0] += 1e-12
        impact_into(plant, x[:n], x[n:2 * n], q_plus, dq_plus, impulse, v_old, K, work, piv)
        acc += dq_plus[0]
    return acc


def kernel_seconds(problem, x, kernel, calls):
    """Wall seconds of ``calls`` evaluations of kernel ``RHS``, ``GENERIC``, ``TORQUE`` or ``IMPACT`` at
    (about) ``x``."""
    system = problem.system()
    x = np.ascontiguousarray(x, dtype=float).copy()
    n = problem.n
    t = time.perf_counter()
    if kernel in (RHS, GENERIC):
        _rhs_loop(system, problem.hooks.rhs if kernel == RHS else SWING_HOOKS.rhs, x, np.empty(x.size), calls)
    elif kernel == TORQUE:
        _torque_loop(system, x, calls)
    else:
        _impact_loop(problem.plant.row, x, calls, np.empty(n), np.empty(n), np.empty(2), np.empty(2),
                     np.empty((n + 4, n + 4)), np.empty(impact_work_size(n)), np.empty(n + 4, np.int64))
    return time.perf_counter() - t


def kernel_ns(problem, kernel, x, calls=200_000):
    """Nanoseconds per call of kernel ``RHS``, ``GENERIC``, ``TORQUE`` or ``IMPACT`` (best of 7 loops after a
    warm-up)."""
    kernel_seconds(problem, x, kernel, 10)
    return min(kernel_seconds(problem, x, kernel, calls) for _ in range(7)) / calls * 1e9


# -- swing phases -----------------------------------------------------------------------------------

@njit
def _phases(system, hooks, integrate, method, settings, rodas, starts, durations, rtol, atol, rodas_A, rodas_C,
            reuse):
    directions = np.array([1.0, -1.0])     # the step's guard (a switching guard: upward), a fall
    K = starts.shape[0]
    ends, t_end, status = np.empty_like(starts), np.empty(K), np.empty(K, np.int64)
    for k in range(K):
        if rodas:
            ends[k] = rodas4_interval(system, hooks.rhs, starts[k], durations[k], rtol, atol, rodas_A, rodas_C,
                                      reuse)
            status[k], t_end[k] = -1, durations[k]
        else:
            status[k], t_end[k] = integrate(method, system, hooks, directions, starts[k], 0.0, durations[k],
                                            settings, ends[k])
    return ends, t_end, status, system.ints[2]


def phases(problem, starts, durations, rodas=False, reuse=1, method=None):
    """``(end states, end times, statuses, closed-loop evaluations)`` of one swing phase from
    each row of ``starts``: by the problem's method (or ``method = (kernel, row)``, an
    integrator such as ``rosenbrock_w``'s) and options as a walk integrates a phase (status 0:
    the step's guard fired; -1: the phase's duration ran out), or by Rodas4 (``rodas``, keeping
    its Jacobian ``reuse`` steps) over each phase's duration. The problem's guard must be a
    switching one (the benchmark's)."""
    if problem.guard.kind != "switch":
        raise ValueError("the benchmark's phases end at a switching guard")
    integrate, row = (problem.integrate, problem.method) if method is None else method
    system = problem.system()
    _, rtol, atol = problem.options.integration(problem.fast_modes)
    return _phases(system, problem.hooks, integrate, row, problem.rows["settings"], bool(rodas),
                   np.ascontiguousarray(starts, dtype=float), np.ascontiguousarray(durations, dtype=float), rtol,
                   atol, RODAS_A, RODAS_C, int(reuse))


def walk_evaluations(problem, q0, dq0, result):
    """Closed-loop evaluations of the walk ``result`` of ``problem`` from ``(q0, dq0)``: its phases
    integrated one by one from the walk's own start states, as the walk integrates them (the
    end states and times are checked to be the walk's), the system's counter read."""
    starts = np.array([problem.initial_state(q0, dq0)]
                      + [np.concatenate((s.post_q, s.post_dq, s.post_z)) for s in result.steps[:-1]])
    durations = np.full(len(starts), problem.options.max_step_time)
    ends, times, status, evals = phases(problem, starts, durations)
    same = np.array_equal(ends, np.array(pre_states(result))) and np.array_equal(times, result.step_times())
    if not (np.all(status == 0) and same):
        raise RuntimeError("the phases integrated one by one differ from the walk's")
    return int(evals)
