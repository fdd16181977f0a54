"""Explicit or stiff? The work each method needs for the same accuracy.

    python benchmarks/stiff.py [--compiled-only]

Part 1, compiled, all on the same closed-loop kernel: Dopri5 (the default) and BDF
(``method="bdf"``) as a walk integrates a swing phase (events on, located on each method's
dense output), and Rodas4 (``rodas4.py``, a stiffly accurate, L-stable Rosenbrock method) over
a fixed interval; each of the 30 phases of the Fig. 4 walk starts from the reference
post-impact state and ends at the switching surface or the reference step time; error: the
largest deviation from the reference pre-impact states. Part 2, SciPy's methods on the full
walk with events (below).

Part 2. The closed loop has a fast pole near ``-K_d = -1250 1/s``: an explicit method's step is
bounded by its stability region (Dopri5: ``|h lambda| <~ 3.3``, ``h <~ 2.6 ms``) wherever the
accuracy would allow more. This counts, for SciPy's explicit (RK45, DOP853), stiffly accurate
implicit (Radau IIA, order 5), BDF and LSODA (Adams/BDF switching) methods driving the same
walk, the work needed to bring the error below each target (``accuracy.py``): evaluations
of ``f`` including the finite-difference Jacobians (``nfev + n_x njev`` for Radau and BDF;
LSODA's ``nfev`` counts its own), and LU factorizations. SciPy's RK45 is the algorithm of
the compiled path (Dormand-Prince 5(4), same controller), so its count is the compiled
path's up to rejected-step details.
"""

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parent))

from accuracy import TOLERANCES, walk_error  # noqa: E402
from run import TARGETS, options, pre_states  # noqa: E402
from scenario import STEPS, paper_fig4  # noqa: E402
from scipy_walk import scipy_walk  # noqa: E402

from rodas4 import A as RODAS_A, C as RODAS_C, rodas4_interval  # noqa: E402

from hybridgait.sim import walk_compiled  # noqa: E402
from hybridgait.sim.closed_loop_nb import new_work  # noqa: E402
from hybridgait.sim.compiled import tableau_arrays  # noqa: E402
from hybridgait.sim.bdf_nb import integrate_swing_bdf  # noqa: E402
from hybridgait.sim.packing import (controller_views, options_views, pack_controller, pack_options,  # noqa: E402
                                    pack_plant, plant_views)
from hybridgait.sim.rk_nb import integrate_swing  # noqa: E402
from hybridgait.sim.tableau import DOPRI5  # noqa: E402

METHODS = ("RK45", "DOP853", "Radau", "BDF", "LSODA")


@njit(cache=True)
def phases(method, plant_row, controller_row, option_rows, switch, starts, tab_C, tab_A, tab_B, tab_E, tab_P,
           error_order, rodas_A, rodas_C, reuse):
    """End states of every phase and the f evaluations: 0 Dopri5, 1 BDF (both as in a walk, events on,
    stopping at the switching surface or the phase's reference duration), 2 Rodas4 (fixed interval)."""
    P, C = plant_views(plant_row), controller_views(controller_row)
    ws = new_work(P, C)
    ends = np.empty_like(starts)
    peak, tail, samples = np.empty(P.m), np.zeros(2), np.empty((0, 1))
    for k in range(starts.shape[0]):
        O = options_views(option_rows[k])
        if method == 0:
            integrate_swing(P, C, O, switch, tab_C, tab_A, tab_B, tab_E, tab_P, error_order, starts[k], ws, ends[k],
                            peak, samples, 0, 0.0, tail)
        elif method == 1:
            integrate_swing_bdf(P, C, O, switch, starts[k], ws, ends[k], peak, samples, 0, 0.0, tail)
        else:
            ends[k] = rodas4_interval(P, C, ws, starts[k], O.max_step_time, O.rtol, O.atol, rodas_A, rodas_C, reuse)
    return ends, ws.evaluations[0]


def compiled_comparison(walker, tight, x0):
    plant, controller, switch = walker[:3]
    starts = np.array([x0] + [np.concatenate((s.post_q, s.post_dq, s.post_z)) for s in tight.steps[:-1]])
    durations = tight.step_times()
    targets = np.array(pre_states(tight))
    tab = tableau_arrays(DOPRI5)
    rows = pack_plant(plant), pack_controller(controller)

    def run(method, rtol, reuse):
        option_rows = np.array([pack_options(dataclasses.replace(options(rtol), max_step_time=T)) for T in durations])
        return phases(method, *rows, option_rows, switch, starts, *tab, RODAS_A, RODAS_C, reuse)

    print("| method | rtol | error | f evaluations | time |")
    print("|---|---|---|---|---|")
    for method, reuse, name in ((0, 1, "Dopri5"), (1, 1, "BDF (NDF, orders 1-5)"), (2, 1, "Rodas4"),
                                (2, 10, "Rodas4, Jacobian kept 10 steps")):
        run(method, 1e-6, reuse)
        for rtol in TOLERANCES[:-2]:
            seconds = np.inf
            for _ in range(3):
                t = time.perf_counter()
                ends, evals = run(method, rtol, reuse)
                seconds = min(seconds, time.perf_counter() - t)
            print(f"| {name} | {rtol:.0e} | {np.max(np.abs(ends - targets)):.1e} | {evals} | "
                  f"{seconds * 1e3:.1f} ms |", flush=True)


def main():
    plant, controller, switch, q0, dq0 = walker = paper_fig4()
    tight = walk_compiled(*walker, STEPS, options=options(1e-13))
    reference = (tight.step_times(), np.array(pre_states(tight)))
    x0 = np.concatenate((q0, dq0, controller.initial_states()))
    compiled_comparison(walker, tight, x0)
    if "--compiled-only" in sys.argv:
        return
    print()
    print("| method | target | rtol | error | f evaluations | Jacobians | LU |")
    print("|---|---|---|---|---|---|---|")
    for method in METHODS:
        met = set()
        for rtol in TOLERANCES[1:]:
            times, states, work = scipy_walk(plant, controller, switch, x0, STEPS, method, rtol, rtol / 10)
            err = walk_error(times, states, reference)
            evals = work["nfev"] + (x0.size * work["njev"] if method in ("Radau", "BDF") else 0)
            for target in TARGETS:
                if target not in met and err <= target:
                    met.add(target)
                    print(f"| {method} | {target:.0e} | {rtol:.0e} | {err:.1e} | {evals} | {work['njev']} | "
                          f"{work['nlu']} |", flush=True)
            if len(met) == len(TARGETS) or rtol < 1e-10:
                break


if __name__ == "__main__":
    main()
