"""Built-in scenarios (TOML files beside this module) and their validation."""

from .scenario import Scenario, Setup, builtin_names, load_scenario, parse_override
from .schema import ScenarioError

__all__ = ["Scenario", "Setup", "ScenarioError", "builtin_names", "load_scenario", "parse_override"]
