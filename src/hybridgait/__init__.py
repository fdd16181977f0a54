"""hybridgait: simulate, stabilize and analyse hybrid models of walking robots."""

from .model import ImpactChecks, PlanarBiped, ThreeLinkBiped, impact_map
from .scenarios import Scenario, ScenarioError, load_scenario
from .sim import SimulationOptions, WalkResult, walk
from .simulate import simulate, simulate_batch
from . import analysis  # noqa: E402  (hg.analysis.find_orbit)

__version__ = "0.1.0"

__all__ = ["ThreeLinkBiped", "PlanarBiped", "ImpactChecks", "impact_map", "SimulationOptions",
           "WalkResult", "walk", "Scenario", "ScenarioError", "load_scenario", "simulate", "simulate_batch", "__version__"]
