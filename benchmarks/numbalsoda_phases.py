"""numbalsoda's LSODA (compiled C++, called from Python) on the package's closed loop.

numbalsoda integrates ``y' = f(t, y)`` given as a ``numba.cfunc`` of the C signature
``void(double t, double *y, double *dy, double *data)``. The closed loop here is the walk's own
swing phase (``hybridgait.sim.swing.Swing``, evaluated by ``integrator.rhs``): the cfunc carves
a Swing out of ``data`` at every call (``swing.swing_on``: the problem's rows, then the Swing's
scratch, statistics and an int64 block, all in one float64 buffer that lives as long as the
solver runs) and evaluates it, so numbalsoda and the package's methods evaluate the same
compiled arithmetic; carving the Swing adds a constant cost per call, which ``call_seconds``
measures against the package's own evaluation.

numbalsoda has no events: like Rodas4 in ``stiff.py`` it integrates each swing phase over a
given duration (the reference step time), from the reference post-impact state. Actuators
without limits and an ideal floor, as ``swing_kernels._swing`` (the other rows of that table).
"""

import time

import numpy as np
from numba import carray, cfunc, njit
from numbalsoda import lsoda, lsoda_sig

from hybridgait.control.outputs import OUTPUTS
from hybridgait.model.kernels import ROBOT
from hybridgait.sim.integrator import rhs
from hybridgait.sim.options import LIMITS
from hybridgait.sim.swing import GUARD, clear_swing, swing_buffer_sizes, swing_on
from swing_kernels import NO_LIMITS

# the cfunc's body is compiled without numba's runtime, as the integrator's loops are (with it,
# every view of the buffer pays reference counting: measured 7.9 us a call against 1.1 us for
# the evaluation itself); so are the views and the Swing it carves, by dispatchers of their own
# (one dispatcher must not serve both modes: ``hybridgait.layout``)
robot_views, outputs_views = ROBOT.borrowed_views, OUTPUTS.borrowed_views
guard_views, limits_views = GUARD.borrowed_views, LIMITS.borrowed_views
borrowed_swing_on = njit(_nrt=False)(swing_on.py_func)
borrowed_clear_swing = njit(_nrt=False)(clear_swing.py_func)


def closed_loop(problem):
    """``(cfunc, data, evaluations, evaluate)``: numbalsoda's right-hand side for ``problem``'s
    closed loop, the buffer to pass it as ``data``, a function reading the evaluations counted
    so far, and the cfunc's compiled body ``evaluate(t, y, dy, data)``."""
    c = problem.controller
    law = type(c).law
    plant, nominal, outputs, params, guard = problem.rows[:5]
    n, n_states, work_size = problem.n, problem.n_states, c.work_size
    floats, ints = swing_buffer_sizes(n, problem.plant.m, c.outputs.p, n_states, work_size, 1)
    parts = (plant, nominal, outputs, params, guard, NO_LIMITS, np.zeros(floats), np.zeros(ints))
    ends = np.cumsum([0] + [p.size for p in parts])
    e0, e1, e2, e3, e4, e5, e6, e7, size = (int(e) for e in ends)
    fall_height = problem.options.fall_hip_height
    nx = 2 * n + n_states

    @njit(_nrt=False)
    def swing(D):
        P, N, O = robot_views(D[e0:e1]), robot_views(D[e1:e2]), outputs_views(D[e2:e3])
        return borrowed_swing_on(P, N, O, guard_views(D[e4:e5]), limits_views(D[e5:e6]), law, D[e3:e4],
                                 work_size, n_states, fall_height, 0.0, 1, D[e6:e7], D[e7:size].view(np.int64))

    @njit(_nrt=False)
    def evaluate(t, y, dy, D):
        rhs(swing(D), t, y, dy)

    @njit(_nrt=False)
    def clear(D):
        borrowed_clear_swing(swing(D))

    @cfunc(lsoda_sig)
    def f(t, y, dy, data):
        evaluate(t, carray(y, (nx,)), carray(dy, (nx,)), carray(data, (size,)))

    data = np.concatenate(parts)
    clear(data)

    def evaluations():
        return int(data[e7:].view(np.int64)[-1])      # the Swing's counts[2]

    return f, data, evaluations, evaluate


