"""``hybridgait simulate``: walk a scenario, print the step table, write figures and data."""

import sys
from pathlib import Path

from ..viz.step_columns import legend, text_table_lines
from .common import (add_command, add_scenario_arguments, add_steps_argument, bad_steps, fail, first_error,
                     scenario_from, unusable_folder, walk_scenario)


def register(sub):
    p = add_command(sub, "simulate", "simulate a scenario and print its step table",
                    "Walk a scenario (built-in or a TOML file) and print one line per step: what the step did and "
                    "what it asked of the floor and the motors. A walker that falls is an outcome (exit 0). "
                    "Long walks show a progress bar on a terminal; Ctrl-C stops them (exit 130).",
                    ["hybridgait simulate paper-fig2",
                     "hybridgait simulate paper-fig4 --set terrain.slope_deg=20 --steps 50 --out out",
                     "hybridgait simulate grizzle2001 --json"],
                    "columns of the step table:\n" + "\n".join(f"  {line}" for line in legend()))
    add_scenario_arguments(p)
    add_steps_argument(p)
    p.add_argument("--out", type=Path, help="write figures and data into this folder")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object instead of the table (radians, seconds; steps' index from 0)")
    p.set_defaults(run=run)


def run(args):
    problem = first_error(bad_steps(args), unusable_folder(args.out))
    if problem:
        return fail(problem)
    scenario = scenario_from(args, trajectory=args.out is not None)
    result = walk_scenario(scenario, args.steps, trajectory=args.out is not None)
    if args.json:
        for chunk in result.json_chunks():
            sys.stdout.write(chunk)
        sys.stdout.write("\n")
    else:
        ground = "" if result.terrain.is_plane else f"; terrain: {result.terrain.describe()}"
        print(f"{scenario.name}: {result.headline()} (limits: {result.limits}{ground})")
        for line in text_table_lines(result):
            print(line)
    if args.out is not None:
        from ..viz.export import write_walk

        for path in write_walk(result, scenario, args.out):
            if not args.json:
                print(f"wrote {path}")
    return 0
