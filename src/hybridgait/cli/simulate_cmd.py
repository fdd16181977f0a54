"""``hybridgait simulate``: walk a scenario, print the step table, write figures and data."""

import json

from pathlib import Path

from ..simulate import simulate
from ..viz.step_columns import text_table
from .common import add_scenario_arguments, add_steps_argument, bad_steps, fail, scenario_from


def register(sub):
    p = sub.add_parser("simulate", help="simulate a scenario and print its step table")
    add_scenario_arguments(p)
    add_steps_argument(p)
    p.add_argument("--out", type=Path, help="write figures and data into this folder")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.set_defaults(run=run)


def run(args):
    if bad_steps(args):
        return fail(bad_steps(args))
    scenario = scenario_from(args)
    result = simulate(scenario, steps=args.steps, trajectory=args.out is not None)
    if args.json:
        print(json.dumps(result.to_dict()))
    else:
        print(f"{scenario.name}: {result.outcome} after {result.steps_completed} steps (limits: {result.limits})")
        print(text_table(result))
    if args.out is not None:
        from ..viz.export import write_walk

        for path in write_walk(result, scenario, args.out):
            if not args.json:
                print(f"wrote {path}")
    return 0