def phases(loop, starts, durations, rtol, atol):
    """``(end states, evaluations)`` of LSODA over each phase's duration from each start, on
    ``loop = closed_loop(problem)`` (compiled once: each call of ``closed_loop`` compiles anew)."""
    f, data, evaluations, _ = loop
    before = evaluations()
    ends = np.empty_like(starts)
    for k, (x0, T) in enumerate(zip(starts, durations)):
        usol, ok = lsoda(f.address, np.ascontiguousarray(x0), np.array([0.0, T]), data=data, rtol=rtol, atol=atol,
                         mxstep=10 ** 6)
        ends[k] = usol[-1] if ok else np.nan
    return ends, evaluations() - before


@njit(_nrt=False)
def _call_loop(evaluate, y, dy, data, calls):
    acc = 0.0
    for _ in range(calls):
        y[0] += 1e-12
        evaluate(0.0, y, dy, data)
        acc += dy[4]
    return acc


def call_seconds(loop, x, calls):
    """Wall seconds of ``calls`` evaluations of the cfunc's body (the Swing carved, then
    evaluated) at about ``x``, in a compiled loop."""
    _, data, _, evaluate = loop
    y, dy = np.array(x, dtype=float), np.empty(len(x))
    _call_loop(evaluate, y, dy, data, 1)
    t = time.perf_counter()
    _call_loop(evaluate, y, dy, data, calls)
    return time.perf_counter() - t


def phase_rows(problem, tight, x0, targets, tolerances):
    """``run.py``'s rows: for each target phase error, the loosest ``rtol`` (``atol = rtol / 10``)
    at which LSODA meets it over the reference phases, against the faster compiled method on
    the same phases (``swing_kernels.phases``, events on); best of 3 runs each."""
    from accuracy import timed
    from scenario import options, reference_phases
    from swing_kernels import RHS, kernel_seconds, phases as compiled_phases

    starts, durations, goal = reference_phases(tight, x0)
    loop = closed_loop(problem)
    calls = 10 ** 5
    kernel_seconds(problem, starts[1], RHS, 10)
    body = min(call_seconds(loop, starts[1], calls) for _ in range(3)) / calls
    own = min(kernel_seconds(problem, starts[1], RHS, calls) for _ in range(3)) / calls

    def lsoda_at(rtol):
        return phases(loop, starts, durations, rtol, rtol / 10)

    def compiled_at(method, rtol):
        ends, _, _, evals = compiled_phases(problem.replace(options=options(rtol, method)), starts, durations)
        return ends, evals

    def loosest(run):
        found = {}
        for rtol in tolerances:
            run(rtol)                                           # warm-up (compiles once)
            seconds, (ends, evals) = timed(lambda: run(rtol), 3)
            err = float(np.max(np.abs(ends - goal)))
            for target in targets:
                if target not in found and err <= target:
                    found[target] = (rtol, err, evals, seconds)
            if len(found) == len(targets):
                break
        return found

    lsoda_found = loosest(lsoda_at)
    compiled = {m: loosest(lambda rtol, m=m: compiled_at(m, rtol)) for m in ("dopri5", "bdf")}
    rows = []
    for target in targets:
        label = f"5. 30 swing phases over the reference step times (no events), phase error <= {target:.0e}"
        if target not in lsoda_found:
            rows.append((label, "", f"numbalsoda LSODA: not reached by rtol {tolerances[-1]:.0e}", None))
            continue
        m = min((m for m in compiled if target in compiled[m]), key=lambda m: compiled[m][target][3])
        r0, e0, n0, s0 = compiled[m][target]
        r1, e1, n1, s1 = lsoda_found[target]
        rows.append((label, f"{s0 * 1e3:.1f} ms ({m}, rtol {r0:.0e}, err {e0:.1e}, {n0} evaluations)",
                     f"numbalsoda LSODA: {s1 * 1e3:.1f} ms (rtol {r1:.0e}, err {e1:.1e}, {n1} evaluations)",
                     s1 / s0))
    rows.append(("   the closed loop's evaluation: the package's, and numbalsoda's call (the Swing carved from "
                 "its data, then evaluated)", f"{own * 1e9:.0f} ns", f"{body * 1e9:.0f} ns", body / own))
    return rows
