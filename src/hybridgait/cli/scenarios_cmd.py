"""``hybridgait scenarios``: list the built-in scenarios."""

from ..scenarios import builtin_names, load_scenario
from .common import add_command


def register(sub):
    p = add_command(sub, "scenarios", "list the built-in scenarios",
                    "List the built-in scenarios, each with its description; any of them is the SCENARIO argument "
                    "of simulate, animate, report and orbit (or give a TOML file of your own).",
                    ["hybridgait scenarios", "hybridgait simulate $(hybridgait scenarios | head -1 | cut -d' ' -f1)"])
    p.set_defaults(run=run)


def run(args):
    names = builtin_names()
    width = max(map(len, names))
    for name in names:
        print(f"{name:{width}s}  {load_scenario(name).data['']['description']}")
