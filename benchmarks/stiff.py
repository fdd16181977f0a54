"""Explicit or stiff? Right-hand-side evaluations each method needs for the same accuracy.

    python benchmarks/stiff.py

The closed loop has a fast pole near ``-K_d = -1250 1/s``: an explicit method's step is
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
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from accuracy import TOLERANCES, walk_error  # noqa: E402
from run import TARGETS, options, pre_states  # noqa: E402
from scenario import STEPS, paper_fig4  # noqa: E402
from scipy_walk import scipy_walk  # noqa: E402

from hybridgait.sim import walk_compiled  # noqa: E402

METHODS = ("RK45", "DOP853", "Radau", "BDF", "LSODA")


def main():
    plant, controller, switch, q0, dq0 = walker = paper_fig4()
    tight = walk_compiled(*walker, STEPS, options=options(1e-13))
    reference = (tight.step_times(), np.array(pre_states(tight)))
    x0 = np.concatenate((q0, dq0, controller.initial_states()))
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
