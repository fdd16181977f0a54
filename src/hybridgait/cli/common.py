"""Arguments shared by the commands that take a scenario."""

from ..scenarios import load_scenario, parse_override

DEFAULT_SCENARIO = "paper-fig4"


def add_scenario_arguments(p):
    p.add_argument("scenario", nargs="?", default=DEFAULT_SCENARIO,
                   help=f"a built-in scenario name (see 'hybridgait scenarios') or a TOML file; default {DEFAULT_SCENARIO}")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario key, e.g. --set plant.slope_deg=20 (repeatable)")


def scenario_from(args):
    return load_scenario(args.scenario).with_overrides(dict(parse_override(s) for s in args.overrides))
