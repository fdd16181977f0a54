"""``hybridgait reproduce``: run every simulation figure of the paper, write our version of
each and the reproduction report; finished parts are cached in ``OUT/data``."""

import sys
import time
from pathlib import Path

from ..analysis.reproduce import reproduce


def register(sub):
    p = sub.add_parser("reproduce", help="reproduce the paper's Figs. 2-6 and claims, write REPRODUCTION.md")
    p.add_argument("--out", type=Path, default=Path("out"), help="output folder (default: out)")
    p.add_argument("--jobs", type=int, help="worker processes (default: min(4, CPUs))")
    p.add_argument("--monte-carlo", type=int, default=400, help="random robots for the 50%% study (default 400)")
    p.add_argument("--seed", type=int, default=20260, help="seed of the random robots")
    p.add_argument("--slope-min", type=int, default=-30, help="lowest true slope of the range scans, deg (default -30)")
    p.add_argument("--slope-max", type=int, default=50, help="highest true slope of the range scans, deg (default 50)")
    p.add_argument("--fig2-steps", type=int, default=20, help="steps of the Fig. 2 walks (default 20, as in the paper)")
    p.set_defaults(run=run)


def run(args):
    start = time.monotonic()

    def progress(msg):
        print(f"[{time.monotonic() - start:7.1f} s] {msg}", file=sys.stderr, flush=True)

    report = reproduce(args.out, progress=progress, jobs=args.jobs, monte_carlo=args.monte_carlo, seed=args.seed,
                       slope_min=args.slope_min, slope_max=args.slope_max, fig2_steps=args.fig2_steps)
    print(f"wrote {report}")
    return 0
