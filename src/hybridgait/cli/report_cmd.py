"""``hybridgait report``: one self-contained HTML file, either of a walk (the scenario, the step
table, the figures and an interactive player) or of a results folder written by
``hybridgait reproduce`` or ``hybridgait sweep``."""

from pathlib import Path

from .common import (add_command, add_scenario_arguments, add_steps_argument, bad_steps, fail, first_error,
                     scenario_from, unusable_file, walk_scenario)


def register(sub):
    p = add_command(sub, "report", "write a self-contained HTML report of a walk (with a player), "
                                   "or of a reproduce or sweep output folder",
                    "Write one HTML file that opens offline: of a walk (the scenario, the step table, figures and a "
                    "player with the output errors and the stance force in step with it; a walk that did not "
                    "complete says how it ended), or of a folder written by 'hybridgait reproduce' or "
                    "'hybridgait sweep'.",
                    ["hybridgait report paper-fig4 --out walk.html",
                     "hybridgait reproduce --out out/repro && hybridgait report out/repro --out repro.html"])
    add_scenario_arguments(p)
    p.add_argument("--out", type=Path, help="the HTML file (default: SCENARIO.html, or FOLDER/report.html)")
    add_steps_argument(p)
    p.set_defaults(run=run)


def run(args):
    folder = Path(args.scenario)
    if folder.is_dir():
        return folder_report(args, folder)
    problem = bad_steps(args)
    if problem:
        return fail(problem)
    scenario = scenario_from(args, trajectory=True)
    out = args.out or Path(f"{scenario.name}.html")
    if unusable_file(out):
        return fail(unusable_file(out))
    from ..viz.report import write_report

    result = walk_scenario(scenario, args.steps)
    print(f"wrote {write_report(result, scenario, out)}")
    return 0


def folder_report(args, folder):
    from ..viz.folder_report import NotAResultsFolder, write_folder_report

    out = args.out or folder / "report.html"
    problem = first_error(
        (args.overrides or args.steps is not None or args.limits)
        and "--set, --steps and --limits apply to a scenario, not to a results folder",
        unusable_file(out))
    if problem:
        return fail(problem)
    try:
        print(f"wrote {write_folder_report(folder, out)}")
    except NotAResultsFolder as exc:
        return fail(str(exc))
    return 0
