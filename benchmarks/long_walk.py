"""Time and peak resident memory of one long walk: ``hybridgait simulate paper-fig4 --steps N``
(the step table printed, no trajectory kept), as a user runs it, from a warm cache.

    python benchmarks/long_walk.py [--steps 100000] [--against OTHER_PYTHON]

``--against``: the interpreter of another installation (an earlier checkout's virtual
environment, say) to run the same command with, alternately, for a ratio measured in one run.
Each command runs once with ``--steps 2`` first (to fill its compiled cache), then
``--repeat`` times; the table gives the fastest run and its peak resident set size
(``resource.getrusage(RUSAGE_CHILDREN)`` of a fresh child each time, as ``/usr/bin/time -v`` reports).
"""

import argparse
import subprocess
import sys


def run(python, steps):
    """Seconds and peak resident MiB of one ``simulate`` of ``steps`` steps, in a child process."""
    code = ("import resource, subprocess, sys, time\n"
            "t = time.perf_counter()\n"
            f"subprocess.run([{python!r}, '-m', 'hybridgait', 'simulate', 'paper-fig4', '--steps', '{steps}'], "
            "stdout=subprocess.DEVNULL, check=True)\n"
            "print(time.perf_counter() - t, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)\n")
    seconds, mib = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                  check=True).stdout.split()
    return float(seconds), float(mib)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--against", metavar="PYTHON", help="another installation's interpreter")
    args = parser.parse_args()
    pythons = {"this checkout": sys.executable, **({"--against": args.against} if args.against else {})}
    for python in pythons.values():
        run(python, 2)
    best = {name: (float("inf"), 0.0) for name in pythons}
    for _ in range(args.repeat):
        for name, python in pythons.items():
            best[name] = min(best[name], run(python, args.steps))
    print(f"hybridgait simulate paper-fig4 --steps {args.steps} (best of {args.repeat}):")
    for name, (seconds, mib) in best.items():
        print(f"  {name:14s} {seconds:7.1f} s  {seconds / args.steps * 1e6:5.0f} us a step  {mib:5.0f} MiB peak")
    if args.against:
        print(f"  ratio (--against / this checkout): {best['--against'][0] / best['this checkout'][0]:.2f}x time, "
              f"{best['--against'][1] / best['this checkout'][1]:.2f}x memory")


if __name__ == "__main__":
    main()
