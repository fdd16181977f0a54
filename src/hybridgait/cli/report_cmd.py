"""``hybridgait report``: one self-contained HTML file, either of a walk (the scenario, the step
table, the figures and an interactive player) or of a results folder written by
``hybridgait reproduce`` or ``hybridgait sweep``."""

from pathlib import Path

from ..simulate import simulate
from .common import add_scenario_arguments, add_steps_argument, bad_steps, fail, scenario_from


def register(sub):
    p = sub.add_parser("report", help="write a self-contained HTML report of a walk (with a player), "
                                      "or of a reproduce or sweep output folder")
    add_scenario_arguments(p)
    p.add_argument("--out", type=Path, help="the HTML file (default: SCENARIO.html, or FOLDER/report.html)")
    add_steps_argument(p)
    p.set_defaults(run=run)


def run(args):
    if bad_steps(args):
        return fail(bad_steps(args))
    folder = Path(args.scenario)
    if folder.is_dir():
        from ..viz.folder_report import NotAResultsFolder, write_folder_report

        if args.overrides or args.steps is not None:
            return fail("--set and --steps apply to a scenario, not to a results folder")
        try:
            print(f"wrote {write_folder_report(folder, args.out or folder / 'report.html')}")
        except NotAResultsFolder as exc:
            return fail(str(exc))
        return 0
    scenario = scenario_from(args)
    out = args.out or Path(f"{scenario.name}.html")
    from ..viz.report import write_report

    result = simulate(scenario, steps=args.steps)
    print(f"wrote {write_report(result, scenario, out)}")
    return 0
