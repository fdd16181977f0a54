"""``hybridgait scenarios``: list the built-in scenarios."""

from ..scenarios import builtin_names, load_scenario


def register(sub):
    p = sub.add_parser("scenarios", help="list the built-in scenarios")
    p.set_defaults(run=run)


def run(args):
    for name in builtin_names():
        print(f"{name:14s} {load_scenario(name).data['']['description']}")
