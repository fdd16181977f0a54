"""``hybridgait robots``: list the built-in robots, their coordinates, inputs and parameters."""

from ..model import builtin_robots, load_robot
from .common import add_command


def register(sub):
    p = add_command(sub, "robots", "list the built-in robots (robot.name in a scenario)",
                    "List the built-in robots: links, actuated joints, total mass and a description; with -v also "
                    "their coordinates, inputs and parameters (the keys of robot.* and plant.scale.* in --set).",
                    ["hybridgait robots", "hybridgait robots -v"])
    p.add_argument("--verbose", "-v", action="store_true", help="also the coordinates, inputs and parameters")
    p.set_defaults(run=run)


def run(args):
    names = builtin_robots()
    width = max(map(len, names))
    for name in names:
        robot = load_robot(name)
        print(f"{name:{width}s}  {robot.n} links, {robot.m} actuated, {robot.total_mass:g} kg: "
              f"{robot.description.get('description', '')}")
        if args.verbose:
            print(f"{'':{width}s}  q = ({', '.join(robot.coordinates)})")
            print(f"{'':{width}s}  u = ({', '.join(robot.inputs) or 'none'})")
            print(f"{'':{width}s}  parameters: " + ", ".join(f"{k} = {v:g}" for k, v in robot.parameters.items()))
