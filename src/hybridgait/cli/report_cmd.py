"""``hybridgait report``: one self-contained HTML file with the scenario, the step table, the
figures and an interactive player of the walk."""

import sys
from pathlib import Path

from ..simulate import simulate
from .common import add_scenario_arguments, scenario_from


def register(sub):
    p = sub.add_parser("report", help="write a self-contained HTML report of a walk, with a player")
    add_scenario_arguments(p)
    p.add_argument("--out", type=Path, help="the HTML file (default: SCENARIO.html)")
    p.add_argument("--steps", type=int, help="number of steps (default: the scenario's simulation.steps)")
    p.set_defaults(run=run)


def run(args):
    if args.steps is not None and args.steps < 1:
        print("hybridgait: error: --steps must be at least 1", file=sys.stderr)
        return 2
    scenario = scenario_from(args)
    out = args.out or Path(f"{scenario.name}.html")
    from ..viz.report import write_report

    result = simulate(scenario, steps=args.steps)
    print(f"wrote {write_report(result, scenario, out)}")
    return 0
