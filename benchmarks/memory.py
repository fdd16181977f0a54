"""Peak resident memory of a batch of 100,000 walkers returning per-walker summaries.

    python benchmarks/memory.py [--walkers 100000] [--steps 2] [--api rows|tuples]

``rows`` calls ``walk_batch_rows`` with the problem's rows (one shared plant, nominal model,
outputs, controller parameters, guard and limits row) and one initial state per walker;
``tuples`` calls ``walk_batch`` with one ``(problem, q0, dq0)`` tuple per walker (all sharing
one problem object; the batch stacks its rows once per walker). The summaries are of fixed
size, so the memory does not grow with the number of steps; ``--steps`` only sets the run
time. Prints the process's peak resident set size (``resource.getrusage``), which
``/usr/bin/time -v`` confirms from outside. (``--api packed``, the old name, is ``rows``:
``walk_batch_rows`` is what ``walk_batch_packed`` was.)
"""

import argparse
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from run import perturbed_walkers  # noqa: E402
from scenario import paper_fig4  # noqa: E402

from hybridgait import SimulationOptions  # noqa: E402
from hybridgait.sim.batch import walk_batch, walk_batch_rows  # noqa: E402


def peak_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--walkers", type=int, default=100_000)
    parser.add_argument("--steps", type=int, default=2)
    parser.add_argument("--api", choices=("rows", "packed", "tuples"), default="rows",
                        help="packed: the old name of rows")
    args = parser.parse_args()
    problem = paper_fig4()[0].replace(options=SimulationOptions(rtol=1e-7, atol=1e-8))
    t = time.perf_counter()
    walk_batch(perturbed_walkers(4, problem), args.steps)   # load the compiled code first (walk_batch_rows' too)
    warm_up = time.perf_counter() - t
    print(f"after warm-up: {peak_mib():.0f} MiB" + (f" (the warm-up took {warm_up:.0f} s: it compiled, and the peak "
                                                      "includes the compiler's memory; run again with the cache filled)"
                                                      if warm_up > 5 else ""))
    walkers = perturbed_walkers(args.walkers, problem)
    t = time.perf_counter()
    if args.api in ("rows", "packed"):
        x0 = np.array([problem.initial_state(q, dq) for _, q, dq in walkers])
        del walkers
        result = walk_batch_rows(problem, x0, args.steps)
    else:
        result = walk_batch(walkers, args.steps)
    seconds = time.perf_counter() - t
    names, counts = np.unique(result.outcome_names, return_counts=True)
    outcomes = ", ".join(f"{name} {count}" for name, count in zip(names, counts))
    print(f"{args.walkers} walkers x {args.steps} steps ({args.api}): {seconds:.1f} s, outcomes: {outcomes}; "
          f"peak resident {peak_mib():.0f} MiB")


if __name__ == "__main__":
    main()
