"""Arguments shared by the commands that take a scenario, and the checks of output paths."""

import os
import sys
from pathlib import Path

from ..scenarios import load_scenario, parse_override
from ..scenarios.profiles import PROFILES
from ..sim.walk import compilation_cached

DEFAULT_SCENARIO = "paper-fig4"


def add_scenario_arguments(p):
    p.add_argument("scenario", nargs="?", default=DEFAULT_SCENARIO,
                   help=f"a built-in scenario name (see 'hybridgait scenarios') or a TOML file; default {DEFAULT_SCENARIO}")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key, e.g. --set plant.slope_deg=20 (repeatable)")
    p.add_argument("--limits", choices=PROFILES,
                   help="the floor and actuators: 'ideal' (the paper's model) or 'realistic' (friction 0.6, "
                        "the swing foot at most 1 mm into the floor, torque and rate limits scaled from "
                        "RABBIT's); default: the scenario's limits.profile")


def add_steps_argument(p):
    p.add_argument("--steps", type=int, help="number of steps (default: the scenario's simulation.steps)")


def fail(message):
    """One line on stderr naming the problem, and the exit code of bad input."""
    print(f"hybridgait: error: {message}", file=sys.stderr)
    return 2


def bad_steps(args):
    """The complaint about ``--steps``, or None."""
    return "--steps must be at least 1" if args.steps is not None and args.steps < 1 else None


def scenario_from(args):
    """The command's scenario with its overrides, fully checked (so that bad input is refused
    before anything slow starts); then a word on the first run's compilation, if it is due."""
    overrides = dict(parse_override(s) for s in args.overrides)
    if args.limits:
        overrides["limits.profile"] = args.limits
    scenario = load_scenario(args.scenario).with_overrides(overrides)
    scenario.build()
    announce_compilation()
    return scenario


def announce_compilation():
    """Tell the user why the first run on a machine is slow (the library itself never prints)."""
    if not compilation_cached():
        print("hybridgait: compiling the simulator for this machine (first run only, about a minute)...",
              file=sys.stderr, flush=True)


def unusable_folder(path):
    """Why ``path`` cannot be an output folder (it is created when missing), or None."""
    p = Path(path)
    if p.exists():
        if not p.is_dir():
            return f"{path}: exists and is not a folder"
        return None if os.access(p, os.W_OK | os.X_OK) else f"{path}: the folder is not writable"
    parent = p.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        return f"{path}: {parent} is not a folder"
    return None if os.access(parent, os.W_OK | os.X_OK) else f"{path}: cannot create it, {parent} is not writable"


def unusable_file(path):
    """Why ``path`` cannot be written as an output file, or None (its folder must exist)."""
    p = Path(path)
    if p.is_dir():
        return f"{path}: is a folder, not a file"
    folder = p.parent
    if not folder.is_dir():
        return f"{path}: the folder {folder} does not exist"
    if p.exists() and not os.access(p, os.W_OK):
        return f"{path}: the file is not writable"
    return None if os.access(folder, os.W_OK | os.X_OK) else f"{path}: the folder {folder} is not writable"
