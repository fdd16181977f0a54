"""Explicit or stiff? The work each method needs for the same accuracy.

    python benchmarks/stiff.py [--compiled-only]

Part 1, compiled: Dopri5 (the compiled path's stepping) against Rodas4 (``rodas4.py``, a
stiffly accurate, L-stable Rosenbrock method), both in numba on the same closed-loop kernel,
integrating each of the 30 swing phases of the Fig. 4 walk from the reference post-impact
state over the reference step time; error: the largest deviation from the reference
pre-impact states. Part 2, SciPy's methods on the full walk with events (below).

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

from bdf import bdf_interval  # noqa: E402
from rodas4 import A as RODAS_A, C as RODAS_C, dopri5_interval, rodas4_interval  # noqa: E402

from hybridgait.sim import walk_compiled  # noqa: E402
from hybridgait.sim.closed_loop_nb import new_work  # noqa: E402
from hybridgait.sim.compiled import tableau_arrays  # noqa: E402
from hybridgait.sim.packing import controller_views, pack_controller, pack_plant, plant_views  # noqa: E402
from hybridgait.sim.tableau import DOPRI5  # noqa: E402

METHODS = ("RK45", "DOP853", "Radau", "BDF", "LSODA")


@njit(cache=True)
def phases(method, plant_row, controller_row, starts, durations, rtol, tab_C, tab_A, tab_B, tab_E, error_order,
           rodas_A, rodas_C, reuse):
    """End states of every phase and the total f evaluations, by Dopri5 (0), Rodas4 (1) or BDF (2)."""
    P, C = plant_views(plant_row), controller_views(controller_row)
    ws = new_work(P, C)
    ends = np.empty_like(starts)
    total = 0
    for k in range(starts.shape[0]):
        if method == 0:
            y, evals = dopri5_interval(P, C, ws, starts[k], durations[k], rtol, rtol / 10, tab_C, tab_A, tab_B,
                                       tab_E, error_order)
        elif method == 2:
            y, evals = bdf_interval(P, C, ws, starts[k], durations[k], rtol, rtol / 10)
        else:
            y, evals = rodas4_interval(P, C, ws, starts[k], durations[k], rtol, rtol / 10, rodas_A, rodas_C, reuse)
        ends[k] = y
        total += evals
    return ends, total


def compiled_comparison(walker, tight, x0):
    plant, controller = walker[:2]
    starts = np.array([x0] + [np.concatenate((s.post_q, s.post_dq, s.post_z)) for s in tight.steps[:-1]])
    durations = tight.step_times()
    targets = np.array(pre_states(tight))
    tab = tableau_arrays(DOPRI5)
    args = (pack_plant(plant), pack_controller(controller), starts, durations)
    print("| method | rtol | error | f evaluations | time |")
    print("|---|---|---|---|---|")
    for method, reuse, name in ((0, 1, "Dopri5"), (1, 1, "Rodas4"), (1, 10, "Rodas4, Jacobian kept 10 steps"),
                                (2, 1, "BDF (NDF, orders 1-5)")):
        phases(method, *args, 1e-6, *tab[:4], tab[5], RODAS_A, RODAS_C, reuse)
        for rtol in TOLERANCES[:-2]:
            seconds = np.inf
            for _ in range(3):
                t = time.perf_counter()
                ends, evals = phases(method, *args, rtol, *tab[:4], tab[5], RODAS_A, RODAS_C, reuse)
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
