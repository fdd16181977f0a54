"""``hybridgait simulate``: walk a scenario, print the step table, write figures and data."""

import json

import numpy as np
from pathlib import Path

from ..simulate import simulate
from .common import add_scenario_arguments, add_steps_argument, bad_steps, fail, scenario_from


def register(sub):
    p = sub.add_parser("simulate", help="simulate a scenario and print its step table")
    add_scenario_arguments(p)
    add_steps_argument(p)
    p.add_argument("--out", type=Path, help="write figures and data into this folder")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.set_defaults(run=run)


def _max_abs(a):
    return float(np.max(np.abs(a), initial=0.0))


def step_table(result):
    head = (f"{'step':>4} {'time s':>8} {'q1- deg':>8} {'dq1- r/s':>9} {'|q_e| rad':>10} {'|dq_e| r/s':>10} "
            f"{'F_n Ns':>7} {'u_max Nm':>9} {'foot_min mm':>11}")
    lines = [head]
    for s in result.steps:
        lines.append(f"{s.index:4d} {s.step_time:8.4f} {s.pre_q[0] * 57.29577951308232:8.3f} {s.pre_dq[0]:9.4f} "
                     f"{_max_abs(s.output_error):10.2e} {_max_abs(s.output_error_rate):10.2e} "
                     f"{s.impulse[1]:7.3f} {_max_abs(s.peak_torque):9.2f} {s.min_swing_foot_height * 1e3:11.3f}")
    return "\n".join(lines)


def run(args):
    if bad_steps(args):
        return fail(bad_steps(args))
    scenario = scenario_from(args)
    result = simulate(scenario, steps=args.steps, trajectory=args.out is not None)
    if args.json:
        print(json.dumps(result.to_dict()))
    else:
        print(f"{scenario.name}: {result.outcome} after {result.steps_completed} steps")
        print(step_table(result))
    if args.out is not None:
        from ..viz.export import write_walk

        for path in write_walk(result, scenario, args.out):
            if not args.json:
                print(f"wrote {path}")
    return 0
