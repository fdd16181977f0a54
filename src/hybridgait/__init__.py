"""hybridgait: simulate, stabilize and analyse hybrid models of walking robots."""

from .model import ImpactChecks, PlanarBiped, ThreeLinkBiped, builtin_robots, impact_map, load_robot
from .outcomes import Outcome
from .scenarios import Scenario, ScenarioError, load_scenario
from .sim import SimulationOptions, WalkProblem, WalkResult, walk
from .simulate import simulate, simulate_batch
from . import analysis  # noqa: E402  (hg.analysis.find_orbit)

__version__ = "0.2.0"

__all__ = ["ThreeLinkBiped", "PlanarBiped", "load_robot", "builtin_robots", "ImpactChecks", "impact_map",
           "Outcome", "SimulationOptions", "WalkProblem", "WalkResult", "walk", "Scenario", "ScenarioError",
           "load_scenario", "simulate", "simulate_batch", "__version__"]
