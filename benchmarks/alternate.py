"""Row 1's walks timed in processes of two installations in turn, for a ratio on a machine whose
speed moves between runs (a shared one: this one's ran at two speeds about 1.8x apart).

    python benchmarks/alternate.py --against OTHER_PYTHON [--rounds 11]

Each round starts one process of this checkout and one of ``--against`` (an earlier checkout's
virtual environment, say), one after the other; each process walks ``paper-fig4`` 30 steps
(``hybridgait.simulate``, no samples) once to load its kernels and then 15 times for each of
BDF at ``rtol`` 1e-8 and Dopri5 at 1e-6 and 1e-8 (``atol = rtol / 10``: the methods and
tolerances of row 1), and prints its best. The table gives each installation's best over the
rounds and every round's, so that a stretch of the slow speed shows as such.
"""

import argparse
import subprocess
import sys

WALKS = (("bdf", 1e-8), ("dopri5", 1e-6), ("dopri5", 1e-8))

TIMING = f"""
import time, hybridgait as hg
base = hg.load_scenario("paper-fig4")
for method, rtol in {WALKS!r}:
    s = base.with_overrides({{"simulation.method": method, "simulation.rtol": rtol,
                              "simulation.atol": rtol / 10, "simulation.sample_dt": "none"}})
    hg.simulate(s, steps=30)
    best = float("inf")
    for _ in range(15):
        t = time.perf_counter()
        hg.simulate(s, steps=30)
        best = min(best, time.perf_counter() - t)
    print(best)
"""


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--against", metavar="PYTHON", required=True, help="another installation's interpreter")
    parser.add_argument("--rounds", type=int, default=11)
    args = parser.parse_args()
    pythons = {"this checkout": sys.executable, "--against": args.against}
    rounds = {name: [] for name in pythons}
    for _ in range(args.rounds):
        for name, python in pythons.items():
            out = subprocess.run([python, "-c", TIMING], capture_output=True, text=True, check=True).stdout
            rounds[name].append([float(v) * 1e3 for v in out.split()])
    labels = [f"{method} {rtol:g}" for method, rtol in WALKS]
    print(f"paper-fig4, 30 steps, ms (best of 15 walks a process; {args.rounds} rounds):")
    for name, runs in rounds.items():
        best = [min(r[i] for r in runs) for i in range(len(WALKS))]
        print(f"  {name:14s} best " + ", ".join(f"{label} {b:.1f}" for label, b in zip(labels, best)))
        print(f"  {'':14s} each round's {labels[0]}: " + " ".join(f"{r[0]:.0f}" for r in runs))


if __name__ == "__main__":
    main()
