"""``hybridgait robots``: list the built-in robots, their coordinates, inputs and parameters;
``hybridgait robots import``: a robot file from a planar robot's URDF."""

import math
import sys
from pathlib import Path

from ..model import builtin_robots, load_robot
from .common import add_command, fail, unusable_file


def register(sub):
    p = add_command(sub, "robots", "list the built-in robots (robot.name in a scenario)",
                    "List the built-in robots: links, actuated joints, total mass and a description; with -v also "
                    "their coordinates, inputs and parameters (the keys of robot.* and plant.scale.* in --set). "
                    "'hybridgait robots import' writes a robot file from a planar robot's URDF.",
                    ["hybridgait robots", "hybridgait robots -v",
                     "hybridgait robots import walker.urdf --legs right_thigh,left_thigh --out walker.toml"])
    p.add_argument("--verbose", "-v", action="store_true", help="also the coordinates, inputs and parameters")
    p.set_defaults(run=run)
    actions = p.add_subparsers(dest="action", metavar="ACTION", required=False)
    i = add_command(actions, "import", "a robot file from a planar robot's URDF",
                    "Write a robot file (TOML) from a URDF whose joints all turn about one axis: the root link is "
                    "the trunk, --legs names the first links of the two legs hung from its hip (the stance "
                    "chain's first), each a line of links to a foot; the root's other descendants are bodies. "
                    "Transmissions make actuators (mechanicalReduction: gear ratio; FROST's motorInertia: rotor "
                    "inertia). Parsed with urdf_parser_py (pip install 'hybridgait[urdf]').",
                    ["hybridgait robots import five_link_walker.urdf --legs right_thigh,left_thigh --out rabbit.toml",
                     "hybridgait robots import walker.urdf --legs r_thigh,l_thigh --foot 0,0,-0.45"])
    i.add_argument("urdf", type=Path, help="the URDF file")
    i.add_argument("--legs", required=True, metavar="STANCE,SWING",
                   help="the first links of the two legs (their hip joints' children), comma-separated")
    i.add_argument("--foot", metavar="X,Y,Z", help="the foot's point in each leg's last link, m (where the file has "
                                                   "no massless frame fixed there, nor a visual cylinder along it)")
    i.add_argument("--forward", default="1,0,0", metavar="X,Y,Z",
                   help="the walking direction in the URDF's frame, which a centre of mass off its link's axis is "
                        "forward or back of (com_across); default 1,0,0, ROS's REP 103")
    i.add_argument("--name", help="the robot's name (default: the URDF's)")
    i.add_argument("--out", type=Path, help="write the robot file here (default: print it)")
    i.set_defaults(run=run_import)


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


def run_import(args):
    import tomli_w

    from ..model.planar import PlanarBiped
    from ..model.robot_file import validate_robot
    from ..model.urdf import import_urdf

    legs = [x.strip() for x in args.legs.split(",") if x.strip()]
    foot, forward = (None if text is None else _vector(text) for text in (args.foot, args.forward))
    for option, value, text in (("--foot", foot, args.foot), ("--forward", forward, args.forward)):
        if text is not None and value is None:
            return fail(f"{option}: expected X,Y,Z (three numbers), got {text!r}")
    problem = unusable_file(args.out)
    if problem:
        return fail(f"--out {problem}")
    data = import_urdf(args.urdf, legs, foot, args.name, forward)
    PlanarBiped(validate_robot(data, f"{args.urdf} (imported)"), reflected_inertia=True)   # it loads and builds
    text = tomli_w.dumps(data)
    if args.out is None:
        print(text, end="")
        return 0
    args.out.write_text(text)
    print(f"wrote {args.out}", file=sys.stderr)
    return 0


def _vector(text):
    """Three finite numbers ``X,Y,Z``, or None."""
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        return None
    return values if len(values) == 3 and all(math.isfinite(v) for v in values) else None
