"""A thin command line over the library: it parses, calls, formats. Each command is a module
with ``register(subparsers)`` and ``run(args)``."""

import argparse
import os
import sys

from ..model import InvalidParameter
from ..scenarios import ScenarioError
from . import animate_cmd, orbit_cmd, report_cmd, reproduce_cmd, robots_cmd, scenarios_cmd, simulate_cmd, sweep_cmd

COMMANDS = [robots_cmd, scenarios_cmd, simulate_cmd, orbit_cmd, reproduce_cmd, sweep_cmd, animate_cmd, report_cmd]


def parser():
    p = argparse.ArgumentParser(prog="hybridgait", description="Simulate, stabilize and analyse hybrid walking robots.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMANDS:
        module.register(sub)
    return p


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        return args.run(args) or 0
    except (ScenarioError, InvalidParameter) as exc:
        print(f"hybridgait: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("hybridgait: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of our output went away (e.g. `| head`): not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
