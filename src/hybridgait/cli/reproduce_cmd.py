"""``hybridgait reproduce``: run every simulation figure of the paper, write our version of
each and the reproduction report; finished parts are cached in ``OUT/data``."""

import sys
import time
from pathlib import Path

from ..scenarios import load_scenario
from ..sim.batch import batch_kernel
from ..sim.options import MAX_STEPS
from ..sim.vector_field import KERNELS as VECTOR_FIELD_KERNELS
from .common import add_command, compile_first, fail, first_error, out_of_range, unusable_folder

MAX_SLOPE_DEG = 60   # as terrain.slope_deg
MAX_JOBS = 64
MAX_MONTE_CARLO = 100_000


def register(sub):
    p = add_command(sub, "reproduce", "reproduce the paper's Figs. 2-6 and claims, write REPRODUCTION.md",
                    "Run every simulation figure and quantitative claim of the paper, under the ideal and the "
                    "realistic profile, and write the figures and OUT/REPRODUCTION.md. Each finished part is cached "
                    "in OUT/data: an interrupted run (Ctrl-C) resumes where it stopped; delete a file to redo a part. "
                    "Progress goes to stderr.",
                    ["hybridgait reproduce --out out/repro",
                     "hybridgait reproduce --out out/quick --monte-carlo 20 --slope-min 0 --slope-max 30"])
    p.add_argument("--out", type=Path, default=Path("out"), help="output folder (default: out)")
    p.add_argument("--jobs", type=int, help=f"worker processes, 1 to {MAX_JOBS} (default: min(4, CPUs))")
    p.add_argument("--monte-carlo", type=int, default=400,
                   help=f"random robots for the 50%% study, 1 to {MAX_MONTE_CARLO} (default 400)")
    p.add_argument("--seed", type=int, default=20260, help="seed of the random robots, 0 or more")
    p.add_argument("--slope-min", type=int, default=-30, help="lowest true slope of the range scans, deg (default -30)")
    p.add_argument("--slope-max", type=int, default=50, help="highest true slope of the range scans, deg (default 50)")
    p.add_argument("--fig2-steps", type=int, default=20, help="steps of the Fig. 2 walks (default 20, as in the paper)")
    p.set_defaults(run=run)


def bad_numbers(args):
    """The complaint about a number option, or None."""
    return first_error(
        out_of_range("--jobs", args.jobs, 1, MAX_JOBS),
        out_of_range("--monte-carlo", args.monte_carlo, 1, MAX_MONTE_CARLO),
        out_of_range("--seed", args.seed, 0, 2**63 - 1),
        out_of_range("--slope-min", args.slope_min, -MAX_SLOPE_DEG, MAX_SLOPE_DEG),
        out_of_range("--slope-max", args.slope_max, args.slope_min, MAX_SLOPE_DEG),
        out_of_range("--fig2-steps", args.fig2_steps, 1, MAX_STEPS))


def run(args):
    from ..analysis.reproduce import reproduce

    problem = first_error(bad_numbers(args), unusable_folder(args.out))
    if problem:
        return fail(problem)
    start = time.monotonic()

    def progress(msg):
        print(f"[{time.monotonic() - start:7.1f} s] {msg}", file=sys.stderr, flush=True)

    compile_first(load_scenario("paper-fig4").build().problem, batch_kernel, *VECTOR_FIELD_KERNELS)
    report = reproduce(args.out, progress=progress, jobs=args.jobs, monte_carlo=args.monte_carlo, seed=args.seed,
                       slope_min=args.slope_min, slope_max=args.slope_max, fig2_steps=args.fig2_steps)
    print(f"wrote {report}")
    return 0
