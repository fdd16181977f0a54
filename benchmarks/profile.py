"""Where the compiled walk's time goes: the cost of each kernel, times how often a walk calls it.

    python benchmarks/profile.py

Times each compiled kernel in a tight numba loop (nanoseconds per call) and counts the
Dormand-Prince steps of the Fig. 4 walk (with the plain path's stepper, which the compiled
path mirrors), then splits one walk's measured time into right-hand-side evaluations
(controller, plant), impacts and the rest (stepping, error norm, events, dense output).
"""

import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parent))

from run import options  # noqa: E402
from scenario import STEPS, paper_fig4  # noqa: E402

from hybridgait.sim import rk, walk, walk_compiled  # noqa: E402
from hybridgait.sim.closed_loop_nb import closed_loop_rhs, new_work, torque_into  # noqa: E402
from hybridgait.sim.impact_nb import impact_into  # noqa: E402
from hybridgait.sim.packing import controller_views, pack_controller, pack_plant, plant_views  # noqa: E402

CALLS = 200_000


@njit
def _loop(kernel, plant_row, controller_row, x, calls):
    """``calls`` evaluations of kernel 0 (closed-loop RHS), 1 (torque alone) or 2 (impact map)."""
    P, C = plant_views(plant_row), controller_views(controller_row)
    ws = new_work(P, C)
    n = P.n
    out, u = np.empty(x.size), np.empty(P.m)
    q_plus, dq_plus, impulse = np.empty(n), np.empty(n), np.empty(2)
    acc = 0.0
    for i in range(calls):
        x[0] += 1e-12
        if kernel == 0:
            closed_loop_rhs(P, C, x, out, ws)
            acc += out[4]
        elif kernel == 1:
            torque_into(C, x[:n], x[n:2 * n], x[2 * n:], ws, u)
            acc += u[0]
        else:
            acc += impact_into(P, x[:n], x[n:2 * n], q_plus, dq_plus, impulse)
    return acc


def kernel_ns(kernel, plant_row, controller_row, x):
    _loop(kernel, plant_row, controller_row, x.copy(), 10)
    best = np.inf
    for _ in range(7):
        t = time.perf_counter()
        _loop(kernel, plant_row, controller_row, x.copy(), CALLS)
        best = min(best, time.perf_counter() - t)
    return best / CALLS * 1e9


def count_steps(walker, rtol):
    counted = {"steps": 0}
    original = rk.rk_step

    def counting(*args):
        counted["steps"] += 1
        return original(*args)

    rk.rk_step = counting
    try:
        walk(*walker, STEPS, options=options(rtol))
    finally:
        rk.rk_step = original
    return counted["steps"]


def main():
    walker = plant, controller, switch, q0, dq0 = paper_fig4()
    x = np.concatenate((q0, dq0, controller.initial_states()))
    pr, cr = pack_plant(plant), pack_controller(controller)
    rhs_ns, torque_ns, impact_ns = (kernel_ns(k, pr, cr, x) for k in range(3))
    print(f"closed-loop RHS {rhs_ns:.0f} ns (controller torque {torque_ns:.0f} ns, plant {rhs_ns - torque_ns:.0f} ns); "
          f"impact map {impact_ns:.0f} ns")
    for rtol in (1e-6, 1e-9):
        walk_compiled(*walker, STEPS, options=options(rtol))
        wall = min(_timed_walk(walker, rtol) for _ in range(5))
        steps = count_steps(walker, rtol)
        evals = 6 * steps + 2 * STEPS           # 6 new stages per step (FSAL), start of each phase
        rhs = evals * rhs_ns * 1e-9
        imp = STEPS * impact_ns * 1e-9
        print(f"rtol {rtol:.0e}: walk {wall * 1e3:.1f} ms, {steps} Dopri5 steps ({wall / steps * 1e6:.2f} us each), "
              f"{evals} RHS evaluations = {rhs / wall:.0%} of the time "
              f"(controller {evals * torque_ns * 1e-9 / wall:.0%}, "
              f"plant {evals * (rhs_ns - torque_ns) * 1e-9 / wall:.0%}), "
              f"impacts {imp / wall:.1%}, the rest (stepping, error norm, events, dense output, records) "
              f"{1 - (rhs + imp) / wall:.0%}")


def _timed_walk(walker, rtol):
    t = time.perf_counter()
    walk_compiled(*walker, STEPS, options=options(rtol))
    return time.perf_counter() - t


if __name__ == "__main__":
    main()
