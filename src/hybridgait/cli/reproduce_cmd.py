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
    p.add_argument("--monte-carlo", type=int, default=40, help="random robots for the 50%% study (default 40)")
    p.add_argument("--seed", type=int, default=20260, help="seed of the random robots")
    p.set_defaults(run=run)


def run(args):
    start = time.monotonic()

    def progress(msg):
        print(f"[{time.monotonic() - start:7.1f} s] {msg}", file=sys.stderr, flush=True)

    report = reproduce(args.out, progress=progress, jobs=args.jobs, monte_carlo=args.monte_carlo, seed=args.seed)
    print(f"wrote {report}")
    return 0
