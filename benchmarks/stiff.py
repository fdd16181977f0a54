"""Explicit or stiff? The work each method needs for the same accuracy.

    python benchmarks/stiff.py [--compiled-only]

Part 1, compiled, all on the same closed-loop kernel (the walk's system, ``swing_kernels``):
Dopri5 (the default) and BDF (``method="bdf"``) as a walk integrates a swing phase
(``integrator.integrate``, events on, located on each method's dense output), and Rodas4
(``rodas4.py``, a stiffly accurate, L-stable Rosenbrock method) over a fixed interval, and the
Rosenbrock-W method ROS34PW2 (``rosenbrock_w.py``) with events like Dopri5 and BDF; each of
the 30 phases of the Fig. 4 walk starts from the reference post-impact state and ends at the
switching surface or the reference step time; error: the largest deviation from the reference
pre-impact states. Part 2, SciPy's methods on the full walk with events (below).

Part 2. The closed loop has a fast pole near ``-K_d = -1250 1/s``: an explicit method's step is
bounded by its stability region (Dopri5: ``|h lambda| <~ 3.3``, ``h <~ 2.6 ms``) wherever the
accuracy would allow more. This counts, for SciPy's explicit (RK45, DOP853), stiffly accurate
implicit (Radau IIA, order 5), BDF and LSODA (Adams/BDF switching) methods driving the same
walk (the NumPy walker of ``numpy_walker.py``), the work needed to bring the error below each
target (``accuracy.py``): evaluations of ``f`` including the finite-difference Jacobians
(``nfev + n_x njev`` for Radau and BDF; LSODA's ``nfev`` counts its own), and LU
factorizations. SciPy's RK45 is the algorithm of the compiled path (Dormand-Prince 5(4), same
controller), so its count is the compiled path's up to rejected-step details.
"""

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from accuracy import TOLERANCES, walk_error  # noqa: E402
from rosenbrock_w import ROS34PW2, rosenbrock_w  # noqa: E402
from run import TARGETS  # noqa: E402
from scenario import STEPS, options, paper_fig4, pre_states, reference_phases  # noqa: E402
from scipy_walk import scipy_walk  # noqa: E402
from swing_kernels import phases  # noqa: E402

from hybridgait import walk  # noqa: E402

METHODS = ("RK45", "DOP853", "Radau", "BDF", "LSODA")


def compiled_comparison(problem, tight, x0):
    """Every phase of the walk from the reference post-impact state, up to the switching surface
    or the reference step time (``swing_kernels.phases``: the walk's system and integrator)."""
    starts, durations, targets = reference_phases(tight, x0)

    def run(method, rtol, rodas, reuse):
        other = None
        if method == "ros34pw2":
            method, other = "dopri5", rosenbrock_w(**ROS34PW2, jacobian_steps=reuse)
        ends, _, _, evals = phases(problem.replace(options=options(rtol, method)), starts, durations, rodas, reuse,
                                   other)
        return ends, evals

    print("| method | rtol | error | f evaluations | time |")
    print("|---|---|---|---|---|")
    for method, rodas, reuse, name in (("dopri5", False, 1, "Dopri5"), ("bdf", False, 1, "BDF (NDF, orders 1-5)"),
                                       ("dopri5", True, 1, "Rodas4"),
                                       ("dopri5", True, 10, "Rodas4, Jacobian kept 10 steps"),
                                       ("ros34pw2", False, 10, "ROS34PW2 (W-method), Jacobian kept 10 steps"),
                                       ("exponential", False, 1, "exponential (sim.exponential)")):
        run(method, 1e-6, rodas, reuse)
        for rtol in TOLERANCES[:-2]:
            seconds = np.inf
            for _ in range(3):
                t = time.perf_counter()
                ends, evals = run(method, rtol, rodas, reuse)
                seconds = min(seconds, time.perf_counter() - t)
            print(f"| {name} | {rtol:.0e} | {np.max(np.abs(ends - targets)):.1e} | {evals} | "
                  f"{seconds * 1e3:.1f} ms |", flush=True)


def main():
    problem, q0, dq0 = paper_fig4()
    tight = walk(problem.replace(options=options(1e-13)), q0, dq0, STEPS)
    reference = (tight.step_times(), np.array(pre_states(tight)))
    x0 = problem.initial_state(q0, dq0)
    compiled_comparison(problem, tight, x0)
    if "--compiled-only" in sys.argv:
        return
    print()
    print("| method | target | rtol | error | f evaluations | Jacobians | LU |")
    print("|---|---|---|---|---|---|---|")
    for method in METHODS:
        met = set()
        for rtol in TOLERANCES[1:]:
            times, states, work = scipy_walk(problem, x0, STEPS, method, rtol, rtol / 10)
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
