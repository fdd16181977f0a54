"""Peak resident memory of a batch of 100,000 walkers returning per-walker summaries.

    python benchmarks/memory.py [--walkers 100000] [--steps 2] [--api packed|tuples]

``packed`` calls ``walk_batch_packed`` with one shared plant and controller row and one
initial state per walker; ``tuples`` calls ``walk_batch`` with one ``(plant, controller, q0,
dq0)`` tuple per walker (rows packed per walker). The summaries are of fixed size, so the
memory does not grow with the number of steps; ``--steps`` only sets the run time. Prints
the process's peak resident set size (``resource.getrusage``), which ``/usr/bin/time -v``
confirms from outside.
"""

import argparse
import resource
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from run import perturbed_walkers  # noqa: E402

from hybridgait import SimulationOptions  # noqa: E402
from hybridgait.sim import walk_batch, walk_batch_packed  # noqa: E402
from hybridgait.sim.compiled import initial_state  # noqa: E402
from hybridgait.sim.packing import pack_controller, pack_plant  # noqa: E402


def peak_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--walkers", type=int, default=100_000)
    parser.add_argument("--steps", type=int, default=2)
    parser.add_argument("--api", choices=("packed", "tuples"), default="packed")
    args = parser.parse_args()
    options = SimulationOptions(rtol=1e-7, atol=1e-8)
    walkers, switch = perturbed_walkers(4)
    walk_batch(walkers, switch, args.steps, options=options)   # load the compiled code first
    print(f"after warm-up: {peak_mib():.0f} MiB")
    walkers, switch = perturbed_walkers(args.walkers)
    t = time.perf_counter()
    if args.api == "packed":
        plant, controller = walkers[0][:2]
        x0 = np.array([initial_state(controller, q, dq) for _, _, q, dq in walkers])
        del walkers
        result = walk_batch_packed(pack_plant(plant), pack_controller(controller), x0, args.steps, switch,
                                   options=options)
    else:
        result = walk_batch(walkers, switch, args.steps, options=options)
    seconds = time.perf_counter() - t
    names, counts = np.unique(result.outcome_names, return_counts=True)
    outcomes = ", ".join(f"{name} {count}" for name, count in zip(names, counts))
    print(f"{args.walkers} walkers x {args.steps} steps ({args.api}): {seconds:.1f} s, outcomes: {outcomes}; "
          f"peak resident {peak_mib():.0f} MiB")


if __name__ == "__main__":
    main()
