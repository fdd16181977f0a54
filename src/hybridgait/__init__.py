"""hybridgait: simulate, stabilize and analyse hybrid models of walking robots."""

from ._cache import drop_stale_caches

drop_stale_caches()   # before any compiled function loads from the cache

from . import analysis  # noqa: E402  (hg.analysis.find_orbit)
from .model import ImpactChecks, PlanarBiped, ThreeLinkBiped, builtin_robots, impact_map, load_robot  # noqa: E402
from .outcomes import Outcome  # noqa: E402
from .scenarios import Scenario, ScenarioError, load_scenario  # noqa: E402
from .sim import SimulationOptions, WalkProblem, WalkResult, walk  # noqa: E402
from .simulate import simulate, simulate_batch  # noqa: E402

__version__ = "0.2.0"

__all__ = ["ThreeLinkBiped", "PlanarBiped", "load_robot", "builtin_robots", "ImpactChecks", "impact_map",
           "Outcome", "SimulationOptions", "WalkProblem", "WalkResult", "walk", "Scenario", "ScenarioError",
           "load_scenario", "simulate", "simulate_batch", "analysis", "__version__"]
