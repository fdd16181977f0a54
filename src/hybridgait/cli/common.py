"""Arguments shared by the commands that take a scenario, the checks of numbers and output
paths (made before any work), and the progress of long walks on a terminal."""

import os
import sys
from pathlib import Path

from .. import kernel
from ..scenarios import ScenarioError, load_scenario, parse_override
from ..scenarios.profiles import PROFILES
from ..sim.options import MAX_STEPS
from ..simulate import simulate, trajectory_size_error

#: s, how long one compiled chunk of a walk lasts at most (about): progress and Ctrl-C come this often
CHUNK_SECONDS = 0.1

DEFAULT_SCENARIO = "paper-fig4"


def add_command(sub, name, summary, description, examples, epilog=""):
    """A subcommand's parser: ``summary`` in the list of commands, ``description`` and the
    ``examples`` (command lines) on its ``--help`` page."""
    import argparse

    text = "examples:\n" + "\n".join(f"  {e}" for e in examples) + (f"\n\n{epilog}" if epilog else "")
    return sub.add_parser(name, help=summary, description=description, epilog=text,
                          formatter_class=argparse.RawDescriptionHelpFormatter)


def add_scenario_arguments(p):
    p.add_argument("scenario", nargs="?", default=DEFAULT_SCENARIO,
                   help=f"a built-in scenario name (see 'hybridgait scenarios') or a TOML file; default {DEFAULT_SCENARIO}")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key, e.g. --set terrain.slope_deg=20 (repeatable)")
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


def out_of_range(option, value, low, high):
    """The complaint about a number ``option`` outside ``[low, high]`` (or not finite), or None."""
    if value is None or low <= value <= high:
        return None
    return f"{option} must lie in [{low}, {high}], got {value}"


def bad_steps(args):
    """The complaint about ``--steps``, or None."""
    return out_of_range("--steps", args.steps, 1, MAX_STEPS)


def first_error(*complaints):
    """The first complaint that is not None, or None."""
    return next((c for c in complaints if c), None)


def scenario_from(args, trajectory=False):
    """The command's scenario with its overrides, fully checked (so that bad input is refused
    before anything slow starts; ``trajectory``: the walk of ``args.steps`` is to be sampled, and
    its trajectory must fit, see ``simulate.trajectory_size_error``)."""
    overrides = dict(parse_override(s) for s in args.overrides)
    if args.limits:
        overrides["limits.profile"] = args.limits
    scenario = load_scenario(args.scenario).with_overrides(overrides)
    scenario.build(trajectory=trajectory)
    too_large = trajectory and trajectory_size_error(scenario, args.steps)
    if too_large:
        raise ScenarioError(too_large)
    return scenario


class Progress:
    """A progress bar on stderr, shown only where stderr is a terminal and only for work that
    lasts more than half a second; ``bar(done)`` moves it, leaving closes it (also on Ctrl-C)."""

    def __init__(self, description, total, unit="step"):
        from tqdm import tqdm

        tqdm.monitor_interval = 0          # no monitor thread: nothing of its own to say at a Ctrl-C
        self.bar = tqdm(total=total, desc=description, unit=unit, file=sys.stderr, disable=None, delay=0.5,
                        leave=False, dynamic_ncols=True)

    def __call__(self, done):
        self.bar.update(done - self.bar.n)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.bar.close()


def walk_scenario(scenario, steps=None, trajectory=True):
    """``simulate`` in chunks of about ``CHUNK_SECONDS`` with a progress bar (Ctrl-C stops it
    between two chunks), its kernels compiled first where they are not yet (said on stderr)."""
    setup = scenario.build(steps, trajectory=trajectory)
    compile_first(setup.problem)
    with Progress(scenario.name, setup.steps) as bar:
        return simulate(scenario, steps=steps, trajectory=trajectory, progress=bar, chunk_seconds=CHUNK_SECONDS)


def compile_first(problem, *extra):
    """Compile the kernels a command will run on ``problem`` (and ``extra`` ones) before it starts,
    on every core, so that its progress shows work and not compiling (``say_compiling`` says so)."""
    kernel.compile_all([*problem.kernels(), *extra])


def say_compiling(event, compilations):
    """The command line's word on compiling (``kernel.listen``): what, and for how long it took
    here the last time (the library itself never prints)."""
    if event != "start":
        return
    names = ", ".join(c.description for c in compilations)
    seconds = kernel.group_estimate(compilations)
    if seconds is None:
        how_long = "no time measured here yet"
    else:
        how_long = ("under 1 s" if seconds < 1 else f"about {seconds:.0f} s") + ", as measured here before"
    print(f"hybridgait: compiling {names} for this machine (once; {how_long})", file=sys.stderr, flush=True)


def unusable_folder(path):
    """Why ``path`` cannot be an output folder (it is created when missing), or None (also for
    no path)."""
    if path is None:
        return None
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


def ready_folder(path):
    """Make the output folder ``path`` (and its parents) where it can be; returns why it cannot be
    one, or None."""
    problem = unusable_folder(path)
    if problem:
        return problem
    try:
        Path(path).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return f"{path}: cannot create the folder ({exc.strerror})"
    return None


def unusable_file(path):
    """Why ``path`` cannot be written as an output file, or None (its folder must exist; None
    also for no path)."""
    if path is None:
        return None
    p = Path(path)
    if p.is_dir():
        return f"{path}: is a folder, not a file"
    folder = p.parent
    if not folder.is_dir():
        return f"{path}: the folder {folder} does not exist"
    if p.exists() and not os.access(p, os.W_OK):
        return f"{path}: the file is not writable"
    return None if os.access(folder, os.W_OK | os.X_OK) else f"{path}: the folder {folder} is not writable"
