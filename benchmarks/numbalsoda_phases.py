"""numbalsoda's LSODA (compiled C++, called from Python) on the package's closed loop.

numbalsoda integrates ``y' = f(t, y)`` given as a ``numba.cfunc`` of the C signature
``void(double t, double *y, double *dy, double *data)``. The closed loop here is the walk's own
swing phase (its ``system.System`` and the kernel ``swing_rhs``): the cfunc rebuilds the system
out of ``data`` at every call (the problem's data row, then the walker's scratch and its int64
block, all in one float64 buffer that lives as long as the solver runs) and evaluates it, so
numbalsoda and the package's methods evaluate the same compiled arithmetic; rebuilding the
system adds a constant cost per call, which ``call_seconds`` measures against the package's
own evaluation.

numbalsoda has no events: like Rodas4 in ``stiff.py`` it integrates each swing phase over a
given duration (the reference step time), from the reference post-impact state, with the
problem's own limits (none, for the benchmark's walker).
"""

import time

import numpy as np
from numba import carray, cfunc, njit
from numbalsoda import lsoda, lsoda_sig

from hybridgait.sim.problem import SWING_HOOKS
from hybridgait.sim.system import System
from hybridgait.views import vector_view

RHS = SWING_HOOKS.rhs


def closed_loop(problem):
    """``(cfunc, data, evaluations, evaluate)``: numbalsoda's right-hand side for ``problem``'s
    closed loop, the buffer to pass it as ``data``, a function reading the evaluations counted
    so far, and the cfunc's compiled body ``evaluate(t, y, dy, data)``. (The law and the right-hand
    side are compiled into the cfunc as addresses: it is compiled anew in each process.)"""
    law, ground = problem.law, problem.system().ground
    work, ints = problem.scratch()
    nd, nw, ni = problem.data.size, work.size, ints.size
    nx = problem.nx
    size = nd + nw + ni

    @njit(_nrt=False)
    def evaluate(t, y, dy, D):
        system = System(vector_view(D, 0, nd), vector_view(D, nd, nw), vector_view(D, nd + nw, ni).view(np.int64),
                        law, ground)
        RHS(system, t, y, dy)

    @cfunc(lsoda_sig)
    def f(t, y, dy, data):
        evaluate(t, carray(y, (nx,)), carray(dy, (nx,)), carray(data, (size,)))

    data = np.concatenate((problem.data, work, ints.view(np.float64)))

    def evaluations():
        return int(data[nd + nw:].view(np.int64)[2])      # the system's ints[2]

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
    """Wall seconds of ``calls`` evaluations of the cfunc's body (the system rebuilt, then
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
    from swing_kernels import GENERIC, kernel_seconds, phases as compiled_phases

    starts, durations, goal = reference_phases(tight, x0)
    loop = closed_loop(problem)
    calls = 10 ** 5
    kernel_seconds(problem, starts[1], GENERIC, 10)          # the cfunc's closed loop is the generic one
    body = min(call_seconds(loop, starts[1], calls) for _ in range(3)) / calls
    own = min(kernel_seconds(problem, starts[1], GENERIC, calls) for _ in range(3)) / calls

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
    rows.append(("   the closed loop's evaluation: the package's, and numbalsoda's call (the system rebuilt from "
                 "its data, then evaluated)", f"{own * 1e9:.0f} ns", f"{body * 1e9:.0f} ns", body / own))
    return rows
