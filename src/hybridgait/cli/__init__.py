"""A thin command line over the library: it parses, calls, formats. Each command is a module
with ``register(subparsers)`` and ``run(args)``."""

import argparse
import os
import sys

from .. import __version__, kernel
from ..model import InvalidParameter
from ..scenarios import ScenarioError
from .common import say_compiling
from . import (animate_cmd, design_cmd, metastability_cmd, orbit_cmd, report_cmd, reproduce_cmd, robots_cmd,
               scenarios_cmd, simulate_cmd, sweep_cmd, tune_cmd)

COMMANDS = [robots_cmd, scenarios_cmd, simulate_cmd, orbit_cmd, design_cmd, tune_cmd, reproduce_cmd, sweep_cmd,
            metastability_cmd, animate_cmd, report_cmd]


EXAMPLES = """examples:
  hybridgait scenarios                         the built-in scenarios
  hybridgait simulate paper-fig4 --steps 10    a walk's step table
  hybridgait animate paper-fig4 --out walk.gif
  hybridgait report paper-fig4 --out walk.html
  hybridgait orbit paper-fig2
  hybridgait COMMAND --help                    a command's options and examples"""


def parser():
    p = argparse.ArgumentParser(prog="hybridgait", description="Simulate, stabilize and analyse hybrid models of "
                                "planar walking robots.", epilog=EXAMPLES,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    for module in COMMANDS:
        module.register(sub)
    return p


def main(argv=None):
    """Run the command line; returns the exit code: 0, 1 (orbit: no fixed point), 2 (bad input),
    130 (interrupted). Without a command it prints the help and exits with 0."""
    os.environ.setdefault("MPLBACKEND", "Agg")    # figures go to files: never a window
    p = parser()
    args = p.parse_args(argv)
    if args.command is None:
        p.print_help()
        return 0
    stop_listening = kernel.listen(say_compiling)
    try:
        return args.run(args) or 0
    except (ScenarioError, InvalidParameter) as exc:
        print(f"hybridgait: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        done = getattr(exc, "result", None)
        print("hybridgait: interrupted" + (f" after {done.steps_completed} steps, nothing written" if done else ""),
              file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader of our output went away (e.g. `| head`): not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    finally:
        stop_listening()


def entry():
    """The ``hybridgait`` program: ``main``, then an exit that a late Ctrl-C does not turn into a
    traceback from some object's finalizer (the command is done: there is nothing to stop)."""
    code = main()
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.exit(code)


if __name__ == "__main__":
    entry()
